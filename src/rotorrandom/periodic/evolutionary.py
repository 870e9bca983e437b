"""Evolutionary (Priestley) spectra of a time-varying system's response, exact.

Beyond the report (issue 17, item 3; the report's Section 2.3 surveys
"locally stationary" processes). A stationary input u(t) = int exp(i w t) dZ(w)
(E|dZ|^2 = S_u(w) dw) through the linear time-varying system
``x' = A(t) x + B(t) u``, ``y = C(t) x`` gives the oscillatory process
(Priestley 1965, "Evolutionary spectra and non-stationary processes", J. R.
Statist. Soc. B 27, 204-237; Priestley, *Spectral Analysis and Time Series*, 1981,
sec. 11.2)

    y(t) = int M(t, w) exp(i w t) dZ(w),    S_y(t, w) = |M(t, w)|^2 S_u(w),

with the time-varying frequency response M(t, w) = C(t) G(t, w), where
x = G exp(i w t) is the response to the input exp(i w t):

    G' = (A(t) - i w I) G + B(t),

started at rest ``run_in`` seconds before the first time on a system held at
its first coefficients (the schedule's :meth:`held_before`), so that the
transient has decayed and the start is the frozen system's steady response.
The variance at time t is ``int S_y(t, w) dw`` (two-sided), which equals the
propagated covariance (:func:`rotorrandom.periodic.time_varying.propagate_covariance`)
when the input's shaping filter is put in series: an independent check of both
(tests).

The ODE is integrated for all frequencies at once by the classical fourth-order
Runge-Kutta method with steps ``h <= STEP_FACTOR / max(|w|, rho(A))`` (rho
the largest eigenvalue modulus of A over the span), cut at the system's breakpoints
(the reverse-flow kinks of |U_T|, where a step across would drop to first order),
on coefficients evaluated once, vectorised; it is repeated with ``2h`` and the
largest difference of M relative to max |M| (over 15, the fourth-order Richardson
estimate) is returned as ``error_estimate`` and must be below :data:`TOLERANCE`
(else the step is halved).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.periodic.system import state_matrices
from rotorrandom.periodic.time_varying import TimeVaryingSystem, check_times
from rotorrandom.threads import one_blas_thread

__all__ = ["evolutionary_spectrum"]

#: Accepted estimate of the relative error of the frequency response.
TOLERANCE = 1e-7
#: Starting step as a fraction of the fastest time scale, 1 / max(|w|, rho(A)).
STEP_FACTOR = 0.5
#: Most halvings of the step.
MAX_HALVINGS = 6
#: Bytes of the steps' matrices evaluated at all frequencies at once (:func:`_rk4`).
STEP_CHUNK_BYTES = 2e6


def _step_grid(system: TimeVaryingSystem, now: float, target: float, h: float) -> np.ndarray:
    """Step ends from ``now`` to ``target``: steps <= h, cut at the system's breakpoints.

    A kink of A(t) or B(t) (reverse flow) inside a Runge-Kutta step drops that step
    to first order, which the step halving below could only meet by halving
    everywhere; with the kinks on step ends every step sees smooth coefficients.
    """
    find = getattr(system, "breakpoints", None)
    cuts = np.asarray(find(now, target), dtype=float) if find is not None else np.zeros(0)
    edges = np.concatenate([[now], np.sort(cuts[(cuts > now) & (cuts < target)]), [target]])
    parts = [np.linspace(a, b, max(1, int(np.ceil((b - a) / h))) + 1)[:-1]
             for a, b in itertools.pairwise(edges)]
    return np.concatenate([*parts, [target]])


def _polynomial_product(p: list[np.ndarray], q: list[np.ndarray]) -> list[np.ndarray]:
    """Product of two polynomials in a scalar s with (batched) matrix coefficients, in order."""
    shape = np.broadcast_shapes(p[0].shape, q[0].shape)
    out = [np.zeros(shape) for _ in range(len(p) + len(q) - 1)]
    for i, x in enumerate(p):
        for j, y in enumerate(q):
            out[i + j] = out[i + j] + x @ y
    return out


def _plus_identity(p: list[np.ndarray], factor: np.ndarray) -> list[np.ndarray]:
    """``I + factor P(s)`` for a batched factor (steps, 1, 1)."""
    out = [factor * x for x in p]
    out[0] = out[0] + np.eye(p[0].shape[-1])
    return out


def rk4_step_polynomials(a: np.ndarray, b: np.ndarray, dts: np.ndarray) -> np.ndarray:
    """The classical Runge-Kutta step of ``G' = (A(t) + s I) G + B(t)`` as a polynomial in s.

    For the linear ODE the step is affine, ``G_next = T(s) G + r(s)``; with the
    augmented state ``[G; 1]`` and ``L_k(s) = [[A_k, b_k], [0, 0]] + s diag(I, 0)`` at
    the stages k = 0, 1/2, 1, the stages of the classical scheme (e.g. Hairer,
    Norsett & Wanner, *Solving Ordinary Differential Equations I*, Table 1.2 of
    Sec. II.1) are the operators ``K1 = L_0``, ``K2 = L_m (I + h/2 K1)``,
    ``K3 = L_m (I + h/2 K2)``, ``K4 = L_1 (I + h K3)``, and the step is
    ``I + h/6 (K1 + 2 K2 + 2 K3 + K4)``, a polynomial of degree 4 in the scalar s
    (which commutes with every coefficient). Evaluated at ``s = -i w`` it is the
    same RK4 step as stage by stage, to rounding, for every frequency at once.

    Parameters
    ----------
    a : ndarray (steps, 3, n, n)
        A at each step's start, midpoint and end.
    b : ndarray (steps, 3, n)
        B there (one input).
    dts : ndarray (steps,)
        Step lengths.

    Returns
    -------
    ndarray (steps, 5, n + 1, n + 1)
        Coefficients of s^0..s^4 of the augmented step ``[[T, r], [0, 1]]``.
    """
    steps, _, n, _ = a.shape
    aug = np.zeros((steps, 3, n + 1, n + 1))
    aug[:, :, :n, :n] = a
    aug[:, :, :n, n] = b
    shift = np.diag(np.r_[np.ones(n), 0.0])
    start, mid, end = ([aug[:, k], np.broadcast_to(shift, (steps, n + 1, n + 1))]
                       for k in range(3))
    h = dts[:, None, None]
    k1 = start
    k2 = _polynomial_product(mid, _plus_identity(k1, 0.5 * h))
    k3 = _polynomial_product(mid, _plus_identity(k2, 0.5 * h))
    k4 = _polynomial_product(end, _plus_identity(k3, h))
    total = [np.zeros((steps, n + 1, n + 1)) for _ in range(5)]
    for weight, k in ((1.0, k1), (2.0, k2), (2.0, k3), (1.0, k4)):
        for p, x in enumerate(k):
            total[p] = total[p] + weight * x
    step = _plus_identity(total, h / 6.0)
    return np.stack(step, axis=1)


@one_blas_thread()  # its products are small: more threads wait for each other (issue 11)
def _rk4(system: TimeVaryingSystem, w: np.ndarray, t0: float, t: np.ndarray, h: float
         ) -> np.ndarray:
    """G(t_k, w) for every reporting time: (nt, nw, n), RK4 from G(t0) = 0, steps <= h.

    Each step is applied to all frequencies by its polynomial in s = -i w
    (:func:`rk4_step_polynomials`), evaluated for a chunk of steps at all frequencies
    by one matrix product; the recursion is then one small product per step instead of
    the stages' two dozen array operations.
    """
    n, nw = system.n_states, w.size
    out = np.empty((t.size, nw, n), dtype=complex)
    g = np.zeros((n, nw), dtype=complex)
    powers = (-1j * w[:, None]) ** np.arange(5)[None, :]  # (nw, 5): s^0..s^4
    powers_t = np.ascontiguousarray(powers.T)  # (5, nw)
    now = t0
    for k, target in enumerate(t):
        ends = _step_grid(system, now, float(target), h)
        dts = np.diff(ends)
        stages = ends[:-1, None] + dts[:, None] * np.array([0.0, 0.5, 1.0])
        a, b = state_matrices(system, stages.reshape(-1))
        poly = rk4_step_polynomials(a.reshape(dts.size, 3, n, n), b.reshape(dts.size, 3, n),
                                    dts)
        # the steps' [T | r] at every frequency by one product per chunk of steps, laid
        # out (steps, n, n + 1, nw) so that each step's slice is contiguous (the per-step
        # products of the powers were two thirds of the recursion's time); then the
        # recursion in time, frequencies batched on the last axis
        chunk = max(1, int(STEP_CHUNK_BYTES // (16 * nw * n * (n + 1))))
        for lo in range(0, dts.size, chunk):
            part = poly[lo:lo + chunk, :, :n, :]  # (steps, 5, n, n + 1)
            count = part.shape[0]
            at_w = (part.transpose(0, 2, 3, 1).reshape(-1, 5).astype(complex) @ powers_t
                    ).reshape(count, n, n + 1, nw)
            for j in range(count):
                g = np.einsum("ikw,kw->iw", at_w[j, :, :n], g) + at_w[j, :, n]
        out[k] = g.T
        now = float(target)
    return out


def _frequency_response_states(system: TimeVaryingSystem, w: np.ndarray, t0: float,
                               t: np.ndarray) -> tuple[np.ndarray, float, float]:
    """G at the reporting times with its error estimate and the step used."""
    a, _ = state_matrices(system, np.linspace(t0, t[-1], min(64 * t.size, 2048)))
    radius = float(np.abs(np.linalg.eigvals(a)).max())
    rate = max(float(np.abs(w).max()), radius, 1e-300)
    h = STEP_FACTOR / rate
    coarse = _rk4(system, w, t0, t, 2 * h)
    for _ in range(MAX_HALVINGS):
        fine = _rk4(system, w, t0, t, h)
        scale = max(float(np.abs(fine).max()), np.finfo(float).tiny)
        estimate = float(np.abs(fine - coarse).max()) / scale / 15
        if estimate <= TOLERANCE:
            return fine, estimate, h
        coarse, h = fine, h / 2
    raise ConvergenceError(
        f"evolutionary_spectrum: frequency response error estimate {estimate:.2g} > "
        f"{TOLERANCE:g} at step {h:.3g}"
    )


def evolutionary_spectrum(
    system: TimeVaryingSystem,
    input_psd: Any,
    omega: Any,
    times: Any,
    *,
    start: float,
) -> xr.Dataset:
    """Exact evolutionary PSD ``S_y(t, w) = |M(t, w)|^2 S_u(w)`` of each output.

    Parameters
    ----------
    system : TimeVaryingSystem
        One input u (the stationary process, e.g. the gust velocity), defined from
        ``start`` on.
    input_psd : callable
        ``S_u(w)``, two-sided, per rad/s (a :mod:`rotorrandom.spectra` object).
    omega : array_like
        Angular frequencies [rad/s] (any sign; the PSD is even for real systems).
    times : array_like
        Reporting times, strictly increasing, all > ``start``.
    start : float
        Time at which G = 0 (rest); take it a few decay times of the system before
        ``times[0]`` with the coefficients held there (module docstring).

    Returns
    -------
    xarray.Dataset
        ``frequency_response(time, omega, output)`` (complex M) and
        ``psd(time, omega, output)``, two-sided [output unit^2 per rad/s].

    Raises
    ------
    InputError
        More than one input, times not after ``start``.
    ConvergenceError
        The integration failed.
    """
    if system.n_inputs != 1:
        raise InputError(
            f"system: {system.n_inputs} inputs; allowed is one stationary input u"
        )
    t = check_times(times)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if not np.all(np.isfinite(w)):
        raise InputError("omega: allowed are finite frequencies [rad/s]")
    t0 = float(start)
    if not t0 < t[0]:
        raise InputError(f"start = {start!r}: allowed is a time before times[0] = {t[0]:g}")
    g, estimate, step = _frequency_response_states(system, w, t0, t)
    _, _, c, _ = system.matrices(t)
    response = np.einsum("tpn,twn->twp", c, g)
    s_u = np.asarray(input_psd(w), dtype=float)
    psd = np.abs(response) ** 2 * s_u[None, :, None]
    coords = {
        "time": ("time", t, {"units": system.time_unit}),
        "omega": ("omega", w, {"units": "rad s-1", "long_name": "angular frequency"}),
        "output": list(system.output_names),
    }
    return xr.Dataset(
        {
            "frequency_response": (("time", "omega", "output"), response),
            "psd": (("time", "omega", "output"), psd, {"sides": "two"}),
        },
        coords=coords,
        attrs={"method": "Priestley evolutionary spectrum, time-varying frequency response "
                         "by classical Runge-Kutta with step-halving error estimate",
               "start": t0, "step": step, "error_estimate": estimate},
    )
