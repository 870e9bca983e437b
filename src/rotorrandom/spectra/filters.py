"""State-space shaping filters driven by unit white noise, and spectral factorisation."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from rotorrandom.errors import InputError
from rotorrandom.options import FrequencyUnit, check_option
from rotorrandom.quantities import check_number
from rotorrandom.spectra._checks import _omega_array


# --------------------------------------------------------------------- shaping filter
@dataclass(frozen=True)
class ShapingFilter:
    """State-space filter ``x' = a x + b w, y = c x + d w`` driven by unit white noise.

    ``E[w(t) w(t + tau)] = delta(tau)``, so the output PSD is ``|H(i omega)|^2 / (2 pi)``
    with ``H(s) = c (sI - a)^-1 b + d`` (``docs/contracts.md``), and the output
    variance is ``c P c^T`` with ``a P + P a^T + b b^T = 0`` (Lyapunov).

    Parameters
    ----------
    a, b, c, d : array_like
        ``a (n, n)``, ``b (n, 1)``, ``c (1, n)``, ``d (1, 1)``; real.
    frequency_unit : {"per rev", "rad/s"}
        Unit of the time in which the filter is written.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    frequency_unit: str = field(default="per rev")

    def __post_init__(self) -> None:
        try:
            a = np.atleast_2d(np.asarray(self.a, dtype=float))
            n = a.shape[0]
            b = np.asarray(self.b, dtype=float).reshape(n, -1) if n else np.zeros((0, 1))
            c = np.asarray(self.c, dtype=float).reshape(1, n)
            d = np.asarray(self.d, dtype=float).reshape(1, -1)
        except (TypeError, ValueError) as exc:
            raise InputError(
                f"a, b, c, d must be real arrays of shapes (n, n), (n, 1), (1, n), (1, 1): {exc}"
            ) from None
        if a.shape != (n, n):
            raise InputError(f"a must be square (n, n); got shape {a.shape}")
        if b.shape != (n, 1) or d.shape != (1, 1):
            raise InputError(
                f"b must be (n, 1) and d (1, 1) (one unit white-noise input); got b {b.shape}, "
                f"d {d.shape}"
            )
        for name, arr in (("a", a), ("b", b), ("c", c), ("d", d)):
            if not np.all(np.isfinite(arr)):
                raise InputError(f"{name} must be finite")
        check_option("frequency_unit", self.frequency_unit, FrequencyUnit)
        for name, arr in (("a", a), ("b", b), ("c", c), ("d", d)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def n_states(self) -> int:
        """Number of filter states ``n``."""
        return self.a.shape[0]

    def transfer(self, omega: object) -> np.ndarray:
        """Complex frequency response ``H(i omega) = c (i omega I - a)^-1 b + d``.

        Parameters
        ----------
        omega : array_like
            Angular frequencies (any shape) in the filter's ``frequency_unit``.

        Returns
        -------
        numpy.ndarray
            Complex, same shape as ``omega`` (batched ``numpy.linalg.solve``).
        """
        w = _omega_array(omega)
        n = self.n_states
        if n == 0:
            return np.full(w.shape, self.d[0, 0], dtype=complex)
        flat = w.reshape(-1)
        m = 1j * flat[:, None, None] * np.eye(n) - self.a  # (n_omega, n, n), batched solve
        x = np.linalg.solve(m, np.broadcast_to(self.b, (flat.size, n, 1)).astype(complex))
        h = (self.c @ x)[:, 0, 0] + self.d[0, 0]
        return h.reshape(w.shape)

    def psd(self, omega: object) -> np.ndarray:
        """Two-sided output PSD ``|H(i omega)|^2 / (2 pi)`` for unit white-noise input.

        Its integral over all omega is :meth:`variance` (finite when ``d = 0``).

        Parameters
        ----------
        omega : array_like
            As in :meth:`transfer`.

        Returns
        -------
        numpy.ndarray
            Same shape as ``omega``.
        """
        return np.abs(self.transfer(omega)) ** 2 / (2.0 * np.pi)

    def is_stable(self) -> bool:
        """Whether every eigenvalue of ``a`` has a negative real part.

        Returns
        -------
        bool
        """
        return self.n_states == 0 or bool(np.max(np.linalg.eigvals(self.a).real) < 0)

    def state_covariance(self) -> np.ndarray:
        """Stationary state covariance ``P`` solving ``a P + P a^T + b b^T = 0``.

        Returns
        -------
        numpy.ndarray
            ``(n, n)`` symmetric (``scipy.linalg.solve_continuous_lyapunov``).

        Raises
        ------
        InputError
            If the filter is unstable.
        """
        if not self.is_stable():
            raise InputError("the shaping filter is unstable (eigenvalue of a with Re >= 0)")
        p = scipy.linalg.solve_continuous_lyapunov(self.a, -self.b @ self.b.T)
        return 0.5 * (p + p.T)

    def variance(self) -> float:
        """Output variance ``c P c^T`` (Lyapunov).

        Returns
        -------
        float
            ``inf`` when ``d != 0`` (the output has a white-noise part).
        """
        if self.d[0, 0] != 0.0:
            return math.inf
        if self.n_states == 0:
            return 0.0
        return float((self.c @ self.state_covariance() @ self.c.T)[0, 0])

    def relative_degree(self) -> int:
        """Relative degree of ``H`` (decides which spectral moments are finite).

        Returns
        -------
        int
            0 if ``d != 0``, else the first ``j`` with Markov parameter
            ``c a^(j-1) b != 0`` (to rounding); the PSD decays as ``omega^(-2 j)``.
        """
        if self.d[0, 0] != 0.0:
            return 0
        scale = np.linalg.norm(self.c) * np.linalg.norm(self.b)
        anorm = max(np.linalg.norm(self.a, 2), 1e-300)
        v = self.b
        for j in range(1, self.n_states + 1):
            # Markov parameter c a^(j-1) b, zero to rounding relative to |c| |a|^(j-1) |b|
            if abs((self.c @ v)[0, 0]) > 1e-10 * scale * anorm ** (j - 1):
                return j
            v = self.a @ v
        return self.n_states + 1  # H == 0

    def derivative_filter(self, times: int = 1) -> ShapingFilter:
        """Filter whose output is the ``times``-th time derivative of this one's.

        Parameters
        ----------
        times : int
            Order of the derivative.

        Returns
        -------
        ShapingFilter
            Same ``a, b``, ``c a^times``; its variance is the moment ``m_(2 times)``.

        Raises
        ------
        InputError
            When the derivative contains white noise (``times >= relative_degree``),
            i.e. has infinite variance.
        """
        if times >= self.relative_degree():
            raise InputError(
                f"derivative of order {times} of this filter's output contains white noise "
                f"(relative degree {self.relative_degree()}): infinite variance"
            )
        c = self.c @ np.linalg.matrix_power(self.a, times)
        return ShapingFilter(self.a, self.b, c, np.zeros((1, 1)), self.frequency_unit)

    def to_azimuth(self, rotor_speed: float) -> ShapingFilter:
        """The same process written in azimuth time ``psi = Omega t``.

        With ``w(t) = sqrt(Omega) w_psi(psi)`` (both unit white noises),
        ``dx/dpsi = (a/Omega) x + (b/sqrt(Omega)) w_psi`` and
        ``y = c x + d sqrt(Omega) w_psi``; the PSD becomes ``Omega S(Omega nu)``.

        Parameters
        ----------
        rotor_speed : float
            ``Omega`` [rad/s].

        Returns
        -------
        ShapingFilter
            With ``frequency_unit="per rev"``.
        """
        if self.frequency_unit != "rad/s":
            raise InputError(
                f"to_azimuth needs a filter in rad/s; this one is in {self.frequency_unit!r}"
            )
        om = check_number("rotor_speed", rotor_speed, minimum=0.0, minimum_open=True)
        r = math.sqrt(om)
        return ShapingFilter(self.a / om, self.b / r, self.c, self.d * r, "per rev")


def _balanced_tf2ss(
    num: np.ndarray, den: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``scipy.signal.tf2ss`` followed by diagonal balancing of ``a``.

    The controllable companion form is badly scaled when the poles spread over
    decades (a Dryden pole at 1/T = 4e-4 beside one at 1: cond(a) ~ 4e7, and the
    Lyapunov variance lost 5e-7 relative). ``scipy.linalg.matrix_balance`` (LAPACK
    gebal, powers-of-two scaling, no permutation) gives a similar realisation
    ``T^-1 a T, T^-1 b, c T`` whose variance is accurate to rounding.
    """
    import scipy.signal  # here: its import (0.7 s, scipy.stats with it) is most commands' waste

    a, b, c, d = scipy.signal.tf2ss(num, den)
    if a.size == 0:
        return a, b, c, d
    _, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    return a * scale[None, :] / scale[:, None], b / scale[:, None], c * scale[None, :], d


def _series_state_space(
    system: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], filt: ShapingFilter
) -> ShapingFilter:
    """Filter for a SISO system driven by a shaping filter's output (states [system; filter])."""
    a_s, b_s, c_s, d_s = (np.atleast_2d(np.asarray(m, dtype=float)) for m in system)
    ns, nf = a_s.shape[0], filt.n_states
    a = np.block([[a_s, b_s @ filt.c], [np.zeros((nf, ns)), filt.a]])
    b = np.vstack([b_s @ filt.d, filt.b])
    c = np.hstack([c_s, d_s @ filt.c])
    d = d_s @ filt.d
    return ShapingFilter(a, b, c, d, filt.frequency_unit)


def _even_poly_from_filter(filt: ShapingFilter) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator polynomials (in s, highest power first) of ``H``."""
    if filt.n_states == 0:
        return np.array([filt.d[0, 0]]), np.array([1.0])
    import scipy.signal

    num, den = scipy.signal.ss2tf(filt.a, filt.b, filt.c, filt.d)
    return np.atleast_1d(np.trim_zeros(num[0], "f")) if np.any(num) else np.array([0.0]), den


def _para(p: np.ndarray) -> np.ndarray:
    """Coefficients of ``p(-s)`` from those of ``p(s)`` (highest power first)."""
    deg = len(p) - 1
    return p * (-1.0) ** (deg - np.arange(deg + 1))


def _spectral_factor(filters: Sequence[ShapingFilter]) -> ShapingFilter:
    """One minimum-phase filter whose PSD is the sum of the filters' PSDs.

    The sum of independent processes ``sum_i |H_i|^2 = N(s) N(-s) / (D(s) D(-s))``
    with ``D = prod D_i``; ``N(s)N(-s)`` is factored by keeping the left-half-plane
    roots of the even polynomial (spectral factorisation), so one noise input
    drives the sum and ``b`` keeps the contract's shape ``(n, 1)``.
    """
    unit = filters[0].frequency_unit
    parts = [_even_poly_from_filter(f) for f in filters]
    den = np.array([1.0])
    for _, d in parts:
        den = np.polymul(den, d)
    even = np.array([0.0])
    for i, (n_i, _) in enumerate(parts):
        term = np.polymul(n_i, _para(n_i))
        for j, (_, d_j) in enumerate(parts):
            if j != i:
                term = np.polymul(term, np.polymul(d_j, _para(d_j)))
        even = np.polyadd(even, term)
    even = np.trim_zeros(even, "f")
    if even.size == 0:
        return ShapingFilter(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[0.0]], unit)
    # even polynomial in s -> polynomial in z = s^2 (every other coefficient)
    deg = len(even) - 1
    z_poly = even[deg % 2 :: 2] if deg % 2 == 0 else None
    if z_poly is None:
        raise InputError("sum of spectra gave an odd numerator polynomial (internal error)")
    z_roots = np.roots(z_poly)
    s_roots = np.sqrt(z_roots.astype(complex))
    s_roots = np.where(s_roots.real > 0, -s_roots, s_roots)  # left half plane
    # zeros of the spectrum on the real omega axis: z = -omega0^2 has even multiplicity
    # and sqrt puts every copy at +i omega0; N(s) needs them in conjugate pairs
    on_axis = np.abs(s_roots.real) <= 1e-9 * np.maximum(1.0, np.abs(s_roots))
    if np.any(on_axis):
        axis = np.sort_complex(1j * np.abs(s_roots[on_axis].imag))
        axis[1::2] = np.conj(axis[1::2])
        s_roots = np.concatenate([s_roots[~on_axis], axis])
    num = np.real_if_close(np.poly(s_roots), tol=1e6) if s_roots.size else np.array([1.0])
    num = np.real(num)
    # N(s)N(-s) leading coefficient: (-1)^m lead(num)^2 k^2 = lead(even), m = deg(num)
    m = len(num) - 1
    k2 = even[0] / ((-1.0) ** m * num[0] ** 2)
    num = num * math.sqrt(max(k2, 0.0))
    a, b, c, d = _balanced_tf2ss(num, den)
    return ShapingFilter(a, b, c, d, unit)
