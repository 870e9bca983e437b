"""Benchmark: random flap-bending spectra and RMS values of a 100-element blade.

Issue 5 asks, for 100 elements, 4096 frequencies and a full input matrix
(exponential spanwise coherence, rank 100):

1. time of the batched admittance spectra ``S^y = H* S^f H^T`` (eq. 4.2.5) and the
   ratio against (a) a per-frequency ``numpy.linalg.solve`` loop and (b)
   python-control's ``frequency_response`` of the same state-space system (plus the
   same sandwich products), and the fraction of the machine's matrix-multiply
   throughput the batched computation reaches (a large numpy matmul, same run);
2. ``bending_rms`` (one Lyapunov equation) against integrating the per-frequency loop
   over the same quadrature grid, i.e. to the same accuracy (about 1e-9).

The spectra are computed in chunks of 16 frequencies (cache-sized, as the package
does; a full 4096 x 100 x 100 complex array is 650 MB) and only their diagonals
kept, for every method alike. Also timed: the low-rank path the package takes for
a gust uniform over the span (``S^f = s g g^T``).
The per-frequency loops and python-control are timed on a subset of the frequencies
and scaled linearly (their cost is the same at every frequency), as the output states.
The machine is shared, so timings vary between runs by a factor of up to 2.
Run: ``.venv/bin/python benchmarks/bench_response.py``.
"""

from __future__ import annotations

import time

import numpy as np

from _timing import best_time, thread_comparison
from rotorrandom import Blade, GustLoads, bending_rms
from rotorrandom.response.admittance import Admittance
from rotorrandom.response.core import accumulate_covariance, default_grid
from rotorrandom.spectra import FirstOrder

M = 100
N_OMEGA = 4096
CHUNK = 16  # as rotorrandom.response.core.CHUNK_ENTRIES chooses for m = 100
LOOP_SUBSET = 512  # the loops cost the same per frequency: timed on a subset, scaled


def machine_gflops() -> float:
    """Real float64 matmul throughput (2 n^3 flops) of this machine, GFLOP/s."""
    n = 2000
    a = np.random.default_rng(0).normal(size=(n, n))
    b = np.random.default_rng(1).normal(size=(n, n))
    t = best_time(lambda: a @ b, repeat=3)
    return 2 * n**3 / t / 1e9


def main() -> None:
    blade = Blade.uniform(
        6.0,
        10.0,
        5e4,
        rotor_speed=25.0,
        root="hinged",
        hub_radius=0.3,
        chord=0.4,
        section_modulus=4e-5,
    )
    model = blade.discretize(M)
    gust = FirstOrder(0.5 * 25.0, intensity=1 / (np.pi * 12.5), frequency_unit="rad/s")
    loads = GustLoads(model, gust, "exponential", scale_length=1.0)
    omega = np.linspace(0.0, 20 * 25.0, N_OMEGA)
    mass, damping, stiffness = model.mass, model.damping, model.stiffness
    solver = Admittance(model)
    eye = np.eye(M)

    def batched():
        out = np.empty((N_OMEGA, M))
        for i in range(0, N_OMEGA, CHUNK):
            w = omega[i : i + CHUNK]
            S = solver.deflection_csd(loads.cross_spectral_matrix(w), w)
            out[i : i + CHUNK] = np.diagonal(S, axis1=1, axis2=2).real
        return out

    def loop(n: int):
        out = np.empty((n, M))
        for i in range(0, n, CHUNK):
            w_chunk = omega[i : min(i + CHUNK, n)]
            S_f = loads.cross_spectral_matrix(w_chunk)
            for j, w in enumerate(w_chunk):
                H = np.linalg.solve(stiffness - w**2 * mass + 1j * w * damping, eye)
                out[i + j] = np.diagonal(H.conj() @ S_f[j] @ H.T).real
        return out

    ref = batched()
    check = loop(LOOP_SUBSET)
    diff = np.max(np.abs(check / ref[:LOOP_SUBSET] - 1))
    print(f"batched vs loop max relative difference: {diff:.1e}")
    t_batched = best_time(batched)
    t_loop = best_time(lambda: loop(LOOP_SUBSET), repeat=1) * N_OMEGA / LOOP_SUBSET
    flops = N_OMEGA * (8 / 3 + 8 + 16) * M**3  # complex LU + m-RHS solve + 2 matmuls
    peak = machine_gflops()
    achieved = flops / t_batched / 1e9
    print(f"spectra, {M} elements, {N_OMEGA} frequencies, full S^f:")
    print(
        f"  batched admittance     {t_batched:8.3f} s  ({achieved:.1f} GFLOP/s, "
        f"{100 * achieved / peak:.0f} % of the machine's {peak:.1f} GFLOP/s float64 matmul)"
    )
    print(
        f"  per-frequency loop     {t_loop:8.3f} s  ratio {t_loop / t_batched:6.1f}x  "
        f"(timed on {LOOP_SUBSET} frequencies, x{N_OMEGA // LOOP_SUBSET})"
    )

    loads_full = GustLoads(model, gust, "full")
    g_factor = loads_full.force_factor()

    def factored():
        out = np.empty((N_OMEGA, M))
        for i in range(0, N_OMEGA, CHUNK):
            w = omega[i : i + CHUNK]
            S = solver.output_csd_factored(g_factor, loads_full.gust_psd(w), w, [eye])[0]
            out[i : i + CHUNK] = np.diagonal(S, axis1=1, axis2=2).real
        return out

    t_factored = best_time(factored)
    print(f"  (uniform gust, rank-1 S^f: low-rank path {t_factored:.3f} s)")

    try:
        import control
    except ImportError:
        print("  python-control: not installed (pip install control) - skipped")
    else:
        a = np.block(
            [
                [np.zeros((M, M)), eye],
                [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)],
            ]
        )
        b = np.vstack([np.zeros((M, M)), np.linalg.inv(mass)])
        c = np.hstack([eye, np.zeros((M, M))])
        sys = control.ss(a, b, c, np.zeros((M, M)))
        subset = omega[1:257]

        def with_control():
            H = np.moveaxis(sys.frequency_response(subset).complex, -1, 0)  # (n, m, m)
            S_f = loads.cross_spectral_matrix(subset)
            return np.diagonal(H.conj() @ S_f @ np.swapaxes(H, 1, 2), axis1=1, axis2=2).real

        # agreement to the round-off of a 200-state transfer evaluation (cond ~1e8)
        np.testing.assert_allclose(with_control(), ref[1:257], rtol=1e-5)
        t_ctrl = best_time(with_control, repeat=1) * N_OMEGA / subset.size
        print(
            f"  python-control {control.__version__:<8}{t_ctrl:8.3f} s  ratio "
            f"{t_ctrl / t_batched:6.1f}x  (timed on 256 frequencies, x16)"
        )

    # ---------------------------------------------------------------- RMS
    grid, weights = default_grid(model, loads_full)
    t_lyap = best_time(lambda: bending_rms(model, loads_full))
    lyap = bending_rms(model, loads_full).mean_square_deflection.values
    t_quad = best_time(
        lambda: accumulate_covariance(solver, loads_full, grid, weights, [eye]), repeat=1
    )

    def loop_rms():
        r = np.zeros((M, M))
        g = loads_full.force_coefficients
        s = loads_full.gust_psd(grid)
        for w, wt, sw in zip(grid, weights, s, strict=True):
            H = np.linalg.solve(stiffness - w**2 * mass + 1j * w * damping, eye)
            r += wt * sw * (H.conj() @ np.outer(g, g) @ H.T).real
        return r

    t0 = time.perf_counter()
    r_loop = loop_rms()
    t_loop_rms = time.perf_counter() - t0
    err = np.max(np.abs(np.diag(r_loop) / lyap - 1))
    print(f"RMS values, gust uniform over the span, quadrature grid of {grid.size} points:")
    print(f"  bending_rms (Lyapunov, {2 * M + 1} states) {t_lyap:8.3f} s")
    print(
        f"  batched quadrature (bending_response)   {t_quad:8.3f} s  ratio {t_quad / t_lyap:6.1f}x"
    )
    print(
        f"  per-frequency loop on the same grid     {t_loop_rms:8.3f} s  ratio "
        f"{t_loop_rms / t_lyap:6.1f}x  (its error against Lyapunov {err:.1e})"
    )


if __name__ == "__main__":
    thread_comparison(main, "bench_response")
