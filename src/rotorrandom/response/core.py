"""``bending_response``: one call, interchangeable methods, one result shape.

The mean squares come from the quadrature grid of :mod:`rotorrandom.response.grid`,
processed in chunks of frequencies and accumulated (only ``m x m`` accumulators are
held), whatever output frequencies ``omega`` are asked for the spectra.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError, UnstableSystemError
from rotorrandom.loads import check_cross_spectral_matrix
from rotorrandom.options import BendingMethod, check_option
from rotorrandom.quantities import Quantity
from rotorrandom.response.admittance import Admittance
from rotorrandom.response.grid import GRID_RTOL, frequency_grid
from rotorrandom.response.modal import ComplexModes, RealModes, RealModesUncoupled
from rotorrandom.threads import one_blas_thread
from rotorrandom.units import DIMENSIONLESS, frequency_attrs, power, radius_attrs, rate
from rotorrandom.units import spectrum_attrs as _spectrum_attrs

__all__ = ["METHODS", "OMEGA_MAX_PER_REV", "bending_response", "default_grid"]

#: The solver class of each word of :data:`rotorrandom.options.BendingMethod`, by its
#: ``name`` (``tests/test_studies_bending.py`` checks that the two hold the same words).
METHODS: dict[str, type] = {
    solver.name: solver for solver in (Admittance, RealModes, RealModesUncoupled, ComplexModes)
}
#: Upper end of the output frequencies of a spectrum figure, in multiples of Omega.
OMEGA_MAX_PER_REV = Quantity(
    "omega_max_per_rev",
    minimum=0.0,
    minimum_open=True,
    description="upper end of the PSD frequency axis, omega / Omega [per rev]",
)
#: complex entries per chunk of frequencies: 2.5 MB per (n, m, m) complex array, which
#: stays in cache (measured 2x faster than 32 MB chunks at m = 100)
CHUNK_ENTRIES = 160_000


def make_solver(model: Any, method: str, modes: int | None = None) -> Any:
    """The solver object of ``method`` for ``model`` (validates the option in one place)."""
    check_option("method", method, BendingMethod)
    if method == "admittance" and modes is not None:
        raise InputError(
            f"modes = {modes!r}: mode truncation applies to the modal methods, not 'admittance'"
        )
    return METHODS[method](model, modes)


def _check_model(model: Any) -> int:
    try:
        m = np.asarray(model.mass).shape[0]
    except AttributeError as exc:
        raise InputError(
            f"model = {model!r}: needs the ElementModel attributes mass, damping, stiffness"
        ) from exc
    for name in ("mass", "damping", "stiffness"):
        shape = np.shape(getattr(model, name))
        if shape != (m, m):
            raise InputError(f"model.{name} has shape {shape}; expected ({m}, {m})")
    return m


def check_stable(model: Any) -> None:
    """Raise UnstableSystemError unless every mode of ``m y'' + c y' + k y = 0`` decays.

    Eigenvalues of the balanced state matrix ``[[0, Lambda], [-Lambda, -Phi^T c Phi]]``
    (see :class:`~rotorrandom.response.modal.ComplexModes`); an undamped mode (no
    chord, so no aerodynamic damping) has no stationary random response.
    """
    real = RealModes(model)
    lam = real.natural_frequencies
    eig = np.linalg.eigvals(real.balanced_state_matrix())
    worst = eig[np.argmax(eig.real)]
    if worst.real >= -1e-12 * max(np.abs(eig).max(), 1.0) or np.any(lam <= 0):
        raise UnstableSystemError(
            f"the model is not asymptotically stable: eigenvalue {worst:.6g} (a mode without "
            "damping, e.g. a blade without chord, or a zero frequency); no stationary "
            "response exists",
            multiplier=complex(np.exp(2 * np.pi * worst)),
        )


def default_grid(model: Any, loads: Any, modes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Quadrature grid (nodes, two-sided weights) resolving every mode of ``model``.

    Panels are placed by the undamped modal frequencies and the modal damping ratios
    ``(Phi^T c Phi)_vv / (2 omega_v)`` (see :mod:`rotorrandom.response.grid`), and by
    the break frequencies of the loads.

    Parameters
    ----------
    model : ElementModel
        Needs ``mass``, ``damping``, ``stiffness`` (m, m).
    loads : GustLoads or TabulatedLoads
        Its ``characteristic_frequencies()`` (if it has one) become panel edges.
    modes : int, optional
        Place panels only for the first ``modes`` modes (a truncated modal method).

    Returns
    -------
    omega : ndarray, shape (n,)
        Ascending nodes ``>= 0``, in the model's frequency unit.
    weights : ndarray, shape (n,)
        ``sum(weights * Re S(omega))`` approximates ``integral_{-inf}^{inf} S d omega``
        (eq. 4.2.8; the negative frequencies are in the weights).
    """
    real = RealModes(model, modes)
    breaks = getattr(loads, "characteristic_frequencies", lambda: np.array([]))()
    return frequency_grid(real.natural_frequencies, real.damping_ratios, breaks)


def _output_matrices(model: Any) -> dict[str, np.ndarray]:
    out = {}
    moment = getattr(model, "moment_matrix", None)
    if moment is not None:
        out["moment"] = np.asarray(moment, dtype=float)
    stress = getattr(model, "stress_matrix", None)
    if stress is not None:
        out["stress"] = np.asarray(stress, dtype=float)
    return out


def empty_result(
    model: Any, m: int, outputs: dict[str, np.ndarray], levels: np.ndarray
) -> xr.Dataset:
    """The result Dataset's coordinates: ``station(2)`` (element midpoints), ``joint(2)``
    when the model has moment or stress matrices, and ``level``."""
    positions = np.asarray(getattr(model, "positions", np.arange(m)), dtype=float)
    radius = radius_attrs(getattr(model, "frequency_unit", "rad/s"))
    coords: dict[str, Any] = {"station": ("station", positions, radius),
                              "station2": ("station2", positions.copy(), radius)}
    if outputs:
        J = next(iter(outputs.values())).shape[0]
        joints = getattr(model, "joint_positions", None)
        jp = np.asarray(joints if joints is not None else np.arange(J), dtype=float)
        coords.update(joint=("joint", jp, radius), joint2=("joint2", jp.copy(), radius))
    coords["level"] = ("level", levels, {"units": DIMENSIONLESS, "long_name": "level / rms"})
    return xr.Dataset(coords=coords)


def _force_csd(loads: Any, omega: np.ndarray, m: int) -> np.ndarray:
    S = np.asarray(loads.cross_spectral_matrix(omega))
    if S.shape != (omega.size, m, m):
        raise InputError(
            f"loads.cross_spectral_matrix gave shape {S.shape}; expected ({omega.size}, {m}, {m})"
        )
    if not getattr(loads, "checked", False):
        check_cross_spectral_matrix(S, omega, name="loads.cross_spectral_matrix")
    return S


def _chunks(n: int, m: int) -> list[slice]:
    step = max(1, CHUNK_ENTRIES // max(m * m, 1))
    return [slice(i, min(i + step, n)) for i in range(0, n, step)]


def _factor(solver: Any, loads: Any, force_hook: Any, modal_hook: Any) -> np.ndarray | None:
    """The low-rank force factor ``G`` when the admittance can use it, else None."""
    if not isinstance(solver, Admittance) or force_hook is not None or modal_hook is not None:
        return None
    get = getattr(loads, "force_factor", None)
    factor = get() if get is not None else None
    if factor is None or factor.shape[1] >= factor.shape[0]:
        return None  # full rank: the general sandwich is cheaper
    return factor


def accumulate_covariance(
    solver: Any,
    loads: Any,
    omega: np.ndarray,
    weights: np.ndarray,
    outputs: list[np.ndarray],
    modal_hook: Callable[[np.ndarray], np.ndarray] | None = None,
    force_hook: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray | None]:
    """``R(0) = integral S d omega`` (eq. 4.2.8) and ``integral omega^2 S d omega``.

    For each output matrix ``T`` (``o = T y``; the identity gives the deflections),
    processed in chunks of frequencies. Returns ``(R0, R2, R_modal)``: lists over the
    outputs, and the modal deflection covariance ``integral S^eta d omega`` for the
    real-mode methods (``None`` otherwise).
    """
    m = outputs[0].shape[1]
    r0 = [np.zeros((T.shape[0],) * 2) for T in outputs]
    r2 = [np.zeros((T.shape[0],) * 2) for T in outputs]
    modal = None
    factor = _factor(solver, loads, force_hook, modal_hook)
    for sl in _chunks(omega.size, m):
        w, wt = omega[sl], weights[sl]
        if factor is not None:
            spectra = solver.output_csd_factored(factor, loads.gust_psd(w), w, outputs)
            for i, S in enumerate(spectra):
                r0[i] += np.einsum("n,nij->ij", wt, S.real)
                r2[i] += np.einsum("n,nij->ij", wt * w**2, S.real)
            continue
        S_f = _force_csd(loads, w, m)
        if force_hook is not None:
            S_f = force_hook(S_f)
        if isinstance(solver, RealModes):
            s_eta = solver.modal_deflection_csd(S_f, w)
            if modal_hook is not None:
                s_eta = modal_hook(s_eta)
            part = np.einsum("n,nij->ij", wt, s_eta.real)
            modal = part if modal is None else modal + part
            spectra = solver.outputs_from_modal(s_eta, outputs)
        elif modal_hook is not None:
            spectra = solver.output_csd(S_f, w, outputs, modal_hook)
        else:
            spectra = solver.output_csd(S_f, w, outputs)
        for i, S in enumerate(spectra):
            r0[i] += np.einsum("n,nij->ij", wt, S.real)
            r2[i] += np.einsum("n,nij->ij", wt * w**2, S.real)
    return [0.5 * (r + r.T) for r in r0], [0.5 * (r + r.T) for r in r2], modal


#: UDUNITS unit of each response output of the SI blade.
_OUTPUT_UNITS = {"deflection": "m", "moment": "N m", "stress": "Pa"}


def crossing_rate_unit(frequency_unit: str) -> str:
    """Unit of the Rice crossing rates: per second for rad/s, else per radian of azimuth.

    With time in azimuth (Omega = 1) the rates are crossings per radian, as
    :mod:`rotorrandom.spectra` and :mod:`rotorrandom.simulation` give them (times
    ``2 pi`` for crossings per revolution).
    """
    return rate(frequency_unit)


def _check_levels(levels: Any) -> np.ndarray:
    """Crossing levels as a 1-D float array (InputError naming the value otherwise)."""
    try:
        out = np.atleast_1d(np.asarray(levels, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InputError(f"levels = {levels!r}: must be numbers (in units of the RMS)") from exc
    if out.ndim != 1 or not np.all(np.isfinite(out)):
        raise InputError(f"levels = {levels!r}: must be a 1-D sequence of finite numbers")
    return out


def _rice(ms: np.ndarray, ms_rate: np.ndarray, levels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Zero and level up-crossing rates of a Gaussian process (Rice, eqs. 2.1.16-2.1.17).

    ``nu_0 = (1/2 pi) sqrt(m2/m0)`` per unit time with the two-sided moments
    ``m_k = integral |omega|^k S d omega``, and ``nu_a = nu_0 exp(-a^2/2)`` with the
    level ``a`` in units of the RMS value.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        nu0 = np.where(ms > 0, np.sqrt(ms_rate / ms) / (2 * np.pi), 0.0)
    return nu0, nu0[None, :] * np.exp(-0.5 * levels[:, None] ** 2)


def add_statistics(
    ds: xr.Dataset,
    name: str,
    dims: tuple[str, str],
    cov: np.ndarray,
    cov2: np.ndarray,
    units: str,
    levels: np.ndarray,
    rate_unit: str,
) -> None:
    """Put covariance, mean square, RMS and Rice crossing rates of ``name`` into ``ds``."""
    ms = np.clip(np.diag(cov), 0.0, None)
    nu0, nua = _rice(ms, np.clip(np.diag(cov2), 0.0, None), levels)
    ds[f"{name}_covariance"] = (
        dims,
        cov,
        {"units": power(units, 2), "long_name": f"{name} covariance R(0), eq. 4.2.8"},
    )
    ds[f"mean_square_{name}"] = (dims[:1], ms, {"units": power(units, 2)})
    ds[f"rms_{name}"] = (dims[:1], np.sqrt(ms), {"units": units})
    ds[f"zero_crossing_rate_{name}"] = (
        dims[:1],
        nu0,
        {"units": rate_unit, "long_name": "expected zero up-crossings per unit time (Rice)"},
    )
    ds[f"level_crossing_rate_{name}"] = (
        ("level", dims[0]),
        nua,
        {"units": rate_unit, "long_name": "up-crossings of level * rms per unit time (Rice)"},
    )


@one_blas_thread()  # 100 elements x 512 frequencies, loaded machine: 73 s, default > 300 s
def bending_response(
    model: Any,
    loads: Any,
    omega: np.ndarray | None = None,
    method: BendingMethod = "admittance",
    modes: int | None = None,
    *,
    spectra: bool = True,
    levels: np.ndarray | tuple[float, ...] = (1.0, 2.0, 3.0),
) -> xr.Dataset:
    """Random flap-bending response of the discretised blade (Sections 4.2-4.4).

    Parameters
    ----------
    model : ElementModel
        ``mass``, ``damping``, ``stiffness`` (m, m); ``positions``;
        optionally ``moment_matrix``/``joint_positions`` and ``stress_matrix``.
    loads : GustLoads or TabulatedLoads
        Anything with ``cross_spectral_matrix(omega) -> (n, m, m)``
        (``S^f_jk = E[F_j* F_k]``, eq. 4.2.4, two-sided).
    omega : array_like, optional
        Frequencies (>= 0) at which to return the cross-spectral matrices. Default:
        the quadrature grid. The mean squares always come from the quadrature grid
        (relative accuracy about ``1e-9``, see :mod:`rotorrandom.response.grid`).
    method : {"admittance", "real-modes", "real-modes-uncoupled", "complex-modes"}
        ``"admittance"``: eqs. 4.2.2/4.2.5, exact for the model. ``"real-modes"``:
        undamped modes with the full modal damping (exact with all modes).
        ``"real-modes-uncoupled"``: modal cross damping neglected (eq. 4.3.16).
        ``"complex-modes"``: first-order complex modes (eq. 4.4, exact).
    modes : int, optional
        Keep only the first ``modes`` modes (modal methods only).
    spectra : bool
        Whether to return the cross-spectral matrices (False: RMS values only, with
        the frequency grid processed in chunks).
    levels : sequence of float
        Levels, in units of each RMS value, for the level up-crossing rates.

    Returns
    -------
    xarray.Dataset
        ``rms_deflection(station)``, ``mean_square_deflection(station)``,
        ``deflection_covariance(station, station2)`` (eq. 4.2.8),
        ``zero_crossing_rate_deflection(station)``,
        ``level_crossing_rate_deflection(level, station)``; the same ``*_moment`` over
        ``joint`` (``R^M = [M] R^y [M]^T``) and ``*_stress`` (eq. 4.4.20) when the model
        has them; with ``spectra``: ``deflection_csd(omega, station, station2)``,
        ``deflection_psd(omega, station)`` and ``moment_csd``/``stress_csd`` over
        ``(omega, joint, joint2)``. For the real-mode methods also
        ``modal_covariance(mode, mode2)``, ``natural_frequency(mode)`` and
        ``mode_shape(station, mode)``. Spectra attrs: ``sides="two"``,
        ``frequency_unit``.
    """
    m = _check_model(model)
    check_stable(model)
    solver = make_solver(model, method, modes)
    levels = _check_levels(levels)
    if omega is not None:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        if omega.ndim != 1 or np.any(omega < 0) or not np.all(np.isfinite(omega)):
            raise InputError(
                f"omega (shape {omega.shape}): must be a 1-D array of finite frequencies >= 0"
            )
    grid_omega, grid_weights = default_grid(model, loads, modes if method != "admittance" else None)
    outputs = _output_matrices(model)
    matrices = [np.eye(m), *outputs.values()]
    r0, r2, modal = accumulate_covariance(solver, loads, grid_omega, grid_weights, matrices)
    unit = getattr(loads, "frequency_unit", "rad/s")
    rate_unit = crossing_rate_unit(unit)
    ds = empty_result(model, m, outputs, levels)

    add_statistics(ds, "deflection", ("station", "station2"), r0[0], r2[0], "m", levels, rate_unit)
    for i, key in enumerate(outputs, start=1):
        add_statistics(ds, key, ("joint", "joint2"), r0[i], r2[i], _OUTPUT_UNITS[key], levels,
                       rate_unit)

    if isinstance(solver, RealModes):
        n_modes = solver.shapes.shape[1]
        number = {"units": DIMENSIONLESS, "long_name": "mode number"}
        ds = ds.assign_coords(mode=("mode", np.arange(1, n_modes + 1), number),
                              mode2=("mode2", np.arange(1, n_modes + 1), number))
        ds["modal_covariance"] = (("mode", "mode2"), modal, {
            "long_name": "integral S^eta [kg m^2 (SI), mass-normalised modes: no UDUNITS form]"})
        ds["natural_frequency"] = ("mode", solver.natural_frequencies, frequency_attrs(unit))
        ds["mode_shape"] = (("station", "mode"), solver.shapes, {
            "normalisation": "Phi^T m Phi=I",
            "long_name": "mass-normalised mode shape [kg^-1/2 (SI): no UDUNITS form]"})
        # diagonal modal terms of R = B R^eta B^T (B = T Phi); the rest is cross-modal
        var = np.diag(modal)
        for key, T in {"deflection": np.eye(m), **outputs}.items():
            basis = T @ solver.shapes
            dim = "station" if key == "deflection" else "joint"
            ds[f"mode_contribution_{key}"] = (
                ("mode", dim),
                (basis**2 * var).T,
                {"units": power(_OUTPUT_UNITS[key], 2),
                 "long_name": f"mean-square {key} from each mode alone (Phi_jv^2 R^eta_vv)"},
            )

    if spectra:
        out_omega = grid_omega if omega is None else omega
        all_spectra = solver.output_csd(_force_csd(loads, out_omega, m), out_omega, matrices)
        all_spectra = [0.5 * (S + np.conj(np.swapaxes(S, 1, 2))) for S in all_spectra]
        S_y = all_spectra[0]
        ds = ds.assign_coords(omega=("omega", out_omega, frequency_attrs(unit)))
        ds["deflection_csd"] = (
            ("omega", "station", "station2"),
            S_y,
            {**_spectrum_attrs("m", unit), "convention": "S_jk = E[Y_j* Y_k], eq. 4.2.5"},
        )
        ds["deflection_psd"] = (
            ("omega", "station"),
            np.real(np.diagonal(S_y, axis1=1, axis2=2)),
            _spectrum_attrs("m", unit),
        )
        for key, S_o in zip(outputs, all_spectra[1:], strict=True):
            ds[f"{key}_csd"] = (
                ("omega", "joint", "joint2"),
                S_o,
                _spectrum_attrs(_OUTPUT_UNITS[key], unit),
            )
            ds[f"{key}_psd"] = (
                ("omega", "joint"),
                np.real(np.diagonal(S_o, axis1=1, axis2=2)),
                _spectrum_attrs(_OUTPUT_UNITS[key], unit),
            )
    ds.attrs.update(
        method=method,
        modes=int(modes) if modes is not None else m,
        frequency_unit=unit,
        sides="two",
        quadrature_points=int(grid_omega.size),
        quadrature_rtol=GRID_RTOL,
        source="Hohenemser & Gaonkar, NASA CR-114707, Sections 4.2-4.4",
    )
    return ds
