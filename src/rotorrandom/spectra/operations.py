"""Operations on spectra: periodic modulation (eq. A-3), linear response (eq. 2.2.5),
and conversions to and from one-sided spectra per Hz."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import InputError
from rotorrandom.options import FrequencyUnit, TailRule
from rotorrandom.quantities import check_number
from rotorrandom.spectra._checks import _frequency_label, _omega_array
from rotorrandom.spectra.base import Spectrum, _DerivedSpectrum, _rational_moment
from rotorrandom.spectra.conventions import apply_psd_convention, cyclic_factor
from rotorrandom.spectra.filters import ShapingFilter, _series_state_space
from rotorrandom.spectra.models import Tabulated


# ------------------------------------------------------------------ modulation A-3
def _fourier_dict(coefficients: object) -> dict[int, complex]:
    if isinstance(coefficients, dict):
        out: dict[int, complex] = {}
        for key, v in coefficients.items():
            if isinstance(key, bool) or not isinstance(key, int | np.integer | float | np.floating):
                raise InputError(
                    f"fourier_coefficients key {key!r}: allowed is an integer harmonic number k "
                    "(the coefficient of exp(i k w0 t))"
                )
            if not float(key).is_integer():
                raise InputError(
                    f"fourier_coefficients key {key!r}: allowed is an integer harmonic number k; "
                    "a periodic modulation has only whole multiples of its fundamental (for "
                    "another period, give fundamental=)"
                )
            k = int(key)
            if k in out:
                raise InputError(
                    f"fourier_coefficients key {key!r}: harmonic {k} is given twice"
                )
            try:
                out[k] = complex(v)
            except (TypeError, ValueError) as exc:
                raise InputError(
                    f"fourier_coefficients[{key!r}] = {v!r}: allowed is a number"
                ) from exc
    else:
        arr = np.asarray(coefficients, dtype=complex).reshape(-1)
        if arr.size % 2 != 1:
            raise InputError(
                f"fourier_coefficients: an array must have odd length 2K+1 (k = -K..K); got "
                f"{arr.size}"
            )
        kmax = arr.size // 2
        out = {k - kmax: complex(v) for k, v in enumerate(arr)}
    for k, v in out.items():
        if not (math.isfinite(v.real) and math.isfinite(v.imag)):
            raise InputError(f"fourier_coefficients[{k}] = {v!r}: allowed is a finite number")
        if not np.isclose(out.get(-k, 0.0), v.conjugate(), rtol=1e-12, atol=1e-14 * abs(v)):
            raise InputError(
                f"fourier_coefficients: c[{-k}] must be conj(c[{k}]) (a real modulation A(t)); "
                f"got c[{k}]={v!r}, c[{-k}]={out.get(-k, 0.0)!r}"
            )
    return out


class ModulatedSpectrum(_DerivedSpectrum):
    """Time-averaged PSD of ``x(t) A(t)``, ``A = sum_k c_k exp(i k w0 t)`` (eq. A-3).

    Made by :func:`modulated`.

    Parameters
    ----------
    spectrum : Spectrum
        PSD of ``x``.
    coefficients : dict
        ``{k: c_k}``, conjugate-symmetric.
    fundamental : float
        ``w0``.
    """

    def __init__(self, spectrum: Spectrum, coefficients: dict[int, complex], fundamental: float):
        super().__init__(spectrum, is_rational=False)  # cyclostationary: no shaping filter
        self.fundamental = check_number("fundamental", fundamental, minimum=0.0, minimum_open=True)
        self.weights = {k: abs(c) ** 2 for k, c in coefficients.items() if c != 0}

    def __repr__(self) -> str:
        return f"modulated({self.base!r}, harmonics={sorted(self.weights)})"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return sum(
            (g * self.base(w - k * self.fundamental) for k, g in self.weights.items()),
            np.zeros_like(w),
        )

    def _breakpoints(self) -> tuple[float, ...]:
        w0 = self.fundamental
        return tuple(
            abs(s * p + k * w0)
            for k in self.weights
            for p in (0.0, *self.base._breakpoints())
            for s in (1, -1)
        )

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        # even integer moments: int (u + k w0)^n S(u) du = sum_j C(n, j)(k w0)^(n-j) m_j,
        # odd j vanish because S is even
        if cutoff is not None or order != int(order) or int(order) % 2:
            return None
        n = int(order)
        base = {j: self.base.moment(j) for j in range(0, n + 1, 2)}
        return sum(
            g * math.comb(n, j) * (k * self.fundamental) ** (n - j) * base[j]
            for k, g in self.weights.items()
            for j in base
        )

    def shaping_filter(self) -> ShapingFilter:
        """Not provided: ``x(t) A(t)`` is cyclostationary, not the output of a filter."""
        raise InputError(
            f"{self!r} is a time-averaged spectrum of a cyclostationary process; drive a "
            "periodic system with the base spectrum's filter instead"
        )


def modulated(
    spectrum: Spectrum, fourier_coefficients: object, fundamental: float = 1.0
) -> Spectrum:
    """Time-averaged PSD of a stationary process times a periodic function (eq. A-3).

    ``y(t) = x(t) A(t)`` with ``A(t) = sum_k c_k exp(i k w0 t)`` real; then
    ``S_y(omega) = sum_k |c_k|^2 S_x(omega - k w0)``. For ``A = cos(w0 t)`` this is
    eq. 2.3.6, ``(S_x(omega - w0) + S_x(omega + w0)) / 4``.

    Parameters
    ----------
    spectrum : Spectrum
        PSD of the stationary process ``x``.
    fourier_coefficients : dict or array_like
        ``{k: c_k}`` or an array of length ``2K+1`` for ``k = -K..K``; must satisfy
        ``c_{-k} = conj(c_k)``.
    fundamental : float
        ``w0`` in the spectrum's frequency unit (default 1: once per rev).

    Returns
    -------
    Spectrum
        Variance ``sum |c_k|^2 sigma_x^2``; even moments exact. It has no shaping
        filter: ``y`` is cyclostationary. Rice's formulas applied to this averaged
        spectrum are not the time-averaged crossing rate of ``y`` (that needs the
        azimuth-dependent covariance, as in ``rotorrandom.flapping``).
    """
    if not isinstance(spectrum, Spectrum):
        raise InputError(f"spectrum must be a Spectrum; got {type(spectrum).__name__}")
    return ModulatedSpectrum(spectrum, _fourier_dict(fourier_coefficients), fundamental)


# ------------------------------------------------------------------ linear response
class ResponseSpectrum(_DerivedSpectrum):
    """``S_y = |H(omega)|^2 S_x(omega)`` of a constant-parameter linear system (eq. 2.2.5).

    Made by :func:`response_spectrum`.

    Parameters
    ----------
    transfer : callable
        ``omega -> H(omega)``.
    spectrum : Spectrum
        Input PSD.
    state_space : tuple or None
        ``(a, b, c, d)`` when the system is given in state space (exact moments).
    quantity_unit : str
        Unit of the output.
    transfer_decay : float
        High-frequency slope of ``|H|`` for a callable.
    """

    def __init__(
        self,
        transfer: Callable[[np.ndarray], np.ndarray],
        spectrum: Spectrum,
        state_space: tuple | None,
        quantity_unit: str,
        transfer_decay: float = 0.0,
    ):
        super().__init__(
            spectrum,
            quantity_unit=quantity_unit,
            is_rational=state_space is not None and spectrum.is_rational,
        )
        self.transfer = transfer
        self.state_space = state_space
        self.decay = spectrum.decay + 2.0 * transfer_decay
        if self.is_rational:
            self.decay = 2.0 * self.shaping_filter().relative_degree()

    def __repr__(self) -> str:
        return f"response_spectrum(..., {self.base!r})"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return np.abs(np.asarray(self.transfer(w))) ** 2 * self.base._evaluate(w)

    def _breakpoints(self) -> tuple[float, ...]:
        return self.base._breakpoints()

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        return _rational_moment(self.shaping_filter(), order, cutoff) if self.is_rational else None

    def shaping_filter(self) -> ShapingFilter:
        """Series connection of the input's filter and the system (exact, rational case).

        Returns
        -------
        ShapingFilter
            States ``[system; input filter]``.
        """
        if not self.is_rational:
            raise InputError(f"{self!r}: needs a state-space system and a rational input")
        return _series_state_space(self.state_space, self.base.shaping_filter())


def response_spectrum(
    transfer_function: Callable[[np.ndarray], np.ndarray] | tuple,
    spectrum: Spectrum,
    quantity_unit: str = "1",
    transfer_decay: float = 0.0,
) -> Spectrum:
    """Output spectrum of a constant-parameter linear system (eq. 2.2.5, 2.2.6).

    Parameters
    ----------
    transfer_function : callable or (a, b, c, d)
        Either ``H(omega) -> complex array`` (moments by quadrature; ``H`` assumed
        bounded at high frequency), or a SISO state-space tuple in the spectrum's time
        unit (then the variance is exact by Lyapunov on the series connection).
    spectrum : Spectrum
        Input PSD ``S_x``.
    quantity_unit : str
        Unit of the output, for labels.
    transfer_decay : float
        For a callable ``H``: its high-frequency slope, ``|H| ~ omega^-transfer_decay``
        (0 = bounded), which decides which moments are infinite. Ignored for state space
        (the relative degree is computed).

    Returns
    -------
    Spectrum
        ``|H|^2 S_x``; its :meth:`~Spectrum.variance` is eq. 2.2.6.
    """
    if not isinstance(spectrum, Spectrum):
        raise InputError(f"spectrum must be a Spectrum; got {type(spectrum).__name__}")
    if isinstance(transfer_function, tuple):
        if len(transfer_function) != 4:
            raise InputError("transfer_function: a state-space tuple must be (a, b, c, d)")
        a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in transfer_function)
        system = ShapingFilter(a, b, c, d, spectrum.frequency_unit)  # validates SISO shapes
        return ResponseSpectrum(system.transfer, spectrum, (a, b, c, d), quantity_unit)
    if not callable(transfer_function):
        raise InputError("transfer_function must be callable omega -> H or an (a, b, c, d) tuple")
    slope = check_number("transfer_decay", transfer_decay, minimum=0.0)
    return ResponseSpectrum(transfer_function, spectrum, None, quantity_unit, slope)


# ------------------------------------------------------------------ conventions
def to_one_sided_hz(spectrum: Spectrum | xr.DataArray, frequency: object = None) -> xr.DataArray:
    """One-sided PSD per cyclic frequency: ``G(f) = 4 pi S(2 pi f)`` for ``f >= 0``.

    That is per Hz for a spectrum in rad/s. In azimuth time (per rev) the cyclic
    frequency in cycles/rev equals the angular one (n rad per rad of azimuth is n
    cycles per rev), so there ``G(f) = 2 S(f)``
    (:func:`rotorrandom.spectra.conventions.cyclic_factor`). Before issue 16 the
    per-rev branch used ``4 pi S(2 pi f)``, which put the frequency 2 pi too low.
    ``integral_0^inf G df = integral_-inf^inf S d omega``: the variance is kept.
    This is the convention of ``scipy.signal.welch`` (``scaling="density"``,
    one-sided), FLife's ``SpectralData`` and Nastran PSD tables (per Hz). Note that
    ``welch`` leaves its DC (and even-length Nyquist) bin undoubled; as a density
    value at a single frequency this makes no difference to integrals over bands.

    Parameters
    ----------
    spectrum : Spectrum or xarray.DataArray
        A Spectrum (then ``frequency`` is required), or a two-sided DataArray over
        ``omega`` with ``attrs["sides"] == "two"`` (negative omega dropped).
    frequency : array_like, optional
        Cyclic frequencies ``f >= 0`` (Hz for rad/s spectra, cycles/rev for per rev).

    Returns
    -------
    xarray.DataArray
        Over ``frequency`` with attrs ``sides="one"``, ``frequency_unit``.
    """
    if isinstance(spectrum, Spectrum):
        if frequency is None:
            raise InputError("frequency is required when converting a Spectrum")
        f = _omega_array(frequency, "frequency").reshape(-1)
        unit, qunit = spectrum.frequency_unit, spectrum.quantity_unit
        k = cyclic_factor(unit)  # f = k omega, G = 2 S / k (spectra.conventions)
        values = (2.0 / k) * spectrum(f / k)
    elif isinstance(spectrum, xr.DataArray):
        if spectrum.attrs.get("sides") != "two" or "omega" not in spectrum.dims:
            raise InputError("spectrum: a DataArray must be two-sided over 'omega'")
        # one conversion for a result and a DataArray (issue 16): keeps the quantity
        # unit (Pa2/(rad s-1) becomes Pa2/Hz) and converts lower/upper bounds with it
        return apply_psd_convention(spectrum, "one-sided-hz")
    else:
        raise InputError(f"spectrum must be a Spectrum or DataArray; got {type(spectrum).__name__}")
    if np.any(f < 0):
        raise InputError("frequency must be >= 0 for a one-sided spectrum")
    cyc = _frequency_label(unit)
    return xr.DataArray(
        values,
        dims=("frequency",),
        coords={"frequency": ("frequency", f, units.frequency_attrs(cyc))},
        name="psd",
        attrs=units.spectrum_attrs(qunit, cyc, sides="one", long_name=(
            "one-sided power spectral density per cyclic frequency")),
    )


def from_one_sided_hz(
    frequency: object,
    values: object,
    frequency_unit: FrequencyUnit = "rad/s",
    tail: TailRule = "zero",
    quantity_unit: str = "1",
) -> Tabulated:
    """A :class:`Tabulated` two-sided omega spectrum from a one-sided table per Hz.

    Inverse of :func:`to_one_sided_hz`: ``S(omega) = G(omega / 2 pi) / (4 pi)`` per
    Hz, and ``S(nu) = G(nu) / 2`` per cycle/rev (``frequency_unit="per rev"``).

    Parameters
    ----------
    frequency : array_like
        Cyclic frequencies ``f >= 0``, strictly increasing (Hz, or cycles/rev when
        ``frequency_unit="per rev"``).
    values : array_like
        One-sided PSD ``G(f)``.
    frequency_unit : {"rad/s", "per rev"}
        Angular unit of the result.
    tail : {"zero", "power"}
        Extension beyond the last point (see :class:`Tabulated`).
    quantity_unit : str
        Unit of the random quantity.

    Returns
    -------
    Tabulated
    """
    f = np.asarray(frequency, dtype=float)
    if f.size and np.nanmin(f) < 0:
        raise InputError("frequency must be >= 0 for a one-sided table")
    g = np.asarray(values, dtype=float)
    k = cyclic_factor(frequency_unit)
    return Tabulated(
        f / k,
        g * k / 2.0,
        tail=tail,
        frequency_unit=frequency_unit,
        quantity_unit=quantity_unit,
    )
