"""``rotorrandom approximations``: the Section 6.3 questions measured on a blade case."""

from __future__ import annotations

from pathlib import Path

import click

from rotorrandom.commands._common import blade_case_argument, elements_option, out_option

__all__ = ["command"]


@click.command("approximations")
@blade_case_argument()
@out_option()
@elements_option("Rigid elements [default: the case's [approximations] value, 10].")
@click.option(
    "--max-modes",
    type=int,
    default=None,
    help="Study truncation to N = 1..max-modes modes [default: the case's, 4].",
)
def command(case: str, out: Path, elements: int | None, max_modes: int | None) -> None:
    """Errors of neglecting cross damping, cross correlations, quad spectra and modes.

    Over a range of Lock numbers (the case's air density times the
    [approximations] air_density_factors), each approximation's largest relative
    error in RMS deflection and stress along the blade, against the exact admittance
    result (eq. 4.2.5). CASE: a TOML file, or "articulated" / "hingeless".
    """
    from rotorrandom.commands._common import echo_written, user_errors
    from rotorrandom.plotting.bending import approximation_errors
    from rotorrandom.results import save_dataset, save_figure
    from rotorrandom.studies.approximations import approximations_study

    with user_errors():
        study = approximations_study(case, elements, max_modes)
    attrs = study.attrs
    second = "stress" if "max_stress_error" in study else "moment"
    click.echo(
        f"{attrs['blade']}: {attrs['elements']} elements, gust {attrs['gust_spectrum']}, "
        f"correlation {attrs['correlation']}; reference: admittance (exact)"
    )
    header = f"{'approximation':<18}" + "".join(
        f"{'gamma=' + format(g, '.3g'):>24}" for g in study["lock_number"].values
    )
    tables = {
        "max": "max |relative error| of RMS deflection / RMS {} along the blade",
        "peak": (
            "peak error: max |RMS error| / max exact RMS along the blade, deflection / {} "
            "(not dominated by stations where the exact value is small)"
        ),
    }
    for kind, title in tables.items():
        click.echo(title.format(second))
        click.echo(header)
        for name in study["approximation"].values:
            sub = study.sel(approximation=name)
            cells = "".join(
                f"{float(d):>11.2e} /{float(s):>10.2e} "
                for d, s in zip(
                    sub[f"{kind}_deflection_error"].values,
                    sub[f"{kind}_{second}_error"].values,
                    strict=True,
                )
            )
            click.echo(f"{name:<18}{cells}")
    out.mkdir(parents=True, exist_ok=True)
    save_dataset(study, out / "approximations.nc")
    save_figure(approximation_errors(study), out / "approximations.png")
    echo_written(out)
