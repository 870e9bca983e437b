"""Figures of ``rotorrandom fatigue``: damage and life along the span, the PSD's shares
of variance and of damage (the S-N curve's sensitivity), the law of the largest stress."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from rotorrandom.plotting.labels import (
    add_per_rev_axis,
    figure_title,
    frequency_axis,
    limit_decades,
    psd_label,
)

__all__ = ["damage_along_span", "extreme_distribution", "psd_sensitivity"]

# frequency_unit of the PSD's coordinate -> the unit of a share per unit frequency
_PER = {"per rev": "1/(rad/rev)", "rad/s": "1/(rad/s)", "Hz": "1/Hz",
        "cycles/rev": "1/(cycles/rev)"}
# estimate -> line style: FLife methods on the time-averaged PSD (a) solid, the
# azimuth-resolved family (b) dashed, rainflow (c) markers only
_STYLE = {"azimuth_resolved": "--", "crossing_bound": "--", "crossing_dirlik": "-.",
          "rainflow": ""}


def damage_along_span(study: xr.Dataset) -> Figure:
    """Damage per hour and life [h] at every joint, one line per estimate.

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.fatigue.fatigue_study`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(10, 5), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2, sharex=True)
    r = study.joint.values
    markers = "o.s^vDPX*"
    for k, name in enumerate(study.estimate.values):
        style = {"ls": _STYLE.get(str(name), "-"), "marker": markers[k % len(markers)],
                 "ms": 4, "mfc": "none"}
        damage = study.damage_rate.sel(estimate=name).values
        if name == "rainflow" and "rainflow_standard_error" in study:
            ax1.errorbar(r, damage, yerr=2 * study.rainflow_standard_error.values,
                         label="rainflow (+-2 s.e.)", capsize=2, **style)
        else:
            ax1.semilogy(r, damage, label=str(name), **style)
        ax2.semilogy(r, study.life.sel(estimate=name).values, **style)
    ax1.set(xlabel="joint radius [m]", ylabel="damage per hour [1/h]", title="damage rate",
            yscale="log")
    ax2.set(xlabel="joint radius [m]", ylabel="life [h]", title="fatigue life")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    fig.legend(loc="outside lower center", ncol=4, fontsize=8,
               title="solid: FLife on the time-averaged PSD (a); dashed: azimuth-resolved (b)",
               title_fontsize=8)
    fig.suptitle(figure_title("Fatigue damage along the span", study), fontsize=10)
    return fig


def psd_sensitivity(study: xr.Dataset) -> Figure:
    """The stress PSD at the joint of largest damage, and where variance and damage come from.

    Top: the time-averaged stress PSD in the study's convention (two-sided per
    rad/rev in azimuth time, or one-sided per Hz after
    :func:`rotorrandom.spectra.conventions.apply_psd_convention`). Bottom: the S-N
    curve's sensitivity to it: the narrow-band damage ``D ~ m0^((k-1)/2) m2^(1/2)``
    has the elasticity density ``S dlnD/dS = S [(k-1)/(2 m0) + omega^2/(2 m2)]``,
    which integrates to k/2; both are drawn as shares per unit of the frequency
    coordinate on f >= 0 (each integrating to 1; a two-sided spectrum is counted
    twice on the half line), so a band's share of damage stands beside its share
    of variance. The shares do not depend on the convention.

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.fatigue.fatigue_study`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    j = int(np.nanargmax(study.damage_rate.isel(estimate=0).values))
    da = study["psd"].isel(joint=j)
    dim, x, xlabel = frequency_axis(da)
    keep = x >= 0
    x = x[keep]
    psd = da.values[keep]
    density = (2.0 if da.attrs.get("sides", "two") == "two" else 1.0) * psd  # on f >= 0
    k = float(study.attrs["sn_k"])
    m0 = np.trapezoid(density, x)
    m2 = np.trapezoid(density * x**2, x)
    variance_share = density / m0
    damage_share = (2 / k) * density * ((k - 1) / (2 * m0) + x**2 / (2 * m2))
    fig = Figure(figsize=(8, 6.5), layout="constrained")
    ax_psd, ax = fig.subplots(2, 1, sharex=True)
    ax_psd.semilogy(x, psd, color="k")
    ax_psd.set_ylabel(psd_label(da, "stress").replace(" [", "\n["))
    limit_decades(ax_psd, 8.0)
    add_per_rev_axis(ax_psd, da, float(study.attrs["rotor_speed"]))
    ax.semilogy(x, variance_share, label="share of variance")
    ax.semilogy(x, damage_share, label=f"share of narrow-band damage (k = {k:.2f})")
    unit = str(study[dim].attrs.get("frequency_unit", da.attrs.get("frequency_unit", "")))
    ax.set(xlabel=xlabel, ylabel=f"share per unit frequency [{_PER.get(unit, '1')}]")
    limit_decades(ax, 7.0)
    ax.legend(fontsize=8)
    for a in (ax_psd, ax):
        a.grid(True, which="both", alpha=0.3)
    fig.suptitle(figure_title(f"Time-averaged stress PSD at joint r = "
                              f"{float(study.joint[j]):.2f} m (largest damage)", study),
                 fontsize=10)
    return fig


def extreme_distribution(study: xr.Dataset) -> Figure:
    """P(largest fluctuating stress <= x) over the exposure, root and peak joints.

    Dashed: the expected largest value (Rice/Poisson, periodic rate).

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.fatigue.fatigue_study`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    peak = int(np.argmax(study.rms.values))
    for j in sorted({0, peak}):
        x = study.level.isel(joint=j).values / 1e6
        line, = ax.plot(x, study.probability.isel(joint=j).values,
                        label=f"joint r = {float(study.joint[j]):.2f} m")
        mean = (float(study.expected_maximum[j]) - float(study.steady_stress[j])) / 1e6
        ax.axvline(mean, color=line.get_color(), ls="--", lw=0.8,
                   label=f"expected largest, r = {float(study.joint[j]):.2f} m")
    ax.set(xlabel="largest fluctuating stress x [MPa]", ylabel="P(largest <= x) [1]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.suptitle(figure_title(f"Largest stress in {study.attrs['exposure_hours']:g} h "
                              "(Rice/Poisson, azimuth-varying rate)", study), fontsize=10)
    return fig
