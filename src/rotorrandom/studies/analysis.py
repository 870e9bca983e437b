"""The ``analyze`` study: a see-saw rotor record analysed, its airload inferred, models judged.

The pipeline of ``rotorrandom analyze``, as one library function:

1. the rotor (Lock number, advance ratio): given as arguments, else the
   record's attrs, else a rig case given explicitly; a foreign record with none
   of these is refused naming what is missing (the packaged rig's values are
   never taken silently). The rig calibration (strain per root moment, probe
   separation, tunnel speed) from the case where the record's attrs do not give
   it (:class:`~rotorrandom.cases.rig.RigCase` computes it); without a case a
   record lacking them is analysed without the estimates that need them;
2. the record analysis, :func:`~rotorrandom.experiment.analysis.analyze_records`;
3. the teeter and root-moment spectra in the band ``2 resolution <= omega <=
   omega_max``, and for each model method the airload spectrum inferred from them
   (:func:`~rotorrandom.experiment.identification.infer_airload_spectrum`) with the
   goodness of its fit;
4. with airload pick-ups in the record (Section 5.1), the responses predicted
   from the measured airload spectra by each method and their goodness of fit
   (:func:`~rotorrandom.experiment.prediction.predict_response`,
   :func:`~rotorrandom.experiment.prediction.goodness_of_fit`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.cases.rig import RigCase, load_rig_case
from rotorrandom.errors import RecordError
from rotorrandom.experiment.analysis import analyze_records
from rotorrandom.experiment.identification import infer_airload_spectrum
from rotorrandom.experiment.prediction import goodness_of_fit, predict_response
from rotorrandom.flapping import TeeterRotor
from rotorrandom.flapping.equation import ADVANCE_RATIO, LOCK_NUMBER
from rotorrandom.options import Repair, TeeterMethod, check_option, choices

__all__ = ["AnalysisStudy", "analysis_study", "without_spectrum_attrs"]

#: Record attributes the case supplies where the record does not.
CALIBRATION = ("strain_per_moment", "probe_separation", "mean_speed")
#: The response spectra of the teeter rotor the inference fits.
OUTPUTS = ("teeter", "root_moment")
#: The measured airload spectra (Section 5.1) the prediction starts from.
AIRLOAD_INPUTS = ("alpha_antisymmetric", "alpha_symmetric")


@dataclass(frozen=True)
class AnalysisStudy:
    """What :func:`analysis_study` returns.

    Parameters
    ----------
    analysis : xarray.Dataset
        :func:`~rotorrandom.experiment.analysis.analyze_records` of the record.
    airloads : dict of str to xarray.Dataset
        Method -> inferred airload spectra
        (:func:`~rotorrandom.experiment.identification.infer_airload_spectrum`).
    fit : xarray.Dataset
        ``chi2_per_dof`` and ``log_spectral_distance_db`` over ``(stage, method,
        output)``; stage ``"inference"`` (fitted against measured response spectra)
        and, with airload pick-ups, ``"prediction"`` (predicted from the measured
        airload spectra); attrs ``lock_number``, ``advance_ratio`` and where each
        came from (``lock_number_source``: "argument", "record" or "case").
    """

    analysis: xr.Dataset
    airloads: dict[str, xr.Dataset]
    fit: xr.Dataset


def _goodness(predicted, measured, dof: float, variance=None) -> tuple[float, float]:
    g = goodness_of_fit(predicted, measured, dof, variance)
    return g["chi2_per_dof"], g["log_spectral_distance_db"]


def analysis_study(
    record: xr.Dataset,
    case: RigCase | str | os.PathLike[str] | None = None,
    *,
    lock_number: float | None = None,
    advance_ratio: float | None = None,
    samples_per_rev: int = 64,
    resolution: float = 0.0625,
    random_error: float = 0.2,
    repair: Repair = "none",
    methods: Sequence[TeeterMethod] = choices(TeeterMethod),
    omega_max: float = 4.0,
    nodes: int = 17,
    seed: int = 0,
    bootstrap: int = 200,
    channels: Mapping[str, str] | None = None,
) -> AnalysisStudy:
    """Analyse a see-saw rotor record, infer its airload spectrum, judge the model methods.

    Parameters
    ----------
    record : xarray.Dataset
        A record (:mod:`rotorrandom.experiment.records`), e.g. from
        :func:`~rotorrandom.experiment.formats.read_records`.
    case : RigCase, path-like or str, optional
        Rig case (e.g. ``"rig"``, the packaged one) giving the rotor (Lock number,
        advance ratio) and calibration where the arguments and the record's attrs
        do not. None: no case; a record without the rotor's values then needs
        ``lock_number`` and ``advance_ratio``.
    lock_number, advance_ratio : float, optional
        The rotor's Lock number and advance ratio; they take precedence over the
        record's attrs and the case.
    samples_per_rev, resolution, random_error, repair
        As for :func:`~rotorrandom.experiment.analysis.analyze_records` (resolution
        [per rev]).
    methods : sequence of {"harmonic", "constant", "averaged"}
        Teeter-rotor model methods of the inference and the prediction.
    omega_max : float
        Upper end of the fitted band and of the hat-function nodes [per rev].
    nodes : int
        Hat-function nodes of the inferred spectrum on ``[0, omega_max]``.
    seed : int
        Bootstrap randomness.
    bootstrap : int
        Parametric bootstrap draws for the 95 % bounds.
    channels : mapping, optional
        Standard channel name -> name in this record.

    Returns
    -------
    AnalysisStudy
    """
    methods = [check_option("method", m, TeeterMethod) for m in methods]
    rig = case if isinstance(case, RigCase) or case is None else load_rig_case(case)
    if rig is not None:
        record = record.assign_attrs(
            {key: getattr(rig, key) for key in CALIBRATION if key not in record.attrs}
        )
    (lock, lock_source), (mu, mu_source) = _rotor_values(
        record, rig, {"lock_number": lock_number, "advance_ratio": advance_ratio}
    )
    analysis = analyze_records(record, samples_per_rev=samples_per_rev, resolution=resolution,
                               random_error=random_error, repair=repair, channels=channels)
    rotor = TeeterRotor(lock, mu)
    omega = analysis["omega"].values
    band = omega[(omega >= 2 * resolution) & (omega <= omega_max)]
    outputs = [v for v in OUTPUTS if v in analysis.data_vars]
    measured = analysis[outputs].sel(omega=band)
    grid = np.linspace(0.0, omega_max, nodes)
    stages = ["inference"]
    if set(AIRLOAD_INPUTS) <= set(analysis.data_vars):
        stages.append("prediction")
    shape = (len(stages), len(methods), len(outputs))
    chi2, lsd = np.full(shape, np.nan), np.full(shape, np.nan)
    airloads = {}
    for j, method in enumerate(methods):
        res = infer_airload_spectrum(measured, rotor, grid, method, rng=seed, bootstrap=bootstrap)
        airloads[method] = res
        for k, name in enumerate(outputs):
            dof = float(measured[name].attrs["dof"])
            chi2[0, j, k], lsd[0, j, k] = _goodness(
                res["fitted"].sel(output=name).values, res["measured"].sel(output=name).values, dof
            )
        if "prediction" in stages:
            pred = predict_response(rotor, analysis[list(AIRLOAD_INPUTS)], band, method)
            for k, name in enumerate(outputs):
                chi2[1, j, k], lsd[1, j, k] = _goodness(
                    pred[name].values, measured[name].values, float(measured[name].attrs["dof"]),
                    pred[f"{name}_variance"].values,
                )
    rotor_attrs = {"rotor_speed": float(analysis.attrs["rotor_speed"]), "lock_number": lock,
                   "advance_ratio": mu}
    airloads = {method: _as_written(res).assign_attrs(rotor_attrs)
                for method, res in airloads.items()}
    dims = ("stage", "method", "output")
    fit = xr.Dataset(
        {
            "chi2_per_dof": (dims, chi2, {"units": "1"}),
            "log_spectral_distance_db": (dims, lsd, {"units": "dB"}),
        },
        coords={"stage": stages, "method": list(methods), "output": outputs},
        attrs={"lock_number": lock, "advance_ratio": mu, "lock_number_source": lock_source,
               "advance_ratio_source": mu_source},
    )
    return AnalysisStudy(analysis=without_spectrum_attrs(analysis), airloads=airloads, fit=fit)


#: Dataset attributes that describe one spectrum; a result holding several spectra (each
#: with its own attrs) does not carry them, so a PSD convention applied to its spectra
#: leaves nothing that says otherwise.
SPECTRUM_ATTRS = ("sides", "frequency_unit", "units", "long_name", "quantity_unit")


def without_spectrum_attrs(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` without the Dataset-level attrs of :data:`SPECTRUM_ATTRS`.

    Parameters
    ----------
    ds : xarray.Dataset

    Returns
    -------
    xarray.Dataset
        A shallow copy; each variable keeps its own ``sides`` and units.
    """
    out = ds.copy()
    out.attrs = {k: v for k, v in ds.attrs.items() if k not in SPECTRUM_ATTRS}
    return out


def _as_written(res: xr.Dataset) -> xr.Dataset:
    """An inferred airload result with every spectrum marked as one, over a frequency coordinate.

    The hat-function nodes become the frequency coordinate ``omega_node``; the output
    spectra ``fitted``/``measured`` and the (white) ``noise_floor``, over ``omega``,
    get the attrs of a two-sided spectrum per rad/rev (their quantity is the teeter
    angle [rad] or the root moment over I_b Omega^2, both of unit 1), so that
    :func:`rotorrandom.spectra.conventions.apply_psd_convention` converts them all.
    """
    res = without_spectrum_attrs(res).rename({"node": "omega_node"})
    res["omega_node"].attrs = {**units.frequency_attrs("per rev"),
                               "long_name": "hat-function nodes of the inferred spectrum "
                               "[per rev]"}
    out = units.spectrum_attrs(units.DIMENSIONLESS, "per rev", long_name=(
        "two-sided output spectral density: teeter [rad^2 per (rad/rev)] or root moment / "
        "(I_b Omega^2) [1 per (rad/rev)]"))
    for name in ("fitted", "measured"):
        res[name].attrs = {**out, "long_name": f"{name} {out['long_name']}"}
    res["noise_floor"] = res["noise_floor"].broadcast_like(res["fitted"]).assign_attrs(
        {**out, "long_name": f"white noise floor, {out['long_name']}"})
    return res


#: The rotor's values the inference needs, with the rule that checks each.
ROTOR = {"lock_number": LOCK_NUMBER, "advance_ratio": ADVANCE_RATIO}


def _rotor_values(
    record: xr.Dataset, rig: RigCase | None, given: Mapping[str, float | None]
) -> list[tuple[float, str]]:
    """Each of :data:`ROTOR` with its source: argument, else record attribute, else case."""
    found, missing = [], []
    for name, quantity in ROTOR.items():
        if given.get(name) is not None:
            found.append((quantity.check(given[name], name), "argument"))
        elif name in record.attrs:
            found.append((quantity.check(record.attrs[name], f"record attribute {name}"),
                          "record"))
        elif rig is not None:
            found.append((float(getattr(rig.rotor, name)), "case"))
        else:
            missing.append(name)
    if missing:
        options = " and ".join(f"--{name.replace('_', '-')}" for name in missing)
        raise RecordError(
            f"the record gives no {' and no '.join(missing)} (record attributes) and no rig "
            f"case was given: give {options} (analysis_study({missing[0]}=...)) or a rig case "
            "(--case, e.g. --case rig for the packaged rig)"
        )
    return found
