"""Benchmark: ``rotorrandom simulate``'s study at its defaults (articulated blade, 20 elements,
200 revolutions, 256 samples per rev, hover) against what a user would otherwise write.

The alternative: a gust record by the spectral representation
(:func:`rotorrandom.simulation.gaussian_record`, FFT) fed to ``scipy.signal.lsim`` of the
blade's state space (the blade part of :func:`rotorrandom.response.rms.augmented_system`,
gust as input, linear interpolation of the input between samples). Both are timed at the
same record; the RMS root moment of each is printed beside the exact (Lyapunov) value,
with the study's sampling standard error.

Run: ``.venv/bin/python benchmarks/bench_time_series.py``
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.signal

from _timing import best_of, thread_comparison
from rotorrandom.response.rms import augmented_system
from rotorrandom.simulation import gaussian_record
from rotorrandom.studies.bending import read_blade_case
from rotorrandom.studies.time_series import time_series_study


def lsim_root_moment(revolutions: int, steps_per_rev: int, seed: int) -> np.ndarray:
    """The root-moment record the conventional way: FFT gust record, then lsim."""
    schema = read_blade_case("articulated")
    built = schema.build()
    model = built.blade.discretize(schema.bending_elements)
    loads = schema.loads(model)
    A, _, to_y, _ = augmented_system(model, loads)
    N = to_y.shape[1]
    a = A[: 2 * N, : 2 * N]
    g_col = A[: 2 * N, 2 * N:]  # the gust (filter output c x_f, c = 1) enters here
    carries = np.abs(model.moment_matrix).sum(axis=1) > 0
    row = (model.moment_matrix @ to_y)[int(np.argmax(carries))]
    c = np.concatenate([row, np.zeros(N)])[None]
    omega = float(model.rotor_speed)
    rate = steps_per_rev * omega / (2 * np.pi)
    gust = gaussian_record(built.gust_spectrum, revolutions * 2 * np.pi / omega, rate, seed)
    _, y, _ = scipy.signal.lsim((a, g_col, c, np.zeros((1, 1))), gust.values, gust["time"].values)
    return y


def main() -> None:
    time_series_study("articulated", revolutions=4, elements=4)  # warm-up (imports)
    ours, ds = best_of(lambda: time_series_study("articulated", revolutions=200), repeat=2,
                       label="time_series_study, articulated defaults")
    steps, revs = int(ds.attrs["steps_per_rev"]), int(ds.attrs["revolutions"])
    # the innermost joint that carries a moment (a hinge carries none), as lsim's row below
    root = next(c for c in ds.attrs["channels"].split() if c.startswith("moment_r"))
    exact = float(ds[f"{root}_exact_rms"])
    print(f"time_series_study: {ds.attrs['elements']} elements, {revs} revs x {steps} "
          f"steps/rev, {len(ds.attrs['channels'].split())} channel kinds: {ours:.2f} s; RMS "
          f"moment at the innermost carrying joint ({root}) {float(ds[f'{root}_rms']):.4g} +- "
          f"{float(ds[f'{root}_rms_standard_error']):.2g} N m (exact {exact:.4g})")
    start = time.perf_counter()
    y = lsim_root_moment(revs, steps, 1)
    theirs = time.perf_counter() - start
    print(f"gaussian_record + scipy.signal.lsim, root moment only: {theirs:.2f} s; RMS "
          f"{np.sqrt(np.mean(y**2)):.4g} N m")
    print(f"  ratio lsim / study: {theirs / ours:.2f}x (the study writes every channel, "
          "with exact RMS and errors; lsim interpolates the gust between samples)")


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        thread_comparison(main, "bench_time_series")
