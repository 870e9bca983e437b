"""``rotorrandom bending``: random flap-bending response of a blade case (Sections 4.2-4.4)."""

from __future__ import annotations

from pathlib import Path

import click

from rotorrandom.commands._common import blade_case_argument, elements_option, out_option
from rotorrandom.options import BendingMethod, choices

__all__ = ["command"]


@click.command("bending")
@blade_case_argument()
@out_option("Folder for PNG and NetCDF files.")
@elements_option("Rigid elements [default: the case's [bending] or [blade] value].")
@click.option(
    "--method",
    type=click.Choice(choices(BendingMethod)),
    default=None,
    help="Response method [default: the case's, else admittance].",
)
@click.option(
    "--station",
    "stations",
    type=float,
    multiple=True,
    help="Radius [m] for the PSD figure (repeatable) [default: the case's, else "
    "root, middle and tip].",
)
def command(
    case: str, out: Path, elements: int | None, method: str | None, stations: tuple[float, ...]
) -> None:
    """RMS deflection, moment and stress along the blade in CASE (default: articulated).

    CASE is a TOML file with a [blade] table (and optional [gust], [bending]); the
    packaged cases are "articulated" and "hingeless".
    """
    from rotorrandom.commands._common import echo_written, user_errors
    from rotorrandom.plotting import bending as plots
    from rotorrandom.results import save_dataset, save_figure
    from rotorrandom.studies.bending import bending_study

    with user_errors():
        study = bending_study(case, elements, method, stations)
    attrs = study.attrs
    second = "stress" if "rms_stress" in study else "moment"
    click.echo(
        f"{attrs['blade']}: {attrs['elements']} elements, method {attrs['method']} (mean "
        f"squares by {attrs['route']}), gust "
        f"{attrs['gust_spectrum']} sigma = {attrs['gust_sigma']:g} m/s, correlation "
        f"{attrs['correlation']}"
    )
    click.echo(
        f"{'radius [m]':>10} {'RMS defl [m]':>13} {'joint [m]':>10} "
        f"{'RMS moment [N m]':>17} {'RMS ' + second:>14} {'zero-cross [1/s]':>17}"
    )
    for j in range(study.sizes["station"]):
        click.echo(
            f"{float(study.station[j]):10.3f} {float(study.rms_deflection[j]):13.5g} "
            f"{float(study.joint[j]):10.3f} {float(study.rms_moment[j]):17.5g} "
            f"{float(study[f'rms_{second}'][j]):14.5g} "
            f"{float(study.zero_crossing_rate_moment[j]):17.4g}"
        )
    if "lyapunov_check_deflection" in attrs:
        click.echo(
            "Lyapunov check (quadrature of the spectra against the exact covariance): max "
            "relative RMS difference, deflection "
            f"{attrs['lyapunov_check_deflection']:.2e}, moment "
            f"{attrs['lyapunov_check_moment']:.2e}"
        )
    out.mkdir(parents=True, exist_ok=True)
    save_dataset(study, out / "bending.nc")
    figures = {
        "bending_rms.png": plots.rms_along_blade(study),
        "bending_psd.png": plots.psd_at_stations(study),
        "bending_modes.png": plots.mode_contributions(study),
    }
    for name, fig in figures.items():
        save_figure(fig, out / name)
    echo_written(out)
