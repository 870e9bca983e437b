"""The blade in forward flight: hover limit, rigid-flap projection (eq. 3.1.1), Monte Carlo."""

from __future__ import annotations

import warnings
from typing import get_args

import numpy as np
import pytest

from rotorrandom import Blade, simulate
from rotorrandom.blade import forward_flight_rms, forward_flight_system
from rotorrandom.cases.bending import load_blade_case
from rotorrandom.errors import InputError, RotorRandomWarning
from rotorrandom.loads import GustLoads
from rotorrandom.options import SolutionRoute
from rotorrandom.periodic import harmonic_psd
from rotorrandom.response import bending_rms
from rotorrandom.spectra import Dryden, FirstOrder

OMEGA = 30.0  # rad/s
RADIUS = 5.0  # m
MASS_PER_LENGTH = 10.0  # kg/m
CHORD = 0.3  # m


def cantilever(elements: int, flap_stiffness: float = 2.0e5):
    return Blade.uniform(
        RADIUS, MASS_PER_LENGTH, flap_stiffness, rotor_speed=OMEGA, chord=CHORD
    ).discretize(elements)


def hinged(elements: int):
    return Blade.uniform(
        RADIUS, MASS_PER_LENGTH, 2.0e5, rotor_speed=OMEGA, root="hinged", hub_radius=0.0,
        chord=CHORD,
    ).discretize(elements)


# ------------------------------------------------------------------ 1. hover limit
def test_zero_advance_ratio_equals_hover_lyapunov():
    """mu = 0: periodic covariance (here) vs the constant Lyapunov of response.bending_rms."""
    model = cantilever(8)
    gust = Dryden(1.0, 100.0, 50.0)  # rad/s, SI
    hover = bending_rms(model, GustLoads(model, gust, correlation="full"))
    forward = forward_flight_rms(model, gust, 0.0)
    # both exact for a constant system (Magnus/Van Loan is exact there): round-off only;
    # measured 2e-13 (deflection), 2e-12 (moment)
    np.testing.assert_allclose(forward.rms_deflection, hover.rms_deflection, rtol=1e-8)
    np.testing.assert_allclose(forward.rms_moment, hover.rms_moment, rtol=1e-8)
    # a constant system: the same RMS at every azimuth
    np.testing.assert_allclose(
        forward.rms_deflection_by_azimuth, np.broadcast_to(forward.rms_deflection, (64, 8)),
        rtol=1e-8,
    )
    # the route is named with the one vocabulary (options.SolutionRoute)
    assert forward.attrs["method"] == "periodic-lyapunov"
    assert forward.attrs["method"] in get_args(SolutionRoute)


def test_zero_advance_ratio_damping_is_the_hover_damping():
    """C(psi) at mu = 0 is model.damping (eq. 4.1.1) and K_a vanishes; exact up to round-off."""
    model = cantilever(6)
    system = forward_flight_system(model, 0.0)
    assert system.is_constant
    a = system.a[system.harmonics].real
    m = model.elements
    damping = -model.mass @ a[m:, m:] * OMEGA
    stiffness = -model.mass @ a[m:, :m] * OMEGA**2
    np.testing.assert_allclose(damping, model.damping, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(stiffness, model.stiffness, rtol=1e-12, atol=1e-6)


# -------------------------------------------------- 2. rigid-flap projection, eq. 3.1.1
def flap_projection(model, mu: float, psi: np.ndarray):
    """phi^T (.) phi / I_b of damping, stiffness and alpha input for phi = x_n (y = beta r).

    In azimuth time the blocks of A are -M^-1 C / Omega and -M^-1 (K + K_a) / Omega^2, so
    phi^T M (-A22) phi / I_b = phi^T C phi / (I_b Omega) etc.; all dimensionless per rev.
    """
    m = model.elements
    phi = model.positions
    mass = model.mass
    ib = phi @ mass @ phi
    a, _, _, _ = forward_flight_system(model, mu, reverse_flow=False).matrices(psi)
    _, b_alpha, _, _ = forward_flight_system(
        model, mu, input="pitch", reverse_flow=False
    ).matrices(psi)
    damping = np.einsum("i,ij,tjk,k->t", phi, mass, -a[:, m:, m:], phi) / ib
    stiffness = np.einsum("i,ij,tjk,k->t", phi, mass, -a[:, m:, :m], phi) / ib
    forcing = np.einsum("i,ij,tj->t", phi, mass, b_alpha[:, m:, 0]) / ib
    lock = model.air_density * model.lift_slope * CHORD * RADIUS**4 / ib
    return damping, stiffness, forcing, lock


def closed_forms(lock: float, mu: float, psi: np.ndarray):
    """Continuous-blade integrals, derived here (hinged, zero offset, uniform chord):

    damping   (gamma/2) int_0^1 (x + mu sin) x^2 dx      = (gamma/8)(1 + (4/3) mu sin)
    K_a       (gamma/2) mu cos int_0^1 (x + mu sin) x dx = gamma mu cos (1/6 + mu sin / 4)
    input     (gamma/2) int_0^1 (x + mu sin)^2 x dx      = (gamma/8)(1 + (8/3) mu sin
                                                              + 2 mu^2 sin^2)
    (slope of y = beta r is beta everywhere; S @ x_n = 1 exactly for a zero hub radius).
    """
    s, c = np.sin(psi), np.cos(psi)
    damping = lock / 8 * (1 + 4 / 3 * mu * s)
    stiffness = 1 + lock * mu * c * (1 / 6 + mu * s / 4)
    forcing = lock / 8 * (1 + 8 / 3 * mu * s + 2 * mu**2 * s**2)
    return damping, stiffness, forcing


def test_rigid_flap_projection_converges_to_eq_3_1_1_at_second_order():
    mu = 0.3
    psi = np.linspace(0, 2 * np.pi, 73)
    errors = []
    for m in (10, 20, 40):
        model = hinged(m)
        phi = model.positions
        ib = phi @ model.mass @ phi
        # the model's rigid flapping mode is exact: phi^T K phi = I_b Omega^2 to round-off
        assert phi @ model.stiffness @ phi / (ib * OMEGA**2) == pytest.approx(1.0, rel=1e-11)
        np.testing.assert_allclose(model.slope_matrix @ phi, 1.0, rtol=1e-12)
        got = flap_projection(model, mu, psi)
        want = closed_forms(got[3], mu, psi)
        errors.append([np.abs(g - w).max() for g, w in zip(got[:3], want, strict=True)])
    errors = np.array(errors)  # (3 meshes, 3 terms)
    order = np.log2(errors[:-1] / errors[1:])
    # midpoint sums of smooth integrands: error O(1/m^2); measured errors / gamma at
    # m = 10, 20, 40: damping 7.5e-4, 1.9e-4, 4.7e-5; K_a 1.25e-4, 3.1e-5, 7.8e-6;
    # input 8.75e-4, 2.2e-4, 5.5e-5: orders 2.000 (K_a 1.9998, round-off of K ~ 1e-10)
    assert np.all((order > 1.9) & (order < 2.1)), order
    assert np.all(errors[-1] < 1e-4 * got[3]), errors


def test_rigid_flap_projection_matches_printed_eq_3_1_1_to_order_mu_squared():
    """Eq. 3.1.1 as printed drops the mu^2 terms: the difference is exactly those terms."""
    mu = 0.3
    psi = np.linspace(0, 2 * np.pi, 73)
    s, c = np.sin(psi), np.cos(psi)
    damping, stiffness, forcing, lock = flap_projection(hinged(40), mu, psi)
    printed_damping = lock / 8 * (1 + 4 / 3 * mu * s)
    printed_stiffness = 1 + lock / 6 * mu * c
    printed_forcing = lock / 8 * (1 + 8 / 3 * mu * s)
    # discretisation error at m = 40 <= 5.5e-5 gamma (measured, previous test): bound 2e-4
    tol = 2e-4 * lock
    np.testing.assert_allclose(damping, printed_damping, atol=tol)  # no mu^2 term
    np.testing.assert_allclose(stiffness - printed_stiffness, lock * mu**2 * s * c / 4, atol=tol)
    np.testing.assert_allclose(forcing - printed_forcing, lock * mu**2 * s**2 / 4, atol=tol)
    # and these mu^2 terms (max 0.011 gamma, 0.022 gamma) are far above that bound
    assert np.abs(stiffness - printed_stiffness).max() > 50 * tol
    assert np.abs(forcing - printed_forcing).max() > 100 * tol


# ------------------------------------------------------------------- 3. Monte Carlo
@pytest.mark.slow
def test_forward_flight_rms_against_monte_carlo():
    mu = 0.3
    model = cantilever(5, flap_stiffness=2.0e4)  # modes 1.04, 2.97, 6.5, 14.0, 45 per rev
    gust = FirstOrder(OMEGA, 1.0, frequency_unit="rad/s")  # bandwidth 1/rev
    exact = forward_flight_rms(model, gust, mu, reverse_flow=False)
    hover = forward_flight_rms(model, gust, 0.0)
    system = forward_flight_system(model, mu, reverse_flow=False)
    ds = simulate(system, inputs=[gust.to_azimuth(OMEGA)], revolutions=200, realizations=128,
                  rng=0)
    # outputs: deflections 0..4, then moments 0..4; mid and tip deflection, root moment
    mid, tip, root = 2, 4, 5
    exact_var = np.array([exact.rms_deflection[2], exact.rms_deflection[4], exact.rms_moment[0]])
    hover_var = np.array([hover.rms_deflection[2], hover.rms_deflection[4], hover.rms_moment[0]])
    exact_var, hover_var = exact_var**2, hover_var**2
    mc = ds.variance.values[[mid, tip, root]]
    se = ds.variance_standard_error.values[[mid, tip, root]]
    # sampling error: within 4 standard errors (measured z = -0.48, -0.43, -0.53; SE 0.7 %)
    assert np.all(np.abs(mc - exact_var) < 4 * se), (mc, exact_var, se)
    # the test discriminates: forward flight raises the variance 12-13 % over hover (> 15 SE)
    assert np.all(np.abs(exact_var - hover_var) > 10 * se)
    # azimuth-resolved variance, tip deflection, 64 azimuths (Bonferroni-safe 4.5 SE;
    # measured max |z| = 1.08 while the exact tip RMS varies 0.158..0.228 m over the rev)
    by_az = ds.variance_by_azimuth.values[:, tip]
    by_az_se = ds.variance_by_azimuth_standard_error.values[:, tip]
    exact_az = exact.rms_deflection_by_azimuth.values[:, 4] ** 2
    assert by_az.shape == exact_az.shape
    assert np.all(np.abs(by_az - exact_az) < 4.5 * by_az_se)


def test_forward_flight_rms_equals_integral_of_harmonic_psd():
    """Time-averaged variance (periodic Lyapunov) = integral of the exact harmonic PSD."""
    mu = 0.3
    model = cantilever(5, flap_stiffness=2.0e4)
    gust = FirstOrder(OMEGA, 1.0, frequency_unit="rad/s")
    exact = forward_flight_rms(model, gust, mu, reverse_flow=False)
    system = forward_flight_system(model, mu, reverse_flow=False)
    omega = np.linspace(-40.0, 40.0, 8001)  # per rev
    psd = harmonic_psd(system, gust.to_azimuth(OMEGA), omega)
    diagonal = np.real(np.diagonal(psd.values, axis1=1, axis2=2))
    integral = np.trapezoid(diagonal, omega, axis=0)[[4, 5]]  # tip deflection, root moment
    want = np.array([exact.rms_deflection[4], exact.rms_moment[0]]) ** 2
    # truncation of the tails beyond 40/rev and the trapezoid rule: measured 5e-7
    np.testing.assert_allclose(integral, want, rtol=1e-5)


# ---------------------------------------------------------------------- 4. bad input
@pytest.mark.parametrize("value", [-0.1, np.nan, np.inf, "fast", True, 10.5])
def test_bad_advance_ratio_names_the_argument(value):
    # the one hard limit of the package (flapping.equation.ADVANCE_RATIO) and its message
    allowed = r"^advance_ratio = .*: allowed is a finite number in \[0, 10\]"
    with pytest.raises(InputError, match=allowed):
        forward_flight_system(cantilever(4), value)


def test_other_bad_arguments_name_themselves():
    model = cantilever(4)
    with pytest.raises(InputError, match="input"):
        forward_flight_system(model, 0.1, input="pressure")
    with pytest.raises(InputError, match="azimuth_steps"):
        forward_flight_rms(model, FirstOrder(OMEGA, frequency_unit="rad/s"), 0.1, azimuth_steps=0)
    with pytest.raises(InputError, match="gust_spectrum"):
        forward_flight_rms(model, object(), 0.1)
    bare = Blade.uniform(RADIUS, MASS_PER_LENGTH, 2.0e5, rotor_speed=OMEGA).discretize(4)
    with pytest.raises(InputError, match="chord"):
        forward_flight_system(bare, 0.1)


def test_high_advance_ratio_warns():
    with pytest.warns(RotorRandomWarning, match="quasi-static linear"):
        forward_flight_system(cantilever(4), 0.6, reverse_flow=False)
    # with reverse flow treated the warning of the model without it does not apply
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        forward_flight_system(cantilever(4), 0.6)


# --------------------------------------------- 5. the exact route at real size, modal route
def articulated(elements: int):
    built = load_blade_case("articulated").build()
    return built.blade.discretize(elements), built.gust_spectrum


@pytest.mark.parametrize("elements", [6, pytest.param(10, marks=pytest.mark.slow)])
def test_spectral_and_default_routes_equal_magnus_route(elements):
    """The harmonic-domain Lyapunov and the default (the Floquet factorisation by
    slow-fast decoupling) against the Magnus step maps, mu = 0.3."""
    model, gust = articulated(elements)
    spectral = forward_flight_rms(model, gust, 0.3, reverse_flow=False,
                                  covariance_method="spectral")
    default = forward_flight_rms(model, gust, 0.3, reverse_flow=False)
    magnus = forward_flight_rms(model, gust, 0.3, covariance_method="magnus", reverse_flow=False)
    assert spectral.attrs["covariance_method"] == "spectral"
    assert default.attrs["covariance_method"] == "floquet"
    assert magnus.attrs["covariance_method"] == "magnus"
    for got in (spectral, default):
        for name in ("rms_deflection", "rms_moment", "rms_deflection_by_azimuth",
                     "rms_moment_by_azimuth"):
            want = magnus[name].values
            # measured 1.2e-12 of the largest value (all routes); the hinge moment is zero
            np.testing.assert_allclose(got[name].values, want, rtol=1e-8,
                                       atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("covariance_method", ["spectral", "magnus"])
def test_zero_advance_ratio_equals_bending_rms_to_1e_10(covariance_method):
    model = cantilever(8)
    gust = Dryden(1.0, 100.0, 50.0)
    hover = bending_rms(model, GustLoads(model, gust, correlation="full"))
    forward = forward_flight_rms(model, gust, 0.0, covariance_method=covariance_method)
    np.testing.assert_allclose(forward.rms_deflection, hover.rms_deflection, rtol=1e-10)
    np.testing.assert_allclose(forward.rms_moment, hover.rms_moment, rtol=1e-10)


def test_all_modes_is_the_exact_route_and_six_modes_within_their_measured_error():
    model, gust = articulated(20)
    exact = forward_flight_rms(model, gust, 0.3, reverse_flow=False)
    full = forward_flight_rms(model, gust, 0.3, modes=20, reverse_flow=False)
    assert full.attrs["modes"] == 20
    assert exact.attrs["modes"] == 20
    for name in ("rms_deflection", "rms_moment"):
        np.testing.assert_allclose(full[name], exact[name], rtol=1e-12, atol=0)
    # a Galerkin change of coordinates with all modes: the same RMS (measured 3e-15)
    system = forward_flight_system(model, 0.3, modes=20, reverse_flow=False)
    assert system.n_states == 40
    assert system.state_names[0] == "q0"
    six = forward_flight_rms(model, gust, 0.3, modes=6, reverse_flow=False)
    assert six.attrs["modes"] == 6
    moment, got = exact.rms_moment.values, six.rms_moment.values
    joints = slice(1, None)  # the hinge moment is zero
    # measured: deflections 1.2e-5; moments 3.3e-4 at every joint, the outermost
    # (0.09 of the largest moment) included (2.2 % without the resonant correction)
    np.testing.assert_allclose(got[joints], moment[joints], rtol=1e-3)
    np.testing.assert_allclose(six.rms_deflection, exact.rms_deflection, rtol=3e-5)
    # over the azimuth (periodic coupling of the discarded modes neglected): 1.1 %
    np.testing.assert_allclose(
        six.rms_moment_by_azimuth[:, joints], exact.rms_moment_by_azimuth[:, joints], rtol=0.02
    )
    # and the truncation is not trivially exact
    assert np.abs(got - moment).max() > 1e-5 * moment.max()


@pytest.mark.slow
def test_six_modes_meet_the_outermost_joint_only_with_the_resonant_correction():
    # the outermost joint of the 40-element blade: 4.1 % from the quasi-static
    # (mode-acceleration) correction alone, 3.9e-4 with the resonant variance added
    model, gust = articulated(40)
    exact = forward_flight_rms(model, gust, 0.3, reverse_flow=False).rms_moment.values
    six = forward_flight_rms(model, gust, 0.3, modes=6, reverse_flow=False).rms_moment.values
    np.testing.assert_allclose(six[1:], exact[1:], rtol=1e-3)


def test_six_modes_with_a_second_order_gust_filter():
    # Dryden: a double pole, so the filter matrix is not diagonalisable (measured 6.5e-4)
    model, _ = articulated(20)
    gust = Dryden(1.0, 100.0, 50.0)
    exact = forward_flight_rms(model, gust, 0.3, reverse_flow=False).rms_moment.values
    six = forward_flight_rms(model, gust, 0.3, modes=6, reverse_flow=False).rms_moment.values
    np.testing.assert_allclose(six[1:], exact[1:], rtol=2e-3)


@pytest.mark.slow
def test_no_accuracy_warning_at_40_elements_on_the_packaged_articulated_case():
    model, gust = articulated(40)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = forward_flight_rms(model, gust, 0.3, reverse_flow=False)
    assert np.all(np.isfinite(ds.rms_moment))
    assert ds.attrs["covariance_method"] == "floquet"


def test_bad_modes_and_covariance_method_name_themselves():
    model = cantilever(4)
    gust = FirstOrder(OMEGA, frequency_unit="rad/s")
    with pytest.raises(InputError, match=r"^modes = 0"):
        forward_flight_rms(model, gust, 0.1, modes=0)
    with pytest.raises(InputError, match=r"^modes = "):
        forward_flight_system(model, 0.1, modes=1.5)
    with pytest.raises(InputError, match=r"^covariance_method = 'exact'"):
        forward_flight_rms(model, gust, 0.1, covariance_method="exact")
