"""Benchmark: the public ``bending_response`` of a 100-element blade against a user's loop.

Issue 11 item 2: ``bending_response(model, loads, omega, method="admittance")`` for
the packaged articulated blade (``load_blade_case("articulated")``, Dryden gust,
full spanwise correlation) at 100 elements, returning the PSDs of deflection,
moment and stress plus every RMS value and crossing rate, must be no slower than
the loop a user would otherwise write for the deflection PSDs alone: per frequency
the dynamic stiffness ``k - w^2 m + i w c``, one ``numpy.linalg.solve`` against the
load cross-spectral factor ``G`` (``S^f = S_w G G^T``), and the diagonal
``S_w |Z^-1 G|^2`` kept.

Both run at the default BLAS threads (what a user gets) and, for the loop, also
with one BLAS thread (``threadpoolctl``, the best a user could do by hand); every
timing twice (the machine is shared; ``uptime`` is printed). Peak memory is the
``ru_maxrss`` of a fresh subprocess per call (imports included, printed apart);
with whole cross-spectral matrices asked for (``csd=True``), the memory is stated
(at 4096 frequencies about 2 GB: ``3 n m^2`` complex numbers are 1875 MB).
Also: the two mean-square routes of the public call (exact Lyapunov, the default
here, and ``mean_square="quadrature"``), time and agreement.
Run: ``.venv/bin/python benchmarks/bench_response.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
from threadpoolctl import threadpool_limits

from _timing import thread_comparison
from rotorrandom import bending_response
from rotorrandom.cases.bending import load_blade_case

M = 100
FREQUENCIES = (4096, 512)
CASE = "articulated"
OMEGA_MAX_PER_REV = 12.0  # the bending study's PSD axis


def setup(elements: int = M) -> tuple[object, object]:
    """The packaged case's model and loads."""
    case = load_blade_case(CASE)
    model = case.build().blade.discretize(elements)
    return model, case.loads(model)


def axis(model: object, n: int) -> np.ndarray:
    """``n`` frequencies from 0 to 12 Omega [rad/s]."""
    return model.rotor_speed * np.linspace(0.0, OMEGA_MAX_PER_REV, n)


def user_loop(model: object, loads: object, omega: np.ndarray) -> np.ndarray:
    """The user's alternative: per-frequency solve against the load factor, diagonal kept."""
    mass, damping, stiffness = model.mass, model.damping, model.stiffness
    factor = loads.force_factor()  # S^f(w) = S_w(w) G G^T
    gust = loads.gust_psd(omega)
    out = np.empty((omega.size, factor.shape[0]))
    for i, w in enumerate(omega):
        Y = np.linalg.solve(stiffness - w**2 * mass + 1j * w * damping, factor)
        out[i] = gust[i] * np.sum(Y.real**2 + Y.imag**2, axis=1)
    return out


def timed(fn, repeat: int = 2) -> tuple[list[float], object]:
    """Wall times of ``repeat`` calls and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


_CHILD = """
import resource, sys, tracemalloc
sys.path[:0] = {path!r}
from bench_response import setup, axis
from rotorrandom import bending_response
model, loads = setup()
omega = axis(model, {n})
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
tracemalloc.start()
ds = bending_response(model, loads, omega, method="admittance", {kwargs})
traced = tracemalloc.get_traced_memory()[1]
print(before, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, ds.nbytes, traced)
"""


def peak_memory(n: int, kwargs: str = "") -> tuple[float, float, float, float]:
    """(MB after imports and setup, peak MB, MB of the returned Dataset, peak MB the call
    allocated by tracemalloc) in a subprocess."""
    code = _CHILD.format(path=[os.path.dirname(os.path.abspath(__file__)), *sys.path],
                         n=n, kwargs=kwargs)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    before, peak, nbytes, traced = (float(x) for x in out)
    return before / 1024, peak / 1024, nbytes / 2**20, traced / 2**20  # maxrss in KiB


def fmt(times: list[float]) -> str:
    return ", ".join(f"{t:6.2f}" for t in times) + " s"


def main() -> None:
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f} "
          f"(1, 5, 15 min) on {os.cpu_count()} cores")
    model, loads = setup()
    print(f"case {CASE!r}, {M} elements, gust {type(loads.gust_spectrum).__name__}, "
          f"correlation {loads.correlation!r} (force factor rank {loads.force_factor().shape[1]})")
    for n in FREQUENCIES:
        omega = axis(model, n)
        t_pub, ds = timed(lambda omega=omega: bending_response(model, loads, omega,
                                                                method="admittance"))
        t_loop, ref = timed(lambda omega=omega: user_loop(model, loads, omega))
        with threadpool_limits(limits=1, user_api="blas"):
            t_loop1, _ = timed(lambda omega=omega: user_loop(model, loads, omega))
        assert {"deflection_psd", "moment_psd", "stress_psd", "rms_moment"} <= set(ds)
        diff = np.max(np.abs(ds.deflection_psd.values - ref)) / np.max(ref)
        print(f"{n} frequencies:")
        print(f"  bending_response (PSDs of deflection, moment, stress + RMS, route "
              f"{ds.attrs['route']!r}): {fmt(t_pub)}")
        print(f"  user loop, deflection PSDs only, default threads: {fmt(t_loop)}  "
              f"ratio loop/public {min(t_loop) / min(t_pub):5.1f}x")
        print(f"  user loop, deflection PSDs only, one BLAS thread: {fmt(t_loop1)}  "
              f"ratio loop/public {min(t_loop1) / min(t_pub):5.1f}x")
        print(f"  max |PSD difference| / max PSD: {diff:.1e}")

    print("peak memory (ru_maxrss of a fresh process; imports and model first):")
    for n, kwargs, label in (
        (4096, "", "PSDs + RMS"),
        (4096, "csd_stations=[2.0, 5.0, 8.0]", "with csd_stations (3 radii)"),
        (512, "csd=True", "with csd=True (whole matrices)"),
        (4096, "csd=True", "with csd=True (whole matrices)"),
    ):
        before, peak, nbytes, traced = peak_memory(n, kwargs)
        print(f"  {n} frequencies, {label:31s}: process peak {peak:5.0f} MB (after setup "
              f"{before:4.0f} MB), the call's own peak {traced:6.1f} MB, result {nbytes:6.1f} MB")
    whole = 3 * 4096 * M * M * 16 / 2**20
    print(f"  (4096 frequencies with csd=True: the 3 matrices alone are {whole:.0f} MB, "
          "3 n m^2 complex)")

    t_lyap, exact = timed(lambda: bending_response(model, loads, spectra=False))
    t_quad, quad = timed(
        lambda: bending_response(model, loads, spectra=False, mean_square="quadrature"), 1
    )
    keep = exact.rms_moment.values > 0
    err = max(
        np.max(np.abs(quad.rms_deflection.values / exact.rms_deflection.values - 1)),
        np.max(np.abs(quad.rms_moment.values[keep] / exact.rms_moment.values[keep] - 1)),
    )
    print(f"mean squares alone ({M} elements):")
    print(f"  route 'periodic-lyapunov' ({exact.attrs['states']} states): {fmt(t_lyap)}")
    print(f"  route 'quadrature' ({quad.attrs['quadrature_points']} points): {fmt(t_quad)}  "
          f"ratio {min(t_quad) / min(t_lyap):5.1f}x; max relative RMS difference {err:.1e}")


if __name__ == "__main__":
    thread_comparison(main, "bench_response")
