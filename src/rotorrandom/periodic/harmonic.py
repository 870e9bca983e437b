"""Harmonic transfer functions and the exact time-averaged output PSD.

For the input ``u = U exp(i nu t)`` the steady state of the periodic system is
``x = sum_n X_n exp(i (nu + n) t)`` with (harmonic balance)

    i (nu + n) X_n = sum_k A_{n-k} X_k + B_n U,
    Y_n = sum_k C_{n-k} X_k + D_n U,

so ``(i nu I - H) X = B_col U`` with the Hill matrix ``H = T(A) - i diag(n) I``
(``T`` block-Toeplitz). ``G_n(nu) = Y_n / U`` are the harmonic transfer functions
(Wereley 1991, *Analysis and control of linear periodically time varying
systems*, MIT PhD thesis, ch. 3). For a stationary input of PSD S_u the output
is cyclostationary and its time-averaged PSD is (Wereley 1991; Kana & Chu 1972)

    S_y(w) = sum_n G_n(w - n) S_u(w - n) G_n(w - n)^H.

This replaces the report's approximate eq. 3.3.13 (Appendix B) with the exact
result; for a constant system it is eq. 2.2.5, ``S_y = |H|^2 S_u``.

Implementation: ``G_n(w - n)`` for all n is the harmonic-0 output row of the
harmonic balance centred on w driven at every input harmonic, so one solve of
the transposed system ``(i w I - H)^T Z = C_row^T`` (p right-hand sides) per
frequency gives all the side-band terms, and the truncation window is centred
on the output frequency. The resolvent is applied through one eigen-decomposition
of the Hill matrix per truncation, or, if that is ill-conditioned, by solves
batched over frequencies (``numpy.linalg.solve`` on stacks).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import xarray as xr

from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.options import PsdRoute, check_option
from rotorrandom.periodic.cache import memo
from rotorrandom.periodic.floquet import require_confirmed_stable, require_stable
from rotorrandom.periodic.floquet_factor import (
    FloquetFactorisationError,
    floquet_factors,
    modal_coefficients,
    side_band_rows,
    transfer_functions,
    white_noise_psd,
)
from rotorrandom.periodic.hill import (
    block_toeplitz,
    hill_exponents,
    hill_matrix,
    sparse_hill_matrix,
)
from rotorrandom.periodic.system import as_periodic_system
from rotorrandom.quantities import check_integer, check_number
from rotorrandom.threads import one_blas_thread
from rotorrandom.units import frequency_attrs

__all__ = [
    "block_toeplitz",
    "harmonic_psd",
    "harmonic_transfer",
    "hill_exponents",
    "hill_matrix",
    "sparse_hill_matrix",
]

#: Bytes of complex work arrays per batch of frequencies.
_CHUNK_BYTES = 32e6
#: Largest eigenvector condition number for the eigen-decomposition route.
_EIG_COND_LIMIT = 1e6


def _frequencies(name: str, values: Any) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim > 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise InputError(
            f"{name}: expected a non-empty 1-D array of finite frequencies "
            f"[per rev]; got shape {arr.shape}"
        )
    return arr.reshape(-1)


def _resolvent_matrices(hill: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Stack of ``i w I - hill`` for each w, (n_omega, size, size)."""
    out = np.repeat(-hill[None], omega.size, axis=0)
    diag = np.arange(hill.shape[0])
    out[:, diag, diag] += 1j * omega[:, None]
    return out


def _chunks(count: int, size: int):
    per = max(1, int(_CHUNK_BYTES // (16 * size * size)))
    for lo in range(0, count, per):
        yield slice(lo, lo + per)


@one_blas_thread()
def harmonic_transfer(
    system: Any, nu: Any, harmonics: int, *, method: PsdRoute = "auto"
) -> np.ndarray:
    """Harmonic transfer functions G_n(nu), n = -N..N, by harmonic balance.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system (e.g. a ``FlappingEquation``).
    nu : array_like (n_nu,)
        Input frequencies [per rev].
    harmonics : int
        Output harmonics N returned (and, on the Hill route, the truncation of the
        harmonic balance).
    method : {"auto", "floquet", "hill"}
        ``"floquet"``: by the Floquet factorisation
        (:func:`~rotorrandom.periodic.floquet_factor.transfer_functions`, no
        truncation error beyond the modal series' 1e-11 tail); ``"hill"``: the
        Hill matrix's eigen-decomposition at truncation N; ``"auto"``: Floquet
        where the factorisation applies.

    Returns
    -------
    ndarray (n_nu, 2N+1, p, m), complex
        ``G[i, n + N]``: output at frequency ``nu_i + n`` per unit input
        ``exp(i nu_i t)`` (Wereley 1991). Index N is G_0.

    Notes
    -----
    The result is the periodic steady state, which is the physical response only
    for a stable system; stability is not checked here (use :func:`is_stable`).
    Truncation errors are largest for the outermost harmonics. The resolvent is
    applied through the eigen-decomposition of the Hill matrix (cached per N),
    rounding error about ``cond(V) eps``; if ``cond(V) > 1e6`` batched LU solves
    (``numpy.linalg.solve``) are used instead.
    """
    system = as_periodic_system(system)
    nu = _frequencies("nu", nu)
    N = check_integer("harmonics", harmonics, minimum=0)
    check_option("method", method, PsdRoute)
    if method != "hill":
        try:
            return transfer_functions(system, nu, N)
        except FloquetFactorisationError:
            if method == "floquet":
                raise
    n, m, p = system.n_states, system.n_inputs, system.n_outputs
    size = (2 * N + 1) * n

    def decompose() -> tuple:
        hill = hill_matrix(system, N)
        b_col = block_toeplitz(system.b, N)[:, N * m : (N + 1) * m]
        c_big = block_toeplitz(system.c, N)
        d_col = block_toeplitz(system.d, N)[:, N * m : (N + 1) * m]
        lam, vec = np.linalg.eig(hill)
        cond = float(np.linalg.cond(vec))
        # C V and V^-1 B: G(nu) = C V diag(1 / (i nu - lam)) V^-1 B + D
        eig = (lam, c_big @ vec, np.linalg.solve(vec, b_col)) if np.isfinite(cond) else None
        return hill, b_col, c_big, d_col, eig, cond

    hill, b_col, c_big, d_col, eig, cond = memo(system, ("transfer", N), decompose)
    out = np.empty((nu.size, (2 * N + 1) * p, m), dtype=complex)
    if eig is not None and cond <= _EIG_COND_LIMIT:
        lam, left, right = eig
        per = max(1, int(_CHUNK_BYTES // (16 * size * (2 * N + 1) * p)))
        for lo in range(0, nu.size, per):
            sl = slice(lo, lo + per)
            resolvent = 1.0 / (1j * nu[sl, None] - lam[None, :])
            out[sl] = (left[None] * resolvent[:, None, :]) @ right + d_col
    else:
        for sl in _chunks(nu.size, size):
            lhs = _resolvent_matrices(hill, nu[sl])
            x = np.linalg.solve(lhs, np.broadcast_to(b_col, (lhs.shape[0], size, m)))
            out[sl] = c_big @ x + d_col
    return out.reshape(nu.size, 2 * N + 1, p, m)


def _input_csd(input_psd: Callable[[np.ndarray], Any], freqs: np.ndarray, m: int) -> np.ndarray:
    """Evaluate the input PSD/CSD at a flat frequency array -> (L, m, m)."""
    values = np.asarray(input_psd(freqs))
    if values.shape == freqs.shape and m == 1:
        return values.reshape(-1, 1, 1)
    if values.shape == (freqs.size, m, m):
        asym = float(np.max(np.abs(values - np.conj(np.swapaxes(values, 1, 2)))))
        if asym > 1e-10 * max(float(np.max(np.abs(values))), 1e-300):
            raise InputError(
                f"input_psd: cross-spectral matrices are not Hermitian (largest "
                f"|S - S^H| = {asym:.3g}); S_jk = E[U_j^* U_k] must equal conj(S_kj)"
            )
        return values
    raise InputError(
        f"input_psd: returned shape {values.shape} for {freqs.size} frequencies; expected "
        f"({freqs.size},) for a single input or ({freqs.size}, {m}, {m}) for {m} inputs"
    )


def _side_band_rows(system: Any, omega: np.ndarray, N: int, rtol: float) -> np.ndarray:
    """Side-band rows ``T[w, :, k, :] = G_{-k}(w + k)``, shape (n_omega, p, (2N+1) m).

    With the eigen-decomposition ``H^T = V diag(lam) V^-1`` of the Hill matrix the
    resolvent is ``V diag(1 / (i w - lam)) V^-1`` and every frequency costs only
    O(size p (2N+1) m). Rounding errors grow with the condition number of V, so
    when ``cond(V) > min(1e6, 0.01 rtol / eps)`` (a nearly defective Hill matrix)
    the batched direct solve
    ``numpy.linalg.solve`` on stacks of ``(i w I - H)^T`` is used instead.
    """
    n, m, p = system.n_states, system.n_inputs, system.n_outputs
    size = (2 * N + 1) * n

    def decompose() -> tuple:
        hill_t = hill_matrix(system, N).T
        b_big = block_toeplitz(system.b, N)
        c_row = block_toeplitz(system.c, N)[N * p : (N + 1) * p, :]
        d_row = block_toeplitz(system.d, N)[N * p : (N + 1) * p, :]
        lam, vec = np.linalg.eig(hill_t)
        cond = float(np.linalg.cond(vec))
        eig = None
        if np.isfinite(cond):
            # (p, size) and (size, (2N+1) m) factors of the resolvent row
            eig = (lam, np.linalg.solve(vec, c_row.T).T, vec.T @ b_big)
        return hill_t, b_big, c_row, d_row, eig, cond

    hill_t, b_big, c_row, d_row, eig, cond = memo(system, ("side_band", N), decompose)
    # rounding of the eigen route grows like cond(V) eps; keep it 100x below rtol
    if eig is not None and cond <= min(_EIG_COND_LIMIT, 1e-2 * rtol / np.finfo(float).eps):
        lam, left, right = eig
        rows = np.empty((omega.size, p, (2 * N + 1) * m), dtype=complex)
        per = max(1, int(_CHUNK_BYTES // (16 * size * max(p, m) * 4)))
        for lo in range(0, omega.size, per):
            sl = slice(lo, lo + per)
            resolvent = 1.0 / (1j * omega[sl, None] - lam[None, :])
            rows[sl] = (left[None] * resolvent[:, None, :]) @ right + d_row
    else:
        rows = np.empty((omega.size, p, (2 * N + 1) * m), dtype=complex)
        for sl in _chunks(omega.size, size):
            lhs = _resolvent_matrices(hill_t, omega[sl])
            z = np.linalg.solve(lhs, np.broadcast_to(c_row.T, (lhs.shape[0], size, p)))
            rows[sl] = np.swapaxes(z, -1, -2) @ b_big + d_row
    return rows


def _psd_fixed(
    system: Any, input_psd: Callable, omega: np.ndarray, N: int, rtol: float
) -> np.ndarray:
    rows = _side_band_rows(system, omega, N, rtol)  # (w, p, (2N+1) m)
    return _psd_from_rows(system, input_psd, omega, rows, N)


def _psd_from_rows(
    system: Any, input_psd: Callable, omega: np.ndarray, rows: np.ndarray, N: int
) -> np.ndarray:
    """``sum_k T_k^* S_u(w + k) T_k^T`` from the side-band rows (w, p, (2N+1) m)."""
    shifts = np.arange(-N, N + 1)
    freqs = (omega[:, None] + shifts[None, :]).reshape(-1)
    m = system.n_inputs
    s_u = _input_csd(input_psd, freqs, m).reshape(omega.size, 2 * N + 1, m, m)
    # report convention (eq. 4.2.4-4.2.5): S_jk = E[U_j^* U_k], S_y = sum_k T_k^* S_k T_k^T,
    # one batched product over the stacked (harmonic, input) axis
    t_blocks = rows.reshape(omega.size, -1, 2 * N + 1, m).transpose(0, 2, 1, 3)
    weighted = s_u @ np.swapaxes(t_blocks, -1, -2)  # S_k T_k^T: (w, k, m, p)
    return rows.conj() @ weighted.reshape(omega.size, (2 * N + 1) * m, -1)


def _constant_input(input_psd: Callable, omega: np.ndarray, N: int, m: int) -> np.ndarray | None:
    """The input CSD (m, m) if it is the same at every frequency w + k, else None."""
    freqs = (omega[:, None] + np.arange(-N, N + 1)[None, :]).reshape(-1)
    s_u = _input_csd(input_psd, freqs, m)
    first = s_u[0]
    scale = max(float(np.abs(first).max()), 1e-300)
    if float(np.abs(s_u - first).max()) <= 1e-14 * scale:
        return np.asarray(first, dtype=complex)
    return None


def _psd_floquet(
    system: Any, input_psd: Callable, omega: np.ndarray, rtol: float, diagonal: bool
) -> tuple[np.ndarray, int, str]:
    """The time-averaged PSD by the Floquet factorisation: (w, p, p) or (w, p), 2L, form.

    A rational input spectrum is moved into the system as its shaping filter
    (:func:`_through_shaping_filter`), so that the pole-residue form applies.
    """
    tol = min(max(1e-12, 1e-2 * rtol), 1e-4)
    driven = _shaping_series(system, input_psd)
    if driven is not None:
        try:  # a repeated filter pole (Dryden) makes the series' monodromy defective
            rows_n = _confirmed_rows(driven.system, tol)
        except FloquetFactorisationError:
            rows_n = None
        if rows_n is not None and _filter_is_exact(driven.filter, input_psd, omega, rows_n):
            white = np.full((1, 1), 1.0 / (2.0 * np.pi), dtype=complex)
            psd = white_noise_psd(driven.system, white, omega, tol, diagonal=diagonal)
            return psd, rows_n, "shaping filter"
    rows_n = _confirmed_rows(system, tol)
    s0 = None if np.any(system.d) else _constant_input(
        input_psd, omega, rows_n, system.n_inputs
    )
    if s0 is not None:
        return white_noise_psd(system, s0, omega, tol, diagonal=diagonal), rows_n, "constant"
    rows, N = side_band_rows(system, omega, tol)
    psd = _psd_from_rows(system, input_psd, omega, rows, N)
    if diagonal:
        psd = np.real(np.diagonal(psd, axis1=1, axis2=2))
    return psd, N, "side bands"


def _confirmed_rows(system: Any, tol: float) -> int:
    """Factorise, confirm stability (both routes), and return the side-band count 2L."""
    factors = floquet_factors(system)
    require_confirmed_stable(system, factors.multipliers, factors.exponents)
    return 2 * modal_coefficients(system, tol).harmonics


class _Shaped(NamedTuple):
    system: Any  # the system in series with the filter
    filter: Any  # the input spectrum's ShapingFilter


def _shaping_series(system: Any, input_psd: Callable) -> _Shaped | None:
    """The system in series with a rational input spectrum's shaping filter, or None.

    A one-input system under a rational spectrum (``input_psd.is_rational``, e.g.
    the Dryden or first-order gust) has the same output PSD as the system in
    series with the spectrum's shaping filter under white noise of two-sided PSD
    ``1 / (2 pi)`` (the filter's convention); the latter takes the pole-residue
    form of :func:`~rotorrandom.periodic.floquet_factor.white_noise_psd`, O(L n p)
    per frequency instead of the side-band rows' FFTs (3.1 -> 0.34 s for the
    20-element blade's 600-frequency PSD at mu = 0.8, agreeing to 2e-13 of the
    peak). Used only after :func:`_filter_is_exact`.
    """
    if system.n_inputs != 1 or not getattr(input_psd, "is_rational", False):
        return None
    try:
        shaping = input_psd.shaping_filter()
    except InputError:
        return None
    return _Shaped(system.series([shaping]), shaping)


def _filter_is_exact(shaping: Any, input_psd: Callable, omega: np.ndarray, N: int) -> bool:
    """Whether the filter's PSD is ``input_psd`` on every frequency the side bands reach.

    To :data:`_FILTER_RTOL` of the spectrum's largest value there, on ``omega + k``,
    |k| <= N (an approximate filter is refused and the side-band rows are used).
    """
    freqs = (omega[:, None] + np.arange(-N, N + 1)[None, :]).reshape(-1)
    given = np.real(np.asarray(input_psd(freqs), dtype=complex)).reshape(-1)
    own = np.real(np.asarray(shaping.psd(freqs), dtype=complex)).reshape(-1)
    if given.size != freqs.size or own.size != freqs.size:
        return False
    scale = float(np.abs(given).max())
    return scale > 0.0 and float(np.abs(own - given).max()) <= _FILTER_RTOL * scale


#: Largest difference of a shaping filter's PSD from the input spectrum, relative
#: to the spectrum's peak, for :func:`_through_shaping_filter` to use it (the
#: filters of rational spectra agree to ~1e-15).
_FILTER_RTOL = 1e-12


@one_blas_thread()
def harmonic_psd(
    system: Any,
    input_psd: Callable[[np.ndarray], Any],
    omega: Any,
    harmonics: int | None = None,
    rtol: float = 1e-8,
    *,
    max_harmonics: int = 64,
    method: PsdRoute = "auto",
    diagonal: bool = False,
) -> xr.DataArray:
    """Exact time-averaged output PSD of the periodic system under stationary input.

    ``S_y(w) = sum_n G_n(w - n) S_u(w - n) G_n(w - n)^H`` (Wereley 1991), the exact
    counterpart of the report's eq. 3.3.13 / B-2; for a constant system it is
    eq. 2.2.5 (``|H|^2 S_u``). That formula is in Wereley's convention
    ``S = E[U U^H]``; inputs and outputs here are in the report's ``E[U^* U^T]``
    (eq. 4.2.4), its complex conjugate, so the sum computed is
    ``sum_n G_n^* S_u G_n^T``. The two agree for one input and one output.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        The linear periodic system (e.g. a ``FlappingEquation``).
    input_psd : callable
        ``input_psd(omega)`` -> two-sided PSD (n,) for one input, or CSD matrices
        (n, m, m) for m inputs, in the report's convention ``S_jk = E[U_j^* U_k]``
        (eq. 4.2.4; Hermitian).
        A ``rotorrandom.spectra.Spectrum`` is such a callable.
    omega : array_like (n_omega,)
        Output frequencies [per rev].
    harmonics : int, optional
        Truncation N. If omitted, N = 2K, 4K, 8K, ... (K the system's harmonics, at
        least 2) is doubled until the PSD changes by less than ``rtol`` relative to
        its maximum over the grid (max norm).
    rtol : float
        Convergence tolerance of the automatic truncation; also the bound on the
        rounding error of the eigen-decomposition route (see Notes).
    max_harmonics : int
        Cap of the automatic truncation of the Hill route; beyond it
        ConvergenceError is raised.
    method : {"auto", "floquet", "hill"}
        ``"floquet"``: the Floquet factorisation
        (:mod:`~rotorrandom.periodic.floquet_factor`: one monodromy and n x n
        algebra; the side-band truncation is every harmonic of the modal series
        above ``1e-2 rtol``, so ``harmonics`` is not used; for a constant input
        spectrum, e.g. white noise into shaping filters, the pole-residue form).
        ``"hill"``: the Hill matrix's eigen-decomposition (the reference).
        ``"auto"`` (default): Floquet where it applies (a diagonalisable monodromy
        whose multipliers lie within
        :data:`~rotorrandom.periodic.floquet_factor.SPREAD_LIMIT` of each other),
        else Hill.
    diagonal : bool
        Return only the output PSDs, (omega, output) real, instead of the CSD
        matrices (the Floquet route then costs O(L n p) per frequency).

    Returns
    -------
    xarray.DataArray
        (omega,) real for one output, or (omega, output, output2) complex Hermitian
        CSD matrices ``E[Y_j^* Y_k]`` (so ``S_y = T^* S_u T^T`` as in eq. 4.2.5),
        or (omega, output) real with ``diagonal``.
        attrs: ``sides="two"``, ``frequency_unit="per rev"``,
        ``harmonics`` (N used), ``method="harmonic"``, ``route`` ("floquet" or
        "hill"), ``floquet_form`` (Floquet route: ``"constant"``, the pole-residue
        form under a constant input spectrum; ``"shaping filter"``, the same with a
        rational one-input spectrum's exact filter in series; ``"side bands"``, the
        side-band rows under the spectrum as given), ``harmonic_change`` (the last
        relative change, automatic N of the Hill route only).

    Raises
    ------
    UnstableSystemError
        If a Floquet multiplier has modulus >= 1.
    ConvergenceError
        If the automatic truncation does not reach ``rtol`` by ``max_harmonics``.

    Notes
    -----
    The resolvent ``(i w I - H)^-1`` is applied through the eigen-decomposition
    of the Hill matrix (one per truncation, cached per system), which costs
    O(size) per frequency; if the eigenvectors are too ill-conditioned for
    ``rtol`` (``cond(V) eps > 0.01 rtol``), batched LU solves are used instead.
    """
    system = as_periodic_system(system)
    omega = _frequencies("omega", omega)
    if not callable(input_psd):
        raise InputError(f"input_psd: expected a callable omega -> PSD; got {input_psd!r}")
    check_option("method", method, PsdRoute)
    rtol = check_number("rtol", rtol, minimum=0.0, minimum_open=True)
    if harmonics is not None:
        harmonics = check_integer("harmonics", harmonics, minimum=0)
    max_harmonics = check_integer("max_harmonics", max_harmonics, minimum=0)
    attrs: dict[str, Any] = {}
    psd = None
    if method != "hill":
        try:
            psd, N, form = _psd_floquet(system, input_psd, omega, rtol, diagonal)
            attrs["route"] = "floquet"
            attrs["floquet_form"] = form
        except FloquetFactorisationError:
            if method == "floquet":
                raise
    if psd is None:
        attrs["route"] = "hill"
        psd, N, change = _psd_hill(system, input_psd, omega, harmonics, rtol, max_harmonics)
        if change is not None:
            attrs["harmonic_change"] = change
        if diagonal:
            psd = np.real(np.diagonal(psd, axis1=1, axis2=2))
    attrs = {
        "sides": "two",
        "frequency_unit": "per rev",
        "harmonics": N,
        "method": "harmonic",
        "long_name": "time-averaged output power spectral density [output unit^2 per (rad/rev)]",
        **attrs,
    }
    coords = {"omega": ("omega", omega, frequency_attrs("per rev"))}
    if diagonal:
        coords["output"] = list(system.output_names)
        return xr.DataArray(psd, dims=("omega", "output"), coords=coords, attrs=attrs)
    if system.n_outputs == 1:
        return xr.DataArray(psd[:, 0, 0].real, dims=("omega",), coords=coords, attrs=attrs)
    coords["output"] = list(system.output_names)
    coords["output2"] = list(system.output_names)
    return xr.DataArray(psd, dims=("omega", "output", "output2"), coords=coords, attrs=attrs)


def _psd_hill(
    system: Any,
    input_psd: Callable,
    omega: np.ndarray,
    harmonics: int | None,
    rtol: float,
    max_harmonics: int,
) -> tuple[np.ndarray, int, float | None]:
    """The Hill route: fixed truncation, or doubled until the PSD changes by < rtol."""
    require_stable(system)
    if harmonics is not None:
        N = check_integer("harmonics", harmonics, minimum=0)
        return _psd_fixed(system, input_psd, omega, N, rtol), N, None
    cap = check_integer("max_harmonics", max_harmonics, minimum=0)
    N = min(max(2, 2 * system.harmonics), cap) if system.harmonics else 0
    psd = _psd_fixed(system, input_psd, omega, N, rtol)
    change = np.inf
    while change >= rtol:
        if cap <= N:
            raise ConvergenceError(
                f"harmonic_psd: truncation did not converge to rtol={rtol:g} by "
                f"max_harmonics={cap}; last relative change {change:.3g}. Raise "
                "max_harmonics or give harmonics explicitly"
            )
        N_next = min(max(2 * N, 1), cap)
        psd_next = _psd_fixed(system, input_psd, omega, N_next, rtol)
        scale = float(np.max(np.abs(psd_next)))
        change = float(np.max(np.abs(psd_next - psd))) / scale if scale > 0 else 0.0
        N, psd = N_next, psd_next
    return psd, N, change
