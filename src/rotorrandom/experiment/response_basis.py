"""The model's response to a hat-function basis of the input spectrum (Section 5.2).

Every model method of the package maps the input spectrum *linearly* to the
time-averaged output PSD (eqs. 3.2.3, 3.3.13 and the exact harmonic-transfer
sum are all linear in ``S_alpha``). So the unknown input spectrum is sampled on
hat (piecewise-linear) basis functions ``phi_k`` — each one a
:class:`rotorrandom.spectra.Tabulated` spectrum — ``S_alpha = sum_k x_k phi_k``
with ``x_k >= 0``, and the response of each basis function is computed once by
the chosen model method: the columns of the matrix ``M`` (:func:`response_matrix`)
that :mod:`rotorrandom.experiment.identification` inverts and
:mod:`rotorrandom.experiment.prediction` applies. Optionally ``M`` is smoothed by
the spectral window of the Welch estimates it is compared with
(:func:`welch_kernel`; Bendat & Piersol, *Random Data*, 4th ed., Sec. 11.5.2).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import xarray as xr
from scipy.signal import get_window

from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.flapping import FlappingEquation, TeeterRotor, flapping_psd
from rotorrandom.options import IdentificationMethod, TeeterMethod, check_option, choices
from rotorrandom.periodic import PeriodicSystem, harmonic_transfer, require_stable
from rotorrandom.spectra import Tabulated

__all__ = [
    "hat_basis",
    "model_io",
    "response_matrix",
    "welch_kernel",
]

def model_io(model: Any) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """Input names, output names and allowed methods of a model.

    Parameters
    ----------
    model : FlappingEquation, TeeterRotor or PeriodicSystem
        The linear rotor model (Section 3 flapping equation, the teeter rotor of
        the Section 5.2 rig, or any periodic system).

    Returns
    -------
    inputs, outputs, methods : tuple of str
    """
    if isinstance(model, FlappingEquation):
        return ("alpha",), ("flapping",), ("harmonic", "constant", "report")
    if isinstance(model, TeeterRotor):
        return (
            ("alpha_antisymmetric", "alpha_symmetric"),
            ("teeter", "root_moment"),
            choices(TeeterMethod),
        )
    if isinstance(model, PeriodicSystem):
        return tuple(model.input_names), tuple(model.output_names), ("harmonic",)
    raise InputError(
        f"model: a FlappingEquation, TeeterRotor or PeriodicSystem is allowed, "
        f"got {type(model).__name__}"
    )


def _check_method(model: Any, method: str) -> None:
    check_option("method", method, IdentificationMethod)
    _, _, allowed = model_io(model)
    if method not in allowed:
        raise InputError(
            f"method = {method!r}: allowed values for a {type(model).__name__} are "
            f"{', '.join(map(repr, allowed))}"
        )


def _check_nodes(nodes: Any) -> np.ndarray:
    w = np.asarray(nodes, dtype=float).reshape(-1)
    if w.size < 3 or w[0] != 0 or np.any(np.diff(w) <= 0) or not np.all(np.isfinite(w)):
        raise InputError(
            f"nodes: must be >= 3 strictly increasing finite frequencies starting at 0 [per rev]; "
            f"got {w[:5]}{'...' if w.size > 5 else ''}"
        )
    return w


def hat_basis(nodes: Any, k: int):
    """Hat function k on ``nodes`` as a :class:`rotorrandom.spectra.Tabulated` spectrum.

    Parameters
    ----------
    nodes : array_like
        Node frequencies [per rev], starting at 0.
    k : int
        Index of the node where the hat is 1.

    Returns
    -------
    rotorrandom.spectra.Tabulated
        Two-sided, even, zero beyond the last node.
    """
    w = _check_nodes(nodes)
    values = np.zeros(w.size)
    values[k] = 1.0
    return Tabulated(w, values, tail="zero")


def _hat_values(nodes: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """All hat functions at |omega|: (omega..., n_nodes), zero beyond the last node.

    Linear interpolation weights: ``1 - t`` on the node below |omega| and ``t`` on
    the node above, found by one ``searchsorted`` (what ``np.interp`` of each row of
    the identity would give, without a loop over the nodes).
    """
    w = np.abs(np.asarray(omega, dtype=float))
    below = np.clip(np.searchsorted(nodes, w, side="right") - 1, 0, nodes.size - 2)
    t = (w - nodes[below]) / (nodes[below + 1] - nodes[below])
    inside = w <= nodes[-1]
    out = np.zeros((*w.shape, nodes.size))
    np.put_along_axis(out, below[..., None], np.where(inside, 1.0 - t, 0.0)[..., None], axis=-1)
    np.put_along_axis(out, below[..., None] + 1, np.where(inside, t, 0.0)[..., None], axis=-1)
    return out


def _harmonic_matrix(system, omega: np.ndarray, nodes: np.ndarray, harmonics: int) -> np.ndarray:
    """M[p, i, j, k] = sum_n |G_n(w_i - n)_pj|^2 phi_k(w_i - n) (exact, uncorrelated inputs)."""
    n_range = np.arange(-harmonics, harmonics + 1)
    nu = (omega[:, None] - n_range[None, :]).reshape(-1)
    g = harmonic_transfer(system, nu, harmonics)  # (n_w * (2N+1), 2N+1, p, m)
    g = g.reshape(omega.size, n_range.size, n_range.size, system.n_outputs, system.n_inputs)
    diag = np.abs(g[:, np.arange(n_range.size), np.arange(n_range.size)]) ** 2  # (w, n, p, m)
    phi = _hat_values(nodes, omega[:, None] - n_range[None, :])  # (w, n, k)
    return np.einsum("wnpm,wnk->pwmk", diag, phi)


def welch_kernel(offsets: Any, segment_length: int, sample_rate: float, window: str = "hann"):
    """Spectral window of a Welch estimate: ``E[S_hat(w)] = int K(w - v) S(v) dv``.

    ``K(d) = |sum_n w_n exp(-i d n / fs)|^2 / (2 pi fs sum_n w_n^2)``, which integrates
    to 1 over one period ``2 pi fs`` (Bendat & Piersol, *Random Data*, Sec. 11.5.2;
    Welch 1967).

    Parameters
    ----------
    offsets : array_like
        Frequency offsets ``d`` [rad per unit time].
    segment_length : int
        Welch segment length (samples).
    sample_rate : float
        Samples per unit time.
    window : str
        A :func:`scipy.signal.get_window` name.

    Returns
    -------
    numpy.ndarray
    """
    w = get_window(window, int(segment_length))
    d = np.asarray(offsets, dtype=float)
    phase = np.exp(-1j * np.multiply.outer(d, np.arange(w.size)) / float(sample_rate))
    return np.abs(phase @ w) ** 2 / (2 * np.pi * float(sample_rate) * float(np.sum(w**2)))


def response_matrix(
    model: Any,
    omega: Any,
    nodes: Any,
    method: IdentificationMethod = "harmonic",
    *,
    harmonics: int | None = None,
    rtol: float = 1e-6,
    spectral_window: Mapping[str, Any] | None = None,
) -> xr.DataArray:
    """Output PSDs of every hat basis function of the input spectrum.

    Parameters
    ----------
    model : FlappingEquation, TeeterRotor or PeriodicSystem
        The linear rotor model (Section 3 flapping equation, the teeter rotor of
        the Section 5.2 rig, or any periodic system).
    omega : array_like
        Output frequencies [per rev].
    nodes : array_like
        Hat-function nodes [per rev], from 0.
    method : {"harmonic", "constant", "report", "averaged"}
        ``"harmonic"``: exact time-averaged PSD, ``sum_n |G_n|^2 S(w - n)`` with the
        harmonic transfer functions (Wereley 1991), evaluated for all basis
        functions at once. ``"constant"`` (eq. 3.2.3) and ``"report"`` (eq.
        3.3.13 / B-3) for a FlappingEquation call
        :func:`rotorrandom.flapping.flapping_psd` once per basis function;
        ``"constant"`` and ``"averaged"`` for a TeeterRotor are the harmonic sum
        of the approximate system (:meth:`TeeterRotor.to_periodic_system`).
    harmonics : int, optional
        Truncation N of the harmonic sum; if None, N = max(4, 4K) and doubled
        until the matrix changes by less than ``rtol`` (max norm, relative).
    rtol : float
        Truncation tolerance.
    spectral_window : mapping, optional
        ``{"segment_length": L, "sample_rate": fs, "window": "hann"}`` of the Welch
        estimates the matrix will be compared with: the model spectra are then
        smoothed by the estimate's spectral window (:func:`welch_kernel`, trapezoid
        rule over +-6 resolutions, 4 points per resolution), so that the
        comparison carries the same resolution bias as the measurement. Without
        it the matrix is the model PSD itself.

    Returns
    -------
    xarray.DataArray
        Dims ``(output, omega, input, node)``.
    """
    _check_method(model, method)
    inputs, outputs, _ = model_io(model)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or not np.all(np.isfinite(w)):
        raise InputError("omega: must be a 1-D array of finite frequencies [per rev]")
    nodes = _check_nodes(nodes)
    w_out = w
    if spectral_window is not None:
        fs = float(spectral_window["sample_rate"])
        nseg = int(spectral_window["segment_length"])
        res = 2 * np.pi * fs / nseg
        offsets = np.linspace(-6 * res, 6 * res, 49)
        kernel = welch_kernel(offsets, nseg, fs, spectral_window.get("window", "hann"))
        quad = kernel * np.gradient(offsets)
        quad /= quad.sum()  # the +-6 resolution truncation loses ~2e-6 of the weight (Hann)
        # the model is evaluated once per distinct frequency (Welch bins share most)
        points = np.round((w_out[:, None] + offsets[None, :]) / (res / 4)).astype(np.int64)
        unique, inverse = np.unique(points.reshape(-1), return_inverse=True)
        w = unique * (res / 4)
    if isinstance(model, FlappingEquation) and method != "harmonic":
        cols = [
            np.asarray(flapping_psd(model, hat_basis(nodes, k), w, method=method).values)
            for k in range(nodes.size)
        ]
        matrix = np.stack(cols, axis=-1)[None, :, None, :]
    else:
        if isinstance(model, TeeterRotor):
            system = model.to_periodic_system(method)
            model.require_stable(method)  # cached Floquet check
        else:
            system = model.to_periodic_system() if isinstance(model, FlappingEquation) else model
            require_stable(system)
        if harmonics is not None:
            matrix = _harmonic_matrix(system, w, nodes, int(harmonics))
        else:
            n = max(4, 4 * system.harmonics)
            matrix = _harmonic_matrix(system, w, nodes, n)
            while True:
                if 2 * n > 64:
                    raise ConvergenceError(
                        f"response_matrix: harmonic truncation did not converge to rtol={rtol} "
                        "by N = 64"
                    )
                finer = _harmonic_matrix(system, w, nodes, 2 * n)
                change = np.max(np.abs(finer - matrix)) / max(np.max(np.abs(finer)), 1e-300)
                matrix, n = finer, 2 * n
                if change < rtol:
                    break
    if spectral_window is not None:
        shape = matrix.shape
        matrix = matrix[:, inverse].reshape(shape[0], w_out.size, quad.size, *shape[2:])
        matrix = np.einsum("pwq...,q->pw...", matrix, quad)
        w = w_out
    return xr.DataArray(
        matrix,
        dims=("output", "omega", "input", "node"),
        coords={"output": list(outputs), "omega": w, "input": list(inputs), "node": nodes},
        name="response_matrix",
        attrs={"method": method, "sides": "two", "frequency_unit": "per rev"},
    )
