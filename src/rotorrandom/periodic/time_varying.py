"""Linear systems with arbitrary time-varying coefficients: exact covariance propagation.

Beyond the report (issue 17; the report's Sections 1.2, 2.3 and 6.2 ask for it):
a rotor that stops, starts or passes through transition has coefficients that are
neither constant nor periodic, so neither transfer functions nor the periodic
Lyapunov equation apply. For ``x' = A(t) x + B(t) w`` driven by unit white noise
(``E[w(t) w(s)^T] = I delta(t - s)``; coloured inputs by shaping filters in
series) the state covariance obeys the Lyapunov differential equation

    P' = A(t) P + P A(t)^T + B(t) B(t)^T,

whose exact solution over an interval [t_k, t_k+1] is

    P(t_k+1) = Phi_k P(t_k) Phi_k^T + Q_k,
    Q_k = int Phi(t_k+1, s) B(s) B(s)^T Phi(t_k+1, s)^T ds,

with the transition ``Phi_k`` and the noise covariance ``Q_k`` of the interval
from the package's one primitive for them, the sixth-order Magnus / Van Loan
integrator (:data:`MAGNUS_ORDER`) with per-interval refinement and Richardson
extrapolation
(:func:`rotorrandom.periodic.propagation.interval_maps`, a-posteriori relative
error estimate <= 1e-9 per interval). So the covariance is exact to that
tolerance at every reporting time, however fast the schedule; the reporting
grid only sets where it is reported.

Time here is physical time [s] (the schedule's), not azimuth.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.periodic.lyapunov import covariance
from rotorrandom.periodic.propagation import IntervalMaps, interval_maps
from rotorrandom.periodic.system import PeriodicSystem, state_matrices
from rotorrandom.quantities import check_integer
from rotorrandom.threads import one_blas_thread

__all__ = [
    "TimeVaryingSystem",
    "check_covariance",
    "check_times",
    "periodic_covariance_at",
    "periodic_covariances",
    "propagate_covariance",
    "step_maps",
]

#: Starting number of Magnus sub-steps per reporting interval (doubled as needed).
START_SUBSTEPS = 8
#: Order of the Magnus exponent of the step maps (:func:`~rotorrandom.periodic.
#: propagation.sixth_order_exponent`; the periodic core keeps 4).
MAGNUS_ORDER = 6
#: The starting sub-steps make h rho(A) <= 1 / START_STEP_FACTOR on the fine maps (2: the
#: run-down's 6-mode blade meets the estimate there at its first pass in 83 % of the
#: intervals; at 1, 19 %, and the first pass was mostly lost).
START_STEP_FACTOR = 2.0
#: Most sub-steps per reporting interval the refinement may reach.
MAX_SUBSTEPS = 1 << 14
#: Most times at which the spectral radius of A is sampled for the starting step (it
#: follows the schedule's slow Omega(t), V(t); at 16 per interval the eigenvalues of the
#: run-down's 56 000 samples took 6 s, as long as the maps).
SPECTRUM_SAMPLES = 2048


class TimeVaryingSystem:
    """``x' = A(t) x + B(t) w``, ``y = C(t) x``, with A, B, C given as functions of time.

    Parameters
    ----------
    matrices : callable
        ``matrices(t) -> (A, B, C)`` for an ndarray of times ``t`` (nt,), returning
        stacks (nt, n, n), (nt, n, m), (nt, p, n); vectorised over t.
    n_states, n_inputs, n_outputs : int
        Dimensions (checked against the first evaluation).
    state_names, output_names : sequence of str, optional
        Labels of the results.
    time_unit : str
        Unit of t (UDUNITS), default ``"s"``.
    breakpoints : callable, optional
        ``breakpoints(lo, hi) -> times`` in (lo, hi) where A(t) or B(t) is continuous
        but not smooth (reverse-flow kinks, the corners of a piecewise-linear
        schedule); the step maps cut their sub-steps there
        (:func:`~rotorrandom.periodic.propagation.interval_maps`).
    outputs : callable, optional
        ``outputs(t) -> C`` (nt, p, n), for a C that costs more than A and B (the
        blade's mode-acceleration outputs): it is then evaluated at the reporting
        times only, never at the integrator's nodes, and ``matrices(t)`` need only
        return (A, B).

    Notes
    -----
    It offers the interface the propagation primitive uses (``matrices(t)``
    returning A, B, C, D; ``state_matrices(t)`` returning A, B; ``n_states``;
    ``is_constant``), so the Magnus / Van Loan integrator of the periodic core
    serves it unchanged.
    """

    is_constant = False

    def __init__(
        self,
        matrices: Callable[[np.ndarray], Sequence[Any]],
        n_states: int,
        n_inputs: int,
        n_outputs: int,
        *,
        state_names: Sequence[str] | None = None,
        output_names: Sequence[str] | None = None,
        time_unit: str = "s",
        breakpoints: Callable[[float, float], Any] | None = None,
        outputs: Callable[[np.ndarray], Any] | None = None,
    ) -> None:
        if not callable(matrices):
            raise InputError(f"matrices = {matrices!r}: allowed is a callable matrices(t)")
        if outputs is not None and not callable(outputs):
            raise InputError(f"outputs = {outputs!r}: allowed is None or a callable outputs(t)")
        self._outputs = outputs
        if breakpoints is not None and not callable(breakpoints):
            raise InputError(
                f"breakpoints = {breakpoints!r}: allowed is None or a callable breakpoints(lo, hi)"
            )
        self._breakpoints = breakpoints
        self.n_states = check_integer("n_states", n_states, minimum=1)
        self.n_inputs = check_integer("n_inputs", n_inputs, minimum=1)
        self.n_outputs = check_integer("n_outputs", n_outputs, minimum=1)
        self._matrices = matrices
        self.state_names = tuple(state_names or (f"state{i}" for i in range(self.n_states)))
        self.output_names = tuple(output_names or (f"output{i}" for i in range(self.n_outputs)))
        self.time_unit = time_unit
        if len(self.state_names) != self.n_states or len(self.output_names) != self.n_outputs:
            raise InputError(
                f"state_names/output_names: {len(self.state_names)}/{len(self.output_names)} "
                f"names for {self.n_states} states and {self.n_outputs} outputs"
            )

    def breakpoints(self, lo: float, hi: float) -> np.ndarray:
        """Sorted times in (lo, hi) where A(t) or B(t) is not smooth (none if not given).

        Parameters
        ----------
        lo, hi : float
            The span.

        Returns
        -------
        ndarray
        """
        if self._breakpoints is None:
            return np.zeros(0)
        points = np.unique(np.asarray(self._breakpoints(float(lo), float(hi)), dtype=float))
        if not np.all(np.isfinite(points)):
            raise InputError("breakpoints(lo, hi): returned non-finite times")
        return points[(points > lo) & (points < hi)]

    def matrices(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A(t), B(t), C(t) and a zero D(t), vectorised over t.

        Parameters
        ----------
        t : array_like
            Times; flattened.

        Returns
        -------
        A, B, C, D : ndarray
            Shapes (nt, n, n), (nt, n, m), (nt, p, n), (nt, p, m).

        Raises
        ------
        InputError
            The function returned wrong shapes or non-finite values.
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        out = tuple(self._matrices(t))
        if self._outputs is not None:
            out = (*out[:2], self._outputs(t))
        a, b, c = self._checked(t, out, (("A", (self.n_states, self.n_states)),
                                         ("B", (self.n_states, self.n_inputs)),
                                         ("C", (self.n_outputs, self.n_states))))
        return a, b, c, np.zeros((t.size, self.n_outputs, self.n_inputs))

    def state_matrices(self, t: Any) -> tuple[np.ndarray, np.ndarray]:
        """A(t) and B(t) of :meth:`matrices` alone, for the integrators' nodes.

        With ``outputs`` given, C is not evaluated at all (it is only needed at the
        reporting times).
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        a, b = self._checked(t, tuple(self._matrices(t)),
                             (("A", (self.n_states, self.n_states)),
                              ("B", (self.n_states, self.n_inputs))))
        return a, b

    @staticmethod
    def _checked(t: np.ndarray, out: tuple, expected: tuple) -> list[np.ndarray]:
        """The arrays of ``out`` named in ``expected``, refused on a wrong shape or value."""
        try:
            arrays = [np.asarray(x, dtype=float) for x in out[:len(expected)]]
        except (TypeError, ValueError) as exc:
            names = ", ".join(name for name, _ in expected)
            raise InputError(f"matrices(t): could not read ({names}) as arrays: {exc}") from exc
        if len(arrays) < len(expected):
            raise InputError(f"matrices(t): returned {len(arrays)} arrays; allowed is "
                             f"{len(expected)} ({', '.join(name for name, _ in expected)})")
        for (name, shape), x in zip(expected, arrays, strict=True):
            if x.shape != (t.size, *shape):
                raise InputError(
                    f"matrices(t): {name} has shape {x.shape}; allowed is {(t.size, *shape)}"
                )
            if not np.all(np.isfinite(x)):
                raise InputError(f"matrices(t): {name} has non-finite values")
        return arrays


def check_times(times: Any) -> np.ndarray:
    """Reporting times as a float array, refused unless >= 2, finite, strictly increasing.

    Parameters
    ----------
    times : array_like
        Times.

    Returns
    -------
    ndarray (nt,)
    """
    t = np.asarray(times, dtype=float).reshape(-1)
    if t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InputError(
            f"times = {np.asarray(times)!r}: allowed are >= 2 finite, strictly increasing times"
        )
    return t


def check_covariance(covariance: Any, n: int, name: str = "initial_covariance") -> np.ndarray:
    """A state covariance as a symmetric array, refused unless (n, n), symmetric and PSD.

    Parameters
    ----------
    covariance : array_like
        The matrix.
    n : int
        Number of states.
    name : str
        Name in the error message.

    Returns
    -------
    ndarray (n, n)
        Symmetrised.
    """
    p0 = np.asarray(covariance, dtype=float)
    if p0.shape != (n, n):
        raise InputError(f"{name}: shape {p0.shape}; allowed is ({n}, {n})")
    scale = max(float(np.abs(p0).max()), np.finfo(float).tiny)
    if not np.all(np.isfinite(p0)) or np.abs(p0 - p0.T).max() > 1e-10 * scale:
        raise InputError(f"{name}: allowed is a finite symmetric matrix")
    p0 = 0.5 * (p0 + p0.T)
    if np.linalg.eigvalsh(p0).min() < -1e-10 * scale:
        raise InputError(f"{name}: allowed is a positive semi-definite matrix")
    return p0


@one_blas_thread()
def step_maps(system: TimeVaryingSystem, times: Any, *, substeps: int = START_SUBSTEPS
              ) -> IntervalMaps:
    """Exact transition and noise covariance of every interval between reporting times.

    Parameters
    ----------
    system : TimeVaryingSystem
        Driven by unit white noise.
    times : array_like (nt,)
        Strictly increasing times.
    substeps : int
        Starting Magnus sub-steps per interval; the start is raised to
        ``h rho(A) <= 1/2`` (rho the largest eigenvalue modulus over a sample of the
        span: the row-sum norm of a second-order system in first-order form is its
        squared frequency, and overshot the step by orders), and refined until the
        a-posteriori
        error estimate of :func:`~rotorrandom.periodic.propagation.interval_maps`
        (1e-9) is met.

    Returns
    -------
    IntervalMaps
        ``transition`` (nt-1, n, n), ``noise_covariance`` (nt-1, n, n), the
        sub-steps used and the error estimate.
    """
    t = check_times(times)
    substeps = check_integer("substeps", substeps, minimum=2)
    a, _ = state_matrices(system, np.linspace(t[0], t[-1], min(16 * t.size, SPECTRUM_SAMPLES)))
    bound = float(np.abs(np.linalg.eigvals(a)).max())
    longest = float(np.diff(t).max())
    start = max(substeps, int(2 ** np.ceil(np.log2(max(START_STEP_FACTOR * longest * bound,
                                                          1.0)))))
    return interval_maps(system, t[:-1], t[1:], min(start, MAX_SUBSTEPS), noise=True,
                         max_substeps=MAX_SUBSTEPS, order=MAGNUS_ORDER)


def periodic_covariance_at(system: TimeVaryingSystem, start: float, period: float, *,
                           tolerance: float = 1e-4) -> np.ndarray:
    """The periodic (steady) state covariance at ``start`` of a system periodic from there.

    For the stationary start of a manoeuvre: ``system`` built on the schedule
    held at its first values is periodic with ``period`` (one revolution,
    2 pi / Omega_0). In the azimuth ``psi = 2 pi (t - start) / period`` it is the
    periodic system ``A_psi = A_t T / 2 pi``, ``B_psi = B_t sqrt(T / 2 pi)`` (unit
    white noise in t is ``sqrt(2 pi / T)`` times unit white noise in psi), whose
    periodic covariance at psi = 0 (:func:`rotorrandom.periodic.covariance`, the
    Magnus route on the exact coefficient functions,
    :meth:`~rotorrandom.periodic.PeriodicSystem.from_functions`, cut at the system's
    breakpoints in azimuth) is the
    covariance of the same state vector at ``start``.

    Parameters
    ----------
    system : TimeVaryingSystem
        Periodic with ``period`` from ``start`` on.
    start : float
        Time of the covariance.
    period : float
        The period (> 0).
    tolerance : float
        Of the coefficients' Fourier series. The Magnus route used here integrates
        the exact functions, not the series (kinks of reverse flow included), so it
        does not set the accuracy; a loose value keeps the series short.

    Returns
    -------
    ndarray (n, n)

    Raises
    ------
    UnstableSystemError
        The frozen system is unstable (no steady state).
    """
    return periodic_covariances(system, start, period, 1, tolerance=tolerance)[0]


def periodic_covariances(system: TimeVaryingSystem, start: float, period: float, count: int,
                         *, tolerance: float = 1e-4) -> np.ndarray:
    """:func:`periodic_covariance_at` at ``start + k period / count``, k = 0..count-1.

    The same periodic solution (one monodromy), reported at ``count`` uniform times
    over the period: e.g. for an output variance averaged over the revolution.

    Parameters
    ----------
    system : TimeVaryingSystem
        Periodic with ``period`` from ``start`` on.
    start, period : float
        As :func:`periodic_covariance_at`.
    count : int
        Uniform reporting times over the period (>= 1).
    tolerance : float
        As :func:`periodic_covariance_at`.

    Returns
    -------
    ndarray (count, n, n)
    """
    count = check_integer("count", count, minimum=1)
    scale = float(period) / (2 * np.pi)

    def in_azimuth(psi: np.ndarray):
        a, b = state_matrices(system, float(start) + scale * np.asarray(psi, dtype=float))
        # only the state covariance is returned: C is not evaluated at the integrator's
        # nodes (one zero output row stands for it)
        return a * scale, b * np.sqrt(scale), np.zeros((a.shape[0], 1, a.shape[-1]))

    kinks = (system.breakpoints(float(start), float(start) + float(period)) - float(start)) / scale
    periodic = PeriodicSystem.from_functions(in_azimuth, tolerance=tolerance, kinks=kinks)
    cov = covariance(periodic, azimuth=2 * np.pi * np.arange(count) / count)
    states = np.asarray(cov["state_covariance"].values.real, dtype=float)
    states[0] = check_covariance(states[0], system.n_states, name="periodic covariance")
    # the later instants propagated from it: symmetric to rounding (the stiff blade's
    # maps leave eigenvalues of -7e-10 of the largest entry at one of 16 instants)
    return 0.5 * (states + np.swapaxes(states, 1, 2))


@one_blas_thread()
def propagate_covariance(
    system: TimeVaryingSystem,
    initial_covariance: Any,
    times: Any,
    *,
    substeps: int = START_SUBSTEPS,
    maps: IntervalMaps | None = None,
) -> xr.Dataset:
    """Exact state and output covariance history of a time-varying system (module docstring).

    Parameters
    ----------
    system : TimeVaryingSystem
        Driven by unit white noise.
    initial_covariance : array_like (n, n)
        Symmetric positive semi-definite state covariance at ``times[0]`` (e.g. the
        stationary or periodic covariance of the schedule's start).
    times : array_like (nt,)
        Strictly increasing reporting times (nt >= 2).
    substeps : int
        Starting Magnus sub-steps per interval; refined until the error estimate
        of :func:`~rotorrandom.periodic.propagation.interval_maps` (1e-9) is met.
    maps : IntervalMaps, optional
        The step maps on ``times`` if already computed (:func:`step_maps`).

    Returns
    -------
    xarray.Dataset
        ``state_covariance(time, state, state2)``, ``output_covariance(time,
        output, output2)``, ``output_variance(time, output)``; attrs
        ``substeps`` (finally used per interval) and ``error_estimate``.

    Raises
    ------
    InputError
        Times not strictly increasing or non-finite; an initial covariance of the
        wrong shape, not symmetric or not positive semi-definite.
    """
    t = check_times(times)
    n = system.n_states
    p0 = check_covariance(initial_covariance, n)
    if maps is None:
        maps = step_maps(system, t, substeps=substeps)
    elif maps.transition.shape != (t.size - 1, n, n):
        raise InputError(f"maps: shape {maps.transition.shape}; allowed are the maps of "
                         f"{t.size - 1} intervals of a {n}-state system")
    covs = np.empty((t.size, n, n))
    covs[0] = p0
    for k in range(t.size - 1):  # a recursion in time: each step needs the previous
        phi = maps.transition[k]
        nxt = phi @ covs[k] @ phi.T + maps.noise_covariance[k]
        covs[k + 1] = 0.5 * (nxt + nxt.T)
    _, _, c, _ = system.matrices(t)
    out = np.einsum("tpn,tnm,tqm->tpq", c, covs, c)
    unit = system.time_unit
    coords = {
        "time": ("time", t, {"units": unit, "long_name": "time"}),
        "state": list(system.state_names),
        "state2": list(system.state_names),
        "output": list(system.output_names),
        "output2": list(system.output_names),
    }
    return xr.Dataset(
        {
            "state_covariance": (("time", "state", "state2"), covs),
            "output_covariance": (("time", "output", "output2"), out),
            "output_variance": (("time", "output"), np.diagonal(out, axis1=1, axis2=2).copy()),
        },
        coords=coords,
        attrs={
            "method": "exact covariance propagation (Magnus / Van Loan interval maps)",
            "substeps": int(maps.substeps),
            "error_estimate": float(maps.error_estimate),
        },
    )
