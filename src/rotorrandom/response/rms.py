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

from rotorrandom.errors import InputError, UnstableSystemError
from rotorrandom.response.core import (
    _check_levels,
    _check_model,
    _output_matrices,
    add_statistics,
    crossing_rate_unit,
    empty_result,
)
from rotorrandom.response.modal import RealModes
from rotorrandom.threads import one_blas_thread

__all__ = ["augmented_system", "bending_rms"]


def augmented_system(
    model: Any, loads: Any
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

    Returns
    -------
    A : ndarray, (2m + r n_f, 2m + r n_f)
    B : ndarray, (2m + r n_f, r)
    deflection_map, velocity_map : ndarray, (m, m)
        ``y = deflection_map @ z[:m]`` (``Phi Lambda^-1``) and
        ``y' = velocity_map @ z[m:2m]`` (``Phi``).
    """
    m = _check_model(model)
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
    modes = RealModes(model)
    lam = modes.natural_frequencies
    if np.any(lam <= 0):
        raise InputError("model.stiffness: has a zero natural frequency (rigid mode); no RMS")
    phi_g = modes.shapes.T @ G
    eye_r = np.eye(r)
    n = 2 * m + r * n_f
    A = np.zeros((n, n))
    B = np.zeros((n, r))
    A[: 2 * m, : 2 * m] = modes.balanced_state_matrix()
    A[m : 2 * m, 2 * m :] = phi_g @ np.kron(eye_r, c)
    A[2 * m :, 2 * m :] = np.kron(eye_r, a)
    B[m : 2 * m] = phi_g @ np.kron(eye_r, d)
    B[2 * m :] = np.kron(eye_r, b)
    return A, B, modes.shapes / lam, modes.shapes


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
    m = _check_model(model)
    A, B, to_y, to_v = augmented_system(model, loads)
    eig = np.linalg.eigvals(A)
    if np.max(eig.real) >= 0:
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
    levels_arr = _check_levels(levels)
    unit = getattr(loads, "frequency_unit", "rad/s")
    rate_unit = crossing_rate_unit(unit)
    outputs = _output_matrices(model)
    ds = empty_result(model, m, outputs, levels_arr)
    for key, T in {"deflection": np.eye(m), **outputs}.items():
        by, bv = T @ to_y, T @ to_v
        cov = by @ P[:m, :m] @ by.T
        cov2 = np.full_like(cov, np.inf) if feedthrough else bv @ P[m : 2 * m, m : 2 * m] @ bv.T
        units = {"deflection": "m", "moment": "N m"}.get(key, "Pa")
        dims = ("station", "station2") if key == "deflection" else ("joint", "joint2")
        add_statistics(ds, key, dims, cov, cov2, units, levels_arr, rate_unit)
    ds.attrs.update(
        method="periodic-lyapunov",  # options.SolutionRoute: the constant-system case
        frequency_unit=unit,
        states=int(A.shape[0]),
        source="scipy.linalg.solve_continuous_lyapunov on blade + gust filter",
    )
    return ds
