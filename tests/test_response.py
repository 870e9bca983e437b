"""Random flap-bending response: every method against closed forms, each other, Lyapunov, MC."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rotorrandom import Blade, GustLoads, bending_response, bending_rms
from rotorrandom.errors import InputError
from rotorrandom.loads import TabulatedLoads
from rotorrandom.response.grid import GRID_RTOL
from rotorrandom.spectra import Dryden, FilterSpectrum, FirstOrder, ShapingFilter, VonKarman

EXACT = ["admittance", "real-modes", "complex-modes"]
ALL = [*EXACT, "real-modes-uncoupled"]


@dataclass
class Model:
    """A bare m, c, k system following the ElementModel contract (no blade)."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray

    @property
    def positions(self) -> np.ndarray:
        return np.arange(1.0, self.mass.shape[0] + 1)


class WhiteLoads:
    """A frequency-independent force cross-spectral matrix (white noise), two-sided."""

    frequency_unit = "rad/s"

    def __init__(self, matrix: np.ndarray) -> None:
        self.matrix = np.asarray(matrix, dtype=complex)

    def cross_spectral_matrix(self, omega: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.matrix, (np.size(omega), *self.matrix.shape)).copy()


def random_system(rng: np.random.Generator, m: int, proportional: bool = False) -> Model:
    a = rng.normal(size=(m, m))
    mass = a @ a.T + m * np.eye(m)
    b = rng.normal(size=(m, m))
    stiffness = 20 * (b @ b.T + m * np.eye(m))
    if proportional:
        damping = 0.05 * mass + 0.002 * stiffness  # eq. 4.3.13
    else:
        c = rng.normal(size=(m, 2))
        damping = c @ c.T + 0.05 * np.eye(m)
    return Model(mass, damping, stiffness)


def random_psd(rng: np.random.Generator, m: int, rank: int) -> np.ndarray:
    x = rng.normal(size=(m, rank)) + 1j * rng.normal(size=(m, rank))
    return x @ x.conj().T


@pytest.fixture(scope="module", params=["hinged", "cantilever"])
def blade_model(request):
    blade = Blade.uniform(
        5.0,
        8.0,
        2e4,
        rotor_speed=30.0,
        root=request.param,
        hub_radius=0.3,
        chord=0.35,
        section_modulus=2e-5,
    )
    return blade.discretize(10)


GUST = FirstOrder(6.0, intensity=0.5, frequency_unit="rad/s")


# --------------------------------------------------------------- closed forms
@pytest.mark.parametrize("method", ALL)
def test_single_degree_of_freedom_white_noise(method):
    """sigma^2 = pi S0 / (k c) and nu_0 = sqrt(k/m) / (2 pi) for two-sided S0 in omega.

    (Crandall & Mark, *Random Vibration in Mechanical Systems*, 1963, eq. 2.46; every
    method is exact for one degree of freedom.) Tolerance: the grid's design accuracy.
    """
    mass, damping, stiffness, s0 = 2.0, 0.3, 4.0, 0.7
    model = Model(np.array([[mass]]), np.array([[damping]]), np.array([[stiffness]]))
    out = bending_response(model, WhiteLoads([[s0]]), method=method, spectra=False)
    assert out.mean_square_deflection.item() == pytest.approx(
        np.pi * s0 / (stiffness * damping), rel=10 * GRID_RTOL
    )
    assert out.zero_crossing_rate_deflection.item() == pytest.approx(
        np.sqrt(stiffness / mass) / (2 * np.pi), rel=10 * GRID_RTOL
    )


def test_crossing_rates_in_azimuth_time_are_per_radian():
    """With frequencies per rev (Omega = 1) nu_0 = sqrt(k/m)/(2 pi) is per radian of
    azimuth, the unit rotorrandom.spectra and rotorrandom.simulation use."""
    loads = WhiteLoads([[0.7]])
    loads.frequency_unit = "per rev"
    model = Model(np.array([[2.0]]), np.array([[0.3]]), np.array([[4.0]]))
    out = bending_response(model, loads, spectra=False)
    assert out.zero_crossing_rate_deflection.attrs["units"] == "rad-1"  # per rad of azimuth
    assert out.zero_crossing_rate_deflection.item() == pytest.approx(
        np.sqrt(2.0) / (2 * np.pi), rel=10 * GRID_RTOL
    )


def test_sdof_spectrum_is_the_squared_frequency_response():
    model = Model(np.array([[2.0]]), np.array([[0.3]]), np.array([[4.0]]))
    omega = np.array([0.0, 0.5, np.sqrt(2.0), 7.0])
    out = bending_response(model, WhiteLoads([[0.7]]), omega=omega)
    expected = 0.7 / np.abs(4.0 - 2.0 * omega**2 + 0.3j * omega) ** 2  # eq. 2.2.5
    np.testing.assert_allclose(out.deflection_psd[:, 0], expected, rtol=1e-13)


# ------------------------------------------------------ methods against each other
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_exact_methods_agree_on_random_systems(seed):
    rng = np.random.default_rng(seed)
    model = random_system(rng, 6)
    loads = WhiteLoads(random_psd(rng, 6, 3))
    omega = np.linspace(0, 12, 41)
    results = {m: bending_response(model, loads, omega=omega, method=m, csd=True) for m in EXACT}
    ref = results["admittance"]
    scale = np.abs(ref.deflection_csd).max().item()
    for method in EXACT[1:]:
        out = results[method]
        # round-off of eigen-decompositions only; the requirement is 1e-8
        assert np.abs(out.deflection_csd - ref.deflection_csd).max().item() < 1e-8 * scale
        np.testing.assert_allclose(
            out.mean_square_deflection, ref.mean_square_deflection, rtol=1e-8
        )
        np.testing.assert_allclose(
            out.deflection_covariance,
            ref.deflection_covariance,
            rtol=1e-8,
            atol=1e-10 * ref.mean_square_deflection.max().item(),
        )


def test_exact_methods_agree_on_the_blade(blade_model):
    loads = GustLoads(blade_model, GUST, "exponential", scale_length=2.0)
    omega = np.array([5.0, 31.0, 90.0, 400.0])
    results = {
        m: bending_response(blade_model, loads, omega=omega, method=m, csd=True) for m in EXACT
    }
    ref = results["admittance"]
    for method in EXACT[1:]:
        out = results[method]
        for name in ("deflection_csd", "moment_csd", "stress_csd"):
            scale = np.abs(ref[name]).max().item()
            assert np.abs(out[name] - ref[name]).max().item() < 1e-8 * scale, (method, name)
        for name in ("rms_deflection", "rms_moment", "rms_stress"):
            np.testing.assert_allclose(out[name], ref[name], rtol=1e-8, err_msg=method)


def test_uncoupled_modes_exact_for_proportional_damping():
    rng = np.random.default_rng(5)
    model = random_system(rng, 5, proportional=True)
    loads = WhiteLoads(random_psd(rng, 5, 2))
    omega = np.linspace(0, 20, 31)
    exact = bending_response(model, loads, omega=omega, csd=True)
    approx = bending_response(model, loads, omega=omega, method="real-modes-uncoupled", csd=True)
    # eq. 4.3.13: A^T c A is diagonal, so neglecting it changes nothing (round-off)
    scale = np.abs(exact.deflection_csd).max().item()
    assert np.abs(approx.deflection_csd - exact.deflection_csd).max().item() < 1e-10 * scale
    np.testing.assert_allclose(
        approx.mean_square_deflection, exact.mean_square_deflection, rtol=1e-10
    )


def test_uncoupled_modes_not_exact_for_the_blade(blade_model):
    """Aerodynamic damping diag(c_n) is not proportional: cross damping matters."""
    loads = GustLoads(blade_model, GUST, "full")
    exact = bending_response(blade_model, loads, spectra=False)
    approx = bending_response(blade_model, loads, method="real-modes-uncoupled", spectra=False)
    error = np.abs(approx.rms_deflection / exact.rms_deflection - 1).max().item()
    # measured ~1.6e-3 (hinged) and larger for the cantilever: far above the 1e-9
    # quadrature accuracy, so the difference is the approximation itself
    assert error > 1e-4


def test_mode_truncation_converges(blade_model):
    loads = GustLoads(blade_model, GUST, "full")
    exact = bending_response(blade_model, loads, spectra=False)
    errors = []
    for n in (1, 3, 10):
        out = bending_response(blade_model, loads, method="real-modes", modes=n, spectra=False)
        errors.append(np.abs(out.rms_moment / exact.rms_moment - 1).max().item())
    assert errors[0] > errors[1] > 0
    # all 10 modes: exact; both by the Lyapunov equation in the same real modes, so only
    # round-off remains
    assert errors[2] < 1e-10
    full_complex = bending_response(
        blade_model, loads, method="complex-modes", modes=10, spectra=False
    )
    # measured 3e-13 and 1e-12; the 1e-8 is the requirement on exact methods
    # (test_exact_methods_agree_on_random_systems)
    np.testing.assert_allclose(full_complex.rms_moment, exact.rms_moment, rtol=1e-8)


# ------------------------------------------------------------- invariants
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    m=st.integers(1, 4),
    rank=st.integers(1, 4),
    seed=st.integers(0, 2**32 - 1),
    method=st.sampled_from(ALL),
)
def test_output_matrices_hermitian_psd(m, rank, seed, method):
    rng = np.random.default_rng(seed)
    model = random_system(rng, m)
    loads = WhiteLoads(random_psd(rng, m, rank))
    omega = np.geomspace(1e-2, 1e2, 16)
    out = bending_response(model, loads, omega=omega, method=method, csd=True)
    S = out.deflection_csd.values
    scale = np.abs(S).max()
    assert np.abs(S - np.conj(np.swapaxes(S, 1, 2))).max() <= 1e-12 * scale
    eig = np.linalg.eigvalsh(S)
    assert eig.min() >= -1e-10 * scale  # PSD to round-off of the O(1e-16) sandwich
    cov = out.deflection_covariance.values
    assert np.linalg.eigvalsh(cov).min() >= -1e-10 * np.abs(cov).max()


# ------------------------------------------------------- Lyapunov route
def second_order_filter() -> ShapingFilter:
    """A 2-state gust filter (resonant, with a zero), to test more than one state."""
    return ShapingFilter(
        [[0.0, 1.0], [-64.0, -4.0]], [[0.0], [1.0]], [[30.0, 2.0]], [[0.0]], "rad/s"
    )


@pytest.mark.parametrize(
    ("spectrum", "correlation"),
    [
        (GUST, "full"),
        (GUST, "exponential"),
        (Dryden(1.5, 20.0, 5.0), "von-karman"),
        (FilterSpectrum(second_order_filter()), "exponential"),
    ],
)
def test_lyapunov_agrees_with_integrated_spectra(blade_model, spectrum, correlation):
    scale = None if correlation == "full" else 1.5
    loads = GustLoads(blade_model, spectrum, correlation, scale_length=scale)
    exact = bending_rms(blade_model, loads)
    integrated = bending_response(blade_model, loads, spectra=False, mean_square="quadrature")
    assert integrated.attrs["route"] == "quadrature"
    # quadrature designed for GRID_RTOL = 1e-9; Lyapunov is exact to round-off
    for name in (
        "rms_deflection",
        "rms_moment",
        "rms_stress",
        "zero_crossing_rate_deflection",
        "zero_crossing_rate_moment",
    ):
        a, b = integrated[name].values, exact[name].values
        keep = b > 0  # the hinge moment of a hinged blade is zero
        np.testing.assert_allclose(a[keep], b[keep], rtol=10 * GRID_RTOL, err_msg=name)
    assert exact.attrs["method"] == "periodic-lyapunov"


def test_lyapunov_refuses_loads_without_a_finite_filter(blade_model):
    vk = GustLoads(blade_model, VonKarman(1.5, 20.0, 5.0), "full")
    with pytest.raises(InputError, match="no finite rational shaping filter"):
        bending_rms(blade_model, vk)
    coherent = GustLoads(blade_model, GUST, "von-karman", scale_length=2.0, convection_speed=8.0)
    with pytest.raises(InputError, match="bending_response"):
        bending_rms(blade_model, coherent)
    m = blade_model.elements
    table = TabulatedLoads([0.0, 100.0], np.stack([np.eye(m), np.eye(m)]))
    with pytest.raises(InputError, match="no finite shaping filter"):
        bending_rms(blade_model, table)
    # the spectral route handles all three
    assert np.all(bending_response(blade_model, coherent, spectra=False).rms_deflection > 0)


# -------------------------------------------------------- result shape, errors
def test_result_dataset_shape_and_attrs(blade_model):
    loads = GustLoads(blade_model, GUST, "full")
    omega = np.linspace(0, 100, 11)
    out = bending_response(blade_model, loads, omega=omega, csd=True)
    m = blade_model.elements
    assert out.deflection_csd.dims == ("omega", "station", "station2")
    assert out.deflection_csd.shape == (11, m, m)
    assert out.moment_csd.dims == ("omega", "joint", "joint2")
    assert out.rms_deflection.dims == ("station",)
    assert out.rms_moment.dims == ("joint",)
    np.testing.assert_allclose(out.station, blade_model.positions)
    np.testing.assert_allclose(out.joint, blade_model.joint_positions)
    assert out.deflection_csd.attrs["sides"] == "two"
    assert out.deflection_csd.attrs["frequency_unit"] == "rad/s"
    assert out.level_crossing_rate_moment.dims == ("level", "joint")
    # the mean squares never depend on the output frequencies
    rms_only = bending_response(blade_model, loads, spectra=False)
    assert "deflection_csd" not in rms_only
    np.testing.assert_allclose(rms_only.rms_moment, out.rms_moment, rtol=1e-14)
    # stress = moment / section modulus (eq. 4.4.20 with a uniform section)
    keep = out.rms_moment > 0
    np.testing.assert_allclose(out.rms_stress[keep], out.rms_moment[keep] / 2e-5, rtol=1e-12)


def test_bad_arguments_are_named(blade_model):
    loads = GustLoads(blade_model, GUST, "full")
    with pytest.raises(InputError, match=r"method = 'direct'.*admittance"):
        bending_response(blade_model, loads, method="direct")
    with pytest.raises(InputError, match=r"modes = 3.*modal methods"):
        bending_response(blade_model, loads, modes=3)
    with pytest.raises(InputError, match="modes = 11: allowed is at most 10"):
        bending_response(blade_model, loads, method="real-modes", modes=11)
    with pytest.raises(InputError, match=r"omega \(shape \(2,\)\): must be .* >= 0"):
        bending_response(blade_model, loads, omega=[-1.0, 2.0])
    with pytest.raises(InputError, match="levels = 'high'"):
        bending_response(blade_model, loads, levels="high")
    with pytest.raises(InputError, match="levels"):
        bending_rms(blade_model, loads, levels=(1.0, np.nan))
    rng = np.random.default_rng(0)
    bad = WhiteLoads(np.array([[1.0, 2.0], [2.0, 1.0]]))  # indefinite
    with pytest.raises(InputError, match="not positive semidefinite at frequency index 0"):
        bending_response(random_system(rng, 2), bad)


# ------------------------------------------------------------- Monte Carlo
def test_monte_carlo_rms_deflection():
    """Time-domain ensemble of the same blade + gust filter (rotorrandom.simulation).

    Hinged 4-element blade, gust uniform over the span. The blade-plus-filter state
    space (balanced modal coordinates) is taken to azimuth time, psi = Omega t:
    ``A / Omega`` and ``B / sqrt(Omega)`` (unit white noise in t has intensity Omega in
    psi). The simulator's standard error comes from the spread between realisations;
    the check is at 4 standard errors (false alarm ~6e-5 per station).
    """
    from rotorrandom.periodic import PeriodicSystem
    from rotorrandom.response.rms import augmented_system
    from rotorrandom.simulation import simulate

    blade = Blade.uniform(
        5.0, 8.0, 2e4, rotor_speed=30.0, root="hinged", hub_radius=0.3, chord=0.35
    )
    model = blade.discretize(4)
    loads = GustLoads(model, FirstOrder(15.0, intensity=0.5, frequency_unit="rad/s"), "full")
    A, B, to_y, _ = augmented_system(model, loads)
    m = model.elements
    C = np.zeros((2 * m - 1, A.shape[0]))
    C[:m, :m] = to_y  # deflections
    C[m:, :m] = model.moment_matrix[1:] @ to_y  # joint moments (the hinge row is zero)
    omega_rotor = model.rotor_speed
    system = PeriodicSystem.constant(A / omega_rotor, B / np.sqrt(omega_rotor), C)
    mc = simulate(
        system,
        revolutions=200,
        realizations=64,
        steps_per_rev=8,
        rng=20261213,
        segment_revolutions=8,
    )
    rms = bending_rms(model, loads)
    exact = np.concatenate([rms.mean_square_deflection.values, rms.mean_square_moment.values[1:]])
    estimate = mc.variance.values
    error = mc.variance_standard_error.values
    assert np.all(error < 0.1 * exact)  # the ensemble is long enough to mean something
    assert np.all(np.abs(estimate - exact) < 4 * error), (estimate / exact - 1, error / exact)


def test_low_rank_force_factor_path_equals_general_sandwich(blade_model):
    """The admittance shortcut for S^f = s G G^T against the general H* S^f H^T."""
    from rotorrandom.response.admittance import Admittance

    loads = GustLoads(blade_model, GUST, "full")
    omega = np.array([0.0, 20.0, 31.0, 300.0])
    solver = Admittance(blade_model)
    outputs = [np.eye(blade_model.elements), blade_model.moment_matrix]
    general = solver.output_csd(loads.cross_spectral_matrix(omega), omega, outputs)
    factored = solver.output_csd_factored(
        loads.force_factor(), loads.gust_psd(omega), omega, outputs
    )
    for a, b in zip(general, factored, strict=True):
        assert np.abs(a - b).max() < 1e-12 * np.abs(a).max()  # same algebra, round-off


@pytest.mark.parametrize("zeta", [1e-4, 1e-2, 0.3, 0.9])
def test_grid_integrates_resonances_and_tail(zeta):
    """Two-sided integral of |H|^2 for a single mode: pi / (2 zeta omega0^3)
    (Crandall & Mark 1963), from a lightly damped peak to an overdamped one, with a
    second far mode so that the geometric background and the mapped tail matter."""
    from rotorrandom.response.grid import frequency_grid

    w0 = 3.0
    omega, weights = frequency_grid(np.array([w0, 400.0]), np.array([zeta, 0.01]))
    h2 = 1.0 / ((w0**2 - omega**2) ** 2 + (2 * zeta * w0 * omega) ** 2)
    assert np.sum(weights * h2) == pytest.approx(np.pi / (2 * zeta * w0**3), rel=GRID_RTOL)


def test_tabulated_loads_route(blade_model):
    """A table sampled from the uniform-gust S^f: the only error is the linear
    interpolation between table points (geometric ratio 1.01: relative PSD error
    ~ (0.01)^2 / 8 * |d^2 ln S / d ln w^2| ~ 1e-4), and the table's end at 1e4 b."""
    loads = GustLoads(blade_model, GUST, "full")
    omega = np.concatenate([[0.0], np.geomspace(1e-3, 6e4, 1800)])
    table = TabulatedLoads(omega, loads.cross_spectral_matrix(omega))
    exact = bending_rms(blade_model, loads)
    out = bending_response(blade_model, table, spectra=False)
    np.testing.assert_allclose(out.rms_deflection, exact.rms_deflection, rtol=1e-4)
    keep = exact.rms_moment > 0
    np.testing.assert_allclose(out.rms_moment[keep], exact.rms_moment[keep], rtol=1e-4)


def test_undamped_blade_has_no_stationary_response():
    from rotorrandom.errors import UnstableSystemError

    model = Blade.uniform(5.0, 8.0, 2e4, rotor_speed=30.0).discretize(4)  # no chord
    table = TabulatedLoads([0.0, 100.0], np.stack([np.eye(4), np.eye(4)]))
    with pytest.raises(UnstableSystemError, match="not asymptotically stable"):
        bending_response(model, table)


# ------------------------------------------- mean-square routes and spectra asked for
@pytest.mark.parametrize(("method", "modes"), [(m, None) for m in ALL] + [("real-modes", 3)])
def test_covariance_and_quadrature_routes_agree(blade_model, method, modes):
    """The exact Lyapunov covariance (default with a gust filter) against the quadrature of
    the same method's spectra (``mean_square="quadrature"``), 10-element blade, Dryden
    gust with exponential coherence: RMS values to 1e-8 (the grid is designed for
    GRID_RTOL = 1e-9), zero-crossing rates to 1e-8 (ratios of two such integrals)."""
    loads = GustLoads(blade_model, Dryden(1.5, 20.0, 5.0), "exponential", scale_length=1.5)
    exact = bending_response(blade_model, loads, method=method, modes=modes, spectra=False)
    quad = bending_response(
        blade_model, loads, method=method, modes=modes, spectra=False, mean_square="quadrature"
    )
    assert exact.attrs["route"] == "periodic-lyapunov"
    assert quad.attrs["route"] == "quadrature"
    for key in ("deflection", "moment", "stress"):
        a, b = quad[f"rms_{key}"].values, exact[f"rms_{key}"].values
        keep = b > 0  # the hinge moment of a hinged blade is zero
        np.testing.assert_allclose(a[keep], b[keep], rtol=1e-8, err_msg=key)
        a, b = quad[f"zero_crossing_rate_{key}"].values, exact[f"zero_crossing_rate_{key}"].values
        np.testing.assert_allclose(a[keep], b[keep], rtol=1e-8, err_msg=key)
    if "modal_covariance" in exact:
        scale = np.abs(exact.modal_covariance).max().item()
        assert np.abs(quad.modal_covariance - exact.modal_covariance).max() < 1e-8 * scale


def test_covariance_route_of_the_exact_methods_is_bending_rms(blade_model):
    loads = GustLoads(blade_model, GUST, "full")
    exact = bending_rms(blade_model, loads)
    for method in EXACT:
        out = bending_response(blade_model, loads, method=method, spectra=False)
        for key in ("deflection", "moment", "stress"):
            np.testing.assert_allclose(out[f"rms_{key}"], exact[f"rms_{key}"], rtol=1e-12)


def test_route_attrs_and_refusals(blade_model):
    loads = GustLoads(blade_model, GUST, "full")
    out = bending_response(blade_model, loads, spectra=False)
    assert out.attrs["route"] == "periodic-lyapunov"
    assert out.attrs["states"] == 2 * blade_model.elements + 1  # blade + first-order filter
    assert "quadrature_points" not in out.attrs
    truncated = bending_response(blade_model, loads, method="complex-modes", modes=3,
                                 spectra=False)
    assert truncated.attrs["route"] == "quadrature"  # no real-mode realization
    assert truncated.attrs["quadrature_points"] > 0
    white = WhiteLoads(np.eye(blade_model.elements))
    assert bending_response(blade_model, white, spectra=False).attrs["route"] == "quadrature"
    coherent = GustLoads(blade_model, GUST, "von-karman", scale_length=2.0, convection_speed=8.0)
    assert bending_response(blade_model, coherent, spectra=False).attrs["route"] == "quadrature"
    with pytest.raises(InputError, match="no rational input factor"):
        bending_response(blade_model, white, spectra=False, mean_square="periodic-lyapunov")
    with pytest.raises(InputError, match="has no real-mode realization"):
        bending_response(blade_model, loads, method="complex-modes", modes=3,
                         mean_square="periodic-lyapunov")
    with pytest.raises(InputError, match=r"mean_square = 'lyapunov'.*quadrature"):
        bending_response(blade_model, loads, mean_square="lyapunov")


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize("kind", ["rank-1 factor", "exponential", "general"])
def test_psds_are_the_diagonals_of_the_cross_spectral_matrices(blade_model, method, kind):
    m = blade_model.elements
    if kind == "general":
        loads = WhiteLoads(random_psd(np.random.default_rng(3), m, 4))
    else:
        correlation = "full" if kind == "rank-1 factor" else "exponential"
        loads = GustLoads(blade_model, GUST, correlation, scale_length=None if
                          correlation == "full" else 0.3)
    omega = np.array([0.0, 5.0, 31.0, 90.0, 400.0])
    psd_only = bending_response(blade_model, loads, omega=omega, method=method)
    assert not any(str(v).endswith("_csd") for v in psd_only.data_vars)
    full = bending_response(blade_model, loads, omega=omega, method=method, csd=True)
    for key, dim in (("deflection", "station"), ("moment", "joint"), ("stress", "joint")):
        S = full[f"{key}_csd"]
        assert S.dims == ("omega", dim, f"{dim}2")
        diagonal = np.real(np.diagonal(S.values, axis1=1, axis2=2))
        scale = np.abs(diagonal).max()
        np.testing.assert_allclose(full[f"{key}_psd"], diagonal, rtol=1e-12, atol=1e-14 * scale)
        np.testing.assert_allclose(psd_only[f"{key}_psd"], full[f"{key}_psd"], rtol=1e-14)


def test_csd_stations_give_the_sub_matrix(blade_model):
    loads = GustLoads(blade_model, GUST, "exponential", scale_length=2.0)
    omega = np.linspace(0.0, 300.0, 7)
    full = bending_response(blade_model, loads, omega=omega, csd=True)
    radii = [float(blade_model.positions[0]) + 0.01, float(blade_model.positions[-1]), 3.0, 3.0]
    sub = bending_response(blade_model, loads, omega=omega, csd_stations=radii)
    stations = np.unique([np.argmin(np.abs(blade_model.positions - r)) for r in radii])
    joints = np.unique([np.argmin(np.abs(blade_model.joint_positions - r)) for r in radii])
    assert sub.deflection_csd.dims == ("omega", "csd_station", "csd_station2")
    assert sub.moment_csd.dims == ("omega", "csd_joint", "csd_joint2")
    np.testing.assert_array_equal(sub.csd_station, blade_model.positions[stations])
    np.testing.assert_array_equal(sub.csd_joint, blade_model.joint_positions[joints])
    for key, rows in (("deflection", stations), ("moment", joints), ("stress", joints)):
        expected = full[f"{key}_csd"].values[:, rows][:, :, rows]
        scale = np.abs(expected).max()
        assert np.abs(sub[f"{key}_csd"].values - expected).max() <= 1e-13 * scale, key
    with pytest.raises(InputError, match="give one"):
        bending_response(blade_model, loads, omega=omega, csd=True, csd_stations=[1.0])
    with pytest.raises(InputError, match="spectra = False"):
        bending_response(blade_model, loads, spectra=False, csd=True)
    with pytest.raises(InputError, match=r"csd_stations\[0\]"):
        bending_response(blade_model, loads, omega=omega, csd_stations=[-1.0])


@pytest.mark.parametrize("root", ["hinged", "cantilever"])
def test_schur_route_of_the_low_rank_admittance_equals_the_lu_of_z(root):
    """At 24 elements a rank-1 force factor takes the Schur route (Laub 1981, see
    rotorrandom.response.admittance); against the batched LU of Z(omega) and the
    complex modes (each exact for the model; round-off ~ eps cond(k))."""
    from rotorrandom.response.admittance import SCHUR_RANK_RATIO, Admittance

    model = Blade.uniform(
        5.0, 8.0, 2e4, rotor_speed=30.0, root=root, hub_radius=0.3, chord=0.35,
        section_modulus=2e-5,
    ).discretize(24)
    assert SCHUR_RANK_RATIO <= 24
    loads = GustLoads(model, GUST, "full")
    solver = Admittance(model)
    assert solver.schur_form is not None
    omega = np.array([0.0, 20.0, 31.0, 95.0, 300.0, 3000.0])
    outputs = [np.eye(24), model.moment_matrix]
    general = solver.output_csd(loads.cross_spectral_matrix(omega), omega, outputs)
    factored = solver.output_csd_factored(loads.force_factor(), loads.gust_psd(omega), omega,
                                          outputs)
    # measured 1.3e-9 (hinged) and 3e-10 (cantilever); 1e-8 is the requirement on
    # exact methods (test_exact_methods_agree_on_random_systems)
    for a, b in zip(general, factored, strict=True):
        assert np.abs(a - b).max() < 1e-8 * np.abs(a).max()
    psd = bending_response(model, loads, omega=omega).moment_psd
    modal = bending_response(model, loads, omega=omega, method="complex-modes").moment_psd
    assert np.abs(psd - modal).max() < 1e-8 * np.abs(modal).max()  # measured 6e-10
