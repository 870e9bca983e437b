"""Each command run once per test session, whichever test file or xdist worker asks first.

tests/test_outputs.py, tests/test_flapping_outputs.py and tests/test_blade_outputs.py
check the files of the same command runs (the same arguments): the files, their units
and PSD conventions, the summary page. Each used to run its commands in a module
fixture, all of them before its first test, so that one file was one long task on one
xdist worker (test_outputs.py: 25 runs, then 15 browser renders) and the three files
ran several commands three times over.

Here a run is named by its arguments. The first test that asks for it runs it through
click's ``CliRunner`` under umask 022 (the umask test checks the files' modes), in a
folder under the session's shared temporary directory (the parent of every worker's
own, as pytest-xdist's documentation does it); a lock file (``fcntl.flock``) makes a
second worker asking for the same run wait for the first instead of running it
again, then read what it wrote. The tests that read one run carry the
``xdist_group`` of that run (:func:`group`), so that under ``--dist loadgroup`` they
run on one worker, one run after the other, while other runs go to the other worker.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import pytest

from rotorrandom.cases.base import resolve_case

__all__ = ["RUNS", "Lazy", "Run", "group", "grouped", "inputs", "run_command", "shared_root"]

TINY_SWEEP = """\
[sweep]
model = "flapping"
description = "tiny sweep of the output test"

[grid]
lock_number = [4.0]
advance_ratio = [0.0, 0.2]
bandwidth = [0.5]
method = ["harmonic"]

[fixed]
omega_max = 2.0
omega_points = 9
"""

# a hover bending sweep of two points (the sweep models of every study, issue 16)
TINY_BENDING_SWEEP = """\
[sweep]
model = "bending"

[grid]
gust_sigma = [1.0, 2.0]

[fixed]
elements = 3
"""

# a 2 s manoeuvre of the articulated blade (appended to the packaged case's text)
TINY_SCHEDULE = """
[schedule]
time = [0.0, 2.0]
rotor_speed = [23.1, 18.0]
airspeed = [10.0, 10.0]
realizations = 4
locally_stationary_points = 3
blade_modes = 3
"""

# name -> argument list after the sub-command, each command once with small settings;
# "{out}", the input files ("{sweep_toml}" ...) and the rig's folder ("{rig}") are
# filled in. The rotating spectrum's default model is von Karman, the only one a
# rotating station takes.
RUNS: dict[str, list[str]] = {
    "spectrum": ["spectrum", "--out", "{out}"],
    "spectrum-rotating": ["spectrum", "--rotating", "--out", "{out}", "--max-frequency", "2"],
    "figure2": ["figure2", "--out", "{out}", "--no-simulation", "--sweep-points", "2"],
    "modes": ["modes", "--out", "{out}", "--elements", "4", "--speeds", "3"],
    "bending": ["bending", "--out", "{out}", "--elements", "4"],
    "bending-flight": ["bending", "--out", "{out}", "--elements", "4", "--advance-ratio", "0.3"],
    "approximations": ["approximations", "--out", "{out}", "--elements", "4", "--max-modes", "2"],
    "rig": ["rig", "--out", "{out}", "--revolutions", "32", "--no-figure"],
    "analyze": ["analyze", "{rig}/records.nc", "--out", "{out}", "--bootstrap", "0",
                "--resolution", "0.25"],
    "fatigue": ["fatigue", "--out", "{out}", "--elements", "4", "--advance-ratio", "0.2",
                "--realizations", "2"],
    "sweep": ["sweep", "{sweep_toml}", "--out", "{out}", "--workers", "0", "--no-progress"],
    "sweep-bending": ["sweep", "{sweep_bending_toml}", "--out", "{out}", "--workers", "0",
                      "--no-progress"],
    "manoeuvre": ["manoeuvre", "{manoeuvre_toml}", "--out", "{out}"],
    "simulate": ["simulate", "--out", "{out}", "--elements", "4", "--revolutions", "20"],
    "trim": ["trim", "--out", "{out}", "--elements", "4"],
}


def inputs() -> dict[str, str]:
    """The input files the runs name: the two sweeps, the manoeuvre of the articulated blade."""
    return {"sweep.toml": TINY_SWEEP, "sweep_bending.toml": TINY_BENDING_SWEEP,
            "manoeuvre.toml": resolve_case("articulated").read_text() + TINY_SCHEDULE}


#: runs read together by one test: analyze reads the rig's record
_GROUP_OF = {"analyze": "rig"}


def group(name: str) -> str:
    """The ``xdist_group`` of the tests that read the run ``name`` (and its conventions)."""
    base = name.removesuffix("-two-sided")
    return f"command-{_GROUP_OF.get(base, base)}"


def grouped(names) -> list:
    """``names`` as ``pytest.param`` values, each with the ``xdist_group`` of its run."""
    return [pytest.param(n, marks=pytest.mark.xdist_group(group(n)), id=n) for n in names]


@dataclass(frozen=True)
class Run:
    """A finished run: the arguments it was invoked with, its folder, what it printed."""

    args: list[str]
    out: Path
    output: str


def shared_root(tmp_path_factory) -> Path:
    """The folder every worker of this session sees (a worker's basetemp is below it)."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent
    root = base / "commands"
    root.mkdir(exist_ok=True)
    return root


def _input(root: Path, name: str, text: str) -> Path:
    """An input file, at a path fixed by its content (the same run reads the same path)."""
    folder = root / "inputs" / hashlib.sha256(text.encode()).hexdigest()[:16]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    if not path.is_file():
        partial = folder / f".{name}.{os.getpid()}"
        partial.write_text(text)
        partial.replace(path)  # atomic: a reader never sees half a file
    return path


def run_command(root: Path, template: list[str], inputs: dict[str, str] | None = None,
                **paths: Path) -> Run:
    """Run ``rotorrandom *template`` once per session; later calls return the same run.

    Parameters
    ----------
    root : Path
        :func:`shared_root`.
    template : list of str
        The arguments; ``{out}`` is replaced by the run's own folder, ``{name}`` for each
        file name in ``inputs`` by that file's path, and any other ``{key}`` by ``paths``.
    inputs : dict, optional
        File name -> text of the input files the arguments name.
    **paths : Path
        Other folders the arguments name (an earlier run's folder).

    Returns
    -------
    Run
    """
    from click.testing import CliRunner

    from rotorrandom.cli import main

    fill = {k: str(v) for k, v in paths.items()}
    for name, text in (inputs or {}).items():
        fill[name.replace(".", "_")] = str(_input(root, name, text))
    named = [a.format(out="{out}", **fill) for a in template]
    key = hashlib.sha256(json.dumps(named).encode()).hexdigest()[:16]
    out = root / key
    args = [a.format(out=out) for a in named]
    record = root / f"{key}.json"
    with (root / f"{key}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if not record.is_file():
            old = os.umask(0o022)
            try:
                result = CliRunner().invoke(main, args, catch_exceptions=False)
            finally:
                os.umask(old)
            assert result.exit_code == 0, f"rotorrandom {' '.join(args)}: {result.output}"
            partial = record.with_suffix(".partial")
            partial.write_text(json.dumps({"args": args, "output": result.output}))
            partial.replace(record)
        done = json.loads(record.read_text())
    return Run(done["args"], out, done["output"])


class Lazy(dict):
    """A mapping whose values are computed by ``make(key)`` on first look-up."""

    def __init__(self, make):
        super().__init__()
        self._make = make

    def __missing__(self, key):
        value = self[key] = self._make(key)
        return value

