"""The ``[schedule]`` table of a blade case: a manoeuvre in physical time (issue 17).

Taken by ``rotorrandom manoeuvre``. The rotor speed and the airspeed (or the
advance ratio) as tables of time, linearly interpolated
(:class:`rotorrandom.flapping.manoeuvre.Schedule`), and what to compute::

    [schedule]
    time = [0.0, 5.0, 35.0]            # s, strictly increasing
    rotor_speed = [23.1, 23.1, 4.62]   # rad/s: a run-down to 20 % in 30 s
    airspeed = [20.0, 20.0, 20.0]      # m/s (or advance_ratio = [...], not both)
    samples = 2401                     # reporting times (default 16 per rev at the top speed)
    realizations = 200                 # Monte Carlo manoeuvres (0: none)
    seed = 1967
    levels = [0.0, 0.02]               # flapping levels for the crossing rates [rad]
    locally_stationary_points = 31     # times of the frozen-rotor comparison
    theory = "report"                  # or "strip" (reverse flow, the blade's hinge offset)
    reverse_flow = true                # strip theory only
    blade_modes = 6                    # also the blade's moments in 6 modes (0: none)
"""

from __future__ import annotations

from pydantic import Field, model_validator

from rotorrandom.cases.base import CaseModel
from rotorrandom.flapping.manoeuvre import Schedule
from rotorrandom.options import FlappingTheory

__all__ = ["ScheduleCase"]


class ScheduleCase(CaseModel):
    """The ``[schedule]`` table (module docstring)."""

    time: list[float] = Field(min_length=2, description="times [s], strictly increasing")
    rotor_speed: list[float] = Field(min_length=2, description="rotor speed Omega [rad/s], >= 0")
    airspeed: list[float] | None = Field(
        default=None, description="airspeed V [m/s], >= 0 (or advance_ratio)"
    )
    advance_ratio: list[float] | None = Field(
        default=None, description="advance ratio mu (or airspeed)"
    )
    samples: int | None = Field(
        default=None, ge=3, le=1000000,
        description="reporting times (default: 16 per revolution at the fastest rotor speed)",
    )
    realizations: int = Field(default=200, ge=0, le=100000,
                              description="Monte Carlo manoeuvres (0: none)")
    seed: int = Field(default=1967, ge=0, description="seed of the Monte Carlo")
    levels: list[float] = Field(default=[0.0], min_length=1,
                                description="flapping levels of the crossing rates [rad]")
    theory: FlappingTheory = Field(
        default="report",
        description="flapping equation: eq. 3.1.1 ('report') or blade-element 'strip' theory "
        "(hinge offset from the blade's hinged root)",
    )
    reverse_flow: bool = Field(default=True, description="strip theory: |U_T| (reverse flow)")
    blade_modes: int = Field(
        default=0, ge=0, le=40,
        description="also the blade's bending moments through the schedule in this many "
        "normal modes, with the others' quasi-static response (mode acceleration), checked "
        "at the start against all modes (0: flapping only)",
    )
    locally_stationary_points: int = Field(
        default=31, ge=2, le=2000, description="times of the frozen-rotor comparison"
    )

    @model_validator(mode="after")
    def _one_speed(self) -> ScheduleCase:
        if (self.airspeed is None) == (self.advance_ratio is None):
            raise ValueError("give exactly one of airspeed and advance_ratio")
        values = self.airspeed if self.airspeed is not None else self.advance_ratio
        name = "airspeed" if self.airspeed is not None else "advance_ratio"
        for key, column in (("rotor_speed", self.rotor_speed), (name, values)):
            if len(column) != len(self.time):
                raise ValueError(f"{key}: {len(column)} values for {len(self.time)} times")
        return self

    def build(self, radius: float) -> Schedule:
        """The schedule for a rotor of radius R.

        Parameters
        ----------
        radius : float
            R [m] (the blade's tip radius).

        Returns
        -------
        Schedule
        """
        if self.airspeed is not None:
            return Schedule(self.time, self.rotor_speed, self.airspeed, radius)
        return Schedule.from_advance_ratio(self.time, self.rotor_speed, self.advance_ratio,
                                           radius)
