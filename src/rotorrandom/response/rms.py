"""Exact RMS deflections, moments and stresses without a frequency sweep (Lyapunov).

For a rational gust spectrum ``S_w = |H(i omega)|^2 / (2 pi)`` (shaping filter
``(a, b, c, d)`` driven by unit white noise, ``docs/contracts.md``) and a
frequency-independent spanwise coherence ``coh = L L^T`` the element forces are
``f = diag(g) L xi`` with ``r`` independent copies ``xi_i`` of the filter output. The
blade ``m y'' + c y' + k y = f`` in first-order form, ``x = [y, y']``,

    A_b = [[0, I], [-m^-1 k, -m^-1 c]],  B_b = [[0], [m^-1]],

in series with the filters (``A_f = I_r (x) a``, ``B_f = I_r (x) b``,
``C_f = I_r (x) c``, ``D_f = I_r (x) d``) gives

    A = [[A_b, B_b G C_f], [0, A_f]],  B = [[B_b G D_f], [B_f]],  G = diag(g) L,

and the stationary covariance ``P`` solves ``A P + P A^T + B B^T = 0``
(``scipy.linalg.solve_continuous_lyapunov``). Its deflection block is
``R^y(0) = integral S^y d omega`` of eq. 4.2.8 exactly; moments and stresses follow
by ``[S] R^y [S]^T`` (eq. 4.4.20) and the velocity block gives the zero-crossing
rates (Rice, eq. 2.1.17) when the filter has no feedthrough.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg
import xarray as xr

import rotorrandom.response.statistics as statistics
from rotorrandom.errors import InputError, UnstableSystemError
from rotorrandom.response.modal import RealModes
from rotorrandom.threads import one_blas_thread

__all__ = ["augmented_system", "bending_rms", "output_covariances"]


def augmented_system(
    model: Any, loads: Any, modes: RealModes | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State matrix ``A``, noise input ``B`` and deflection map of blade plus gust filters.

    The blade part is written in scaled modal coordinates ``z = [Lambda eta, eta']``
    (``y = Phi eta``, ``Phi^T m Phi = I``), where
    ``A_b = [[0, Lambda], [-Lambda, -Phi^T c Phi]]`` and the force enters through
    ``Phi^T``: the same system as ``[[0, I], [-m^-1 k, -m^-1 c]]`` by a similarity
    transform, but balanced, so that the small high-mode parts of the covariance
    that bending moments depend on are not lost to round-off.

    Parameters
    ----------
    model : ElementModel
    loads : GustLoads
        Must provide ``input_factor() -> (G, ShapingFilter)`` (raises
        :class:`~rotorrandom.errors.InputError` otherwise).
    modes : RealModes, optional
        The real modes the blade part is written in (default: all modes of ``model``,
        exact); ``N`` truncated modes give ``2N`` blade states, and a
        :class:`~rotorrandom.response.modal.RealModesUncoupled` its diagonal modal
        damping (:meth:`RealModes.balanced_state_matrix`).

    Returns
    -------
    A : ndarray, (2N + r n_f, 2N + r n_f)
    B : ndarray, (2N + r n_f, r)
    deflection_map, velocity_map : ndarray, (m, N)
        ``y = deflection_map @ z[:N]`` (``Phi Lambda^-1``) and
        ``y' = velocity_map @ z[N:2N]`` (``Phi``).
    """
    m = statistics.check_model(model)
    factor = getattr(loads, "input_factor", None)
    if factor is None:
        raise InputError(
            f"loads = {loads!r}: has no rational input factor (input_factor); "
            "use rotorrandom.bending_response"
        )
    G, filt = factor()
    G = np.asarray(G, dtype=float)
    if G.shape[0] != m:
        raise InputError(f"loads.input_factor gave G with {G.shape[0]} rows; model has m = {m}")
    r = G.shape[1]
    a, b, c, d = (
        np.atleast_2d(np.asarray(x, dtype=float)) for x in (filt.a, filt.b, filt.c, filt.d)
    )
    n_f = a.shape[0]
    modes = RealModes(model) if modes is None else modes
    lam = modes.natural_frequencies
    if np.any(lam <= 0):
        raise InputError("model.stiffness: has a zero natural frequency (rigid mode); no RMS")
    N = lam.size
    phi_g = modes.shapes.T @ G
    eye_r = np.eye(r)
    n = 2 * N + r * n_f
    A = np.zeros((n, n))
    B = np.zeros((n, r))
    A[: 2 * N, : 2 * N] = modes.balanced_state_matrix()
    A[N : 2 * N, 2 * N :] = phi_g @ np.kron(eye_r, c)
    A[2 * N :, 2 * N :] = np.kron(eye_r, a)
    B[N : 2 * N] = phi_g @ np.kron(eye_r, d)
    B[2 * N :] = np.kron(eye_r, b)
    return A, B, modes.shapes / lam, modes.shapes


def output_covariances(
    model: Any,
    loads: Any,
    outputs: list[np.ndarray],
    modes: RealModes | None = None,
    blade_checked: bool = False,
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray, int]:
    """Exact ``R(0)`` and rate covariances of the outputs ``o = T y`` by one Lyapunov solve.

    The stationary covariance ``P`` of :func:`augmented_system` solves
    ``A P + P A^T + B B^T = 0``; for each ``T``, ``R^o(0) = T Phi Lambda^-1 P_11
    Lambda^-1 Phi^T T^T`` (eq. 4.2.8, 4.4.20) and ``integral omega^2 S^o d omega =
    T Phi P_22 Phi^T T^T`` (infinite when the gust filter has feedthrough: a white
    force part).

    Parameters
    ----------
    model : ElementModel
    loads : GustLoads
        With ``input_factor()``.
    outputs : list of ndarray
        Output matrices ``T`` (the identity gives the deflections).
    modes : RealModes, optional
        See :func:`augmented_system`.
    blade_checked : bool
        The blade block's stability is known (:func:`rotorrandom.response.core.check_stable`
        of the same modes): only the gust filters' eigenvalues are checked.

    Returns
    -------
    cov, cov_rate : list of ndarray
        Over ``outputs``.
    modal : ndarray, (N, N)
        ``E[eta eta^T] = Lambda^-1 P_11 Lambda^-1``, the modal deflection covariance.
    states : int
        States of the Lyapunov equation.
    """
    modes = RealModes(model) if modes is None else modes
    A, B, to_y, to_v = augmented_system(model, loads, modes)
    N = to_y.shape[1]
    # A is block upper triangular (blade, filters): its eigenvalues are the blocks'
    blocks = [A[2 * N :, 2 * N :]] if blade_checked else [A[: 2 * N, : 2 * N], A[2 * N :, 2 * N :]]
    eig = np.concatenate([np.linalg.eigvals(b) for b in blocks if b.size] or [np.zeros(0)])
    if eig.size and np.max(eig.real) >= 0:
        worst = eig[np.argmax(eig.real)]
        raise UnstableSystemError(
            f"blade with gust filter is not stable: eigenvalue {worst:.6g} has real part >= 0",
            multiplier=complex(np.exp(2 * np.pi * worst)),
        )
    P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    P = 0.5 * (P + P.T)
    _, filt = loads.input_factor()
    # with feedthrough the force has a white part and the velocities infinite variance
    feedthrough = bool(np.any(np.asarray(filt.d) != 0))
    cov, cov_rate = [], []
    for T in outputs:
        by, bv = T @ to_y, T @ to_v
        cov.append(by @ P[:N, :N] @ by.T)
        cov_rate.append(
            np.full_like(cov[-1], np.inf) if feedthrough else bv @ P[N : 2 * N, N : 2 * N] @ bv.T
        )
    lam = modes.natural_frequencies
    modal = P[:N, :N] / np.outer(lam, lam)
    return cov, cov_rate, 0.5 * (modal + modal.T), int(A.shape[0])


@one_blas_thread()
def bending_rms(model: Any, loads: Any, levels: tuple[float, ...] = (1.0, 2.0, 3.0)) -> xr.Dataset:
    """Exact RMS flap-bending response by one Lyapunov equation (no frequency sweep).

    Parameters
    ----------
    model : ElementModel
    loads : GustLoads
        With a rational gust spectrum and ``correlation="full"``, ``"exponential"`` or
        the frequency-independent ``"von-karman"``.
    levels : sequence of float
        Levels (in RMS units) for the level-crossing rates.

    Returns
    -------
    xarray.Dataset
        ``rms_deflection(station)``, ``deflection_covariance(station, station2)``,
        ``rms_moment(joint)`` (and ``rms_stress``), the zero-crossing rates, as
        :func:`rotorrandom.bending_response` gives them.

    Raises
    ------
    InputError
        When the loads have no finite shaping filter (frequency-dependent coherence,
        non-rational or tabulated spectra): then :func:`rotorrandom.bending_response`
        is the route.
    UnstableSystemError
        When the blade-plus-filter system is not asymptotically stable.
    """
    m = statistics.check_model(model)
    levels_arr = statistics.check_levels(levels)
    outputs = statistics.output_matrices(model)
    cov, cov_rate, _, states = output_covariances(model, loads, [np.eye(m), *outputs.values()])
    unit = getattr(loads, "frequency_unit", "rad/s")
    rate_unit = statistics.crossing_rate_unit(unit)
    ds = statistics.empty_result(model, m, outputs, levels_arr)
    for i, key in enumerate(["deflection", *outputs]):
        dims = ("station", "station2") if key == "deflection" else ("joint", "joint2")
        unit_of = statistics.OUTPUT_UNITS[key]
        statistics.add_statistics(
            ds, key, dims, cov[i], cov_rate[i], unit_of, levels_arr, rate_unit
        )
    ds.attrs.update(
        method="periodic-lyapunov",  # options.SolutionRoute: the constant-system case
        route="periodic-lyapunov",
        frequency_unit=unit,
        states=states,
        source="scipy.linalg.solve_continuous_lyapunov on blade + gust filter",
    )
    return ds
