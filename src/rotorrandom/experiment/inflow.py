"""The turbulent inflow of the Section 5.2 rig, as the two hot-wire probes see it.

The vertical gust at a point has the first-order (exponential-correlation)
spectrum ``S_w = sigma^2 (L/(pi U)) / (1 + (L omega/U)^2)`` (two-sided in rad/s,
``rotorrandom.spectra.FirstOrder`` with bandwidth ``U/L``, :func:`gust_spectrum`);
two points a distance ``d`` apart across the flow have the real root-coherence
(IEC 61400-1 ed. 3, Annex B, exponential coherence model, :func:`hotwire_coherence`)::

    rho(omega) = exp(-a d sqrt((omega/(2 pi U))^2 + (b/L)^2)),   a = 12, b = 0.12

IEC 61400-1 gives this coherence for the longitudinal component; the rig applies it
to the vertical component the crossed wires measure (an assumption: for isotropic
turbulence the transverse coherence at a lateral separation decays somewhat more
slowly). IEC's ``L`` is a coherence scale parameter ``L_c`` (ed. 3 sets it to 8.1
times the longitudinal turbulence scale parameter), not the integral scale of the
spectrum; the rig uses the one ``scale_length`` for both, a simplification of this
virtual rig, so :func:`~rotorrandom.experiment.analysis.fit_scale_length` recovers
that same length.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotorrandom.quantities import Quantity
from rotorrandom.spectra import FirstOrder
from rotorrandom.spectra.models import AIRSPEED, SCALE_LENGTH

__all__ = [
    "IEC_COHERENCE_DECAY",
    "IEC_COHERENCE_SCALE",
    "PROBE_SEPARATION",
    "TURBULENCE_INTENSITY",
    "coherence_band",
    "gust_spectrum",
    "hotwire_coherence",
]

#: IEC 61400-1 ed. 3 (Annex B) exponential coherence constants.
IEC_COHERENCE_DECAY = 12.0
IEC_COHERENCE_SCALE = 0.12

#: Turbulence intensity sigma_w / U of the inflow (a gust below the mean flow: < 1).
TURBULENCE_INTENSITY = Quantity(
    "intensity",
    "1",
    minimum=0.0,
    minimum_open=True,
    maximum=1.0,
    maximum_open=True,
    description="turbulence intensity sigma_w / U",
)
#: Distance d between the two hot-wire probes across the flow.
PROBE_SEPARATION = Quantity(
    "separation",
    "m",
    minimum=0.0,
    minimum_open=True,
    description="distance between the two hot-wire probes",
)


def gust_spectrum(intensity: float, scale_length: float, mean_speed: float) -> FirstOrder:
    """Point spectrum of the vertical gust: first order, bandwidth ``U/L``, variance ``(I U)^2``.

    Parameters
    ----------
    intensity : float
        Turbulence intensity ``sigma_w / U``.
    scale_length : float
        Scale length L [m].
    mean_speed : float
        Mean flow speed U [m/s].

    Returns
    -------
    rotorrandom.spectra.FirstOrder
        Two-sided in rad/s.
    """
    intensity = TURBULENCE_INTENSITY.check(intensity)
    scale_length = SCALE_LENGTH.check(scale_length)
    speed = AIRSPEED.check(mean_speed, "mean_speed")
    sigma = intensity * speed
    bandwidth = speed / scale_length
    # FirstOrder: S = I b^2/(b^2 + w^2), variance pi b I  ->  I = sigma^2 / (pi b)
    return FirstOrder(bandwidth, intensity=sigma**2 / (np.pi * bandwidth), frequency_unit="rad/s")


def hotwire_coherence(omega: Any, separation: float, scale_length: float, mean_speed: float):
    """Root-coherence of the gust at two points across the flow (IEC exponential model).

    ``rho = exp(-a d sqrt((omega/(2 pi U))^2 + (b/L)^2))``, a = 12, b = 0.12
    (IEC 61400-1 ed. 3, Annex B). The magnitude-squared coherence
    (``scipy.signal.coherence``) is ``rho^2``.

    Parameters
    ----------
    omega : array_like
        Angular frequency [rad/s].
    separation : float
        Distance d between the points [m].
    scale_length : float
        Turbulence (coherence) scale length L [m].
    mean_speed : float
        Mean flow speed U [m/s].

    Returns
    -------
    numpy.ndarray
    """
    w = np.asarray(omega, dtype=float)
    f_term = w / (2 * np.pi * mean_speed)
    return np.exp(
        -IEC_COHERENCE_DECAY
        * separation
        * np.sqrt(f_term**2 + (IEC_COHERENCE_SCALE / scale_length) ** 2)
    )


def coherence_band(separation: float, mean_speed: float) -> float:
    """Frequency ``2 pi U 3 / (a d)`` [rad/s] up to which the coherence is measurable.

    Below it the model's squared coherence ``rho^2`` has not yet fallen below
    ``exp(-6)`` (at any scale length); beyond it an estimate is bias only.

    Parameters
    ----------
    separation : float
        Probe separation d [m].
    mean_speed : float
        Mean flow speed U [m/s].

    Returns
    -------
    float
    """
    separation = PROBE_SEPARATION.check(separation)
    speed = AIRSPEED.check(mean_speed, "mean_speed")
    return 2 * np.pi * speed * 3.0 / (IEC_COHERENCE_DECAY * separation)
