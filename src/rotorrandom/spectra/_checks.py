"""Argument checks and conventions shared by the spectra modules."""

from __future__ import annotations

import numpy as np

from rotorrandom.errors import InputError

#: relative tolerance asked of scipy.integrate.quad for moments without a closed form
QUAD_RTOL = 1e-10


# --------------------------------------------------------------------------- checks
def _omega_array(omega: object, name: str = "omega") -> np.ndarray:
    w = np.asarray(omega, dtype=float)
    if not np.all(np.isfinite(w)):
        raise InputError(f"{name} must be finite; got non-finite values")
    return w


def _frequency_label(unit: str) -> str:
    """Unit of cyclic frequency matching an angular ``frequency_unit``."""
    return "Hz" if unit == "rad/s" else "cycles/rev"
