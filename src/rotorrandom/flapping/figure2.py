"""Report Figure 2 reproduced and corrected, and the advance-ratio sweep.

Figure 2 (Appendix B, p. 54-57 of the report) compares, for the flapping equation::

    beta'' + (0.5 + a sin t) beta' + (1.0 + a cos t) beta = (0.5 + 0.4 sin t) alpha

with a = 0.2 (panels a, b: Lock number 4, advance ratio 0.3) and a = 0.8 (panels
c, d: "no physical relevance", the report says), and first-order input spectra
Sa = b^2/(b^2 + w^2) with b = 0.5 (a, c) and b = 1.0 (b, d), the constant-parameter
approximation eq. 3.2.3 with the report's "proposed method" eq. 3.3.13 for
0 <= w <= 2.5. The numerators of the input spectra are only partly legible in the
scan; both methods (and the exact one) are linear in Sa, so unit S(0) is used.
Here the exact time-averaged PSD (harmonic transfer functions) and Monte Carlo
points are added.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import InputError, RotorRandomWarning
from rotorrandom.flapping.equation import ADVANCE_RATIO, FlappingEquation
from rotorrandom.flapping.methods import flapping_psd, flapping_variance, simulation_estimates
from rotorrandom.options import check_option
from rotorrandom.periodic import is_stable
from rotorrandom.spectra import FirstOrder

__all__ = [
    "FIGURE2_PANELS",
    "Figure2Panel",
    "advance_ratio_sweep",
    "figure2_dataset",
    "stability_boundary",
]

# the panels of report Figure 2: a vocabulary of this study only, so it stays here
Figure2Panel = Literal["a", "b", "c", "d"]
"""Panels of report Figure 2."""

#: panel -> (a1 = a2, input bandwidth b)
FIGURE2_PANELS: dict[str, tuple[float, float]] = {
    "a": (0.2, 0.5),
    "b": (0.2, 1.0),
    "c": (0.8, 0.5),
    "d": (0.8, 1.0),
}

ANALYTIC_METHODS = ("constant", "report", "harmonic")


def figure2_equation(panel: Figure2Panel) -> FlappingEquation:
    """The flapping equation of a Figure 2 panel."""
    a, _ = FIGURE2_PANELS[check_option("panel", panel, Figure2Panel)]
    return FlappingEquation(c1=0.5, a1=a, c2=1.0, a2=a, c3=0.5, a3=0.4)


def figure2_dataset(
    omega: np.ndarray | None = None,
    *,
    simulation: bool = True,
    realizations: int = 200,
    revolutions: int = 400,
    rng: int = 1967,
    progress: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Compute all four panels of Figure 2 by every method.

    Parameters
    ----------
    omega : array_like, optional
        Frequencies [per rev]; default 0 to 2.5 in steps of 1/64 (the B-3 grid).
    simulation : bool
        Add Monte Carlo PSD and variance (method ``"simulation"``).
    realizations, revolutions, rng
        Monte Carlo ensemble size, record length and seed (each panel gets its own
        stream spawned from it).
    progress : callable, optional
        Called with a short message as each panel finishes.

    Returns
    -------
    xarray.Dataset
        ``psd(panel, method, omega)``, ``variance(panel, method)``,
        ``variance_error(panel, method)`` (relative to the exact ``"harmonic"``
        variance), ``negative_values(panel)`` of the report method, and for the
        simulation ``psd_lower``/``psd_upper`` and ``variance_standard_error``.
    """
    omega = np.arange(0, 2.5 + 1e-12, 1 / 64) if omega is None else np.asarray(omega, float)
    methods = [*ANALYTIC_METHODS, *(("simulation",) if simulation else ())]
    panels = list(FIGURE2_PANELS)
    psd = np.full((len(panels), len(methods), omega.size), np.nan)
    lower = np.full((len(panels), omega.size), np.nan)
    upper = np.full((len(panels), omega.size), np.nan)
    variance = np.full((len(panels), len(methods)), np.nan)
    variance_se = np.zeros((len(panels), len(methods)))
    negative = np.zeros(len(panels), dtype=int)
    # one independent stream per panel (SeedSequence.spawn), one ensemble for PSD and variance
    streams = np.random.SeedSequence(rng).spawn(len(panels))
    for p, panel in enumerate(panels):
        equation = figure2_equation(panel)
        spectrum = FirstOrder(bandwidth=FIGURE2_PANELS[panel][1])
        for m, method in enumerate(methods):
            if method == "simulation":
                da, result = simulation_estimates(
                    equation, spectrum, omega, realizations=realizations,
                    revolutions=revolutions, rng=streams[p],
                )
                lower[p], upper[p] = da["lower"].values, da["upper"].values
            else:
                da = flapping_psd(equation, spectrum, omega, method=method)
                result = flapping_variance(equation, spectrum, method=method)
            psd[p, m] = da.values
            if method == "report":
                negative[p] = da.attrs["negative_values"]
            variance[p, m] = float(result)
            variance_se[p, m] = result.standard_error
        if progress is not None:
            progress(f"panel {panel} done")
    exact = variance[:, methods.index("harmonic")][:, None]
    coords = {"panel": panels, "method": methods,
              "omega": ("omega", omega, units.frequency_attrs("per rev"))}
    ds = xr.Dataset(
        {
            "psd": (("panel", "method", "omega"), psd, units.spectrum_attrs("rad", "per rev")),
            "psd_lower": (("panel", "omega"), lower, {**units.spectrum_attrs("rad", "per rev"),
                          "long_name": "simulation 95% band"}),
            "psd_upper": (("panel", "omega"), upper, {**units.spectrum_attrs("rad", "per rev"),
                          "long_name": "simulation 95% band"}),
            "variance": (("panel", "method"), variance, {"units": units.power("rad", 2)}),
            "variance_standard_error": (("panel", "method"), variance_se,
                                        {"units": units.power("rad", 2)}),
            "variance_error": (("panel", "method"), variance / exact - 1.0,
                               {"units": units.DIMENSIONLESS,
                                "long_name": "relative error against the exact variance"}),
            "negative_values": ("panel", negative, {"units": units.DIMENSIONLESS,
                                "long_name": "grid points where the report method gives S < 0"}),
            "damping_amplitude": ("panel", [FIGURE2_PANELS[k][0] for k in panels],
                                  {"units": units.DIMENSIONLESS}),
            "input_bandwidth": ("panel", [FIGURE2_PANELS[k][1] for k in panels],
                                units.frequency_attrs("per rev")),
        },
        coords=coords,
        attrs={"title": "Report Figure 2, reproduced with the exact answer",
               "equation": "beta'' + (0.5 + a sin t) beta' + (1 + a cos t) beta = "
                           "(0.5 + 0.4 sin t) alpha",
               "input_spectrum": "b^2/(b^2+w^2), two-sided"},
    )
    return ds


def stability_boundary(lock_number: float, *, upper: float = 2.0, tol: float = 1e-6) -> float:
    """Advance ratio at which eq. 3.1.1 loses stability (largest Floquet multiplier = 1).

    Bisection on :func:`rotorrandom.periodic.is_stable` over the advance ratio.

    Parameters
    ----------
    lock_number : float
    upper : float
        First guess of an unstable advance ratio; doubled until the equation is
        unstable there (up to the advance-ratio limit, :data:`ADVANCE_RATIO`).
    tol : float
        Absolute tolerance in advance ratio.

    Returns
    -------
    float
    """
    top = ADVANCE_RATIO.maximum

    def stable(mu: float) -> bool:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RotorRandomWarning)
            return is_stable(FlappingEquation.from_rotor(lock_number, mu))

    lo, hi = 0.0, min(float(upper), top)
    while stable(hi):
        if hi >= top:
            raise InputError(
                f"lock_number = {lock_number!r}: eq. 3.1.1 is stable up to advance ratio "
                f"{top:g}, the limit of the advance ratio; no stability boundary found"
            )
        lo, hi = hi, min(2 * hi, top)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def advance_ratio_sweep(
    lock_number: float,
    input_spectrum,
    advance_ratios: Sequence[float] | None = None,
    *,
    points: int = 25,
    methods: Sequence[str] = ANALYTIC_METHODS,
    progress: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """RMS flapping against advance ratio by each method, up to the stability boundary.

    Parameters
    ----------
    lock_number : float
        Lock number gamma of eq. 3.1.1.
    input_spectrum : rotorrandom.spectra.Spectrum
        Angle-of-attack spectrum (per rev).
    advance_ratios : sequence of float, optional
        Default: ``points`` values from 0 to 0.98 of the stability boundary.
    points : int
        Number of advance ratios when ``advance_ratios`` is None (else not used).
    methods : sequence of str
        Methods of :func:`flapping_variance`.
    progress : callable, optional
        Called with a short message after each advance ratio.

    Returns
    -------
    xarray.Dataset
        ``rms(advance_ratio, method)``, ``variance_error(advance_ratio, method)``
        against the exact method, attrs ``stability_boundary``.
    """
    boundary = stability_boundary(lock_number)
    mus = (np.linspace(0, 0.98 * boundary, points) if advance_ratios is None
           else np.asarray(advance_ratios, float))
    variance = np.full((mus.size, len(methods)), np.nan)
    for i, mu in enumerate(mus):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RotorRandomWarning)
            equation = FlappingEquation.from_rotor(lock_number, mu)
        for j, method in enumerate(methods):
            variance[i, j] = float(flapping_variance(equation, input_spectrum, method=method))
        if progress is not None:
            progress(f"advance ratio {mu:.3f} done ({i + 1}/{mus.size})")
    ds = xr.Dataset(
        {"rms": (("advance_ratio", "method"), np.sqrt(np.where(variance > 0, variance, np.nan)),
                 {"units": "rad"}),
         "variance": (("advance_ratio", "method"), variance, {"units": units.power("rad", 2)})},
        coords={"advance_ratio": ("advance_ratio", mus, {"units": units.DIMENSIONLESS,
                                                         "long_name": "advance ratio mu"}),
                "method": list(methods)},
        attrs={"lock_number": float(lock_number), "stability_boundary": boundary},
    )
    if "harmonic" in methods:
        exact = ds["variance"].sel({"method": "harmonic"})
        ds["variance_error"] = ds["variance"] / exact - 1.0
        ds["variance_error"].attrs = {"units": units.DIMENSIONLESS,
                                      "long_name": "relative error against the exact variance"}
    return ds
