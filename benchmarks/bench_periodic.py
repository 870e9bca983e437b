"""Benchmark: the periodic core on the flapping-size system (2 states + 1 filter state).

    x'' + (0.5 + 0.4 sin t) x' + (1 + 0.4 cos t) x = (0.5 + sin t) u,
    S_u = 0.5^2 / (0.5^2 + w^2)  (first-order shaping filter appended by ``series``).

Timed, each on a freshly built system (no cached maps), best of 3:
- exact time-averaged PSD on 4096 frequencies: the default route (the Floquet
  factorisation's pole-residue form) and the Hill route (automatic truncation N,
  then at that N fixed, and its batched ``numpy.linalg.solve`` fallback), against a
  per-frequency Python loop of the same harmonic-balance solves at the same N;
- exact mean variance (periodic Lyapunov), against integrating the Lyapunov ODE
  with ``solve_ivp`` over 10 revolutions until the transient has decayed;
- monodromy, against ``solve_ivp`` (DOP853, rtol 1e-12);
- ``discretize(64)``.

Run: ``.venv/bin/python benchmarks/bench_periodic.py``.
"""

from __future__ import annotations

import numpy as np
import scipy.integrate

import rotorrandom.periodic.harmonic as harmonic
from _timing import best_of, thread_comparison
from rotorrandom.periodic import (
    PeriodicSystem,
    covariance,
    discretize,
    harmonic_psd,
    monodromy,
)
from rotorrandom.spectra import FirstOrder


def flapping_system() -> PeriodicSystem:
    a = np.zeros((3, 2, 2), dtype=complex)
    a[1] = [[0.0, 1.0], [-1.0, -0.5]]
    a[2] = [[0.0, 0.0], [-0.2, -0.4 / 2j]]
    a[0] = np.conj(a[2])
    b = np.zeros((3, 2, 1), dtype=complex)
    b[1] = [[0.0], [0.5]]
    b[2] = [[0.0], [1.0 / 2j]]
    b[0] = np.conj(b[2])
    return PeriodicSystem(a, b, np.array([[[1.0, 0.0]]]))


def input_psd(omega):
    return 0.25 / (0.25 + np.asarray(omega) ** 2)


def loop_psd(system: PeriodicSystem, omega: np.ndarray, N: int) -> np.ndarray:
    """What a user would write: one harmonic-balance solve per frequency."""
    hill_t = harmonic.hill_matrix(system, N).T
    b_big = harmonic.block_toeplitz(system.b, N)
    c_row = harmonic.block_toeplitz(system.c, N)[N : N + 1, :]
    eye = np.eye(hill_t.shape[0])
    shifts = np.arange(-N, N + 1)
    out = np.empty(omega.size)
    for i, w in enumerate(omega):
        z = np.linalg.solve(1j * w * eye - hill_t, c_row.T)
        row = (z.T @ b_big)[0]
        out[i] = float(np.sum(np.abs(row) ** 2 * input_psd(w + shifts)))
    return out


def ivp_variance(system: PeriodicSystem, revolutions: int = 10) -> float:
    n = system.n_states

    def rhs(t, y):
        A, B, _, _ = system.matrices(t)
        P = y.reshape(n, n)
        return (A[0] @ P + P @ A[0].T + B[0] @ B[0].T).ravel()

    grid = 2 * np.pi * (revolutions - 1 + np.arange(64) / 64)
    sol = scipy.integrate.solve_ivp(
        rhs, (0, grid[-1]), np.zeros(n * n), method="DOP853", rtol=1e-10, atol=1e-12, t_eval=grid
    )
    return float(sol.y[0].mean())


def ivp_monodromy(system: PeriodicSystem) -> np.ndarray:
    n = system.n_states

    def rhs(t, y):
        return (system.matrices(t)[0][0] @ y.reshape(n, n)).ravel()

    sol = scipy.integrate.solve_ivp(
        rhs, (0, 2 * np.pi), np.eye(n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14
    )
    return sol.y[:, -1].reshape(n, n)


def main() -> None:
    omega = np.linspace(-5, 5, 4096)
    t_default, default = best_of(lambda: harmonic_psd(flapping_system(), input_psd, omega),
                                 label="harmonic_psd, 4096 frequencies, default route")
    t_psd, psd = best_of(lambda: harmonic_psd(flapping_system(), input_psd, omega,
                                              method="hill"),
                         label="harmonic_psd, 4096 frequencies, Hill route, auto N")
    N = psd.attrs["harmonics"]
    print(f"exact PSD, 4096 frequencies (Hill: auto N -> {N}, change "
          f"{psd.attrs['harmonic_change']:.1e})")
    print(f"  harmonic_psd default ({default.attrs['route']}, "
          f"{default.attrs.get('floquet_form', '')}) {t_default * 1e3:9.1f} ms")
    print(f"  harmonic_psd Hill route            {t_psd * 1e3:9.1f} ms")
    t_fixed, _ = best_of(lambda: harmonic_psd(flapping_system(), input_psd, omega, harmonics=N,
                                              method="hill"),
                         label="harmonic_psd, 4096 frequencies, Hill route, fixed N")
    print(f"  same at fixed N={N}                 {t_fixed * 1e3:9.1f} ms")
    limit = harmonic._EIG_COND_LIMIT
    harmonic._EIG_COND_LIMIT = -1.0  # force the batched numpy.linalg.solve route
    try:
        t_solve, psd_solve = best_of(
            lambda: harmonic_psd(flapping_system(), input_psd, omega, harmonics=N, method="hill")
        )
    finally:
        harmonic._EIG_COND_LIMIT = limit
    print(f"  batched linalg.solve route, N={N}   {t_solve * 1e3:9.1f} ms")
    t_loop, psd_loop = best_of(lambda: loop_psd(flapping_system(), omega, N), repeat=1)
    print(f"  per-frequency Python loop, N={N}    {t_loop * 1e3:9.1f} ms")
    print(f"  ratio loop / harmonic_psd (fixed N)  {t_loop / t_fixed:9.1f} x")
    print(f"  ratio loop / harmonic_psd (auto N)   {t_loop / t_psd:9.1f} x")
    print(f"  ratio loop / default route           {t_loop / t_default:9.1f} x")
    scale = np.max(psd_loop)
    print(f"  max |difference| / max: eig {np.max(np.abs(psd.values - psd_loop)) / scale:.1e}, "
          f"solve {np.max(np.abs(psd_solve.values - psd_loop)) / scale:.1e}, default "
          f"{np.max(np.abs(default.values - psd_loop)) / scale:.1e}")  # fmt: skip

    driven = lambda: flapping_system().series([FirstOrder(0.5).shaping_filter()])  # noqa: E731
    t_cov, cov = best_of(lambda: covariance(driven(), steps=128), label="covariance, 128 steps")
    variance = float(cov.mean_output_variance[0])
    t_ivp, variance_ivp = best_of(lambda: ivp_variance(driven()), repeat=1)
    print("exact mean variance (periodic Lyapunov, 128 azimuth steps)")
    print(f"  rotorrandom covariance             {t_cov * 1e3:9.1f} ms   variance {variance:.12f}")
    print(f"  solve_ivp Lyapunov ODE, 10 revs    {t_ivp * 1e3:9.1f} ms   variance "
          f"{variance_ivp:.12f}")  # fmt: skip
    print(f"  ratio                              {t_ivp / t_cov:9.1f} x")

    t_mono, mono = best_of(lambda: monodromy(driven()), label="monodromy")
    t_mono_ivp, mono_ivp = best_of(lambda: ivp_monodromy(driven()), repeat=1)
    print("monodromy (3 states)")
    print(f"  4th-order Magnus (Gauss nodes)     {t_mono * 1e3:9.1f} ms")
    print(f"  solve_ivp DOP853 rtol 1e-12        {t_mono_ivp * 1e3:9.1f} ms   "
          f"max |difference| {np.max(np.abs(mono - mono_ivp)):.1e}")  # fmt: skip

    t_disc, disc = best_of(lambda: discretize(driven(), 64), label="discretize(64)")
    print(f"discretize(64)                       {t_disc * 1e3:9.1f} ms   "
          f"({disc.substeps} Magnus sub-steps per step)")  # fmt: skip


if __name__ == "__main__":
    thread_comparison(main, "bench_periodic")
