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

from rotorrandom.cases.gust import GustCase
from rotorrandom.quantities import check_number
from rotorrandom.spectra import statistics

__all__ = ["spectrum_study"]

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
