"""Benchmark: exact flapping PSD and variance against a solve_ivp Monte Carlo.

Issue 3 asks: exact PSD on 4096 frequencies and exact variance each well under a
second, and the harmonic method at least 100x faster than a
``scipy.integrate.solve_ivp`` Monte Carlo reaching 1 % accuracy on the variance.

The Monte Carlo cost is measured on a few realisations and extrapolated to the
record length that gives a 1 % standard error, which is itself estimated from the
exact-discretisation ensemble (``rotorrandom.simulate``) of the same system.
Run: ``.venv/bin/python benchmarks/bench_flapping.py``.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.integrate

from _timing import best_of, best_time, thread_comparison
from rotorrandom.flapping import FlappingEquation, flapping_psd, flapping_variance
from rotorrandom.spectra import FirstOrder


def solve_ivp_revolutions(system, revolutions: int, steps_per_rev: int, rng) -> tuple[float, float]:
    """One realisation by solve_ivp with piecewise-constant white noise; returns (time, var)."""
    dt = 2 * np.pi / steps_per_rev
    n = revolutions * steps_per_rev
    noise = rng.standard_normal(n) / np.sqrt(dt)  # unit-intensity white noise, held per step

    def rhs(t, x):
        a, b, _, _ = system.matrices(np.array([t]))
        k = min(int(t / dt), n - 1)
        return a[0].real @ x + b[0].real[:, 0] * noise[k]

    t0 = time.perf_counter()
    sol = scipy.integrate.solve_ivp(rhs, (0, n * dt), np.zeros(system.n_states),
                                    t_eval=np.arange(n) * dt, rtol=1e-6, atol=1e-9,
                                    max_step=dt)
    elapsed = time.perf_counter() - t0
    beta = sol.y[0, steps_per_rev * 20:]
    return elapsed, float(beta.var())


def main() -> None:
    equation = FlappingEquation.from_rotor(4, 0.3)
    spectrum = FirstOrder(bandwidth=0.5)
    omega = np.linspace(0, 5, 4096)
    t_psd = best_time(lambda: flapping_psd(equation, spectrum, omega, method="harmonic"),
                      label="flapping_psd harmonic, 4096 frequencies")
    t_var = best_time(lambda: flapping_variance(equation, spectrum), label="flapping_variance")
    exact = float(flapping_variance(equation, spectrum))
    print(f"exact PSD, 4096 frequencies (harmonic transfer): {t_psd * 1e3:8.1f} ms")
    print(f"exact variance (periodic Lyapunov):             {t_var * 1e3:8.1f} ms")

    # revolutions of record needed for a 1 % standard error on the variance, from the
    # ensemble spread of the exact-discretisation simulator
    from rotorrandom.simulation import simulate

    system = equation.to_periodic_system().series([spectrum.shaping_filter()])
    revs = 200
    t_sim, ens = best_of(lambda: simulate(system, revolutions=revs, realizations=64,
                                          steps_per_rev=64, rng=1),
                         repeat=1, label="simulate, 64 x 200 revs")
    se = float(ens["variance_standard_error"].values.ravel()[0])
    var = float(ens["variance"].values.ravel()[0])
    # SE of the ensemble mean of 64 records of `revs` revolutions -> per-record relative SE
    rel_one = se / var * np.sqrt(64)
    revs_needed = revs * (rel_one / 0.01) ** 2
    print(f"simulate, 64 realisations x {revs} revs: {t_sim:.2f} s")
    print(f"simulated variance {var:.5f} vs exact {exact:.5f}; revolutions for 1 % SE: "
          f"{revs_needed:,.0f}")

    rng = np.random.default_rng(0)
    elapsed, _ = solve_ivp_revolutions(system, 40, 64, rng)
    t_ivp = elapsed / 40 * revs_needed
    print(f"solve_ivp Monte Carlo: {elapsed / 40 * 1e3:.1f} ms per revolution -> "
          f"{t_ivp:,.0f} s for 1 % (extrapolated)")
    print(f"ratio solve_ivp MC / exact variance: {t_ivp / t_var:,.0f}x")
    print(f"ratio solve_ivp MC / exact PSD (4096 freq): {t_ivp / t_psd:,.0f}x")


if __name__ == "__main__":
    thread_comparison(main, "bench_flapping")
