"""Figures of Section 5 model tests: records, measured spectra, inferred airload spectra.

Each function takes result objects of :mod:`rotorrandom.experiment` and returns
a :class:`matplotlib.figure.Figure` (constructed directly, no pyplot).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from rotorrandom.experiment.inflow import hotwire_coherence
from rotorrandom.plotting.labels import add_per_rev_axis, figure_title, frequency_axis, psd_label

__all__ = ["airload_figure", "records_figure", "spectra_figure"]


def records_figure(record: xr.Dataset, revolutions: float = 4.0) -> Figure:
    """The first revolutions of every channel of a record, one panel per channel.

    Parameters
    ----------
    record : xarray.Dataset
        A record (:mod:`rotorrandom.experiment.records`).
    revolutions : float
        How many revolutions to show (uses ``attrs["rotor_speed"]``; 1 s otherwise).

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = list(record.data_vars)
    fig = Figure(figsize=(8, 1.6 * len(names) + 0.6), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    speed = record.attrs.get("rotor_speed")
    span = revolutions * 2 * np.pi / float(speed) if speed else 1.0
    t = record["time"].values
    show = t <= t[0] + span
    for ax, name in zip(axes, names, strict=True):
        ax.plot(t[show], record[name].values[show], lw=0.8)
        ax.set_ylabel(f"{name}\n[{record[name].attrs.get('units', '1')}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(f"time [{record['time'].attrs.get('units', 's')}]")
    shown = f"first {revolutions:g} revolutions" if speed else "first second"
    fig.suptitle(figure_title(f"Records, {shown}", record) + _rotor_words(record), fontsize=9)
    return fig


def spectra_figure(analysis: xr.Dataset) -> Figure:
    """Measured rotor spectra with confidence bands, and the hot-wire coherence.

    Drawn in the result's PSD convention (two-sided per rad/rev, or one-sided per Hz
    after :func:`rotorrandom.spectra.conventions.apply_psd_convention`), with a
    per-rev axis on top of a time-frequency axis.

    Parameters
    ----------
    analysis : xarray.Dataset
        Output of :func:`rotorrandom.experiment.analysis.analyze_records`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rotor = [n for n in ("teeter", "root_moment") if n in analysis.data_vars]
    quantity = {"teeter": "teeter angle", "root_moment": "root moment / (I_b Omega^2)"}
    panels = len(rotor) + int("hotwire_coherence" in analysis.data_vars)
    fig = Figure(figsize=(7, 2.9 * panels + 0.5), layout="constrained")
    axes = fig.subplots(panels, 1, squeeze=False)[:, 0]
    speed = analysis.attrs.get("rotor_speed")
    for ax, name in zip(axes, rotor, strict=False):
        _, w, xlabel = frequency_axis(analysis[name])
        ax.fill_between(w, analysis[f"{name}_lower"], analysis[f"{name}_upper"], alpha=0.3,
                        label="95 % chi-square band")
        ax.semilogy(w, analysis[name], lw=1, label="Welch estimate")
        ax.set_ylabel(psd_label(analysis[name], quantity[name]).replace(" PSD,", " PSD,\n"),
                      fontsize=8)
        ax.set_xlabel(xlabel, fontsize=8)
        add_per_rev_axis(ax, analysis[name], speed)
        ax.legend(fontsize=8)
    if "hotwire_coherence" in analysis.data_vars:
        ax = axes[-1]
        coherence = analysis["hotwire_coherence"]
        dim = coherence.dims[0]
        wt = analysis[dim].values
        unit = analysis[dim].attrs.get("frequency_unit", "rad/s")
        ax.plot(wt, coherence, ".", label="measured")
        if {"scale_length", "probe_separation", "mean_speed"} <= set(analysis.attrs):
            omega = wt * (2 * np.pi if unit == "Hz" else 1.0)  # the fit is in rad/s
            rho = hotwire_coherence(omega, analysis.attrs["probe_separation"],
                                    analysis.attrs["scale_length"], analysis.attrs["mean_speed"])
            ax.plot(wt, rho**2, label=f"fit, L = {analysis.attrs['scale_length']:.2f} m")
        ax.set_xlabel({"Hz": "frequency [Hz]"}.get(unit, "angular frequency [rad/s]"),
                      fontsize=8)
        ax.set_ylabel("hot-wire coherence [1]", fontsize=8)
        ax.set_xlim(0, wt[min(len(wt) - 1, 60)])
        ax.legend(fontsize=8)
    fig.suptitle(figure_title("Measured rotor spectra and hot-wire coherence", analysis)
                 + _rotor_words(analysis), fontsize=9)
    return fig


def _rotor_words(ds: xr.Dataset) -> str:
    """``"; Omega = 40 rad/s, Lock number 6"`` from the attrs that are there.

    (:func:`~rotorrandom.plotting.labels.figure_title` gives the advance ratio.)
    """
    words = []
    if "rotor_speed" in ds.attrs:
        words.append(f"Omega = {float(ds.attrs['rotor_speed']):.4g} rad/s")
    if "lock_number" in ds.attrs:
        words.append(f"Lock number {float(ds.attrs['lock_number']):g}")
    return "; " + ", ".join(words) if words else ""


def airload_figure(
    results: Mapping[str, xr.Dataset], truth: xr.Dataset | None = None
) -> Figure:
    """Inferred angle-of-attack spectra by model method, with bootstrap bounds.

    Drawn in the results' PSD convention, over their frequency coordinate (the
    hat-function nodes); ``truth`` must be in the same convention.

    Parameters
    ----------
    results : mapping of str to xarray.Dataset
        Method -> output of
        :func:`rotorrandom.experiment.identification.infer_airload_spectrum`.
    truth : xarray.Dataset, optional
        Known input spectra over a frequency coordinate
        (e.g. :func:`rotorrandom.experiment.virtual_rig.rig_truth`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    first = next(iter(results.values()))
    inputs = list(first["input"].values)
    _, nodes, xlabel = frequency_axis(first["airload_psd"])
    fig = Figure(figsize=(7, 3 * len(inputs) + 0.5), layout="constrained")
    axes = fig.subplots(len(inputs), 1, squeeze=False)[:, 0]
    speed = first.attrs.get("rotor_speed")
    for ax, name in zip(axes, inputs, strict=True):
        for method, res in results.items():
            sel = res.sel(input=name)
            line = ax.semilogy(nodes, sel["airload_psd"], "o-", ms=3, label=method)[0]
            if np.all(np.isfinite(sel["lower"])):
                ax.fill_between(nodes, np.maximum(sel["lower"], 1e-30), sel["upper"],
                                color=line.get_color(), alpha=0.15)
        top = float(nodes[-1])
        if truth is not None and name in truth.data_vars:
            _, x, _ = frequency_axis(truth[name])
            keep = x <= top
            ax.semilogy(x[keep], truth[name].values[keep], "k--", lw=1, label="known input")
        values = np.concatenate([r.sel(input=name)["airload_psd"].values for r in results.values()])
        positive = values[values > 0]
        if positive.size:  # zero NNLS coefficients and bounds would stretch the log axis
            ax.set_ylim(positive.min() / 10, positive.max() * 3)
        ax.set_xlim(0, top)
        ax.set_ylabel(psd_label(first["airload_psd"], name).replace(" PSD,", " PSD,\n"),
                      fontsize=8)
        ax.set_xlabel(xlabel, fontsize=8)
        add_per_rev_axis(ax, first["airload_psd"], speed)
        ax.legend(fontsize=8, title="model method", title_fontsize=8)
    fig.suptitle(figure_title("Inferred angle-of-attack spectra (95 % bootstrap bounds)",
                              first) + _rotor_words(first), fontsize=9)
    return fig
