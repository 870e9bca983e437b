"""The continuous rotating-beam reference (Ritz, spectral) against closed forms and itself."""

import numpy as np
import pytest

from rotorrandom.errors import InputError
from rotorrandom.reference.rotating_beam import (
    rotating_beam_frequencies,
    rotating_beam_modes,
    rotating_beam_static,
)

# Roots of cos(b) cosh(b) = -1 (uniform Euler-Bernoulli cantilever), 10 digits;
# e.g. Blevins, Formulas for Natural Frequency and Mode Shape, 1979, table 8-1.
CANTILEVER_BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349,
                              14.1371683910])


def test_nonrotating_cantilever_matches_closed_form():
    omega = rotating_beam_frequencies(1.0, 1.0, 1.0, 0.0)[:5]
    # the betas are given to 10-11 significant digits -> relative 2e-10 in beta^2
    np.testing.assert_allclose(omega, CANTILEVER_BETA_L**2, rtol=3e-10)


def test_nonrotating_cantilever_mode_shapes_closed_form():
    # w = cosh(bx) - cos(bx) - s (sinh(bx) - sin(bx)), s = (cosh b + cos b)/(sinh b + sin b),
    # has int_0^1 w^2 dx = 1 (unit m, L) and w(1) = 2 (-1)^(n+1) (Blevins table 8-1)
    x = np.linspace(0.0, 1.0, 41)
    _, shapes = rotating_beam_modes(1.0, 1.0, 1.0, 0.0, x)
    for n, b in enumerate(CANTILEVER_BETA_L[:4]):
        s = (np.cosh(b) + np.cos(b)) / (np.sinh(b) + np.sin(b))
        exact = np.cosh(b * x) - np.cos(b * x) - s * (np.sinh(b * x) - np.sin(b * x))
        exact *= np.sign(exact[-1])
        # beta to 10 digits; cosh(b x) ~ 1e6 at b = 14 amplifies that, hence 1e-8
        np.testing.assert_allclose(shapes[:, n], exact, atol=1e-8)


def test_dimensional_scaling():
    # omega = (beta L)^2 sqrt(EI / (m L^4)) for any L, m, EI
    length, mass, ei = 7.3, 12.0, 2.0e5
    omega = rotating_beam_frequencies(length, mass, ei, 0.0)[:3]
    np.testing.assert_allclose(omega, CANTILEVER_BETA_L[:3] ** 2 * np.sqrt(ei / (mass * length**4)),
                               rtol=1e-9)


@pytest.mark.parametrize(
    ("root", "rotor_speed", "hub_radius"),
    [("cantilever", 3.0, 0.0), ("cantilever", 12.0, 0.0), ("cantilever", 6.0, 0.2),
     ("hinged", 3.0, 0.0), ("hinged", 12.0, 0.1)],
)
def test_converged_by_doubling_order(root, rotor_speed, hub_radius):
    low = rotating_beam_frequencies(1.0, 1.0, 1.0, rotor_speed, root, hub_radius, order=24)[:4]
    high = rotating_beam_frequencies(1.0, 1.0, 1.0, rotor_speed, root, hub_radius, order=48)[:4]
    # spectral convergence: the order-24 solution already agrees to round-off level
    # (eigh error ~ eps * cond(K) with cond ~ 1e3 here)
    np.testing.assert_allclose(low, high, rtol=1e-11)


def test_tapered_converged_by_doubling_order():
    args = (1.0, lambda x: 1.0 - 0.5 * x, lambda x: 1.0 - 0.6 * x, 8.0)
    low = rotating_beam_frequencies(*args, order=24)[:4]
    high = rotating_beam_frequencies(*args, order=48)[:4]
    np.testing.assert_allclose(low, high, rtol=1e-11)


def test_published_rotating_cantilever_value():
    # Uniform cantilever, lambda = Omega sqrt(m R^4 / EI) = 12, zero hub radius:
    # first frequency 13.1702 sqrt(EI / (m R^4)) (Wright, Smith, Thresher & Wang,
    # J. Appl. Mech. 49, 1982; Hodges & Rutkowski, AIAA J. 19, 1981). Quoted to 4
    # decimals, so the tolerance is half a unit in the last place.
    omega = rotating_beam_frequencies(1.0, 1.0, 1.0, 12.0)
    assert abs(omega[0] - 13.1702) <= 5e-5


def test_hinged_rigid_flap_mode_is_rotor_speed():
    # w = x is an exact eigenfunction of the hinged beam with zero hub radius:
    # -(T w')' = Omega^2 m x = omega^2 m w with omega = Omega
    for speed in (0.5, 3.0, 12.0):
        omega = rotating_beam_frequencies(2.0, 3.0, 5.0, speed, root="hinged")
        assert omega[0] == pytest.approx(speed, rel=1e-12)


def test_static_uniform_load_closed_form():
    # Non-rotating cantilever, uniform load q: w = q/(24 EI)(x^4 - 4 L x^3 + 6 L^2 x^2),
    # EI w'' = q (L - x)^2 / 2; a polynomial of degree 4 lies in the basis -> exact.
    length, ei, q = 2.0, 3.0, 1.5
    x = np.linspace(0.0, length, 9)
    w, moment = rotating_beam_static(length, 1.0, ei, 0.0, q, x)
    exact = q / (24 * ei) * (x**4 - 4 * length * x**3 + 6 * length**2 * x**2)
    np.testing.assert_allclose(w, exact, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(moment, q * (length - x) ** 2 / 2, atol=1e-11)
    assert w[-1] == pytest.approx(q * length**4 / (8 * ei), rel=1e-12)


def test_bad_input_names_the_argument():
    with pytest.raises(InputError, match="root = 'pinned'"):
        rotating_beam_frequencies(1.0, 1.0, 1.0, 1.0, root="pinned")
    with pytest.raises(InputError, match="rotor_speed"):
        rotating_beam_frequencies(1.0, 1.0, 1.0, 0.0, root="hinged")
    with pytest.raises(InputError, match="mass_per_length"):
        rotating_beam_frequencies(1.0, -1.0, 1.0, 1.0)
