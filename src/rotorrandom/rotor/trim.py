"""Trim of the rigid flapping rotor: collective and cyclic pitch for a thrust and flapping.

Johnson, *Helicopter Theory* (Princeton, 1980), secs. 5-4 (flapping, first-harmonic
balance) and 5-5 (trim; wind-tunnel and free-flight / propulsive trim); Bramwell,
*Helicopter Dynamics* (1976), ch. 3-4; Padfield, *Helicopter Flight Dynamics*
(1996), sec. 4.2 (trim in level flight). The blade-element model is
:mod:`rotorrandom.rotor.blade_element`, the inflow :mod:`rotorrandom.rotor.inflow`.
Conventions: psi = 0 downstream; the shaft angle alpha_s and the tip-path-plane
angle alpha_TPP = alpha_s + beta_1c are positive for a forward tilt (Johnson's); the
inflow through the hub plane is lambda = mu tan(alpha_s) + lambda_i(r, psi), the
momentum inflow lambda_i is taken normal to the tip-path plane (C_T, mu,
alpha_TPP, :func:`~rotorrandom.rotor.inflow.momentum_inflow`).

Wind-tunnel trim (``mode="wind_tunnel"``): C_T, mu, alpha_s and the first-harmonic
flapping (beta_1c, beta_1s) are given (zero by default: the tip-path plane normal to
the shaft). With C_T given the momentum inflow is known; the thrust and the three
flap harmonic equations are then linear in (theta_0, theta_1c, theta_1s, beta_0)
and are solved exactly.

Propulsive trim (``mode="propulsive"``, level flight): the weight C_W, the parasite
drag area f (as f / A, A = pi R^2) and the flapping are given; the shaft angle and
the thrust follow from the force balance in the hub axes (H rearward in the hub plane)

    C_T sin(alpha_s) - C_H cos(alpha_s) = D = (1/2) (f / A) mu^2,
    C_T cos(alpha_s) + C_H sin(alpha_s) = C_W,

solved for (alpha_s, C_T) by :func:`scipy.optimize.root` (MINPACK hybrd) with the
wind-tunnel trim inside, starting from Johnson's estimate alpha = atan(D / W),
C_T = sqrt(W^2 + D^2) (H neglected).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.flapping.equation import ADVANCE_RATIO
from rotorrandom.options import check_option
from rotorrandom.quantities import check_integer, check_number
from rotorrandom.rotor.blade_element import RotorForces, rotor_forces
from rotorrandom.rotor.definition import Rotor
from rotorrandom.rotor.inflow import Inflow, InflowModel, linear_inflow, momentum_inflow

__all__ = ["BLADE_LOADING_LIMIT", "PITCH_LIMIT", "TrimMode", "TrimResult", "trim"]

TrimMode = Literal["wind_tunnel", "propulsive"]

#: Largest blade loading C_T / sigma the trim accepts: the linear (unstalled) blade
#: element theory has no thrust limit of its own, and measured rotors stall near
#: C_T / sigma = 0.12-0.15 (McHugh, 1978, the thrust boundary of a model rotor); an
#: estimate, stated.
BLADE_LOADING_LIMIT = 0.15

#: Largest |pitch| anywhere on the disk [rad] (30 deg): beyond it the small-angle
#: blade-element theory is not a model of the rotor.
PITCH_LIMIT = math.radians(30.0)

#: Tolerance of the propulsive force balance (C_T units).
_BALANCE_TOLERANCE = 1e-13


@dataclass(frozen=True)
class TrimResult:
    """A trimmed rotor: pitch, flapping, inflow and rotor forces.

    Attributes
    ----------
    rotor : Rotor
    advance_ratio : float
        mu.
    mode : str
        ``"wind_tunnel"`` or ``"propulsive"``.
    pitch : ndarray (3,)
        theta_0, theta_1c, theta_1s [rad].
    flapping : ndarray (3,)
        beta_0, beta_1c, beta_1s [rad] (first-harmonic balance).
    shaft_angle : float
        alpha_s [rad], forward tilt positive.
    inflow : Inflow
        The inflow distribution (its ``name`` says the model and its source).
    forces : RotorForces
        C_T, C_H, C_Q and the flap residual harmonics at the trim.
    drag : float
        Parasite drag coefficient D / (rho A (Omega R)^2) (0 in wind-tunnel trim).
    weight : float
        C_W (propulsive trim; the thrust's vertical component otherwise).
    """

    rotor: Rotor
    advance_ratio: float
    mode: str
    pitch: np.ndarray
    flapping: np.ndarray
    shaft_angle: float
    inflow: Inflow
    forces: RotorForces
    drag: float = 0.0
    weight: float = field(default=math.nan)

    @property
    def thrust_coefficient(self) -> float:
        """C_T."""
        return self.forces.thrust

    @property
    def tip_path_plane_angle(self) -> float:
        """alpha_TPP = alpha_s + beta_1c [rad], forward tilt positive."""
        return self.shaft_angle + float(self.flapping[1])

    @property
    def power_coefficient(self) -> float:
        """C_P = C_Q (non-dimensional, Omega = 1)."""
        return self.forces.torque

    def blade_pitch(self, radius, azimuth) -> np.ndarray:
        """theta(r, psi) = theta_0 + theta_tw r + theta_1c cos psi + theta_1s sin psi.

        Parameters
        ----------
        radius, azimuth : array_like
            r / R and psi [rad], broadcastable.

        Returns
        -------
        ndarray [rad]
        """
        r = np.asarray(radius, dtype=float)
        psi = np.asarray(azimuth, dtype=float)
        th0, th1c, th1s = self.pitch
        return th0 + self.rotor.twist * r + th1c * np.cos(psi) + th1s * np.sin(psi)

    def force_balance(self) -> np.ndarray:
        """Residuals (horizontal, vertical) of the level-flight balance (propulsive trim)."""
        a, ct, ch = self.shaft_angle, self.forces.thrust, self.forces.h_force
        return np.array([ct * math.sin(a) - ch * math.cos(a) - self.drag,
                         ct * math.cos(a) + ch * math.sin(a) - self.weight])


def _wind_tunnel(rotor: Rotor, mu: float, ct: float, alpha: float, b1c: float, b1s: float,
                 model: str, kappa: float) -> tuple[np.ndarray, np.ndarray, Inflow, RotorForces]:
    """Exact wind-tunnel trim: momentum inflow, then the linear thrust and flap equations."""
    tpp = alpha + b1c
    if not abs(tpp) < math.pi / 2:
        raise InputError(f"shaft_angle + beta_1c = {tpp!r} rad: allowed is |alpha_TPP| < pi/2")
    lam_tpp, induced = momentum_inflow(ct, mu, tpp, induced_power_factor=kappa)
    inflow = linear_inflow(model, mu, mu * math.tan(alpha) + induced, induced)
    inflow = Inflow(inflow.model, mu, inflow.inflow_ratio, induced,
                    *_gradients(model, mu, lam_tpp, induced))

    def equations(unknowns: np.ndarray) -> np.ndarray:
        th0, th1c, th1s, b0 = unknowns
        forces = rotor_forces(rotor, mu, (th0, th1c, th1s), (b0, b1c, b1s), inflow)
        return np.concatenate([[forces.thrust - ct], forces.flap_residual])

    # the equations are affine in the unknowns: their matrix from unit steps is exact
    base = equations(np.zeros(4))
    matrix = np.column_stack([equations(e) - base for e in np.eye(4)])
    unknowns = np.linalg.solve(matrix, -base)
    pitch, b0 = unknowns[:3], unknowns[3]
    forces = rotor_forces(rotor, mu, pitch, (b0, b1c, b1s), inflow)
    return pitch, np.array([b0, b1c, b1s]), inflow, forces


def _gradients(model: str, mu: float, lam_tpp: float, induced: float) -> tuple[float, float, float]:
    """kappa_x, kappa_y and the wake skew of ``model``, the skew from the TPP inflow."""
    ref = linear_inflow(model, mu, lam_tpp, induced)
    return ref.kappa_x, ref.kappa_y, ref.wake_skew


def _check_limits(rotor: Rotor, result_pitch: np.ndarray, ct: float, limit: float) -> None:
    loading = ct / rotor.solidity
    if loading > limit:
        raise InputError(
            f"thrust_coefficient = {ct:.6g}: blade loading C_T / sigma = {loading:.4g} is beyond "
            f"what the rotor can trim (allowed is <= blade_loading_limit = {limit:g}; the linear "
            "blade-element theory has no stall)"
        )
    th0, th1c, th1s = result_pitch
    worst = max(abs(th0), abs(th0 + rotor.twist)) + math.hypot(th1c, th1s)  # max over the disk
    if worst > PITCH_LIMIT:
        raise InputError(
            f"the trim needs a blade pitch of {math.degrees(worst):.3g} deg (theta_0 = "
            f"{math.degrees(th0):.3g}, theta_1c = {math.degrees(th1c):.3g}, theta_1s = "
            f"{math.degrees(th1s):.3g} deg): beyond what the rotor can trim, allowed is "
            f"|theta| <= {math.degrees(PITCH_LIMIT):g} deg (small-angle blade-element theory)"
        )


def trim(
    rotor: Rotor,
    advance_ratio: float,
    *,
    mode: TrimMode = "wind_tunnel",
    thrust_coefficient: float | None = None,
    shaft_angle: float = 0.0,
    flapping: tuple[float, float] = (0.0, 0.0),
    weight_coefficient: float | None = None,
    drag_area: float = 0.0,
    inflow: InflowModel = "uniform",
    induced_power_factor: float = 1.0,
    blade_loading_limit: float = BLADE_LOADING_LIMIT,
    max_iterations: int = 200,
) -> TrimResult:
    """Trim the rotor (module docstring): theta_0, theta_1c, theta_1s for the thrust and flapping.

    Parameters
    ----------
    rotor : Rotor
        The rotor.
    advance_ratio : float
        mu (:data:`rotorrandom.flapping.equation.ADVANCE_RATIO`; the model has no
        reverse flow, so it is a model up to mu ~ 0.5).
    mode : {"wind_tunnel", "propulsive"}
        Given shaft angle and thrust, or level flight with weight and drag area.
    thrust_coefficient : float, optional
        C_T (wind-tunnel trim, required).
    shaft_angle : float
        alpha_s [rad], forward tilt positive (wind-tunnel trim).
    flapping : (float, float)
        beta_1c, beta_1s [rad] of the tip-path plane relative to the shaft; (0, 0) is
        zero first-harmonic flapping.
    weight_coefficient : float, optional
        C_W = W / (rho A (Omega R)^2) (propulsive trim, required).
    drag_area : float
        f / A (propulsive trim), >= 0.
    inflow : {"uniform", "drees", "coleman", "pitt_peters", "white_blake"}
        The inflow model (:mod:`rotorrandom.rotor.inflow`).
    induced_power_factor : float
        kappa of the momentum inflow (>= 1).
    blade_loading_limit : float
        Largest C_T / sigma (:data:`BLADE_LOADING_LIMIT`).
    max_iterations : int
        Largest number of function evaluations of the propulsive balance.

    Returns
    -------
    TrimResult

    Raises
    ------
    InputError
        A value out of range, a missing or superfluous thrust / weight, or a thrust
        beyond what the rotor can trim (blade loading above the limit, or a pitch
        beyond :data:`PITCH_LIMIT`).
    ConvergenceError
        The propulsive force balance does not converge.
    """
    if not isinstance(rotor, Rotor):
        raise InputError(f"rotor = {rotor!r}: allowed is a rotorrandom.rotor.Rotor")
    mu = ADVANCE_RATIO.check(advance_ratio)
    mode = check_option("mode", mode, TrimMode)
    model = check_option("inflow", inflow, InflowModel)
    kappa = check_number("induced_power_factor", induced_power_factor, minimum=1.0)
    limit = check_number("blade_loading_limit", blade_loading_limit, minimum=0.0, minimum_open=True)
    b1c, b1s = (check_number(name, value, minimum=-0.5, maximum=0.5, unit="rad")
                for name, value in zip(("beta_1c", "beta_1s"), flapping, strict=True))
    if mode == "wind_tunnel":
        if thrust_coefficient is None:
            raise InputError("thrust_coefficient = None: allowed with mode='wind_tunnel' is "
                             "C_T > 0")
        if weight_coefficient is not None or drag_area:
            raise InputError("weight_coefficient / drag_area given with mode='wind_tunnel': "
                             "allowed only with mode='propulsive' (the thrust is given)")
        ct = check_number("thrust_coefficient", thrust_coefficient, minimum=0.0, minimum_open=True)
        alpha = check_number("shaft_angle", shaft_angle, minimum=-math.pi / 2, maximum=math.pi / 2,
                             minimum_open=True, maximum_open=True, unit="rad")
        _check_limits(rotor, np.zeros(3), ct, limit)
        pitch, flap, inflow_, forces = _wind_tunnel(rotor, mu, ct, alpha, b1c, b1s, model, kappa)
        _check_limits(rotor, pitch, ct, limit)
        weight = ct * math.cos(alpha) + forces.h_force * math.sin(alpha)
        return TrimResult(rotor, mu, mode, pitch, flap, alpha, inflow_, forces, 0.0, weight)

    if thrust_coefficient is not None:
        raise InputError("thrust_coefficient given with mode='propulsive': allowed is "
                         "weight_coefficient (the thrust follows from the force balance)")
    if weight_coefficient is None:
        raise InputError("weight_coefficient = None: allowed with mode='propulsive' is C_W > 0")
    cw = check_number("weight_coefficient", weight_coefficient, minimum=0.0, minimum_open=True)
    f = check_number("drag_area", drag_area, minimum=0.0)
    iterations = check_integer("max_iterations", max_iterations, minimum=1)
    drag = 0.5 * f * mu**2
    guess_ct = math.hypot(cw, drag)
    _check_limits(rotor, np.zeros(3), guess_ct, limit)

    def balance(unknowns: np.ndarray) -> np.ndarray:
        alpha, ct = unknowns
        if not (abs(alpha) < 1.4 and ct > 0):
            return np.array([1.0, 1.0]) * (1 + abs(alpha) + abs(ct))
        _, _, _, forces = _wind_tunnel(rotor, mu, ct, alpha, b1c, b1s, model, kappa)
        ch = forces.h_force
        return np.array([ct * math.sin(alpha) - ch * math.cos(alpha) - drag,
                         ct * math.cos(alpha) + ch * math.sin(alpha) - cw])

    import scipy.optimize  # here: its import (0.13 s) is waste for the commands without trim

    solution = scipy.optimize.root(balance, [math.atan2(drag, cw), guess_ct], method="hybr",
                                   options={"xtol": 1e-14, "maxfev": iterations})
    residual = np.max(np.abs(balance(solution.x)))
    if not solution.success or residual > _BALANCE_TOLERANCE * max(cw, 1e-3) * 1e3:
        raise ConvergenceError(
            f"propulsive trim at advance_ratio = {mu!r}, weight_coefficient = {cw!r}, drag_area = "
            f"{f!r}: the force balance did not converge in max_iterations = {iterations} "
            f"(residual {residual:.3g}; {solution.message})"
        )
    alpha, ct = (float(v) for v in solution.x)
    _check_limits(rotor, np.zeros(3), ct, limit)
    pitch, flap, inflow_, forces = _wind_tunnel(rotor, mu, ct, alpha, b1c, b1s, model, kappa)
    _check_limits(rotor, pitch, ct, limit)
    return TrimResult(rotor, mu, mode, pitch, flap, alpha, inflow_, forces, drag, cw)
