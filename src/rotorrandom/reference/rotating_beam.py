"""Independent reference: the continuous rotating Euler-Bernoulli beam in flap bending.

Solves ``(EI w'')'' - (T w')' = m omega^2 w`` with ``T(x) = Omega^2 int_x^R m(s) s ds``
(eq. 4.1.1 without aerodynamics) on ``hub_radius <= x <= R`` by the Rayleigh-Ritz
method in the weak form

    int EI w'' v'' dx + int T w' v' dx = omega^2 int m w v dx,

with a spectral basis: w'' is a Legendre series of order N (the basis functions
are the Legendre polynomials integrated twice from the root, so w(root) =
w'(root) = 0 hold exactly); a hinged root adds the rigid rotation (x - root).
The tip conditions (zero moment and shear) are natural. All integrals use
Gauss-Legendre quadrature, exact for polynomial EI and m of low degree; T at
each node is integrated by its own Gauss rule. The generalised eigenproblem is
solved in flexibility form (``eigh(M, K)``, K well conditioned), so the lowest
frequencies converge spectrally to ~1e-12 (shown by doubling N in the tests).

This shares nothing with the rigid-element model of :mod:`rotorrandom.blade`:
it is the limit that model must converge to.

References
----------
Hodges, D. H. and Rutkowski, M. J., "Free-vibration analysis of rotating beams by a
variable-order finite-element method", AIAA J. 19 (11), 1981, 1459-1466.
Wright, A. D., Smith, C. E., Thresher, R. W. and Wang, J. L. C., "Vibration modes of
centrifugally stiffened beams", J. Appl. Mech. 49, 1982, 197-202.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg as sla
from numpy.polynomial import legendre as leg

from rotorrandom.errors import InputError
from rotorrandom.options import RootCondition, check_option
from rotorrandom.quantities import check_integer, check_number

__all__ = ["rotating_beam_frequencies", "rotating_beam_modes", "rotating_beam_static"]

Property = float | Callable[[np.ndarray], np.ndarray]


def _as_function(name: str, value: Property) -> Callable[[np.ndarray], np.ndarray]:
    if callable(value):
        return value
    try:
        constant = check_number(name, value, minimum=0.0, minimum_open=True)
    except InputError:
        raise InputError(
            f"{name} = {value!r}: allowed is a finite number > 0 or a callable of radius"
        ) from None
    return lambda x: np.full_like(np.asarray(x, dtype=float), constant)


def _basis(xi: np.ndarray, order: int, root: str) -> tuple[np.ndarray, ...]:
    """Value, first and second xi-derivative of the Ritz basis at ``xi`` (..., n_basis)."""
    eye = np.eye(order)
    d2 = leg.legvander(xi, order - 1)  # P_k(xi)
    # columns of eye are the series P_k; legint integrates each column from -1
    d1 = np.moveaxis(leg.legval(xi, leg.legint(eye, 1, lbnd=-1)), 0, -1)
    d0 = np.moveaxis(leg.legval(xi, leg.legint(eye, 2, lbnd=-1)), 0, -1)
    if root == "hinged":  # add the rigid rotation about the root
        d2 = np.concatenate([np.zeros((*xi.shape, 1)), d2], -1)
        d1 = np.concatenate([np.ones((*xi.shape, 1)), d1], -1)
        d0 = np.concatenate([(xi + 1)[..., None], d0], -1)
    return d0, d1, d2


def _ritz_matrices(
    length: float,
    mass_per_length: Property,
    flap_stiffness: Property,
    rotor_speed: float,
    root: RootCondition,
    hub_radius: float,
    order: int,
) -> dict[str, np.ndarray]:
    """Stiffness K, mass M and the basis at the quadrature nodes."""
    check_option("root", root, RootCondition)
    order = check_integer("order", order, minimum=4)
    length = check_number("length", length, minimum=0.0, minimum_open=True)
    if root == "hinged" and not rotor_speed > 0:
        raise InputError(
            f"rotor_speed = {rotor_speed!r}: allowed is a number > 0 for root = 'hinged' "
            "(no static stiffness)"
        )
    mu = _as_function("mass_per_length", mass_per_length)
    ei = _as_function("flap_stiffness", flap_stiffness)
    h = length / 2
    tip = hub_radius + length
    nq = order + 24
    xi, wq = leg.leggauss(nq)
    x = hub_radius + (xi + 1) * h
    d0, d1, d2 = _basis(xi, order, root)
    # tension T(x_q) = Omega^2 int_{x_q}^R m s ds, by Gauss on each [x_q, R]
    t, wt = leg.leggauss(nq)
    s = x[:, None] + (tip - x)[:, None] * (t[None, :] + 1) / 2
    tension = rotor_speed**2 * ((tip - x) / 2) * ((mu(s) * s) @ wt)
    w = wq * h
    stiff = (d2 * (w * ei(x) / h**4)[:, None]).T @ d2 + (d1 * (w * tension / h**2)[:, None]).T @ d1
    mass = (d0 * (w * mu(x))[:, None]).T @ d0
    return {"K": (stiff + stiff.T) / 2, "M": (mass + mass.T) / 2, "d0": d0, "d2": d2,
            "x": x, "h": np.array(h), "xi": xi}


def rotating_beam_frequencies(
    length: float,
    mass_per_length: Property,
    flap_stiffness: Property,
    rotor_speed: float,
    root: RootCondition = "cantilever",
    hub_radius: float = 0.0,
    order: int = 40,
) -> np.ndarray:
    """Natural flap frequencies of the continuous rotating beam (Rayleigh-Ritz, spectral).

    Parameters
    ----------
    length : float
        Root-to-tip length; the tip radius is ``hub_radius + length``.
    mass_per_length, flap_stiffness : float or callable
        m(x) and EI(x), constants or vectorised functions of the radius x.
    rotor_speed : float
        Omega.
    root : {"cantilever", "hinged"}
    hub_radius : float
        Radius of the root from the rotation axis.
    order : int
        Number N of Legendre terms in w''. Frequencies below about the N/3-th are
        converged to ~1e-12 relative for smooth properties.

    Returns
    -------
    ndarray
        Ascending angular frequencies (only the lowest ~N/3 are accurate).
    """
    mats = _ritz_matrices(length, mass_per_length, flap_stiffness, rotor_speed, root,
                          hub_radius, order)
    mu = sla.eigh(mats["M"], mats["K"], eigvals_only=True)[::-1]
    return 1.0 / np.sqrt(mu[mu > 0])


def rotating_beam_modes(
    length: float,
    mass_per_length: Property,
    flap_stiffness: Property,
    rotor_speed: float,
    radius: np.ndarray,
    root: RootCondition = "cantilever",
    hub_radius: float = 0.0,
    order: int = 40,
) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies and mass-normalised mode shapes of the continuous rotating beam.

    Parameters
    ----------
    length, mass_per_length, flap_stiffness, rotor_speed, root, hub_radius, order :
        As :func:`rotating_beam_frequencies`.
    radius : array_like, shape (p,)
        Radii where the shapes are evaluated.

    Returns
    -------
    omega : ndarray, shape (n,)
        Ascending frequencies.
    shapes : ndarray, shape (p, n)
        w_n(radius) normalised so that int m w_n^2 dx = 1, signed positive at the tip.
    """
    mats = _ritz_matrices(length, mass_per_length, flap_stiffness, rotor_speed, root,
                          hub_radius, order)
    mu, vec = sla.eigh(mats["M"], mats["K"])
    mu, vec = mu[::-1], vec[:, ::-1]
    keep = mu > 0
    mu, vec = mu[keep], vec[:, keep]
    # eigh(M, K) normalises vec^T K vec = I; rescale to vec^T M vec = I
    vec = vec / np.sqrt(np.einsum("iv,ij,jv->v", vec, mats["M"], vec))[None, :]
    h = float(mats["h"])
    tip = _basis(np.array([1.0]), order, root)[0] @ vec
    vec = vec * np.where(tip < 0, -1.0, 1.0)
    r = np.asarray(radius, dtype=float)
    shapes = _basis((r - hub_radius) / h - 1, order, root)[0] @ vec
    return 1.0 / np.sqrt(mu), shapes


def rotating_beam_static(
    length: float,
    mass_per_length: Property,
    flap_stiffness: Property,
    rotor_speed: float,
    load: Property,
    radius: np.ndarray,
    root: RootCondition = "cantilever",
    hub_radius: float = 0.0,
    order: int = 40,
) -> tuple[np.ndarray, np.ndarray]:
    """Static deflection and bending moment of the rotating beam under a distributed load.

    Minimises the potential energy over the same spectral basis (Ritz):
    ``K a = int q w_k dx``.

    Parameters
    ----------
    length, mass_per_length, flap_stiffness, rotor_speed, root, hub_radius, order :
        As :func:`rotating_beam_frequencies`.
    load : float or callable
        Distributed load q(x) [force per length], positive up.
    radius : array_like
        Radii where deflection and moment are wanted.

    Returns
    -------
    deflection, moment : ndarray
        w(radius) and EI w''(radius).
    """
    mats = _ritz_matrices(length, mass_per_length, flap_stiffness, rotor_speed, root,
                          hub_radius, order)
    q = load if callable(load) else (lambda x: np.full_like(x, float(load)))
    xi, x, h = mats["xi"], mats["x"], float(mats["h"])
    wq = leg.leggauss(xi.size)[1]
    rhs = mats["d0"].T @ (wq * h * q(x))
    coef = sla.solve(mats["K"], rhs, assume_a="pos")
    r = np.asarray(radius, dtype=float)
    v0, _, v2 = _basis((r - hub_radius) / h - 1, order, root)
    ei = _as_function("flap_stiffness", flap_stiffness)
    return v0 @ coef, ei(r) * (v2 @ coef) / h**2
