"""``rotorrandom manoeuvre``: random flapping through a rotor run-down or transition."""

from __future__ import annotations

from pathlib import Path

import click

from rotorrandom.commands._common import out_option
from rotorrandom.commands.output import psd_convention_option
from rotorrandom.progress import stage

__all__ = ["command"]


@click.command("manoeuvre")
@click.argument("case", required=False, default="run-down")
@out_option()
@click.option("--realizations", type=int, default=None,
              help="Monte Carlo manoeuvres [default: the case's [schedule] value; 0: none].")
@psd_convention_option()
def command(case: str, out: Path, realizations: int | None, psd_convention: str) -> None:
    """Flapping variance history, crossings and evolutionary spectrum through CASE's [schedule].

    CASE is a blade case with a [schedule] table (default: the packaged "run-down",
    the articulated rotor slowing from 100 % to 20 % speed in 30 s at 20 m/s).
    """
    import numpy as np

    from rotorrandom.commands._common import user_errors, write_results
    from rotorrandom.commands.output import Column, Table, emit_table
    from rotorrandom.plotting import manoeuvre as plots
    from rotorrandom.plotting.labels import figure_title
    from rotorrandom.spectra.conventions import apply_psd_convention
    from rotorrandom.studies.manoeuvre import manoeuvre_study

    with user_errors(), stage("random flapping through the schedule"):
        ds = manoeuvre_study(case, realizations=realizations)
        ds = apply_psd_convention(ds, psd_convention)  # spectra over time in seconds
    a = ds.attrs
    title = figure_title(f"Manoeuvre: Lock number {a['lock_number']:.4g}, R = {a['radius']:g} "
                         f"m; {a['theory']}", ds)
    t = ds["frozen_time"].values
    exact = np.interp(t, ds["time"], ds["rms"])
    worst = int(np.argmax(np.abs(ds["locally_stationary_error"].values)))
    notes = [f"locally stationary approximation: largest variance error "
             f"{100 * float(ds['locally_stationary_error'][worst]):+.1f} % at t = "
             f"{float(ds['frozen_time'][worst]):.2f} s"]
    if "moment_variance" in ds:
        rms = np.sqrt(ds["moment_variance"].values)
        joint = int(np.argmax(rms.max(axis=0)))
        when = int(np.argmax(rms[:, joint]))
        notes.append(f"blade ({a.get('blade_modes', '')} modes): RMS moment at joint r = "
                     f"{float(ds['joint'][joint]):.2f} m: start {rms[0, joint]:.2f} N m, "
                     f"largest {rms[when, joint]:.2f} N m at t = "
                     f"{float(ds['time'][when]):.2f} s, end {rms[-1, joint]:.2f} N m")
    emit_table(Table(
        "manoeuvre_history", f"{title}\nRMS flapping through the schedule",
        [Column("time", "s", ".2f"), Column("rotor speed Omega", "rad/s", ".3f"),
         Column("advance ratio mu", "1", ".3f"), Column("RMS beta", "deg", ".4f"),
         Column("RMS beta, locally stationary", "deg", ".4f"),
         Column("variance error, locally stationary", "%", "+.1f")],
        [(t[i], float(np.interp(t[i], ds["time"], ds["rotor_speed"])),
          float(np.interp(t[i], ds["time"], ds["advance_ratio"])), np.degrees(exact[i]),
          np.degrees(np.sqrt(float(ds["locally_stationary_variance"][i]))),
          100 * float(ds["locally_stationary_error"][i])) for i in range(t.size)],
        notes,
    ), out)
    notes = ["exact: Rice with the correlated beta, beta' through the schedule"]
    if "mc_variance" in ds:
        z = (ds["mc_variance"] - ds["variance"]) / ds["mc_variance_standard_error"]
        inside = float(np.mean(np.abs(z.values) <= 3))
        notes.append(
            f"Monte Carlo, {a['realizations']} manoeuvres: variance within 3 standard errors "
            f"of the exact history at {100 * inside:.1f} % of {z.size} times (largest "
            f"{float(np.abs(z).max()):.2f}); zero up-crossings "
            f"{float(ds['mc_upcrossings']):.3f} +- {float(ds['mc_upcrossings_standard_error']):.3f}"
            f" (exact {float(ds['expected_upcrossings'].sel(level=0.0, method='nearest')):.3f})")
    if "estimated_psd" in ds:
        z = (ds["estimated_psd"] - ds["expected_estimated_psd"]) / ds[
            "estimated_psd_standard_error"]
        notes.append(
            f"evolutionary spectrum estimated from the records (Hann frame "
            f"{a['estimate_frame_seconds']:.2f} s, resolution "
            f"{a['estimate_frequency_resolution'] / (2 * np.pi):.2f} Hz): within 3 standard "
            f"errors of its exact expectation at {100 * float(np.mean(np.abs(z.values) <= 3)):.1f}"
            f" % of {z.size} points")
    emit_table(Table(
        "manoeuvre_crossings", f"{title}\nexpected up-crossings of beta over the manoeuvre",
        [Column("level beta", "deg", ".4g"), Column("expected up-crossings", "1", ".3f")],
        [(np.degrees(level), float(ds["expected_upcrossings"].sel(level=level)))
         for level in ds["level"].values],
        notes,
    ), out)
    figures = {"manoeuvre_variance.png": plots.variance_history(ds),
               "manoeuvre_spectrum.png": plots.evolutionary_figure(ds)}
    if "estimated_psd" in ds:
        figures["manoeuvre_estimate.png"] = plots.estimate_figure(ds)
    write_results(out, {"manoeuvre.nc": ds}, figures)
    from rotorrandom.commands.headlines import manoeuvre_headline
    from rotorrandom.commands.output import emit_headline

    emit_headline(manoeuvre_headline(ds), out)
