"""The evolutionary spectrum's Runge-Kutta step as a polynomial in s = -i w (issue 27).

:func:`rotorrandom.periodic.evolutionary.rk4_step_polynomials` turns the classical
RK4 step of ``G' = (A(t) - i w I) G + B(t)`` into an affine map whose
coefficients are polynomials in s; it is checked against the stages written out
one by one (Hairer, Norsett & Wanner, Table 1.2 of Sec. II.1), the form the
package used before, and against the exact solution of a constant system.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from rotorrandom.periodic.evolutionary import rk4_step_polynomials


def _stage_by_stage(a, b, dt, w, g):
    """One classical RK4 step of G' = (A - i w) G + B for row vectors G (nw, n)."""
    shift = -1j * w[:, None]
    a0, am, a1 = a
    b0, bm, b1 = b
    k1 = g @ a0.T + shift * g + b0
    k2 = (g + 0.5 * dt * k1) @ am.T + shift * (g + 0.5 * dt * k1) + bm
    k3 = (g + 0.5 * dt * k2) @ am.T + shift * (g + 0.5 * dt * k2) + bm
    k4 = (g + dt * k3) @ a1.T + shift * (g + dt * k3) + b1
    return g + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _apply(poly, w, g):
    n = g.shape[1]
    powers = (-1j * w[:, None]) ** np.arange(5)[None, :]
    step = np.einsum("wp,pij->wij", powers, poly[:, :n, :n])
    return np.einsum("wij,wj->wi", step, g) + powers @ poly[:, :n, n]


def test_rk4_polynomial_step_equals_the_stages():
    # Same arithmetic up to the order of the operations: rounding only. Tolerance
    # 1e-13 of the largest entry: terms (w dt)^p / p! <= 1 at w dt = 0.8, no
    # cancellation, a few dozen operations of eps each.
    rng = np.random.default_rng(3)
    n, steps = 4, 6
    a = rng.standard_normal((steps, 3, n, n))
    b = rng.standard_normal((steps, 3, n))
    dts = rng.uniform(0.02, 0.1, steps)
    w = np.linspace(-8.0, 8.0, 17)
    poly = rk4_step_polynomials(a, b, dts)
    assert poly.shape == (steps, 5, n + 1, n + 1)
    last = np.zeros((5, n + 1))
    last[0, n] = 1.0  # the augmented constant 1 stays 1 for every s
    np.testing.assert_array_equal(poly[:, :, n, :], np.broadcast_to(last, (steps, 5, n + 1)))
    g = rng.standard_normal((w.size, n)) + 1j * rng.standard_normal((w.size, n))
    for j in range(steps):
        want = _stage_by_stage(a[j], b[j], dts[j], w, g)
        got = _apply(poly[j], w, g)
        assert np.abs(got - want).max() < 1e-13 * np.abs(want).max()


def test_rk4_polynomial_steps_converge_to_the_exact_constant_response():
    # A constant stable system: G(t) = (A - i w)^-1 (e^{(A - i w) t} - I) B exactly;
    # RK4's global error falls as dt^4 (ratio 16 per halving; asserted > 12, the
    # asymptotic ratio less the next term's share at these steps).
    rng = np.random.default_rng(8)
    n = 3
    a = -np.eye(n) + 0.5 * rng.standard_normal((n, n))
    b = rng.standard_normal(n)
    w = np.array([0.0, 1.5, 4.0])
    t_end = 2.0
    exact = np.array([np.linalg.solve(a - 1j * x * np.eye(n),
                                      (scipy.linalg.expm((a - 1j * x * np.eye(n)) * t_end)
                                       - np.eye(n)) @ b) for x in w])
    errors = []
    for steps in (40, 80):
        dts = np.full(steps, t_end / steps)
        poly = rk4_step_polynomials(np.broadcast_to(a, (steps, 3, n, n)),
                                    np.broadcast_to(b, (steps, 3, n)), dts)
        g = np.zeros((w.size, n), dtype=complex)
        for j in range(steps):
            g = _apply(poly[j], w, g)
        errors.append(np.abs(g - exact).max())
    assert errors[1] < 1e-6 * np.abs(exact).max()
    assert errors[0] / errors[1] > 12


def test_chunked_recursion_equals_the_step_by_step_route(monkeypatch):
    # _rk4 evaluates a chunk of steps' polynomials at all frequencies by one matrix
    # product and then recurs; the former route evaluated each step's polynomial in the
    # recursion (kept here as the reference). A random 3-state system over three
    # reporting times, chunks of 5 steps (so that chunks split the intervals) and the
    # default: equal to 1e-13 of the largest |G| (the same sums in another order).
    import itertools

    from rotorrandom.periodic import evolutionary
    from rotorrandom.periodic.time_varying import TimeVaryingSystem

    rng = np.random.default_rng(5)
    n = 3
    a0 = rng.standard_normal((n, n)) - 2 * np.eye(n)
    a1 = 0.5 * rng.standard_normal((n, n))
    b0 = rng.standard_normal((n, 1))

    def matrices(t):
        s = np.sin(2.0 * t)[:, None, None]
        return a0[None] + s * a1[None], np.broadcast_to(b0, (t.size, n, 1)), np.ones(
            (t.size, 1, n))

    system = TimeVaryingSystem(matrices, n, 1, 1)
    w = np.linspace(-4.0, 4.0, 9)
    times = np.array([0.5, 1.1, 2.0])
    h = 0.01
    powers = (-1j * w[:, None]) ** np.arange(5)[None, :]
    g = np.zeros((w.size, n), dtype=complex)
    want = []
    for now, target in itertools.pairwise([0.0, *times]):
        ends = evolutionary._step_grid(system, now, target, h)
        dts = np.diff(ends)
        stages = ends[:-1, None] + dts[:, None] * np.array([0.0, 0.5, 1.0])
        a, b, _, _ = system.matrices(stages.reshape(-1))
        poly = rk4_step_polynomials(a.reshape(-1, 3, n, n), b.reshape(-1, 3, n), dts)
        for j in range(dts.size):
            step = (powers @ poly[j, :, :n, :n].reshape(5, n * n)).reshape(w.size, n, n)
            g = np.einsum("wij,wj->wi", step, g) + powers @ poly[j, :, :n, n]
        want.append(g)
    want = np.array(want)
    for chunk_bytes in (16 * w.size * n * (n + 1) * 5, evolutionary.STEP_CHUNK_BYTES):
        monkeypatch.setattr(evolutionary, "STEP_CHUNK_BYTES", chunk_bytes)
        got = evolutionary._rk4(system, w, 0.0, times, h)
        assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()
