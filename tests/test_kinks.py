"""Step maps that respect the reverse-flow kinks (issue 27, item 4).

The batched matrix exponential against scipy's per matrix; the kink times of the
blade's |U_T| against their closed form; the kink-split Magnus / Van Loan maps of
the blade's run-down and of a periodic system with |sin psi| coefficients against
``solve_ivp`` (DOP853, rtol 1e-12) restarted at every kink; the evolutionary
spectrum's Runge-Kutta steps cut at the kinks.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from rotorrandom.blade.manoeuvre import blade_manoeuvre_system
from rotorrandom.cases.bending import load_blade_case
from rotorrandom.flapping.manoeuvre import Schedule
from rotorrandom.periodic import PeriodicSystem
from rotorrandom.periodic.evolutionary import _step_grid
from rotorrandom.periodic.expm import corner_scaling, expm_batched, pade_expm, van_loan_expm
from rotorrandom.periodic.propagation import interval_maps, substep_maps
from rotorrandom.periodic.time_varying import TimeVaryingSystem, step_maps


@pytest.mark.parametrize("norm", [1e-3, 0.1, 0.9, 2.0, 5.0, 40.0])
@pytest.mark.parametrize("dtype", [float, complex])
def test_batched_expm_equals_scipy_per_matrix(norm, dtype):
    # Pade of degree 3..13 with scaling; against scipy.linalg.expm (Al-Mohy & Higham
    # 2009) one matrix at a time. Both are backward stable, so they differ by rounding
    # amplified by the conditioning of exp, about n * eps * (1-norm) relative.
    rng = np.random.default_rng(7)
    a = rng.standard_normal((40, 9, 9))
    if dtype is complex:
        a = a + 1j * rng.standard_normal((40, 9, 9))
    a *= norm / np.abs(a).sum(axis=-2).max(axis=-1)[:, None, None]
    a[::3] *= 0.25  # mixed norms in one stack: per-matrix scaling
    got = pade_expm(a)
    want = np.array([scipy.linalg.expm(x) for x in a])
    error = np.abs(got - want).max(axis=(1, 2)) / np.abs(want).max(axis=(1, 2))
    assert error.max() < 200 * np.finfo(float).eps * max(1.0, norm)
    np.testing.assert_allclose(expm_batched(a[:4]), want[:4], rtol=1e-12, atol=0)


def test_batched_expm_keeps_the_stack_shape_and_refuses_non_square():
    a = np.zeros((2, 3, 4, 4))
    np.testing.assert_array_equal(expm_batched(a), np.broadcast_to(np.eye(4), a.shape))
    with pytest.raises(ValueError, match="allowed is"):
        expm_batched(np.zeros((3, 2)))


@pytest.mark.parametrize("norm", [1e-3, 0.2, 0.9, 2.0, 5.0, 40.0])
def test_van_loan_blocks_equal_the_full_augmented_expm(norm):
    # exp([[F, G], [0, -F^T]]) from its blocks against scipy.linalg.expm of the 2n x 2n
    # matrix: the same Pade degree and squarings (the 1-norm of M is computed exactly),
    # so they differ by rounding amplified by the conditioning, ~ n eps (1-norm).
    rng = np.random.default_rng(11)
    f = rng.standard_normal((30, 7, 7))
    b = rng.standard_normal((30, 7, 2))
    g = b @ np.swapaxes(b, -1, -2)
    full = np.zeros((30, 14, 14))
    full[:, :7, :7], full[:, :7, 7:], full[:, 7:, 7:] = f, g, -np.swapaxes(f, -1, -2)
    factor = norm / np.abs(full).sum(axis=-2).max(axis=-1)[:, None, None]
    factor[::3] *= 0.25  # mixed norms in one stack: per-matrix scaling
    want = np.array([scipy.linalg.expm(x) for x in full * factor])
    e11, e12 = van_loan_expm(f * factor, g * factor)
    tol = 200 * np.finfo(float).eps * max(1.0, norm)
    for got, block in ((e11, want[:, :7, :7]), (e12, want[:, :7, 7:])):
        error = np.abs(got - block).max(axis=(1, 2)) / np.abs(block).max(axis=(1, 2))
        assert error.max() < tol
    with pytest.raises(ValueError, match="allowed is"):
        van_loan_expm(f, g[:, :3])


def test_structured_substeps_equal_the_full_augmented_route():
    # The balanced, block-structured Van Loan exponential against expm of the full
    # augmented matrix (structured=False, the former route) on the packaged blade in
    # forward flight with reverse flow: its A is badly scaled (2-norm about 10^3 times
    # its spectral radius), which the powers-of-two balancing removes exactly. Same
    # Magnus scheme, so the maps agree to rounding (measured 2e-15 at 20 elements);
    # 1e-12 of the largest entry leaves room for the conditioning.
    from rotorrandom.blade.forward_flight import forward_flight_system

    model = load_blade_case("articulated").build().blade.discretize(8)
    system = forward_flight_system(model, 0.3)
    edges = np.linspace(0.0, 2 * np.pi, 9)
    full = substep_maps(system, edges[:-1], edges[1:], 12, structured=False)
    fast = substep_maps(system, edges[:-1], edges[1:], 12)
    for got, want in zip(fast, full, strict=True):
        assert np.abs(got - want).max() < 1e-12 * np.abs(want).max()


@pytest.fixture(scope="module")
def blade():
    built = load_blade_case("run-down").build()
    return built.blade, built.gust_spectrum, built.blade.discretize(10)


def test_reverse_flow_times_are_the_closed_form_roots():
    # Omega, V constant: Omega x + V sin(psi0 + Omega t) = 0 at
    # psi = pi + asin(r) and 2 pi - asin(r) (mod 2 pi), r = Omega x / V < 1
    omega, speed, psi0 = 30.0, 60.0, 0.4
    schedule = Schedule([0.0, 2.0], [omega, omega], [speed, speed], 6.0, psi0)
    x = np.array([0.3, 1.1, 1.9, 2.5])  # r = 0.15 .. 1.25: the last never reverses
    got = schedule.reverse_flow_times(x, 0.0, 2.0)
    r = omega * x[x < speed / omega] / speed
    base = np.concatenate([np.pi + np.arcsin(r), 2 * np.pi - np.arcsin(r)])
    turns = np.arange(-1, 12)
    psi = (base[:, None] + 2 * np.pi * turns[None, :]).ravel()
    want = np.sort((psi - psi0) / omega)
    want = want[(want > 0) & (want < 2.0)]
    assert got.size == want.size
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)  # bisection to rounding


def test_reverse_flow_times_of_a_run_down_are_roots():
    # Omega linear, psi quadratic: no closed form; each time is a sign change of U_T
    # for some station, and U_T vanishes there to rounding of Omega x
    schedule = Schedule([0.0, 1.0, 3.0], [40.0, 40.0, 15.0], [20.0, 20.0, 25.0], 6.0)
    x = np.linspace(0.2, 1.5, 6)
    got = schedule.reverse_flow_times(x, 0.0, 3.0)
    u = (schedule.omega(got)[:, None] * x + (schedule.speed(got) * np.sin(schedule.azimuth(got)))
         [:, None])
    assert np.all(np.abs(u).min(axis=1) < 1e-11 * 40.0 * 1.5)
    # and every root is found: the count of sign changes on a fine grid
    fine = np.linspace(0.0, 3.0, 200001)
    v = schedule.omega(fine)[:, None] * x + (schedule.speed(fine) * np.sin(schedule.azimuth(fine)))[
        :, None]
    assert got.size == int(np.sum(v[:-1] * v[1:] < 0))


def _reference_maps(system, t0, t1, cuts):
    """Phi and Q by solve_ivp (DOP853, rtol 1e-12), restarted at every kink."""
    n = system.n_states

    def rhs(t, y):
        a, b, _, _ = system.matrices(np.array([t]))
        a, b = a[0], b[0]
        phi, q = y[: n * n].reshape(n, n), y[n * n:].reshape(n, n)
        return np.concatenate([(a @ phi).ravel(), (a @ q + q @ a.T + b @ b.T).ravel()])

    edges = np.concatenate([[t0], cuts[(cuts > t0) & (cuts < t1)], [t1]])
    y = np.concatenate([np.eye(n).ravel(), np.zeros(n * n)])
    for a, b in itertools.pairwise(edges):
        y = scipy.integrate.solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-12,
                                      atol=1e-14).y[:, -1]
    return y[: n * n].reshape(n, n), y[n * n:].reshape(n, n)


def test_run_down_maps_split_at_the_kinks_against_solve_ivp(blade):
    # the blade's run-down (reverse flow at 40 m/s, 4 modes) over 0.6 s on the grid of 32
    # points per revolution: every interval's Phi and Q against solve_ivp restarted at the
    # kinks. Measured (20 elements, 6 modes, the full 30 s): 1e-12..8e-12 of the largest
    # entry; tolerance 1e-10, still 10x below the refinement's 1e-9 estimate. The same maps
    # without the cut (the system's breakpoints hidden) are refined per interval to the same
    # estimate and miss by 1e-6 or more (issue 27: 6.6e-6), so the cut is what makes them
    # right.
    shape, gust, model = blade
    omega = float(model.rotor_speed)
    schedule = Schedule([0.0, 0.6], [omega, 0.9 * omega], [40.0, 40.0], shape.tip_radius)
    system = blade_manoeuvre_system(model, schedule, gust, modes=4)
    times = np.linspace(0.0, 0.6, int(np.ceil(0.6 * omega * 32 / (2 * np.pi))) + 1)
    cuts = system.breakpoints(times[0], times[-1])
    assert cuts.size >= 4  # the innermost element enters and leaves reverse flow
    maps = step_maps(system, times)
    plain = TimeVaryingSystem(system.matrices, system.n_states, 1, system.n_outputs)
    unsplit = step_maps(plain, times)
    inside = np.flatnonzero(np.searchsorted(cuts, times[1:]) > np.searchsorted(cuts, times[:-1],
                                                                               side="right"))
    pick = np.concatenate([inside[:6], [0, 1]])
    scale_phi = np.abs(maps.transition).max()
    scale_q = np.abs(maps.noise_covariance).max()
    worst_unsplit = 0.0
    for j in pick:
        phi, q = _reference_maps(system, times[j], times[j + 1], cuts)
        assert np.abs(maps.transition[j] - phi).max() < 1e-10 * scale_phi
        assert np.abs(maps.noise_covariance[j] - q).max() < 1e-10 * scale_q
        worst_unsplit = max(worst_unsplit, np.abs(unsplit.transition[j] - phi).max() / scale_phi,
                            np.abs(unsplit.noise_covariance[j] - q).max() / scale_q)
    assert worst_unsplit > 1e-8


def test_periodic_maps_split_at_the_kinks_against_solve_ivp():
    # x'' + (0.4 + 0.8 |sin psi|) x' + (1 + 0.5 |cos psi|) x = (1 + |sin psi|) w: kinks at
    # 0, pi/2, pi, 3 pi/2. The exact functions with their kinks given; Phi and Q of eight
    # intervals (some containing a kink, some not) against solve_ivp restarted at the
    # kinks (the Magnus route integrates the functions, so the loose series tolerance does
    # not enter). Tolerance 1e-10 of the largest entry (the 1e-9 estimate, extrapolated).
    def matrices(psi):
        a = np.zeros((psi.size, 2, 2))
        a[:, 0, 1] = 1.0
        a[:, 1, 0] = -(1 + 0.5 * np.abs(np.cos(psi)))
        a[:, 1, 1] = -(0.4 + 0.8 * np.abs(np.sin(psi)))
        b = np.zeros((psi.size, 2, 1))
        b[:, 1, 0] = 1 + np.abs(np.sin(psi))
        return a, b, np.tile(np.eye(2), (psi.size, 1, 1))

    kinks = np.pi / 2 * np.arange(4)
    system = PeriodicSystem.from_functions(matrices, tolerance=1e-2, max_harmonics=64,
                                           kinks=kinks)
    np.testing.assert_allclose(system.breakpoints(-1.0, 4.0), [0.0, np.pi / 2, np.pi])
    edges = np.linspace(-0.3, 2 * np.pi - 0.3, 9)
    maps = interval_maps(system, edges[:-1], edges[1:], 16)
    cuts = system.breakpoints(edges[0], edges[-1])
    for j in range(8):
        phi, q = _reference_maps(system, edges[j], edges[j + 1], cuts)
        assert np.abs(maps.transition[j] - phi).max() < 1e-10 * np.abs(maps.transition).max()
        assert np.abs(maps.noise_covariance[j] - q).max() < 1e-10 * np.abs(
            maps.noise_covariance).max()


def test_evolutionary_steps_end_at_the_kinks():
    def matrices(t):
        a = -np.ones((t.size, 1, 1)) * (1 + np.abs(t - 0.37)[:, None, None])
        return a, np.ones((t.size, 1, 1)), np.ones((t.size, 1, 1))

    system = TimeVaryingSystem(matrices, 1, 1, 1, breakpoints=lambda lo, hi: [0.37, 5.0])
    grid = _step_grid(system, 0.0, 1.0, 0.1)
    assert 0.37 in grid
    assert grid[0] == 0.0
    assert grid[-1] == 1.0
    assert np.diff(grid).max() <= 0.1 + 1e-15
    assert grid.size == 4 + 7 + 1  # ceil(0.37/0.1) + ceil(0.63/0.1) steps


def test_strip_flapping_maps_split_where_reverse_flow_meets_the_blade():
    # strip theory at mu = 1.2 with e = 0.05, B = 0.97: the reverse-flow region enters the
    # span at sin psi = -e/mu and covers it at sin psi = -B/mu (closed form below); the
    # maps of 6 intervals of a revolution against solve_ivp restarted there.
    # Tolerance 1e-10 of the largest entry (the 1e-9 estimate, extrapolated).
    from rotorrandom.flapping import FlappingEquation

    mu, e, tip = 1.2, 0.05, 0.97
    equation = FlappingEquation.from_rotor(6.0, mu, theory="strip", hinge_offset=e,
                                           tip_loss=tip, input="gust", tolerance=1e-3)
    system = equation.to_periodic_system()
    x = np.array([e, tip])
    want = np.sort(np.mod(np.concatenate([np.pi + np.arcsin(x / mu),
                                          2 * np.pi - np.arcsin(x / mu)]), 2 * np.pi))
    np.testing.assert_allclose(system.kinks, want, rtol=0, atol=1e-15)
    edges = np.linspace(0.1, 2 * np.pi + 0.1, 7)
    maps = interval_maps(system, edges[:-1], edges[1:], 16)
    cuts = system.breakpoints(edges[0], edges[-1])
    assert cuts.size == 4
    for j in range(6):
        phi, q = _reference_maps(system, edges[j], edges[j + 1], cuts)
        assert np.abs(maps.transition[j] - phi).max() < 1e-10 * np.abs(maps.transition).max()
        assert np.abs(maps.noise_covariance[j] - q).max() < 1e-10 * np.abs(
            maps.noise_covariance).max()


def test_van_loan_blocks_with_a_large_noise_block_equal_the_full_expm():
    # A noise block G much larger than F (the run-down's |G|_1 = 137 against |F|_1 =
    # 0.28) is scaled down by a power of two before the Pade (corner_scaling, an exact
    # similarity diag(I, I / alpha)); the blocks must still be those of scipy's expm of
    # the unscaled 2n x 2n matrix. Tolerance: both are backward stable on matrices of
    # 1-norm ~ |F|_1 after scaling, so ~ n eps relative; 1e-12 leaves room for scipy's
    # own scaling of the unbalanced matrix.
    rng = np.random.default_rng(5)
    f = 0.05 * rng.standard_normal((12, 6, 6))
    b = rng.standard_normal((12, 6, 1))
    g = 1e3 * (b @ np.swapaxes(b, -1, -2))
    full = np.zeros((12, 12, 12))
    full[:, :6, :6], full[:, :6, 6:], full[:, 6:, 6:] = f, g, -np.swapaxes(f, -1, -2)
    want = np.array([scipy.linalg.expm(x) for x in full])
    e11, e12 = van_loan_expm(f, g)
    for got, block in ((e11, want[:, :6, :6]), (e12, want[:, :6, 6:])):
        error = np.abs(got - block).max(axis=(1, 2)) / np.abs(block).max(axis=(1, 2))
        assert error.max() < 1e-12
    alpha = corner_scaling(f.reshape(-1, 6, 6), g.reshape(-1, 6, 6))
    assert np.all(np.log2(alpha) == np.round(np.log2(alpha)))  # powers of two: exact
    assert np.all(np.abs(alpha[:, None, None] * g).sum(axis=-2).max(axis=-1)
                  <= np.abs(f).sum(axis=-2).max(axis=-1))
    zero = corner_scaling(f[:2], np.zeros_like(f[:2]))
    np.testing.assert_array_equal(zero, 1.0)
