"""Parameter sweeps and distributed ensembles on dask.distributed, with a resumable store.

- :mod:`rotorrandom.sweep.grid`: a sweep file and its points (schema: ``cases.sweep``).
- :mod:`rotorrandom.sweep.models`: the model registry (``"flapping"`` built in).
- :mod:`rotorrandom.sweep.store`: one atomic NetCDF file per point, resume, combine.
- :mod:`rotorrandom.sweep.runner`: the dask runner (``rotorrandom sweep``).
"""

from rotorrandom.sweep.grid import SweepDefinition, load_sweep, point_key
from rotorrandom.sweep.models import register_model
from rotorrandom.sweep.runner import SweepRun, run_sweep
from rotorrandom.sweep.store import SweepStore

__all__ = [
    "SweepDefinition",
    "SweepRun",
    "SweepStore",
    "load_sweep",
    "point_key",
    "register_model",
    "run_sweep",
]
