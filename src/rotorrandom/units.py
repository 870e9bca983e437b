"""Unit strings of results, built in one place, in UDUNITS-2 syntax (CF ``units``).

Every ``units`` attribute the package writes is a string that UDUNITS-2 (and so
``cf_units``) parses: ``"rad"``, ``"m"``, ``"N m"``, ``"Pa"``, ``"m/s"``,
``"s-1"``, ``"rad2/(rad s-1)"``, ``"1"``. The human form the report uses ("per
rev", "rad^2 per (rad/rev)") stays beside it, in ``frequency_unit`` and
``long_name``.

Frequency conventions
---------------------
The package has two time scales (DESIGN.md): seconds (``frequency_unit =
"rad/s"``) and azimuth, the rotor's angle of turn in radians, with Omega = 1
(``frequency_unit = "per rev"``).

- Time: ``"s"``, or ``"rad"`` (radians of azimuth).
- Angular frequency: ``"rad s-1"``, or ``"1"`` in azimuth time. An angular
  frequency in azimuth time is radians of phase per radian of azimuth,
  ``rad rad-1``, which is dimensionless: the number of cycles per revolution, in
  multiples of the rotor speed ("per rev"). We write ``"1"`` and say "per rev"
  in ``frequency_unit`` and ``long_name``; nothing in the unit string can say it.
- Cyclic frequency: ``"Hz"``, or ``"1"`` (cycles per rev).
- A spectral density is the quantity's unit squared per unit of its frequency
  coordinate: ``"m2/(rad s-1)"`` (m^2 per (rad/s)), ``"(m/s)2/Hz"``, and in
  azimuth time just the square, ``"rad2"`` (rad^2 per (rad/rev)). Integrating
  the values over the coordinate gives the variance in the quantity's unit
  squared in both time scales.
- A rate (crossings per unit time): ``"s-1"``, or ``"rad-1"`` (per radian of
  azimuth; times 2 pi per rev).

UDUNITS-2 counts the radian as dimensionless, so it cannot tell rad/s from Hz;
the ``frequency_unit`` attribute and the coordinate's ``long_name`` do.

Example
-------
>>> spectrum("rad", "per rev"), spectrum("N m", "rad/s"), spectrum("m/s", "Hz")
('rad2', '(N m)2/(rad s-1)', '(m/s)2/Hz')
>>> spectrum_label("rad", "per rev")
'rad^2 per (rad/rev)'
>>> frequency("per rev"), frequency("rad/s"), rate("per rev")
('1', 'rad s-1', 'rad-1')
"""

from __future__ import annotations

import re

__all__ = [
    "DIMENSIONLESS",
    "frequency",
    "frequency_attrs",
    "moment",
    "power",
    "radius_attrs",
    "rate",
    "spectrum",
    "spectrum_attrs",
    "spectrum_label",
    "time",
]

#: The unit of a dimensionless number (a ratio, a count, a strain, a coefficient).
DIMENSIONLESS = "1"

# frequency_unit -> (frequency unit string, time unit string, human long name)
_FREQUENCY: dict[str, tuple[str, str, str]] = {
    "rad/s": ("rad s-1", "s", "angular frequency [rad/s]"),
    "per rev": ("1", "rad", "angular frequency [per rev: rad per rad of azimuth]"),
    "Hz": ("Hz", "s", "frequency [Hz]"),
    "cycles/rev": ("1", "rad", "frequency [cycles per rev]"),
    # a nondimensional blade (Blade(units="nondimensional")): time in sqrt(m R^4 / EI)
    "sqrt(EI/(m R^4))": ("1", "1", "angular frequency [sqrt(EI/(m R^4))]"),
}
# frequency_unit -> human unit of frequency in a spectrum's label
_LABEL = {"rad/s": "rad/s", "per rev": "rad/rev", "Hz": "Hz", "cycles/rev": "cycles/rev",
          "sqrt(EI/(m R^4))": "sqrt(EI/(m R^4))"}

_SIMPLE = re.compile(r"^[A-Za-z_]+$")


def _entry(frequency_unit: str) -> tuple[str, str, str]:
    try:
        return _FREQUENCY[frequency_unit]
    except KeyError:
        raise ValueError(
            f"frequency_unit = {frequency_unit!r}: allowed is {', '.join(map(repr, _FREQUENCY))}"
        ) from None


def power(unit: str, exponent: int) -> str:
    """``unit`` raised to an integer power, in UDUNITS syntax.

    Parameters
    ----------
    unit : str
        A UDUNITS unit (``"rad"``, ``"N m"``, ``"m/s"``, ``"1"``).
    exponent : int
        The power.

    Returns
    -------
    str
        ``"rad2"``, ``"(N m)2"``, ``"1"``.
    """
    unit = str(unit).strip()
    if unit == DIMENSIONLESS or exponent == 0:
        return DIMENSIONLESS
    if exponent == 1:
        return unit
    base = unit if _SIMPLE.match(unit) else f"({unit})"
    return f"{base}{exponent}"


def _product(*units: str) -> str:
    kept = [u for u in units if u != DIMENSIONLESS]
    return " ".join(kept) if kept else DIMENSIONLESS


def frequency(frequency_unit: str) -> str:
    """The ``units`` of a frequency coordinate in ``frequency_unit``.

    Parameters
    ----------
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The package's frequency unit of the coordinate.

    Returns
    -------
    str
        ``"rad s-1"``, ``"1"`` (per rev), ``"Hz"``, ``"1"`` (cycles/rev).
    """
    return _entry(frequency_unit)[0]


def frequency_attrs(frequency_unit: str) -> dict[str, str]:
    """Attrs of a frequency coordinate: ``units``, ``long_name``, ``frequency_unit``.

    Parameters
    ----------
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The package's frequency unit, kept as an attribute.

    Returns
    -------
    dict of str to str
    """
    unit, _, long_name = _entry(frequency_unit)
    return {"units": unit, "long_name": long_name, "frequency_unit": frequency_unit}


def time(frequency_unit: str) -> str:
    """The unit of time that goes with ``frequency_unit``: ``"s"`` or ``"rad"`` (azimuth).

    Parameters
    ----------
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The package's frequency unit of the spectra.

    Returns
    -------
    str
    """
    return _entry(frequency_unit)[1]


def rate(frequency_unit: str) -> str:
    """The unit of a rate per unit time (crossings, peaks): ``"s-1"`` or ``"rad-1"``.

    Parameters
    ----------
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The package's frequency unit of the spectra the rates come from.

    Returns
    -------
    str
        ``"rad-1"`` in azimuth time is per radian of azimuth.
    """
    return power(time(frequency_unit), -1)


def spectrum(quantity_unit: str, frequency_unit: str) -> str:
    """The ``units`` of a spectral density of a quantity over a frequency coordinate.

    Parameters
    ----------
    quantity_unit : str
        The random quantity's UDUNITS unit (``"rad"``, ``"m/s"``, ``"N m"``, ``"1"``).
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The frequency coordinate's unit; the same for one- and two-sided spectra.

    Returns
    -------
    str
        ``"rad2"`` (per rev), ``"m2/(rad s-1)"``, ``"(m/s)2/Hz"``, ...
    """
    squared = power(quantity_unit, 2)
    per = frequency(frequency_unit)
    if per == DIMENSIONLESS:
        return squared
    per = per if _SIMPLE.match(per) else f"({per})"
    return f"{squared}/{per}"


def spectrum_label(quantity_unit: str, frequency_unit: str) -> str:
    """The human form of a spectrum's unit, as the report writes it.

    Parameters
    ----------
    quantity_unit : str
        The random quantity's unit.
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The frequency coordinate's unit.

    Returns
    -------
    str
        ``"rad^2 per (rad/rev)"``, ``"(m/s)^2 per (rad/s)"``.
    """
    _entry(frequency_unit)
    q = str(quantity_unit)
    squared = q if q == DIMENSIONLESS else f"{q}^2" if _SIMPLE.match(q) else f"({q})^2"
    return f"{squared} per ({_LABEL[frequency_unit]})"


def spectrum_attrs(
    quantity_unit: str, frequency_unit: str, sides: str = "two", long_name: str | None = None
) -> dict[str, str]:
    """Attrs of a spectral density: ``units``, ``sides``, ``frequency_unit``, ``long_name``.

    Parameters
    ----------
    quantity_unit : str
        The random quantity's UDUNITS unit.
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The frequency coordinate's unit.
    sides : {"two", "one"}
        Two-sided (over all frequencies) or one-sided.
    long_name : str, optional
        What the spectrum is (default ``"<sides>-sided spectral density"``); the
        human unit is appended in brackets.

    Returns
    -------
    dict of str to str
        ``units``, ``sides``, ``frequency_unit``, ``long_name`` and
        ``quantity_unit`` (the random quantity's own unit, which a change of
        convention keeps: :mod:`rotorrandom.spectra.conventions`).
    """
    name = long_name or f"{sides}-sided spectral density"
    return {
        "units": spectrum(quantity_unit, frequency_unit),
        "sides": sides,
        "frequency_unit": frequency_unit,
        "long_name": f"{name} [{spectrum_label(quantity_unit, frequency_unit)}]",
        "quantity_unit": str(quantity_unit),
    }


def radius_attrs(frequency_unit: str) -> dict[str, str]:
    """Attrs of a radius coordinate (``station``, ``joint``) of a blade.

    Parameters
    ----------
    frequency_unit : str
        The blade's frequency unit: ``"rad/s"`` for an SI blade (radius in m),
        otherwise a nondimensional blade (radius / R).

    Returns
    -------
    dict of str to str
    """
    if frequency_unit == "rad/s":
        return {"units": "m", "long_name": "radius"}
    return {"units": DIMENSIONLESS, "long_name": "radius / R"}


def moment(quantity_unit: str, frequency_unit: str, order: int) -> str:
    """The unit of the spectral moment ``m_k = integral |omega|^k S d omega``.

    Parameters
    ----------
    quantity_unit : str
        The random quantity's UDUNITS unit.
    frequency_unit : {"rad/s", "per rev", "Hz", "cycles/rev"}
        The spectrum's frequency unit.
    order : int
        ``k``; ``m_0`` is the variance.

    Returns
    -------
    str
        ``"(m/s)2 (rad s-1)2"`` for ``m_2`` of a gust velocity in rad/s.
    """
    return _product(power(quantity_unit, 2), power(frequency(frequency_unit), order))
