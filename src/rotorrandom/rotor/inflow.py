"""Rotor inflow: uniform momentum inflow (Glauert) and linear distributions over the disk.

The inflow ratio lambda = (V sin alpha + v_i) / (Omega R), positive down through the
disk, alpha the disk angle of attack (positive for a forward tilt, Johnson's
convention), mu the advance ratio. Momentum theory (Glauert 1926; Johnson,
*Helicopter Theory*, 1980, sec. 4-1, eq. 4.6)::

    lambda = mu tan(alpha) + lambda_i,   lambda_i = kappa C_T / (2 sqrt(mu^2 + lambda^2)),

kappa the induced-power factor (1: ideal). Linear inflow over the disk (Johnson 1980
ch. 4; *Rotorcraft Aeromechanics*, 2013, its inflow chapter; Chen, NASA TM 102296,
1990, a survey of these models; sections cited from memory)::

    lambda(r, psi) = mu tan(alpha) + lambda_i (1 + kappa_x r cos psi + kappa_y r sin psi),

with the wake skew angle chi = atan(mu / lambda) and (``model`` names)

    "uniform"      kappa_x = kappa_y = 0                            (Glauert 1926)
    "drees"        kappa_x = (4/3)(1 - cos chi - 1.8 mu^2) / sin chi, kappa_y = -2 mu
                                                                    (Drees 1949)
    "coleman"      kappa_x = tan(chi / 2), kappa_y = 0              (Coleman, Feingold
                                                                     & Stempin 1945)
    "pitt_peters"  kappa_x = (15 pi / 32) tan(chi / 2), kappa_y = 0 (Pitt & Peters 1981,
                                                                     the static part)
    "white_blake"  kappa_x = sqrt(2) sin chi, kappa_y = 0           (White & Blake 1979)

Drees' kappa_x is evaluated in the form (4/3)(tan(chi/2) - 1.8 mu sqrt(mu^2 +
lambda^2)) (the same, with 1 - cos chi = sin chi tan(chi/2) and sin chi = mu /
sqrt(mu^2 + lambda^2)), regular at hover. The mean of every distribution over the
disk is the momentum value lambda_i.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.options import check_option
from rotorrandom.quantities import check_number

__all__ = ["INFLOW_MODELS", "Inflow", "InflowModel", "linear_inflow", "momentum_inflow"]

InflowModel = Literal["uniform", "drees", "coleman", "pitt_peters", "white_blake"]

#: The inflow models and their published sources (the ``name`` of an :class:`Inflow`).
INFLOW_MODELS: dict[str, str] = {
    "uniform": "uniform momentum inflow (Glauert 1926)",
    "drees": "linear inflow of Drees (1949)",
    "coleman": "linear inflow of Coleman, Feingold & Stempin (1945)",
    "pitt_peters": "static linear inflow of Pitt & Peters (1981)",
    "white_blake": "linear inflow of White & Blake (1979)",
}
assert set(INFLOW_MODELS) == set(get_args(InflowModel))


@dataclass(frozen=True)
class Inflow:
    """A linear inflow distribution lambda(r, psi) over the disk.

    Parameters
    ----------
    model : str
        One of :data:`INFLOW_MODELS`.
    advance_ratio : float
        mu.
    inflow_ratio : float
        Mean lambda = mu tan(alpha) + lambda_i.
    induced : float
        Mean induced inflow lambda_i.
    kappa_x, kappa_y : float
        Linear gradients (fore-aft and lateral) of the induced inflow.
    wake_skew : float
        chi = atan(mu / lambda) [rad].
    """

    model: str
    advance_ratio: float
    inflow_ratio: float
    induced: float
    kappa_x: float
    kappa_y: float
    wake_skew: float

    @property
    def name(self) -> str:
        """The model's name and source, e.g. ``"linear inflow of Drees (1949)"``."""
        return INFLOW_MODELS[self.model]

    @property
    def cosine(self) -> float:
        """lambda_i kappa_x: the coefficient of r cos psi."""
        return self.induced * self.kappa_x

    @property
    def sine(self) -> float:
        """lambda_i kappa_y: the coefficient of r sin psi."""
        return self.induced * self.kappa_y

    def at(self, radius, azimuth) -> np.ndarray:
        """lambda(r, psi), broadcast over r / R and psi [rad].

        Parameters
        ----------
        radius, azimuth : array_like
            r / R and psi, broadcastable.

        Returns
        -------
        ndarray
        """
        r = np.asarray(radius, dtype=float)
        psi = np.asarray(azimuth, dtype=float)
        return self.inflow_ratio + r * (self.cosine * np.cos(psi) + self.sine * np.sin(psi))


def linear_inflow(model: InflowModel, advance_ratio: float, inflow_ratio: float,
                  induced: float) -> Inflow:
    """The distribution ``model`` about the mean inflow (module docstring).

    Parameters
    ----------
    model : {"uniform", "drees", "coleman", "pitt_peters", "white_blake"}
        The inflow model.
    advance_ratio : float
        mu (>= 0).
    inflow_ratio : float
        Mean lambda (> 0 with mu = 0).
    induced : float
        Mean induced inflow lambda_i (>= 0).

    Returns
    -------
    Inflow
    """
    model = check_option("inflow", model, InflowModel)
    mu = check_number("advance_ratio", advance_ratio, minimum=0.0)
    lam = check_number("inflow_ratio", inflow_ratio)
    induced = check_number("induced", induced, minimum=0.0)
    speed = math.hypot(mu, lam)
    if speed == 0.0:
        raise InputError("advance_ratio = 0 and inflow_ratio = 0: allowed is a flow through "
                         "the disk (a wake skew angle)")
    chi = math.atan2(mu, lam)
    half = mu / (speed + lam) if speed + lam > 0 else math.inf  # tan(chi / 2)
    kx, ky = {
        "uniform": lambda: (0.0, 0.0),
        "drees": lambda: (4.0 / 3.0 * (half - 1.8 * mu * speed), -2.0 * mu),
        "coleman": lambda: (half, 0.0),
        "pitt_peters": lambda: (15.0 * math.pi / 32.0 * half, 0.0),
        "white_blake": lambda: (math.sqrt(2.0) * math.sin(chi), 0.0),
    }[model]()
    if not math.isfinite(kx):
        raise InputError(f"inflow = {model!r}: the wake skew angle chi = {chi:.6g} rad "
                         "(flow up through the disk) is outside the model; allowed is lambda > -mu")
    return Inflow(model, mu, lam, induced, float(kx), float(ky), chi)


def momentum_inflow(thrust_coefficient: float, advance_ratio: float, disk_angle: float = 0.0,
                    *, induced_power_factor: float = 1.0) -> tuple[float, float]:
    """Glauert's momentum inflow: lambda and lambda_i from C_T, mu and the disk angle.

    Solves ``lambda_i = kappa C_T / (2 sqrt(mu^2 + (mu tan alpha + lambda_i)^2))``
    (module docstring) by Brent's method on a bracket of the root.

    Parameters
    ----------
    thrust_coefficient : float
        C_T = T / (rho pi R^2 (Omega R)^2) (> 0).
    advance_ratio : float
        mu (>= 0).
    disk_angle : float
        alpha [rad], positive for a forward tilt, |alpha| < pi/2.
    induced_power_factor : float
        kappa (>= 1).

    Returns
    -------
    inflow_ratio, induced : float
        lambda and lambda_i.

    Raises
    ------
    InputError
        Values out of range.
    ConvergenceError
        If no root is bracketed (not met for C_T > 0: the residual is negative at
        lambda_i = 0 and grows like lambda_i).

    Notes
    -----
    In a steep descent (mu tan alpha < -2 lambda_i) momentum theory is outside its
    range (vortex-ring state) and the root returned is the smallest bracketed.
    """
    ct = check_number("thrust_coefficient", thrust_coefficient, minimum=0.0, minimum_open=True)
    mu = check_number("advance_ratio", advance_ratio, minimum=0.0)
    alpha = check_number("disk_angle", disk_angle, minimum=-math.pi / 2, maximum=math.pi / 2,
                         minimum_open=True, maximum_open=True, unit="rad")
    kappa = check_number("induced_power_factor", induced_power_factor, minimum=1.0)
    free = mu * math.tan(alpha)

    def residual(induced: float) -> float:
        return induced - kappa * ct / (2.0 * math.hypot(mu, free + induced))

    upper = math.sqrt(kappa * ct / 2.0)
    if mu == 0.0 and free == 0.0:  # hover: lambda_i = sqrt(kappa C_T / 2)
        return upper, upper
    for _ in range(60):
        if residual(upper) > 0:
            break
        upper *= 2.0
    else:  # pragma: no cover - residual grows like induced
        raise ConvergenceError(f"momentum inflow: no root for thrust_coefficient = {ct!r}")
    import scipy.optimize  # here: its import (0.13 s) is waste for the commands without inflow

    lower = 0.0
    induced = scipy.optimize.brentq(residual, lower, upper, xtol=1e-15,
                                    rtol=4 * np.finfo(float).eps)
    return free + induced, induced
