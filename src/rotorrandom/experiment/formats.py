"""Reading and writing records in the formats test engineers use.

* **NetCDF** (``.nc``): the record Dataset as it is, via
  :func:`rotorrandom.results.save_dataset` (h5netcdf, atomic write).
* **CSV** (``.csv``): comment lines ``# key = value`` carry the record attributes
  (``sample_rate`` [Hz] among them), then a header row ``time [s],<channel>
  [<units>],...`` and one row per sample. A CSV from a real acquisition system
  without the comment lines is accepted: the sample rate is then taken from the
  time column (and validated for uniform spacing).
* **Universal file format, dataset 58** (``.uff``, ``.unv``): one data set per
  channel, function type 1 ("time response"), even abscissa with increment
  ``1/sample_rate``, channel name in ID line 1, units in the ordinate units
  label (written and read with :mod:`pyuff`). Record attributes are kept in ID
  line 4 as ``key=value;`` pairs where they fit in its 80 characters.

Every reader returns a record validated by
:func:`rotorrandom.experiment.records.validate_record`.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pyuff
import xarray as xr

from rotorrandom.errors import InputError, RecordError
from rotorrandom.experiment.records import validate_record
from rotorrandom.options import RecordFormat, Repair, check_option, choices
from rotorrandom.results import atomic_path, load_dataset, save_dataset

__all__ = ["SUFFIX", "read_records", "write_records"]

#: The suffix a record of each format is written with.
SUFFIX: dict[str, str] = {"netcdf": ".nc", "csv": ".csv", "uff": ".uff"}
#: Suffixes a format is recognised by on reading.
_SUFFIXES = {".nc": "netcdf", ".nc4": "netcdf", ".csv": "csv", ".uff": "uff", ".unv": "uff"}


def _format_of(path: Path, fmt: str | None) -> str:
    if fmt is not None:
        return check_option("format", fmt, RecordFormat)
    found = _SUFFIXES.get(path.suffix.lower())
    if found is None:
        raise InputError(
            f"path = {str(path)!r}: allowed is a file name with suffix "
            f"{', '.join(_SUFFIXES)} (or give format=, one of "
            f"{', '.join(map(repr, choices(RecordFormat)))})"
        )
    return found


def _attr_text(value: object) -> str:
    return json.dumps(value.item() if isinstance(value, np.generic) else value)


def write_records(
    record: xr.Dataset,
    path: str | os.PathLike[str],
    format: RecordFormat | None = None,
    *,
    binary: bool = True,
) -> Path:
    """Write a record to NetCDF, CSV or UFF 58 (format from the suffix by default).

    Parameters
    ----------
    record : xarray.Dataset
        A record (see :mod:`rotorrandom.experiment.records`); validated first.
    path : path-like
        Destination; written atomically.
    format : {"netcdf", "csv", "uff"}, optional
        Overrides the suffix.
    binary : bool
        UFF only: binary (True, compact and fast) or ASCII 58 data sets.

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    fmt = _format_of(path, format)
    record = validate_record(record)
    if fmt == "netcdf":
        return save_dataset(record, path)
    if fmt == "csv":
        _write_csv(record, path)
    else:
        _write_uff(record, path, binary=binary)
    return path


def read_records(
    path: str | os.PathLike[str],
    format: RecordFormat | None = None,
    *,
    repair: Repair = "none",
    max_gap: int = 8,
) -> xr.Dataset:
    """Read a record from NetCDF, CSV or UFF 58 and validate it.

    Parameters
    ----------
    path : path-like
        The file.
    format : {"netcdf", "csv", "uff"}, optional
        Overrides the suffix.
    repair : {"none", "interpolate-gaps"}
        Passed to :func:`~rotorrandom.experiment.records.validate_record`.
    max_gap : int
        Longest run of bad samples the repair may fill.

    Returns
    -------
    xarray.Dataset
        The validated record.
    """
    path = Path(path)
    fmt = _format_of(path, format)
    if not path.is_file():
        raise RecordError(f"path = {str(path)!r}: no such file")
    if fmt == "netcdf":
        try:
            record = load_dataset(path)
        except (OSError, ValueError) as exc:
            raise RecordError(f"{path}: not a readable NetCDF file: {exc}") from exc
    elif fmt == "csv":
        record = _read_csv(path)
    else:
        record = _read_uff(path)
    return validate_record(record, repair=repair, max_gap=max_gap)


# --------------------------------------------------------------------------- CSV
def _write_csv(record: xr.Dataset, path: Path) -> None:
    names = list(record.data_vars)
    header = ["time [s]"] + [f"{n} [{record[n].attrs['units']}]" for n in names]
    buf = io.StringIO()
    buf.write("# rotorrandom record\n")
    for key, value in record.attrs.items():
        buf.write(f"# {key} = {_attr_text(value)}\n")
    for n in names:
        if record[n].attrs.get("long_name", n) != n:
            buf.write(f"# long_name.{n} = {_attr_text(record[n].attrs['long_name'])}\n")
    table = np.column_stack([record["time"].values] + [record[n].values for n in names])
    np.savetxt(buf, table, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
    with atomic_path(path) as tmp:
        tmp.write_text(buf.getvalue())


def _parse_column(label: str) -> tuple[str, str | None]:
    label = label.strip()
    if label.endswith("]") and "[" in label:
        name, unit = label[:-1].rsplit("[", 1)
        return name.strip(), unit.strip()
    return label, None


def _read_csv(path: Path) -> xr.Dataset:
    attrs: dict[str, object] = {}
    long_names: dict[str, str] = {}
    header: list[str] | None = None
    skip = 0
    with path.open() as fh:
        for line in fh:
            skip += 1
            text = line.strip()
            if not text:
                continue
            if text.startswith("#"):
                body = text[1:].strip()
                if "=" in body:
                    key, value = (s.strip() for s in body.split("=", 1))
                    try:
                        parsed = json.loads(value)
                    except json.JSONDecodeError:
                        parsed = value
                    if key.startswith("long_name."):
                        long_names[key[len("long_name.") :]] = str(parsed)
                    else:
                        attrs[key] = parsed
                continue
            header = text.split(",")
            break
    if header is None:
        raise RecordError(
            f"{path}: no header row found (expected 'time [s],<channel> [<unit>],...')"
        )
    try:
        table = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
    except ValueError as exc:
        raise RecordError(f"{path}: a data row is not numeric: {exc}") from exc
    columns = [_parse_column(h) for h in header]
    if table.shape[1] != len(columns):
        raise RecordError(f"{path}: header has {len(columns)} columns, data rows {table.shape[1]}")
    (tname, tunit), *rest = columns
    if tname.lower() != "time":
        raise RecordError(f"{path}: first column must be 'time [s]', found {header[0]!r}")
    if tunit not in (None, "s"):
        raise RecordError(f"{path}: time column unit {tunit!r}; seconds ('s') expected")
    no_unit = [name for name, unit in rest if unit is None]
    if no_unit:
        raise RecordError(f"{path}: column(s) {no_unit} give no unit; write e.g. 'flapping [rad]'")
    time = table[:, 0]
    if "sample_rate" not in attrs and time.size > 1:
        attrs["sample_rate"] = 1.0 / float(np.median(np.diff(time)))
    data = {
        name: ("time", table[:, j + 1], {"units": unit, "long_name": long_names.get(name, name)})
        for j, (name, unit) in enumerate(rest)
    }
    return xr.Dataset(data, coords={"time": ("time", time, {"units": "s"})}, attrs=attrs)


# --------------------------------------------------------------------------- UFF 58
# The 58 header stores the abscissa start and increment as %13.5e (5 significant
# digits), too coarse for a long record's time axis; the exact sample rate is
# therefore also written in ID line 4 and, when present, the time axis is rebuilt
# from it on reading.
def _id4_text(attrs: dict) -> str:
    parts = []
    for key, value in attrs.items():
        if key == "repairs":
            continue
        item = f"{key}={_attr_text(value)};"
        if sum(map(len, parts)) + len(item) > 80:
            break
        parts.append(item)
    return "".join(parts)


def _write_uff(record: xr.Dataset, path: Path, *, binary: bool) -> None:

    time = record["time"].values
    dt = 1.0 / float(record.attrs["sample_rate"])
    sets = []
    for node, name in enumerate(record.data_vars, start=1):
        var = record[name]
        sets.append(
            pyuff.prepare_58(
                binary=int(binary),
                id1=str(name),
                id2=str(var.attrs.get("long_name", name))[:80],
                id3="rotorrandom record",
                id4=_id4_text(dict(record.attrs)),
                id5="NONE",
                func_type=1,
                rsp_node=node,
                rsp_dir=0,
                ref_node=0,
                ref_dir=0,
                abscissa_spacing=1,
                abscissa_min=float(time[0]),
                abscissa_inc=dt,
                abscissa_spec_data_type=17,  # 17 = time
                abscissa_axis_units_lab="s",
                ordinate_spec_data_type=0,  # 0 = unknown: the unit label carries it
                ordinate_axis_units_lab=str(var.attrs["units"]),
                orddenom_spec_data_type=0,
                orddenom_axis_units_lab="NONE",
                z_axis_spec_data_type=0,
                z_axis_axis_units_lab="NONE",
                data=np.asarray(var.values, dtype=float),
                x=time,
            )
        )
    with atomic_path(path) as tmp:
        tmp.unlink()  # pyuff appends to an existing file
        pyuff.UFF(str(tmp)).write_sets(sets, mode="add")


def _read_uff(path: Path) -> xr.Dataset:
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # pyuff raises bare Exceptions on malformed files
        raise RecordError(f"{path}: not a readable universal file: {exc}") from exc
    if isinstance(sets, dict):
        sets = [sets]
    series = [s for s in sets if s.get("type") == 58]
    if not series:
        raise RecordError(f"{path}: no dataset 58 (function at nodal DOF) in the file")
    data = {}
    attrs: dict[str, object] = {}
    time = None
    for s in series:
        name = str(s.get("id1", "")).strip() or f"node{s.get('rsp_node')}"
        if int(s.get("func_type", 1)) != 1:
            raise RecordError(
                f"{path}: channel {name!r} has function type {s.get('func_type')}; "
                "records need time responses (function type 1)"
            )
        x = np.asarray(s["x"], dtype=float)
        if time is None:
            time = x
            attrs["sample_rate"] = 1.0 / float(s["abscissa_inc"])
            for item in str(s.get("id4", "")).split(";"):
                if "=" in item:
                    key, value = item.split("=", 1)
                    try:
                        attrs[key.strip()] = json.loads(value)
                    except json.JSONDecodeError:
                        attrs[key.strip()] = value.strip()
        elif x.shape != time.shape or not np.allclose(x, time, rtol=0, atol=1e-9 * abs(time[-1])):
            raise RecordError(f"{path}: channel {name!r} has a different time axis from the first")
        if name in data:
            raise RecordError(f"{path}: channel {name!r} appears twice")
        values = np.asarray(s["data"])
        if np.iscomplexobj(values):
            raise RecordError(f"{path}: channel {name!r} is complex; a time record is real")
        unit = str(s.get("ordinate_axis_units_lab", "")).strip() or "1"
        long_name = str(s.get("id2", name)).strip() or name
        data[name] = ("time", values.astype(float), {"units": unit, "long_name": long_name})
    fs = float(attrs["sample_rate"])
    if abs(fs * float(series[0]["abscissa_inc"]) - 1.0) < 1e-4:  # header agrees to 5 digits
        time = float(time[0]) + np.arange(time.size) / fs
    return xr.Dataset(data, coords={"time": ("time", time, {"units": "s"})}, attrs=attrs)
