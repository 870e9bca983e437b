"""Flapping PSD and variance by each method, one call (report Sections 3.2-3.3).

Methods (one vocabulary for :func:`flapping_psd` and :func:`flapping_variance`):

``"constant"``
    Eq. 3.2.3: periodic terms on the left neglected, input modulation kept,
    S = |H(w)|^2 [c3^2 Sa(w) + (a3^2/4)(Sa(w-1) + Sa(w+1))].
``"report"``
    Eq. 3.3.13 / B-2 solved as the sparse system B-3 (the report's method).
``"harmonic"``
    Exact: harmonic transfer functions of the periodic system (Wereley 1991);
    its variance is computed by the periodic Lyapunov equation, which equals the
    integral of the harmonic PSD.
``"simulation"``
    Monte Carlo with exact discretisation (:func:`rotorrandom.simulate`), with
    its confidence band.

Every method takes eq. 3.3.9 / 3.1.1 (:class:`FlappingEquation`) and the strip-theory
equation (:class:`~rotorrandom.flapping.StripFlappingEquation`). For the latter the
exact methods use its full coefficients (the Lyapunov covariance, the Monte Carlo and
the Floquet multipliers integrate the exact kinked functions; the harmonic PSD uses
their Fourier series to the equation's tolerance), while ``"constant"`` and
``"report"``, defined for coefficients with one harmonic, use its mean and first
harmonics (so drop e.g. the mu^2 sin 2psi spring term). The input spectrum's
``quantity_unit`` must suit the equation's input: ``"rad"`` (or a normalised ``"1"``)
for the pitch input, ``"1"`` (w / (Omega R)) for the gust input.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import InputError, UnstableSystemWarning, user_stacklevel
from rotorrandom.flapping.equation import FlappingEquation
from rotorrandom.flapping.report_method import solve_report_method
from rotorrandom.options import FlappingMethod, check_option
from rotorrandom.periodic import covariance, floquet_multipliers, harmonic_psd
from rotorrandom.simulation import simulate
from rotorrandom.spectra import Spectrum, modulated
from rotorrandom.threads import one_blas_thread

__all__ = [
    "REPORT_OMEGA_MAX",
    "FlappingVariance",
    "flapping_psd",
    "flapping_variance",
    "simulation_estimates",
]

def _check_equation(equation) -> FlappingEquation:
    if not isinstance(equation, FlappingEquation):
        raise InputError(
            f"equation = {equation!r}: allowed is a rotorrandom.FlappingEquation "
            "(see FlappingEquation.from_rotor)"
        )
    return equation


#: Last frequency of the eq. B-3 grid by default [per rev]. The flapping PSD decays like
#: w^-6 for a first-order input, so the neglected tail is ~4e-9 of the variance here.
REPORT_OMEGA_MAX = 24.0


#: Quantity units of an input spectrum that each input kind accepts: the pitch input is
#: an angle (a normalised, dimensionless test spectrum is also an angle in rad); the gust
#: input is the dimensionless gust ratio w / (Omega R), never an angle.
_INPUT_UNITS = {"pitch": ("rad", "1"), "gust": ("1",)}
_INPUT_CONVERSION = {"pitch": "rotorrandom.angle_of_attack_spectrum (eq. 3.1.2)",
                     "gust": "rotorrandom.flapping.gust_ratio_spectrum"}


def _check_spectrum(spectrum, equation: FlappingEquation | None = None):
    """The input spectrum must be a Spectrum in azimuth (per-rev) frequency, of the input's unit."""
    if not isinstance(spectrum, Spectrum):
        raise InputError(
            f"alpha_spectrum = {spectrum!r}: allowed is a rotorrandom.spectra.Spectrum "
            "(e.g. FirstOrder, Tabulated)"
        )
    if spectrum.frequency_unit != "per rev":
        raise InputError(
            f"alpha_spectrum has frequency_unit = {spectrum.frequency_unit!r}: the flapping "
            "equation is in azimuth time, so it must be 'per rev'; convert with "
            "spectrum.to_azimuth(rotor_speed) or rotorrandom.angle_of_attack_spectrum"
        )
    if equation is not None:
        kind = equation.input_kind
        unit = getattr(spectrum, "quantity_unit", "1")
        if unit not in _INPUT_UNITS[kind]:
            raise InputError(
                f"alpha_spectrum has quantity_unit = {unit!r}: the equation's input is "
                f"{kind!r}, allowed is quantity_unit in {list(_INPUT_UNITS[kind])}; convert a "
                f"gust velocity spectrum with {_INPUT_CONVERSION[kind]}"
            )
    return spectrum


def _check_omega(omega) -> np.ndarray:
    try:
        values = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        values = np.array([np.nan])
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise InputError(
            f"omega = {omega!r}: allowed is a non-empty 1-D array of finite frequencies [per rev]"
        )
    return values


def modulated_input(equation: FlappingEquation, alpha_spectrum):
    """Time-averaged spectrum of (c3 + a3 sin(t + th3)) alpha(t), eq. 2.3.6 / A-3."""
    return modulated(alpha_spectrum, equation.input_modulation())


def constant_psd(equation: FlappingEquation, alpha_spectrum, omega: np.ndarray) -> np.ndarray:
    """Eq. 3.2.3: |H(w)|^2 times the modulated input spectrum (eq. A-3)."""
    rhs = modulated_input(equation, alpha_spectrum)
    return np.abs(equation.constant_transfer(omega)) ** 2 * rhs(omega)


def _dataarray(values, omega, method: str, **attrs) -> xr.DataArray:
    return xr.DataArray(
        values,
        coords={"omega": ("omega", omega, units.frequency_attrs("per rev"))},
        dims="omega",
        name="flapping_psd",
        attrs={
            **units.spectrum_attrs("rad", "per rev",
                                   long_name="time-averaged PSD of flapping angle beta"),
            "method": method,
            **attrs,
        },
    )


@one_blas_thread()
def flapping_psd(
    equation: FlappingEquation,
    alpha_spectrum,
    omega,
    method: FlappingMethod = "harmonic",
    *,
    points_per_rev: int = 64,
    omega_max: float | None = None,
    harmonics: int | None = None,
    realizations: int = 200,
    revolutions: int = 400,
    steps_per_rev: int = 64,
    rng=None,
) -> xr.DataArray:
    """Time-averaged PSD of the flapping angle by the chosen method.

    Parameters
    ----------
    equation : FlappingEquation
        Eq. 3.3.9 (or eq. 3.1.1 via :meth:`FlappingEquation.from_rotor`).
    alpha_spectrum : rotorrandom.spectra.Spectrum
        Two-sided spectrum of the angle-of-attack input, in per-rev frequency.
    omega : array_like
        Frequencies [per rev] at which to return the PSD.
    method : {"constant", "report", "harmonic", "simulation"}
        See the module docstring.
    points_per_rev : int
        ``"report"`` only: grid points per 1/rev of eq. B-3 (dw = 1/n).
    omega_max : float, optional
        ``"report"`` only: last grid frequency; default
        max(:data:`REPORT_OMEGA_MAX`, 2 max|omega| + 2).
    harmonics : int, optional
        ``"harmonic"`` only: truncation +-N; chosen automatically when None.
    realizations, revolutions, steps_per_rev, rng
        ``"simulation"`` only: ensemble size, record length, time step and seed.

    Returns
    -------
    xarray.DataArray
        Two-sided PSD over ``omega`` [per rev] with attrs ``method``, ``sides``,
        ``frequency_unit``; ``"report"`` adds ``negative_values`` and
        ``residual``; ``"simulation"`` adds coordinates ``lower`` and ``upper``
        (95 % confidence band).
    """
    equation = _check_equation(equation)
    alpha_spectrum = _check_spectrum(alpha_spectrum, equation)
    method = check_option("method", method, FlappingMethod)
    omega = _check_omega(omega)
    if method in ("constant", "report"):
        _warn_if_unstable(equation, method)
    if method == "constant":
        return _dataarray(constant_psd(equation, alpha_spectrum, omega), omega, method)
    if method == "report":
        top = (omega_max if omega_max is not None
               else max(REPORT_OMEGA_MAX, 2 * np.max(np.abs(omega)) + 2))
        solution = solve_report_method(
            equation,
            modulated_input(equation, alpha_spectrum),
            points_per_rev=points_per_rev,
            omega_max=top,
        )
        values = solution(omega)
        return _dataarray(
            values,
            omega,
            method,
            points_per_rev=solution.points_per_rev,
            omega_max=float(solution.omega[-1]),
            negative_values=solution.negative_values,
            minimum_value=float(solution.psd.min()),
            residual=solution.residual,
        )
    if method == "harmonic":
        system = equation.to_periodic_system()
        psd = harmonic_psd(system, alpha_spectrum, omega, harmonics=harmonics,
                           **_harmonic_options(equation, system))
        return _dataarray(np.asarray(psd.values).real, omega, method, **_plain(psd.attrs))
    psd, _ = simulation_estimates(
        equation, alpha_spectrum, omega, realizations=realizations, revolutions=revolutions,
        steps_per_rev=steps_per_rev, rng=rng,
    )
    return psd


def _warn_if_unstable(equation: FlappingEquation, method: str) -> None:
    """Warn when an approximate method is asked about an unstable periodic equation.

    Eq. 3.2.3 ("constant") and eq. 3.3.13 ("report") return numbers for any
    coefficients, but beyond the Floquet stability boundary of the periodic
    equation no stationary response exists (issue 15). The exact methods raise
    :class:`~rotorrandom.errors.UnstableSystemError` there.
    """
    if equation.is_constant:
        return
    multipliers = floquet_multipliers(equation)
    largest = float(np.abs(multipliers).max())
    if largest >= 1.0 - 1e-10:
        warnings.warn(
            f"method = {method!r}: the periodic flapping equation is unstable (largest Floquet "
            f"multiplier modulus {largest:.6g} >= 1), so no stationary response exists; the "
            "approximation's numbers do not describe the rotor",
            UnstableSystemWarning,
            stacklevel=user_stacklevel(),
        )


def _harmonic_options(equation: FlappingEquation, system) -> dict:
    """Automatic Hill truncation of a strip equation: to its coefficients' tolerance.

    The coefficients of a strip equation are a truncated Fourier series (K harmonics,
    sup-norm error ``equation.tolerance``), so the harmonic PSD cannot be more accurate
    than that tolerance: the Hill truncation is refined (N = 2K, 4K, ...) to
    ``max(tolerance, 1e-8)`` and up to 8K harmonics. The report's form keeps the
    defaults of :func:`rotorrandom.periodic.harmonic_psd`.
    """
    if equation.theory != "strip":
        return {}
    return {"rtol": max(equation.tolerance, 1e-8), "max_harmonics": max(64, 8 * system.harmonics)}


def _plain(attrs: dict) -> dict:
    skip = {"method", "sides", "frequency_unit", "units", "long_name"}
    return {k: v for k, v in attrs.items() if k not in skip}


@dataclass(frozen=True)
class FlappingVariance:
    """Variance of the flapping angle: time average and its variation over azimuth.

    ``float(result)`` is the time-averaged variance.

    Attributes
    ----------
    mean : float
        Time-averaged variance of beta [rad^2].
    by_azimuth : xarray.DataArray or None
        Variance of beta against azimuth (exact methods only).
    state_covariance : xarray.DataArray or None
        Covariance of [beta, beta'] against azimuth (exact methods only), for
        crossing rates.
    method : str
    standard_error : float
        Sampling standard error (``"simulation"``), else 0.
    """

    mean: float
    by_azimuth: xr.DataArray | None
    state_covariance: xr.DataArray | None
    method: str
    standard_error: float = 0.0

    def __float__(self) -> float:
        return float(self.mean)

    @property
    def rms(self) -> float:
        """Time-averaged RMS flapping, sqrt of :attr:`mean` [rad]."""
        return float(np.sqrt(self.mean))


@one_blas_thread()
def flapping_variance(
    equation: FlappingEquation,
    alpha_spectrum,
    method: FlappingMethod = "harmonic",
    *,
    azimuth_steps: int = 128,
    points_per_rev: int = 64,
    realizations: int = 200,
    revolutions: int = 400,
    steps_per_rev: int = 64,
    rng=None,
) -> FlappingVariance:
    """Time-averaged variance of the flapping angle (eq. 2.1.14 applied to beta).

    Parameters
    ----------
    equation : FlappingEquation
    alpha_spectrum : rotorrandom.spectra.Spectrum
        Two-sided input spectrum in per-rev frequency. ``"harmonic"`` and
        ``"simulation"`` need its shaping filter (a rational spectrum).
    method : {"constant", "report", "harmonic", "simulation"}
        ``"harmonic"`` (exact, default): periodic Lyapunov equation for the
        system with the input's shaping filter in series; it equals the integral
        of the harmonic-transfer PSD and also gives the variance over azimuth.
        ``"constant"``: adaptive quadrature of eq. 3.2.3 over all frequencies.
        ``"report"``: trapezoidal integral of the B-3 solution on its grid
        (0 to :data:`REPORT_OMEGA_MAX`, the same grid as :func:`flapping_psd`'s default).
        ``"simulation"``: ensemble time average, with its standard error.
    azimuth_steps : int
        ``"harmonic"`` only: azimuth points over the revolution.
    points_per_rev : int
        ``"report"`` only: grid points per 1/rev of eq. B-3 (dw = 1/n).
    realizations, revolutions, steps_per_rev : int
        ``"simulation"`` only: ensemble size, record length [rev] and time steps per
        revolution (see :func:`simulation_estimates`).
    rng : int, numpy.random.SeedSequence or Generator, optional
        ``"simulation"`` only: the randomness argument (STYLE item 12).

    Returns
    -------
    FlappingVariance
        Time-averaged variance [rad^2] and, as the method gives them, its variation
        over azimuth and its standard error.
    """
    equation = _check_equation(equation)
    alpha_spectrum = _check_spectrum(alpha_spectrum, equation)
    method = check_option("method", method, FlappingMethod)
    if method in ("constant", "report"):
        _warn_if_unstable(equation, method)
    if method == "constant":
        return FlappingVariance(_constant_variance(equation, alpha_spectrum), None, None, method)
    if method == "report":
        solution = solve_report_method(
            equation,
            modulated_input(equation, alpha_spectrum),
            points_per_rev=points_per_rev,
            omega_max=REPORT_OMEGA_MAX,
        )
        return FlappingVariance(solution.variance(), None, None, method)
    if method == "harmonic":
        system = equation.to_periodic_system().series([alpha_spectrum.shaping_filter()])
        cov = covariance(system, steps=azimuth_steps)
        states = cov["state_covariance"].isel(state=slice(0, 2), state2=slice(0, 2))
        return FlappingVariance(
            float(cov["mean_output_variance"].values.ravel()[0]),
            cov["output_variance"].isel(output=0, drop=True),
            states,
            method,
        )
    _, variance = simulation_estimates(
        equation, alpha_spectrum, None, realizations=realizations, revolutions=revolutions,
        steps_per_rev=steps_per_rev, rng=rng,
    )
    return variance


@one_blas_thread()
def simulation_estimates(
    equation: FlappingEquation,
    alpha_spectrum,
    omega=None,
    *,
    realizations: int = 200,
    revolutions: int = 400,
    steps_per_rev: int = 64,
    rng=None,
) -> tuple[xr.DataArray | None, FlappingVariance]:
    """PSD and variance of flapping from one Monte Carlo ensemble (method ``"simulation"``).

    The flapping system with the input's shaping filter in series is stepped by its
    exact discretisation (:func:`rotorrandom.simulate`), from the stationary
    covariance, so there is no transient and no time-step error: only sampling error.

    Parameters
    ----------
    equation : FlappingEquation
    alpha_spectrum : rotorrandom.spectra.Spectrum
        Rational, per-rev spectrum of the input.
    omega : array_like, optional
        Frequencies for the PSD (interpolated from the Welch grid; NaN beyond it).
        None: no PSD.
    realizations, revolutions, steps_per_rev : int
        Ensemble size, record length and steps per revolution.
    rng : int, numpy.random.SeedSequence or Generator, optional

    Returns
    -------
    psd : xarray.DataArray or None
        With coordinates ``lower``/``upper`` (95 %: +-1.96 standard errors from the
        ensemble spread; Welch resolution bias is not in the band).
    variance : FlappingVariance
        Time-averaged variance, its standard error and the variance by azimuth.
    """
    equation = _check_equation(equation)
    alpha_spectrum = _check_spectrum(alpha_spectrum, equation)
    result = simulate(
        equation.to_periodic_system(),
        inputs=[alpha_spectrum],
        revolutions=revolutions,
        realizations=realizations,
        steps_per_rev=steps_per_rev,
        rng=rng,
    )
    se = result.get("variance_standard_error")
    by_azimuth = result.get("variance_by_azimuth")
    variance = FlappingVariance(
        float(result["variance"].values.ravel()[0]),
        by_azimuth.squeeze(drop=True) if by_azimuth is not None else None,
        None,
        "simulation",
        float(se.values.ravel()[0]) if se is not None else 0.0,
    )
    if omega is None:
        return None, variance
    omega = _check_omega(omega)
    psd = result["psd"].squeeze(drop=True)
    grid = psd["omega"].values

    def on_omega(values):
        # outside the Welch grid (beyond Nyquist) the simulation says nothing: NaN
        return np.interp(np.abs(omega), grid, values, left=np.nan, right=np.nan)

    values = on_omega(psd.values)
    out = _dataarray(values, omega, "simulation", realizations=realizations,
                     revolutions=revolutions, steps_per_rev=steps_per_rev)
    if "psd_standard_error" in result:
        half = 1.96 * on_omega(result["psd_standard_error"].squeeze(drop=True).values)
        out = out.assign_coords(lower=("omega", values - half), upper=("omega", values + half))
    return out, variance


def _constant_variance(equation: FlappingEquation, alpha_spectrum) -> float:
    """Adaptive quadrature of eq. 3.2.3 on [0, inf) (even integrand), epsrel 1e-11 per piece."""

    def integrand(w: float) -> float:
        return float(constant_psd(equation, alpha_spectrum, np.array([w]))[0])

    import scipy.integrate  # here: its import (0.3 s) is waste for most commands

    peak = np.sqrt(max(equation.c2, 1e-12))
    pieces = [(0.0, 1.0), (1.0, peak + 2.0)] if peak + 2.0 > 1.0 else [(0.0, 1.0)]
    total = 0.0
    for lo, hi in pieces:
        total += scipy.integrate.quad(integrand, lo, hi, epsabs=0, epsrel=1e-11, limit=400)[0]
    total += scipy.integrate.quad(
        integrand, pieces[-1][1], np.inf, epsabs=0, epsrel=1e-11, limit=400
    )[0]
    return 2.0 * total
