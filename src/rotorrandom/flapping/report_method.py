"""The report's "proposed method": eq. 3.3.13 / B-2 solved as the sparse system B-3.

Fourier-transforming eq. 3.3.9 and *assuming* that transforms at different
frequencies are uncorrelated, E[B*(w1) B(w2)] = 0 for w1 != w2 (eq. 3.3.8), the
report obtains the functional equation (eq. 3.3.13, general phases eq. B-2)::

    |D(w)|^2 S(w) + |P(w)|^2 S(w-1) + |Q(w)|^2 S(w+1)
        = c3^2 Sa(w) + (a3^2/4) (Sa(w-1) + Sa(w+1))

    D(w)     = c2 - w^2 + i c1 w
    |P(w)|^2 = (a1^2 (w-1)^2 + 2 a1 a2 (w-1) sin(th2-th1) + a2^2) / 4
    |Q(w)|^2 = (a1^2 (w+1)^2 - 2 a1 a2 (w+1) sin(th2-th1) + a2^2) / 4

Re-derived here because the scan is partly unreadable: transforming
sin(t+th) x(t) -> (e^{i th} X(w-1) - e^{-i th} X(w+1)) / (2i) gives the coefficient
of B(w-1) as (a1 (w-1) e^{i th1} - i a2 e^{i th2}) / 2 and of B(w+1) as
(-a1 (w+1) e^{-i th1} + i a2 e^{-i th2}) / 2, whose squared moduli are the above.
For th1 = 0, th2 = pi/2 they reduce to ((a1 (w-1) + a2)/2)^2 and
((a2 - a1 (w+1))/2)^2, as in EQUATIONS.md.

Eq. B-3: on the grid w_k = k dw with dw = 1/n (so w +- 1 are the grid points
k +- n), using S(-w) = S(w) and S = 0 beyond the last grid point, B-2 becomes a
sparse linear system A S = R, solved here with :func:`scipy.sparse.linalg.spsolve`.

The assumption of eq. 3.3.8 is not true for a periodically modulated response (its
transforms at w and w +- 1 are correlated), so this is an approximation; it is
reproduced faithfully, including unphysical results such as negative spectral
values, which are reported (``negative_values``), never clipped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from rotorrandom.quantities import check_integer, check_number

__all__ = ["ReportSolution", "solve_report_method"]


@dataclass(frozen=True)
class ReportSolution:
    """The solution of eq. B-3 on its grid.

    Attributes
    ----------
    omega : ndarray
        Grid w_k = k / n, k = 0..K [per rev].
    psd : ndarray
        S_k, two-sided flapping PSD on the grid (may contain negative values).
    matrix : scipy.sparse.csr_matrix
        The B-3 matrix A.
    rhs : ndarray
        The right-hand side R (the modulated input spectrum, eq. A-3).
    points_per_rev : int
        n.
    """

    omega: np.ndarray
    psd: np.ndarray
    matrix: scipy.sparse.csr_matrix
    rhs: np.ndarray
    points_per_rev: int

    @property
    def residual(self) -> float:
        """max |A S - R| / max |R|: how well the discrete equations B-3 are satisfied."""
        return float(np.max(np.abs(self.matrix @ self.psd - self.rhs)) / np.max(np.abs(self.rhs)))

    @property
    def negative_values(self) -> int:
        """Number of grid points where the method gives a negative spectral density."""
        return int(np.count_nonzero(self.psd < 0))

    def variance(self) -> float:
        """Integral of S over all w (two-sided), trapezoidal rule on the B-3 grid."""
        return float(2.0 * np.trapezoid(self.psd, self.omega))

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        """S at arbitrary w by linear interpolation on the grid (S even, 0 beyond)."""
        return np.interp(np.abs(np.asarray(omega, dtype=float)), self.omega, self.psd, right=0.0)


def report_coefficients(equation, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """|D(w)|^2, |P(w)|^2, |Q(w)|^2 of eq. B-2 (see the module docstring)."""
    e = equation
    w = np.asarray(omega, dtype=float)
    s = np.sin(e.th2 - e.th1)
    d2 = (e.c2 - w**2) ** 2 + (e.c1 * w) ** 2
    p2 = (e.a1**2 * (w - 1) ** 2 + 2 * e.a1 * e.a2 * (w - 1) * s + e.a2**2) / 4
    q2 = (e.a1**2 * (w + 1) ** 2 - 2 * e.a1 * e.a2 * (w + 1) * s + e.a2**2) / 4
    return d2, p2, q2


def solve_report_method(
    equation, input_rhs, *, points_per_rev: int = 64, omega_max: float = 12.0
) -> ReportSolution:
    """Solve eq. B-3 for the flapping PSD on the grid w_k = k / points_per_rev.

    Parameters
    ----------
    equation : FlappingEquation
        Eq. 3.3.9 coefficients.
    input_rhs : callable
        w -> right-hand side of eq. B-2, c3^2 Sa(w) + (a3^2/4)(Sa(w-1) + Sa(w+1))
        (the time-averaged spectrum of the modulated input, eq. A-3).
    points_per_rev : int
        n, grid points per 1/rev (>= 2).
    omega_max : float
        Last grid frequency [per rev]; S is taken as 0 beyond it (the report's
        "S_{k+n} -> 0 for large k").

    Returns
    -------
    ReportSolution
    """
    n = check_integer("points_per_rev", points_per_rev, minimum=2)
    omega_max = check_number("omega_max", omega_max, minimum=1.0, minimum_open=True,
                             unit="per rev")
    last = int(np.ceil(omega_max * n))
    k = np.arange(last + 1)
    omega = k / n
    d2, p2, q2 = report_coefficients(equation, omega)
    # S(w-1): grid index k - n, folded by S(-w) = S(w)
    lower = np.abs(k - n)
    # S(w+1): grid index k + n, dropped beyond the last grid point (S = 0 there)
    upper = k + n
    keep = upper <= last
    rows = np.concatenate([k, k, k[keep]])
    cols = np.concatenate([k, lower, upper[keep]])
    vals = np.concatenate([d2, p2, q2[keep]])
    matrix = scipy.sparse.csr_matrix((vals, (rows, cols)), shape=(last + 1, last + 1))
    rhs = np.asarray(input_rhs(omega), dtype=float)
    psd = scipy.sparse.linalg.spsolve(matrix.tocsc(), rhs)
    return ReportSolution(omega=omega, psd=psd, matrix=matrix, rhs=rhs, points_per_rev=n)
