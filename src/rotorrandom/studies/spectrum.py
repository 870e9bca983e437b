"""The spectrum study: a gust spectrum in azimuth frequency, its statistics and its filter.

What ``rotorrandom spectrum`` shows, as one library function: the gust of a
``[gust]`` table (:class:`~rotorrandom.cases.gust.GustCase`, the one gust-spectrum
factory) seen by a blade turning at ``rotor_speed`` (azimuth frequency, per rev),
its statistics over all frequencies and band-limited (eq. 2.1.14-2.1.17), the PSD
of its rational shaping filter and, for von Karman, the error of that filter.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.cases.gust import GustCase
from rotorrandom.errors import InputError
from rotorrandom.quantities import check_integer, check_number
from rotorrandom.spectra import statistics
from rotorrandom.turbulence import RotationalSampling, TurbulenceField

__all__ = ["rotational_spectrum_study", "spectrum_study"]

#: Frequencies of the study's grid: 0 and this many log-spaced ones from 1e-3 per rev.
GRID_POINTS = 400


def spectrum_study(
    gust: GustCase,
    rotor_speed: float,
    cutoff: float,
    order: int,
    max_frequency: float,
) -> xr.Dataset:
    """A gust spectrum in azimuth frequency, its statistics and its shaping filter.

    Parameters
    ----------
    gust : rotorrandom.cases.gust.GustCase
        The validated ``[gust]`` table (spectrum model, sigma, scale length, airspeed,
        first-order ``bandwidth_per_rev``).
    rotor_speed : float
        Omega [rad/s] (> 0): the spectrum is seen in azimuth frequency, per rev.
    cutoff : float
        Band limit [per rev] of the band-limited statistics (moments that diverge).
    order : int
        Von Karman only: order of the rational shaping filter.
    max_frequency : float
        Highest azimuth frequency [per rev] of the grid (> 0).

    Returns
    -------
    xarray.Dataset
        ``psd(omega)`` and ``filter_psd(omega)`` (two-sided, per rev) on 0 and
        :data:`GRID_POINTS` log-spaced frequencies from 1e-3 to ``max_frequency``;
        the statistics of :func:`rotorrandom.spectra.statistics` over all frequencies
        and, as ``<name>_band_limited``, for ``|omega| <= cutoff``. Attrs: the PSD's
        ``sides``/``frequency_unit``/``units``, the gust's keys, ``rotor_speed``,
        ``cutoff``, ``gust_spectrum`` (repr of the rad/s spectrum) and for von Karman
        ``filter_order``, ``filter_max_relative_psd_error`` and ``filter_error_band``
        (the band of ``L omega / V`` of that error).
    """
    rotor_speed = check_number(
        "rotor_speed", rotor_speed, minimum=0.0, minimum_open=True, unit="rad s-1"
    )
    cutoff = check_number("cutoff", cutoff, minimum=0.0, minimum_open=True, unit="per rev")
    max_frequency = check_number(
        "max_frequency", max_frequency, minimum=0.0, minimum_open=True, unit="per rev"
    )
    spectrum = gust.build(rotor_speed)
    azimuth = spectrum.to_azimuth(rotor_speed)
    nu = np.concatenate([[0.0], np.logspace(-3, math.log10(max_frequency), GRID_POINTS)])
    full = statistics(azimuth)
    band = statistics(azimuth, cutoff=cutoff)
    von_karman = gust.spectrum == "von-karman"
    shaping = azimuth.shaping_filter(order) if von_karman else azimuth.shaping_filter()
    da = azimuth.to_dataarray(nu)
    ds = xr.Dataset({"psd": da, "filter_psd": ("omega", shaping.psd(nu), da.attrs)})
    for name in full.data_vars:
        ds[name] = full[name]
        ds[f"{name}_band_limited"] = band[name]
    ds.attrs = {
        **da.attrs,
        "model": gust.spectrum,
        "component": gust.component,
        "rotor_speed": rotor_speed,
        "cutoff": cutoff,
        "airspeed": gust.airspeed,
        "scale_length": gust.scale_length,
        "sigma": gust.sigma,
        "bandwidth_per_rev": gust.bandwidth_per_rev,
        "gust_spectrum": repr(spectrum),
    }
    if von_karman:
        error = spectrum.approximation_error(order)
        ds.attrs.update(
            filter_order=error["order"],
            filter_max_relative_psd_error=error["max_relative_psd_error"],
            filter_error_band=list(error["band"]),
        )
    return ds


def rotational_spectrum_study(
    gust: GustCase,
    rotor_speed: float,
    radius: float,
    inflow: float,
    max_frequency: float,
    points: int = 4096,
) -> xr.Dataset:
    """The disk-normal gust seen by a rotating station in axial flow, and at a fixed point.

    Frozen isotropic turbulence of the ``[gust]`` model (``"von-karman"`` or
    ``"dryden"``, ``sigma``, ``scale_length``) convected down through the disk at
    ``inflow`` (:class:`~rotorrandom.turbulence.TurbulenceField` with ``mean_flow =
    (0, 0, -inflow)``), sampled by a station at ``radius`` turning at ``rotor_speed``
    (:class:`~rotorrandom.turbulence.RotationalSampling`, exact), against the
    fixed-point spectrum (longitudinal at airspeed ``inflow``).

    Parameters
    ----------
    gust : rotorrandom.cases.gust.GustCase
        Its ``spectrum`` (von Karman or Dryden), ``sigma`` and ``scale_length``.
    rotor_speed : float
        Omega [rad/s] (> 0).
    radius : float
        Station radius [m] (>= 0).
    inflow : float
        Axial speed of the air through the disk [m/s] (> 0; hover: the induced velocity).
    max_frequency : float
        Highest azimuth frequency [per rev] (> 0).
    points : int
        Frequencies of the uniform grid on ``[0, max_frequency]`` (the nP peaks have
        half width ``inflow / (1.339 L Omega)`` per rev).

    Returns
    -------
    xarray.Dataset
        ``psd(omega)`` (rotating station) and ``fixed_point_psd(omega)``, two-sided
        per rev in azimuth frequency (``S_psi(nu) = Omega S(Omega nu)``),
        ``psd_ratio(omega)``; ``harmonic(harmonic)`` ratios at 0.5, 1, 2, 3, 4 P
        (``ratio_at_harmonic``); attrs ``variance`` (``sigma^2``),
        ``variance_to_max_frequency`` of both, ``lag_range``, ``lag_step``,
        ``truncation_error``, ``resolution_error``, the inputs.
    """
    rotor_speed = check_number(
        "rotor_speed", rotor_speed, minimum=0.0, minimum_open=True, unit="rad s-1"
    )
    radius = check_number("radius", radius, minimum=0.0, unit="m")
    inflow = check_number("inflow", inflow, minimum=0.0, minimum_open=True, unit="m s-1")
    max_frequency = check_number(
        "max_frequency", max_frequency, minimum=0.0, minimum_open=True, unit="per rev"
    )
    points = check_integer("points", points, minimum=16)
    if gust.spectrum not in ("von-karman", "dryden"):
        raise InputError(
            f"spectrum = {gust.spectrum!r}: rotational sampling needs a turbulence field, "
            "allowed is 'von-karman' or 'dryden'"
        )
    field = TurbulenceField(gust.spectrum, gust.sigma, gust.scale_length, (0.0, 0.0, -inflow))
    sampling = RotationalSampling(field, rotor_speed, [radius])
    nu = np.linspace(0.0, max_frequency, points)
    rotating = rotor_speed * sampling.psd(rotor_speed * nu)[:, 0]
    fixed = rotor_speed * sampling.fixed_point_psd(rotor_speed * nu)
    attrs = {"sides": "two", "frequency_unit": "per rev",
             "units": units.spectrum("m/s", "per rev")}
    harmonics = np.array([0.5, 1.0, 2.0, 3.0, 4.0])
    at = sampling.psd(rotor_speed * harmonics)[:, 0] / sampling.fixed_point_psd(
        rotor_speed * harmonics
    )
    ds = xr.Dataset(
        {
            "psd": ("omega", rotating, attrs),
            "fixed_point_psd": ("omega", fixed, attrs),
            "psd_ratio": ("omega", rotating / np.maximum(fixed, np.finfo(float).tiny),
                          {"units": "1"}),
            "ratio_at_harmonic": ("harmonic", at, {"units": "1"}),
        },
        coords={
            "omega": ("omega", nu, units.frequency_attrs("per rev")),
            "harmonic": ("harmonic", harmonics, {"units": units.frequency("per rev")}),
        },
    )
    ds.attrs = {
        **attrs,
        "model": gust.spectrum,
        "sigma": gust.sigma,
        "scale_length": gust.scale_length,
        "rotor_speed": rotor_speed,
        "radius": radius,
        "inflow": inflow,
        "variance": gust.sigma**2,
        "variance_to_max_frequency": 2.0 * float(np.trapezoid(rotating, nu)),
        "fixed_point_variance_to_max_frequency": 2.0 * float(np.trapezoid(fixed, nu)),
        "lag_range": sampling.lag_range,
        "lag_step": sampling.lag_step,
        "truncation_error": sampling.truncation_error,
        "resolution_error": sampling.resolution_error,
        "gust_field": repr(field),
    }
    return ds
