"""Tests of rotorrandom.periodic: each exact method against an independent reference.

Reference system (the report's flapping equation form, eq. 3.3.9, with the
numbers given in the issue; note that eq. 3.1.1 at Lock number 4 and advance
ratio 0.3 has a1 = a2 = 0.2, a3 = 0.4 instead, also tested for the PSD integral):

    x'' + (0.5 + 0.4 sin t) x' + (1 + 0.4 cos t) x = (0.5 + 1.0 sin t) u,
    S_u(w) = 0.5^2 / (0.5^2 + w^2)   (two-sided, per rev),

and the Mathieu equation for the Floquet multipliers.
"""

from __future__ import annotations

import ast
import gc
import math
import subprocess
import sys
import weakref
from dataclasses import dataclass

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize
import scipy.special

from rotorrandom.errors import ConvergenceError, InputError, UnstableSystemError
from rotorrandom.periodic import (
    PeriodicSystem,
    cache,
    characteristic_exponents,
    covariance,
    discretize,
    floquet_multipliers,
    harmonic_psd,
    harmonic_transfer,
    hill_exponents,
    is_stable,
    monodromy,
    require_stable,
)
from rotorrandom.periodic.discretization import psd_square_root

BANDWIDTH = 0.5


@dataclass(frozen=True)
class Filter:
    """Minimal duck-typed ShapingFilter (contracts): first order, unit-white-noise driven."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray


def first_order_filter(bandwidth: float) -> Filter:
    # H(s) = sqrt(2 pi) b / (s + b): |H|^2 / (2 pi) = b^2 / (b^2 + w^2)  (contracts)
    gain = math.sqrt(2 * math.pi) * bandwidth
    return Filter(
        np.array([[-bandwidth]]), np.array([[gain]]), np.array([[1.0]]), np.array([[0.0]])
    )


def input_psd(omega):
    return BANDWIDTH**2 / (BANDWIDTH**2 + np.asarray(omega) ** 2)


def oscillator(c1, a1, c2, a2, c3, a3, outputs=((1.0, 0.0),)):
    """x'' + (c1 + a1 sin t) x' + (c2 + a2 cos t) x = (c3 + a3 sin t) u, states [x, x']."""
    a = np.zeros((3, 2, 2), dtype=complex)
    a[1] = [[0.0, 1.0], [-c2, -c1]]
    # sin t = (e^{it} - e^{-it}) / 2i ; cos t = (e^{it} + e^{-it}) / 2
    a[2] = [[0.0, 0.0], [-a2 / 2, -a1 / 2j]]
    a[0] = np.conj(a[2])
    b = np.zeros((3, 2, 1), dtype=complex)
    b[1] = [[0.0], [c3]]
    b[2] = [[0.0], [a3 / 2j]]
    b[0] = np.conj(b[2])
    c = np.asarray(outputs, dtype=float)[None]
    return PeriodicSystem(a, b, c)


@pytest.fixture(scope="module")
def flapping():
    return oscillator(0.5, 0.4, 1.0, 0.4, 0.5, 1.0)


@pytest.fixture(scope="module")
def driven(flapping):
    return flapping.series([first_order_filter(BANDWIDTH)])


def ivp_monodromy(system, rtol=1e-13):
    n = system.n_states

    def rhs(t, y):
        return (system.matrices(t)[0][0] @ y.reshape(n, n)).ravel()

    sol = scipy.integrate.solve_ivp(
        rhs, (0, 2 * np.pi), np.eye(n).ravel(), method="DOP853", rtol=rtol, atol=1e-15
    )
    return sol.y[:, -1].reshape(n, n)


@pytest.fixture(scope="module")
def lyapunov_ivp(driven):
    """P(t) over the 11th revolution by direct integration of dP/dt = AP + PA^T + BB^T from 0.

    The slowest transient of P decays like exp(2 * (-0.25) t) (largest Floquet
    exponent real part -0.25), so after 10 revolutions it is e^-31 ~ 3e-14 of P.
    """
    n = driven.n_states

    def rhs(t, y):
        A, B, _, _ = driven.matrices(t)
        P = y.reshape(n, n)
        return (A[0] @ P + P @ A[0].T + B[0] @ B[0].T).ravel()

    grid = 2 * np.pi * np.arange(16) / 16
    sol = scipy.integrate.solve_ivp(
        rhs,
        (0, 2 * np.pi * 11),
        np.zeros(n * n),
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=2 * np.pi * 10 + grid,
    )
    return grid, sol.y.T.reshape(-1, n, n)


# ------------------------------------------------------------------ construction


def test_matrices_are_the_fourier_series(flapping):
    t = np.linspace(0, 7, 13)
    A, B, C, D = flapping.matrices(t)
    assert A.shape == (13, 2, 2)
    assert B.shape == (13, 2, 1)
    assert D.shape == (13, 1, 1)
    # closed form of the oscillator; rounding only
    np.testing.assert_allclose(A[:, 1, 0], -(1 + 0.4 * np.cos(t)), atol=1e-15)
    np.testing.assert_allclose(A[:, 1, 1], -(0.5 + 0.4 * np.sin(t)), atol=1e-15)
    np.testing.assert_allclose(B[:, 1, 0], 0.5 + np.sin(t), atol=1e-15)
    np.testing.assert_array_equal(C[:, 0], np.tile([1.0, 0.0], (13, 1)))


def test_matrices_equal_the_complex_exponential_sum_on_a_random_series():
    # PeriodicSystem.matrices sums the real form (cos/sin) as one matrix product; the
    # reference is the definition sum_k X_k exp(i k t) summed directly (complex)
    rng = np.random.default_rng(3)
    K, n, m, p = 6, 5, 2, 3

    def series(rows, cols):
        x = rng.standard_normal((2 * K + 1, rows, cols)) + 1j * rng.standard_normal(
            (2 * K + 1, rows, cols))
        x[K] = x[K].real
        x[:K] = np.conj(x[K + 1:][::-1])
        return x / (1 + np.abs(np.arange(-K, K + 1)))[:, None, None]

    coefficients = [series(n, n), series(n, m), series(p, n), series(p, m)]
    system = PeriodicSystem(*coefficients)
    t = np.linspace(-3.0, 11.0, 37)
    phase = np.exp(1j * np.outer(t, np.arange(-K, K + 1)))
    for got, x in zip(system.matrices(t), coefficients, strict=True):
        want = np.einsum("tk,kij->tij", phase, x)
        assert got.shape == want.shape
        # rounding of a 13-term sum of O(1) terms
        np.testing.assert_allclose(got, want.real, rtol=0, atol=1e-13)


def test_from_samples_recovers_coefficients(flapping):
    def fn(t):
        return flapping.matrices(t)[:3]

    fn_scalar = lambda t: tuple(m[0] for m in fn(t))  # noqa: E731
    rebuilt = PeriodicSystem.from_samples(fn_scalar, harmonics=3)
    # a trigonometric polynomial of degree 1 sampled at 32 points: FFT exact to rounding
    np.testing.assert_allclose(rebuilt.a[2:5], flapping.a, atol=1e-15)
    np.testing.assert_allclose(rebuilt.b[2:5], flapping.b, atol=1e-15)
    assert np.abs(rebuilt.a[[0, 1, 5, 6]]).max() < 1e-15


def test_series_places_filter_states_after_system_states(flapping, driven):
    assert driven.n_states == 3
    assert driven.n_inputs == 1
    assert driven.state_names[:2] == flapping.state_names
    t = np.array([0.3, 2.0])
    A, B, _, _ = driven.matrices(t)
    _, Bs, _, _ = flapping.matrices(t)
    f = first_order_filter(BANDWIDTH)
    np.testing.assert_allclose(A[:, :2, 2], Bs[:, :, 0] * f.c[0, 0], atol=1e-15)
    np.testing.assert_allclose(A[:, 2, 2], f.a[0, 0])
    np.testing.assert_allclose(B[:, 2, 0], f.b[0, 0])
    np.testing.assert_allclose(B[:, :2, 0], 0.0, atol=1e-15)


# ------------------------------------------------------------------ constant systems


def constant_oscillator():
    # x'' + 0.3 x' + 2 x = u, outputs x and x'
    return PeriodicSystem.constant([[0, 1], [-2, -0.3]], [[0], [1]], [[1, 0], [0, 1]])


def test_constant_harmonic_psd_is_closed_form():
    system = constant_oscillator()
    omega = np.linspace(-6, 6, 241)
    psd = harmonic_psd(system, input_psd, omega)
    h = 1.0 / (2 - omega**2 + 0.3j * omega)  # eq. 3.2.2 form
    expected_x = np.abs(h) ** 2 * input_psd(omega)  # eq. 2.2.5
    expected_v = omega**2 * expected_x
    # same closed form through the Hill-matrix eigen-decomposition: rounding, 1e-12 relative
    np.testing.assert_allclose(psd.values[:, 0, 0].real, expected_x, rtol=1e-12)
    np.testing.assert_allclose(psd.values[:, 1, 1].real, expected_v, rtol=1e-12, atol=1e-16)
    cross = np.conj(h) * (1j * omega * h) * input_psd(omega)  # E[X^* V]
    np.testing.assert_allclose(psd.values[:, 0, 1], cross, rtol=1e-12, atol=1e-16)
    assert psd.attrs["sides"] == "two"
    assert psd.attrs["frequency_unit"] == "per rev"
    assert psd.attrs["method"] == "harmonic"


def test_constant_mimo_input_uses_report_csd_convention():
    """S_y = H^* S_u H^T (eq. 4.2.5) with S_jk = E[U_j^* U_k] (eq. 4.2.4)."""
    system = PeriodicSystem.constant([[-1.0, 0.2], [0.0, -2.0]], np.eye(2), np.eye(2))
    omega = np.linspace(-3, 3, 31)

    def csd(w):
        s = np.empty((w.size, 2, 2), dtype=complex)
        s[:, 0, 0] = 1 / (1 + w**2)
        s[:, 1, 1] = 2 / (4 + w**2)
        s[:, 0, 1] = 0.5 * np.exp(0.3j * w) / (1 + w**2)
        s[:, 1, 0] = np.conj(s[:, 0, 1])
        return s

    psd = harmonic_psd(system, csd, omega).values
    A = np.array([[-1.0, 0.2], [0.0, -2.0]])
    H = np.linalg.inv(1j * omega[:, None, None] * np.eye(2) - A)
    expected = np.conj(H) @ csd(omega) @ np.swapaxes(H, 1, 2)
    np.testing.assert_allclose(psd, expected, rtol=1e-12, atol=1e-15)


def test_constant_covariance_is_continuous_lyapunov():
    system = constant_oscillator().series([first_order_filter(0.7)])
    A, B, _, _ = system.matrices([0.0])
    expected = scipy.linalg.solve_continuous_lyapunov(A[0], -B[0] @ B[0].T)
    cov = covariance(system, steps=8)
    # constant case: step maps are Van Loan exponentials (exact); rounding only
    np.testing.assert_allclose(
        cov.state_covariance.values, np.broadcast_to(expected, (8, 3, 3)), rtol=1e-11, atol=1e-13
    )
    np.testing.assert_allclose(cov.mean_output_variance.values, np.diag(expected)[:2], rtol=1e-11)


def test_constant_discretize_is_expm_and_van_loan_integral():
    system = constant_oscillator().series([first_order_filter(0.7)])
    A, B, _, _ = system.matrices([0.0])
    A, G = A[0], B[0] @ B[0].T
    disc = discretize(system, 16)
    h = 2 * np.pi / 16
    expected = np.broadcast_to(scipy.linalg.expm(A * h), (16, 3, 3))
    np.testing.assert_allclose(disc.transition, expected, rtol=1e-12, atol=1e-14)

    def integrand(s):
        e = scipy.linalg.expm(A * (h - s))
        return e @ G @ e.T

    # adaptive Gauss-Kronrod, independent of Van Loan's block exponential
    q_ref, err = scipy.integrate.quad_vec(integrand, 0, h, epsabs=1e-14, epsrel=1e-13)
    assert err < 1e-12
    np.testing.assert_allclose(disc.noise_covariance[5], q_ref, rtol=1e-10, atol=1e-13)
    L = disc.noise_cholesky
    np.testing.assert_allclose(L @ np.swapaxes(L, 1, 2), disc.noise_covariance, atol=1e-13)
    np.testing.assert_allclose(L, np.swapaxes(L, 1, 2), atol=1e-15)


# ------------------------------------------------------------------ Floquet


def mathieu(a_param, q_param):
    """y'' + (a - 2q cos 2z) y = 0 with t = 2z (period 2 pi in t): y_tt = -(a - 2q cos t)/4 y."""
    a = np.zeros((3, 2, 2), dtype=complex)
    a[1] = [[0.0, 1.0], [-a_param / 4, 0.0]]
    a[0] = a[2] = [[0.0, 0.0], [q_param / 4, 0.0]]
    return PeriodicSystem(a, np.zeros((1, 2, 1)), np.array([[[1.0, 0.0]]]))


@pytest.mark.parametrize(
    ("order", "q", "kind"),
    [(0, 1.0, "a"), (1, 1.0, "a"), (1, 1.0, "b"), (2, 2.0, "a"), (2, 0.5, "b"), (3, 3.0, "b")],
)
def test_mathieu_transition_curves_have_multipliers_plus_minus_one(order, q, kind):
    char = scipy.special.mathieu_a if kind == "a" else scipy.special.mathieu_b
    system = mathieu(char(order, q), q)
    mono = monodromy(system)
    # period pi in z (even order) -> multiplier +1; period 2 pi in z (odd) -> -1.
    sign = 1.0 if order % 2 == 0 else -1.0
    # trace = 2 sign on the curve; det = 1 (trace A = 0, Liouville). scipy's
    # characteristic values and the monodromy are both accurate to ~1e-14 here.
    assert np.trace(mono) == pytest.approx(2 * sign, abs=1e-12)  # measured <= 2e-14
    assert np.linalg.det(mono) == pytest.approx(1.0, abs=1e-12)
    # a double multiplier (Jordan block): eigenvalues move by sqrt(perturbation),
    # so ~sqrt(1e-13) ~ 3e-7 is the attainable accuracy of the multipliers themselves
    np.testing.assert_allclose(floquet_multipliers(system), [sign, sign], atol=1e-6)


def test_mathieu_inside_instability_tongue_has_multiplier_outside_unit_circle():
    q = 1.0
    inside = 0.5 * (scipy.special.mathieu_b(1, q) + scipy.special.mathieu_a(1, q))
    mult = floquet_multipliers(mathieu(inside, q))
    assert abs(mult[0]) > 1.1  # mu = exp(pi * sigma), sigma ~ q/2 in the first tongue
    assert mult[0] * mult[1] == pytest.approx(1.0, abs=1e-12)
    assert not is_stable(mathieu(inside, q))
    # between a_0 and b_1 the Mathieu equation is stable: |multipliers| = 1
    between = 0.5 * (scipy.special.mathieu_a(0, q) + scipy.special.mathieu_b(1, q))
    np.testing.assert_allclose(np.abs(floquet_multipliers(mathieu(between, q))), 1.0, atol=1e-12)


def test_monodromy_matches_solve_ivp(flapping):
    reference = ivp_monodromy(flapping)  # DOP853, rtol 1e-13
    np.testing.assert_allclose(monodromy(flapping), reference, rtol=0, atol=1e-12)
    assert is_stable(flapping)


def test_hill_exponents_agree_with_floquet(driven):
    floquet = characteristic_exponents(driven)
    hill = hill_exponents(driven, 24)
    # match modulo i (exponents defined up to integer frequencies)
    diff = hill[:, None] - floquet[None, :]
    diff = diff - 1j * np.round(diff.imag)
    rows, cols = scipy.optimize.linear_sum_assignment(np.abs(diff))
    # Hill truncation error decays exponentially in N; at N = 24 it is at rounding level
    assert np.abs(diff[rows, cols]).max() < 1e-10
    # Liouville: sum of exponents = time mean of trace A(t) = -0.5 (oscillator) - 0.5 (filter)
    assert hill.real.sum() == pytest.approx(-1.0, abs=1e-12)


# ------------------------------------------------------------------ harmonic transfer / PSD


def test_harmonic_transfer_matches_time_domain_steady_state(flapping):
    """Periodic steady state under u = exp(i nu t), found with solve_ivp and the monodromy."""
    nu = 0.37
    n = 2

    def rhs(t, z):
        A, B, _, _ = flapping.matrices(t)
        return (A[0] - 1j * nu * np.eye(n)) @ z + B[0][:, 0]

    def run(z0, t_eval=None):
        return scipy.integrate.solve_ivp(
            rhs, (0, 2 * np.pi), z0, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_eval
        )

    particular = run(np.zeros(n, dtype=complex)).y[:, -1]
    phi_nu = ivp_monodromy(flapping) * np.exp(-2j * np.pi * nu)
    z0 = np.linalg.solve(np.eye(n) - phi_nu, particular)
    t = 2 * np.pi * np.arange(64) / 64
    z = run(z0.astype(complex), t_eval=t).y  # (n, 64) periodic part of x e^{-i nu t}
    y = z[0]  # output x
    harmonics = np.fft.fft(y) / 64  # coefficient of e^{i k t}
    g = harmonic_transfer(flapping, [nu], 20)[0, :, 0, 0]
    for k in range(-3, 4):
        # solve_ivp rtol 1e-12; harmonic balance at N=20 converged to rounding
        assert g[20 + k] == pytest.approx(harmonics[k % 64], abs=1e-11)  # measured 7e-14


@pytest.mark.parametrize(
    "coefficients",
    [
        (0.5, 0.4, 1.0, 0.4, 0.5, 1.0),  # the example system
        (0.5, 0.2, 1.0, 0.2, 0.5, 0.4),  # eq. 3.1.1 with Lock number 4, advance ratio 0.3
    ],
)
def test_harmonic_psd_integral_equals_lyapunov_mean_variance(coefficients):
    flapping = oscillator(*coefficients)
    driven = flapping.series([first_order_filter(BANDWIDTH)])
    psd = harmonic_psd(flapping, input_psd, np.linspace(-30, 30, 601), method="hill")
    N = psd.attrs["harmonics"]
    assert psd.attrs["harmonic_change"] < 1e-8
    # the Floquet route (default) against the Hill route: both converged to rtol 1e-8 of
    # the peak (measured 1e-13)
    fast = harmonic_psd(flapping, input_psd, np.linspace(-30, 30, 601))
    assert fast.attrs["route"] == "floquet"
    assert np.max(np.abs(fast.values - psd.values)) < 1e-8 * np.max(psd.values)
    # time-averaged PSD of a real system under a stationary input is even
    np.testing.assert_allclose(psd.values, psd.values[::-1], rtol=1e-10)

    def integrand(theta):
        w = math.tan(theta)
        return (
            float(harmonic_psd(flapping, input_psd, [w], harmonics=N).values[0])
            / math.cos(theta) ** 2
        )

    # w = tan(theta) maps (0, inf) to (0, pi/2); the integrand decays as cos(theta)^4
    peaks = [math.atan(k) for k in (1.0, 2.0, 3.0)]
    half, quad_error = scipy.integrate.quad(
        integrand, 0, math.pi / 2, epsabs=1e-13, epsrel=1e-12, limit=200, points=peaks
    )
    variance_psd = 2 * half
    variance_lyap = float(covariance(driven, steps=128).mean_output_variance[0])
    assert 2 * quad_error < 1e-7 * variance_lyap  # quadrature error bound from quad
    # truncation converged to rtol 1e-8 (harmonic_psd default); measured 6e-15
    assert variance_psd == pytest.approx(variance_lyap, rel=1e-8)


def test_automatic_truncation_records_n_and_raises_past_cap(flapping):
    omega = np.linspace(0, 3, 31)
    auto = harmonic_psd(flapping, input_psd, omega, rtol=1e-10, method="hill")
    N = auto.attrs["harmonics"]
    fixed = harmonic_psd(flapping, input_psd, omega, harmonics=N + 8, method="hill")
    # doubling until the change is < rtol: the accepted result is within rtol of a finer one
    assert np.max(np.abs(auto.values - fixed.values)) < 1e-10 * np.max(fixed.values)
    with pytest.raises(ConvergenceError, match="max_harmonics=2"):
        harmonic_psd(flapping, input_psd, omega, rtol=1e-12, max_harmonics=2, method="hill")


def test_mimo_output_psd_diagonal_equals_single_output_psd():
    both = oscillator(0.5, 0.4, 1.0, 0.4, 0.5, 1.0, outputs=((1, 0), (0, 1)))
    rate = oscillator(0.5, 0.4, 1.0, 0.4, 0.5, 1.0, outputs=((0, 1),))
    omega = np.linspace(-4, 4, 81)
    psd = harmonic_psd(both, input_psd, omega, harmonics=16)
    assert psd.dims == ("omega", "output", "output2")
    single = harmonic_psd(rate, input_psd, omega, harmonics=16)
    # rounding; the rate PSD vanishes at w = 0 (w^2 S_x), hence the absolute floor
    np.testing.assert_allclose(
        psd.values[:, 1, 1].real, single.values, rtol=1e-12, atol=1e-14 * single.values.max()
    )
    np.testing.assert_allclose(psd.values, np.conj(np.swapaxes(psd.values, 1, 2)), atol=1e-15)


# ------------------------------------------------------------------ Lyapunov / discretisation


def test_periodic_covariance_matches_direct_lyapunov_integration(driven, lyapunov_ivp):
    grid, reference = lyapunov_ivp
    cov = covariance(driven, azimuth=grid + 0.0, steps=64)
    # solve_ivp rtol 1e-12 and the Magnus maps (~1e-14): measured 1.2e-12 relative
    np.testing.assert_allclose(cov.state_covariance.values, reference, rtol=1e-10, atol=1e-12)
    off_grid = covariance(driven, azimuth=[grid[3] + 2 * np.pi], steps=48)
    np.testing.assert_allclose(off_grid.state_covariance.values[0], reference[3], rtol=1e-10)


def test_discretize_composes_to_monodromy_and_reproduces_covariance(driven, lyapunov_ivp):
    disc = discretize(driven, 16)
    product = np.linalg.multi_dot(list(disc.transition[::-1]))
    np.testing.assert_allclose(product, monodromy(driven), atol=1e-12)
    _grid, reference = lyapunov_ivp
    # the recursion P_{k+1} = Phi_k P_k Phi_k^T + Q_k from the independent P(0)
    P = reference[0]
    for k in range(16):
        np.testing.assert_allclose(P, reference[k], rtol=1e-10, atol=1e-12)
        P = disc.transition[k] @ P @ disc.transition[k].T + disc.noise_covariance[k]
    np.testing.assert_allclose(P, reference[0], rtol=1e-10, atol=1e-12)
    L = disc.noise_cholesky
    np.testing.assert_allclose(L @ np.swapaxes(L, 1, 2), disc.noise_covariance, atol=1e-14)


def test_square_root_of_singular_covariance():
    v = np.array([[1.0], [2.0], [-1.0]])
    q = np.stack([v @ v.T, np.zeros((3, 3)), np.diag([1.0, 0.0, 4.0])])
    L = psd_square_root(q)
    np.testing.assert_allclose(L @ np.swapaxes(L, 1, 2), q, atol=1e-14)
    np.testing.assert_allclose(L, np.swapaxes(L, 1, 2), atol=1e-15)
    # closed forms: v v^T / |v| for the rank-one matrix, the root of each diagonal entry
    np.testing.assert_allclose(L[0], v @ v.T / np.linalg.norm(v), atol=1e-15)
    np.testing.assert_allclose(L[2], np.diag([1.0, 0.0, 2.0]), atol=1e-15)


def test_square_root_of_a_nearly_singular_covariance_is_continuous():
    """A 1e-14 change of a nearly singular Q (eigenvalues 1, 3e-7, 1e-12, 0) moves the
    root by at most about its square root, 1e-7 (Holder-1/2 continuity of the
    symmetric root), so a seed draws the same record to that level: the triangular
    factor it replaced moved by O(1) (its columns followed the rounding of the first,
    barely excited states)."""
    rng = np.random.default_rng(27)
    basis, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    q = basis @ np.diag([1.0, 3e-7, 1e-12, 0.0, 0.0, 0.0]) @ basis.T
    sym = rng.normal(size=(6, 6))
    moved = q + 1e-14 * (sym + sym.T)
    change = np.abs(psd_square_root(moved) - psd_square_root(q)).max()
    assert change < 3e-7


# ------------------------------------------------------------------ errors


def test_unstable_system_raises_with_multiplier():
    # negative mean damping: x'' - 0.1 x' + (1 + 0.4 cos t) x = u
    unstable = oscillator(-0.1, 0.0, 1.0, 0.4, 1.0, 0.0)
    largest = floquet_multipliers(unstable)[0]
    assert abs(largest) > 1
    with pytest.raises(UnstableSystemError, match="Floquet multiplier") as info:
        harmonic_psd(unstable, input_psd, [0.0, 1.0])
    assert info.value.multiplier == pytest.approx(largest)
    with pytest.raises(UnstableSystemError):
        covariance(unstable.series([first_order_filter(1.0)]))


def test_bad_coefficients_raise_input_error_naming_argument():
    a = np.zeros((3, 2, 2), dtype=complex)
    a[1] = [[0, 1], [-1, -1]]
    a[2, 1, 0] = 0.3  # no conjugate partner in a[0]: complex in time
    with pytest.raises(InputError, match=r"^a: .*conjugate-symmetric"):
        PeriodicSystem(a, np.zeros((1, 2, 1)), np.zeros((1, 1, 2)))
    with pytest.raises(InputError, match=r"^b: expected 2 rows"):
        PeriodicSystem(np.zeros((1, 2, 2)), np.zeros((1, 3, 1)), np.zeros((1, 1, 2)))
    with pytest.raises(InputError, match=r"^c: .*odd leading axis"):
        PeriodicSystem(np.zeros((1, 2, 2)), np.zeros((1, 2, 1)), np.zeros((2, 1, 2)))
    with pytest.raises(InputError, match=r"^a: a constant system needs a 2-D"):
        PeriodicSystem.constant(np.zeros((1, 2, 2)), np.zeros((2, 1)), np.zeros((1, 2)))


def test_bad_arguments_raise_input_error(flapping, driven):
    with pytest.raises(InputError, match=r"^filters: 2 given"):
        flapping.series([first_order_filter(1.0)] * 2)
    spectra = pytest.importorskip("rotorrandom.spectra")
    two_inputs = PeriodicSystem.constant(-np.eye(2), np.eye(2), np.eye(2))
    mixed = [spectra.FirstOrder(1.0), spectra.FirstOrder(1.0, frequency_unit="rad/s")]
    with pytest.raises(InputError, match=r"^filters: .*different time units"):
        two_inputs.series(mixed)
    with pytest.raises(InputError, match=r"^noise = 'pink': allowed values are 'white'"):
        covariance(driven, noise="pink")
    with pytest.raises(InputError, match=r"^steps = 0: allowed is an integer >= 1"):
        covariance(driven, steps=0)
    with pytest.raises(InputError, match=r"^omega: "):
        harmonic_psd(flapping, input_psd, [[0.0, np.nan]])
    with pytest.raises(InputError, match=r"^input_psd: returned shape"):
        harmonic_psd(flapping, lambda w: np.ones((len(w), 2)), [0.0, 1.0], harmonics=2)
    two_inputs = PeriodicSystem.constant(-np.eye(2), np.eye(2), np.eye(2))
    skew = lambda w: np.broadcast_to(np.array([[1.0, 0.5], [0.2, 1.0]]), (w.size, 2, 2))  # noqa: E731
    with pytest.raises(InputError, match=r"^input_psd: cross-spectral matrices are not Hermitian"):
        harmonic_psd(two_inputs, skew, [0.0])
    feedthrough = PeriodicSystem.constant([[-1.0]], [[1.0]], [[1.0]], [[0.5]])
    with pytest.raises(InputError, match=r"^d: "):
        covariance(feedthrough)
    with pytest.raises(InputError, match=r"^system: expected a PeriodicSystem"):
        floquet_multipliers(np.eye(2))
    # integer arguments: non-numbers and fractions name the argument and the value
    with pytest.raises(InputError, match=r"^harmonics = 'a': allowed is an integer >= 0"):
        harmonic_psd(flapping, input_psd, [0.0], harmonics="a")
    with pytest.raises(InputError, match=r"^substeps = 'a': allowed is an integer >= 1"):
        monodromy(flapping, substeps="a")
    with pytest.raises(InputError, match=r"^harmonics = -1: allowed is an integer >= 0"):
        hill_exponents(flapping, -1)
    with pytest.raises(InputError, match=r"^steps_per_rev = 2.5: allowed is an integer >= 1"):
        discretize(driven, 2.5)
    with pytest.raises(InputError, match=r"^harmonics = None: allowed is an integer >= 0"):
        PeriodicSystem.from_samples(lambda t: flapping.matrices(t)[:3], harmonics=None)


# ------------------------------------------------------------------ integration, routes


def test_spectrum_objects_are_accepted_for_series_and_psd(flapping, driven):
    spectra = pytest.importorskip("rotorrandom.spectra")
    spectrum = spectra.FirstOrder(BANDWIDTH)
    omega = np.linspace(-3, 3, 61)
    # the same first-order spectrum, given as a Spectrum object and as a plain callable
    np.testing.assert_allclose(
        harmonic_psd(flapping, spectrum, omega, harmonics=16).values,
        harmonic_psd(flapping, input_psd, omega, harmonics=16).values,
        rtol=1e-12,
    )
    from_spectrum = covariance(flapping.series(spectrum), steps=32)
    np.testing.assert_allclose(
        from_spectrum.mean_output_variance.values,
        covariance(driven, steps=32).mean_output_variance.values,
        rtol=1e-12,
    )


def test_direct_solve_route_equals_eigen_route(flapping, monkeypatch):
    import rotorrandom.periodic.harmonic as harmonic

    omega = np.linspace(-4, 4, 101)
    fast = harmonic_psd(flapping, input_psd, omega, harmonics=12).values
    fresh = oscillator(0.5, 0.4, 1.0, 0.4, 0.5, 1.0)  # no cached decomposition
    monkeypatch.setattr(harmonic, "_EIG_COND_LIMIT", -1.0)
    direct = harmonic_psd(fresh, input_psd, omega, harmonics=12).values
    # eigen route rounding ~ cond(V) eps (cond ~ 1e2 here)
    np.testing.assert_allclose(fast, direct, rtol=1e-12, atol=1e-14 * direct.max())


def test_constant_system_transfer_and_feedthrough():
    A = np.array([[0.0, 1.0], [-2.0, -0.3]])
    system = PeriodicSystem.constant(A, [[0.0], [1.0]], [[1.0, 0.5]], [[0.2]])
    nu = np.array([-1.5, 0.0, 0.7])
    g = harmonic_transfer(system, nu, 3)
    h = (np.array([[1.0, 0.5]]) @ np.linalg.solve(
        1j * nu[:, None, None] * np.eye(2) - A, np.array([[0.0], [1.0]])
    ))[:, 0, 0] + 0.2  # fmt: skip
    np.testing.assert_allclose(g[:, 3, 0, 0], h, rtol=1e-13)
    # a constant system has no side bands
    assert np.abs(np.delete(g, 3, axis=1)).max() == 0.0
    psd = harmonic_psd(system, input_psd, nu)
    np.testing.assert_allclose(psd.values, np.abs(h) ** 2 * input_psd(nu), rtol=1e-12)


def test_objects_with_to_periodic_system_are_accepted(flapping):
    class Equation:
        def to_periodic_system(self):
            return flapping

    np.testing.assert_array_equal(floquet_multipliers(Equation()), floquet_multipliers(flapping))
    assert is_stable(Equation())
    np.testing.assert_allclose(
        hill_exponents(Equation(), 16), hill_exponents(flapping, 16), atol=1e-14
    )


def test_coarse_start_is_refined_to_accuracy():
    """Starting from 2 sub-steps per interval, the a-posteriori refinement reaches ~1e-13."""
    q = 5.0
    system = mathieu(scipy.special.mathieu_a(4, q), q)
    # 128 sub-steps per revolution to start (2 per interval): refinement must double
    assert np.trace(monodromy(system, substeps=128)) == pytest.approx(2.0, abs=1e-12)


def test_covariance_reports_integration_estimate(driven):
    cov = covariance(driven, steps=32)
    assert cov.attrs["integration_error_estimate"] <= 1e-9
    assert cov.attrs["steps"] == 32


def test_marginal_undamped_system_is_not_stable():
    # Mathieu inside a stable band: |multipliers| = 1 exactly in theory
    q = 1.0
    between = 0.5 * (scipy.special.mathieu_a(0, q) + scipy.special.mathieu_b(1, q))
    system = mathieu(between, q)
    assert not is_stable(system)
    with pytest.raises(UnstableSystemError, match="modulus 1"):
        harmonic_psd(system, input_psd, [0.5], harmonics=4)


def test_zero_outer_harmonics_are_dropped_and_padding_is_consistent(flapping):
    padded = np.pad(flapping.a, ((2, 2), (0, 0), (0, 0)))
    system = PeriodicSystem(padded, flapping.b[1:2], flapping.c)
    assert system.harmonics == 1
    np.testing.assert_array_equal(system.a, flapping.a)
    # b given constant is padded to K = 1
    np.testing.assert_array_equal(system.b[[0, 2]], 0.0)
    np.testing.assert_array_equal(system.b[1], flapping.b[1])


def random_periodic_system(seed: int, n: int = 4, m: int = 2, p: int = 2, K: int = 2):
    """A damped periodic MIMO system with random conjugate-symmetric coefficients."""
    rng = np.random.default_rng(seed)

    def coefficients(rows, cols, scale):
        c = np.zeros((2 * K + 1, rows, cols), dtype=complex)
        for k in range(1, K + 1):
            c[K + k] = (
                scale
                * (rng.standard_normal((rows, cols)) + 1j * rng.standard_normal((rows, cols)))
                / k
            )
            c[K - k] = np.conj(c[K + k])
        c[K] = rng.standard_normal((rows, cols))
        return c

    a = coefficients(n, n, 0.15)
    skew = rng.standard_normal((n, n))
    a[K] = -0.8 * np.eye(n) + (skew - skew.T)  # damped, oscillatory
    return PeriodicSystem(a, coefficients(n, m, 0.3), coefficients(p, n, 0.3))


@pytest.mark.parametrize("seed", [1, 2])
def test_mimo_white_noise_psd_integrates_to_periodic_covariance(seed):
    """int S_y dw = time-mean of C P C^T, cross terms included (unit white noise, PSD I/2pi)."""
    system = random_periodic_system(seed)
    assert is_stable(system)
    white = lambda w: np.broadcast_to(np.eye(2) / (2 * np.pi), (w.size, 2, 2))  # noqa: E731

    def integral(panels):
        # w = tan(theta) maps R to (-pi/2, pi/2); the integrand S_y(w) (1 + w^2) stays
        # bounded and smooth (|G|^2 ~ w^-2). Composite 16-point Gauss-Legendre.
        x, wts = np.polynomial.legendre.leggauss(16)
        edges = np.linspace(-0.5 * np.pi, 0.5 * np.pi, panels + 1)
        half = 0.5 * np.diff(edges)[:, None]
        theta = ((edges[:-1, None] + edges[1:, None]) / 2 + half * x).ravel()
        weights = (half * wts).ravel() / np.cos(theta) ** 2
        psd = harmonic_psd(system, white, np.tan(theta), harmonics=24).values
        return np.einsum("t,tpq->pq", weights, psd)

    coarse, fine = integral(80), integral(160)
    quadrature_error = np.abs(fine - coarse).max()
    cov = covariance(system, steps=128)
    _, _, c_grid, _ = system.matrices(cov.azimuth.values)
    expected = np.mean(c_grid @ cov.state_covariance.values @ np.swapaxes(c_grid, 1, 2), axis=0)
    scale = np.abs(expected).max()
    # measured: quadrature change 8e-14, agreement 8e-15 (relative to max |E[y y^T]|)
    assert quadrature_error < 1e-10 * scale
    # E[y_j y_k] is real: the imaginary (quadrature) part integrates to zero
    np.testing.assert_allclose(fine.imag, 0.0, atol=1e-10 * scale)
    np.testing.assert_allclose(fine.real, expected, rtol=0, atol=1e-9 * scale)
    # consistency (not independent): the returned output covariance is C P C^T
    np.testing.assert_allclose(cov.output_covariance.mean("azimuth").values, expected, rtol=1e-13)


def test_harmonic_transfer_eigen_route_equals_lu_route(flapping, monkeypatch):
    import rotorrandom.periodic.harmonic as harmonic

    nu = np.linspace(-2.5, 2.5, 41)
    fast = harmonic_transfer(flapping, nu, 10)
    fresh = oscillator(0.5, 0.4, 1.0, 0.4, 0.5, 1.0)
    monkeypatch.setattr(harmonic, "_EIG_COND_LIMIT", -1.0)
    direct = harmonic_transfer(fresh, nu, 10)
    # eigen route rounding ~ cond(V) eps, cond ~ 1e2 here
    np.testing.assert_allclose(fast, direct, rtol=0, atol=1e-13 * np.abs(direct).max())


# ------------------------------------------------------------------ structure: value and solvers

_SOLVERS = (
    "rotorrandom.periodic.floquet",
    "rotorrandom.periodic.harmonic",
    "rotorrandom.periodic.lyapunov",
    "rotorrandom.periodic.discretization",
    "rotorrandom.periodic.propagation",
    "rotorrandom.periodic.cache",
)


def test_system_module_imports_no_solver():
    """The value does not import its solvers (no system <-> solver import circle)."""
    code = (
        "import sys, rotorrandom.periodic.system\n"
        "print(sorted(m for m in sys.modules if m.startswith('rotorrandom.periodic.')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = ast.literal_eval(out.stdout.strip())
    assert loaded == ["rotorrandom.periodic.system"]
    assert not set(loaded) & set(_SOLVERS)


def test_system_has_no_solver_methods_and_no_private_cache(flapping):
    removed = (
        "monodromy", "floquet_multipliers", "characteristic_exponents", "is_stable",
        "require_stable", "harmonic_transfer", "harmonic_psd", "covariance", "discretize",
        "_cache",
    )  # fmt: skip
    for name in removed:
        assert not hasattr(flapping, name), name
        assert not hasattr(PeriodicSystem, name), name
    # the module functions take the system instead
    with pytest.raises(UnstableSystemError, match="Floquet multiplier"):
        require_stable(oscillator(-0.1, 0.0, 1.0, 0.4, 1.0, 0.0))
    assert require_stable(flapping) is None


def test_second_monodromy_is_taken_from_the_cache():
    system = oscillator(0.5, 0.4, 1.0, 0.4, 0.5, 1.0)  # a fresh system: empty cache
    assert cache.cache_info(system) == (0, 0, ())
    first = monodromy(system)
    after_first = cache.cache_info(system)
    assert (after_first.hits, after_first.misses) == (0, 1)
    assert after_first.keys[0][0] == "monodromy"
    # no new integration: the same read-only array, one hit, no new miss
    second = monodromy(system)
    assert second is first
    assert not second.flags.writeable
    assert cache.cache_info(system) == (1, 1, after_first.keys)
    # the multipliers reuse it; another sub-step count is another entry
    floquet_multipliers(system)
    assert cache.cache_info(system).misses == 1
    monodromy(system, substeps=4096)
    assert cache.cache_info(system).misses == 2
    # step maps are shared between covariance and discretize
    driven = system.series([first_order_filter(BANDWIDTH)])
    covariance(driven, steps=16)
    misses = cache.cache_info(driven).misses
    discretize(driven, 16)
    assert cache.cache_info(driven).misses == misses
    # a system that is no longer referenced leaves the cache
    cache.clear_cache(system)
    assert cache.cache_info(system) == (0, 0, ())
    probe = PeriodicSystem.constant([[-1.0]], [[1.0]], [[1.0]])
    monodromy(probe)
    ref = weakref.ref(probe)
    del probe
    gc.collect()
    assert ref() is None


def test_magnus_covariance_takes_the_multipliers_of_its_step_maps(driven):
    """The Magnus covariance checks stability on the product of its own step maps (issue
    27), not on a separate monodromy integration: none is made, and the multipliers are
    the separate monodromy's to the integration's accuracy."""
    from rotorrandom.periodic.lyapunov import step_maps
    from rotorrandom.periodic.propagation import reduce_products

    fresh = PeriodicSystem(driven.a, driven.b, driven.c)
    covariance(fresh, steps=32)
    assert not any(key[0] == "monodromy" for key in cache.cache_info(fresh).keys)
    phi, _, _, _ = step_maps(fresh, 32)
    ours = np.linalg.eigvals(reduce_products(phi))
    theirs = floquet_multipliers(fresh)
    np.testing.assert_allclose(np.sort_complex(ours), np.sort_complex(theirs), atol=1e-12)


def test_eigenvalue_start_gives_the_maps_of_the_coefficient_norm_start():
    """A stiff oscillator (300 rad per rad of azimuth): the step maps started from the
    eigenvalues of A (issue 27) equal those started from the coefficient-norm bound,
    16 times larger here (the cap), to 1e-10 of their largest entry."""
    from rotorrandom.periodic.propagation import (
        MAX_SUBSTEPS_PER_REV,
        default_substeps_per_rev,
        interval_maps,
        starting_substeps_per_rev,
    )

    stiff = oscillator(30.0, 5.0, 300.0**2, 0.05 * 300.0**2, 1.0, 0.3).series(
        [first_order_filter(BANDWIDTH)])
    assert starting_substeps_per_rev(stiff) == 2048
    assert default_substeps_per_rev(stiff) == MAX_SUBSTEPS_PER_REV
    steps = 64
    edges = 2 * np.pi * np.arange(steps + 1) / steps
    ours = interval_maps(stiff, edges[:-1], edges[1:], starting_substeps_per_rev(stiff) // steps)
    theirs = interval_maps(stiff, edges[:-1], edges[1:], default_substeps_per_rev(stiff) // steps)
    for a, b in ((ours.transition, theirs.transition),
                 (ours.noise_covariance, theirs.noise_covariance)):
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()
