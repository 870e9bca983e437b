"""Benchmark: the rigid-element blade model (Section 4.1) -- time split and accuracy.

1. Time to build a 200-element model with its real and complex modes, split into
   the O(m^2) assembly (cumulative sums, banded solves: Python and numpy overhead)
   and the O(m^3) LAPACK work (matrix product, eigh, eig); against the way a user
   following the report would do it: unit loads one at a time through the 2m
   equilibrium equations (4.1.6, 4.1.8) with a dense solve, then k = inv(W) and
   ``eigh(k, m)``.
2. Accuracy of the first frequencies against the continuous rotating beam for
   m = 25 ... 800 by three routes: this package's flexibility form, ``eigh`` of the
   assembled stiffness, and ``eigh`` of ``inv(influence)`` (the report's route),
   showing the round-off floor that cond(W) ~ m^6 puts under the last two.
3. The fan diagram: one batched solve over 60 rotor speeds against a loop of
   ``discretize`` + ``natural_frequencies``.

Run: ``.venv/bin/python benchmarks/bench_blade.py``. The whole benchmark runs twice,
at the default BLAS threads and with one, each beside a busy process
(``_timing.thread_comparison``): threaded OpenBLAS once made a 200 x 200 eigh 50x
slower on the shared 2-core machine.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sla

from _timing import best_time, thread_comparison
from rotorrandom import Blade
from rotorrandom.blade.modes import fan_diagram
from rotorrandom.reference.rotating_beam import rotating_beam_frequencies


def report_influence(model) -> np.ndarray:
    """Influence matrix the report's way: per unit load, solve 4.1.6 + 4.1.8, then 4.1.9."""
    m, l, x = model.elements, model.lengths, model.positions
    mx = model.element_mass * x * model.rotor_speed**2
    t_eff = np.cumsum(mx[::-1])[::-1] - mx / 2
    kj = model.joint_stiffness
    w = np.zeros((m, m))
    for k in range(m):
        f = np.zeros(m)
        f[k] = 1.0
        a = np.zeros((2 * m, 2 * m))
        b = np.zeros(2 * m)
        for n in range(m):
            a[n, m + n] = 1.0
            if n + 1 < m:
                a[n, m + n + 1] = -1.0
            a[n, n] = t_eff[n] * l[n]
            b[n] = l[n] * f[n + 1:].sum() + f[n] * l[n] / 2
            a[m + n, m + n] = -1.0
            a[m + n, n] = kj[n]
            if n > 0:
                a[m + n, n - 1] = -kj[n]
        theta = np.linalg.solve(a, b)[:m]
        w[:, k] = np.cumsum(theta * l) - theta * l / 2
    return w


def time_split(m: int = 200) -> None:
    blade = Blade.uniform(8.2, 9.6, 7.6e4, 23.1, root="hinged", hub_radius=0.3, chord=0.42)
    print(f"1. build a {m}-element model with its modes (best of 3)")

    def assembly():
        model = blade.discretize(m)
        _ = model.influence, model.mass, model.damping, model.slope_matrix
        return model

    def full():
        model = assembly()
        _ = model.stiffness, model.moment_matrix
        model.normal_modes()
        model.complex_modes()

    t_asm = best_time(assembly, label="assembly")
    model = assembly()
    t_stiff = best_time(lambda: type(model).stiffness.func(model))  # P^T (K_theta P), uncached
    cls = type(model)  # time the cached steps uncached, through their functions
    t_real = best_time(lambda: cls._real_modes.func(model), label="real modes")
    t_cplx = best_time(lambda: cls._complex_modes.func(model), label="complex modes")
    t_full = best_time(full, label="model with its modes, 200 elements")
    t_svd = best_time(lambda: np.linalg.svd(model.influence))
    state = np.block([[np.zeros((m, m)), np.eye(m)],
                      [-model.stiffness / model.element_mass[:, None],
                       -model.damping / model.element_mass[:, None]]])
    t_eig = best_time(lambda: sla.eig(state))
    print(f"   assembly (geometry, W by banded solve + cumsum, P) {1e3 * t_asm:8.2f} ms")
    print(f"   stiffness product P^T (K P)                         {1e3 * t_stiff:8.2f} ms")
    print(f"   real modes (SVD of the flexibility factor)          {1e3 * t_real:8.2f} ms"
          f"   bare LAPACK svd (m x m): {1e3 * t_svd:.2f} ms")
    print(f"   complex modes (eig of the 2m companion)            {1e3 * t_cplx:8.2f} ms"
          f"   bare LAPACK eig of the 2m state matrix: {1e3 * t_eig:.2f} ms")
    print(f"   total, everything                                   {1e3 * t_full:8.2f} ms")
    steps = t_asm + t_stiff + t_real + t_cplx
    print(f"   O(m^3) steps (product, svd, eig): {100 * (steps - t_asm) / steps:.0f} % of the "
          f"sum of steps, O(m^2) assembly {100 * t_asm / steps:.0f} %; each O(m^3) step "
          f"costs about its bare LAPACK call (timings on a shared machine are noisy)")
    t0 = time.perf_counter()
    w = report_influence(model)
    k = np.linalg.inv(w)
    sla.eigh(k, model.mass)
    t_report = time.perf_counter() - t0
    print(f"   report's route (unit loads with 2m x 2m solves, inv, eigh): {t_report:.2f} s "
          f"-> {t_report / (t_asm + t_real):.0f}x slower than assembly + real modes")


def accuracy() -> None:
    print("\n2. first-frequency relative error vs the continuous beam (cantilever, lambda = 6)")
    reference = rotating_beam_frequencies(1.0, 1.0, 1.0, 6.0)[:2]
    print("   mode 1 by: package (SVD of flexibility factor), eigh(k, m), eigh(inv(W), m);"
          " mode 2 and the highest mode by the package")
    print("      m   cond(W)        package    eigh(k,m)  eigh(inv W,m)     mode 2  "
          "omega_max/omega_1")
    blade = Blade.uniform(1.0, 1.0, 1.0, 6.0, units="nondimensional")
    for m in (25, 50, 100, 200, 400, 800):
        model = blade.discretize(m)
        flex = model.natural_frequencies()[:2]
        direct = np.sqrt(sla.eigh(model.stiffness, model.mass, eigvals_only=True,
                                  subset_by_index=[0, 1]))
        inv = np.sqrt(np.abs(sla.eigh(np.linalg.inv(model.influence), model.mass,
                                      eigvals_only=True, subset_by_index=[0, 1])))
        cond = np.linalg.cond(model.influence) if m <= 400 else np.nan
        e = lambda f, i: abs(f[i] / reference[i] - 1)  # noqa: E731
        full = model.natural_frequencies()
        print(f"   {m:4d}  {cond:9.2e}  {e(flex, 0):11.3e}  {e(direct, 0):11.3e}  "
              f"{e(inv, 0):13.3e}  {e(flex, 1):9.3e}  {full[-1] / full[0]:9.2e}")
    print("   (second order: error x 1/4 per doubling; eigh(k,m) stalls near eps*cond)")


def fan() -> None:
    blade = Blade.uniform(4.6, 5.9, 2.3e4, 44.4, hub_radius=0.3)
    speeds = np.linspace(0, 66.6, 60)
    t_batch = best_time(lambda: fan_diagram(blade, speeds, elements=40, modes=5),
                        label="fan diagram, batched")
    t_loop = best_time(lambda: [blade.with_rotor_speed(s).discretize(40).natural_frequencies()
                              for s in speeds])
    print(f"\n3. fan diagram, 60 speeds x 40 elements: batched {1e3 * t_batch:.1f} ms, "
          f"loop {1e3 * t_loop:.1f} ms (ratio {t_loop / t_batch:.1f})")


def main() -> None:
    time_split()
    accuracy()
    fan()


if __name__ == "__main__":
    thread_comparison(main, "bench_blade")
