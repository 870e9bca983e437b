"""The rigid-element blade through a manoeuvre: rotor speed and airspeed varying in time.

Beyond the report (issue 17): the blade of Section 4.1 in forward flight
(:mod:`rotorrandom.blade.forward_flight`, Johnson's blade-element velocities) in
physical time t [s] through a :class:`~rotorrandom.flapping.manoeuvre.Schedule`
of Omega(t) and V(t), psi(t) = psi_0 + int Omega dt. With q_n = rho a c_n l_n / 2,
U_T,n = Omega x_n + V sin psi and the element slopes theta = S y::

    M y_tt + C(t) y_t + (K_e + Omega^2 K_c + K_a(t)) y = b(t) w,
    C = diag(q |U_T|),   K_a = diag(q |U_T|) V cos psi S,   b = q |U_T|,

with the stiffness split into its elastic part K_e and its centrifugal part
Omega^2 K_c (eq. 4.1.10: K_theta = D^T diag(K) D + Omega^2 diag(g)), so that the
centrifugal stiffening follows the schedule. |U_T| is the reverse-flow
treatment of the strip theory (issue 12: an element met by the flow from its
trailing edge produces lift from the same |U_T| U_P); with
``reverse_flow=False`` U_T replaces |U_T|, as in today's forward-flight model.

The elastic modes above the first few are stiff (the 20-element articulated
blade's highest at 2300/rev), so the blade is projected on its first N normal
modes at the schedule's first rotor speed (y = Phi eta, Galerkin), the standard
modal reduction of the forward-flight path. States ``[eta, eta_t, z]`` (z the gust
filter), outputs the joint bending moments [N m] and the tip deflection [m].

The outputs take the discarded modes' quasi-static response (mode acceleration,
Craig & Kurdila 2006, *Fundamentals of Structural Dynamics*, sec. 14.3; the
forward-flight path's :func:`~rotorrandom.blade.forward_flight._static_correction`
in physical time): from the equation of motion ``y = K_s^-1 (f - M y_tt)`` with
the structural stiffness ``K_s(t) = K_e + Omega^2 K_c``, the aerodynamic and gust
force ``f = b w - C y_t - K_a y`` on the retained motion and ``M Phi eta_tt`` from
the reduced equation,

    y = K_s^-1 M Phi k_s(t) eta + R(t) f,    R = K_s^-1 (I - M Phi Phi^T),

with ``k_s = Phi^T K_s Phi``: the Galerkin ``Phi eta`` when Omega is the modes'
own speed (then ``K_s^-1 M Phi = Phi nu^-2``), exactly, and with all modes kept.
``K_s^-1`` comes from the pencil ``(K_e, K_c)`` (``K_c`` is positive definite),
``K_s^-1 = V diag(1 / (mu_i + Omega^2)) V^T``, so C(t) costs one small product per
reporting time; it is evaluated there only (``TimeVaryingSystem(outputs=...)``).
Measured (RMS joint moments and tip deflection of 6 modes against all 20, the
variances averaged over 16 instants of the revolution, the schedule frozen there):
the packaged run-down (Dryden gust of scale 150 m at 20 m/s, reverse flow) at t =
0, 20, 38 s, the median joint's error 2.2e-2, 8.6e-3, 4.8e-3 Galerkin against
1.9e-4, 6.9e-5, 5.5e-4 with mode acceleration, the largest 0.17, 0.083, 0.11 (the
joint next to the hinge) against 5.3e-3, 2.4e-3, 2.4e-2 (the outermost joint), at
the joint of the largest moment 1.4e-2, 8.8e-3, 4.9e-3 against 1.9e-4, 4.4e-5,
7.2e-4; the articulated case's first-order gust at mu = 0.3, the median 3.9e-3
against 4.5e-4 and the largest 0.20 against 2.6e-2; the tip deflection 4e-6 ..
3e-5 against 7e-7 .. 2e-5. What is left is mostly the discarded modes' resonant
response at the outer joints, the forward-flight path's second correction
(:func:`~rotorrandom.blade.forward_flight._resonant_correction`), not made here.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from rotorrandom.blade.modes import MODES
from rotorrandom.errors import InputError
from rotorrandom.flapping.manoeuvre import Schedule, shaping_filter_in_time
from rotorrandom.periodic.time_varying import TimeVaryingSystem

__all__ = ["blade_manoeuvre_system"]


def _stiffness_parts(model: Any) -> tuple[np.ndarray, np.ndarray]:
    """K_e and K_c with K(Omega) = K_e + Omega^2 K_c, in deflection coordinates."""
    p = np.asarray(model.slope_matrix, dtype=float)
    elastic = p.T @ np.asarray(model.slope_stiffness(0.0), dtype=float) @ p
    unit = p.T @ np.asarray(model.slope_stiffness(1.0), dtype=float) @ p
    return 0.5 * (elastic + elastic.T), 0.5 * ((unit - elastic) + (unit - elastic).T)


def blade_manoeuvre_system(
    model: Any,
    schedule: Schedule,
    gust_spectrum: Any,
    *,
    modes: int = 6,
    reverse_flow: bool = True,
    mode_acceleration: bool = True,
) -> TimeVaryingSystem:
    """The blade through a schedule in N normal modes, gust filter in series (module docstring).

    Parameters
    ----------
    model : ElementModel
        The discretised blade, with chord; its rotor speed is not used (the
        schedule's is), except for the mode shapes (taken at ``model.rotor_speed``;
        give a model at the schedule's first speed).
    schedule : Schedule
        Omega(t), V(t); its radius should be the blade's tip radius.
    gust_spectrum : Spectrum or None
        Vertical-gust spectrum in rad/s with a rational shaping filter; None: the
        input is the gust velocity w itself (for the evolutionary spectrum).
    modes : int
        Normal modes kept (:data:`~rotorrandom.blade.modes.MODES`).
    reverse_flow : bool
        |U_T| (strip theory with reverse flow) or U_T.
    mode_acceleration : bool
        The outputs with the discarded modes' quasi-static response (default; module
        docstring), or the Galerkin ``Phi eta``. Needs a strictly proper
        gust filter (no feed-through of the white noise into the gust). The two share
        A and B, so one propagated state covariance gives both readings
        (:func:`rotorrandom.studies.manoeuvre.manoeuvre_study` checks both against
        all modes at the start and reports the closer).

    Returns
    -------
    TimeVaryingSystem
        Time [s]; outputs ``moment0..`` at the joints [N m] and ``tip_deflection`` [m].
    """
    if not isinstance(schedule, Schedule):
        raise InputError(f"schedule = {schedule!r}: allowed is a rotorrandom Schedule")
    if getattr(model, "chord", None) is None:
        raise InputError("model.chord = None: the aerodynamic loads need the blade's chord")
    stopped = np.flatnonzero(np.asarray(schedule.rotor_speed) == 0)
    root = getattr(getattr(model, "blade", None), "root", None)
    if stopped.size and root == "hinged":
        raise InputError(
            f"rotor_speed = 0 at t = {schedule.time[stopped[0]]:g} s: a hinged blade has no "
            "centrifugal stiffness when the rotor stops (its flap mode has none left), so "
            "the linear variance grows without bound; the blade would rest on its droop "
            "stop, which this model lacks. Allowed is a schedule with rotor_speed > 0 "
            "throughout for a hinged blade"
        )
    count = MODES.check(modes)
    if count > model.elements:  # an element model of m elements has m normal modes
        raise InputError(
            f"modes = {modes!r}: allowed is at most the model's {model.elements} elements "
            f"(a blade of m rigid elements has m normal modes); use fewer modes or more elements"
        )
    if not isinstance(reverse_flow, bool):
        raise InputError(f"reverse_flow = {reverse_flow!r}: allowed is True or False")
    if not isinstance(mode_acceleration, bool):
        raise InputError(f"mode_acceleration = {mode_acceleration!r}: allowed is True or False")
    filt = shaping_filter_in_time(gust_spectrum)
    if mode_acceleration and np.any(np.asarray(filt.d) != 0):
        raise InputError(
            f"mode_acceleration = True with gust_spectrum = {gust_spectrum!r}: its filter "
            "passes the white noise straight into the gust (or there is no filter), and the "
            "quasi-static response to it would be a white-noise output; allowed is a "
            "strictly proper gust filter, or mode_acceleration=False"
        )
    _, shapes = model.normal_modes()
    phi = shapes[:, :count]
    k_elastic, k_centrifugal = _stiffness_parts(model)
    ke = phi.T @ k_elastic @ phi
    kc = phi.T @ k_centrifugal @ phi
    x = np.asarray(model.positions, dtype=float)
    q = model.lift_slope * np.asarray(model.chord, dtype=float) * model.air_density \
        * np.asarray(model.lengths, dtype=float) / 2
    slope_phi = np.asarray(model.slope_matrix, dtype=float) @ phi
    qf = filt.a.shape[0]
    n = 2 * count + qf
    # A(t), B(t) are affine in the element weights w_n = q_n |U_T,n|, in w_n V cos psi
    # and in Omega^2 (module docstring), so they are held as a constant part plus one
    # basis matrix per such coefficient (mass-normalised modes: Phi^T M Phi = I, so
    # M^-1 projects as Phi^T), and evaluated for all times by one matrix product
    # (nt, 2m + 1) @ (2m + 1, n^2) instead of per-time stacked products and block fills
    a_const = np.zeros((n, n))
    a_const[:count, count:2 * count] = np.eye(count)
    a_const[count:2 * count, :count] = -ke
    a_const[2 * count:, 2 * count:] = filt.a
    m = x.size
    basis = np.zeros((2 * m + 1, n, n))
    # damping Phi^T diag(w) Phi and the gust force Phi^T w c_f (the filter's output)
    basis[:m, count:2 * count, count:2 * count] = -phi[:, :, None] * phi[:, None, :]
    basis[:m, count:2 * count, 2 * count:] = phi[:, :, None] * filt.c[0][None, None, :]
    # aerodynamic stiffness Phi^T diag(w V cos psi) S Phi
    basis[m:2 * m, count:2 * count, :count] = -phi[:, :, None] * slope_phi[:, None, :]
    basis[2 * m, count:2 * count, :count] = -kc  # centrifugal, times Omega^2
    basis = basis.reshape(2 * m + 1, n * n)
    b_const = np.zeros(n)
    b_const[2 * count:] = filt.b[:, 0]
    b_basis = np.zeros((m, n))
    b_basis[:, count:2 * count] = phi * float(filt.d[0, 0])  # modal force per unit w

    def loading(t: np.ndarray):
        """Omega, the element weights q |U_T| (nt, m) and V cos psi at the times t."""
        omega = schedule.omega(t)
        speed = schedule.speed(t)
        psi = schedule.azimuth(t)
        ut = omega[:, None] * x[None, :] + (speed * np.sin(psi))[:, None]
        weight = q[None, :] * (np.abs(ut) if reverse_flow else ut)  # (nt, m)
        return omega, weight, speed * np.cos(psi)

    def matrices(t: np.ndarray):
        omega, weight, v_cos = loading(t)
        factors = np.concatenate([weight, weight * v_cos[:, None], (omega**2)[:, None]], axis=1)
        a = (factors @ basis).reshape(t.size, n, n)
        a += a_const
        b = (weight @ b_basis + b_const)[:, :, None]
        return a, b

    rows = np.vstack([np.asarray(model.moment_matrix, dtype=float),
                      np.eye(m)[-1]])  # the outputs read y: moments and tip deflection
    if mode_acceleration:
        # K_s(Omega)^-1 = V diag(1 / (mu + Omega^2)) V^T from the pencil (K_e, K_c)
        pencil, vectors = scipy.linalg.eigh(k_elastic, k_centrifugal)
        rows_v = rows @ vectors
        mass = np.asarray(model.element_mass, dtype=float)
        mass_phi = mass[:, None] * phi
        residual = vectors.T @ (np.eye(m) - mass_phi @ phi.T)  # V^T (I - M Phi Phi^T)
        retained = vectors.T @ mass_phi  # V^T M Phi
    c_galerkin = np.zeros((rows.shape[0], n))
    c_galerkin[:, :count] = rows @ phi

    def outputs(t: np.ndarray) -> np.ndarray:
        """C(t): the outputs of y (mode acceleration, module docstring) or of Phi eta."""
        if not mode_acceleration:
            return np.broadcast_to(c_galerkin, (t.size, *c_galerkin.shape))
        omega, weight, v_cos = loading(t)
        flexibility = rows_v[None] / (pencil[None, None, :] + omega[:, None, None] ** 2)
        r_out = flexibility @ residual  # rows R(t), (nt, p, m)
        stiffness = ke[None] + omega[:, None, None] ** 2 * kc[None]
        return np.concatenate([
            flexibility @ retained @ stiffness
            - r_out @ ((weight * v_cos[:, None])[:, :, None] * slope_phi[None]),  # -K_a Phi
            -r_out @ (weight[:, :, None] * phi[None]),                            # -C Phi
            (r_out @ weight[:, :, None]) * filt.c[0][None, None, :],              # b c_f
        ], axis=2)

    def breakpoints(lo: float, hi: float) -> np.ndarray:
        """The schedule's corners and, with reverse flow, the kinks of |U_T,n|."""
        corners = schedule.corners(lo, hi)
        if not reverse_flow:
            return corners
        return np.union1d(corners, schedule.reverse_flow_times(x, lo, hi))

    names = [f"moment{j}" for j in range(rows.shape[0] - 1)] + ["tip_deflection"]
    return TimeVaryingSystem(
        matrices, n, 1, len(names), breakpoints=breakpoints, outputs=outputs,
        state_names=[f"eta{i}" for i in range(count)] + [f"deta{i}" for i in range(count)]
        + [f"gust_filter{i}" for i in range(qf)],
        output_names=names,
    )
