"""Non-stationary response (issue 17, items 1, 2, 4): schedules, exact covariance
propagation of a time-varying system, crossing rates, Monte Carlo of repeated runs.

References independent of the propagation: solve_ivp of the Lyapunov differential
equation written here; the periodic Lyapunov solution of the rotor frozen at a
constant schedule; scipy's continuous Lyapunov solver for hover; a Monte Carlo
ensemble with its sampling error; quadrature of the schedule's rotor speed.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from rotorrandom.errors import InputError
from rotorrandom.flapping.manoeuvre import (
    Schedule,
    flapping_manoeuvre,
    frozen_covariance,
    manoeuvre_system,
)
from rotorrandom.periodic.time_varying import TimeVaryingSystem, propagate_covariance
from rotorrandom.simulation.manoeuvre import simulate_manoeuvre
from rotorrandom.spectra import Dryden, FirstOrder
from rotorrandom.spectra.rice import correlated_upcrossing_rate

GUST = Dryden(sigma=1.0, scale_length=150.0, airspeed=40.0)
RADIUS = 8.53


def _scalar_system(a, b):
    def matrices(t):
        nt = t.size
        return (-a(t).reshape(nt, 1, 1), b(t).reshape(nt, 1, 1), np.ones((nt, 1, 1)))

    return TimeVaryingSystem(matrices, 1, 1, 1)


def test_scalar_propagation_against_solve_ivp():
    """x' = -a(t) x + b(t) w: P' = -2 a P + b^2, integrated by solve_ivp (rtol 1e-12);
    the propagation's per-interval error estimate is 1e-9, extrapolated well below."""
    a = lambda t: 1.0 + 0.8 * np.sin(3.0 * t) + 0.5 * t  # noqa: E731
    b = lambda t: 1.0 + 0.5 * np.cos(2.0 * t)  # noqa: E731
    times = np.linspace(0.0, 4.0, 21)
    result = propagate_covariance(_scalar_system(a, b), [[0.3]], times)
    reference = scipy.integrate.solve_ivp(
        lambda t, p: -2 * a(np.array([t]))[0] * p + b(np.array([t]))[0] ** 2,
        (0.0, 4.0), [0.3], t_eval=times, rtol=1e-12, atol=1e-14,
    ).y[0]
    np.testing.assert_allclose(result["output_variance"].values[:, 0], reference, rtol=1e-8)


def test_ornstein_uhlenbeck_with_decaying_rate_closed_form():
    """x' = -k/(1+t) x + b w: P(t) = (1+t)^(-2k) [P0 + b^2 ((1+t)^(2k+1) - 1)/(2k+1)]
    (integrating factor (1+t)^(2k)); to 1e-10 (the interval maps' error estimate 1e-9
    before Richardson extrapolation)."""
    k, b, p0 = 1.5, 0.8, 0.2
    times = np.linspace(0.0, 5.0, 26)
    result = propagate_covariance(
        _scalar_system(lambda t: k / (1 + t), lambda t: b + 0 * t), [[p0]], times
    )
    closed = (1 + times) ** (-2 * k) * (p0 + b**2 * ((1 + times) ** (2 * k + 1) - 1) / (2 * k + 1))
    np.testing.assert_allclose(result["output_variance"].values[:, 0], closed, rtol=1e-10)


def test_constant_schedule_keeps_the_periodic_covariance():
    """A schedule held constant (mu = 0.3): the propagated covariance stays the periodic
    one of the frozen rotor (periodic Lyapunov at psi(t)) at every time, 1e-9."""
    omega = 23.1
    speed = 0.3 * omega * RADIUS
    schedule = Schedule([0.0, 2.0], [omega, omega], [speed, speed], RADIUS)
    times = np.linspace(0.0, 1.0, 11)
    result = flapping_manoeuvre(schedule, 8.0, GUST, times)
    frozen = np.array([frozen_covariance(schedule, 8.0, GUST, t)[0, 0] for t in times])
    np.testing.assert_allclose(result["variance"].values, frozen, rtol=1e-9)


def test_hover_frozen_covariance_is_the_constant_lyapunov_solution():
    """V = 0: constant coefficients; the frozen covariance against scipy's Lyapunov solver
    on the physical-time matrices (written out here), 1e-10."""
    omega, gamma = 23.1, 8.0
    schedule = Schedule([0.0, 1.0], [omega, omega], [0.0, 0.0], RADIUS)
    filt = GUST.shaping_filter()
    q = filt.a.shape[0]
    forcing = gamma * omega / 8 / (0.7 * RADIUS)
    a = np.zeros((2 + q, 2 + q))
    a[0, 1] = 1.0
    a[1, 0], a[1, 1] = -(omega**2), -gamma * omega / 8
    a[1, 2:] = forcing * filt.c[0]
    a[2:, 2:] = filt.a
    b = np.zeros((2 + q, 1))
    b[1, 0] = forcing * filt.d[0, 0]
    b[2:, 0] = filt.b[:, 0]
    reference = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    np.testing.assert_allclose(frozen_covariance(schedule, gamma, GUST, 0.3), reference,
                               rtol=1e-10, atol=1e-14 * np.abs(reference).max())


def test_run_down_monte_carlo_against_exact():
    """Rotor speed 23.1 -> 5 rad/s in 4 s at V = 20 m/s: ensemble of 400 manoeuvres.
    Variance at 9 times within 4 standard errors (var sqrt(2/(N-1)), Gaussian sample;
    4 for 9 correlated comparisons) and the expected number of zero up-crossings
    (integral of Rice's correlated rate) within 3 standard errors of the ensemble's
    count. The records are sampled at 92 points per second, 4 per flap period at the
    start; the discrete count misses crossings between samples of the fast part, a
    bias measured as < 1 % here (the flapping follows the slow gust)."""
    schedule = Schedule([0.0, 4.0, 8.0], [23.1, 23.1, 5.0], [20.0, 20.0, 20.0], RADIUS)
    times = np.linspace(0.0, 8.0, 737)
    exact = flapping_manoeuvre(schedule, 8.0, GUST, times)
    system = manoeuvre_system(schedule, 8.0, GUST)
    start = frozen_covariance(schedule, 8.0, GUST, 0.0)
    mc = simulate_manoeuvre(system, start, times, realizations=400, rng=1967)
    pick = slice(0, None, 92)
    z = (mc["variance"].values[pick, 0] - exact["variance"].values[pick]) / mc[
        "variance_standard_error"].values[pick, 0]
    assert np.abs(z).max() < 4.0
    expected = float(exact["expected_upcrossings"].sel(level=0.0))
    count = float(mc["upcrossings"].sel(output="beta"))
    error = float(mc["upcrossings_standard_error"].sel(output="beta"))
    assert abs(count - expected) < 3 * error


def test_correlated_rice_reduces_to_eq_2_1_16():
    """r = 0: (1/2 pi)(s2/s1) exp(-a^2 / (2 s1^2)); and a check of the general form
    against the integral p(a) int_0^inf v p(v | a) dv by quadrature."""
    a, v1, v2 = np.array([0.0, 0.7, 1.5]), 2.0, 9.0
    expected = np.sqrt(v2 / v1) / (2 * np.pi) * np.exp(-(a**2) / (2 * v1))
    np.testing.assert_allclose(correlated_upcrossing_rate(a, v1, v2, 0.0), expected, rtol=1e-14)
    c12 = 0.6 * np.sqrt(v1 * v2)
    cov = np.array([[v1, c12], [c12, v2]])
    inv = np.linalg.inv(cov)
    norm = 1.0 / (2 * np.pi * np.sqrt(np.linalg.det(cov)))
    for level in a:
        density = lambda v, x=level: v * norm * np.exp(  # noqa: E731
            -0.5 * (inv[0, 0] * x**2 + 2 * inv[0, 1] * x * v + inv[1, 1] * v**2))
        reference = scipy.integrate.quad(density, 0.0, np.inf, epsabs=1e-14)[0]
        rate = float(correlated_upcrossing_rate(level, v1, v2, c12))
        assert rate == pytest.approx(reference, rel=1e-9)


def test_schedule_azimuth_is_the_integral_of_the_rotor_speed():
    schedule = Schedule([0.0, 1.0, 3.0], [20.0, 10.0, 0.0], [0.0, 5.0, 5.0], RADIUS,
                        initial_azimuth=0.4)
    for t in (0.3, 1.0, 2.2, 3.0):
        reference = 0.4 + scipy.integrate.quad(lambda s: float(schedule.omega(s)[0]), 0.0, t,
                                               points=[1.0])[0]
        assert float(schedule.azimuth(t)[0]) == pytest.approx(reference, rel=1e-12)


def test_advance_ratio_schedule():
    schedule = Schedule.from_advance_ratio([0.0, 1.0], [20.0, 10.0], [0.1, 0.3], RADIUS)
    np.testing.assert_allclose(schedule.airspeed, [0.1 * 20 * RADIUS, 0.3 * 10 * RADIUS])


@pytest.mark.parametrize(
    ("build", "words"),
    [
        (lambda: Schedule([0.0, 0.0], [1.0, 1.0], [0.0, 0.0], RADIUS), "time"),
        (lambda: Schedule([0.0, 1.0], [1.0, -1.0], [0.0, 0.0], RADIUS), "rotor_speed = -1"),
        (lambda: Schedule([0.0, 1.0], [1.0, 1.0], [0.0, np.nan], RADIUS), "airspeed"),
        (lambda: Schedule([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], 0.0), "radius = 0"),
        (lambda: Schedule.from_advance_ratio([0, 1], [1, 1], [0.1, -0.2], RADIUS),
         "advance_ratio = -0.2"),
        (lambda: frozen_covariance(Schedule([0.0, 1.0], [0.0, 1.0], [0.0, 0.0], RADIUS), 8.0,
                                   GUST, 0.0), "rotor_speed > 0"),
        (lambda: manoeuvre_system(Schedule([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], RADIUS), 8.0,
                                  GUST.to_azimuth(20.0)), "rad/s"),
        (lambda: manoeuvre_system(Schedule([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], RADIUS), 0.0,
                                  GUST), "lock_number = 0"),
        (lambda: propagate_covariance(_scalar_system(np.ones_like, np.ones_like), [[-1.0]],
                                      [0.0, 1.0]), "positive semi-definite"),
        (lambda: propagate_covariance(_scalar_system(np.ones_like, np.ones_like), [[1.0]],
                                      [0.0, 0.0]), "strictly increasing"),
        (lambda: Schedule([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], RADIUS).azimuth(2.0), "span"),
        (lambda: Schedule([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], RADIUS).omega(2.0), "span"),
    ],
)
def test_bad_manoeuvre_inputs(build, words):
    with pytest.raises(InputError) as info:
        build()
    assert words in str(info.value)


def test_first_order_gust_in_rad_per_second_is_accepted():
    schedule = Schedule([0.0, 1.0], [20.0, 20.0], [0.0, 0.0], RADIUS)
    system = manoeuvre_system(schedule, 6.0, FirstOrder(bandwidth=2.0, frequency_unit="rad/s"))
    assert system.n_states == 3


@pytest.mark.slow
def test_evolutionary_spectrum_integrates_to_the_propagated_variance():
    """Run-down 100 % -> 20 % speed: int S_beta(t, w) dw against the propagated
    covariance of the system with the gust filter in series, two independent routes
    (frequency response by RK4 with step-halving estimate 1e-7; covariance by the
    Magnus/Van Loan maps). Two-sided from w >= 0 by symmetry, trapezoid in 0.1 rad/s
    steps on 0..200 rad/s (0.2 rad/s steps err by 1.5e-3: the gust PSD falls within
    V/L = 0.27 rad/s). Measured 8e-7 (the tail beyond 200 rad/s and the trapezoid);
    tolerance 1e-5."""
    from rotorrandom.periodic.evolutionary import evolutionary_spectrum

    schedule = Schedule([0.0, 2.0, 6.0], [23.1, 23.1, 0.2 * 23.1], [20.0, 20.0, 20.0], RADIUS)
    times = np.array([1.0, 3.0, 4.5, 6.0])
    exact = flapping_manoeuvre(schedule, 8.0, GUST, times)
    run_in = schedule.held_before(3.0)
    omega = np.linspace(0.0, 200.0, 2001)
    spectrum = evolutionary_spectrum(manoeuvre_system(run_in, 8.0), GUST, omega, times,
                                     start=run_in.start)
    variance = 2 * np.trapezoid(spectrum["psd"].sel(output="beta").values, omega, axis=1)
    np.testing.assert_allclose(variance, exact["variance"].values, rtol=1e-5)


def test_transition_monte_carlo_against_exact():
    """Transition mu 0 -> 0.3 in 4 s at full rotor speed (then held 1 s): 400 runs,
    variance at 11 times within 4 standard errors, expected zero up-crossings
    within 3."""
    omega = 23.1
    top = 0.3 * omega * RADIUS
    schedule = Schedule([0.0, 4.0, 5.0], [omega] * 3, [0.0, top, top], RADIUS)
    times = np.linspace(0.0, 5.0, 501)  # 27 samples per rev: the count's bias < 1 %
    exact = flapping_manoeuvre(schedule, 8.0, GUST, times)
    system = manoeuvre_system(schedule, 8.0, GUST)
    start = frozen_covariance(schedule, 8.0, GUST, 0.0)
    mc = simulate_manoeuvre(system, start, times, realizations=400, rng=12)
    pick = slice(0, None, 50)
    z = (mc["variance"].values[pick, 0] - exact["variance"].values[pick]) / mc[
        "variance_standard_error"].values[pick, 0]
    assert np.abs(z).max() < 4.0
    expected = float(exact["expected_upcrossings"].sel(level=0.0))
    count = float(mc["upcrossings"].sel(output="beta"))
    assert abs(count - expected) < 3 * float(mc["upcrossings_standard_error"].sel(output="beta"))


@pytest.mark.slow
def test_locally_stationary_error_falls_as_the_ramp_slows():
    """Run-down 100 % -> 20 % speed at 20 m/s over T seconds: the largest relative
    variance error of the locally stationary approximation (frozen rotor at each
    time, at 17 times) against the exact history falls with T. Measured 0.570, 0.112,
    0.0276, 0.0030 at T = 8, 32, 128, 512 s: about 1/T from 32 to 128 s, faster
    beyond. (The scale is the schedule's rate Omega'/Omega against the flap decay
    rate gamma Omega / 16: the gust's scale length barely moves it.) Asserted: a
    fall by > 3 from 32 to 128 s and below 0.05 at 128 s."""
    errors = []
    for duration in (32.0, 128.0):
        schedule = Schedule([0.0, duration], [23.1, 0.2 * 23.1], [20.0, 20.0], RADIUS)
        times = np.linspace(0.0, duration, 17)
        exact = flapping_manoeuvre(schedule, 8.0, GUST, times)["variance"].values
        frozen = np.array([frozen_covariance(schedule, 8.0, GUST, t)[0, 0] for t in times])
        errors.append(float(np.abs(frozen / exact - 1).max()))
    assert errors[0] / errors[1] > 3.0
    assert errors[1] < 0.05


@pytest.mark.parametrize("reverse_flow", [False, True])
def test_strip_theory_in_physical_time_equals_the_azimuth_equation(reverse_flow):
    """A schedule held at mu = 0.8 (reverse flow over a third of the span): the frozen
    flapping variance of the physical-time strip model against the periodic Lyapunov
    variance of FlappingEquation.from_rotor(theory="strip", input="gust") driven by the
    gust ratio spectrum, built independently in azimuth time (its own coefficient
    series); 1e-6 (the series tolerance of the azimuth model is 1e-4 in sup norm, but
    the Magnus routes of both integrate the exact functions)."""
    import warnings

    from rotorrandom import FlappingEquation
    from rotorrandom.errors import RotorRandomWarning
    from rotorrandom.flapping.equation import gust_ratio_spectrum
    from rotorrandom.flapping.manoeuvre import FlapTheory
    from rotorrandom.periodic import covariance

    omega, mu, gamma, e = 23.1, 0.8, 6.0, 0.05
    speed = mu * omega * RADIUS
    schedule = Schedule([0.0, 1.0], [omega, omega], [speed, speed], RADIUS)
    flap = FlapTheory("strip", hinge_offset=e, reverse_flow=reverse_flow)
    mine = frozen_covariance(schedule, gamma, GUST, 0.0, flap)[0, 0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)
        eq = FlappingEquation.from_rotor(gamma, mu, theory="strip", hinge_offset=e,
                                         reverse_flow=reverse_flow, input="gust")
    ratio = gust_ratio_spectrum(GUST, omega, RADIUS)
    system = eq.to_periodic_system().series([ratio.shaping_filter()])
    reference = float(covariance(system, azimuth=[0.0])["output_variance"].values[0, 0])
    assert mine == pytest.approx(reference, rel=1e-6)


def test_evolutionary_estimate_from_records_matches_its_exact_expectation():
    """Run-down 23.1 -> 12 rad/s in 3 s at 20 m/s: the short-time Fourier estimate from
    300 Monte Carlo manoeuvres against its exact expectation (two-time covariance of
    the exact discretisation, window and aliasing included), at 0.5-60 rad/s in every
    frame: |z| < 4.5 everywhere and the mean z within +-1 (a bias, e.g. a wrong window
    normalisation, shifts every z; the z are strongly correlated across frequency and
    overlapping frames, about 30 independent values here, so their rms is not tested:
    measured 0.71)."""
    from rotorrandom.estimation.evolutionary import (
        evolutionary_estimate,
        expected_evolutionary_estimate,
    )
    from rotorrandom.periodic.time_varying import step_maps

    schedule = Schedule([0.0, 3.0], [23.1, 12.0], [20.0, 20.0], RADIUS)
    times = np.linspace(0.0, 3.0, 601)
    h = times[1] - times[0]
    system = manoeuvre_system(schedule, 8.0, GUST)
    start = frozen_covariance(schedule, 8.0, GUST, 0.0)
    covariance = propagate_covariance(system, start, times)["state_covariance"].values
    maps = step_maps(system, times)
    mc = simulate_manoeuvre(system, start, times, realizations=300, rng=5, store_records=True)
    records = mc["record"].sel(output="beta").values
    omega = np.linspace(0.5, 60.0, 40)
    estimate = evolutionary_estimate(records, h, omega, frame_samples=100)
    expected = expected_evolutionary_estimate(maps.transition, covariance,
                                              [1.0] + [0.0] * (system.n_states - 1), h, omega,
                                              frame_samples=100)
    z = (estimate["psd"].values - expected) / estimate["psd_standard_error"].values
    assert np.abs(z).max() < 4.5
    assert abs(float(np.mean(z))) < 1.0


def test_batched_evolutionary_estimates_equal_the_frame_by_frame_loops():
    """The short-time estimate (two real products) and its exact expectation (all frames
    batched, issue 27) equal the former frame-by-frame loops, written out here, to
    rounding."""
    import scipy.signal

    from rotorrandom.estimation.evolutionary import (
        evolutionary_estimate,
        expected_evolutionary_estimate,
    )

    rng = np.random.default_rng(4)
    n, samples, length, h = 3, 300, 40, 0.05
    omega = np.linspace(0.5, 20.0, 7)
    records = rng.standard_normal((5, samples))
    phi = 0.9 * np.eye(n) + 0.05 * rng.standard_normal((samples - 1, n, n))
    root = rng.standard_normal((samples, n, n))
    p = root @ np.swapaxes(root, 1, 2)
    c = rng.standard_normal(n)
    window = scipy.signal.windows.hann(length, sym=False)
    phase = np.exp(-1j * np.outer(np.arange(length), omega) * h)
    starts = np.arange(0, samples - length + 1, length // 2)
    scale = h / (2 * np.pi * np.sum(window**2))
    frames = records[:, starts[:, None] + np.arange(length)[None, :]] * window
    spectra = np.abs(frames @ phase) ** 2 * scale
    estimate = evolutionary_estimate(records, h, omega, frame_samples=length)
    np.testing.assert_allclose(estimate["psd"].values, spectra.mean(axis=0), rtol=1e-13)
    expected = np.empty((starts.size, omega.size))
    for f, k in enumerate(starts):
        lagged = np.zeros((length, length))
        state = p[k:k + length] @ c
        for j in range(length):
            lagged[j, : j + 1] = state[: j + 1] @ c
            if j + 1 < length:
                state[: j + 1] = state[: j + 1] @ phi[k + j].T
        cov = np.tril(lagged) + np.tril(lagged, -1).T
        weighted = window[:, None] * cov * window[None, :]
        expected[f] = np.real(np.einsum("jw,jl,lw->w", np.conj(phase), weighted, phase))
    got = expected_evolutionary_estimate(phi, p, c, h, omega, frame_samples=length)
    np.testing.assert_allclose(got, expected * scale, rtol=0,
                               atol=1e-13 * np.abs(expected * scale).max())
