"""Figures of simulator studies: ensemble PSD and variance by azimuth against exact results."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

__all__ = ["ensemble_psd", "ensemble_variance_by_azimuth"]

#: two-sided 95 % normal quantile for the confidence bands
_Z95 = 1.96


def _output(result: xr.Dataset, output: str | None) -> str:
    return str(result["output"].values[0]) if output is None else output


def ensemble_psd(
    result: xr.Dataset, exact: xr.DataArray | None = None, output: str | None = None
) -> Figure:
    """Time-averaged PSD of a simulated ensemble, with its 95 % band, for omega >= 0.

    Parameters
    ----------
    result : xarray.Dataset
        From :func:`rotorrandom.simulate`.
    exact : xarray.DataArray, optional
        An exact PSD over ``omega`` (e.g. ``rotorrandom.periodic.harmonic_psd``), drawn as a line.
    output : str, optional
        Output to draw (default the first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    name = _output(result, output)
    psd = result["psd"].sel(output=name)
    se = result["psd_standard_error"].sel(output=name)
    keep = psd["omega"] >= 0
    omega = psd["omega"][keep].values
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.fill_between(omega, (psd - _Z95 * se)[keep], (psd + _Z95 * se)[keep], alpha=0.3,
                    label="95 % band (ensemble spread)")
    ax.plot(omega, psd[keep], label=f"simulation, {result.attrs.get('realizations')} records")
    if exact is not None:
        values = np.asarray(exact.values).real.reshape(exact.sizes["omega"], -1)[:, 0]
        ax.plot(exact["omega"], values, "k--", label="exact")
    ax.set_yscale("log")
    ax.set_xlabel("omega [per rev]")
    ax.set_ylabel(f"two-sided PSD of {name}")
    ax.legend(fontsize=8)
    return fig


def ensemble_variance_by_azimuth(result: xr.Dataset, output: str | None = None) -> Figure:
    """Ensemble variance against azimuth with its 95 % band and the exact periodic variance.

    Parameters
    ----------
    result : xarray.Dataset
        From :func:`rotorrandom.simulate` (``exact_variance_by_azimuth`` is the
        discrete periodic Lyapunov solution of the same system).
    output : str, optional
        Output to draw (default the first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    name = _output(result, output)
    var = result["variance_by_azimuth"].sel(output=name)
    se = result["variance_by_azimuth_standard_error"].sel(output=name)
    azimuth_deg = np.degrees(result["azimuth"].values)
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.fill_between(azimuth_deg, var - _Z95 * se, var + _Z95 * se, alpha=0.3, label="95 % band")
    ax.plot(azimuth_deg, var, label="simulation")
    ax.plot(azimuth_deg, result["exact_variance_by_azimuth"].sel(output=name), "k--",
            label="exact (periodic Lyapunov)")
    ax.set_xlabel("azimuth [deg]")
    ax.set_ylabel(f"variance of {name}")
    ax.legend(fontsize=8)
    return fig
