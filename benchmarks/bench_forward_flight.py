"""Benchmark: the blade in forward flight at real size (issue 11, item 3).

``forward_flight_rms`` for the packaged articulated blade (``articulated`` case:
its blade and its gust) at advance ratio 0.3, as a user calls it:

1. the exact route (all modes, the harmonic-domain periodic Lyapunov equation,
   the default) at 10, 20, 40, 80 elements, and the cost exponent in m fitted
   over 10-80 elements (targets: 40 elements < 5 s, 80 < 60 s);
2. the modal route with 6 hover modes (``modes=6``, with the quasi-static and
   resonant corrections of the discarded modes): its time and its largest relative error in the RMS
   joint moment over the joints against the exact route (target 1 %), the same
   error relative to the largest RMS moment, the joints above 1 %, and the
   fewest modes that meet 1 % at every joint;
3. the previous route, ``covariance_method="magnus"`` (time stepping at the rate of
   the highest mode), where affordable (10 and 20 elements, one BLAS thread only:
   with the default threads on a loaded 2-core machine it took 88 s and 704 s):
   its time, the ratio, and the agreement of the two.

Each time is the best of a few calls on a fresh model (the periodic solvers cache
per system; a new call builds a new system). :func:`_timing.thread_comparison` runs
the whole benchmark at the default BLAS threads and again with one, each beside a busy
process it starts, and prints the ratios of the labelled timings. The Magnus route is
timed in the one-thread run only (with default threads it is the slow route the
issue measured).

Run: ``python -m benchmarks`` or ``.venv/bin/python benchmarks/bench_forward_flight.py``.
"""

from __future__ import annotations

import os
import time

import numpy as np

from _timing import current_run, record, thread_comparison
from rotorrandom.blade import forward_flight_rms
from rotorrandom.cases.bending import load_blade_case

ADVANCE_RATIO = 0.3
ELEMENTS = (10, 20, 40, 80)
MAGNUS_ELEMENTS = (10, 20)
MODES = 6


def timed(fn, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def relative_errors(got, want) -> np.ndarray:
    want = np.asarray(want)
    keep = want > 1e-9 * want.max()  # the hinge moment of the articulated blade is zero
    return np.abs(np.asarray(got)[keep] - want[keep]) / want[keep]


def max_relative_error(got, want) -> float:
    return float(relative_errors(got, want).max())


def modes_for_one_percent(model, gust, exact) -> int:
    for n in range(MODES, model.elements + 1):
        got = forward_flight_rms(model, gust, ADVANCE_RATIO, modes=n)
        if max_relative_error(got.rms_moment, exact.rms_moment) <= 0.01:
            return n
    return model.elements


def run(label: str, magnus: bool) -> None:
    built = load_blade_case("articulated").build()
    blade, gust = built.blade, built.gust_spectrum
    print(f"\n== {label} ==")
    print(" m   exact [s]  modes=6 [s]  6 modes: max rel err  /max moment  joints>1%  "
          "modes for 1%  magnus [s]  ratio  |exact-magnus|/exact")
    times = []
    for m in ELEMENTS:
        repeat = 3 if m <= 20 else 1

        def exact(m=m):
            return forward_flight_rms(blade.discretize(m), gust, ADVANCE_RATIO)

        def modal(m=m):
            return forward_flight_rms(blade.discretize(m), gust, ADVANCE_RATIO, modes=MODES)

        t_exact, ref = timed(exact, repeat)
        t_modal, trunc = timed(modal, 3)
        record(f"forward_flight_rms exact, {m} elements", t_exact)
        record(f"forward_flight_rms modes=6, {m} elements", t_modal)
        rel = relative_errors(trunc.rms_moment, ref.rms_moment)
        moment = ref.rms_moment.values
        of_max = float(np.max(np.abs(trunc.rms_moment.values - moment)) / moment.max())
        need = modes_for_one_percent(blade.discretize(m), gust, ref)
        times.append(t_exact)
        line = (f"{m:3d}  {t_exact:9.2f}  {t_modal:11.3f}  {rel.max():19.2e}  {of_max:11.2e}  "
                f"{int(np.sum(rel > 0.01)):6d}/{rel.size:<3d} {need:11d}")
        if magnus and m in MAGNUS_ELEMENTS:
            t_mag, mag = timed(
                lambda m=m: forward_flight_rms(
                    blade.discretize(m), gust, ADVANCE_RATIO, covariance_method="magnus"
                ),
                1,
            )
            agree = max(
                max_relative_error(ref.rms_moment, mag.rms_moment),
                max_relative_error(ref.rms_deflection, mag.rms_deflection),
            )
            line += f"  {t_mag:10.2f}  {t_mag / t_exact:5.1f}  {agree:.1e}"
        print(line, flush=True)
    slope = np.polyfit(np.log(ELEMENTS), np.log(times), 1)[0]
    print(f"cost exponent in m (least squares, {ELEMENTS[0]}-{ELEMENTS[-1]} elements): "
          f"{slope:.2f}")
    print(f"targets: 40 elements {times[2]:.1f} s (< 5 s), 80 elements {times[3]:.1f} s (< 60 s)")


def main() -> None:
    label = current_run() or "this run"
    print(f"forward_flight_rms, articulated case, mu = {ADVANCE_RATIO}; load "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    run(f"{label} BLAS threads", magnus=label == "one")


if __name__ == "__main__":
    thread_comparison(main, "bench_forward_flight")
