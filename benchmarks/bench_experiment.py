"""Benchmark: Section 5 experiment tools -- rig response, identification matrix, file formats.

1. The rig's periodic response: exact frequency-domain steady state with the
   harmonic transfer functions (one batched solve, FFT) against time stepping the
   teeter equation with ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-9), the way a
   user would otherwise simulate it; accuracy on the same input record (the
   solve_ivp run covers two periods of the periodic input and is compared on the
   second, after the transient has decayed; its input is the record's cubic spline).
2. The identification matrix: all hat basis functions at once through
   ``harmonic_transfer`` against one ``flapping_psd(..., method="harmonic")`` call per
   basis function.
3. Writing and reading a 500-revolution rig record: NetCDF, CSV, UFF 58 binary and ASCII.

Run: ``.venv/bin/python benchmarks/bench_experiment.py``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline

from _timing import best_of, thread_comparison


def bench_rig_response() -> None:
    from rotorrandom.experiment.virtual_rig import _teeter_response
    from rotorrandom.flapping import TeeterRotor

    revs, per_rev, psi0 = 50, 32, 0.7
    rotor = TeeterRotor(6.0, 0.8)
    rng = np.random.default_rng(0)
    m = revs * per_rev
    # a smooth periodic input: random Fourier series up to 4/rev
    spec = np.zeros((m, 2), complex)
    k = np.arange(1, 4 * revs)
    spec[k] = rng.normal(size=(k.size, 2)) + 1j * rng.normal(size=(k.size, 2))
    spec[-k] = np.conj(spec[k])
    u = np.fft.ifft(spec, axis=0).real
    t_fd, y_fd = best_of(lambda: _teeter_response(rotor, u, revs, psi0, 8), repeat=3,
                         label="rig response (harmonic transfer + FFT)")

    system = rotor.to_periodic_system()
    psi = psi0 + 2 * np.pi * np.arange(2 * m + 1) / per_rev
    spline = make_interp_spline(psi, np.vstack([u, u, u[:1]]), k=3)

    def rhs(t, x):
        a, b, _, _ = system.matrices(np.array([t]))
        return (a[0].real @ x) + (b[0].real @ spline(t))

    def run():
        return solve_ivp(rhs, (psi0, psi[-1]), [0.0, 0.0], t_eval=psi[m:2 * m], rtol=1e-9,
                         atol=1e-12)

    t_td, sol = best_of(run, repeat=1)
    err = np.max(np.abs(sol.y[0] - y_fd[:, 0])) / np.max(np.abs(y_fd[:, 0]))
    print(f"rig response, {revs} revs x {per_rev}/rev: harmonic transfer + FFT {t_fd * 1e3:.1f} ms;"
          f" solve_ivp (2 periods) {t_td:.2f} s; ratio {t_td / t_fd:.0f}x; "
          f"max difference {err:.1e} of max |beta|")


def bench_matrix() -> None:
    from rotorrandom.experiment.response_basis import hat_basis, response_matrix
    from rotorrandom.flapping import FlappingEquation, flapping_psd

    eq = FlappingEquation.from_rotor(6.0, 0.3)
    w = np.arange(1, 65) * 0.0625
    nodes = np.linspace(0.0, 4.0, 33)
    t_vec, m = best_of(lambda: response_matrix(eq, w, nodes, "harmonic"), repeat=3,
                       label="identification matrix, vectorised")

    def loop():
        return np.stack([flapping_psd(eq, hat_basis(nodes, k), w).values
                         for k in range(nodes.size)], axis=-1)

    t_loop, direct = best_of(loop, repeat=1)
    err = np.max(np.abs(m.values[0, :, 0] - direct)) / np.max(np.abs(direct))
    print(f"identification matrix, 64 frequencies x 33 hats: vectorised {t_vec * 1e3:.0f} ms; "
          f"flapping_psd per hat {t_loop * 1e3:.0f} ms; ratio {t_loop / t_vec:.1f}x; "
          f"max difference {err:.1e}")


def bench_formats() -> None:
    from rotorrandom.cases.rig import RigCase
    from rotorrandom.experiment.formats import read_records, write_records
    from rotorrandom.experiment.virtual_rig import run_rig

    t_rig, record = best_of(lambda: run_rig(RigCase()), repeat=1, label="run_rig (synthesis)")
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for name, kw in (("r.nc", {}), ("r.csv", {}), ("r.uff", {"binary": True}),
                         ("a.uff", {"binary": False})):
            path = Path(tmp) / name
            t_w, _ = best_of(lambda p=path, k=kw: write_records(record, p, **k))
            t_r, _ = best_of(lambda p=path: read_records(p))
            rows.append((name, None, t_w, t_r, path.stat().st_size / 1e6))
    n = record.sizes["time"]
    print(f"run_rig (default rig case, synthesis): {t_rig:.2f} s")
    print(f"record of {n} samples x {len(record.data_vars)} channels:")
    for name, _, t_w, t_r, size in rows:
        label = {"r.nc": "NetCDF", "r.csv": "CSV", "r.uff": "UFF58 binary", "a.uff": "UFF58 ASCII"}
        print(f"  {label[name]:>13}: write {t_w * 1e3:7.0f} ms, read {t_r * 1e3:7.0f} ms, "
              f"{size:6.2f} MB")


def main() -> None:
    bench_rig_response()
    bench_matrix()
    bench_formats()


if __name__ == "__main__":
    thread_comparison(main, "bench_experiment")
