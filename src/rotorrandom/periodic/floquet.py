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

import hashlib
import math
from collections import OrderedDict
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from rotorrandom.errors import ConvergenceError, UnstableSystemError
from rotorrandom.periodic.cache import memo
from rotorrandom.periodic.floquet_factor import branch_from_mean
from rotorrandom.periodic.hill import hill_exponents, sparse_hill_matrix
from rotorrandom.periodic.propagation import (
    default_substeps_per_rev,
    interval_maps,
    reduce_products,
)
from rotorrandom.periodic.system import PeriodicSystem, as_periodic_system
from rotorrandom.quantities import check_integer
from rotorrandom.threads import one_blas_thread

__all__ = [
    "characteristic_exponents",
    "floquet_multipliers",
    "is_stable",
    "monodromy",
    "require_confirmed_stable",
    "require_stable",
    "require_stable_multipliers",
    "stability",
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


#: Largest difference [per rev] between the monodromy's and the Hill matrix's largest
#: real part of a characteristic exponent that counts as agreement. Both are far more
#: accurate (Magnus maps to 1e-9 before extrapolation; Hill eigenvalues near the centre
#: converge exponentially, and the coefficient truncation of a system from functions,
#: 1e-9 in sup norm, moves an exponent by about 1e-9 |A|, 2e-6 for the 20-element blade);
#: a wrong Hill selection or a failed integration differs by O(0.1-1).
AGREEMENT_TOL = 1e-5
#: Hill matrices up to this size are decomposed in full (every exponent compared);
#: larger ones by shift-invert Arnoldi at the monodromy's dominant exponent.
_FULL_HILL_SIZE = 600
#: First Hill truncation of the shift-invert route (doubled until converged).
_SHIFT_INVERT_HARMONICS = 8
#: Largest Hill truncation the stability check doubles to.
_MAX_HILL_HARMONICS = 256


class Stability(NamedTuple):
    """The stability decision from two independent quantities.

    Parameters
    ----------
    stable : bool
        Both routes' largest real part below ``log(1 - STABILITY_MARGIN) / (2 pi)``.
    multiplier : complex
        The monodromy's multiplier of largest modulus.
    monodromy_rate : float
        ``log|multiplier| / (2 pi)`` [per rev]: time-domain route.
    hill_rate : float
        The Hill matrix's matching largest real part [per rev]: harmonic-balance route.
    hill_harmonics : int
        The Hill truncation N.
    hill_route : str
        ``"full"`` (all exponents, :func:`~rotorrandom.periodic.hill_exponents`) or
        ``"shift-invert"`` (the eigenvalue nearest the monodromy's dominant exponent).
    """

    stable: bool
    multiplier: complex
    monodromy_rate: float
    hill_rate: float
    hill_harmonics: int
    hill_route: str


def stability(system: Any, multipliers: Any = None, exponents: Any = None) -> Stability:
    """Stability from the monodromy's multipliers and the Hill matrix's exponents, checked.

    The two are independent: the multipliers come from the Magnus step maps over
    one period (time domain), the exponents from the eigenvalues of the truncated
    Hill matrix (harmonic balance, :func:`~rotorrandom.periodic.hill_exponents`,
    which keeps one representative per class mod i). Their largest real parts
    must agree to :data:`AGREEMENT_TOL` (plus, for a system made from functions,
    ``n max|a_k|`` times its series' dropped tail: the two routes see the functions
    and their truncated series); the system is stable when both are below
    ``log(1 - STABILITY_MARGIN) / (2 pi)`` (so a marginal system is never declared
    stable by rounding, and neither route alone decides).

    Large Hill matrices are not decomposed: the Hill eigenvalue nearest the
    monodromy's dominant exponent is found by shift-invert Arnoldi from a small
    truncation N (:func:`_start_harmonics`), accepted when it agrees with its value
    at ``N - N / 4`` (convergence in N) and with the monodromy, the exponent
    taken on the branch of its periodic mode (a mode at 100/rev has its
    harmonic-0-centred Hill copy near Im = 100, not at the principal value).

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system.
    multipliers : array_like, optional
        The monodromy's eigenvalues if already at hand (e.g. from the Floquet
        factorisation), else computed from :func:`monodromy`.
    exponents : array_like, optional
        With ``multipliers``: the exponents on the branches of their periodic
        modes (:class:`~rotorrandom.periodic.floquet_factor.FloquetFactors`).

    Returns
    -------
    Stability

    Raises
    ------
    ConvergenceError
        If the two routes disagree by more than :data:`AGREEMENT_TOL`.
    """
    system = as_periodic_system(system)
    if multipliers is None:
        mult, vec = np.linalg.eig(monodromy(system))
        mult = mult.astype(complex)
        with np.errstate(divide="ignore"):
            exps = np.log(mult) / (2 * np.pi)
        finite = np.isfinite(exps)
        exps[finite] = exps[finite] + 1j * branch_from_mean(
            system, vec.astype(complex)[:, finite], exps[finite]
        )
    else:
        mult = np.asarray(multipliers, dtype=complex).reshape(-1)
        with np.errstate(divide="ignore"):
            exps = (np.log(mult) / (2 * np.pi) if exponents is None
                    else np.asarray(exponents, dtype=complex).reshape(-1))
    top = int(np.argmax(np.abs(mult)))
    worst = complex(mult[top])
    with np.errstate(divide="ignore"):
        rate_m = float(np.log(abs(worst)) / (2 * np.pi))
    dominant = complex(exps[top]) if worst != 0 else complex(-np.inf)
    # a system made from functions: the monodromy integrates the functions, the Hill
    # matrix their truncated series, which differ by the dropped tail (sup norm,
    # relative to the largest coefficient); an exponent moves by at most about
    # n max|a_k| tail (a well-conditioned eigenvalue perturbed by |dA| <= n max|dA_ij|)
    truncation = getattr(system, "truncation", None)
    allowed = AGREEMENT_TOL + (
        0.0 if truncation is None
        else truncation.tail * float(np.abs(system.a).max()) * system.n_states
    )
    # the Hill truncation doubles until it resolves n exponents and agrees (its
    # eigenvalues converge exponentially in N for smooth coefficients); the
    # shift-invert route starts small and shows its own convergence: the value at N
    # and at the smaller truncation N - N / 4 must agree to the same tolerance
    N, full = _start_harmonics(system)
    route_at = None if full else False  # by size, or shift-invert throughout
    while True:
        try:
            rate_h, route = _hill_rate(system, dominant, N, route_at)
            if route == "shift-invert" and np.isfinite(rate_h) and np.isfinite(rate_m):
                coarse, _ = _hill_rate(system, dominant, N - N // 4, route_at)
                if not abs(coarse - rate_h) <= allowed:
                    rate_h = np.nan  # not converged in N
        except ConvergenceError:
            rate_h, route = np.nan, "unresolved"
        agree = np.isfinite(rate_h) and (
            not np.isfinite(rate_m) or abs(rate_m - rate_h) <= allowed
        )
        if agree or system.harmonics == 0 or N >= _MAX_HILL_HARMONICS:
            break
        N *= 2
    if not agree:
        raise ConvergenceError(
            f"stability: the monodromy gives a largest exponent real part of {rate_m:.9g} "
            f"per rev (multiplier {worst:.6g}) and the Hill matrix (N = {N}, {route}) "
            f"{rate_h:.9g}; they differ by more than {allowed:.3g} (or the Hill value "
            "did not converge in N), so neither decides. The coefficients may be too "
            "rough for the Hill truncation, or the step maps did not converge"
        )
    threshold = math.log1p(-STABILITY_MARGIN) / (2 * np.pi)
    stable = bool(max(rate_m, rate_h) < threshold)
    return Stability(stable, worst, rate_m, float(rate_h), N, route)


def _start_harmonics(system: Any) -> tuple[int, bool]:
    """The first Hill truncation N, and whether the Hill matrix is decomposed in full.

    A Hill matrix of at most :data:`_FULL_HILL_SIZE` rows at ``N = max(K, 8)`` is
    decomposed in full there (every exponent must be resolved); a larger one goes
    by shift-invert from ``N =`` :data:`_SHIFT_INVERT_HARMONICS`, doubled while
    its value has not converged or disagrees with the monodromy (the blade at 40
    elements, mu = 0.3, K = 18: the dominant exponent agrees to 2e-9 per rev at
    N = 6 and 1e-13 at N = 12, against the tolerance 1e-5). Coefficients whose
    harmonics do not decay cost one or two more doublings than a start at ``max(K,
    8)`` would (a random 40-state system with K = 10 at full amplitude: N = 32).
    """
    n, K = system.n_states, system.harmonics
    N = max(K, 8)
    if (2 * N + 1) * n <= _FULL_HILL_SIZE:
        return N, True
    return _SHIFT_INVERT_HARMONICS, False


def _hill_rate(system: Any, dominant: complex, N: int, full: bool | None = None
               ) -> tuple[float, str]:
    """Largest real part from the Hill matrix: all exponents, or the one at ``dominant``.

    Shift-invert route: a state matrix that is block upper triangular (a series
    connection, e.g. the blade driven by its gust filter: ``[[A_1, B_1 C_2], [0,
    A_2]]``) has a Hill matrix that is block triangular after a permutation, so its
    eigenvalues are the union of the diagonal blocks' Hill eigenvalues and the one
    nearest the centre is the nearest of each block's nearest
    (:func:`_nearest_hill_eigenvalue`, shared between systems with the same block).
    """
    n, K = system.n_states, system.harmonics
    if K == 0:  # constant: the eigenvalues of A themselves
        return float(np.linalg.eigvals(system.a[0].real).real.max()), "full"
    if full is None:
        full = (2 * N + 1) * n <= _FULL_HILL_SIZE
    if full:
        return float(hill_exponents(system, N).real.max()), "full"
    if not np.isfinite(dominant.real):
        return -np.inf, "shift-invert"
    centre = dominant  # on its mode's branch: the Hill copy centred on harmonic 0
    nearest = [_nearest_hill_eigenvalue(system.a[:, lo:hi, lo:hi], centre, N)
               for lo, hi in _diagonal_blocks(system.a)]
    best = min(nearest, key=lambda value: abs(value - centre))
    return float(best.real), "shift-invert"


def _diagonal_blocks(a: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges of the diagonal blocks of a block upper-triangular a[k] (all k).

    Each block is cut at the smallest s with ``a[:, lo + s:, lo:lo + s] == 0``;
    a full matrix is one block.
    """
    pattern = np.any(a != 0, axis=0)
    n = pattern.shape[0]
    blocks, lo = [], 0
    while lo < n:
        hi = next((s for s in range(lo + 1, n) if not pattern[s:, lo:s].any()), n)
        blocks.append((lo, hi))
        lo = hi
    return blocks


#: Shift-invert results of :func:`_nearest_hill_eigenvalue`, keyed by the block's
#: coefficients and N (the blade alone and the blade in series with its gust filter
#: share their blade block): (centre, nearest, second nearest) per key.
_HILL_SHARED: OrderedDict = OrderedDict()
_HILL_SHARED_SIZE = 8
#: Centres this close (relative) reuse a shared result (the two systems' dominant
#: exponents, from two factorisations, differ by rounding).
_CENTRE_RTOL = 1e-9


def _nearest_hill_eigenvalue(a: np.ndarray, centre: complex, N: int) -> complex:
    """The eigenvalue of the Hill matrix (truncation N) of coefficients ``a`` nearest ``centre``."""
    n = a.shape[-1]
    K = a.shape[0] // 2
    if not np.any(np.delete(a, K, axis=0)):  # constant block: lambda_j + i k, |k| <= N
        lam = np.linalg.eigvals(a[K].real).astype(complex)
        shift = np.clip(np.round((centre - lam).imag), -N, N)
        values = lam + 1j * shift
        return complex(values[np.argmin(np.abs(values - centre))])
    key = (hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest(), a.shape, N)
    held = _HILL_SHARED.get(key)
    if held is not None:
        old_centre, first, second = held
        if (abs(centre - old_centre) <= _CENTRE_RTOL * max(1.0, abs(centre))
                and abs(first - centre) < abs(second - centre)):
            _HILL_SHARED.move_to_end(key)
            return first
    block = PeriodicSystem(a, np.zeros((a.shape[0], n, 1)), np.zeros((a.shape[0], 1, n)))
    hill = sparse_hill_matrix(block, N)
    if hill.shape[0] <= 50:  # small: all eigenvalues (ARPACK wants k < size - 1)
        values = np.linalg.eigvals(hill.toarray())
    else:
        import scipy.sparse.linalg

        values = scipy.sparse.linalg.eigs(hill, k=2, sigma=centre, return_eigenvectors=False)
    order = np.argsort(np.abs(values - centre))
    first = complex(values[order[0]])
    second = complex(values[order[1]]) if values.size > 1 else complex(np.inf)
    _HILL_SHARED[key] = (centre, first, second)
    while len(_HILL_SHARED) > _HILL_SHARED_SIZE:
        _HILL_SHARED.popitem(last=False)
    return first


def is_stable(system: Any) -> bool:
    """True if every Floquet multiplier has modulus < 1 (asymptotic stability).

    A modulus within ``STABILITY_MARGIN = 1e-10`` of 1 counts as unstable, so an
    undamped (marginally stable) system is never declared stable by rounding. The
    decision is :func:`stability`'s: the monodromy's multipliers and the Hill
    matrix's exponents must agree.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system (e.g. a ``FlappingEquation``).

    Returns
    -------
    bool
        Whether a stationary (periodic-covariance) response exists.
    """
    return stability(system).stable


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
    _require(stability(system))


def require_confirmed_stable(system: Any, multipliers: Any, exponents: Any = None) -> None:
    """Raise :class:`UnstableSystemError` unless :func:`stability` says stable.

    Parameters
    ----------
    system : PeriodicSystem
        The system.
    multipliers : array_like
        Its monodromy's eigenvalues.
    exponents : array_like, optional
        Their exponents on the branches of their periodic modes.

    Raises
    ------
    UnstableSystemError
        If either route's largest real part is at or above the margin.
    ConvergenceError
        If the two routes disagree.
    """
    require_stable_multipliers(multipliers)
    _require(stability(system, multipliers, exponents))


def _require(verdict: Stability) -> None:
    """Raise :class:`UnstableSystemError` unless the verdict is stable."""
    if not verdict.stable:
        raise UnstableSystemError(
            f"the periodic system is unstable or marginal: the Hill matrix (N = "
            f"{verdict.hill_harmonics}) gives an exponent real part of "
            f"{verdict.hill_rate:.6g} per rev, the monodromy {verdict.monodromy_rate:.6g}",
            multiplier=verdict.multiplier,
        )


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
