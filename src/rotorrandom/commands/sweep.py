"""``rotorrandom sweep``: a parameter sweep on dask.distributed, resumable after a kill."""

from __future__ import annotations

import click


@click.command("sweep")
@click.argument("sweep_file")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False),
              help="Results store folder (resumed if it exists).")
@click.option("--scheduler", default=None, help="Address of a running dask scheduler.")
@click.option("--workers", default=2, show_default=True, type=click.IntRange(min=0),
              help="LocalCluster worker processes (0: compute in this process, no dask).")
@click.option("--retries", default=2, show_default=True, type=click.IntRange(min=0),
              help="Reschedules of a task whose worker died.")
@click.option("--retry-errors", is_flag=True, help="Recompute points stored as errors.")
@click.option("--progress/--no-progress", default=True, show_default=True)
def command(sweep_file: str, out: str, scheduler: str | None, workers: int, retries: int,
            retry_errors: bool, progress: bool) -> None:
    """Compute every point of SWEEP_FILE missing from the store --out, then combine them.

    SWEEP_FILE is a sweep TOML file or the packaged sweep ``sweep-flapping``.
    """
    from rotorrandom.commands._common import user_errors
    from rotorrandom.sweep import load_sweep, run_sweep

    with user_errors():
        sweep = load_sweep(sweep_file)
        click.echo(f"sweep: {len(sweep.points)} points of model {sweep.model!r}")
        run = run_sweep(sweep, out, scheduler=scheduler, workers=workers, retries=retries,
                        retry_errors=retry_errors, progress=progress)
    click.echo(f"computed {run.computed}, reused {run.reused}, failed {run.failed}")
    click.echo(f"wrote {run.combined.attrs['points_ok']} points to {out}/combined.nc")
