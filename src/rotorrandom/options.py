"""One vocabulary of string options, and the one check of them.

Every choice set the package offers (a method, a correlation model, a root
condition, a unit system ...) is one :data:`typing.Literal` here. Library
functions check an argument with :func:`check_option`, case schemas use the
``Literal`` as the field type, and the command line builds its
``click.Choice`` from :func:`choices` of the same ``Literal``, so a set of
words is written once and every refusal reads the same (style guide item 8,
after ``xarray/core/types.py``). Result attributes use the same words.

>>> check_option("method", "harmonic", FlappingMethod)
'harmonic'
>>> check_option("method", "harmonik", FlappingMethod)
Traceback (most recent call last):
...
rotorrandom.errors.InputError: method = 'harmonik': allowed values are 'constant', \
'report', 'harmonic', 'simulation' (did you mean 'harmonic'?)
"""

from __future__ import annotations

import difflib
from typing import Any, Literal, get_args

from rotorrandom.errors import InputError

__all__ = [
    "BendingMethod",
    "CaseKindName",
    "Correlation",
    "CovarianceMethod",
    "DiscretizationMethod",
    "Estimator",
    "Factorization",
    "FlappingMethod",
    "FlappingSweepMethod",
    "ForwardFlightInput",
    "FrequencyUnit",
    "GustComponent",
    "GustSpectrum",
    "IdentificationMethod",
    "MeanSquareRoute",
    "Noise",
    "PsdRoute",
    "RecordFormat",
    "Repair",
    "RootCondition",
    "Sides",
    "SolutionRoute",
    "TailRule",
    "TeeterMethod",
    "TensionMoment",
    "Units",
    "check_option",
    "choices",
]

# ----------------------------------------------------------------------------- methods
FlappingMethod = Literal["constant", "report", "harmonic", "simulation"]
"""Flapping PSD methods: eq. 3.2.3, eq. 3.3.13 / B-3, harmonic transfer, Monte Carlo."""
FlappingSweepMethod = Literal["harmonic", "constant", "report", "simulation", "variance"]
"""Sweep-point methods of the flapping model (``variance``: exact periodic Lyapunov)."""
BendingMethod = Literal["admittance", "real-modes", "real-modes-uncoupled", "complex-modes"]
"""Flap-bending response methods (Sections 4.2-4.4)."""
TeeterMethod = Literal["harmonic", "constant", "averaged"]
"""Teeter-rotor models: exact periodic, periodic left side dropped, all averaged."""
IdentificationMethod = Literal["harmonic", "constant", "report", "averaged"]
"""Models of the airload inference (Section 5.1)."""
CovarianceMethod = Literal["magnus", "spectral", "floquet", "auto"]
DiscretizationMethod = Literal["magnus", "floquet", "auto"]
"""Periodic Lyapunov routes: Magnus propagation in time, the harmonic-domain solve, the
Floquet factorisation (diagonal Lyapunov equation in Floquet coordinates), or "auto"
(Floquet where the factorisation applies, else the harmonic-domain solve)."""
PsdRoute = Literal["auto", "floquet", "hill"]
"""Routes of the exact time-averaged PSD: the Floquet factorisation, or the Hill matrix's
eigen-decomposition; "auto" takes the first where it applies."""
MeanSquareRoute = Literal["periodic-lyapunov", "quadrature"]
"""Routes of bending_response's mean squares: exact covariance or spectral quadrature."""
SolutionRoute = Literal["periodic-lyapunov", "harmonic-transfer", "quadrature", "monte-carlo"]
"""How a mean square was obtained: the words of the results' ``method`` / ``route`` attributes."""

# ----------------------------------------------------------------------------- models
Sides = Literal["two", "one"]
"""Sides of a tabulated spectrum: two-sided, or one-sided (folded onto omega >= 0)."""
Correlation = Literal["full", "exponential", "von-karman"]
"""Spanwise correlation of the gust between blade elements."""
GustSpectrum = Literal["first-order", "dryden", "von-karman"]
"""Gust spectrum models (eq. 2.1.14; MIL-HDBK-1797)."""
GustComponent = Literal["vertical", "longitudinal"]
"""Gust velocity component of the Dryden and von Karman forms."""
RootCondition = Literal["cantilever", "hinged"]
"""Root condition: clamped (hingeless) blade or flap hinge."""
TensionMoment = Literal["lumped", "report"]
"""Tension moment of eq. 4.1.6: centrifugal force at the mass point, or T_n as printed."""
ForwardFlightInput = Literal["gust", "pitch"]
"""Input of the blade in forward flight: gust velocity or uniform blade angle of attack."""
Noise = Literal["white"]
"""Input noise of the periodic Lyapunov equation."""
Factorization = Literal["cholesky", "eigen"]
"""Factorisation of cross-spectral matrices for correlated records."""

# ----------------------------------------------------------------------------- units
Units = Literal["SI", "nondimensional"]
"""Unit system of a blade's numbers."""
FrequencyUnit = Literal["per rev", "rad/s"]
"""Angular frequency unit of a spectrum: azimuth (per rev) or physical (rad/s)."""
TailRule = Literal["zero", "power"]
"""Tail of a tabulated spectrum beyond its last point."""

# ----------------------------------------------------------------------------- files
CaseKindName = Literal["sweep", "blade", "rig"]
"""Kinds of case file (:mod:`rotorrandom.cases.kinds`)."""
Estimator = Literal["unbiased", "biased"]
"""Correlation-function estimators (eq. 2.1.13)."""
# ----------------------------------------------------------------------------- records
Repair = Literal["none", "interpolate-gaps"]
"""What to do with gaps and NaN runs in a record."""
RecordFormat = Literal["netcdf", "csv", "uff"]
"""Record file formats."""


def choices(literal: Any) -> tuple[str, ...]:
    """The words of a ``Literal`` vocabulary, in order (for ``click.Choice`` and docs).

    Parameters
    ----------
    literal : typing.Literal
        One of this module's vocabularies.

    Returns
    -------
    tuple of str
    """
    return tuple(get_args(literal))


def check_option(name: str, value: Any, literal: Any) -> Any:
    """Return ``value`` if it is one of the words of ``literal``, else raise InputError.

    Parameters
    ----------
    name : str
        The argument's name, put first in the message.
    value : object
        What was given.
    literal : typing.Literal
        The vocabulary.

    Returns
    -------
    object
        ``value`` unchanged.

    Raises
    ------
    InputError
        ``"<name> = <value>: allowed values are ... (did you mean ...?)"``.
    """
    allowed = get_args(literal)
    try:
        known = value in allowed
    except TypeError:  # unhashable or incomparable value
        known = False
    if known and not isinstance(value, bool):
        return value
    words = [str(a) for a in allowed]
    near = difflib.get_close_matches(str(value), words, n=1) if isinstance(value, str) else []
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    raise InputError(
        f"{name} = {value!r}: allowed values are {', '.join(map(repr, allowed))}{hint}"
    )

# fatigue (issue 14): spectral methods by FLife's class names, in snake case
FatigueMethod = Literal[
    "narrowband", "dirlik", "tovo_benasciutti", "zhao_baker", "wirsching_light",
    "alpha075", "ortiz_chen", "park", "jun_park", "single_moment",
    "jiao_moan", "sakai_okamura", "fu_cebon", "modified_fu_cebon", "low", "low_2014",
    "gao_moan", "lotsberg", "huang_moan", "bands_method",
]
#: mean-stress correction of the amplitude (fatigue/mean_stress.py)
MeanStressRule = Literal["none", "goodman", "gerber"]
#: The one default mean-stress rule, of the API (spectral_damage, rainflow_damage,
#: amplitude_factor) and of the [fatigue] table alike (issue 26: they disagreed, and
#: spectral_damage(..., mean=3e8) ignored the mean). Goodman: the usual design choice for
#: aluminium and steel in tension (Dowling 2013, Section 9.7).
DEFAULT_MEAN_STRESS_RULE: MeanStressRule = "goodman"
#: S-N curve stress measure: FLife's convention is the amplitude (half the range)
StressMeasure = Literal["amplitude", "range"]
__all__ += ["DEFAULT_MEAN_STRESS_RULE", "FatigueMethod", "MeanStressRule", "StressMeasure"]
# issue 12: the flapping equation's theory and input kind (FlappingEquation.from_rotor)
FlappingTheory = Literal["report", "strip"]
"""Flapping equation: eq. 3.1.1 of the report, or blade-element strip theory."""
FlappingInput = Literal["pitch", "gust"]
"""Input of the flapping equation: uniform angle of attack [rad] or gust ratio w/(Omega R)."""
__all__ += ["FlappingInput", "FlappingTheory"]
#: Isotropic turbulence model of a space-time field (rotorrandom.turbulence).
TurbulenceKind = Literal["von-karman", "dryden"]
#: How blade elements sample the gust field (cases/gust.py, loads.GustLoads).
Sampling = Literal["fixed-point", "rotational"]

#: Velocity component of a turbulence field in hub axes (turbulence/cyclostationary.py,
#: turbulence/box.py): x forward, y starboard, z up the shaft (drives flapping).
VelocityComponent = Literal["x", "y", "z"]
__all__ += ["Sampling", "TurbulenceKind", "VelocityComponent"]
# issue 27.3: how RotationalSampling refines its lag grid (turbulence/rotational.py)
LagRefinement = Literal["per-pair", "global"]
"""Per pair with the near-cusp of close pairs in closed form, or all pairs together
(the route of wave 2, kept as the reference)."""
__all__ += ["LagRefinement"]
# issue 16: the convention of written spectra (spectra/conventions.py, --psd-convention)
PsdConvention = Literal["two-sided-rad", "one-sided-hz"]
"""Written spectra: two-sided per rad/s (the package's own), or one-sided per Hz."""
__all__ += ["PsdConvention"]
# issue 16: the model whose time series ``rotorrandom simulate`` writes (studies/time_series.py)
TimeSeriesModel = Literal["bending", "flapping"]

#: Channel names of the time series' text files: the package's physical names, or
#: OpenFAST ElastoDyn's (``RootMyb1``, ``Spn1MLyb1``) where it has them.
ChannelNames = Literal["physical", "openfast"]
"""The elastic blade (rigid elements), or the rigid flapping blade of eq. 3.1.1."""
__all__ += ["TimeSeriesModel"]
# issue 25: channel names of the time series' text files
ChannelNames = Literal["physical", "openfast"]
"""The package's physical names, or OpenFAST ElastoDyn's (RootMyb1, Spn1MLyb1) where it has
them."""
__all__ += ["ChannelNames"]
# issue 23: the whole rotor (rotor/hub.py)
HubCoordinates = Literal["multiblade", "blade"]
"""States of the N-blade system: multi-blade (Coleman) coordinates, or each blade's own."""
HubRoute = Literal["blade-pairs", "multiblade"]
"""Hub PSD from one blade's side-band rows summed over blade pairs, or from the
multi-blade system by harmonic_psd."""
BladeGustCorrelation = Literal["uniform", "independent"]
"""The gust of the N blades: one gust for all (fully correlated), or one independent each."""
__all__ += ["BladeGustCorrelation", "HubCoordinates", "HubRoute"]
