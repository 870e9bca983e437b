"""Deterministic plus cyclostationary stress: damage by every route (issue 24, item 1).

Against: the closed form of a sinusoid's damage (sigma = 0), issue 14's random-only
routes (s_d = 0: the crossing bound, the azimuth-resolved narrow band, rainflow of
the same records), Rice's integral by quadrature of the bivariate normal density,
Rychlik's inequality, and rainflow on Monte Carlo records of a sinusoid plus a
narrow-band Gaussian with their standard errors.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.stats

from rotorrandom.errors import InputError
from rotorrandom.fatigue import SNCurve
from rotorrandom.fatigue.combined import (
    PeriodicStress,
    crossing_bound_damage,
    crossing_intensity,
    deterministic_cycles,
    deterministic_damage,
    deterministic_random_damage,
    fu_cebon_damage,
    rainflow_damage_of_sum,
    upcrossing_rate_with_mean,
)
from rotorrandom.fatigue.cyclostationary import (
    azimuth_resolved_damage,
    azimuth_statistics,
    crossing_damage,
    upcrossing_rate,
)
from rotorrandom.fatigue.rainflow import rainflow_damage
from rotorrandom.fatigue.usage import scale_statistics
from rotorrandom.simulation import simulate

# the narrow-band oscillator of issue 14's tests (8/rev, zeta = 0.03, optional 1/rev
# modulation of the output), reused so that the two files check the same process
from test_fatigue_cyclostationary import _oscillator  # tests/ is on sys.path (pytest)

SN = SNCurve.basquin(C=1.0, k=4.0)


@pytest.fixture(scope="module")
def stationary():
    return azimuth_statistics(_oscillator(0.0), steps=16, method="magnus")


@pytest.fixture(scope="module")
def modulated():
    return azimuth_statistics(_oscillator(0.5), steps=64, method="magnus")


# --------------------------------------------------------------- the stress itself
def test_periodic_stress_from_samples_recovers_the_harmonics():
    s = PeriodicStress.from_harmonics([1.0, -2.0], [[1.3, 0.2], [0.0, 0.5]],
                                      [[0.5, 0.0], [0.8, -0.1], [0.0, 0.3]])
    psi = 2 * np.pi * np.arange(15) / 15
    again = PeriodicStress.from_samples(s.value(psi))
    K = again.harmonics
    assert np.allclose(again.coefficients[K - 3:K + 4], s.coefficients, atol=1e-14)
    assert np.allclose(again.value([0.3, 2.0]), s.value([0.3, 2.0]), atol=1e-13)
    # the rate against a central difference (h = 1e-5: truncation ~ h^2 |s'''| ~ 1e-9)
    h = 1e-5
    assert np.allclose(s.rate([0.7]), (s.value([0.7 + h]) - s.value([0.7 - h])) / (2 * h),
                       atol=1e-8)


def test_extrema_against_a_dense_search():
    s = PeriodicStress.from_harmonics(0.2, [0.3, 0.0, 0.1], [1.0, 0.0, 0.4])
    psi, values = s.extrema()[0]
    dense = np.linspace(0, 2 * np.pi, 400_001)[:-1]
    x = s.value(dense)[:, 0]
    peaks = (x > np.roll(x, 1)) & (x > np.roll(x, -1))
    valleys = (x < np.roll(x, 1)) & (x < np.roll(x, -1))
    found = np.sort(np.r_[x[peaks], x[valleys]])
    # dense grid step 1.6e-5: its extrema are within |s''| step^2 / 8 ~ 3e-10 of the true
    assert values.size == found.size
    assert np.allclose(np.sort(values), found, atol=1e-9)
    assert np.all(np.diff(psi) > 0)


def test_samples_with_nyquist_content_are_refused():
    with pytest.raises(InputError, match="Nyquist"):
        PeriodicStress.from_samples(np.cos(np.pi * np.arange(8)))
    with pytest.raises(InputError, match="conjugate-symmetric"):
        PeriodicStress(np.array([1.0, 0.0, 2.0 + 1j]))


def test_bad_input_is_named(stationary):
    with pytest.raises(InputError, match="cosine"):
        PeriodicStress.from_harmonics([0.0, 1.0], [[1.0, 2.0, 3.0]])
    s = PeriodicStress.from_harmonics(0.0, None, [1.0])
    with pytest.raises(InputError, match="amplitude_factor"):
        deterministic_damage(s, SN, amplitude_factor=-1.0)
    with pytest.raises(InputError, match="SNCurve"):
        fu_cebon_damage(s, stationary, 3.0)
    with pytest.raises(InputError, match="'time'"):
        rainflow_damage_of_sum(np.zeros((2, 10)), s, SN)


def test_a_constant_has_no_cycles():
    s = PeriodicStress.from_samples(np.full(16, 7.0e6))
    assert s.harmonics == 7
    assert float(deterministic_damage(s, SN)[0]) == 0.0
    assert float(crossing_bound_damage(s, None, SN)[0]) == 0.0


# ------------------------------------------------------------------ sigma = 0
@pytest.mark.parametrize("curve", [SNCurve.basquin(C=1e12, k=3.0),
                                   SNCurve.basquin(C=1e20, k=7.3, knee=1e6, k2=9.0)])
def test_sigma_zero_is_the_deterministic_cycle_in_closed_form(curve, stationary):
    """A sinusoid m + A sin(psi + phi) is one cycle of amplitude A per rev: 1 / N(A)."""
    A, phase = 31.7, 0.41  # the peak falls between any sampling grid's points
    s = PeriodicStress.from_harmonics(12.0, [A * math.sin(phase)], [A * math.cos(phase)])
    exact = 1.0 / float(curve.cycles_to_failure(A))
    silent = scale_statistics(stationary, 0.0)
    for damage in (deterministic_damage(s, curve), crossing_bound_damage(s, None, curve),
                   crossing_bound_damage(s, silent, curve), fu_cebon_damage(s, None, curve),
                   fu_cebon_damage(s, silent, curve)):
        assert float(damage[0]) == pytest.approx(exact, rel=1e-10)


def test_deterministic_rainflow_of_a_two_harmonic_stress():
    """s = sin psi + 0.6 sin 3 psi: the big cycle and two small ones per rev (counted by hand
    from the exact turning points), and Rychlik's bound above it (exact for sigma = 0)."""
    s = PeriodicStress.from_harmonics(0.0, None, [1.0, 0.0, 0.6])
    _, values = s.extrema()[0]
    assert values.size == 6
    cycles = deterministic_cycles(s)[0]
    top = values.max()
    inner = values[(values > 0) & (values < top * (1 - 1e-9))].max()  # the inner valley
    # big cycle: amplitude max (odd symmetry, min = -max); two small ones: (max - inner) / 2
    big, small = top, (top - inner) / 2
    assert np.allclose(cycles.count.sum(), 3.0)
    assert np.sum(cycles.count * cycles.amplitude**4) == pytest.approx(
        big**4 + 2 * small**4, rel=1e-12)
    rainflow = float(deterministic_damage(s, SN)[0])
    bound = float(crossing_bound_damage(s, None, SN)[0])
    assert bound >= rainflow * (1 - 1e-12)


def test_uniform_level_quadrature_is_the_general_one():
    """The Toeplitz form on uniform levels and the general cell-pair form agree (1e-12)."""
    from rotorrandom.fatigue.combined import _rychlik_bound, _rychlik_bound_uniform

    rng = np.random.default_rng(2)
    nodes = np.linspace(-3.0, 5.0, 301)
    mu = rng.uniform(0, 2, 300)
    curve = SNCurve.basquin(C=1e3, k=5.5, endurance_limit=0.4)
    assert _rychlik_bound_uniform(nodes[1] - nodes[0], mu, curve, 1.3) == pytest.approx(
        _rychlik_bound(nodes, mu, curve, 1.3), rel=1e-12)


# ------------------------------------------------------------------- s_d = 0
def test_sd_zero_is_issue_14(stationary, modulated):
    zero = PeriodicStress.from_harmonics([0.0])
    for stats in (stationary, modulated):
        # two quadratures of one integral (the double integral of Rychlik's bound on
        # 2001 levels, the single Stieltjes integral of crossing_damage): both are
        # trapezoid-like on a Gaussian, exponentially accurate; measured 8e-15
        assert float(crossing_bound_damage(zero, stats, SN)[0]) == pytest.approx(
            float(crossing_damage(stats, SN)[0]), rel=1e-12)
        # no deterministic cycles: all cycles are the small ones of (b)
        assert float(fu_cebon_damage(zero, stats, SN)[0]) == pytest.approx(
            float(azimuth_resolved_damage(stats, SN).damage_per_rev[0]), rel=1e-12)


def test_rainflow_of_the_sum_with_sd_zero_is_the_records_rainflow():
    sim = simulate(_oscillator(0.5), revolutions=20, realizations=4, steps_per_rev=64, rng=1,
                   store_records=True)
    ours = rainflow_damage_of_sum(sim.record, PeriodicStress.from_harmonics([0.0]), SN)
    rf = rainflow_damage(sim.record.transpose("realization", "output", "time"), SN,
                         frequency_unit="per rev", rotor_speed=10.0)
    revs_per_hour = 3600.0 * 10.0 / (2 * np.pi)
    assert float(ours.rainflow[0]) == pytest.approx(
        float(rf.damage_rate_mean[0]) / revs_per_hour, rel=1e-12)


# ------------------------------------------------------------- Rice with a mean
def test_rice_with_mean_against_quadrature_of_the_joint_density():
    """nu+ = int_0^inf v p(u, v) dv with the bivariate normal density (scipy)."""
    m, dm, s1, s2, r = 0.7, -1.9, 1.3, 2.4, 0.35
    cov = [[s1**2, r * s1 * s2], [r * s1 * s2, s2**2]]
    density = scipy.stats.multivariate_normal([m, dm], cov)
    for u in (-2.0, 0.7, 3.1):
        exact = scipy.integrate.quad(lambda v, u=u: v * density.pdf([u, v]), 0, np.inf,
                                     epsabs=1e-14, epsrel=1e-12)[0]
        assert float(upcrossing_rate_with_mean(u, m, dm, s1, s2, r)) == pytest.approx(
            exact, rel=1e-9)


def test_rice_with_zero_mean_is_the_package_rate():
    u = np.linspace(-4, 4, 9)
    assert np.allclose(upcrossing_rate_with_mean(u, 0.0, 0.0, 1.5, 3.0, 0.4),
                       upcrossing_rate(u, 1.5, 3.0, 0.4), rtol=1e-14, atol=0)


def test_crossing_intensity_of_a_sinusoid_with_slow_small_noise(stationary):
    """A small slow noise (sigma' / A = 8e-3) hardly adds crossings: mu -> 1 per rev
    inside (-A, A); the first correction is of order (sigma'/A)^2 (measured 1e-5)."""
    sigma = float(stationary.sigma[0, 0])
    small = scale_statistics(stationary, 1e-3 / sigma)  # sigma = 1e-3, sigma' = 8e-3
    s = PeriodicStress.from_harmonics(0.0, None, [1.0])
    mu = crossing_intensity(np.array([-0.5, 0.0, 0.5]), s, small)
    assert np.allclose(mu, 1.0, atol=2e-4)


def _intensity_pair_by_pair(levels, stress, statistics, steps):
    """crossing_intensity's sum written out with upcrossing_rate_with_mean on every
    (level, azimuth) pair: the former implementation, the reference."""
    from rotorrandom.fatigue.combined import _fine_statistics

    psi, var, rate_var, cov = _fine_statistics(statistics, steps)
    mean, rate = stress.value(psi), stress.rate(psi)
    sigma, rate_sigma = np.sqrt(var), np.sqrt(rate_var)
    corr = np.where(sigma * rate_sigma > 0, cov / (sigma * rate_sigma), 0.0)
    u = np.asarray(levels, dtype=float)[:, None]
    return np.array([2 * np.pi * upcrossing_rate_with_mean(
        u, mean[:, j], rate[:, j], sigma[:, j], rate_sigma[:, j], corr[:, j]).mean(axis=1)
        for j in range(stress.n_outputs)])


@pytest.mark.parametrize("amplitude", [0.0, 1.0])
def test_crossing_intensity_equals_the_pair_by_pair_sum(modulated, stationary, amplitude):
    """The per-azimuth factors formed once, the levels evaluated densely or gathered, and
    identical azimuths (a constant s_d with stationary statistics, as in hover) evaluated
    once: the same intensity as Rice's rate summed pair by pair, to 1e-13 of its peak
    (the pairs beyond |z| = 9 are dropped: below 1e-17)."""
    # the stationary statistics made exactly constant over azimuth (on their own grid,
    # steps = its size, no interpolation): every azimuth alike when s_d is constant
    constant = stationary.copy()
    for name in ("sigma", "rate_sigma", "correlation"):
        constant[name] = constant[name] * 0 + constant[name].isel(azimuth=0)
    for stats, steps in ((modulated, 128), (stationary, 128), (constant, 16)):
        sigma = float(stats.sigma.max())
        s = PeriodicStress.from_harmonics([0.0], None, [amplitude * 3 * sigma])
        # few levels (gathered) and many levels over a wide span (mostly dense)
        for levels in (sigma * np.array([-2.0, 0.3, 4.0]),
                       sigma * np.linspace(-12.0, 12.0, 301)):
            fast = crossing_intensity(levels, s, stats, steps=steps)
            slow = _intensity_pair_by_pair(levels, s, stats, steps)
            assert np.abs(fast - slow).max() <= 1e-13 * np.abs(slow).max()


def test_crossing_intensity_against_counted_crossings(modulated):
    """mu(u) of a modulated narrow-band process about A (sin psi + 0.5 cos 2 psi) against
    the up-crossings counted on simulated records (64 x 200 rev, 256 steps/rev: 32
    samples per 8/rev cycle, so crossings between samples are resolved). Measured
    (seed 7): counted / Rice - 1 = -4.0e-3 .. 2.6e-3 at the five levels, |z| <= 0.53
    (seeds 6 and 8: |z| <= 1.4); z-scores over realisations < 4 asserted."""
    sim = simulate(_oscillator(0.5), revolutions=200, realizations=64, steps_per_rev=256,
                   rng=7, store_records=True)
    sigma = float(np.sqrt(modulated.mean_variance[0]))
    s = PeriodicStress.from_harmonics([0.0], [0.0, sigma], [2 * sigma, 0.0])
    levels = sigma * np.array([-3.0, -1.0, 0.0, 1.5, 3.5])
    mu = crossing_intensity(levels, s, modulated)[0]
    psi = sim.time.values
    x = sim.record.values[:, :, 0] + s.value(psi)[:, 0]  # (realization, time)
    revs = (psi.size - 1) / 256
    up = (x[:, :-1, None] < levels) & (x[:, 1:, None] >= levels)
    per_rev = up.sum(axis=1) / revs  # (realization, level)
    mean = per_rev.mean(axis=0)
    se = per_rev.std(axis=0, ddof=1) / np.sqrt(per_rev.shape[0])
    assert np.all(np.abs(mean - mu) < 4 * se), (mean, mu, se)


def test_crossing_bound_refuses_a_concave_curve(stationary):
    s = PeriodicStress.from_harmonics(0.0, None, [1.0])
    with pytest.raises(InputError, match="exponents > 1"):
        crossing_bound_damage(s, stationary, SNCurve.basquin(C=1.0, k=0.8))
    with pytest.raises(InputError, match="outputs"):
        crossing_bound_damage(PeriodicStress.from_harmonics([0.0, 0.0]), stationary, SN)


# ------------------------------------------------- sinusoid plus narrow band
def _comparison(realizations: int, revolutions: int, steps_per_rev: int, seed: int,
                ratios=(0.5, 2.0, 6.0)) -> dict[float, dict[str, float]]:
    """Each route / rainflow at A / sigma in ``ratios`` (one ensemble of s_r for all)."""
    system = _oscillator(0.0)
    stats = azimuth_statistics(system, steps=16, method="magnus")
    sim = simulate(system, revolutions=revolutions, realizations=realizations,
                   steps_per_rev=steps_per_rev, rng=seed, store_records=True)
    sigma = float(np.sqrt(stats.mean_variance[0]))
    out = {}
    for ratio in (0.0, *ratios):
        s = PeriodicStress.from_harmonics([0.0], None, [ratio * sigma])
        ds = deterministic_random_damage(s, SN, statistics=stats, records=sim.record)
        rf = float(ds.rainflow[0])
        out[ratio] = {"crossing": float(ds.crossing_bound[0]) / rf,
                      "fu_cebon": float(ds.fu_cebon[0]) / rf,
                      "deterministic": float(ds.deterministic[0]) / rf,
                      "se": float(ds.rainflow_standard_error[0]) / rf}
    return out


def _check(table: dict[float, dict[str, float]]) -> None:
    for ratio, row in table.items():
        # Rychlik's inequality: the bound is above rainflow (3 SE of the Monte Carlo mean)
        assert row["crossing"] > 1 - 3 * row["se"], (ratio, row)
        # Fu-Cebon is conservative on bimodal processes (Benasciutti & Tovo, ICOSSAR 2005);
        # measured here 1.005-1.15 of rainflow, the stationary narrow-band bias included
        assert 1 - 3 * row["se"] < row["fu_cebon"] < 1.25, (ratio, row)
        if ratio > 0:
            # a deterministic analysis misses half the damage or more even at A = 6 sigma
            assert row["deterministic"] < 0.6, (ratio, row)
    # the bound is far above rainflow where neither part dominates (1.7 at A = 2 sigma),
    # and tends to the deterministic cycle's when the sinusoid dominates
    assert table[2.0]["crossing"] > table[6.0]["crossing"] > 1.2


def test_sinusoid_plus_narrow_band_against_rainflow():
    """A sin psi + a narrow-band Gaussian (8/rev, zeta 0.03, k = 4), A / sigma = 0.5, 2, 6.

    Measured, 32 realisations x 200 rev, 128 steps/rev, seed 3 (route / rainflow, SE of
    rainflow / rainflow): A = 0: crossing 1.005, Fu-Cebon 1.005 (0.019); 0.5: 1.097,
    1.082 (0.018); 2: 1.697, 1.113 (0.011); 6: 1.447, 1.081 (0.005); deterministic /
    rainflow 0.0009, 0.090, 0.473.
    """
    _check(_comparison(32, 200, 128, seed=3))


@pytest.mark.slow
def test_sinusoid_plus_narrow_band_against_rainflow_longer():
    """The same, 64 x 500 rev at 256 steps/rev (the sampling bias of peaks halved).

    Measured (seed 4; route / rainflow, SE / rainflow): A = 0: crossing 1.026, Fu-Cebon
    1.026 (0.011); 0.5: 1.118, 1.102 (0.010); 2: 1.715, 1.124 (0.006); 6: 1.451, 1.084
    (0.002); deterministic / rainflow 0.0009, 0.091, 0.474.
    """
    _check(_comparison(64, 500, 256, seed=4))


@pytest.mark.slow
def test_cyclostationary_plus_two_harmonics_against_rainflow(modulated):
    """s_r modulated by 1 + 0.5 cos psi, s_d = A (sin psi + 0.5 cos 2 psi), A = 1 and 3 sigma;
    64 x 500 rev, 256 steps/rev. Measured (seed 2025; route / rainflow, SE / rainflow):
    A = 1: crossing 1.234, Fu-Cebon 1.016 (0.009); A = 3: 1.412, 0.999 (0.004)."""
    sim = simulate(_oscillator(0.5), revolutions=500, realizations=64, steps_per_rev=256,
                   rng=2025, store_records=True)
    sigma = float(np.sqrt(modulated.mean_variance[0]))
    for r in (1.0, 3.0):
        s = PeriodicStress.from_harmonics([0.0], [0.0, 0.5 * r * sigma], [r * sigma, 0.0])
        ds = deterministic_random_damage(s, SN, statistics=modulated, records=sim.record)
        rf, se = float(ds.rainflow[0]), float(ds.rainflow_standard_error[0])
        assert float(ds.crossing_bound[0]) > rf - 3 * se  # Rychlik's inequality
        assert abs(float(ds.fu_cebon[0]) / rf - 1) < 0.1 + 3 * se / rf
        assert float(ds.deterministic[0]) < rf


def test_crossings_beyond_nine_sigma_are_negligible(modulated, monkeypatch):
    """The (level, azimuth) pairs left out of Rice's azimuth sum (|z| >= 9, density
    below 2.6e-18 of its peak) change the crossing intensity by rounding only: against
    the full sum (the cut moved to infinity), 1e-13 of the largest intensity."""
    import rotorrandom.fatigue.combined as combined

    stress = PeriodicStress.from_harmonics([0.0], cosine=[3.0], sine=[-1.0])  # 1/rev, 3.2
    levels = np.linspace(-6.0, 6.0, 241)
    cut = crossing_intensity(levels, stress, modulated)
    monkeypatch.setattr(combined, "_NEGLIGIBLE_Z", np.inf)
    full = crossing_intensity(levels, stress, modulated)
    assert np.max(np.abs(cut - full)) <= 1e-13 * np.max(full)
    assert np.max(full) > 0
