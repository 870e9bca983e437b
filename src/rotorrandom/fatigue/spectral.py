"""Spectral fatigue of stationary Gaussian stress through FLife (Zorman, Slavič & Boltežar 2023).

One conversion, :func:`to_flife`, takes a stress PSD in the package's convention
(TWO-sided, per rad/s, or per rev in azimuth time with the rotor speed given; the
variance is the integral over ``(-inf, inf)``) to FLife's input (ONE-sided, per Hz
on ``f >= 0``; FLife's ``SpectralData._get_spectral_moment`` integrates
``(2 pi f)^i G(f)`` over ``f`` by the trapezoidal rule, so its moments are in
``rad/s`` powers and its rates in Hz). :func:`spectral_damage` then calls FLife's
estimators by name for each station and returns damage per hour, life in hours and
the damage-equivalent amplitude. The methods are FLife's; nothing of them is
re-implemented here. For an S-N curve with a knee or an endurance limit (which
FLife's closed forms do not take) the damage of the methods that expose a cycle
density (FLife ``get_PDF``) is ``rate * integral pdf(s) / N(s) ds`` with the same
rate FLife uses in its ``integrate_pdf`` branch; the other methods refuse such a
curve.

Scale. FLife is called with the stress in units of the station's RMS (the PSD
divided by its variance, ``C`` by ``sigma^k``; the damage of ``N S^k = C`` is
unchanged, exactly). FLife's methods that integrate a density by ``quad`` on
``[0, inf)`` (Jiao-Moan, Fu-Cebon, modified Fu-Cebon, Gao-Moan) are not scale-free:
measured on one PSD, their life at RMS 0.01 differed by 12 % from the value at RMS
0.1 to 1000 (which agree to 1e-14), and by 5e-7 to 6e-6 at an RMS of 3.2e5 (stress
in Pa).

Example
-------
>>> import numpy as np
>>> from rotorrandom.fatigue import SNCurve, spectral_damage
>>> w = np.linspace(0.0, 200.0, 4001)                 # rad/s
>>> S = 1e12 / (1.0 + ((w - 60.0) / 2.0) ** 2)          # Pa^2/(rad/s), two-sided
>>> out = spectral_damage(S, w, SNCurve.basquin(C=1e40, k=4.0), methods=["narrowband"])
>>> out["damage_rate"].attrs["units"]
'h-1'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.fatigue.mean_stress import amplitude_factor
from rotorrandom.fatigue.sn_curve import KNEE_CYCLES, SNCurve
from rotorrandom.options import (
    DEFAULT_MEAN_STRESS_RULE,
    FatigueMethod,
    FrequencyUnit,
    MeanStressRule,
    Sides,
    check_option,
    choices,
)
from rotorrandom.quantities import Quantity

__all__ = [
    "DEFAULT_METHODS",
    "EXPOSURE_HOURS",
    "FLIFE_CLASSES",
    "ROTOR_SPEED",
    "flife_spectral_data",
    "spectral_damage",
    "to_flife",
]

#: FLife class of each method name of :data:`rotorrandom.options.FatigueMethod`
FLIFE_CLASSES: dict[str, str] = {
    "narrowband": "Narrowband", "dirlik": "Dirlik", "tovo_benasciutti": "TovoBenasciutti",
    "zhao_baker": "ZhaoBaker", "wirsching_light": "WirschingLight", "alpha075": "Alpha075",
    "ortiz_chen": "OrtizChen", "park": "Park", "jun_park": "JunPark",
    "single_moment": "SingleMoment", "jiao_moan": "JiaoMoan", "sakai_okamura": "SakaiOkamura",
    "fu_cebon": "FuCebon", "modified_fu_cebon": "ModifiedFuCebon", "low": "Low",
    "low_2014": "Low2014", "gao_moan": "GaoMoan", "lotsberg": "Lotsberg",
    "huang_moan": "HuangMoan", "bands_method": "BandsMethod",
}
#: the rate (attribute of FLife's SpectralData) that multiplies FLife's cycle density in
#: its ``integrate_pdf`` branch, for the methods that have a ``get_PDF``
_PDF_RATE = {"narrowband": "nu", "tovo_benasciutti": "nu", "dirlik": "m_p",
             "zhao_baker": "m_p", "park": "m_p", "jun_park": "m_p"}
#: the five methods the issue names
DEFAULT_METHODS: tuple[str, ...] = (
    "narrowband", "dirlik", "tovo_benasciutti", "zhao_baker", "wirsching_light",
)

#: rotor speed Omega [rad/s], to put a per-rev spectrum in seconds
ROTOR_SPEED = Quantity("rotor_speed", "rad s-1", minimum=0.0, minimum_open=True,
                       description="rotor speed Omega")
#: exposure time [h]
EXPOSURE_HOURS = Quantity("exposure_hours", "h", minimum=0.0, minimum_open=True,
                          description="exposure time")


def _frequency_grid(frequency: Any) -> np.ndarray:
    w = np.asarray(frequency, dtype=float)
    if w.ndim != 1 or w.size < 2 or not np.all(np.isfinite(w)) or np.any(np.diff(w) <= 0):
        raise InputError(
            f"frequency = array of shape {w.shape}: allowed is a finite, strictly increasing "
            "1-D grid of at least 2 points"
        )
    if w[0] < 0:
        raise InputError(
            f"frequency starts at {w[0]!r}: allowed is a grid on omega >= 0 (the PSD is even; "
            "give the non-negative half of a two-sided spectrum)"
        )
    return w


def _unpack(psd: Any, frequency: Any, frequency_unit: str | None, sides: str | None
            ) -> tuple[np.ndarray, np.ndarray, str, str, tuple[str, ...], dict[str, Any]]:
    """Values with frequency last, the grid, unit, sides, other dims, their coords."""
    if isinstance(psd, xr.DataArray):
        fdim = "omega" if "omega" in psd.dims else psd.dims[-1]
        da = psd.transpose(..., fdim)
        if frequency is None:
            frequency = da[fdim].values
        frequency_unit = frequency_unit or da.attrs.get("frequency_unit")
        sides = sides or da.attrs.get("sides")
        dims = tuple(str(d) for d in da.dims[:-1])
        coords = {d: da[d].values for d in dims if d in da.coords}
        values = np.asarray(da.values, dtype=float)
    else:
        values = np.asarray(psd, dtype=float)
        dims = ("station",) if values.ndim == 2 else tuple(f"dim_{i}" for i in
                                                           range(values.ndim - 1))
        coords = {}
    if frequency is None:
        raise InputError("frequency = None: allowed is the grid of the PSD's last axis")
    frequency_unit = frequency_unit or "rad/s"
    sides = sides or "two"
    check_option("frequency_unit", frequency_unit, FrequencyUnit)
    check_option("sides", sides, Sides)
    w = _frequency_grid(frequency)
    if values.ndim < 1 or values.shape[-1] != w.size:
        raise InputError(
            f"psd has shape {values.shape}: allowed is frequency on the last axis, "
            f"{w.size} points like the frequency grid"
        )
    scale = np.max(np.abs(values)) if values.size else 0.0
    if not np.all(np.isfinite(values)) or np.any(values < -1e-12 * scale):
        raise InputError("psd: allowed are finite, non-negative spectral densities")
    return np.clip(values, 0.0, None), w, frequency_unit, sides, dims, coords


def to_flife(
    psd: Any,
    frequency: Any = None,
    *,
    frequency_unit: FrequencyUnit | None = None,
    rotor_speed: float | None = None,
    sides: Sides | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The package's stress PSD as FLife's input: ONE-sided, per Hz, on ``f >= 0``.

    With ``omega`` the grid in the PSD's unit and ``S`` its density:

    - ``"rad/s"``: ``f = omega / (2 pi)``, ``G(f) = c S(omega) * 2 pi``;
    - ``"per rev"``: ``f = omega Omega / (2 pi)`` (``omega`` in multiples of the
      rotor speed ``Omega`` [rad/s]), ``G(f) = c S(omega) * 2 pi / Omega``;

    with ``c = 2`` for a two-sided and 1 for a one-sided ``S``. The grid maps linearly,
    so FLife's trapezoidal ``m0 = int G df`` equals the package's
    ``c * int_0^inf S d omega`` by the same rule to round-off, and the stress unit
    (Pa) is kept: ``G`` is in Pa^2/Hz.

    Parameters
    ----------
    psd : array_like or xarray.DataArray
        Stress PSD [Pa^2 per frequency unit], frequency on the last axis (or on
        ``omega`` of a DataArray, whose ``frequency_unit`` and ``sides`` attrs are
        used when the arguments are not given).
    frequency : array_like, optional
        The grid ``omega >= 0``, strictly increasing (a DataArray's ``omega`` by default).
    frequency_unit : {"rad/s", "per rev"}, optional
        Default: the DataArray's attribute, else ``"rad/s"``.
    rotor_speed : float, optional
        ``Omega`` [rad/s], required for ``"per rev"``.
    sides : {"two", "one"}, optional
        Default: the DataArray's attribute, else ``"two"`` (the package's convention).

    Returns
    -------
    f : numpy.ndarray
        Frequencies [Hz].
    G : numpy.ndarray
        One-sided PSD [Pa^2/Hz], same shape as ``psd`` (frequency last).

    Raises
    ------
    InputError
        An unknown ``frequency_unit`` or ``sides``, a per-rev PSD without
        ``rotor_speed``, a bad grid or negative densities.
    """
    values, w, unit, sides, _, _ = _unpack(psd, frequency, frequency_unit, sides)
    return _convert(values, w, unit, sides, rotor_speed)


def _convert(values: np.ndarray, w: np.ndarray, unit: str, sides: str,
             rotor_speed: float | None) -> tuple[np.ndarray, np.ndarray]:
    if unit == "per rev":
        if rotor_speed is None:
            raise InputError(
                "rotor_speed = None: allowed is the rotor speed [rad/s] > 0, needed to put a "
                "'per rev' PSD in Hz"
            )
        omega = ROTOR_SPEED.check(rotor_speed)
    else:
        omega = 1.0  # rad/s: the grid is already physical angular frequency
    c = 2.0 if sides == "two" else 1.0
    f = w * omega / (2.0 * math.pi)
    return f, values * (c * 2.0 * math.pi / omega)


def flife_spectral_data(f: np.ndarray, G: np.ndarray) -> Any:
    """FLife's ``SpectralData`` of one one-sided PSD (the output of :func:`to_flife`).

    Parameters
    ----------
    f : numpy.ndarray
        Frequencies [Hz].
    G : numpy.ndarray
        One-sided PSD [Pa^2/Hz], 1-D.

    Returns
    -------
    FLife.SpectralData
    """
    import FLife

    return FLife.SpectralData(input={"PSD": np.asarray(G, dtype=float), "f": np.asarray(f)})


def _cycle_densities(estimator: Any, sd: Any, method: str) -> list[tuple[float, Any]]:
    """``[(rate, pdf)]`` whose sum ``rate * int pdf(s) / N(s) ds`` is the method's damage.

    FLife's own ``get_PDF`` times the rate of FLife's ``integrate_pdf`` branch, except for
    Tovo-Benasciutti: FLife's ``integrate_pdf`` uses ``nu0`` for both terms of its mixed
    density, which is not its closed form ``D = [b + (1 - b) alpha2^(k-1)] D_NB``
    (Benasciutti & Tovo, "Spectral methods for lifetime prediction under wide-band
    stationary random processes", Int. J. Fatigue 27, 2005, eq. 15; 0.8 % apart for a
    broad-band PSD). The closed form is ``b D_NB + (1 - b) D_RC`` with the range-counting
    term at the peak rate ``nu_p`` on a Rayleigh density of variance ``alpha2^2 m0``;
    that is what is integrated here, with FLife's weight ``b``.
    """
    if method != "tovo_benasciutti":
        return [(float(np.ravel(getattr(sd, _PDF_RATE[method]))[0]), estimator.get_PDF)]
    m0 = float(sd.moments[0])
    alpha2 = float(np.ravel(sd.alpha2)[0])
    weight = float(estimator._calculate_coefficient(method="method 2"))

    def rayleigh(variance: float) -> Any:
        return lambda s: s / variance * np.exp(-(s**2) / (2.0 * variance))

    return [(weight * float(np.ravel(sd.nu)[0]), rayleigh(m0)),
            ((1.0 - weight) * float(np.ravel(sd.m_p)[0]), rayleigh(alpha2**2 * m0))]


def _pdf_damage_rate(estimator: Any, sd: Any, method: str, curve: SNCurve) -> float:
    """``sum rate * int pdf(s) / N(s) ds`` (any S-N curve) over :func:`_cycle_densities`."""
    from scipy.integrate import quad  # here: its import (0.3 s) is waste for the
    # commands that import the fatigue case without integrating a density

    sigma = math.sqrt(float(sd.moments[0]))
    # in x = s / sigma, scaled by N(sigma), so that quad sees numbers of order one
    n_sigma = float(curve.knee * (curve.knee_stress / sigma) ** curve.k2
                    if curve.knee is not None and sigma < curve.knee_stress
                    else curve.C / sigma**curve.k)
    cuts = (curve.knee_stress, curve.endurance_limit)
    edges = sorted({0.0, *(x / sigma for x in cuts if x is not None)})
    total = 0.0
    for rate, pdf in _cycle_densities(estimator, sd, method):

        def integrand(x: float, pdf: Any = pdf) -> float:
            n = float(curve.cycles_to_failure(sigma * x))
            return float(pdf(sigma * x)) * sigma * n_sigma / n if np.isfinite(n) else 0.0

        for a, b in zip(edges, [*edges[1:], math.inf], strict=True):
            total += rate * quad(integrand, a, b, epsabs=1e-13, epsrel=1e-11, limit=200)[0]
    return total / n_sigma


def _scaled(curve: SNCurve, scale: float) -> SNCurve:
    """The curve in the stress unit ``scale`` [Pa]: ``N (S/scale)^k = C / scale^k``."""
    return SNCurve(C=curve.C / scale**curve.k, k=curve.k, knee=curve.knee, k2=curve.k2,
                   endurance_limit=(None if curve.endurance_limit is None
                                    else curve.endurance_limit / scale))


def _damage_rates(sd: Any, methods: Sequence[str], curve: SNCurve) -> list[float]:
    """Damage per second of one station by each method (FLife's estimators)."""
    import FLife

    out = []
    for m in methods:
        estimator = getattr(FLife, FLIFE_CLASSES[m])(sd)
        if curve.is_basquin:
            k = int(curve.k) if float(curve.k).is_integer() else curve.k  # FLife's Low: int
            try:
                out.append(1.0 / float(estimator.get_life(curve.C, k)))
            except Exception as exc:  # FLife raises bare Exception for its own limits
                raise InputError(f"methods = {m!r} with k = {curve.k!r}: FLife refuses it "
                                 f"({exc})") from None
        elif m in _PDF_RATE:
            out.append(_pdf_damage_rate(estimator, sd, m, curve))
        else:
            raise InputError(
                f"methods = {m!r} with a knee or an endurance limit: allowed with such an "
                f"S-N curve are {', '.join(map(repr, _PDF_RATE))} (FLife's {FLIFE_CLASSES[m]} "
                "has only the closed form for N S^k = C)"
            )
    return out


def _station_label(flat: int, shape: tuple, dims: Sequence[str], coords: dict) -> str:
    """``dim = value, ...`` of one station (its coordinate values where there are some)."""
    index = np.unravel_index(flat, shape) if shape else ()
    return ", ".join(f"{d} = {coords[d][i] if d in coords else i}"
                     for d, i in zip(dims, index, strict=True)) or "the station"


def spectral_damage(
    psd: Any,
    frequency: Any = None,
    sn_curve: SNCurve | None = None,
    methods: Sequence[FatigueMethod] = DEFAULT_METHODS,
    *,
    frequency_unit: FrequencyUnit | None = None,
    rotor_speed: float | None = None,
    sides: Sides | None = None,
    exposure_hours: float = 1.0,
    reference_cycles: float = 1.0e7,
    mean: Any = 0.0,
    ultimate_strength: float | None = None,
    mean_stress_rule: MeanStressRule = DEFAULT_MEAN_STRESS_RULE,
) -> xr.Dataset:
    """Damage per hour, life and damage-equivalent amplitude by FLife's spectral methods.

    For each station (every index of ``psd`` but the last), the PSD goes through
    :func:`to_flife`; a steady stress ``mean`` scales the amplitudes by the
    mean-stress rule's factor (:func:`~rotorrandom.fatigue.mean_stress.amplitude_factor`),
    i.e. the PSD by its square; FLife's estimator of each method gives the life in
    seconds of the Basquin curve (``1 / damage rate``). A station with zero variance
    has zero damage and infinite life.

    Parameters
    ----------
    psd : array_like or xarray.DataArray
        Stress PSD [Pa^2 per frequency unit] (see :func:`to_flife`), stations on the
        leading axes.
    frequency : array_like, optional
        Its grid (see :func:`to_flife`).
    sn_curve : SNCurve
        Amplitude S-N curve in Pa.
    methods : sequence of str
        Names of :data:`rotorrandom.options.FatigueMethod` (FLife's estimators);
        default the five of :data:`DEFAULT_METHODS`.
    frequency_unit, rotor_speed, sides
        See :func:`to_flife`.
    exposure_hours : float
        Exposure ``T`` [h] > 0 for ``damage`` and the damage-equivalent amplitude.
    reference_cycles : float
        ``N_ref``: the damage-equivalent amplitude ``S_eq = (D(T) C / N_ref)^(1/k)`` is
        the amplitude of which ``N_ref`` cycles do the damage of the exposure (first
        branch ``k`` of the curve).
        A negative or non-finite damage rate of a method at a station (not a damage:
        the method's empirical fit fails there) is NaN, named in the ``excluded`` attr.
    mean : array_like
        Steady stress [Pa], broadcast over the stations.
    ultimate_strength : float, optional
        ``S_u`` [Pa] for the mean-stress rule.
    mean_stress_rule : {"none", "goodman", "gerber"}
        See :mod:`rotorrandom.fatigue.mean_stress`; default
        :data:`~rotorrandom.options.DEFAULT_MEAN_STRESS_RULE` ("goodman", as ``[fatigue]``):
        a nonzero ``mean`` then needs ``ultimate_strength``.

    Returns
    -------
    xarray.Dataset
        Over ``(fatigue_method, *stations)`` (not ``method``, which ``Dataset.sel`` takes
        as its own keyword): ``damage_rate`` [h-1], ``life`` [h], ``damage``
        over the exposure [1], ``equivalent_amplitude`` [Pa]; over the stations: ``rms``
        [Pa] (of the fluctuating stress), ``zero_crossing_rate`` and ``peak_rate`` [Hz]
        (FLife's ``nu`` and ``m_p``), ``amplitude_factor`` [1]. Attrs state the S-N curve,
        ``stress_measure="amplitude"``, the exposure and ``reference_cycles``.
    """
    if not isinstance(sn_curve, SNCurve):
        raise InputError(f"sn_curve = {sn_curve!r}: allowed is an SNCurve")
    methods = list(methods)
    if not methods:
        raise InputError(f"methods = []: allowed are one or more of {choices(FatigueMethod)}")
    for m in methods:
        check_option("methods", m, FatigueMethod)
    hours = EXPOSURE_HOURS.check(exposure_hours)
    n_ref = KNEE_CYCLES.check(reference_cycles, "reference_cycles")
    values, w, unit, sides, dims, coords = _unpack(psd, frequency, frequency_unit, sides)
    f, G = _convert(values, w, unit, sides, rotor_speed)
    factor = amplitude_factor(mean, ultimate_strength, mean_stress_rule)
    try:
        factor = np.broadcast_to(factor, G.shape[:-1])
    except ValueError:
        raise InputError(
            f"mean: shape {np.shape(mean)}: allowed is one steady stress, or one per "
            f"spectrum (shape {G.shape[:-1]}, broadcastable)"
        ) from None
    shape = G.shape[:-1]
    flat = G.reshape(-1, f.size)
    fac = factor.reshape(-1)
    rates = np.zeros((len(methods), flat.shape[0]))
    rms = np.zeros(flat.shape[0])
    nu0 = np.full(flat.shape[0], np.nan)
    mp = np.full(flat.shape[0], np.nan)
    for j, g in enumerate(flat):
        if not np.any(g > 0):
            continue
        # FLife in units of the station's (corrected) RMS stress: its quadratures are not
        # scale-free (module docstring); the damage is, exactly, for N S^k = C
        scale = math.sqrt(float(np.trapezoid(g, f))) * fac[j]
        sd = flife_spectral_data(f, g * (fac[j] / scale) ** 2)
        rates[:, j] = _damage_rates(sd, methods, _scaled(sn_curve, scale))
        rms[j] = scale / fac[j]
        nu0[j] = float(np.ravel(sd.nu)[0])
        mp[j] = float(np.ravel(sd.m_p)[0])
    per_hour = rates.reshape((len(methods), *shape)) * 3600.0
    # a damage is a sum of positive terms: a negative or non-finite rate (Zhao-Baker's
    # empirical density at a narrow-band station) is the method failing there; excluded
    bad = ~np.isfinite(per_hour) | (per_hour < 0)
    excluded = [f"{methods[i]} at {_station_label(j, shape, dims, coords)}: damage per hour "
                f"{per_hour.reshape(len(methods), -1)[i, j]:.3g}"
                for i, j in zip(*np.nonzero(bad.reshape(len(methods), -1)), strict=True)]
    per_hour = np.where(bad, np.nan, per_hour)
    damage = per_hour * hours
    with np.errstate(divide="ignore"):
        life = 1.0 / per_hour
    all_dims = ("fatigue_method", *dims)
    station = {d: coords[d] for d in dims if d in coords}
    ds = xr.Dataset(
        {
            "damage_rate": (all_dims, per_hour, {"units": "h-1",
                                                 "long_name": "fatigue damage per hour"}),
            "life": (all_dims, life, {"units": "h", "long_name": "fatigue life"}),
            "damage": (all_dims, damage, {"units": "1",
                                          "long_name": "Miner damage over the exposure"}),
            "equivalent_amplitude": (all_dims, sn_curve.equivalent_amplitude(damage, n_ref), {
                "units": "Pa",
                "long_name": f"damage-equivalent stress amplitude at {n_ref:g} cycles"}),
            "rms": (dims, rms.reshape(shape), {"units": "Pa",
                                               "long_name": "RMS of the fluctuating stress"}),
            "zero_crossing_rate": (dims, nu0.reshape(shape), {
                "units": "Hz", "long_name": "zero up-crossing rate nu0 (Rice)"}),
            "peak_rate": (dims, mp.reshape(shape), {"units": "Hz",
                                                    "long_name": "rate of maxima (Rice)"}),
            "amplitude_factor": (dims, np.asarray(factor, dtype=float), {
                "units": "1", "long_name": f"mean-stress factor ({mean_stress_rule})"}),
        },
        coords={"fatigue_method": ("fatigue_method", methods), **station},
        attrs={
            "stress_measure": SNCurve.CONVENTION,
            "sn_C": sn_curve.C, "sn_k": sn_curve.k,
            "sn_knee": sn_curve.knee if sn_curve.knee is not None else "none",
            "sn_k2": sn_curve.k2 if sn_curve.k2 is not None else "none",
            "sn_endurance_limit": (sn_curve.endurance_limit
                                   if sn_curve.endurance_limit is not None else "none"),
            "exposure_hours": hours, "reference_cycles": n_ref,
            "mean_stress_rule": mean_stress_rule, "spectral_library": "FLife",
            "excluded": "; ".join(excluded) if excluded else "none",
        },
    )
    return ds
