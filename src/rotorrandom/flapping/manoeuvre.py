"""Random flapping through a manoeuvre: rotor speed and airspeed varying in time.

Beyond the report (issue 17): the report names rotor stopping and starting
(Section 1.2) and the transition through low speed (Section 1.6) as the cases
that need "new methods of analysis". Here the rigid flapping blade of eq. 3.1.1
is written in physical time t [s] with a :class:`Schedule` of rotor speed
Omega(t) and airspeed V(t), and driven by a stationary vertical gust w(t) [m/s]
through its shaping filter (in rad/s). The azimuth is psi(t) = psi_0 +
int Omega dt.

Eq. 3.1.1 in azimuth time, beta'' + D beta' + K beta = F alpha, with
D = gamma/8 + (gamma mu/6) sin psi, K = 1 + (gamma mu/6) cos psi,
F = gamma/8 + (gamma mu/3) sin psi and alpha = w / (0.7 Omega R) (eq. 3.1.2),
comes from the flap moment balance about a hinge at the axis, in which the
centrifugal moment is Omega^2 beta and the aerodynamic moments are those of the
blade element velocities Omega r + V sin psi: the angular acceleration Omega'
gives an in-plane (lag) moment and none about the flap hinge. So in physical
time (d/dt = Omega d/dpsi, mu = V / (Omega R))::

    beta_tt + (gamma Omega/8 + gamma (V/R) sin psi / 6) beta_t
            + (Omega^2 + gamma Omega (V/R) cos psi / 6) beta
            = (gamma Omega/8 + gamma (V/R) sin psi / 3) w / (0.7 R),

finite as the rotor stops (Omega -> 0: the aerodynamic stiffness and forcing
fall with Omega, the flap frequency Omega goes to zero). The report's linear
theory holds for mu <= 0.3 (it warns beyond that in :class:`FlappingEquation`);
here mu(t) = V / (Omega R) can grow without bound as the rotor stops, which is
exactly the case the report could not treat: the results are those of eq. 3.1.1's
model, labelled so, not of a rotor with reverse flow.

States ``[beta, beta_t, z]`` (z the gust filter's states), outputs beta [rad]
and beta_t [rad/s]; time in seconds.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.flapping.equation import ADVANCE_RATIO, LOCK_NUMBER, check_theory
from rotorrandom.flapping.strip_theory import centrifugal_stiffness, strip_integrals
from rotorrandom.options import FlappingTheory
from rotorrandom.periodic.propagation import IntervalMaps
from rotorrandom.periodic.time_varying import (
    TimeVaryingSystem,
    check_times,
    periodic_covariance_at,
    propagate_covariance,
)
from rotorrandom.quantities import check_number
from rotorrandom.spectra.filters import ShapingFilter
from rotorrandom.spectra.rice import correlated_upcrossing_rate

__all__ = [
    "REPORT",
    "FlapTheory",
    "Schedule",
    "flapping_manoeuvre",
    "frozen_covariance",
    "manoeuvre_grid",
    "manoeuvre_system",
    "shaping_filter_in_time",
]


def _column(name: str, values: Any) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} = {values!r}: allowed is a list of numbers") from exc
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} = {values!r}: allowed are finite numbers")
    return arr


@dataclass(frozen=True)
class Schedule:
    """Rotor speed and airspeed as tables of physical time, linearly interpolated.

    Parameters
    ----------
    time : array_like (n,)
        Strictly increasing times [s], n >= 2.
    rotor_speed : array_like (n,)
        Omega [rad/s] at those times, >= 0 (0: the rotor stopped).
    airspeed : array_like (n,)
        V [m/s] at those times, >= 0 (edgewise, the advance ratio's V).
    radius : float
        Rotor radius R [m] (> 0), for mu = V / (Omega R).
    initial_azimuth : float
        psi at ``time[0]`` [rad].

    Notes
    -----
    Between the table's points Omega is linear, so the azimuth
    psi(t) = psi_0 + int Omega dt is the exact integral of the interpolant (a
    quadratic on each interval).
    """

    time: np.ndarray
    rotor_speed: np.ndarray
    airspeed: np.ndarray
    radius: float
    initial_azimuth: float = 0.0

    def __post_init__(self) -> None:
        t = _column("time", self.time)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise InputError(f"time = {self.time!r}: allowed are >= 2 strictly increasing times")
        omega = _column("rotor_speed", self.rotor_speed)
        speed = _column("airspeed", self.airspeed)
        for name, arr in (("rotor_speed", omega), ("airspeed", speed)):
            if arr.shape != t.shape:
                raise InputError(f"{name}: {arr.size} values for {t.size} times")
            if np.any(arr < 0):
                raise InputError(f"{name} = {arr.min():g}: allowed are values >= 0")
        set_ = object.__setattr__
        set_(self, "time", t)
        set_(self, "rotor_speed", omega)
        set_(self, "airspeed", speed)
        set_(self, "radius", check_number("radius", self.radius, minimum=0.0,
                                          minimum_open=True, unit="m"))
        set_(self, "initial_azimuth", check_number("initial_azimuth", self.initial_azimuth))

    @classmethod
    def from_advance_ratio(cls, time: Any, rotor_speed: Any, advance_ratio: Any,
                           radius: float, initial_azimuth: float = 0.0) -> Schedule:
        """A schedule given by the advance ratio mu(t) instead of the airspeed (V = mu Omega R).

        The airspeed V = mu Omega R is formed at the table's points and interpolated
        linearly like the rotor speed, so mu(t) is linear between the points only where
        Omega is constant (Omega 20 -> 10 rad/s with mu 0.1 -> 0.3 gives mu = 0.167
        half way, not 0.2); give more points for a closer mu(t).

        Parameters
        ----------
        time, rotor_speed : array_like
            As in :class:`Schedule`.
        advance_ratio : array_like
            mu at those times (:data:`~rotorrandom.flapping.equation.ADVANCE_RATIO`).
        radius : float
            R [m].
        initial_azimuth : float
            psi at ``time[0]`` [rad].

        Returns
        -------
        Schedule
        """
        mu = np.array([ADVANCE_RATIO.check(v) for v in _column("advance_ratio", advance_ratio)])
        omega = _column("rotor_speed", rotor_speed)
        if mu.shape != omega.shape:
            raise InputError(f"advance_ratio: {mu.size} values for {omega.size} rotor speeds")
        return cls(time, omega, mu * omega * float(radius), radius, initial_azimuth)

    def held_before(self, duration: float) -> Schedule:
        """The same schedule preceded by ``duration`` seconds held at its first values.

        For a run-in at the start's steady state (the evolutionary spectrum's
        frequency response starts from the frozen rotor's steady response).

        Parameters
        ----------
        duration : float
            Seconds (> 0) added before ``time[0]``; the azimuth at ``time[0]`` is
            unchanged.

        Returns
        -------
        Schedule
        """
        d = check_number("duration", duration, minimum=0.0, minimum_open=True, unit="s")
        return Schedule(
            np.concatenate([[self.time[0] - d], self.time]),
            np.concatenate([[self.rotor_speed[0]], self.rotor_speed]),
            np.concatenate([[self.airspeed[0]], self.airspeed]),
            self.radius,
            self.initial_azimuth - self.rotor_speed[0] * d,
        )

    def frozen_at(self, t: float) -> Schedule:
        """One revolution of the rotor held at the values of time t, from psi(t) on.

        The schedule of the locally stationary (frozen-rotor) view and of a
        manoeuvre's periodic start: Omega(t) and V(t) held for 2 pi / Omega(t).

        Parameters
        ----------
        t : float
            Time [s] in the span; Omega(t) must be > 0.

        Returns
        -------
        Schedule
        """
        omega = float(self.omega(t)[0])
        if omega <= 0:
            raise InputError(
                f"t = {t!r}: the rotor speed is 0 there, so the rotor frozen at that time has "
                "no periodic steady state; allowed is a time with rotor_speed > 0"
            )
        speed = float(self.speed(t)[0])
        return Schedule([t, t + 2 * np.pi / omega], [omega, omega], [speed, speed], self.radius,
                        float(self.azimuth(t)[0]))

    @property
    def start(self) -> float:
        """First time of the table [s]."""
        return float(self.time[0])

    @property
    def stop(self) -> float:
        """Last time of the table [s]."""
        return float(self.time[-1])

    def _interval(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float).reshape(-1)
        if np.any(t < self.start - 1e-12) or np.any(t > self.stop + 1e-12):
            raise InputError(
                f"t: allowed are times in the schedule's span [{self.start:g}, {self.stop:g}] s"
            )
        k = np.clip(np.searchsorted(self.time, t, side="right") - 1, 0, self.time.size - 2)
        return k, t - self.time[k]

    def _linear(self, column: np.ndarray, t: Any) -> np.ndarray:
        """A table column at times t in the span, linear between the points."""
        k, dt = self._interval(t)
        return column[k] + np.diff(column)[k] / np.diff(self.time)[k] * dt

    def omega(self, t: Any) -> np.ndarray:
        """Rotor speed Omega(t) [rad/s] (linear between the table's points).

        Parameters
        ----------
        t : array_like
            Times [s] in the schedule's span.

        Returns
        -------
        ndarray
        """
        return self._linear(self.rotor_speed, t)

    def speed(self, t: Any) -> np.ndarray:
        """Airspeed V(t) [m/s] (linear between the table's points).

        Parameters
        ----------
        t : array_like
            Times [s] in the schedule's span.

        Returns
        -------
        ndarray
        """
        return self._linear(self.airspeed, t)

    def azimuth(self, t: Any) -> np.ndarray:
        """psi(t) = psi_0 + int Omega dt [rad], exact for the linear Omega.

        Parameters
        ----------
        t : array_like
            Times [s] in the schedule's span.

        Returns
        -------
        ndarray
        """
        k, dt = self._interval(t)
        h = np.diff(self.time)
        slope = np.diff(self.rotor_speed) / h
        at_points = self.initial_azimuth + np.concatenate(
            [[0.0], np.cumsum(self.rotor_speed[:-1] * h + 0.5 * slope * h**2)]
        )
        return at_points[k] + self.rotor_speed[k] * dt + 0.5 * slope[k] * dt**2

    def corners(self, lo: float, hi: float) -> np.ndarray:
        """The table's times in (lo, hi): where Omega(t) and V(t) have corners.

        Parameters
        ----------
        lo, hi : float
            The span [s].

        Returns
        -------
        ndarray
            Sorted times [s].
        """
        return self.time[(self.time > lo) & (self.time < hi)].copy()

    def reverse_flow_times(self, positions: Any, lo: float, hi: float) -> np.ndarray:
        """Times in (lo, hi) where ``U_T = Omega(t) x + V(t) sin psi(t)`` of a station is 0.

        Where U_T changes sign the element enters or leaves the reverse-flow region
        and |U_T| (the strip theory's damping and gust force) has a kink. On each
        interval of the table Omega and V are linear and psi quadratic, so the roots
        have no closed form in general: U_T is sampled at least 64 times per
        revolution (at the interval's largest Omega) and on each table interval,
        every sign change is bracketed and bisected to rounding (60 halvings). With
        Omega and V constant the roots are ``sin psi = -Omega x / V`` (tests). A pair
        of roots closer than the sampling step (a station grazing the reverse-flow
        boundary, x within about (2 pi / 64)^2 / 8 V / Omega of V / Omega) can be
        missed; its kink is then as small as the pair is close.

        Parameters
        ----------
        positions : array_like (m,)
            Radial stations x [m].
        lo, hi : float
            The span [s], within the schedule's.

        Returns
        -------
        ndarray
            Sorted times [s].
        """
        x = np.asarray(positions, dtype=float).reshape(-1)
        lo, hi = max(float(lo), self.start), min(float(hi), self.stop)
        if x.size == 0 or not hi > lo or not np.any(self.airspeed > 0):
            return np.zeros(0)
        edges = np.concatenate([[lo], self.corners(lo, hi), [hi]])
        grids = []
        for a, b in itertools.pairwise(edges):
            fastest = float(np.max(self.omega(np.array([a, b]))))
            count = max(2, int(np.ceil((b - a) * fastest * 64 / (2 * np.pi))) + 1)
            grids.append(np.linspace(a, b, count))

        def tangential(t: np.ndarray) -> np.ndarray:  # (nt, m)
            return (self.omega(t)[:, None] * x[None, :]
                    + (self.speed(t) * np.sin(self.azimuth(t)))[:, None])

        roots = []
        for grid in grids:
            value = tangential(grid)
            roots.append(np.broadcast_to(grid[:, None], value.shape)[value == 0])
            cell, station = np.nonzero(value[:-1] * value[1:] < 0)
            left, right = grid[cell], grid[cell + 1]
            sign_left = np.sign(value[cell, station])
            for _ in range(60):
                mid = 0.5 * (left + right)
                at_mid = self.omega(mid) * x[station] + self.speed(mid) * np.sin(self.azimuth(mid))
                same = np.sign(at_mid) == sign_left
                left = np.where(same, mid, left)
                right = np.where(same, right, mid)
            roots.append(0.5 * (left + right))
        points = np.unique(np.concatenate(roots))
        return points[(points > lo) & (points < hi)]



@dataclass(frozen=True)
class FlapTheory:
    """Which flapping equation a manoeuvre uses (issue 12's two theories).

    Parameters
    ----------
    theory : {"report", "strip"}
        ``"report"``: eq. 3.1.1 (zero hinge offset, linear in mu; the gust enters as
        the angle of attack alpha = w / (0.7 Omega R), eq. 3.1.2). ``"strip"``: the
        blade-element strip theory of :mod:`rotorrandom.flapping.strip_theory` with
        the gust as the inflow ratio w / (Omega R) (its ``input="gust"``).
    hinge_offset, tip_loss : float
        e and B of the strip theory (the report theory needs 0 and 1).
    reverse_flow : bool
        The strip theory's |U_T| (ignored by the report theory).
    """

    theory: FlappingTheory = "report"
    hinge_offset: float = 0.0
    tip_loss: float = 1.0
    reverse_flow: bool = True

    def __post_init__(self) -> None:
        # the gust drives eq. 3.1.1 as its angle of attack (pitch input), the strip theory
        # as the gust ratio (gust input)
        check_theory(self.theory, self.hinge_offset, self.tip_loss,
                     "gust" if self.theory == "strip" else "pitch")
        if not isinstance(self.reverse_flow, bool):
            raise InputError(f"reverse_flow = {self.reverse_flow!r}: allowed is True or False")

    @property
    def label(self) -> str:
        """The theory's name for results and figures."""
        if self.theory == "report":
            return "eq. 3.1.1 (report)"
        flow = "reverse flow" if self.reverse_flow else "no reverse flow"
        return (f"strip theory ({flow}, hinge offset {self.hinge_offset:g}, tip loss "
                f"{self.tip_loss:g})")

    def coefficients(self, psi: np.ndarray, omega: np.ndarray, v_over_r: np.ndarray,
                     gamma: float, radius: float) -> tuple[np.ndarray, ...]:
        """Physical-time damping, stiffness and forcing per unit gust w [m/s].

        ``beta_tt + D beta_t + K beta = G w`` with, for the strip theory (azimuth
        form C, K, F of :mod:`~rotorrandom.flapping.strip_theory`, mu = V/(Omega R)),
        D = Omega C, K = Omega^2 K_psi, G = Omega F_gust / R (the gust ratio
        w/(Omega R) times Omega^2); for eq. 3.1.1 as in the module docstring.

        Parameters
        ----------
        psi, omega, v_over_r : ndarray
            Azimuth [rad], rotor speed [rad/s] and V/R [1/s] at each time.
        gamma, radius : float
            Lock number and R [m].

        Returns
        -------
        damping, stiffness, forcing : ndarray
            [1/s], [1/s^2], [rad/(m s)].
        """
        s, c = np.sin(psi), np.cos(psi)
        if self.theory == "report":
            damping = gamma * omega / 8 + gamma * v_over_r * s / 6
            stiffness = omega**2 + gamma * omega * v_over_r * c / 6
            forcing = (gamma * omega / 8 + gamma * v_over_r * s / 3) / (0.7 * radius)
            return damping, stiffness, forcing
        mu = v_over_r / omega
        strip = strip_integrals(psi, mu, hinge_offset=self.hinge_offset,
                                tip_loss=self.tip_loss, reverse_flow=self.reverse_flow)
        nu2 = centrifugal_stiffness(self.hinge_offset)
        damping = omega * (gamma / 2) * strip["I2"]
        stiffness = omega**2 * (nu2 + (gamma / 2) * mu * c * strip["I1"])
        forcing = -omega * (gamma / 2) * strip["I1"] / radius
        return damping, stiffness, forcing


#: eq. 3.1.1, the default of every function here.
REPORT = FlapTheory()


def _flap_matrices(psi: np.ndarray, omega: np.ndarray, v_over_r: np.ndarray,
                   gamma: float, radius: float, filt: Any, flap: FlapTheory
                   ) -> tuple[np.ndarray, np.ndarray]:
    """A (nt, 2+q, 2+q) and B (nt, 2+q, 1) of the flap equation in physical time."""
    q = filt.a.shape[0]
    nt = psi.size
    n = 2 + q
    damping, stiffness, forcing = flap.coefficients(psi, omega, v_over_r, gamma, radius)
    a = np.zeros((nt, n, n))
    a[:, 0, 1] = 1.0
    a[:, 1, 0] = -stiffness
    a[:, 1, 1] = -damping
    a[:, 1, 2:] = forcing[:, None] * filt.c[0][None, :]
    a[:, 2:, 2:] = filt.a
    b = np.zeros((nt, n, 1))
    b[:, 1, 0] = forcing * float(filt.d[0, 0])
    b[:, 2:, 0] = filt.b[:, 0]
    return a, b


def manoeuvre_system(schedule: Schedule, lock_number: float, gust_spectrum: Any = None,
                     flap: FlapTheory = REPORT) -> TimeVaryingSystem:
    """Eq. 3.1.1 in physical time through a schedule, gust filter in series (module docstring).

    Parameters
    ----------
    schedule : Schedule
        Omega(t), V(t), R.
    lock_number : float
        gamma (:data:`~rotorrandom.flapping.equation.LOCK_NUMBER`).
    gust_spectrum : Spectrum, optional
        Vertical-gust spectrum in rad/s with a rational shaping filter (Dryden,
        first order, a von Karman fit), two-sided [(m/s)^2 per rad/s]. Without it
        the input is the gust velocity w [m/s] itself (for
        :func:`rotorrandom.periodic.evolutionary.evolutionary_spectrum`).
    flap : FlapTheory
        The flapping equation (default eq. 3.1.1).

    Returns
    -------
    TimeVaryingSystem
        States ``beta, beta_t`` (then the gust filter's); outputs ``beta`` [rad],
        ``beta_t`` [rad/s]; time [s]; input unit white noise (or w).
    """
    if not isinstance(schedule, Schedule):
        raise InputError(f"schedule = {schedule!r}: allowed is a rotorrandom Schedule")
    gamma = LOCK_NUMBER.check(lock_number)
    filt = shaping_filter_in_time(gust_spectrum)
    stopped = np.flatnonzero(schedule.rotor_speed == 0)
    if stopped.size:
        raise InputError(
            f"rotor_speed = 0 at t = {schedule.time[stopped[0]]:g} s: a hinged blade has no "
            "centrifugal stiffness when the rotor stops (and no aerodynamic stiffness in "
            "hover), so the linear flapping variance grows without bound; the blade would "
            "rest on its droop stop, which this model lacks. Allowed is a schedule with "
            "rotor_speed > 0 throughout"
        )
    radius = schedule.radius
    q = filt.a.shape[0]

    def matrices(t: np.ndarray):
        a, b = _flap_matrices(schedule.azimuth(t), schedule.omega(t),
                              schedule.speed(t) / radius, gamma, radius, filt, flap)
        c = np.zeros((t.size, 2, 2 + q))
        c[:, 0, 0] = 1.0
        c[:, 1, 1] = 1.0
        return a, b, c

    return TimeVaryingSystem(
        matrices, 2 + q, 1, 2,
        state_names=["beta", "beta_t", *(f"gust_filter{i}" for i in range(q))],
        output_names=["beta", "beta_t"],
        breakpoints=schedule.corners,
    )


#: The input w itself (no filter states): a = (0, 0), c = (1, 0), d = 1.
_PASS_THROUGH = ShapingFilter(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[1.0]],
                              frequency_unit="rad/s")


def shaping_filter_in_time(gust_spectrum: Any) -> Any:
    """The shaping filter of a gust spectrum in rad/s (physical time), or InputError.

    Parameters
    ----------
    gust_spectrum : Spectrum or None
        In rad/s, rational. None: no filter (a pass-through without states), the
        input is then the gust velocity w itself (for the evolutionary spectrum).

    Returns
    -------
    ShapingFilter
    """
    if gust_spectrum is None:
        return _PASS_THROUGH
    if getattr(gust_spectrum, "frequency_unit", None) != "rad/s":
        raise InputError(
            f"gust_spectrum = {gust_spectrum!r}: allowed is a gust spectrum in rad/s (physical "
            "time; the manoeuvre's time is seconds, not azimuth)"
        )
    factory = getattr(gust_spectrum, "shaping_filter", None)
    if factory is None:
        raise InputError(
            f"gust_spectrum = {gust_spectrum!r}: allowed is a spectrum with a rational shaping "
            "filter (Dryden, first order, or a von Karman fit)"
        )
    return factory()


def frozen_covariance(schedule: Schedule, lock_number: float, gust_spectrum: Any,
                      t: float, flap: FlapTheory = REPORT) -> np.ndarray:
    """State covariance of the rotor frozen at time t (periodic Lyapunov), at psi(t).

    The schedule held at Omega(t), V(t) from psi(t) on makes a system periodic in
    time with period 2 pi / Omega(t), whose periodic covariance at t
    (:func:`rotorrandom.periodic.time_varying.periodic_covariance_at`) is the
    covariance of the state vector [beta, beta_t, z] of a rotor that had been
    running at that condition for ever: the stationary (periodic) start of a
    manoeuvre, and the locally stationary approximation.

    Parameters
    ----------
    schedule : Schedule
    lock_number : float
    gust_spectrum : Spectrum
        As in :func:`manoeuvre_system`.
    t : float
        Time [s] in the schedule; Omega(t) must be > 0.
    flap : FlapTheory
        The flapping equation (default eq. 3.1.1).

    Returns
    -------
    ndarray (n, n)
    """
    held = schedule.frozen_at(t)
    period = float(held.time[1] - held.time[0])
    return periodic_covariance_at(manoeuvre_system(held, lock_number, gust_spectrum, flap), t,
                                  period)


#: Points per revolution (at the fastest rotor speed) of the propagation grid.
SAMPLES_PER_REV = 32


def _refined(times: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Each interval of ``times`` cut into equal parts <= ``step``; indices of ``times``."""
    parts = np.maximum(1, np.ceil(np.diff(times) / step).astype(int))
    pieces = [np.linspace(a, b, k, endpoint=False) for a, b, k in
              zip(times[:-1], times[1:], parts, strict=True)]
    fine = np.concatenate([*pieces, times[-1:]])
    pick = np.concatenate([[0], np.cumsum(parts)])
    return fine, pick


def manoeuvre_grid(schedule: Schedule, times: Any) -> tuple[np.ndarray, np.ndarray]:
    """The grid on which :func:`flapping_manoeuvre` propagates, and where ``times`` are on it.

    Each interval of ``times`` cut into equal parts of at most 1 / :data:`SAMPLES_PER_REV`
    revolution at the schedule's fastest rotor speed.

    Parameters
    ----------
    schedule : Schedule
        Omega(t), V(t).
    times : array_like
        Reporting times [s], strictly increasing.

    Returns
    -------
    fine : ndarray
        The grid.
    pick : ndarray of int
        Indices of ``times`` in ``fine``.
    """
    t = check_times(times)
    return _refined(t, 2 * np.pi / (SAMPLES_PER_REV * float(schedule.rotor_speed.max())))


def flapping_manoeuvre(
    schedule: Schedule,
    lock_number: float,
    gust_spectrum: Any,
    times: Any,
    *,
    levels: Any = (0.0,),
    flap: FlapTheory = REPORT,
    maps: IntervalMaps | None = None,
) -> xr.Dataset:
    """Exact variance history of flapping through a manoeuvre and its crossing rates.

    The covariance starts from the periodic one of the rotor frozen at the
    schedule's start (:func:`frozen_covariance`) and is propagated exactly
    (:func:`rotorrandom.periodic.time_varying.propagate_covariance`). The
    up-crossing rate of each level a is Rice's formula for the correlated
    Gaussian pair (beta, beta_t) at each time
    (:func:`rotorrandom.spectra.rice.correlated_upcrossing_rate`; a
    non-stationary process: Lutes & Sarkani, *Random Vibrations*, 2004, sec. 7.2),
    and the expected number of up-crossings over the manoeuvre is its integral
    (trapezoidal rule on a grid of :data:`SAMPLES_PER_REV` points per revolution
    that contains ``times``; on a coarser grid the integral of the rate, which
    varies over each revolution in forward flight, was 4 % low).

    Parameters
    ----------
    schedule : Schedule
        Omega(t), V(t); Omega > 0 at the start.
    lock_number : float
        gamma.
    gust_spectrum : Spectrum
        Gust spectrum in rad/s with a shaping filter.
    times : array_like
        Reporting times [s] in the schedule's span, strictly increasing.
    levels : array_like
        Flapping levels [rad] for the crossing rates.
    flap : FlapTheory
        The flapping equation (default eq. 3.1.1).
    maps : IntervalMaps, optional
        The step maps (:func:`~rotorrandom.periodic.time_varying.step_maps`) of
        ``manoeuvre_system(schedule, lock_number, gust_spectrum, flap)`` on
        ``manoeuvre_grid(schedule, times)[0]``, if already made (a Monte Carlo of the
        same manoeuvre steps with them).

    Returns
    -------
    xarray.Dataset
        ``variance(time)`` [rad^2], ``rate_variance(time)`` [rad^2 s^-2],
        ``correlation(time)``, ``upcrossing_rate(level, time)`` [s^-1],
        ``expected_upcrossings(level)``, ``rotor_speed(time)``,
        ``advance_ratio(time)``, ``azimuth(time)``; attrs name the theory
        (eq. 3.1.1 in physical time) and the method.
    """
    t = check_times(times)
    system = manoeuvre_system(schedule, lock_number, gust_spectrum, flap)
    level = np.atleast_1d(np.asarray(levels, dtype=float))
    if not np.all(np.isfinite(level)):
        raise InputError(f"levels = {levels!r}: allowed are finite numbers [rad]")
    # the covariance is propagated on a grid of at least SAMPLES_PER_REV points per
    # revolution at the fastest rotor speed (the variance and the crossing rate vary
    # over the revolution; the integral of the rate needs them resolved), reported at
    # the given times, which are points of that grid
    fine, pick = manoeuvre_grid(schedule, t)
    p0 = frozen_covariance(schedule, lock_number, gust_spectrum, float(t[0]), flap)
    cov = propagate_covariance(system, p0, fine, maps=maps)
    out = cov["output_covariance"].values
    rate_fine = correlated_upcrossing_rate(level[:, None], out[None, :, 0, 0],
                                           out[None, :, 1, 1], out[None, :, 0, 1])
    expected = np.trapezoid(rate_fine, fine, axis=1)
    out, rate = out[pick], rate_fine[:, pick]
    var, rate_var, cross = out[:, 0, 0], out[:, 1, 1], out[:, 0, 1]
    omega = schedule.omega(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = np.where(omega > 0, schedule.speed(t) / (omega * schedule.radius), np.inf)
    time = ("time", t, {"units": "s", "long_name": "time"})
    return xr.Dataset(
        {
            "variance": ("time", var, {"units": "rad2", "long_name": "flapping variance"}),
            "rate_variance": ("time", rate_var, {"units": "rad2 s-2"}),
            "correlation": ("time", cross / np.sqrt(var * rate_var), {"units": "1"}),
            "upcrossing_rate": (("level", "time"), rate, {"units": "s-1"}),
            "expected_upcrossings": ("level", expected, {"units": "1"}),
            "rotor_speed": ("time", omega, {"units": "rad s-1"}),
            "advance_ratio": ("time", mu, {"units": "1"}),
            "azimuth": ("time", schedule.azimuth(t), {"units": "rad"}),
        },
        coords={"time": time, "level": ("level", level, {"units": "rad"})},
        attrs={
            "theory": f"{flap.label} in physical time through the schedule",
            "method": cov.attrs["method"],
            "substeps": cov.attrs["substeps"],
            "initial": "periodic covariance of the rotor frozen at the schedule's start",
        },
    )
