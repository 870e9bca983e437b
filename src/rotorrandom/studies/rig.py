"""The ``rig`` study: records of the virtual Section 5.2 rig and the spectra behind them."""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from rotorrandom.cases.rig import RigCase, load_rig_case
from rotorrandom.experiment.virtual_rig import rig_truth, run_rig
from rotorrandom.studies.analysis import without_spectrum_attrs

__all__ = ["rig_study"]

#: Frequencies of the truth spectra: this many points from 0 to the Nyquist frequency.
TRUTH_POINTS = 1024


def rig_study(
    case: RigCase | str | os.PathLike[str] | None = None,
    *,
    revolutions: int | None = None,
    seed: int | None = None,
) -> tuple[xr.Dataset, xr.Dataset]:
    """Run the virtual rig: its records and the input spectra it used.

    Parameters
    ----------
    case : RigCase, path-like or str, optional
        The rig case, a TOML file, or a packaged case name (default: the packaged
        ``rig`` case, ``rig_default.toml``).
    revolutions, seed : int, optional
        Replace ``[record] revolutions`` / ``seed`` of the case; validated by the
        schema like the file's own values.

    Returns
    -------
    record : xarray.Dataset
        The records of :func:`~rotorrandom.experiment.virtual_rig.run_rig`.
    truth : xarray.Dataset
        :func:`~rotorrandom.experiment.virtual_rig.rig_truth` from 0 to the Nyquist
        frequency of the records (per rev), each spectrum with its own attrs; attrs
        ``rotor_speed`` [rad/s] (to convert it to per Hz).
    """
    rig = case if isinstance(case, RigCase) else load_rig_case(case)
    rig = rig.with_record(revolutions=revolutions, seed=seed)
    record = run_rig(rig)
    nyquist = rig.record.samples_per_rev / 2
    truth = without_spectrum_attrs(rig_truth(rig, np.linspace(0, nyquist, TRUTH_POINTS)))
    truth.attrs["rotor_speed"] = float(record.attrs["rotor_speed"])
    return record, truth
