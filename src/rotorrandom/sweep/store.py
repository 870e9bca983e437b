"""The results store of a sweep: one NetCDF file per point, written atomically, and resume.

Layout of a store folder::

    STORE/.lock               held by the sweep running on the store (PID, host, start)
    STORE/sweep.json          the canonical sweep definition (a rerun must match it)
    STORE/points/<key>.nc     one file per finished point (key: grid.point_key)
    STORE/combined.nc         all points on the grid, assembled from the point files

One sweep at a time: :meth:`SweepStore.session` takes an exclusive ``flock`` on
``STORE/.lock`` (released by the kernel when the process ends, even by kill -9,
so a lock left by a dead process is free) and a second sweep on the same store is
refused at once with an :class:`~rotorrandom.errors.OutputError` naming the PID
and host of the one that holds it. A store the session created is removed again
if the sweep fails before its first point is stored (an unreachable scheduler, a
full disk), so a failed start leaves nothing behind.

Each point file is written with :func:`rotorrandom.results.save_dataset`
(temporary file + rename), so a killed process leaves either the whole file or
none; leftover temporary files (``.<name>.tmp``) are ignored and removed. A
point that failed is stored too, as a dataset with ``attrs["status"] = "error"``
and the message, so that a rerun does not repeat it (unless asked to).

Completeness is checked by reading every point file (:meth:`SweepStore.verify`):
a file that does not open (truncated, empty, not HDF5), or that lacks the
variables it was written with, or belongs to another point, is damaged: it is
removed, named in a message, and computed again. A write that fails (full disk,
read-only folder, no permission) is an :class:`~rotorrandom.errors.OutputError`
naming the file; the temporary file is removed, and the points stored before it
stay whole (the sweep resumes from them).
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import json
import os
import shutil
import socket
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import xarray as xr

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None

from rotorrandom.errors import CaseError, OutputError
from rotorrandom.options import PsdConvention
from rotorrandom.results import atomic_path, load_dataset, save_dataset
from rotorrandom.spectra.conventions import apply_psd_convention
from rotorrandom.sweep.grid import SweepDefinition, SweepPoint
from rotorrandom.sweep.models import get_model, headline

__all__ = ["DamagedPoint", "SweepStore", "error_dataset"]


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


@contextlib.contextmanager
def writing(path: str | os.PathLike[str], what: str = "--out") -> Iterator[None]:
    """Turn an ``OSError`` of a write (full disk, read-only, denied) into an OutputError.

    Parameters
    ----------
    path : path-like
        The file or folder being written (named in the message).
    what : str
        The option the path belongs to.
    """
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        code = errno.errorcode.get(exc.errno, "") if exc.errno else ""
        reason = f"{exc.strerror or exc} ({code})" if code else str(exc)
        raise OutputError(
            f"{what}: cannot write {str(path)!r}: {reason}; nothing partial was left"
        ) from exc


class DamagedPoint(tuple):
    """A point file that failed the completeness check: ``(path, reason)``."""

    __slots__ = ()

    def __new__(cls, path: Path, reason: str) -> DamagedPoint:
        return super().__new__(cls, (path, reason))

    @property
    def path(self) -> Path:
        """The point file (removed by :meth:`SweepStore.verify`)."""
        return self[0]

    @property
    def reason(self) -> str:
        """Why it is damaged."""
        return self[1]

    def __str__(self) -> str:
        return f"point file {str(self.path)!r} is damaged ({self.reason}): computing it again"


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
        self.lock_path = self.root / ".lock"

    @contextlib.contextmanager
    def session(self, sweep: SweepDefinition) -> Iterator[SweepStore]:
        """Hold the store's lock and prepare it for ``sweep``; undo a new store that failed.

        Inside the session no other sweep can use the store (it is refused with
        an OutputError naming this process and host). If the session created
        the folder and leaves by an exception before a point was stored, the
        folder is removed.

        Parameters
        ----------
        sweep : SweepDefinition
            The sweep the store holds (checked by :meth:`prepare`).

        Yields
        ------
        SweepStore
            This store, locked and prepared.
        """
        created = not self.root.exists()
        locked = False
        try:
            with self._lock():
                locked = True
                self.prepare(sweep)
                yield self
        except BaseException:
            if created and locked and not any(self.points_dir.glob("*.nc")):
                shutil.rmtree(self.root, ignore_errors=True)
            raise

    @contextlib.contextmanager
    def _lock(self) -> Iterator[None]:
        """An exclusive, non-blocking ``flock`` on ``.lock`` (PID, host and start time in it)."""
        with writing(self.root):
            self.root.mkdir(parents=True, exist_ok=True)
        if fcntl is None:  # not POSIX (Windows): no store lock
            yield
            return
        while True:
            with writing(self.lock_path):
                fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _read_holder(fd)
                os.close(fd)
                raise OutputError(
                    f"--out {str(self.root)!r}: the store is in use by another sweep "
                    f"({holder}); refused, not waiting: run again when it has finished, "
                    "or use another folder"
                ) from None
            except BaseException:
                os.close(fd)
                raise
            # the holder before us may have removed the file it locked: lock the new one
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.lock_path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        try:
            info = {
                "pid": os.getpid(),
                "host": socket.gethostname(),
                "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            }
            with writing(self.lock_path):
                os.ftruncate(fd, 0)
                os.write(fd, json.dumps(info).encode())
            yield
        finally:
            with contextlib.suppress(OSError):
                self.lock_path.unlink()  # still locked: a waiter re-checks the inode
            os.close(fd)

    def prepare(self, sweep: SweepDefinition) -> None:
        """Create the store for ``sweep``, or check that an existing one holds the same sweep."""
        with writing(self.points_dir):
            self.points_dir.mkdir(parents=True, exist_ok=True)
            for stale in self.points_dir.glob(".*.tmp"):
                stale.unlink(missing_ok=True)
        path = self.root / "sweep.json"
        text = sweep.canonical()
        if path.exists():
            if path.read_text(errors="replace") != text:
                raise CaseError(
                    f"--out {str(self.root)!r}: the store holds a different sweep "
                    f"(see {path}); use a new folder or the original sweep file"
                )
            return
        with writing(path), atomic_path(path) as tmp:
            tmp.write_text(text)

    def path(self, key: str) -> Path:
        """File of the point with ``key``."""
        return self.points_dir / f"{key}.nc"

    def finished(self) -> set[str]:
        """Keys of the points whose file exists (not checked: see :meth:`verify`)."""
        return {p.stem for p in self.points_dir.glob("*.nc")}

    def verify(self, sweep: SweepDefinition) -> tuple[dict[str, str], list[DamagedPoint]]:
        """Check every stored point file of ``sweep``; remove the damaged ones.

        A file is complete when it opens and loads, its ``key`` and ``parameters``
        attributes are those of the point, its ``status`` is ``"ok"`` or
        ``"error"``, and it holds every variable listed in its ``variables``
        attribute (written by :meth:`write`).

        Parameters
        ----------
        sweep : SweepDefinition
            The sweep whose points are checked.

        Returns
        -------
        complete : dict
            Key -> status (``"ok"`` or ``"error"``) of each complete point file.
        damaged : list of DamagedPoint
            The files that failed the check (already removed), with the reason.
        """
        complete: dict[str, str] = {}
        damaged = []
        present = self.finished()
        for point in sweep.points:
            if point.key not in present or point.key in complete:
                continue
            path = self.path(point.key)
            status, reason = _check_point_file(path, point)
            if reason is None:
                complete[point.key] = status
                continue
            with writing(path):
                path.unlink(missing_ok=True)
            damaged.append(DamagedPoint(path, reason))
        return complete, damaged

    def failed(self) -> set[str]:
        """Keys of the stored points that are error records."""
        return {key for key in self.finished() if self.load(key).attrs.get("status") == "error"}

    def write(self, point: SweepPoint, result: xr.Dataset) -> Path:
        """Store one point atomically, with its parameters, coordinates and variables in attrs."""
        ds = result.copy()
        ds.attrs = {
            "status": "ok",
            "psd_convention": "two-sided-rad",  # the package's own, whatever the run's
            **ds.attrs,
            "key": point.key,
            "parameters": json.dumps(point.parameters, sort_keys=True),
            "coordinates": json.dumps(point.coordinates, sort_keys=True),
            "variables": json.dumps(sorted(map(str, ds.data_vars))),
        }
        path = self.path(point.key)
        with writing(path):
            return save_dataset(ds, path)

    def load(self, key: str) -> xr.Dataset:
        """Read one stored point."""
        return load_dataset(self.path(key))

    def combine(
        self, sweep: SweepDefinition, psd_convention: PsdConvention = "two-sided-rad"
    ) -> xr.Dataset:
        """Assemble every point of ``sweep`` on its grid and write ``combined.nc`` atomically.

        The combined Dataset has one dimension per grid axis (in file order) plus
        each variable's own dimensions; points that failed or are missing are
        NaN, with ``status`` ("ok", "error", "missing") and ``error`` (message)
        over the grid; ``attrs["headline"]`` names the variable the figure and the
        table show (:func:`rotorrandom.sweep.models.headline`). Spectra are in
        ``psd_convention`` (:func:`rotorrandom.spectra.conventions.apply_psd_convention`;
        azimuth-time spectra per cycle/rev); the point files keep the package's own
        two-sided convention, whatever the run's, so that any run can resume them.

        Parameters
        ----------
        sweep : SweepDefinition
            The sweep whose points are combined.
        psd_convention : {"two-sided-rad", "one-sided-hz"}
            Convention of the spectra in ``combined.nc``.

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
            elif merged[a].dtype.kind in "iuf":  # a count or a plain number (a seed)
                merged[a].attrs["units"] = "1"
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
        shown = headline(sweep.model, merged, list(axes))
        if shown is not None:
            merged.attrs["headline"] = shown
        merged = apply_psd_convention(merged, psd_convention)
        with writing(self.combined_path):
            save_dataset(merged, self.combined_path)
        return merged


def _read_holder(fd: int) -> str:
    """``PID n on host h since t`` from a lock file's content (or what is known)."""
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode())
        return f"PID {info['pid']} on host {info['host']}, since {info['started']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that has not yet written its PID"


def _check_point_file(path: Path, point: SweepPoint) -> tuple[str, str | None]:
    """The point file's status, and why it is not complete (None if it is)."""
    try:
        ds = load_dataset(path)
    except Exception as exc:  # h5py/h5netcdf raise OSError, ValueError, KeyError...
        first = str(exc).splitlines()[0] if str(exc) else ""
        return "", f"it does not open: {type(exc).__name__}: {first}".rstrip(": ")
    attrs = ds.attrs
    if attrs.get("key") != point.key:
        return "", f"key attribute {attrs.get('key')!r} is not {point.key!r}"
    if attrs.get("parameters") != json.dumps(point.parameters, sort_keys=True):
        return "", "its parameters are not those of the point"
    if attrs.get("status") not in ("ok", "error"):
        return "", f"status attribute {attrs.get('status')!r} is neither 'ok' nor 'error'"
    try:
        expected = json.loads(attrs.get("variables", "[]"))
    except ValueError:
        return "", f"variables attribute {attrs.get('variables')!r} is not a JSON list"
    missing = sorted(set(expected) - set(map(str, ds.data_vars)))
    if missing:
        return "", f"variables {', '.join(missing)} are missing"
    return str(attrs["status"]), None
