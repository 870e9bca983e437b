"""Figures of Section 4.1: blade mode shapes and the fan (Southwell) diagram."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from rotorrandom.plotting.labels import figure_title

__all__ = ["fan_diagram", "mode_shapes"]


def mode_shapes(table: xr.Dataset, modes: int = 4) -> Figure:
    """Mode shapes (deflection and bending moment) of the lowest modes.

    Parameters
    ----------
    table : xarray.Dataset
        From :func:`rotorrandom.blade.modes.mode_table`.
    modes : int
        How many modes to draw.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    ax_y, ax_m = fig.subplots(2, 1, sharex=True)
    unit = table.attrs.get("frequency_unit", "rad/s")
    for mode in table["mode"].values[:modes]:
        sub = table.sel(mode=mode)
        shape = sub["mode_shape"].values
        scale = np.max(np.abs(shape)) or 1.0
        per_rev = float(sub["frequency_per_rev"])
        label = f"mode {mode}: {float(sub['natural_frequency']):.4g} {unit}"
        if np.isfinite(per_rev):
            label += f" ({per_rev:.3f}/rev)"
        line = ax_y.plot(table["station"], shape / scale, marker=".", ms=3, label=label)[0]
        moment = sub["modal_moment"].values
        ax_m.plot(table["joint"], moment / (np.max(np.abs(moment)) or 1.0),
                  color=line.get_color(), marker=".", ms=3)
    ax_y.axhline(0, color="0.6", lw=0.5)
    ax_m.axhline(0, color="0.6", lw=0.5)
    ax_y.set_ylabel("deflection / max |deflection| [1]")
    ax_m.set_ylabel("joint moment / max |moment| [1]")
    ax_m.set_xlabel(f"radius [{table['station'].attrs.get('units', '')}]")
    ax_y.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # clear of shapes
    fig.suptitle(figure_title(f"Mode shapes: {table.attrs.get('root', '')} root, "
                              f"{table.attrs.get('elements', '')} rigid elements", table),
                 fontsize=10)
    return fig


def fan_diagram(fan: xr.Dataset, harmonics: int = 8) -> Figure:
    """Natural frequencies against rotor speed with the 1/rev, 2/rev, ... lines.

    Parameters
    ----------
    fan : xarray.Dataset
        From :func:`rotorrandom.blade.modes.fan_diagram`, or the modes study
        (:func:`rotorrandom.studies.modes.modes_study`, ``fan_frequency(rotor_speed,
        fan_mode)``).
    harmonics : int
        Number of per-rev lines to draw.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax = fig.subplots()
    speed = fan["rotor_speed"].values
    unit = fan.attrs.get("frequency_unit", "rad/s")
    if "fan_frequency" in fan:
        fan = fan[["fan_frequency"]].rename(fan_frequency="natural_frequency", fan_mode="mode")
    for mode in fan["mode"].values:
        ax.plot(speed, fan["natural_frequency"].sel(mode=mode), lw=2, label=f"mode {mode}")
    top = float(fan["natural_frequency"].max())
    for n in range(1, harmonics + 1):
        ax.plot(speed, n * speed, color="0.6", lw=0.8, ls="--")
        if n * speed[-1] < top * 1.05:  # labelled inside the axes, at its right end
            ax.annotate(f"{n}/rev", (speed[-1], n * speed[-1]), xytext=(-2, 2),
                        textcoords="offset points", ha="right", va="bottom", fontsize=7,
                        color="0.4")
    design = fan.attrs.get("design_rotor_speed")
    if design is not None:
        ax.axvline(float(design), color="k", lw=0.8, ls=":", label="design rotor speed")
    ax.set_ylim(0, top * 1.05)
    ax.set_xlim(speed[0], speed[-1])
    ax.set_xlabel(f"rotor speed Omega [{unit}]")
    ax.set_ylabel(f"natural frequency [{unit}]")
    ax.set_title(figure_title(f"Fan diagram: {fan.attrs.get('root', '')} root, "
                              f"{fan.attrs.get('elements', '')} rigid elements", fan),
                 fontsize=10)
    ax.legend(fontsize=8)
    return fig
