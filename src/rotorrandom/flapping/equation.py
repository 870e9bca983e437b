"""The rigid-blade flapping equation with periodic coefficients (report Section 3).

General form, eq. 3.3.9 / B-1 (time unit: azimuth, rotor speed = 1)::

    beta'' + (c1 + a1 sin(t + th1)) beta' + (c2 + a2 sin(t + th2)) beta
          = (c3 + a3 sin(t + th3)) alpha(t)

and its rotor form, eq. 3.1.1 (zero hinge offset, linearised in beta and in the
advance ratio mu, gamma = Lock number)::

    beta'' + (gamma/8)(1 + (4/3) mu sin t) beta' + (1 + (gamma/6) mu cos t) beta
          = (gamma/8)(1 + (8/3) mu sin t) alpha

i.e. th1 = 0, th2 = pi/2, th3 = 0, c1 = c3 = gamma/8, c2 = 1, a1 = a2 = gamma mu/6,
a3 = gamma mu/3.  The input alpha is the mean angle of attack from the vertical
gust, eq. 3.1.2: alpha = w / (0.7 Omega R).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from rotorrandom.errors import InputError, RotorRandomWarning
from rotorrandom.periodic import PeriodicSystem
from rotorrandom.quantities import Quantity, check_number
from rotorrandom.spectra import Spectrum
from rotorrandom.spectra.base import ScaledSpectrum

__all__ = [
    "ADVANCE_RATIO",
    "LINEAR_THEORY_ADVANCE_RATIO",
    "LOCK_NUMBER",
    "FlappingEquation",
    "angle_of_attack_spectrum",
]

#: The Lock number gamma = rho a c R^4 / I_b of a rotor blade (every rotor model of the
#: package). Helicopter and wind-turbine blades have 2 to 20; above 100 the flap
#: equations are so stiff that nothing meaningful is computed (issue 15: 1e8, 1e300).
LOCK_NUMBER = Quantity(
    "lock_number",
    "1",
    minimum=0.0,
    minimum_open=True,
    maximum=100.0,
    description="Lock number gamma = rho a c R^4 / I_b",
)

#: The advance ratio mu = V cos(alpha) / (Omega R). No rotor flies beyond a few; the
#: limit is the one hard limit of every model (the flap equations' own stability
#: boundaries, e.g. mu = 2.74 for eq. 3.1.1 at Lock number 4, lie below it). Where a
#: theory's validity ends below it, that theory warns (LINEAR_THEORY_ADVANCE_RATIO).
ADVANCE_RATIO = Quantity(
    "advance_ratio",
    "1",
    minimum=0.0,
    maximum=10.0,
    description="advance ratio mu = V / (Omega R)",
)

#: Advance ratio up to which the report considers eq. 3.1.1 valid (Section 3.1 and
#: Appendix B: "valid up to about mu = 0.3").
LINEAR_THEORY_ADVANCE_RATIO = 0.3


def _sin_coefficients(amplitude: float, phase: float) -> tuple[complex, complex]:
    """Fourier coefficients (k = -1, k = +1) of amplitude * sin(t + phase)."""
    plus = amplitude * np.exp(1j * phase) / 2j
    return complex(np.conj(plus)), complex(plus)


@dataclass(frozen=True)
class FlappingEquation:
    """Flapping equation of a rigid blade, eq. 3.3.9 / B-1.

    Parameters
    ----------
    c1, a1 : float
        Constant and 1/rev parts of the damping coefficient.
    c2, a2 : float
        Constant and 1/rev parts of the stiffness coefficient.
    c3, a3 : float
        Constant and 1/rev parts of the input coefficient.
    th1, th2, th3 : float
        Phases of the 1/rev terms [rad]; eq. 3.1.1 has 0, pi/2, 0.

    Notes
    -----
    Time is azimuth (rotor speed 1), so frequencies are per rev. The state-space
    form used by the exact methods has states ``[beta, beta']``, input ``alpha`` and
    output ``beta`` (:meth:`to_periodic_system`).
    """

    c1: float
    a1: float
    c2: float
    a2: float
    c3: float
    a3: float
    th1: float = 0.0
    th2: float = math.pi / 2
    th3: float = 0.0

    def __post_init__(self) -> None:
        for name in ("c1", "a1", "c2", "a2", "c3", "a3", "th1", "th2", "th3"):
            object.__setattr__(self, name, check_number(name, getattr(self, name)))

    @classmethod
    def from_rotor(cls, lock_number: float, advance_ratio: float) -> FlappingEquation:
        """Eq. 3.1.1 for a blade of given Lock number at a given advance ratio.

        Parameters
        ----------
        lock_number : float
            Blade Lock number gamma (:data:`LOCK_NUMBER`: in (0, 100]; typically 4 to 12
            for helicopters).
        advance_ratio : float
            Advance ratio mu (:data:`ADVANCE_RATIO`: in [0, 10]). Above
            :data:`LINEAR_THEORY_ADVANCE_RATIO` (0.3) a
            :class:`~rotorrandom.errors.RotorRandomWarning` says that eq. 3.1.1,
            linearised in mu, is outside the range the report gives it.

        Returns
        -------
        FlappingEquation
            With c1 = c3 = gamma/8, c2 = 1, a1 = a2 = gamma mu/6, a3 = gamma mu/3,
            th1 = 0, th2 = pi/2, th3 = 0 (EQUATIONS.md, Section 2).
        """
        gamma = LOCK_NUMBER.check(lock_number)
        mu = ADVANCE_RATIO.check(advance_ratio)
        if mu > LINEAR_THEORY_ADVANCE_RATIO:
            warnings.warn(
                f"eq. 3.1.1: advance_ratio = {mu:g} is beyond {LINEAR_THEORY_ADVANCE_RATIO}, the "
                "range in which the report takes the flapping equation 3.1.1, linearised in the "
                "advance ratio, to be valid",
                RotorRandomWarning,
                stacklevel=2,
            )
        return cls(
            c1=gamma / 8,
            a1=gamma * mu / 6,
            c2=1.0,
            a2=gamma * mu / 6,
            c3=gamma / 8,
            a3=gamma * mu / 3,
            th1=0.0,
            th2=math.pi / 2,
            th3=0.0,
        )

    @property
    def is_constant(self) -> bool:
        """True when no coefficient varies with azimuth."""
        return self.a1 == 0 and self.a2 == 0 and self.a3 == 0

    def input_modulation(self) -> dict[int, complex]:
        """Fourier coefficients of c3 + a3 sin(t + th3), for eq. A-3."""
        minus, plus = _sin_coefficients(self.a3, self.th3)
        return {-1: minus, 0: complex(self.c3), 1: plus}

    def constant_transfer(self, omega: np.ndarray) -> np.ndarray:
        """H(omega) = 1 / (c2 - omega^2 + i c1 omega), eq. 3.2.2."""
        omega = np.asarray(omega, dtype=float)
        return 1.0 / (self.c2 - omega**2 + 1j * self.c1 * omega)

    def to_periodic_system(self):
        """The equation as a linear periodic state-space system.

        States ``[beta, beta']``, input ``alpha``, output ``beta``::

            A(t) = [[0, 1], [-(c2 + a2 sin(t+th2)), -(c1 + a1 sin(t+th1))]]
            B(t) = [[0], [c3 + a3 sin(t+th3)]],   C = [[1, 0]]

        held by Fourier coefficients k = -1, 0, 1.

        Returns
        -------
        rotorrandom.periodic.PeriodicSystem
        """
        a = np.zeros((3, 2, 2), dtype=complex)
        b = np.zeros((3, 2, 1), dtype=complex)
        c = np.zeros((3, 1, 2), dtype=complex)
        a[1] = [[0.0, 1.0], [-self.c2, -self.c1]]
        d_minus, d_plus = _sin_coefficients(self.a1, self.th1)
        k_minus, k_plus = _sin_coefficients(self.a2, self.th2)
        a[0, 1] = [-k_minus, -d_minus]
        a[2, 1] = [-k_plus, -d_plus]
        modulation = self.input_modulation()
        b[0, 1, 0], b[1, 1, 0], b[2, 1, 0] = modulation[-1], modulation[0], modulation[1]
        c[1, 0, 0] = 1.0
        return PeriodicSystem(a, b, c)


def angle_of_attack_spectrum(gust_spectrum, rotor_speed: float, radius: float):
    """Spectrum of the mean blade angle of attack from a vertical-gust spectrum, eq. 3.1.2.

    alpha = w / (0.7 Omega R), so S_alpha = S_w / (0.7 Omega R)^2; the result is
    converted to azimuth frequency (per rev) when the gust spectrum is in time
    frequency (rad/s), so that it can drive :class:`FlappingEquation` directly.

    Parameters
    ----------
    gust_spectrum : rotorrandom.spectra.Spectrum
        Vertical-gust velocity spectrum [(m/s)^2 per unit frequency], two-sided.
    rotor_speed : float
        Omega [rad/s] (> 0).
    radius : float
        Rotor radius R [m] (> 0).

    Returns
    -------
    rotorrandom.spectra.Spectrum
        Two-sided spectrum of alpha [rad^2 per (rad/rev)] in azimuth frequency.
    """
    omega = check_number("rotor_speed", rotor_speed, minimum=0.0, minimum_open=True, unit="rad s-1")
    r = check_number("radius", radius, minimum=0.0, minimum_open=True, unit="m")
    if not isinstance(gust_spectrum, Spectrum):
        raise InputError(
            f"gust_spectrum = {gust_spectrum!r}: allowed is a rotorrandom.spectra.Spectrum"
        )
    spectrum = gust_spectrum
    if spectrum.frequency_unit != "per rev":
        spectrum = spectrum.to_azimuth(omega)
    return ScaledSpectrum(spectrum, 1.0 / (0.7 * omega * r) ** 2, quantity_unit="rad")
