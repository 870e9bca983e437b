"""Ensemble simulator against the exact periodic methods, Rice crossings, determinism.

Every Monte Carlo check compares with an independent exact result (periodic
Lyapunov covariance, harmonic-transfer PSD, Rice's formula) within a tolerance
stated from the sampling standard error, which the simulator estimates from the
spread of its independent realisations (mean of R i.i.d. values: normal, so a
4-sigma bound fails by chance with probability 6e-5).
"""

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import rotorrandom
from rotorrandom.errors import InputError, RotorRandomWarning, UnstableSystemError
from rotorrandom.flapping import FlappingEquation, flapping_crossing_rate
from rotorrandom.flapping.figure2 import stability_boundary
from rotorrandom.periodic import PeriodicSystem, covariance, harmonic_psd
from rotorrandom.simulation import simulate
from rotorrandom.spectra import FilterSpectrum, FirstOrder, ShapingFilter, crossing_rate

LOCK_NUMBER = 4.0
INPUT = FirstOrder(bandwidth=0.5)
BOUNDARY = stability_boundary(LOCK_NUMBER, tol=1e-4)  # 0.9 and 1.05 of it are used


def flapping(advance_ratio):
    if advance_ratio <= 0.3:
        return FlappingEquation.from_rotor(LOCK_NUMBER, advance_ratio).to_periodic_system()
    # deliberately beyond the report's linear range, to approach the stability boundary
    with pytest.warns(RotorRandomWarning, match="advance_ratio"):
        return FlappingEquation.from_rotor(LOCK_NUMBER, advance_ratio).to_periodic_system()


@pytest.fixture(scope="module", params=[0.0, 0.3, 0.9], ids=["mu=0", "mu=0.3", "mu=0.9*boundary"])
def ensemble(request):
    mu = request.param if request.param < 0.5 else request.param * BOUNDARY
    system = flapping(mu)
    # closer to the boundary the damping is smaller: longer records for the same error
    revolutions = 192 if mu < 0.5 else 384
    ds = simulate(system, [INPUT], revolutions=revolutions, realizations=256, rng=7,
                  segment_revolutions=32)
    return mu, system, ds


def test_variance_matches_periodic_lyapunov(ensemble):
    mu, system, ds = ensemble
    exact = covariance(system.series([INPUT.shaping_filter()]), azimuth=ds.azimuth.values)
    z = (ds.variance - exact.mean_output_variance.values) / ds.variance_standard_error
    assert abs(float(z.squeeze())) < 4.0
    # variance by azimuth, 64 correlated bins: |z| < 4.5 (Bonferroni 64 x 7e-6)
    by_azimuth = exact.output_variance.values.real
    z_az = (ds.variance_by_azimuth.values - by_azimuth) / ds.variance_by_azimuth_standard_error
    assert np.max(np.abs(z_az)) < 4.5
    # the discrete Lyapunov P_k of the exact discretisation is the continuous P(t_k):
    # both exact, they differ by the solvers' tolerances only
    np.testing.assert_allclose(ds.exact_variance_by_azimuth.values, by_azimuth, rtol=1e-6)
    if mu > 0.2:  # the periodic terms make the variance vary over the revolution
        assert np.ptp(by_azimuth) > 20 * float(ds.variance_by_azimuth_standard_error.max())


def test_psd_matches_harmonic_transfer(ensemble):
    _, system, ds = ensemble
    omega = ds.omega.values
    band = (omega >= 0.0) & (omega <= 3.0)
    exact = np.asarray(harmonic_psd(system, INPUT, omega[band]).values).real.ravel()
    psd = ds.psd.values[band, 0]
    se = ds.psd_standard_error.values[band, 0]
    z = (psd - exact) / se
    # ~97 bins, correlated by the Hann window: max |z| < 4.5; Welch window bias at
    # resolution 1/32 per rev is < 0.3 % of S here, below 1/4 of the ~1.5 % error
    assert np.max(np.abs(z)) < 4.5
    # the mean of z: 2 bins per independent value (Hann), and the records are
    # cyclostationary, so bins 1/rev apart are correlated (spectral correlation at the
    # cyclic frequencies 1, 2 per rev): the band 0-3 per rev holds 3 such copies of
    # each value. 4 sigma of the mean of the independent ones. (Over seeds 7-9 the mean
    # spread by 0.3-0.4, not the 0.14 that independent bins would give.)
    independent = band.sum() / 2 / 3
    assert abs(z.mean()) < 4.0 / np.sqrt(independent)
    assert ds.psd.attrs["sides"] == "two"
    assert ds.attrs["frequency_unit"] == "per rev"


def test_crossing_rates_match_rice_cyclostationary():
    mu, levels = 0.3, np.array([0.0, 0.8, 1.6])
    system = flapping(mu)
    ds = simulate(system, [INPUT], revolutions=200, realizations=256, rng=3, levels=levels,
                  steps_per_rev=128)
    equation = FlappingEquation.from_rotor(LOCK_NUMBER, mu)
    rice = flapping_crossing_rate(equation, INPUT, levels)["mean_rate"].values
    rate = ds.crossing_rate.values[:, 0]
    se = ds.crossing_rate_standard_error.values[:, 0]
    # counting on a grid of h = 2 pi/128 misses double crossings within a step:
    # relative bias O(h^2) ~ 1e-3, allowed on top of 4 sigma
    assert np.all(np.abs(rate - rice) < 4 * se + 2e-3 * rice)


def test_crossing_rates_match_rice_stationary():
    # Hover (mu = 0) is a constant system: the output is stationary with a rational
    # spectrum, and spectra.crossing_rate (eq. 2.1.16 with the spectral moments) applies.
    system = flapping(0.0).series([INPUT.shaping_filter()])
    a, b, c, _ = (m[0] for m in system.matrices([0.0]))
    output_spectrum = FilterSpectrum(ShapingFilter(a, b, c, np.zeros((1, 1))))
    sigma = np.sqrt(output_spectrum.variance())
    levels = np.array([0.0, 1.0, 2.0]) * sigma
    ds = simulate(system, revolutions=200, realizations=256, rng=4, levels=levels,
                  steps_per_rev=128)
    rice = crossing_rate(output_spectrum, levels)
    rate = ds.crossing_rate.values[:, 0]
    se = ds.crossing_rate_standard_error.values[:, 0]
    assert np.all(np.abs(rate - rice) < 4 * se + 2e-3 * rice)
    # Extremes: for a high level u, up-crossings are nearly Poisson (Cramer &
    # Leadbetter 1967, ch. 12), so P(max over T < u) ~ exp(-nu_u T). Binomial error of
    # the fraction over 256 records, 4 sigma, plus 0.03 for the Poisson approximation.
    duration = 2 * np.pi * ds.attrs["revolutions"]
    for u in (3.0 * sigma, 3.5 * sigma):
        expected = np.exp(-crossing_rate(output_spectrum, u) * duration)
        for fraction in (np.mean(ds.maximum.values < u), np.mean(ds.minimum.values > -u)):
            assert abs(fraction - expected) < 4 * np.sqrt(expected * (1 - expected) / 256) + 0.03


def test_stationary_start_has_no_transient():
    # Records from t = 0: the first revolution already has the stationary variance.
    system = flapping(0.3)
    ds = simulate(system, [INPUT], revolutions=16, realizations=4000, rng=5,
                  store_records=True, segment_revolutions=16)
    first = ds.record.isel(time=slice(0, 64)).values[..., 0]  # (realization, azimuth)
    exact = ds.exact_variance_by_azimuth.values[:, 0]
    # mean square of 4000 Gaussian values: relative std sqrt(2/4000); 64 bins -> 4.5 sigma
    z = (np.mean(first**2, axis=0) / exact - 1) / np.sqrt(2 / 4000)
    assert np.max(np.abs(z)) < 4.5


def test_results_do_not_depend_on_time_blocks():
    system = flapping(0.3)
    kwargs = {"revolutions": 40, "realizations": 20, "rng": 9, "segment_revolutions": 8,
              "realization_block": 8}
    a = simulate(system, [INPUT], block_revolutions=40, **kwargs)
    b = simulate(system, [INPUT], block_revolutions=7, **kwargs)
    # same random numbers, same operations; only the batching of BLAS calls and
    # the order of the Welch sums differ: rounding level
    xr.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-14)
    # seed reproducibility (int seed == SeedSequence), different seed -> different numbers
    c = simulate(system, [INPUT], block_revolutions=40,
                 **{**kwargs, "rng": np.random.SeedSequence(9)})
    xr.testing.assert_identical(a, c)
    d = simulate(system, [INPUT], block_revolutions=40, **{**kwargs, "rng": 10})
    assert not np.allclose(a.variance, d.variance)


def test_same_numbers_on_a_local_cluster_with_two_workers():
    distributed = pytest.importorskip("distributed")
    system = flapping(0.3)
    kwargs = {"revolutions": 32, "realizations": 40, "rng": 21, "segment_revolutions": 8,
              "realization_block": 8}
    serial = simulate(system, [INPUT], **kwargs)
    with (
        distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                 dashboard_address=None, host="127.0.0.1") as cluster,
        distributed.Client(cluster) as client,
    ):
        parallel = simulate(system, [INPUT], client=client, **kwargs)
    xr.testing.assert_identical(serial, parallel)


def test_unstable_system_and_bad_arguments():
    with pytest.raises(UnstableSystemError, match="multiplier") as info:
        simulate(flapping(1.05 * BOUNDARY), [INPUT], revolutions=16, realizations=2)
    assert abs(info.value.multiplier) >= 1
    system = flapping(0.3)
    with pytest.raises(InputError, match="realizations = 0"):
        simulate(system, [INPUT], realizations=0)
    with pytest.raises(InputError, match="inputs: 2 given"):
        simulate(system, [INPUT, INPUT])
    with pytest.raises(InputError, match="segment_revolutions"):
        simulate(system, [INPUT], revolutions=8, segment_revolutions=16)
    with pytest.raises(InputError, match="rng"):
        simulate(system, [INPUT], rng=-1)
    with pytest.raises(InputError, match="levels"):
        simulate(system, [INPUT], levels=[0.0, np.nan])


@pytest.mark.parametrize(
    "statement",
    [
        "import rotorrandom; f = rotorrandom.simulate",
        "import rotorrandom.simulation.turbulence, rotorrandom; f = rotorrandom.simulate",
        "from rotorrandom.simulation import simulate as f",
    ],
)
def test_simulate_is_the_same_function_however_imported(statement):
    code = (
        f"{statement}\n"
        "import rotorrandom.simulation.ensemble as e\n"
        "assert f is e.simulate\n"
        "from rotorrandom.periodic import PeriodicSystem\n"
        "s = PeriodicSystem.constant([[-1.0]], [[1.0]], [[1.0]])\n"
        "ds = f(s, revolutions=16, realizations=4, rng=0)\n"
        "print(float(ds.variance[0]) > 0)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_first_order_system_against_closed_form():
    # x' = -x + w: stationary variance 1/2 (Lyapunov, closed form), PSD 1/(2 pi (1 + w^2))
    system = PeriodicSystem.constant([[-1.0]], [[1.0]], [[1.0]])
    ds = simulate(system, revolutions=128, realizations=128, rng=1, segment_revolutions=8,
                  progress=True)
    assert abs(float(ds.variance[0]) - 0.5) < 4 * float(ds.variance_standard_error[0])
    assert rotorrandom.simulate is not None
    band = (ds.omega >= 0) & (ds.omega <= 4)
    exact = 1 / (2 * np.pi * (1 + ds.omega[band] ** 2))
    z = (ds.psd[band, 0] - exact) / ds.psd_standard_error[band, 0]
    assert float(np.abs(z).max()) < 4.5


@pytest.mark.parametrize("steps", [63, 64])
def test_streaming_statistics_equal_whole_record_computations(steps):
    # Fed in uneven blocks, the accumulators give what scipy.signal.welch (two-sided)
    # and direct numpy counts give on the whole record: rounding level only.
    import scipy.signal

    from rotorrandom.simulation.statistics import (
        StatisticsConfig,
        StreamingStatistics,
        ensemble_dataset,
    )

    config = StatisticsConfig(steps, segment_revolutions=4, levels=(-0.5, 0.0, 1.0))
    y = np.random.default_rng(0).standard_normal((3, 2, steps * 21))
    stats = StreamingStatistics(config, 3, 2)
    for cut in np.split(np.arange(21), [5, 6, 13]):
        stats.update(y[..., cut[0] * steps : (cut[-1] + 1) * steps])
    ds = ensemble_dataset(stats, ["a", "b"])
    f, p = scipy.signal.welch(y, fs=config.sample_rate, nperseg=config.nperseg,
                              noverlap=config.nperseg // 2, detrend=False,
                              return_onesided=False, axis=-1)
    np.testing.assert_allclose(ds.omega, 2 * np.pi * np.fft.fftshift(f), rtol=1e-13)
    reference = np.fft.fftshift(p, axes=-1).mean(axis=0).T / (2 * np.pi)
    np.testing.assert_allclose(ds.psd, reference, rtol=1e-12)
    np.testing.assert_allclose(ds.variance, np.mean(y**2, axis=(0, 2)), rtol=1e-12)
    by_azimuth = np.mean(y.reshape(3, 2, 21, steps) ** 2, axis=(0, 2)).T
    np.testing.assert_allclose(ds.variance_by_azimuth, by_azimuth, rtol=1e-12)
    for i, level in enumerate(config.levels):
        count = np.sum((y[..., :-1] < level) & (y[..., 1:] >= level))
        assert int(ds.upcrossings[i].sum()) == count
    np.testing.assert_array_equal(ds.maximum, y.max(axis=-1))


def test_figures_of_an_ensemble():
    from matplotlib.figure import Figure

    from rotorrandom.plotting.simulation import ensemble_psd, ensemble_variance_by_azimuth

    system = flapping(0.3)
    ds = simulate(system, [INPUT], revolutions=32, realizations=16, rng=2, segment_revolutions=8)
    omega = ds.omega.values[ds.omega.values >= 0]
    fig = ensemble_psd(ds, harmonic_psd(system, INPUT, omega))
    assert isinstance(fig, Figure)
    assert len(fig.axes[0].lines) == 2  # simulation and exact
    fig = ensemble_variance_by_azimuth(ds)
    assert len(fig.axes[0].lines[0].get_xdata()) == ds.sizes["azimuth"]


def test_feed_through_and_marginal_stability_are_refused():
    # white noise passed straight to the output has infinite variance
    with pytest.raises(InputError, match="feed-through"):
        simulate(PeriodicSystem.constant([[-1.0]], [[1.0]], [[1.0]], [[1.0]]),
                 revolutions=16, realizations=4, rng=0)
    # within periodic's stability margin of 1: unstable for simulate as for is_stable
    with pytest.raises(UnstableSystemError):
        simulate(PeriodicSystem.constant([[-1e-12]], [[1.0]], [[1.0]]),
                 revolutions=16, realizations=4, rng=0)


@pytest.mark.parametrize("mu", [0.3, 0.9 * BOUNDARY], ids=["mu=0.3", "mu=0.9*boundary"])
def test_sampling_check_variance_is_the_periodic_covariance(mu):
    """The sampling check's continuous variance (its time average from one azimuth, the
    fine grid only when asked) equals the Floquet route of periodic.covariance, the one
    the check called before (issue 27): the mean to 1e-12 of the peak, the values at
    the azimuths to 1e-10 (C P C^T there against c~ Z c~^H: rounding of the stiff case
    near the stability boundary, 1e-11 measured)."""
    from rotorrandom.simulation.ensemble import _continuous_variance

    system = flapping(mu).series([INPUT])
    mean, by_azimuth = _continuous_variance(system, 256)
    reference = covariance(system, steps=256, method="floquet")
    want = np.asarray(reference["mean_output_variance"]).real
    np.testing.assert_allclose(mean, want, rtol=0, atol=1e-12 * np.abs(want).max())
    got = by_azimuth(64)
    want = np.asarray(reference["output_variance"]).real[::4]
    assert got.shape == want.shape == (64, system.n_outputs)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10 * np.abs(want).max())
