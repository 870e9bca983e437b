"""Fatigue damage of a deterministic periodic stress plus a cyclostationary Gaussian stress.

The stress at a blade station in forward flight is ``s(psi, t) = s_d(psi) + s_r(psi, t)``:
the periodic steady state of the trimmed rotor ``s_d`` (one revolution repeats) and
the random response to turbulence ``s_r``, zero-mean Gaussian with a covariance that
repeats every revolution (:mod:`rotorrandom.fatigue.cyclostationary`). Time is the
azimuth (Omega = 1); damage is per revolution; S-N amplitudes as
:class:`~rotorrandom.fatigue.sn_curve.SNCurve`. Four estimates (issue 24):

- **deterministic cycle alone** (:func:`deterministic_damage`): rainflow of ``s_d`` over
  one revolution (what a deterministic analysis gives), the turning points found
  exactly (roots of ``s_d'`` refined by bisection on the Fourier series), the block
  started and closed at its largest peak so that every cycle closes (ASTM E1049-85
  for a repeating history);
- **crossing route** (:func:`crossing_bound_damage`): Rice's formula for a Gaussian
  process with a periodic mean, the up-crossing rate of level u at azimuth psi from
  the joint density of ``s`` and ``s'`` with means ``s_d``, ``s_d'``
  (:func:`upcrossing_rate_with_mean`), integrated over the revolution into the
  crossing intensity ``mu(u)``, and Rychlik's bound of the rainflow damage from it,
  ``D_rfc <= int int_{v<u} f''(u - v) min(mu(u), mu(v)) du dv`` (f the damage of a
  cycle of range u - v; Rychlik 1993), which needs neither a zero mean nor a
  symmetric or unimodal intensity. It is approach (b') of the cyclostationary module
  extended to a non-zero periodic mean; at ``s_d = 0`` it is the same bound;
- **sine-on-random Fu-Cebon** (:func:`fu_cebon_damage`): the bimodal method of Fu &
  Cebon ("Predicting fatigue lives for bi-modal stress spectral densities", Int. J.
  Fatigue 22, 2000, 11-21) with its low-frequency Gaussian component replaced by the
  deterministic cycles: each rainflow cycle of ``s_d`` (amplitude A_i, n_i per rev)
  is a large cycle of amplitude ``A_i + R``, R the Rayleigh amplitude of the random
  part (Fu & Cebon's large cycle: the sum of the two components' amplitudes), and the
  remaining ``N_H - sum n_i`` random cycles per rev are small cycles with the local
  Rayleigh amplitude (approach (b), the azimuth-resolved narrow band). Departures
  from Fu & Cebon, stated: the low-frequency amplitude is deterministic (their
  Rayleigh convolution becomes a shift); R has the RMS of ``s_r`` over the revolution
  (for a stationary ``s_r`` that is Fu & Cebon's); the small cycles use the
  azimuth-varying variance (for a stationary ``s_r`` it is their narrow band).
  Measured against rainflow (README "Deterministic plus random stress"): 1.05-1.13
  for a stationary ``s_r``, 1.0-1.15 modulated, 1.19-1.33 where the deterministic
  peak meets the largest random variance (1 + 0.8 cos psi against A cos psi;
  conservative there, the cause not isolated).
  ``N_H`` is Rice's zero up-crossing count of ``s_r`` per rev; if it is below the
  deterministic count the small cycles are left out (the method assumes the random
  part the faster);
- **rainflow on simulated records of the sum** (:func:`rainflow_damage_of_sum`), the
  reference, with its standard error over realisations.

Mean stress: every route takes ``amplitude_factor`` (the package's convention), e.g.
:func:`~rotorrandom.fatigue.mean_stress.amplitude_factor` at the revolution mean of
``s_d`` (its coefficient ``c_0``); a cycle's own mid-point is not corrected for.

With ``sigma = 0`` every route is the deterministic cycle's damage; with ``s_d = 0``
the routes are issue 14's ((b') and (b) of
:mod:`~rotorrandom.fatigue.cyclostationary`; rainflow of the same records).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.special
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.fatigue.cyclostationary import (
    _rayleigh_rule,
    azimuth_resolved_damage,
)
from rotorrandom.fatigue.rainflow import Cycles, rainflow_cycles
from rotorrandom.fatigue.sn_curve import SNCurve
from rotorrandom.quantities import check_integer

__all__ = [
    "COMBINED_LEVELS",
    "LEVEL_SPAN",
    "PeriodicStress",
    "crossing_bound_damage",
    "crossing_intensity",
    "deterministic_cycles",
    "deterministic_damage",
    "deterministic_random_damage",
    "fu_cebon_damage",
    "rainflow_damage_of_sum",
    "upcrossing_rate_with_mean",
]

#: Level nodes of the crossing route's double integral (uniform, midpoint rule on the
#: cells; measured against the zero-mean single integral of
#: :func:`~rotorrandom.fatigue.cyclostationary.crossing_damage`: see the tests).
COMBINED_LEVELS = 2001
#: The levels span ``[min(s_d - LEVEL_SPAN sigma), max(s_d + LEVEL_SPAN sigma)]``: the
#: Gaussian density is below exp(-72) = 5e-32 of its peak beyond, which times the
#: damage of a cycle (h^k) is negligible for k < 20.
LEVEL_SPAN = 12.0
#: azimuth points of the crossing-intensity integral per unit of max|s_d'| / min sigma
#: (the rate at a level is a peak of width ~ sigma / |s_d'| in azimuth; 8 points across)
_POINTS_PER_WIDTH = 8.0
_MAX_AZIMUTH = 8192
#: Rice's rate at a level u and azimuth psi carries the density factor
#: exp(-z^2 / 2), z = (u - s_d(psi)) / sigma(psi): beyond |z| = 9 it is below 2.6e-18 of
#: its peak, so those (level, azimuth) pairs are left out of the azimuth sum (relative
#: effect below 1e-14 on a 1024-point sum, far under the 1e-12 the routes are tested to).
_NEGLIGIBLE_Z = 9.0


@dataclass(frozen=True)
class PeriodicStress:
    """A deterministic stress periodic in azimuth, by its Fourier coefficients.

    ``s_d(psi) = sum_{n=-K}^{K} c_n exp(i n psi)`` for each output, ``c_{-n} =
    conj(c_n)`` (the convention of :class:`~rotorrandom.periodic.PeriodicSystem`).
    Build with :meth:`from_harmonics` or :meth:`from_samples`.

    Parameters
    ----------
    coefficients : array_like, shape (2K+1, output)
        ``c_{-K} .. c_K`` [Pa], complex, conjugate-symmetric.
    output_names : sequence of str, optional
        Default ``stress0``, ``stress1``, ...
    """

    coefficients: np.ndarray
    output_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        c = np.asarray(self.coefficients, dtype=complex)
        if c.ndim == 1:
            c = c[:, None]
        if c.ndim != 2 or c.shape[0] % 2 == 0 or not np.all(np.isfinite(c)):
            raise InputError(f"coefficients of shape {c.shape}: allowed is a finite (2K+1, "
                             "output) array")
        if not np.allclose(c, np.conj(c[::-1]), rtol=0.0,
                           atol=1e-12 * max(float(np.abs(c).max()), 1e-300)):
            raise InputError("coefficients: not conjugate-symmetric (c_-n = conj(c_n)); "
                             "the stress would not be real")
        c.flags.writeable = False
        object.__setattr__(self, "coefficients", c)
        names = tuple(self.output_names) or tuple(f"stress{j}" for j in range(c.shape[1]))
        if len(names) != c.shape[1]:
            raise InputError(f"output_names = {self.output_names!r}: allowed is one name per "
                             f"output ({c.shape[1]})")
        object.__setattr__(self, "output_names", names)

    # ------------------------------------------------------------ constructors
    @classmethod
    def from_harmonics(
        cls, mean: Any, cosine: Any = None, sine: Any = None,
        output_names: Any = None,
    ) -> PeriodicStress:
        """``s_d = mean + sum_n (cosine_n cos n psi + sine_n sin n psi)``, n = 1..K.

        Parameters
        ----------
        mean : float or array_like (output,)
            Steady stress [Pa].
        cosine, sine : array_like (K,) or (K, output), optional
            Harmonic amplitudes [Pa] of 1/rev .. K/rev.
        output_names : sequence of str, optional

        Returns
        -------
        PeriodicStress
        """
        m = np.atleast_1d(np.asarray(mean, dtype=float))
        if m.ndim != 1:
            raise InputError(f"mean of shape {m.shape}: allowed is one value or one per output")

        def harmonic_block(name: str, x: Any) -> np.ndarray:
            if x is None:
                return np.zeros((0, m.size))
            v = np.asarray(x, dtype=float)
            v = v.reshape(v.shape[0], -1) if v.ndim else v.reshape(1, 1)
            if v.shape[1] not in (1, m.size) or v.ndim != 2:
                raise InputError(f"{name} of shape {np.shape(x)}: allowed is (K,) or (K, "
                                 f"{m.size}) harmonic amplitudes")
            return np.broadcast_to(v, (v.shape[0], m.size))

        a, b = harmonic_block("cosine", cosine), harmonic_block("sine", sine)
        K = max(a.shape[0], b.shape[0])
        a = np.vstack([a, np.zeros((K - a.shape[0], m.size))])
        b = np.vstack([b, np.zeros((K - b.shape[0], m.size))])
        c = np.zeros((2 * K + 1, m.size), dtype=complex)
        c[K] = m
        c[K + 1:] = 0.5 * (a - 1j * b)
        c[:K] = np.conj(c[K + 1:][::-1])
        return cls(c, tuple(output_names or ()))

    @classmethod
    def from_samples(cls, samples: Any, output_names: Any = None) -> PeriodicStress:
        """The trigonometric interpolant of samples over one revolution.

        Parameters
        ----------
        samples : array_like (steps,) or (steps, output)
            ``s_d(2 pi j / steps)``, j = 0 .. steps - 1 [Pa].
        output_names : sequence of str, optional

        Returns
        -------
        PeriodicStress
            Harmonics up to ``(steps - 1) // 2``.

        Raises
        ------
        InputError
            Fewer than 3 samples, non-finite values, or (even ``steps``) content at the
            Nyquist harmonic ``steps / 2``, which samples cannot place.
        """
        x = np.asarray(samples, dtype=float)
        x = x[:, None] if x.ndim == 1 else x
        if x.ndim != 2 or x.shape[0] < 3 or not np.all(np.isfinite(x)):
            raise InputError(f"samples of shape {np.shape(samples)}: allowed is finite (steps, "
                             "output) with steps >= 3")
        n = x.shape[0]
        spectrum = np.fft.fft(x, axis=0) / n
        K = (n - 1) // 2
        if n % 2 == 0 and np.abs(spectrum[n // 2]).max() > 1e-9 * max(np.abs(x).max(), 1e-300):
            raise InputError(f"samples: content at the Nyquist harmonic {n // 2}/rev; give an "
                             "odd number of samples or more samples per revolution")
        c = np.concatenate([spectrum[n - K:], spectrum[:K + 1]])
        c = 0.5 * (c + np.conj(c[::-1]))  # exactly conjugate-symmetric (real samples)
        # rounding of the FFT (~1e-16 of the samples) is not a harmonic: a constant stays
        # constant, without turning points of size 1e-17
        c[np.abs(c) < 1e-13 * max(float(np.abs(x).max()), 1e-300)] = 0.0
        return cls(c, tuple(output_names or ()))

    # ----------------------------------------------------------------- values
    @property
    def harmonics(self) -> int:
        """K, the highest harmonic."""
        return self.coefficients.shape[0] // 2

    @property
    def n_outputs(self) -> int:
        """Number of outputs."""
        return self.coefficients.shape[1]

    def _series(self, psi: Any, order: int) -> np.ndarray:
        p = np.asarray(psi, dtype=float)
        n = np.arange(-self.harmonics, self.harmonics + 1)
        basis = (1j * n) ** order * np.exp(1j * p[..., None] * n)
        return np.real(basis @ self.coefficients)

    def value(self, psi: Any) -> np.ndarray:
        """``s_d(psi)`` [Pa], shape ``psi.shape + (output,)``."""
        return self._series(psi, 0)

    def rate(self, psi: Any) -> np.ndarray:
        """``d s_d / d psi`` [Pa per rad], shape ``psi.shape + (output,)``."""
        return self._series(psi, 1)

    def scaled(self, factor: float) -> PeriodicStress:
        """The stress times ``factor`` (same names)."""
        return PeriodicStress(self.coefficients * float(factor), self.output_names)

    def truncated(self, rtol: float) -> PeriodicStress:
        """The stress without the harmonics n >= 1 below ``rtol`` of the output's largest.

        For a stress computed by a time integration, whose highest harmonics are its
        rounding: they add turning points of no damage that every route would count.
        ``|c_n| <= rtol max_m |c_m|`` (m >= 0, the mean included: a constant stress with
        rounding ripples becomes constant) is set to 0, the mean is kept, and K cut to
        the highest harmonic left.

        Parameters
        ----------
        rtol : float
            In [0, 1).

        Returns
        -------
        PeriodicStress
        """
        tol = float(rtol)
        if not 0 <= tol < 1:
            raise InputError(f"rtol = {rtol!r}: allowed is 0 <= rtol < 1")
        K = self.harmonics
        c = np.array(self.coefficients)
        upper = c[K + 1:]
        largest = np.abs(c[K:]).max(axis=0)
        upper[np.abs(upper) <= tol * largest] = 0.0
        kept = np.flatnonzero(np.any(upper != 0, axis=1))
        top = int(kept[-1]) + 1 if kept.size else 0
        c[K + 1:] = upper
        c[:K] = np.conj(upper[::-1])
        return PeriodicStress(c[K - top:K + top + 1], self.output_names)

    def extrema(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The turning points over one revolution, per output: (azimuths, values).

        Sign changes of ``s_d'`` on ``max(64, 32 K)`` azimuths, each refined by 60
        bisections on the series (to the rounding of the azimuth; all outputs' roots at
        once). Alternating peaks and valleys in azimuth order; empty for a constant
        output. Computed once per stress (a frozen value).

        Returns
        -------
        list of (ndarray, ndarray)
        """
        cached = self.__dict__.get("_extrema")
        if cached is not None:
            return cached
        n = max(64, 32 * self.harmonics)
        psi = 2 * np.pi * np.arange(n) / n
        positive = self.rate(psi) > 0  # (n, output)
        change, output = np.nonzero(positive != np.roll(positive, -1, axis=0))
        lo, hi = psi[change], psi[change] + 2 * np.pi / n
        up = positive[change, output]  # rising before the root: a peak
        order = np.arange(-self.harmonics, self.harmonics + 1)
        coefficient = self.coefficients[:, output].T  # (root, 2K+1)

        def series(p: np.ndarray, power: int) -> np.ndarray:
            basis = (1j * order) ** power * np.exp(1j * p[:, None] * order)
            return np.real(np.sum(basis * coefficient, axis=1))

        for _ in range(60):
            mid = 0.5 * (lo + hi)
            still = (series(mid, 1) > 0) == up
            lo, hi = np.where(still, mid, lo), np.where(still, hi, mid)
        root = 0.5 * (lo + hi)
        value = series(root, 0)
        out = []
        for j in range(self.n_outputs):
            mine = output == j  # np.nonzero's row-major order: azimuth order per output
            out.append((np.mod(root[mine], 2 * np.pi), value[mine]))
        object.__setattr__(self, "_extrema", out)
        return out


def _check_curve(sn_curve: Any) -> SNCurve:
    if not isinstance(sn_curve, SNCurve):
        raise InputError(f"sn_curve = {sn_curve!r}: allowed is an SNCurve")
    return sn_curve


def _factor(amplitude_factor: Any, outputs: int) -> np.ndarray:
    f = np.asarray(amplitude_factor, dtype=float)
    try:
        f = np.broadcast_to(f, (outputs,))
    except ValueError:
        raise InputError(f"amplitude_factor of shape {f.shape}: allowed is one value or one "
                         f"per output ({outputs})") from None
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise InputError(f"amplitude_factor = {amplitude_factor!r}: allowed are finite "
                         "values > 0")
    return f


def _inverse_life(sn_curve: SNCurve, amplitude: np.ndarray) -> np.ndarray:
    """1 / N(S), 0 at S <= 0 (and below an endurance limit)."""
    a = np.asarray(amplitude, dtype=float)
    positive = a > 0
    with np.errstate(divide="ignore"):
        n = np.asarray(sn_curve.cycles_to_failure(np.where(positive, a, 1.0)))
    return np.where(positive, 1.0 / n, 0.0)


def deterministic_cycles(stress: PeriodicStress) -> list[Cycles]:
    """Rainflow cycles of one revolution of ``s_d``, per output (all closed).

    The turning points of :meth:`PeriodicStress.extrema`, rotated to start at the
    largest peak and closed by it (ASTM E1049-85 for a repeating block: then no
    residue remains but the largest range, counted as two half cycles = one cycle).

    Parameters
    ----------
    stress : PeriodicStress

    Returns
    -------
    list of Cycles
        One per output; counts per revolution.
    """
    out = []
    for _, values in stress.extrema():
        if values.size < 2:
            out.append(Cycles(np.empty(0), np.empty(0), np.empty(0)))
            continue
        start = int(np.argmax(values))
        record = np.r_[np.roll(values, -start), values[start]]
        out.append(rainflow_cycles(record, residue="half"))
    return out


def deterministic_damage(
    stress: PeriodicStress, sn_curve: Any, *, amplitude_factor: Any = 1.0
) -> xr.DataArray:
    """Damage per revolution of the deterministic stress alone (rainflow, Miner).

    Parameters
    ----------
    stress : PeriodicStress
    sn_curve : SNCurve
        Amplitude convention.
    amplitude_factor : float or array_like (output,)
        Mean-stress factor on the amplitudes (as the other routes).

    Returns
    -------
    xarray.DataArray
        (output) damage per rev. A sinusoid of amplitude A: ``1 / N(A)``.
    """
    curve = _check_curve(sn_curve)
    factor = _factor(amplitude_factor, stress.n_outputs)
    damage = [float(np.sum(c.count * _inverse_life(curve, factor[j] * c.amplitude)))
              for j, c in enumerate(deterministic_cycles(stress))]
    return xr.DataArray(np.array(damage), dims="output",
                        coords={"output": list(stress.output_names)},
                        attrs={"units": "1", "long_name": "deterministic cycle alone: "
                               "rainflow of s_d over one rev, damage per rev"})


def upcrossing_rate_with_mean(
    level: Any, mean: Any, mean_rate: Any, sigma: Any, rate_sigma: Any,
    correlation: Any = 0.0,
) -> np.ndarray:
    """Rice's up-crossing rate of a Gaussian process with a time-varying mean.

    ``nu+(u, t) = int_0^inf v p(u, v; t) dv`` (Rice 1945; Lutes & Sarkani, *Random
    Vibrations*, 2004, eq. 7.13) with ``(s, s')`` jointly Gaussian, means ``m, m'``,
    standard deviations ``s1, s2``, correlation r: given ``s = u``, ``s'`` is Gaussian
    with mean ``M = m' + r s2 (u - m) / s1`` and standard deviation ``s = s2 sqrt(1 -
    r^2)``, so ``nu+ = phi(z)/s1 (s phi(M/s) + M Phi(M/s))``, ``z = (u - m)/s1``; for
    ``s = 0`` the limit ``phi(z)/s1 max(M, 0)``. With m = m' = 0 it is
    :func:`~rotorrandom.fatigue.cyclostationary.upcrossing_rate`. Broadcast.

    Parameters
    ----------
    level : array_like
        Levels u.
    mean, mean_rate : array_like
        ``s_d`` and ``s_d'`` at the times.
    sigma, rate_sigma, correlation : array_like
        Of the random part, > 0 for sigma.

    Returns
    -------
    ndarray
        Up-crossings per unit time (per rad of azimuth).
    """
    s1 = np.asarray(sigma, dtype=float)
    if np.any(s1 <= 0):
        raise InputError("sigma: allowed are standard deviations > 0 (a zero random part is "
                         "the deterministic cycle: deterministic_damage)")
    r = np.clip(np.asarray(correlation, dtype=float), -1.0, 1.0)
    s2 = np.asarray(rate_sigma, dtype=float)
    z = (np.asarray(level, dtype=float) - np.asarray(mean, dtype=float)) / s1
    m = np.asarray(mean_rate, dtype=float) + r * s2 * z
    s = s2 * np.sqrt(1.0 - r**2)
    density = np.exp(-0.5 * z**2) / (math.sqrt(2 * np.pi) * s1)
    return density * _mean_positive_part(m, s)


def _mean_positive_part(m: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``E[max(V, 0)]`` for ``V ~ N(m, s^2)``: ``s phi(m/s) + m Phi(m/s)``, ``max(m, 0)``
    where s = 0 (the slope integral of Rice's formula, Lutes & Sarkani 2004, eq. 7.13)."""
    if np.all(s > 0):
        q = m / s
        return s * np.exp(-0.5 * q**2) / math.sqrt(2 * np.pi) + m * scipy.special.ndtr(q)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(s > 0, m / np.where(s > 0, s, 1.0), 0.0)
        return np.where(
            s > 0,
            s * np.exp(-0.5 * q**2) / math.sqrt(2 * np.pi) + m * scipy.special.ndtr(q),
            np.maximum(m, 0.0),
        )


def _fine_statistics(statistics: xr.Dataset, steps: int) -> tuple[np.ndarray, ...]:
    """Azimuths and (variance, rate variance, covariance) per output on ``steps`` points,
    by trigonometric interpolation of the statistics' uniform grid."""
    var = (statistics.sigma**2).values
    rate_var = (statistics.rate_sigma**2).values
    cov = (statistics.correlation * statistics.sigma * statistics.rate_sigma).values
    n = var.shape[0]
    psi = 2 * np.pi * np.arange(steps) / steps

    def interpolate(x: np.ndarray) -> np.ndarray:
        if steps == n:
            return x
        spectrum = np.fft.rfft(x, axis=0)
        if n % 2 == 0:
            spectrum[-1] *= 0.5  # split the Nyquist term (real interpolant)
        return np.fft.irfft(spectrum, steps, axis=0) * (steps / n)

    return (psi, np.clip(interpolate(var), 0, None), np.clip(interpolate(rate_var), 0, None),
            interpolate(cov))


def _check_pair(stress: PeriodicStress, statistics: xr.Dataset) -> None:
    if statistics.sizes["output"] != stress.n_outputs:
        raise InputError(f"statistics has {statistics.sizes['output']} outputs, the "
                         f"deterministic stress {stress.n_outputs}: allowed is one each")
    psi = statistics.azimuth.values
    n = psi.size
    if not np.allclose(psi, 2 * np.pi * np.arange(n) / n, atol=1e-12):
        raise InputError("statistics.azimuth: allowed is the uniform grid 2 pi j / steps "
                         "(rotorrandom.fatigue.cyclostationary.azimuth_statistics)")


def _random_part(statistics: xr.Dataset | None) -> bool:
    if statistics is None:
        return False
    sigma = statistics.sigma.values
    if np.all(sigma == 0):
        return False
    if np.any(sigma <= 0):
        raise InputError("statistics.sigma: zero at some azimuths only; the crossing route "
                         "needs a random part with sigma > 0 at every azimuth, or none")
    return True


def crossing_intensity(
    levels: Any, stress: PeriodicStress, statistics: xr.Dataset, *, steps: int | None = None
) -> np.ndarray:
    """Expected up-crossings of each level per revolution by ``s_d + s_r``.

    ``mu(u) = int_0^2pi nu+(u, psi) dpsi`` (:func:`upcrossing_rate_with_mean`), the
    trapezoidal rule on a uniform periodic grid (spectrally accurate for a smooth
    integrand). The rate at u is a peak of width ``~ sigma / |s_d'|`` in azimuth around
    where ``s_d = u``, so the grid has at least 8 points across it (at most
    8192), the statistics interpolated to it trigonometrically.

    Parameters
    ----------
    levels : array_like (level,) or (output, level)
        Stress levels [Pa].
    stress : PeriodicStress
    statistics : xarray.Dataset
        :func:`~rotorrandom.fatigue.cyclostationary.azimuth_statistics` of ``s_r``.
    steps : int, optional
        Azimuth points (default: from the widths above).

    Returns
    -------
    ndarray (output, level)
    """
    _check_pair(stress, statistics)
    if not _random_part(statistics):
        raise InputError("statistics: sigma = 0 everywhere; the crossings of s_d alone are "
                         "counted by crossing_bound_damage(statistics=None)")
    p = stress.n_outputs
    u = np.broadcast_to(np.asarray(levels, dtype=float), (p, np.shape(levels)[-1]))
    if steps is None:
        psi = 2 * np.pi * np.arange(256) / 256
        slope = np.abs(stress.rate(psi)).max(axis=0)
        width = statistics.sigma.values.min(axis=0) / np.maximum(slope, 1e-300)
        need = int(np.ceil(_POINTS_PER_WIDTH * 2 * np.pi / max(width.min(), 1e-300)))
        steps = int(min(max(statistics.sizes["azimuth"], 64, need), _MAX_AZIMUTH))
    steps = check_integer("steps", steps, minimum=4)
    psi, var, rate_var, cov = _fine_statistics(statistics, steps)
    mean, mean_rate = stress.value(psi), stress.rate(psi)
    sigma, rate_sigma = np.sqrt(var), np.sqrt(rate_var)
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = np.where(sigma * rate_sigma > 0, cov / (sigma * rate_sigma), 0.0)
    out = np.empty(u.shape)
    for j in range(p):
        # azimuths with the same statistics and mean (all of them in hover) have the same
        # rates: each distinct one is evaluated once, weighted by how often it occurs
        columns = np.column_stack([mean[:, j], mean_rate[:, j], sigma[:, j], rate_sigma[:, j],
                                   corr[:, j]])
        _, first, repeat = np.unique(_row_bytes(columns), return_index=True,
                                     return_inverse=True)
        if first.size == steps:  # all distinct: in azimuth order
            first = np.arange(steps)
            weight = np.ones(steps)
        else:
            weight = np.bincount(repeat.reshape(-1), minlength=first.size).astype(float)
        rice = _RiceAtAzimuths(*columns[first].T)
        out[j] = _azimuth_sum(u[j], rice, mean[first, j], sigma[first, j], weight)
    return out * (2 * np.pi / steps)


#: Most (level, azimuth) pairs gathered at a time by :func:`_azimuth_sum`.
_PAIRS_PER_BATCH = 2_000_000


def _azimuth_sum(levels: np.ndarray, rice: _RiceAtAzimuths, mean: np.ndarray,
                 sigma: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """``sum_a weight_a nu+(u, a)`` for every level u, over the pairs with |z| < 9 only.

    At azimuth a the levels within reach, ``|u - s_d(a)| < _NEGLIGIBLE_Z sigma(a)``,
    are one index range of the sorted levels (two binary searches), so the pairs are
    gathered in O(pairs) without forming the (level, azimuth) grid: for a periodic
    mean much larger than sigma (forward flight) only a few per cent of the grid
    count. The pairs are taken in batches of at most :data:`_PAIRS_PER_BATCH`.
    """
    order = np.argsort(levels, kind="stable")
    sorted_levels = levels[order]
    lo = np.searchsorted(sorted_levels, mean - _NEGLIGIBLE_Z * sigma, side="right")
    hi = np.searchsorted(sorted_levels, mean + _NEGLIGIBLE_Z * sigma, side="left")
    counts = np.maximum(hi - lo, 0)
    ends = np.cumsum(counts)
    total = np.zeros(levels.size)
    start = 0
    while start < counts.size:
        base = int(ends[start - 1]) if start else 0
        stop = max(start + 1, int(np.searchsorted(ends, base + _PAIRS_PER_BATCH, side="right")))
        c = counts[start:stop]
        at = np.repeat(np.arange(start, stop), c)
        index = np.repeat(lo[start:stop] - (np.cumsum(c) - c), c) + np.arange(int(c.sum()))
        z = (sorted_levels[index] - mean[at]) / sigma[at]
        total += np.bincount(index, weights=rice.rate_at(z, at) * weight[at],
                             minlength=levels.size)
        start = stop
    out = np.empty(levels.size)
    out[order] = total
    return out


def _row_bytes(rows: np.ndarray) -> np.ndarray:
    """Each row of a 2-d float array as one opaque value (equal rows: equal bits)."""
    rows = np.ascontiguousarray(rows)
    return rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).reshape(-1)


class _RiceAtAzimuths:
    """:func:`upcrossing_rate_with_mean` at (level, azimuth) pairs of standardised levels.

    The factors that depend on the azimuth alone are formed once per azimuth instead of
    once per (level, azimuth) pair, in the same order of operations as
    :func:`upcrossing_rate_with_mean`, so the rates are the same to the last bit
    (tests); the usage spectrum evaluates 1e7 pairs per intensity (the hover's
    levels are all within reach at every azimuth), where the per-pair work was 90 %
    of its run time.
    """

    def __init__(self, mean: np.ndarray, mean_rate: np.ndarray, sigma: np.ndarray,
                 rate_sigma: np.ndarray, correlation: np.ndarray) -> None:
        r = np.clip(correlation, -1.0, 1.0)
        self.mean_rate = mean_rate
        self.slope = r * rate_sigma  # times z: the conditional mean's level term
        self.spread = rate_sigma * np.sqrt(1.0 - r**2)
        self.scale = math.sqrt(2 * np.pi) * sigma
        self.sigma = sigma

    def rate_at(self, z: np.ndarray, at: Any) -> np.ndarray:
        """The rate at standardised levels ``z = (u - s_d) / sigma`` and the azimuth
        indices ``at`` (broadcast against z)."""
        if np.any(self.sigma[at] <= 0):
            raise InputError("sigma: allowed are standard deviations > 0 (a zero random "
                             "part is the deterministic cycle: deterministic_damage)")
        m = self.mean_rate[at] + self.slope[at] * z
        s = np.broadcast_to(self.spread[at], np.shape(m))
        density = np.exp(-0.5 * z**2) / self.scale[at]
        return density * _mean_positive_part(m, s)


def _rychlik_bound(nodes: np.ndarray, mu_cells: np.ndarray, curve: SNCurve,
                   factor: float) -> float:
    """``int int_{v<u} f''(u - v) min(mu(u), mu(v)) du dv`` with mu constant on cells.

    Exact for a piecewise-constant intensity: on a cell pair the integral of f'' is the
    mixed second difference of f at the corners, on a diagonal cell f(h) (f(0) = f'(0)
    = 0). f(h) = 1 / N(factor h / 2), h the range.
    """
    def f(h: np.ndarray) -> np.ndarray:
        return _inverse_life(curve, factor * np.asarray(h) / 2.0)

    diff = nodes[:, None] - nodes[None, :]
    F = f(np.where(diff > 0, diff, 0.0))  # F[a, b] = f(x_a - x_b)
    # cell i = [x_i, x_i+1]: W[i, j] = f(x_i+1 - x_j) + f(x_i - x_j+1) - f(x_i+1 - x_j+1)
    # - f(x_i - x_j), for i > j
    W = F[1:, :-1] + F[:-1, 1:] - F[1:, 1:] - F[:-1, :-1]
    lower = np.tril(np.minimum(mu_cells[:, None], mu_cells[None, :]) * W, k=-1)
    return float(np.sum(mu_cells * f(np.diff(nodes))) + lower.sum())


def _rychlik_bound_uniform(step: float, mu_cells: np.ndarray, curve: SNCurve,
                           factor: float) -> float:
    """:func:`_rychlik_bound` on uniform nodes ``x_i = x_0 + i step``: the mixed second
    difference depends on ``i - j`` only, so f is evaluated at ``d step``, d = 0..L
    (L S-N evaluations instead of L^2), and the minima are summed along diagonals."""
    L = mu_cells.size
    fd = _inverse_life(curve, factor * step * np.arange(L + 1) / 2.0)  # f(d step)
    W = fd[2:] + fd[:-2] - 2.0 * fd[1:-1]  # cells d = 1 .. L-1 apart
    total = fd[1] * float(mu_cells.sum())
    for d in range(1, L):
        total += W[d - 1] * float(np.minimum(mu_cells[d:], mu_cells[:-d]).sum())
    return total


def _deterministic_intensity(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cells between the distinct turning values and the up-crossings per rev of each."""
    nodes = np.unique(values)
    mid = 0.5 * (nodes[1:] + nodes[:-1])
    start = values
    end = np.roll(values, -1)  # the next turning point (periodic)
    rising = end > start
    inside = (mid[None, :] > start[rising, None]) & (mid[None, :] < end[rising, None])
    return nodes, inside.sum(axis=0).astype(float)


def crossing_bound_damage(
    stress: PeriodicStress,
    statistics: xr.Dataset | None,
    sn_curve: Any,
    *,
    amplitude_factor: Any = 1.0,
    levels: int = COMBINED_LEVELS,
    steps: int | None = None,
) -> xr.DataArray:
    """Rychlik's upper bound of the rainflow damage from the crossing intensity.

    For any load with crossing intensity ``mu(u)`` (up-crossings of u per unit time)
    and a convex cycle damage f(h) of the range h with f(0) = f'(0) = 0,
    ``D_rfc <= int int_{v<u} f''(u - v) min(mu(u), mu(v)) du dv``: a rainflow cycle
    with minimum below v and maximum above u up-crosses both levels, so such cycles
    number at most ``min(mu(u), mu(v))``, and ``D = int int f''(u - v) N(u, v)``
    (Rychlik, "On the 'narrow-band' approximation for expected fatigue damage",
    Probab. Eng. Mech. 8, 1993). For a zero-mean symmetric unimodal intensity this
    is the single integral of
    :func:`~rotorrandom.fatigue.cyclostationary.crossing_damage`.

    Here ``mu`` is :func:`crossing_intensity` (Rice with the periodic mean), on
    ``levels`` uniform nodes over ``[min(s_d) - 12 sigma, max(s_d) + 12 sigma]``,
    evaluated at the cell midpoints (midpoint rule, second order). With no random part
    (``statistics=None`` or sigma = 0) ``mu`` is the exact count of up-crossings of
    ``s_d`` (cells between its turning values), and the bound is exact: for a
    sinusoid of amplitude A it is ``1 / N(A)``, the deterministic cycle.

    Parameters
    ----------
    stress : PeriodicStress
    statistics : xarray.Dataset or None
        :func:`~rotorrandom.fatigue.cyclostationary.azimuth_statistics` of ``s_r``.
    sn_curve : SNCurve
        Amplitude convention; exponents > 1 (a convex damage with f'(0) = 0).
    amplitude_factor : float or array_like (output,)
    levels : int
        Level nodes of the random case.
    steps : int, optional
        Azimuth points of :func:`crossing_intensity`.

    Returns
    -------
    xarray.DataArray
        (output) damage per rev.
    """
    curve = _check_curve(sn_curve)
    if curve.k <= 1 or (curve.k2 is not None and curve.k2 <= 1):
        raise InputError(f"sn_curve: k = {curve.k}, k2 = {curve.k2}: Rychlik's bound needs "
                         "exponents > 1 (a convex cycle damage with f'(0) = 0)")
    factor = _factor(amplitude_factor, stress.n_outputs)
    damage = np.zeros(stress.n_outputs)
    if _random_part(statistics):
        _check_pair(stress, statistics)
        L = check_integer("levels", levels, minimum=3)
        psi = 2 * np.pi * np.arange(256) / 256
        values = stress.value(psi)
        ext = stress.extrema()
        sigma = statistics.sigma.values.max(axis=0)
        nodes = []
        for j in range(stress.n_outputs):
            top = max(values[:, j].max(), ext[j][1].max(initial=-np.inf))
            bottom = min(values[:, j].min(), ext[j][1].min(initial=np.inf))
            nodes.append(np.linspace(bottom - LEVEL_SPAN * sigma[j],
                                     top + LEVEL_SPAN * sigma[j], L))
        nodes = np.array(nodes)
        mu = crossing_intensity(0.5 * (nodes[:, 1:] + nodes[:, :-1]), stress, statistics,
                                steps=steps)
        for j in range(stress.n_outputs):
            damage[j] = _rychlik_bound_uniform(float(nodes[j, 1] - nodes[j, 0]), mu[j], curve,
                                               factor[j])
    else:
        for j, (_, values) in enumerate(stress.extrema()):
            if values.size >= 2:
                nodes, mu = _deterministic_intensity(values)
                damage[j] = _rychlik_bound(nodes, mu, curve, factor[j])
    return xr.DataArray(damage, dims="output", coords={"output": list(stress.output_names)},
                        attrs={"units": "1", "long_name": "crossing route: Rychlik's bound "
                               "(1993) from Rice's crossings with the periodic mean, per rev"})


def fu_cebon_damage(
    stress: PeriodicStress,
    statistics: xr.Dataset | None,
    sn_curve: Any,
    *,
    amplitude_factor: Any = 1.0,
) -> xr.DataArray:
    """Sine-on-random Fu-Cebon: deterministic cycles plus the random amplitude, and the rest.

    ``D = sum_i n_i E[1 / N(A_i + R)] + max(1 - N_L / N_H, 0) D_b`` per revolution:
    ``(A_i, n_i)`` the rainflow cycles of ``s_d`` (:func:`deterministic_cycles`),
    ``N_L = sum n_i``; R Rayleigh with the RMS of ``s_r`` over the revolution; ``N_H =
    int nu0(psi) dpsi`` Rice's zero up-crossings of ``s_r`` per rev; ``D_b`` approach
    (b), :func:`~rotorrandom.fatigue.cyclostationary.azimuth_resolved_damage` (Fu &
    Cebon, Int. J. Fatigue 22, 2000, eqs. for the large and small cycles, with the
    departures stated in the module docstring). The expectation over R is the
    Gauss-Legendre rule of
    :func:`~rotorrandom.fatigue.cyclostationary.rayleigh_damage_per_cycle`.

    Parameters
    ----------
    stress : PeriodicStress
    statistics : xarray.Dataset or None
        Of ``s_r``; None: no random part.
    sn_curve : SNCurve
    amplitude_factor : float or array_like (output,)

    Returns
    -------
    xarray.DataArray
        (output) damage per rev.
    """
    curve = _check_curve(sn_curve)
    factor = _factor(amplitude_factor, stress.n_outputs)
    cycles = deterministic_cycles(stress)
    random = _random_part(statistics)
    damage = np.zeros(stress.n_outputs)
    if random:
        _check_pair(stress, statistics)
        u, w = _rayleigh_rule()
        rms = np.sqrt(statistics.mean_variance.values)
        crossings = 2 * np.pi * statistics.zero_upcrossing_rate.values.mean(axis=0)
        small = azimuth_resolved_damage(statistics, curve,
                                        amplitude_factor=factor).damage_per_rev.values
    for j, c in enumerate(cycles):
        if not random:
            damage[j] = float(np.sum(c.count * _inverse_life(curve, factor[j] * c.amplitude)))
            continue
        large = _inverse_life(curve, factor[j] * (c.amplitude[:, None] + rms[j] * u)) @ w
        low = float(c.count.sum())
        share = max(1.0 - low / crossings[j], 0.0) if crossings[j] > 0 else 0.0
        damage[j] = float(np.sum(c.count * large)) + share * small[j]
    return xr.DataArray(damage, dims="output", coords={"output": list(stress.output_names)},
                        attrs={"units": "1", "long_name": "sine-on-random Fu-Cebon (Fu & "
                               "Cebon 2000, deterministic low-frequency cycles), per rev"})


def rainflow_damage_of_sum(
    records: xr.DataArray,
    stress: PeriodicStress,
    sn_curve: Any,
    *,
    amplitude_factor: Any = 1.0,
) -> xr.Dataset:
    """Rainflow damage per revolution of ``s_d(psi) + s_r`` records, with its standard error.

    Parameters
    ----------
    records : xarray.DataArray
        ``s_r`` records ``(realization, time, output)`` with ``time`` the azimuth [rad]
        (``simulate(..., store_records=True).record``).
    stress : PeriodicStress
        Added at each sample's azimuth.
    sn_curve : SNCurve
    amplitude_factor : float or array_like (output,)

    Returns
    -------
    xarray.Dataset
        ``rainflow`` and ``rainflow_standard_error`` (output), damage per rev (ASTM E1049
        rainflow, residue as half cycles, Miner), the mean over realisations and
        ``std / sqrt(R)``; ``damage(realization, output)`` per record.
    """
    from rotorrandom.fatigue.rainflow import rainflow_damage

    curve = _check_curve(sn_curve)
    if not isinstance(records, xr.DataArray) or "time" not in records.dims:
        raise InputError("records: allowed is a DataArray (realization, time, output) with "
                         "the azimuth as 'time' [rad]")
    da = records.transpose("realization", "output", "time")
    if da.sizes["output"] != stress.n_outputs:
        raise InputError(f"records have {da.sizes['output']} outputs, the deterministic "
                         f"stress {stress.n_outputs}: allowed is one each")
    psi = np.asarray(da["time"].values, dtype=float)
    factor = _factor(amplitude_factor, stress.n_outputs)
    total = (da + xr.DataArray(stress.value(psi).T, dims=("output", "time"))) \
        * xr.DataArray(factor, dims="output")
    dt = float(psi[1] - psi[0])
    rf = rainflow_damage(total.values, curve, dt=dt, frequency_unit="rad/s")
    revolutions = (psi.size - 1) * dt / (2 * np.pi)
    per_rev = rf.damage.values / revolutions  # (realization, output)
    R = per_rev.shape[0]
    se = per_rev.std(axis=0, ddof=1) / math.sqrt(R) if R > 1 else np.full(per_rev.shape[1],
                                                                          np.nan)
    coords = {"output": list(stress.output_names)}
    return xr.Dataset(
        {
            "rainflow": ("output", per_rev.mean(axis=0), {
                "units": "1", "long_name": "rainflow on records of s_d + s_r, damage per rev"}),
            "rainflow_standard_error": ("output", se, {"units": "1"}),
            "damage": (("realization", "output"), per_rev, {"units": "1"}),
        },
        coords=coords,
        attrs={"realizations": R, "revolutions": revolutions},
    )


def deterministic_random_damage(
    stress: PeriodicStress,
    sn_curve: Any,
    *,
    statistics: xr.Dataset | None = None,
    records: xr.DataArray | None = None,
    amplitude_factor: Any = 1.0,
) -> xr.Dataset:
    """Damage per revolution of ``s_d + s_r`` by every route, beside the deterministic one.

    Parameters
    ----------
    stress : PeriodicStress
        ``s_d``.
    sn_curve : SNCurve
    statistics : xarray.Dataset, optional
        :func:`~rotorrandom.fatigue.cyclostationary.azimuth_statistics` of ``s_r``;
        None: no random part.
    records : xarray.DataArray, optional
        Records of ``s_r`` for the rainflow reference (:func:`rainflow_damage_of_sum`).
    amplitude_factor : float or array_like (output,)

    Returns
    -------
    xarray.Dataset
        ``deterministic``, ``crossing_bound``, ``fu_cebon`` and, with records,
        ``rainflow``, ``rainflow_standard_error``, all (output) per rev.
    """
    kw = {"amplitude_factor": amplitude_factor}
    out = xr.Dataset({
        "deterministic": deterministic_damage(stress, sn_curve, **kw),
        "crossing_bound": crossing_bound_damage(stress, statistics, sn_curve, **kw),
        "fu_cebon": fu_cebon_damage(stress, statistics, sn_curve, **kw),
    })
    if records is not None:
        rf = rainflow_damage_of_sum(records, stress, sn_curve, **kw)
        out["rainflow"] = rf.rainflow
        out["rainflow_standard_error"] = rf.rainflow_standard_error
        out.attrs.update(rf.attrs)
    return out
