"""Benchmark: flapping ensemble, 1000 realisations x 500 revolutions x 64 steps per rev.

Compares :func:`rotorrandom.simulate` with what a user would otherwise write: an
input record per realisation (here from :func:`rotorrandom.simulation.gaussian_record`)
and ``scipy.integrate.solve_ivp`` (RK45, max_step = one output step, input
interpolated linearly) per realisation. solve_ivp is timed on a few short
realisations and extrapolated linearly in (realisations x revolutions) — stated
in the output. Then the scaling of ``simulate(client=...)`` with 1 and 2 dask
workers (LocalCluster, processes), cluster start-up excluded.

Run: ``.venv/bin/python benchmarks/bench_simulate.py [--quick]``
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np
import scipy.integrate

from _timing import record, thread_comparison
from rotorrandom.flapping import FlappingEquation
from rotorrandom.periodic import covariance
from rotorrandom.simulation import gaussian_record, simulate
from rotorrandom.spectra import FirstOrder


def solve_ivp_realization(equation, spectrum, revolutions, steps_per_rev, seed):
    """One realisation the conventional way: sample alpha(t), integrate eq. 3.1.1 with RK45."""
    rate = steps_per_rev / (2 * np.pi)
    alpha = gaussian_record(spectrum, 2 * np.pi * revolutions, rate, seed)
    t = alpha["time"].values
    a = alpha.values
    g = equation

    def rhs(time_, y):
        u = np.interp(time_, t, a)
        s = np.sin(time_)
        c = np.cos(time_)
        damping = g.c1 + g.a1 * s
        stiffness = g.c2 + g.a2 * c
        return [y[1], -damping * y[1] - stiffness * y[0] + (g.c3 + g.a3 * s) * u]

    h = t[1] - t[0]
    sol = scipy.integrate.solve_ivp(rhs, (t[0], t[-1]), [0.0, 0.0], t_eval=t, max_step=h,
                                    rtol=1e-6, atol=1e-9)
    return sol.y[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller ensemble (100 x 100)")
    args = parser.parse_args()
    realizations, revolutions, steps = (100, 100, 64) if args.quick else (1000, 500, 64)
    equation = FlappingEquation.from_rotor(4.0, 0.3)
    spectrum = FirstOrder(bandwidth=0.5)
    system = equation.to_periodic_system()

    simulate(system, [spectrum], revolutions=16, realizations=8, rng=0)  # warm-up
    start, cpu = time.perf_counter(), time.process_time()
    ds = simulate(system, [spectrum], revolutions=revolutions, realizations=realizations,
                  steps_per_rev=steps, rng=1)
    ours, cpu = time.perf_counter() - start, time.process_time() - cpu
    record(f"simulate, {realizations} x {revolutions} revs", ours)
    exact = float(covariance(system.series([spectrum.shaping_filter()]))["mean_output_variance"]
                  .values.ravel()[0])
    print(f"simulate: {realizations} realisations x {revolutions} revs x {steps} steps/rev: "
          f"{ours:.2f} s wall, {cpu:.2f} s CPU "
          f"({realizations * revolutions * steps / ours / 1e6:.1f} M realisation-steps/s); "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  variance {float(ds.variance[0]):.5f} +- {float(ds.variance_standard_error[0]):.5f}"
          f" (exact periodic Lyapunov {exact:.5f})")

    sample_real, sample_revs = 3, 20
    start = time.perf_counter()
    for seed in range(sample_real):
        solve_ivp_realization(equation, spectrum, sample_revs, steps, seed)
    per_rev = (time.perf_counter() - start) / (sample_real * sample_revs)
    baseline = per_rev * realizations * revolutions
    print(f"solve_ivp (RK45, max_step = 2 pi/{steps}): timed {sample_real} realisations x "
          f"{sample_revs} revs, extrapolated linearly to {realizations} x {revolutions}: "
          f"{baseline:.0f} s")
    print(f"  speed-up of simulate over solve_ivp: {baseline / ours:.0f}x")

    from distributed import Client, LocalCluster

    timings = {}
    for workers in (1, 2):
        with (
            LocalCluster(n_workers=workers, processes=True, threads_per_worker=1,
                         dashboard_address=None, host="127.0.0.1") as cluster,
            Client(cluster) as client,
        ):
            simulate(system, [spectrum], revolutions=16, realizations=8, rng=0, client=client)
            start = time.perf_counter()
            simulate(system, [spectrum], revolutions=revolutions, realizations=realizations,
                     steps_per_rev=steps, rng=1, client=client)
            timings[workers] = time.perf_counter() - start
            record(f"simulate on a LocalCluster, {workers} worker(s)", timings[workers])
        print(f"dask LocalCluster, {workers} worker(s): {timings[workers]:.2f} s")
    print(f"  scaling 1 -> 2 workers: {timings[1] / timings[2]:.2f}x "
          "(machine shared with other jobs; 2 cores at most)")


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        thread_comparison(main, "bench_simulate")
