"""Direct admittance-matrix response (Section 4.2): exact for the element model.

``H(omega) = (-omega^2 m + i omega c + k)^-1`` (eq. 4.2.2) and
``S^y = H* S^f H^T`` (eq. 4.2.5), evaluated for all frequencies at once with batched
LAPACK calls (``numpy.linalg.inv`` / ``solve`` broadcast over the stack of
frequencies) and batched matmuls.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["Admittance", "dynamic_stiffness", "solve_sandwich"]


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
    w = np.asarray(omega, dtype=float)[:, None, None]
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

    def output_admittances_factored(
        self, factor: np.ndarray, omega: np.ndarray, outputs: list[np.ndarray]
    ) -> list[np.ndarray]:
        """``T Z^-1 G`` (n, J, r) for each ``T``: ``S^o = psd conj(T Y) (T Y)^T``.

        ``Y = Z^-1 G`` by one batched solve with the ``r`` columns of the force factor
        ``G`` as right-hand sides (see :meth:`output_csd_factored`).
        """
        Z = dynamic_stiffness(self.mass, self.damping, self.stiffness, omega)
        G = np.asarray(factor, dtype=complex)
        Y = np.linalg.solve(Z, np.broadcast_to(G, (Z.shape[0], *G.shape)))
        m = Z.shape[1]
        return [_output_admittance(T, Y, m) for T in outputs]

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
