"""Welch PSD, cross-spectrum and coherence with random errors and confidence bounds.

Estimates are returned in this package's convention (``DESIGN.md``): spectra
**two-sided in angular frequency**, ``S(omega)`` given at ``omega >= 0`` (it is even),
so that ``sum S d omega`` over all omega is the variance. They are built on
``scipy.signal.welch`` / ``csd`` / ``coherence`` and converted:
``S(omega) = G(f) / (4 pi)`` for ``0 < f < fs/2`` from scipy's one-sided ``G`` per Hz,
and ``G / (2 pi)`` at the DC and Nyquist bins, which scipy does not double.

Random errors follow Bendat & Piersol, *Random Data*, 4th ed. (2010): normalised
random error of a PSD estimate ``epsilon_r = 1/sqrt(n_d)`` (eq. 8.158), chi-square
confidence bounds with ``2 n_d`` degrees of freedom (eq. 8.159), where ``n_d`` is the
effective number of averages, reduced by Welch's (1967) overlap correlation
(Welch, IEEE Trans. Audio Electroacoust. 15(2), eq. for the variance of overlapped
averages); the cross-spectrum magnitude (eq. 9.32) and the coherence (eq. 9.73).
"""

from __future__ import annotations

import difflib
import math
from typing import Literal, TypedDict, Unpack, get_args

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import InputError, RecordError
from rotorrandom.estimation._records import _check_rate, _check_record
from rotorrandom.options import FrequencyUnit, check_option
from rotorrandom.quantities import check_integer, check_number

__all__ = ["WelchOptions", "coherence", "csd", "effective_averages", "psd"]

Detrend = Literal["constant", "linear", False]  # scipy.signal's words, False among them
"""Per-segment detrending of scipy.signal.welch (``False``: none)."""


class WelchOptions(TypedDict, total=False):
    """Keyword options that :func:`psd`, :func:`csd` and :func:`coherence` share.

    The parameter set of ``scipy.signal.welch``, with the record's sampling; each
    is optional, with the default given here.

    Attributes
    ----------
    resolution : float or None
        Wanted frequency spacing ``d omega`` (rad per unit time); sets the segment
        length ``ceil(2 pi fs / d omega)``. Give it or ``segment_length``, not both.
    segment_length : int or None
        Samples per Welch segment (default 256, as in ``scipy.signal.welch``).
    window : str
        Window name for ``scipy.signal.get_window`` (default ``"hann"``, as scipy).
    overlap : float
        Fraction of a segment shared with the next, in [0, 1) (default 0.5, as scipy).
    detrend : {"constant", "linear", False}
        Per-segment detrending (default ``"constant"``, as scipy).
    times : array_like or None
        Sample times instead of ``sample_rate``; they must be uniform (else
        :class:`~rotorrandom.errors.RecordError`). Default None.
    frequency_unit : {"rad/s", "per rev"}
        Label of the angular frequency (default ``"rad/s"``).
    """

    resolution: float | None
    segment_length: int | None
    window: str
    overlap: float
    detrend: Detrend
    times: object
    frequency_unit: FrequencyUnit


_WELCH_DEFAULTS: WelchOptions = {
    "resolution": None,
    "segment_length": None,
    "window": "hann",
    "overlap": 0.5,
    "detrend": "constant",
    "times": None,
    "frequency_unit": "rad/s",
}


# ----------------------------------------------------------------------- Welch setup
#: Fewest samples per Welch segment a resolution may ask for (2 frequencies above 0).
MIN_SEGMENT = 4


def _segment_length(n: int, fs: float, resolution: float | None, segment_length: int | None) -> int:
    if resolution is not None and segment_length is not None:
        raise InputError("give resolution or segment_length, not both")
    if resolution is not None:
        res = check_number("resolution", resolution, minimum=0.0, minimum_open=True)
        nseg = math.ceil(2.0 * math.pi * fs / res - 1e-9)
        if nseg < MIN_SEGMENT:  # no frequency between 0 and Nyquist would be left
            raise InputError(
                f"resolution = {resolution!r}: allowed is at most "
                f"{2 * math.pi * fs / MIN_SEGMENT:.4g} "
                f"(segments of at least {MIN_SEGMENT} samples at the sample rate {fs:.4g} per "
                f"time unit; {resolution!r} leaves a segment of {nseg} sample(s) and no "
                "frequency to estimate)"
            )
    elif segment_length is not None:
        nseg = check_integer("segment_length", segment_length, minimum=2)
    else:
        nseg = 256  # scipy.signal.welch's default
    if nseg > n:
        need = f"{nseg} samples ({nseg / fs:.6g} time units)"
        how = (
            "the default segment_length=256; give a coarser resolution or segment_length"
            if resolution is None and segment_length is None
            else "the asked resolution"
        )
        raise RecordError(
            f"record of {n} samples ({n / fs:.6g} time units) is too short for {how} "
            f"({2 * math.pi * fs / nseg:.6g} rad per unit time): needs at least {need}"
        )
    return nseg


def _overlap_samples(nseg: int, overlap: float) -> int:
    ov = check_number("overlap", overlap, minimum=0.0, maximum=1.0, maximum_open=True)
    return math.floor(ov * nseg)


def _window(window: object, length: int) -> np.ndarray:
    """``scipy.signal.get_window(window, length)``, with InputError for an unknown window."""
    import scipy.signal  # here (and below): its import, scipy.stats with it, is 0.4 s of
    # every command that imports the package's estimators without calling them

    try:
        return scipy.signal.get_window(window, length)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"window = {window!r}: allowed is a scipy.signal.get_window window ({exc})"
        ) from None


def effective_averages(
    n_segments: int, segment_length: int, overlap_samples: int, window: str = "hann"
) -> float:
    """Effective number of independent averages of a Welch estimate.

    Welch (1967): for ``K`` segments with window ``w`` and step ``D``,
    ``var / S^2 = (1/K) [1 + 2 sum_{j=1}^{K-1} (1 - j/K) rho(j)^2]``,
    ``rho(j) = sum_n w[n] w[n + jD] / sum_n w[n]^2`` (valid for a smooth spectrum,
    Gaussian data); ``n_d = S^2 / var``. For a Hann window at 50 % overlap
    ``rho(1) = 1/6`` and ``n_d ~ K / 1.055`` (checked by Monte Carlo in the tests).

    Parameters
    ----------
    n_segments : int
        ``K``.
    segment_length : int
        Samples per segment.
    overlap_samples : int
        Samples shared by consecutive segments.
    window : str
        Window name.

    Returns
    -------
    float
    """
    w = _window(window, segment_length)
    step = segment_length - overlap_samples
    k = check_integer("n_segments", n_segments, minimum=1)
    total = 1.0
    energy = float(np.sum(w**2))
    for j in range(1, k):  # only lags with overlap contribute (a few terms)
        shift = j * step
        if shift >= segment_length:
            break
        rho = float(np.sum(w[: segment_length - shift] * w[shift:])) / energy
        total += 2.0 * (1.0 - j / k) * rho**2
    return k / total


def _two_sided(f: np.ndarray, g: np.ndarray, nseg: int) -> np.ndarray:
    """scipy one-sided per Hz -> two-sided per rad (DC and even Nyquist not doubled)."""
    factor = np.full(f.shape, 1.0 / (4.0 * np.pi))
    factor[0] = 1.0 / (2.0 * np.pi)
    if nseg % 2 == 0:
        factor[-1] = 1.0 / (2.0 * np.pi)
    return g * factor


def _welch_options(function: str, given: dict) -> WelchOptions:
    """``given`` over the defaults; an unknown keyword is a TypeError, as Python's own."""
    for key in given:
        if key not in _WELCH_DEFAULTS:
            near = difflib.get_close_matches(key, list(_WELCH_DEFAULTS), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise TypeError(f"{function}() got an unexpected keyword argument {key!r}{hint}")
    return {**_WELCH_DEFAULTS, **given}  # type: ignore[typeddict-item]


def _welch(
    records: tuple[np.ndarray, ...], sample_rate: float | None, unit: str, options: WelchOptions
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Checked Welch estimate, two-sided in omega: the PSD of one record, the CSD of two.

    Returns ``omega``, the estimate, and the attrs every estimate carries.
    """
    x = records[0]
    window, detrend = options["window"], options["detrend"]
    frequency_unit = options["frequency_unit"]
    fs = _check_rate(sample_rate, options["times"], x.shape[-1])
    _check_detrend(detrend)
    check_option("frequency_unit", frequency_unit, FrequencyUnit)
    nseg = _segment_length(x.shape[-1], fs, options["resolution"], options["segment_length"])
    nover = _overlap_samples(nseg, options["overlap"])
    _window(window, nseg)  # an unknown window is an InputError before scipy sees it
    segments = 1 + (x.shape[-1] - nseg) // (nseg - nover)
    import scipy.signal

    estimator = scipy.signal.welch if len(records) == 1 else scipy.signal.csd
    f, g = estimator(
        *records, fs=fs, window=window, nperseg=nseg, noverlap=nover, detrend=detrend, axis=-1
    )
    nd = x.shape[0] * effective_averages(segments, nseg, nover, window)
    attrs = {
        "sides": "two",
        "frequency_unit": frequency_unit,
        "units": unit,
        "estimator": "Welch (scipy.signal), converted to two-sided in omega",
        "window": window,
        "detrend": str(detrend),
        "segment_length": nseg,
        "overlap_samples": nover,
        "segments_per_record": segments,
        "records": x.shape[0],
        "sample_rate": fs,
        "resolution": 2.0 * math.pi * fs / nseg,
        "effective_averages": nd,
        "random_error": 1.0 / math.sqrt(nd),
    }
    return 2.0 * np.pi * f, _two_sided(f, g.mean(axis=0), nseg), attrs


def _check_detrend(detrend: object) -> object:
    # not options.check_option: it refuses every bool, and False is one of these words
    allowed = get_args(Detrend)
    if detrend is not False and not (isinstance(detrend, str) and detrend in allowed):
        raise InputError(
            f"detrend = {detrend!r}: allowed values are {', '.join(map(repr, allowed))}"
        )
    return detrend


# ----------------------------------------------------------------------- spectra
def psd(
    record: object,
    sample_rate: float | None,
    *,
    confidence: float = 0.95,
    quantity_unit: str = "1",
    **options: Unpack[WelchOptions],
) -> xr.DataArray:
    """Two-sided PSD in angular frequency from a sampled record (Welch).

    Parameters
    ----------
    record : array_like
        1-D, or 2-D ``(realisations, time)`` pooled into one estimate.
    sample_rate : float
        Samples per unit time (per second, or per radian of azimuth). May be None
        when ``times`` are given.
    confidence : float
        Level of the chi-square bounds (Bendat & Piersol eq. 8.159).
    quantity_unit : str
        Unit of the recorded quantity, for the ``units`` attr.
    **options
        :class:`WelchOptions`: ``resolution``, ``segment_length``, ``window``,
        ``overlap``, ``detrend``, ``times``, ``frequency_unit``.

    Returns
    -------
    xarray.DataArray
        Over ``omega >= 0`` with coordinates ``lower`` and ``upper`` (confidence
        bounds) and attrs ``sides="two"``, ``frequency_unit``, ``effective_averages``
        ``n_d``, ``random_error = 1/sqrt(n_d)``, ``resolution``. The DC bin (and
        the Nyquist bin of an even segment) has half the degrees of freedom: its
        bounds use ``n_d``, not ``2 n_d``, and its random error is ``sqrt(2)`` larger.

    Raises
    ------
    RecordError
        NaN or inf samples, non-uniform ``times``, or a record shorter than one
        segment of the asked resolution.
    """
    welch = _welch_options("psd", options)
    frequency_unit = welch["frequency_unit"]
    psd_units = units.spectrum(quantity_unit, frequency_unit)
    omega, s, attrs = _welch((_check_record(record),), sample_rate, psd_units, welch)
    nd = attrs["effective_averages"]
    # DC (and an even segment's Nyquist) bin of real data: chi-square with half the
    # degrees of freedom of the other bins (its periodogram has no imaginary part)
    dof = np.full(s.shape, 2.0 * nd)
    dof[0] = nd
    if attrs["segment_length"] % 2 == 0:
        dof[-1] = nd
    lower, upper = _chi2_bounds(s, dof, confidence)
    attrs["confidence"] = confidence
    attrs["quantity_unit"] = quantity_unit
    return xr.DataArray(
        s,
        dims=("omega",),
        coords={
            "omega": ("omega", omega, units.frequency_attrs(frequency_unit)),
            "lower": ("omega", lower, {"units": units.spectrum(quantity_unit, frequency_unit)}),
            "upper": ("omega", upper, {"units": units.spectrum(quantity_unit, frequency_unit)}),
        },
        name="psd",
        attrs=attrs,
    )


def _chi2_bounds(
    s: np.ndarray, dof: np.ndarray, confidence: float
) -> tuple[np.ndarray, np.ndarray]:
    """Chi-square bounds ``dof S / chi2(1 -+ alpha/2, dof)`` (Bendat & Piersol eq. 8.159)."""
    level = check_number(
        "confidence", confidence, minimum=0.0, maximum=1.0, minimum_open=True, maximum_open=True
    )
    alpha = 1.0 - level
    import scipy.stats

    lower = dof * s / scipy.stats.chi2.ppf(1.0 - alpha / 2.0, dof)
    upper = dof * s / scipy.stats.chi2.ppf(alpha / 2.0, dof)
    return lower, upper


def csd(
    x: object, y: object, sample_rate: float | None, **options: Unpack[WelchOptions]
) -> xr.DataArray:
    """Two-sided cross-spectrum ``S_xy(omega) = E[X*(omega) Y(omega)]`` (eq. 2.1.6, 2.1.11).

    Built on ``scipy.signal.csd`` (same conjugation order); given at ``omega >= 0``,
    with ``S_xy(-omega) = conj(S_xy(omega))``.

    Parameters
    ----------
    x, y : array_like
        Records of equal shape (1-D, or 2-D realisations x time, pooled).
    sample_rate : float
        Samples per unit time (None if ``times`` given).
    **options
        :class:`WelchOptions`, as for :func:`psd`.

    Returns
    -------
    xarray.DataArray
        Complex, over ``omega``, attrs as :func:`psd` (``random_error`` is that of
        the magnitude at unit coherence, ``1/sqrt(n_d)``; Bendat & Piersol eq. 9.32
        gives ``1/(|gamma| sqrt(n_d))`` in general).
    """
    xa, ya = _check_record(x, "x"), _check_record(y, "y")
    if xa.shape != ya.shape:
        raise RecordError(f"x and y must have the same shape; got {xa.shape} and {ya.shape}")
    welch = _welch_options("csd", options)
    unit = units.spectrum("1", welch["frequency_unit"])
    omega, s, attrs = _welch((xa, ya), sample_rate, unit, welch)
    return xr.DataArray(
        s, dims=("omega",), name="csd", attrs=attrs,
        coords={"omega": ("omega", omega, units.frequency_attrs(welch["frequency_unit"]))},
    )


def coherence(
    x: object, y: object, sample_rate: float | None, **options: Unpack[WelchOptions]
) -> xr.DataArray:
    """Magnitude-squared coherence ``|S_xy|^2 / (S_xx S_yy)`` (pooled over realisations).

    Parameters
    ----------
    x, y : array_like
        Records of equal shape.
    sample_rate : float
        As for :func:`csd`, with the same ``**options``.
    **options
        :class:`WelchOptions`.

    Returns
    -------
    xarray.DataArray
        Over ``omega``, with coordinate ``random_error`` = Bendat & Piersol eq. 9.73,
        ``sqrt(2) (1 - gamma^2) / (|gamma| sqrt(n_d))``.
    """
    _welch_options("coherence", options)  # an unknown keyword names this function
    sxy = csd(x, y, sample_rate, **options)
    sxx = psd(x, sample_rate, **options)
    syy = psd(y, sample_rate, **options)
    with np.errstate(invalid="ignore", divide="ignore"):
        gamma2 = np.abs(sxy.values) ** 2 / (sxx.values * syy.values)
        nd = sxy.attrs["effective_averages"]
        err = math.sqrt(2.0) * (1.0 - gamma2) / (np.sqrt(gamma2) * math.sqrt(nd))
    attrs = {**sxy.attrs, "units": units.DIMENSIONLESS}
    attrs.pop("sides")
    return xr.DataArray(
        gamma2,
        dims=("omega",),
        coords={"omega": ("omega", sxy.omega.values, dict(sxy.omega.attrs)),
                "random_error": ("omega", err, {"units": units.DIMENSIONLESS})},
        name="coherence",
        attrs=attrs,
    )
