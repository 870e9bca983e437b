"""Timing of rotorrandom.spectra / estimation against what a user would otherwise write.

Run: ``.venv/bin/python benchmarks/bench_spectra.py``. Prints times and ratios
(alternative / ours); no assertions.
"""

from __future__ import annotations

import timeit
import warnings

import numpy as np
import scipy.integrate
import scipy.signal

from _timing import record, thread_comparison
from rotorrandom.estimation import correlation, crossing_counts
from rotorrandom.spectra import Dryden, FirstOrder


def best(fn, number: int = 3, repeat: int = 3) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def report(name: str, ours: float, other: float, other_name: str) -> None:
    if name:
        record(name, ours)
    print(
        f"{name:<44} ours {ours * 1e3:9.3f} ms   {other_name:<26} {other * 1e3:9.3f} ms"
        f"   ratio {other / ours:8.1f}x"
    )


def main() -> None:
    warnings.simplefilter("ignore", scipy.signal.BadCoefficients)  # freqresp via tf
    spec = Dryden(1.0, 300.0, 50.0) + FirstOrder(
        2.0, 0.1, frequency_unit="rad/s", quantity_unit="m/s"
    )
    filt = spec.shaping_filter()
    # 1. variance: Lyapunov on the (spectral-factor) filter vs adaptive quadrature of the PSD
    t_lyap = best(filt.variance, number=50)
    t_quad = best(lambda: scipy.integrate.quad(spec, -np.inf, np.inf, epsrel=1e-10), number=5)
    err = abs(scipy.integrate.quad(spec, -np.inf, np.inf, epsrel=1e-10)[0] - filt.variance())
    report("variance of a 3-state rational spectrum", t_lyap, t_quad, "scipy quad (inf)")
    print(f"{'':<44} |quad - Lyapunov| = {err:.2e}")
    # 2. frequency response on 20000 frequencies: batched solve vs a Python loop, freqresp
    w = np.linspace(0, 50, 20000)

    def loop() -> np.ndarray:
        eye = np.eye(filt.n_states)
        return np.array(
            [(filt.c @ np.linalg.solve(1j * x * eye - filt.a, filt.b))[0, 0] for x in w]
        )

    sys = scipy.signal.StateSpace(filt.a, filt.b, filt.c, filt.d)
    t_ours = best(lambda: filt.transfer(w))
    report("H(i omega) at 20000 frequencies", t_ours, best(loop, number=1), "python loop of solve")
    report("", t_ours, best(lambda: scipy.signal.freqresp(sys, w)), "scipy.signal.freqresp")
    # 3. up-crossings of 100 levels in 1e6 samples: sort/searchsorted vs a boolean per level
    rng = np.random.default_rng(0)
    x = scipy.signal.lfilter([1.0], [1.0, -0.99], rng.standard_normal(1_000_000))
    levels = np.linspace(-20, 20, 100)

    def naive() -> np.ndarray:
        return np.array([np.count_nonzero((x[:-1] < a) & (x[1:] >= a)) for a in levels])

    assert np.array_equal(naive(), crossing_counts(x, levels, 1.0)["count"].values)
    report(
        "crossings, 100 levels, 1e6 samples",
        best(lambda: crossing_counts(x, levels, 1.0), number=1),
        best(naive, number=1),
        "boolean mask per level",
    )
    # 4. Welch PSD in this package's convention vs calling scipy.signal.welch directly
    from rotorrandom.estimation import psd

    report(
        "Welch PSD with bounds, 1e6 samples",
        best(lambda: psd(x, 1.0, segment_length=4096), number=1),
        best(lambda: scipy.signal.welch(x, nperseg=4096), number=1),
        "scipy.signal.welch",
    )
    # 5. autocorrelation, all lags of 2**15 samples: FFT vs np.correlate
    y = x[: 2**15]
    report(
        "autocorrelation, 2**15 samples, all lags",
        best(lambda: correlation(y, sample_rate=1.0), number=3),
        best(lambda: np.correlate(y, y, "full"), number=1),
        "np.correlate (direct)",
    )


if __name__ == "__main__":
    thread_comparison(main, "bench_spectra")
