"""Inferring the airload (angle-of-attack) spectrum from response spectra (Section 5.2).

Every model method of the package maps the input spectrum *linearly* to the
time-averaged output PSD, so the unknown input spectrum is sampled on hat
(piecewise-linear) basis functions ``phi_k``, ``S_alpha = sum_k x_k phi_k`` with
``x_k >= 0``, the response of each basis function is computed once by the chosen
model method (the matrix ``M`` of
:func:`~rotorrandom.experiment.response_basis.response_matrix`), and the
coefficients solve a non-negative, Tikhonov-regularised least-squares problem
(:func:`scipy.optimize.nnls` on the augmented system)::

    minimise  || W (M x - S_measured) ||^2 + lam^2 || L x ||^2,   x >= 0

``W`` weights each frequency by the inverse standard error of its estimate,
``1 / (S_measured sqrt(2/nu))`` for a Welch estimate with ``nu`` equivalent
degrees of freedom (chi-square, Bendat & Piersol, *Random Data*, 4th ed., eq.
8.159 and Sec. 11.5); ``L`` is the second difference of the node values of each
input, taken relative to the column norms of ``W M`` (so, about relative to the
spectrum itself: a smoothness that treats a spectrum falling over decades
evenly); an optional non-negative constant per output absorbs the
white sensor-noise floor. ``lam`` is chosen by a discrepancy rule
(after Morozov): the largest value on a logarithmic grid whose weighted
residual ``chi^2 / n`` exceeds that of the unregularised fit by at most
``sqrt(2/n)``, the sampling spread of ``chi^2 / n`` (relative to the best
attainable fit rather than to 1, so that a model that cannot fit the data —
the point of comparing methods — does not drive ``lam`` to zero).

Uncertainty: parametric bootstrap — synthetic measured spectra
``S_fit chi^2_nu / nu`` are drawn from the fitted model at every frequency,
solved again with the same ``lam``, and the 2.5 % and 97.5 % quantiles of the
coefficients are the 95 % bounds. The bootstrap treats frequency bins as
independent (Welch estimates with 50 % overlap are nearly so; Bendat & Piersol
Sec. 11.5.3) and does not include the regularisation bias, which is stated
separately as the difference between the fitted and the measured spectra.

The forward map (hat basis, response matrix) is
:mod:`rotorrandom.experiment.response_basis`; predictions from measured inputs
and their goodness of fit (Section 5.1) are :mod:`rotorrandom.experiment.prediction`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr
from scipy.optimize import nnls

from rotorrandom.errors import InputError
from rotorrandom.experiment.prediction import _dof_of
from rotorrandom.experiment.response_basis import _check_nodes, model_io, response_matrix
from rotorrandom.options import IdentificationMethod
from rotorrandom.quantities import check_integer, check_number
from rotorrandom.randomness import as_generator
from rotorrandom.units import DIMENSIONLESS, frequency_attrs, power, spectrum_attrs

__all__ = ["infer_airload_spectrum"]


def _second_difference(n: int) -> np.ndarray:
    return np.diff(np.eye(n), n=2, axis=0)


def _solve(design: np.ndarray, rhs: np.ndarray, reg: np.ndarray, lam: float) -> np.ndarray:
    a = np.vstack([design, lam * reg])
    b = np.concatenate([rhs, np.zeros(reg.shape[0])])
    return nnls(a, b, maxiter=50 * a.shape[1])[0]


def infer_airload_spectrum(
    measured: xr.Dataset,
    model: Any,
    nodes: Any,
    method: IdentificationMethod = "harmonic",
    *,
    outputs: Sequence[str] | None = None,
    dof: float | Mapping[str, float] | None = None,
    noise_floor: bool = False,
    regularization: float | None = None,
    bootstrap: int = 200,
    rng: Any = None,
    spectral_window: Mapping[str, Any] | bool | None = None,
) -> xr.Dataset:
    """Estimate the input (angle-of-attack) spectra from measured response spectra.

    See the module docstring for the method (hat basis, Tikhonov-NNLS,
    discrepancy principle, parametric bootstrap).

    Parameters
    ----------
    measured : xarray.Dataset
        Two-sided response PSDs over ``omega`` [per rev], one variable per model
        output (``"flapping"`` for a FlappingEquation; ``"teeter"`` and
        ``"root_moment"`` for a TeeterRotor, the root moment in units of
        ``I_b Omega^2``), each with ``attrs["dof"]`` unless ``dof`` is given.
    model : FlappingEquation, TeeterRotor or PeriodicSystem
        The linear rotor model (Section 3 flapping equation, the teeter rotor of
        the Section 5.2 rig, or any periodic system).
    nodes : array_like
        Hat-function nodes [per rev], from 0.
    method : {"harmonic", "constant", "report", "averaged"}
        Model method (see :func:`response_matrix`).
    outputs : sequence of str, optional
        Which outputs to fit (default: those of the model found in ``measured``).
    dof : float or mapping, optional
        Equivalent degrees of freedom of the estimates.
    noise_floor : bool
        Fit a non-negative white noise floor per output. Off by default: a constant
        floor is confounded with a slowly falling input spectrum seen through a
        feed-through (the root moment), so use it only for records whose noise
        dominates the upper band.
    regularization : float, optional
        Tikhonov weight ``lam`` relative to ``||W M|| / ||L||``; by the discrepancy
        principle when None.
    bootstrap : int
        Parametric bootstrap draws for the bounds (0: no bounds).
    rng : int, SeedSequence, Generator or None
        Randomness of the bootstrap.
    spectral_window : mapping or False, optional
        See :func:`response_matrix`; by default taken from the attrs
        ``segment_length``, ``sample_rate``, ``window`` of the measured spectra
        (as :func:`~rotorrandom.experiment.analysis.analyze_records` writes them);
        False to compare with the unsmoothed model.

    Returns
    -------
    xarray.Dataset
        ``airload_psd(input, node)`` with ``lower``/``upper`` (95 %),
        ``band_variance(input)`` (variance of the inferred spectrum over
        ``|omega| <= nodes[-1]``) with ``band_variance_lower``/``_upper`` (95 %),
        ``noise_floor(output)``, ``fitted(output, omega)``,
        ``measured(output, omega)``; attrs ``method``, ``regularization``,
        ``chi2_per_dof``, ``sides="two"``, ``frequency_unit="per rev"``.
    """
    if not isinstance(measured, xr.Dataset) or "omega" not in measured.coords:
        raise InputError("measured: must be an xarray.Dataset of PSDs over 'omega' [per rev]")
    bootstrap = check_integer("bootstrap", bootstrap, minimum=0)
    inputs, model_outputs, _ = model_io(model)
    if outputs is None:
        outputs = [o for o in model_outputs if o in measured.data_vars]
    outputs = list(outputs)
    unknown = [o for o in outputs if o not in model_outputs or o not in measured.data_vars]
    if not outputs or unknown:
        raise InputError(
            f"outputs = {outputs!r}: each must be a model output {list(model_outputs)} and a "
            f"variable of measured {list(measured.data_vars)}"
        )
    omega = np.asarray(measured["omega"].values, dtype=float)
    nodes = _check_nodes(nodes)
    if spectral_window is None:
        attrs = measured[outputs[0]].attrs
        if {"segment_length", "sample_rate"} <= set(attrs):
            spectral_window = {
                "segment_length": attrs["segment_length"],
                "sample_rate": attrs["sample_rate"],
                "window": attrs.get("window", "hann"),
            }
    elif spectral_window is False:
        spectral_window = None
    matrix = response_matrix(
        model, omega, nodes, method, spectral_window=spectral_window
    ).sel(output=outputs)
    n_in, n_nodes, n_w = len(inputs), nodes.size, omega.size
    blocks, data, sigma_rel = [], [], []
    for p, name in enumerate(outputs):
        s = np.asarray(measured[name].values, dtype=float)
        if s.shape != omega.shape or not np.all(np.isfinite(s)) or np.any(s <= 0):
            raise InputError(f"measured[{name!r}]: must be positive and finite over omega")
        rel = np.sqrt(2.0 / _dof_of(measured, name, dof))
        row = matrix.values[p].reshape(n_w, n_in * n_nodes)
        if noise_floor:
            floor = np.zeros((n_w, len(outputs)))
            floor[:, p] = 1.0
            row = np.hstack([row, floor])
        blocks.append(row)
        data.append(s)
        sigma_rel.append(np.full(n_w, rel))
    design = np.vstack(blocks)
    target = np.concatenate(data)
    rel = np.concatenate(sigma_rel)
    weight = 1.0 / (target * rel)
    wd, wt = design * weight[:, None], target * weight
    # scale unknowns so that all columns have unit norm (conditioning of nnls)
    scale = np.linalg.norm(wd, axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    wd = wd / scale
    n_unknown = design.shape[1]
    reg = np.zeros((n_in * (n_nodes - 2), n_unknown))
    diff = _second_difference(n_nodes)
    for j in range(n_in):
        reg[j * (n_nodes - 2) : (j + 1) * (n_nodes - 2), j * n_nodes : (j + 1) * n_nodes] = diff
    # the penalty acts on the scaled unknowns y = x * ||W M_k||; as W ~ 1/S, y_k is
    # about x_k / S(node_k) times a constant, so this is a *relative* smoothness
    # that treats a spectrum falling over decades evenly.
    reg_norm = np.linalg.norm(reg, 2) if reg.size else 1.0
    base = np.linalg.norm(wd, 2) / reg_norm
    n_rows = wt.size

    def chi2(x: np.ndarray) -> float:
        return float(np.sum((wd @ x - wt) ** 2) / n_rows)

    if regularization is None:
        # Morozov-type rule relative to the best attainable fit: the largest lam whose
        # chi^2/n exceeds the unregularised one by at most its sampling spread sqrt(2/n)
        limit = chi2(_solve(wd, wt, reg, 0.0)) + np.sqrt(2.0 / n_rows)
        chosen = 0.0
        for lam in np.logspace(3, -6, 28):
            x = _solve(wd, wt, reg, lam * base)
            if chi2(x) <= limit:
                chosen = lam
                break
        lam_rel = chosen
    else:
        lam_rel = check_number("regularization", regularization, minimum=0.0)
    x = _solve(wd, wt, reg, lam_rel * base)
    fitted = (wd @ x) / weight
    coef = x / scale
    draws = np.empty((bootstrap, n_unknown))
    if bootstrap:
        gen = as_generator(rng)
        nu = 2.0 / rel**2
        fit_pos = np.maximum(fitted, 1e-300)
        for b in range(bootstrap):
            synthetic = fit_pos * gen.chisquare(nu) / nu
            w_b = 1.0 / (synthetic * rel)
            draws[b] = _solve(design * w_b[:, None] / scale, synthetic * w_b, reg,
                              lam_rel * base) / scale
    values = coef[: n_in * n_nodes].reshape(n_in, n_nodes)
    if bootstrap:
        lower, upper = np.quantile(draws[:, : n_in * n_nodes], [0.025, 0.975], axis=0)
        lower, upper = lower.reshape(n_in, n_nodes), upper.reshape(n_in, n_nodes)
    else:
        lower = upper = np.full((n_in, n_nodes), np.nan)
    floors = coef[n_in * n_nodes :] if noise_floor else np.zeros(len(outputs))
    # variance in the band |omega| <= nodes[-1]: 2 sum_k x_k int_0^top phi_k (trapezoid)
    hat_area = np.zeros(n_nodes)
    hat_area[:-1] += np.diff(nodes) / 2
    hat_area[1:] += np.diff(nodes) / 2
    band = 2 * values @ hat_area
    if bootstrap:
        band_draws = 2 * draws[:, : n_in * n_nodes].reshape(bootstrap, n_in, n_nodes) @ hat_area
        band_lower, band_upper = np.quantile(band_draws, [0.025, 0.975], axis=0)
    else:
        band_lower = band_upper = np.full(n_in, np.nan)
    unit = spectrum_attrs("rad", "per rev")
    # the outputs' spectra share a variable: one unit if their units agree
    out_units = {str(measured[o].attrs.get("units", DIMENSIONLESS)) for o in outputs}
    out_unit = {"units": out_units.pop() if len(out_units) == 1 else DIMENSIONLESS,
                "long_name": "output spectral density [units of each measured output]"}
    return xr.Dataset(
        {
            "airload_psd": (("input", "node"), values, unit),
            "lower": (("input", "node"), lower, {**unit, "long_name": "2.5 % bound"}),
            "upper": (("input", "node"), upper, {**unit, "long_name": "97.5 % bound"}),
            "noise_floor": ("output", floors, out_unit),
            "band_variance": ("input", band, {"units": power("rad", 2)}),
            "band_variance_lower": ("input", band_lower, {"units": power("rad", 2)}),
            "band_variance_upper": ("input", band_upper, {"units": power("rad", 2)}),
            "fitted": (("output", "omega"), fitted.reshape(len(outputs), n_w), out_unit),
            "measured": (("output", "omega"), target.reshape(len(outputs), n_w), out_unit),
        },
        coords={
            "input": list(inputs),
            "node": ("node", nodes, frequency_attrs("per rev")),
            "output": outputs,
            "omega": ("omega", omega, frequency_attrs("per rev")),
        },
        attrs={
            "method": method,
            "regularization": lam_rel,
            "chi2_per_dof": chi2(x),
            "bootstrap": bootstrap,
            "sides": "two",
            "frequency_unit": "per rev",
            "basis": "hat functions (rotorrandom.spectra.Tabulated) on the nodes",
        },
    )
