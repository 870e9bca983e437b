"""Transition matrices and noise covariances of a linear periodic system over intervals.

One primitive serves the monodromy (Floquet), the periodic Lyapunov equation and
the exact discretisation: for the system ``x' = A(t) x + B(t) w`` driven by unit
white noise, the pair

    Phi(t1, t0)   and   Q(t1, t0) = int_t0^t1 Phi(t1, s) B(s) B(s)^T Phi(t1, s)^T ds

over many intervals at once.

Method: each interval is cut into equal sub-steps; on each sub-step the
augmented linear system (Van Loan 1978, "Computing integrals involving the
matrix exponential", IEEE TAC 23(3))

    X' = [[A(t), G(t)], [0, -A(t)^T]] X,   G = B B^T,

is advanced by the fourth-order Magnus integrator with two Gauss-Legendre nodes
(Blanes, Casas, Oteo & Ros 2009, "The Magnus expansion and some of its
applications", Phys. Rep. 470, 151-238, Magnus integrators of order four; Iserles
& Norsett 1999, Phil. Trans. R. Soc. A 357)::

    X(t+h) = exp( h (M1 + M2)/2 + (sqrt(3)/12) h^2 [M2, M1] ) X(t),
    M_i = M(t + c_i h),   c_{1,2} = 1/2 -+ sqrt(3)/6,

one matrix exponential per sub-step (with noise, the augmented one taken on its
blocks after an exact balancing, :func:`~rotorrandom.periodic.expm.van_loan_expm`;
see :func:`substep_maps`; without, :func:`~rotorrandom.periodic.expm.expm_batched`).
Phi is the upper-left block and Q = X12 Phi^T (Van Loan). For a constant system
the commutator vanishes and the result is exact. Each interval is cut at the
system's breakpoints (reverse-flow kinks), computed with s and s/2 sub-steps and
Richardson-extrapolated to sixth order, s doubling per interval until an
a-posteriori error estimate is met (:func:`interval_maps`). The sub-step pairs are
combined by the associative rule

    (Phi2, Q2) o (Phi1, Q1) = (Phi2 Phi1, Phi2 Q1 Phi2^T + Q2)

in a pairwise (tree) reduction, so all matrix work is batched.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

import numpy as np
import scipy.linalg

from rotorrandom.errors import RotorRandomWarning
from rotorrandom.periodic.expm import expm_batched, van_loan_expm
from rotorrandom.periodic.system import state_matrices

if TYPE_CHECKING:
    from rotorrandom.periodic.system import PeriodicSystem

__all__ = [
    "GAUSS_NODES_6",
    "IntervalMaps",
    "compose",
    "default_substeps_per_rev",
    "interval_maps",
    "prefix_sequence",
    "reduce_products",
    "reduce_sequence",
    "sixth_order_exponent",
    "starting_substeps_per_rev",
    "substep_maps",
]

_R3 = math.sqrt(3.0) / 6.0
_NODES = (0.5 - _R3, 0.5 + _R3)
_COMM = math.sqrt(3.0) / 12.0

#: Orders of the Magnus exponent (:func:`substep_maps`).
MagnusOrder = Literal[4, 6]

#: Smallest number of sub-steps per revolution used by default.
MIN_SUBSTEPS_PER_REV = 512
#: Largest number of sub-steps per revolution reached by refinement.
MAX_SUBSTEPS_PER_REV = 1 << 15
#: Accepted a-posteriori relative error estimate of the unextrapolated maps.
REFINE_RTOL = 1e-9


def default_substeps_per_rev(system: PeriodicSystem) -> int:
    """Starting number of Magnus sub-steps per revolution (a power of two).

    At least 512, and enough that ``h * rho <= 1`` with rho the norm bound
    ``sum_k |a_k|`` of A(t) (the Magnus series converges for ``h |A| < pi``).
    :func:`interval_maps` refines from here until its error estimate is met.

    Parameters
    ----------
    system : PeriodicSystem
        The system (its state-matrix coefficients ``a``).

    Returns
    -------
    int
        A power of two in [512, 32768].
    """
    rho = float(np.linalg.norm(system.a, ord=2, axis=(1, 2)).sum())
    count = max(MIN_SUBSTEPS_PER_REV, math.ceil(2 * np.pi * rho))
    count = 1 << (count - 1).bit_length()
    return min(count, MAX_SUBSTEPS_PER_REV)


#: Azimuths at which the eigenvalues of A(t) are sampled for the starting step.
SPECTRUM_AZIMUTHS = 32


def starting_substeps_per_rev(system: PeriodicSystem) -> int:
    """Starting Magnus sub-steps per revolution of the step maps (a power of two).

    At least 512, and enough that ``h * rho <= 1`` with rho the largest eigenvalue
    modulus of A(t) over :data:`SPECTRUM_AZIMUTHS` azimuths (the rule of the
    time-varying step maps, :func:`rotorrandom.periodic.time_varying.step_maps`).
    :func:`default_substeps_per_rev`'s coefficient-norm bound ``sum_k |a_k|`` is,
    for a second-order system in first-order form, of the order of the squared
    frequency, and overshoots the step that the error estimate asks for: the
    20-element blade at mu = 0.3 (highest mode 2309/rev) gets 32768 there, where
    16384 (this rule) already meets the estimate of :func:`interval_maps`
    (1.9e-10 < 1e-9; the maps agree with those from 32768 to 1.8e-11 of their
    largest entry). :func:`interval_maps` refines from here per interval, so
    only the starting cost changes.

    Parameters
    ----------
    system : PeriodicSystem
        The system (its ``matrices``).

    Returns
    -------
    int
        A power of two in [512, 32768].
    """
    psi = 2 * np.pi * np.arange(SPECTRUM_AZIMUTHS) / SPECTRUM_AZIMUTHS
    a, _ = state_matrices(system, psi)
    rho = float(np.abs(np.linalg.eigvals(np.asarray(a).real)).max())
    count = max(MIN_SUBSTEPS_PER_REV, math.ceil(2 * np.pi * rho))
    count = 1 << (count - 1).bit_length()
    return min(count, MAX_SUBSTEPS_PER_REV)


def compose(
    later_phi: np.ndarray, later_q: np.ndarray, early_phi: np.ndarray, early_q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Combine interval maps: (later) o (early), batched over leading axes.

    Parameters
    ----------
    later_phi, later_q : ndarray (..., n, n)
        Transition and noise covariance of the later interval.
    early_phi, early_q : ndarray (..., n, n)
        Those of the earlier interval.

    Returns
    -------
    phi, q : ndarray (..., n, n)
        ``later_phi @ early_phi`` and ``later_phi early_q later_phi^T + later_q``
        (symmetrised).
    """
    phi = later_phi @ early_phi
    q = later_phi @ early_q @ np.swapaxes(later_phi, -1, -2) + later_q
    return phi, 0.5 * (q + np.swapaxes(q, -1, -2))


def reduce_sequence(phi: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Compose a time-ordered sequence of maps along axis -3 (earliest first).

    Pairwise tree reduction: log2(length) batched compositions.

    Parameters
    ----------
    phi, q : ndarray (..., J, n, n)
        Transitions and noise covariances of J consecutive intervals.

    Returns
    -------
    phi, q : ndarray (..., n, n)
        The map over all J intervals.
    """
    while phi.shape[-3] > 1:
        if phi.shape[-3] % 2:
            n = phi.shape[-1]
            pad_shape = (*phi.shape[:-3], 1, n, n)
            eye = np.broadcast_to(np.eye(n, dtype=phi.dtype), pad_shape)
            phi = np.concatenate([phi, eye], axis=-3)
            q = np.concatenate([q, np.zeros(pad_shape, dtype=q.dtype)], axis=-3)
        phi, q = compose(
            phi[..., 1::2, :, :], q[..., 1::2, :, :], phi[..., 0::2, :, :], q[..., 0::2, :, :]
        )
    return phi[..., 0, :, :], q[..., 0, :, :]


def reduce_products(phi: np.ndarray) -> np.ndarray:
    """Time-ordered product of transitions along axis -3 (earliest first), tree reduced.

    Parameters
    ----------
    phi : ndarray (..., J, n, n)
        Transitions of J consecutive intervals.

    Returns
    -------
    ndarray (..., n, n)
        ``phi[J-1] @ ... @ phi[0]``.
    """
    while phi.shape[-3] > 1:
        if phi.shape[-3] % 2:
            n = phi.shape[-1]
            eye = np.broadcast_to(np.eye(n, dtype=phi.dtype), (*phi.shape[:-3], 1, n, n))
            phi = np.concatenate([phi, eye], axis=-3)
        phi = phi[..., 1::2, :, :] @ phi[..., 0::2, :, :]
    return phi[..., 0, :, :]


def prefix_sequence(phi: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inclusive prefix compositions of a time-ordered sequence along axis 0.

    Returns ``(Phi_k, Q_k)`` of the map from the start of element 0 to the end
    of element k, for every k (Hillis-Steele scan: log2(length) batched steps).

    Parameters
    ----------
    phi, q : ndarray (J, n, n)
        Transitions and noise covariances of J consecutive intervals.

    Returns
    -------
    phi, q : ndarray (J, n, n)
        The maps from the start of interval 0 to the end of interval k.
    """
    phi = phi.copy()
    q = q.copy()
    offset = 1
    while offset < phi.shape[0]:
        new_phi, new_q = compose(phi[offset:], q[offset:], phi[:-offset], q[:-offset])
        phi[offset:] = new_phi
        q[offset:] = new_q
        offset *= 2
    return phi, q


def substep_maps(
    system: PeriodicSystem,
    t_start: np.ndarray,
    t_stop: np.ndarray,
    substeps: int,
    noise: bool = True,
    *,
    structured: bool = True,
    order: MagnusOrder = 4,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Magnus maps of every sub-step: arrays (J, substeps, n, n).

    Fourth-order Magnus exponent with two Gauss-Legendre nodes (``order=4``) or
    sixth-order with three (``order=6``, :func:`sixth_order_exponent`); the noise
    covariance from Van Loan's augmented exponential of the same order.

    With ``structured`` (the default) the augmented exponential is taken on its
    blocks (:func:`~rotorrandom.periodic.expm.van_loan_expm`, about 3/8 of the
    arithmetic of the 2n x 2n one) after a diagonal similarity by powers of two
    that balances the sampled A (LAPACK ``gebal`` through
    ``scipy.linalg.matrix_balance``; Parlett & Reinsch 1969): x = D z maps
    ``(A, B)`` to ``(D^-1 A D, D^-1 B)`` and the maps back by
    ``Phi = D Phi_z D^-1``, ``Q = D Q_z D``, both exact in floating point, so the
    Magnus scheme is unchanged and only the exponential's rounding differs. The
    balancing lowers the 1-norm that sets the Pade degree and the squarings (the
    20-element blade's A: 6.6e6 to 6.5e3). ``structured=False`` is the former
    route (``expm`` of the full augmented matrix), kept as the reference: they
    agree to 1e-13 relative (tests).

    Parameters
    ----------
    system : PeriodicSystem
        The system ``x' = A(t) x + B(t) w``.
    t_start, t_stop : ndarray (J,)
        Interval ends [rad], 1-D float arrays of equal length.
    substeps : int
        Equal sub-steps per interval.
    noise : bool
        Whether to compute the noise covariances.
    structured : bool
        Block-structured, balanced exponential (default) or the full augmented
        ``expm`` (the reference).
    order : {4, 6}
        Order of the Magnus exponent.

    Returns
    -------
    phi : ndarray (J, substeps, n, n)
        Sub-step transitions.
    q : ndarray (J, substeps, n, n) or None
        Sub-step noise covariances; ``None`` when ``noise`` is false.
    """
    if order == 6:
        return _sixth_order_maps(system, t_start, t_stop, substeps, noise)
    if order != 4:
        raise ValueError(f"order = {order!r}: allowed are 4 and 6")
    h = (t_stop - t_start) / substeps
    base = t_start[:, None] + h[:, None] * np.arange(substeps)[None, :]
    n = system.n_states
    shape = base.shape
    a1, b1 = state_matrices(system, base + _NODES[0] * h[:, None])
    a2, b2 = state_matrices(system, base + _NODES[1] * h[:, None])
    hh = h[:, None, None, None]
    a1 = a1.reshape(*shape, n, n)
    a2 = a2.reshape(*shape, n, n)
    if not noise:
        # fourth-order Magnus exponent h (A1 + A2)/2 + sqrt(3)/12 h^2 [A2, A1]
        return expm_batched(0.5 * hh * (a1 + a2) + _COMM * hh**2 * (a2 @ a1 - a1 @ a2)), None
    b1 = b1.reshape(*shape, n, -1)
    b2 = b2.reshape(*shape, n, -1)
    if structured:
        # (the exponent is formed after the balancing only: the unbalanced one, formed
        # first before, was discarded, two of the sub-step's ~30 n^3 products)
        scale = _balancing(a1, a2)
        a1, a2 = a1 / scale[:, None] * scale, a2 / scale[:, None] * scale
        b1, b2 = b1 / scale[:, None], b2 / scale[:, None]
    m_mean = 0.5 * hh * (a1 + a2)
    m_comm = _COMM * hh**2 * (a2 @ a1 - a1 @ a2)
    b1t = np.swapaxes(b1, -1, -2)
    b2t = np.swapaxes(b2, -1, -2)
    # the same exponent for the augmented matrix M = [[A, G], [0, -A^T]]: the
    # commutator [M2, M1] = [[[A2, A1], A2 G1 - G2 A1^T - A1 G2 + G1 A2^T],
    # [0, -[A2, A1]^T]] keeps the block structure, so Van Loan's extraction holds;
    # with G = B B^T its (1,2) block is X + X^T, X = (A2 B1) B1^T - (A1 B2) B2^T,
    # formed through the n x m products (m inputs, few)
    top_left = m_mean + m_comm
    cross = (a2 @ b1) @ b1t - (a1 @ b2) @ b2t
    top_right = 0.5 * hh * (b1 @ b1t + b2 @ b2t) + _COMM * hh**2 * (
        cross + np.swapaxes(cross, -1, -2))
    if structured:
        return _balanced_van_loan(top_left, top_right, scale)
    aug = np.zeros((*shape, 2 * n, 2 * n))
    aug[..., :n, :n] = top_left
    aug[..., :n, n:] = top_right
    aug[..., n:, n:] = -np.swapaxes(top_left, -1, -2)
    e = expm_batched(aug)
    return _noise_from_corner(e[..., :n, :n], e[..., :n, n:])


def _balanced_van_loan(top_left: np.ndarray, top_right: np.ndarray, scale: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Phi and Q of a sub-step from its balanced augmented exponent's blocks.

    Van Loan's exponential on the blocks (:func:`~rotorrandom.periodic.expm.van_loan_expm`),
    then the balancing ``x = D z`` undone: ``Phi = D Phi_z D^-1``, ``Q = D Q_z D``.
    """
    phi, corner = van_loan_expm(top_left, top_right)
    return _noise_from_corner(phi * scale[:, None] / scale, corner * scale[:, None] * scale)


def _noise_from_corner(phi: np.ndarray, corner: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(Phi, Q)`` with ``Q = E_12 Phi^T`` (Van Loan 1978), symmetrised against rounding."""
    q = corner @ np.swapaxes(phi, -1, -2)
    return phi, 0.5 * (q + np.swapaxes(q, -1, -2))


def _balancing(*samples: np.ndarray) -> np.ndarray:
    """Powers of two d_i balancing the entrywise largest |A| of the sampled matrices."""
    n = samples[0].shape[-1]
    size = np.max([np.abs(a).reshape(-1, n, n).max(axis=0) for a in samples], axis=0)
    _, (scale, _) = scipy.linalg.matrix_balance(size, permute=False, separate=True)
    return scale


_R15 = math.sqrt(15.0) / 10.0
#: Gauss-Legendre nodes of the sixth-order Magnus exponent (fractions of the sub-step).
GAUSS_NODES_6 = (0.5 - _R15, 0.5, 0.5 + _R15)

#: An augmented Magnus term ``[[F, G], [0, -F^T]]`` held by its blocks (F, G); G None
#: without noise.
_Pair = tuple[np.ndarray, "np.ndarray | None"]


def _pair_commutator(x: _Pair, y: _Pair) -> _Pair:
    """``[X, Y]`` of two augmented matrices ``[[F, G], [0, -F^T]]``, by their blocks.

    The commutator keeps the form: its (1,1) block is ``[F_x, F_y]`` and its (1,2)
    block ``F_x G_y - G_x F_y^T - F_y G_x + G_y F_x^T``, which for symmetric G_x,
    G_y (every term here: sums of B B^T and of such commutators) is ``W + W^T``
    with ``W = F_x G_y - F_y G_x``: four n x n products instead of six.
    """
    fx, gx = x
    fy, gy = y
    top = fx @ fy
    top -= fy @ fx
    if gx is None or gy is None:
        return top, None
    half = fx @ gy
    half -= fy @ gx
    return top, half + np.swapaxes(half, -1, -2)


def _pair_sum(*terms: tuple[Any, _Pair]) -> _Pair:
    """``sum_k c_k X_k`` of augmented matrices held by their blocks (new arrays)."""
    (lead, first), *rest = terms
    top = lead * first[0]
    for c, x in rest:
        top += c * x[0]
    if any(x[1] is None for _, x in terms):
        return top, None
    corner = lead * first[1]
    for c, x in rest:
        corner += c * x[1]
    return top, corner


def sixth_order_exponent(m1: _Pair, m2: _Pair, m3: _Pair, h: Any) -> _Pair:
    """The sixth-order Magnus exponent from the matrix at three Gauss-Legendre nodes.

    Blanes, Casas & Ros (2000), "Improved high order integrators based on the
    Magnus expansion", BIT 40, 434-450, and Blanes, Casas, Oteo & Ros (2009),
    Phys. Rep. 470, the sixth-order scheme on three Gauss-Legendre nodes: with
    ``M_i = M(t + c_i h)``, ``c = 1/2 - sqrt(15)/10, 1/2, 1/2 + sqrt(15)/10``,

        a1 = h M2,  a2 = sqrt(15) h / 3 (M3 - M1),  a3 = 10 h / 3 (M3 - 2 M2 + M1),
        C1 = [a1, a2],  C2 = -[a1, 2 a3 + C1] / 60,
        Omega = a1 + a3 / 12 + [-20 a1 - a3 + C1, a2 + C2] / 240.

    Applied to Van Loan's augmented matrix ``[[A, B B^T], [0, -A^T]]`` on its
    blocks (:func:`_pair_commutator`: the form is closed under commutators, so
    Van Loan's extraction holds for the sixth-order exponent too).

    Parameters
    ----------
    m1, m2, m3 : tuple of ndarray
        (F, G) blocks at the three nodes (G None without noise), (..., n, n).
    h : float or ndarray broadcasting to (..., 1, 1)
        Step.

    Returns
    -------
    tuple of ndarray
        The exponent's (F, G) blocks.
    """
    root = math.sqrt(15.0) / 3.0
    a1 = _pair_sum((h, m2))
    a2 = _pair_sum((root * h, m3), (-root * h, m1))
    a3 = _pair_sum((10.0 / 3.0 * h, m3), (-20.0 / 3.0 * h, m2), (10.0 / 3.0 * h, m1))
    c1 = _pair_commutator(a1, a2)
    c2 = _pair_sum((-1.0 / 60.0, _pair_commutator(a1, _pair_sum((2.0, a3), (1.0, c1)))))
    late = _pair_commutator(_pair_sum((-20.0, a1), (-1.0, a3), (1.0, c1)),
                            _pair_sum((1.0, a2), (1.0, c2)))
    return _pair_sum((1.0, a1), (1.0 / 12.0, a3), (1.0 / 240.0, late))


def _sixth_order_maps(system: Any, t_start: np.ndarray, t_stop: np.ndarray, substeps: int,
                      noise: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """:func:`substep_maps` with the sixth-order exponent (balanced, block Van Loan)."""
    h = (t_stop - t_start) / substeps
    base = t_start[:, None] + h[:, None] * np.arange(substeps)[None, :]
    n = system.n_states
    nodes = base[None] + np.asarray(GAUSS_NODES_6)[:, None, None] * h[None, :, None]
    a_all, b_all = state_matrices(system, nodes)  # one evaluation for the three nodes
    a_all = a_all.reshape(3, *base.shape, n, n)
    b_all = b_all.reshape(3, *base.shape, n, -1)
    samples = list(zip(a_all, b_all, strict=True))
    scale = _balancing(a_all)
    pairs = []
    for a, b in samples:
        b = b / scale[:, None]
        pairs.append((a / scale[:, None] * scale,
                      b @ np.swapaxes(b, -1, -2) if noise else None))
    top_left, top_right = sixth_order_exponent(*pairs, h[:, None, None, None])
    if not noise:
        return scale[:, None] * expm_batched(top_left) / scale, None
    return _balanced_van_loan(top_left, 0.5 * (top_right + np.swapaxes(top_right, -1, -2)),
                              scale)


#: Bytes of the work arrays of one batch of sub-step maps (:func:`_reduced_maps`). At
#: 32 MB the run-down's 14-state blade spent a third of its step maps in faulting in
#: the fresh pages of arrays larger than glibc's default thresholds keep for reuse:
#: CPU time of its 2400 intervals, one thread, 4.6 s at 32 MB, 3.3 s at 8 MB and at
#: 4 MB, 3.6 s at 2 MB, 4.2 s at 1 MB (the per-call overhead of short stacks). With
#: :func:`rotorrandom.resources.keep_freed_memory` (the command line's) 32 MB and 4 MB
#: are level (3.26 and 3.28 s); the 41-state forward-flight maps (one interval a batch
#: at either size) unchanged.
BATCH_BYTES = 4e6


def _reduced_maps(system, t_start, t_stop, substeps, noise, order: MagnusOrder = 4):
    """Sub-step maps composed over each interval, chunked to bound memory."""
    n = system.n_states
    # keep each batch's work arrays near BATCH_BYTES: the block route of substep_maps
    # holds about ten n x n arrays per sub-step (the full one six 2n x 2n), and its
    # numpy calls want long stacks (measured: 64-matrix batches as slow as scipy's loop)
    per_interval = substeps * n**2 * 8 * 10
    chunk = max(1, int(BATCH_BYTES // per_interval))
    phis, qs = [], []
    for lo in range(0, t_start.size, chunk):
        sl = slice(lo, lo + chunk)
        phi, q = substep_maps(system, t_start[sl], t_stop[sl], substeps, noise, order=order)
        if noise:
            phi, q = reduce_sequence(phi, q)
        else:
            phi = reduce_products(phi)
        phis.append(phi)
        qs.append(q)
    return np.concatenate(phis), (np.concatenate(qs) if noise else None)


class IntervalMaps(NamedTuple):
    """Result of :func:`interval_maps`.

    Parameters
    ----------
    transition : ndarray (J, n, n)
        ``Phi(t_stop, t_start)`` of each interval.
    noise_covariance : ndarray (J, n, n) or None
        ``Q(t_stop, t_start)`` of each interval (None without noise).
    substeps : int
        Sub-steps per interval finally used.
    error_estimate : float
        A-posteriori relative error estimate before extrapolation.
    """

    transition: np.ndarray
    noise_covariance: np.ndarray | None
    substeps: int
    error_estimate: float


def _segments(system: Any, t_start: np.ndarray, t_stop: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The intervals cut at the system's breakpoints: segment ends and each interval's offset.

    ``system.breakpoints(lo, hi)`` (optional) gives the times in (lo, hi) where the
    coefficient functions are not smooth (reverse-flow kinks, the corners of a
    piecewise-linear schedule). Returns ``lo, hi`` of every segment (in each
    interval's direction, earliest first) and ``offsets`` (J + 1,): interval j owns
    segments ``offsets[j]:offsets[j+1]``.
    """
    count = t_start.size
    offsets = np.arange(count + 1)
    find = getattr(system, "breakpoints", None)
    if find is None or count == 0:
        return t_start.copy(), t_stop.copy(), offsets
    low = np.minimum(t_start, t_stop)
    high = np.maximum(t_start, t_stop)
    points = np.unique(np.asarray(find(float(low.min()), float(high.max())), dtype=float))
    if points.size == 0:
        return t_start.copy(), t_stop.copy(), offsets
    first = np.searchsorted(points, low, side="right")
    last = np.searchsorted(points, high, side="left")
    inside = np.maximum(last - first, 0)
    offsets = np.concatenate([[0], np.cumsum(1 + inside)])
    owner = np.repeat(np.arange(count), 1 + inside)
    seg_lo = t_start[owner].copy()
    seg_hi = t_stop[owner].copy()
    for j in np.flatnonzero(inside):  # only the intervals that contain a breakpoint
        cut = points[first[j]:last[j]]
        if t_stop[j] < t_start[j]:
            cut = cut[::-1]
        edges = np.concatenate([[t_start[j]], cut, [t_stop[j]]])
        seg_lo[offsets[j]:offsets[j + 1]] = edges[:-1]
        seg_hi[offsets[j]:offsets[j + 1]] = edges[1:]
    return seg_lo, seg_hi, offsets


def _segment_maps(system, seg_lo, seg_hi, counts, noise, order: MagnusOrder = 4):
    """Maps of each segment with its own number of equal sub-steps (grouped by count)."""
    n = system.n_states
    phi = np.empty((seg_lo.size, n, n))
    q = np.empty((seg_lo.size, n, n)) if noise else None
    for count in np.unique(counts):
        group = np.flatnonzero(counts == count)
        p, w = _reduced_maps(system, seg_lo[group], seg_hi[group], int(count), noise, order)
        phi[group] = p
        if noise:
            q[group] = w
    return phi, q


def _interval_products(phi, q, offsets):
    """Each interval's map from its segments' (composed earliest first)."""
    starts = offsets[:-1]
    lengths = np.diff(offsets)
    out_phi = phi[starts].copy()
    out_q = q[starts].copy() if q is not None else None
    for k in range(1, int(lengths.max())):
        rows = np.flatnonzero(lengths > k)
        later = starts[rows] + k
        if q is None:
            out_phi[rows] = phi[later] @ out_phi[rows]
        else:
            out_phi[rows], out_q[rows] = compose(phi[later], q[later], out_phi[rows],
                                                 out_q[rows])
    return out_phi, out_q


def _change(fine: np.ndarray | None, coarse: np.ndarray | None, scale: float) -> np.ndarray:
    """max |fine - coarse| per interval relative to ``scale`` (0 without maps)."""
    if fine is None or scale <= 0:
        return np.zeros(0 if fine is None else fine.shape[0])
    return np.abs(fine - coarse).max(axis=(1, 2)) / scale


def interval_maps(
    system: PeriodicSystem,
    t_start: np.ndarray,
    t_stop: np.ndarray,
    substeps: int,
    noise: bool = True,
    *,
    max_substeps: int | None = None,
    order: MagnusOrder = 4,
) -> IntervalMaps:
    """``Phi(t_stop, t_start)`` and ``Q(t_stop, t_start)`` for each interval, (J, n, n).

    Each interval is first cut at the breakpoints of the system, the times where
    its coefficient functions are continuous but not smooth (``system.breakpoints
    (lo, hi)``, if it has that method: the reverse-flow kinks of |U_T| and the
    corners of a piecewise-linear schedule). On a segment free of them the
    Gauss-Legendre Magnus scheme is time-symmetric, so its global error expands in
    even powers h^4, h^6, ...; a kink inside a sub-step would drop that step's
    error to O(h^2) (the two-point Gauss rule on a kinked function) and break the
    extrapolation below (measured on the blade's run-down: 4.2e-8 off a converged
    reference without the cut, 6.6e-6 with per-interval refinement and no cut).
    Each segment is integrated with ``2 c`` and with ``c`` equal Magnus sub-steps
    (``c`` in proportion to its share of the interval, at least 1) and the
    interval's two composed maps are Richardson-extrapolated,
    ``(2^p X_fine - X_coarse) / (2^p - 1)`` for the Magnus order p (``order``; p = 4:
    ``(16 X_fine - X_coarse) / 15``, sixth order). The a-posteriori estimate of the
    unextrapolated error of interval j, ``max |X_fine - X_coarse| / (2^p - 1)``
    relative to the largest entry of all intervals' ``X_fine`` (for Phi and for Q),
    must be below ``REFINE_RTOL = 1e-9``; the sub-steps of the intervals above it,
    and only theirs, are raised until it is met (so the largest estimate over the
    intervals, the criterion of the former global refinement, is met too, at the
    cost of the intervals that need it): to the count at which the estimate,
    falling as h^p, should meet it (:func:`_predicted_substeps`, 1.25 to 8 times
    the present count, with a margin of 1.2), by doubling (the fine maps become
    the coarse ones) where that is at least 3/4 of the prediction's cost, else
    afresh (the counts were doubled only before: the run-down's intervals went
    through 8, 16, 32 and 64 where the estimate asked for about 40). The
    extrapolated result is far more accurate (measured: monodromy of the flapping
    system 6e-15, of Mathieu's equation on a transition curve 2e-14 at 512
    sub-steps per revolution). A
    constant system (exact at any step) is integrated in one step.

    Parameters
    ----------
    system : PeriodicSystem
        The system ``x' = A(t) x + B(t) w`` (w unit white noise); optionally with a
        ``breakpoints(lo, hi)`` method (times in (lo, hi) where A, B are not smooth).
    t_start, t_stop : array_like (J,)
        Interval ends [rad].
    substeps : int
        Starting number of Magnus sub-steps per interval.
    noise : bool
        Whether to compute the noise covariances Q.
    max_substeps : int, optional
        Most sub-steps per interval the refinement may reach; default
        ``MAX_SUBSTEPS_PER_REV`` per revolution of the longest interval (time is
        azimuth). A time-varying system in physical time gives its own.
    order : {4, 6}
        Order of the Magnus exponent (:func:`substep_maps`): 4 (the periodic core's)
        or 6 (the time-varying step maps', fewer sub-steps for the same estimate).

    Returns
    -------
    IntervalMaps
        ``transition`` and ``noise_covariance`` (None unless ``noise``), the
        largest number of sub-steps an interval finally used and the largest error
        estimate over the intervals.
    """
    t_start = np.asarray(t_start, dtype=float).reshape(-1)
    t_stop = np.asarray(t_stop, dtype=float).reshape(-1)
    if order not in (4, 6):
        raise ValueError(f"order = {order!r}: allowed are 4 and 6")
    if system.is_constant:
        phi, q = _reduced_maps(system, t_start, t_stop, 1, noise)
        return IntervalMaps(phi, q, 1, 0.0)
    substeps = max(2, int(substeps) + int(substeps) % 2)
    longest = float(np.max(np.abs(t_stop - t_start))) if t_start.size else 0.0
    cap = max(substeps, math.ceil(MAX_SUBSTEPS_PER_REV * longest / (2 * np.pi))
              if max_substeps is None else int(max_substeps))
    seg_lo, seg_hi, offsets = _segments(system, t_start, t_stop)
    owner = np.repeat(np.arange(t_start.size), np.diff(offsets))
    span = np.abs(t_stop - t_start)[owner]
    share = np.divide(np.abs(seg_hi - seg_lo), span, out=np.ones(owner.size), where=span > 0)
    steps = _Steps(system, seg_lo, seg_hi, offsets, share, noise, order)
    coarse_steps = steps.coarse_counts(np.full(t_start.size, substeps), np.arange(t_start.size))
    coarse = steps.maps(np.arange(t_start.size), coarse_steps)
    fine = steps.maps(np.arange(t_start.size), 2 * coarse_steps)
    gain = 2.0**order - 1.0
    while True:
        estimate = _estimate(fine, coarse, noise) / gain
        used = np.add.reduceat(2 * coarse_steps, offsets[:-1])
        refine = np.flatnonzero(estimate > REFINE_RTOL)
        wanted = _predicted_substeps(used[refine], estimate[refine], order, cap)
        refine, wanted = refine[wanted > used[refine]], wanted[wanted > used[refine]]
        if refine.size == 0:
            break
        # twice the sub-steps keeps the fine maps as the new coarse ones (cost 2 used);
        # else both are made afresh at the predicted count (cost 1.5 wanted)
        double = (3 * wanted >= 4 * used[refine]) & (2 * used[refine] <= cap)
        reuse, fresh = refine[double], refine[~double]
        segs = steps.segments_of(reuse)
        coarse_steps[segs] *= 2
        for x, y in zip(coarse, fine, strict=True):
            if x is not None:
                x[reuse] = y[reuse]
        _assign(fine, reuse, steps.maps(reuse, 2 * coarse_steps[segs]))
        if fresh.size:
            segs = steps.segments_of(fresh)
            coarse_steps[segs] = steps.coarse_counts(wanted[~double], fresh)
            _assign(coarse, fresh, steps.maps(fresh, coarse_steps[segs]))
            _assign(fine, fresh, steps.maps(fresh, 2 * coarse_steps[segs]))
    worst = float(estimate.max()) if estimate.size else 0.0
    most = int(used.max()) if used.size else substeps
    if worst > REFINE_RTOL:
        warnings.warn(
            f"Magnus integration of the system reached {most} sub-steps per "
            f"interval with an error estimate {worst:.2g} > {REFINE_RTOL:g}; results may be "
            "inaccurate (very fast or strongly varying coefficients)",
            RotorRandomWarning,
            stacklevel=3,
        )
    phi = ((gain + 1.0) * fine[0] - coarse[0]) / gain
    q = ((gain + 1.0) * fine[1] - coarse[1]) / gain if noise else None
    return IntervalMaps(phi, q, most, worst)


#: Margin on the sub-steps predicted from the error estimate (the estimate falls as
#: h^order only asymptotically).
PREDICTION_MARGIN = 1.2
#: Largest growth of an interval's sub-steps in one refinement pass.
MAX_GROWTH = 8.0


def _predicted_substeps(used: np.ndarray, estimate: np.ndarray, order: int, cap: int
                        ) -> np.ndarray:
    """Fine sub-steps per interval that should meet REFINE_RTOL, from the estimate's h^order.

    The estimate of the unextrapolated error falls as ``(used / wanted)^order``
    (Gauss-Legendre Magnus of that order), so ``wanted = used (estimate /
    REFINE_RTOL)^(1/order)``, with :data:`PREDICTION_MARGIN`, at least 5/4 and at
    most :data:`MAX_GROWTH` times ``used``, even, at most ``cap``.
    """
    growth = PREDICTION_MARGIN * (estimate / REFINE_RTOL) ** (1.0 / order)
    wanted = np.ceil(used * np.clip(growth, 1.25, MAX_GROWTH)).astype(int)
    return np.minimum(wanted + wanted % 2, max(2, cap - cap % 2))


def _estimate(fine: list, coarse: list, noise: bool) -> np.ndarray:
    """max |fine - coarse| per interval relative to the largest entry of all fine maps."""
    estimate = _change(fine[0], coarse[0], float(np.abs(fine[0]).max()))
    if noise:
        estimate = np.maximum(estimate, _change(fine[1], coarse[1], float(np.abs(fine[1]).max())))
    return estimate


def _assign(target: list, rows: np.ndarray, maps: tuple) -> None:
    """Write the maps (phi, q) of the intervals ``rows`` into ``target`` (q None: skipped)."""
    for x, y in zip(target, maps, strict=True):
        if x is not None:
            x[rows] = y


class _Steps:
    """The segments of :func:`interval_maps` and their maps at given sub-step counts."""

    def __init__(self, system: Any, seg_lo: np.ndarray, seg_hi: np.ndarray,
                 offsets: np.ndarray, share: np.ndarray, noise: bool, order: MagnusOrder
                 ) -> None:
        self.system, self.seg_lo, self.seg_hi = system, seg_lo, seg_hi
        self.offsets, self.share, self.noise, self.order = offsets, share, noise, order

    def segments_of(self, intervals: np.ndarray) -> np.ndarray:
        """Indices of the segments of the given intervals, in order."""
        if intervals.size == 0:
            return np.zeros(0, dtype=int)
        return np.concatenate([np.arange(self.offsets[j], self.offsets[j + 1])
                               for j in intervals])

    def coarse_counts(self, fine: np.ndarray, intervals: np.ndarray) -> np.ndarray:
        """Coarse sub-steps of each segment: half the interval's ``fine``, by its share."""
        segs = self.segments_of(intervals)
        counts = np.repeat(fine, np.diff(self.offsets)[intervals])
        return np.maximum(1, np.ceil(0.5 * counts * self.share[segs] - 1e-9)).astype(int)

    def maps(self, intervals: np.ndarray, counts: np.ndarray) -> list:
        """[phi, q] of the intervals from their segments at ``counts`` sub-steps each."""
        segs = self.segments_of(intervals)
        if segs.size == 0:
            n = self.system.n_states
            return [np.zeros((0, n, n)), np.zeros((0, n, n)) if self.noise else None]
        sub_offsets = np.concatenate([[0], np.cumsum(np.diff(self.offsets)[intervals])])
        return list(_interval_products(
            *_segment_maps(self.system, self.seg_lo[segs], self.seg_hi[segs], counts,
                           self.noise, self.order), sub_offsets))
