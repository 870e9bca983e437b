"""The Floquet factorisation of a stiff periodic system by slow-fast decoupling.

The rigid-element blade in forward flight is ``x' = (A_0 + E(t)) x`` with a constant
part whose highest modes lie at thousands per rev (2300/rev at 20 elements, 18 000/rev
at 40) and a periodic part E of norm about 1-5 with harmonics up to K (14 at
mu = 0.3, 45 at mu = 0.8 with reverse flow). Every time-stepping route to the
monodromy steps at the highest mode (h |A| < pi for the Magnus series), so its cost
grows with it. This module never steps at a mode that is far from the rest.

In the eigen-coordinates of A_0 (``A_0 = V Lambda V^-1``, ``F(t) = V^-1 E(t) V``) the
modes are grouped into clusters: two modes whose first-order coupling
``max_q |F_q,ij| / |i q - lambda_i + lambda_j|`` exceeds :data:`COUPLING_LIMIT`
(0.05) share a cluster (:func:`coupling_graph`; on the blade at mu = 0.3 the five to
seven lowest modes, every other mode alone). A periodic near-identity change of
coordinates ``zeta = (I + S(t)) eta`` with S zero on the clusters' diagonal blocks
makes the system block diagonal:

    eta' = D(t) eta,    D = Lambda + [F (I + S)]_bd,

where S solves the periodic Riccati-type equation (the off-block part of
``T' = (Lambda + F) T - T D`` with ``T = I + S``)::

    S' = Lambda S - S Lambda + [F (I + S)]_ob - S [F (I + S)]_bd ,

harmonic by harmonic ``S_q,ij = R_q,ij / (i q - lambda_i + lambda_j)`` for (i, j) in
different clusters, iterated to a fixed point on the decoupling's own grid of
``2 (2K + 1)`` azimuths (FFT; doubled until S and D are resolved, then interpolated
to the grid asked for). A column of S moves with its own cluster's columns alone,
so each group of columns is frozen once it has converged (the fast modes' columns
in 4-6 passes, the mid modes' in about 25 on the blade at mu = 0.3, where it
contracts by about 0.3 a pass). Where a group of columns diverges or stalls (a
resonance beyond the first-order test; tested per group, the groups being
independent iterations) the pair that grows names two clusters, which are joined
and widened to :data:`_WIDENING` times their frequency half-span, and it starts
again, at most :data:`_MAX_MERGES` times: at mu = 0.8 the reverse-flow harmonics
couple the low modes of the blade up to about 60/rev at 20 elements (a cluster of
27 modes), beyond 120/rev at 40 (35 modes, after 5 merges). The next attempt keeps
the columns that had converged in clusters the merge left alone (their equations
are unchanged), goes on with the other columns of those clusters from where they
were, and starts the merged clusters' columns from zero: on the blade at mu =
0.8 a failed attempt then takes 4 passes instead of 5-14 (the fixed point in all
6 attempts at 40 elements 7.7 -> 2.1 s, with the coarser starting grid of
:data:`_GRID_FACTOR`); a finer grid starts from the coarser
grid's S, interpolated (the block decoupling of periodic systems; Bittanti &
Colaneri 2009, *Periodic Systems*, ch. 1.2 for the Floquet-Lyapunov transformation;
the same construction as the Lyapunov-Perron / averaging transformation of a fast
oscillator, e.g. Sanders, Verhulst & Murdock 2007, *Averaging Methods in Nonlinear
Dynamical Systems*, ch. 2, here solved exactly rather than to one order).

Each cluster's block is then a small system whose frequencies lie near its centre
``i w_c`` (an integer, the mean of its modes' frequencies): after the shift
``eta_c = exp(i w_c t) y_c`` it is integrated by the sixth-order Magnus step at a
step set by its own norm, not by the highest mode, in real coordinates when the
cluster holds the conjugate of each of its modes (a single-mode cluster is solved
in closed form: its exponent is the mean of ``D_ii`` and its periodic factor
``exp(int (D_ii - mean))``). The factorisation of the whole system is

    Psi(t) = V (I + S(t)) blockdiag(Y_c(t)),

with ``Y_c`` the periodic modes of cluster c. It is accepted when the residual of the
Floquet equation ``Psi' = A Psi - Psi Lambda`` (spectral derivative on the grid) is
below :data:`RESIDUAL_TOL` relative to each mode's own scale ``|A psi_j| + |lambda_j
psi_j|``; otherwise :class:`DecouplingError` is raised and
:func:`~rotorrandom.periodic.floquet_factor.floquet_factors` keeps the Magnus monodromy.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.fft
import scipy.sparse
import scipy.sparse.csgraph

from rotorrandom.errors import ConvergenceError
from rotorrandom.periodic.expm import pade_expm
from rotorrandom.periodic.propagation import GAUSS_NODES_6, sixth_order_exponent
from rotorrandom.threads import one_blas_thread

__all__ = [
    "DecoupledFactors", "DecouplingError", "centred_periodic_modes", "coupling_graph",
    "decoupled_factors",
]

#: Divisors ``|i q - lambda_i + lambda_j|`` below this [per rev] are exact resonances
#: (repeated eigenvalues of identical uncoupled blades, or eigenvalues an integer
#: apart): that harmonic of S is left at zero, which is exact when nothing drives it
#: and is caught by the Floquet-equation residual when something does.
_RESONANT = 1e-8
#: Largest first-order size of the decoupling between two modes of different clusters.
COUPLING_LIMIT = 0.05
#: Fixed-point tolerance of the decoupling S (largest change relative to its size).
FIXED_POINT_TOL = 1e-14
#: Largest number of fixed-point passes.
MAX_PASSES = 60
#: A pass whose change exceeds the smallest change so far this many times diverges.
_GROWTH = 8.0
#: Three passes in a row each reducing the change by less than this factor: a
#: near-resonance slows the fixed point, and its pair is joined as for a divergence.
_SLOW_RATE = 0.7
#: Largest number of cluster merges after a divergence: the packaged blade at mu = 0.3
#: needs none; at mu = 0.8 the low modes couple up to about 60/rev through the
#: reverse-flow harmonics, reached in 5 widenings at 40 elements (5 failed attempts,
#: 0.15-0.3 s each on 256 azimuths once they carry the previous one's columns,
#: against 60 s for the Magnus monodromy).
_MAX_MERGES = 8
#: A diverging pair's cluster is widened to this many times its frequency half-span.
_WIDENING = 1.5
#: Azimuths of the decoupling grid per harmonic of A (at least; doubled until resolved,
#: each finer grid starting from the coarser S interpolated, which converges there in
#: 1-2 passes). 2 rather than 4: the merges are found at half the cost of a pass (on
#: the blade at mu = 0.8 the same pairs but the last, at 40 elements a 35-mode cluster
#: resolved at 1024 azimuths instead of a 41-mode one at 512; decoupled_factors
#: 7.0 -> 6.4 s at 40 elements, 1.8 -> 1.4 s at 20, 1.2 -> 0.9 s at mu = 0.3).
_GRID_FACTOR = 2
#: Largest grid of the decoupling: beyond it (coefficients with slowly decaying
#: harmonics, e.g. reverse flow at mu = 0.8) the Magnus monodromy is cheaper.
MAX_SAMPLES = 1024
#: Largest condition number of A_0's eigenvectors: a nearly defective A_0 (the double
#: pole of a Dryden gust filter) is left to the Magnus monodromy.
EIGENVECTOR_COND_LIMIT = 1e6
#: Relative residual of the Floquet equation that accepts the factorisation.
RESIDUAL_TOL = 1e-9
#: Relative energy of S's and the blocks' series above M/4 that counts as resolved
#: (amplitudes about 3e-13; the periodic modes' own test in floquet_factor is 1e-20).
#: 1e-25 rather than 1e-26: on the blade at mu = 0.8, 40 elements, S on 512 azimuths
#: has 2.3e-26 above harmonic 128 (3e-29 above 256, from 1024 azimuths), and the RMS
#: from it equals that from S on 1024 azimuths to 1e-14, at 1 s less.
_TAIL = 1e-25
#: Starting Magnus sub-step of a cluster block: h |D_c - i w_c| <= this (the sixth-order
#: step's error estimate is still asymptotic there: on the blocks of the blade at
#: mu = 0.8 (35 modes at 40 elements, 27 at 20) the estimate below is within 2 % of
#: the true error at h |D| = 0.75, 1.5 sub-steps of 2 per interval; the Magnus
#: series converges for h |D| < pi).
_STEP_NORM = 0.75
#: Largest estimated error of a block's interval maps at the finer of two sub-step
#: counts h, h/2 (their change / 63, the step being sixth order) that is accepted; the
#: Richardson-extrapolated maps are used. On the blade at mu = 0.8 (a 35-mode block at
#: 40 elements, 27 at 20), against maps at 24 and 48 sub-steps extrapolated: the
#: estimate at 2 and 4 sub-steps per interval is 4.7e-12 (8e-13 at 20 elements), the
#: extrapolated maps 9e-14 off (1e-14, the rounding floor); the previous test
#: (change <= 1e-12, accepted at 12 and 24 sub-steps) cost 7x the steps for the
#: same RMS to 5e-13.
BLOCK_RTOL = 1e-11
#: Largest number of sub-steps per grid interval of a block.
_MAX_PER = 256


class DecouplingError(ConvergenceError):
    """The slow-fast decoupling does not converge or is not resolved."""


class _Carried(NamedTuple):
    """The columns of S an attempt leaves for the next one (a merge, or a finer grid).

    Parameters
    ----------
    s : ndarray (M, n, n_kept), complex
        The kept columns of S (one of each conjugate pair) at the last pass, or
        interpolated to a finer grid.
    converged : ndarray (n_kept,) of bool
        Columns whose group had converged (below :data:`FIXED_POINT_TOL`) on this grid.
    clusters : list of ndarray
        The clusters of the attempt.
    """

    s: np.ndarray
    converged: np.ndarray
    clusters: list


class _ResonanceError(Exception):
    """The fixed point diverges through the coupling of modes i and j."""

    def __init__(self, i: int, j: int, carried: _Carried | None = None) -> None:
        super().__init__(i, j)
        self.pair = (i, j)
        self.carried = carried


class DecoupledFactors(NamedTuple):
    """Exponents and periodic modes of the decoupled factorisation (see module docstring).

    Parameters
    ----------
    exponents : ndarray (n,), complex
        Floquet exponents, branch centring each periodic mode on harmonic 0.
    psi : ndarray (M, n, n), complex
        Periodic modal matrix at ``t_k = 2 pi k / M``.
    samples : int
        M.
    clusters : list of ndarray
        Mode indices (of A_0's eigenvalues) of each cluster.
    passes : int
        Fixed-point passes of S.
    residual : float
        Relative residual of the Floquet equation.
    substeps : int
        Magnus sub-steps per revolution of the largest cluster block (0 if none).
    """

    exponents: np.ndarray
    psi: np.ndarray
    samples: int
    clusters: list
    passes: int
    residual: float
    substeps: int


def coupling_graph(lam: np.ndarray, f_coeffs: np.ndarray, limit: float) -> np.ndarray:
    """Which modes the decoupling must leave together: a first-order coupling above ``limit``.

    Modes i and j are joined when ``max_q |F_q,ij| / |i q - lambda_i + lambda_j|``
    (the first-order size of the decoupling S between them, harmonics q = -K..K)
    or the same for (j, i) exceeds ``limit``.

    Parameters
    ----------
    lam : ndarray (n,), complex
        Eigenvalues of A_0.
    f_coeffs : ndarray (2K+1, n, n), complex
        Harmonics of the periodic part in A_0's eigen-coordinates (zero at q = 0).
    limit : float
        Largest first-order coupling left to the decoupling.

    Returns
    -------
    ndarray (n, n) of bool
        Symmetric, False on the diagonal.
    """
    K = f_coeffs.shape[0] // 2
    q = np.arange(-K, K + 1)
    divisor = np.abs(1j * q[:, None, None] - (lam[:, None] - lam[None, :])[None])
    size = (np.abs(f_coeffs) / np.maximum(divisor, 1e-300)).max(axis=0)
    joined = (size > limit) | (limit < size.T)
    np.fill_diagonal(joined, False)
    return joined


def _components(joined: np.ndarray, lam: np.ndarray) -> list[np.ndarray]:
    """Connected components of the coupling graph, by their smallest mode frequency."""
    _, label = scipy.sparse.csgraph.connected_components(
        scipy.sparse.csr_matrix(joined), directed=False
    )
    groups = [np.flatnonzero(label == k) for k in range(label.max() + 1)]
    return sorted(groups, key=lambda g: float(lam[g].imag.min()))


class _Blocks(NamedTuple):
    """The block-diagonal D(t) on the grid: its diagonal, and each cluster's block.

    Parameters
    ----------
    diagonal : ndarray (M, n), complex
        ``D_ii(t_k)`` (the whole of D for a one-mode cluster).
    blocks : list of ndarray (M, m, m), complex
        ``D_c(t_k)`` of each cluster of more than one mode, in the order of the clusters.
    """

    diagonal: np.ndarray
    blocks: list


def _join_band(
    joined: np.ndarray, lam: np.ndarray, clusters: list[np.ndarray],
    pair: tuple[int, int], partner: np.ndarray,
) -> None:
    """Join the diverging pair's clusters, widened to :data:`_WIDENING` times their band.

    The two clusters of the pair (and their conjugates) become one, with every mode
    whose frequency lies within :data:`_WIDENING` (1.5) times the half-span of the
    joined cluster's frequencies from its centre: a divergence of the low modes'
    cluster at the next mode up (the blade at mu = 0.8, where reverse flow couples
    the low modes up to about 60/rev) is resolved in a few widenings (4 at 20
    elements) instead of one merge per mode pair; two fast modes that meet join
    alone (their band is their own).
    """
    i, j = pair
    members = np.concatenate([c for c in clusters if np.isin(c, [i, j]).any()])
    members = np.union1d(members, partner[members])
    freq = lam.imag
    low, high = float(freq[members].min()), float(freq[members].max())
    centre, half = 0.5 * (low + high), 0.5 * (high - low)
    band = np.union1d(members, np.flatnonzero(np.abs(freq - centre) <= _WIDENING * half))
    joined[np.ix_(band, band)] = True
    np.fill_diagonal(joined, False)


def _block_diagonal(
    lam: np.ndarray, f_coeffs: np.ndarray, clusters: list[np.ndarray], M: int,
    partner: np.ndarray, carried: _Carried | None = None, grids: dict | None = None,
) -> tuple[int, np.ndarray, _Blocks, int]:
    """S(t) and the block-diagonal D(t) on a grid of M azimuths, M doubled until resolved.

    ``D = Lambda + [F (I + S)]_bd`` is formed on the diagonal blocks alone (a row of
    F times a column of S per diagonal entry), not as the full product. ``carried``:
    the columns a failed attempt on the same grid left (:func:`_fixed_point`);
    ``grids``: F on each grid and the harmonic divisions, kept across attempts.
    """
    K, n = f_coeffs.shape[0] // 2, lam.size
    label = np.empty(n, dtype=int)
    for idx, c in enumerate(clusters):
        label[c] = idx
    off = label[:, None] != label[None, :]
    ks = np.arange(-K, K + 1)
    kept = np.arange(n) <= partner  # S's other columns are conjugates: the same tail
    grids = {} if grids is None else grids
    while True:
        if M not in grids:
            f_fft = np.zeros((M, n, n), dtype=complex)
            f_fft[ks % M] = f_coeffs
            grids[M] = (_samples(f_fft), _inverse_divisors(lam, np.flatnonzero(kept), M))
        f_t, inverse = grids[M]
        s_t, passes = _fixed_point(lam, f_t, off, clusters, partner, carried, inverse)
        if _tail(_series(s_t[:, :, kept])) <= _TAIL:  # then D, formed only here
            diagonal = lam + np.einsum("tij,tji->ti", f_t, s_t)
            diagonal += np.einsum("tii->ti", f_t)
            blocks = [f_t[:, c[:, None], c[None, :]] + f_t[:, c, :] @ s_t[:, :, c]
                      + np.diag(lam[c]) for c in clusters if c.size > 1]
            tail = max([_tail(_series(diagonal))]
                       + [_tail(_series(block)) for block in blocks])
            if tail <= _TAIL:
                return M, s_t, _Blocks(diagonal, blocks), passes
        if 2 * M > MAX_SAMPLES:
            raise DecouplingError(f"the decoupling is not resolved by {M} azimuths")
        M *= 2
        # the fixed point on the finer grid starts from S interpolated to it
        index = np.flatnonzero(kept)
        carried = _Carried(_interpolated(s_t[:, :, index], M),
                           np.zeros(index.size, dtype=bool), clusters)


def _conjugates(lam: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The index of each mode's complex conjugate (itself for a real mode).

    LAPACK's real eigensolver returns a complex pair as consecutive columns with
    exactly conjugate eigenvalues and eigenvectors; anything else is refused.
    """
    n = lam.size
    partner = np.arange(n)
    j = 0
    while j < n:
        if lam[j].imag != 0.0:
            if (j + 1 >= n or lam[j + 1] != np.conj(lam[j])
                    or not np.array_equal(v[:, j + 1], np.conj(v[:, j]))):
                raise DecouplingError("A_0's eigenvalues are not in exact conjugate pairs")
            partner[j], partner[j + 1] = j + 1, j
            j += 2
        else:
            j += 1
    return partner


def _series(values: np.ndarray) -> np.ndarray:
    """Fourier coefficients (FFT order) of samples on the uniform grid, axis 0."""
    return scipy.fft.fft(values, axis=0) / values.shape[0]


def _interpolated(values: np.ndarray, samples: int) -> np.ndarray:
    """Samples on a finer uniform grid of a series resolved on ``values``' grid (axis 0).

    Trigonometric interpolation: the Fourier coefficients padded with zeros above
    the coarse grid's Nyquist harmonic, whose own coefficient is split between +-M/2
    (exact for a series whose energy there is below the tail test's 1e-25).
    """
    M = values.shape[0]
    coeffs = _series(values)
    fine = np.zeros((samples, *values.shape[1:]), dtype=complex)
    half = M // 2
    fine[:half] = coeffs[:half]
    fine[samples - half + 1:] = coeffs[half + 1:]
    fine[half] = fine[samples - half] = 0.5 * coeffs[half]
    return _samples(fine)


def _samples(coeffs: np.ndarray) -> np.ndarray:
    return scipy.fft.ifft(coeffs, axis=0) * coeffs.shape[0]


def _tail(coeffs: np.ndarray) -> float:
    """Energy of a series above |q| = M/4 relative to its whole energy."""
    M = coeffs.shape[0]
    q = np.abs(np.fft.fftfreq(M, 1.0 / M))
    energy = (np.abs(coeffs) ** 2).reshape(M, -1).sum(axis=1)
    total = float(energy.sum())
    return float(energy[q > M // 4].sum()) / total if total > 0 else 0.0


def _column_groups(
    clusters: list[np.ndarray], col: np.ndarray, partner: np.ndarray, count: int
) -> np.ndarray:
    """Group label of each kept column: the kept columns one cluster's block products use.

    Column j of a pass depends on column j of S alone, except through ``S D`` on a
    cluster's block, which couples the columns of S in that cluster (kept, or the
    conjugates of kept ones): those are iterated, and frozen, together.
    """
    label = np.arange(count)

    def root(k: int) -> int:
        while label[k] != k:
            k = label[k]
        return k

    for c in clusters:
        members = [int(col[k]) if col[k] >= 0 else int(col[partner[k]]) for k in c]
        for k in members[1:]:
            label[root(k)] = root(members[0])
    return np.array([root(k) for k in range(count)])


def _reusable(carried: _Carried | None, clusters: list[np.ndarray], kept: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Which kept columns a failed attempt's values serve: as they are, and as a start.

    Column j's equation (:func:`_fixed_point`) holds F, Lambda and the columns of
    S in its own cluster alone, masked to the rows outside that cluster: where
    the cluster is the same set of modes as in the failed attempt, so is the
    equation and so its fixed point. A column that had converged there is
    converged here (on the same grid); one that had not goes on from where it
    was (the same iteration). The columns of the merged clusters start from zero:
    started from the diverged attempt's values, the new cluster of 27 modes of the
    blade at mu = 0.8, 20 elements, is taken for diverging too (a growing
    component that passes from zero do not reach in their 10 passes) and is
    widened twice more, to 35 modes.

    Returns
    -------
    converged, same : ndarray (n_kept,) of bool
    """
    same = np.zeros(kept.size, dtype=bool)
    if carried is None:
        return same, same
    before = {frozenset(c.tolist()) for c in carried.clusters}
    for c in clusters:
        if frozenset(c.tolist()) in before:
            same[np.isin(kept, c)] = True
    return same & carried.converged, same


def _all_columns(s: np.ndarray, partner: np.ndarray) -> np.ndarray:
    """S (M, n, n) from its kept columns (one of each conjugate pair, real modes):
    ``S_{:,j'} = conj(P S_{:,j})``, P the row permutation ``partner``."""
    M, n, _ = s.shape
    kept = np.flatnonzero(np.arange(n) <= partner)
    col = np.full(n, -1)
    col[kept] = np.arange(kept.size)
    full = np.empty((M, n, n), dtype=complex)
    full[:, :, kept] = s
    rest = np.flatnonzero(col < 0)
    full[:, :, rest] = np.conj(s[:, partner[:, None], col[partner[rest]][None, :]])
    return full


def _inverse_divisors(lam: np.ndarray, kept: np.ndarray, M: int) -> np.ndarray:
    """``1 / (i q - lambda_i + lambda_j)`` (M, n, kept columns), zero at resonances."""
    q = np.fft.fftfreq(M, 1.0 / M)
    divisor = 1j * q[:, None, None] - (lam[:, None] - lam[None, kept])[None]
    live = np.abs(divisor) >= _RESONANT
    return np.where(live, 1.0 / np.where(live, divisor, 1.0), 0.0)


def _fixed_point(
    lam: np.ndarray, f_t: np.ndarray, off: np.ndarray, clusters: list[np.ndarray],
    partner: np.ndarray, carried: _Carried | None = None,
    inverse: np.ndarray | None = None,
) -> tuple[np.ndarray, int]:
    """The decoupling S(t) on the grid, by fixed-point passes in the harmonic domain.

    One pass is ``S <- L^-1 ([F (I + S)]_ob - S [F (I + S)]_bd)`` (module docstring),
    ``L^-1`` the division by ``i q - lambda_i + lambda_j`` harmonic by harmonic. A is
    real, so with ``partner`` the conjugate of each mode ``S_{i' j'} = conj(S_ij)``:
    only one column of each conjugate pair is computed (one batched n x n/2
    product and two FFTs a pass). It contracts linearly (about 0.3 a pass on the
    packaged blade, whose clusters are joined above a first-order coupling of 0.05).
    A column of S is updated from itself and its cluster's columns alone, so a group
    of columns (:func:`_column_groups`) whose change is below the tolerance is
    frozen and the passes go on with the rest (a Jacobi iteration stopped per
    independent block): on the blade the fast modes' columns converge in 4-6
    passes, the mid modes' (near-resonant with the low cluster at harmonics 8-11)
    in 25, and a pass costs the columns still moving (35-50 % of the work of
    iterating all columns to the last pass). A failed attempt (a divergence,
    :class:`_ResonanceError`) carries its columns to the next one, which keeps
    those converged in clusters the merge left as they were (:func:`_reusable`;
    on the blade at mu = 0.8 the fast modes' columns, iterated once instead of in
    each of the 5 attempts).
    """
    M, n = f_t.shape[:2]
    kept = np.flatnonzero(np.arange(n) <= partner)  # one mode of each pair, real modes
    col = np.full(n, -1)
    col[kept] = np.arange(kept.size)
    if inverse is None:
        inverse = _inverse_divisors(lam, kept, M)
    # zero on the clusters' diagonal blocks: the division also takes the off-block part
    inv = (inverse, off[:, kept])
    blocks = [c for c in clusters if c.size > 1]
    group = _column_groups(clusters, col, partner, kept.size)
    s = np.zeros((M, n, kept.size), dtype=complex)
    if carried is not None and carried.s.shape[0] != M:
        carried = None
    reuse, same = _reusable(carried, clusters, kept)
    # a group is frozen from the start only with all its columns reused
    partial = np.zeros(kept.size, dtype=bool)
    np.logical_or.at(partial, group, ~reuse)
    reuse &= ~partial[group]
    if carried is not None:
        # the other columns of unchanged clusters go on from the carried ones
        # (finite ones); those of the merged clusters start from zero
        start = same & np.isfinite(carried.s).all(axis=(0, 1))
        s[:, :, start] = carried.s[:, :, start]
    active = np.flatnonzero(~reuse)
    frozen_scale = max(1.0, float(np.abs(s).max()))
    work = _ActiveColumns(f_t, kept, col, partner, blocks, inv, s, active)
    change = scale = np.inf
    # each group's largest change: the best and last so far, and its slow passes
    best = np.full(kept.size, np.inf)
    last = np.full(kept.size, np.inf)
    slow = np.zeros(kept.size, dtype=int)
    for passes in range(1, MAX_PASSES + 1):
        new, moved = work.step()
        column = moved.max(axis=0)
        change = float(column.max())
        scale = max(frozen_scale, float(np.abs(new).max()))
        done = np.ones(kept.size, dtype=bool)
        done[active] = column <= FIXED_POINT_TOL * scale
        moving = np.zeros(kept.size, dtype=bool)
        np.logical_or.at(moving, group, ~done)
        if not moving.any():
            s[:, :, active] = new
            return _all_columns(s, partner), passes
        # the divergence test per group (the groups are independent iterations: a
        # slowly growing one is seen before it dominates the largest change)
        mine = np.zeros(kept.size)
        np.maximum.at(mine, group[active], np.where(np.isfinite(column), column, np.inf))
        live = np.zeros(kept.size, dtype=bool)
        live[group[active]] = True
        live &= moving
        slow = np.where(live & (mine > _SLOW_RATE * last), slow + 1, 0)
        best = np.where(live, np.minimum(best, mine), best)
        last = np.where(live, mine, last)
        diverging = live & ((mine > _GROWTH * best) | (slow >= 3) | ~np.isfinite(mine))
        if diverging.any():
            # a resonance the first-order test did not see (two modes meeting at a
            # harmonic beyond K): the entry that grows most in a diverging group
            # names the pair to join
            grown = np.where(diverging[group[active]][None, :], moved, -1.0)
            i, j = np.unravel_index(np.argmax(np.where(np.isfinite(grown), grown, np.inf)),
                                    grown.shape)
            s[:, :, active] = new
            raise _ResonanceError(int(i), int(kept[active[j]]),
                                  _Carried(s, ~moving[group], clusters))
        still = moving[group]
        if still[active].all():
            work.s = new
            continue
        s[:, :, active] = new
        frozen_scale = max(frozen_scale, float(np.abs(new[:, :, ~still[active]]).max()))
        active = np.flatnonzero(still)
        work = _ActiveColumns(f_t, kept, col, partner, blocks, inv, s, active)
    raise DecouplingError(
        f"the slow-fast decoupling did not converge in {passes} passes (last change "
        f"{change:.2g} of {scale:.2g})"
    )


class _ActiveColumns:
    """The fixed-point pass of :func:`_fixed_point` on the kept columns still moving.

    Holds contiguous copies of those columns of S, F and the harmonic divisors, so
    that a pass is one batched product, two FFTs and a few elementwise operations
    on them alone.
    """

    def __init__(self, f_t: np.ndarray, kept: np.ndarray, col: np.ndarray,
                 partner: np.ndarray, blocks: list[np.ndarray],
                 inv: tuple[np.ndarray, np.ndarray], s: np.ndarray,
                 active: np.ndarray) -> None:
        self.f_t = f_t
        self.f_a = f_t[:, :, kept[active]]
        inverse, off = inv  # the divisions, and the off-block mask of the kept columns
        self.inv = inverse[:, :, active] * off[None, :, active]
        self.s = s[:, :, active]
        self.diagonal = (kept[active], np.arange(active.size))
        local = np.full(kept.size, -1)
        local[active] = np.arange(active.size)
        self.partner = partner
        # per active block: its modes that are kept columns and those that are the
        # conjugates of kept ones (each with the local column it comes from), and
        # the local columns of its kept modes
        self.blocks = []
        for c in blocks:
            mine = c[col[c] >= 0]
            if mine.size == 0 or local[col[mine[0]]] < 0:  # conjugate block, or frozen
                continue
            conj = col[c] < 0
            source = local[np.where(conj, col[partner[c]], col[c])]
            self.blocks.append((c[~conj], source[~conj], c[conj], source[conj],
                                local[col[mine]]))

    def _block_product(self, s: np.ndarray, g: np.ndarray,
                       block: tuple[np.ndarray, ...]) -> np.ndarray:
        """``S_{:,c} [F (I + S)]_{c,c}`` at the block's kept columns, from kept columns.

        The block's columns of S that are conjugates of kept ones are
        ``S_{:,k'} = conj(P S_{:,k})`` (P the row permutation ``partner``), so their
        share of the product is ``P conj(S_{:,k} conj(Y))``: two products on the
        kept columns instead of gathering the conjugate columns.
        """
        plain, plain_at, mirrored, mirrored_at, where = block
        y = g[:, :, where]
        out = s[:, :, plain_at] @ y[:, plain]
        if mirrored.size:
            out += np.conj(s[:, :, mirrored_at] @ np.conj(y[:, mirrored]))[:, self.partner]
        return out

    def step(self) -> tuple[np.ndarray, np.ndarray]:
        """One pass: the new active columns of S and each entry's largest change."""
        s = self.s
        g = self.f_t @ s
        g += self.f_a  # F (I + S)
        d = g[:, self.diagonal[0], self.diagonal[1]]  # its diagonal at these columns
        products = [
            (block[-1], self._block_product(s, g, block) - s[:, :, block[-1]]
             * d[:, None, block[-1]])
            for block in self.blocks
        ]
        g -= s * d[:, None, :]  # less S times the diagonal blocks (their off part)
        for where, extra in products:
            g[:, :, where] -= extra
        # the division by i q - lambda_i + lambda_j (zero on the diagonal blocks)
        new = scipy.fft.fft(g, axis=0)
        new *= self.inv
        new = scipy.fft.ifft(new, axis=0)
        moved = np.abs(new - s).max(axis=0)
        return new, moved


def _scalar_modes(d_t: np.ndarray) -> tuple[complex, np.ndarray]:
    """Exponent and periodic factor of a one-mode block ``eta' = d(t) eta``."""
    M = d_t.size
    coeffs = _series(d_t)
    exponent = complex(coeffs[0])
    q = np.fft.fftfreq(M, 1.0 / M)
    integral = np.zeros_like(coeffs)
    nz = q != 0
    integral[nz] = coeffs[nz] / (1j * q[nz])
    integral[0] = -integral[nz].sum()  # the integral from 0: zero at t = 0
    return exponent, np.exp(_samples(integral))


def _block_maps(shifted: np.ndarray, per: int, real: bool = False) -> np.ndarray:
    """Sixth-order Magnus maps of the M grid intervals, ``per`` sub-steps each.

    The step of Blanes, Casas, Oteo & Ros (2009), "The Magnus expansion and some of
    its applications", *Phys. Rep.* 470, eq. (257), from the block at the three
    Gauss-Legendre nodes of the sub-step
    (:func:`~rotorrandom.periodic.propagation.sixth_order_exponent`, the exponent the
    time-varying step maps use, here without a noise block).

    The block at the nodes of sub-step s of every interval at once is an inverse
    FFT of its harmonics times ``exp(i q (s + c) h)``; the sub-steps are applied in
    turn (memory M m^2, not M per m^2). ``real``: the block's samples are real (its
    harmonics Hermitian, ``X_-q = conj(X_q)``), evaluated by a real inverse FFT of
    harmonics 0..M/2 and stepped in real arithmetic.
    """
    M, m, _ = shifted.shape
    h = 2 * np.pi / (M * per)
    if real:
        q = np.arange(M // 2 + 1)
        harmonics = shifted[: M // 2 + 1].copy()
        harmonics[M // 2] = 0.0  # the Nyquist term (below the tail test's 1e-25)

        def at(offset: float) -> np.ndarray:
            phase = np.exp(1j * q * offset)[:, None, None]
            return scipy.fft.irfft(harmonics * phase, n=M, axis=0) * M
    else:
        q = np.fft.fftfreq(M, 1.0 / M)

        def at(offset: float) -> np.ndarray:
            return scipy.fft.ifft(shifted * np.exp(1j * q * offset)[:, None, None], axis=0) * M

    maps = np.broadcast_to(np.eye(m, dtype=float if real else complex), (M, m, m)).copy()
    for step in range(per):
        nodes = [(at((step + c) * h), None) for c in GAUSS_NODES_6]
        omega, _ = sixth_order_exponent(*nodes, h)
        maps = pade_expm(omega) @ maps  # batched at every order (small norms)
    return maps


def _real_basis(partner: np.ndarray) -> np.ndarray | None:
    """Unitary T with ``T D T^H`` real for every D of the conjugate structure of A's modes.

    ``partner`` (local to a cluster) pairs each mode with its conjugate; for a pair
    (j, j') the coordinates ``(eta_j + eta_j') / sqrt(2)`` and ``i (eta_j - eta_j') /
    sqrt(2)`` are real when ``eta_j' = conj(eta_j)``, a real mode is its own
    coordinate. None if a partner lies outside the cluster.
    """
    m = partner.size
    if np.any(partner < 0):
        return None
    t = np.zeros((m, m), dtype=complex)
    r2 = 1.0 / math.sqrt(2.0)
    for j in range(m):
        k = int(partner[j])
        if k == j:
            t[j, j] = 1.0
        elif j < k:
            t[j, j], t[j, k] = r2, r2
            t[k, j], t[k, k] = 1j * r2, -1j * r2
    return t


def _block_modes(d_coeffs: np.ndarray, centre: int, partner: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, int]:
    """Exponents and periodic modes Y(t_k) (M, m, m) of a cluster block, by Magnus steps.

    ``d_coeffs`` are the block's Fourier coefficients (FFT order, M of them); the
    shifted block ``D_c - i centre I`` is stepped at ``h |.| <= _STEP_NORM`` at
    first, the sub-steps doubled until the finer maps' error estimated from the
    change (sixth order: the change is 63 times the finer maps' error; Hairer,
    Norsett & Wanner 1993, *Solving ODEs I*, ch. II.4, Richardson extrapolation) is
    at most :data:`BLOCK_RTOL`, then Richardson-extrapolated.
    A cluster closed under conjugation (``partner``, local indices, -1 outside) with
    centre 0 is stepped in the real coordinates of :func:`_real_basis` (a quarter
    of the complex arithmetic) and its maps turned back.
    """
    M, m, _ = d_coeffs.shape
    shifted = d_coeffs.copy()
    shifted[0] -= 1j * centre * np.eye(m)
    norm = float(np.abs(shifted).sum(axis=0).sum(axis=1).max())
    per = max(1, math.ceil(2 * np.pi * norm / (M * _STEP_NORM)))
    basis = _real_basis(partner) if centre == 0 else None
    if basis is not None:
        real = basis @ shifted @ basis.conj().T

        def maps_at(count: int) -> np.ndarray:
            return basis.conj().T @ _block_maps(real, count, real=True) @ basis
    else:
        def maps_at(count: int) -> np.ndarray:
            return _block_maps(shifted, count)
    coarse = maps_at(per)
    while True:
        fine = maps_at(2 * per)
        per *= 2
        # the step is sixth order: the coarse maps' error is 64 times the fine maps',
        # so the change between them is 63 times the fine maps' error
        estimate = float(np.abs(fine - coarse).max()) / 63.0
        if estimate <= BLOCK_RTOL or per >= _MAX_PER:
            break
        coarse = fine
    if estimate > BLOCK_RTOL:
        raise DecouplingError(
            f"a cluster block's Magnus maps are {estimate:.2g} off at {per} sub-steps per "
            "interval"
        )
    intervals = fine + (fine - coarse) / 63.0
    running = np.empty((M + 1, m, m), dtype=complex)
    running[0] = np.eye(m)
    for k in range(M):
        running[k + 1] = intervals[k] @ running[k]
    mult, vec = np.linalg.eig(running[M])
    exponents = np.log(mult) / (2 * np.pi)
    # branch: from the block's own mode nearest each eigenvector (the block is nearly
    # diagonal in A_0's modes), so modes above the grid's Nyquist rate start centred
    mean = np.diag(d_coeffs[0]) - 1j * centre
    nearest = mean[np.argmax(np.abs(vec), axis=0)]
    exponents = exponents + 1j * np.round(nearest.imag - exponents.imag)
    exponents, y, _ = centred_periodic_modes(running[:M], vec, exponents)
    return exponents + 1j * centre, y, M * per


def centred_periodic_modes(
    running: np.ndarray, vec: np.ndarray, exponents: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Periodic modes ``Phi(t_k) v_j exp(-lambda_j t_k)``, each exponent's branch moved
    until its mode's FFT is centred on harmonic 0 (one pass normally suffices).

    Parameters
    ----------
    running : ndarray (M, n, n)
        ``Phi(t_k, 0)`` at ``t_k = 2 pi k / M``.
    vec : ndarray (n, n)
        Monodromy eigenvectors, one per column.
    exponents : ndarray (n,), complex
        Their exponents on a starting branch.

    Returns
    -------
    exponents : ndarray (n,), complex
        On the centred branches.
    modes : ndarray (M, n, n), complex
        The periodic modes on the grid.
    energy : ndarray (M, n)
        Each mode's FFT energy per harmonic (FFT order).
    """
    M = running.shape[0]
    t = 2 * np.pi * np.arange(M) / M
    q = np.fft.fftfreq(M, 1.0 / M)
    for _ in range(8):
        modes = running @ vec * np.exp(-np.outer(t, exponents))[:, None, :]
        energy = (np.abs(scipy.fft.fft(modes, axis=0)) ** 2).sum(axis=1)
        shift = np.round((q[:, None] * energy).sum(axis=0) / energy.sum(axis=0))
        if not np.any(shift):
            return exponents, modes, energy
        exponents = exponents + 1j * shift
    modes = running @ vec * np.exp(-np.outer(t, exponents))[:, None, :]
    return exponents, modes, (np.abs(scipy.fft.fft(modes, axis=0)) ** 2).sum(axis=1)


@one_blas_thread()
def decoupled_factors(a: np.ndarray, samples: int) -> DecoupledFactors:
    """Floquet exponents and periodic modes of ``x' = A(t) x`` by slow-fast decoupling.

    Parameters
    ----------
    a : ndarray (2K+1, n, n)
        Fourier coefficients of A(t), harmonics -K..K (``PeriodicSystem.a``).
    samples : int
        Azimuths M of the grid of the result (a power of two). The fixed point runs
        on its own grid of ``2 (2K + 1)`` azimuths rounded up to a power of two,
        doubled while the series of S or of the blocks are not resolved, and S and
        D are interpolated to ``samples`` when that is finer.

    Returns
    -------
    DecoupledFactors

    Raises
    ------
    DecouplingError
        If A_0 is nearly defective, the fixed point does not converge after
        :data:`_MAX_MERGES` cluster merges, is not resolved by :data:`MAX_SAMPLES`
        azimuths, or
        the Floquet equation's residual exceeds :data:`RESIDUAL_TOL`.
    """
    K = a.shape[0] // 2
    n = a.shape[1]
    a0 = a[K].real
    lam, v = np.linalg.eig(a0)
    lam = lam.astype(complex)
    v = v.astype(complex) / np.linalg.norm(v, axis=0)
    condition = float(np.linalg.cond(v))
    if not condition <= EIGENVECTOR_COND_LIMIT:  # nearly defective A_0 (a double pole)
        raise DecouplingError(
            f"A_0's eigenvector condition number {condition:.3g} > {EIGENVECTOR_COND_LIMIT:g}"
        )
    v_inv = np.linalg.inv(v)
    f_coeffs = v_inv @ a @ v
    f_coeffs[K] = 0.0
    joined = coupling_graph(lam, f_coeffs, COUPLING_LIMIT)
    partner = _conjugates(lam, v)
    # the fixed point on its own grid (doubled until S and D are resolved), then
    # interpolated to the grid asked for
    M = 1 << (_GRID_FACTOR * (2 * K + 1) - 1).bit_length()
    carried = None
    grids: dict = {}
    for _ in range(_MAX_MERGES + 1):
        clusters = _components(joined, lam)
        try:
            M, s_t, d_t, passes = _block_diagonal(lam, f_coeffs, clusters, M, partner,
                                                  carried, grids)
            break
        except _ResonanceError as resonance:
            _join_band(joined, lam, clusters, resonance.pair, partner)
            carried = resonance.carried
    else:
        raise DecouplingError(
            f"the slow-fast decoupling still diverges after {_MAX_MERGES} cluster merges"
        )
    if samples > M:  # S from its kept columns interpolated (the others are conjugates)
        s_t = _all_columns(_interpolated(s_t[:, :, np.arange(n) <= partner], samples),
                           partner)
        M = samples
        d_t = _Blocks(_interpolated(d_t.diagonal, samples),
                      [_interpolated(block, samples) for block in d_t.blocks])
    # Psi = V (I + S) Y with Y block diagonal: each cluster's columns of V (I + S)
    # times its block of Y (a column scaling for a one-mode cluster)
    psi = np.matmul(v, s_t)
    psi += v
    exponents = np.empty(n, dtype=complex)
    substeps = 0
    blocks = iter(d_t.blocks)
    for c in clusters:
        if c.size == 1:
            i = int(c[0])
            exponents[i], y_i = _scalar_modes(d_t.diagonal[:, i])
            psi[:, :, i] *= y_i[:, None]
            continue
        centre = round(float(lam[c].imag.mean()))
        where = {int(k): idx for idx, k in enumerate(c)}
        local = np.array([where.get(int(partner[k]), -1) for k in c])
        ex, yc, steps = _block_modes(_series(next(blocks)), centre, local)
        exponents[c] = ex
        psi[:, :, c] = psi[:, :, c] @ yc
        substeps = max(substeps, steps)
    residual = _floquet_residual(a, psi, exponents)
    if not residual <= RESIDUAL_TOL:
        raise DecouplingError(
            f"the decoupled Floquet factorisation leaves a residual {residual:.2g} > "
            f"{RESIDUAL_TOL:g}"
        )
    return DecoupledFactors(exponents, psi, M, clusters, passes, residual, substeps)


def _floquet_residual(a: np.ndarray, psi: np.ndarray, exponents: np.ndarray) -> float:
    """``max |Psi' - A Psi + Psi Lambda| / (|A| |Psi|)`` on the grid (spectral derivative)."""
    M = psi.shape[0]
    K = a.shape[0] // 2
    q = np.fft.fftfreq(M, 1.0 / M)
    dpsi = scipy.fft.fft(psi, axis=0)
    dpsi *= (1j * q)[:, None, None]
    dpsi = scipy.fft.ifft(dpsi, axis=0)
    # A(t) is real: from its harmonics 0..K by a real inverse FFT, and times Psi as a
    # real matrix times Psi's real and imaginary parts side by side (a view)
    half = np.zeros((M // 2 + 1, *a.shape[1:]), dtype=complex)
    half[: K + 1] = a[K:]
    a_t = scipy.fft.irfft(half, n=M, axis=0) * M
    a_psi = (a_t @ np.ascontiguousarray(psi).view(np.float64)).view(complex)
    dpsi -= a_psi
    dpsi += psi * exponents[None, None, :]  # the residual
    # per column, relative to that mode's own scale |A psi_j| + |lambda_j psi_j|: the
    # fast modes' large |A| must not hide an error of the slow ones
    scale = np.abs(a_psi).max(axis=(0, 1)) + np.abs(exponents) * np.abs(psi).max(axis=(0, 1))
    return float((np.abs(dpsi).max(axis=(0, 1)) / scale).max())
