"""What ``rotorrandom manoeuvre`` computes: random flapping through a manoeuvre (issue 17).

For a blade case with a ``[schedule]`` table: the rigid flapping blade of eq.
3.1.1 (``[schedule] theory = "report"``) or the strip theory (``"strip"``, with the
blade's hinge offset and reverse flow); Lock number and radius of the case's blade) in
physical time
through the schedule (:mod:`rotorrandom.flapping.manoeuvre`), driven by the case's
``[gust]`` (built at the blade's nominal rotor speed: the atmosphere does not
change with the rotor):

- the exact variance history by covariance propagation from the frozen rotor's
  periodic covariance at the start, with the correlated-Rice up-crossing rates
  and the expected number of up-crossings over the manoeuvre;
- the locally stationary approximation: the periodic variance at psi(t) of the
  rotor frozen at each instant, and its error against the exact history;
- the exact evolutionary (Priestley) spectrum of beta at the comparison times;
- a Monte Carlo ensemble of the manoeuvre with the standard errors of its
  variance, against the exact history.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.blade.manoeuvre import blade_manoeuvre_system
from rotorrandom.cases.bending import BladeCaseFile, load_blade_case
from rotorrandom.errors import InputError
from rotorrandom.estimation.evolutionary import (
    evolutionary_estimate,
    expected_evolutionary_estimate,
)
from rotorrandom.flapping.manoeuvre import (
    REPORT,
    SAMPLES_PER_REV,
    FlapTheory,
    flapping_manoeuvre,
    frozen_covariance,
    manoeuvre_grid,
    manoeuvre_system,
)
from rotorrandom.periodic.evolutionary import evolutionary_spectrum
from rotorrandom.periodic.time_varying import (
    periodic_covariances,
    propagate_covariance,
    step_maps,
)
from rotorrandom.progress import mark
from rotorrandom.response.approximations import lock_number
from rotorrandom.simulation.manoeuvre import simulate_manoeuvre

__all__ = ["manoeuvre_study"]

#: Frequencies of the evolutionary spectrum, from 0 to SPECTRUM_PER_REV times the
#: largest rotor speed of the schedule.
SPECTRUM_FREQUENCIES = 301
SPECTRUM_PER_REV = 3.0
#: Default reporting times per revolution at the fastest rotor speed.
REPORT_SAMPLES_PER_REV = 16
#: Samples per revolution (at the fastest rotor speed) of the Monte Carlo records: the
#: exact history's grid, so that both step with one set of maps.
MC_SAMPLES_PER_REV = SAMPLES_PER_REV
#: Frame of the short-time Fourier estimate [revolutions at the start speed], and its
#: frequencies (to SPECTRUM_PER_REV times the fastest rotor speed).
ESTIMATE_FRAME_REVS = 8.0
ESTIMATE_FREQUENCIES = 60
#: Run-in before the schedule for the frequency response [flap decay times].
RUN_IN_DECAY_TIMES = 30.0


def _hinge_lock_number(model, hinge: float) -> float:
    """gamma = rho a c R^4 / I_b with I_b about the hinge, as the strip theory takes it.

    The strip equation (:mod:`rotorrandom.flapping.strip_theory`) is normalised by the
    flap inertia about the hinge, ``I_b = sum m_n (x_n - e)^2``; the report's Lock number
    (:func:`~rotorrandom.response.approximations.lock_number`) takes it about the axis,
    12 % lower for the articulated blade (e/R = 0.036). The chord is the element-length
    mean.
    """
    x = np.asarray(model.positions, dtype=float)
    lengths = np.asarray(model.lengths, dtype=float)
    chord = float(np.sum(np.asarray(model.chord, dtype=float) * lengths) / np.sum(lengths))
    radius = float(x[-1] + lengths[-1] / 2)
    inertia = float(np.sum(np.asarray(model.element_mass) * (x - hinge) ** 2))
    return model.air_density * model.lift_slope * chord * radius**4 / inertia


def _add_estimate(ds: xr.Dataset, mc: xr.Dataset, system, start, fine: np.ndarray,
                  schedule, maps) -> None:
    """The short-time Fourier estimate from the Monte Carlo records and its exact expectation."""
    h = float(fine[1] - fine[0])
    # 8 revolutions at the start speed, but at least 4 frames over a short schedule
    frame = max(8, min(round(ESTIMATE_FRAME_REVS * 2 * np.pi / float(schedule.rotor_speed[0])
                             / h), fine.size // 4))
    top = SPECTRUM_PER_REV * float(schedule.rotor_speed.max())
    omega = np.linspace(top / ESTIMATE_FREQUENCIES, top, ESTIMATE_FREQUENCIES)
    estimate = evolutionary_estimate(mc["record"].sel(output="beta").values, h, omega,
                                     frame_samples=frame, start_time=float(fine[0]))
    covariance = propagate_covariance(system, start, fine, maps=maps)["state_covariance"].values
    row = np.zeros(system.n_states)
    row[0] = 1.0
    expected = expected_evolutionary_estimate(maps.transition, covariance, row, h, omega,
                                              frame_samples=frame)
    ds.coords["frame_time"] = ("frame_time", estimate["time"].values, {"units": "s"})
    ds.coords["estimate_omega"] = ("estimate_omega", omega, units.frequency_attrs("rad/s"))
    dims = ("frame_time", "estimate_omega")
    unit = units.spectrum_attrs("rad", "rad/s")
    ds["estimated_psd"] = (dims, estimate["psd"].values,
                           {**unit, "long_name": "short-time Fourier estimate from the records"})
    ds["estimated_psd_standard_error"] = (dims, estimate["psd_standard_error"].values, unit)
    ds["expected_estimated_psd"] = (
        dims, expected,
        {**unit, "long_name": "exact expectation of the estimate (window and sampling)"})
    ds.attrs["estimate_frame_seconds"] = float(estimate.attrs["frame_seconds"])
    ds.attrs["estimate_frequency_resolution"] = float(estimate.attrs["frequency_resolution"])


def _add_blade(ds: xr.Dataset, model, schedule, gust, plan, times: np.ndarray) -> None:
    """The blade's joint-moment variance history through the schedule (blade/manoeuvre.py).

    The N-mode model's state covariance is propagated once; its outputs are read two
    ways, Galerkin and with mode acceleration (the same A and B; blade/manoeuvre.py).
    Each reading is checked at the start against the model with all modes, frozen
    there (its periodic covariance at :data:`START_CHECK_POINTS` instants over the
    revolution, the variances averaged), and the closer (the smaller RMS of the
    relative RMS errors over the joints that carry a moment; Galerkin only when its
    error is below :data:`_CLEARLY_CLOSER` times the other's) is ``moment_variance``. Both
    readings' start errors are stored (``blade_modal_error``) and the other reading's
    history as ``moment_variance_other``.
    """
    held = schedule.frozen_at(schedule.start)
    period = float(held.time[1] - held.time[0])
    flow, modes = plan.reverse_flow, int(plan.blade_modes)
    ways = (("galerkin", False), ("mode acceleration", True))
    readings = {name: blade_manoeuvre_system(model, schedule, gust, modes=modes,
                                             reverse_flow=flow, mode_acceleration=acc)
                for name, acc in ways}
    at_start = {name: blade_manoeuvre_system(model, held, gust, modes=modes,
                                             reverse_flow=flow, mode_acceleration=acc)
                for name, acc in ways}  # the same A, B: one steady covariance serves both
    steady = periodic_covariances(at_start["galerkin"], schedule.start, period,
                                  START_CHECK_POINTS)
    state = propagate_covariance(readings["galerkin"], steady[0], times)[
        "state_covariance"].values
    variance = {name: np.einsum("tpi,tij,tpj->tp", c, state, c)
                for name, c in ((k, system.matrices(times)[2]) for k, system in readings.items())}
    # the check at the start: both readings of the steady response there, averaged over
    # the revolution, against all modes (with all modes kept, the model itself)
    instants = schedule.start + period * np.arange(START_CHECK_POINTS) / START_CHECK_POINTS
    if modes < model.elements:
        full = blade_manoeuvre_system(model, held, gust, modes=model.elements,
                                      reverse_flow=flow)
        reference = _mean_variance(full, instants, periodic_covariances(
            full, schedule.start, period, START_CHECK_POINTS))[:-1]
    else:
        reference = _mean_variance(at_start["galerkin"], instants, steady)[:-1]
    carrying = reference > 1e-6 * reference.max()  # a hinge's zero moment left out
    error = {name: np.sqrt(_mean_variance(system, instants, steady)[:-1][carrying]
                           / reference[carrying]) - 1
             for name, system in at_start.items()}
    score = {name: float(np.sqrt(np.mean(e**2))) for name, e in error.items()}
    # mode acceleration unless Galerkin is clearly closer: with all modes kept the two
    # are equal to rounding, and the choice must not follow the rounding of a tie
    clearly = (modes < model.elements
               and score["galerkin"] < _CLEARLY_CLOSER * score["mode acceleration"])
    chosen, other = (("galerkin", "mode acceleration") if clearly
                     else ("mode acceleration", "galerkin"))
    ds.coords["joint"] = ("joint", np.asarray(model.joint_positions, dtype=float),
                          {"units": "m", "long_name": "joint radius"})
    label = f"blade in {modes} modes, {chosen} outputs"
    ds["moment_variance"] = (("time", "joint"), variance[chosen][:, :-1],
                             {"units": "N2 m2", "long_name": f"variance of the joint moment, "
                              f"{label}"})
    ds["moment_variance_other"] = (
        ("time", "joint"), variance[other][:, :-1],
        {"units": "N2 m2", "long_name": f"the same, {other} outputs (the other reading)"})
    ds["tip_deflection_variance"] = (("time",), variance[chosen][:, -1], {"units": "m2"})
    ds.coords["reading"] = ("reading", [chosen, other])
    joint_error = np.full((2, carrying.size), np.nan)
    joint_error[0, carrying], joint_error[1, carrying] = error[chosen], error[other]
    ds["blade_modal_error"] = (
        ("reading", "joint"), joint_error,
        {"units": "1", "long_name": f"RMS joint moment at the start, {modes} modes over all "
         f"{model.elements}, minus 1 (NaN: no moment)"})
    ds.attrs.update(blade_outputs=chosen, blade_modal_rms_error=score[chosen],
                    blade_modal_rms_error_other=score[other])


def _mean_variance(system, instants: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Output variances of ``system`` from its state covariances at ``instants``, averaged."""
    c = system.matrices(instants)[2]
    return np.einsum("tpi,tij,tpj->p", c, states, c) / instants.size


#: The Galerkin reading is headlined only when its start error is below this fraction
#: of mode acceleration's (mode acceleration was the closer in every case measured,
#: blade/manoeuvre.py; a tie, e.g. all modes kept, keeps it).
_CLEARLY_CLOSER = 0.5
#: Instants over the start's revolution at which the blade's modal check compares the
#: N-mode readings with all modes (the output variance averaged over them).
START_CHECK_POINTS = 8
#: States of the flapping system with the gust filter (2 + a rational filter of order
#: up to 4) used in the memory estimate of a manoeuvre.
_FLAP_STATES = 6


def _require_schedule_memory(schedule, revolutions: float, samples: int, plan,
                             realizations: int | None) -> None:
    """Refuse a schedule whose time grids would not fit in memory, before they are made.

    Per reporting time: step maps, transition and covariance (4 n x n, 8 bytes) of the
    flapping system and, with ``blade_modes``, of the blade's; per Monte Carlo time
    step (:data:`MC_SAMPLES_PER_REV` per revolution): the stored records (2 channels,
    input and state, 8 bytes) of every realisation.
    """
    from rotorrandom.resources import require_memory

    count = plan.realizations if realizations is None else int(realizations)
    n_blade = 2 * plan.blade_modes + 4 if plan.blade_modes else 0
    fine = MC_SAMPLES_PER_REV * revolutions if count else 0.0
    nbytes = 8.0 * (samples * 4 * (_FLAP_STATES**2 + n_blade**2) + count * fine * 4
                    + fine * 4 * _FLAP_STATES**2)
    require_memory(
        f"[schedule] time = {schedule.start:g} .. {schedule.stop:g} s at up to "
        f"{float(schedule.rotor_speed.max()):g} rad/s ({revolutions:.3g} revolutions), "
        f"samples = {samples}, realizations = {count}",
        nbytes,
        f"{samples:.3g} reporting times and {fine:.3g} Monte Carlo steps x {count} "
        "realisations; use a shorter schedule, fewer samples or realisations",
    )


def manoeuvre_study(case: str | os.PathLike[str] | BladeCaseFile,
                    realizations: int | None = None) -> xr.Dataset:
    """The manoeuvre of a blade case's ``[schedule]`` (module docstring).

    Parameters
    ----------
    case : path-like, str or BladeCaseFile
        A blade case with a ``[schedule]`` table (or the name of a packaged one).
    realizations : int, optional
        Replace ``[schedule] realizations`` (0: no Monte Carlo).

    Returns
    -------
    xarray.Dataset
        On ``time``: ``variance``, ``rms``, ``rate_variance``, ``correlation``,
        ``upcrossing_rate(level, time)``, ``rotor_speed``, ``advance_ratio``; on
        ``frozen_time``: ``locally_stationary_variance`` and its
        ``locally_stationary_error``; ``evolutionary_psd(frozen_time, omega)``;
        with realizations, ``mc_variance`` and ``mc_variance_standard_error`` on
        ``time`` and ``mc_upcrossings``; with ``blade_modes``, ``moment_variance(time,
        joint)`` and ``tip_deflection_variance``, ``moment_variance_other`` and
        ``blade_modal_error(reading, joint)`` (:func:`_add_blade`). Attrs:
        ``lock_number``, ``radius``,
        ``theory``, ``blade``.

    Raises
    ------
    InputError
        The case has no ``[schedule]``; a schedule that stops a hinged rotor.
    """
    schema = case if isinstance(case, BladeCaseFile) else load_blade_case(case)
    if schema.schedule is None:
        raise InputError(
            "[schedule]: the case has none; rotorrandom manoeuvre needs a [schedule] table "
            "(time, rotor_speed, airspeed or advance_ratio; docs/case-files.md)"
        )
    plan = schema.schedule
    if schema.blade.root != "hinged":
        raise InputError(
            f"blade.root = {schema.blade.root!r} with [schedule]: rotorrandom manoeuvre's "
            "flapping equation (eq. 3.1.1 or strip theory) is of a blade on a flap hinge, "
            "which a cantilever blade does not have; allowed is root = 'hinged'"
        )
    schema.require_point_gust("rotorrandom manoeuvre")
    if plan.blade_modes > schema.bending_elements:
        raise InputError(
            f"schedule.blade_modes = {plan.blade_modes}: allowed is at most the "
            f"{schema.bending_elements} elements of the blade model (m rigid elements have m "
            "normal modes); use fewer modes or more [bending]/[blade] elements"
        )
    built = schema.build()
    blade, gust = built.blade, built.gust_spectrum
    model = blade.discretize(schema.bending_elements)
    schedule = plan.build(blade.tip_radius)
    offset = float(blade.stations[0]) / float(blade.tip_radius) if blade.root == "hinged" else 0.0
    if plan.theory == "strip":
        flap = FlapTheory("strip", hinge_offset=offset, reverse_flow=plan.reverse_flow)
        gamma = _hinge_lock_number(model, offset * float(blade.tip_radius))
    else:
        flap, gamma = REPORT, lock_number(model)
    revolutions = float(schedule.rotor_speed.max()) * (schedule.stop - schedule.start) / (2 * np.pi)
    samples = plan.samples or int(np.ceil(REPORT_SAMPLES_PER_REV * revolutions)) + 1
    _require_schedule_memory(schedule, revolutions, samples, plan, realizations)
    times = np.linspace(schedule.start, schedule.stop, samples)
    # the zero level always (the Monte Carlo counts zero up-crossings)
    levels = np.union1d(np.asarray(plan.levels, dtype=float), [0.0])
    mark(f"exact variance history ({times.size} times)")
    # the step maps on the exact history's grid, made once: the Monte Carlo below steps
    # with them too (they were made twice, 0.5 s of the run-down)
    system = manoeuvre_system(schedule, gamma, gust, flap)
    fine, pick = manoeuvre_grid(schedule, times)
    maps = step_maps(system, fine)
    exact = flapping_manoeuvre(schedule, gamma, gust, times, levels=levels, flap=flap,
                               maps=maps)

    frozen_times = np.linspace(schedule.start, schedule.stop, plan.locally_stationary_points)
    done = mark("locally stationary comparison", total=frozen_times.size, unit="frozen times")
    frozen = np.empty(frozen_times.size)
    for i, t in enumerate(frozen_times):  # one periodic covariance each: counted per time
        frozen[i] = frozen_covariance(schedule, gamma, gust, t, flap)[0, 0]
        done()
    exact_at_frozen = np.interp(frozen_times, times, exact["variance"].values)

    top = SPECTRUM_PER_REV * float(schedule.rotor_speed.max())
    omega = np.linspace(0.0, top, SPECTRUM_FREQUENCIES)
    decay = RUN_IN_DECAY_TIMES / (gamma * float(schedule.rotor_speed[0]) / 16)
    run_in = schedule.held_before(decay)
    mark(f"evolutionary spectrum ({SPECTRUM_FREQUENCIES} frequencies)")
    evolutionary = evolutionary_spectrum(manoeuvre_system(run_in, gamma, flap=flap), gust, omega,
                                         frozen_times, start=run_in.start)

    ds = exact.assign(
        rms=np.sqrt(exact["variance"]).assign_attrs(units="rad", long_name="RMS flapping"),
    )
    ds = ds.assign_coords(
        frozen_time=("frozen_time", frozen_times, {"units": "s"}),
        omega=("omega", omega, units.frequency_attrs("rad/s")),
    )
    ds["locally_stationary_variance"] = (
        ("frozen_time",), frozen,
        {"units": "rad2", "long_name": "periodic variance of the rotor frozen at t, at psi(t)"},
    )
    ds["locally_stationary_error"] = (
        ("frozen_time",), frozen / exact_at_frozen - 1,
        {"units": "1", "long_name": "locally stationary over exact variance, minus 1"},
    )
    ds["evolutionary_psd"] = (
        ("frozen_time", "omega"), evolutionary["psd"].sel(output="beta").values,
        units.spectrum_attrs("rad", "rad/s",
                             long_name="evolutionary (Priestley) PSD of beta"),
    )
    revolution = np.floor((exact["azimuth"].values - exact["azimuth"].values[0]) / (2 * np.pi))
    complete = revolution < revolution.max()  # the last, partial revolution left out
    edges = np.unique(revolution[complete])
    ds = ds.assign_coords(revolution=("revolution", edges.astype(int), {"units": "1"}))
    ds["revolution_time"] = (("revolution",), np.array(
        [times[revolution == r].mean() for r in edges]), {"units": "s"})
    ds["revolution_mean_variance"] = (("revolution",), np.array(
        [exact["variance"].values[revolution == r].mean() for r in edges]),
        {"units": "rad2", "long_name": "exact variance averaged over each revolution"})
    if plan.blade_modes:
        mark("blade loads through the schedule")
        _add_blade(ds, blade.discretize(schema.bending_elements), schedule, gust, plan, times)
    count = plan.realizations if realizations is None else int(realizations)
    if count:
        if count < 2:
            raise InputError(f"realizations = {count}: allowed is 0 (none) or >= 2")
        start = frozen_covariance(schedule, gamma, gust, schedule.start, flap)
        # the records sampled on the exact history's grid, MC_SAMPLES_PER_REV times per
        # revolution at the fastest rotor speed (the crossing count needs it), reported
        # at the reporting times
        mark(f"Monte Carlo check ({count} realisations)")
        mc = simulate_manoeuvre(system, start, fine, realizations=count, rng=plan.seed,
                                store_records=True, maps=maps)
        _add_estimate(ds, mc, system, start, fine, schedule, maps)
        ds["mc_variance"] = (("time",), mc["variance"].sel(output="beta").values[pick],
                             {"units": "rad2", "long_name": "Monte Carlo variance"})
        ds["mc_variance_standard_error"] = (
            ("time",), mc["variance_standard_error"].sel(output="beta").values[pick],
            {"units": "rad2"},
        )
        ds["mc_upcrossings"] = ((), float(mc["upcrossings"].sel(output="beta")),
                                {"units": "1", "long_name": "zero up-crossings per manoeuvre"})
        ds["mc_upcrossings_standard_error"] = (
            (), float(mc["upcrossings_standard_error"].sel(output="beta")), {"units": "1"})
    ds.attrs.update(
        blade=blade.name,
        lock_number=gamma,
        radius=float(blade.tip_radius),
        realizations=count,
        gust_spectrum=schema.gust.spectrum,
        gust_sigma=float(schema.gust.sigma),
        blade_modes=int(plan.blade_modes),
        model=f"rigid flapping blade on a hinge ({plan.theory} theory) through the schedule, "
        f"{schema.gust.spectrum} gust at one point"
        + (f"; the blade's moments in {plan.blade_modes} normal modes of "
           f"{schema.bending_elements} elements" if plan.blade_modes else ""),
    )
    return ds
