"""Matrix exponentials of a stack of small matrices in one batched pass.

``scipy.linalg.expm`` accepts stacks (..., n, n) but, in the installed scipy 1.17,
loops over the matrices in Python (``for ind in product(...)`` in
``scipy/linalg/_matfuncs.py``): about 20 us of overhead per matrix, as much as
the arithmetic of a small one. Here the scaling-and-squaring Pade algorithm of
Higham (2005), "The scaling and squaring method for the matrix exponential
revisited", SIAM J. Matrix Anal. Appl. 26(4), 1179-1193 (Algorithm 2.3, the
degrees m = 3, 5, 7, 9, 13 with their thresholds theta_m of Table 2.3 and the
coefficients b_k of the [m/m] Pade approximant), is run on the whole stack, in
chunks that stay in cache: one degree per chunk (the least whose theta_m bounds
every matrix's 1-norm, else 13 with per-matrix scaling 2^-s_i), the products and
the solve ``(V - U) R = (V + U)`` batched by numpy's matmul and
``numpy.linalg.solve``, and s_i squarings per matrix by masked batched products.
It agrees with scipy's expm to rounding (tests: per matrix, 1e-13 relative up to
1-norms of 4, 1e-11 at 300). Measured (CPU time, one thread, 10^4 matrices) it
is 2x faster than scipy's loop at n = 14 and level with it at n = 28, where the
LU and the products dominate; :func:`expm_batched` therefore sends orders above
:data:`BATCHED_MAX_ORDER` to scipy.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["BATCHED_MAX_ORDER", "corner_scaling", "expm_batched", "pade_expm", "van_loan_expm"]

#: theta_m of Higham (2005), Table 2.3 (double precision).
_THETA = {
    3: 1.495585217958292e-2,
    5: 2.539398330063230e-1,
    7: 9.504178996162932e-1,
    9: 2.097847961257068e0,
    13: 5.371920351148152e0,
}
#: Coefficients b_0..b_m of the [m/m] Pade approximant of exp (Higham 2005, eq. 2.3).
_PADE = {
    3: (120.0, 60.0, 12.0, 1.0),
    5: (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0),
    7: (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0),
    9: (17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0,
        110880.0, 3960.0, 90.0, 1.0),
    13: (64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
         1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
         33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0),
}


def _add_diagonal(x: np.ndarray, value: float) -> np.ndarray:
    """x + value I in place, batched."""
    np.einsum("...ii->...i", x)[...] += value
    return x


def _pade(a: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """U (odd part) and V (even part) of the [m/m] Pade approximant, batched."""
    b = _PADE[m]
    a2 = a @ a
    if m < 13:
        powers = [a2]
        for _ in range(2, m // 2 + 1):
            powers.append(powers[-1] @ a2)
        odd = b[m] * powers[-1]
        even = b[m - 1] * powers[-1]
        for k in range(m // 2 - 1, 0, -1):
            odd += b[2 * k + 1] * powers[k - 1]
            even += b[2 * k] * powers[k - 1]
        return a @ _add_diagonal(odd, b[1]), _add_diagonal(even, b[0])
    a4 = a2 @ a2
    a6 = a4 @ a2
    inner = b[13] * a6
    inner += b[11] * a4
    inner += b[9] * a2
    u = a6 @ inner
    u += b[7] * a6
    u += b[5] * a4
    u += b[3] * a2
    u = a @ _add_diagonal(u, b[1])
    inner = b[12] * a6
    inner += b[10] * a4
    inner += b[8] * a2
    v = a6 @ inner
    v += b[6] * a6
    v += b[4] * a4
    v += b[2] * a2
    return u, _add_diagonal(v, b[0])


#: Matrices per chunk (the work arrays of a chunk stay in cache).
_CHUNK_BYTES = 1 << 21


def _degree_and_squarings(norms: np.ndarray, name: str) -> tuple[int, np.ndarray]:
    """Pade degree of a chunk and squarings per matrix from the 1-norms (Algorithm 2.3)."""
    largest = float(norms.max())
    if not np.isfinite(largest):
        raise ValueError(f"{name}: allowed are finite matrices")
    degree = next((m for m in (3, 5, 7, 9) if largest <= _THETA[m]), 13)
    squarings = np.zeros(norms.shape[0], dtype=int)
    if degree == 13 and largest > _THETA[13]:
        squarings = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1e-300) / _THETA[13])))
        squarings = squarings.astype(int)
    return degree, squarings


def _expm_chunk(flat: np.ndarray) -> np.ndarray:
    degree, squarings = _degree_and_squarings(np.abs(flat).sum(axis=-2).max(axis=-1), "a")
    flat = flat / (2.0 ** squarings)[:, None, None]
    u, v = _pade(flat, degree)
    v -= u
    u += u
    u += v  # V + U
    result = np.linalg.solve(v, u)
    for k in range(int(squarings.max())):
        pick = np.flatnonzero(squarings > k)
        if pick.size == result.shape[0]:
            result = result @ result
        else:
            result[pick] = result[pick] @ result[pick]
    return result


#: Largest order for which the batched route is used; above it scipy's per-matrix loop
#: is as fast (measured, CPU time of 10^4 exponentials, one thread: n = 14 batched 2.0x
#: faster, n = 28 equal; the squaring and the LU of a 28 x 28 matrix dominate the
#: per-call overhead there).
BATCHED_MAX_ORDER = 20


def expm_batched(a: np.ndarray) -> np.ndarray:
    """exp(A) of every matrix of a stack (module docstring), real or complex.

    Stacks of matrices larger than :data:`BATCHED_MAX_ORDER` go to
    ``scipy.linalg.expm`` (as fast there).

    Parameters
    ----------
    a : ndarray (..., n, n)
        Square matrices.

    Returns
    -------
    ndarray (..., n, n)
        Their exponentials.
    """
    a = np.asarray(a)
    if a.ndim < 2 or a.shape[-1] != a.shape[-2]:
        raise ValueError(f"a: shape {a.shape}; allowed is (..., n, n)")
    if not np.issubdtype(a.dtype, np.inexact):
        a = a.astype(float)
    shape = a.shape
    n = shape[-1]
    if a.size == 0:
        return np.empty(shape, dtype=a.dtype)
    if n > BATCHED_MAX_ORDER:
        return scipy.linalg.expm(a)
    return pade_expm(a)


def pade_expm(a: np.ndarray) -> np.ndarray:
    """The batched scaling-and-squaring Pade exponential of a stack, any order.

    Parameters
    ----------
    a : ndarray (..., n, n)
        Square finite matrices, float or complex.

    Returns
    -------
    ndarray (..., n, n)
    """
    shape = a.shape
    n = shape[-1]
    flat = a.reshape(-1, n, n)
    chunk = max(1, _CHUNK_BYTES // (n * n * flat.itemsize))
    out = np.empty(flat.shape, dtype=a.dtype)
    for lo in range(0, flat.shape[0], chunk):
        out[lo:lo + chunk] = _expm_chunk(flat[lo:lo + chunk])
    return out.reshape(shape)


def _block_product(x11, x12, y11, y12, y22):
    """(1,1) and (1,2) blocks of the product of two block upper-triangular matrices."""
    return x11 @ y11, x11 @ y12 + x12 @ y22


def _van_loan_chunk(f: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`van_loan_expm` on one chunk (see there)."""
    t = np.swapaxes
    # 1-norm of M = [[F, G], [0, -F^T]]: the larger of the column sums of [F; 0] and
    # of [G; -F^T] (the latter are |G| column sums plus |F| row sums)
    absf = np.abs(f)
    norms = np.maximum(absf.sum(axis=-2).max(axis=-1),
                       (np.abs(g).sum(axis=-2) + absf.sum(axis=-1)).max(axis=-1))
    degree, squarings = _degree_and_squarings(norms, "f, g")
    factor = (2.0 ** -squarings)[:, None, None]
    f, g = f * factor, g * factor
    b = _PADE[degree]
    # even powers M^2k = [[F^2k, G_2k], [0, (F^2k)^T]] held by their two upper blocks
    f2, g2 = _block_product(f, g, f, g, -t(f, -1, -2))
    powers = [(f2, g2)]
    for _ in range(1, 3 if degree == 13 else degree // 2):
        powers.append(_block_product(*powers[-1], f2, g2, t(f2, -1, -2)))
    if degree < 13:
        # odd part U = M (sum_k b_{2k+1} M^2k), even part V = sum_k b_{2k} M^2k
        odd11, odd12 = b[degree] * powers[-1][0], b[degree] * powers[-1][1]
        even11, even12 = b[degree - 1] * powers[-1][0], b[degree - 1] * powers[-1][1]
        for k in range(degree // 2 - 1, 0, -1):
            odd11 += b[2 * k + 1] * powers[k - 1][0]
            odd12 += b[2 * k + 1] * powers[k - 1][1]
            even11 += b[2 * k] * powers[k - 1][0]
            even12 += b[2 * k] * powers[k - 1][1]
        _add_diagonal(odd11, b[1])
        _add_diagonal(even11, b[0])
    else:
        (a2, h2), (a4, h4), (a6, h6) = powers
        # M^6 (c3 M^6 + c2 M^4 + c1 M^2) + d3 M^6 + d2 M^4 + d1 M^2 + d0 I for odd and even
        def combine(c3, c2, c1, d3, d2, d1, d0):
            i11 = c3 * a6 + c2 * a4 + c1 * a2
            i12 = c3 * h6 + c2 * h4 + c1 * h2
            o11, o12 = _block_product(a6, h6, i11, i12, t(i11, -1, -2))
            o11 += d3 * a6 + d2 * a4 + d1 * a2
            o12 += d3 * h6 + d2 * h4 + d1 * h2
            return _add_diagonal(o11, d0), o12
        odd11, odd12 = combine(b[13], b[11], b[9], b[7], b[5], b[3], b[1])
        even11, even12 = combine(b[12], b[10], b[8], b[6], b[4], b[2], b[0])
    # U = M * odd: the odd polynomial's (2,2) block is odd11^T (an even polynomial of -F^T)
    u11, u12 = _block_product(f, g, odd11, odd12, t(odd11, -1, -2))
    # (V - U) R = (V + U); both block triangular, with (2,2) blocks
    # (V - U)_22 = (V + U)_11^T and (V + U)_22 = (V - U)_11^T, since V is even and U odd
    minus11, minus12 = even11 - u11, even12 - u12
    plus11, plus12 = even11 + u11, even12 + u12
    r22 = np.linalg.solve(t(plus11, -1, -2), t(minus11, -1, -2))
    r = np.linalg.solve(minus11, np.concatenate([plus11, plus12 - minus12 @ r22], axis=-1))
    n = f.shape[-1]
    r11, r12 = r[..., :n], r[..., n:]
    for k in range(int(squarings.max())):
        pick = np.flatnonzero(squarings > k)
        if pick.size == r11.shape[0]:
            r12 = r11 @ r12 + r12 @ r22
            r11 = r11 @ r11
            r22 = r22 @ r22
        else:
            r12[pick] = r11[pick] @ r12[pick] + r12[pick] @ r22[pick]
            r11[pick] = r11[pick] @ r11[pick]
            r22[pick] = r22[pick] @ r22[pick]
    return r11, r12


def van_loan_expm(f: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The upper blocks of ``exp([[F, G], [0, -F^T]])``, batched, at n-sized cost.

    Van Loan's (1978) augmented exponential, computed by the scaling-and-squaring
    Pade algorithm of :func:`pade_expm` (Higham 2005, Algorithm 2.3) on the block
    structure instead of the 2n x 2n matrix: every power ``M^2k`` is block upper
    triangular with (2,2) block ``(F^2k)^T``, and a polynomial p has
    ``p(-F^T) = p(-F)^T``, so each product needs three n x n products (against
    eight of the full size) and the Pade solve ``(V - U) R = (V + U)`` two n x n
    LU factorisations (``(V - U)_22 = (V + U)_11^T``) against one of size 2n. G is
    first scaled by a power of two to at most F's 1-norm (:func:`corner_scaling`,
    an exact similarity), and the degree and the squarings are chosen from the
    exact 1-norm of the scaled M, so the result equals ``expm`` of the augmented
    matrix to rounding (tests: 1e-13 relative).

    Parameters
    ----------
    f, g : ndarray (..., n, n)
        The (1,1) and (1,2) blocks, real.

    Returns
    -------
    e11, e12 : ndarray (..., n, n)
        ``exp(F)`` and the (1,2) block of the exponential.
    """
    f = np.asarray(f, dtype=float)
    g = np.asarray(g, dtype=float)
    if f.ndim < 2 or f.shape[-1] != f.shape[-2] or g.shape != f.shape:
        raise ValueError(f"f, g: shapes {f.shape}, {g.shape}; allowed is (..., n, n) twice")
    shape = f.shape
    n = shape[-1]
    flat_f = f.reshape(-1, n, n)
    scale = corner_scaling(flat_f, g.reshape(-1, n, n))
    flat_g = g.reshape(-1, n, n) * scale[:, None, None]
    e11 = np.empty(flat_f.shape)
    e12 = np.empty(flat_f.shape)
    chunk = max(1, _CHUNK_BYTES // (4 * n * n * 8))
    for lo in range(0, flat_f.shape[0], chunk):
        sl = slice(lo, lo + chunk)
        e11[sl], e12[sl] = _van_loan_chunk(flat_f[sl], flat_g[sl])
    e12 /= scale[:, None, None]
    return e11.reshape(shape), e12.reshape(shape)


#: Most halvings of the (1,2) block by :func:`corner_scaling` (2^-600 keeps any finite
#: G normal).
_MAX_CORNER_HALVINGS = 600


def corner_scaling(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Powers of two alpha <= 1 with ``|alpha G|_1 <= |F|_1``, per matrix of the stacks.

    ``M = [[F, G], [0, -F^T]]`` is similar to ``[[F, alpha G], [0, -F^T]]`` through
    ``S = diag(I, I / alpha)``, ``S M S^-1``, so ``exp(M)`` has the blocks ``exp(F)``
    and ``E12 / alpha`` of the scaled matrix's, and with alpha a power of two both
    the scaling and its inverse are exact in floating point: a block balancing in
    the sense of Parlett & Reinsch (1969) of the augmented matrix, whose (1,2)
    block is a noise intensity B B^T in other units than F. The Pade degree and
    the squarings of Higham (2005, Algorithm 2.3) follow the 1-norm of the scaled
    matrix, at most twice that of [F; 0]'s columns and of F's rows. Measured on
    the blade's run-down (6 modes and the Dryden filter, n = 14): |G|_1 = 137
    against |F|_1 = 0.28, so degree 13 with up to 8 squarings where degree 7 with
    none serves.

    Parameters
    ----------
    f, g : ndarray (J, n, n)
        The blocks.

    Returns
    -------
    ndarray (J,)
        alpha; 1 where G is already the smaller (or zero).
    """
    size_f = np.abs(f).sum(axis=-2).max(axis=-1)
    size_g = np.abs(g).sum(axis=-2).max(axis=-1)
    ratio = np.divide(size_f, size_g, out=np.ones_like(size_f), where=size_g > 0)
    with np.errstate(divide="ignore"):
        exponent = np.floor(np.log2(ratio, out=np.full_like(ratio, -np.inf), where=ratio > 0))
    exponent = np.clip(exponent, -_MAX_CORNER_HALVINGS, 0).astype(int)
    return np.ldexp(1.0, exponent)
