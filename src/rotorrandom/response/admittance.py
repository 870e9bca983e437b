"""Direct admittance-matrix response (Section 4.2): exact for the element model.

``H(omega) = (-omega^2 m + i omega c + k)^-1`` (eq. 4.2.2) and
``S^y = H* S^f H^T`` (eq. 4.2.5), evaluated for all frequencies at once with batched
LAPACK calls (``numpy.linalg.inv`` / ``solve`` broadcast over the stack of
frequencies) and batched matmuls.

For a force factor of low rank ``r`` (``S^f = S_w G G^T``, a gust uniform over the
span: ``r = 1``) the responses ``Z^-1 G`` come instead from the complex Schur form
of the first-order system, Laub's method for frequency responses at many
frequencies (A. J. Laub, "Efficient multivariable frequency response
computations", IEEE Trans. Automat. Contr. 26, 1981, with the Schur form in place
of his Hessenberg form): with ``m = L L^T``, ``L^-1 k L^-T = R^T R`` (Cholesky),
``u = L^T y``,

    z = [R u, u'],  z' = A z + [0; L^-1] f,  A = [[0, R], [-R^T, -L^-1 c L^-T]],

``y = L^-T R^-1 z_1``, and ``A = Q T Q^H`` once (``scipy.linalg.schur``, ``rsf2csf``); then per
frequency ``(i omega - T) x = Q^H B G`` is a triangular system, solved for many
frequencies in one LAPACK call (``ztrsyl``, ``T X - X diag(i omega) = -Q^H B G``):
``O(m^2 r)`` per frequency instead of the ``O(m^3)`` LU of ``Z``. Unitary
transformations only (no eigenvectors): backward stable; measured as accurate as
the LU of ``Z`` (both within ``1e-9`` of the complex modes at 24 elements and
``2e-6`` on moments at 100, the ``eps cond(k)`` of the dense stiffness matrix).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property
from typing import Any

import numpy as np
import scipy.linalg
from scipy.linalg.lapack import ztrsyl

__all__ = ["Admittance", "dynamic_stiffness", "solve_sandwich"]

#: The Schur route of :meth:`Admittance.factored_response` is taken for a force factor
#: of rank ``r <= m / SCHUR_RANK_RATIO`` (``4 m^2 r`` against ``m^3 / 3`` complex
#: multiply-adds per frequency).
SCHUR_RANK_RATIO = 12
#: frequencies x factor columns per ``ztrsyl`` call (its cost has a term in their square)
_TRSYL_COLUMNS = 32


def dynamic_stiffness(
    mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray, omega: np.ndarray
) -> np.ndarray:
    """``Z(omega) = k - omega^2 m + i omega c``, the inverse of the admittance, eq. 4.2.2.

    Parameters
    ----------
    mass, damping, stiffness : ndarray, shape (m, m)
        The matrices ``[m]``, ``[c]``, ``[k]`` of eq. 4.2.1.
    omega : array_like, shape (n,)
        Frequencies, in the unit of the model (rad/s, or per rev when nondimensional).

    Returns
    -------
    ndarray, shape (n, m, m), complex
        ``Z`` at each frequency.
    """
    w = np.asarray(omega, dtype=float)
    m_diag, c_diag = np.diag(mass), np.diag(damping)
    if np.array_equal(mass, np.diag(m_diag)) and np.array_equal(damping, np.diag(c_diag)):
        # diagonal mass and damping (the rigid-element blade): one copy of k, then the
        # diagonal, instead of three (n, m, m) temporaries
        Z = np.empty((w.size, *stiffness.shape), dtype=complex)
        Z[:] = stiffness
        i = np.arange(m_diag.size)
        Z[:, i, i] += -(w[:, None] ** 2) * m_diag + 1j * w[:, None] * c_diag
        return Z
    w = w[:, None, None]
    return stiffness[None] - w**2 * mass[None] + 1j * w * damping[None]


def solve_sandwich(Z: np.ndarray, csd: np.ndarray) -> np.ndarray:
    """``H* S H^T`` with ``H = Z^-1`` by two batched solves (eq. 4.2.5 / 4.3.34).

    ``A = conj(Z)^-1 S = H* S``, then ``A H^T = (Z^-1 A^T)^T``.

    Parameters
    ----------
    Z : ndarray, shape (n, m, m), complex
        Dynamic stiffness at each of ``n`` frequencies (:func:`dynamic_stiffness`, or
        the modal one for eq. 4.3.34).
    csd : ndarray, shape (n, m, m), complex
        Input cross-spectral matrices ``S_jk = E[F_j* F_k]`` (eq. 4.2.4) at the same
        frequencies.

    Returns
    -------
    ndarray, shape (n, m, m), complex
        Response cross-spectral matrices ``H* S H^T`` (eq. 4.2.5).
    """
    A = np.linalg.solve(np.conj(Z), csd)
    return np.swapaxes(np.linalg.solve(Z, np.swapaxes(A, 1, 2)), 1, 2)


def _congruence(L: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``L^-1 matrix L^-T``, symmetrised."""
    left = scipy.linalg.solve_triangular(L, matrix, lower=True)
    out = scipy.linalg.solve_triangular(L, left.T, lower=True)
    return 0.5 * (out + out.T)


def _output_admittance(T: np.ndarray, H: np.ndarray, m: int) -> np.ndarray:
    """``T H`` (``H`` itself for the identity, without a matmul)."""
    return H if T.shape == (m, m) and np.array_equal(T, np.eye(m)) else T @ H


class Admittance:
    """Response by the general admittance matrix, eqs. 4.2.2 and 4.2.5.

    Parameters
    ----------
    model : ElementModel
        Needs ``mass``, ``damping``, ``stiffness`` (m, m).
    modes : None
        Not used (the method keeps every degree of freedom).
    """

    name = "admittance"

    def __init__(self, model: Any, modes: int | None = None) -> None:
        self.mass = np.asarray(model.mass, dtype=float)
        self.damping = np.asarray(model.damping, dtype=float)
        self.stiffness = np.asarray(model.stiffness, dtype=float)

    def transfer(self, omega: np.ndarray) -> np.ndarray:
        """Admittance ``H(omega)`` (eq. 4.2.2), (n, m, m) complex."""
        return np.linalg.inv(dynamic_stiffness(self.mass, self.damping, self.stiffness, omega))

    def deflection_csd(self, force_csd: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """``S^y = H* S^f H^T`` (eq. 4.2.5), (n, m, m); see :meth:`output_csd`."""
        return self.output_csd(force_csd, omega, [np.eye(self.mass.shape[0])])[0]

    def output_csd(
        self, force_csd: np.ndarray, omega: np.ndarray, outputs: list[np.ndarray]
    ) -> list[np.ndarray]:
        """Cross-spectra of linear outputs ``o = T y`` for each ``T`` in ``outputs``.

        ``H = Z^-1`` by one batched LAPACK inversion (``numpy.linalg.inv``; measured
        2-4x faster than ``numpy.linalg.solve`` with identity right-hand sides), the
        output admittances ``T H`` by a matmul, then ``S^o = (T H)* S^f (T H)^T``.
        Forming ``T H`` before the sandwich keeps moments (differences of slopes,
        sensitive to the high modes) accurate: ``T (H* S^f H^T) T^T`` loses about
        ``cond(k) eps`` relative to the largest deflection spectrum.
        """
        S_f, admittances = self.output_factors(force_csd, omega, outputs)
        return [np.conj(G) @ S_f @ np.swapaxes(G, 1, 2) for G in admittances]

    def output_factors(
        self, force_csd: np.ndarray, omega: np.ndarray, outputs: list[np.ndarray]
    ) -> tuple[np.ndarray, list[np.ndarray]]:
        """``(S^f, [T H, ...])`` with ``S^o = conj(T H) S^f (T H)^T``: the parts of
        :meth:`output_csd`, for diagonals or sub-matrices without the whole."""
        H = np.linalg.inv(dynamic_stiffness(self.mass, self.damping, self.stiffness, omega))
        m = H.shape[1]
        return force_csd, [_output_admittance(T, H, m) for T in outputs]

    @cached_property
    def schur_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(T, Q^H B, L^-T R^-1 Q_1)`` of the first-order system (module docstring).

        None when ``m`` or ``L^-1 k L^-T`` is not positive definite to working
        precision (then the LU of ``Z`` is used).
        """
        m = self.mass.shape[0]
        try:
            L = np.linalg.cholesky(self.mass)
            k_t = _congruence(L, self.stiffness)
            c_t = _congruence(L, self.damping)
            R = scipy.linalg.cholesky(k_t, lower=False)
        except np.linalg.LinAlgError:
            return None
        A = np.block([[np.zeros((m, m)), R], [-R.T, -c_t]])
        T, Q = scipy.linalg.rsf2csf(*scipy.linalg.schur(A))  # 2x faster than output="complex"
        l_inv = scipy.linalg.solve_triangular(L, np.eye(m), lower=True)
        to_x = Q[m:].conj().T @ l_inv  # Q^H [0; L^-1]
        to_y = scipy.linalg.solve_triangular(
            L.T, scipy.linalg.solve_triangular(R, Q[:m], lower=False), lower=False
        )
        return T, to_x, to_y

    def factored_response(
        self, factor: np.ndarray, outputs: list[np.ndarray]
    ) -> Callable[[np.ndarray], list[np.ndarray]]:
        """A function ``omega -> [T Z^-1 G, ...]`` ((n, J, r) each) for the force factor ``G``.

        By the Schur form (module docstring) when ``G`` has few columns
        (:data:`SCHUR_RANK_RATIO`), else by batched LU solves of ``Z``; what does not
        depend on frequency is done here once.
        """
        G = np.asarray(factor, dtype=complex)
        m, r = G.shape
        schur = self.schur_form if SCHUR_RANK_RATIO * r <= m else None
        if schur is None:
            def by_lu(omega: np.ndarray) -> list[np.ndarray]:
                Z = dynamic_stiffness(self.mass, self.damping, self.stiffness, omega)
                Y = np.linalg.solve(Z, np.broadcast_to(G, (Z.shape[0], *G.shape)))
                return [_output_admittance(T, Y, m) for T in outputs]

            return by_lu
        T, to_x, to_y = schur
        rhs = -(to_x @ G)  # (2m, r)
        maps = [T_out @ to_y for T_out in outputs]  # (J, 2m)

        def by_schur(omega: np.ndarray) -> list[np.ndarray]:
            w = np.asarray(omega, dtype=float)
            X = np.empty((w.size, T.shape[0], r), dtype=complex)
            step = max(1, _TRSYL_COLUMNS // r)
            for i in range(0, w.size, step):
                s = 1j * w[i : i + step]
                # T X - X diag(s) = -Q^H B G, column block per frequency
                x, scale, info = ztrsyl(T, np.diag(np.repeat(-s, r)), np.tile(rhs, s.size))
                if info < 0:
                    raise RuntimeError(f"ztrsyl: argument {-info} is invalid")
                X[i : i + step] = np.swapaxes((x / scale).reshape(-1, s.size, r), 0, 1)
            return [W @ X for W in maps]

        return by_schur

    def output_admittances_factored(
        self, factor: np.ndarray, omega: np.ndarray, outputs: list[np.ndarray]
    ) -> list[np.ndarray]:
        """``T Z^-1 G`` (n, J, r) for each ``T``: ``S^o = psd conj(T Y) (T Y)^T``.

        ``Y = Z^-1 G`` with the ``r`` columns of the force factor ``G`` as right-hand
        sides, by :meth:`factored_response` (see :meth:`output_csd_factored`).
        """
        return self.factored_response(factor, outputs)(omega)

    def output_csd_factored(
        self, factor: np.ndarray, psd: np.ndarray, omega: np.ndarray, outputs: list[np.ndarray]
    ) -> list[np.ndarray]:
        """Output cross-spectra for ``S^f = psd(omega) G G^T`` (rank ``r``).

        ``Y = Z^-1 G`` by one batched solve with ``r`` right-hand sides, then
        ``S^o = psd conj(T Y) (T Y)^T``: about ``(8/3 + 8 r/m + 8 r/m) m^3`` real flops per
        frequency instead of ``27 m^3`` for a general ``S^f`` (9x fewer for a gust
        uniform over the span, ``r = 1``). Same result as :meth:`output_csd`.
        """
        return [
            psd[:, None, None] * (np.conj(TY) @ np.swapaxes(TY, 1, 2))
            for TY in self.output_admittances_factored(factor, omega, outputs)
        ]
