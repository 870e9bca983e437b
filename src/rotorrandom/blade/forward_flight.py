"""The rigid-element blade in forward flight: a periodic system with 2m states.

Beyond the report, which treated the discretised blade in hover only (Section 4):
the same rigid-element model (eqs. 4.1.2-4.1.10) with the quasi-static strip
aerodynamics of eq. 4.1.1 extended to forward flight, linear perturbations about
zero lift, no inflow variation. The blade-element velocities are those of
Johnson, *Helicopter Theory* (Princeton, 1980), ch. 5 (sec. 5-2), in the plane of
the hub with no lag, coning or inflow: at radius r and azimuth psi, with advance
ratio mu and rotor radius R,

    U_T = Omega (r + mu R sin psi),
    U_P = dy/dt + mu Omega R cos psi * dy/dr - w            (w gust, positive up),

so the perturbation lift on element n (midpoint x_n, length l_n, chord c_n) is

    F_n = -q_n U_T (dy_n/dt + mu Omega R cos psi * theta_n) + q_n U_T w,
    q_n = rho a c_n l_n / 2,

with theta_n the slope of element n. (The section lift of linear strip theory,
q (U_T^2 pitch - U_T U_P), is linear in the blade pitch and in U_P, the inflow
included, so the perturbation has no pitch or inflow term: this system is also the
linearisation about any trim, and the random response about the trimmed rotor's
periodic loads adds to them exactly, issue 22;
:func:`rotorrandom.studies.trim.combine_deterministic_random`.) The elements are
rigid, so the slope at the midpoint is the element slope,
``theta = model.slope_matrix @ y`` (eq. 4.1.9 inverted, ``S = slope_matrix``). In matrix form

    M y_tt + C(psi) y_t + (K + K_a(psi)) y = B(psi) w,
    C(psi) = diag(q U_T),   K_a(psi) = diag(q U_T) mu Omega R cos psi S,   B = q U_T,

C reducing to the hover damping of eq. 4.1.1 at mu = 0, K_a not symmetric. The
report's angle-of-attack input (right-hand side of eqs. 3.1.1 and 4.1.1), a
uniform angle alpha with lift q U_T^2 alpha, is ``input="pitch"`` (the word of
:meth:`rotorrandom.FlappingEquation.from_rotor`).

Reverse flow (``reverse_flow=True``, the default), as the strip-theory flapping
equation (Johnson 1980, ch. 5; :mod:`rotorrandom.flapping.strip_theory`): where
U_T < 0 (r < -mu R sin psi, retreating side) the damping, the aerodynamic
stiffness and the gust input keep their sign, |U_T| for U_T, and the pitch lift
changes sign, U_T |U_T| for U_T^2. On element n, |U_T| is its element mean
``a_n = (1/l_n) int |r + mu R sin psi| dr`` (exact, piecewise quadratic), which is
|U_T(x_n)| on every element the reverse-flow boundary does not cross and keeps the
rigid-flap projection second order in 1/m where it does (tests: 2.000 against
the strip integrals by quadrature and against the strip flapping equation); the
pitch lift is ``q u_n a_n``. A departure from pure midpoint lumping, stated: on a
crossed element the midpoint |U_T(x_n)| would have a kink in psi (Fourier
coefficients falling as k^-2); the element mean has a jump in the second
derivative (k^-3).

In azimuth time psi = Omega t (d/dt = Omega d/dpsi, ' = d/dpsi) with states
``x = [y, y']``::

    A(psi) = [[0, I], [-M^-1 (K + K_a) / Omega^2, -M^-1 C / Omega]],
    B(psi) = [[0], [M^-1 B / Omega^2]].

Without reverse flow (or when no element meets it, ``mu R <= model.edges[0]``),
U_T has harmonics 0, +-1; U_T cos psi harmonics 0, +-1, +-2 and U_T^2 harmonics
0, +-1, +-2, so the Fourier coefficients (K = 2) are formed exactly, as discrete
convolutions of the coefficient sequences of 1, sin psi and cos psi (no sampling);
``reverse_flow=False`` gives the numbers of the model before reverse flow. With
reverse flow the coefficients are not a finite Fourier series: the three spanwise
families (damping diagonal, stiffness row scale, input column, each (N, m)) are
sampled at N >= 4096 azimuths and transformed, and K is the least number of
harmonics leaving at most ``tolerance`` (default ``HARMONIC_TOLERANCE`` = 1e-3) of
each family's root mean square over the revolution and the span (relative L2,
Parseval). This is not :meth:`~rotorrandom.periodic.PeriodicSystem.from_functions`
(sup norm of whole matrices, relative to their largest entry): in A the constant
structural stiffness, up to (highest mode / Omega)^2, would set the scale and leave
the aerodynamic terms uncontrolled, and sampling (N, 2m, 2m) matrices costs
N (2m)^2 memory. Measured for the packaged articulated blade at 1e-3: K = 11
(mu = 0.3), 27 (0.8), 33 (1.0) with 10 elements, 14, 37, 45 with 20 (more
elements are crossed by the reverse-flow boundary); with 10 elements the RMS
moments change by at most 2e-5 from 1e-3 to 3e-4 (K = 37 at mu = 0.8) and by
4e-3 from 1e-2 to 1e-3.

For a hinged blade with zero hub radius, without reverse flow, the projection on
the rigid flapping mode y = beta r reproduces eq. 3.1.1 with its mu^2 terms
(tests): damping (gamma/8)(1 + (4/3) mu sin psi), stiffness 1 + gamma mu cos psi
(1/6 + mu sin psi / 4), input (gamma/8)(1 + (8/3) mu sin psi + 2 mu^2 sin^2 psi);
``theory="report"`` drops the mu^2 terms (eq. 3.1.1 as printed).

Quasi-static linear strip theory without reversed-flow treatment, stall,
compressibility or inflow dynamics is a small-advance-ratio model; with
``reverse_flow=False`` above ``NO_REVERSE_FLOW_ADVANCE_RATIO`` = 0.5 (where the
reversed-flow region r < mu R |sin psi| reaches half the span) a
:class:`~rotorrandom.errors.RotorRandomWarning` says so. The hard limit of the
advance ratio is the package's one, :data:`rotorrandom.flapping.equation.ADVANCE_RATIO`.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import scipy.linalg
import xarray as xr

from rotorrandom.blade.modes import MODES
from rotorrandom.errors import InputError, RotorRandomWarning, user_stacklevel
from rotorrandom.flapping.equation import ADVANCE_RATIO
from rotorrandom.options import (
    CovarianceMethod,
    FlappingTheory,
    ForwardFlightInput,
    SolutionRoute,
    check_option,
)
from rotorrandom.periodic import PeriodicSystem, covariance
from rotorrandom.quantities import check_integer, check_number
from rotorrandom.threads import one_blas_thread

__all__ = [
    "check_flight_theory",
    "forward_flight_matrices",
    "forward_flight_rms",
    "forward_flight_system",
    "has_reverse_flow",
]

#: Validity limit of the strip theory used here, which has no reverse-flow treatment
#: (an element met by the flow from its trailing edge is given the lift of one met
#: from its leading edge): at mu = 0.5 the reversed-flow region r < mu R |sin psi|
#: reaches half the span at psi = 270 deg. Above it a warning; the hard limit of the
#: advance ratio is ADVANCE_RATIO of rotorrandom.flapping.equation.
NO_REVERSE_FLOW_ADVANCE_RATIO = 0.5

#: Default relative L2 truncation error of the reverse-flow coefficient functions
#: (:func:`_sampled_coefficients`), and the most harmonics they may take.
HARMONIC_TOLERANCE = 1e-3
MAX_HARMONICS = 64

#: The route of the RMS values (periodic Lyapunov equation), the word of options.
_ROUTE: SolutionRoute = "periodic-lyapunov"

#: Harmonics of the coefficient arrays (U_T cos psi and U_T^2 reach 2/rev).
_K = 2
_ONE = np.array([0, 0, 1, 0, 0], dtype=complex)
_SIN = np.array([0, 0.5j, 0, -0.5j, 0], dtype=complex)  # sin = (e^{i} - e^{-i}) / 2i
_COS = np.array([0, 0.5, 0, 0.5, 0], dtype=complex)


def _product(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Fourier coefficients (axis 0, harmonics -2..2) of the product of two series.

    Exact: the full convolution is computed and must vanish beyond 2/rev.
    """
    full = np.zeros((2 * f.shape[0] - 1, *f.shape[1:]), dtype=complex)
    for j in range(f.shape[0]):
        full[j : j + g.shape[0]] += f[j] * g
    lost = np.abs(np.concatenate([full[: _K], full[-_K:]])).max()
    if lost > 0:  # pragma: no cover - guarded by construction
        raise AssertionError("product has harmonics beyond 2/rev")
    return full[_K:-_K]


def _check_advance_ratio(advance_ratio: Any, warn: bool = True) -> float:
    mu = ADVANCE_RATIO.check(advance_ratio)
    if warn and mu > NO_REVERSE_FLOW_ADVANCE_RATIO:
        warnings.warn(
            f"advance_ratio = {mu:g} > {NO_REVERSE_FLOW_ADVANCE_RATIO}: beyond the range of the "
            "quasi-static linear strip theory used (no reversed flow, stall or inflow "
            "dynamics); results are indicative only",
            RotorRandomWarning,
            stacklevel=user_stacklevel(),
        )
    return mu


def _check_model(model: Any) -> None:
    for name in ("element_mass", "stiffness", "slope_matrix", "moment_matrix", "positions"):
        if not hasattr(model, name):
            raise InputError(f"model = {model!r}: not an ElementModel (no {name!r})")
    if getattr(model, "chord", None) is None:
        raise InputError(
            "model.chord = None: the forward-flight aerodynamics (eq. 4.1.1) need the "
            "blade chord; give chord= to the Blade"
        )
    if not float(model.rotor_speed) > 0:
        raise InputError(
            f"model.rotor_speed = {model.rotor_speed!r}: forward flight needs a rotor speed > 0"
        )


def _element_speeds(
    model: Any, mu: float, psi: np.ndarray, reverse_flow: bool
) -> tuple[np.ndarray, np.ndarray]:
    """U_T / Omega at the element midpoints and its element mean modulus, (len(psi), m).

    ``u_n = x_n + mu R sin psi`` and, with reverse flow, ``a_n = (1/l_n) int |r + mu R
    sin psi| dr`` over the element (exact: ``F(e_{n+1} + s) - F(e_n + s)``,
    ``F(v) = v |v| / 2``), which is ``|u_n|`` on an element not crossed by the
    reverse-flow boundary and smooth (C^1 in psi) where it is crossed; without reverse
    flow ``a_n = u_n``.
    """
    x = np.asarray(model.positions, dtype=float)
    edges = np.asarray(model.edges, dtype=float)
    s = mu * float(edges[-1]) * np.sin(np.asarray(psi, dtype=float).reshape(-1))[:, None]
    u = x[None, :] + s
    if not reverse_flow:
        return u, u
    def half_square(v: np.ndarray) -> np.ndarray:
        return v * np.abs(v) / 2
    a = (half_square(edges[None, 1:] + s) - half_square(edges[None, :-1] + s)) / np.diff(edges)
    return u, a


def _element_terms(
    model: Any, mu: float, psi: np.ndarray, input: str, reverse_flow: bool, theory: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The aerodynamic terms at azimuths psi, each (len(psi), m), SI time.

    ``d_n`` (damping, diagonal, [N s/m]), ``g_n`` (row scale of the aerodynamic
    stiffness ``K_a = diag(g) S``, [N/m]) and ``b_n`` (input column: [N s/m] per m/s of
    gust, [N] per rad of pitch)::

        strip:  d = q Omega a,  g = q Omega^2 mu R a cos psi,
                b = q Omega a (gust),  q Omega^2 u a (pitch: U_T |U_T|, the sign of the
                pitch lift reversed where U_T < 0)
        report: g = q Omega^2 mu R x cos psi,  b = q Omega^2 (x^2 + 2 x mu R sin psi)

    (``a = u`` without reverse flow; the report's theory is the strip theory without
    reverse flow linearised in mu, the aerodynamics of eq. 3.1.1.)
    """
    q = (
        float(model.air_density) * float(model.lift_slope)
        * np.asarray(model.chord, dtype=float) * np.asarray(model.lengths, dtype=float) / 2
    )
    omega = float(model.rotor_speed)
    radius = float(model.edges[-1])
    psi = np.asarray(psi, dtype=float).reshape(-1)
    u, a = _element_speeds(model, mu, psi, reverse_flow and theory == "strip")
    cos = np.cos(psi)[:, None]
    damping = q * omega * a
    if theory == "report":
        x = np.asarray(model.positions, dtype=float)[None, :]
        row = q * omega**2 * mu * radius * x * cos
        pitch = q * omega**2 * (x**2 + 2 * x * (u - x))
    else:
        row = q * omega**2 * mu * radius * a * cos
        pitch = q * omega**2 * u * a
    column = q * omega * a if input == "gust" else pitch
    return damping, row, column


def _aerodynamic_coefficients(
    model: Any, mu: float, input: str, theory: str = "strip"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fourier coefficients (5, ...) of C(psi), K_a(psi) and the input column B(psi).

    Exact (no reverse flow: every term is a trigonometric polynomial of degree <= 2).
    SI time (per second) quantities: C [N s/m], K_a [N/m], B [N per m/s or per rad].
    """
    x = np.asarray(model.positions, dtype=float)
    q = (
        float(model.air_density) * float(model.lift_slope)
        * np.asarray(model.chord, dtype=float) * np.asarray(model.lengths, dtype=float) / 2
    )
    omega = float(model.rotor_speed)
    radius = float(model.edges[-1])
    ut = _ONE[:, None] * x[None, :] + mu * radius * _SIN[:, None]  # U_T / Omega, (5, m)
    speed = ut if theory == "strip" else _ONE[:, None] * x[None, :]  # report: first order
    ut_cos = _product(speed, np.broadcast_to(_COS[:, None], ut.shape))
    m = x.size
    diag = np.zeros((2 * _K + 1, m, m), dtype=complex)
    idx = np.arange(m)
    diag[:, idx, idx] = q * omega * ut
    damping = diag
    slope = np.asarray(model.slope_matrix, dtype=float)
    aero_stiffness = (q * omega**2 * mu * radius)[None, :, None] * ut_cos[:, :, None] * slope
    if input == "gust":
        column = q * omega * ut
    elif theory == "strip":
        column = q * omega**2 * _product(ut, ut)
    else:  # x^2 + 2 x mu R sin psi: the mu^2 term of U_T^2 dropped (eq. 3.1.1)
        column = q * omega**2 * (_ONE[:, None] * x**2 + 2 * x * mu * radius * _SIN[:, None])
    return damping, aero_stiffness, column[:, :, None]


def _sampled_coefficients(
    model: Any, mu: float, input: str, tolerance: float, max_harmonics: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
    """Fourier coefficients of C, K_a and B with reverse flow, harmonics to a tolerance.

    The three spanwise families d_n, g_n, b_n (:func:`_element_terms`) are sampled at
    ``N = max(4096, 16 max_harmonics)`` uniform azimuths and transformed (FFT; their
    coefficients fall as k^-3, so aliasing is below 1e-10 of the kept ones). K is the
    least number of harmonics for which, in each family, the discarded harmonics
    hold at most ``tolerance`` of its mean square over the revolution and the span
    (the relative L2 error of the truncated coefficient functions, Parseval). The
    kinks of |U_T| at the reverse-flow boundary (smoothed to a jump of the second
    derivative by the element mean) make the sup-norm error of the truncation
    concentrate at the azimuths where the boundary crosses an element; the response,
    an integral over the revolution, sees the L2 error.
    """
    samples = max(4096, 16 * max_harmonics)
    psi = 2 * np.pi * np.arange(samples) / samples
    terms = _element_terms(model, mu, psi, input, True, "strip")
    spectra = [np.fft.fft(t, axis=0) / samples for t in terms]  # (N, m)
    power = [np.sum(np.abs(c) ** 2, axis=1) for c in spectra]  # (N,) per harmonic index
    k = np.fft.fftfreq(samples, 1.0 / samples).astype(int)
    order = np.abs(k)
    needed = 0
    for p in power:
        by_order = np.bincount(order, weights=p, minlength=samples // 2 + 1)
        total = by_order.sum()
        if total == 0:
            continue
        # discarded(K) = sum over |k| > K
        discarded = total - np.cumsum(by_order)
        ok = np.nonzero(discarded <= tolerance**2 * total)[0]
        needed = max(needed, int(ok[0]) if ok.size else samples // 2)
    if needed > max_harmonics:
        raise InputError(
            f"tolerance = {tolerance!r}: the reverse-flow coefficients at advance_ratio = "
            f"{mu:g} need {needed} harmonics, more than max_harmonics = {max_harmonics}; "
            "raise max_harmonics or the tolerance"
        )
    K = max(needed, 1)
    idx = np.arange(-K, K + 1) % samples
    damping_c, row_c, column_c = (c[idx] for c in spectra)
    m = damping_c.shape[1]
    diag = np.zeros((2 * K + 1, m, m), dtype=complex)
    diag[:, np.arange(m), np.arange(m)] = damping_c
    slope = np.asarray(model.slope_matrix, dtype=float)
    stiffness = row_c[:, :, None] * slope[None]
    discarded = [
        float(np.sqrt(max(p.sum() - p[idx].sum(), 0.0) / p.sum())) if p.sum() > 0 else 0.0
        for p in power
    ]
    info = {"harmonics": K, "samples": samples, "tolerance": tolerance,
            "truncation_error": max(discarded)}
    return diag, stiffness, column_c[:, :, None], info


def has_reverse_flow(model: Any, advance_ratio: float) -> bool:
    """True if some element meets reversed flow at some azimuth: ``mu R > hub radius``.

    The reverse-flow region of the rotor disk is ``r < -mu R sin psi``; it reaches
    the blade (which starts at ``model.edges[0]``) when ``mu R`` exceeds that radius.

    Parameters
    ----------
    model : ElementModel
    advance_ratio : float

    Returns
    -------
    bool
    """
    edges = np.asarray(model.edges, dtype=float)
    return bool(float(advance_ratio) * float(edges[-1]) > float(edges[0]))


def check_flight_theory(theory: Any, input: Any, reverse_flow: Any) -> bool:
    """The theory, input and reverse-flow words checked, and impossible combinations refused.

    Parameters
    ----------
    theory : {"strip", "report"}
    input : {"gust", "pitch"}
    reverse_flow : bool

    Returns
    -------
    bool
        Whether reverse flow is treated (only strip theory has a reverse-flow region).

    Raises
    ------
    InputError
        An unknown word, a non-boolean ``reverse_flow``, or the report's theory with a
        gust input.
    """
    check_option("theory", theory, FlappingTheory)
    check_option("input", input, ForwardFlightInput)
    if not isinstance(reverse_flow, bool | np.bool_):
        raise InputError(f"reverse_flow = {reverse_flow!r}: allowed values are True, False")
    if theory == "report" and input == "gust":
        raise InputError(
            "theory = 'report' with input = 'gust': the report's theory takes the turbulence "
            "as a uniform blade angle of attack (eqs. 3.1.1, 3.1.2); give input='pitch' "
            "(with rotorrandom.angle_of_attack_spectrum) or theory='strip'"
        )
    return bool(reverse_flow) and theory == "strip"


def forward_flight_system(
    model: Any,
    advance_ratio: float,
    *,
    input: ForwardFlightInput = "gust",
    modes: int | None = None,
    reverse_flow: bool = True,
    theory: FlappingTheory = "strip",
    tolerance: float = HARMONIC_TOLERANCE,
    max_harmonics: int = MAX_HARMONICS,
) -> PeriodicSystem:
    """The rigid-element blade in forward flight as a periodic system (2m states).

    ``M y_tt + C(psi) y_t + (K + K_a(psi)) y = B(psi) u`` (eq. 4.1.1 extended to
    forward flight with Johnson's blade-element velocities, *Helicopter Theory*
    1980, ch. 5; module docstring), written in azimuth time with states
    ``[y, y']`` (' = d/dpsi)::

        A = [[0, I], [-M^-1 (K + K_a) / Omega^2, -M^-1 C / Omega]],
        B = [[0], [M^-1 B / Omega^2]],

    ``C = diag(rho a c l |U_T| / 2)`` (the hover damping of eq. 4.1.1 at mu = 0),
    ``K_a = C mu Omega R cos psi S`` (S = ``model.slope_matrix``, the element
    slopes, which are the slopes at the midpoints), U_T = Omega (x_n + mu R sin psi),
    R the tip radius (last element edge). With reverse flow |U_T| is the element
    mean of |U_T| (module docstring) and the pitch lift is ``U_T |U_T|``. Without
    reverse flow (or when no element meets it, ``mu R <= model.edges[0]``) the
    Fourier coefficients are exact to 2/rev; with it they are not a finite Fourier
    series and are truncated to ``tolerance`` (:func:`_sampled_coefficients`).

    Parameters
    ----------
    model : ElementModel
        With a chord and ``rotor_speed > 0`` [rad/s].
    advance_ratio : float
        mu, within :data:`rotorrandom.flapping.equation.ADVANCE_RATIO` ([0, 10]).
        With ``reverse_flow=False`` above ``NO_REVERSE_FLOW_ADVANCE_RATIO`` (0.5) a
        :class:`~rotorrandom.errors.RotorRandomWarning` is issued: beyond the
        range of the strip theory without reverse flow.
    input : {"gust", "pitch"}
        ``"gust"``: a vertical gust w [m/s] uniform over the span (positive up,
        ``w = -lambda_g Omega R`` of the flapping equation), element force
        ``rho a c l |U_T| / 2`` per unit w. ``"pitch"``: the report's uniform
        angle of attack alpha [rad] (right-hand side of eqs. 3.1.1, 4.1.1), force
        ``rho a c l U_T |U_T| / 2`` per radian (``U_T^2`` without reverse flow).
    modes : int, optional
        Keep only the first N hover normal modes (``model.normal_modes()``, the
        undamped modes in rotation): the Galerkin projection ``y = Phi_N eta``,
        states ``[nu eta, eta']`` (nu = omega / Omega, the scaled modal
        coordinates of :func:`forward_flight_rms`), 2N states. ``None`` (default):
        the full 2m-state system in physical coordinates. N >= m keeps all modes
        (an exact change of coordinates).
    reverse_flow : bool
        Treat the reverse-flow region (|U_T| in damping, aerodynamic stiffness and
        gust input, the sign of the pitch lift where U_T < 0), as the strip-theory
        flapping equation. ``False``: U_T throughout (the model before reverse flow,
        same numbers). Not used by ``theory="report"`` (no reverse-flow region), as
        :meth:`rotorrandom.FlappingEquation.from_rotor`.
    theory : {"strip", "report"}
        ``"strip"``: the strip theory above, with its mu^2 terms. ``"report"``: the
        same linearised in mu (the aerodynamics of eq. 3.1.1: ``K_a`` with ``x_n``
        for ``U_T``, pitch input ``x^2 + 2 x mu R sin psi``), no reverse flow; needs
        ``input="pitch"`` (eq. 3.1.1 is forced by the angle of attack only).
    tolerance : float
        Relative L2 truncation error of the reverse-flow coefficient functions
        (default ``HARMONIC_TOLERANCE``); only used with reverse flow.
    max_harmonics : int
        Most harmonics the reverse-flow coefficients may need (InputError beyond).

    Returns
    -------
    PeriodicSystem
        States ``y_0..y_{m-1}, dy_0..`` (deflections [m] and their azimuth
        derivatives; modal states ``q0..``, ``dq0..`` with ``modes``), one input (w
        or alpha, in azimuth time), outputs the deflections (m rows) followed by
        the joint bending moments ``moment_matrix @ y`` (m rows, eq. 4.1.8). Time
        is azimuth.

    Raises
    ------
    InputError
        Bad ``advance_ratio`` (outside [0, 10] or not a number), ``input``,
        ``theory``, ``reverse_flow``, an impossible combination of them, ``modes``,
        ``tolerance``, ``max_harmonics``, or a model without chord or rotor speed.
    """
    reverse_flow = check_flight_theory(theory, input, reverse_flow)
    if modes is not None:
        MODES.check(modes)
    _check_model(model)
    mu = _check_advance_ratio(advance_ratio, warn=not reverse_flow)
    omega = float(model.rotor_speed)
    if reverse_flow and has_reverse_flow(model, mu):
        tol = check_number("tolerance", tolerance, minimum=0.0, minimum_open=True)
        top = check_integer("max_harmonics", max_harmonics, minimum=2)
        damping, aero_stiffness, column, _ = _sampled_coefficients(model, mu, input, tol, top)
    else:
        damping, aero_stiffness, column = _aerodynamic_coefficients(model, mu, input, theory)
    mass = np.asarray(model.element_mass, dtype=float)
    stiffness = np.asarray(model.stiffness, dtype=float)
    moment = np.asarray(model.moment_matrix, dtype=float)
    m = mass.size
    n_harm = damping.shape[0]
    K = n_harm // 2
    total_stiffness = aero_stiffness.copy()
    total_stiffness[K] += stiffness
    a = np.zeros((n_harm, 2 * m, 2 * m), dtype=complex)
    a[K, :m, m:] = np.eye(m)
    a[:, m:, :m] = -total_stiffness / (mass[:, None] * omega**2)
    a[:, m:, m:] = -damping / (mass[:, None] * omega)
    b = np.zeros((n_harm, 2 * m, 1), dtype=complex)
    b[:, m:, :] = column / (mass[:, None] * omega**2)
    c = np.zeros((1, 2 * m, 2 * m))
    c[0, :m, :m] = np.eye(m)
    c[0, m:, :m] = moment
    system = PeriodicSystem(
        a,
        b,
        c,
        state_names=[f"y{i}" for i in range(m)] + [f"dy{i}" for i in range(m)],
        input_names=[input],
        output_names=[f"deflection{i}" for i in range(m)] + [f"moment{i}" for i in range(m)],
    )
    return system if modes is None else _balanced(system, model, modes)


def forward_flight_matrices(
    model: Any,
    advance_ratio: float,
    azimuth: Any,
    *,
    input: ForwardFlightInput = "gust",
    reverse_flow: bool = True,
    theory: FlappingTheory = "strip",
) -> tuple[np.ndarray, np.ndarray]:
    """A(psi) and B(psi) of :func:`forward_flight_system` evaluated exactly (no truncation).

    The coefficient functions themselves at the given azimuths (the system holds
    their Fourier series, truncated with reverse flow); for checks and for users who
    integrate the equations directly.

    Parameters
    ----------
    model : ElementModel
    advance_ratio : float
    azimuth : array_like
        Azimuths psi [rad].
    input, reverse_flow, theory
        As :func:`forward_flight_system`.

    Returns
    -------
    A, B : ndarray
        Shapes (len(azimuth), 2m, 2m) and (len(azimuth), 2m, 1), azimuth time.

    Raises
    ------
    InputError
        As :func:`forward_flight_system`.
    """
    reverse_flow = check_flight_theory(theory, input, reverse_flow)
    _check_model(model)
    mu = ADVANCE_RATIO.check(advance_ratio)
    psi = np.asarray(azimuth, dtype=float).reshape(-1)
    damping, row, column = _element_terms(model, mu, psi, input, reverse_flow, theory)
    mass = np.asarray(model.element_mass, dtype=float)
    omega = float(model.rotor_speed)
    m = mass.size
    slope = np.asarray(model.slope_matrix, dtype=float)
    a = np.zeros((psi.size, 2 * m, 2 * m))
    a[:, :m, m:] = np.eye(m)
    stiffness = row[:, :, None] * slope[None] + np.asarray(model.stiffness, dtype=float)
    a[:, m:, :m] = -stiffness / (mass[:, None] * omega**2)
    idx = np.arange(m)
    a[:, m + idx, m + idx] = -damping / (mass * omega)
    b = np.zeros((psi.size, 2 * m, 1))
    b[:, m:, 0] = column / (mass * omega**2)
    return a, b


def _balanced(system: PeriodicSystem, model: Any, modes: int | None = None) -> PeriodicSystem:
    """The system in scaled hover-modal coordinates ``z = [nu eta, eta']``, N modes.

    ``y = Phi eta`` with the first N (all if None) mass-normalised modes of
    ``model.normal_modes()`` (Galerkin projection, ``eta = Phi_N^T M y``) and
    nu = omega / Omega, so the constant part of A is ``[[0, nu], [-nu, ...]]``:
    balanced (as ``rotorrandom.response.rms``), which keeps the small high-mode
    covariance the moments depend on and bounds ||A|| by the highest frequency in
    per rev instead of its square (fewer Magnus sub-steps).
    """
    m = np.asarray(model.element_mass).size
    n = m if modes is None else min(int(modes), m)
    t, t_inv = _modal_transform(model, slice(0, n))
    c, d = system.c @ t, system.d
    if n < m:
        c, d = _static_correction(system, model, t, n)
    return PeriodicSystem(
        t_inv @ system.a @ t,
        t_inv @ system.b,
        c,
        d,
        state_names=[f"q{i}" for i in range(n)] + [f"dq{i}" for i in range(n)],
        input_names=system.input_names,
        output_names=system.output_names,
    )


def _modal_transform(model: Any, kept: slice) -> tuple[np.ndarray, np.ndarray]:
    """``x = t z``, ``z = t_inv x``: ``[y, y']`` and ``[nu eta, eta']`` of the modes ``kept``."""
    freq, shapes = model.normal_modes()
    nu = np.asarray(freq, dtype=float) / float(model.rotor_speed)
    if not np.all(nu > 0):
        raise InputError("model.stiffness: has a zero natural frequency (rigid mode); no RMS")
    mass = np.asarray(model.element_mass, dtype=float)
    m = mass.size
    shapes, nu = shapes[:, kept], nu[kept]
    n = nu.size
    t = np.zeros((2 * m, 2 * n))
    t[:m, :n] = shapes / nu
    t[m:, n:] = shapes
    t_inv = np.zeros((2 * n, 2 * m))
    t_inv[:n, :m] = nu[:, None] * (shapes.T * mass)
    t_inv[n:, m:] = shapes.T * mass
    return t, t_inv


def _resonant_correction(
    system: PeriodicSystem, model: Any, n: int, gust: Any, azimuth: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Output variance of the discarded modes' resonant response: (mean, by azimuth).

    The mode-acceleration outputs (:func:`_static_correction`) give the modes
    above N their quasi-static response only. Under a gust spectrum falling as
    1/omega^2 (first-order filter) their resonant response is of the same order
    at the outermost joints: the variance ratio is about the gust bandwidth over
    the modal damping (both per rev). It is added here as the variance of

        z' = A_h z + B_h(psi) w,   e = C_h z + C_h A_h^-1 B_h(psi) w,

    the discarded modes (scaled modal coordinates) with their time-invariant
    (hover, mean) coefficients A_h, driven by the gust through the periodic B_h,
    minus their quasi-static response: the dynamic remainder that the
    mode-acceleration method leaves out (Craig & Kurdila 2006, sec. 14.3). A
    departure of this package, measured against the exact route (tests): the
    coupling of the discarded modes with the kept ones and the periodic part of
    A_h are neglected, and e is taken uncorrelated with the reduced response (its
    content lies near the discarded frequencies, far above the gust band).
    Exact for this LTI part: with ``B_h = sum_k B_k e^{ik psi}``, ``z = sum_k
    e^{ik psi} z_k`` with stationary ``z_k' = (A_h - ik) z_k + B_k w``, all driven
    by the one gust filter (a_f, b_f, c_f, d_f), so the covariance over the
    revolution is ``sum_{k,l} C_k X_kl C_l^H e^{i(k-l) psi}`` with the Sylvester
    solutions ``A_k X_kl + X_kl A_l^H + G_k G_l^H = 0`` of the cascades
    [filter, z_k], solved block by block in the eigenvectors of A_h (elementwise
    for the z-z block; O(m^3) in all, one eigendecomposition).
    """
    m = system.n_states // 2
    t, t_inv = _modal_transform(model, slice(n, m))
    K = system.harmonics
    a_h = (t_inv @ system.a[K] @ t).real
    b_h = t_inv @ system.b
    c_h = (system.c[K] @ t).real
    a_f, b_f, c_f, d_f = (
        np.atleast_2d(np.asarray(getattr(gust, k), dtype=float)) for k in ("a", "b", "c", "d")
    )
    n_f, n_h = a_f.shape[0], a_h.shape[0]
    static = c_h @ np.linalg.solve(a_h, np.eye(n_h))
    lam, vec = np.linalg.eig(a_h)  # the Sylvester equations of z become elementwise
    vec_inv = np.linalg.inv(vec)
    u = c_h @ vec
    s = scipy.linalg.solve_continuous_lyapunov(a_f, -(b_f @ b_f.T))  # the filter state
    blocks = []
    for k in range(b_h.shape[0]):
        if not np.any(b_h[k]):
            continue
        shift = lam - 1j * (k - K)
        b_t = vec_inv @ b_h[k]
        # Z = E[z_k s^T]: (A_h - ik) Z + Z a_f^T + B_k (c_f S + d_f b_f^T) = 0, row by row
        rhs = b_t @ (c_f @ s + d_f @ b_f.T)
        rows = shift[:, None, None] * np.eye(n_f) + a_f  # (Z row) @ rows.T = -(rhs row)
        z_t = -np.linalg.solve(rows, rhs[:, :, None])[:, :, 0]
        blocks.append((k - K, shift, b_t, z_t, static @ b_h[k] @ c_f))
    mean = np.zeros(c_h.shape[0])
    by_azimuth = np.zeros((azimuth.size, c_h.shape[0]))
    for i, (k, shift_k, b_k, z_k, d_k) in enumerate(blocks):
        for l, shift_l, b_l, z_l, d_l in blocks[i:]:  # E[e_l e_k^H] = conj: each pair once
            forcing = (b_k @ (c_f @ z_l.conj().T) + (z_k @ c_f.T) @ b_l.conj().T
                       + b_k @ (d_f @ d_f.T) @ b_l.conj().T)
            x = -forcing / (shift_k[:, None] + shift_l.conj()[None, :])
            var = (
                np.einsum("pi,ij,pj->p", d_k, s, d_l.conj())
                + np.einsum("pi,pi->p", d_k, (u @ z_l).conj())
                + np.einsum("pi,pi->p", u @ z_k, d_l.conj())
                + np.einsum("pj,pj->p", u @ x, u.conj())
            )
            weight = 1.0 if k == l else 2.0
            by_azimuth += weight * (np.exp(1j * (k - l) * azimuth)[:, None] * var).real
            if k == l:
                mean += var.real
    return mean, by_azimuth


def _static_correction(
    system: PeriodicSystem, model: Any, t: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """Outputs with the quasi-static response of the discarded modes (mode acceleration).

    In azimuth time ``M y'' + K_s y = f(psi)``, ``K_s = K / Omega^2`` and f the
    aerodynamic and gust forces (everything of A and B but the structural
    stiffness). The modes above N respond to f quasi-statically, ``y_res = R f``
    with the residual flexibility ``R = K_s^-1 - Phi_N nu_N^-2 Phi_N^T``
    (mass-normalised modes; e.g. Craig & Kurdila, *Fundamentals of Structural
    Dynamics*, 2006, sec. 14.3, the mode-acceleration method), with f evaluated
    on the retained motion. R f enters the outputs only: periodic C(psi) and a
    feed-through D(psi) of the gust (harmonics up to 2/rev, as A and B).
    """
    freq, shapes = model.normal_modes()
    nu = np.asarray(freq, dtype=float)[:n] / float(model.rotor_speed)
    shapes = shapes[:, :n]
    mass = np.asarray(model.element_mass, dtype=float)
    m = mass.size
    k_s = np.asarray(model.stiffness, dtype=float) / float(model.rotor_speed) ** 2
    residual = np.linalg.inv(k_s) - (shapes / nu**2) @ shapes.T
    K = system.harmonics
    # f = M (A[m:] + M^-1 K_s [I 0]) x + M B[m:] u, per harmonic
    force_state = mass[None, :, None] * system.a[:, m:, :]
    force_state[K, :, :m] += k_s
    force_input = mass[None, :, None] * system.b[:, m:, :]
    c_y = system.c[K, :, :m].real  # constant outputs that read the deflections only
    c = c_y @ residual @ force_state @ t
    c[K] += c_y @ t[:m]
    d = c_y @ residual @ force_input
    return c, d


@one_blas_thread()  # small dense algebra (modal corrections, 2m-state blocks): see threads.py
def forward_flight_rms(
    model: Any,
    gust_spectrum: Any,
    advance_ratio: float,
    *,
    azimuth_steps: int = 64,
    modes: int | None = None,
    covariance_method: CovarianceMethod = "auto",
    reverse_flow: bool = True,
    theory: FlappingTheory = "strip",
    input: ForwardFlightInput = "gust",
    tolerance: float = HARMONIC_TOLERANCE,
    max_harmonics: int = MAX_HARMONICS,
) -> xr.Dataset:
    """Exact RMS deflections and joint moments of the blade in forward flight.

    The periodic system of :func:`forward_flight_system` (gust input), in series
    with the gust shaping filter in azimuth time, solved by the periodic Lyapunov
    equation (:func:`rotorrandom.periodic.covariance`): the cyclostationary covariance over
    the revolution and its time average. The system is written in scaled
    hover-modal coordinates (all modes, or the first ``modes``). By default
    (``covariance_method="auto"``) the equation is solved in closed form from the
    Floquet factorisation (:mod:`rotorrandom.periodic.floquet_factor`), which for this
    stiff system comes from the slow-fast decoupling of
    :mod:`rotorrandom.periodic.decoupling` (its cost set by the periodic coefficients
    and the coupled low modes, not by the highest elastic mode), falling back on the
    harmonic-domain solution (:mod:`rotorrandom.periodic.spectral_lyapunov`, tolerances
    1e-13 on the harmonic truncation and the solve) where the factorisation is
    refused; the two agree to about 1e-12 (tests). The route taken is the
    result's ``covariance_method``.
    At mu = 0 this is the hover result of
    :func:`rotorrandom.bending_rms` with a spanwise fully correlated gust
    (eq. 4.2.8, eq. 4.4.20 for the moments).

    Parameters
    ----------
    model : ElementModel
        With a chord and ``rotor_speed > 0`` [rad/s]; no zero natural frequency.
    gust_spectrum : Spectrum or ShapingFilter
        Rational two-sided PSD of the vertical gust [(m/s)^2 per rad/s], uniform
        over the span. A ``"rad/s"`` spectrum is converted by
        ``to_azimuth(model.rotor_speed)``; a ``"per rev"`` one is used as given.
    advance_ratio : float
        mu in [0, 10] (warning above 0.5, see :func:`forward_flight_system`).
    azimuth_steps : int
        Uniform azimuth steps per revolution of the covariance (its reporting grid
        and, with ``covariance_method="magnus"``, of the time average,
        trapezoidal, spectrally accurate).
    modes : int, optional
        Keep the first N hover normal modes (see :func:`forward_flight_system`);
        default all (exact to the model). The discarded modes enter twice: their
        quasi-static response in the outputs (mode acceleration), and the variance
        of their resonant response (dynamic minus quasi-static, with their hover
        coefficients and the periodic gust input; modal truncation augmentation,
        :func:`_resonant_correction`), which dominates the error at the outermost
        joints under a gust spectrum falling as 1/omega^2. Measured for the
        packaged articulated blade at mu = 0.3 against the exact route, without
        reverse flow (``reverse_flow=False``): 6 modes give
        the RMS deflections to 1.2e-5 and the RMS moments within 0.02 % (10
        elements), 0.033 % (20), 0.039 % (40), 0.041 % (80) at every joint
        (without the resonant part 0.46 %, 2.2 %, 4.1 %, 5.6 % at the outermost
        joint); the RMS moment over the azimuth within 1.1 % (20 elements), 2.0 %
        (40), 2.6 % (80), its periodic coupling being neglected. With reverse flow
        (default): deflections 1.7e-5, moments 0.015 % (10 elements), 0.025 % (20),
        over the azimuth 0.43 % (10), 2.0 % (20).
    covariance_method : {"auto", "floquet", "spectral", "magnus"}
        The route of :func:`rotorrandom.periodic.covariance`: ``"auto"`` (default,
        the Floquet factorisation, else the harmonic domain), ``"floquet"``,
        ``"spectral"`` (harmonic domain) or ``"magnus"`` (time stepping, the reference
        for small models; its step is set by the highest mode, so its cost grows
        about as m^4.7 and it warns near 40 elements).
    reverse_flow, theory : optional
        As :func:`forward_flight_system` (default strip theory with reverse flow;
        ``reverse_flow=False`` gives the numbers of the model without it).
    input : {"gust", "pitch"}
        What ``gust_spectrum`` is the spectrum of: the gust velocity [m/s]
        (default) or the uniform angle of attack [rad] (e.g.
        :func:`rotorrandom.angle_of_attack_spectrum`).
    tolerance, max_harmonics : optional
        Truncation of the reverse-flow coefficients (:func:`forward_flight_system`).

    Returns
    -------
    xarray.Dataset
        ``rms_deflection(station)`` [m] and ``rms_moment(joint)`` [N m]: square
        roots of the time-averaged variances; ``rms_deflection_by_azimuth(azimuth,
        station)`` and ``rms_moment_by_azimuth(azimuth, joint)`` over the
        revolution (azimuth [rad]). Coordinates ``station`` (element midpoints),
        ``joint`` (``model.joint_positions``). Attrs: ``advance_ratio``,
        ``rotor_speed``, ``method``, ``covariance_method``, ``modes``,
        ``reverse_flow`` (0/1), ``theory``, ``input``, ``coefficient_harmonics``,
        ``harmonic_tolerance``.

    Raises
    ------
    InputError
        Bad ``advance_ratio``, ``gust_spectrum``, ``azimuth_steps``, ``modes`` or
        ``covariance_method``.
    UnstableSystemError
        If the blade in forward flight is unstable (Floquet multiplier >= 1).
    """
    system = forward_flight_system(
        model, advance_ratio, input=input, reverse_flow=reverse_flow, theory=theory,
        tolerance=tolerance, max_harmonics=max_harmonics,
    )
    steps = check_integer("azimuth_steps", azimuth_steps, minimum=1)
    check_option("covariance_method", covariance_method, CovarianceMethod)
    if modes is not None:
        MODES.check(modes)
    unit = getattr(gust_spectrum, "frequency_unit", None)
    if unit == "rad/s":
        gust = gust_spectrum.to_azimuth(float(model.rotor_speed))
    elif unit == "per rev":
        gust = gust_spectrum
    else:
        raise InputError(
            f"gust_spectrum = {gust_spectrum!r}: must be a rational Spectrum or ShapingFilter "
            "with frequency_unit 'rad/s' or 'per rev'"
        )
    if hasattr(gust, "shaping_filter"):
        gust = gust.shaping_filter()  # raises InputError when not rational
    if not all(hasattr(gust, k) for k in ("a", "b", "c", "d")):
        raise InputError(f"gust_spectrum = {gust_spectrum!r}: has no shaping filter")
    reduced = _balanced(system, model, modes)
    cov = covariance(reduced.series([gust]), steps=steps, method=covariance_method)
    m = system.n_states // 2
    mean_variance = cov.mean_output_variance.values
    variance = cov.output_variance.values
    azimuth = np.asarray(cov.azimuth.values, dtype=float)
    kept = reduced.n_states // 2
    if kept < m:
        extra_mean, extra = _resonant_correction(system, model, kept, gust, azimuth)
        mean_variance, variance = mean_variance + extra_mean, variance + extra
    mean = np.sqrt(np.clip(mean_variance, 0.0, None))
    by_azimuth = np.sqrt(np.clip(variance, 0.0, None))
    station = np.asarray(model.positions, dtype=float)
    joint = np.asarray(model.joint_positions, dtype=float)
    ds = xr.Dataset(
        {
            "rms_deflection": ("station", mean[:m], {"units": "m"}),
            "rms_moment": ("joint", mean[m:], {"units": "N m"}),
            "rms_deflection_by_azimuth": (
                ("azimuth", "station"), by_azimuth[:, :m], {"units": "m"}
            ),
            "rms_moment_by_azimuth": (("azimuth", "joint"), by_azimuth[:, m:], {"units": "N m"}),
        },
        coords={
            "station": ("station", station, {"units": "m", "long_name": "element midpoint "
                                             "radius"}),
            "joint": ("joint", joint, {"units": "m", "long_name": "joint radius"}),
            "azimuth": ("azimuth", azimuth, {"units": "rad"}),
        },
    )
    ds.attrs.update(
        advance_ratio=float(advance_ratio),
        rotor_speed=float(model.rotor_speed),
        azimuth_steps=steps,
        method=_ROUTE,
        covariance_method=cov.attrs["covariance_method"],
        modes=reduced.n_states // 2,
        reverse_flow=int(bool(reverse_flow)),
        theory=theory,
        input=input,
        coefficient_harmonics=system.harmonics,
        harmonic_tolerance=float(tolerance),
        source="periodic.covariance of forward_flight_system in series with the gust filter",
    )
    return ds
