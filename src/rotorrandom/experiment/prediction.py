"""Response spectra predicted from measured inputs, and their goodness (Section 5.1).

:func:`predict_response` maps measured input spectra through the model's
:func:`~rotorrandom.experiment.response_basis.response_matrix`, with the variance
the input estimates' random error propagates into the prediction.
:func:`goodness_of_fit` gives the chi-square per degree of freedom of measured
against predicted spectra, with the estimate's own chi-square variance (Bendat &
Piersol, *Random Data*, 4th ed., eq. 8.159; expected value 1 if the prediction
is right), and, as a second number, the log-spectral distance in dB.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.experiment.response_basis import model_io, response_matrix
from rotorrandom.options import IdentificationMethod
from rotorrandom.quantities import check_number
from rotorrandom.units import frequency_attrs

__all__ = ["goodness_of_fit", "predict_response"]


def _dof_of(measured: xr.Dataset, name: str, dof: float | Mapping[str, float] | None) -> float:
    if dof is None:
        value = measured[name].attrs.get("dof")
    elif isinstance(dof, Mapping):
        value = dof.get(name)
    else:
        value = dof
    if value is None or not np.isfinite(float(value)) or float(value) <= 0:
        raise InputError(
            f"dof: no positive equivalent degrees of freedom for {name!r}; give dof= or "
            f"attrs['dof'] on the measured spectrum"
        )
    return float(value)


def predict_response(
    model: Any,
    inputs: xr.Dataset,
    omega: Any,
    method: IdentificationMethod = "harmonic",
) -> xr.Dataset:
    """Response spectra predicted from *measured* input spectra (Section 5.1).

    The measured input PSDs (on their Welch grid from omega = 0) are taken as the
    hat-function interpolant and mapped by :func:`response_matrix`. An estimate
    whose segments had their mean removed (``attrs["detrend"]`` not ``"False"``, as
    :func:`~rotorrandom.experiment.analysis.analyze_records` writes it) is biased
    low in its two lowest bins: with a Hann window the mean removal takes power
    from bins 0 and 1 (about x0.25 and x0.75 for the rig's airload spectrum), and
    the 1/rev modulation carries that error to the response near 1/rev. Those two
    values are therefore replaced by the one at bin 2 (an even spectrum has zero
    slope at omega = 0). The grid must also resolve the input spectrum: a
    spectrum narrower than a few bins is not a hat interpolant of its estimate
    (the prediction is then biased; choose a finer resolution). No further
    spectral-window smoothing is applied: the input estimate is already smoothed
    by the window, and a frequency shift commutes with that smoothing, so
    ``sum_n |G_n|^2 (K * S_u)(w - n)`` approximates the expected output estimate
    to the extent that ``|G_n|^2`` varies little across one window width.

    Parameters
    ----------
    model : FlappingEquation, TeeterRotor or PeriodicSystem
        The linear rotor model (Section 3 flapping equation, the teeter rotor of
        the Section 5.2 rig, or any periodic system).
    inputs : xarray.Dataset
        One variable per model input over ``omega`` [per rev] starting at 0, each
        with ``attrs["dof"]`` (as :func:`~rotorrandom.experiment.analysis.analyze_records`
        writes them).
    omega : array_like
        Output frequencies [per rev].
    method : {"harmonic", "constant", "report", "averaged"}

    Returns
    -------
    xarray.Dataset
        One variable per model output over ``omega``, and ``<output>_variance``:
        the variance the input estimates' random error (relative ``2/nu`` each,
        frequencies independent) propagates into the prediction.
    """
    names, outputs, _ = model_io(model)
    missing = [n for n in names if n not in inputs.data_vars]
    if missing:
        raise InputError(f"inputs: no measured spectrum for model input(s) {missing}")
    grid = np.asarray(inputs["omega"].values, dtype=float)
    x = np.stack([np.asarray(inputs[n].values, dtype=float) for n in names])  # (m, k)
    for row, n in zip(x, names, strict=True):
        if str(inputs[n].attrs.get("detrend", "False")) != "False" and row.size > 2:
            row[:2] = row[2]  # mean-removal bias of the lowest bins (see above)
    rel = np.array([2.0 / _dof_of(inputs, n, None) for n in names])  # var / S^2
    matrix = response_matrix(model, omega, grid, method).values  # (p, w, m, k)
    pred = np.einsum("pwmk,mk->pw", matrix, x)
    var = np.einsum("pwmk,mk,m->pw", matrix**2, x**2, rel)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    data = {}
    for p, name in enumerate(outputs):
        data[name] = ("omega", pred[p])
        data[f"{name}_variance"] = ("omega", var[p])
    omega_coord = ("omega", w, frequency_attrs("per rev"))
    return xr.Dataset(data, coords={"omega": omega_coord}, attrs={"method": method, "sides": "two",
                                                      "frequency_unit": "per rev"})


def goodness_of_fit(
    predicted: Any, measured: Any, dof: float, predicted_variance: Any = None
) -> dict[str, float]:
    """Single goodness measures of a predicted against a measured response spectrum.

    Parameters
    ----------
    predicted, measured : array_like
        PSDs on the same frequencies (positive).
    dof : float
        Equivalent degrees of freedom ``nu`` of each measured value (Welch).
    predicted_variance : array_like, optional
        Variance of the prediction itself (e.g. from measured inputs).

    Returns
    -------
    dict
        ``chi2_per_dof``: ``(1/n) sum ((S_meas - S_pred) / (S_pred sqrt(2/nu)))^2``,
        the chi-square per degree of freedom with the estimate's own variance
        ``2 S^2 / nu`` (Bendat & Piersol eq. 8.159); 1 +- ``sqrt(2/n)`` (about) if the
        prediction is right, bins taken as independent. ``log_spectral_distance_db``:
        ``sqrt(mean (10 log10(S_meas/S_pred))^2)``, whose value for a correct
        prediction is the estimate's scatter, about ``4.34 sqrt(2/nu)`` dB.
        ``n`` the number of frequencies. With ``predicted_variance`` (the variance
        of a prediction made from measured inputs, :func:`predict_response`) the
        chi-square uses ``2 S^2/nu + predicted_variance`` as the variance.
    """
    p = np.asarray(predicted, dtype=float).reshape(-1)
    m = np.asarray(measured, dtype=float).reshape(-1)
    if p.shape != m.shape or p.size == 0:
        raise InputError(f"predicted, measured: need equal non-empty shapes; {p.shape}, {m.shape}")
    if np.any(p <= 0) or np.any(m <= 0) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(m))):
        raise InputError("predicted, measured: must be positive and finite")
    dof = check_number("dof", dof, minimum=0.0, minimum_open=True)
    variance = p**2 * (2.0 / dof)
    if predicted_variance is not None:
        extra = np.asarray(predicted_variance, dtype=float).reshape(-1)
        if extra.shape != p.shape or np.any(extra < 0):
            raise InputError("predicted_variance: must be >= 0 with the shape of predicted")
        variance = variance + extra
    chi2 = float(np.mean((m - p) ** 2 / variance))
    lsd = float(np.sqrt(np.mean((10 * np.log10(m / p)) ** 2)))
    return {"chi2_per_dof": chi2, "log_spectral_distance_db": lsd, "n": float(p.size)}
