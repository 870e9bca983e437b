"""``rotorrandom check``: validate a case file and print what it would run, without running it."""

from __future__ import annotations

import click

from rotorrandom.options import CaseKindName, choices

__all__ = ["command"]


@click.command("check")
@click.argument("case")
@click.option("--kind", type=click.Choice(choices(CaseKindName)), default=None,
              help="Kind of case [default: told from its tables].")
def command(case: str, kind: str | None) -> None:
    """Validate CASE (a TOML file or a packaged case name) and print what it would run.

    Every table and key is checked against its schema (docs/case-files.md) and the
    domain objects are built, so what passes here runs. The case is printed back as
    TOML with every default filled in (keys left absent are shown as comments), a
    complete case file in itself: `rotorrandom check articulated > blade.toml` gives
    a case to edit (the lines around the TOML are comments). Nothing is computed or
    written. Exit status 1 on any problem.
    """
    from rotorrandom.cases.base import resolve_case
    from rotorrandom.cases.kinds import check_case, resolved_toml
    from rotorrandom.errors import RotorRandomError

    try:
        checked = check_case(case, kind)
    except RotorRandomError as exc:  # every message names the file (the build's may not)
        text, path = str(exc), str(resolve_case(case))
        raise click.ClickException(text if path in text else f"{path}: {text}") from exc
    click.echo(f"# {checked.path}: a valid {checked.kind.name} case; every value it runs with:")
    click.echo(resolved_toml(checked.case))
    points = getattr(checked.built, "points", None)
    if points is not None:
        click.echo(f"# {len(points)} sweep points")
    runs = ", ".join(f"rotorrandom {c} {case}" for c in checked.kind.commands)
    click.echo(f"# runs with: {runs}")
