"""rotorrandom: random loads and vibrations of lifting rotors in turbulence.

Implements Hohenemser & Gaonkar, *Concepts for a Theoretical and Experimental
Study of Lifting Rotor Random Loads and Vibrations*, NASA CR-114707 (1967), and
the exact periodic-system methods (harmonic transfer functions, periodic
Lyapunov, Floquet) the report did not have.

Public names are imported lazily (PEP 562), so ``import rotorrandom`` is cheap
and has no side effects.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    # Section 2: spectra and estimation
    "FirstOrder": "rotorrandom.spectra",
    "Dryden": "rotorrandom.spectra",
    "VonKarman": "rotorrandom.spectra",
    "Tabulated": "rotorrandom.spectra",
    "modulated": "rotorrandom.spectra",
    "crossing_rate": "rotorrandom.spectra",
    "psd": "rotorrandom.estimation",
    # Section 3: flapping
    "FlappingEquation": "rotorrandom.flapping",
    "flapping_psd": "rotorrandom.flapping",
    "flapping_variance": "rotorrandom.flapping",
    "angle_of_attack_spectrum": "rotorrandom.flapping",
    # the periodic core
    "PeriodicSystem": "rotorrandom.periodic",
    "floquet_multipliers": "rotorrandom.periodic",
    "is_stable": "rotorrandom.periodic",
    # Section 4: blade
    "Blade": "rotorrandom.blade",
    "GustLoads": "rotorrandom.loads",
    "bending_response": "rotorrandom.response",
    "bending_rms": "rotorrandom.response",
    # simulation
    "simulate": "rotorrandom.simulation",
    # Section 5: model tests
    "run_rig": "rotorrandom.experiment.virtual_rig",
    "read_records": "rotorrandom.experiment",
    "analyze_records": "rotorrandom.experiment",
    "infer_airload_spectrum": "rotorrandom.experiment",
    # plumbing
    "save_dataset": "rotorrandom.results",
    "load_dataset": "rotorrandom.results",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'rotorrandom' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
