"""Level up-crossing counts of records, and their rates with a Poisson standard error.

The sampled counterpart of Rice's crossing rate
(:func:`rotorrandom.spectra.crossing_rate`); the Poisson error follows
Cramer & Leadbetter (1967).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.estimation._records import _check_rate, _check_record

__all__ = ["crossing_counts"]


def crossing_counts(
    record: object, levels: object, sample_rate: float | None = None, *, times: object = None
) -> xr.Dataset:
    """Up-crossings of each level in a record, and their rate with a Poisson error.

    An up-crossing of ``a`` is a pair of consecutive samples with
    ``x[n] < a <= x[n+1]``. Counted for all levels at once in ``O(N log N)``: among
    rising pairs, ``count(a) = #{x[n] < a} - #{x[n+1] < a}``. Rows of a 2-D record
    are pooled (total duration ``rows (N - 1) / fs``).

    The standard error ``sqrt(count) / T`` treats crossings as a Poisson process:
    accurate for high levels (Cramer & Leadbetter 1967), conservative for zero
    crossings, which are more regular than Poisson. Sampling misses crossings between
    samples: the expected sampled count is ``P(x0 < a <= x1)`` per step, which tends
    to Rice's rate as the step shrinks (tested); sample at >= 10 points per period of
    the highest significant frequency.

    Parameters
    ----------
    record : array_like
        1-D, or 2-D ``(realisations, time)``.
    levels : array_like
        Levels ``a``.
    sample_rate : float, optional
        Samples per unit time (or give ``times``).
    times : array_like, optional
        Sample times, checked for uniform spacing.

    Returns
    -------
    xarray.Dataset
        ``count(level)``, ``rate(level)``, ``rate_standard_error(level)``, attrs
        ``duration``.
    """
    x = _check_record(record)
    fs = _check_rate(sample_rate, times, x.shape[-1])
    try:
        a = np.asarray(levels, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"levels = {levels!r}: allowed is an array of real numbers") from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"levels = {levels!r}: allowed is an array of finite real numbers")
    x0, x1 = x[:, :-1].ravel(), x[:, 1:].ravel()
    rising = x0 < x1
    lo, hi = np.sort(x0[rising]), np.sort(x1[rising])
    count = np.searchsorted(lo, a, side="left") - np.searchsorted(hi, a, side="left")
    duration = x.shape[0] * (x.shape[-1] - 1) / fs
    rate = count / duration
    return xr.Dataset(
        {
            "count": ("level", count, {"units": "1"}),
            "rate": ("level", rate, {"long_name": "up-crossings per unit time of the record"}),
            "rate_standard_error": (
                "level",
                np.sqrt(count) / duration,
                {"long_name": "Poisson standard error sqrt(count)/T (per unit time)"},
            ),
        },
        coords={"level": a},
        attrs={"duration": duration, "sample_rate": fs},
    )
