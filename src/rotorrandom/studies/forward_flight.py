"""The forward-flight study: what ``rotorrandom bending`` computes with ``[flight]``.

The blade case's rigid-element blade in forward flight
(:func:`rotorrandom.blade.forward_flight_system`: strip theory with or without
reverse flow, or its linearisation in mu, the report's eq. 3.1.1 aerodynamics),
driven by the case's gust (uniform over the span) or by the angle of attack
alpha = w / (0.7 Omega R) of eq. 3.1.2, gives one Dataset:

- the periodic covariance (:func:`rotorrandom.periodic.covariance`, harmonic-domain
  route) at ``azimuth_steps`` azimuths and its time average: RMS deflection,
  moment and stress along the span and over the azimuth;
- cyclostationary up-crossing rates: Rice's formula at each azimuth with the
  exact covariance of the output and its azimuth derivative, correlated at a
  given azimuth (the general form, as :mod:`rotorrandom.flapping.crossings`;
  Lutes & Sarkani, *Random Vibrations*, 2004, eq. 7.13), and their time average;
- time-averaged PSDs by harmonic transfer (:func:`rotorrandom.periodic.harmonic_psd`,
  Wereley 1991), converted to rad/s.

At mu = 0 the system is constant and every number is the hover one of
:func:`rotorrandom.bending_rms` with a fully correlated gust (tests).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.blade.forward_flight import (
    HARMONIC_TOLERANCE,
    forward_flight_system,
    has_reverse_flow,
)
from rotorrandom.cases.flight import AZIMUTH_STEPS, FlightCase
from rotorrandom.errors import InputError
from rotorrandom.flapping.equation import ADVANCE_RATIO, angle_of_attack_spectrum
from rotorrandom.options import FlappingTheory, ForwardFlightInput, check_option
from rotorrandom.periodic import PeriodicSystem, covariance, harmonic_psd
from rotorrandom.progress import mark
from rotorrandom.spectra.base import ScaledSpectrum
from rotorrandom.spectra.rice import correlated_upcrossing_rate
from rotorrandom.studies.bending import PSD_POINTS, BladeCaseLike, read_blade_case

__all__ = ["LEVELS", "flight_settings", "forward_flight_study"]

#: Levels of the level-crossing rates, multiples of the time-averaged RMS (as hover).
LEVELS = (1.0, 2.0, 3.0)

#: Hover modes of the reduced system whose harmonic transfer gives the PSDs where the
#: Floquet factorisation of the whole blade is refused (the Hill route's cost grows
#: as the cube of the states). The discarded modes respond quasi-statically (mode
#: acceleration, :func:`rotorrandom.blade.forward_flight_system` with ``modes``);
#: their resonance, far above the gust band, is left out of the PSD: measured for
#: the articulated case (20 elements, reverse flow), 3.4e-4 (mu = 0.3) and 5.2e-4
#: (mu = 0.8) of an output's peak, band variances within 0.04 %. Harmonics of the
#: transfer: twice the coefficients' (mu = 0.3: 4 times as many change the PSD by
#: 1e-11 of its largest value, measured).
PSD_MODES = 8

_UNITS = {"deflection": "m", "moment": "N m", "stress": "Pa"}


def _time_averaged_psd(
    system: PeriodicSystem, model: Any, mu: float, settings: dict, spectrum: Any,
    omega: np.ndarray,
) -> tuple[xr.DataArray, int]:
    """The outputs' time-averaged PSDs (two-sided, per rev) and the modes they keep.

    All modes by the Floquet factorisation, exact to the model (the factors of the
    covariance's system are shared: 0.10 s for 600 frequencies at mu = 0.3, 0.36 s
    at 0.8, against 0.45 and 0.40 s for the former 8-mode system). Where the
    factorisation is refused, the first :data:`PSD_MODES` modes with their
    mode-acceleration outputs by the default route.
    """
    from rotorrandom.periodic.floquet_factor import FloquetFactorisationError

    try:
        psd = harmonic_psd(system, spectrum, omega, method="floquet", diagonal=True)
        return psd, int(model.elements)
    except FloquetFactorisationError:
        modes = min(int(model.elements), PSD_MODES)
        reduced = _with_stress(forward_flight_system(model, mu, modes=modes, **settings), model)
        psd = harmonic_psd(reduced, spectrum, omega, harmonics=2 * max(system.harmonics, 1),
                           diagonal=True)
        return psd, modes


def _rice(level: np.ndarray, s1: np.ndarray, s2: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Up-crossing rate of level a by a Gaussian process with correlated derivative.

    :func:`rotorrandom.spectra.rice.correlated_upcrossing_rate` (Rice 1945; Lutes &
    Sarkani 2004, eq. 7.13) from standard deviations and the correlation; zero where
    the output has no variance (the hinge moment).
    """
    return correlated_upcrossing_rate(level, s1**2, s2**2, r * s1 * s2)


def _with_stress(system: PeriodicSystem, model: Any) -> PeriodicSystem:
    """``system`` with the joint stresses ``stress_matrix @ y`` appended to its outputs."""
    m = model.elements
    if model.stress_matrix is None:
        return system
    stress = np.asarray(model.stress_matrix, dtype=float)
    c = np.concatenate([system.c, stress @ system.c[:, :m]], axis=1)
    d = np.concatenate([system.d, stress @ system.d[:, :m]], axis=1)
    names = [*system.output_names, *(f"stress{i}" for i in range(m))]
    return PeriodicSystem(system.a, system.b, c, d, state_names=system.state_names,
                          input_names=system.input_names, output_names=names)


def flight_settings(
    schema: Any,
    advance_ratio: float | None,
    theory: str | None,
    reverse_flow: bool | None,
    input: str | None,
    azimuth_steps: int | None,
) -> tuple[float, str, bool, str, int]:
    """The forward-flight settings of a run: the case's ``[flight]`` overridden by options.

    Parameters
    ----------
    schema : BladeCaseFile
        The validated case (its ``flight`` table may be absent).
    advance_ratio, theory, reverse_flow, input, azimuth_steps : optional
        Command-line values; None takes the case's (an absent ``[flight]`` needs an
        advance ratio).

    Returns
    -------
    (mu, theory, reverse_flow, input, azimuth_steps)
        ``reverse_flow`` resolved for the theory (:class:`~rotorrandom.cases.flight.FlightCase`).
    """
    flight = schema.flight
    if advance_ratio is None and flight is None:
        raise InputError(
            "advance_ratio = None: the case has no [flight] table; give an advance ratio "
            "(--advance-ratio) or a [flight] table"
        )
    if flight is None:
        flight = FlightCase(advance_ratio=ADVANCE_RATIO.check(advance_ratio))
    mu = flight.advance_ratio if advance_ratio is None else ADVANCE_RATIO.check(advance_ratio)
    theory = flight.theory if theory is None else check_option("theory", theory, FlappingTheory)
    kind = flight.input if input is None else check_option("input", input, ForwardFlightInput)
    if reverse_flow is None:
        reverse = FlightCase(
            advance_ratio=mu, theory=theory, reverse_flow=flight.reverse_flow
        ).resolved_reverse_flow
    else:
        reverse = FlightCase(
            advance_ratio=mu, theory=theory, reverse_flow=bool(reverse_flow)
        ).resolved_reverse_flow
    steps = flight.azimuth_steps if azimuth_steps is None else AZIMUTH_STEPS.check(azimuth_steps)
    return float(mu), theory, reverse, kind, int(steps)


def forward_flight_study(
    case: BladeCaseLike,
    advance_ratio: float | None = None,
    *,
    elements: int | None = None,
    theory: FlappingTheory | None = None,
    reverse_flow: bool | None = None,
    input: ForwardFlightInput | None = None,
    azimuth_steps: int | None = None,
) -> xr.Dataset:
    """Random flap-bending response of a blade case in forward flight.

    Parameters
    ----------
    case : BladeCaseLike
        A blade case file, ``"articulated"`` / ``"hingeless"``, or a validated case.
    advance_ratio : float, optional
        mu (:data:`rotorrandom.flapping.equation.ADVANCE_RATIO`); default the
        case's ``[flight] advance_ratio`` (one of the two is required).
    elements : int, optional
        Rigid elements (default :attr:`BladeCaseFile.bending_elements`).
    theory, reverse_flow, input, azimuth_steps : optional
        Override the ``[flight]`` keys (:class:`~rotorrandom.cases.flight.FlightCase`).

    Returns
    -------
    xarray.Dataset
        For each output q in deflection (``station``), moment and stress (``joint``):
        ``rms_q`` (time average), ``rms_q_by_azimuth(azimuth, .)``,
        ``zero_crossing_rate_q`` and ``zero_crossing_rate_q_by_azimuth`` [1/s],
        ``level_crossing_rate_q(level, .)`` (levels: multiples of ``rms_q``), the
        time-averaged two-sided ``q_psd(omega, .)`` [per rad/s]. Attributes:
        ``advance_ratio``, ``theory``, ``reverse_flow`` (0/1), ``input``,
        ``coefficient_harmonics``, ``coefficients`` (``"exact"``: a finite Fourier
        series; ``"truncated"``: reverse flow, to ``harmonic_tolerance``),
        ``covariance_harmonics``, ``psd_harmonics``, ``psd_modes``, ``route``,
        ``blade``, ``elements``, ``rotor_speed``, ``gust_spectrum``, ``gust_sigma``.

    Raises
    ------
    InputError
        No advance ratio, a bad value or combination (theory/input/reverse flow), a
        gust that is not fully correlated over the span or has no rational shaping
        filter.
    UnstableSystemError
        If the blade in forward flight is unstable.
    """
    from rotorrandom.blade.definition import ELEMENTS

    schema = read_blade_case(case)
    mu, theory, reverse, kind, steps = flight_settings(
        schema, advance_ratio, theory, reverse_flow, input, azimuth_steps
    )
    schema.require_point_gust("the blade in forward flight")
    built = schema.build()
    count = schema.bending_elements if elements is None else ELEMENTS.check(elements)
    model = built.blade.discretize(count)
    omega_rotor = float(model.rotor_speed)
    radius = float(model.edges[-1])
    gust = built.gust_spectrum
    if not hasattr(gust, "shaping_filter"):
        raise InputError(f"gust.spectrum = {schema.gust.spectrum!r}: no rational shaping filter")
    if getattr(gust, "quantity_unit", None) not in ("m/s", "m s-1"):
        # the [gust] table is a velocity [m/s] by its schema (sigma in m/s)
        gust = ScaledSpectrum(gust, 1.0, quantity_unit="m/s")
    spectrum = (
        gust.to_azimuth(omega_rotor) if kind == "gust"
        else angle_of_attack_spectrum(gust, omega_rotor, radius)
    )
    try:
        shaping = spectrum.shaping_filter()
    except InputError as exc:
        raise InputError(
            f"gust.spectrum = {schema.gust.spectrum!r}: forward flight needs a rational "
            "spectrum (first-order or dryden)"
        ) from exc
    m = model.elements
    settings = {"input": kind, "reverse_flow": reverse, "theory": theory}
    mark("periodic system of the blade in forward flight")
    system = _with_stress(forward_flight_system(model, mu, modes=m, **settings), model)
    outputs = ["deflection", "moment"] + (["stress"] if model.stress_matrix is not None else [])
    driven = system.series([shaping])
    mark(f"periodic covariance over the revolution ({steps} azimuths)")
    cov = covariance(driven, steps=steps, method="auto")
    azimuth = np.asarray(cov.azimuth.values, dtype=float)
    variance = np.clip(cov.output_variance.values, 0.0, None)  # (azimuth, p)
    mean_variance = np.clip(cov.mean_output_variance.values, 0.0, None)
    # the output's azimuth derivative o' = C A_s x_s (C reads deflections only: C B_s = 0)
    a_s, b_s, c_s, _ = driven.matrices(azimuth)
    if np.abs(c_s @ b_s).max() > 0:  # pragma: no cover - by construction of the outputs
        raise AssertionError("an output reads the velocities: its derivative is white")
    p_t = cov.state_covariance.values
    ca = c_s @ a_s
    cross = np.einsum("tpi,tij,tpj->tp", c_s, p_t, ca)  # E[o o']
    rate_var = np.clip(np.einsum("tpi,tij,tpj->tp", ca, p_t, ca), 0.0, None)  # E[o'^2]
    s1, s2 = np.sqrt(variance), np.sqrt(rate_var)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(s1 * s2 > 0, cross / (s1 * s2), 0.0)
    zero = omega_rotor * _rice(np.zeros_like(s1), s1, s2, r)  # per second
    rms_mean = np.sqrt(mean_variance)
    levels = np.asarray(LEVELS)[:, None, None] * rms_mean[None, None, :]
    level_rates = omega_rotor * _rice(levels, s1[None], s2[None], r[None]).mean(axis=1)

    omega_rev = np.linspace(0.0, schema.bending.omega_max_per_rev, PSD_POINTS)
    mark(f"time-averaged PSDs (harmonic transfer, {PSD_POINTS} frequencies)")
    psd, psd_modes = _time_averaged_psd(system, model, mu, settings, spectrum, omega_rev)
    diagonal = np.real(psd.values) / omega_rotor  # per rad/s

    station = np.asarray(model.positions, dtype=float)
    joint = np.asarray(model.joint_positions, dtype=float)
    data: dict[str, Any] = {}
    for j, q in enumerate(outputs):
        dim = "station" if q == "deflection" else "joint"
        part = slice(j * m, (j + 1) * m)
        unit = _UNITS[q]
        data[f"rms_{q}"] = (dim, rms_mean[part], {
            "units": unit, "long_name": f"RMS {q}, time average over the revolution"})
        data[f"rms_{q}_by_azimuth"] = (("azimuth", dim), np.sqrt(variance[:, part]), {
            "units": unit, "long_name": f"RMS {q} at the azimuth (periodic covariance)"})
        data[f"zero_crossing_rate_{q}"] = (dim, zero[:, part].mean(axis=0), {
            "units": "s-1",
            "long_name": "expected zero up-crossings per unit time, time average (Rice at "
            "each azimuth)"})
        data[f"zero_crossing_rate_{q}_by_azimuth"] = (("azimuth", dim), zero[:, part], {
            "units": "s-1",
            "long_name": "expected zero up-crossing rate at the azimuth (cyclostationary Rice)"})
        data[f"level_crossing_rate_{q}"] = (("level", dim), level_rates[:, part], {
            "units": "s-1",
            "long_name": "up-crossings of level * rms per unit time, time average"})
        data[f"{q}_psd"] = (("omega", dim), diagonal[:, part], units.spectrum_attrs(
            unit, "rad/s",
            long_name="time-averaged two-sided spectral density (harmonic transfer)"))
    study = xr.Dataset(
        data,
        coords={
            "station": ("station", station, {"units": "m", "long_name": "element midpoint"}),
            "joint": ("joint", joint, {"units": "m", "long_name": "joint radius"}),
            "azimuth": ("azimuth", azimuth, {"units": "rad", "long_name": "blade azimuth"}),
            "level": ("level", np.asarray(LEVELS), {"units": "1",
                                                    "long_name": "level / time-averaged RMS"}),
            "omega": ("omega", omega_rev * omega_rotor, units.frequency_attrs("rad/s")),
        },
    )
    study.attrs = {
        "advance_ratio": mu,
        "theory": theory,
        "reverse_flow": int(reverse),
        "input": kind,
        "input_unit": "m s-1" if kind == "gust" else "rad",
        "coefficient_harmonics": int(system.harmonics),
        "harmonic_tolerance": HARMONIC_TOLERANCE,
        "coefficients": "truncated" if reverse and has_reverse_flow(model, mu) else "exact",
        "covariance_harmonics": int(cov.attrs.get("harmonics", 0)),
        "psd_harmonics": int(psd.attrs.get("harmonics", 0)),
        "psd_modes": psd_modes,
        "route": "periodic-lyapunov",
        "blade": built.blade.name,
        "elements": int(model.elements),
        "rotor_speed": omega_rotor,
        "tip_radius": radius,
        "gust_spectrum": schema.gust.spectrum,
        "gust_sigma": float(schema.gust.sigma),
        "correlation": "full",
        "model": f"blade of {int(model.elements)} rigid elements in forward flight, mu = "
        f"{float(mu):g}, {theory} theory, {kind} input at one point, fully correlated",
        "source": "forward_flight_system (strip theory, Johnson 1980 ch. 5), periodic "
        "covariance and harmonic transfer",
    }
    return study
