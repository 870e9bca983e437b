"""The :class:`Spectrum` base class, filter spectra, and the algebra of spectra."""

from __future__ import annotations

import itertools
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence

import numpy as np
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import ConvergenceError, InputError
from rotorrandom.quantities import check_number
from rotorrandom.spectra._checks import QUAD_RTOL, _omega_array
from rotorrandom.spectra.filters import ShapingFilter, _spectral_factor


# --------------------------------------------------------------------------- base
class Spectrum(ABC):
    """A two-sided PSD in angular frequency, even in omega.

    Subclasses implement ``_evaluate(w)`` for ``w >= 0`` and set ``frequency_unit``,
    ``quantity_unit`` and ``decay`` (``S ~ omega^-decay`` for large omega, ``inf``
    for band-limited spectra), and may provide exact moments.

    Attributes
    ----------
    frequency_unit : {"per rev", "rad/s"}
    sides : str
        Always ``"two"``.
    is_rational : bool
        True when :meth:`shaping_filter` is an exact finite realisation.
    quantity_unit : str
        Unit of the random quantity (``"m/s"`` for a gust velocity, ``"rad"``, ``"1"``).
    """

    sides: str = "two"
    is_rational: bool = False
    frequency_unit: str = "per rev"
    quantity_unit: str = "1"
    decay: float = math.inf

    # -- evaluation
    @abstractmethod
    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        """PSD at ``w >= 0`` (array)."""

    def __call__(self, omega: object) -> np.ndarray:
        """Two-sided PSD at angular frequencies ``omega`` (any shape; even in omega)."""
        w = _omega_array(omega)
        return np.asarray(self._evaluate(np.abs(w)), dtype=float)

    @property
    def name(self) -> str:
        """Short description used in messages and attrs."""
        return type(self).__name__

    @property
    def units(self) -> str:
        """Units of the PSD values."""
        return units.spectrum(self.quantity_unit, self.frequency_unit)

    # -- moments
    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        """Closed-form moment, or None to fall back on quadrature."""
        return None

    def _breakpoints(self) -> tuple[float, ...]:
        """Frequencies where the PSD has kinks (helps quadrature)."""
        return ()

    def moment(self, order: float, cutoff: float | None = None) -> float:
        """Spectral moment ``m_k = integral |omega|^k S(omega) d omega`` over all omega.

        ``m_0`` is the variance (eq. 2.1.14), ``m_2`` the derivative variance
        (eq. 2.1.15). Closed forms are used where they exist; otherwise
        ``scipy.integrate.quad`` on ``[0, cutoff]`` or on the mapped half line
        ``[0, inf)`` (QUADPACK QAGI), with relative error ``QUAD_RTOL`` demanded;
        :class:`~rotorrandom.errors.ConvergenceError` is raised if quad's own error
        estimate exceeds ``1000 QUAD_RTOL`` of the value.

        Parameters
        ----------
        order : float
            ``k >= 0``.
        cutoff : float, optional
            If given, integrate only over ``|omega| <= cutoff`` (a band-limited
            moment, as used with measured spectra).

        Returns
        -------
        float
            ``inf`` when the moment diverges (``k >= decay - 1`` without cutoff),
            e.g. ``m_2`` of the first-order and Dryden spectra.
        """
        return self.moment_estimate(order, cutoff)[0]

    def moment_estimate(self, order: float, cutoff: float | None = None) -> tuple[float, float]:
        """Spectral moment and an estimate of its absolute error.

        Parameters
        ----------
        order : float
            ``k >= 0``.
        cutoff : float, optional
            Band limit ``|omega| <= cutoff``.

        Returns
        -------
        (float, float)
            ``(m_k, error)``: ``error`` is 0 for closed forms and divergent moments
            (``inf``), else twice the sum of ``scipy.integrate.quad``'s error estimates.
        """
        k, cutoff = _moment_arguments(order, cutoff)
        if cutoff is None and k >= self.decay - 1.0:
            return math.inf, 0.0
        exact = self._exact_moment(k, cutoff)
        if exact is not None:
            return float(exact), 0.0
        return _quad_moment(self._evaluate, k, cutoff, self._breakpoints(), self.name)

    def variance(self) -> float:
        """Variance ``sigma^2 = integral S d omega`` over all omega (eq. 2.1.14).

        Returns
        -------
        float
        """
        return self.moment(0)

    # -- realisation
    def shaping_filter(self) -> ShapingFilter:
        """State-space filter driven by unit white noise whose output has this PSD."""
        raise InputError(f"{self.name} has no finite rational shaping filter")

    # -- labelled output
    def to_dataarray(self, omega: object) -> xr.DataArray:
        """The PSD on ``omega`` as a labelled array.

        Parameters
        ----------
        omega : array_like
            Angular frequencies (flattened).

        Returns
        -------
        xarray.DataArray
            Over ``omega``, attrs ``sides="two"``, ``frequency_unit``, ``units``.
        """
        w = _omega_array(omega).reshape(-1)
        return xr.DataArray(
            self(w),
            dims=("omega",),
            coords={"omega": ("omega", w, units.frequency_attrs(self.frequency_unit))},
            name="psd",
            attrs={
                **units.spectrum_attrs(self.quantity_unit, self.frequency_unit, long_name=(
                    "two-sided power spectral density in angular frequency")),
                "quantity_unit": self.quantity_unit,
                "spectrum": repr(self),
            },
        )

    # -- algebra
    def __add__(self, other: object) -> Spectrum:
        if isinstance(other, int | float) and other == 0:
            return self
        if not isinstance(other, Spectrum):
            return NotImplemented
        return SumSpectrum([self, other])

    __radd__ = __add__

    def __mul__(self, factor: object) -> Spectrum:
        if not isinstance(factor, int | float | np.floating | np.integer):
            return NotImplemented
        return ScaledSpectrum(self, float(factor))

    __rmul__ = __mul__

    def to_azimuth(self, rotor_speed: float) -> Spectrum:
        """The spectrum in azimuth frequency: ``S_psi(nu) = Omega S(Omega nu)``.

        ``nu`` in per rev (``omega = Omega nu``); the variance is unchanged.

        Parameters
        ----------
        rotor_speed : float
            ``Omega`` [rad/s]; the spectrum must be in rad/s.

        Returns
        -------
        Spectrum
        """
        return AzimuthSpectrum(self, rotor_speed)


def _moment_arguments(order: object, cutoff: object) -> tuple[float, float | None]:
    """The checked order ``k >= 0`` and band limit ``cutoff > 0`` (or None) of a moment."""
    k = check_number("order", order, minimum=0.0)
    if cutoff is None:
        return k, None
    return k, check_number("cutoff", cutoff, minimum=0.0, minimum_open=True)


def _quad_moment(
    evaluate: Callable[[np.ndarray], np.ndarray],
    order: float,
    cutoff: float | None,
    breakpoints: Sequence[float],
    name: str,
) -> tuple[float, float]:
    def integrand(w: float) -> float:
        return float(w**order * evaluate(np.array([w]))[0]) if w > 0 or order == 0 else 0.0

    upper = math.inf if cutoff is None else cutoff
    pts = sorted(p for p in breakpoints if 0 < p < upper)
    import scipy.integrate  # here: its import (0.3 s, scipy.optimize and .special with it)
    # is waste for the commands that never integrate a spectrum numerically

    total, error = 0.0, 0.0
    edges = [0.0, *pts, upper]
    for lo, hi in itertools.pairwise(edges):
        val, err = scipy.integrate.quad(integrand, lo, hi, epsabs=0.0, epsrel=QUAD_RTOL, limit=500)
        total += val
        error += err
    if not error <= 1e3 * QUAD_RTOL * abs(total) + 1e-300:
        raise ConvergenceError(
            f"moment of order {order} of {name}: quadrature error estimate {error:.3g} "
            f"exceeds the tolerance for the value {total:.6g}"
        )
    return 2.0 * total, 2.0 * error


# --------------------------------------------------------------------------- models
class FilterSpectrum(Spectrum):
    """The spectrum of a :class:`ShapingFilter`'s output: ``|H|^2 / (2 pi)``.

    Even moments are exact from Lyapunov equations of derivative filters; odd ones
    by quadrature.

    Parameters
    ----------
    filter : ShapingFilter
        A stable filter.
    quantity_unit : str
        Unit of the output, for labels.
    """

    is_rational = True

    def __init__(self, filter: ShapingFilter, quantity_unit: str = "1") -> None:
        if not isinstance(filter, ShapingFilter):
            raise InputError(f"filter must be a ShapingFilter; got {type(filter).__name__}")
        if not filter.is_stable():
            raise InputError("filter is unstable: no stationary spectrum")
        self._filter = filter
        self.frequency_unit = filter.frequency_unit
        self.quantity_unit = quantity_unit
        self.decay = 2.0 * filter.relative_degree()

    def __repr__(self) -> str:
        return f"FilterSpectrum(n_states={self._filter.n_states})"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return self._filter.psd(w)

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        return _rational_moment(self.shaping_filter(), order, cutoff)

    def shaping_filter(self) -> ShapingFilter:
        """The filter itself.

        Returns
        -------
        ShapingFilter
        """
        return self._filter


def _rational_moment(filt: ShapingFilter, order: float, cutoff: float | None) -> float | None:
    """Even moments of a rational spectrum: variance of a derivative (Lyapunov)."""
    if cutoff is not None or order != int(order) or int(order) % 2:
        return None
    return filt.derivative_filter(int(order) // 2).variance() if order else filt.variance()


# --------------------------------------------------------------------------- algebra
def _same_unit(spectra: Sequence[Spectrum]) -> str:
    units = {s.frequency_unit for s in spectra}
    if len(units) != 1:
        raise InputError(
            f"cannot combine spectra with different frequency_unit {sorted(units)}; convert "
            "with .to_azimuth(rotor_speed) first"
        )
    return units.pop()


class SumSpectrum(Spectrum):
    """Spectrum of a sum of independent processes: ``S = sum_i S_i``.

    Its :meth:`shaping_filter` is one minimum-phase filter found by spectral
    factorisation (one noise input, ``b`` of shape ``(n, 1)``), so a sum drives a
    system exactly like a single spectrum. Made by ``s1 + s2``.

    Parameters
    ----------
    terms : sequence of Spectrum
        Spectra in the same ``frequency_unit``.
    """

    def __init__(self, terms: Sequence[Spectrum]) -> None:
        flat: list[Spectrum] = []
        for t in terms:
            flat.extend(t.terms if isinstance(t, SumSpectrum) else [t])
        self.terms = tuple(flat)
        self.frequency_unit = _same_unit(self.terms)
        quantities = {t.quantity_unit for t in self.terms}
        if len(quantities) != 1:
            raise InputError(
                f"cannot add spectra of different quantities (quantity_unit "
                f"{sorted(quantities)}); give every term the same quantity_unit"
            )
        self.quantity_unit = quantities.pop()
        self.decay = min(t.decay for t in self.terms)
        self.is_rational = all(t.is_rational for t in self.terms)

    def __repr__(self) -> str:
        return " + ".join(map(repr, self.terms))

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return sum(t._evaluate(w) for t in self.terms)

    def moment_estimate(self, order: float, cutoff: float | None = None) -> tuple[float, float]:
        """Sum of the terms' moments and errors (arguments: :meth:`Spectrum.moment_estimate`)."""
        parts = [t.moment_estimate(order, cutoff) for t in self.terms]
        return float(sum(p[0] for p in parts)), float(sum(p[1] for p in parts))

    def _breakpoints(self) -> tuple[float, ...]:
        return tuple(p for t in self.terms for p in t._breakpoints())

    def shaping_filter(self) -> ShapingFilter:
        """One filter for the sum, by polynomial spectral factorisation.

        ``sum_i |H_i|^2 = N(s) N(-s) / (D(s) D(-s))`` with ``D = prod D_i``; ``N`` keeps
        the left-half-plane roots. Accurate for the low orders met in practice (the PSD
        of the result agrees with the sum to ~1e-15 in the tests, 5 states).

        Returns
        -------
        ShapingFilter

        Raises
        ------
        InputError
            If a term is not rational.
        """
        if not self.is_rational:
            raise InputError(f"{self!r} has a non-rational term: no finite shaping filter")
        return _spectral_factor([t.shaping_filter() for t in self.terms])


class _DerivedSpectrum(Spectrum):
    """A spectrum made from one other, ``base``, whose units, decay and rationality it
    keeps unless told otherwise."""

    def __init__(
        self,
        base: Spectrum,
        *,
        frequency_unit: str | None = None,
        quantity_unit: str | None = None,
        is_rational: bool | None = None,
    ) -> None:
        self.base = base
        self.frequency_unit = base.frequency_unit if frequency_unit is None else frequency_unit
        self.quantity_unit = base.quantity_unit if quantity_unit is None else quantity_unit
        self.is_rational = base.is_rational if is_rational is None else is_rational
        self.decay = base.decay


class ScaledSpectrum(_DerivedSpectrum):
    """``factor * S``: the spectrum of ``sqrt(factor)`` times the process (``c * s``).

    Parameters
    ----------
    spectrum : Spectrum
        The spectrum to scale.
    factor : float
        Non-negative.
    quantity_unit : str, optional
        Unit of the scaled quantity when the factor changes it (e.g. a gust velocity
        in m/s divided by a speed gives an angle in rad); default the base unit.
    """

    def __init__(self, spectrum: Spectrum, factor: float, quantity_unit: str | None = None):
        self.factor = check_number("factor", factor, minimum=0.0)
        super().__init__(spectrum, quantity_unit=quantity_unit)

    def __repr__(self) -> str:
        return f"{self.factor!r} * {self.base!r}"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return self.factor * self.base._evaluate(w)

    def moment_estimate(self, order: float, cutoff: float | None = None) -> tuple[float, float]:
        """``factor`` times the base moment and error (see :meth:`Spectrum.moment_estimate`)."""
        value, error = self.base.moment_estimate(order, cutoff)
        if self.factor == 0.0:  # the zero process: every moment is 0, even where S diverges
            return 0.0, 0.0
        return self.factor * value, self.factor * error

    def shaping_filter(self) -> ShapingFilter:
        """The base filter with ``c`` and ``d`` scaled by ``sqrt(factor)``.

        Returns
        -------
        ShapingFilter
        """
        f = self.base.shaping_filter()
        r = math.sqrt(self.factor)
        return ShapingFilter(f.a, f.b, r * f.c, r * f.d, f.frequency_unit)


class AzimuthSpectrum(_DerivedSpectrum):
    """A rad/s spectrum seen in azimuth frequency: ``S_psi(nu) = Omega S(Omega nu)``.

    ``nu`` in per rev; moments scale as ``m_k^psi = Omega^-k m_k`` so the variance
    is unchanged. Made by :meth:`Spectrum.to_azimuth`.

    Parameters
    ----------
    spectrum : Spectrum
        In rad/s.
    rotor_speed : float
        ``Omega`` [rad/s].
    """

    def __init__(self, spectrum: Spectrum, rotor_speed: float) -> None:
        if spectrum.frequency_unit != "rad/s":
            raise InputError(
                f"to_azimuth needs a spectrum in rad/s; {spectrum!r} is in "
                f"{spectrum.frequency_unit!r}"
            )
        self.rotor_speed = check_number("rotor_speed", rotor_speed, minimum=0.0, minimum_open=True)
        super().__init__(spectrum, frequency_unit="per rev")

    def __repr__(self) -> str:
        return f"{self.base!r}.to_azimuth(rotor_speed={self.rotor_speed!r})"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return self.rotor_speed * self.base._evaluate(self.rotor_speed * w)

    def moment_estimate(self, order: float, cutoff: float | None = None) -> tuple[float, float]:
        """``Omega^-k`` times the base moment and error; ``cutoff`` in per rev is scaled
        by ``Omega`` (arguments: :meth:`Spectrum.moment_estimate`)."""
        om = self.rotor_speed
        k, cutoff = _moment_arguments(order, cutoff)
        top = None if cutoff is None else cutoff * om
        value, error = self.base.moment_estimate(k, top)
        return value / om**k, error / om**k

    def _breakpoints(self) -> tuple[float, ...]:
        return tuple(p / self.rotor_speed for p in self.base._breakpoints())

    def shaping_filter(self, *args: object, **kwargs: object) -> ShapingFilter:
        """The base filter rewritten in azimuth time (:meth:`ShapingFilter.to_azimuth`).

        Parameters
        ----------
        *args, **kwargs
            Passed to the base spectrum's ``shaping_filter`` (e.g. von Karman ``order``).

        Returns
        -------
        ShapingFilter
        """
        return self.base.shaping_filter(*args, **kwargs).to_azimuth(self.rotor_speed)
