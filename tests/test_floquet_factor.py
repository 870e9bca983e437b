"""The Floquet factorisation route against the Hill and Magnus routes it replaces.

Every check compares two independent computations of the same quantity:

- side-band rows, time-averaged PSDs and CSDs by the Floquet factorisation (one
  monodromy, n x n algebra) against the Hill matrix's eigen-decomposition
  (harmonic balance) on random stable periodic systems, a period-doubling one, one
  with repeated multipliers and the packaged blade in forward flight;
- the periodic covariance (diagonal Lyapunov equation in Floquet coordinates)
  against the Magnus step maps and the discrete Lyapunov equation of the monodromy;
- Hill exponents across period-doubling (-1) and +1 crossings against the
  monodromy's multipliers, and the stability decision that needs both to agree.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.optimize

from rotorrandom.errors import ConvergenceError, RotorRandomWarning, UnstableSystemError
from rotorrandom.flapping import FlappingEquation
from rotorrandom.periodic import (
    PeriodicSystem,
    covariance,
    floquet_multipliers,
    harmonic_psd,
    harmonic_transfer,
    hill_exponents,
)
from rotorrandom.periodic.floquet import stability
from rotorrandom.periodic.floquet_factor import (
    FloquetFactorisationError,
    floquet_factors,
    side_band_rows,
)
from rotorrandom.periodic.harmonic import _side_band_rows

WHITE = 1.0 / (2 * np.pi)


def random_system(seed: int, n: int = 5, m: int = 2, p: int = 3, K: int = 2) -> PeriodicSystem:
    """A stable system with O(1) periodic coefficients and moderate damping."""
    rng = np.random.default_rng(seed)
    a = 0.2 * rng.normal(size=(2 * K + 1, n, n))
    a = a + np.conj(a[::-1])
    a[K] = -0.8 * np.eye(n) + 0.1 * rng.normal(size=(n, n))
    b = rng.normal(size=(2 * K + 1, n, m))
    b = b + np.conj(b[::-1])
    c = rng.normal(size=(2 * K + 1, p, n))
    c = c + np.conj(c[::-1])
    return PeriodicSystem(a, b, c)


def white(m: int):
    s0 = np.eye(m) * WHITE + 0.3 * WHITE * (np.ones((m, m)) - np.eye(m))
    return lambda w: np.broadcast_to(s0, (np.size(w), m, m))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_side_band_rows_equal_the_hill_route(seed):
    system = random_system(seed)
    omega = np.linspace(-3.0, 3.0, 13)
    rows, N = side_band_rows(system, omega)
    reference = _side_band_rows(system, omega, N, 1e-12)
    # both exact to rounding for the same truncation N = 2L; the modal series is cut
    # where its tail is below 1e-12 (measured 4e-13)
    assert np.max(np.abs(rows - reference)) < 1e-10 * np.max(np.abs(reference))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_side_band_rows_by_fft_equal_the_dense_product(seed):
    # The correlation over r by FFT against the dense (p x (2L+1)n) @ ((2L+1)n x (4L+1)m)
    # product (fft=False, the former route), with a feed-through. The FFT's rounding is
    # relative to the largest terms of the sum: 1e-12 of each frequency's largest entry.
    system = random_system(seed, n=6, m=2, p=3, K=3)
    system = PeriodicSystem(system.a, system.b, system.c,
                            0.1 * np.ones((system.a.shape[0], 3, 2)) * (np.arange(7) == 3)
                            [:, None, None])
    omega = np.linspace(-5.0, 5.0, 23)
    fast, _ = side_band_rows(system, omega)
    dense, _ = side_band_rows(system, omega, fft=False)
    assert fast.shape == dense.shape
    scale = np.abs(dense).max(axis=(1, 2))
    assert np.all(np.abs(fast - dense).max(axis=(1, 2)) < 1e-12 * scale)


@pytest.mark.parametrize("seed", [0, 3])
def test_white_noise_psd_and_coloured_psd_equal_the_hill_route(seed):
    system = random_system(seed)
    omega = np.linspace(-4.0, 4.0, 41)
    hill = harmonic_psd(system, white(2), omega, harmonics=40, method="hill").values
    fast = harmonic_psd(system, white(2), omega)  # pole-residue form (constant input)
    assert fast.attrs["route"] == "floquet"
    assert np.max(np.abs(fast.values - hill)) < 1e-10 * np.max(np.abs(hill))
    diagonal = harmonic_psd(system, white(2), omega, diagonal=True)
    assert diagonal.dims == ("omega", "output")
    np.testing.assert_allclose(
        diagonal.values, np.real(np.diagonal(hill, axis1=1, axis2=2)),
        rtol=0, atol=1e-10 * np.max(np.abs(hill)),
    )

    def coloured(w):  # a first-order spectrum on input 0, white on input 1
        w = np.asarray(w, dtype=float)
        out = np.zeros((w.size, 2, 2))
        out[:, 0, 0] = 1.0 / (1.0 + w**2)
        out[:, 1, 1] = WHITE
        return out

    hill = harmonic_psd(system, coloured, omega, harmonics=40, method="hill").values
    fast = harmonic_psd(system, coloured, omega, method="floquet").values
    assert np.max(np.abs(fast - hill)) < 1e-10 * np.max(np.abs(hill))


@pytest.mark.parametrize(("spectrum", "form"), [
    ("first-order", "shaping filter"), ("dryden", "side bands"), ("von-karman", "side bands")])
def test_rational_input_spectrum_through_its_shaping_filter_equals_the_hill_route(
    spectrum, form
):
    """A one-input system under a gust spectrum: Floquet against the Hill route.

    The first-order spectrum is rational: the Floquet route puts its exact
    shaping filter in series and takes the pole-residue form. The Dryden filter's
    double pole makes the series' monodromy defective: the side-band rows under
    the spectrum itself. The von Karman filter is a rational approximation (2 %):
    refused, the side-band rows. The Hill route with the spectrum as given is the
    reference either way (1e-10 of the peak: both exact; the Hill route's rounding
    bound is 1e-2 rtol = 1e-10).
    """
    from rotorrandom.spectra import Dryden, FirstOrder, VonKarman

    system = random_system(2, m=1)
    gust = (FirstOrder(bandwidth=1.5, intensity=0.7) if spectrum == "first-order" else
            (Dryden if spectrum == "dryden" else VonKarman)(
                sigma=1.0, scale_length=3.0, airspeed=2.0).to_azimuth(1.0))  # per rev
    omega = np.linspace(-4.0, 4.0, 41)
    hill = harmonic_psd(system, gust, omega, harmonics=40, method="hill").values
    fast = harmonic_psd(system, gust, omega, method="floquet")
    assert fast.attrs["floquet_form"] == form
    assert np.max(np.abs(fast.values - hill)) < 1e-10 * np.max(np.abs(hill))


@pytest.mark.parametrize("seed", [0, 4])
def test_floquet_covariance_equals_magnus_covariance(seed):
    system = random_system(seed)
    magnus = covariance(system, steps=64)
    fast = covariance(system, steps=64, method="floquet")
    for name in ("state_covariance", "output_variance", "mean_state_covariance",
                 "mean_output_variance"):
        ref = magnus[name].values
        # Magnus maps Richardson-extrapolated from a 1e-9 error estimate; measured 4e-13
        assert np.max(np.abs(fast[name].values - ref)) < 1e-10 * np.max(np.abs(ref))
    azimuth = np.array([0.3, 2.0, 7.0])
    ref = covariance(system, azimuth=azimuth).state_covariance.values
    got = covariance(system, azimuth=azimuth, method="floquet").state_covariance.values
    assert np.max(np.abs(got - ref)) < 1e-9 * np.max(np.abs(ref))


def test_repeated_multipliers_two_identical_blocks():
    one = random_system(5, n=3, m=1, p=1)
    a = np.zeros((one.a.shape[0], 6, 6), dtype=complex)
    a[:, :3, :3] = one.a
    a[:, 3:, 3:] = one.a
    b = np.concatenate([one.b, 0.5 * one.b], axis=1)
    c = np.concatenate([one.c, one.c], axis=2)
    system = PeriodicSystem(a, b, c)
    mult = floquet_multipliers(system)
    gaps = np.abs(mult[:, None] - mult[None, :]) + np.diag(np.full(mult.size, np.inf))
    assert np.max(gaps.min(axis=1)) < 1e-10  # every multiplier twice
    omega = np.linspace(-3, 3, 25)
    hill = harmonic_psd(system, white(1), omega, harmonics=40, method="hill").values
    fast = harmonic_psd(system, white(1), omega, method="floquet")
    # the two blocks respond identically to one input: S = (1 + 0.5)^2 S_one
    single = harmonic_psd(one, white(1), omega, method="floquet").values
    assert np.max(np.abs(fast.values - hill)) < 1e-10 * np.max(hill)
    assert np.max(np.abs(fast.values - 2.25 * single)) < 1e-10 * np.max(hill)


def flapping_near_period_doubling(lock_number: float, offset: float) -> PeriodicSystem:
    """Eq. 3.1.1 at ``offset`` in advance ratio from its -1 boundary (monodromy bisection)."""
    def largest(mu):
        system = FlappingEquation.from_rotor(lock_number, mu).to_periodic_system()
        return float(np.max(np.abs(floquet_multipliers(system)))) - 1.0

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)
        boundary = scipy.optimize.brentq(largest, 0.8, 6.0, xtol=1e-12)
        return FlappingEquation.from_rotor(lock_number, boundary + offset).to_periodic_system()


def test_floquet_psd_near_period_doubling_equals_hill():
    system = flapping_near_period_doubling(8.0, -0.01)
    mult = floquet_multipliers(system)
    assert mult[0].real < -0.9
    assert abs(mult[0].imag) < 1e-12
    omega = np.linspace(0, 3, 61)
    hill = harmonic_psd(system, white(1), omega, harmonics=60, method="hill").values
    fast = harmonic_psd(system, white(1), omega, method="floquet").values
    assert np.max(np.abs(fast - hill)) < 1e-9 * np.max(hill)


@pytest.mark.parametrize("lock_number", [2.0, 4.0, 8.0, 12.0])
def test_hill_exponents_across_period_doubling(lock_number):
    # at a -1 crossing two copies of the exponent sit at centroids +-1/2 exactly: the
    # old selection kept one class twice; now one per class at every truncation
    for offset in (-1e-3, 1e-3):
        system = flapping_near_period_doubling(lock_number, offset)
        floquet = np.log(floquet_multipliers(system)) / (2 * np.pi)
        for N in (10, 20, 40, 80):
            hill = hill_exponents(system, N)
            assert hill.size == 2
            # Hill eigenvalues converge exponentially; measured 1e-13 at N >= 10
            np.testing.assert_allclose(np.sort(hill.real), np.sort(floquet.real), atol=1e-9)
            assert (np.max(hill.real) > 0) == (offset > 0)


def test_hill_exponents_across_plus_one_crossing():
    # strip theory without reverse flow loses stability through +1 near mu = 1.40
    def system(mu):
        return FlappingEquation.from_rotor(
            4.0, mu, theory="strip", reverse_flow=False
        ).to_periodic_system()

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)
        boundary = scipy.optimize.brentq(
            lambda mu: float(np.max(np.abs(floquet_multipliers(system(mu))))) - 1.0,
            1.2, 1.6, xtol=1e-12,
        )
        for offset in (-1e-3, 1e-3):
            s = system(boundary + offset)
            mult = floquet_multipliers(s)
            assert mult[0].real > 0.9
            assert abs(mult[0].imag) < 1e-12
            floquet = np.log(mult) / (2 * np.pi)
            for N in (10, 40, 80):
                hill = hill_exponents(s, N)
                np.testing.assert_allclose(np.sort(hill.real), np.sort(floquet.real),
                                           atol=1e-9)


@pytest.mark.parametrize("lock_number", [2.0, 4.0, 8.0, 12.0])
def test_stability_boundary_by_hill_equals_the_monodromys(lock_number):
    def by_monodromy(mu):
        system = FlappingEquation.from_rotor(lock_number, mu).to_periodic_system()
        return float(np.max(np.abs(floquet_multipliers(system)))) - 1.0

    def by_hill(mu):
        system = FlappingEquation.from_rotor(lock_number, mu).to_periodic_system()
        return float(np.max(hill_exponents(system, 40).real))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)
        monodromy = scipy.optimize.brentq(by_monodromy, 0.8, 6.0, xtol=1e-12)
        hill = scipy.optimize.brentq(by_hill, monodromy - 0.02, monodromy + 0.02, xtol=1e-12)
    assert abs(hill - monodromy) < 1e-6  # the requirement; measured below 1e-10


def test_stability_needs_both_routes_to_agree():
    system = random_system(0)
    verdict = stability(system)
    assert verdict.stable
    assert abs(verdict.monodromy_rate - verdict.hill_rate) < 1e-6
    # multipliers that the Hill matrix does not confirm are an error, not a decision
    with pytest.raises(ConvergenceError, match="differ by more than"):
        stability(system, multipliers=0.5 * floquet_multipliers(system))
    # an undamped oscillator is marginal: unstable, by either route
    undamped = PeriodicSystem.constant([[0.0, 1.0], [-1.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]])
    assert not stability(undamped).stable
    with pytest.raises(UnstableSystemError):
        harmonic_psd(undamped, white(1), [0.5])


@pytest.mark.parametrize(("seed", "N"), [(0, 2), (1, 7), (2, 12)])
def test_sparse_hill_matrix_equals_the_dense_hill_matrix(seed, N):
    # the CSC assembly against hill_matrix (block Toeplitz minus i diag(k)): the same
    # entries with the same arithmetic (one subtraction on the diagonal), so exactly
    # equal; truncations below, at and above the coefficients' K = 3, with a zero
    # interior harmonic (not stored)
    from rotorrandom.periodic.hill import hill_matrix, sparse_hill_matrix

    system = random_system(seed, n=4, m=1, p=1, K=3)
    a = system.a.copy()
    a[[2, 4]] = 0.0
    system = PeriodicSystem(a, system.b, system.c)
    sparse = sparse_hill_matrix(system, N)
    assert sparse.has_sorted_indices
    np.testing.assert_array_equal(sparse.toarray(), hill_matrix(system, N))


@pytest.mark.parametrize("slow_filter", [False, True])
def test_hill_rate_of_a_series_connection_by_its_blocks(slow_filter):
    # A periodic system driven by a first-order filter: block upper-triangular state
    # matrix, whose Hill eigenvalues are the union of the blocks'. The shift-invert
    # value nearest the centre, by blocks (and shared with the system alone), against
    # ARPACK on the whole Hill matrix (the former route): the same eigenvalue, to the
    # eigensolvers' rounding (1e-10 per rev, far inside AGREEMENT_TOL = 1e-5).
    import scipy.sparse.linalg

    from rotorrandom.periodic import floquet
    from rotorrandom.periodic.hill import sparse_hill_matrix

    blade = random_system(4, n=8, m=1, p=2, K=3)
    pole = 0.05 if slow_filter else 3.0  # centred on the filter's exponent, or the system's
    from types import SimpleNamespace

    driven = blade.series([SimpleNamespace(a=[[-pole]], b=[[1.0]], c=[[1.0]], d=[[0.0]])])
    assert floquet._diagonal_blocks(driven.a) == [(0, 8), (8, 9)]
    N = 40  # (2N + 1) n > 600: the shift-invert route
    verdict = stability(driven)
    # near (not at: the whole Hill matrix would be singular) the dominant exponent
    centre = (np.log(complex(verdict.multiplier)) / (2 * np.pi) if not slow_filter
              else complex(-pole)) + 1e-6 * (1 + 1j)
    for system in (blade, driven):
        values = scipy.sparse.linalg.eigs(sparse_hill_matrix(system, N), k=2, sigma=centre,
                                          return_eigenvectors=False)
        whole = float(values[np.argmin(np.abs(values - centre))].real)
        rate, route = floquet._hill_rate(system, centre, N)
        assert route == "shift-invert"
        assert abs(rate - whole) < 1e-10


def test_factorisation_refuses_widely_spread_multipliers():
    # modes 100x apart in decay rate: the fast one's eigenvector is lost in rounding,
    # so the Floquet route refuses and "auto" falls back to Hill
    a = np.zeros((3, 2, 2), dtype=complex)
    a[1] = np.diag([-0.2, -4.0])
    a[0] = a[2] = 0.1 * np.array([[0.0, 1.0], [1.0, 0.0]])
    system = PeriodicSystem(a, np.ones((1, 2, 1)), np.ones((1, 1, 2)))
    with pytest.raises(FloquetFactorisationError, match="span"):
        floquet_factors(system)
    psd = harmonic_psd(system, white(1), [0.0, 1.0])
    assert psd.attrs["route"] == "hill"


def test_packaged_blade_in_forward_flight_floquet_equals_hill():
    from rotorrandom.blade.forward_flight import forward_flight_system
    from rotorrandom.studies.bending import read_blade_case

    built = read_blade_case("articulated").build()
    model = built.blade.discretize(4)
    system = forward_flight_system(model, 0.3, modes=4, input="gust", reverse_flow=True,
                                   theory="strip")
    driven = system.series([built.gust_spectrum.to_azimuth(float(model.rotor_speed))
                            .shaping_filter()])
    omega = np.linspace(0.0, 12.0, 97)
    hill = harmonic_psd(driven, white(1), omega, harmonics=4 * driven.harmonics,
                        method="hill", diagonal=True).values
    fast = harmonic_psd(driven, white(1), omega, diagonal=True)
    assert fast.attrs["route"] == "floquet"
    # the requirement: 1e-8 of the peak (measured 7e-14 at 8 elements)
    assert np.max(np.abs(fast.values - hill)) < 1e-8 * np.max(hill)
    spectral = covariance(driven, steps=32, method="spectral")
    floquet = covariance(driven, steps=32, method="floquet")
    ref = spectral.output_variance.values
    # both exact periodic solutions (GMRES 1e-13; Magnus 1e-9 before extrapolation)
    assert np.max(np.abs(floquet.output_variance.values - ref)) < 1e-8 * np.max(ref)


@pytest.mark.parametrize("seed", [1, 4])
def test_harmonic_transfer_functions_equal_the_hill_route(seed):
    system = random_system(seed)
    nu = np.linspace(-2.0, 2.0, 9)
    hill = harmonic_transfer(system, nu, 30, method="hill")
    fast = harmonic_transfer(system, nu, 30)
    # compare the inner harmonics, where Hill's truncation at 30 is converged
    inner = slice(30 - 8, 30 + 9)
    assert np.max(np.abs(fast[:, inner] - hill[:, inner])) < 1e-10 * np.max(np.abs(hill))


def _duplicated(one: PeriodicSystem) -> PeriodicSystem:
    n = one.n_states
    a = np.zeros((one.a.shape[0], 2 * n, 2 * n), dtype=complex)
    a[:, :n, :n] = one.a
    a[:, n:, n:] = one.a
    return PeriodicSystem(a, np.concatenate([one.b, one.b], axis=1),
                          np.concatenate([one.c, one.c], axis=2))


@pytest.mark.parametrize("kind", ["complex pairs", "repeated"])
def test_hill_exponents_complex_pairs_and_repeated_multipliers(kind):
    # random_system(4) has a complex pair and two real negative multipliers (exponents
    # with imaginary part 1/2); duplicated, every multiplier is double
    system = random_system(4, n=4) if kind == "complex pairs" else _duplicated(
        random_system(4, n=3))
    floquet = np.log(floquet_multipliers(system)) / (2 * np.pi)
    key = np.lexsort((np.abs(floquet.imag), floquet.real))
    for N in (10, 20, 40, 80):
        hill = hill_exponents(system, N)
        assert hill.size == system.n_states
        order = np.lexsort((np.abs(hill.imag), hill.real))
        # exponents mod i: compare real parts and |imaginary part| (a real negative
        # multiplier's +-1/2 are one class); Hill converged to 1e-9 at N >= 10
        np.testing.assert_allclose(hill.real[order], floquet.real[key], atol=1e-9)
        np.testing.assert_allclose(np.abs(hill.imag[order]), np.abs(floquet.imag[key]),
                                   atol=1e-9)


@pytest.mark.parametrize("steps", [16, 128])
def test_step_maps_in_closed_form_equal_the_magnus_step_maps(steps):
    # Phi_k = Psi(t_k+1) exp(Lambda h) Psi(t_k)^-1 and Q_k from the harmonics of b~ b~^H
    # against the Magnus / Van Loan sub-steps (lyapunov.step_maps): both exact to their
    # tolerances (Magnus 1e-9 before Richardson, the modal series 1e-11); measured
    # 1e-11 to 1e-10 on these systems and the packaged blade
    from rotorrandom.periodic.discretization import discretize
    from rotorrandom.periodic.floquet_factor import floquet_step_maps
    from rotorrandom.periodic.lyapunov import step_maps

    system = random_system(4)
    phi, q = floquet_step_maps(system, steps)
    phi_ref, q_ref, _, _ = step_maps(system, steps)
    assert np.abs(phi - phi_ref).max() < 1e-9 * np.abs(phi_ref).max()
    assert np.abs(q - q_ref).max() < 1e-9 * np.abs(q_ref).max()
    disc = discretize(system, steps, method="auto")
    assert disc.method == "floquet"
    assert disc.substeps == 0
    assert discretize(system, steps).method == "magnus"


def test_step_maps_in_closed_form_on_the_packaged_blade():
    from rotorrandom.blade import forward_flight_system
    from rotorrandom.blade.forward_flight import _balanced
    from rotorrandom.cases.bending import load_blade_case
    from rotorrandom.periodic.floquet_factor import floquet_step_maps
    from rotorrandom.periodic.lyapunov import step_maps

    built = load_blade_case("articulated").build()
    model = built.blade.discretize(8)
    gust = built.gust_spectrum.to_azimuth(float(model.rotor_speed)).shaping_filter()
    system = _balanced(forward_flight_system(model, 0.3), model, None).series([gust])
    phi, q = floquet_step_maps(system, 64)
    phi_ref, q_ref, _, _ = step_maps(system, 64)
    # measured 4.5e-11 (Phi) and 7.5e-12 (Q) of the largest entry
    assert np.abs(phi - phi_ref).max() < 1e-9 * np.abs(phi_ref).max()
    assert np.abs(q - q_ref).max() < 1e-9 * np.abs(q_ref).max()


@pytest.mark.slow
def test_packaged_blade_floquet_psd_against_monte_carlo():
    """The 20-element blade's PSD (issue 27's system) against a Welch Monte Carlo.

    The blade with reverse flow at mu = 0.3, stress outputs and the gust filter (41
    states, 60 outputs), driven by unit white noise; ``simulate`` (exact
    discretisation, independent of the factorisation) of 128 records of 64 rev at
    256 steps per rev (aliasing from above 128/rev is negligible; at 64 steps per
    rev the outer moments' aliased content gave |z| up to 11), Welch segments of
    16 rev. Measured: max |z| 3.3 over 193 bins 0-12/rev and 58 outputs, mean z
    0.05-0.29.
    """
    from rotorrandom.blade.forward_flight import forward_flight_system
    from rotorrandom.simulation.ensemble import simulate
    from rotorrandom.studies.bending import read_blade_case
    from rotorrandom.studies.forward_flight import _with_stress

    built = read_blade_case("articulated").build()
    model = built.blade.discretize(20)
    blade = forward_flight_system(model, 0.3, modes=model.elements, input="gust",
                                  reverse_flow=True, theory="strip")
    gust = built.gust_spectrum.to_azimuth(float(model.rotor_speed))
    system = _with_stress(blade, model).series([gust.shaping_filter()])
    ds = simulate(system, revolutions=64, realizations=128, rng=11, steps_per_rev=256,
                  segment_revolutions=16)
    omega = ds.omega.values
    band = (omega >= 0.0) & (omega <= 12.0)
    exact = harmonic_psd(system, white(1), omega[band], diagonal=True)
    assert exact.attrs["route"] == "floquet"
    se = ds.psd_standard_error.values[band]
    live = np.all(se > 0, axis=0)  # the hinged root's moment and stress are zero
    assert live.sum() == 58
    z = (ds.psd.values[band][:, live] - exact.values[:, live]) / se[:, live]
    # 193 x 58 correlated bins: |z| < 5 (family-wise < 1 % even if all were independent)
    assert np.max(np.abs(z)) < 5.0
    # the mean over the band per output: 2 bins per independent value (Hann) and 3
    # cyclic copies in 0-12/rev as in test_simulate's check; 4 sigma of their mean
    independent = band.sum() / 2 / 3
    assert np.max(np.abs(z.mean(axis=0))) < 4.0 / np.sqrt(independent)


def test_shift_invert_stability_from_a_small_truncation_equals_the_dense_hill_matrix():
    # 20 states, K = 15 with harmonics decaying like 0.3^|k| (as the blade's do):
    # (2 max(K, 8) + 1) n = 620 > 600, so the shift-invert route from N = 8, its
    # convergence shown against N = 6. Independent reference: every eigenvalue of the
    # dense Hill matrix at N = 16, the one nearest the monodromy's dominant exponent
    # (on any branch: the rate is its real part); both exact to the eigensolvers'
    # rounding and the truncation's exponential convergence (1e-9 per rev measured
    # 1e-12, inside AGREEMENT_TOL = 1e-5)
    from rotorrandom.periodic import floquet
    from rotorrandom.periodic.hill import hill_matrix
    from rotorrandom.threads import one_blas_thread

    K = 15
    rough = random_system(7, n=20, m=1, p=1, K=K)
    decay = 0.3 ** np.abs(np.arange(-K, K + 1))
    a = rough.a * decay[:, None, None]
    system = PeriodicSystem(a, rough.b, rough.c)
    floquet._HILL_SHARED.clear()
    verdict = stability(system)
    assert verdict.hill_route == "shift-invert"
    assert verdict.hill_harmonics == floquet._SHIFT_INVERT_HARMONICS
    dominant = np.log(complex(verdict.multiplier)) / (2 * np.pi)
    with one_blas_thread():  # a 660 x 660 eig: threads only wait for each other
        values = np.linalg.eigvals(hill_matrix(system, 16))
    shifted = values[:, None] - (dominant + 1j * np.arange(-16, 17))[None, :]
    nearest = values[np.unravel_index(np.argmin(np.abs(shifted)), shifted.shape)[0]]
    assert abs(verdict.hill_rate - nearest.real) < 1e-9
    assert abs(verdict.monodromy_rate - verdict.hill_rate) < floquet.AGREEMENT_TOL
