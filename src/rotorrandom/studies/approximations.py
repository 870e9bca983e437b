"""The approximations study: what ``rotorrandom approximations`` computes (Section 6.3).

Reads a blade case and runs
:func:`rotorrandom.response.approximations.approximation_study` over the
Lock numbers of ``[approximations] air_density_factors`` (times the case's air
density), with ``[approximations] elements`` and ``max_modes``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorrandom.blade.definition import ELEMENTS
from rotorrandom.blade.modes import MODES
from rotorrandom.response.approximations import approximation_study
from rotorrandom.studies.bending import BladeCaseLike, read_blade_case

__all__ = ["approximations_study"]


def approximations_study(
    case: BladeCaseLike, elements: int | None = None, max_modes: int | None = None
) -> xr.Dataset:
    """Errors of the Section 6.3 approximations over the Lock numbers of a blade case.

    Parameters
    ----------
    case : BladeCaseLike
        As for :func:`~rotorrandom.studies.bending.bending_study`.
    elements, max_modes : int, optional
        Rigid elements and the largest mode truncation ``N = 1 .. max_modes`` (at most
        ``elements - 1``); default: ``[approximations] elements``, ``max_modes``.

    Returns
    -------
    xarray.Dataset
        As :func:`~rotorrandom.response.approximations.approximation_study`, with the
        attributes ``blade``, ``elements``, ``max_modes``, ``gust_spectrum``,
        ``correlation``.
    """
    schema = read_blade_case(case)
    blade = schema.build().blade
    settings = schema.approximations
    count = settings.elements if elements is None else ELEMENTS.check(elements)
    wanted = settings.max_modes if max_modes is None else MODES.check(max_modes, "max_modes")
    n_modes = min(wanted, count - 1)
    rho = blade.air_density * np.asarray(settings.air_density_factors, dtype=float)
    study = approximation_study(blade, schema.loads, rho, count, n_modes)
    study.attrs.update(
        blade=blade.name,
        elements=int(count),
        max_modes=int(n_modes),
        gust_spectrum=schema.gust.spectrum,
        correlation=schema.gust.correlation,
    )
    return study
