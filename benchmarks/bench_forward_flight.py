"""Benchmark: the blade in forward flight at real size (issues 11 and 27).

``forward_flight_rms`` for the packaged articulated blade (``articulated`` case:
its blade and its gust) at advance ratio 0.3 with reverse flow, as a user calls it:

1. the default route (``covariance_method="auto"``: the Floquet factorisation, which
   for this stiff system comes from the slow-fast decoupling of
   ``periodic/decoupling.py``) against the previous default, the harmonic-domain
   periodic Lyapunov equation (``"spectral"``), at 10, 20, 40, 80 elements: times,
   ratio, agreement, and the cost exponent in m of both (issue 27's targets: 40
   elements < 2 s, 80 < 20 s);
2. at mu = 0.8, 20 and 40 elements, the same pair (target 40 elements < 5 s);
3. the modal route with 6 hover modes (``modes=6``, with the quasi-static and
   resonant corrections of the discarded modes): its time and its largest relative
   error in the RMS joint moment against the exact route (target 1 %).

``--quick``: 10 and 20 elements, mu = 0.3 only. Each time is one call on a fresh
model with the caches shared between systems emptied (the periodic solvers cache per
system, and the Floquet factors and Hill rates per state matrix).
:func:`_timing.thread_comparison` runs the whole benchmark at the default BLAS
threads and with one, alternated, each beside
a busy process it starts, and prints the ratios of the labelled timings.

Run: ``python -m benchmarks`` or ``.venv/bin/python benchmarks/bench_forward_flight.py``.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from _timing import current_run, record, thread_comparison
from rotorrandom.blade import forward_flight_rms
from rotorrandom.cases.bending import load_blade_case
from rotorrandom.periodic import floquet, floquet_factor

ADVANCE_RATIO = 0.3
ELEMENTS = (10, 20, 40, 80)
QUICK_ELEMENTS = (10, 20)
HIGH_MU_ELEMENTS = (20, 40)
MODES = 6


def relative_errors(got, want) -> np.ndarray:
    want = np.asarray(want)
    keep = want > 1e-9 * want.max()  # the hinge moment of the articulated blade is zero
    return np.abs(np.asarray(got)[keep] - want[keep]) / want[keep]


def forget_shared_factors() -> None:
    """Empty the caches shared between systems with the same A (a timed call must
    compute its Floquet factors and Hill rate afresh, as a new flight condition does)."""
    floquet_factor._SHARED.clear()
    floquet._HILL_SHARED.clear()


def timed_call(blade, gust, m: int, mu: float, **kwargs):
    forget_shared_factors()
    t0, c0 = time.perf_counter(), time.process_time()
    out = forward_flight_rms(blade.discretize(m), gust, mu, **kwargs)
    return time.perf_counter() - t0, time.process_time() - c0, out


def agreement(got, want) -> float:
    """Largest difference over RMS deflections and moments, relative to each one's peak."""
    worst = 0.0
    for name in ("rms_deflection", "rms_moment"):
        x, y = np.asarray(got[name]), np.asarray(want[name])
        worst = max(worst, float(np.abs(x - y).max() / np.abs(y).max()))
    return worst


def run(label: str, elements: tuple[int, ...], high_mu: tuple[int, ...]) -> None:
    built = load_blade_case("articulated").build()
    blade, gust = built.blade, built.gust_spectrum
    print(f"\n== {label} ==")
    print(" mu    m  default [s] (cpu)  route     spectral [s] (cpu)  ratio  agreement  "
          "modes=6 [s]  6 modes: max rel err")
    for mu, sizes in ((ADVANCE_RATIO, elements), (0.8, high_mu)):
        times, previous = [], []
        for m in sizes:
            wall, cpu, ref = timed_call(blade, gust, m, mu)
            s_wall, s_cpu, spec = timed_call(blade, gust, m, mu, covariance_method="spectral")
            record(f"forward_flight_rms default, mu = {mu}, {m} elements", wall)
            record(f"forward_flight_rms spectral, mu = {mu}, {m} elements", s_wall)
            route = ref.attrs["covariance_method"]
            line = (f"{mu:3.1f}  {m:3d}  {wall:7.2f} ({cpu:6.2f})  {route:8s}"
                    f"  {s_wall:8.2f} ({s_cpu:6.2f})  {s_wall / wall:5.1f}"
                    f"  {agreement(ref, spec):.1e}")
            if mu == ADVANCE_RATIO:
                m_wall, _, trunc = timed_call(blade, gust, m, mu, modes=MODES)
                record(f"forward_flight_rms modes=6, {m} elements", m_wall)
                rel = relative_errors(trunc.rms_moment, ref.rms_moment)
                line += f"  {m_wall:10.3f}  {rel.max():.2e}"
            print(line, flush=True)
            times.append(wall)
            previous.append(s_wall)
        if len(sizes) > 2:
            slope = np.polyfit(np.log(sizes), np.log(times), 1)[0]
            slope_s = np.polyfit(np.log(sizes), np.log(previous), 1)[0]
            print(f"cost exponent in m, mu = {mu} ({sizes[0]}-{sizes[-1]} elements): default "
                  f"{slope:.2f}, spectral {slope_s:.2f}")


def main() -> None:
    label = current_run() or "this run"
    quick = "--quick" in sys.argv
    print(f"forward_flight_rms, articulated case, reverse flow; load "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    run(f"{label} BLAS threads", QUICK_ELEMENTS if quick else ELEMENTS,
        () if quick else HIGH_MU_ELEMENTS)


if __name__ == "__main__":
    thread_comparison(main, "bench_forward_flight")
