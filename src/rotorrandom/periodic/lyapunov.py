"""Exact periodic covariance of a periodic system driven by unit white noise.

The state covariance of ``x' = A(t) x + B(t) w`` (w unit white noise,
E[w(t) w(t+tau)^T] = I delta(tau)) obeys the periodic Lyapunov equation

    dP/dt = A P + P A^T + B B^T,   P(t + 2 pi) = P(t),

whose periodic solution is the stationary (cyclostationary) covariance (e.g.
Bittanti & Colaneri 2009, *Periodic Systems: Filtering and Control*, ch. 4;
Varga's PeriodicSystems.jl ``pclyap``). Over one revolution
``P(2 pi) = Phi P(0) Phi^T + W`` with Phi the monodromy and W the noise
covariance accumulated over the period, so ``P(0)`` solves the discrete Lyapunov
equation ``P0 = Phi P0 Phi^T + W`` (``scipy.linalg.solve_discrete_lyapunov``) and
P(t) follows by propagating through the step maps. This is the exact variance
behind the report's Section 3 spectra: its time average equals the integral of
the exact time-averaged PSD (harmonic transfer functions).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.options import CovarianceMethod, Noise, check_option
from rotorrandom.periodic.cache import memo
from rotorrandom.periodic.floquet import require_confirmed_stable
from rotorrandom.periodic.floquet_factor import (
    FloquetFactorisationError,
    branch_from_mean,
    floquet_covariance,
    floquet_factors,
)
from rotorrandom.periodic.propagation import (
    interval_maps,
    prefix_sequence,
    reduce_sequence,
    starting_substeps_per_rev,
)
from rotorrandom.periodic.spectral_lyapunov import (
    covariance_harmonics,
    evaluate_harmonics,
)
from rotorrandom.periodic.system import as_periodic_system
from rotorrandom.quantities import check_integer
from rotorrandom.threads import one_blas_thread

__all__ = ["covariance", "step_maps"]


@one_blas_thread()
def step_maps(system: Any, steps: int) -> tuple[np.ndarray, np.ndarray, int, float]:
    """Transitions and noise covariances of the ``steps`` equal steps of one revolution.

    Computed once per system and ``(steps, substeps)``
    (:mod:`rotorrandom.periodic.cache`); :func:`covariance` and
    :func:`~rotorrandom.periodic.discretize` share them. The Magnus sub-steps start
    from :func:`~rotorrandom.periodic.propagation.starting_substeps_per_rev` (the
    eigenvalues of A) and are refined per step until the error estimate is met.

    Parameters
    ----------
    system : PeriodicSystem
        The linear periodic system ``x' = A(t) x + B(t) w``, driven by unit white
        noise ``w``.
    steps : int
        Number of equal azimuth steps ``2 pi / steps`` over the revolution.

    Returns
    -------
    transition, noise_covariance : ndarray (steps, n, n)
        ``Phi(t_{k+1}, t_k)`` and ``Q_k = int Phi(t_{k+1}, s) B B^T Phi(t_{k+1}, s)^T ds``.
    substeps : int
        Magnus sub-steps per step used (see
        :func:`~rotorrandom.periodic.propagation.interval_maps`).
    error_estimate : float
        A-posteriori relative error estimate before extrapolation.
    """
    per = -(-starting_substeps_per_rev(system) // steps)

    def compute() -> tuple[np.ndarray, np.ndarray, int, float]:
        edges = 2 * np.pi * np.arange(steps + 1) / steps
        return tuple(interval_maps(system, edges[:-1], edges[1:], per))

    return memo(system, ("steps", steps, per), compute)


@one_blas_thread()
def covariance(
    system: Any,
    noise: Noise = "white",
    azimuth: Any = None,
    steps: int = 128,
    method: CovarianceMethod = "magnus",
) -> xr.Dataset:
    """Periodic state and output covariance under unit white noise.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        Driven by unit white noise (e.g. after ``series`` with shaping filters).
        Its feed-through D must be zero (white noise passed straight to an output
        has infinite variance).
    noise : {"white"}
        Input model: unit white noise (the only one; a shaping filter makes any
        rational spectrum).
    azimuth : array_like, optional
        Azimuths [rad] at which to report P(t); default the uniform grid
        ``2 pi k / steps``.
    steps : int
        Uniform azimuth steps per revolution for the propagation and for the time
        average (trapezoidal rule on a periodic uniform grid, which converges
        spectrally, i.e. faster than any power of 1/steps, for smooth periodic
        integrands; Trefethen & Weideman 2014, SIAM Rev. 56). With
        ``method="spectral"`` only the reporting grid.
    method : {"magnus", "spectral", "floquet", "auto"}
        ``"magnus"``: step maps by the Magnus / Van Loan integrator and the
        discrete Lyapunov equation of the monodromy (the reference; its step is
        set by the fastest mode of A). ``"spectral"``: the harmonic-domain
        Lyapunov equation (:mod:`~rotorrandom.periodic.spectral_lyapunov`), whose
        cost is set by the periodic coefficients, for large systems with fast
        modes (the blade in forward flight); the time average is exact (``P_0``).
        ``"floquet"``: the Floquet factorisation
        (:func:`~rotorrandom.periodic.floquet_factor.floquet_covariance`: one
        monodromy, then a diagonal Lyapunov equation in Floquet coordinates; the
        time average exact on a grid finer than its harmonics); raises
        :class:`~rotorrandom.periodic.floquet_factor.FloquetFactorisationError`
        where the factorisation does not apply. ``"auto"``: ``"floquet"``, else
        ``"spectral"`` (the route taken is the result's ``covariance_method``).

    Returns
    -------
    xarray.Dataset
        ``state_covariance(azimuth, state, state2)``,
        ``output_covariance(azimuth, output, output2)``,
        ``output_variance(azimuth, output)``, ``mean_state_covariance(state, state2)``,
        ``mean_output_variance(output)`` (time average over the revolution).

    Raises
    ------
    UnstableSystemError
        If a Floquet multiplier has modulus >= 1 (no periodic solution exists).
    InputError
        Bad ``noise``, ``steps``, ``azimuth`` or a non-zero feed-through D.

    Notes
    -----
    For a constant system P is constant and equals
    ``scipy.linalg.solve_continuous_lyapunov(A, -B B^T)``. The step maps come from
    the fourth-order Magnus / Van Loan scheme of
    :mod:`~rotorrandom.periodic.propagation`
    (exact for constant systems); the tests measure agreement with a direct
    ``solve_ivp`` integration of the Lyapunov ODE to about 1e-10.
    """
    system = as_periodic_system(system)
    check_option("noise", noise, Noise)
    check_option("method", method, CovarianceMethod)
    steps = check_integer("steps", steps, minimum=1)
    if np.any(system.d):
        raise InputError(
            "d: the system has a non-zero feed-through D, so white noise reaches the "
            "output directly and its variance is infinite; use a strictly proper system"
        )
    if method == "spectral":
        return _spectral_covariance(system, azimuth, steps)
    if method == "floquet":
        return _floquet_covariance(system, azimuth, steps)
    if method == "auto":
        try:
            return _floquet_covariance(system, azimuth, steps)
        except FloquetFactorisationError:
            return _spectral_covariance(system, azimuth, steps)
    phi, q, per, estimate = step_maps(system, steps)
    phi_rev, w_rev = reduce_sequence(phi, q)
    # the multipliers of the step maps' product (the monodromy of the same maps, so a
    # separate monodromy integration is not needed), confirmed by the Hill matrix
    _require_stable_monodromy(system, phi_rev)
    p0 = scipy.linalg.solve_discrete_lyapunov(phi_rev, w_rev)
    p0 = 0.5 * (p0 + p0.T)
    prefix_phi, prefix_q = prefix_sequence(phi[:-1], q[:-1])
    grid_p = np.concatenate(
        [p0[None], prefix_phi @ p0 @ np.swapaxes(prefix_phi, -1, -2) + prefix_q]
    )
    grid_t = 2 * np.pi * np.arange(steps) / steps
    _, _, c_grid, _ = system.matrices(grid_t)
    mean_output = np.einsum("tpi,tij,tpj->p", c_grid, grid_p, c_grid) / steps
    mean_state = grid_p.mean(axis=0)
    if azimuth is None:
        t, p_t, c_t = grid_t, grid_p, c_grid
    else:
        t = _azimuths(azimuth)
        reduced = np.mod(t, 2 * np.pi)
        k = np.minimum((reduced / (2 * np.pi / steps)).astype(int), steps - 1)
        phi_t, q_t, _, _ = interval_maps(system, grid_t[k], reduced, per)
        p_t = phi_t @ grid_p[k] @ np.swapaxes(phi_t, -1, -2) + q_t
        _, _, c_t, _ = system.matrices(t)
    attrs = {
        "covariance_method": "magnus",
        "substeps_per_step": per,
        "integration_error_estimate": estimate,
    }
    return _dataset(system, t, p_t, c_t, mean_state, mean_output, steps, attrs)


def _require_stable_monodromy(system: Any, monodromy: np.ndarray) -> None:
    """:func:`~rotorrandom.periodic.floquet.require_stable` on a monodromy at hand.

    The multipliers are its eigenvalues and their exponents are taken on the
    branches of :func:`~rotorrandom.periodic.floquet_factor.branch_from_mean` (as
    :func:`~rotorrandom.periodic.floquet.stability` does for its own monodromy), so
    the Hill matrix's check is centred on the same exponent.
    """
    mult, vec = np.linalg.eig(monodromy)
    mult = mult.astype(complex)
    with np.errstate(divide="ignore"):
        exps = np.log(mult) / (2 * np.pi)
    finite = np.isfinite(exps)
    exps[finite] = exps[finite] + 1j * branch_from_mean(
        system, vec.astype(complex)[:, finite], exps[finite])
    require_confirmed_stable(system, mult, exps)


def _floquet_covariance(system: Any, azimuth: Any, steps: int) -> xr.Dataset:
    """The covariance Dataset by the Floquet factorisation (``method="floquet"``)."""
    factors = floquet_factors(system)
    require_confirmed_stable(system, factors.multipliers, factors.exponents)
    t = 2 * np.pi * np.arange(steps) / steps if azimuth is None else _azimuths(azimuth)
    result = floquet_covariance(system, t, outputs=False)  # C P C^T from P below
    _, _, c_t, _ = system.matrices(t)
    attrs = {
        "covariance_method": "floquet",
        "harmonics": result.harmonics,
        "floquet_samples": result.samples,
        "eigenvector_condition": factors.condition,
    }
    return _dataset(
        system, t, result.state, c_t, result.mean_state, result.mean_output_variance,
        steps, attrs,
    )


def _spectral_covariance(system: Any, azimuth: Any, steps: int) -> xr.Dataset:
    """The covariance Dataset from the harmonics of P (``method="spectral"``)."""
    p_k, info = covariance_harmonics(system)
    H = p_k.shape[0] // 2
    t = 2 * np.pi * np.arange(steps) / steps if azimuth is None else _azimuths(azimuth)
    p_t = evaluate_harmonics(p_k, t)
    _, _, c_t, _ = system.matrices(t)
    # time average of C P C^T: exact on a uniform grid finer than its highest harmonic
    fine = 2 * (H + 2 * system.harmonics) + 1
    grid = 2 * np.pi * np.arange(fine) / fine
    _, _, c_grid, _ = system.matrices(grid)
    mean_output = np.einsum("tpi,tij,tpj->p", c_grid, evaluate_harmonics(p_k, grid), c_grid)
    attrs = {
        "covariance_method": "spectral",
        "harmonics": H,
        "gmres_iterations": info["iterations"],
        "outermost_harmonic": info["tail"],
    }
    return _dataset(system, t, p_t, c_t, p_k[H].real, mean_output / fine, steps, attrs)


def _azimuths(azimuth: Any) -> np.ndarray:
    t = np.asarray(azimuth, dtype=float).reshape(-1)
    if t.size == 0 or not np.all(np.isfinite(t)):
        raise InputError(f"azimuth: expected finite azimuths [rad]; got {azimuth!r}")
    return t


def _dataset(
    system: Any,
    t: np.ndarray,
    p_t: np.ndarray,
    c_t: np.ndarray,
    mean_state: np.ndarray,
    mean_output: np.ndarray,
    steps: int,
    attrs: dict[str, Any],
) -> xr.Dataset:
    p_t = 0.5 * (p_t + np.swapaxes(p_t, -1, -2))
    out_cov = c_t @ p_t @ np.swapaxes(c_t, -1, -2)
    states = list(system.state_names)
    outputs = list(system.output_names)
    coords = {
        "azimuth": ("azimuth", t, {"units": "rad"}),
        "state": states,
        "state2": states,
        "output": outputs,
        "output2": outputs,
    }
    return xr.Dataset(
        {
            "state_covariance": (
                ("azimuth", "state", "state2"),
                p_t,
                {"long_name": "state covariance P(azimuth)"},
            ),
            "output_covariance": (
                ("azimuth", "output", "output2"),
                out_cov,
                {"long_name": "output covariance C P C^T"},
            ),
            "output_variance": (
                ("azimuth", "output"),
                np.diagonal(out_cov, axis1=1, axis2=2),
                {"long_name": "output variance at azimuth"},
            ),
            "mean_state_covariance": (
                ("state", "state2"),
                mean_state,
                {"long_name": "state covariance averaged over the revolution"},
            ),
            "mean_output_variance": (
                ("output",),
                mean_output,
                {"long_name": "output variance averaged over the revolution"},
            ),
        },
        coords=coords,
        attrs={
            "method": "periodic-lyapunov",
            "noise": "unit white",
            "steps": steps,
            **attrs,
            "frequency_unit": "per rev",
        },
    )
