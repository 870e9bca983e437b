"""The blade through a manoeuvre (issue 17, item 1): the physical-time modal model
against the azimuth-time forward-flight model of blade/forward_flight.py, an
independent construction of the same physics (its own coefficient series, full
element coordinates, per-rev time), and the run-down's propagated covariance against
a Monte Carlo ensemble."""

from __future__ import annotations

import numpy as np
import pytest

from rotorrandom.blade.forward_flight import forward_flight_system
from rotorrandom.blade.manoeuvre import blade_manoeuvre_system
from rotorrandom.cases.bending import load_blade_case
from rotorrandom.errors import InputError
from rotorrandom.flapping.manoeuvre import Schedule
from rotorrandom.periodic import covariance
from rotorrandom.periodic.time_varying import periodic_covariance_at, propagate_covariance
from rotorrandom.simulation.manoeuvre import simulate_manoeuvre


@pytest.fixture(scope="module")
def blade():
    built = load_blade_case("articulated").build()
    return built.blade, built.gust_spectrum, built.blade.discretize(10)


def _held(model, radius, mu):
    omega = float(model.rotor_speed)
    return Schedule([0.0, 2 * np.pi / omega], [omega, omega], [mu * omega * radius] * 2, radius)


def test_frozen_forward_flight_equals_the_azimuth_time_model(blade):
    """mu = 0.2 without reverse flow, 10 elements: RMS joint moments and tip deflection
    of the 8-mode physical-time model against the full 20-state azimuth-time
    forward-flight system with the gust filter in series (spectral periodic
    Lyapunov). The 2 discarded modes' quasi-static share is the difference (with 6 of
    10 modes it was 1.2 % at the inner joint; at 20 elements 6 modes give 5e-4);
    tolerance 2e-3 on the moments, 1e-4 on the tip deflection."""
    shape, gust, model = blade
    omega = float(model.rotor_speed)
    schedule = _held(model, shape.tip_radius, 0.2)
    system = blade_manoeuvre_system(model, schedule, gust, modes=8, reverse_flow=False)
    state = periodic_covariance_at(system, 0.0, 2 * np.pi / omega)
    _, _, c, _ = system.matrices(np.array([0.0]))
    mine = np.sqrt(np.diag(c[0] @ state @ c[0].T))
    reference = forward_flight_system(model, 0.2, input="gust", reverse_flow=False).series(
        [gust.to_azimuth(omega)])
    variance = covariance(reference, azimuth=[0.0], method="spectral")["output_variance"]
    m = model.elements
    exact = np.sqrt(variance.values[0])
    moments = exact[m:]
    big = moments > 1e-6 * moments.max()  # the hinge's zero moment left out
    np.testing.assert_allclose(mine[:-1][big], moments[big], rtol=2e-3)
    assert mine[-1] == pytest.approx(exact[m - 1], rel=1e-4)


@pytest.mark.slow
def test_blade_run_down_monte_carlo(blade):
    """Rotor speed 100 % -> 60 % in 3 s at 20 m/s, 4 modes: the propagated variance of
    the largest joint moment against 300 Monte Carlo runs at 6 times, within 3.5
    standard errors (var sqrt(2/(N-1))); the 6 comparisons are correlated."""
    shape, gust, model = blade
    omega = float(model.rotor_speed)
    radius = shape.tip_radius
    schedule = Schedule([0.0, 3.0], [omega, 0.6 * omega], [20.0, 20.0], radius)
    system = blade_manoeuvre_system(model, schedule, gust, modes=4)
    held = Schedule([0.0, 2 * np.pi / omega], [omega, omega], [20.0, 20.0], radius)
    start = periodic_covariance_at(blade_manoeuvre_system(model, held, gust, modes=4), 0.0,
                                   2 * np.pi / omega)
    times = np.linspace(0.0, 3.0, 601)
    exact = propagate_covariance(system, start, times)["output_variance"].values
    mc = simulate_manoeuvre(system, start, times, realizations=300, rng=7)
    joint = int(np.argmax(exact[0, :-1]))
    pick = slice(0, None, 120)
    z = (mc["variance"].values[pick, joint] - exact[pick, joint]) / mc[
        "variance_standard_error"].values[pick, joint]
    assert np.abs(z).max() < 3.5


def test_blade_manoeuvre_bad_inputs(blade):
    shape, gust, model = blade
    schedule = _held(model, shape.tip_radius, 0.1)
    with pytest.raises(InputError, match="modes = 0"):
        blade_manoeuvre_system(model, schedule, gust, modes=0)
    with pytest.raises(InputError, match="reverse_flow"):
        blade_manoeuvre_system(model, schedule, gust, reverse_flow="yes")
    with pytest.raises(InputError, match="schedule"):
        blade_manoeuvre_system(model, None, gust)


def test_a_stopped_hinged_blade_is_refused(blade):
    shape, gust, model = blade
    omega = float(model.rotor_speed)
    schedule = Schedule([0.0, 5.0], [omega, 0.0], [10.0, 10.0], shape.tip_radius)
    with pytest.raises(InputError, match="hinged blade has no centrifugal stiffness"):
        blade_manoeuvre_system(model, schedule, gust)


@pytest.mark.slow
def test_blade_run_down_evolutionary_spectrum_against_the_propagation(blade):
    """An independent check of the blade's time-varying A(t), B(t): the evolutionary
    spectrum (RK4 on the system's own matrices, no Magnus maps) of the largest joint
    moment integrated over frequency against the propagated variance (Magnus / Van
    Loan maps of the system with the gust filter in series), during a run-down
    100 % -> 60 % in 3 s at 20 m/s, 4 modes. Trapezoid in 0.1 rad/s steps to 200 rad/s;
    measured -2.5e-4, -2.0e-4, -2.0e-5 at 0.5, 2, 3.5 s (the spectrum's tail beyond
    200 rad/s); tolerance 1e-3."""
    from rotorrandom.periodic.evolutionary import evolutionary_spectrum

    shape, gust, model = blade
    omega = float(model.rotor_speed)
    radius = shape.tip_radius
    schedule = Schedule([0.0, 0.5, 3.5], [omega, omega, 0.6 * omega], [20.0] * 3, radius)
    held = Schedule([0.0, 2 * np.pi / omega], [omega, omega], [20.0, 20.0], radius)
    start = periodic_covariance_at(blade_manoeuvre_system(model, held, gust, modes=4), 0.0,
                                   2 * np.pi / omega)
    times = np.array([0.5, 2.0, 3.5])
    grid = np.linspace(0.0, 3.5, 701)
    exact = propagate_covariance(blade_manoeuvre_system(model, schedule, gust, modes=4),
                                 start, grid)["output_variance"].values[[100, 400, 700]]
    run_in = schedule.held_before(4.0)
    frequencies = np.linspace(0.0, 200.0, 2001)
    spectrum = evolutionary_spectrum(blade_manoeuvre_system(model, run_in, None, modes=4),
                                     gust, frequencies, times, start=run_in.start)
    joint = int(np.argmax(exact[0, :-1]))
    integral = 2 * np.trapezoid(spectrum["psd"].values[:, :, joint], frequencies, axis=1)
    np.testing.assert_allclose(integral, exact[:, joint], rtol=1e-3)


@pytest.mark.parametrize("reverse_flow", [True, False])
def test_blade_matrices_against_a_per_time_construction(blade, reverse_flow):
    """A(t), B(t), C(t) of the blade through a run-down (held as a constant part plus one
    basis matrix per coefficient, one matrix product for all times) against the module
    docstring's equation built time by time from the element model: K(Omega) from
    ``slope_stiffness(Omega)`` itself (not the elastic/centrifugal split), C = diag(q
    |U_T|), K_a = diag(q |U_T|) V cos psi S, projected on the mass-normalised modes.
    The times include reverse flow (mu up to 0.5 at the end). Measured 3.7e-12 of the
    largest entry of A, the same with the former per-time stacked products: the
    rounding of the split K_e + Omega^2 (K(1) - K(0)) against K(Omega) itself, whose
    elastic entries are large; tolerance 1e-10."""
    shape, gust, model = blade
    omega0 = float(model.rotor_speed)
    radius = float(shape.tip_radius)
    schedule = Schedule([0.0, 30.0], [omega0, 0.2 * omega0], [20.0, 20.0], radius)
    count = 4
    system = blade_manoeuvre_system(model, schedule, gust, modes=count,
                                    reverse_flow=reverse_flow)
    filt = gust.shaping_filter()
    _, shapes = model.normal_modes()
    phi = shapes[:, :count]
    p = np.asarray(model.slope_matrix)
    x = np.asarray(model.positions)
    q = model.lift_slope * np.asarray(model.chord) * model.air_density * np.asarray(
        model.lengths) / 2
    times = np.linspace(0.0, 30.0, 7)
    a, b, c, _ = system.matrices(times)
    nf = filt.a.shape[0]
    n = 2 * count + nf
    for k, t in enumerate(times):
        om = float(schedule.omega(np.array([t]))[0])
        v = float(schedule.speed(np.array([t]))[0])
        psi = float(schedule.azimuth(np.array([t]))[0])
        ut = om * x + v * np.sin(psi)
        w = q * (np.abs(ut) if reverse_flow else ut)
        stiffness = p.T @ model.slope_stiffness(om) @ p + np.diag(w) * v * np.cos(psi) @ p
        want_a = np.zeros((n, n))
        want_a[:count, count:2 * count] = np.eye(count)
        want_a[count:2 * count, :count] = -phi.T @ stiffness @ phi
        want_a[count:2 * count, count:2 * count] = -phi.T @ np.diag(w) @ phi
        want_a[count:2 * count, 2 * count:] = np.outer(phi.T @ w, filt.c[0])
        want_a[2 * count:, 2 * count:] = filt.a
        want_b = np.concatenate([np.zeros(count), phi.T @ w * filt.d[0, 0], filt.b[:, 0]])
        want_c = np.zeros((model.moment_matrix.shape[0] + 1, n))
        want_c[:-1, :count] = model.moment_matrix @ phi
        want_c[-1, :count] = phi[-1]
        for got, want in ((a[k], want_a), (b[k, :, 0], want_b), (c[k], want_c)):
            assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max()
