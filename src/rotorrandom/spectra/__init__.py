"""Input spectra and their algebra (report Section 2 and Appendix A).

Every spectrum here is **two-sided in angular frequency**: ``S(omega)`` is even and
the variance is the integral over all omega (``EQUATIONS.md`` section 0). A
spectrum knows its ``frequency_unit`` (``"per rev"`` for azimuth time, Omega = 1;
``"rad/s"`` for SI time) and says ``sides = "two"``.

Unit white noise ``w(t)`` has ``E[w(t) w(t + tau)] = delta(tau)``, so a
:class:`ShapingFilter` ``H(s) = c (sI - a)^-1 b + d`` driven by it has output PSD
``|H(i omega)|^2 / (2 pi)`` (``docs/contracts.md``).

Examples
--------
>>> import numpy as np
>>> from rotorrandom.spectra import FirstOrder
>>> s = FirstOrder(bandwidth=0.5)
>>> round(s.variance() / np.pi, 12)
0.5
>>> bool(np.allclose(s.shaping_filter().psd([0.0, 1.0]), s([0.0, 1.0]), rtol=1e-12))
True
"""

from rotorrandom.spectra._checks import QUAD_RTOL
from rotorrandom.spectra.base import (
    AzimuthSpectrum,
    FilterSpectrum,
    ScaledSpectrum,
    Spectrum,
    SumSpectrum,
)
from rotorrandom.spectra.conventions import apply_psd_convention
from rotorrandom.spectra.filters import ShapingFilter
from rotorrandom.spectra.models import (
    VON_KARMAN_A,
    VON_KARMAN_FIT_BAND,
    BandLimitedWhite,
    Dryden,
    FirstOrder,
    Tabulated,
    VonKarman,
)
from rotorrandom.spectra.operations import (
    ModulatedSpectrum,
    ResponseSpectrum,
    from_one_sided_hz,
    modulated,
    response_spectrum,
    to_one_sided_hz,
)
from rotorrandom.spectra.rice import (
    bandwidth_parameters,
    crossing_rate,
    derivative_variance,
    peak_distribution,
    peak_rate,
    spectral_moments,
    statistics,
    zero_crossing_rate,
)

__all__ = [
    "QUAD_RTOL",
    "VON_KARMAN_A",
    "VON_KARMAN_FIT_BAND",
    "AzimuthSpectrum",
    "BandLimitedWhite",
    "Dryden",
    "FilterSpectrum",
    "FirstOrder",
    "ModulatedSpectrum",
    "ResponseSpectrum",
    "ScaledSpectrum",
    "ShapingFilter",
    "Spectrum",
    "SumSpectrum",
    "Tabulated",
    "VonKarman",
    "apply_psd_convention",
    "bandwidth_parameters",
    "crossing_rate",
    "derivative_variance",
    "from_one_sided_hz",
    "modulated",
    "peak_distribution",
    "peak_rate",
    "response_spectrum",
    "spectral_moments",
    "statistics",
    "to_one_sided_hz",
    "zero_crossing_rate",
]
