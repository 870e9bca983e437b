"""The ``rotorrandom`` command line.

Each sub-command lives in its own module ``rotorrandom.commands.<name>`` that
defines a :mod:`click` command called ``command``; this group imports it only
when that sub-command runs, so ``rotorrandom --help`` stays fast.

The group runs each sub-command inside a
:func:`rotorrandom.provenance.provenance_scope` holding the full command line,
so that every NetCDF file the sub-command writes records it (and the text of
the case files read).

It is also the one error path of the command line (issue 15):

- a :class:`~rotorrandom.errors.RotorRandomError` (which names the input, the
  value and what is allowed) is printed in one line, ``Error: ...``, exit 1;
- an ``OSError`` (disk full, read-only file system, no permission) is printed in
  one line naming the file and the system's reason, exit 1;
- a usage error (unknown option, wrong type) is click's, exit 2;
- anything else is a bug: ``internal error, please report`` with the exception in
  one line, its traceback saved to a file in the temporary folder, exit 1.

A warning raised while a sub-command runs is printed as one line on stderr,
``Warning: ...``, and kept: in the ``warnings`` attribute of every NetCDF file
written after it and in the run section of ``summary.html``
(:func:`rotorrandom.provenance.record_warning`).

``rotorrandom --debug COMMAND ...`` lets every exception through with its
traceback. Whatever the outcome, the command's ``--out`` files are moved into
place only when it succeeded (:mod:`rotorrandom.commands.staging`), together with
the run's ``summary.html`` (:mod:`rotorrandom.commands.summary`).
"""

from __future__ import annotations

import datetime
import errno
import importlib
import importlib.util
import os
import re
import shlex
import tempfile
import traceback
import warnings
from pathlib import Path

import click

from rotorrandom.commands.heartbeat import heartbeat
from rotorrandom.commands.staging import STAGED, commit, discard, terminate_as_exit
from rotorrandom.errors import RotorRandomError, RotorRandomWarning
from rotorrandom.provenance import provenance_scope, record_warning
from rotorrandom.resources import keep_freed_memory

#: The program name written in the recorded command line (the installed script).
PROGRAM = "rotorrandom"

# sub-command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "spectrum": ("rotorrandom.commands.spectrum", "Evaluate an input spectrum and its statistics."),
    "figure2": ("rotorrandom.commands.figure2", "Report Figure 2: flapping PSD by every method."),
    "modes": ("rotorrandom.commands.modes", "Natural frequencies, mode shapes, fan diagram."),
    "bending": ("rotorrandom.commands.bending", "Random flap-bending response of a blade."),
    "approximations": (
        "rotorrandom.commands.approximations",
        "Errors of the Section 6.3 approximations.",
    ),
    "fatigue": ("rotorrandom.commands.fatigue", "Fatigue damage, life, DEL and extremes."),
    "sweep": ("rotorrandom.commands.sweep", "Parameter sweep on dask.distributed, resumable."),
    "rig": ("rotorrandom.commands.rig", "Virtual Section 5 test rig records."),
    "analyze": ("rotorrandom.commands.analyze", "Analyse measured or rig records."),
    "manoeuvre": (
        "rotorrandom.commands.manoeuvre",
        "Random flapping through a run-down or transition (exact).",
    ),
    "simulate": (
        "rotorrandom.commands.simulate",
        "Time series of a blade case in the gust (NetCDF, CSV, OpenFAST .out).",
    ),
    "check": ("rotorrandom.commands.check", "Validate a case file; print what it would run."),
    "trim": ("rotorrandom.commands.trim", "Trim the rotor; deterministic periodic loads."),
    "hub": ("rotorrandom.commands.hub", "Random hub loads of the N-blade rotor (fixed frame)."),
}


class LazyGroup(click.Group):
    """A click group whose sub-commands are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return [name for name, (mod, _) in COMMANDS.items() if importlib.util.find_spec(mod)]

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        entry = COMMANDS.get(cmd_name)
        if entry is None:
            return None
        try:
            module = importlib.import_module(entry[0])
        except ModuleNotFoundError as exc:
            if exc.name == entry[0]:
                return None
            raise
        return module.command

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        """Keep the whole argument list (for the provenance) before click consumes it."""
        ctx.meta["rotorrandom.argv"] = list(args)
        return super().parse_args(ctx, args)

    def invoke(self, ctx: click.Context):
        """Run the sub-command in a provenance scope, through the one error path."""
        argv = ctx.meta.get("rotorrandom.argv", [])
        debug = bool(ctx.params.get("debug"))
        keep_freed_memory()  # batched numerics reuse freed memory (resources.py)
        try:
            name = next((a for a in argv if not a.startswith("-")), PROGRAM)
            with (terminate_as_exit(), provenance_scope(command=shlex.join([PROGRAM, *argv])),
                  heartbeat(name), warnings.catch_warnings()):
                warnings.showwarning = _show_warning
                result = super().invoke(ctx)
                _write_summaries(ctx)
        except BaseException as exc:
            for staged in ctx.meta.get(STAGED, []):
                discard(staged)
            if debug or isinstance(exc, click.exceptions.ClickException | click.exceptions.Exit
                                   | click.exceptions.Abort | KeyboardInterrupt | SystemExit):
                raise
            raise _user_error(exc, ctx) from exc
        try:
            for staged in ctx.meta.get(STAGED, []):
                commit(staged)
        except OSError as exc:
            for staged in ctx.meta.get(STAGED, []):
                discard(staged)  # a move that failed leaves no hidden staging folder behind
            raise _user_error(exc, ctx) from exc
        return result

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, COMMANDS[name][1]) for name in self.list_commands(ctx)]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """One line on stderr, ``Warning: ...``, and recorded for the run's files and page.

    A warning of another library (a numpy ``RuntimeWarning``) says whose it is.
    """
    text = " ".join(str(message).split())
    if not issubclass(category, RotorRandomWarning):
        text = f"{text} ({category.__name__} from {Path(filename).name}:{lineno})"
    record_warning(text)
    click.echo(f"Warning: {text}", err=True)


def _write_summaries(ctx: click.Context) -> None:
    """``summary.html`` into each staged ``--out`` folder of a command that succeeded."""
    from rotorrandom.commands.output import TABLES
    from rotorrandom.commands.summary import write_summary
    from rotorrandom.progress import current

    progress = current()
    if progress is not None:
        progress.finish()  # the command's work is done: every stage has its time
    tables = ctx.meta.get(TABLES, [])
    for staged in ctx.meta.get(STAGED, []):
        if staged.staging.is_dir():
            write_summary(staged.staging, [t for folder, t in tables if folder == staged.staging])


def _os_error_message(exc: OSError, folders: list[Path]) -> str:
    """One line for an OSError: the file (else the --out folder), the system's reason.

    HDF5 (through h5py) raises OSErrors without ``filename``, sometimes without
    ``errno``, whose text holds ``errno = N``; the number is read from there.
    """
    code = exc.errno
    if code is None:
        found = re.search(r"errno = (\d+)", str(exc))
        code = int(found.group(1)) if found else None
    if exc.filename is not None:
        where = str(exc.filename)
    elif folders:
        where = "writing into --out = " + ", ".join(repr(str(f)) for f in folders)
    else:
        where = "a file"
    # the system's words for the code (HDF5's own strerror is lines of internals)
    reason = os.strerror(code) if code else (exc.strerror or str(exc))
    hint = {
        errno.ENOSPC: "free some space or choose another --out",
        errno.EROFS: "choose an --out on a writable file system",
        errno.EACCES: "choose an --out you may write to",
        errno.ENOTDIR: "a part of the path is a file, not a folder",
    }.get(code or 0, "")
    return f"{where}: {reason}" + (f" ({hint}); nothing was written" if hint else "")


def _save_traceback(exc: BaseException) -> Path | None:
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%SZ")
    path = Path(tempfile.gettempdir()) / f"rotorrandom-internal-error-{stamp}-{os.getpid()}.txt"
    try:
        path.write_text("".join(traceback.format_exception(exc)), encoding="utf-8")
    except OSError:
        return None
    return path


def _user_error(exc: BaseException, ctx: click.Context) -> click.ClickException:
    """The one-line CLI error (exit 1) for an exception that escaped a sub-command."""
    if isinstance(exc, RotorRandomError):
        return click.ClickException(str(exc))
    if isinstance(exc, OSError):
        folders = [staged.final for staged in ctx.meta.get(STAGED, [])]
        return click.ClickException(_os_error_message(exc, folders))
    if isinstance(exc, MemoryError):
        return click.ClickException(
            "out of memory: the job needs more memory than this machine has; use fewer "
            "elements, frequencies, revolutions or realisations"
        )
    saved = _save_traceback(exc)
    where = f"; traceback saved to {saved}" if saved else ""
    return click.ClickException(
        f"internal error, please report: {type(exc).__name__}: {exc}{where} "
        "(rerun with rotorrandom --debug to see it)"
    )


@click.group(cls=LazyGroup)
@click.version_option(package_name="rotorrandom")
@click.option("--debug", is_flag=True, help="Show the full traceback of any error.")
def main(debug: bool) -> None:
    """Random loads and vibrations of lifting rotors in turbulence."""


if __name__ == "__main__":  # pragma: no cover
    main()
