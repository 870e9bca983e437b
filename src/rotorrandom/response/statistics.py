"""The result Dataset of the bending response and the statistics put into it.

Shared by both routes to the mean squares (:mod:`rotorrandom.response.rms`, the
exact covariance; :mod:`rotorrandom.response.core`, quadrature of the spectra), so
that each builds the same variables with the same names, dims and units.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.units import DIMENSIONLESS, power, radius_attrs, rate

__all__ = [
    "OUTPUT_UNITS",
    "add_statistics",
    "check_levels",
    "check_model",
    "crossing_rate_unit",
    "empty_result",
    "output_matrices",
]

#: UDUNITS unit of each response output of the SI blade.
OUTPUT_UNITS = {"deflection": "m", "moment": "N m", "stress": "Pa"}


def check_model(model: Any) -> int:
    """The element count ``m`` of ``model`` after checking its ``(m, m)`` matrices.

    Parameters
    ----------
    model : ElementModel
        Needs ``mass``, ``damping``, ``stiffness``.

    Returns
    -------
    int
    """
    try:
        m = np.asarray(model.mass).shape[0]
    except AttributeError as exc:
        raise InputError(
            f"model = {model!r}: needs the ElementModel attributes mass, damping, stiffness"
        ) from exc
    for name in ("mass", "damping", "stiffness"):
        shape = np.shape(getattr(model, name))
        if shape != (m, m):
            raise InputError(f"model.{name} has shape {shape}; expected ({m}, {m})")
    return m


def output_matrices(model: Any) -> dict[str, np.ndarray]:
    """The model's output matrices ``T`` (``o = T y``) by name: ``moment``, ``stress``.

    Parameters
    ----------
    model : ElementModel
        Optional ``moment_matrix`` and ``stress_matrix``.

    Returns
    -------
    dict of str to ndarray
    """
    out = {}
    moment = getattr(model, "moment_matrix", None)
    if moment is not None:
        out["moment"] = np.asarray(moment, dtype=float)
    stress = getattr(model, "stress_matrix", None)
    if stress is not None:
        out["stress"] = np.asarray(stress, dtype=float)
    return out


def empty_result(
    model: Any, m: int, outputs: dict[str, np.ndarray], levels: np.ndarray
) -> xr.Dataset:
    """The result Dataset's coordinates: ``station(2)`` (element midpoints), ``joint(2)``
    when the model has moment or stress matrices, and ``level``.

    Parameters
    ----------
    model : ElementModel
    m : int
        Element count.
    outputs : dict of str to ndarray
        From :func:`output_matrices`.
    levels : ndarray
        Crossing levels in units of the RMS.

    Returns
    -------
    xarray.Dataset
    """
    positions = np.asarray(getattr(model, "positions", np.arange(m)), dtype=float)
    radius = radius_attrs(getattr(model, "frequency_unit", "rad/s"))
    coords: dict[str, Any] = {"station": ("station", positions, radius),
                              "station2": ("station2", positions.copy(), radius)}
    if outputs:
        J = next(iter(outputs.values())).shape[0]
        joints = getattr(model, "joint_positions", None)
        jp = np.asarray(joints if joints is not None else np.arange(J), dtype=float)
        coords.update(joint=("joint", jp, radius), joint2=("joint2", jp.copy(), radius))
    coords["level"] = ("level", levels, {"units": DIMENSIONLESS, "long_name": "level / rms"})
    return xr.Dataset(coords=coords)


def crossing_rate_unit(frequency_unit: str) -> str:
    """Unit of the Rice crossing rates: per second for rad/s, else per radian of azimuth.

    With time in azimuth (Omega = 1) the rates are crossings per radian, as
    :mod:`rotorrandom.spectra` and :mod:`rotorrandom.simulation` give them (times
    ``2 pi`` for crossings per revolution).

    Parameters
    ----------
    frequency_unit : str
        ``"rad/s"`` or ``"per rev"``.

    Returns
    -------
    str
    """
    return rate(frequency_unit)


def check_levels(levels: Any) -> np.ndarray:
    """Crossing levels as a 1-D float array (InputError naming the value otherwise).

    Parameters
    ----------
    levels : sequence of float
        Levels in units of the RMS.

    Returns
    -------
    ndarray
    """
    try:
        out = np.atleast_1d(np.asarray(levels, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InputError(f"levels = {levels!r}: must be numbers (in units of the RMS)") from exc
    if out.ndim != 1 or not np.all(np.isfinite(out)):
        raise InputError(f"levels = {levels!r}: must be a 1-D sequence of finite numbers")
    return out


def _rice(ms: np.ndarray, ms_rate: np.ndarray, levels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Zero and level up-crossing rates of a Gaussian process (Rice, eqs. 2.1.16-2.1.17).

    ``nu_0 = (1/2 pi) sqrt(m2/m0)`` per unit time with the two-sided moments
    ``m_k = integral |omega|^k S d omega``, and ``nu_a = nu_0 exp(-a^2/2)`` with the
    level ``a`` in units of the RMS value.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        nu0 = np.where(ms > 0, np.sqrt(ms_rate / ms) / (2 * np.pi), 0.0)
    return nu0, nu0[None, :] * np.exp(-0.5 * levels[:, None] ** 2)


def add_statistics(
    ds: xr.Dataset,
    name: str,
    dims: tuple[str, str],
    cov: np.ndarray,
    cov2: np.ndarray,
    units: str,
    levels: np.ndarray,
    rate_unit: str,
) -> None:
    """Put covariance, mean square, RMS and Rice crossing rates of ``name`` into ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`empty_result`, changed in place.
    name : str
        ``"deflection"``, ``"moment"`` or ``"stress"``.
    dims : tuple of str
        ``("station", "station2")`` or ``("joint", "joint2")``.
    cov, cov2 : ndarray
        ``R(0) = integral S d omega`` (eq. 4.2.8) and the rate covariance
        ``integral omega^2 S d omega``.
    units : str
        UDUNITS unit of the output.
    levels : ndarray
        Crossing levels in units of the RMS.
    rate_unit : str
        From :func:`crossing_rate_unit`.
    """
    ms = np.clip(np.diag(cov), 0.0, None)
    nu0, nua = _rice(ms, np.clip(np.diag(cov2), 0.0, None), levels)
    ds[f"{name}_covariance"] = (
        dims,
        cov,
        {"units": power(units, 2), "long_name": f"{name} covariance R(0), eq. 4.2.8"},
    )
    ds[f"mean_square_{name}"] = (dims[:1], ms, {"units": power(units, 2)})
    ds[f"rms_{name}"] = (dims[:1], np.sqrt(ms), {"units": units})
    ds[f"zero_crossing_rate_{name}"] = (
        dims[:1],
        nu0,
        {"units": rate_unit, "long_name": "expected zero up-crossings per unit time (Rice)"},
    )
    ds[f"level_crossing_rate_{name}"] = (
        ("level", dims[0]),
        nua,
        {"units": rate_unit, "long_name": "up-crossings of level * rms per unit time (Rice)"},
    )
