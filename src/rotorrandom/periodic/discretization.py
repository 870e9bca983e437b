"""Exact discretisation of a periodic system driven by unit white noise.

Over a step ``[t_k, t_{k+1}]`` the solution of ``x' = A(t) x + B(t) w`` (w unit
white noise) is ``x_{k+1} = Phi_k x_k + e_k`` with ``e_k ~ N(0, Q_k)``
independent between steps and

    Q_k = int_{t_k}^{t_{k+1}} Phi(t_{k+1}, s) B(s) B(s)^T Phi(t_{k+1}, s)^T ds,

so sampling ``x_{k+1} = Phi_k x_k + L_k z_k``, ``L_k L_k^T = Q_k``, z standard
normal, reproduces the continuous process at the step times exactly in
distribution (Van Loan 1978 for the constant case). The maps repeat every
revolution and are computed once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rotorrandom.options import DiscretizationMethod, check_option
from rotorrandom.periodic.floquet_factor import FloquetFactorisationError, floquet_step_maps
from rotorrandom.periodic.lyapunov import step_maps
from rotorrandom.periodic.system import as_periodic_system
from rotorrandom.quantities import check_integer
from rotorrandom.threads import one_blas_thread

__all__ = ["DiscretePeriodic", "discretize", "psd_square_root"]


def psd_square_root(covariance: np.ndarray) -> np.ndarray:
    """The symmetric square root ``L = Q^(1/2)`` (``L L^T = Q``) of PSD Q, batched.

    ``Q = V diag(lam) V^T`` (``numpy.linalg.eigh``, negative rounding-level
    eigenvalues clipped to 0) gives ``L = V diag(sqrt(lam)) V^T``, which works for
    the rank-deficient Q of a system whose noise enters only some states. The
    symmetric root is a matrix function of Q, so it is unique and continuous
    (``|A^(1/2) - B^(1/2)| <= |A - B|^(1/2)``): records drawn with one seed move by
    about the square root of a change in Q, never more. A triangular
    (Cholesky-like) factor of a nearly singular Q is not: its columns are set by
    the rounding-level Schur complements of the first, barely excited states, so a
    1e-14 change of Q (another BLAS, a thread count, a sub-step rule) redrew the
    whole record of the 20-element blade (issue 27, the simulate step maps).

    Parameters
    ----------
    covariance : ndarray (..., n, n)
        Symmetric positive semi-definite matrices.

    Returns
    -------
    ndarray (..., n, n)
        Symmetric L with ``L L^T = Q`` to rounding.
    """
    lam, vec = np.linalg.eigh(covariance)
    root = vec * np.sqrt(np.clip(lam, 0.0, None))[..., None, :]
    out = root @ np.swapaxes(vec, -1, -2)
    return 0.5 * (out + np.swapaxes(out, -1, -2))


@dataclass(frozen=True, eq=False)
class DiscretePeriodic:
    """Exact one-revolution-periodic discretisation of a system under unit white noise.

    ``x[k+1] = transition[k % steps] @ x[k] + noise_cholesky[k % steps] @ z[k]``,
    ``z[k] ~ N(0, I)``; ``y[k] = output[k % steps] @ x[k]``. Built by
    :func:`discretize`; the fields below are also its constructor parameters.

    Parameters
    ----------
    steps_per_rev : int
        Uniform steps per revolution.
    azimuth : ndarray (steps,)
        Start azimuth of each step [rad].
    transition : ndarray (steps, n, n)
        ``Phi(t_{k+1}, t_k)``.
    noise_covariance : ndarray (steps, n, n)
        ``Q_k``.
    noise_cholesky : ndarray (steps, n, n)
        Square roots of ``Q_k`` (:func:`psd_square_root`: symmetric, unique and
        continuous in Q_k, also for singular Q_k; the name is kept from the
        triangular factor it replaced).
    output : ndarray (steps, p, n)
        C at each step's start azimuth.
    substeps : int
        Magnus sub-steps per step used to compute the maps (0 by the Floquet route).
    state_names, output_names : tuple of str
        Labels of the system's states and outputs.
    method : str
        The route of the maps: ``"magnus"`` or ``"floquet"``.
    """

    steps_per_rev: int
    azimuth: np.ndarray
    transition: np.ndarray
    noise_covariance: np.ndarray
    noise_cholesky: np.ndarray
    output: np.ndarray
    substeps: int
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]
    method: str = "magnus"

    @property
    def n_states(self) -> int:
        """Number of states."""
        return self.transition.shape[-1]

    @property
    def n_outputs(self) -> int:
        """Number of outputs."""
        return self.output.shape[1]

    @property
    def time_step(self) -> float:
        """Azimuth step 2 pi / steps_per_rev [rad]."""
        return 2 * np.pi / self.steps_per_rev


@one_blas_thread()
def discretize(
    system: Any, steps_per_rev: int, method: DiscretizationMethod = "magnus"
) -> DiscretePeriodic:
    """Exact discretisation for Monte Carlo simulation (contracts: ``DiscretePeriodic``).

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        Driven by unit white noise (after ``series``). A feed-through D is ignored
        (white noise has no sampled value); the outputs are ``C x``.
    steps_per_rev : int
        Uniform azimuth steps per revolution.
    method : {"magnus", "floquet", "auto"}
        ``"magnus"`` (default, the reference): the step maps by Magnus / Van Loan
        sub-steps; ``"floquet"``: in closed form from the Floquet factorisation
        (:func:`~rotorrandom.periodic.floquet_factor.floquet_step_maps`, no sub-steps:
        the 20-element blade's 512 steps in 0.2 s against 8 s, agreeing to 1e-10);
        ``"auto"``: the Floquet route where the factorisation is formed, else Magnus.
        The route taken is the result's ``method``.

    Returns
    -------
    DiscretePeriodic
        Per-step transitions, noise covariances and their square roots.

    Notes
    -----
    The maps are computed by the fourth-order Magnus / Van Loan scheme on
    sub-steps (:mod:`~rotorrandom.periodic.propagation`); for a constant system they equal
    ``expm(A h)`` and Van Loan's integral exactly. The tests check that the product
    of the transitions equals the monodromy and that the Q_k recursion reproduces
    the periodic Lyapunov covariance of an independent ``solve_ivp`` integration.
    Stability is not required.
    """
    system = as_periodic_system(system)
    steps = check_integer("steps_per_rev", steps_per_rev, minimum=1)
    check_option("method", method, DiscretizationMethod)
    route = "magnus"
    if method != "magnus":
        try:
            phi, q = floquet_step_maps(system, steps)
            per, route = 0, "floquet"
        except FloquetFactorisationError:
            if method == "floquet":
                raise
    if route == "magnus":
        phi, q, per, _ = step_maps(system, steps)
    azimuth = 2 * np.pi * np.arange(steps) / steps
    _, _, c, _ = system.matrices(azimuth)
    return DiscretePeriodic(
        steps_per_rev=steps,
        azimuth=azimuth,
        transition=phi,
        noise_covariance=q,
        noise_cholesky=psd_square_root(q),
        output=c,
        substeps=per,
        state_names=tuple(system.state_names),
        output_names=tuple(system.output_names),
        method=route,
    )
