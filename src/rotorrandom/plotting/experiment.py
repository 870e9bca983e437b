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
from rotorrandom.units import spectrum_label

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
    fig = Figure(figsize=(8, 1.6 * len(names)), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    speed = record.attrs.get("rotor_speed")
    span = revolutions * 2 * np.pi / float(speed) if speed else 1.0
    t = record["time"].values
    show = t <= t[0] + span
    for ax, name in zip(axes, names, strict=True):
        ax.plot(t[show], record[name].values[show], lw=0.8)
        ax.set_ylabel(f"{name}\n[{record[name].attrs.get('units', '')}]", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    return fig


def spectra_figure(analysis: xr.Dataset) -> Figure:
    """Measured rotor spectra with confidence bands, and the hot-wire coherence.

    Parameters
    ----------
    analysis : xarray.Dataset
        Output of :func:`rotorrandom.experiment.analysis.analyze_records`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rotor = [n for n in ("teeter", "root_moment") if n in analysis.data_vars]
    panels = len(rotor) + int("hotwire_coherence" in analysis.data_vars)
    fig = Figure(figsize=(7, 2.8 * panels), layout="constrained")
    axes = fig.subplots(panels, 1, squeeze=False)[:, 0]
    w = analysis["omega"].values
    for ax, name in zip(axes, rotor, strict=False):
        ax.fill_between(w, analysis[f"{name}_lower"], analysis[f"{name}_upper"], alpha=0.3,
                        label="95 % chi-square band")
        ax.semilogy(w, analysis[name], lw=1, label="Welch estimate")
        ax.set_ylabel(f"{name} PSD\n[{analysis[name].attrs.get('units', '')}]", fontsize=8)
        ax.set_xlabel("omega [per rev] (two-sided PSD)")
        ax.legend(fontsize=8)
    if "hotwire_coherence" in analysis.data_vars:
        ax = axes[-1]
        wt = analysis["omega_time"].values
        ax.plot(wt, analysis["hotwire_coherence"], ".", label="measured")
        if {"scale_length", "probe_separation", "mean_speed"} <= set(analysis.attrs):
            rho = hotwire_coherence(wt, analysis.attrs["probe_separation"],
                                    analysis.attrs["scale_length"], analysis.attrs["mean_speed"])
            ax.plot(wt, rho**2, label=f"fit, L = {analysis.attrs['scale_length']:.2f} m")
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel("hot-wire coherence")
        ax.set_xlim(0, wt[min(len(wt) - 1, 60)])
        ax.legend(fontsize=8)
    return fig


def airload_figure(
    results: Mapping[str, xr.Dataset], truth: xr.Dataset | None = None
) -> Figure:
    """Inferred angle-of-attack spectra by model method, with bootstrap bounds.

    Parameters
    ----------
    results : mapping of str to xarray.Dataset
        Method -> output of
        :func:`rotorrandom.experiment.identification.infer_airload_spectrum`.
    truth : xarray.Dataset, optional
        Known input spectra over ``omega``
        (e.g. :func:`rotorrandom.experiment.virtual_rig.rig_truth`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    first = next(iter(results.values()))
    inputs = list(first["input"].values)
    fig = Figure(figsize=(7, 3 * len(inputs)), layout="constrained")
    axes = fig.subplots(len(inputs), 1, squeeze=False)[:, 0]
    for ax, name in zip(axes, inputs, strict=True):
        for method, res in results.items():
            sel = res.sel(input=name)
            line = ax.semilogy(sel["node"], sel["airload_psd"], "o-", ms=3, label=method)[0]
            if np.all(np.isfinite(sel["lower"])):
                ax.fill_between(sel["node"], np.maximum(sel["lower"], 1e-30), sel["upper"],
                                color=line.get_color(), alpha=0.15)
        top = float(first["node"].values[-1])
        if truth is not None and name in truth.data_vars:
            keep = truth["omega"].values <= top
            ax.semilogy(truth["omega"].values[keep], truth[name].values[keep], "k--", lw=1,
                        label="known input")
        values = np.concatenate([r.sel(input=name)["airload_psd"].values for r in results.values()])
        positive = values[values > 0]
        if positive.size:  # zero NNLS coefficients and bounds would stretch the log axis
            ax.set_ylim(positive.min() / 10, positive.max() * 3)
        ax.set_xlim(0, top)
        ax.set_ylabel(f"S {name}\n[{spectrum_label('rad', 'per rev')}]", fontsize=8)
        ax.set_xlabel("omega [per rev] (two-sided)")
        ax.legend(fontsize=8)
    return fig
