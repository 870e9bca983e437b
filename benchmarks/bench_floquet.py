"""Benchmark: the Floquet factorisation against the Hill and harmonic-Lyapunov routes.

The packaged articulated blade in forward flight (strip theory with reverse flow,
first-order gust filter appended), the system of ``rotorrandom fatigue`` and
``bending --advance-ratio``:

- the time-averaged PSD of every output on 2048 frequencies (0-40/rev) by the
  Floquet factorisation (pole-residue form, ``harmonic_psd(method="floquet")``)
  against the Hill matrix's eigen-decomposition at 4K harmonics
  (``method="hill"``, the route of issue 14's fatigue), with their largest
  difference relative to the peak;
- the periodic covariance by the factorisation (``covariance(method="floquet")``)
  against the harmonic-domain Lyapunov solve (``method="spectral"``, GMRES);
- the cost exponent in the number of elements of the Floquet PSD;
- the bending study's PSD under the gust spectrum (20 elements, mu = 0.8, 600
  frequencies): the gust's shaping filter in series and the pole-residue form
  (the default) against the side-band rows under the spectrum, each factorised afresh;
- ``floquet_factor.side_band_rows`` of the 20-element blade at mu = 0.8 on 120
  frequencies, the correlation over r by FFT (``fft=True``) against the dense product
  (``fft=False``, the former route), after one shared factorisation.

Each route on a freshly built system (no cached factors), one call each (the Hill
route at 20 elements takes minutes). Run: ``.venv/bin/python benchmarks/bench_floquet.py``
(``--quick``: 8 elements only).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from _timing import thread_comparison
from rotorrandom.blade.forward_flight import forward_flight_system
from rotorrandom.periodic import covariance, floquet_factor, harmonic_psd
from rotorrandom.studies.bending import read_blade_case
from rotorrandom.studies.forward_flight import _with_stress

WHITE = 1.0 / (2 * np.pi)


def driven_system(elements: int, mu: float):
    built = read_blade_case("articulated").build()
    model = built.blade.discretize(elements)
    system = _with_stress(
        forward_flight_system(model, mu, modes=model.elements, input="gust",
                              reverse_flow=True, theory="strip"),
        model,
    )
    gust = built.gust_spectrum.to_azimuth(float(model.rotor_speed))
    return system.series([gust.shaping_filter()])


def timed(fn):
    floquet_factor._SHARED.clear()  # factorisations are shared by state matrix: time afresh
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def white(w):
    return np.full(np.shape(w), WHITE)


def compare(elements: int, mu: float, hill: bool) -> None:
    omega = np.linspace(0.0, 40.0, 2048)
    t_fast, fast = timed(lambda: harmonic_psd(driven_system(elements, mu), white, omega,
                                              method="floquet", diagonal=True))
    line = (f"{elements:3d} elements, mu = {mu}: PSD 2048 freq  floquet {t_fast:7.2f} s "
            f"(L = {fast.attrs['harmonics'] // 2})")
    if hill:
        system = driven_system(elements, mu)
        t_hill, ref = timed(lambda: harmonic_psd(system, white, omega,
                                                 harmonics=4 * system.harmonics,
                                                 method="hill", diagonal=True))
        diff = float(np.max(np.abs(fast.values - ref.values)) / np.max(np.abs(ref.values)))
        line += f"  hill {t_hill:7.2f} s  ratio {t_hill / t_fast:6.1f}  diff/peak {diff:.1e}"
    print(line, flush=True)
    t_cov, cov = timed(lambda: covariance(driven_system(elements, mu), steps=64,
                                          method="floquet"))
    t_spec, spec = timed(lambda: covariance(driven_system(elements, mu), steps=64,
                                            method="spectral"))
    ref = spec.output_variance.values
    diff = float(np.max(np.abs(cov.output_variance.values - ref)) / np.max(ref))
    print(f"{'':27s}covariance  floquet {t_cov:7.2f} s  spectral {t_spec:7.2f} s  ratio "
          f"{t_spec / t_cov:6.1f}  diff/peak {diff:.1e}", flush=True)


def side_band_rows_fft(elements: int = 20, mu: float = 0.8) -> None:
    system = driven_system(elements, mu)
    floquet_factor.modal_coefficients(system)  # the factorisation, shared by both
    omega = np.linspace(0.0, 10.0, 120)
    best, rows = {}, {}
    for _ in range(2):
        for name, flag in (("dense", False), ("fft", True)):
            t0 = time.perf_counter()
            rows[name], _ = floquet_factor.side_band_rows(system, omega, fft=flag)
            best[name] = min(best.get(name, np.inf), time.perf_counter() - t0)
    scale = np.abs(rows["dense"]).max(axis=(1, 2))
    diff = float((np.abs(rows["fft"] - rows["dense"]).max(axis=(1, 2)) / scale).max())
    print(f"side_band_rows {elements} elements, mu = {mu}, 120 freq: fft {best['fft']:.2f} s  "
          f"dense {best['dense']:.2f} s  ratio {best['dense'] / best['fft']:.1f}  "
          f"diff/row peak {diff:.1e}", flush=True)


def coloured_input_forms(elements: int = 20, mu: float = 0.8) -> None:
    """The bending study's PSD (600 freq, first-order gust as a spectrum): the shaping
    filter in series and the pole-residue form (default) against the side-band rows
    under the spectrum (the former route), each on its own fresh factorisation."""
    from rotorrandom.periodic.harmonic import _psd_from_rows

    built = read_blade_case("articulated").build()
    model = built.blade.discretize(elements)
    system = _with_stress(forward_flight_system(model, mu, modes=model.elements, input="gust",
                                                reverse_flow=True, theory="strip"), model)
    spectrum = built.gust_spectrum.to_azimuth(float(model.rotor_speed))
    omega = np.linspace(0.0, 10.0, 600)
    t_fast, fast = timed(lambda: harmonic_psd(system, spectrum, omega, diagonal=True))

    def side_bands():
        rows, N = floquet_factor.side_band_rows(system, omega, 1e-10)
        psd = _psd_from_rows(system, spectrum, omega, rows, N)
        return np.real(np.diagonal(psd, axis1=1, axis2=2))

    t_rows, rows = timed(side_bands)
    diff = float(np.max(np.abs(fast.values - rows)) / np.max(np.abs(rows)))
    print(f"coloured input, {elements} elements, mu = {mu}, 600 freq: "
          f"{fast.attrs['floquet_form']} {t_fast:.2f} s  side bands {t_rows:.2f} s  ratio "
          f"{t_rows / t_fast:.1f}  diff/peak {diff:.1e}", flush=True)


def main() -> None:
    quick = "--quick" in sys.argv
    if quick:
        compare(8, 0.3, hill=True)
        side_band_rows_fft(8)
        coloured_input_forms(8, 0.3)
        return
    side_band_rows_fft()
    coloured_input_forms()
    compare(8, 0.3, hill=True)
    compare(20, 0.3, hill=True)
    compare(20, 0.8, hill=False)
    times = []
    for elements in (10, 20, 40):
        t, _ = timed(lambda e=elements: harmonic_psd(driven_system(e, 0.3), white,
                                                     np.linspace(0, 40, 2048),
                                                     method="floquet", diagonal=True))
        times.append(t)
    slope = np.polyfit(np.log([10, 20, 40]), np.log(times), 1)[0]
    print(f"Floquet PSD at 10, 20, 40 elements: {', '.join(f'{t:.2f}' for t in times)} s; "
          f"cost exponent in m: {slope:.2f}", flush=True)


if __name__ == "__main__":
    if "--threads" in sys.argv:
        thread_comparison(main)
    else:
        main()
