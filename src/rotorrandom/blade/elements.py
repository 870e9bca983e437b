"""The rigid-element blade model of Section 4.1 (Figure 1, eqs. 4.1.2-4.1.10).

The blade is cut into m rigid elements joined by torsion springs. Element n has
its midpoint x_n, length l_n, slope theta_n and mass m_n lumped at x_n, where
the deflection y_n and the imposed force F_n act. Three linear maps describe
the statics, all of them banded:

* geometry (eq. 4.1.9): ``y = L theta`` with ``(I - Z) y = B theta``, B lower
  bidiagonal (``B[n, n] = l_n/2``, ``B[n, n-1] = l_{n-1}/2``), so L is lower
  triangular: ``L[n, p] = l_p`` (p < n), ``l_n/2`` (p = n);
* joint springs (eqs. 4.1.7, 4.1.8): the moment at joint j is
  ``M_j = K_j (theta_j - theta_{j-1})`` (theta_0 = 0 at a clamped root;
  K_1 = 0 at a hinge);
* equilibrium (eqs. 4.1.3-4.1.6): by virtual work, ``K_theta theta = L^T F``
  with the *tridiagonal* ``K_theta = D^T diag(K) D + diag(g)``, D = I - Z the
  joint difference, and g_n = l_n (T_{n+1} + m_n x_n Omega^2 / 2) the centrifugal
  (geometric) stiffness of element n.

Hence the influence matrix (eq. 4.1.10) ``W = L K_theta^{-1} L^T`` and the
stiffness ``k = W^{-1} = P^T K_theta P`` with ``P = L^{-1} = B^{-1} (I - Z)``.
Both are formed here from these factors (banded solves, cumulative sums and one
matrix product), never by inverting W, whose condition number grows like m^6
for this model (deflections at the midpoints let an alternating slope pattern
with little deflection cost spring energy growing like m^6 relative to its
kinetic energy; measured in the tests). Frequencies and modes come from the
SVD of the flexibility factor ``M^{1/2} L R^{-1}`` (K_theta = R^T R), which keeps
the low modes at machine precision for any m.

Departure from the report: eq. 4.1.6 as printed takes the tension moment of
element n with its inboard tension T_n. Here each element's own centrifugal
force acts at its lumped mass point, giving T_{n+1} + m_n x_n Omega^2 / 2
(EQUATIONS.md sec. 3). This is the derivative of the centrifugal potential
-1/2 sum m_n Omega^2 r_n^2 of the lumped masses, so the model is conservative
and symmetric, and the rigid flapping of a hinged blade with zero hub radius
is an exact mode at Omega for every m. Both forms converge to the same limit,
the report's (kept as ``tension_moment="report"``) only at first order, since
the two differ by l_n m_n x_n Omega^2 / 2 = O(1/m^2) per element, O(1/m) in all.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg as sla

from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.options import TensionMoment, check_option
from rotorrandom.threads import one_blas_thread

if TYPE_CHECKING:
    from rotorrandom.blade.definition import Blade

__all__ = ["ElementModel", "element_edges"]


def element_edges(blade: Blade, elements: int | None, edges: np.ndarray | None) -> np.ndarray:
    """Element boundaries: m equal elements, or the given ``edges`` checked against the blade.

    Parameters
    ----------
    blade : Blade
    elements : int or None
        Number of equal elements, already checked (:meth:`Blade.discretize` checks it
        against :data:`rotorrandom.blade.definition.ELEMENTS`); None: ``blade.elements``.
    edges : array_like or None
        Explicit boundaries, from the hub radius to the tip radius (their count
        checked by :meth:`Blade.discretize` too).

    Returns
    -------
    ndarray, shape (m + 1,)
    """
    if edges is None:
        count = blade.elements if elements is None else elements
        return np.linspace(blade.hub_radius, blade.tip_radius, int(count) + 1)
    edges = np.asarray(edges, dtype=float)
    if edges.ndim != 1:
        raise InputError(f"edges = {edges!r}: allowed is a 1-D array of radii")
    if elements is not None and elements != edges.size - 1:
        raise InputError(f"elements={elements!r} but edges defines {edges.size - 1} elements")
    if np.any(np.diff(edges) <= 0):
        raise InputError(f"edges={edges.tolist()!r} must be strictly increasing")
    scale = max(blade.tip_radius, 1.0)
    if abs(edges[0] - blade.hub_radius) > 1e-12 * scale or abs(
        edges[-1] - blade.tip_radius
    ) > 1e-12 * scale:
        raise InputError(
            f"edges must run from the hub radius {blade.hub_radius!r} to the tip radius "
            f"{blade.tip_radius!r}; got {edges[0]!r} .. {edges[-1]!r}"
        )
    edges = edges.copy()
    edges[0], edges[-1] = blade.hub_radius, blade.tip_radius
    return edges


class ElementModel:
    """Mass, damping, stiffness and influence matrices of the rigid-element blade.

    Built by :meth:`rotorrandom.Blade.discretize`. Degrees of freedom are the
    deflections y_n (positive up) at the element midpoints, in SI units (or the
    blade's nondimensional units). Matrices and modes are computed on first use
    and cached: treat the model as immutable (make a new one to change the blade).

    Parameters
    ----------
    blade : Blade
    edges : ndarray, shape (m + 1,)
        Element boundaries (see :func:`element_edges`).
    tension_moment : {"lumped", "report"}
        See :meth:`rotorrandom.Blade.discretize`.

    Attributes
    ----------
    blade : Blade
    edges : ndarray, shape (m + 1,)
        Element boundaries (radii).
    positions : ndarray, shape (m,)
        Element midpoints x_n, where mass, damping and forces are lumped.
    lengths : ndarray, shape (m,)
        Element lengths l_n.
    element_mass : ndarray, shape (m,)
        m_n: the exact integral of the (piecewise-linear) mass per length over the
        element (not the midpoint rule).
    chord : ndarray, shape (m,) or None
        Chord at the midpoints (linear interpolation of the station table).
    rotor_speed, lift_slope, air_density : float
    joint_positions : ndarray, shape (m,)
        Radii of the joints: the root joint (spring or hinge) and the m - 1 joints
        between elements (``edges[:-1]``).
    joint_stiffness : ndarray, shape (m,)
        Torsion spring constants K_j (eq. 4.1.7): K_{n+1} = EI(e_n) / (x_{n+1} - x_n)
        with EI at the joint; root K_1 = EI_root / (x_1 - x_root) for a cantilever
        (half an element, EQUATIONS.md sec. 3), 0 for a hinge.
    tension : ndarray, shape (m,)
        Centrifugal tension T_n at the inboard end of element n (eq. 4.1.3).
    centrifugal_stiffness : ndarray, shape (m,)
        g_n / Omega^2: the tension moment per unit slope of element n (eq. 4.1.6),
        l_n (T_{n+1} + m_n x_n Omega^2 / 2) / Omega^2, or l_n T_n / Omega^2 with
        ``tension_moment="report"``.
    """

    def __init__(
        self, blade: Blade, edges: np.ndarray, tension_moment: TensionMoment = "lumped"
    ) -> None:
        self.blade = blade
        self.edges = edges
        self.positions = (edges[1:] + edges[:-1]) / 2
        self.lengths = np.diff(edges)
        self.element_mass = np.diff(blade.mass_integral(edges))
        self.chord = None if blade.chord is None else blade.interpolate("chord", self.positions)
        self.rotor_speed = blade.rotor_speed
        self.lift_slope = blade.lift_slope
        self.air_density = blade.air_density
        self.root = blade.root
        self.frequency_unit = blade.frequency_unit
        self.joint_positions = edges[:-1].copy()
        x = self.positions
        spacing = np.diff(np.concatenate([[edges[0]], x]))  # x_1 - x_root, x_{n+1} - x_n
        stiffness = blade.interpolate("flap_stiffness", self.joint_positions) / spacing
        if blade.root == "hinged":
            stiffness[0] = 0.0
        self.joint_stiffness = stiffness
        first_moment = self.element_mass * x
        outboard = np.cumsum(first_moment[::-1])[::-1]  # sum_{p >= n} m_p x_p
        self.tension = blade.rotor_speed**2 * outboard
        self.tension_moment = check_option("tension_moment", tension_moment, TensionMoment)
        # geometric stiffness per Omega^2 (eq. 4.1.6)
        if tension_moment == "report":  # as printed: T_n theta_n l_n
            self.centrifugal_stiffness = self.lengths * outboard
        else:  # l_n (sum_{p > n} m_p x_p + m_n x_n / 2), force at the mass point
            self.centrifugal_stiffness = self.lengths * (outboard - first_moment / 2)

    @property
    def elements(self) -> int:
        """Number m of rigid elements."""
        return self.positions.size

    def __repr__(self) -> str:
        return (
            f"ElementModel({self.blade.name!r}, elements={self.elements}, root={self.root!r}, "
            f"rotor_speed={self.rotor_speed!r})"
        )

    # ----------------------------------------------------------- banded factors
    def slope_stiffness_banded(self, rotor_speed: np.ndarray | float | None = None) -> np.ndarray:
        """K_theta in LAPACK upper banded form, for ``solveh_banded``.

        ``K_theta = D^T diag(K) D + Omega^2 diag(centrifugal_stiffness)`` maps element
        slopes to generalised forces (eqs. 4.1.6-4.1.8 by virtual work).

        Parameters
        ----------
        rotor_speed : float or array_like, optional
            Omega (default: the model's). An array adds leading axes (fan diagrams).

        Returns
        -------
        ndarray, shape (..., 2, m)
            Row 0: superdiagonal (first entry unused), row 1: diagonal.
        """
        omega = self.rotor_speed if rotor_speed is None else np.asarray(rotor_speed, float)
        k = self.joint_stiffness
        m = self.elements
        diag = k + np.concatenate([k[1:], [0.0]])
        omega = np.asarray(omega, dtype=float)
        ab = np.zeros((*omega.shape, 2, m))
        ab[..., 0, 1:] = -k[1:]
        ab[..., 1, :] = diag + omega[..., None] ** 2 * self.centrifugal_stiffness
        return ab

    def slope_stiffness(self, rotor_speed: np.ndarray | float | None = None) -> np.ndarray:
        """K_theta as dense matrices (see :meth:`slope_stiffness_banded`).

        Parameters
        ----------
        rotor_speed : float or array_like, optional
            Omega (default: the model's); an array adds leading axes.

        Returns
        -------
        ndarray, shape (..., m, m)
        """
        ab = self.slope_stiffness_banded(rotor_speed)
        m = self.elements
        out = np.zeros((*ab.shape[:-2], m, m))
        i = np.arange(m)
        out[..., i, i] = ab[..., 1, :]
        out[..., i[:-1], i[1:]] = ab[..., 0, 1:]
        out[..., i[1:], i[:-1]] = ab[..., 0, 1:]
        return out

    def slopes_to_deflections(self, theta: np.ndarray) -> np.ndarray:
        """Deflections from element slopes, y = L theta (eq. 4.1.9), by a cumulative sum.

        Parameters
        ----------
        theta : array_like, shape (m,) or (m, k)
            Element slopes (k cases in columns).

        Returns
        -------
        ndarray, shape like ``theta``
        """
        t = np.asarray(theta)
        vec = t.ndim == 1
        t = t[:, None] if vec else t
        l = self.lengths[:, None]
        y = np.cumsum(l * t, axis=-2) - (l / 2) * t
        return y[:, 0] if vec else y

    def generalized_forces(self, forces: np.ndarray) -> np.ndarray:
        """L^T F: the moment of the loads about each element's inboard end (eq. 4.1.6 RHS).

        ``(L^T F)_n = l_n S_{n+1} + F_n l_n / 2`` with the shear S_{n+1} of eq. 4.1.5.

        Parameters
        ----------
        forces : array_like, shape (m,) or (m, k)
            Forces at the element midpoints.

        Returns
        -------
        ndarray, shape like ``forces``
        """
        f = np.asarray(forces, dtype=float)
        vec = f.ndim == 1
        f = f[:, None] if vec else f
        shear = np.cumsum(f[::-1], axis=0)[::-1]  # sum_{j >= n} F_j
        out = self.lengths[:, None] * (shear - f / 2)
        return out[:, 0] if vec else out

    def deflections_to_slopes(self, y: np.ndarray) -> np.ndarray:
        """Element slopes from deflections, theta = B^{-1} (I - Z) y (eq. 4.1.9 inverted).

        Parameters
        ----------
        y : array_like, shape (m,) or (m, k)
            Midpoint deflections.

        Returns
        -------
        ndarray, shape like ``y``
        """
        y = np.asarray(y, dtype=float)
        dy = np.diff(y, axis=0, prepend=np.zeros((1, *y.shape[1:])))
        ab = np.zeros((2, self.elements))
        ab[0] = self.lengths / 2
        ab[1, :-1] = self.lengths[:-1] / 2
        return sla.solve_banded((1, 0), ab, dy)

    # ------------------------------------------------------------------ matrices
    @cached_property
    def mass(self) -> np.ndarray:
        """Diagonal mass matrix diag(m_n) (Section 4.2)."""
        return np.diag(self.element_mass)

    @cached_property
    def damping_coefficients(self) -> np.ndarray:
        """c_n = a c_n rho Omega x_n l_n / 2 (eq. 4.1.1 lumped); zeros without a chord."""
        if self.chord is None:
            return np.zeros(self.elements)
        return (
            self.lift_slope * self.chord * self.air_density * self.rotor_speed
            * self.positions * self.lengths / 2
        )

    @cached_property
    def damping(self) -> np.ndarray:
        """Diagonal aerodynamic damping matrix (eq. 4.1.1), quasi-static, hover."""
        return np.diag(self.damping_coefficients)

    @cached_property
    def lift_per_angle_of_attack(self) -> np.ndarray:
        """Force on element n per unit angle of attack, a c rho (Omega x_n)^2 l_n / 2 (eq. 4.1.1).

        Raises
        ------
        InputError
            If the blade has no chord (aerodynamics asked for without it).
        """
        if self.chord is None:
            raise InputError(
                f"chord=None: blade {self.blade.name!r} has no chord table, which the "
                "aerodynamic loads (eq. 4.1.1) need; give chord= to the blade"
            )
        return (
            self.lift_slope * self.chord * self.air_density
            * (self.rotor_speed * self.positions) ** 2 * self.lengths / 2
        )

    @cached_property
    def influence(self) -> np.ndarray:
        """Influence coefficients W (eq. 4.1.10): y = W F, column k from a unit load at x_k.

        Formed as ``L K_theta^{-1} L^T`` (one tridiagonal Cholesky solve with m
        right-hand sides and cumulative sums), i.e. exactly the report's unit-load
        computation of eqs. 4.1.6, 4.1.8, 4.1.9, vectorised over the loads.
        """
        loads = self.generalized_forces(np.eye(self.elements))
        w = self.slopes_to_deflections(self._solve_slopes(loads))
        return (w + w.T) / 2

    @cached_property
    @one_blas_thread()
    def stiffness(self) -> np.ndarray:
        """Stiffness matrix k = W^{-1} (eq. 4.1.10), assembled without inverting W.

        ``k = P^T K_theta P`` with P = L^{-1} = B^{-1}(I - Z) (deflections -> slopes) and
        the tridiagonal K_theta = D^T diag(K) D + diag(g): elastic (joint springs) plus
        centrifugal stiffness. P is dense (eq. 4.1.9 puts deflections at midpoints, so
        slopes depend on all inboard deflections), but every factor is exact and
        well conditioned; the result equals inv(influence) to round-off.
        """
        p = self.slope_matrix
        kp = _banded_matmul(self.slope_stiffness_banded(), p)
        k = p.T @ kp
        return (k + k.T) / 2

    @cached_property
    def slope_matrix(self) -> np.ndarray:
        """P = L^{-1}: element slopes theta from midpoint deflections y (eq. 4.1.9)."""
        return self.deflections_to_slopes(np.eye(self.elements))

    @cached_property
    def moment_matrix(self) -> np.ndarray:
        """Bending moments at the joints from the deflections, ``M = moment_matrix @ y``.

        M_j = K_j (theta_j - theta_{j-1}) (eq. 4.1.8), positive when the blade bends
        concave up (M = EI y''), rows for ``joint_positions`` (the root row is zero
        for a hinged blade). This is the moment part of the report's
        stress-deflection matrix [S] (eq. 4.4.20).
        """
        p = self.slope_matrix
        dp = np.diff(p, axis=0, prepend=np.zeros((1, self.elements)))
        return self.joint_stiffness[:, None] * dp

    @cached_property
    def stress_matrix(self) -> np.ndarray | None:
        """Bending stress at the joints from the deflections (eq. 4.4.20), or None.

        sigma_j = M_j / Z_j with the section modulus Z interpolated at the joints.
        """
        if self.blade.section_modulus is None:
            return None
        z = self.blade.interpolate("section_modulus", self.joint_positions)
        return self.moment_matrix / z[:, None]

    # -------------------------------------------------------------------- solves
    def _solve_slopes(self, rhs: np.ndarray) -> np.ndarray:
        return sla.solveh_banded(self.slope_stiffness_banded(), rhs)

    def static_deflection(self, forces: np.ndarray) -> np.ndarray:
        """Deflections y = W F under loads F at the element midpoints (eq. 4.1.10).

        Solved through the slopes (K_theta theta = L^T F, y = L theta), without
        forming W; the centrifugal stiffening at ``rotor_speed`` is included.

        Parameters
        ----------
        forces : array_like, shape (m,) or (m, k)
            Force on each element [N] (k load cases in columns).

        Returns
        -------
        ndarray, shape like ``forces``
        """
        f = np.asarray(forces, dtype=float)
        if f.shape[:1] != (self.elements,):
            raise InputError(
                f"forces has shape {f.shape}; it must have {self.elements} rows (one per element)"
            )
        return self.slopes_to_deflections(self._solve_slopes(self.generalized_forces(f)))

    # --------------------------------------------------------------------- modes
    def flexibility_factor(self) -> np.ndarray:
        """G = M^{1/2} L R^{-1} with K_theta = R^T R (banded Cholesky): G G^T = M^{1/2} W M^{1/2}.

        The square root of the mass-weighted influence matrix, formed by one
        bidiagonal solve with m right-hand sides (O(m^2)). Its singular values are
        1 / omega_n and its left singular vectors the mass-weighted mode shapes.

        Returns
        -------
        ndarray, shape (m, m)
        """
        chol = sla.cholesky_banded(self.slope_stiffness_banded(), lower=False)
        # R^T is lower bidiagonal: diagonal chol[1], subdiagonal chol[0, 1:]
        ab = np.zeros_like(chol)
        ab[0] = chol[1]
        ab[1, :-1] = chol[0, 1:]
        lower_t = self.slopes_to_deflections(np.eye(self.elements)).T  # L^T
        h = sla.solve_banded((1, 0), ab, lower_t * np.sqrt(self.element_mass)[None, :])
        return h.T

    def normal_modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Real normal modes of the undamped blade (Section 4.3).

        k a = omega^2 m a is solved as the singular value decomposition of the
        flexibility factor G = M^{1/2} L R^{-1} (:meth:`flexibility_factor`):
        singular values 1/omega_n, left vectors M^{1/2} a_n. Singular values carry
        absolute errors ~ eps * 1/omega_1, so omega_n has relative accuracy
        ~ eps * omega_n / omega_1: machine precision for the low modes at any m,
        where ``eigh(k, m)`` loses digits like eps * cond(k), cond(k) ~ m^6 for this
        model (benchmarks/bench_blade.py compares them), and never a negative
        eigenvalue for the high (discretisation-artefact) modes.

        Returns
        -------
        omega : ndarray, shape (m,)
            Natural frequencies, ascending [rad/s or the blade's nondimensional unit].
        shapes : ndarray, shape (m, m)
            Mode shapes in columns, mass-normalised (shapes.T @ mass @ shapes = I),
            signed so that the outermost element's deflection is positive.
        """
        omega, shapes = self._real_modes
        return omega.copy(), shapes.copy()

    @cached_property
    @one_blas_thread()
    def _real_modes(self) -> tuple[np.ndarray, np.ndarray]:
        return modes_from_factor(self.flexibility_factor(), self.element_mass, np.zeros(()))

    def natural_frequencies(self) -> np.ndarray:
        """Natural frequencies of the undamped blade (see :meth:`normal_modes`).

        Returns
        -------
        ndarray, shape (m,)
            Ascending, in rad/s (or the blade's nondimensional unit).
        """
        return self._real_modes[0].copy()

    def complex_modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Complex modes of the damped blade, first-order form of Section 4.4.

        ``A z' + B z = [f, 0]`` with ``A = [[c, m], [m, 0]]``, ``B = [[k, 0], [0, -m]]``,
        ``z = [y, y']``. The eigenproblem (lambda A + B) z = 0 is solved (LAPACK geev,
        instead of the report's Leverrier-Faddeev polynomial, Appendix C) in its
        inverse, mass-normalised form mu^2 I + mu W~ c~ + W~ = 0, mu = 1/lambda,
        W~ = M^{1/2} W M^{1/2}, c~ = M^{-1/2} c M^{-1/2}, scaled by the first natural
        frequency, which keeps the low modes accurate for large m.

        Returns
        -------
        eigenvalues : ndarray, shape (2m,), complex
            lambda_v, sorted by modulus; a complex pair has +Im first.
        eigenvectors : ndarray, shape (2m, 2m), complex
            z_v = [y_v, lambda_v y_v] in columns, normalised so that z_v^T A z_v = 1
            (plain transpose), so the response is z = sum_v z_v z_v^T [f, 0] / (i w - lambda_v).

        Notes
        -----
        Relative accuracy is ~ eps (|lambda_v| / omega_1)^2: round-off for the low modes,
        ~1e-3 for the highest (artefact) modes at m = 400.
        """
        lam, z = self._complex_modes
        return lam.copy(), z.copy()

    @cached_property
    @one_blas_thread()
    def _complex_modes(self) -> tuple[np.ndarray, np.ndarray]:
        m = self.elements
        s = np.sqrt(self.element_mass)
        wt = s[:, None] * self.influence * s[None, :]
        w1 = float(self._real_modes[0][0])  # first natural frequency, the time scale
        ct = self.damping_coefficients / self.element_mass
        companion = np.zeros((2 * m, 2 * m))
        companion[:m, :m] = -w1 * wt * ct[None, :]
        companion[:m, m:] = -(w1**2) * wt
        companion[m:, :m] = np.eye(m)
        nu, vec = sla.eig(companion)
        lam = w1 / nu
        y = vec[m:, :] / s[:, None]
        order = np.lexsort((-lam.imag, np.round(np.abs(lam) / w1, 10)))
        lam, y = lam[order], y[:, order]
        z = np.concatenate([y, lam[None, :] * y], axis=0)
        a = np.einsum("iv,i,iv->v", y, self.damping_coefficients, y) + 2 * lam * np.einsum(
            "iv,i,iv->v", y, self.element_mass, y
        )
        return lam, z / np.sqrt(a)[None, :]


def _banded_matmul(ab: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Symmetric tridiagonal (upper banded form ``ab``) times a dense matrix ``x``."""
    diag, off = ab[1], ab[0, 1:]
    out = diag[:, None] * x
    out[:-1] += off[:, None] * x[1:]
    out[1:] += off[:, None] * x[:-1]
    return out


def modes_from_factor(
    factor: np.ndarray, element_mass: np.ndarray, shift: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and mass-normalised shapes from stacked flexibility factors.

    ``factor`` (..., m, m) is G with G G^T = M^{1/2} (k + shift m)^{-1} M^{1/2}; its
    singular values are 1/sqrt(omega^2 + shift). Batched over leading axes (numpy svd).
    """
    u, sv, _ = np.linalg.svd(factor)
    if np.any(sv <= 0):
        raise ConvergenceError(
            f"flexibility factor is singular (m = {element_mass.size}): no static stiffness"
        )
    omega2 = 1.0 / sv**2 - np.asarray(shift)[..., None]
    shapes = u / np.sqrt(element_mass)[:, None]
    sign = np.where(shapes[..., -1:, :] < 0, -1.0, 1.0)
    return np.sqrt(np.clip(omega2, 0.0, None)), shapes * sign
