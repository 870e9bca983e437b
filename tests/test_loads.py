"""Gust loads on the blade elements: strip theory, coherence models, CSD checks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from rotorrandom import Blade, GustLoads
from rotorrandom.errors import InputError
from rotorrandom.loads import (
    VON_KARMAN_A,
    TabulatedLoads,
    check_cross_spectral_matrix,
    gust_force_coefficients,
    von_karman_lateral_coherence,
    von_karman_transverse_correlation,
)
from rotorrandom.spectra import FirstOrder


@pytest.fixture(scope="module")
def model():
    blade = Blade.uniform(
        5.0, 8.0, 2e4, rotor_speed=30.0, root="hinged", hub_radius=0.3, chord=0.35
    )
    return blade.discretize(8)


@pytest.fixture(scope="module")
def gust():
    return FirstOrder(6.0, intensity=0.5, frequency_unit="rad/s")


def test_force_coefficients_are_the_lift_per_gust_velocity(model):
    g = gust_force_coefficients(model)
    # eq. 4.1.1: lift per angle of attack divided by Omega x_n (alpha = w / (Omega x)),
    # and the same number is the lumped aerodynamic damping; both from the blade module.
    expected = model.lift_per_angle_of_attack / (model.rotor_speed * model.positions)
    np.testing.assert_allclose(g, expected, rtol=1e-14)  # same formula, round-off only
    np.testing.assert_allclose(g, np.diag(model.damping), rtol=1e-14)


def test_full_correlation_is_rank_one(model, gust):
    loads = GustLoads(model, gust, "full")
    omega = np.array([0.0, 3.0, 40.0])
    S = loads.cross_spectral_matrix(omega)
    g = loads.force_coefficients
    expected = gust(omega)[:, None, None] * np.outer(g, g)[None]
    np.testing.assert_allclose(S, expected, rtol=1e-14)
    assert np.linalg.matrix_rank(S[1], tol=1e-12 * np.abs(S[1]).max()) == 1


@pytest.mark.parametrize("correlation", ["exponential", "von-karman"])
def test_input_factor_reproduces_cross_spectra(model, gust, correlation):
    loads = GustLoads(model, gust, correlation, scale_length=1.5)
    G, filt = loads.input_factor()
    omega = np.linspace(0, 50, 7)
    # S^f = G G^T S_w with the shaping filter's PSD |H|^2 / (2 pi) (contract convention)
    rebuilt = filt.psd(omega)[:, None, None] * (G @ G.T)[None]
    # round-off of the eigen-decomposition and of the filter's |H|^2 (~1e-15); only
    # eigenvalues below 1e-13 of the largest are dropped
    np.testing.assert_allclose(
        loads.cross_spectral_matrix(omega).real, rebuilt, rtol=1e-10, atol=1e-12 * rebuilt.max()
    )


def test_exponential_coherence_values(model, gust):
    loads = GustLoads(model, gust, "exponential", scale_length=2.0)
    x = model.positions
    np.testing.assert_allclose(loads.coherence()[0, 3], np.exp(-(x[3] - x[0]) / 2.0))


def test_von_karman_transverse_correlation_integral_scale():
    L = 3.0
    assert von_karman_transverse_correlation(np.array([0.0]), L)[0] == 1.0
    # the transverse correlation of isotropic turbulence integrates to L/2
    # (Batchelor 1953); quad to 1e-10 absolute, compared at 1e-7.
    integral, _ = quad(
        lambda r: von_karman_transverse_correlation(np.array([r]), L)[0], 0, np.inf, limit=400
    )
    assert integral == pytest.approx(L / 2, rel=1e-7)


def test_von_karman_transverse_correlation_from_the_longitudinal_one():
    """Shape, not just the integral: isotropy gives g = f + (r/2) f' (Batchelor,
    *Theory of Homogeneous Turbulence*, 1953, ch. 3) with von Karman's longitudinal correlation
    f(r) = 2^(2/3)/Gamma(1/3) z^(1/3) K_1/3(z), z = r/(1.339 L) (Hoblit 1988, ch. 2),
    whose integral is L (checked here too). f' by central differences (step 1e-5 L:
    truncation ~1e-10, round-off ~1e-11); compared at 1e-8."""
    from scipy.special import gamma, kv

    L = 3.0

    def f(r):
        z = r / (VON_KARMAN_A * L)
        return 2 ** (2 / 3) / gamma(1 / 3) * z ** (1 / 3) * kv(1 / 3, z)

    assert quad(f, 0, np.inf, limit=400)[0] == pytest.approx(L, rel=1e-8)
    r = np.array([0.01, 0.3, 1.0, 3.0, 10.0, 30.0])
    h = 1e-5 * L
    expected = f(r) + 0.5 * r * (f(r + h) - f(r - h)) / (2 * h)
    np.testing.assert_allclose(von_karman_transverse_correlation(r, L), expected, atol=1e-8)


def test_von_karman_lateral_coherence_integrates_to_spatial_correlation():
    """Frequency-dependent coherence weighted by the von Karman w-spectrum gives g(r).

    Independent route: g(r) from the 3-D correlation (Bessel K_1/3, K_2/3) against the
    frequency integral of the Taylor-convected cross-spectrum (Bessel K_5/6, K_11/6).
    """
    L, U = 2.0, 15.0
    a = VON_KARMAN_A * L

    def s_w(w):  # von Karman vertical spectrum shape, k1 = omega/U (Hoblit eq. 2.27)
        k = a * w / U
        return (1 + 8 / 3 * k**2) / (1 + k**2) ** (11 / 6)

    variance, _ = quad(s_w, 0, np.inf, limit=400)
    for r in (0.3, 1.0, 4.0):
        cross, _ = quad(
            lambda w, r=r: (
                von_karman_lateral_coherence(np.array(r), np.array([w]), L, U)[0] * s_w(w)
            ),
            0,
            np.inf,
            limit=400,
        )
        # both sides by adaptive quad to ~1e-9; the Bessel forms are exact identities
        assert cross / variance == pytest.approx(
            von_karman_transverse_correlation(np.array([r]), L)[0], rel=1e-6
        )
    assert von_karman_lateral_coherence(np.array(0.0), np.array([1.0, 9.0]), L, U) == (
        pytest.approx(1.0)
    )


def test_von_karman_lateral_coherence_from_the_spectrum_tensor():
    """Second route, by quadrature of the spectrum tensor itself: for isotropic
    turbulence ``Phi_33 = E(k) (k^2 - k3^2) / (4 pi k^4)`` with von Karman's
    ``E ∝ k^4 / (b^2 + k^2)^(17/6)`` (Hinze, *Turbulence*, 1975, ch. 3), the
    cross-spectrum at lateral separation r is ``∫∫ Phi_33 cos(k2 r) dk2 dk3`` at
    ``k1 = omega / U``; the k3 integral is elementary (``∝ (b^2 + k1^2 + k2^2)^(-7/3)``),
    the k2 integral by Fourier quadrature (QAWF, ~1e-10). Compared at 1e-8."""
    L, U = 2.0, 15.0
    b = 1 / (VON_KARMAN_A * L)

    def cross(k1, r):
        def f(k2):
            return (k1**2 + k2**2) * (b**2 + k1**2 + k2**2) ** (-7 / 3)

        if r == 0:
            return quad(f, 0, np.inf, limit=400)[0]
        return quad(f, 0, np.inf, weight="cos", wvar=r, limlst=200)[0]

    for omega in (0.5, 5.0, 40.0):
        for r in (0.3, 1.0, 4.0):
            expected = cross(omega / U, r) / cross(omega / U, 0.0)
            got = von_karman_lateral_coherence(np.array(r), np.array([omega]), L, U)[0]
            assert got == pytest.approx(expected, abs=1e-8), (omega, r)


def test_frequency_dependent_loads_have_no_shaping_filter(model, gust):
    loads = GustLoads(model, gust, "von-karman", scale_length=2.0, convection_speed=10.0)
    S = loads.cross_spectral_matrix(np.array([0.5, 20.0]))
    check_cross_spectral_matrix(S)  # PSD at every frequency
    coh = loads.coherence(np.array([0.5, 20.0]))
    assert coh[1, 0, 1] < coh[0, 0, 1] < 1.0  # neighbours: coherence falls with frequency
    with pytest.raises(InputError, match="depends on frequency"):
        loads.input_factor()


def test_bad_options_name_argument_value_and_allowed(model, gust):
    expected = r"correlation = 'gaussian': allowed values are 'full', 'exponential', 'von-karman'"
    with pytest.raises(InputError, match=expected):
        GustLoads(model, gust, "gaussian")
    with pytest.raises(InputError, match="scale_length = None"):
        GustLoads(model, gust, "exponential")
    with pytest.raises(InputError, match="per rev"):
        GustLoads(model, FirstOrder(1.0), "full")  # per-rev spectrum on an SI blade
    no_chord = Blade.uniform(5.0, 8.0, 2e4, rotor_speed=30.0).discretize(4)
    with pytest.raises(InputError, match="chord"):
        GustLoads(no_chord, gust)


def test_check_cross_spectral_matrix_names_the_frequency():
    good = np.array([[2.0, 1.0j], [-1.0j, 1.0]])
    bad_sym = np.array([[2.0, 1.0], [0.0, 1.0]])
    indefinite = np.array([[1.0, 2.0], [2.0, 1.0]])  # eigenvalues 3, -1
    check_cross_spectral_matrix(np.stack([good, good]))
    with pytest.raises(InputError, match=r"not Hermitian at frequency index 1 \(omega = 7"):
        check_cross_spectral_matrix(np.stack([good, bad_sym]), omega=np.array([1.0, 7.0]))
    with pytest.raises(InputError, match=r"index 2.*most negative eigenvalue -1"):
        check_cross_spectral_matrix(np.stack([good, good, indefinite]))


def test_tabulated_loads_interpolate_and_check():
    omega = np.array([0.0, 1.0, 2.0])
    a = np.array([[2.0, 1.0j], [-1.0j, 1.0]])
    table = np.stack([a, 3 * a, 0 * a])
    loads = TabulatedLoads(omega, table)
    S = loads.cross_spectral_matrix(np.array([0.5, 1.0, -0.5, 5.0]))
    np.testing.assert_allclose(S[0], 2 * a)  # halfway between a and 3a
    np.testing.assert_allclose(S[1], 3 * a)
    np.testing.assert_allclose(S[2], np.conj(2 * a))  # S(-w) = conj(S(w))
    np.testing.assert_allclose(S[3], 0)
    bad = table.copy()
    bad[1] = np.array([[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(InputError, match="frequency index 1"):
        TabulatedLoads(omega, bad)
    with pytest.raises(InputError, match="no finite shaping filter"):
        loads.input_factor()
    expected = r"frequency_unit = 'Hz': allowed values are 'per rev', 'rad/s'"
    with pytest.raises(InputError, match=expected):
        TabulatedLoads(omega, table, frequency_unit="Hz")  # was accepted silently
