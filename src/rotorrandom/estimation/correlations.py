"""Auto- and cross-correlation of records by FFT (eq. 2.1.13).

``R_xy(tau) = E[x(t) y(t + tau)]`` as the time average over the record (ergodic),
unbiased or biased, in ``O(N log N)``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.fft
import xarray as xr

from rotorrandom.errors import InputError, RecordError
from rotorrandom.estimation._records import _check_rate, _check_record
from rotorrandom.options import Estimator, check_option
from rotorrandom.quantities import check_number

__all__ = ["correlation"]

"""Normalisation of the correlation estimate: ``1/(N - |k|)`` or ``1/N``."""


def correlation(
    x: object,
    y: object = None,
    sample_rate: float = 1.0,
    *,
    max_lag: float | None = None,
    estimator: Estimator = "unbiased",
    remove_mean: bool = False,
) -> xr.DataArray:
    """Auto- or cross-correlation ``R_xy(tau) = E[x(t) y(t + tau)]`` by FFT (eq. 2.1.13).

    Time average over the record (ergodic): ``R(k dt) = (1/(N - |k|)) sum_n x[n]
    y[n + k]`` (``"unbiased"``) or ``1/N`` (``"biased"``, positive definite), computed
    with zero-padded FFTs in ``O(N log N)``; 2-D records are averaged over rows.

    Parameters
    ----------
    x : array_like
        Record (1-D or 2-D, time last).
    y : array_like, optional
        Second record (default ``x``: autocorrelation).
    sample_rate : float
        Samples per unit time.
    max_lag : float, optional
        Largest ``|tau|`` (time units); default the whole record.
    estimator : {"unbiased", "biased"}
        Normalisation.
    remove_mean : bool
        Subtract each row's mean first (covariance instead of correlation).

    Returns
    -------
    xarray.DataArray
        Over ``lag`` (time units, negative and positive up to ``max_lag``).
    """
    xa = _check_record(x, "x")
    ya = xa if y is None else _check_record(y, "y")
    if xa.shape != ya.shape:
        raise RecordError(f"x and y must have the same shape; got {xa.shape} and {ya.shape}")
    fs = _check_rate(sample_rate, None, xa.shape[-1])
    check_option("estimator", estimator, Estimator)
    if remove_mean:
        xa = xa - xa.mean(axis=-1, keepdims=True)
        ya = ya - ya.mean(axis=-1, keepdims=True)
    n = xa.shape[-1]
    if max_lag is None:
        kmax = n - 1
    else:
        kmax = math.floor(check_number("max_lag", max_lag, minimum=0.0) * fs + 1e-9)
    if not 0 <= kmax <= n - 1:
        raise InputError(f"max_lag = {max_lag!r}: allowed is a number in [0, {(n - 1) / fs!r}]")
    nfft = scipy.fft.next_fast_len(2 * n - 1, real=True)
    fx = scipy.fft.rfft(xa, nfft, axis=-1)
    fy = scipy.fft.rfft(ya, nfft, axis=-1)
    full = scipy.fft.irfft(np.conj(fx) * fy, nfft, axis=-1).mean(axis=0)  # sum_n x[n] y[n+k]
    lags = np.arange(-kmax, kmax + 1)
    r = full[lags % nfft]
    r = r / (n - np.abs(lags)) if estimator == "unbiased" else r / n
    return xr.DataArray(
        r,
        dims=("lag",),
        coords={"lag": lags / fs},
        name="correlation",
        attrs={
            "estimator": estimator,
            "sample_rate": fs,
            "long_name": "R_xy(tau) = E[x(t) y(t + tau)]",
        },
    )
