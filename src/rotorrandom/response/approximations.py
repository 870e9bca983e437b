"""The questions of Section 6.3: how good are the usual approximations?

The report (Section 6.3) names, without answering, the approximations whose validity
"a systematic computational ... approach" must decide: neglecting modal cross
damping, neglecting cross correlations between blade elements or between modes, and
"the less drastic neglect of the quad spectra". The direct admittance result
(eq. 4.2.5) is exact for the model, so each approximation is measured against it:

``"no cross damping"``
    real normal modes with only the diagonal of ``Phi^T c Phi`` (eq. 4.3.16);
``"diagonal S^f"``
    element forces uncorrelated (off-diagonal ``S^f_jk`` set to zero);
``"diagonal S^eta"``
    modal responses uncorrelated (off-diagonal ``S^eta_uv`` dropped, exact coupled
    real modes otherwise);
``"real S^f"`` / ``"real S^eta"``
    quad spectra (imaginary parts) dropped;
``"N modes"``
    exact coupled real modes truncated to the first N.

Note that a quad spectrum is odd in omega, so it integrates to zero over the
two-sided axis: dropping ``Im S^eta`` (real mode shapes) or ``Im S^f`` leaves every
covariance, hence every RMS value, unchanged; it changes only the cross-spectra.
The study therefore reports, beside the RMS errors, the relative error of the
whole deflection cross-spectral matrix, ``spectral_error =
(integral ||S_approx - S||_F^2 d omega / integral ||S||_F^2 d omega)^(1/2)``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.response.core import (
    _chunks,
    _force_csd,
    accumulate_covariance,
    default_grid,
    make_solver,
)
from rotorrandom.response.modal import check_mode_count
from rotorrandom.response.statistics import output_matrices
from rotorrandom.units import DIMENSIONLESS, radius_attrs

__all__ = ["APPROXIMATIONS", "approximation_errors", "approximation_study", "lock_number"]


def _diagonal(S: np.ndarray) -> np.ndarray:
    return S * np.eye(S.shape[-1])


def _real(S: np.ndarray) -> np.ndarray:
    return S.real.astype(complex)


#: name -> (method, force_hook, modal_hook)
APPROXIMATIONS: dict[str, tuple[str, Callable | None, Callable | None]] = {
    "no cross damping": ("real-modes-uncoupled", None, None),
    "diagonal S^f": ("admittance", _diagonal, None),
    "diagonal S^eta": ("real-modes", None, _diagonal),
    "real S^f": ("admittance", _real, None),
    "real S^eta": ("real-modes", None, _real),
}


def lock_number(model: Any) -> float:
    """Lock number ``gamma = 4 rho a integral c r^3 dr / I_b`` of the element model.

    ``I_b = sum m_n x_n^2`` is the flap moment of inertia about the axis; for a
    uniform chord from the axis it is the usual ``rho a c R^4 / I_b``.

    Parameters
    ----------
    model : ElementModel
        Needs ``positions`` (element midpoints x_n, radii from the axis),
        ``lengths``, ``element_mass``, ``chord``, ``air_density`` and
        ``lift_slope`` (in consistent units).

    Returns
    -------
    float
        The Lock number (dimensionless), by the midpoint rule over the elements.
    """
    x = np.asarray(model.positions, dtype=float)
    chord = np.asarray(model.chord, dtype=float)
    inertia = np.sum(np.asarray(model.element_mass) * x**2)
    aero = np.sum(chord * x**3 * np.asarray(model.lengths))
    return float(4 * model.air_density * model.lift_slope * aero / inertia)


def _spectral_error(
    model: Any, loads: Any, omega: np.ndarray, weights: np.ndarray, cases: dict[str, tuple]
) -> dict[str, float]:
    """Relative L2 error of the deflection cross-spectral matrix for each case."""
    m = np.asarray(model.mass).shape[0]
    eye = [np.eye(m)]
    exact_solver = make_solver(model, "admittance")
    solvers = {
        name: make_solver(model, method, modes) for name, (method, _, _, modes) in cases.items()
    }
    num = dict.fromkeys(cases, 0.0)
    den = 0.0
    for sl in _chunks(omega.size, m):
        w, wt = omega[sl], weights[sl]
        S_f = _force_csd(loads, w, m)
        exact = exact_solver.output_csd(S_f, w, eye)[0]
        den += float(np.sum(wt * np.sum(np.abs(exact) ** 2, axis=(1, 2))))
        for name, (_, force_hook, modal_hook, _) in cases.items():
            S_in = force_hook(S_f) if force_hook is not None else S_f
            solver = solvers[name]
            if modal_hook is not None:
                approx = solver.output_csd(S_in, w, eye, modal_hook)[0]
            else:
                approx = solver.output_csd(S_in, w, eye)[0]
            num[name] += float(np.sum(wt * np.sum(np.abs(approx - exact) ** 2, axis=(1, 2))))
    return {name: np.sqrt(num[name] / den) for name in cases}


def _peak_error(relative: np.ndarray, exact: np.ndarray) -> np.ndarray:
    """``max_j |rms_a - rms_e| / max_j rms_e`` from relative errors (NaN where rms_e = 0)."""
    return np.nanmax(np.abs(relative) * exact, axis=1) / exact.max()


def approximation_errors(model: Any, loads: Any, max_modes: int | None = None) -> xr.Dataset:
    """Errors of the Section 6.3 approximations against the exact admittance result.

    Parameters
    ----------
    model : ElementModel
    loads : GustLoads or TabulatedLoads
    max_modes : int, optional
        Truncations ``N = 1 .. max_modes`` are studied (default: up to 4, at most m-1).

    Returns
    -------
    xarray.Dataset
        Over ``approximation``: ``deflection_error(approximation, station)`` and
        ``moment_error`` / ``stress_error`` (approximation, joint), relative errors of
        the RMS values (``approx/exact - 1``; NaN where the exact value is zero, e.g.
        the hinge moment); their maxima over the span ``max_deflection_error`` etc.,
        and ``peak_deflection_error`` etc. (largest absolute error over the largest
        exact RMS value, insensitive to stations where the response is near zero);
        ``spectral_error(approximation)``; and the exact RMS values.
    """
    m = np.asarray(model.mass).shape[0]
    n_trunc = min(4, m - 1) if max_modes is None else check_mode_count(max_modes, m, "max_modes")
    cases = {name: (method, fh, mh, None) for name, (method, fh, mh) in APPROXIMATIONS.items()}
    for n in range(1, n_trunc + 1):
        cases[f"{n} modes"] = ("real-modes", None, None, n)
    outputs = output_matrices(model)
    matrices = [np.eye(m), *outputs.values()]
    omega, weights = default_grid(model, loads)
    exact, _, _ = accumulate_covariance(
        make_solver(model, "admittance"), loads, omega, weights, matrices
    )
    exact_rms = [np.sqrt(np.clip(np.diag(r), 0, None)) for r in exact]
    errors: list[list[np.ndarray]] = [[] for _ in matrices]
    for method, force_hook, modal_hook, modes in cases.values():
        r0, _, _ = accumulate_covariance(
            make_solver(model, method, modes),
            loads,
            omega,
            weights,
            matrices,
            modal_hook=modal_hook,
            force_hook=force_hook,
        )
        for i, r in enumerate(r0):
            rms = np.sqrt(np.clip(np.diag(r), 0, None))
            with np.errstate(divide="ignore", invalid="ignore"):
                scale = exact_rms[i].max()
                rel = np.where(exact_rms[i] > 1e-12 * scale, rms / exact_rms[i] - 1, np.nan)
            errors[i].append(rel)
    spectral = _spectral_error(model, loads, omega, weights, cases)
    names = list(cases)
    positions = np.asarray(model.positions, dtype=float)
    radius = radius_attrs(getattr(model, "frequency_unit", "rad/s"))
    ds = xr.Dataset(coords={"approximation": names, "station": ("station", positions, radius)})
    ds["deflection_error"] = (
        ("approximation", "station"),
        np.array(errors[0]),
        {"units": DIMENSIONLESS, "long_name": "relative error of RMS deflection"},
    )
    ds["max_deflection_error"] = ("approximation", np.nanmax(np.abs(errors[0]), axis=1),
                                  {"units": DIMENSIONLESS})
    ds["peak_deflection_error"] = (
        "approximation",
        _peak_error(np.array(errors[0]), exact_rms[0]),
        {"units": DIMENSIONLESS, "long_name": "max |RMS error| along the blade / max exact RMS"},
    )
    ds["exact_rms_deflection"] = ("station", exact_rms[0], {"units": "m"})
    if outputs:
        ds = ds.assign_coords(joint=("joint", np.asarray(model.joint_positions, dtype=float),
                                     radius))
    for i, key in enumerate(outputs, start=1):
        ds[f"{key}_error"] = (
            ("approximation", "joint"),
            np.array(errors[i]),
            {"units": DIMENSIONLESS, "long_name": f"relative error of RMS {key}"},
        )
        ds[f"max_{key}_error"] = ("approximation", np.nanmax(np.abs(errors[i]), axis=1),
                                  {"units": DIMENSIONLESS})
        ds[f"peak_{key}_error"] = ("approximation", _peak_error(np.array(errors[i]), exact_rms[i]),
                                   {"units": DIMENSIONLESS})
        ds[f"exact_rms_{key}"] = (
            "joint",
            exact_rms[i],
            {"units": "N m" if key == "moment" else "Pa"},
        )
    ds["spectral_error"] = (
        "approximation",
        [spectral[n] for n in names],
        {"units": DIMENSIONLESS, "long_name": "relative L2 error of the deflection CSD matrix"},
    )
    ds.attrs.update(
        reference="admittance (eq. 4.2.5), exact for the model",
        source="Hohenemser & Gaonkar, NASA CR-114707, Section 6.3",
    )
    return ds


def approximation_study(
    blade: Any,
    make_loads: Callable[[Any], Any],
    air_densities: np.ndarray,
    elements: int,
    max_modes: int | None = None,
) -> xr.Dataset:
    """:func:`approximation_errors` over a range of Lock numbers (varied by air density).

    Air density scales the aerodynamic damping and the gust forces together
    (eq. 4.1.1), i.e. the Lock number at fixed mass and stiffness.

    Parameters
    ----------
    blade : Blade
        A dataclass; ``dataclasses.replace(blade, air_density=rho)`` is discretised.
    make_loads : callable
        ``model -> loads`` (e.g. ``lambda m: GustLoads(m, spectrum)``).
    air_densities : array_like
        Values of rho [kg/m^3].
    elements : int
        Rigid elements per model.
    max_modes : int, optional
        See :func:`approximation_errors`.

    Returns
    -------
    xarray.Dataset
        The variables of :func:`approximation_errors` with a leading ``lock_number``
        dimension (and ``air_density`` as a coordinate on it).
    """
    rho_values = np.atleast_1d(np.asarray(air_densities, dtype=float))
    if rho_values.ndim != 1 or rho_values.size == 0 or not np.all(rho_values > 0):
        raise InputError(
            f"air_densities = {air_densities!r}: must be a non-empty list of values > 0 kg/m^3"
        )
    parts, gammas = [], []
    for rho in rho_values:
        model = dataclasses.replace(blade, air_density=float(rho)).discretize(elements)
        parts.append(approximation_errors(model, make_loads(model), max_modes))
        gammas.append(lock_number(model))
    ds = xr.concat(parts, dim="lock_number")
    ds = ds.assign_coords(
        lock_number=("lock_number", np.array(gammas), {"units": DIMENSIONLESS,
                                                        "long_name": "Lock number"}),
        air_density=("lock_number", rho_values, {"units": "kg m-3"}),
    )
    return ds
