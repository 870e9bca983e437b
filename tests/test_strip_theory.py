"""The strip-theory flapping equation against independent references.

References written here, independent of the package:
- direct quadrature (scipy.integrate.quad) of the blade-element strip integrands
  (Johnson, Helicopter Theory, 1980, Chapter 5): with x = mu sin psi,
  C = (gamma/2) int_e^B (r-e)^2 |r + x| dr, K = nu^2 + (gamma/2) mu cos psi int (r-e)|r+x| dr,
  F_pitch = (gamma/2) int (r-e)(r+x)|r+x| dr, F_gust = -(gamma/2) int (r-e)|r+x| dr,
  nu^2 = int_e^1 r (r-e) dr / int_e^1 (r-e)^2 dr (centrifugal over inertia, uniform mass);
- the closed forms without reverse flow (e = 0, B = 1) given in issue 12;
- a monodromy by solve_ivp (DOP853) on the exact coefficients, split at their kinks,
  and a bisection on it for the stability boundary;
- Monte Carlo of the flapping variance with reverse flow active (sampling error stated).
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
import scipy.integrate

from rotorrandom.errors import InputError, RotorRandomWarning
from rotorrandom.flapping import (
    FlappingEquation,
    StripFlappingEquation,
    angle_of_attack_spectrum,
    flapping_crossing_rate,
    flapping_psd,
    flapping_variance,
    gust_ratio_spectrum,
)
from rotorrandom.flapping.figure2 import stability_boundary
from rotorrandom.spectra import Dryden, FirstOrder

SPECTRUM = FirstOrder(bandwidth=0.5)


def strip(lock=4.0, mu=0.5, **kw) -> StripFlappingEquation:
    return FlappingEquation.from_rotor(lock, mu, theory="strip", **kw)


def quad(f, lo, hi, breaks=()):
    inside = [b for b in breaks if lo < b < hi]
    return scipy.integrate.quad(f, lo, hi, points=inside or None, epsabs=1e-14, epsrel=1e-13,
                                limit=200)[0]


def reference(gamma, mu, psi, e=0.0, big_b=1.0, reverse_flow=True):
    """C, K, F_pitch, F_gust at one azimuth by quadrature of the strip integrands."""
    x = mu * math.sin(psi)

    def mag(r):
        return abs(r + x) if reverse_flow else r + x

    breaks = [-x]
    damping = 0.5 * gamma * quad(lambda r: (r - e) ** 2 * mag(r), e, big_b, breaks)
    i1 = quad(lambda r: (r - e) * mag(r), e, big_b, breaks)
    nu2 = quad(lambda r: r * (r - e), e, 1.0) / quad(lambda r: (r - e) ** 2, e, 1.0)
    stiffness = nu2 + 0.5 * gamma * mu * math.cos(psi) * i1
    pitch = 0.5 * gamma * quad(lambda r: (r - e) * (r + x) * mag(r), e, big_b, breaks)
    return damping, stiffness, pitch, -0.5 * gamma * i1


# azimuths on the advancing side (no reverse flow) and on the retreating side, where
# r < -mu sin psi is reversed (for mu = 1.4 > B the whole blade near psi = 270 deg)
AZIMUTHS = [0.3, 1.6, 3.3, 4.0, 4.712, 5.5]


@pytest.mark.parametrize(
    ("mu", "e", "big_b", "reverse_flow"),
    [(0.4, 0.0, 1.0, True), (0.9, 0.05, 0.97, True), (1.4, 0.0, 1.0, True),
     (1.4, 0.1, 0.95, True), (0.9, 0.05, 0.97, False), (2.5, 0.0, 1.0, True)],
)
def test_coefficients_against_quadrature(mu, e, big_b, reverse_flow):
    gamma = 6.0
    psi = np.array(AZIMUTHS)
    eq_p = strip(gamma, mu, hinge_offset=e, tip_loss=big_b, reverse_flow=reverse_flow)
    eq_g = strip(gamma, mu, hinge_offset=e, tip_loss=big_b, reverse_flow=reverse_flow,
                 input="gust")
    ref = np.array([reference(gamma, mu, p, e, big_b, reverse_flow) for p in psi])
    # closed forms vs adaptive quadrature (itself to ~1e-14): 1e-12 absolute on O(1) values
    np.testing.assert_allclose(eq_p.damping(psi), ref[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq_p.stiffness(psi), ref[:, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq_p.forcing(psi), ref[:, 2], rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq_g.forcing(psi), ref[:, 3], rtol=0, atol=1e-12)
    if reverse_flow:
        # some of the azimuths are in the reverse-flow region (the test means something)
        assert np.any(mu * np.sin(psi) < -e)


def test_closed_forms_without_reverse_flow():
    gamma, mu = 5.0, 0.7
    psi = np.linspace(0, 2 * np.pi, 37)
    eq = strip(gamma, mu, reverse_flow=False)
    s, c = np.sin(psi), np.cos(psi)
    np.testing.assert_allclose(eq.damping(psi), gamma / 8 * (1 + 4 / 3 * mu * s), atol=1e-14)
    np.testing.assert_allclose(
        eq.stiffness(psi), 1 + gamma / 8 * (4 / 3 * mu * c + mu**2 * np.sin(2 * psi)), atol=1e-14
    )
    np.testing.assert_allclose(
        eq.forcing(psi), gamma / 8 * (1 + 8 / 3 * mu * s + 2 * mu**2 * s**2), atol=1e-14
    )
    gust = strip(gamma, mu, reverse_flow=False, input="gust")
    np.testing.assert_allclose(gust.forcing(psi), -gamma / 6 * (1 + 1.5 * mu * s), atol=1e-14)
    # the Fourier series is finite (harmonics 0..2) and found exactly
    assert eq.to_periodic_system().harmonics == 2


def test_mean_and_first_harmonics_for_the_report_methods():
    """Without reverse flow: eq. 3.1.1's c1, a1, a2 and the means of K and F with mu^2 terms."""
    gamma, mu = 4.0, 0.3
    eq = strip(gamma, mu, reverse_flow=False)
    report = FlappingEquation.from_rotor(gamma, mu)
    assert eq.c1 == pytest.approx(report.c1, abs=1e-14)
    assert eq.a1 == pytest.approx(report.a1, abs=1e-14)
    assert eq.c2 == pytest.approx(1.0, abs=1e-14)  # mu^2 sin 2psi has no mean, no 1/rev
    assert eq.a2 == pytest.approx(report.a2, abs=1e-14)
    assert eq.th2 == pytest.approx(math.pi / 2, abs=1e-12)
    assert eq.c3 == pytest.approx(gamma / 8 * (1 + mu**2), abs=1e-14)  # 2 mu^2 sin^2 mean
    assert eq.a3 == pytest.approx(report.a3, abs=1e-14)
    # the report's methods run on them (and say nothing of the 2/rev terms)
    for method in ("constant", "report"):
        assert float(flapping_variance(eq, SPECTRUM, method=method)) > 0


def test_report_theory_is_unchanged():
    # eq. 3.1.1 exactly as before issue 12 (the same floating-point expressions)
    gamma, mu = 4.0, 0.3
    assert FlappingEquation.from_rotor(gamma, mu) == FlappingEquation(
        c1=gamma / 8, a1=gamma * mu / 6, c2=1.0, a2=gamma * mu / 6, c3=gamma / 8,
        a3=gamma * mu / 3, th1=0.0, th2=math.pi / 2, th3=0.0,
    )
    assert FlappingEquation.from_rotor(4.0, 0.3).theory == "report"


@pytest.mark.parametrize(
    ("mu", "coefficient", "power"),
    # jumps of the derivatives of the strip integrals in d = e + mu sin psi: the weights
    # (r-e)^n vanish at the hinge, so the boundary r = -mu sin psi crossing it is smooth
    # (I2: 4th derivative jumps, I1: 3rd); once it reaches the tip (mu > B) I2'' and I1''
    # jump (at mu sin psi = -B): |c_k| ~ k^-(p+1) for a jump in the p-th derivative
    [(0.8, "damping", 5), (0.8, "stiffness", 4), (0.8, "forcing", 5),
     (1.5, "damping", 3), (1.5, "stiffness", 3), (1.5, "forcing", 4)],
)
def test_harmonic_convergence_of_reverse_flow_coefficients(mu, coefficient, power):
    eq = strip(4.0, mu, hinge_offset=0.05)
    n = 1 << 14
    psi = 2 * np.pi * np.arange(n) / n
    values = getattr(eq, coefficient)(psi)
    c = np.abs(np.fft.rfft(values)) / n
    octaves = [c[k : 2 * k].max() for k in (64, 128, 256, 512)]
    slopes = np.diff(np.log2(octaves))
    # envelope of |c_k| per octave falls like 2^-power (measured within 0.4 of it)
    np.testing.assert_allclose(slopes, -power, atol=0.45)
    # and the sup-norm error of the truncated series like K^-(power-1): from K = 32 to 128
    errors = []
    for K in (32, 128):
        kept = np.fft.rfft(values) / n
        kept[K + 1 :] = 0
        series = np.fft.irfft(kept * n, n)
        errors.append(np.max(np.abs(series - values)))
    assert errors[0] / errors[1] == pytest.approx(4.0 ** (power - 1), rel=0.6)


def test_periodic_system_truncation_meets_tolerance():
    eq = strip(4.0, 1.2, tolerance=1e-4)
    system = eq.to_periodic_system()
    assert system.truncation.converged
    t = np.linspace(0, 2 * np.pi, 2001)
    ks = np.arange(-system.harmonics, system.harmonics + 1)
    a_series = np.einsum("tk,kij->tij", np.exp(1j * np.outer(t, ks)), system.a).real
    a_exact = eq.matrices(t)[0]
    scale = np.abs(system.a).max()
    assert np.max(np.abs(a_series - a_exact)) <= 1e-4 * scale
    # the time-domain solvers see the exact coefficients
    np.testing.assert_array_equal(system.matrices(t)[0], a_exact)


# ----------------------------------------------------------------------------- stability
def ivp_monodromy(eq: StripFlappingEquation) -> np.ndarray:
    """Phi(2 pi, 0) by DOP853 on the exact coefficients, split where mu sin psi = -e, -B."""
    mu = eq.advance_ratio
    kinks = []
    for radius in (eq.hinge_offset, eq.tip_loss):
        if 0 <= radius < mu:
            a = math.asin(radius / mu)
            kinks += [math.pi + a, 2 * math.pi - a]
    edges = sorted({0.0, *[k for k in kinks if 0 < k < 2 * math.pi], 2 * math.pi})

    def rhs(t, y):
        p = np.array([t])
        k, c = eq.stiffness(p)[0], eq.damping(p)[0]
        y = y.reshape(2, 2)
        return np.array([y[1], -k * y[0] - c * y[1]]).ravel()

    y = np.eye(2).ravel()
    for lo, hi in itertools.pairwise(edges):
        y = scipy.integrate.solve_ivp(rhs, (lo, hi), y, method="DOP853", rtol=1e-11,
                                      atol=1e-13).y[:, -1]
    return y.reshape(2, 2)


def ivp_stable(lock, mu, reverse_flow) -> bool:
    eq = strip(lock, mu, reverse_flow=reverse_flow)
    return bool(np.max(np.abs(np.linalg.eigvals(ivp_monodromy(eq)))) < 1)


# the solve_ivp reference (DOP853 to 1e-11) with reverse flow: 15-21 s a Lock number
# under load; make test bisects it at one Lock number, make validate at all four


@pytest.mark.parametrize(("lock", "reverse_flow"), [
    *[(lock, False) for lock in (2.0, 4.0, 8.0, 12.0)],
    (4.0, True),
    *[pytest.param(lock, True, marks=pytest.mark.slow) for lock in (2.0, 8.0, 12.0)],
])
def test_strip_boundary_against_solve_ivp_bisection(lock, reverse_flow):
    boundary = stability_boundary(lock, theory="strip", reverse_flow=reverse_flow, tol=1e-4)
    assert boundary.equation == ("strip theory, reverse flow" if reverse_flow
                                 else "strip theory, no reverse flow")
    # the claim: the strip equation loses stability through a multiplier at +1
    assert boundary.crossing == "+1"
    # independent bisection on the solve_ivp monodromy within +-0.01 of the package's
    lo, hi = float(boundary) - 0.01, float(boundary) + 0.01
    assert ivp_stable(lock, lo, reverse_flow)
    assert not ivp_stable(lock, hi, reverse_flow)
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ivp_stable(lock, mid, reverse_flow) else (lo, mid)
    # both bisections to 1e-4 (half-widths 5e-5 each); the monodromies agree to ~1e-8,
    # which moves the root far less
    assert abs(0.5 * (lo + hi) - float(boundary)) < 1e-4


def test_boundary_hill_cross_check_and_report_boundary():
    report = stability_boundary(4.0, tol=1e-6, hill_check=True)  # 2.7435 since issue 1
    assert report.equation == "eq. 3.1.1 (report)"
    assert report.crossing == "-1"
    assert float(report) == pytest.approx(2.7435, abs=1e-4)
    # Hill (coefficients, no time integration) puts the boundary at the same mu:
    # its largest real exponent there is 0 to the bisection tolerance times the slope
    assert abs(report.hill_exponent) < 1e-5
    no_rf = stability_boundary(4.0, theory="strip", reverse_flow=False, tol=1e-6,
                               hill_check=True)
    assert no_rf.crossing == "+1"
    assert abs(no_rf.hill_exponent) < 1e-5


# ----------------------------------------------------------------------------- methods
def test_every_method_accepts_the_strip_equation_with_reverse_flow():
    """mu = 1.0: reverse flow over r < sin(psi) on the retreating side."""
    eq = strip(4.0, 1.0)
    exact = flapping_variance(eq, SPECTRUM)  # periodic Lyapunov on the exact coefficients
    sim = flapping_variance(eq, SPECTRUM, method="simulation", realizations=64,
                            revolutions=200, rng=12)
    # Monte Carlo: within 4 standard errors (the error is estimated from the ensemble)
    assert abs(float(sim) - float(exact)) < 4 * sim.standard_error
    # the harmonic PSD (truncated Fourier coefficients, sup-norm tolerance 1e-4) integrates
    # to the Lyapunov variance: the trapezoid on [-40, 40] with dw = 1/32 resolves the
    # peaks; tail beyond 40/rev ~ w^-5 is < 1e-7; coefficient truncation 1e-4
    omega = np.arange(0, 40 + 1e-9, 1 / 32)
    psd = flapping_psd(eq, SPECTRUM, omega).values
    integral = 2 * np.trapezoid(psd, omega)
    assert integral == pytest.approx(float(exact), rel=2e-3)
    rate = flapping_crossing_rate(eq, SPECTRUM, [0.0, 1.0])
    assert np.all(rate["per_rev"].values > 0)
    for method in ("constant", "report"):
        assert np.all(np.isfinite(flapping_psd(eq, SPECTRUM, [0.0, 1.0], method=method)))


def test_gust_input_and_spectra_units():
    gust = Dryden(sigma=2.0, scale_length=150.0, airspeed=40.0)
    ratio = gust_ratio_spectrum(gust, rotor_speed=30.0, radius=5.0)
    assert ratio.variance() == pytest.approx(4.0 / (30 * 5) ** 2, rel=1e-12)
    assert ratio.quantity_unit == "1"
    assert ratio.frequency_unit == "per rev"
    alpha = angle_of_attack_spectrum(gust, rotor_speed=30.0, radius=5.0)
    eq = strip(4.0, 0.5, input="gust")
    assert float(flapping_variance(eq, ratio)) > 0
    with pytest.raises(InputError, match=r"quantity_unit = 'rad'.*'gust'.*gust_ratio_spectrum"):
        flapping_variance(eq, alpha)
    with pytest.raises(InputError, match=r"quantity_unit = 'm/s'"):
        flapping_variance(strip(4.0, 0.5), gust.to_azimuth(30.0))
    with pytest.raises(InputError, match=r"gust_spectrum has quantity_unit = 'rad'"):
        gust_ratio_spectrum(alpha, rotor_speed=30.0, radius=5.0)
    # the gust-driven and pitch-driven equations differ only in the forcing
    psi = np.linspace(0, 6, 7)
    np.testing.assert_array_equal(eq.damping(psi), strip(4.0, 0.5).damping(psi))


def test_hover_limit_is_constant():
    eq = strip(4.0, 0.0, hinge_offset=0.04, tip_loss=0.97)
    assert eq.is_constant
    assert eq.to_periodic_system().is_constant
    # C = (gamma/2) int_0^L u^2 (u + e) du = (gamma/2)(L^4/4 + e L^3/3), L = B - e;
    # nu^2 = 1 + 1.5 e/(1-e)
    e, length = 0.04, 0.97 - 0.04
    assert eq.c1 == pytest.approx(2.0 * (length**4 / 4 + e * length**3 / 3), rel=1e-14)
    assert eq.c2 == pytest.approx(1 + 1.5 * 0.04 / 0.96, rel=1e-14)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"advance_ratio": -0.1}, r"advance_ratio = -0.1: allowed is"),
        ({"advance_ratio": float("nan")}, r"advance_ratio = nan: allowed is"),
        ({"advance_ratio": float("inf")}, r"advance_ratio = inf: allowed is"),
        ({"hinge_offset": -0.01}, r"hinge_offset = -0.01: allowed is .*\[0, 1\)"),
        ({"hinge_offset": 1.0}, r"hinge_offset = 1.0: allowed is .*\[0, 1\)"),
        ({"tip_loss": 0.0}, r"tip_loss = 0.0: allowed is .*\(0, 1\]"),
        ({"tip_loss": 1.01}, r"tip_loss = 1.01: allowed is .*\(0, 1\]"),
        ({"hinge_offset": 0.5, "tip_loss": 0.4}, r"tip_loss = 0.4: allowed is greater than"),
        ({"theory": "report", "hinge_offset": 0.05}, r"hinge_offset = 0.05: .*theory='report'"),
        ({"theory": "report", "tip_loss": 0.97}, r"tip_loss = 0.97: .*theory='report'"),
        ({"theory": "report", "input": "gust"}, r"input = 'gust': .*theory='report'"),
        ({"theory": "blade element"}, r"theory = 'blade element': allowed values"),
        ({"input": "wind"}, r"input = 'wind': allowed values"),
        ({"reverse_flow": "yes"}, r"reverse_flow = 'yes': allowed is True or False"),
    ],
)
def test_bad_input(kwargs, match):
    args = {"lock_number": 4.0, "advance_ratio": 0.5, "theory": "strip", **kwargs}
    lock, mu = args.pop("lock_number"), args.pop("advance_ratio")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)
        with pytest.raises(InputError, match=match):
            FlappingEquation.from_rotor(lock, mu, **args)


def test_strip_equation_and_its_system_pickle():
    """Sweeps send equations to worker processes: the exact functions travel with them."""
    import pickle

    eq = strip(4.0, 1.0)
    system = eq.to_periodic_system()
    again = pickle.loads(pickle.dumps(eq))
    assert again == eq
    t = np.array([0.5, 4.0])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(system)).matrices(t)[0],
                                  system.matrices(t)[0])
    np.testing.assert_array_equal(again.to_periodic_system().a, system.a)
