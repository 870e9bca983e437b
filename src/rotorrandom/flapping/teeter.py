"""The teetering (see-saw) rotor: teeter equation (T-1) and root moment (T-2).

The two-bladed rotor of the report's Section 5.2 test rig. Blade-element theory
for a rigid blade hinged at the centre (zero offset, no root cut-out, no tip
loss, reverse flow neglected, uniform angle-of-attack perturbation ``alpha_i``
along blade ``i``), as in Johnson, *Helicopter Theory* (Princeton 1980), Sec.
5.2-5.4 (the flap moment coefficients ``M_beta_dot``, ``M_beta``), gives for
blade ``i`` at azimuth ``psi_i`` (time = azimuth)::

    beta_i'' + (g/8)(1 + (4/3) mu sin psi_i) beta_i'
             + (1 + (g/6) mu cos psi_i + (g mu^2/8) sin 2psi_i) beta_i
           = (g/8)(1 + (8/3) mu sin psi_i + 2 mu^2 sin^2 psi_i) alpha_i

(``g`` = Lock number); to first order in ``mu`` this is the report's eq. 3.1.1
(:class:`~rotorrandom.flapping.FlappingEquation`). For the see-saw rotor
``psi_2 = psi_1 + pi`` and the blades flap as one rigid body about the teeter
hinge, ``beta_2 = -beta_1 = -beta``. The hinge carries no moment, so the teeter
equation is half the difference of the two blade equations. With the
antisymmetric and symmetric inputs ``alpha_a = (alpha_1 - alpha_2)/2`` and
``alpha_s = (alpha_1 + alpha_2)/2``::

    beta'' + (g/8) beta' + (1 + (g mu^2/8) sin 2psi) beta
          = (g/8)(1 + mu^2 (1 - cos 2psi)) alpha_a + (g mu/3) sin psi alpha_s     (T-1)

Derived here; it is the form of eq. 3.3.9 with the antisymmetric gust input,
but the 1/rev terms of the left side cancel between the blades (odd harmonics
do, for any two-bladed teetering rotor; Johnson 1980 notes the same), so the
periodicity of the teeter mode enters only at order ``mu^2`` (2/rev stiffness) and
through the inputs: a gust uniform over the disc (``alpha_1 = alpha_2``) drives
the teeter only through the 1/rev-modulated term ``(g mu/3) sin psi alpha_s``.
The ``mu^2`` terms, absent from eq. 3.1.1, are kept because they are the only
periodic coefficients of the teeter mode.

Root moment. The blades are rigid and clamped to the teetering hub, so the
moment each blade root transmits is its aerodynamic moment less its inertial
and centrifugal moment; the teeter hinge makes the two equal, and (in units of
``I_b Omega^2``, ``I_b`` the flap inertia of one blade about the hub)::

    m_root = (g/8)[(1 + mu^2 (1 - cos 2psi)) alpha_s + (8/3) mu sin psi alpha_a]
             - (g mu/6)(sin psi beta' + cos psi beta)                               (T-2)

Root strain = ``m_root I_b Omega^2 / (E Z)`` (``Z`` the root section modulus), the
quasi-static bending strain of a rigid blade: the same on both blades. (A
flexible blade would add the symmetric flap-bending modes of
:mod:`rotorrandom.blade`; not modelled here.)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import UnstableSystemError
from rotorrandom.flapping.equation import ADVANCE_RATIO, LOCK_NUMBER
from rotorrandom.options import TeeterMethod, check_option
from rotorrandom.periodic import PeriodicSystem, floquet_multipliers, harmonic_psd, is_stable
from rotorrandom.units import frequency_attrs, spectrum_attrs

__all__ = ["TeeterRotor"]


def _fourier(n_rows: int, n_cols: int) -> np.ndarray:
    return np.zeros((5, n_rows, n_cols), dtype=complex)  # harmonics k = -2..2, index k + 2


def _add_sin(coef: np.ndarray, row: int, col: int, amplitude: float, k: int) -> None:
    """Add amplitude * sin(k t) to element (row, col)."""
    coef[2 + k, row, col] += amplitude / 2j
    coef[2 - k, row, col] -= amplitude / 2j


def _add_cos(coef: np.ndarray, row: int, col: int, amplitude: float, k: int) -> None:
    """Add amplitude * cos(k t) to element (row, col) (k > 0)."""
    coef[2 + k, row, col] += amplitude / 2
    coef[2 - k, row, col] += amplitude / 2


@dataclass(frozen=True)
class TeeterRotor:
    """Teeter equation (T-1) and root moment (T-2) of a two-bladed see-saw rotor.

    See the module docstring for the derivation and assumptions. States
    ``[beta, beta']``; inputs ``[alpha_a, alpha_s]`` (antisymmetric and symmetric
    angle of attack); outputs ``[beta, m_root]`` (teeter angle [rad], root
    moment per ``I_b Omega^2``). Time is azimuth.

    Parameters
    ----------
    lock_number : float
        gamma (:data:`~rotorrandom.flapping.equation.LOCK_NUMBER`).
    advance_ratio : float
        mu (:data:`~rotorrandom.flapping.equation.ADVANCE_RATIO`). Reverse flow is
        neglected, so results beyond mu ~ 0.5 are those of the linear model, not of
        a real rotor.
    """

    lock_number: float
    advance_ratio: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "lock_number", LOCK_NUMBER.check(self.lock_number))
        object.__setattr__(self, "advance_ratio", ADVANCE_RATIO.check(self.advance_ratio))

    def to_periodic_system(self, method: TeeterMethod = "harmonic") -> PeriodicSystem:
        """The rotor as a linear periodic system, exact or approximated.

        Parameters
        ----------
        method : {"harmonic", "constant", "averaged"}
            ``"harmonic"``: eqs. T-1/T-2 as they are. ``"constant"``: the periodic
            terms of the left side of T-1 dropped, input and output modulation kept
            (the teeter-rotor counterpart of the report's eq. 3.2.3 and of
            ``flapping_psd(method="constant")``). ``"averaged"``: every coefficient
            replaced by its azimuth average (the constant-coefficient
            approximation), which loses the 1/rev coupling of ``alpha_s`` into
            the teeter and of ``alpha_a`` into the root moment.

        Returns
        -------
        rotorrandom.periodic.PeriodicSystem
        """
        check_option("method", method, TeeterMethod)
        g, mu = self.lock_number, self.advance_ratio
        a, b, c, d = _fourier(2, 2), _fourier(2, 2), _fourier(2, 2), _fourier(2, 2)
        a[2] = [[0.0, 1.0], [-1.0, -g / 8]]
        b[2, 1, 0] = g / 8 * (1 + mu**2)
        c[2, 0, 0] = 1.0
        d[2, 1, 1] = g / 8 * (1 + mu**2)
        if method != "averaged":
            if method == "harmonic":
                _add_sin(a, 1, 0, -g * mu**2 / 8, 2)
            _add_cos(b, 1, 0, -g / 8 * mu**2, 2)
            _add_sin(b, 1, 1, g * mu / 3, 1)
            _add_sin(c, 1, 1, -g * mu / 6, 1)
            _add_cos(c, 1, 0, -g * mu / 6, 1)
            _add_sin(d, 1, 0, g * mu / 3, 1)
            _add_cos(d, 1, 1, -g / 8 * mu**2, 2)
        return PeriodicSystem(
            a,
            b,
            c,
            d,
            state_names=("beta", "beta_dot"),
            input_names=("alpha_antisymmetric", "alpha_symmetric"),
            output_names=("teeter", "root_moment"),
        )

    def require_stable(self, method: TeeterMethod = "harmonic") -> None:
        """Raise UnstableSystemError unless the (approximate) system is stable.

        The Floquet check (:func:`rotorrandom.periodic.is_stable`) is cached per
        rotor and method: it costs a monodromy integration.

        Parameters
        ----------
        method : {"harmonic", "constant", "averaged"}
            See :meth:`to_periodic_system`.
        """
        _require_stable(self, method)

    def response_psd(
        self,
        antisymmetric: Any,
        symmetric: Any,
        omega: Any,
        method: TeeterMethod = "harmonic",
        harmonics: int | None = None,
    ) -> xr.Dataset:
        """Time-averaged PSDs of teeter angle and root moment for uncorrelated inputs.

        Parameters
        ----------
        antisymmetric, symmetric : callable or None
            Two-sided spectra (per rev) of ``alpha_a`` and ``alpha_s``, e.g.
            :class:`rotorrandom.spectra.Spectrum`; None for a zero input.
        omega : array_like
            Frequencies [per rev].
        method : {"harmonic", "constant", "averaged"}
            See :meth:`to_periodic_system`.
        harmonics : int, optional
            Harmonic truncation (automatic when None).

        Returns
        -------
        xarray.Dataset
            ``teeter`` [rad^2 per (rad/rev)] and ``root_moment`` [per (rad/rev)]
            over ``omega``; attrs ``sides="two"``, ``frequency_unit="per rev"``.
        """
        system = self.to_periodic_system(method)
        w = np.atleast_1d(np.asarray(omega, dtype=float))

        def csd(nu: np.ndarray) -> np.ndarray:
            out = np.zeros((nu.size, 2, 2))
            if antisymmetric is not None:
                out[:, 0, 0] = antisymmetric(nu)
            if symmetric is not None:
                out[:, 1, 1] = symmetric(nu)
            return out

        psd = harmonic_psd(system, csd, w, harmonics=harmonics)
        values = np.real(np.einsum("wpp->wp", np.asarray(psd.values)))
        attrs = {"sides": "two", "frequency_unit": "per rev", "method": method}
        return xr.Dataset(
            {
                "teeter": ("omega", values[:, 0], spectrum_attrs("rad", "per rev")),
                "root_moment": ("omega", values[:, 1], spectrum_attrs(
                    "1", "per rev", long_name="spectral density of root moment / (I_b Omega^2)")),
            },
            coords={"omega": ("omega", w, frequency_attrs("per rev"))},
            attrs=attrs,
        )


@functools.lru_cache(maxsize=64)
def _require_stable(rotor: TeeterRotor, method: str) -> None:
    system = rotor.to_periodic_system(method)
    if not is_stable(system):
        worst = complex(floquet_multipliers(system)[0])  # largest modulus first
        raise UnstableSystemError(
            f"teeter rotor (lock_number = {rotor.lock_number:g}, advance_ratio = "
            f"{rotor.advance_ratio:g}, method = {method!r}) is unstable: Floquet multiplier "
            f"{worst:.6g} has modulus {abs(worst):.12g} >= 1, so no stationary response exists",
            multiplier=worst,
        )
