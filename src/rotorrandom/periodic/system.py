"""The linear periodic state-space system, held by its Fourier coefficients.

    x' = A(t) x + B(t) u,    y = C(t) x + D(t) u,    A, B, C, D 2*pi-periodic in t,

t the azimuth (rotor speed 1). Every model of the report is of this form
(DESIGN.md): the flapping blade in forward flight (eq. 3.1.1, 3.3.9), the
discretised blade in hover (eq. 4.2.1, constant), the blade in forward flight.
The system is a value (read-only coefficients) that the solvers take:
:func:`~rotorrandom.periodic.floquet_multipliers`,
:func:`~rotorrandom.periodic.harmonic_psd`, :func:`~rotorrandom.periodic.covariance`,
:func:`~rotorrandom.periodic.discretize` and the others are module functions of
the sibling modules, which import this one; this module imports none of them.
What they derive from a system is cached in :mod:`rotorrandom.periodic.cache`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from rotorrandom.errors import InputError, RotorRandomWarning
from rotorrandom.quantities import check_integer, check_number

__all__ = ["PeriodicSystem", "Truncation", "as_periodic_system", "state_matrices"]

#: Relative tolerance of the conjugate-symmetry check (real-valued matrices in time).
_REAL_RTOL = 1e-10


def _as_coefficients(name: str, value: Any) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=complex)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: could not read {value!r} as a numeric array") from exc
    if arr.ndim != 3 or arr.shape[0] % 2 != 1:
        raise InputError(
            f"{name}: Fourier coefficients must have shape (2K+1, rows, cols) with an odd "
            f"leading axis (index j <-> harmonic j - K); got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: coefficients contain NaN or infinity")
    half = arr.shape[0] // 2
    scale = max(float(np.abs(arr).max()), 1.0)
    asym = float(np.abs(arr - np.conj(arr[::-1])).max()) if arr.size else 0.0
    if asym > _REAL_RTOL * scale:
        raise InputError(
            f"{name}: coefficients are not conjugate-symmetric (c[K+k] = conj(c[K-k]) is "
            f"required for a matrix real in time); largest asymmetry {asym:.3g} (K={half})"
        )
    # symmetrise exactly so that matrices(t) is real to rounding
    return 0.5 * (arr + np.conj(arr[::-1]))


def _pad(arr: np.ndarray, harmonics: int) -> np.ndarray:
    extra = harmonics - arr.shape[0] // 2
    if extra == 0:
        return arr
    return np.pad(arr, ((extra, extra), (0, 0), (0, 0)))


class Truncation(NamedTuple):
    """How :meth:`PeriodicSystem.from_functions` truncated the Fourier series.

    Parameters
    ----------
    harmonics : int
        K kept (harmonics -K..K).
    tail : float
        Estimated dropped tail ``sum_{|k|>K} max_ij |c_k[i, j]|`` relative to the
        largest coefficient ``max_k max_ij |c_k[i, j]|``, the worst of A, B, C, D
        (each relative to its own largest coefficient). It bounds the sup-norm error
        of the truncated matrices, ``max_t max_ij |A(t) - A_K(t)|``, relative to that
        largest coefficient.
    tolerance : float
        The tolerance asked for.
    samples : int
        Samples per period of the final FFT.
    converged : bool
        Whether ``tail <= tolerance`` (False when ``max_harmonics`` was reached).
    """

    harmonics: int
    tail: float
    tolerance: float
    samples: int
    converged: bool


#: Largest number of samples per period of from_functions (2^17).
_MAX_SAMPLES = 1 << 17
#: Coefficients below this multiple of machine epsilon times the largest one are rounding.
_ROUNDING = 64 * np.finfo(float).eps


def _sampled_functions(matrices: Callable[[np.ndarray], Sequence[Any]], t: np.ndarray):
    """The user's vectorised matrices at azimuths t, checked: a tuple of (nt, r, c) arrays."""
    values = matrices(t)
    if not isinstance(values, tuple | list) or len(values) not in (3, 4):
        raise InputError(
            "matrices: must return a tuple (A, B, C) or (A, B, C, D) of arrays of shape "
            "(nt, rows, cols) for an array of nt azimuths"
        )
    out = []
    for name, value in zip("ABCD", values, strict=False):
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InputError(f"matrices: {name}(t) is not a real numeric array") from exc
        if arr.ndim != 3 or arr.shape[0] != t.size:
            raise InputError(
                f"matrices: {name}(t) must have shape ({t.size}, rows, cols) for {t.size} "
                f"azimuths (vectorised over t); got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise InputError(f"matrices: {name}(t) contains NaN or infinity")
        out.append(arr)
    return tuple(out)


def _tail_fraction(spectrum: np.ndarray, coarse: np.ndarray, samples: int) -> np.ndarray:
    """Relative dropped tail for each K = 0..samples/4 of one matrix's FFT coefficients.

    ``spectrum`` is the FFT (divided by the count) on ``samples`` points, ``coarse``
    on ``samples / 2`` points. Harmonics |k| <= samples/4 are read from ``spectrum``.
    The part of the series beyond them, added to every tail, is the larger of two
    estimates: the aliasing of the coarse grid, ``sum_{|k|<=samples/4}
    max|c_coarse[k] - c[k]|`` (the coarse coefficient k contains c[k +- samples/2],
    so this sums the harmonics samples/4..3 samples/4), and the extrapolation of the
    last octave, ``S1 r / (1 - r)`` with S1 the sum over samples/8 < |k| <= samples/4
    and r the ratio of the two octave sums below it (exact for a power law
    |c_k| ~ k^-p, r = 2^(1-p); the last octave itself is the most aliased);
    infinite if the octaves do not decrease.
    """
    quarter = samples // 4
    ks = np.arange(-quarter, quarter + 1)
    fine = np.abs(spectrum[ks % samples]).reshape(ks.size, -1).max(axis=1)
    alias = np.abs(coarse[ks % (samples // 2)] - spectrum[ks % samples])
    alias = alias.reshape(ks.size, -1).max(axis=1)
    scale = float(fine.max())
    if scale == 0.0:
        return np.zeros(quarter + 1)
    fine = np.where(fine > _ROUNDING * scale, fine, 0.0)
    alias = np.where(alias > _ROUNDING * scale, alias, 0.0)
    per_k = fine[quarter:].copy()  # |k| = 0..quarter, both signs summed
    per_k[1:] += fine[:quarter][::-1]
    last = float(per_k[quarter // 2 + 1 :].sum())
    # the decay ratio from the two octaves below the last (less aliased than the last)
    middle = float(per_k[quarter // 4 + 1 : quarter // 2 + 1].sum())
    before = float(per_k[quarter // 8 + 1 : quarter // 4 + 1].sum())
    if last == 0.0:
        extrapolated = 0.0
    elif before <= middle or middle <= last:
        extrapolated = np.inf
    else:
        ratio = middle / before
        extrapolated = last * ratio / (1.0 - ratio)
    beyond = max(float(alias.sum()), extrapolated)
    # tail(K) = sum_{K < |k| <= quarter} + the estimate beyond quarter
    tail = np.concatenate([np.cumsum(per_k[::-1])[::-1][1:], [0.0]])
    return (tail + beyond) / scale


def _labels(name: str, given: Sequence[str] | None, count: int, stem: str) -> tuple[str, ...]:
    if given is None:
        return tuple(f"{stem}{i}" for i in range(count))
    labels = tuple(str(v) for v in given)
    if len(labels) != count:
        raise InputError(f"{name}: {len(labels)} names given for {count} {stem}s: {labels!r}")
    return labels


class PeriodicSystem:
    """Linear system with 2*pi-periodic matrices, stored as Fourier coefficients.

    ``A(t) = sum_k a[k + K] exp(i k t)`` for ``k = -K..K`` (likewise B, C, D); t is
    the azimuth, so frequencies are per rev. The coefficients must be
    conjugate-symmetric, ``a[K + k] = conj(a[K - k])``, so the matrices are real in
    time. Matrices given with fewer harmonics are zero-padded to the largest K, and
    all-zero outer harmonics are dropped.

    Parameters
    ----------
    a : array_like, shape (2K+1, n, n)
        State-matrix coefficients.
    b : array_like, shape (2K+1, n, m)
        Input-matrix coefficients.
    c : array_like, shape (2K+1, p, n)
        Output-matrix coefficients.
    d : array_like, shape (2K+1, p, m), optional
        Feed-through coefficients; zero if omitted.
    state_names, input_names, output_names : sequence of str, optional
        Labels used as coordinates of results (default ``state0``, ``input0``, ...).

    Attributes
    ----------
    a, b, c, d : ndarray (complex, read-only)
        Coefficients, all with the same K.
    n_states, n_inputs, n_outputs, harmonics : int

    Raises
    ------
    InputError
        Wrong shapes, inconsistent dimensions, non-finite or non-conjugate-symmetric
        coefficients; the message names the argument.
    """

    def __init__(
        self,
        a: Any,
        b: Any,
        c: Any,
        d: Any = None,
        *,
        state_names: Sequence[str] | None = None,
        input_names: Sequence[str] | None = None,
        output_names: Sequence[str] | None = None,
    ) -> None:
        a = _as_coefficients("a", a)
        b = _as_coefficients("b", b)
        c = _as_coefficients("c", c)
        n = a.shape[1]
        if a.shape[2] != n or n == 0:
            raise InputError(f"a: state matrix must be square and non-empty; got {a.shape[1:]}")
        if b.shape[1] != n or b.shape[2] == 0:
            raise InputError(f"b: expected {n} rows (states) and >= 1 column; got {b.shape[1:]}")
        if c.shape[2] != n or c.shape[1] == 0:
            raise InputError(f"c: expected {n} columns (states) and >= 1 row; got {c.shape[1:]}")
        m, p = b.shape[2], c.shape[1]
        if d is None:
            d = np.zeros((1, p, m), dtype=complex)
        d = _as_coefficients("d", d)
        if d.shape[1:] != (p, m):
            raise InputError(f"d: expected shape (2K+1, {p}, {m}); got {d.shape}")
        harmonics = max(x.shape[0] // 2 for x in (a, b, c, d))
        mats = [_pad(x, harmonics) for x in (a, b, c, d)]
        # drop all-zero outer harmonics (they only enlarge the Hill matrices)
        while harmonics > 0 and not any(np.any(x[[0, -1]]) for x in mats):
            mats = [x[1:-1] for x in mats]
            harmonics -= 1
        self.a, self.b, self.c, self.d = (np.ascontiguousarray(x) for x in mats)
        for x in (self.a, self.b, self.c, self.d):
            x.flags.writeable = False
        self.harmonics = harmonics
        self.n_states, self.n_inputs, self.n_outputs = n, m, p
        self.state_names = _labels("state_names", state_names, n, "state")
        self.input_names = _labels("input_names", input_names, m, "input")
        self.output_names = _labels("output_names", output_names, p, "output")
        #: how from_functions truncated the series (None when built from coefficients)
        self.truncation: Truncation | None = None
        self._functions: Callable[[np.ndarray], tuple[np.ndarray, ...]] | None = None
        #: azimuths in [0, 2 pi) where the exact functions have kinks (from_functions)
        self.kinks: np.ndarray = np.zeros(0)

    # ------------------------------------------------------------------ construction
    @classmethod
    def constant(cls, a: Any, b: Any, c: Any, d: Any = None, **names: Any) -> PeriodicSystem:
        """A time-invariant system (only the 0th Fourier coefficient).

        Parameters
        ----------
        a, b, c : array_like, 2-D
            State, input and output matrices.
        d : array_like, 2-D, optional
            Feed-through matrix.
        **names
            ``state_names``, ``input_names``, ``output_names``.

        Returns
        -------
        PeriodicSystem
        """
        mats = []
        for name, value in (("a", a), ("b", b), ("c", c), ("d", d)):
            if value is None:
                mats.append(None)
                continue
            arr = np.asarray(value, dtype=float)
            if arr.ndim != 2:
                raise InputError(f"{name}: a constant system needs a 2-D matrix; got {arr.shape}")
            mats.append(arr[None])
        return cls(*mats, **names)

    @classmethod
    def from_samples(
        cls,
        matrices: Callable[[float], Sequence[Any]],
        harmonics: int,
        samples: int | None = None,
        **names: Any,
    ) -> PeriodicSystem:
        """Fourier coefficients by FFT of a user function sampled over the period.

        Parameters
        ----------
        matrices : callable
            ``matrices(t) -> (A, B, C)`` or ``(A, B, C, D)`` for a scalar azimuth t.
        harmonics : int
            Number K of harmonics kept.
        samples : int, optional
            Samples over the period (default ``max(8 (K + 1), 32)``). Harmonics above
            ``samples / 2`` alias into the kept ones; choose ``samples`` large enough.
        **names
            ``state_names``, ``input_names``, ``output_names``.

        Returns
        -------
        PeriodicSystem
        """
        harmonics = check_integer("harmonics", harmonics, minimum=0)
        samples = (
            max(8 * (harmonics + 1), 32)
            if samples is None
            else check_integer("samples", samples, minimum=2 * harmonics + 1)
        )
        t = 2 * np.pi * np.arange(samples) / samples
        values = [tuple(np.asarray(m, dtype=float) for m in matrices(float(ti))) for ti in t]
        if len(values[0]) not in (3, 4):
            raise InputError("matrices: must return (A, B, C) or (A, B, C, D)")
        coeffs = []
        ks = np.arange(-harmonics, harmonics + 1)
        for j in range(len(values[0])):
            stack = np.stack([v[j] for v in values])  # (samples, r, c)
            spectrum = np.fft.fft(stack, axis=0) / samples
            coeffs.append(spectrum[ks % samples])
        return cls(*coeffs, **names)

    @classmethod
    def from_functions(
        cls,
        matrices: Callable[[np.ndarray], Sequence[Any]],
        *,
        tolerance: float = 1e-9,
        max_harmonics: int = 512,
        kinks: Any = None,
        **names: Any,
    ) -> PeriodicSystem:
        """A system from matrices given as functions of azimuth, harmonics chosen to a tolerance.

        The functions are sampled on ``N`` equispaced azimuths (N a power of two, from
        64, doubled as needed up to ``4 (max_harmonics + 1)``) and transformed by FFT.
        For each of A, B, C, D the *dropped tail*

            tail(K) = sum_{|k| > K} max_ij |c_k[i, j]|  /  max_k max_ij |c_k[i, j]|

        is estimated: harmonics up to N/4 are read from the N-point FFT, and the
        part of the series beyond N/4 is the larger of the aliasing error of the
        N/2-point FFT (its difference from the N-point one, which sums the
        harmonics N/4..3N/4) and the extrapolation of the last octave's decay
        (exact for a power law |c_k| ~ k^-p); measured on |sin t| (|c_k| ~ k^-2)
        it over-estimates the true tail by 1.2-1.6, so it is conservative. The
        tail bounds the sup-norm error of the truncated matrix,
        ``max_t max_ij |A(t) - A_K(t)| <= tail(K) max|c|``. The smallest K with
        ``tail(K) <= tolerance`` for every matrix is kept; N is doubled until such
        a K is found within the sampled band, so the aliasing of the kept
        coefficients is below the tolerance too.

        Coefficients with kinks (e.g. reverse flow, ``|U_T|``) decay only
        algebraically: a jump in the p-th derivative gives ``|c_k| ~ k^-(p+1)``
        and ``tail(K) ~ K^-p``, so the tolerance is what controls the truncation
        error (sup norm), and K grows like ``tolerance^(-1/p)``. If
        ``max_harmonics`` is reached first, a RotorRandomWarning names the
        tail achieved; :attr:`truncation` records K, the tail and the sample count.

        Time-domain solvers integrate the exact functions: :meth:`matrices`
        evaluates ``matrices`` itself (not the truncated series), so
        :func:`~rotorrandom.periodic.monodromy`, the Magnus ``covariance``,
        :func:`~rotorrandom.periodic.discretize` and the simulation see the kinks
        exactly; the frequency-domain solvers (``harmonic_psd``,
        ``hill_exponents``, the spectral covariance) use the truncated
        coefficients, which differ from the functions by at most the tail in sup
        norm. :meth:`series` keeps the exact functions.

        Parameters
        ----------
        matrices : callable
            ``matrices(t) -> (A, B, C)`` or ``(A, B, C, D)`` for an ndarray of nt
            azimuths, returning real arrays of shapes (nt, n, n), (nt, n, m),
            (nt, p, n) and (nt, p, m) (vectorised over t), 2*pi-periodic.
        tolerance : float
            Allowed relative dropped tail (sup norm, see above), in [1e-13, 1).
        max_harmonics : int
            Largest K (>= 0).
        kinks : array_like, optional
            Azimuths [rad] where the functions are continuous but not smooth (the
            reverse-flow kinks of |U_T|); the Magnus maps cut their sub-steps there
            (:meth:`breakpoints`). Taken modulo 2 pi.
        **names
            ``state_names``, ``input_names``, ``output_names``.

        Returns
        -------
        PeriodicSystem
            With :attr:`truncation` set (a :class:`Truncation`).

        Warns
        -----
        RotorRandomWarning
            If ``max_harmonics`` harmonics leave a tail above ``tolerance``.
        """
        if not callable(matrices):
            raise InputError(f"matrices = {matrices!r}: allowed is a callable of the azimuths")
        tol = check_number("tolerance", tolerance, minimum=1e-13, maximum=1.0, maximum_open=True)
        top = check_integer("max_harmonics", max_harmonics, minimum=0)
        top_samples = min(max(64, 1 << (4 * (top + 1) - 1).bit_length()), _MAX_SAMPLES)
        samples = 64
        t = 2 * np.pi * np.arange(samples // 2) / (samples // 2)
        coarse = [np.fft.fft(v, axis=0) / v.shape[0] for v in _sampled_functions(matrices, t)]
        values = None
        while True:
            t = 2 * np.pi * np.arange(samples) / samples
            values = _sampled_functions(matrices, t)
            spectra = [np.fft.fft(v, axis=0) / samples for v in values]
            if len(spectra) != len(coarse):
                raise InputError("matrices: returned a different number of matrices at two calls")
            tails = np.max([_tail_fraction(s, c, samples) for s, c in zip(spectra, coarse,
                                                                        strict=True)], axis=0)
            within = np.flatnonzero(tails[: top + 1] <= tol)
            if within.size:
                harmonics, converged = int(within[0]), True
                break
            if samples >= top_samples:
                harmonics = min(top, samples // 4)
                converged = False
                break
            coarse, samples = spectra, 2 * samples
        tail = float(tails[harmonics])
        if not converged:
            warnings.warn(
                f"PeriodicSystem.from_functions: max_harmonics = {top} reached with a relative "
                f"dropped tail (sup norm) of {tail:.3g} > tolerance = {tol:g}; the series is "
                f"truncated at K = {harmonics}",
                RotorRandomWarning,
                stacklevel=2,
            )
        ks = np.arange(-harmonics, harmonics + 1)
        system = cls(*(s[ks % samples] for s in spectra), **names)
        system.truncation = Truncation(harmonics, tail, tol, samples, converged)
        system._functions = _CheckedFunctions(matrices)
        if kinks is not None:
            points = np.asarray(kinks, dtype=float).reshape(-1)
            if not np.all(np.isfinite(points)):
                raise InputError(f"kinks = {kinks!r}: allowed are finite azimuths [rad]")
            system.kinks = np.unique(np.mod(points, 2 * np.pi))
        return system

    def to_periodic_system(self) -> PeriodicSystem:
        """Return self (every object with this method is accepted where a system is)."""
        return self

    def __repr__(self) -> str:
        return (
            f"PeriodicSystem(n_states={self.n_states}, n_inputs={self.n_inputs}, "
            f"n_outputs={self.n_outputs}, harmonics={self.harmonics})"
        )

    @property
    def is_constant(self) -> bool:
        """True if all coefficients other than the 0th are zero."""
        K = self.harmonics
        return all(not np.any(np.delete(x, K, axis=0)) for x in (self.a, self.b, self.c, self.d))

    # ------------------------------------------------------------------ evaluation
    def breakpoints(self, lo: float, hi: float) -> np.ndarray:
        """Azimuths in (lo, hi) where :meth:`matrices` has kinks (the periodic ``kinks``).

        Empty unless the system evaluates exact functions given with ``kinks``
        (:meth:`from_functions`); a Fourier series is smooth.

        Parameters
        ----------
        lo, hi : float
            The span [rad].

        Returns
        -------
        ndarray
            Sorted azimuths.
        """
        if self._functions is None or self.kinks.size == 0 or not hi > lo:
            return np.zeros(0)
        turns = np.arange(np.floor(lo / (2 * np.pi)), np.floor(hi / (2 * np.pi)) + 1)
        points = (self.kinks[None, :] + 2 * np.pi * turns[:, None]).reshape(-1)
        return np.sort(points[(points > lo) & (points < hi)])

    def matrices(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Real matrices A(t), B(t), C(t), D(t), vectorised over t.

        The Fourier series, or for a system made by :meth:`from_functions` the
        exact functions it was made from (so time-domain solvers integrate those).

        Parameters
        ----------
        t : array_like
            Azimuths [rad]; flattened.

        Returns
        -------
        A, B, C, D : ndarray
            Shapes (nt, n, n), (nt, n, m), (nt, p, n), (nt, p, m).
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        if self._functions is not None:
            values = self._functions(t)
            if len(values) == 3:
                values = (*values, np.zeros((t.size, self.n_outputs, self.n_inputs)))
            return tuple(values)  # type: ignore[return-value]
        return self._series_at(t, ("a", "b", "c", "d"))  # type: ignore[return-value]

    def state_matrices(self, t: Any) -> tuple[np.ndarray, np.ndarray]:
        """A(t) and B(t) of :meth:`matrices` alone: the integrators' nodes need no C, D.

        The Fourier series of C and D are not evaluated (a system made from
        functions evaluates them all and returns the first two).
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        if self._functions is not None:
            a, b = tuple(self._functions(t))[:2]
            return a, b
        return self._series_at(t, ("a", "b"))  # type: ignore[return-value]

    def _series_at(self, t: np.ndarray, names: tuple[str, ...]) -> tuple[np.ndarray, ...]:
        """The named coefficient series at the azimuths t."""
        # the real series X(t) = X_0 + sum_{k>0} (2 Re X_k cos kt - 2 Im X_k sin kt)
        # (conjugate symmetry) as one real matrix product (nt, 2K+1) @ (2K+1, rows * cols)
        harmonics = self.harmonics
        ks = np.arange(1, harmonics + 1)
        angle = np.outer(t, ks)
        basis = np.concatenate([np.ones((t.size, 1)), np.cos(angle), np.sin(angle)], axis=1)
        return tuple(
            (basis @ self._real_series(name)).reshape(t.size, *getattr(self, name).shape[1:])
            for name in names
        )

    def _real_series(self, name: str) -> np.ndarray:
        """Coefficients [X_0, 2 Re X_k, -2 Im X_k] (k = 1..K) as a (2K+1, rows * cols) array."""
        cache = self.__dict__.setdefault("_real_coefficients", {})
        x = getattr(self, name)
        key = (name, id(x))
        if key not in cache:
            harmonics = self.harmonics
            upper = x[harmonics + 1:]
            real = np.concatenate([x[harmonics:harmonics + 1].real, 2 * upper.real,
                                   -2 * upper.imag])
            cache[key] = np.ascontiguousarray(real.reshape(2 * harmonics + 1, -1))
        return cache[key]

    # ------------------------------------------------------------------ connection
    def series(self, filters: Any) -> PeriodicSystem:
        """Put unit-white-noise shaping filters in front of the inputs.

        Filter j (``z_j' = a_j z_j + b_j w_j``, ``u_j = c_j z_j + d_j w_j``) drives
        input j. The result has states ``[x, z_1, ..., z_m]`` (filter states after
        the system states), the white noises ``w_j`` as inputs and the outputs
        ``y = C x + D (c z + d w)``::

            A_s = [[A, B Cf], [0, Af]],  B_s = [[B Df], [Bf]],
            C_s = [C, D Cf],             D_s = D Df,

        with ``Af, Bf, Cf, Df`` block-diagonal over the filters.

        Parameters
        ----------
        filters : ShapingFilter or sequence of them, one per input
            Objects with attributes ``a (q,q)``, ``b (q,r)``, ``c (1,q)``,
            ``d (1,r)`` (``rotorrandom.spectra.ShapingFilter``); an object with a
            ``shaping_filter()`` method (a rational ``Spectrum``) is also accepted.

        Returns
        -------
        PeriodicSystem
            Driven by unit white noise (contracts: E[w(t) w(t+tau)] = delta(tau)).
        """
        if not isinstance(filters, list | tuple):
            filters = [filters]
        if len(filters) != self.n_inputs:
            raise InputError(
                f"filters: {len(filters)} given for a system with {self.n_inputs} inputs; "
                "one shaping filter per input is required"
            )
        blocks = []
        for j, f in enumerate(filters):
            if not hasattr(f, "a") and hasattr(f, "shaping_filter"):
                f = f.shaping_filter()
            try:
                fa, fb, fc, fd = (
                    np.atleast_2d(np.asarray(getattr(f, k), dtype=float))
                    for k in ("a", "b", "c", "d")
                )
            except AttributeError as exc:
                raise InputError(
                    f"filters[{j}]: {f!r} is not a shaping filter (needs attributes a, b, c, d)"
                ) from exc
            q, r = fb.shape
            if fa.shape != (q, q) or fc.shape != (1, q) or fd.shape != (1, r):
                raise InputError(
                    f"filters[{j}]: inconsistent shapes a{fa.shape} b{fb.shape} c{fc.shape} "
                    f"d{fd.shape}; expected a (q,q), b (q,r), c (1,q), d (1,r)"
                )
            blocks.append((fa, fb, fc, fd))
        units = {str(getattr(f, "frequency_unit", "per rev")) for f in filters}
        if len(units) > 1:
            raise InputError(
                f"filters: shaping filters in different time units {sorted(units)}; the system "
                "has one time (azimuth: convert rad/s filters with .to_azimuth(rotor_speed))"
            )
        af = scipy.linalg.block_diag(*[bl[0] for bl in blocks])
        bf = scipy.linalg.block_diag(*[bl[1] for bl in blocks])
        cf = scipy.linalg.block_diag(*[bl[2] for bl in blocks])
        df = scipy.linalg.block_diag(*[bl[3] for bl in blocks])
        n, nf, r = self.n_states, af.shape[0], bf.shape[1]
        n_harm = 2 * self.harmonics + 1
        K = self.harmonics
        a = np.zeros((n_harm, n + nf, n + nf), dtype=complex)
        a[:, :n, :n] = self.a
        a[:, :n, n:] = self.b @ cf
        a[K, n:, n:] = af
        b = np.zeros((n_harm, n + nf, r), dtype=complex)
        b[:, :n, :] = self.b @ df
        b[K, n:, :] = bf
        c = np.concatenate([self.c, self.d @ cf], axis=2)
        d = self.d @ df
        filter_names = [f"filter{j}_{i}" for j, bl in enumerate(blocks) for i in range(len(bl[0]))]
        noise_names = [
            f"noise{j}_{i}" for j, bl in enumerate(blocks) for i in range(bl[1].shape[1])
        ]
        out = PeriodicSystem(
            a,
            b,
            c,
            d,
            state_names=[*self.state_names, *filter_names],
            input_names=noise_names,
            output_names=self.output_names,
        )
        if self._functions is not None:
            out.truncation = self.truncation
            out._functions = _SeriesFunctions(self._functions, af, bf, cf, df, n)
            out.kinks = self.kinks
        return out


class _CheckedFunctions:
    """The user's vectorised matrices, checked at every call (picklable if they are)."""

    def __init__(self, matrices: Callable[[np.ndarray], Sequence[Any]]) -> None:
        self.matrices = matrices

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        return _sampled_functions(self.matrices, t)


class _SeriesFunctions:
    """The exact matrices of :meth:`PeriodicSystem.series` from the exact ones of the system."""

    def __init__(self, functions, af, bf, cf, df, n) -> None:
        self.functions, self.af, self.bf, self.cf, self.df, self.n = functions, af, bf, cf, df, n

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        af, bf, cf, df, n = self.af, self.bf, self.cf, self.df, self.n
        a, b, c, *rest = self.functions(t)
        d = rest[0] if rest else np.zeros((t.size, c.shape[1], b.shape[2]))
        nf = af.shape[0]
        big = np.zeros((t.size, n + nf, n + nf))
        big[:, :n, :n] = a
        big[:, :n, n:] = b @ cf
        big[:, n:, n:] = af
        return (big, np.concatenate([b @ df, np.broadcast_to(bf, (t.size, *bf.shape))], axis=1),
                np.concatenate([c, d @ cf], axis=2), d @ df)


def state_matrices(system: Any, t: Any) -> tuple[np.ndarray, np.ndarray]:
    """A(t) and B(t) of any system the integrators take, without its outputs where it can.

    ``system.state_matrices(t)`` (:class:`PeriodicSystem`,
    :class:`~rotorrandom.periodic.time_varying.TimeVaryingSystem`: C and D are not
    evaluated), else the first two of ``system.matrices(t)`` (an object that offers
    only that, e.g. a wrapper around a system).

    Parameters
    ----------
    system : object
        With ``state_matrices(t)`` or ``matrices(t) -> (A, B, ...)``.
    t : array_like
        Times or azimuths; flattened.

    Returns
    -------
    A, B : ndarray
    """
    own = getattr(system, "state_matrices", None)
    if own is not None:
        return own(t)
    a, b = tuple(system.matrices(t))[:2]
    return a, b


def as_periodic_system(obj: Any, name: str = "system") -> PeriodicSystem:
    """The PeriodicSystem of ``obj`` (itself, or ``obj.to_periodic_system()``).

    Every solver of :mod:`rotorrandom.periodic` takes its ``system`` argument
    through this function, so a model (e.g. a ``FlappingEquation``) can be
    passed where a system is.

    Parameters
    ----------
    obj : PeriodicSystem or object with ``to_periodic_system()``
        E.g. a ``FlappingEquation``.
    name : str
        Argument name used in the error message.

    Returns
    -------
    PeriodicSystem
        The system.

    Raises
    ------
    InputError
        If ``obj`` has no ``to_periodic_system`` method.
    """
    convert = getattr(obj, "to_periodic_system", None)
    if convert is None:
        raise InputError(
            f"{name}: expected a PeriodicSystem or an object with to_periodic_system(); "
            f"got {type(obj).__name__}"
        )
    return convert()
