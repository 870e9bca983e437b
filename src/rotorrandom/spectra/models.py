"""Model spectra: first-order, band-limited white, tabulated, Dryden and von Karman."""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from rotorrandom.errors import InputError
from rotorrandom.options import FrequencyUnit, GustComponent, Sides, TailRule, check_option
from rotorrandom.quantities import Quantity, check_integer, check_number
from rotorrandom.spectra._checks import _omega_array
from rotorrandom.spectra.base import Spectrum
from rotorrandom.spectra.filters import ShapingFilter, _balanced_tf2ss

#: RMS gust velocity sigma_w of the Dryden and von Karman forms.
GUST_SIGMA = Quantity(
    "sigma", "m s-1", minimum=0.0, minimum_open=True, description="RMS gust velocity sigma_w"
)
#: Turbulence scale length L of the Dryden and von Karman forms.
SCALE_LENGTH = Quantity(
    "scale_length", "m", minimum=0.0, minimum_open=True, description="turbulence scale length L"
)
#: Airspeed V that convects the frozen turbulence (Taylor's hypothesis).
AIRSPEED = Quantity(
    "airspeed", "m s-1", minimum=0.0, minimum_open=True, description="airspeed V"
)
#: Bandwidth b of the first-order spectrum b^2 / (b^2 + w^2), in its frequency unit.
BANDWIDTH = Quantity(
    "bandwidth", "1", minimum=0.0, minimum_open=True, description="first-order bandwidth b"
)

"""Whether tabulated values are two-sided ``S(omega)`` or one-sided ``G = 2 S``."""


class FirstOrder(Spectrum):
    """The report's first-order spectrum ``S = intensity b^2 / (b^2 + omega^2)``.

    Exponentially correlated process, ``R(tau) = pi b intensity exp(-b |tau|)``;
    variance ``pi b intensity`` (eq. 2.1.14). Its derivative variance ``m_2`` is
    infinite (``S ~ omega^-2``): :meth:`moment` returns ``inf`` unless a cutoff is
    given (closed form ``2 I b^2 (W - b arctan(W/b))`` for ``m_2`` up to ``W``).

    Parameters
    ----------
    bandwidth : float
        ``b > 0`` (half-power frequency) in ``frequency_unit``.
    intensity : float
        PSD level at omega = 0 (default 1).
    frequency_unit : {"per rev", "rad/s"}
        Default ``"per rev"`` (the report's azimuth time).
    quantity_unit : str
        Unit of the random quantity, for labels.
    """

    is_rational = True
    decay = 2.0

    def __init__(
        self,
        bandwidth: float,
        intensity: float = 1.0,
        frequency_unit: FrequencyUnit = "per rev",
        quantity_unit: str = "1",
    ) -> None:
        self.bandwidth = BANDWIDTH.check(bandwidth)
        self.intensity = check_number("intensity", intensity, minimum=0.0)
        self.frequency_unit = check_option("frequency_unit", frequency_unit, FrequencyUnit)
        self.quantity_unit = quantity_unit

    def __repr__(self) -> str:
        return (
            f"FirstOrder(bandwidth={self.bandwidth!r}, intensity={self.intensity!r}, "
            f"frequency_unit={self.frequency_unit!r})"
        )

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        b2 = self.bandwidth**2
        return self.intensity * b2 / (b2 + w**2)

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        b, i = self.bandwidth, self.intensity
        if order == 0:
            return math.pi * b * i if cutoff is None else 2.0 * i * b * math.atan(cutoff / b)
        if order == 2 and cutoff is not None:
            return 2.0 * i * b**2 * (cutoff - b * math.atan(cutoff / b))
        if order == 1 and cutoff is not None:
            return i * b**2 * math.log1p((cutoff / b) ** 2)
        return None

    def shaping_filter(self) -> ShapingFilter:
        """``H(s) = sqrt(2 pi I) b / (s + b)``, so ``|H|^2/(2 pi) = I b^2/(b^2 + omega^2)``.

        Returns
        -------
        ShapingFilter
            One state, in this spectrum's ``frequency_unit``.
        """
        b = self.bandwidth
        return ShapingFilter(
            [[-b]],
            [[math.sqrt(2.0 * math.pi * self.intensity) * b]],
            [[1.0]],
            [[0.0]],
            self.frequency_unit,
        )

    def correlation(self, lag: object) -> np.ndarray:
        """Autocorrelation ``R(tau) = pi b I exp(-b |tau|)`` (Fourier pair of S, eq. 2.1.11).

        Parameters
        ----------
        lag : array_like
            Time lags ``tau``.

        Returns
        -------
        numpy.ndarray
        """
        tau = _omega_array(lag, "lag")
        return math.pi * self.bandwidth * self.intensity * np.exp(-self.bandwidth * np.abs(tau))


class BandLimitedWhite(Spectrum):
    """Band-limited white noise: ``S = level`` for ``|omega| <= cutoff``, else 0.

    Moments in closed form ``m_k = 2 level cutoff^(k+1) / (k+1)``; zero up-crossing
    rate ``cutoff / (2 pi sqrt(3))`` (eq. 2.1.17 in omega). No finite shaping filter.

    Parameters
    ----------
    level : float
        Two-sided PSD level (>= 0).
    cutoff : float
        Upper angular frequency (> 0).
    frequency_unit : {"per rev", "rad/s"}
        Unit of omega (default ``"per rev"``, the report's azimuth time).
    quantity_unit : str
        Unit of the random quantity, for labels.
    """

    is_rational = False

    def __init__(
        self,
        level: float,
        cutoff: float,
        frequency_unit: FrequencyUnit = "per rev",
        quantity_unit: str = "1",
    ) -> None:
        self.level = check_number("level", level, minimum=0.0)
        self.cutoff = check_number("cutoff", cutoff, minimum=0.0, minimum_open=True)
        self.frequency_unit = check_option("frequency_unit", frequency_unit, FrequencyUnit)
        self.quantity_unit = quantity_unit

    def __repr__(self) -> str:
        return f"BandLimitedWhite(level={self.level!r}, cutoff={self.cutoff!r})"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        return np.where(w <= self.cutoff, self.level, 0.0)

    def _breakpoints(self) -> tuple[float, ...]:
        return (self.cutoff,)  # the jump, for quadrature of modulated or summed spectra

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        top = self.cutoff if cutoff is None else min(cutoff, self.cutoff)
        return 2.0 * self.level * top ** (order + 1) / (order + 1)


class Tabulated(Spectrum):
    """A spectrum from tabulated points (measured or user-given).

    Interpolation rule (documented contract, tested): **linear in value** between
    points; **held constant** from the first point down to omega = 0 if the first
    point is above 0; beyond the last point either ``tail="zero"`` (S = 0) or
    ``tail="power"``: ``S = S_N (omega/omega_N)^-p``, with ``p = tail_exponent``
    (default: the log-log slope of the last two points, which must give p > 1).
    Moments are exact integrals of this interpolant.

    Parameters
    ----------
    omega : array_like
        Strictly increasing angular frequencies. Either all ``>= 0`` (one half of an
        even spectrum, mirrored to negative omega) or symmetric about 0 with even
        values (the negative half is then checked and dropped).
    values : array_like
        PSD values at ``omega`` (>= 0).
    sides : {"two", "one"}
        ``"two"``: values are the two-sided ``S(omega)``. ``"one"``: values are
        one-sided in omega, ``G(omega) = 2 S(omega)`` for omega >= 0.
    tail : {"zero", "power"}
        Rule beyond the last point (see above).
    tail_exponent : float, optional
        ``p`` of the power-law tail (> 1); default from the last two points.
    frequency_unit : {"per rev", "rad/s"}
        Unit of omega.
    quantity_unit : str
        Unit of the random quantity, for labels.
    """

    def __init__(
        self,
        omega: object,
        values: object,
        sides: Sides = "two",
        tail: TailRule = "zero",
        tail_exponent: float | None = None,
        frequency_unit: FrequencyUnit = "per rev",
        quantity_unit: str = "1",
    ) -> None:
        w = np.asarray(omega, dtype=float).reshape(-1)
        s = np.asarray(values, dtype=float).reshape(-1)
        check_option("sides", sides, Sides)
        self.tail = check_option("tail", tail, TailRule)
        self.frequency_unit = check_option("frequency_unit", frequency_unit, FrequencyUnit)
        self.quantity_unit = quantity_unit
        if w.shape != s.shape or w.size < 2:
            raise InputError(
                f"omega and values must be 1-D of equal length >= 2; got {w.shape} and {s.shape}"
            )
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(s))):
            raise InputError("omega and values must be finite (no NaN or inf)")
        if np.any(np.diff(w) <= 0):
            raise InputError("omega must be strictly increasing")
        if np.any(s < 0):
            raise InputError(f"values must be >= 0 (a PSD); minimum given {s.min()!r}")
        if w[0] < 0:
            keep = w >= 0
            mirrored = np.interp(-w[~keep], w[keep], s[keep], left=np.nan, right=np.nan)
            tol = 1e-12 * s.max()
            if not np.allclose(mirrored, s[~keep], rtol=1e-6, atol=tol, equal_nan=False):
                raise InputError(
                    "omega has negative values but values are not even in omega; give the "
                    "omega >= 0 half of the spectrum"
                )
            w, s = w[keep], s[keep]
            if w.size < 2:
                raise InputError("need at least 2 points with omega >= 0")
        if sides == "one":
            s = 0.5 * s
        self.omega, self.values = w, s
        if self.tail == "power":
            if tail_exponent is None:
                if s[-1] <= 0 or s[-2] <= 0:
                    raise InputError("tail='power' needs positive values at the last two points")
                tail_exponent = -math.log(s[-1] / s[-2]) / math.log(w[-1] / w[-2])
            # p > 1 for a finite variance
            self.tail_exponent = check_number(
                "tail_exponent", tail_exponent, minimum=1.0, minimum_open=True
            )
            self.decay = self.tail_exponent if s[-1] > 0 else math.inf
        else:
            self.tail_exponent = None
            self.decay = math.inf

    def __repr__(self) -> str:
        return f"Tabulated(n_points={self.omega.size}, tail={self.tail!r})"

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        out = np.interp(w, self.omega, self.values)  # linear; constant below omega[0]
        beyond = w > self.omega[-1]
        if self.tail == "zero":
            out = np.where(beyond, 0.0, out)
        else:
            with np.errstate(divide="ignore"):
                tail = self.values[-1] * (np.maximum(w, self.omega[-1]) / self.omega[-1]) ** (
                    -self.tail_exponent
                )
            out = np.where(beyond, tail, out)
        return out

    def _breakpoints(self) -> tuple[float, ...]:
        return tuple(self.omega)

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        k = order
        w, s = self.omega, self.values
        top = math.inf if cutoff is None else cutoff
        # constant part [0, w0]
        lo0 = min(w[0], top)
        total = s[0] * lo0 ** (k + 1) / (k + 1)
        # linear pieces: S = s_i + slope (x - w_i) on [w_i, w_{i+1}] clipped at top
        w_lo, w_hi = w[:-1], np.minimum(w[1:], top)
        ok = w_hi > w_lo
        slope = np.diff(s) / np.diff(w)
        intercept = s[:-1] - slope * w[:-1]
        p1 = (w_hi ** (k + 1) - w_lo ** (k + 1)) / (k + 1)
        p2 = (w_hi ** (k + 2) - w_lo ** (k + 2)) / (k + 2)
        total += float(np.sum(np.where(ok, intercept * p1 + slope * p2, 0.0)))
        if self.tail == "power" and top > w[-1]:
            p = self.tail_exponent
            wn, sn = w[-1], s[-1]
            # integral_{wn}^{top} x^k sn (x/wn)^-p dx
            e = k + 1 - p
            if math.isinf(top):
                total += sn * wn**p * (-(wn**e) / e)
            elif abs(e) < 1e-14:
                total += sn * wn**p * math.log(top / wn)
            else:
                total += sn * wn**p * (top**e - wn**e) / e
        return 2.0 * total


# ------------------------------------------------------------------ gust models
class _GustSpectrum(Spectrum):
    """Parameters and checks shared by the MIL-F-8785C gust spectra (rad/s, m/s).

    ``time_scale = T = L / V``: frozen turbulence (Taylor) seen at airspeed V.
    """

    frequency_unit = "rad/s"
    quantity_unit = "m/s"

    def __init__(
        self,
        sigma: float,
        scale_length: float,
        airspeed: float,
        component: GustComponent = "vertical",
    ) -> None:
        self.sigma = GUST_SIGMA.check(sigma)
        self.scale_length = SCALE_LENGTH.check(scale_length)
        self.airspeed = AIRSPEED.check(airspeed)
        self.component = check_option("component", component, GustComponent)
        self.time_scale = self.scale_length / self.airspeed

    def __repr__(self) -> str:
        extra = "" if self.component == "vertical" else f", component={self.component!r}"
        return (
            f"{type(self).__name__}(sigma={self.sigma!r}, scale_length={self.scale_length!r}, "
            f"airspeed={self.airspeed!r}{extra})"
        )

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        return self.sigma**2 if cutoff is None and order == 0 else None


class Dryden(_GustSpectrum):
    """Dryden gust spectrum (MIL-F-8785C / MIL-HDBK-1797), two-sided in rad/s.

    For the vertical (default) component MIL-F-8785C gives the one-sided spatial
    spectrum
    ``Phi_w(Omega) = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2``
    (``integral_0^inf Phi dOmega = sigma^2``). With ``omega = V Omega`` and
    ``T = L / V`` the two-sided temporal spectrum used here is

        S(omega) = sigma^2 T/(2 pi) (1 + 3 T^2 omega^2) / (1 + T^2 omega^2)^2,

    variance ``sigma^2``. It is rational, realised exactly by
    ``H(s) = sigma sqrt(T) (1 + sqrt(3) T s) / (1 + T s)^2`` (2 states). Its
    derivative variance is infinite (``S ~ omega^-2``).

    The longitudinal component, ``Phi_u = sigma^2 (2L/pi) / (1 + (L Omega)^2)``, is
    ``S = sigma^2 (T/pi) / (1 + T^2 omega^2)``: the first-order spectrum with
    ``b = 1/T``, filter ``sigma sqrt(2T) / (1 + T s)``.

    Parameters
    ----------
    sigma : float
        RMS gust velocity of the component [m/s].
    scale_length : float
        Turbulence scale length L_w (or L_u) [m].
    airspeed : float
        Mean speed V through the turbulence [m/s] (frozen turbulence, Taylor).
    component : {"vertical", "longitudinal"}
        Which MIL-F-8785C form.
    """

    is_rational = True
    decay = 2.0

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        t = self.time_scale
        x2 = (t * w) ** 2
        if self.component == "longitudinal":
            return self.sigma**2 * t / np.pi / (1.0 + x2)
        return self.sigma**2 * t / (2.0 * np.pi) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2

    def _exact_moment(self, order: float, cutoff: float | None) -> float | None:
        if cutoff is None:
            return super()._exact_moment(order, cutoff)
        if self.component == "longitudinal":
            if order not in (0, 2):
                return None
            t, x = self.time_scale, self.time_scale * cutoff
            # integral_0^x 1/(1+u^2) = atan x; integral_0^x u^2/(1+u^2) = x - atan x
            at = math.atan(x)
            base = 2.0 * self.sigma**2 / math.pi
            return base * at if order == 0 else base * (x - at) / (t * t)
        if order in (0, 2):
            # band-limited closed forms, from partial fractions of (1+3x^2)/(1+x^2)^2
            t, x = self.time_scale, self.time_scale * cutoff
            at = math.atan(x)
            if order == 0:  # integral_0^x = 2 atan x - x/(1+x^2)
                return self.sigma**2 / math.pi * (2.0 * at - x / (1.0 + x * x))
            # integral_0^x x^2 (1+3x^2)/(1+x^2)^2 = 3x - 4 atan x + x/(1+x^2)
            return self.sigma**2 / (math.pi * t * t) * (3.0 * x - 4.0 * at + x / (1.0 + x * x))
        return None

    def shaping_filter(self) -> ShapingFilter:
        """Exact filter: vertical ``sigma sqrt(T)(1 + sqrt3 T s)/(1 + T s)^2``, in rad/s.

        Written as ``K (s + z)/(s + p)^2 = K [1/(s+p) + (z - p)/(s+p)^2]``,
        ``p = 1/T``, ``z = 1/(sqrt3 T)``, ``K = sigma sqrt(3/T)``: two first-order
        lags in series (well conditioned). Longitudinal: ``sigma sqrt(2T)/(1 + T s)``.

        Returns
        -------
        ShapingFilter
        """
        t = self.time_scale
        if self.component == "longitudinal":  # sigma sqrt(2T)/(1 + T s)
            g = self.sigma * math.sqrt(2.0 * t) / t
            return ShapingFilter([[-1.0 / t]], [[g]], [[1.0]], [[0.0]], "rad/s")
        p, z = 1.0 / t, 1.0 / (math.sqrt(3.0) * t)
        k = self.sigma * math.sqrt(3.0 / t)
        a = np.array([[-p, 0.0], [1.0, -p]])
        return ShapingFilter(a, [[1.0], [0.0]], [[k, k * (z - p)]], [[0.0]], "rad/s")


#: von Karman constant a = Gamma(1/3) / (sqrt(pi) Gamma(5/6)) = 1.33898...; MIL-F-8785C
#: rounds it to 1.339, which makes the variance wrong by 3e-5 relative.
VON_KARMAN_A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))

#: band of nondimensional frequency x = L omega / V over which rational fits are made
VON_KARMAN_FIT_BAND = (1e-3, 1e2)


def _von_karman_shape(x: np.ndarray, component: str = "vertical") -> np.ndarray:
    """``F(x)`` with ``S = sigma^2 T/(2 pi) F(T omega)`` (integral over the line 2 pi)."""
    ax2 = (VON_KARMAN_A * x) ** 2
    if component == "longitudinal":
        return 2.0 / (1.0 + ax2) ** (5.0 / 6.0)
    return (1.0 + (8.0 / 3.0) * ax2) / (1.0 + ax2) ** (11.0 / 6.0)


@cache
def _von_karman_fit(
    order: int, component: str = "vertical"
) -> tuple[tuple[float, ...], tuple[float, ...], float]:
    """Least-squares fit on log scale of ``|G(ix)|^2`` to the von Karman shape.

    ``G(s) = k prod_{i<order}(s + z_i) / prod_{j<=order}(s + p_j)``, real negative
    poles and zeros (minimum phase, stable), fitted to ``log F(x)`` on
    ``VON_KARMAN_FIT_BAND`` (log-spaced points); then ``k`` is rescaled so that the
    variance is exact. Deterministic; computed once per order and component.
    """
    x = np.logspace(*np.log10(VON_KARMAN_FIT_BAND), 400)
    target = np.log(_von_karman_shape(x, component))

    def split(theta: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        roots = np.exp(theta[1:])
        return theta[0], roots[0::2], roots[1::2]  # log k, poles (order), zeros (order-1)

    def residual(theta: np.ndarray) -> np.ndarray:
        logk, poles, zeros = split(theta)
        x2 = x[:, None] ** 2
        model = 2 * logk + np.sum(np.log(x2 + zeros**2), 1) - np.sum(np.log(x2 + poles**2), 1)
        return model - target

    # deterministic multi-start: poles and zeros interlaced on log grids above the
    # corner 1/a with a few spreads; the lowest cost wins
    import scipy.optimize  # here: its import (0.13 s) is waste for every other spectrum

    bound = np.r_[30.0, np.full(2 * order - 1, 12.0)]
    sol = None
    for spread in (0.7, 1.1, 1.3):
        for start in (-0.6, -0.3):
            grid = np.logspace(start, start + spread * (order - 1), 2 * order - 1)
            theta0 = np.clip(np.r_[0.0, np.log(grid / VON_KARMAN_A)], -bound + 1, bound - 1)
            trial = scipy.optimize.least_squares(
                residual, theta0, bounds=(-bound, bound), xtol=1e-12, ftol=1e-12, gtol=1e-12
            )
            if sol is None or trial.cost < sol.cost:
                sol = trial
    logk, poles, zeros = split(sol.x)
    num = math.exp(logk) * np.atleast_1d(np.poly(-zeros))
    den = np.poly(-poles)
    # exact variance: integral |G|^2 dx over the line must be 2 pi (so that S has sigma^2)
    a, b, c, d = _balanced_tf2ss(num, den)
    g = ShapingFilter(a, b, c, d)
    scale = math.sqrt(1.0 / g.variance())  # g.variance() = integral |G|^2/(2 pi)
    return tuple(scale * num), tuple(den), float(sol.cost)


class VonKarman(_GustSpectrum):
    """Von Karman gust spectrum (MIL-F-8785C / MIL-HDBK-1797), two-sided in rad/s.

    One-sided spatial form ``Phi_w = sigma^2 (L/pi) (1 + (8/3)(a L Omega)^2) /
    (1 + (a L Omega)^2)^(11/6)``; temporal two-sided with ``T = L/V``:

        S(omega) = sigma^2 T/(2 pi) (1 + (8/3)(a T omega)^2) / (1 + (a T omega)^2)^(11/6).

    ``a = Gamma(1/3)/(sqrt(pi) Gamma(5/6)) = 1.33898`` makes the variance exactly
    ``sigma^2`` (departure: MIL-F-8785C prints the rounded 1.339). The spectrum is not
    rational (``S ~ omega^-5/3``, so even ``m_1`` and ``m_2`` diverge);
    :meth:`shaping_filter` returns a rational approximation of stated order, fitted
    by least squares on log scale (see :meth:`approximation_error`). Measured max
    relative PSD errors over ``1e-3 <= L omega / V <= 1e2`` (variance exact to
    rounding by construction): order 2: 12 %, 3: 9.6 %, 4 (default): 2.2 %,
    5: 1.1 %, 6: 0.8 % (checked in ``tests/test_spectra.py``).

    The longitudinal component (exponent 5/6), ``Phi_u = sigma^2 (2L/pi) /
    (1 + (a L Omega)^2)^(5/6)``, is ``S = sigma^2 (T/pi) (1 + (a T omega)^2)^(-5/6)``
    with the same ``a`` and the same treatment; measured max relative PSD errors of
    its fits over the same band: order 2: 16 %, 3: 3.3 %, 4: 1.2 %, 5: 0.7 % (also
    checked in the tests).

    Parameters
    ----------
    sigma, scale_length, airspeed : float
        RMS gust velocity [m/s], scale length L_w [m], airspeed V [m/s].
    component : {"vertical", "longitudinal"}
        Which MIL-F-8785C form.
    """

    is_rational = False
    decay = 5.0 / 3.0

    def _evaluate(self, w: np.ndarray) -> np.ndarray:
        t = self.time_scale
        return self.sigma**2 * t / (2.0 * np.pi) * _von_karman_shape(t * w, self.component)

    def shaping_filter(self, order: int = 4) -> ShapingFilter:
        """Rational approximation: ``order`` real poles, ``order - 1`` real zeros.

        ``H(s) = sigma sqrt(T) G(T s)`` with ``G`` from a log-scale least-squares fit
        on ``L omega / V`` in ``VON_KARMAN_FIT_BAND``, rescaled to the exact variance
        ``sigma^2``. Its errors are given by :meth:`approximation_error`. Beyond the fit
        band the filter falls as ``omega^-2`` instead of ``omega^-5/3``.

        Parameters
        ----------
        order : int
            1 to 6 (default 4: 2.2 % max PSD error over the band).

        Returns
        -------
        ShapingFilter
        """
        num, den, _ = _von_karman_fit(check_integer("order", order, minimum=1, maximum=6),
                                      self.component)
        a, b, c, d = _balanced_tf2ss(np.array(num), np.array(den))
        t = self.time_scale
        gain = self.sigma * math.sqrt(t)
        return ShapingFilter(a / t, b / t, gain * c, gain * d, "rad/s")

    def approximation_error(self, order: int = 4, band: tuple[float, float] | None = None) -> dict:
        """Errors of :meth:`shaping_filter` against the exact spectrum.

        Parameters
        ----------
        order : int
            Order of the rational filter (1 to 6).
        band : (float, float), optional
            Band of ``L omega / V``; default ``VON_KARMAN_FIT_BAND``.

        Returns
        -------
        dict
            ``max_relative_psd_error`` over the band (2000 log-spaced points),
            ``variance_relative_error``, ``band``, ``order``.
        """
        lo, hi = VON_KARMAN_FIT_BAND if band is None else band
        x = np.logspace(math.log10(lo), math.log10(hi), 2000)
        w = x / self.time_scale
        filt = self.shaping_filter(order)
        rel = np.abs(filt.psd(w) / self(w) - 1.0)
        var = filt.variance()
        ref = self.variance()
        return {
            "order": int(order),
            "band": (lo, hi),
            "max_relative_psd_error": float(rel.max()),
            "variance_relative_error": abs(var - ref) / ref if ref else 0.0,
        }
