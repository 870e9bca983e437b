"""Tests of rotorrandom.estimation against exact truths of simulated records.

Records are simulated by *exact* discretisation of shaping filters (an AR(1) for
the first-order spectrum, an ARMA(2,1) for a second-order filter), so the true
spectrum of the sampled sequence is known in closed form; statistical checks
state their sigma multiple and use fixed seeds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.signal
import scipy.special
import scipy.stats

from rotorrandom.errors import InputError, RecordError
from rotorrandom.estimation import (
    coherence,
    correlation,
    crossing_counts,
    csd,
    effective_averages,
    plan_record,
    psd,
)
from rotorrandom.spectra import (
    FilterSpectrum,
    FirstOrder,
    ShapingFilter,
    crossing_rate,
    from_one_sided_hz,
    peak_distribution,
    peak_rate,
    to_one_sided_hz,
)


def ar1_record(bandwidth: float, dt: float, n: int, rng, rows: int = 1) -> np.ndarray:
    """Exact samples of the unit first-order process (variance pi b): an AR(1)."""
    phi = math.exp(-bandwidth * dt)
    var = math.pi * bandwidth
    e = rng.standard_normal((rows, n)) * math.sqrt(var * (1 - phi**2))
    e[:, 0] = rng.standard_normal(rows) * math.sqrt(var)  # stationary start
    return scipy.signal.lfilter([1.0], [1.0, -phi], e, axis=-1)


def ar1_sampled_psd(bandwidth: float, dt: float, omega: np.ndarray) -> np.ndarray:
    """Two-sided PSD in omega of the sampled AR(1): dt/(2 pi) sigma_e^2/|1 - phi e^-iwdt|^2."""
    phi = math.exp(-bandwidth * dt)
    var_e = math.pi * bandwidth * (1 - phi**2)
    return dt / (2 * np.pi) * var_e / (1 - 2 * phi * np.cos(omega * dt) + phi**2)


def second_order_filter() -> ShapingFilter:
    """An oscillator driven by white noise (relative degree 2: finite m2, smooth paths)."""
    wn, zeta = 1.0, 0.3
    return ShapingFilter([[0, 1], [-(wn**2), -2 * zeta * wn]], [[0], [1]], [[1, 0]], [[0]])


def filter_record(filt: ShapingFilter, dt: float, n: int, rng) -> np.ndarray:
    """Exact discretisation x[k+1] = F x[k] + L e[k], as a sum of lfilter outputs."""
    f = scipy.linalg.expm(filt.a * dt)
    p = filt.state_covariance()
    q = p - f @ p @ f.T  # exact one-step noise covariance of the stationary process
    chol = np.linalg.cholesky(0.5 * (q + q.T))
    e = rng.standard_normal((filt.n_states, n))
    y = np.zeros(n)
    for i in range(filt.n_states):  # one input per noise: y = sum_i c (zI - F)^-1 L_i e_i
        num, den = scipy.signal.ss2tf(f, chol[:, [i]], filt.c, [[0.0]])
        y += scipy.signal.lfilter(num[0], den, e[i])
    return y[2000:]  # drop the start-up transient (started from zero): 2000 dt >> 1/zeta


def output_correlation(filt: ShapingFilter, lags: np.ndarray) -> np.ndarray:
    """R(tau) = c expm(a tau) P c^T of a filter's output, tau >= 0 (exact)."""
    p = filt.state_covariance()
    return np.array(
        [(filt.c @ scipy.linalg.expm(filt.a * tau) @ p @ filt.c.T)[0, 0] for tau in lags]
    )


# ------------------------------------------------------------------ PSD
def test_psd_of_ar1_within_chi_square_bounds():
    rng = np.random.default_rng(11)
    b, dt = 0.5, 0.1
    x = ar1_record(b, dt, 2**18, rng)
    est = psd(x, 1 / dt, resolution=0.05, confidence=0.99)
    w = est.omega.values
    truth = ar1_sampled_psd(b, dt, w)
    inner = slice(1, -1)  # DC and Nyquist bins have half the degrees of freedom
    z = (est.values[inner] / truth[inner] - 1) / est.attrs["random_error"]
    # per bin: normalised error ~ N(0, 1) (n_d ~ 400); 5 sigma over ~250 bins
    assert np.max(np.abs(z)) < 5.0
    inside = (est.lower.values <= truth) & (truth <= est.upper.values)
    # 99 % chi-square bounds: fraction inside; neighbouring Hann bins are correlated so
    # take half the bins as independent for the binomial 4-sigma margin
    nb = inside[inner].size / 2
    assert inside[inner].mean() > 0.99 - 4 * math.sqrt(0.99 * 0.01 / nb)
    # at low frequency the sampled spectrum is the continuous first-order one (alias < 1e-3)
    low = (w > 0) & (w < 1.0)
    np.testing.assert_allclose(truth[low], FirstOrder(b)(w[low]), rtol=2e-3)


def test_psd_variance_and_scipy_welch_interoperability():
    rng = np.random.default_rng(5)
    x = ar1_record(2.0, 0.05, 20000, rng)[0]
    fs = 20.0
    est = psd(x, fs)  # defaults: scipy's (hann, 256 samples, 50 % overlap, constant detrend)
    f, g = scipy.signal.welch(x, fs=fs)
    np.testing.assert_allclose(est.values[1:-1] * 4 * np.pi, g[1:-1], rtol=1e-13)
    np.testing.assert_allclose(est.values[[0, -1]] * 2 * np.pi, g[[0, -1]], rtol=1e-13)
    dw = est.attrs["resolution"]
    # variance: sum over all omega of the two-sided estimate == integral of scipy's G
    total = dw * (2 * est.values[1:-1].sum() + est.values[0] + est.values[-1])
    assert total == pytest.approx(np.sum(g) * (f[1] - f[0]), rel=1e-12)
    assert est.attrs["sides"] == "two"
    assert est.attrs["frequency_unit"] == "rad/s"
    # the package's converters give back scipy's one-sided per-Hz values (interior bins;
    # scipy leaves DC and Nyquist undoubled, the density convention doubles them)
    one = to_one_sided_hz(est)
    np.testing.assert_allclose(one.values[1:-1], g[1:-1], rtol=1e-13)
    np.testing.assert_allclose(one.frequency.values, f, rtol=1e-14)
    back = from_one_sided_hz(f, g)
    np.testing.assert_allclose(back(est.omega.values[1:-1]), est.values[1:-1], rtol=1e-13)


def test_psd_pools_realisations_and_counts_averages():
    rng = np.random.default_rng(8)
    x = ar1_record(1.0, 0.1, 4096, rng, rows=6)
    est = psd(x, 10.0, segment_length=512)
    single = psd(x[0], 10.0, segment_length=512)
    assert est.attrs["effective_averages"] == pytest.approx(6 * single.attrs["effective_averages"])
    rows = np.mean([psd(r, 10.0, segment_length=512).values for r in x], axis=0)
    np.testing.assert_allclose(est.values, rows, rtol=1e-12)


def test_welch_overlap_correction_against_monte_carlo():
    # 4000 realisations of white noise, 8 Hann segments at 50 % overlap each:
    # predicted var(S_hat/S) = 1/n_d with n_d = 8/(1 + 2 (7/8)(1/6)^2) = 7.63, not 1/8.
    rng = np.random.default_rng(2024)
    nseg, k = 256, 8
    n = nseg + (k - 1) * nseg // 2
    x = rng.standard_normal((4000, n))
    _, g = scipy.signal.welch(x, nperseg=nseg, axis=-1)
    ratio = g[:, 1:-1] / 2.0  # white noise of unit variance, fs = 1: G = 2
    nd = effective_averages(k, nseg, nseg // 2, "hann")
    assert nd == pytest.approx(8 / (1 + 2 * (7 / 8) / 36), rel=1e-12)
    assert effective_averages(k, nseg, 0, "boxcar") == k  # no overlap: independent
    measured = ratio.var()
    # relative sampling error of the variance of ~5e5 values with chi2(15) kurtosis,
    # bins correlated in pairs: sqrt(2.8 / 2.5e5) = 0.34 %; 4 sigma = 1.4 % << 4.6 %
    assert measured * nd == pytest.approx(1.0, abs=0.014)
    assert measured * k > 1.03  # naive K would be wrong by 4.6 %


def test_record_plan_gives_the_random_error():
    plan = plan_record(random_error=0.1, resolution=0.1, sample_rate=10.0)
    assert plan.effective_averages >= 100
    assert plan.segment_length == math.ceil(2 * np.pi * 10.0 / 0.1)
    rng = np.random.default_rng(99)
    b, dt = 0.5, 0.1
    x = ar1_record(b, dt, plan.record_length, rng, rows=8)  # 8 records of the planned length
    errors = []
    for row in x:
        est = psd(row, 10.0, resolution=0.1)
        assert est.attrs["segments_per_record"] == plan.segments
        w = est.omega.values[1:-1]
        errors.append(est.values[1:-1] / ar1_sampled_psd(b, dt, w) - 1)
    scatter = np.std(np.concatenate(errors))
    # ~2500 values, bins correlated in pairs: std has relative error ~ 1/sqrt(1250) = 2.8 %;
    # 4 sigma -> 11 %
    assert scatter == pytest.approx(plan.random_error, rel=0.11)
    # resolution bias estimate at a peak of half-power bandwidth 1.0: -(1/3)(1.5*0.1/1)^2
    assert plan_record(0.1, 0.1, peak_bandwidth=1.0).resolution_bias == pytest.approx(
        -(1 / 3) * (1.5 * 0.1) ** 2, rel=1e-3
    )


# ------------------------------------------------------------------ cross-spectra
def test_csd_and_coherence_of_signal_plus_noise():
    rng = np.random.default_rng(3)
    n, fs = 2**17, 10.0
    x = ar1_record(1.0, 0.1, n, rng)[0]
    noise = ar1_record(1.0, 0.1, n, rng)[0]
    y = 2.0 * x + noise
    sxy = csd(x, y, fs, resolution=0.1)
    sxx = psd(x, fs, resolution=0.1)
    # S_xy = 2 S_xx exactly (same samples), up to the estimate of the noise term
    ratio = sxy.values[1:-1] / sxx.values[1:-1]
    err = sxy.attrs["random_error"]
    assert np.max(np.abs(ratio.real - 2.0)) < 5 * err  # |S_xn|/S_xx ~ err per bin
    gamma2 = coherence(x, y, fs, resolution=0.1)
    # true coherence 4/(4+1) = 0.8; per-bin error from Bendat & Piersol eq. 9.73
    z = (gamma2.values[1:-1] - 0.8) / gamma2.random_error.values[1:-1]
    assert np.max(np.abs(z)) < 5.0
    # mean over ~310 bins (correlated in pairs): sd 0.016/sqrt(155) = 0.0013; bias
    # (1 - gamma^2)^2 / n_d = 1e-4 (Bendat & Piersol eq. 9.72); 4 sigma
    assert np.mean(gamma2.values[1:-1]) == pytest.approx(0.8, abs=4 * 0.0013 + 1e-4)


# ------------------------------------------------------------------ correlation
def test_correlation_matches_direct_sum_and_ar1_truth():
    rng = np.random.default_rng(4)
    x = rng.standard_normal(300)
    y = rng.standard_normal(300)
    r = correlation(x, y, 1.0, max_lag=20)
    lags = np.arange(-20, 21)
    direct = [
        np.sum(x[max(0, -k) : 300 - max(0, k)] * y[max(0, k) : 300 + min(0, k)]) / (300 - abs(k))
        for k in lags
    ]
    np.testing.assert_allclose(r.values, direct, rtol=1e-12, atol=1e-14)
    b, dt = 1.0, 0.1
    z = ar1_record(b, dt, 2**18, np.random.default_rng(6))[0]
    rz = correlation(z, sample_rate=1 / dt, max_lag=2.0)
    truth = FirstOrder(b).correlation(rz.lag.values)  # pi b exp(-b |tau|), eq. 2.1.11
    # sampling error of R at these lags ~ var sqrt(2/(b T)) = pi * 0.0087; 4 sigma
    assert np.max(np.abs(rz.values - truth)) < 4 * math.pi * math.sqrt(2 / (b * 2**18 * dt))


# ------------------------------------------------------------------ crossings
def test_crossing_counts_against_exact_sampled_probability_and_rice():
    filt = second_order_filter()
    spec = FilterSpectrum(filt)
    dt = 0.05
    y = filter_record(filt, dt, 2_000_000, np.random.default_rng(17))
    sigma = math.sqrt(spec.variance())
    levels = np.array([-1.0, 0.0, 1.0, 2.0]) * sigma
    got = crossing_counts(y, levels, 1 / dt)
    # exact expectation for the sampled sequence: P(x0 < a <= x1) per step,
    # = Phi(a/s) - Phi2(a, a; rho) with rho = R(dt)/R(0) from the filter covariance
    p = filt.state_covariance()
    rho = float((filt.c @ scipy.linalg.expm(filt.a * dt) @ p @ filt.c.T)[0, 0]) / sigma**2
    cov = sigma**2 * np.array([[1, rho], [rho, 1]])
    mvn = scipy.stats.multivariate_normal([0, 0], cov)
    prob = np.array([scipy.stats.norm.cdf(a / sigma) - mvn.cdf([a, a]) for a in levels])
    expected = prob / dt
    z = (got.rate.values - expected) / got.rate_standard_error.values
    assert np.max(np.abs(z)) < 4.0  # Poisson standard error (conservative), 4 sigma
    # Rice (eq. 2.1.16) is the dt -> 0 limit; at zero level the sampled rate is
    # arccos(rho)/(2 pi dt), whose relative bias is O(dt) here (m4 infinite): ~ -0.1 dt
    rice = crossing_rate(spec, levels)
    np.testing.assert_allclose(expected, rice, rtol=0.2 * dt)
    assert expected[1] == pytest.approx(math.acos(rho) / (2 * np.pi * dt), rel=1e-6)
    for small in (5e-3, 5e-4):
        r_small = float((filt.c @ scipy.linalg.expm(filt.a * small) @ p @ filt.c.T)[0, 0])
        sampled = math.acos(r_small / sigma**2) / (2 * np.pi * small)
        assert sampled == pytest.approx(float(rice[1]), rel=0.2 * small)


def test_record_variance_within_its_sampling_error():
    b, dt, n = 0.5, 0.1, 2**18
    x = ar1_record(b, dt, n, np.random.default_rng(21))[0]
    phi = math.exp(-b * dt)
    var = math.pi * b
    # var(sample variance) of an AR(1) ~ (2 var^2 / N)(1 + phi^2)/(1 - phi^2); 4 sigma
    sd = var * math.sqrt(2 / n * (1 + phi**2) / (1 - phi**2))
    assert abs(np.var(x) - var) < 4 * sd
    # integral of the PSD estimate (no detrend: Hann-weighted mean squares, unbiased for
    # the variance) against the truth; the window wastes some data, so 5 sigma
    est = psd(x, 1 / dt, resolution=0.02, detrend=False)
    dw = est.attrs["resolution"]
    total = dw * (2 * est.values[1:-1].sum() + est.values[0] + est.values[-1])
    assert abs(total - var) < 5 * sd


def test_peaks_against_exact_sampled_probabilities_and_cartwright_longuet_higgins():
    # oscillator behind a first-order lag: relative degree 3, so m4 is finite
    filt = ShapingFilter(
        [[0, 1, 0], [-1.0, -0.6, 1], [0, 0, -2.0]], [[0], [0], [1]], [[1, 0, 0]], [[0]]
    )
    spec = FilterSpectrum(filt)
    sigma = math.sqrt(spec.variance())
    dt = 0.05
    y = filter_record(filt, dt, 2_000_000, np.random.default_rng(3))
    is_peak = (y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])
    peaks = y[1:-1][is_peak]
    duration = (y.size - 1) * dt

    def sampled(dt: float, levels: np.ndarray) -> tuple[float, np.ndarray]:
        # (x1 - x0, x1 - x2, x1) is Gaussian with covariance from R(0), R(dt), R(2 dt);
        # a peak is x1 - x0 > 0 and x1 - x2 > 0: P = 1/4 + arcsin(r)/(2 pi) per step
        r0, r1, r2 = output_correlation(filt, np.array([0.0, dt, 2 * dt]))
        cov = np.array(
            [
                [2 * (r0 - r1), r0 - 2 * r1 + r2, r0 - r1],
                [r0 - 2 * r1 + r2, 2 * (r0 - r1), r0 - r1],
                [r0 - r1, r0 - r1, r0],
            ]
        )
        d = np.sqrt(np.diag(cov))
        corr = cov / np.outer(d, d)  # standardised: corr(u1, u2) -> -1 as dt -> 0
        p_peak = 0.25 + math.asin(corr[0, 1]) / (2 * np.pi)
        # P(peak and x1 > a): given z3 = x1 / d3 = t, (z1, z2) is Gaussian with equal
        # means c t and variances 1 - c^2 (c = corr13 = corr23), correlation rho, so
        # P(z1 > 0, z2 > 0 | t) = Phi2(h, h; rho) = Phi(h) - 2 T(h, sqrt((1-rho)/(1+rho)))
        # (Owen's T; Owen 1956), h = c t / sqrt(1 - c^2); one deterministic quadrature
        # in t (scipy's trivariate cdf is quasi-Monte Carlo: its 1e-4 scatter, set by
        # the random state the tests before left, made this check fail now and then)
        c = corr[0, 2]
        rho = (corr[0, 1] - c * c) / (1 - c * c)
        slope = math.sqrt((1 - rho) / (1 + rho))

        def integrand(t: float) -> float:
            h = c * t / math.sqrt(1 - c * c)
            both = scipy.stats.norm.cdf(h) - 2 * scipy.special.owens_t(h, slope)
            return scipy.stats.norm.pdf(t) * both

        joint = np.array([scipy.integrate.quad(integrand, a / d[2], np.inf, epsabs=1e-13,
                                               epsrel=1e-12, limit=200)[0] for a in levels])
        return p_peak / dt, joint / p_peak

    eta = np.array([-1.0, 0.0, 1.0, 2.0])
    rate, exceed = sampled(dt, eta * sigma)
    # peak rate: Poisson error sqrt(N)/T (peaks are more regular: conservative), 4 sigma
    assert abs(is_peak.sum() / duration - rate) < 4 * math.sqrt(is_peak.sum()) / duration
    frac = np.array([np.mean(peaks > a * sigma) for a in eta])
    # binomial error per level; successive peaks are weakly correlated, so 5 sigma
    assert np.all(np.abs(frac - exceed) < 5 * np.sqrt(exceed * (1 - exceed) / peaks.size))
    # the sampled probabilities tend to Rice's peak rate and the C&LH distribution as
    # dt -> 0, with an O(dt) bias here (m6 infinite): measured -0.39 dt and at most 0.116 dt
    fine = 0.005
    rate_fine, exceed_fine = sampled(fine, eta * sigma)
    assert rate_fine == pytest.approx(peak_rate(spec), rel=0.5 * fine)
    clh = peak_distribution(spec, eta * sigma).exceedance.values
    np.testing.assert_allclose(exceed_fine, clh, atol=0.15 * fine)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: psd([1.0, np.nan, 2.0] * 200, 1.0), RecordError, "NaN"),
        (lambda: psd(np.ones(100), 1.0, resolution=0.01), RecordError, "too short"),
        (lambda: psd(np.ones(1000), -2.0), InputError, "sample_rate = -2"),
        (lambda: psd(np.ones(1000), 1.0, detrend="cubic"), InputError, "detrend = 'cubic'"),
        (lambda: psd(np.ones((2, 2, 300)), 1.0), RecordError, "1-D or 2-D"),
        (
            lambda: psd(np.ones(300), None, times=np.r_[np.arange(299), 299.5]),
            RecordError,
            "not uniformly spaced",
        ),
        (lambda: psd(np.ones(300), 2.0, times=np.arange(300.0)), RecordError, "disagrees"),
        (lambda: csd(np.ones(300), np.ones(299), 1.0), RecordError, "same shape"),
        (lambda: plan_record(1.5, 0.1), InputError, "random_error = 1.5"),
        (lambda: correlation(np.ones(10), max_lag=50), InputError, "max_lag = 50"),
        (lambda: crossing_counts(np.ones(10), [np.inf], 1.0), InputError, "levels"),
        (lambda: psd(np.ones(300) * 1j, 1.0), RecordError, "complex"),
        (lambda: psd(["a"] * 300, 1.0), RecordError, "numeric"),
        (lambda: psd(np.ones(4096), 1.0, resolution="a"), InputError, "resolution = 'a'"),
        (lambda: psd(np.ones(4096), 1.0, overlap="a"), InputError, "overlap = 'a'"),
        (lambda: psd(np.ones(4096), 1.0, window="nope"), InputError, "window='nope'"),
        (lambda: correlation(np.ones(10), max_lag="a"), InputError, "max_lag = 'a'"),
        (lambda: crossing_counts(np.ones(10), ["a"], 1.0), InputError, "levels = "),
        (lambda: plan_record(0.1, 0.1, sample_rate=-1), InputError, "sample_rate = -1"),
        (lambda: plan_record(0.1, 0.1, peak_bandwidth=0), InputError, "peak_bandwidth = 0"),
        (lambda: effective_averages(0, 256, 128), InputError, "n_segments = 0"),
    ],
)
def test_bad_records_raise_named_errors(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_times_give_the_sample_rate():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(1024)
    a = psd(x, None, times=0.5 + np.arange(1024) * 0.25)
    b = psd(x, 4.0)
    np.testing.assert_allclose(a.values, b.values, rtol=1e-12)


def test_figures_take_results_and_return_figures():
    from matplotlib.figure import Figure

    from rotorrandom.plotting.spectrum import crossing_figure, spectrum_figure

    rng = np.random.default_rng(1)
    x = ar1_record(1.0, 0.1, 8192, rng)[0]
    est = psd(x, 10.0, resolution=0.2)
    fig = spectrum_figure(est, labels=["estimate"])
    assert isinstance(fig, Figure)
    assert len(fig.axes[0].collections) == 1  # the shaded confidence band
    counts = crossing_counts(x, np.linspace(-2, 2, 5), 10.0)
    fig2 = crossing_figure(counts, rice_rate=np.ones(5))
    assert isinstance(fig2, Figure)
    assert len(fig2.axes[0].lines) >= 1


def test_confidence_bounds_of_dc_and_nyquist_bins_have_half_the_degrees_of_freedom():
    # white noise (unit variance, fs = 1, no detrend): S = 1/(2 pi) at every omega. The DC
    # and Nyquist periodograms of real data are chi-square with 1 degree of freedom per
    # segment, so their bounds need n_d, not 2 n_d, degrees of freedom (the bounds are
    # S_hat times fixed factors, read from one estimate and applied to 4000 Welch estimates)
    rng = np.random.default_rng(7)
    nseg, k = 256, 8
    n = nseg + (k - 1) * nseg // 2
    one = psd(rng.standard_normal(n), 1.0, segment_length=nseg, detrend=False)
    x = rng.standard_normal((4000, n))
    _, g = scipy.signal.welch(x, nperseg=nseg, detrend=False, axis=-1)
    truth = 1.0 / (2 * np.pi)
    for b, scale in ((0, 2 * np.pi), (-1, 2 * np.pi), (1, 4 * np.pi)):
        est = g[:, b] / scale
        lo = one.lower.values[b] / one.values[b]
        hi = one.upper.values[b] / one.values[b]
        covered = np.mean((lo * est <= truth) & (truth <= hi * est))
        # 95 % bounds; binomial standard error sqrt(0.95 0.05 / 4000) = 0.34 %, 4 sigma
        assert covered == pytest.approx(0.95, abs=4 * math.sqrt(0.95 * 0.05 / 4000))


def test_welch_options_are_one_keyword_set_and_unknown_keywords_are_refused():
    rng = np.random.default_rng(3)
    x, y = rng.standard_normal((2, 4096))
    est = psd(x, 1.0)
    # the defaults of WelchOptions are scipy.signal.welch's
    assert (est.attrs["window"], est.attrs["segment_length"]) == ("hann", 256)
    assert (est.attrs["overlap_samples"], est.attrs["detrend"]) == (128, "constant")
    same = {"segment_length": 512, "overlap": 0.25, "detrend": False, "window": "hamming"}
    gamma = coherence(x, y, 1.0, **same)
    assert gamma.attrs["segment_length"] == csd(x, y, 1.0, **same).attrs["segment_length"] == 512
    assert psd(x, 1.0, **same).attrs["detrend"] == "False"
    with pytest.raises(TypeError, match=r"psd\(\) got an unexpected keyword argument "
                       r"'resolutoin' \(did you mean 'resolution'\?\)"):
        psd(x, 1.0, resolutoin=0.1)
    with pytest.raises(TypeError, match=r"coherence\(\) got an unexpected keyword argument"):
        coherence(x, y, 1.0, nperseg=256)
    with pytest.raises(InputError, match="detrend = 0: allowed values are 'constant', 'linear'"):
        psd(x, 1.0, detrend=0)


def test_periodic_hann_equals_scipy():
    # the evolutionary estimate's window without importing scipy.signal: equal to
    # scipy.signal.windows.hann(n, sym=False) to rounding (1e-15 absolute, values <= 1)
    import scipy.signal

    from rotorrandom.estimation.evolutionary import periodic_hann

    for n in (8, 9, 130, 131, 1024):
        assert np.abs(periodic_hann(n) - scipy.signal.windows.hann(n, sym=False)).max() < 1e-15
