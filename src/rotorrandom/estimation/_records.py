"""Checks of sampled records and of their sample rate, shared by every estimator.

Records are 1-D or 2-D with time on the last axis; a 2-D record is a set of
independent realisations of one process (rows), pooled into one estimate. A bad
record (complex, NaN/inf, non-uniform ``times``) is a
:class:`~rotorrandom.errors.RecordError`; a bad sample rate an
:class:`~rotorrandom.errors.InputError`.
"""

from __future__ import annotations

import math

import numpy as np

from rotorrandom.errors import InputError, RecordError
from rotorrandom.quantities import check_number


def _check_record(record: object, name: str = "record") -> np.ndarray:
    if np.iscomplexobj(record):
        raise RecordError(f"{name} is complex; records must be real-valued")
    try:
        x = np.asarray(record, dtype=float)
    except (TypeError, ValueError):
        raise RecordError(f"{name} must be a real numeric array") from None
    if x.ndim not in (1, 2):
        raise RecordError(f"{name} must be 1-D or 2-D (realisations, time); got {x.ndim}-D")
    if x.shape[-1] < 2:
        raise RecordError(f"{name} has {x.shape[-1]} samples; need at least 2")
    bad = ~np.isfinite(x)
    if bad.any():
        first = np.unravel_index(np.argmax(bad), x.shape)
        raise RecordError(
            f"{name} contains {int(bad.sum())} NaN/inf samples (first at index "
            f"{tuple(map(int, first))}); remove or fill them before estimating"
        )
    return np.atleast_2d(x)


def _check_rate(sample_rate: object, times: object, n: int) -> float:
    fs = None
    if sample_rate is not None:
        fs = check_number("sample_rate", sample_rate, minimum=0.0, minimum_open=True)
    if times is None:
        if fs is None:
            raise InputError(
                "sample_rate is required (samples per unit time) unless times are given"
            )
        return fs
    t = np.asarray(times, dtype=float).reshape(-1)
    if t.size != n:
        raise RecordError(f"times has {t.size} values but the record has {n} samples")
    if not np.all(np.isfinite(t)):
        raise RecordError("times contains NaN or inf")
    dt = np.diff(t)
    step = float(np.median(dt))
    if step <= 0 or np.max(np.abs(dt - step)) > 1e-6 * step:
        worst = int(np.argmax(np.abs(dt - step)))
        raise RecordError(
            f"times are not uniformly spaced (step {dt[worst]!r} at index {worst}, median "
            f"{step!r}); resample to a uniform grid first"
        )
    if fs is not None and not math.isclose(1 / step, fs, rel_tol=1e-6):
        raise RecordError(
            f"sample_rate = {sample_rate!r} disagrees with the times (1/step = {1 / step!r})"
        )
    return 1.0 / step
