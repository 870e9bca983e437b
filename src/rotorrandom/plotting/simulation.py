"""Figures of simulator studies: ensemble PSD and variance by azimuth against exact results."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from rotorrandom.plotting.labels import figure_title, frequency_axis, psd_label

__all__ = ["ensemble_psd", "ensemble_variance_by_azimuth"]

#: two-sided 95 % normal quantile for the confidence bands
_Z95 = 1.96


def _estimate(
    result: xr.Dataset, variable: str, output: str | None
) -> tuple[str, xr.DataArray, xr.DataArray]:
    """The output's name (default the first), ``variable`` and its standard error there."""
    name = str(result["output"].values[0]) if output is None else output
    where = {"output": name}
    return name, result[variable].sel(where), result[f"{variable}_standard_error"].sel(where)


def _with_band(
    x: np.ndarray, value: xr.DataArray, se: xr.DataArray, label: str, band: str
) -> tuple[Figure, Axes]:
    """A figure with an ensemble estimate and its 95 % band ``value +- 1.96 se`` over ``x``."""
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.fill_between(x, value - _Z95 * se, value + _Z95 * se, alpha=0.3, label=band)
    ax.plot(x, value, label=label)
    return fig, ax


def ensemble_psd(
    result: xr.Dataset, exact: xr.DataArray | None = None, output: str | None = None
) -> Figure:
    """Time-averaged PSD of a simulated ensemble, with its 95 % band, at frequencies >= 0.

    Drawn in the result's PSD convention (two-sided per rad/rev, or one-sided after
    :func:`rotorrandom.spectra.conventions.apply_psd_convention`) over its own
    frequency coordinate, labelled with its unit.

    Parameters
    ----------
    result : xarray.Dataset
        From :func:`rotorrandom.simulate`.
    exact : xarray.DataArray, optional
        An exact PSD in the same convention over a frequency coordinate (e.g.
        ``rotorrandom.periodic.harmonic_psd`` over ``omega``), drawn as a line.
    output : str, optional
        Output to draw (default the first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    name, psd, se = _estimate(result, "psd", output)
    dim, f, xlabel = frequency_axis(psd)
    keep = f >= 0
    label = f"simulation, {result.attrs.get('realizations')} records"
    fig, ax = _with_band(f[keep], psd[{dim: keep}], se[{dim: keep}], label,
                         "95 % band (ensemble spread)")
    if exact is not None:
        edim, x, _ = frequency_axis(exact)
        values = np.asarray(exact.transpose(edim, ...).values).real.reshape(x.size, -1)[:, 0]
        ax.plot(x, values, "k--", label="exact")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(psd_label(result["psd"], name))
    ax.legend(fontsize=8)
    ax.set_title(figure_title(f"Ensemble PSD of {name}", result), fontsize=9)
    return fig


def ensemble_variance_by_azimuth(result: xr.Dataset, output: str | None = None) -> Figure:
    """Ensemble variance against azimuth with its 95 % band and the exact periodic variance.

    Parameters
    ----------
    result : xarray.Dataset
        From :func:`rotorrandom.simulate` (``exact_variance_by_azimuth`` is the
        discrete periodic Lyapunov solution of the same system).
    output : str, optional
        Output to draw (default the first), as in :func:`ensemble_psd`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    name, var, se = _estimate(result, "variance_by_azimuth", output)
    azimuth_deg = np.degrees(result["azimuth"].values)
    fig, ax = _with_band(azimuth_deg, var, se, "simulation", "95 % band")
    ax.plot(azimuth_deg, result["exact_variance_by_azimuth"].sel(output=name), "k--",
            label="exact (periodic Lyapunov)")
    ax.set_xlabel("azimuth [deg]")
    ax.set_ylabel(f"variance of {name} [{result['variance_by_azimuth'].attrs.get('units', '1')}]")
    ax.legend(fontsize=8)
    ax.set_title(figure_title(f"Ensemble variance of {name} by azimuth", result), fontsize=9)
    return fig
