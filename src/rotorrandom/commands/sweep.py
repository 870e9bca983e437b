"""``rotorrandom sweep``: a parameter sweep on dask.distributed, resumable after a kill."""

from __future__ import annotations

import click


@click.command("sweep")
@click.argument("sweep_file")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False),
              help="Results store folder (resumed if it exists; one sweep at a time).")
@click.option("--scheduler", default=None, help="Address of a running dask scheduler.")
@click.option("--scheduler-timeout", default=10.0, show_default=True,
              type=click.FloatRange(min=0, min_open=True),
              help="Seconds to wait for --scheduler to answer.")
@click.option("--workers", default=2, show_default=True, type=click.IntRange(min=0),
              help="Local cluster worker processes (0: compute in this process, no dask).")
@click.option("--retries", default=2, show_default=True, type=click.IntRange(min=0),
              help="Reschedules of a task whose worker died.")
@click.option("--retry-errors", is_flag=True, help="Recompute points stored as errors.")
@click.option("--dashboard", is_flag=True,
              help="Serve the dask dashboard of the local cluster on 127.0.0.1 "
                   "(default: no HTTP server at all).")
@click.option("--allow-imports", is_flag=True,
              help="Import the modules named by the file's [sweep] imports. This RUNS "
                   "THEIR CODE: use it only for sweep files you trust.")
@click.option("--progress/--no-progress", default=True, show_default=True)
def command(sweep_file: str, out: str, scheduler: str | None, scheduler_timeout: float,
            workers: int, retries: int, retry_errors: bool, dashboard: bool,
            allow_imports: bool, progress: bool) -> None:
    """Compute every point of SWEEP_FILE missing from the store --out, then combine them.

    SWEEP_FILE is a sweep TOML file or a packaged sweep: sweep-flapping,
    sweep-bending, sweep-forward-flight, sweep-fatigue, sweep-rotational. A
    file whose [sweep] imports names modules (plugins that register models) is
    refused unless --allow-imports is given: importing a module runs its code.
    A second sweep on a store in use is refused (not queued); damaged point
    files (truncated, empty) are named and computed again. --out is the store
    itself (written point by point, not all at once): combined.nc, and sweep.png
    with the model's headline quantity over the grid, whose table is printed.
    """
    from rotorrandom.commands._common import user_errors
    from rotorrandom.sweep import load_sweep, run_sweep

    with user_errors():
        sweep = load_sweep(sweep_file, allow_imports=allow_imports)
        click.echo(f"sweep: {len(sweep.points)} points of model {sweep.model!r}")
        run = run_sweep(sweep, out, scheduler=scheduler, workers=workers, retries=retries,
                        retry_errors=retry_errors, progress=progress, dashboard=dashboard,
                        scheduler_timeout=scheduler_timeout,
                        notify=lambda message: click.echo(message, err=True))
    click.echo(f"computed {run.computed}, reused {run.reused}, failed {run.failed}")
    click.echo(f"wrote {run.combined.attrs['points_ok']} points to {out}/combined.nc")
    _headline(run.combined, list(sweep.grid), sweep_file, out)


def _headline(combined, grid: list[str], sweep_file: str, out: str) -> None:
    """Print the table of the headline quantity and draw ``sweep.png`` into the store."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    from rotorrandom.plotting.sweep import sweep_figure
    from rotorrandom.results import save_figure

    name = combined.attrs.get("headline")
    if name is None or combined.attrs["points_ok"] == 0:
        click.echo("no headline quantity to tabulate or draw")
        return
    values = combined[name]
    unit = values.attrs.get("units", "1")
    header = [_column(combined[a], a) for a in grid] + [f"{name} [{unit}]"]
    rows = []
    for point in values.stack(point=grid).transpose("point"):
        rows.append([_cell(point[a].item()) for a in grid] + [_cell(point.item())])
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    click.echo("  ".join(h.rjust(w) for h, w in zip(header, widths, strict=True)))
    for row in rows:
        click.echo("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
    title = f"sweep {Path(sweep_file).name}: model {combined.attrs['model']!r}"
    figure = sweep_figure(combined, name, grid, title)
    save_figure(figure, Path(out) / "sweep.png")
    plt.close(figure)
    click.echo(f"wrote {out}/sweep.png ({name} against the grid)")


def _column(coordinate, name: str) -> str:
    unit = coordinate.attrs.get("units")
    return f"{name} [{unit}]" if unit else f"{name} [-]"


def _cell(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
