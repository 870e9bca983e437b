"""What the sub-commands share: turning package errors into CLI errors, listing written
files, and the options of the blade-case commands (``bending``, ``approximations``)."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from pathlib import Path

import click

__all__ = ["blade_case_argument", "echo_written", "elements_option", "out_option", "user_errors"]


@contextlib.contextmanager
def user_errors(prefix: str = "") -> Iterator[None]:
    """Turn any :class:`rotorrandom.errors.RotorRandomError` into a ``click.ClickException``.

    The message (which names the argument, value and what is allowed) is printed as
    ``Error: <prefix><message>`` with exit code 1, instead of a traceback. Other
    exceptions are bugs and pass through.

    Parameters
    ----------
    prefix : str
        Put before the message (e.g. ``"method harmonic: "``).
    """
    from rotorrandom.errors import RotorRandomError

    try:
        yield
    except RotorRandomError as exc:
        raise click.ClickException(f"{prefix}{exc}") from exc


def echo_written(out: Path) -> None:
    """Print the files in the folder ``out`` (hidden temporary files left out)."""
    written = sorted(p.name for p in Path(out).iterdir() if not p.name.startswith("."))
    click.echo(f"wrote {', '.join(written)} to {out}")


def out_option(help_text: str = "Folder for the PNG and NetCDF files.") -> Callable:
    """The ``--out`` folder option (default ``out``), as a click decorator."""
    return click.option(
        "--out",
        "out",
        type=click.Path(file_okay=False, path_type=Path),
        default="out",
        show_default=True,
        help=help_text,
    )


def blade_case_argument() -> Callable:
    """The optional ``CASE`` argument: a TOML file or a packaged case (default articulated)."""
    return click.argument("case", required=False, default="articulated")


def elements_option(help_text: str) -> Callable:
    """The ``--elements`` option (rigid elements; default from the case).

    Its limits are checked by the study (``rotorrandom.blade.definition.ELEMENTS``).
    """
    return click.option("--elements", type=int, default=None, help=help_text)
