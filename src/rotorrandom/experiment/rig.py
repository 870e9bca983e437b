"""The virtual test rig of Section 5.2: a two-bladed see-saw rotor in turbulence.

The report's minimum instrumentation (Section 5.2): a flapping (teeter) angle
pick-up, root flap-bending strain gauges on both blades, a blade azimuth
indicator, and two crossed hot-wire probes upstream in the rotor plane about
0.7 rotor diameters apart. :func:`run_rig` produces exactly these records, from
a known turbulence model, so that the analysis and the identification of
:mod:`rotorrandom.experiment.analysis` and
:mod:`rotorrandom.experiment.identification` can be checked in a closed loop.

The teetering rotor (:class:`TeeterRotor`)
------------------------------------------
Blade-element theory for a rigid blade hinged at the centre (zero offset, no
root cut-out, no tip loss, reverse flow neglected, uniform angle-of-attack
perturbation ``alpha_i`` along blade ``i``), as in Johnson, *Helicopter Theory*
(Princeton 1980), Sec. 5.2-5.4 (the flap moment coefficients ``M_beta_dot``,
``M_beta``), gives for blade ``i`` at azimuth ``psi_i`` (time = azimuth)::

    beta_i'' + (g/8)(1 + (4/3) mu sin psi_i) beta_i'
             + (1 + (g/6) mu cos psi_i + (g mu^2/8) sin 2psi_i) beta_i
           = (g/8)(1 + (8/3) mu sin psi_i + 2 mu^2 sin^2 psi_i) alpha_i

(``g`` = Lock number); to first order in ``mu`` this is the report's eq. 3.1.1.
For the see-saw rotor ``psi_2 = psi_1 + pi`` and the blades flap as one rigid
body about the teeter hinge, ``beta_2 = -beta_1 = -beta``. The hinge carries
no moment, so the teeter equation is half the difference of the two blade
equations. With the antisymmetric and symmetric inputs
``alpha_a = (alpha_1 - alpha_2)/2`` and ``alpha_s = (alpha_1 + alpha_2)/2``::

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

Inputs from the turbulence
--------------------------
The vertical gust at a point has the first-order (exponential-correlation)
spectrum ``S_w = sigma^2 (L/(pi U)) / (1 + (L omega/U)^2)`` (two-sided in rad/s,
``rotorrandom.spectra.FirstOrder`` with bandwidth ``U/L``); two points a distance
``d`` apart across the flow have the real root-coherence (IEC 61400-1 ed. 3,
Annex B, exponential coherence model)::

    rho(omega) = exp(-a d sqrt((omega/(2 pi U))^2 + (b/L)^2)),   a = 12, b = 0.12

IEC 61400-1 gives this coherence for the longitudinal component; the rig applies it
to the vertical component the crossed wires measure (an assumption: for isotropic
turbulence the transverse coherence at a lateral separation decays somewhat more
slowly). IEC's ``L`` is a coherence scale parameter ``L_c`` (ed. 3 sets it to 8.1
times the longitudinal turbulence scale parameter), not the integral scale of the
spectrum; the rig uses the one ``scale_length`` for both, a simplification of this
virtual rig, so :func:`~rotorrandom.experiment.analysis.fit_scale_length` recovers
that same length. The probes are the report's 0.7 diameters apart, which is the distance
between the 0.7 R stations of the two blades; the rig lets the blades feel the gust
the probes measure, ``alpha_i = w_i / (0.7 Omega R)`` (eq. 3.1.2), and assumes the
separation of the two blade stations is that of the probes at every azimuth (the
rotation of the pair through the flow and the convection delay from the probes to
the disc are not modelled). Then ``alpha_a`` and ``alpha_s`` are uncorrelated with
spectra ``S_alpha (1 -+ rho)/2``.

Simulation: the gust pair is synthesised by
:func:`rotorrandom.simulation.correlated_records` (spectral representation, a
record periodic in its length); the response is the exact periodic steady
state to that input, computed in the frequency domain with the harmonic
transfer functions of :func:`rotorrandom.periodic.harmonic_transfer`:
``Y(nu + n) = sum_n exp(i n psi_0) G_n(nu) U(nu)`` on the FFT grid (exact for the
periodic record up to the harmonic truncation). Sensor noise is white and
Gaussian with the rms values of the case.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Literal, get_args

import numpy as np
import xarray as xr
from pydantic import Field

from rotorrandom.cases import CaseModel, load_case
from rotorrandom.errors import InputError
from rotorrandom.experiment.records import (
    AIRLOADS,
    AZIMUTH_PULSE,
    FLAPPING,
    HOTWIRES,
    ROOT_STRAIN,
    make_record,
)
from rotorrandom.units import DIMENSIONLESS, frequency_attrs, spectrum_attrs

__all__ = [
    "RigCase",
    "TeeterMethod",
    "TeeterRotor",
    "default_case_path",
    "hotwire_coherence",
    "load_rig_case",
    "rig_truth",
    "run_rig",
]

TeeterMethod = Literal["harmonic", "constant", "averaged"]
_TEETER_METHODS = get_args(TeeterMethod)

#: IEC 61400-1 ed. 3 (Annex B) exponential coherence constants.
IEC_COHERENCE_DECAY = 12.0
IEC_COHERENCE_SCALE = 0.12


# ----------------------------------------------------------------------------- case
class RotorSection(CaseModel):
    """The see-saw rotor (defaults: the report's 9 ft Ames rotor, Section 5.2)."""

    radius: float = Field(1.372, gt=0, description="rotor radius R [m]")
    rotor_speed: float = Field(40.0, gt=0, description="Omega [rad/s]")
    lock_number: float = Field(6.0, gt=0, le=30)
    advance_ratio: float = Field(0.3, ge=0, le=1.0)
    chord: float = Field(0.10, gt=0, description="blade chord [m]")
    lift_slope: float = Field(5.7, gt=0, description="[1/rad]")
    air_density: float = Field(1.225, gt=0, description="[kg/m^3]")
    root_section_modulus: float = Field(1.5e-6, gt=0, description="Z at the gauge [m^3]")
    youngs_modulus: float = Field(7.0e10, gt=0, description="E of the blade root [Pa]")


class TurbulenceSection(CaseModel):
    """Turbulence in the wake of the generator propeller."""

    intensity: float = Field(0.1, gt=0, lt=1, description="sigma_w / U")
    scale_length: float = Field(4.0, gt=0, description="L [m]")


class ProbesSection(CaseModel):
    """The two crossed hot-wire probes, upstream in the rotor plane."""

    separation: float | None = Field(
        None, gt=0, description="[m]; default 0.7 rotor diameters (report Section 5.2)"
    )


class NoiseSection(CaseModel):
    """Rms of white, Gaussian sensor noise on each channel."""

    flapping: float = Field(2e-4, ge=0, description="[rad]")
    strain: float = Field(1e-6, ge=0, description="[strain]")
    hotwire: float = Field(0.02, ge=0, description="[m/s]")
    pulse: float = Field(0.02, ge=0, description="[V]")
    airload: float = Field(1e-3, ge=0, description="[rad] angle of attack from pressure pick-ups")


class InstrumentationSection(CaseModel):
    """Optional channels beyond the Section 5.2 minimum instrumentation."""

    airload_pickups: bool = Field(
        False, description="Section 5.1: angle of attack at 0.7 R of each blade (pressure pick-ups)"
    )


class RecordSection(CaseModel):
    """Length and sampling of the records."""

    revolutions: int = Field(500, ge=8, description="report Section 5.1: about 500")
    samples_per_rev: int = Field(64, ge=16, le=4096)
    seed: int = Field(0, ge=0)
    harmonics: int = Field(8, ge=2, le=64, description="harmonic truncation of the response")
    start_azimuth: float = Field(3.0, ge=0, lt=6.283185307179586, description="[rad]")


class RigCase(CaseModel):
    """A rig run: [rotor], [turbulence], [probes], [noise], [instrumentation], [record].

    Parameters
    ----------
    rotor, turbulence, probes, noise, instrumentation, record : CaseModel
        The TOML sections (every key optional; defaults in ``rig_default.toml``).
    """

    rotor: RotorSection = RotorSection()
    turbulence: TurbulenceSection = TurbulenceSection()
    probes: ProbesSection = ProbesSection()
    noise: NoiseSection = NoiseSection()
    instrumentation: InstrumentationSection = InstrumentationSection()
    record: RecordSection = RecordSection()

    @property
    def mean_speed(self) -> float:
        """Tunnel (flight) speed U = mu Omega R [m/s]."""
        return self.rotor.advance_ratio * self.rotor.rotor_speed * self.rotor.radius

    @property
    def probe_separation(self) -> float:
        """Probe separation [m] (0.7 rotor diameters unless given)."""
        sep = self.probes.separation
        return 1.4 * self.rotor.radius if sep is None else sep

    @property
    def flap_inertia(self) -> float:
        """I_b = rho a c R^4 / gamma [kg m^2] (definition of the Lock number)."""
        r = self.rotor
        return r.air_density * r.lift_slope * r.chord * r.radius**4 / r.lock_number


def default_case_path() -> Path:
    """Path of the packaged ``rig_default.toml``.

    Returns
    -------
    pathlib.Path
    """
    return Path(str(resources.files("rotorrandom") / "data" / "rig_default.toml"))


def load_rig_case(path: str | os.PathLike[str] | None = None) -> RigCase:
    """Read and validate a rig case (TOML); the packaged default when ``path`` is None.

    Parameters
    ----------
    path : path-like, optional
        The TOML file.

    Returns
    -------
    RigCase
    """
    return load_case(default_case_path() if path is None else path, RigCase)


# ----------------------------------------------------------------------------- model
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
        gamma (> 0).
    advance_ratio : float
        mu (>= 0). Reverse flow is neglected, so results beyond mu ~ 0.5 are those
        of the linear model, not of a real rotor.
    """

    lock_number: float
    advance_ratio: float

    def __post_init__(self) -> None:
        for name in ("lock_number", "advance_ratio"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0) or (name == "lock_number" and value == 0):
                raise InputError(f"{name} = {value!r}: must be a finite number > 0 (mu >= 0)")

    def to_periodic_system(self, method: TeeterMethod = "harmonic"):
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
        from rotorrandom.periodic import PeriodicSystem

        if method not in _TEETER_METHODS:
            raise InputError(f"method = {method!r}: allowed values are {list(_TEETER_METHODS)}")
        g, mu = float(self.lock_number), float(self.advance_ratio)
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

        The Floquet check (:meth:`PeriodicSystem.require_stable`) is cached per
        rotor and method: it costs a monodromy integration.
        """
        _require_stable(self, method)

    def response_psd(
        self,
        antisymmetric,
        symmetric,
        omega,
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

        from rotorrandom.periodic import harmonic_psd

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
    from rotorrandom.periodic import require_stable

    require_stable(rotor.to_periodic_system(method))


# ----------------------------------------------------------------------------- turbulence
def hotwire_coherence(omega, separation: float, scale_length: float, mean_speed: float):
    """Root-coherence of the gust at two points across the flow (IEC exponential model).

    ``rho = exp(-a d sqrt((omega/(2 pi U))^2 + (b/L)^2))``, a = 12, b = 0.12
    (IEC 61400-1 ed. 3, Annex B). The magnitude-squared coherence
    (``scipy.signal.coherence``) is ``rho^2``.

    Parameters
    ----------
    omega : array_like
        Angular frequency [rad/s].
    separation : float
        Distance d between the points [m].
    scale_length : float
        Turbulence (coherence) scale length L [m].
    mean_speed : float
        Mean flow speed U [m/s].

    Returns
    -------
    numpy.ndarray
    """
    w = np.asarray(omega, dtype=float)
    f_term = w / (2 * np.pi * mean_speed)
    return np.exp(
        -IEC_COHERENCE_DECAY
        * separation
        * np.sqrt(f_term**2 + (IEC_COHERENCE_SCALE / scale_length) ** 2)
    )


def _gust_spectrum(case: RigCase):
    from rotorrandom.spectra import FirstOrder

    speed = case.mean_speed
    if speed <= 0:
        raise InputError("rotor.advance_ratio = 0: the rig needs a flow (mu > 0) for turbulence")
    sigma = case.turbulence.intensity * speed
    bandwidth = speed / case.turbulence.scale_length
    # FirstOrder: S = I b^2/(b^2 + w^2), variance pi b I  ->  I = sigma^2 / (pi b)
    return FirstOrder(bandwidth, intensity=sigma**2 / (np.pi * bandwidth), frequency_unit="rad/s")


def rig_truth(case: RigCase, omega) -> xr.Dataset:
    """The input spectra the rig uses, in azimuth frequency (per rev), two-sided.

    Parameters
    ----------
    case : RigCase
        The rig.
    omega : array_like
        Frequencies [per rev].

    Returns
    -------
    xarray.Dataset
        ``alpha`` (one blade, eq. 3.1.2), ``alpha_antisymmetric`` and
        ``alpha_symmetric`` (``S_alpha (1 -+ rho)/2``) [rad^2 per (rad/rev)], and
        ``coherence`` (root-coherence rho of the blade stations).
    """
    w = np.asarray(omega, dtype=float)
    r = case.rotor
    gust = _gust_spectrum(case)
    s_alpha = gust(w * r.rotor_speed) * r.rotor_speed / (0.7 * r.rotor_speed * r.radius) ** 2
    rho = hotwire_coherence(
        w * r.rotor_speed, case.probe_separation, case.turbulence.scale_length, case.mean_speed
    )
    unit = spectrum_attrs("rad", "per rev")
    return xr.Dataset(
        {
            "alpha": ("omega", s_alpha, unit),
            "alpha_antisymmetric": ("omega", s_alpha * (1 - rho) / 2, unit),
            "alpha_symmetric": ("omega", s_alpha * (1 + rho) / 2, unit),
            "coherence": ("omega", rho, {"units": DIMENSIONLESS}),
        },
        coords={"omega": ("omega", w, frequency_attrs("per rev"))},
        attrs={"sides": "two", "frequency_unit": "per rev"},
    )


def _teeter_response(rotor: TeeterRotor, inputs: np.ndarray, revolutions: int, psi0: float,
                     harmonics: int) -> np.ndarray:
    """Exact periodic steady state of T-1/T-2 for a periodic sampled input (FFT domain).

    inputs: (samples, 2) sampled at azimuths psi0 + j h over ``revolutions`` revs.
    Returns outputs (samples, 2).
    """
    from rotorrandom.periodic import harmonic_transfer

    system = rotor.to_periodic_system("harmonic")
    rotor.require_stable("harmonic")
    m = inputs.shape[0]
    per_rev = m // revolutions
    spectrum = np.fft.fft(inputs, axis=0)  # (m, 2)
    nu = np.fft.fftfreq(m, d=2 * np.pi / per_rev) * 2 * np.pi  # per rev, bin spacing 1/revs
    g = harmonic_transfer(system, nu, harmonics)  # (m, 2N+1, 2, 2)
    out = np.zeros((m, 2), dtype=complex)
    for j, n in enumerate(range(-harmonics, harmonics + 1)):
        shifted = np.einsum("fpm,fm->fp", g[:, j], spectrum) * np.exp(1j * n * psi0)
        out += np.roll(shifted, n * revolutions, axis=0)
    return np.fft.ifft(out, axis=0).real


def run_rig(case: RigCase | None = None, rng=None) -> xr.Dataset:
    """Records of the Section 5.2 minimum instrumentation from the virtual rig.

    Parameters
    ----------
    case : RigCase, optional
        The rig (default: the packaged ``rig_default.toml``).
    rng : int, SeedSequence, Generator or None
        Randomness; default the case's ``record.seed``. Independent streams are
        spawned for the turbulence and for each sensor's noise.

    Returns
    -------
    xarray.Dataset
        A record (see :mod:`rotorrandom.experiment.records`) with channels
        ``flapping`` [rad] (teeter angle), ``root_strain_1``/``root_strain_2``
        [strain], ``azimuth_pulse`` [V], ``hotwire_1``/``hotwire_2`` [m/s]
        (vertical velocity) — with ``[instrumentation] airload_pickups`` also
        ``airload_1``/``airload_2`` [rad] (Section 5.1) — and attrs describing
        the rig (rotor_speed, radius, lock_number, advance_ratio, mean_speed, probe_separation,
        scale_length, samples_per_rev, flap_inertia, strain_per_moment).
    """
    from rotorrandom.simulation import correlated_records

    case = load_rig_case() if case is None else case
    r, rec = case.rotor, case.record
    seed = np.random.SeedSequence(rec.seed) if rng is None else rng
    if not isinstance(seed, np.random.SeedSequence):
        from rotorrandom.simulation._random import as_seed_sequence

        seed = as_seed_sequence(seed)
    streams = seed.spawn(7)  # gusts, flapping, strains, pulse, hot wires 1, 2, airloads
    period = 2 * np.pi / r.rotor_speed
    fs = rec.samples_per_rev / period
    duration = rec.revolutions * period
    gust = _gust_spectrum(case)
    speed, sep, scale = case.mean_speed, case.probe_separation, case.turbulence.scale_length

    def csd(omega: np.ndarray) -> np.ndarray:
        s = gust(omega)
        rho = hotwire_coherence(omega, sep, scale, speed)
        return s[:, None, None] * np.array([[1.0, 0.0], [0.0, 1.0]]) + (s * rho)[
            :, None, None
        ] * np.array([[0.0, 1.0], [1.0, 0.0]])

    w = correlated_records(csd, duration, fs, streams[0], frequency_unit="rad/s").values[0]
    alpha = w / (0.7 * r.rotor_speed * r.radius)  # eq. 3.1.2, (samples, 2 blades)
    inputs = np.column_stack([(alpha[:, 0] - alpha[:, 1]) / 2, (alpha[:, 0] + alpha[:, 1]) / 2])
    rotor = TeeterRotor(r.lock_number, r.advance_ratio)
    out = _teeter_response(rotor, inputs, rec.revolutions, rec.start_azimuth, rec.harmonics)
    stiffness = r.youngs_modulus * r.root_section_modulus
    strain_per_moment = case.flap_inertia * r.rotor_speed**2 / stiffness
    n = inputs.shape[0]
    noise = case.noise

    def white(stream: np.random.SeedSequence, rms: float, shape) -> np.ndarray:
        return rms * np.random.default_rng(stream).standard_normal(shape)

    strain = out[:, 1] * strain_per_moment
    strain_noise = white(streams[2], noise.strain, (n, 2))
    # once-per-rev pulse: 5 V from the reference blade's azimuth 0 to 20 deg, with
    # linear rise and fall over two samples (a pick-up's finite rise time), so
    # that the threshold crossing of the sampled pulse marks azimuth 0 exactly.
    h = 2 * np.pi / rec.samples_per_rev
    psi = np.mod(rec.start_azimuth + h * np.arange(n) + np.pi, 2 * np.pi) - np.pi
    width = np.deg2rad(20.0)
    pulse = 5.0 * np.clip(np.minimum(psi / (2 * h) + 0.5, (width - psi) / (2 * h) + 0.5), 0, 1)
    channels = {
        FLAPPING: out[:, 0] + white(streams[1], noise.flapping, n),
        ROOT_STRAIN[0]: strain + strain_noise[:, 0],
        ROOT_STRAIN[1]: strain + strain_noise[:, 1],
        AZIMUTH_PULSE: pulse + white(streams[3], noise.pulse, n),
        HOTWIRES[0]: w[:, 0] + white(streams[4], noise.hotwire, n),
        HOTWIRES[1]: w[:, 1] + white(streams[5], noise.hotwire, n),
    }
    if case.instrumentation.airload_pickups:
        # Section 5.1: the blade angle of attack, as calibrated pressure pick-ups give it
        airload_noise = white(streams[6], noise.airload, (n, 2))
        channels[AIRLOADS[0]] = alpha[:, 0] + airload_noise[:, 0]
        channels[AIRLOADS[1]] = alpha[:, 1] + airload_noise[:, 1]
    units = {
        AIRLOADS[0]: "rad",
        AIRLOADS[1]: "rad",
        FLAPPING: "rad",
        ROOT_STRAIN[0]: DIMENSIONLESS,  # strain, m/m
        ROOT_STRAIN[1]: DIMENSIONLESS,
        AZIMUTH_PULSE: "V",
        HOTWIRES[0]: "m/s",
        HOTWIRES[1]: "m/s",
    }
    long_names = {
        AIRLOADS[0]: "angle of attack at 0.7 R, blade 1 (pressure pick-ups)",
        AIRLOADS[1]: "angle of attack at 0.7 R, blade 2 (pressure pick-ups)",
        FLAPPING: "teeter (flapping) angle",
        ROOT_STRAIN[0]: "root flap-bending strain, blade 1",
        ROOT_STRAIN[1]: "root flap-bending strain, blade 2",
        AZIMUTH_PULSE: "once-per-rev azimuth pulse (blade 1 at azimuth 0)",
        HOTWIRES[0]: "vertical velocity, hot-wire probe 1",
        HOTWIRES[1]: "vertical velocity, hot-wire probe 2",
    }
    attrs = {
        "source": "rotorrandom virtual rig (experiment.rig.run_rig)",
        "rotor_speed": r.rotor_speed,
        "radius": r.radius,
        "lock_number": r.lock_number,
        "advance_ratio": r.advance_ratio,
        "mean_speed": speed,
        "probe_separation": sep,
        "scale_length": scale,
        "turbulence_intensity": case.turbulence.intensity,
        "samples_per_rev": rec.samples_per_rev,
        "revolutions": rec.revolutions,
        "flap_inertia": case.flap_inertia,
        "strain_per_moment": strain_per_moment,
        "noise_flapping": noise.flapping,
        "noise_strain": noise.strain,
        "noise_hotwire": noise.hotwire,
        "seed": rec.seed,
    }
    units = {k: v for k, v in units.items() if k in channels}
    return make_record(channels, fs, units, long_names=long_names, attrs=attrs)
