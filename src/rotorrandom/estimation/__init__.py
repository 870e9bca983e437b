"""Statistics from sampled records: spectra, correlation, level crossings, planning.

Estimates are returned in this package's convention (``DESIGN.md``): spectra
two-sided in angular frequency, given at ``omega >= 0``, with random errors and
confidence bounds after Bendat & Piersol, *Random Data* (2010); the conversion from
scipy's one-sided spectra and the error formulas are stated once, in
:mod:`~rotorrandom.estimation.spectral`.

Records are 1-D or 2-D with time on the last axis; a 2-D record is a set of
independent realisations of one process (rows), pooled into one estimate.

The package, one job a module:

* :mod:`~rotorrandom.estimation._records` — record and sample-rate checks;
* :mod:`~rotorrandom.estimation.spectral` — PSD, CSD, coherence (their shared keywords
  are :class:`WelchOptions`), effective averages, confidence bounds;
* :mod:`~rotorrandom.estimation.correlations` — auto- and cross-correlation;
* :mod:`~rotorrandom.estimation.crossings` — level-crossing counts and rates;
* :mod:`~rotorrandom.estimation.planning` — record length for a wanted error.

Examples
--------
>>> import numpy as np
>>> from rotorrandom.estimation import psd
>>> rng = np.random.default_rng(1)
>>> est = psd(rng.standard_normal(2**14), sample_rate=10.0)
>>> est.attrs["sides"], est.attrs["frequency_unit"]
('two', 'rad/s')
>>> bool(abs(float(est.mean()) * 2 * np.pi * 10.0 - 1) < 0.05)  # white noise: S = 1/omega_s
True
"""

from rotorrandom.estimation.correlations import correlation
from rotorrandom.estimation.crossings import crossing_counts
from rotorrandom.estimation.planning import RecordPlan, plan_record
from rotorrandom.estimation.spectral import (
    WelchOptions,
    coherence,
    csd,
    effective_averages,
    psd,
)

__all__ = [
    "RecordPlan",
    "WelchOptions",
    "coherence",
    "correlation",
    "crossing_counts",
    "csd",
    "effective_averages",
    "plan_record",
    "psd",
]
