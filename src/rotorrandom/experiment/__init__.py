"""Section 5 of the report: model tests in turbulent flow.

* :mod:`~rotorrandom.experiment.records` — the record schema and its validation;
* :mod:`~rotorrandom.experiment.formats` — NetCDF, CSV and UFF 58 read and write;
* :mod:`~rotorrandom.experiment.azimuth` — resampling to azimuth from the 1/rev pulse;
* :mod:`~rotorrandom.experiment.inflow` — the rig's turbulence as the hot wires see it;
* :mod:`~rotorrandom.experiment.virtual_rig` — the virtual test rig's records (import
  ``run_rig`` and ``rig_truth`` from there; its case is :mod:`rotorrandom.cases.rig`,
  its rotor :class:`rotorrandom.flapping.TeeterRotor`);
* :mod:`~rotorrandom.experiment.analysis` — spectra, coherence, azimuth statistics;
* :mod:`~rotorrandom.experiment.response_basis` — the model's response to a hat basis
  of the input spectrum;
* :mod:`~rotorrandom.experiment.identification` — airload spectrum from responses;
* :mod:`~rotorrandom.experiment.prediction` — responses predicted from measured inputs,
  goodness of fit.
"""

from __future__ import annotations

from rotorrandom.experiment.analysis import (
    analyze_records,
    azimuth_statistics,
    fit_scale_length,
    record_length_check,
)
from rotorrandom.experiment.azimuth import azimuth_series, pulse_times, to_azimuth
from rotorrandom.experiment.formats import read_records, write_records
from rotorrandom.experiment.identification import infer_airload_spectrum
from rotorrandom.experiment.inflow import hotwire_coherence
from rotorrandom.experiment.prediction import goodness_of_fit
from rotorrandom.experiment.records import make_record, validate_record
from rotorrandom.experiment.response_basis import response_matrix

__all__ = [
    "analyze_records",
    "azimuth_series",
    "azimuth_statistics",
    "fit_scale_length",
    "goodness_of_fit",
    "hotwire_coherence",
    "infer_airload_spectrum",
    "make_record",
    "pulse_times",
    "read_records",
    "record_length_check",
    "response_matrix",
    "to_azimuth",
    "validate_record",
    "write_records",
]
