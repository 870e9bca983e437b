"""Record-length planning: the record that gives a Welch PSD of wanted error and resolution.

Bendat & Piersol, *Random Data*, 4th ed. (2010): random error ``1/sqrt(n_d)``
(eq. 8.158) with Welch's overlap correction (:func:`effective_averages`), and the
resolution bias at a resonance (eq. 8.141).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from rotorrandom.estimation.spectral import _overlap_samples, _window, effective_averages
from rotorrandom.quantities import check_number

__all__ = ["RecordPlan", "plan_record"]


@dataclass(frozen=True)
class RecordPlan:
    """Record length and resolution that give a wanted random error (Welch PSD).

    Made by :func:`plan_record`. Durations in time units, resolutions in rad per
    unit time; ``segment_length`` and ``record_length`` in samples when a sample rate
    was given.

    Attributes
    ----------
    random_error : float
        Achieved ``1/sqrt(n_d)`` (at most the wanted one).
    resolution : float
        ``d omega``.
    segment_duration : float
        ``2 pi / d omega``.
    segments : int
        Welch segments ``K``.
    effective_averages : float
        ``n_d`` with the overlap correction.
    record_duration : float
        Total record length.
    noise_bandwidth : float
        Equivalent noise bandwidth of the window (rad per unit time).
    segment_length, record_length : int or None
        In samples.
    resolution_bias : float or None
        ``-(1/3)(B_e/B_r)^2`` at a peak of half-power bandwidth ``B_r``.
    """

    random_error: float
    resolution: float
    segment_duration: float
    segments: int
    effective_averages: float
    record_duration: float
    noise_bandwidth: float
    segment_length: int | None
    record_length: int | None
    resolution_bias: float | None

    def as_dict(self) -> dict:
        """The plan as a plain dict.

        Returns
        -------
        dict
        """
        return asdict(self)


def plan_record(
    random_error: float,
    resolution: float,
    sample_rate: float | None = None,
    *,
    overlap: float = 0.5,
    window: str = "hann",
    peak_bandwidth: float | None = None,
) -> RecordPlan:
    """What record gives a PSD estimate of a wanted random error and resolution.

    Bendat & Piersol (2010): the normalised random error is ``1/sqrt(n_d)``
    (eq. 8.158), so ``n_d >= 1/epsilon_r^2``; with Welch overlap the number of
    segments ``K`` is the smallest with :func:`effective_averages` ``>= n_d``. Each
    segment lasts ``2 pi / resolution``; the record ``T_seg (1 + (K-1)(1 - overlap))``.
    The resolution bias at a resonance of half-power bandwidth ``B_r`` is
    ``epsilon_b ~ -(1/3)(B_e / B_r)^2`` (eq. 8.141) with ``B_e`` the window's
    equivalent noise bandwidth (1.5 ``d omega`` for Hann).

    Parameters
    ----------
    random_error : float
        Wanted ``epsilon_r`` in (0, 1).
    resolution : float
        Frequency spacing ``d omega`` (rad per unit time).
    sample_rate : float, optional
        If given, sample counts are returned too (else 1024 samples per segment
        are assumed for the window's overlap correlation).
    overlap : float
        Welch overlap fraction.
    window : str
        Window name.
    peak_bandwidth : float, optional
        Half-power bandwidth (rad per unit time) of the sharpest peak expected.

    Returns
    -------
    RecordPlan
    """
    eps = check_number(
        "random_error", random_error, minimum=0.0, maximum=1.0, minimum_open=True, maximum_open=True
    )
    res = check_number("resolution", resolution, minimum=0.0, minimum_open=True)
    t_seg = 2.0 * math.pi / res
    if sample_rate is None:
        nper = 1024
    else:
        fs = check_number("sample_rate", sample_rate, minimum=0.0, minimum_open=True)
        nper = max(2, math.ceil(t_seg * fs - 1e-9))
    if peak_bandwidth is not None:
        peak_bandwidth = check_number(
            "peak_bandwidth", peak_bandwidth, minimum=0.0, minimum_open=True
        )
    nover = _overlap_samples(nper, overlap)
    need = 1.0 / eps**2
    k = max(1, math.ceil(need))
    while effective_averages(k, nper, nover, window) < need:  # overlap costs a few %
        k += 1
    w = _window(window, nper)
    enbw = nper * float(np.sum(w**2)) / float(np.sum(w)) ** 2  # in bins
    step = 1.0 - nover / nper
    duration = t_seg * (1.0 + (k - 1) * step)
    bias = None if peak_bandwidth is None else -((enbw * res / float(peak_bandwidth)) ** 2) / 3.0
    return RecordPlan(
        random_error=1.0 / math.sqrt(effective_averages(k, nper, nover, window)),
        resolution=res,
        segment_duration=t_seg,
        segments=k,
        effective_averages=effective_averages(k, nper, nover, window),
        record_duration=duration,
        noise_bandwidth=enbw * res,
        segment_length=None if sample_rate is None else nper,
        record_length=None if sample_rate is None else nper + (k - 1) * (nper - nover),
        resolution_bias=bias,
    )
