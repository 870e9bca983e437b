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
from rotorrandom.periodic.time_varying import (
    periodic_covariance_at,
    periodic_covariances,
    propagate_covariance,
)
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
    Lyapunov). The 2 discarded modes are the difference: measured with mode
    acceleration (the default outputs) 4.2e-4 on the moments (Galerkin 1.2e-3) and
    8.7e-8 on the tip deflection; tolerance 1e-3 and 1e-6."""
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
    np.testing.assert_allclose(mine[:-1][big], moments[big], rtol=1e-3)
    assert mine[-1] == pytest.approx(exact[m - 1], rel=1e-6)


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
    with pytest.raises(InputError, match="mode_acceleration"):
        blade_manoeuvre_system(model, schedule, gust, mode_acceleration="yes")
    with pytest.raises(InputError, match="strictly proper"):
        blade_manoeuvre_system(model, schedule, None, mode_acceleration=True)


def test_mode_acceleration_gives_the_static_deflection_exactly(blade):
    """Closed form: the system frozen at an instant where psi = 90 deg (V cos psi = 0,
    so no aerodynamic stiffness, and U_T = Omega x + V not proportional to x, so the
    load bends the blade) under a constant gust: its reduced steady state read through
    the mode-acceleration outputs is the full model's static solution ``y = K_s^-1 b w``
    (moments and tip deflection) with any number of modes, at the modes' own rotor
    speed and at 60 % of it (where the modes are no longer the stiffness's own); the
    Galerkin outputs are not (so the check can fail). Tolerance 1e-9 of the largest
    output of each kind: the pencil's flexibilities span about 8 decades (K_e is
    singular at the hinge, K_c is not)."""
    from rotorrandom.blade.manoeuvre import _stiffness_parts

    shape, gust, model = blade
    omega, airspeed = float(model.rotor_speed), 30.0
    k_e, k_c = _stiffness_parts(model)
    x = np.asarray(model.positions, dtype=float)
    q = model.lift_slope * np.asarray(model.chord, dtype=float) * model.air_density \
        * np.asarray(model.lengths, dtype=float) / 2
    rows = np.vstack([np.asarray(model.moment_matrix, dtype=float), np.eye(x.size)[-1]])
    for speed in (omega, 0.6 * omega):
        schedule = Schedule([0.0, 10.0], [speed, speed], [airspeed] * 2, shape.tip_radius)
        psi0 = float(schedule.azimuth(np.array([0.0]))[0])
        t = np.array([((np.pi / 2 - psi0) % (2 * np.pi)) / speed])
        exact = rows @ np.linalg.solve(k_e + speed**2 * k_c, q * (speed * x + airspeed))
        for modes, acceleration in ((3, True), (6, True), (3, False)):
            system = blade_manoeuvre_system(model, schedule, gust, modes=modes,
                                            mode_acceleration=acceleration)
            a, _, c, _ = system.matrices(t)
            n_blade, gust_state = 2 * modes, _unit_gust_state(gust)
            steady = np.linalg.solve(a[0, :n_blade, :n_blade],
                                     -a[0, :n_blade, n_blade:] @ gust_state)
            got = c[0, :, :n_blade] @ steady + c[0, :, n_blade:] @ gust_state
            kinds = (slice(0, -1), slice(-1, None))  # moments [N m], tip deflection [m]
            if acceleration:
                for kind in kinds:
                    np.testing.assert_allclose(got[kind], exact[kind], rtol=0,
                                               atol=1e-9 * np.abs(exact[kind]).max())
            else:
                assert np.abs(got[:-1] - exact[:-1]).max() > 1e-3 * np.abs(exact[:-1]).max()


def _unit_gust_state(gust):
    """A gust-filter state whose output c_f z is a gust velocity of 1 m/s."""
    from rotorrandom.flapping.manoeuvre import shaping_filter_in_time

    c_f = shaping_filter_in_time(gust).c[0]
    return c_f / (c_f @ c_f)


def test_mode_acceleration_with_all_modes_is_the_galerkin_model(blade):
    """With every mode kept the residual flexibility vanishes: the same RMS outputs,
    frozen at the start (measured 5e-10 at 20 elements; the pencil's 8 decades of
    flexibility multiply the rounding of I - M Phi Phi^T); tolerance 1e-7."""
    shape, gust, model = blade
    omega = float(model.rotor_speed)
    schedule = _held(model, shape.tip_radius, 0.2)
    period = 2 * np.pi / omega
    rms = []
    for acceleration in (True, False):
        system = blade_manoeuvre_system(model, schedule, gust, modes=model.elements,
                                        mode_acceleration=acceleration)
        state = periodic_covariance_at(system, 0.0, period)
        _, _, c, _ = system.matrices(np.array([0.0, 0.3 * period]))
        rms.append(np.sqrt(np.einsum("tpi,ij,tpj->tp", c, state, c)))
    np.testing.assert_allclose(rms[0], rms[1], rtol=1e-7)


def test_six_modes_on_the_packaged_run_down_within_their_stated_error():
    """The packaged run-down (20 elements, Dryden gust, reverse flow) frozen at its
    start: RMS joint moments and tip deflection of 6 modes against all 20 (the model
    exact), the variances averaged over 16 instants of the revolution. Measured (the
    module docstring's numbers), mode acceleration: median joint 1.9e-4, largest
    5.3e-3, the largest moment's joint 1.9e-4, tip 6.7e-7; Galerkin: 2.2e-2, 0.17,
    1.4e-2, 3.9e-6. Bounds 1.5x the measured values of mode acceleration, and it at
    least 10x better than Galerkin at the median joint."""
    schema = load_blade_case("run-down")
    built = schema.build()
    model = built.blade.discretize(20)
    schedule = schema.schedule.build(built.blade.tip_radius)
    held = schedule.frozen_at(schedule.start)
    period = float(held.time[1] - held.time[0])
    instants = schedule.start + period * np.arange(16) / 16

    def variance(modes, acceleration, states=None):
        system = blade_manoeuvre_system(model, held, built.gust_spectrum, modes=modes,
                                        mode_acceleration=acceleration)
        if states is None:
            states = periodic_covariances(system, schedule.start, period, 16)
        c = system.matrices(instants)[2]
        return np.einsum("tpi,tij,tpj->p", c, states, c)[1:] / 16, states  # hinge left out

    exact = np.sqrt(variance(20, False)[0])
    galerkin, states = variance(6, False)
    accelerated, _ = variance(6, True, states)
    error = {name: np.abs(np.sqrt(v) / exact - 1)
             for name, v in (("galerkin", galerkin), ("accelerated", accelerated))}
    top = int(np.argmax(exact[:-1]))
    ma = error["accelerated"]
    assert np.median(ma[:-1]) < 1.5 * 1.9e-4
    assert ma[:-1].max() < 1.5 * 5.3e-3
    assert ma[top] < 1.5 * 1.9e-4
    assert ma[-1] < 1.5 * 6.7e-7
    assert np.median(ma[:-1]) < np.median(error["galerkin"][:-1]) / 10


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
    # the Galerkin outputs: with the gust velocity itself as input (no filter) the
    # mode-acceleration outputs would feed the white noise through
    galerkin = {"modes": 4, "mode_acceleration": False}
    start = periodic_covariance_at(blade_manoeuvre_system(model, held, gust, **galerkin), 0.0,
                                   2 * np.pi / omega)
    times = np.array([0.5, 2.0, 3.5])
    grid = np.linspace(0.0, 3.5, 701)
    exact = propagate_covariance(blade_manoeuvre_system(model, schedule, gust, **galerkin),
                                 start, grid)["output_variance"].values[[100, 400, 700]]
    run_in = schedule.held_before(4.0)
    frequencies = np.linspace(0.0, 200.0, 2001)
    spectrum = evolutionary_spectrum(blade_manoeuvre_system(model, run_in, None, **galerkin),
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
    |U_T|), K_a = diag(q |U_T|) V cos psi S, projected on the mass-normalised modes;
    the Galerkin outputs (the mode-acceleration C(t) has its own checks above).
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
                                    reverse_flow=reverse_flow, mode_acceleration=False)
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


@pytest.mark.parametrize("modes", [3, 4])
def test_the_study_reads_both_ways_and_checks_them_against_all_modes(tmp_path, modes):
    """The manoeuvre study on a 4-element blade through a 2 s slowing: with 3 modes the
    two readings differ and both start errors are stored (mode acceleration the closer,
    as measured in every case of blade/manoeuvre.py); with all 4 modes the readings are
    the same to rounding (1e-7, as the all-modes test above), their start errors are
    rounding, and the tie keeps mode acceleration (the choice must not follow the
    rounding)."""
    from rotorrandom.cases.base import resolve_case
    from rotorrandom.studies.manoeuvre import manoeuvre_study

    text = resolve_case("articulated").read_text().replace("elements = 20", "elements = 4")
    text += ("\n[schedule]\ntime = [0.0, 2.0]\nrotor_speed = [23.1, 18.0]\n"
             f"airspeed = [10.0, 10.0]\nrealizations = 0\nlocally_stationary_points = 2\n"
             f"blade_modes = {modes}\n")
    case = tmp_path / "tiny.toml"
    case.write_text(text)
    ds = manoeuvre_study(case)
    error = ds["blade_modal_error"].values[:, 1:]  # the hinge carries no moment
    assert ds.attrs["blade_outputs"] == "mode acceleration"
    assert list(ds["reading"].values) == ["mode acceleration", "galerkin"]
    one, other = ds["moment_variance"].values, ds["moment_variance_other"].values
    if modes == 4:
        np.testing.assert_allclose(one, other, rtol=1e-7)
        assert np.abs(error).max() < 1e-7
    else:
        assert np.abs(one - other).max() > 1e-4 * one.max()
        assert ds.attrs["blade_modal_rms_error"] < ds.attrs["blade_modal_rms_error_other"]
        assert np.all(np.isfinite(error))
