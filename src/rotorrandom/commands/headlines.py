"""Each command's key result, in one sentence, with the method and why it is the one used.

A command prints its headline last (:func:`rotorrandom.commands.output.emit_headline`)
and its ``summary.html`` opens with it. The fatigue headline lives with its command
(:func:`rotorrandom.commands.fatigue.fatigue_headline`); the others are here, one
function per result, each taking the study the command printed.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorrandom.commands.output import Headline
from rotorrandom.plotting.flapping import _STYLE
from rotorrandom.plotting.labels import display_unit

__all__ = [
    "approximations_headline",
    "bending_headline",
    "figure2_headline",
    "forward_flight_headline",
    "manoeuvre_headline",
    "modes_headline",
    "rotational_headline",
    "simulate_headline",
    "spectrum_headline",
    "sweep_headline",
]


def _largest(study: xr.Dataset, name: str, dim: str) -> tuple[float, float, str, int]:
    """(value in its display unit, radius, display unit, index) of the largest ``name``."""
    values = np.asarray(study[name].values, dtype=float)
    j = int(np.nanargmax(values))
    scale, unit = display_unit(str(study[name].attrs.get("units", "")), values)
    return float(values[j]) * scale, float(study[dim][j]), unit, j


def bending_headline(study: xr.Dataset) -> Headline:
    """Largest RMS stress (or moment) along the blade in hover, and where.

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.bending.bending_study`.

    Returns
    -------
    Headline
    """
    a = study.attrs
    second = "stress" if "rms_stress" in study else "moment"
    value, r, unit, j = _largest(study, f"rms_{second}", "joint")
    details = [
        f"moment zero up-crossings there: {float(study.zero_crossing_rate_moment[j]):.3g} per "
        f"second (Rice, from the moment PSD's moments)",
        f"largest RMS deflection {float(np.max(study.rms_deflection.values)):.4g} m at r = "
        f"{float(study.station[int(np.argmax(study.rms_deflection.values))]):.2f} m",
    ]
    check = a.get("lyapunov_check_moment")
    why = (f"the {a['method']} method ({a['route']} mean squares), eqs. 4.2.5-4.2.8 with stress "
           "by eq. 4.4.20, is the report's exact hover solution")
    if check is not None:
        why += (f"; the exact Lyapunov covariance agrees to {float(check):.1e} (relative, "
                "moment)")
    return Headline(
        f"largest RMS bending {second} {value:.4g} {unit} at r = {r:.2f} m (hover, gust "
        f"{a['gust_spectrum']} sigma = {float(a['gust_sigma']):g} m/s)", why, details)


def forward_flight_headline(study: xr.Dataset) -> Headline:
    """Largest RMS stress (or moment) over the revolution in forward flight, and where.

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.forward_flight.forward_flight_study`.

    Returns
    -------
    Headline
    """
    a = study.attrs
    second = "stress" if "rms_stress" in study else "moment"
    value, r, unit, j = _largest(study, f"rms_{second}", "joint")
    by_az = np.asarray(study[f"rms_{second}_by_azimuth"].values[:, j], dtype=float)
    scale, _ = display_unit(str(study[f"rms_{second}"].attrs.get("units", "")),
                            study[f"rms_{second}"].values)
    k = int(np.argmax(by_az))
    psi = float(np.rad2deg(study.azimuth.values[k]))
    details = [
        f"RMS {second} over the azimuth at r = {r:.2f} m: {scale * by_az.min():.4g} to "
        f"{scale * by_az.max():.4g} {unit}, largest at psi = {psi:.0f} deg",
        f"moment zero up-crossings there: {float(study.zero_crossing_rate_moment[j]):.3g} per "
        "second (time average of the cyclostationary Rice rate)",
    ]
    q = "stress" if "deterministic_stress" in study else "moment"
    if f"max_{q}" in study:
        c = int(a["critical_joint_index"])
        det = np.asarray(study[f"deterministic_{q}"].values, dtype=float)
        d_scale, d_unit = display_unit(str(study[f"deterministic_{q}"].attrs.get("units", "")),
                                       det)
        k = float(a["sigmas"])
        high, low = float(study[f"max_{q}"][c]), float(study[f"min_{q}"][c])
        top, word = (high, "+") if high >= -low else (low, "-")
        where = float(np.rad2deg(study[f"{'max' if word == '+' else 'min'}_{q}_azimuth"][c]))
        details.append(
            f"with the trim ({a['trim_mode']} trim, {a['trim_inflow']}): deterministic {q} "
            f"s_d from {d_scale * det.min():.4g} to {d_scale * det.max():.4g} {d_unit}; "
            f"extreme of s_d {word} {k:g} sigma {d_scale * top:.4g} {d_unit} at r = "
            f"{float(study.joint[c]):.2f} m, psi = {where:.0f} deg")
    flow = "with" if int(a.get("reverse_flow", 0)) else "without"
    return Headline(
        f"largest RMS bending {second} {value:.4g} {unit} (time average over the revolution) "
        f"at r = {r:.2f} m, mu = {float(a['advance_ratio']):g}",
        f"the exact periodic covariance of the blade in forward flight ({a['theory']} theory "
        f"{flow} reverse flow): the response is cyclostationary, so its RMS varies over the "
        "azimuth and no stationary method applies", details)


def modes_headline(study: xr.Dataset) -> Headline:
    """The first mode per rev and the mode nearest a rotor harmonic at the design speed.

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.modes.modes_study`.

    Returns
    -------
    Headline
    """
    a = study.attrs
    per_rev = np.asarray(study.frequency_per_rev.values, dtype=float)
    modes = [int(m) for m in study["mode"].values]
    margin = np.abs(per_rev - np.round(per_rev))
    k = int(np.nanargmin(np.where(np.round(per_rev) >= 1, margin, np.inf)))
    details = [
        "per rev at the design speed: " + ", ".join(
            f"mode {m} {p:.3f}" for m, p in zip(modes, per_rev, strict=True)),
        f"damping ratio of mode {modes[0]}: {float(study.damping_ratio[0]):.3g} (complex "
        "modes with the aerodynamic damping, Section 4.4)",
    ]
    return Headline(
        f"first flap mode {per_rev[0]:.3f} per rev ({float(study.frequency_hz[0]):.4g} Hz); "
        f"nearest a rotor harmonic: mode {modes[k]} at {per_rev[k]:.3f} per rev, "
        f"{100 * margin[k] / max(round(per_rev[k]), 1):.1f} % from {round(per_rev[k]):d}/rev",
        f"real normal modes of the rotating {a['root']} blade with {a['elements']} rigid "
        "elements (Section 4.3), undamped: the frequencies a harmonic excitation meets",
        details)


def figure2_headline(ds: xr.Dataset, sweep: xr.Dataset) -> Headline:
    """The stability boundaries of the sweep, and the report method's error in Figure 2.

    Parameters
    ----------
    ds : xarray.Dataset
        :func:`rotorrandom.flapping.figure2.figure2_dataset`.
    sweep : xarray.Dataset
        :func:`rotorrandom.flapping.figure2.advance_ratio_comparison`.

    Returns
    -------
    Headline
    """
    labels = [str(e) for e in sweep["equation"].values]
    bounds = [float(sweep.sel(equation=e)["stability_boundary"]) for e in labels]
    errors = np.abs(np.asarray(ds["variance_error"].values, dtype=float))
    methods = [str(m) for m in ds["method"].values]
    details = []
    errors = np.moveaxis(errors, ds["variance_error"].dims.index("method"), -1)
    for i, m in enumerate(methods):
        row = errors[..., i]
        if m != "harmonic" and np.any(np.isfinite(row)):
            name = _STYLE.get(m, {}).get("label", m)
            details.append(f"Figure 2, {name}: variance error up to {100 * np.nanmax(row):.1f} "
                           "% against the exact variance (harmonic transfer functions)")
    details.append(f"Lock number {sweep.attrs['lock_number']:g}; RMS flapping against mu in "
                   "advance_ratio_sweep_*.csv")
    return Headline(
        "flapping stability boundary " + "; ".join(
            f"mu = {b:.4f} ({e})" for e, b in zip(labels, bounds, strict=True)),
        "Floquet multipliers of the periodic flapping equation (monodromy matrix, exact): "
        "beyond the boundary a multiplier leaves the unit circle and no stationary random "
        "response exists", details)


def spectrum_headline(ds: xr.Dataset, cutoff: float) -> Headline:
    """RMS of the gust and its zero up-crossing rate within the band limit.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.studies.spectrum.spectrum_study`.
    cutoff : float
        The band limit [per rev] of the band-limited statistics.

    Returns
    -------
    Headline
    """
    q = ds["rms"].attrs.get("units", "")
    total = float(ds["zero_crossing_rate_per_second"])
    limited = float(ds["zero_crossing_rate_band_limited_per_second"])
    details = [f"variance {float(ds['variance']):.6g} ({q})^2; within |nu| <= {cutoff:g} per "
               f"rev {float(ds['variance_band_limited']):.6g} ({q})^2"]
    if not np.isfinite(total):
        details.append("the zero up-crossing rate of the whole spectrum is infinite (its m2 "
                       "diverges): only a band-limited rate is a number")
    return Headline(
        f"gust RMS {float(ds['rms']):.4g} {q}; zero up-crossings {limited:.4g} per second "
        f"({2 * np.pi * float(ds['zero_crossing_rate_band_limited']):.4g} per rev) within "
        f"{cutoff:g} per rev",
        "the spectral moments of eqs. 2.1.14-2.1.17 (Rice) of the gust spectrum in azimuth "
        "frequency, exact quadrature", details)


def rotational_headline(ds: xr.Dataset, radius: float) -> Headline:
    """The rotationally sampled spectrum's largest rise over the fixed point, at a harmonic.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.studies.spectrum.rotational_spectrum_study`.
    radius : float
        The station's radius [m].

    Returns
    -------
    Headline
    """
    ratio = np.asarray(ds["ratio_at_harmonic"].values, dtype=float)
    harmonics = ds["ratio_at_harmonic"].coords[ds["ratio_at_harmonic"].dims[0]].values
    k = int(np.nanargmax(ratio))
    a = ds.attrs
    return Headline(
        f"rotating station r = {radius:g} m: PSD {ratio[k]:.3g} times the fixed point's at "
        f"{float(harmonics[k]):g} per rev (the {float(harmonics[k]):g}P peak)",
        "rotational sampling of the space-time turbulence field (the correlation along the "
        "station's circle, Fourier transformed): the rotor sees the eddies it cuts each "
        "revolution, which a fixed-point spectrum cannot show",
        [f"variance {a['variance']:.6g} (m/s)^2 either way (sampling moves power, it adds "
         "none)"])


def sweep_headline(combined: xr.Dataset, name: str, grid: list[str]) -> Headline:
    """The largest and least value of the sweep's headline quantity, and at which point.

    Parameters
    ----------
    combined : xarray.Dataset
        :meth:`rotorrandom.sweep.SweepStore.combine`.
    name : str
        The headline variable.
    grid : list of str
        The grid axes.

    Returns
    -------
    Headline
    """
    from rotorrandom.plotting.sweep import _words

    da = combined[name]
    values = np.asarray(da.values, dtype=float)
    scale, unit = display_unit(str(da.attrs.get("units", "")), values)
    what = str(da.attrs.get("long_name", name))

    def where(index: int) -> str:
        at = np.unravel_index(index, values.shape)
        return ", ".join(f"{_words(str(d))} = {combined[d].values[i]}"
                         for d, i in zip(da.dims, at, strict=True))

    high, low = int(np.nanargmax(values)), int(np.nanargmin(values))
    ok = int(combined.attrs.get("points_ok", np.isfinite(values).sum()))
    return Headline(
        f"{what}: {scale * values.flat[high]:.4g} {unit} at {where(high)}, the highest of "
        "the sweep",
        f"each point is the {combined.attrs['model']} model's own study (the numbers of the "
        "single command at that point)",
        [f"least {scale * values.flat[low]:.4g} {unit} at {where(low)}; {ok} points computed "
         f"over {', '.join(grid)}"])


def manoeuvre_headline(ds: xr.Dataset) -> Headline:
    """The largest RMS flapping through the schedule and when, against the frozen estimate.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.studies.manoeuvre.manoeuvre_study`.

    Returns
    -------
    Headline
    """
    rms = np.asarray(ds["rms"].values, dtype=float)
    k = int(np.nanargmax(rms))
    t = float(ds["time"][k])
    error = np.asarray(ds["locally_stationary_error"].values, dtype=float)
    worst = int(np.nanargmax(np.abs(error)))
    details = [f"the locally stationary (frozen) approximation errs by up to "
               f"{100 * error[worst]:+.1f} % in variance, at t = "
               f"{float(ds['frozen_time'][worst]):.2f} s"]
    if "moment_variance" in ds:
        moment = np.sqrt(np.asarray(ds["moment_variance"].values, dtype=float))
        j = int(np.argmax(moment.max(axis=0)))
        when = int(np.argmax(moment[:, j]))
        details.append(f"largest RMS bending moment {moment[when, j]:.4g} N m at joint r = "
                       f"{float(ds['joint'][j]):.2f} m, t = {float(ds['time'][when]):.2f} s")
        if "blade_modal_error" in ds:
            details.append(modal_check(ds, j))
    return Headline(
        f"largest RMS flapping {np.degrees(rms[k]):.4g} deg at t = {t:.2f} s (rotor speed "
        f"{float(ds['rotor_speed'][k]):.4g} rad/s, mu = {float(ds['advance_ratio'][k]):.3g})",
        "the exact covariance propagation of the time-varying system (no stationarity "
        "assumed): a run-down or transition is not a sequence of steady states",
        details)


def modal_check(ds: xr.Dataset, joint: int) -> str:
    """The manoeuvre blade's modal-truncation check at the start, in words.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.studies.manoeuvre.manoeuvre_study` with the blade.
    joint : int
        Index of the joint quoted.

    Returns
    -------
    str
    """
    error = np.asarray(ds["blade_modal_error"].values, dtype=float)
    chosen, other = (str(r) for r in ds["reading"].values)
    a = ds.attrs
    return (f"{a['blade_modes']} modes, {chosen} outputs (checked at the start against all "
            f"modes: {100 * error[0, joint]:+.2f} % at that joint, RMS over the joints "
            f"{100 * a['blade_modal_rms_error']:.2f} %; {other} outputs "
            f"{100 * error[1, joint]:+.2f} % and {100 * a['blade_modal_rms_error_other']:.2f} %)")


def approximations_headline(study: xr.Dataset, second: str) -> Headline:
    """The worst Section 6.3 approximation and its largest RMS error.

    Parameters
    ----------
    study : xarray.Dataset
        From :func:`rotorrandom.studies.approximations.approximations_study`.
    second : str
        ``"stress"`` or ``"moment"``: the joint quantity of the study.

    Returns
    -------
    Headline
    """
    from rotorrandom.plotting.bending import approximation_label

    error = study[f"peak_{second}_error"].max("lock_number")
    names = [str(n) for n in study["approximation"].values]
    values = np.asarray(error.values, dtype=float)
    worst, best = int(np.nanargmax(values)), int(np.nanargmin(values))
    return Headline(
        f"largest RMS {second} error {100 * values[worst]:.3g} % of the peak: "
        f"{approximation_label(names[worst])}",
        "each approximation against the exact admittance result (eq. 4.2.5) on the same "
        "blade and gust, over the Lock numbers of the study",
        [f"smallest: {approximation_label(names[best])}, {100 * values[best]:.2g} %; every "
         "measure in approximations.csv"])


def simulate_headline(ds: xr.Dataset) -> Headline:
    """The simulated RMS of the first channel against the exact one, with its error.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`rotorrandom.studies.time_series.time_series_study`.

    Returns
    -------
    Headline
    """
    names = ds.attrs["channels"].split()
    name = next((n for n in names if ds[n].ndim == 2), names[0])
    sim = np.asarray(ds[f"{name}_rms"].values, dtype=float)
    exact = np.asarray(ds[f"{name}_exact_rms"].values, dtype=float)
    se = np.asarray(ds[f"{name}_rms_standard_error"].values, dtype=float)
    j = int(np.nanargmax(exact)) if exact.ndim else 0
    sim, exact, se = (float(np.ravel(v)[j]) for v in (sim, exact, se))
    unit = ds[name].attrs.get("units", "")
    z = (sim - exact) / se if se > 0 else float("nan")
    details = [f"{ds.attrs['realizations']} record(s) of {ds.attrs['revolutions']} revolutions; "
               "every channel in time_series_rms*.csv"]
    summed = ds.attrs.get("records") == "deterministic + random"
    if summed:
        part = np.asarray(ds[f"{name}_deterministic"].values, dtype=float)
        details.append(f"records: deterministic + random; the trim's periodic "
                       f"{name.replace('_', ' ')} from {part.min():.4g} to "
                       f"{part.max():.4g} {unit} is added (the RMS above is of the random "
                       "part)")
    return Headline(
        f"{name.replace('_', ' ')}: simulated RMS{' of the random part' if summed else ''} "
        f"{sim:.4g} {unit} against the exact {exact:.4g} {unit} ({z:+.2f} standard errors)",
        "records by exact discretisation of the same system (no integration error); the "
        "exact RMS is its periodic Lyapunov covariance, so the difference is sampling alone",
        details)
