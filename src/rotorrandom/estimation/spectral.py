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

import math
from typing import Literal

import numpy as np
import scipy.signal
import scipy.stats
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import InputError, RecordError
from rotorrandom.estimation._records import _check_rate, _check_record
from rotorrandom.spectra._checks import _FREQUENCY_UNITS, FrequencyUnit, _check_option, _positive

__all__ = ["coherence", "csd", "effective_averages", "psd"]

Detrend = Literal["constant", "linear", False]
_DETRENDS: tuple[object, ...] = ("constant", "linear", False)


# ----------------------------------------------------------------------- Welch setup
def _segment_length(n: int, fs: float, resolution: float | None, segment_length: int | None) -> int:
    if resolution is not None and segment_length is not None:
        raise InputError("give resolution or segment_length, not both")
    if resolution is not None:
        res = _positive("resolution", resolution)
        nseg = math.ceil(2.0 * math.pi * fs / res - 1e-9)
    elif segment_length is not None:
        nseg = int(segment_length)
        if nseg != segment_length or nseg < 2:
            raise InputError(f"segment_length={segment_length!r} must be an integer >= 2")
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
    try:
        ov = float(overlap)
    except (TypeError, ValueError):
        ov = math.nan
    if not 0.0 <= ov < 1.0:
        raise InputError(f"overlap={overlap!r} must be a number in [0, 1)")
    return math.floor(ov * nseg)


def _window(window: object, length: int) -> np.ndarray:
    """``scipy.signal.get_window(window, length)``, with InputError for an unknown window."""
    try:
        return scipy.signal.get_window(window, length)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"window={window!r} is not a scipy.signal.get_window window ({exc})"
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
    k = int(n_segments)
    if k != n_segments or k < 1:
        raise InputError(f"n_segments={n_segments!r} must be an integer >= 1")
    total = 1.0
    energy = float(np.sum(w**2))
    for j in range(1, k):  # only lags with overlap contribute (a few terms)
        shift = j * step
        if shift >= segment_length:
            break
        rho = float(np.sum(w[: segment_length - shift] * w[shift:])) / energy
        total += 2.0 * (1.0 - j / k) * rho**2
    return k / total


def _welch_setup(x: np.ndarray, fs: float, resolution, segment_length, overlap, window) -> dict:
    nseg = _segment_length(x.shape[-1], fs, resolution, segment_length)
    nover = _overlap_samples(nseg, overlap)
    _window(window, nseg)  # an unknown window is an InputError before scipy sees it
    k = 1 + (x.shape[-1] - nseg) // (nseg - nover)
    return {"nperseg": nseg, "noverlap": nover, "segments": k}


def _two_sided(f: np.ndarray, g: np.ndarray, nseg: int) -> np.ndarray:
    """scipy one-sided per Hz -> two-sided per rad (DC and even Nyquist not doubled)."""
    factor = np.full(f.shape, 1.0 / (4.0 * np.pi))
    factor[0] = 1.0 / (2.0 * np.pi)
    if nseg % 2 == 0:
        factor[-1] = 1.0 / (2.0 * np.pi)
    return g * factor


def _attrs(
    frequency_unit: str,
    units: str,
    setup: dict,
    window: str,
    fs: float,
    nd: float,
    detrend: object,
    rows: int,
) -> dict:
    return {
        "sides": "two",
        "frequency_unit": frequency_unit,
        "units": units,
        "estimator": "Welch (scipy.signal), converted to two-sided in omega",
        "window": window,
        "detrend": str(detrend),
        "segment_length": setup["nperseg"],
        "overlap_samples": setup["noverlap"],
        "segments_per_record": setup["segments"],
        "records": rows,
        "sample_rate": fs,
        "resolution": 2.0 * math.pi * fs / setup["nperseg"],
        "effective_averages": nd,
        "random_error": 1.0 / math.sqrt(nd),
    }


def _check_detrend(detrend: object) -> object:
    if detrend not in _DETRENDS:
        raise InputError(
            f"detrend={detrend!r} is not allowed; allowed: 'constant', 'linear', False"
        )
    return detrend


# ----------------------------------------------------------------------- spectra
def psd(
    record: object,
    sample_rate: float | None,
    *,
    resolution: float | None = None,
    segment_length: int | None = None,
    window: str = "hann",
    overlap: float = 0.5,
    detrend: Detrend = "constant",
    confidence: float = 0.95,
    times: object = None,
    frequency_unit: FrequencyUnit = "rad/s",
    quantity_unit: str = "1",
) -> xr.DataArray:
    """Two-sided PSD in angular frequency from a sampled record (Welch).

    Parameters
    ----------
    record : array_like
        1-D, or 2-D ``(realisations, time)`` pooled into one estimate.
    sample_rate : float
        Samples per unit time (per second, or per radian of azimuth). May be None
        when ``times`` are given.
    resolution : float, optional
        Wanted frequency spacing ``d omega`` (rad per unit time); sets the segment
        length ``ceil(2 pi fs / d omega)``. Alternatively ``segment_length`` (samples);
        default 256 as in ``scipy.signal.welch``.
    segment_length : int, optional
        Samples per Welch segment (default 256, as scipy).
    window : str
        Window name for ``scipy.signal.get_window`` (default ``"hann"``, as scipy).
    overlap : float
        Fraction of a segment shared with the next, in [0, 1) (default 0.5, as scipy).
    detrend : {"constant", "linear", False}
        Per-segment detrending, as in scipy.
    confidence : float
        Level of the chi-square bounds (Bendat & Piersol eq. 8.159).
    times : array_like, optional
        Sample times; they must be uniform (else :class:`RecordError`).
    frequency_unit : {"rad/s", "per rev"}
        Label of the angular frequency.
    quantity_unit : str
        Unit of the recorded quantity, for the ``units`` attr.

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
    x = _check_record(record)
    fs = _check_rate(sample_rate, times, x.shape[-1])
    _check_detrend(detrend)
    _check_option("frequency_unit", frequency_unit, _FREQUENCY_UNITS)
    setup = _welch_setup(x, fs, resolution, segment_length, overlap, window)
    f, g = scipy.signal.welch(
        x,
        fs=fs,
        window=window,
        nperseg=setup["nperseg"],
        noverlap=setup["noverlap"],
        detrend=detrend,
        axis=-1,
    )
    s = _two_sided(f, g.mean(axis=0), setup["nperseg"])
    nd = x.shape[0] * effective_averages(
        setup["segments"], setup["nperseg"], setup["noverlap"], window
    )
    # DC (and an even segment's Nyquist) bin of real data: chi-square with half the
    # degrees of freedom of the other bins (its periodogram has no imaginary part)
    dof = np.full(s.shape, 2.0 * nd)
    dof[0] = nd
    if setup["nperseg"] % 2 == 0:
        dof[-1] = nd
    lower, upper = _chi2_bounds(s, dof, confidence)
    omega = 2.0 * np.pi * f
    attrs = _attrs(
        frequency_unit,
        units.spectrum(quantity_unit, frequency_unit),
        setup,
        window,
        fs,
        nd,
        detrend,
        x.shape[0],
    )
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
    if not 0.0 < float(confidence) < 1.0:
        raise InputError(f"confidence={confidence!r} must be in (0, 1)")
    alpha = 1.0 - float(confidence)
    lower = dof * s / scipy.stats.chi2.ppf(1.0 - alpha / 2.0, dof)
    upper = dof * s / scipy.stats.chi2.ppf(alpha / 2.0, dof)
    return lower, upper


def csd(
    x: object,
    y: object,
    sample_rate: float | None,
    *,
    resolution: float | None = None,
    segment_length: int | None = None,
    window: str = "hann",
    overlap: float = 0.5,
    detrend: Detrend = "constant",
    times: object = None,
    frequency_unit: FrequencyUnit = "rad/s",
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
    resolution : float, optional
        Frequency spacing ``d omega`` (rad per unit time); or ``segment_length``.
    segment_length : int, optional
        Samples per Welch segment (default 256, as scipy).
    window : str
        Window name for ``scipy.signal.get_window``.
    overlap : float
        Fraction of a segment shared with the next, in [0, 1).
    detrend : {"constant", "linear", False}
        Per-segment detrending, as in scipy.
    times : array_like, optional
        Sample times, checked for uniform spacing.
    frequency_unit : {"rad/s", "per rev"}
        Label of the angular frequency.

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
    fs = _check_rate(sample_rate, times, xa.shape[-1])
    _check_detrend(detrend)
    _check_option("frequency_unit", frequency_unit, _FREQUENCY_UNITS)
    setup = _welch_setup(xa, fs, resolution, segment_length, overlap, window)
    f, g = scipy.signal.csd(
        xa,
        ya,
        fs=fs,
        window=window,
        nperseg=setup["nperseg"],
        noverlap=setup["noverlap"],
        detrend=detrend,
        axis=-1,
    )
    s = _two_sided(f, g.mean(axis=0), setup["nperseg"])
    nd = xa.shape[0] * effective_averages(
        setup["segments"], setup["nperseg"], setup["noverlap"], window
    )
    attrs = _attrs(
        frequency_unit, units.spectrum("1", frequency_unit), setup, window, fs, nd, detrend,
        xa.shape[0],
    )
    return xr.DataArray(
        s, dims=("omega",), name="csd", attrs=attrs,
        coords={"omega": ("omega", 2.0 * np.pi * f, units.frequency_attrs(frequency_unit))},
    )


def coherence(
    x: object,
    y: object,
    sample_rate: float | None,
    *,
    resolution: float | None = None,
    segment_length: int | None = None,
    window: str = "hann",
    overlap: float = 0.5,
    detrend: Detrend = "constant",
    times: object = None,
    frequency_unit: FrequencyUnit = "rad/s",
) -> xr.DataArray:
    """Magnitude-squared coherence ``|S_xy|^2 / (S_xx S_yy)`` (pooled over realisations).

    Parameters
    ----------
    x, y : array_like
        Records of equal shape.
    sample_rate : float
        Samples per unit time (None if ``times`` given).
    resolution : float, optional
        Frequency spacing ``d omega`` (rad per unit time); or ``segment_length``.
    segment_length : int, optional
        Samples per Welch segment (default 256, as scipy).
    window : str
        Window name for ``scipy.signal.get_window``.
    overlap : float
        Fraction of a segment shared with the next, in [0, 1).
    detrend : {"constant", "linear", False}
        Per-segment detrending, as in scipy.
    times : array_like, optional
        Sample times, checked for uniform spacing.
    frequency_unit : {"rad/s", "per rev"}
        Label of the angular frequency.

    Returns
    -------
    xarray.DataArray
        Over ``omega``, with coordinate ``random_error`` = Bendat & Piersol eq. 9.73,
        ``sqrt(2) (1 - gamma^2) / (|gamma| sqrt(n_d))``.
    """
    kw = {
        "resolution": resolution,
        "segment_length": segment_length,
        "window": window,
        "overlap": overlap,
        "detrend": detrend,
        "times": times,
        "frequency_unit": frequency_unit,
    }
    sxy = csd(x, y, sample_rate, **kw)
    sxx = psd(x, sample_rate, **kw)
    syy = psd(y, sample_rate, **kw)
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
