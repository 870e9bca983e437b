"""Modal response: real normal modes (Section 4.3) and complex normal modes (Section 4.4).

Real modes
    ``k phi = omega_v^2 m phi`` from the model's ``normal_modes()`` when it has them
    (the blade's flexibility-factor SVD), else ``scipy.linalg.eigh(k, m)`` (mass-normalised,
    ``Phi^T m Phi = I``, the report's ``A`` after the ``m^(1/2)`` transformation of
    eq. 4.3.1). Modal force ``phi = Phi^T f`` (eq. 4.3.12), modal forces' spectra
    ``S^phi = Phi^T S^f Phi`` (eq. 4.3.33), modal deflection spectra
    ``S^eta = H* S^phi H^T`` (eq. 4.3.34) and ``S^y = Phi S^eta Phi^T`` (eq. 4.3.30).
    ``"real-modes"`` keeps the full modal damping ``Phi^T c Phi`` (modes coupled by
    cross damping, solved per frequency in modal coordinates: exact with all modes);
    ``"real-modes-uncoupled"`` keeps only its diagonal, eq. 4.3.16
    ``H_v = 1 / (omega_v^2 - omega^2 + 2 i zeta_v omega_v omega)`` (exact only for
    ``c = a m + b k``, eq. 4.3.13).

Complex modes
    First-order form of eq. 4.4.3-4.4.5 with ``z = [y, y']``:
    ``[[c, m], [m, 0]] z' + [[k, 0], [0, -m]] z = [f, 0]``; the eigenproblem
    ``(lambda M + K) psi = 0`` gives 2m complex modes with ``psi^T M psi = mu``
    (eq. 4.4.7), and the modal response is
    ``q_v = psi_v^T F / (mu_v (i omega - lambda_v))`` (eq. 4.4.14). The spectra follow
    eqs. 4.4.15-4.4.17 with the conjugates the complex modes need.
    Departure from the report (which used Leverrier-Faddeev and a polynomial root
    finder, Appendix C): the eigenvalues come from ``scipy.linalg.eig`` of the
    *balanced* state matrix ``[[0, Lambda], [-Lambda, -Phi^T c Phi]]`` in the
    coordinates ``[Lambda eta, eta']`` of the real modes, mapped back to the
    report's eigencolumns ``psi = [Phi a; lambda Phi a]``; the pencil in ``m, c, k``
    directly loses about ``eps cond(k)`` (measured 1.6e-6 on moments at 60 elements).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.linalg

from rotorrandom.blade.modes import MODES
from rotorrandom.errors import InputError, UnstableSystemError
from rotorrandom.response.admittance import dynamic_stiffness, solve_sandwich

__all__ = ["ComplexModes", "RealModes", "RealModesUncoupled", "check_mode_count"]

ModalHook = Callable[[np.ndarray], np.ndarray] | None


def check_mode_count(modes: int | None, available: int, name: str = "modes") -> int:
    """``modes`` checked by :data:`~rotorrandom.blade.modes.MODES` and at most ``available``.

    Parameters
    ----------
    modes : int or None
        The count asked for (None: all ``available``).
    available : int
        The model's number of modes m.
    name : str
        Name in the message.

    Returns
    -------
    int
    """
    if modes is None:
        return available
    count = MODES.check(modes, name)
    if count > available:
        raise InputError(f"{name} = {modes!r}: allowed is at most {available}, the model's m")
    return count


class _ModalMethod:
    """What the modal methods share: the deflection spectra are the output ``T = I``."""

    shapes: np.ndarray

    def modal_deflection_csd(self, force_csd: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Cross-spectra of the modal coordinates (n, N, N): ``S^eta`` of the real modes
        (eq. 4.3.34), ``S^q`` of the complex modes (eq. 4.4.16)."""
        raise NotImplementedError

    def output_csd(
        self,
        force_csd: np.ndarray,
        omega: np.ndarray,
        outputs: list[np.ndarray],
        modal_hook: ModalHook = None,
    ) -> list[np.ndarray]:
        """``S^o = conj(T Psi) S^modal (T Psi)^T`` for each output matrix ``T``;
        ``modal_hook`` may alter the modal spectra first."""
        s_modal = self.modal_deflection_csd(force_csd, omega)
        if modal_hook is not None:
            s_modal = modal_hook(s_modal)
        return self.outputs_from_modal(s_modal, outputs)

    def output_factors(
        self,
        force_csd: np.ndarray,
        omega: np.ndarray,
        outputs: list[np.ndarray],
        modal_hook: ModalHook = None,
    ) -> tuple[np.ndarray, list[np.ndarray]]:
        """``(S^modal, [T Psi, ...])`` with ``S^o = conj(T Psi) S^modal (T Psi)^T``: the
        parts of :meth:`output_csd`, for diagonals or sub-matrices without the whole."""
        s_modal = self.modal_deflection_csd(force_csd, omega)
        if modal_hook is not None:
            s_modal = modal_hook(s_modal)
        return s_modal, [T @ self.shapes for T in outputs]

    def outputs_from_modal(self, modal: np.ndarray, outputs: list[np.ndarray]) -> list[np.ndarray]:
        """Physical output spectra from modal spectra (eq. 4.3.30 real modes, 4.4.17 complex
        modes; the conjugate is a no-op for the real shapes)."""
        bases = [T @ self.shapes for T in outputs]
        return [B.conj() @ modal @ B.T for B in bases]

    def deflection_csd(
        self, force_csd: np.ndarray, omega: np.ndarray, modal_hook: ModalHook = None
    ) -> np.ndarray:
        """Deflection cross-spectra ``S^y`` (eq. 4.3.30 real modes, 4.4.17 complex modes);
        ``modal_hook`` may alter the modal spectra first."""
        eye = np.eye(self.shapes.shape[0])
        return self.output_csd(force_csd, omega, [eye], modal_hook)[0]


class RealModes(_ModalMethod):
    """Undamped normal modes with the full modal damping matrix (exact with all modes).

    Parameters
    ----------
    model : ElementModel
        ``mass``, ``damping``, ``stiffness``.
    modes : int, optional
        Keep the first ``modes`` modes (ascending frequency).
    """

    name = "real-modes"
    coupled = True

    def __init__(self, model: Any, modes: int | None = None) -> None:
        mass = np.asarray(model.mass, dtype=float)
        damping = np.asarray(model.damping, dtype=float)
        stiffness = np.asarray(model.stiffness, dtype=float)
        if hasattr(model, "normal_modes"):
            # the blade's own modes (SVD of its flexibility factor: low modes to machine
            # precision, where eigh(k, m) loses ~ eps cond(k) ~ 1e-7 at 100 elements)
            omega, shapes = model.normal_modes()
            omega2 = np.asarray(omega, dtype=float) ** 2
        else:
            omega2, shapes = scipy.linalg.eigh(stiffness, mass)
        n = check_mode_count(modes, omega2.size)
        self.shapes = shapes[:, :n]  # Phi, mass-normalised columns
        self.omega2 = omega2[:n]
        self.natural_frequencies = np.sqrt(np.clip(omega2[:n], 0.0, None))
        self.modal_damping = self.shapes.T @ damping @ self.shapes  # A^T c A, eq. 4.3.11
        with np.errstate(divide="ignore", invalid="ignore"):
            self.damping_ratios = np.diag(self.modal_damping) / (2 * self.natural_frequencies)
        self.damping_ratios = np.nan_to_num(self.damping_ratios, nan=1.0, posinf=1.0)

    @property
    def state_damping(self) -> np.ndarray:
        """The modal damping this method keeps: ``Phi^T c Phi``, or its diagonal (uncoupled)."""
        if self.coupled:
            return self.modal_damping
        return np.diag(np.diag(self.modal_damping))

    def balanced_state_matrix(self) -> np.ndarray:
        """State matrix ``[[0, Lambda], [-Lambda, -D]]`` in ``[Lambda eta, eta']``, with the
        method's modal damping ``D`` (:attr:`state_damping`)."""
        lam = self.natural_frequencies
        n = lam.size
        return np.block([[np.zeros((n, n)), np.diag(lam)], [-np.diag(lam), -self.state_damping]])

    def _uncoupled(self, omega: np.ndarray) -> np.ndarray:
        """Eq. 4.3.16, ``1/(omega_v^2 - omega^2 + 2 i zeta_v omega_v omega)``, (n, N)."""
        w = np.asarray(omega, dtype=float)[:, None]
        return 1.0 / (self.omega2 - w**2 + 1j * w * np.diag(self.modal_damping))

    def _modal_stiffness(self, omega: np.ndarray) -> np.ndarray:
        """``Lambda^2 - omega^2 I + i omega A^T c A`` (eq. 4.3.11), (n, N, N)."""
        eye = np.eye(self.omega2.size)
        return dynamic_stiffness(eye, self.modal_damping, np.diag(self.omega2), omega)

    def modal_transfer(self, omega: np.ndarray) -> np.ndarray:
        """Modal admittance (n, N, N): inverse of ``Lambda^2 - omega^2 + i omega A^T c A``."""
        if not self.coupled:
            h = self._uncoupled(omega)
            return h[:, :, None] * np.eye(h.shape[1])
        Z = self._modal_stiffness(omega)
        return np.linalg.solve(Z, np.broadcast_to(np.eye(Z.shape[1]), Z.shape))

    def transfer(self, omega: np.ndarray) -> np.ndarray:
        """Physical admittance ``H = Phi H_eta Phi^T`` (eq. 4.3.19), (n, m, m)."""
        return self.shapes @ self.modal_transfer(omega) @ self.shapes.T

    def modal_force_csd(self, force_csd: np.ndarray) -> np.ndarray:
        """``S^phi = Phi^T S^f Phi`` (eq. 4.3.33)."""
        return self.shapes.T @ force_csd @ self.shapes

    def modal_deflection_csd(self, force_csd: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """``S^eta = H_eta* S^phi H_eta^T`` (eq. 4.3.34), (n, N, N)."""
        s_phi = self.modal_force_csd(force_csd)
        if not self.coupled:
            h = self._uncoupled(omega)
            return np.conj(h)[:, :, None] * s_phi * h[:, None, :]
        return solve_sandwich(self._modal_stiffness(omega), s_phi)


class RealModesUncoupled(RealModes):
    """Real modes with modal cross damping neglected (eq. 4.3.15-4.3.16)."""

    name = "real-modes-uncoupled"
    coupled = False


class ComplexModes(_ModalMethod):
    """Complex normal modes of the first-order form, eqs. 4.4.1-4.4.17 (exact with all modes).

    Parameters
    ----------
    model : ElementModel
        ``mass``, ``damping``, ``stiffness``; its :class:`RealModes` come first (the
        balanced state matrix is written in their coordinates).
    modes : int, optional
        Keep the ``2 * modes`` eigenvalues of smallest modulus (a complex-conjugate
        pair is never split; the report's modes come in such pairs).
    """

    name = "complex-modes"

    def __init__(self, model: Any, modes: int | None = None) -> None:
        real = RealModes(model)
        m = real.shapes.shape[0]
        lam_r = real.natural_frequencies
        c_modal = real.modal_damping
        # eigenvectors of the balanced state matrix in x = [Lambda eta, eta'];
        # the report's z = [y, y'] eigencolumns are psi = [Phi a; Phi b] with
        # a = Lambda^-1 x_1, b = x_2 (= lambda a)
        lam, vec = scipy.linalg.eig(real.balanced_state_matrix())
        if np.any(lam_r <= 0):
            raise InputError("model.stiffness has a zero natural frequency (rigid mode)")
        a_modal = vec[:m] / lam_r[:, None]
        psi = np.vstack([a_modal, vec[m:]])  # in modal coordinates (eta, eta')
        if np.max(lam.real) >= 0:
            i = int(np.argmax(lam.real))
            raise UnstableSystemError(
                f"the blade model is not asymptotically stable: eigenvalue {lam[i]:.6g} has "
                "real part >= 0, so no stationary response exists",
                multiplier=complex(np.exp(2 * np.pi * lam[i])),
            )
        order = np.argsort(np.abs(lam), kind="stable")
        lam, psi = lam[order], psi[:, order]
        n = check_mode_count(modes, m)
        keep = np.zeros(lam.size, dtype=bool)
        keep[: 2 * n] = True
        # never split a conjugate pair
        for i in np.nonzero(keep & (np.abs(lam.imag) > 0))[0]:
            j = np.argmin(np.abs(lam - np.conj(lam[i])))
            keep[j] = True
        self.eigenvalues = lam[keep]
        psi = psi[:, keep]
        # mu_v = psi^T [[c, m], [m, 0]] psi (eq. 4.4.7), in modal coordinates where
        # Phi^T m Phi = I and Phi^T c Phi = c_modal
        a_k, b_k = psi[:m], psi[m:]
        self.modal_mass = np.einsum("iv,ij,jv->v", a_k, c_modal, a_k) + 2 * np.sum(a_k * b_k, 0)
        self.shapes = real.shapes @ a_k  # deflection part Phi a of the eigencolumns
        self.natural_frequencies = np.abs(self.eigenvalues[self.eigenvalues.imag >= 0])
        self.damping_ratios = -self.eigenvalues[self.eigenvalues.imag >= 0].real / np.maximum(
            self.natural_frequencies, np.finfo(float).tiny
        )

    def modal_response(self, omega: np.ndarray) -> np.ndarray:
        """``1 / (mu_v (i omega - lambda_v))`` (eq. 4.4.14), (n, 2N)."""
        w = np.asarray(omega, dtype=float)[:, None]
        return 1.0 / (self.modal_mass * (1j * w - self.eigenvalues))

    def transfer(self, omega: np.ndarray) -> np.ndarray:
        """``H = Psi_y diag(h) Psi_y^T``, (n, m, m)."""
        h = self.modal_response(omega)
        return (self.shapes[None] * h[:, None, :]) @ self.shapes.T

    def modal_deflection_csd(self, force_csd: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """``S^q = conj(h) S^phi h^T`` with ``S^phi = Psi_y^H S^f Psi_y`` (eq. 4.4.15-4.4.16)."""
        h = self.modal_response(omega)
        s_phi = self.shapes.conj().T @ force_csd @ self.shapes  # eq. 4.4.15
        return np.conj(h)[:, :, None] * s_phi * h[:, None, :]  # eq. 4.4.16
