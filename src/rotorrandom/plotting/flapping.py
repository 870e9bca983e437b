"""Figures of Section 3: report Figure 2 with the exact answer, and the advance-ratio sweep."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from rotorrandom.plotting.labels import figure_title, frequency_axis, psd_label

__all__ = ["advance_ratio_sweep", "figure2"]

_STYLE = {
    "constant": {"label": "eq. 3.2.3 (periodic terms on the left neglected)", "ls": "--"},
    "report": {"label": "eq. 3.3.13 (report's proposed method)", "ls": "-."},
    "harmonic": {"label": "exact (harmonic transfer functions)", "ls": "-", "lw": 2},
}


def figure2(ds: xr.Dataset, input_note: str | None = None) -> Figure:
    """Four panels of the report's Figure 2, with the exact PSD and simulation points.

    Drawn in the result's PSD convention: two-sided per rad/rev, or one-sided per
    cycle/rev after :func:`rotorrandom.spectra.conventions.apply_psd_convention`
    (Figure 2 is nondimensional: azimuth time, no rotor speed).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.flapping.figure2.figure2_dataset`: ``psd(panel, method,
        <frequency>)``, with ``psd_lower``/``psd_upper`` for the simulation.
    input_note : str, optional
        The input spectrum's normalisation in words (default: unit S(0), two-sided).

    Returns
    -------
    matplotlib.figure.Figure
    """
    _, x, xlabel = frequency_axis(ds["psd"])
    fig = Figure(figsize=(11, 8.4), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    for ax, panel in zip(axes.ravel(), ds["panel"].values, strict=True):
        sub = ds.sel(panel=panel)
        for method, style in _STYLE.items():
            if method in sub["method"].values:
                ax.plot(x, sub["psd"].sel({"method": method}), **style)
        if "simulation" in sub["method"].values:
            sim = sub["psd"].sel({"method": "simulation"})
            step = max(1, sim.size // 25)
            yerr = None
            if bool(sub["psd_upper"].notnull().any()):
                yerr = [(sim - sub["psd_lower"])[::step], (sub["psd_upper"] - sim)[::step]]
            ax.errorbar(x[::step], sim[::step], yerr=yerr, fmt="o", ms=3,
                        label="simulation (95% band)")
        a = float(sub["damping_amplitude"])
        b = float(sub["input_bandwidth"])
        ax.set_title(f"Fig. 2-{panel}: a1 = a2 = {a:g}, S_alpha = {b:g}^2/({b:g}^2 + omega^2)",
                     fontsize=9)
        ax.set_xlim(0, float(x.max()))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_ylabel(psd_label(ds["psd"], "flapping beta"), fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    axes[0, 0].legend(fontsize=7)
    note = input_note or ("unit S(0): S_alpha(0) = 1 rad^2 per (rad/rev), two-sided (the "
                          "report's numerators are not legible;\nevery method is linear in "
                          "S_alpha)")
    if ds["psd"].attrs.get("sides") == "one":
        note += "; drawn one-sided per cycle/rev, G = 2 S (input G(0) = 2)"
    fig.suptitle(figure_title("Report Figure 2 with the exact answer", ds)
                 + f"\n{ds.attrs.get('equation', '')}\ninput {note}", fontsize=9)
    return fig


_EQUATION_COLOURS = ("C0", "C3", "C2", "C4")


def _input_words(ds: xr.Dataset) -> str:
    """The sweep's input spectrum and its level at omega = 0, with its unit."""
    text = str(ds.attrs.get("input_spectrum", "angle of attack"))
    if "input_bandwidth" in ds.attrs:
        text = f"first-order, b = {float(ds.attrs['input_bandwidth']):g} per rev"
    if "input_psd_at_zero" in ds.attrs:
        text += f", S_alpha(0) = {float(ds.attrs['input_psd_at_zero']):g} rad^2 per (rad/rev)"
    return text


def advance_ratio_sweep(ds: xr.Dataset) -> Figure:
    """RMS flapping against advance ratio by each method, up to each stability boundary.

    A log RMS axis: the exact RMS grows without bound at each equation's Floquet
    stability boundary (the sweep stops at 0.98 of it), which would flatten a
    linear axis. Colours tell the equations, line styles the methods (two
    legends); each boundary is a dotted line labelled inside the axes with the
    equation it belongs to.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.flapping.figure2.advance_ratio_comparison`:
        ``rms(equation, point, method)``, ``advance_ratio(equation, point)``,
        ``stability_boundary(equation)``, ``crossing(equation)``; or one equation's
        sweep from :func:`~rotorrandom.flapping.figure2.advance_ratio_sweep`
        (``rms(advance_ratio, method)``, attrs ``stability_boundary``, ``equation``).

    Returns
    -------
    matplotlib.figure.Figure
        One colour per equation, one line style per method, a dotted line at each
        equation's Floquet stability boundary.
    """
    from matplotlib.lines import Line2D

    if "equation" not in ds.dims:
        one = ds.rename({"advance_ratio": "point"}).assign_coords(
            advance_ratio=("point", ds["advance_ratio"].values))
        one = one.expand_dims(equation=[ds.attrs.get("equation", "eq. 3.1.1 (report)")])
        one["stability_boundary"] = ("equation", [ds.attrs.get("stability_boundary", np.nan)])
        one["crossing"] = ("equation", [ds.attrs.get("crossing", "?")])
        ds = one.assign_attrs(ds.attrs)
    fig = Figure(figsize=(8.5, 5.6), layout="constrained")
    ax = fig.subplots()
    band = ax.axvspan(0, 0.3, color="0.9", zorder=0,
                      label="range of eq. 3.1.1 in the report (mu <= 0.3)")
    equations, methods = [], {}
    for k, label in enumerate(ds["equation"].values):
        sub = ds.sel(equation=label)
        colour = _EQUATION_COLOURS[k % len(_EQUATION_COLOURS)]
        for method in sub["method"].values:
            style = dict(_STYLE.get(str(method), {"label": str(method)}))
            methods[str(method)] = style
            ax.plot(sub["advance_ratio"], sub["rms"].sel({"method": method}), color=colour,
                    **{key: v for key, v in style.items() if key != "label"})
        boundary = float(sub["stability_boundary"])
        text = f"{label}"
        if np.isfinite(boundary):
            ax.axvline(boundary, color=colour, lw=1.0, ls=":")
            ax.text(boundary, 0.02, f"boundary, {label.split(',')[0]} ", rotation=90, ha="right",
                    va="bottom", fontsize=7, color=colour, transform=ax.get_xaxis_transform())
            text += (f": Floquet stability boundary mu = {boundary:.3f} (multiplier "
                     f"{sub['crossing'].values!s}), dotted")
        equations.append(Line2D([], [], color=colour, lw=2, label=text))
    ax.set_xlabel("advance ratio mu [1]")
    ax.set_ylabel("RMS flapping beta [rad] (log axis)")
    ax.set_yscale("log")
    ax.set_xlim(0, 1.04 * float(np.nanmax(ds["stability_boundary"])))
    first = ax.legend(handles=[*equations, band], fontsize=7, loc="upper left",
                      title="equation (colour)", title_fontsize=7)
    ax.add_artist(first)
    ax.legend(handles=[Line2D([], [], color="k", **style) for style in methods.values()],
              fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 0.8),
              title="method (line style)", title_fontsize=7)
    ax.grid(True, which="both", alpha=0.25)
    lock = ds.attrs.get("lock_number", "?")
    ax.set_title(figure_title(f"Rigid-blade flapping against advance ratio, Lock number {lock}",
                              ds) + f"\npitch input: {_input_words(ds)}\neach equation swept "
                 "to 0.98 of its own boundary, where its RMS grows without bound", fontsize=8)
    return fig
