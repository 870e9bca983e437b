"""Modes of the rigid-element blade as labelled results, and the fan (Southwell) diagram.

:func:`mode_table` gathers the real normal modes (Section 4.3) and the complex
modes of the aerodynamically damped blade (Section 4.4) of one
:class:`~rotorrandom.blade.ElementModel` into an :class:`xarray.Dataset`.
:func:`fan_diagram` gives the natural frequencies against rotor speed,
vectorised over the speeds: the slope stiffness is
``K_theta(Omega) = K_elastic + Omega^2 K_centrifugal`` (Southwell's form), so all
rotor speeds are solved as one batched linear-algebra problem.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.blade.definition import Blade
from rotorrandom.blade.elements import ElementModel, modes_from_factor
from rotorrandom.errors import InputError
from rotorrandom.quantities import Quantity
from rotorrandom.threads import one_blas_thread

__all__ = ["MODES", "fan_diagram", "mode_table"]

#: Number of modes kept or shown (at least 1; at most the model's m, which caps it).
MODES = Quantity("modes", integer=True, minimum=1, description="number of modes")


def _count(count: int | None, available: int) -> int:
    if count is None:
        return available
    return min(MODES.check(count), available)


def mode_table(model: ElementModel, modes: int | None = 6) -> xr.Dataset:
    """Natural frequencies, mode shapes and modal damping of a rigid-element blade.

    Parameters
    ----------
    model : ElementModel
    modes : int, optional
        How many of the lowest modes to keep (all if None).

    Returns
    -------
    xarray.Dataset
        Over ``mode`` (1, 2, ...), ``station`` (element midpoints) and ``joint``:
        ``natural_frequency`` (undamped, SVD of the flexibility factor, Section 4.3),
        ``frequency_hz``, ``frequency_per_rev`` (omega / Omega; NaN when Omega = 0),
        ``damped_frequency`` and ``damping_ratio`` of the complex modes
        (|lambda| ordered, oscillatory roots with Im lambda > 0; zeta = -Re lambda / |lambda|),
        ``mode_shape(station, mode)`` mass-normalised and ``modal_moment(joint, mode)``
        (bending moment at the joints in each mode, moment_matrix @ shape).
    """
    omega, shapes = model.normal_modes()
    n = _count(modes, model.elements)
    lam, _ = model.complex_modes()
    upper = lam[lam.imag > 0]
    damped = np.full(n, np.nan)
    zeta = np.full(n, np.nan)
    if upper.size:
        # pair each undamped mode with the oscillatory complex root nearest in |lambda|;
        # a mode with no root within 50 % (overdamped) keeps NaN
        idx = np.argmin(np.abs(np.abs(upper)[None, :] - omega[:n, None]), axis=1)
        chosen = upper[idx]
        near = np.abs(np.abs(chosen) - omega[:n]) <= 0.5 * omega[:n]
        damped = np.where(near, chosen.imag, np.nan)
        zeta = np.where(near, -chosen.real / np.abs(chosen), np.nan)
        zeta = np.where(np.abs(zeta) < 1e-12, 0.0, zeta)  # undamped: round-off -> 0
    speed = model.rotor_speed
    unit = model.frequency_unit
    per_rev = omega[:n] / speed if speed > 0 else np.full(n, np.nan)
    mode = np.arange(1, n + 1)
    ds = xr.Dataset(
        {
            "natural_frequency": ("mode", omega[:n], units.frequency_attrs(unit)),
            "frequency_hz": ("mode", omega[:n] / (2 * np.pi),
                             {"units": "Hz" if unit == "rad/s" else units.DIMENSIONLESS,
                              "long_name": "natural frequency / (2 pi)"}),
            "frequency_per_rev": ("mode", per_rev, units.frequency_attrs("per rev")),
            "damped_frequency": ("mode", damped, units.frequency_attrs(unit)),
            "damping_ratio": ("mode", zeta, {"units": units.DIMENSIONLESS}),
            "mode_shape": (("station", "mode"), shapes[:, :n],
                           {"normalisation": "shapes.T @ mass @ shapes = I", "long_name":
                            "mass-normalised mode shape [kg^-1/2 (SI): no UDUNITS form]"}),
            "modal_moment": (("joint", "mode"), model.moment_matrix @ shapes[:, :n],
                             {"long_name": "moment_matrix @ mode_shape "
                              "[N kg^-1/2 (SI): no UDUNITS form]"}),
        },
        coords={
            "mode": ("mode", mode, {"units": units.DIMENSIONLESS, "long_name": "mode number"}),
            "station": ("station", model.positions, units.radius_attrs(unit)),
            "joint": ("joint", model.joint_positions, units.radius_attrs(unit)),
        },
        attrs={
            "blade": model.blade.name,
            "root": model.root,
            "elements": model.elements,
            "rotor_speed": speed,
            "frequency_unit": unit,
            "source": "rigid-element model, NASA CR-114707 Section 4.1 (eq. 4.1.2-4.1.10)",
        },
    )
    return ds


@one_blas_thread()
def fan_diagram(
    blade: Blade,
    rotor_speeds: np.ndarray,
    elements: int | None = None,
    modes: int = 5,
) -> xr.Dataset:
    """Natural flap frequencies against rotor speed (Southwell / Campbell fan diagram).

    One element model is built; for every rotor speed the slope stiffness
    ``K_theta = K_elastic + Omega^2 K_centrifugal`` is formed, and the problems of
    all speeds are solved as one batch (``numpy.linalg.cholesky``, ``solve`` and
    ``svd`` on stacked matrices, as in :meth:`ElementModel.normal_modes`). A hinged
    blade at Omega = 0 has no static stiffness; there the problem is shifted,
    (k + s m)^{-1}, and omega^2 = 1/sigma^2 - s.

    Parameters
    ----------
    blade : Blade
    rotor_speeds : array_like
        Omega values, >= 0 [rad/s or the blade's nondimensional unit].
    elements : int, optional
        Number of rigid elements (the blade case's default if None).
    modes : int
        How many of the lowest modes to keep.

    Returns
    -------
    xarray.Dataset
        ``natural_frequency(rotor_speed, mode)`` and ``frequency_per_rev``.
    """
    speeds = np.asarray(rotor_speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size == 0 or np.any(~np.isfinite(speeds)) or np.any(speeds < 0):
        raise InputError(f"rotor_speeds={rotor_speeds!r} must be a 1-D array of values >= 0")
    model = blade.discretize(elements)
    n = _count(modes, model.elements)
    m = model.elements
    eye = np.eye(m)
    lower = model.slopes_to_deflections(eye)  # L (m, m)
    k_theta = model.slope_stiffness(speeds)  # (s, m, m)
    shift = np.zeros(speeds.size)
    if model.root == "hinged":
        ei = float(np.mean(blade.flap_stiffness))
        mu = float(np.mean(blade.mass_per_length))
        shift = np.where(speeds == 0, 100.0 * ei / (mu * blade.length**4), 0.0)
    mass_theta = lower.T @ (model.element_mass[:, None] * lower)
    k_theta = k_theta + shift[:, None, None] * mass_theta
    # K_theta = C C^T (batched Cholesky); factor G = M^{1/2} L C^{-T}, G G^T = M^{1/2} W M^{1/2}
    chol = np.linalg.cholesky(k_theta)
    scaled = np.sqrt(model.element_mass)[:, None] * lower
    factor = np.swapaxes(np.linalg.solve(chol, np.broadcast_to(scaled.T, k_theta.shape)), -1, -2)
    omega, _ = modes_from_factor(factor, model.element_mass, shift)
    omega = omega[:, :n]
    with np.errstate(divide="ignore", invalid="ignore"):
        per_rev = np.where(speeds[:, None] > 0, omega / speeds[:, None], np.nan)
    unit = blade.frequency_unit
    return xr.Dataset(
        {
            "natural_frequency": (("rotor_speed", "mode"), omega, units.frequency_attrs(unit)),
            "frequency_per_rev": (("rotor_speed", "mode"), per_rev,
                                  units.frequency_attrs("per rev")),
        },
        coords={"rotor_speed": ("rotor_speed", speeds, units.frequency_attrs(unit)),
                "mode": ("mode", np.arange(1, n + 1), {"units": units.DIMENSIONLESS,
                                                       "long_name": "mode number"})},
        attrs={"blade": blade.name, "root": blade.root, "elements": m,
               "frequency_unit": unit, "design_rotor_speed": blade.rotor_speed},
    )
