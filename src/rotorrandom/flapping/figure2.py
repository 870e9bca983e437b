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
from rotorrandom.flapping.equation import ADVANCE_RATIO, LOCK_NUMBER, FlappingEquation
from rotorrandom.flapping.methods import flapping_psd, flapping_variance, simulation_estimates
from rotorrandom.options import FlappingTheory, check_option
from rotorrandom.periodic import floquet_multipliers, is_stable
from rotorrandom.periodic.harmonic import hill_matrix
from rotorrandom.spectra import FirstOrder

__all__ = [
    "FIGURE2_PANELS",
    "Figure2Panel",
    "StabilityBoundary",
    "advance_ratio_comparison",
    "advance_ratio_sweep",
    "equation_label",
    "figure2_dataset",
    "rotor_equation",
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


class StabilityBoundary(float):
    """The advance ratio of a flapping stability boundary (a float), with what crosses there.

    Attributes
    ----------
    equation : str
        Which equation the boundary belongs to (e.g. ``"eq. 3.1.1 (report)"``,
        ``"strip theory, reverse flow"``); a boundary of eq. 3.1.1 is not the rotor's.
    lock_number : float
    multiplier : complex
        The largest Floquet multiplier just beyond the boundary.
    crossing : str
        ``"+1"`` or ``"-1"`` (a real multiplier leaves the unit circle there:
        divergence-type, or period-doubling flutter at 1/2 per rev), or
        ``"complex"`` (a complex pair).
    hill_exponent : float
        Cross-check: the largest real part of the Hill exponents
        (:func:`rotorrandom.periodic.hill_exponents`, from the Fourier coefficients,
        independent of the monodromy) at the boundary; near 0 (NaN if not computed).
    """

    equation: str
    lock_number: float
    multiplier: complex
    crossing: str
    hill_exponent: float

    def __new__(cls, value: float, *, equation: str, lock_number: float, multiplier: complex,
                hill_exponent: float = float("nan")) -> StabilityBoundary:
        self = super().__new__(cls, value)
        self.equation = equation
        self.lock_number = float(lock_number)
        self.multiplier = complex(multiplier)
        if abs(self.multiplier.imag) > 1e-6 * abs(self.multiplier):
            self.crossing = "complex"
        else:
            self.crossing = "+1" if self.multiplier.real > 0 else "-1"
        self.hill_exponent = float(hill_exponent)
        return self

    @property
    def advance_ratio(self) -> float:
        """The boundary as a plain float."""
        return float(self)

    def describe(self) -> str:
        """One line for the console: equation, boundary and the multiplier that crosses.

        Returns
        -------
        str
        """
        return (f"{self.equation}: stability boundary mu = {float(self):.4f} "
                f"(Floquet multiplier through {self.crossing}, Lock number {self.lock_number:g})")


def rotor_equation(lock_number: float, advance_ratio: float, theory: FlappingTheory = "report",
                   **strip) -> FlappingEquation:
    """The flapping equation of a rotor, the report's validity warning of eq. 3.1.1 silenced.

    Parameters
    ----------
    lock_number, advance_ratio : float
    theory : {"report", "strip"}
    **strip
        ``reverse_flow``, ``hinge_offset``, ``tip_loss`` of ``theory="strip"``.

    Returns
    -------
    FlappingEquation
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)
        return FlappingEquation.from_rotor(lock_number, advance_ratio, theory=theory, **strip)


def equation_label(theory: FlappingTheory, **strip) -> str:
    """Label of the rotor equation of a theory: ``"eq. 3.1.1 (report)"`` or the strip one.

    Parameters
    ----------
    theory : {"report", "strip"}
    **strip
        ``reverse_flow``, ``hinge_offset``, ``tip_loss`` of ``theory="strip"``.

    Returns
    -------
    str
    """
    if theory == "report":
        return "eq. 3.1.1 (report)"
    return rotor_equation(1.0, 0.0, theory, **strip).label


#: Step of the advance-ratio scan that brackets the first stability boundary.
BOUNDARY_SCAN_STEP = 0.1
#: Fourier tolerance of the strip equation during the scan (its monodromy does not use
#: the series, only the exact coefficients; the default tolerance is used for Hill).
_SCAN_TOLERANCE = 1e-2


def _hill_exponent(system) -> float:
    """Largest real part of the Hill exponents of the central strip |Im| <= 1/2 + 1e-6.

    All eigenvalues of the truncated Hill matrix (N = max(40, K + 20)) are copies
    lambda + i k of the n exponents; those of the central strip are the copies best
    resolved by the truncation (one of each, two at a multiplier -1 with Im = +-1/2).
    """
    values = np.linalg.eigvals(hill_matrix(system, max(40, system.harmonics + 20)))
    return float(np.max(values[np.abs(values.imag) <= 0.5 + 1e-6].real))


def stability_boundary(
    lock_number: float,
    *,
    theory: FlappingTheory = "report",
    reverse_flow: bool = True,
    hinge_offset: float = 0.0,
    tip_loss: float = 1.0,
    upper: float = 2.0,
    tol: float = 1e-6,
    hill_check: bool = False,
) -> StabilityBoundary:
    """First advance ratio at which the rotor's flapping equation loses stability.

    Bisection on :func:`rotorrandom.periodic.is_stable` (the monodromy's
    multipliers) over the advance ratio, to ``tol``. The bracket: for eq. 3.1.1
    (``theory="report"``, as before) [0, ``upper``], ``upper`` doubled until
    unstable; for the strip equation, whose stability need not be monotone in mu
    with reverse flow, a scan from 0 in steps of :data:`BOUNDARY_SCAN_STEP` (0.1) to
    the first unstable point (an unstable window narrower than the step can be
    missed). Both stop at the advance-ratio limit (:data:`ADVANCE_RATIO`, 10). For
    the strip equation the monodromy integrates the exact (kinked) coefficients
    (:meth:`PeriodicSystem.from_functions`). The largest multiplier just beyond the
    boundary says how stability is lost (+1, -1 or a complex pair), and
    Hill's method on the Fourier coefficients is evaluated at the boundary as an
    independent check (``hill_exponent``, near 0).

    Parameters
    ----------
    lock_number : float
    theory : {"report", "strip"}
        Eq. 3.1.1 (default) or blade-element strip theory
        (:meth:`FlappingEquation.from_rotor`).
    reverse_flow, hinge_offset, tip_loss
        Of ``theory="strip"`` (see :meth:`FlappingEquation.from_rotor`).
    upper : float
        ``theory="report"``: first guess of an unstable advance ratio.
    tol : float
        Absolute tolerance in advance ratio.
    hill_check : bool
        Compute ``hill_exponent``: the largest real part of the Hill matrix's
        eigenvalues in the strip |Im| <= 1/2 (truncation max(40, K + 20); seconds for
        the strip equation with reverse flow, K up to 256).

    Returns
    -------
    StabilityBoundary
        A float (the advance ratio) with ``equation``, ``multiplier``, ``crossing``,
        ``hill_exponent``.

    Raises
    ------
    InputError
        If the equation is stable up to the advance-ratio limit.
    """
    theory = check_option("theory", theory, FlappingTheory)
    strip = ({"reverse_flow": reverse_flow, "hinge_offset": hinge_offset, "tip_loss": tip_loss}
             if theory == "strip" else {})
    label = equation_label(theory, **strip)
    top = ADVANCE_RATIO.maximum

    # the monodromy integrates the strip equation's exact coefficients, so the Fourier
    # series (used only by Hill) may be coarse during the scan
    coarse = {**strip, "tolerance": _SCAN_TOLERANCE} if strip else {}

    def system(mu: float, fine: bool = False):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RotorRandomWarning)
            return rotor_equation(lock_number, mu, theory,
                                  **(strip if fine else coarse)).to_periodic_system()

    def stable(mu: float) -> bool:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RotorRandomWarning)
            return is_stable(system(mu))

    def unstable_after(lo: float, step: float) -> tuple[float, float]:
        while True:
            hi = min(step(lo), top)
            if not stable(hi):
                return lo, hi
            if hi >= top:
                raise InputError(
                    f"lock_number = {lock_number!r}: {label} is stable up to advance ratio "
                    f"{top:g}, the limit of the advance ratio; no stability boundary found"
                )
            lo = hi

    if theory == "report":
        # eq. 3.1.1 as before issue 12 (same bracket, same bisection, same numbers)
        lo, hi = (0.0, min(float(upper), top)) if not stable(min(float(upper), top)) else (
            unstable_after(min(float(upper), top), lambda mu: 2 * mu))
    else:
        lo, hi = unstable_after(0.0, lambda mu: mu + BOUNDARY_SCAN_STEP)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    boundary = 0.5 * (lo + hi)
    multiplier = floquet_multipliers(system(hi))[0]
    hill = float("nan")
    if hill_check:
        hill = _hill_exponent(system(boundary, fine=True))
    return StabilityBoundary(boundary, equation=label, lock_number=LOCK_NUMBER.check(lock_number),
                             multiplier=multiplier, hill_exponent=hill)


def advance_ratio_sweep(
    lock_number: float,
    input_spectrum,
    advance_ratios: Sequence[float] | None = None,
    *,
    points: int = 25,
    methods: Sequence[str] = ANALYTIC_METHODS,
    theory: FlappingTheory = "report",
    reverse_flow: bool = True,
    progress: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """RMS flapping against advance ratio by each method, up to the stability boundary.

    Parameters
    ----------
    lock_number : float
        Lock number gamma.
    input_spectrum : rotorrandom.spectra.Spectrum
        Angle-of-attack (pitch input) spectrum (per rev).
    advance_ratios : sequence of float, optional
        Default: ``points`` values from 0 to 0.98 of the stability boundary.
    points : int
        Number of advance ratios when ``advance_ratios`` is None (else not used).
    methods : sequence of str
        Methods of :func:`flapping_variance`. For the strip equation ``"constant"``
        and ``"report"`` use its mean and first harmonics (see
        :class:`~rotorrandom.flapping.StripFlappingEquation`).
    theory : {"report", "strip"}
        Eq. 3.1.1 (default) or the strip-theory equation.
    reverse_flow : bool
        ``theory="strip"`` only.
    progress : callable, optional
        Called with a short message after each advance ratio.

    Returns
    -------
    xarray.Dataset
        ``rms(advance_ratio, method)``, ``variance_error(advance_ratio, method)``
        against the exact method, attrs ``stability_boundary``, ``equation`` (which
        equation the numbers belong to), ``crossing`` (the multiplier, +1 or -1).
    """
    theory = check_option("theory", theory, FlappingTheory)
    strip = {"reverse_flow": reverse_flow} if theory == "strip" else {}
    boundary = stability_boundary(lock_number, theory=theory, **strip)
    mus = (np.linspace(0, 0.98 * boundary, points) if advance_ratios is None
           else np.asarray(advance_ratios, float))
    variance = np.full((mus.size, len(methods)), np.nan)
    for i, mu in enumerate(mus):
        equation = rotor_equation(lock_number, mu, theory, **strip)
        for j, method in enumerate(methods):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RotorRandomWarning)
                variance[i, j] = float(flapping_variance(equation, input_spectrum,
                                                         method=method))
        if progress is not None:
            progress(f"{boundary.equation}: advance ratio {mu:.3f} done ({i + 1}/{mus.size})")
    ds = xr.Dataset(
        {"rms": (("advance_ratio", "method"), np.sqrt(np.where(variance > 0, variance, np.nan)),
                 {"units": "rad"}),
         "variance": (("advance_ratio", "method"), variance, {"units": units.power("rad", 2)})},
        coords={"advance_ratio": ("advance_ratio", mus, {"units": units.DIMENSIONLESS,
                                                         "long_name": "advance ratio mu"}),
                "method": list(methods)},
        attrs={"lock_number": float(lock_number), "stability_boundary": float(boundary),
               "equation": boundary.equation, "crossing": boundary.crossing},
    )
    if "harmonic" in methods:
        exact = ds["variance"].sel({"method": "harmonic"})
        ds["variance_error"] = ds["variance"] / exact - 1.0
        ds["variance_error"].attrs = {"units": units.DIMENSIONLESS,
                                      "long_name": "relative error against the exact variance"}
    return ds


#: The equations of the figure2 command's advance-ratio comparison: (theory, reverse flow).
COMPARED_EQUATIONS: tuple[tuple[str, bool], ...] = (("report", False), ("strip", True))


def advance_ratio_comparison(
    lock_number: float,
    input_spectrum,
    *,
    points: int = 25,
    methods: Sequence[str] = ANALYTIC_METHODS,
    progress: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """The sweep of eq. 3.1.1 and of strip theory with reverse flow, side by side.

    Each equation is swept from 0 to 0.98 of its own stability boundary
    (:func:`advance_ratio_sweep`), so the advance ratios differ: they are the
    coordinate ``advance_ratio(equation, point)``.

    Parameters
    ----------
    lock_number : float
    input_spectrum : rotorrandom.spectra.Spectrum
        Angle-of-attack (pitch input) spectrum, per rev.
    points : int
        Advance ratios per equation.
    methods : sequence of str
        Methods of :func:`flapping_variance`.
    progress : callable, optional

    Returns
    -------
    xarray.Dataset
        ``rms(equation, point, method)``, ``variance``, ``variance_error``,
        ``stability_boundary(equation)``, ``crossing(equation)`` (``"+1"``/``"-1"``);
        the ``equation`` coordinate holds the labels ``"eq. 3.1.1 (report)"`` and
        ``"strip theory, reverse flow"``.
    """
    sweeps = [advance_ratio_sweep(lock_number, input_spectrum, points=points, methods=methods,
                                  theory=theory, reverse_flow=reverse, progress=progress)
              for theory, reverse in COMPARED_EQUATIONS]
    labels = [sw.attrs["equation"] for sw in sweeps]
    stacked = xr.concat(
        [sw.rename({"advance_ratio": "point"}).assign_coords(
            point=("point", np.arange(sw.sizes["advance_ratio"]),
                   {"units": units.DIMENSIONLESS, "long_name": "index of the advance ratio"}),
            advance_ratio=("point", sw["advance_ratio"].values,
                           sw["advance_ratio"].attrs)) for sw in sweeps],
        dim=xr.DataArray(labels, dims="equation", name="equation"),
        combine_attrs="override",
    )
    stacked["stability_boundary"] = ("equation", [sw.attrs["stability_boundary"]
                                                  for sw in sweeps],
                                     {"units": units.DIMENSIONLESS,
                                      "long_name": "Floquet stability boundary (advance ratio)"})
    stacked["crossing"] = ("equation", [sw.attrs["crossing"] for sw in sweeps],
                           {"long_name": "Floquet multiplier that leaves the unit circle"})
    stacked.attrs = {"lock_number": float(lock_number),
                     "title": "RMS flapping against advance ratio: eq. 3.1.1 and strip theory",
                     "input": "uniform angle of attack (pitch input), two-sided spectrum",
                     "input_spectrum": repr(input_spectrum),
                     # the input's level at 0, two-sided [rad^2 per (rad/rev)] (figures say it)
                     "input_psd_at_zero": float(np.asarray(input_spectrum(0.0)))}
    if hasattr(input_spectrum, "bandwidth"):
        stacked.attrs["input_bandwidth"] = float(input_spectrum.bandwidth)
    return stacked
