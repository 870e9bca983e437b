"""Floquet theory of the periodic system: monodromy, multipliers, exponents, stability.

The monodromy matrix Phi(2 pi, 0) solves ``Phi' = A(t) Phi, Phi(0) = I`` over one
revolution. Its eigenvalues, the Floquet multipliers, decide stability: the
homogeneous solutions decay iff every multiplier has modulus < 1 (Floquet 1883;
for rotor dynamics see Friedmann, Hammond & Woo 1977, "Efficient numerical
treatment of periodic systems with application to stability problems",
Int. J. Numer. Meth. Eng. 11). A second, independent route is the eigenvalue
problem of the truncated Hill (harmonic balance) matrix,
:func:`rotorrandom.periodic.harmonic.hill_exponents`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from rotorrandom.errors import UnstableSystemError
from rotorrandom.periodic.cache import memo
from rotorrandom.periodic.propagation import (
    default_substeps_per_rev,
    interval_maps,
    reduce_products,
)
from rotorrandom.periodic.system import as_periodic_system
from rotorrandom.quantities import check_integer
from rotorrandom.threads import one_blas_thread

__all__ = [
    "characteristic_exponents",
    "floquet_multipliers",
    "is_stable",
    "monodromy",
    "require_stable",
    "require_stable_multipliers",
]

#: Multipliers with modulus >= 1 - STABILITY_MARGIN count as unstable: the monodromy is
#: computed to ~1e-14, so a marginal (undamped) system is not declared stable by rounding.
STABILITY_MARGIN = 1e-10

#: The period is cut into this many intervals, each integrated with an equal share
#: of the sub-steps and then multiplied in a tree (bounded memory, batched work).
_INTERVALS = 64


@one_blas_thread()
def monodromy(system: Any, substeps: int | None = None) -> np.ndarray:
    """Monodromy matrix Phi(2 pi, 0) of ``x' = A(t) x``.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system (e.g. a ``FlappingEquation``).
    substeps : int, optional
        Starting Magnus sub-steps per revolution (rounded up to a multiple of
        128); refined by doubling until the a-posteriori error estimate is met,
        then Richardson-extrapolated (see
        :func:`~rotorrandom.periodic.propagation.interval_maps`). The default
        (at least 512) gives the monodromy of the flapping equation to about
        1e-14 against ``solve_ivp`` (DOP853, rtol 1e-13); see the tests.

    Returns
    -------
    ndarray (n, n), real
        Phi(2 pi, 0), read-only (computed once per system and sub-step count,
        :mod:`rotorrandom.periodic.cache`).

    Notes
    -----
    A constant system returns ``expm(2 pi A)`` exactly. Otherwise the fourth-order
    Magnus integrator with two Gauss-Legendre nodes (Blanes, Casas, Oteo & Ros
    2009, Phys. Rep. 470) is applied on uniform sub-steps; it is exact for
    constant A and a product of matrix exponentials, so det Phi = exp(int tr A)
    holds to rounding (Liouville).
    """
    system = as_periodic_system(system)
    if substeps is None:
        substeps = default_substeps_per_rev(system)
    substeps = check_integer("substeps", substeps, minimum=1)
    per_interval = -(-substeps // _INTERVALS)

    def compute() -> np.ndarray:
        if system.is_constant:
            phi = scipy.linalg.expm(2 * np.pi * system.a[system.harmonics].real)
        else:
            edges = 2 * np.pi * np.arange(_INTERVALS + 1) / _INTERVALS
            maps = interval_maps(system, edges[:-1], edges[1:], per_interval, noise=False)
            phi = reduce_products(maps.transition)
        phi.flags.writeable = False
        return phi

    return memo(system, ("monodromy", per_interval), compute)


def floquet_multipliers(system: Any) -> np.ndarray:
    """Floquet multipliers: eigenvalues of the monodromy matrix.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        E.g. a :class:`rotorrandom.flapping.FlappingEquation`.

    Returns
    -------
    ndarray (n,), complex
        Sorted by decreasing modulus. A constant system gives
        ``exp(2 pi eig(A))``.
    """
    mult = np.linalg.eigvals(monodromy(system)).astype(complex)
    return mult[np.argsort(-np.abs(mult), kind="stable")]


def characteristic_exponents(system: Any) -> np.ndarray:
    """Floquet characteristic exponents ``log(multiplier) / (2 pi)``.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        As for :func:`floquet_multipliers`.

    Returns
    -------
    ndarray (n,), complex
        Principal values: imaginary parts in (-1/2, 1/2] (per rev); exponents are
        defined modulo ``i`` (an integer frequency). For a constant system these are
        the eigenvalues of A, up to that ambiguity. Same order as
        :func:`floquet_multipliers`.
    """
    with np.errstate(divide="ignore"):
        return np.log(floquet_multipliers(system)) / (2 * np.pi)


def is_stable(system: Any) -> bool:
    """True if every Floquet multiplier has modulus < 1 (asymptotic stability).

    A modulus within ``STABILITY_MARGIN = 1e-10`` of 1 counts as unstable, so an
    undamped (marginally stable) system is never declared stable by rounding.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system (e.g. a ``FlappingEquation``).

    Returns
    -------
    bool
        Whether a stationary (periodic-covariance) response exists.
    """
    return bool(np.max(np.abs(floquet_multipliers(system))) < 1.0 - STABILITY_MARGIN)


def require_stable(system: Any) -> None:
    """Raise :class:`UnstableSystemError` unless all multipliers are inside the unit circle.

    The test of :func:`is_stable` (modulus ``>= 1 - STABILITY_MARGIN`` is
    unstable or marginal), as a guard before a stationary response is computed.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The system whose stationary response is wanted.

    Raises
    ------
    UnstableSystemError
        With the largest multiplier as ``multiplier``.
    """
    require_stable_multipliers(floquet_multipliers(system))


def require_stable_multipliers(multipliers: Any) -> None:
    """Raise :class:`UnstableSystemError` unless every multiplier has modulus < 1.

    The rule of :func:`require_stable` for multipliers already at hand (e.g. the
    eigenvalues of the product of an exact discretisation's transitions).

    Parameters
    ----------
    multipliers : array_like (n,), complex
        Floquet multipliers (eigenvalues of a monodromy matrix).

    Raises
    ------
    UnstableSystemError
        If the largest modulus is ``>= 1 - STABILITY_MARGIN``; ``multiplier`` is it.
    """
    mult = np.asarray(multipliers, dtype=complex).reshape(-1)
    worst = mult[np.argmax(np.abs(mult))]
    if abs(worst) >= 1.0 - STABILITY_MARGIN:
        raise UnstableSystemError(
            f"the periodic system is unstable: Floquet multiplier {worst:.6g} has modulus "
            f"{abs(worst):.12g} >= 1 (or within {STABILITY_MARGIN:g} of it), so no "
            "stationary (time-averaged) response exists",
            multiplier=complex(worst),
        )
