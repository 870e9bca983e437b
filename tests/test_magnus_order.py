"""The sixth-order Magnus step maps and the predicted sub-steps (issue 27, item 4).

The maps of a smooth time-varying system (random coefficients with a few harmonics,
unit white noise through a time-varying B) against ``solve_ivp`` (DOP853, rtol
1e-13) of the transition and Lyapunov differential equations; the convergence
order of the sixth-order exponent (Blanes, Casas & Ros 2000) against the
fourth-order one; and the refinement's prediction of the sub-steps.
"""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.integrate

from rotorrandom.periodic import propagation
from rotorrandom.periodic.propagation import (
    _predicted_substeps,
    interval_maps,
    reduce_sequence,
    substep_maps,
)
from rotorrandom.periodic.time_varying import TimeVaryingSystem, step_maps

N = 4


def _system() -> TimeVaryingSystem:
    rng = np.random.default_rng(21)
    a0 = rng.standard_normal((N, N)) - 2.0 * np.eye(N)
    a1, a2 = 0.8 * rng.standard_normal((2, N, N))
    b0, b1 = rng.standard_normal((2, N, 1))

    def matrices(t):
        s, c = np.sin(3.0 * t)[:, None, None], np.cos(5.0 * t)[:, None, None]
        a = a0[None] + s * a1[None] + c * a2[None]
        b = b0[None] + s * b1[None]
        return a, b, np.ones((t.size, 1, N))

    return TimeVaryingSystem(matrices, N, 1, 1)


def _reference(system, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
    """Phi' = A Phi, Q' = A Q + Q A^T + B B^T from (I, 0), DOP853 at rtol 1e-13."""
    def rhs(t, y):
        a, b, _, _ = system.matrices(np.array([t]))
        phi, q = y[:N * N].reshape(N, N), y[N * N:].reshape(N, N)
        return np.concatenate([(a[0] @ phi).ravel(),
                               (a[0] @ q + q @ a[0].T + b[0] @ b[0].T).ravel()])

    y0 = np.concatenate([np.eye(N).ravel(), np.zeros(N * N)])
    sol = scipy.integrate.solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=1e-13,
                                    atol=1e-15)
    return sol.y[:N * N, -1].reshape(N, N), sol.y[N * N:, -1].reshape(N, N)


@pytest.fixture(scope="module")
def case():
    system = _system()
    edges = np.array([0.0, 0.3, 0.7])
    want = [_reference(system, a, b) for a, b in itertools.pairwise(edges)]
    return system, edges, want


def _error(maps, want) -> float:
    phi, q = maps
    return max(max(np.abs(phi[j] - w[0]).max() / np.abs(w[0]).max(),
                   np.abs(q[j] - w[1]).max() / np.abs(w[1]).max()) for j, w in enumerate(want))


def test_sixth_order_exponent_converges_at_order_six(case):
    # Global error of the unextrapolated maps at 4, 8, 16 sub-steps: the ratio per
    # halving tends to 2^6 = 64 (order 4: 16). Measured: 8.3e-7, 1.2e-8, 1.9e-10 (ratios
    # 67, 65; order 4: 4.2e-5, 3.1e-6, 2.0e-7, ratios 14, 15). Asserted > 40 for the last
    # halving (room for the next term's share) and the error at 16 below 1e-9; the
    # fourth-order maps at 16 sub-steps are at least 10x less accurate.
    system, edges, want = case
    errors = {}
    for order in (4, 6):
        for count in (4, 8, 16):
            maps = reduce_sequence(*substep_maps(system, edges[:-1], edges[1:], count,
                                                 order=order))
            errors[order, count] = _error(maps, want)
    assert errors[6, 8] / errors[6, 16] > 40
    assert errors[6, 16] < 1e-9
    assert errors[4, 16] > 10 * errors[6, 16]


def test_sixth_order_interval_maps_against_solve_ivp(case):
    # Refined until the estimate (of the unextrapolated maps) is below 1e-9 and then
    # extrapolated (64 fine - coarse) / 63: the result is well inside 1e-9 of the
    # reference (measured 2.1e-12, estimate 1.9e-10 at 16 sub-steps; DOP853 at rtol
    # 1e-13 is good to ~1e-12 here); tolerance 1e-10.
    system, edges, want = case
    maps = interval_maps(system, edges[:-1], edges[1:], 4, order=6)
    assert maps.error_estimate <= propagation.REFINE_RTOL
    assert _error((maps.transition, maps.noise_covariance), want) < 1e-10
    fourth = interval_maps(system, edges[:-1], edges[1:], 4, order=4)
    assert np.abs(fourth.transition - maps.transition).max() < 1e-10 * np.abs(
        maps.transition).max()


def test_sixth_order_transitions_without_noise_equal_those_with(case):
    # noise=False takes expm of the exponent's (1,1) block alone; with noise, Van Loan's
    # blocks: the same exponent, so the same Phi to rounding (1e-13 of the largest).
    system, edges, _ = case
    with_noise, _ = substep_maps(system, edges[:-1], edges[1:], 6, order=6)
    alone, none = substep_maps(system, edges[:-1], edges[1:], 6, noise=False, order=6)
    assert none is None
    assert np.abs(alone - with_noise).max() < 1e-13 * np.abs(with_noise).max()


def test_step_maps_use_the_sixth_order_and_meet_the_estimate(case):
    system, _, want = case
    times = np.array([0.0, 0.3, 0.7])
    maps = step_maps(system, times)
    assert maps.error_estimate <= propagation.REFINE_RTOL
    assert _error((maps.transition, maps.noise_covariance), want) < 1e-10


def test_predicted_substeps_are_bounded_even_and_capped():
    used = np.array([8, 8, 8, 40])
    estimate = np.array([1.01e-9, 1e-7, 1e3, 1e-8])
    wanted = _predicted_substeps(used, estimate, 6, cap=64)
    assert np.all(wanted % 2 == 0)
    assert np.all(wanted >= np.minimum(1.25 * used, 64))
    assert np.all(wanted <= np.minimum(8 * used + 1, 64))
    # 1e-7 / 1e-9 = 100 at order 6: 100^(1/6) = 2.15, times the margin 1.2: 2.58 x 8 -> 22
    assert wanted[1] == 22
    assert wanted[2] == 64  # 8x growth capped at the cap


def test_unknown_magnus_order_is_refused(case):
    system, edges, _ = case
    with pytest.raises(ValueError, match="allowed are 4 and 6"):
        substep_maps(system, edges[:-1], edges[1:], 4, order=5)
    with pytest.raises(ValueError, match="allowed are 4 and 6"):
        interval_maps(system, edges[:-1], edges[1:], 4, order=8)


def test_keeping_freed_memory_leaves_the_step_maps_unchanged(case):
    # keep_freed_memory (resources.py) only changes where glibc finds memory: the maps
    # before and after it are the same arithmetic (1e-15 relative: rounding could only
    # differ through the arrays' alignment); on Linux with glibc it reports success
    import sys

    from rotorrandom.resources import keep_freed_memory

    system, edges, _ = case
    before = step_maps(system, edges)
    done = keep_freed_memory()
    if sys.platform.startswith("linux"):
        assert done
    after = step_maps(system, edges)
    for x, y in ((before.transition, after.transition),
                 (before.noise_covariance, after.noise_covariance)):
        assert np.abs(x - y).max() <= 1e-15 * np.abs(x).max()


def test_the_maps_of_an_object_with_only_matrices_are_the_systems():
    """The integrators read A and B through ``state_matrices`` where a system has it
    (C is then not evaluated at their nodes) and from ``matrices`` otherwise: the same
    maps either way, to rounding (the same arithmetic; 1e-14 of the largest entry
    allows for a different batching of the products)."""
    system = _system()
    t0, t1 = np.array([0.0, 0.4]), np.array([0.4, 0.9])
    own = substep_maps(system, t0, t1, 16, True, order=6)
    only = SimpleNamespace(matrices=system.matrices, n_states=N, is_constant=False)
    wrapped = substep_maps(only, t0, t1, 16, True, order=6)
    for x, y in zip(own, wrapped, strict=True):
        np.testing.assert_allclose(y, x, rtol=0, atol=1e-14 * np.abs(x).max())
