"""Streaming statistics of simulated records, accumulated block by block.

A :class:`StreamingStatistics` takes one block of a simulation at a time,
``update(y)`` with ``y`` of shape ``(realization, output, time)`` covering whole
revolutions, and keeps per-realisation sums only: the memory does not grow with
the record length, and the result does not depend on how the record was cut into
blocks. Blocks of realisations are combined with :func:`combine` (concatenation
in block order, so the numbers do not depend on which worker ran which block).

Quantities (all per realisation, then averaged over the ensemble with the
standard error ``std / sqrt(R)`` of the mean over the R independent
realisations):

- time-averaged PSD: Welch's method (``scipy.signal.welch``, Hann window, 50 %
  overlap, no detrending because the processes are zero-mean), segments taken
  across block boundaries; converted to this package's convention, two-sided in
  omega (``S_omega = S_f / (2 pi)``);
- variance by azimuth: mean square at each of the ``steps_per_rev`` azimuths;
- time-averaged variance: mean square over the whole record (the mean is known
  to be zero and is not subtracted);
- level up-crossings (``y[k] < a <= y[k+1]``, counted across block boundaries)
  and their rate per unit time;
- extreme values: maximum and minimum of each output over each record.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.units import frequency_attrs
from rotorrandom.units import rate as rate_unit

__all__ = ["StatisticsConfig", "StreamingStatistics", "combine", "ensemble_dataset"]


@dataclass(frozen=True)
class StatisticsConfig:
    """What to accumulate.

    Attributes
    ----------
    steps_per_rev : int
        Samples per revolution (sample rate ``steps_per_rev / (2 pi)`` per unit azimuth).
    segment_revolutions : int
        Welch segment length in revolutions (frequency resolution 1/segment_revolutions per rev).
    levels : tuple of float
        Levels for up-crossing counts (output units).
    """

    steps_per_rev: int
    segment_revolutions: int = 16
    levels: tuple[float, ...] = (0.0,)

    @property
    def nperseg(self) -> int:
        """Welch segment length in samples."""
        return self.segment_revolutions * self.steps_per_rev

    @property
    def sample_rate(self) -> float:
        """Samples per unit time (per radian of azimuth)."""
        return self.steps_per_rev / (2 * np.pi)


@dataclass
class StreamingStatistics:
    """Per-realisation sums of one block of realisations (see module docstring)."""

    config: StatisticsConfig
    realizations: int
    outputs: int
    samples: int = 0
    segments: int = 0
    sum_square: np.ndarray = field(init=False)
    azimuth_sum_square: np.ndarray = field(init=False)
    periodogram_sum: np.ndarray = field(init=False)
    upcrossings: np.ndarray = field(init=False)
    maximum: np.ndarray = field(init=False)
    minimum: np.ndarray = field(init=False)
    _tail: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        r, p, cfg = self.realizations, self.outputs, self.config
        self.sum_square = np.zeros((r, p))
        self.azimuth_sum_square = np.zeros((r, cfg.steps_per_rev, p))
        # one-sided Welch sums (real records: the two-sided periodogram is its mirror)
        self.periodogram_sum = np.zeros((r, p, cfg.nperseg // 2 + 1))
        self.upcrossings = np.zeros((r, len(cfg.levels), p), dtype=np.int64)
        self.maximum = np.full((r, p), -np.inf)
        self.minimum = np.full((r, p), np.inf)
        self._tail = np.zeros((r, p, 0))  # (realization, output, time), time contiguous

    def update(self, y: np.ndarray) -> None:
        """Add a block ``y (realization, output, time)`` of whole revolutions.

        Parameters
        ----------
        y : ndarray
            The next samples of every realisation; ``time`` a multiple of steps_per_rev
            (contiguous along time: every reduction, and scipy.signal.welch, works
            along the last axis).
        """
        cfg = self.config
        steps = cfg.steps_per_rev
        if y.ndim != 3 or y.shape[:2] != (self.realizations, self.outputs) or y.shape[2] % steps:
            raise InputError(
                f"y: shape {y.shape}; allowed is ({self.realizations}, {self.outputs}, k * {steps})"
            )
        self.samples += y.shape[2]
        square = y * y
        self.sum_square += square.sum(axis=-1)
        by_azimuth = square.reshape(self.realizations, self.outputs, -1, steps).sum(axis=2)
        self.azimuth_sum_square += np.swapaxes(by_azimuth, 1, 2)
        np.maximum(self.maximum, y.max(axis=-1), out=self.maximum)
        np.minimum(self.minimum, y.min(axis=-1), out=self.minimum)
        self._count_crossings(y)
        self._welch(y)

    def _count_crossings(self, y: np.ndarray) -> None:
        joined = np.concatenate([self._tail[..., -1:], y], axis=-1) if self._tail.size else y
        for i, level in enumerate(self.config.levels):
            crossing = (joined[..., :-1] < level) & (joined[..., 1:] >= level)
            self.upcrossings[:, i, :] += np.count_nonzero(crossing, axis=-1)

    def _welch(self, y: np.ndarray) -> None:
        cfg = self.config
        nperseg, hop = cfg.nperseg, cfg.nperseg // 2
        buffer = np.concatenate([self._tail, y], axis=-1) if self._tail.size else y
        length = buffer.shape[-1]
        count = (length - nperseg) // hop + 1 if length >= nperseg else 0
        if count > 0:
            import scipy.signal  # here: the package imports this module on every command

            _, mean_periodogram = scipy.signal.welch(
                buffer[..., : nperseg + (count - 1) * hop],
                fs=cfg.sample_rate,
                window="hann",
                nperseg=nperseg,
                noverlap=nperseg - hop,
                detrend=False,
                return_onesided=True,
                scaling="density",
                axis=-1,
            )
            self.periodogram_sum += mean_periodogram * count
            self.segments += count
            buffer = buffer[..., count * hop :]
        # what the next segment needs; it ends with y's last sample (for crossings)
        self._tail = buffer.copy()


def combine(blocks: Sequence[StreamingStatistics]) -> StreamingStatistics:
    """Concatenate blocks of realisations (in the given order) into one.

    Parameters
    ----------
    blocks : sequence of StreamingStatistics
        Same config, same record length.

    Returns
    -------
    StreamingStatistics
    """
    first = blocks[0]
    if any(b.samples != first.samples or b.config != first.config for b in blocks):
        raise InputError("blocks: all blocks must have the same config and record length")
    out = StreamingStatistics(first.config, sum(b.realizations for b in blocks), first.outputs)
    out.samples, out.segments = first.samples, first.segments
    for name in ("sum_square", "azimuth_sum_square", "periodogram_sum", "upcrossings",
                 "maximum", "minimum"):
        setattr(out, name, np.concatenate([getattr(b, name) for b in blocks]))
    out._tail = np.zeros((out.realizations, out.outputs, 0))
    return out


def _mean_and_error(per_realization: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    count = per_realization.shape[0]
    mean = per_realization.mean(axis=0)
    error = per_realization.std(axis=0, ddof=1) / np.sqrt(count) if count > 1 else mean * np.nan
    return mean, error


def ensemble_dataset(
    stats: StreamingStatistics, output_names: Sequence[str], attrs: dict | None = None
) -> xr.Dataset:
    """Ensemble averages and their standard errors as an xarray Dataset.

    Parameters
    ----------
    stats : StreamingStatistics
        All realisations (after :func:`combine`).
    output_names : sequence of str
        Labels of the outputs.
    attrs : dict, optional
        Dataset attrs to add.

    Returns
    -------
    xarray.Dataset
        ``variance``, ``variance_standard_error`` (output); ``variance_by_azimuth``
        and its standard error (azimuth, output); ``psd`` and ``psd_standard_error``
        (omega, output; two-sided in omega, per rev); ``upcrossings`` (level,
        output) totals, ``crossing_rate`` and its standard error (per unit time);
        ``maximum``, ``minimum`` (realization, output).
    """
    cfg = stats.config
    if stats.segments == 0:
        raise InputError(
            f"revolutions: the record is shorter than one Welch segment "
            f"({cfg.segment_revolutions} revolutions); simulate more revolutions or "
            "use a smaller segment_revolutions"
        )
    revolutions = stats.samples // cfg.steps_per_rev
    duration = 2 * np.pi * revolutions
    variance, variance_se = _mean_and_error(stats.sum_square / stats.samples)
    azimuth_var, azimuth_se = _mean_and_error(stats.azimuth_sum_square / revolutions)
    # two-sided from scipy's one-sided density (halved except at 0 and Nyquist), and
    # per (cycle per unit time) -> per (rad per unit time): divide by 2 pi.
    bins = np.fft.fftshift(np.fft.fftfreq(cfg.nperseg, 1.0 / cfg.nperseg)).astype(int)
    one_sided = np.abs(bins)
    nyquist = (one_sided == cfg.nperseg // 2) & (cfg.nperseg % 2 == 0)
    scale = np.where((one_sided == 0) | nyquist, 1.0, 0.5)
    mean_periodogram = stats.periodogram_sum[..., one_sided] / stats.segments
    per_real_psd = np.swapaxes(mean_periodogram * scale, 1, 2) / (2 * np.pi)
    psd, psd_se = _mean_and_error(per_real_psd)
    omega = 2 * np.pi * bins * cfg.sample_rate / cfg.nperseg
    rate, rate_se = _mean_and_error(stats.upcrossings / duration)
    units = {"sides": "two", "frequency_unit": "per rev"}
    azimuth = 2 * np.pi * np.arange(cfg.steps_per_rev) / cfg.steps_per_rev
    return xr.Dataset(
        {
            "variance": (("output",), variance, {"long_name": "time-averaged variance"}),
            "variance_standard_error": (("output",), variance_se),
            "variance_by_azimuth": (("azimuth", "output"), azimuth_var),
            "variance_by_azimuth_standard_error": (("azimuth", "output"), azimuth_se),
            "psd": (("omega", "output"), psd, {**units, "method": "welch, hann, 50 % overlap"}),
            "psd_standard_error": (("omega", "output"), psd_se, units),
            "upcrossings": (("level", "output"), stats.upcrossings.sum(axis=0)),
            "crossing_rate": (("level", "output"), rate, {"units": rate_unit("per rev"),
                              "long_name": "up-crossing rate [per rad of azimuth]"}),
            "crossing_rate_standard_error": (("level", "output"), rate_se),
            "maximum": (("realization", "output"), stats.maximum),
            "minimum": (("realization", "output"), stats.minimum),
        },
        coords={
            "output": list(output_names),
            "omega": ("omega", omega, frequency_attrs("per rev")),
            "azimuth": ("azimuth", azimuth, {"units": "rad"}),
            "level": list(cfg.levels),
            "realization": np.arange(stats.realizations),
        },
        attrs={
            **units,
            "realizations": stats.realizations,
            "revolutions": revolutions,
            "steps_per_rev": cfg.steps_per_rev,
            "welch_segments_per_realization": stats.segments,
            "frequency_resolution": 1.0 / cfg.segment_revolutions,
            **(attrs or {}),
        },
    )
