"""The results store of a sweep: one NetCDF file per point, written atomically, and resume.

Layout of a store folder::

    STORE/sweep.json          the canonical sweep definition (a rerun must match it)
    STORE/points/<key>.nc     one file per finished point (key: grid.point_key)
    STORE/combined.nc         all points on the grid, assembled from the point files

Each point file is written with :func:`rotorrandom.results.save_dataset`
(temporary file + rename), so a killed process leaves either the whole file or
none; leftover temporary files (``.<name>.tmp``) are ignored and removed. A
point that failed is stored too, as a dataset with ``attrs["status"] = "error"``
and the message, so that a rerun does not repeat it (unless asked to).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from rotorrandom.errors import CaseError
from rotorrandom.results import atomic_path, load_dataset, save_dataset
from rotorrandom.sweep.grid import SweepDefinition, SweepPoint
from rotorrandom.sweep.models import get_model

__all__ = ["SweepStore", "error_dataset"]


def error_dataset(message: str) -> xr.Dataset:
    """The record of a point that failed: no variables, status and message in attrs.

    Parameters
    ----------
    message : str
        What went wrong (e.g. ``"ValueError: ..."``).

    Returns
    -------
    xarray.Dataset
        Empty, with attrs ``status="error"`` and ``error=message``.
    """
    return xr.Dataset(attrs={"status": "error", "error": message})


class SweepStore:
    """A store folder (see module docstring).

    Parameters
    ----------
    root : path-like
        The folder; created if missing.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)
        self.points_dir = self.root / "points"
        self.combined_path = self.root / "combined.nc"

    def prepare(self, sweep: SweepDefinition) -> None:
        """Create the store for ``sweep``, or check that an existing one holds the same sweep."""
        self.points_dir.mkdir(parents=True, exist_ok=True)
        for stale in self.points_dir.glob(".*.tmp"):
            stale.unlink(missing_ok=True)
        path = self.root / "sweep.json"
        text = sweep.canonical()
        if path.exists():
            if path.read_text() != text:
                raise CaseError(
                    f"--out {str(self.root)!r}: the store holds a different sweep "
                    f"(see {path}); use a new folder or the original sweep file"
                )
            return
        with atomic_path(path) as tmp:
            tmp.write_text(text)

    def path(self, key: str) -> Path:
        """File of the point with ``key``."""
        return self.points_dir / f"{key}.nc"

    def finished(self) -> set[str]:
        """Keys of the points whose file exists."""
        return {p.stem for p in self.points_dir.glob("*.nc")}

    def failed(self) -> set[str]:
        """Keys of the stored points that are error records."""
        return {key for key in self.finished() if self.load(key).attrs.get("status") == "error"}

    def write(self, point: SweepPoint, result: xr.Dataset) -> Path:
        """Store one point atomically, with its parameters and coordinates in attrs."""
        ds = result.copy()
        ds.attrs = {
            "status": "ok",
            **ds.attrs,
            "key": point.key,
            "parameters": json.dumps(point.parameters, sort_keys=True),
            "coordinates": json.dumps(point.coordinates, sort_keys=True),
        }
        return save_dataset(ds, self.path(point.key))

    def load(self, key: str) -> xr.Dataset:
        """Read one stored point."""
        return load_dataset(self.path(key))

    def combine(self, sweep: SweepDefinition) -> xr.Dataset:
        """Assemble every point of ``sweep`` on its grid and write ``combined.nc`` atomically.

        The combined Dataset has one dimension per grid axis (in file order) plus
        each variable's own dimensions; points that failed or are missing are
        NaN, with ``status`` ("ok", "error", "missing") and ``error`` (message)
        over the grid.

        Returns
        -------
        xarray.Dataset
        """
        axes = sweep.grid
        shape = tuple(len(v) for v in axes.values())
        status = np.full(shape, "missing", dtype=object)
        errors = np.full(shape, "", dtype=object)
        index = {a: {repr(v): i for i, v in enumerate(vals)} for a, vals in axes.items()}
        done = self.finished()
        cells = []
        for point in sweep.points:
            where = tuple(index[a][repr(point.coordinates[a])] for a in axes)
            if point.key not in done:
                continue
            ds = self.load(point.key)
            status[where] = ds.attrs.get("status", "ok")
            errors[where] = ds.attrs.get("error", "")
            if status[where] == "ok":
                data = ds.copy()
                data.attrs = {}
                cells.append(data.expand_dims({a: [point.coordinates[a]] for a in axes}))
        coords = {a: list(v) for a, v in axes.items()}
        if cells:
            merged = xr.merge(cells, join="outer", compat="no_conflicts", combine_attrs="drop")
            merged = merged.reindex({a: coords[a] for a in axes}).transpose(*axes, ...)
        else:  # nothing succeeded (yet): the grid with its status only
            merged = xr.Dataset(coords={a: coords[a] for a in axes})
        for name, var in merged.variables.items():  # merge dropped them (coordinates too)
            if name in axes:
                continue
            first = next((c[name].attrs for c in cells if name in c), {})
            var.attrs = dict(first)
        fields = get_model(sweep.model).parameters.model_fields
        for a in axes:  # a grid axis's unit: from its parameter's schema (Quantity.annotated)
            extra = getattr(fields.get(a), "json_schema_extra", None) or {}
            if "unit" in extra:
                merged[a].attrs["units"] = extra["unit"]
        merged["status"] = (tuple(axes), status.astype(str))
        merged["error"] = (tuple(axes), errors.astype(str))
        merged.attrs = {
            "model": sweep.model,
            "description": sweep.definition.sweep.description,
            "fixed": json.dumps(sweep.definition.fixed, sort_keys=True),
            "points": len(sweep.points),
            "points_ok": int((status == "ok").sum()),
            "points_failed": int((status == "error").sum()),
            "points_missing": int((status == "missing").sum()),
        }
        save_dataset(merged, self.combined_path)
        return merged
