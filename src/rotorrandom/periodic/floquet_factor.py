"""The Floquet factorisation of the periodic system: the periodic core at n^3 cost.

For ``x' = A(t) x + B(t) u, y = C(t) x + D(t) u`` (period 2 pi) with monodromy
``Phi(2 pi, 0) = V diag(mu) V^-1``, the exponents ``lambda_j = log(mu_j) / (2 pi) +
i k_j`` and the *periodic* modal matrix

    Psi(t) = Phi(t, 0) V exp(-Lambda t),      Psi(t + 2 pi) = Psi(t),

turn the system into n decoupled first-order equations (Floquet 1883; the
Floquet-Lyapunov transformation of Bittanti & Colaneri 2009, *Periodic Systems*,
ch. 1.2): with ``x = Psi(t) z``

    z' = Lambda z + b~(t) u,    y = c~(t) z + D(t) u,
    b~ = Psi^-1 B,   c~ = C Psi   (periodic; Fourier coefficients by FFT on M azimuths).

Everything the package computes from the Hill matrix follows in closed form from
``lambda`` and the harmonics of ``b~`` and ``c~`` (Wereley 1991, *Analysis and
control of linear periodically time varying systems*, MIT thesis, ch. 3; Hwang
1997; Mollerstedt 2000, *Dynamic analysis of harmonics in electrical systems*,
Lund thesis, ch. 6):

- harmonic transfer functions ``G_n(nu) = sum_r c~_{n-r} diag(1 / (i (nu + r) -
  lambda)) b~_r + D_n``, so the side-band rows of the time-averaged PSD are
  ``T_k(w) = sum_r c~_{-r} diag(1 / (i (w + r) - lambda)) b~_{r-k} + D_{-k}``;
- for a constant input spectrum S0 (white noise; a rational gust enters as a
  shaping filter) the pole-residue form ``S_y(w) = E(w) + E(w)^H``,
  ``E(w) = sum_{r, j} conj(1 / (i (w + r) - lambda_j)) A_{r j}``, with residues
  from ``Z_{q, jl} = G_{q, jl} / (i q - conj(lambda_j) - lambda_l)``, at O(L n p)
  per frequency and output (partial fractions of the product of two resolvents);
- the periodic covariance under unit white noise, ``P(t) = Psi Z(t) Psi^H`` with
  ``Z_q = H_q / (i q - lambda_j - conj(lambda_l))``, ``H_q`` the harmonics of
  ``b~ b~^H`` (the Lyapunov equation ``Z' = Lambda Z + Z Lambda^H + b~ b~^H`` is
  diagonal in these coordinates).

The cost is one monodromy (the Magnus step maps of
:mod:`~rotorrandom.periodic.propagation`, M intervals), one n x n eigen-decomposition
and M n x n inversions, against eigen-decompositions of the (2N+1) n Hill matrix.

Branches. ``lambda_j`` is defined mod i; the branch only decides how compact the
Fourier series of ``Psi``'s column j is (every branch is exact). It is chosen
first by matching the monodromy's eigenvector to the nearest eigenvector of
``A_0`` (the time average of A), whose eigenvalue's imaginary part gives the
integer, so modes far above the sampling grid's resolution (the rigid-element
blade's top modes at 2000/rev) are centred; then the centroid of each column's
FFT moves it to harmonic 0. A column whose energy above M/4 is not negligible,
or an FFT of ``b~``/``c~`` whose outer quarter is not, doubles M.

Validity. The periodic modes are propagated forward from t = 0, so the multipliers
must lie within :data:`SPREAD_LIMIT` of each other in modulus (strongly damped
modes beside lightly damped ones are the Hill route's, or a periodic Schur form's,
Varga 2005); the factorisation needs a diagonalisable monodromy: the eigenvector
matrix's condition number ``cond(V)`` is reported, and above
:data:`COND_LIMIT` (nearly defective: repeated multipliers with one eigenvector,
e.g. a multiplier exactly on a Jordan block) :class:`FloquetFactorisationError` is
raised so callers fall back to the Hill route. Repeated multipliers with a full set
of eigenvectors (identical decoupled blades) are fine.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from typing import Any, NamedTuple

import numpy as np
import scipy.fft

from rotorrandom.errors import ConvergenceError
from rotorrandom.periodic.cache import memo
from rotorrandom.periodic.decoupling import (
    DecouplingError,
    centred_periodic_modes,
    decoupled_factors,
)
from rotorrandom.periodic.propagation import default_substeps_per_rev, interval_maps
from rotorrandom.periodic.system import as_periodic_system
from rotorrandom.threads import one_blas_thread

__all__ = [
    "COND_LIMIT",
    "MODAL_TOL",
    "SPREAD_LIMIT",
    "FloquetFactorisationError",
    "FloquetFactors",
    "branch_from_mean",
    "floquet_factors",
    "floquet_step_maps",
    "modal_coefficients",
    "side_band_rows",
    "transfer_functions",
    "white_noise_psd",
]

#: Largest eigenvector condition number of the monodromy for the factorisation; beyond
#: it rounding errors of ``V^-1`` (about cond(V) eps) exceed 1e-8 of the result.
COND_LIMIT = 1e7
#: Smallest ratio of the smallest to the largest multiplier modulus. The periodic modes
#: are propagated forward from t = 0, so the rounding of mode j grows like
#: ``|mu_max / mu_j|``; beyond 1e6 (and for eigenvalues of Phi near its rounding
#: level) the factorisation is left to the Hill route. The rotor blade's multipliers
#: lie within a factor 3-10 of each other (aerodynamic damping of every mode).
SPREAD_LIMIT = 1e-6
#: Relative energy of a periodic mode's FFT above M/4 that counts as resolved (an
#: amplitude of 1e-10: the rounding floor of the forward propagation at the spread limit
#: is about 1e-16 * 1e6).
_MODE_TAIL = 1e-20
#: Relative size of the outer quarter of the b~ / c~ FFT that counts as resolved, and
#: the largest accepted when it is the step maps' noise (no smaller on a grid of half
#: the azimuths: a series still decaying would be 10x larger there).
_CLEAN_TAIL = 1e-13
_COEFF_TAIL = 1e-10
#: Smallest noise floor of the FFT of Psi^-1 B and C Psi (relative to the largest
#: coefficient). The floor used is twice the largest coefficient of the FFT's outer
#: quarter, where a resolved series has only noise left: the step maps' own error
#: (1e-9 before Richardson extrapolation) leaves 1e-15 (small smooth systems) to 2e-11
#: (the 8-element blade's stress outputs at mu = 0.3, at single harmonics). Below the
#: floor coefficients are dropped before the tail is summed, so that noise over
#: hundreds of harmonics does not add up to a tail.
_COEFF_FLOOR = 1e-14
#: Default dropped tail of the modal series b~, c~ (relative to their largest
#: coefficient, the sum of the dropped harmonics' magnitudes above the noise floor: a
#: bound); results agree with the Hill route to 1e-13 to 1e-11 (tests).
MODAL_TOL = 1e-11
#: Magnus sub-steps per revolution above which the monodromy is left to the slow-fast
#: decoupling (:mod:`~rotorrandom.periodic.decoupling`): a system whose highest mode is
#: above about 300/rev (the rigid-element blade from about 10 elements).
STIFF_SUBSTEPS = 2048
#: Largest number of azimuth samples M of the factorisation.
MAX_SAMPLES = 4096
#: Bytes of complex work arrays per batch of frequencies.
_CHUNK_BYTES = 32e6
#: Factorisations kept by state matrix (A's coefficients and, for a system made from
#: functions, those functions), most recent last.
_SHARED: OrderedDict = OrderedDict()
_SHARED_SIZE = 8


class FloquetFactorisationError(ConvergenceError):
    """The Floquet factorisation cannot be formed to the accuracy needed.

    Raised for a nearly defective monodromy (``cond(V) > COND_LIMIT``) or periodic
    modes not resolved by :data:`MAX_SAMPLES` azimuths; callers that have a Hill
    route fall back to it.
    """


class FloquetFactors(NamedTuple):
    """The Floquet factorisation ``x = Psi(t) z``, ``z' = Lambda z`` sampled over one period.

    Parameters
    ----------
    exponents : ndarray (n,), complex
        ``lambda_j`` with the branch that centres column j of Psi on harmonic 0.
    multipliers : ndarray (n,), complex
        Eigenvalues ``mu_j = exp(2 pi lambda_j)`` of the monodromy.
    psi : ndarray (M, n, n), complex
        ``Psi(t_k)`` at ``t_k = 2 pi k / M`` (its inverse: :attr:`psi_inv`).
    samples : int
        M.
    condition : float
        ``cond(V)`` of the monodromy's eigenvectors.
    residual : float
        ``max |Phi V - V diag(mu)| / (|Phi| |V|)`` of the eigen-decomposition.
    substeps : int
        Magnus sub-steps per revolution of the step maps.
    """

    exponents: np.ndarray
    multipliers: np.ndarray
    psi: np.ndarray
    samples: int
    condition: float
    residual: float
    substeps: int

    @property
    def psi_inv(self) -> np.ndarray:
        """``Psi(t_k)^-1`` (M, n, n), formed on each access (the package itself solves
        with Psi where it needs ``Psi^-1 B``: one LU per azimuth, a third of the
        inverse's cost)."""
        return np.linalg.inv(self.psi)


def _start_samples(system: Any) -> int:
    return max(128, 1 << (16 * (system.harmonics + 1) - 1).bit_length())


@one_blas_thread()
def floquet_factors(system: Any, samples: int | None = None) -> FloquetFactors:
    """The Floquet factorisation of ``system`` on M azimuths (cached per system and M).

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system.
    samples : int, optional
        Azimuth samples M per revolution (a power of two); default from the
        system's harmonics (at least 64), doubled by :func:`modal_coefficients`
        when its series are not resolved.

    Returns
    -------
    FloquetFactors

    Raises
    ------
    FloquetFactorisationError
        Nearly defective monodromy, or periodic modes not resolved at
        :data:`MAX_SAMPLES`.
    """
    system = as_periodic_system(system)
    M = _start_samples(system) if samples is None else int(samples)
    # the factors depend on A alone: systems that share it (a system and its
    # rate-augmented or re-labelled copies) share them
    key = (hashlib.sha256(system.a.tobytes()).hexdigest(), system.a.shape,
           system._functions, M)
    if key in _SHARED:
        _SHARED.move_to_end(key)
        return _SHARED[key]
    factors = memo(system, ("floquet-factors", M), lambda: _factorise(system, M))
    _SHARED[key] = factors
    while len(_SHARED) > _SHARED_SIZE:
        _SHARED.popitem(last=False)
    return factors


def _factorise(system: Any, M: int) -> FloquetFactors:
    total = default_substeps_per_rev(system)
    if total > STIFF_SUBSTEPS and system._functions is None:
        try:
            return _decoupled(system, M)
        except DecouplingError:
            pass  # the Magnus monodromy below, at the cost of the highest mode
    return _magnus_factors(system, M, total)


def _decoupled(system: Any, M: int) -> FloquetFactors:
    """The factorisation by slow-fast decoupling (:mod:`~rotorrandom.periodic.decoupling`)."""
    d = decoupled_factors(system.a, M)
    psi0 = d.psi[0]
    condition = float(np.linalg.cond(psi0))
    if not np.isfinite(condition) or condition > COND_LIMIT:
        raise DecouplingError(f"eigenvector condition number {condition:.3g} > {COND_LIMIT:g}")
    return FloquetFactors(
        d.exponents, np.exp(2 * np.pi * d.exponents), d.psi, d.samples, condition,
        d.residual, d.substeps,
    )


def _magnus_factors(system: Any, M: int, total: int) -> FloquetFactors:
    """The factorisation from the Magnus monodromy (module docstring)."""
    n = system.n_states
    t = 2 * np.pi * np.arange(M) / M
    edges = np.append(t, 2 * np.pi)
    maps = interval_maps(system, edges[:-1], edges[1:], max(2, -(-total // M)), noise=False)
    # Phi(t_k, 0) by the running product of the interval transitions
    running = np.empty((M + 1, n, n))
    running[0] = np.eye(n)
    for k in range(M):
        running[k + 1] = maps.transition[k] @ running[k]
    phi = running[M]
    mult, vec = np.linalg.eig(phi)
    mult = mult.astype(complex)
    vec = vec.astype(complex)
    condition = float(np.linalg.cond(vec))
    if not np.isfinite(condition) or condition > COND_LIMIT or np.any(mult == 0):
        raise FloquetFactorisationError(
            f"the monodromy is nearly defective (eigenvector condition number "
            f"{condition:.3g} > {COND_LIMIT:g}); the Floquet factorisation is not accurate"
        )
    spread = float(np.abs(mult).min() / np.abs(mult).max())
    if spread < SPREAD_LIMIT:
        raise FloquetFactorisationError(
            f"the Floquet multipliers span {1 / spread:.3g} in modulus (> {1 / SPREAD_LIMIT:g}): "
            "the fast-decaying modes' eigenvectors are lost in the monodromy's rounding"
        )
    residual = float(
        np.abs(phi @ vec - vec * mult).max() / (np.abs(phi).max() * np.abs(vec).max())
    )
    exponents = np.log(mult) / (2 * np.pi)
    exponents = exponents + 1j * branch_from_mean(system, vec, exponents)
    q = np.fft.fftfreq(M, 1.0 / M)
    exponents, psi, energy = centred_periodic_modes(running[:M], vec, exponents)
    outer = np.abs(q) > M // 4
    tail = float((energy[outer].sum(axis=0) / energy.sum(axis=0)).max())
    if tail > _MODE_TAIL:
        if 2 * M > MAX_SAMPLES:
            raise FloquetFactorisationError(
                f"the periodic Floquet modes are not resolved by {M} azimuths (energy "
                f"{tail:.2g} above harmonic {M // 4})"
            )
        return _magnus_factors(system, 2 * M, total)
    return FloquetFactors(exponents, mult, psi, M, condition, residual, maps.substeps * M)


def branch_from_mean(system: Any, vec: np.ndarray, exponents: np.ndarray) -> np.ndarray:
    """Integer shifts of the principal exponents from the nearest eigenvector of A_0.

    Each monodromy eigenvector is expanded in the eigenvectors of the time-averaged
    matrix A_0; the eigenvalue alpha of its largest (normalised) component gives
    the shift ``round(Im alpha - Im lambda)``. Exact for a constant system; for a
    periodic one it centres the fast modes, and the FFT centroid corrects the rest.

    Parameters
    ----------
    system : PeriodicSystem
        The periodic system (its harmonic-0 coefficient ``A_0`` is used).
    vec : ndarray (n, n), complex
        Monodromy eigenvectors, one per column.
    exponents : ndarray (n,), complex
        Principal Floquet exponents ``log(multiplier) / (2 pi)``, imaginary part in
        (-1/2, 1/2].

    Returns
    -------
    ndarray (n,)
        The integer shift of each exponent (zeros where ``A_0`` is defective).
    """
    a0 = system.a[system.harmonics].real
    alpha, w = np.linalg.eig(a0)
    w = w / np.linalg.norm(w, axis=0)
    try:
        comp = np.abs(np.linalg.solve(w, vec / np.linalg.norm(vec, axis=0)))
    except np.linalg.LinAlgError:  # defective A_0: leave the principal branch
        return np.zeros(exponents.size)
    nearest = alpha[np.argmax(comp, axis=0)]
    return np.round(nearest.imag - exponents.imag)


class ModalCoefficients(NamedTuple):
    """Fourier coefficients of the modal input and output matrices, harmonics -L..L.

    Parameters
    ----------
    exponents : ndarray (n,), complex
        ``lambda_j``.
    b : ndarray (2L+1, n, m), complex
        ``b~_r``, index r + L.
    c : ndarray (2L+1, p, n), complex
        ``c~_r``.
    harmonics : int
        L.
    factors : FloquetFactors
        The factorisation they come from.
    """

    exponents: np.ndarray
    b: np.ndarray
    c: np.ndarray
    harmonics: int
    factors: FloquetFactors


def _truncation(spectra: list[np.ndarray], M: int, tol: float) -> tuple[int, float]:
    """Smallest L whose dropped harmonics are below ``tol`` of the largest, and the outer tail."""
    q = np.fft.fftfreq(M, 1.0 / M).astype(int)
    mag = np.zeros(M)
    for s in spectra:
        scale = max(float(np.abs(s).max()), 1e-300)
        mag = np.maximum(mag, np.abs(s).reshape(M, -1).max(axis=1) / scale)
    # the noise floor: twice the largest coefficient of the outer quarter, where a
    # resolved series has only the step maps' noise left (at least _COEFF_FLOOR)
    floor = max(_COEFF_FLOOR, 2.0 * float(mag[np.abs(q) > M // 4].max()))
    mag = np.where(mag > floor, mag, 0.0)
    per_q = np.zeros(M // 2 + 1)  # both signs of |q| summed
    np.add.at(per_q, np.abs(q), mag)
    outer = float(per_q[M // 4 + 1 :].max())
    # tail(L) = sum_{|q| > L} of the largest relative coefficient at each harmonic
    tail = np.concatenate([np.cumsum(per_q[::-1])[::-1][1:], [0.0]])
    within = np.flatnonzero(tail <= tol)
    return (int(within[0]) if within.size else M // 2), outer


@one_blas_thread()
def modal_coefficients(system: Any, tol: float = MODAL_TOL) -> ModalCoefficients:
    """Harmonics of ``b~ = Psi^-1 B`` and ``c~ = C Psi``, truncated where their tail is below tol.

    M is doubled (up to :data:`MAX_SAMPLES`) until the outer quarter of both FFTs
    is below 1e-13 of their largest coefficient (the aliasing of the kept
    harmonics is then below it too), or below :data:`_COEFF_TAIL` and no smaller
    than a tenth of the outer quarter on every other azimuth (a noise plateau of
    the step maps, not a series still decaying); L is the smallest truncation
    whose dropped harmonics above the noise floor sum to at most ``tol`` of the
    largest.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system.
    tol : float
        Relative dropped tail of the series.

    Returns
    -------
    ModalCoefficients
    """
    system = as_periodic_system(system)

    def compute() -> ModalCoefficients:
        factors = floquet_factors(system)
        while True:
            M = factors.samples
            t = 2 * np.pi * np.arange(M) / M
            _, b_t, c_t, _ = system.matrices(t)
            b_t = np.linalg.solve(factors.psi, b_t)  # Psi^-1 B: one LU per azimuth
            c_t = c_t @ factors.psi
            b_spec = np.fft.fft(b_t, axis=0) / M
            c_spec = np.fft.fft(c_t, axis=0) / M
            L, outer = _truncation([b_spec, c_spec], M, tol)
            # the same on every other azimuth: a series still decaying has its outer
            # quarter there (harmonics M/8..M/4) far above the full grid's; noise does not
            _, outer_half = _truncation(
                [np.fft.fft(b_t[::2], axis=0), np.fft.fft(c_t[::2], axis=0)], M // 2, tol
            )
            clean = outer <= _CLEAN_TAIL
            plateau = outer <= _COEFF_TAIL and outer >= 0.1 * outer_half
            if L <= M // 4 and (clean or plateau):
                break
            if 2 * M > MAX_SAMPLES:
                raise FloquetFactorisationError(
                    f"the modal input/output matrices are not resolved by {M} azimuths "
                    f"(outer quarter {outer:.2g} of the largest coefficient)"
                )
            factors = floquet_factors(system, 2 * M)
        ks = np.arange(-L, L + 1)
        return ModalCoefficients(factors.exponents, b_spec[ks % M], c_spec[ks % M], L, factors)

    return memo(system, ("modal-coefficients", tol), compute)


def _resolvent(omega: np.ndarray, exponents: np.ndarray, L: int) -> np.ndarray:
    """``1 / (i (w + r) - lambda_j)`` for r = -L..L: (n_omega, 2L+1, n)."""
    shifted = 1j * (omega[:, None] + np.arange(-L, L + 1)[None, :])
    return 1.0 / (shifted[:, :, None] - exponents[None, None, :])


@one_blas_thread()  # per-frequency products of tens of rows: see threads.py
def side_band_rows(
    system: Any, omega: np.ndarray, tol: float = MODAL_TOL, *, fft: bool = True
) -> tuple[np.ndarray, int]:
    """Side-band rows ``T[w, :, k, :] = G_{-k}(w + k)``, k = -2L..2L, by the factorisation.

    ``T_k(w) = sum_r c~_{-r} diag(1 / (i (w + r) - lambda)) b~_{r-k} + D_{-k}``: the
    same rows as the Hill route of :func:`~rotorrandom.periodic.harmonic_psd`,
    every side band the truncated series can reach (|k| <= 2L).

    The sum is a correlation over the harmonic index r of ``X_r = c~_{-r}
    diag(res_r(w))`` with ``b~_j``: ``T_k = sum_u X_{u+k} B_u`` (u = j + L, both
    sequences of length 2L + 1). With ``fft`` (the default) it is taken by the
    discrete Fourier transform of length P >= 4L + 1 (no wrap-around for
    |k| <= 2L; the correlation theorem, e.g. Oppenheim & Schafer, *Discrete-Time
    Signal Processing*, sec. 8.6.7): ``T = IDFT(DFT(X) . P IDFT(B))`` with the
    n-contraction done per Fourier index, O(p n m P + p n P log P) per frequency
    against O(p n m (2L + 1)(4L + 1)) for the dense product ``fft=False`` (the
    former route, kept as the reference). The FFT's rounding is relative to the
    largest terms of the sum: the two agree to 1e-12 of each frequency's largest
    entry (tests), not entry by entry in the far side bands.

    Parameters
    ----------
    system : PeriodicSystem
        The linear periodic system.
    omega : ndarray (n_omega,)
        Output frequencies [per rev].
    tol : float
        Dropped tail of the modal series (:func:`modal_coefficients`).
    fft : bool
        The correlation by FFT (default) or the dense product (reference).

    Returns
    -------
    rows : ndarray (n_omega, p, (4L+1) m), complex
    N : int
        The side-band truncation 2L.
    """
    modal = modal_coefficients(system, tol)
    L, n = modal.harmonics, system.n_states
    m, p = system.n_inputs, system.n_outputs
    S, N = 2 * L + 1, 2 * L
    c_rev = modal.c[::-1]  # index r + L holds c~_{-r}
    d_row = np.zeros((p, 2 * N + 1, m), dtype=complex)
    Kd = system.harmonics
    for k in range(-min(N, Kd), min(N, Kd) + 1):
        d_row[:, k + N, :] = system.d[-k + Kd]
    d_row = d_row.reshape(p, -1)
    rows = np.empty((omega.size, p, (2 * N + 1) * m), dtype=complex)
    if fft:
        size = scipy.fft.next_fast_len(4 * L + 1)
        b_hat = size * scipy.fft.ifft(modal.b, n=size, axis=0)  # (P, n, m)
        lags = np.arange(-N, N + 1) % size
        per = max(1, int(_CHUNK_BYTES // (16 * size * n * max(p, 1))))
        for lo in range(0, omega.size, per):
            sl = slice(lo, lo + per)
            res = _resolvent(omega[sl], modal.exponents, L)  # (F, S, n)
            x_hat = scipy.fft.fft(c_rev[None] * res[:, :, None, :], n=size, axis=1)
            t = scipy.fft.ifft(x_hat @ b_hat, axis=1)[:, lags]  # (F, 2N+1, p, m)
            rows[sl] = t.transpose(0, 2, 1, 3).reshape(t.shape[0], p, -1) + d_row
        return rows, N
    # block (r, k) of the stacked input matrix holds b~_{r-k}, r = -L..L, k = -N..N
    diff = np.subtract.outer(np.arange(-L, L + 1), np.arange(-N, N + 1))
    inside = np.abs(diff) <= L
    blocks = np.where(inside[:, :, None, None], modal.b[np.clip(diff, -L, L) + L], 0.0)
    b_big = blocks.transpose(0, 2, 1, 3).reshape(S * n, (2 * N + 1) * m)
    per = max(1, int(_CHUNK_BYTES // (16 * S * n * max(p, 1))))
    for lo in range(0, omega.size, per):
        sl = slice(lo, lo + per)
        res = _resolvent(omega[sl], modal.exponents, L)  # (F, S, n)
        left = c_rev[None] * res[:, :, None, :]  # (F, S, p, n)
        left = left.transpose(0, 2, 1, 3).reshape(res.shape[0], p, S * n)
        rows[sl] = left @ b_big + d_row
    return rows, N


def white_noise_psd(
    system: Any,
    s0: np.ndarray,
    omega: np.ndarray,
    tol: float = MODAL_TOL,
    *,
    diagonal: bool = False,
) -> np.ndarray:
    """Time-averaged output PSD under a constant input spectrum, pole-residue form.

    ``S_y(w) = sum_k T_k^* S0 T_k^T`` (the report's convention, as
    :func:`~rotorrandom.periodic.harmonic_psd`) for a strictly proper system
    (D = 0). With ``rho_{r j}(w) = 1 / (i (w + r) - lambda_j)``,
    ``G_q = sum_r conj(b~_r) S0 b~_{r+q}^T`` and the partial fractions
    ``conj(rho_{r j}) rho_{r+q, l} = (conj(rho_{r j}) + rho_{r+q, l}) /
    (i q - conj(lambda_j) - lambda_l)``,

        S_y(w) = E(w) + E(w)^H,
        E(w) = sum_{r, j} conj(rho_{r j}(w)) conj(c~_{-r})[:, j] e_{r j}^T,
        e_{r j} = sum_{q, l} Z_{q, j l} c~_{-r-q}[:, l],
        Z_{q, j l} = G_{q, j l} / (i q - conj(lambda_j) - lambda_l).

    Parameters
    ----------
    system : PeriodicSystem
        Strictly proper (``D = 0``).
    s0 : ndarray (m, m)
        The constant two-sided input spectrum (Hermitian; ``1 / (2 pi)`` for unit
        white noise).
    omega : ndarray (n_omega,)
        Frequencies [per rev].
    tol : float
        Dropped tail of the modal series.
    diagonal : bool
        Return only the output PSDs ``(n_omega, p)`` (real), at O(L n p) per
        frequency, instead of the CSD matrices ``(n_omega, p, p)``.

    Returns
    -------
    ndarray
        ``(n_omega, p, p)`` complex Hermitian, or ``(n_omega, p)`` real.
    """
    modal = modal_coefficients(system, tol)
    L, lam = modal.harmonics, modal.exponents
    n, p = system.n_states, system.n_outputs
    S = 2 * L + 1
    b, c = modal.b, modal.c  # (S, n, m), (S, p, n), index r + L
    z = _noise_poles(b, s0, lam, L)  # Z_q, q = -2L..2L
    e = _pole_weights(z, c, L)  # e_{r j}, r = -L..L
    c_conj = np.conj(c[::-1])  # index r + L: conj(c~_{-r}), (S, p, n)
    if diagonal:
        # residue of output a at pole (r, j): conj(c~_{-r})[a, j] e_{r j}[a]
        resid = (np.swapaxes(c_conj, 1, 2) * e).reshape(S * n, p)
    else:
        resid = (np.swapaxes(c_conj, 1, 2)[..., :, None] * e[..., None, :]).reshape(S * n, p * p)
    out = np.empty((omega.size, resid.shape[1]), dtype=float if diagonal else complex)
    per = max(1, int(_CHUNK_BYTES // (16 * S * n + 16 * resid.shape[1])))
    for lo in range(0, omega.size, per):
        sl = slice(lo, lo + per)
        res = np.conj(_resolvent(omega[sl], lam, L)).reshape(-1, S * n)
        part = res @ resid
        out[sl] = 2.0 * part.real if diagonal else part
    if diagonal:
        return out
    out = out.reshape(omega.size, p, p)
    return out + np.conj(np.swapaxes(out, 1, 2))


def _lagged_products(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """``sum_r left_r right_{r+q}^T`` for q = -2L..2L over the r with both r and r + q
    in -L..L: (4L+1, n, n) from two (2L+1, n, m) series.

    One matrix product per q over the stacked (r, input) axis, each factor's r range a
    contiguous column range.
    """
    S, n, m = left.shape
    L = S // 2
    lhs = left.transpose(1, 0, 2).reshape(n, S * m)  # column r m + i
    rhs = right.transpose(1, 0, 2).reshape(n, S * m)
    out = np.zeros((4 * L + 1, n, n), dtype=complex)
    for q in range(-2 * L, 2 * L + 1):
        lo, hi = max(-L, -L - q), min(L, L - q)  # r in lo..hi
        if lo <= hi:
            a, z = (lo + L) * m, (hi + L + 1) * m
            out[q + 2 * L] = lhs[:, a:z] @ rhs[:, a + q * m:z + q * m].T
    return out


def _noise_poles(b: np.ndarray, s0: np.ndarray, lam: np.ndarray, L: int) -> np.ndarray:
    """``Z_q = G_q / (i q - conj(lambda_j) - lambda_l)``, q = -2L..2L: (4L+1, n, n),
    ``G_q = sum_r conj(b~_r) S0 b~_{r+q}^T`` (:func:`_lagged_products`)."""
    g = _lagged_products(np.conj(b) @ s0, b)
    qs = np.arange(-2 * L, 2 * L + 1)
    return g / (1j * qs[:, None, None] - np.conj(lam)[None, :, None] - lam[None, None, :])


def _pole_weights(z: np.ndarray, c: np.ndarray, L: int) -> np.ndarray:
    """``e_r = sum_q Z_q c~_{-r-q}^T`` for r = -L..L: (2L+1, n, p).

    With u = r + q this is the convolution ``e_r = sum_u Z_{-(r-u)} a_u``,
    ``a_u = c~_{-u}^T`` (|u| <= L; every |u - r| <= 2L is in Z's range), taken by the
    DFT of length P >= 4L + 1: the full convolution's indices 2L..4L (r = -L..L)
    receive no wrap-around (those past P land below 2L). The n-contraction is
    one (n, n) @ (n, p) product per Fourier index, O(P n^2 p) in all against
    O(L^2 n^2 p) for the direct sum. The FFT's rounding is relative to the largest
    terms (as :func:`side_band_rows`; tests against the Hill route).
    """
    size = scipy.fft.next_fast_len(4 * L + 1)
    z_hat = scipy.fft.fft(z[::-1], n=size, axis=0)  # index i: Z_{2L - i}
    a_hat = scipy.fft.fft(np.swapaxes(c[::-1], 1, 2), n=size, axis=0)  # index k: a_{k - L}
    return scipy.fft.ifft(z_hat @ a_hat, axis=0)[2 * L:4 * L + 1]


class FloquetCovariance(NamedTuple):
    """The periodic covariance under unit white noise by the factorisation.

    Parameters
    ----------
    state : ndarray (nt, n, n)
        ``P(t)`` at the requested azimuths.
    output : ndarray (nt, p, p) or None
        ``C P C^T`` there (None when not asked for).
    mean_state : ndarray (n, n)
        The time average of P (exact: a grid finer than the product's harmonics).
    mean_output_variance : ndarray (p,)
        The time average of the output variances.
    harmonics : int
        L of the modal series.
    samples : int
        M of the factorisation.
    """

    state: np.ndarray
    output: np.ndarray
    mean_state: np.ndarray
    mean_output_variance: np.ndarray
    harmonics: int
    samples: int


def _noise_harmonics(modal: ModalCoefficients) -> tuple[np.ndarray, np.ndarray]:
    """Harmonics q = -2L..2L of ``b~ b~^H``: ``H_q = sum_r b~_r b~_{r-q}^H``.

    With u = r - q, ``H_q = (sum_u conj(b~_u) b~_{u+q}^T)^T``: the transposed
    :func:`_lagged_products` of ``conj(b~)`` and ``b~``.
    """
    L, b = modal.harmonics, modal.b
    qs = np.arange(-2 * L, 2 * L + 1)
    return qs, np.swapaxes(_lagged_products(np.conj(b), b), 1, 2)


def _psi_series(factors: FloquetFactors, tol: float) -> tuple[np.ndarray, int]:
    """Psi's own Fourier series (all M harmonics resolved by the factorisation's tail check)."""
    M = factors.samples
    spectrum = np.fft.fft(factors.psi, axis=0) / M
    half, _ = _truncation([spectrum], M, tol)
    ks = np.arange(-half, half + 1)
    return spectrum[ks % M], half


@one_blas_thread()
def floquet_step_maps(system: Any, steps: int, tol: float = MODAL_TOL
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Exact transitions and noise covariances of ``steps`` uniform steps, in closed form.

    With ``x = Psi(t) z`` and ``z' = Lambda z + b~ w`` the step from ``t_k`` to
    ``t_{k+1} = t_k + h`` is ``Phi_k = Psi(t_{k+1}) exp(Lambda h) Psi(t_k)^-1`` and
    its noise covariance ``Q_k = Psi(t_{k+1}) Z_k Psi(t_{k+1})^H`` with

        Z_k,jl = sum_p H_p,jl exp(i p t_k) (exp(i p h) - exp(s_jl h)) / (i p - s_jl),
        s_jl = lambda_j + conj(lambda_l),

    the integral of ``exp(Lambda (t_{k+1} - s)) b~ b~^H exp(Lambda^H (t_{k+1} - s))``
    over the step for ``b~ b~^H = sum_p H_p exp(i p s)``: the Van Loan integral of the
    Magnus step maps (:func:`~rotorrandom.periodic.propagation.step_maps`) without
    sub-steps, its cost independent of the highest mode (tests: the two agree to
    1e-9 on the packaged blade).

    Parameters
    ----------
    system : PeriodicSystem
        Driven by unit white noise, stable (``s_jl`` has a negative real part).
    steps : int
        Uniform steps per revolution.
    tol : float
        Dropped tail of the modal series.

    Returns
    -------
    transition, noise_covariance : ndarray (steps, n, n)
        Real; Q_k symmetric.
    """
    system = as_periodic_system(system)
    modal = modal_coefficients(system, tol)
    lam = modal.exponents
    qs, h_p = _noise_harmonics(modal)
    psi_k, _ = _psi_series(modal.factors, tol)
    step = 2 * np.pi / steps
    t = step * np.arange(steps + 1)
    psi_t = _series(psi_k, t)
    psi_inv = np.linalg.inv(psi_t[:-1])
    growth = np.exp(lam * step)
    transition = (psi_t[1:] * growth[None, None, :]) @ psi_inv
    s_jl = lam[:, None] + np.conj(lam)[None, :]
    ip = 1j * qs[:, None, None]
    w = h_p * (np.exp(ip * step) - np.exp(s_jl * step)[None]) / (ip - s_jl[None])
    z_k = _series(w, t[:-1])
    q = psi_t[1:] @ z_k @ np.conj(np.swapaxes(psi_t[1:], 1, 2))
    q = q.real
    # a real copy: a .real view would keep the complex array (twice the memory) alive
    return np.ascontiguousarray(transition.real), 0.5 * (q + np.swapaxes(q, 1, 2))


def _series(coefficients: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``sum_r c_r exp(i r t)`` for coefficients (2L+1, ...) at azimuths t (complex)."""
    L = coefficients.shape[0] // 2
    phase = np.exp(1j * np.outer(t, np.arange(-L, L + 1)))
    return np.tensordot(phase, coefficients, axes=(1, 0))


def _uniform_series(coefficients: np.ndarray, count: int) -> np.ndarray:
    """:func:`_series` at the azimuths ``2 pi k / count``, k = 0..count-1, by one FFT.

    ``exp(i r t_k) = exp(i (r mod count) t_k)`` on that grid, so the samples are
    ``count`` times the inverse DFT of the coefficients summed into their bins
    ``r mod count``: exact for any count, O(count log count) per entry against
    O(count L) for the direct sum.
    """
    L = coefficients.shape[0] // 2
    bins = np.zeros((count, *coefficients.shape[1:]), dtype=complex)
    index = np.arange(-L, L + 1) % count
    if count >= coefficients.shape[0]:  # distinct bins: a plain assignment
        bins[index] = coefficients
    else:
        np.add.at(bins, index, coefficients)
    return np.fft.ifft(bins, axis=0) * count


def _hermitian_product(left: np.ndarray, middle: np.ndarray) -> np.ndarray:
    """The real symmetric part of ``left @ middle @ left^H`` for Hermitian ``middle`` stacks.

    ``Re(X L^H) = Re(X) Re(L)^T + Im(X) Im(L)^T`` with ``X = L M``: one complex and
    two real products where the full complex product takes two complex ones (the
    covariance of a real system is real; its imaginary part is rounding).
    """
    x = left @ middle
    out = x.real @ np.swapaxes(left.real, 1, 2) + x.imag @ np.swapaxes(left.imag, 1, 2)
    return 0.5 * (out + np.swapaxes(out, 1, 2))


@one_blas_thread()
def floquet_covariance(system: Any, azimuth: Any, tol: float = MODAL_TOL, *,
                       outputs: bool = True) -> FloquetCovariance:
    """Periodic state and output covariance under unit white noise, ``P = Psi Z Psi^H``.

    In the Floquet coordinates ``z' = Lambda z + b~ w`` the periodic Lyapunov
    equation ``Z' = Lambda Z + Z Lambda^H + b~ b~^H`` is diagonal, so its periodic
    solution has the harmonics ``Z_{q, jl} = H_{q, jl} / (i q - lambda_j -
    conj(lambda_l))`` with ``H_q = sum_r b~_r b~_{r-q}^H`` (Bittanti & Colaneri
    2009, ch. 4, in the Floquet-Lyapunov coordinates); then ``P(t) = Psi(t) Z(t)
    Psi(t)^H`` and ``C P C^T = c~ Z c~^H``.

    Parameters
    ----------
    system : PeriodicSystem
        Driven by unit white noise, strictly proper (D = 0), stable.
    azimuth : array_like
        Azimuths [rad] at which P is reported.
    tol : float
        Dropped tail of the modal series.
    outputs : bool
        Also ``C P C^T`` at the azimuths (default); without, ``output`` is None
        (a caller that forms it from P, as :func:`rotorrandom.periodic.covariance`).

    Returns
    -------
    FloquetCovariance
    """
    system = as_periodic_system(system)
    t = np.asarray(azimuth, dtype=float).reshape(-1)
    modal = modal_coefficients(system, tol)
    L, lam, c = modal.harmonics, modal.exponents, modal.c
    qs, h = _noise_harmonics(modal)
    z = h / (1j * qs[:, None, None] - lam[None, :, None] - np.conj(lam)[None, None, :])
    psi_k, half = _psi_series(modal.factors, tol)
    M = modal.factors.samples

    z_t = _series(z, t)
    state = _hermitian_product(_series(psi_k, t), z_t)
    output = _hermitian_product(_series(c, t), z_t) if outputs else None
    # time averages: P has harmonics up to D = 2 half + 2L, C P C^T up to 4L; the mean
    # of a trigonometric polynomial of degree D over D + 1 uniform points is exact (a
    # harmonic k aliases onto 0 only when count divides k, and 0 < |k| <= D < count);
    # of C P C^T only the diagonal, sum_ij c_pi Z_ij conj(c_pj)
    grid_count = 2 * half + 2 * L + 1
    z_grid = _uniform_series(z, grid_count)
    mean_state = _hermitian_product(_uniform_series(psi_k, grid_count), z_grid).mean(axis=0)
    c_grid = _uniform_series(c, grid_count)
    mean_output = np.einsum("tpi,tpi->p", c_grid @ z_grid, c_grid.conj()).real / grid_count
    return FloquetCovariance(state, output, mean_state, mean_output, L, M)


def transfer_functions(system: Any, nu: np.ndarray, harmonics: int,
                       tol: float = MODAL_TOL) -> np.ndarray:
    """Harmonic transfer functions ``G_n(nu)``, n = -N..N, by the factorisation.

    ``G_n(nu) = sum_r c~_{n-r} diag(1 / (i (nu + r) - lambda)) b~_r + D_n``
    (Wereley 1991, ch. 3, in Floquet coordinates): the same functions as the Hill
    route of :func:`~rotorrandom.periodic.harmonic_transfer`, without its
    truncation error (the modal series are cut where their tail is below ``tol``).

    Parameters
    ----------
    system : PeriodicSystem
        The linear periodic system.
    nu : ndarray (n_nu,)
        Input frequencies [per rev].
    harmonics : int
        Output harmonics N returned.
    tol : float
        Dropped tail of the modal series.

    Returns
    -------
    ndarray (n_nu, 2N+1, p, m), complex
    """
    modal = modal_coefficients(system, tol)
    L, n = modal.harmonics, system.n_states
    m, p, N = system.n_inputs, system.n_outputs, harmonics
    S = 2 * L + 1
    # block (n, r) of the output matrix holds c~_{n-r}, n = -N..N, r = -L..L
    diff = np.subtract.outer(np.arange(-N, N + 1), np.arange(-L, L + 1))
    inside = np.abs(diff) <= L
    blocks = np.where(inside[:, :, None, None], modal.c[np.clip(diff, -L, L) + L], 0.0)
    c_big = blocks.transpose(0, 2, 1, 3).reshape((2 * N + 1) * p, S * n)
    d_col = np.zeros((2 * N + 1, p, m), dtype=complex)
    Kd = system.harmonics
    for k in range(-min(N, Kd), min(N, Kd) + 1):
        d_col[k + N] = system.d[k + Kd]
    d_col = d_col.reshape(-1, m)
    out = np.empty((nu.size, (2 * N + 1) * p, m), dtype=complex)
    per = max(1, int(_CHUNK_BYTES // (16 * max(S * n * m, (2 * N + 1) * p * m))))
    for lo in range(0, nu.size, per):
        sl = slice(lo, lo + per)
        res = _resolvent(nu[sl], modal.exponents, L)  # (F, S, n)
        right = (res[..., None] * modal.b[None]).reshape(res.shape[0], S * n, m)
        out[sl] = c_big @ right + d_col
    return out.reshape(nu.size, 2 * N + 1, p, m)
