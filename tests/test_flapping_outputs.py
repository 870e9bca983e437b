"""Outputs of spectrum, figure2, rig and analyze in both PSD conventions (issue 16, items 1, 2, 6).

Each command runs twice through click's ``CliRunner`` (small settings), with
``--psd-convention two-sided-rad`` and with its default, ``one-sided-hz`` (the runs of
tests/test_outputs.py, which checks that default: each run once a session,
tests/commands.py). Checked on what they wrote:

- every spectrum of the one-sided NetCDF integrates over its cyclic frequency (Hz,
  or cycles/rev for the nondimensional Figure 2) to the variance of the two-sided
  one over omega: the same trapezoid sums scaled by 4 pi / 2 pi, so to rounding
  (rel. 1e-12); a two-sided spectrum given on omega >= 0 counts twice;
- a ``units`` attribute that UDUNITS-2 (``cf_units``) parses on every variable and
  coordinate, and the file's ``psd_convention``;
- ``name [unit]`` on every CSV column;
- numbers in the tables against independent values: the spectrum command's
  band-limited Rice rates against the closed-form moments of the first-order
  spectrum (per second and per rev), the rotating-station PSD at 1P in both
  conventions against each other (``G = 4 pi S_rev / Omega``);
- one set of gust defaults: the spectrum command without options builds the gust
  of an empty ``[gust]`` table;
- the figures: the advance-ratio sweep on a log axis with each boundary label
  inside the axes, Figure 2 saying its input's S(0) and unit.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import cf_units
import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from commands import RUNS as COMMANDS
from commands import Lazy, group, grouped, run_command, shared_root
from rotorrandom.cli import main

CONVENTIONS = ("two-sided-rad", "one-sided-hz")

# the runs of tests/test_outputs.py (tests/commands.py) of these commands; rig before analyze
RUNS: dict[str, list[str]] = {n: COMMANDS[n] for n in ("spectrum", "spectrum-rotating",
                                                       "figure2", "rig", "analyze")}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[tuple[str, str], tuple[Path, str]]:
    """(command, convention) -> (output folder, printed output), run when first asked for.

    One-sided per Hz is the default convention: those runs pass no ``--psd-convention``.
    """
    root = shared_root(tmp_path_factory)

    def make(key):
        name, convention = key
        flag = ["--psd-convention", convention] if convention != "one-sided-hz" else []
        # analyze reads the default run's record in either convention (the record holds
        # time series, the same in both; test_outputs.py does the same)
        rig = {"rig": run_command(root, RUNS["rig"]).out} if name == "analyze" else {}
        run = run_command(root, RUNS[name] + flag, **rig)
        return run.out, run.output

    return Lazy(make)


def _parses(unit: str) -> bool:
    try:
        cf_units.Unit(unit)
    except ValueError:
        return False
    return True


def _variance(da: xr.DataArray, dim: str) -> np.ndarray:
    """Trapezoid variance on the spectrum's own grid (twice the half line if two-sided on >= 0)."""
    values = np.real(da.transpose(dim, ...).values)
    x = da[dim].values
    if da.attrs["sides"] == "one" or x.min() < 0:
        return np.trapezoid(values, x, axis=0)
    return 2.0 * np.trapezoid(values, x, axis=0)


def _frequency_dim(ds: xr.Dataset, var: str) -> str:
    (dim,) = [d for d in ds[var].dims if "frequency_unit" in ds[d].attrs]
    return dim


@pytest.mark.parametrize("name", grouped(RUNS))
def test_one_sided_files_hold_the_two_sided_variance(runs, name):
    from rotorrandom.spectra.conventions import quantity_unit

    two_out, _ = runs[name, "two-sided-rad"]
    one_out, _ = runs[name, "one-sided-hz"]
    compared = 0
    for path in sorted(two_out.glob("*.nc")):
        with xr.open_dataset(path, engine="h5netcdf") as two, xr.open_dataset(
                one_out / path.name, engine="h5netcdf") as one:
            assert two.attrs["psd_convention"] == "two-sided-rad", path.name
            assert one.attrs["psd_convention"] == "one-sided-hz", path.name
            for var in [str(v) for v in two.data_vars if two[v].attrs.get("sides") == "two"]:
                g = one[var]
                assert g.attrs["sides"] == "one", (path.name, var)
                assert quantity_unit(g) == quantity_unit(two[var]), (path.name, var)
                fdim, odim = _frequency_dim(one, var), _frequency_dim(two, var)
                # azimuth time: per Hz where the rotor speed is known, per cycle/rev in Figure 2
                expected = "cycles/rev" if name == "figure2" else "Hz"
                assert one[fdim].attrs["frequency_unit"] == expected, (path.name, var)
                want, got = _variance(two[var], odim), _variance(g, fdim)
                finite = np.isfinite(want)
                scale = np.max(np.abs(want[finite]), initial=0.0)
                if scale == 0:  # bounds not computed (no simulation, no bootstrap): NaN
                    assert not finite.any() or not np.any(g.values), (path.name, var)
                    continue
                # the same trapezoid sums, scaled by 4 pi / 2 pi: rounding only
                np.testing.assert_allclose(got[finite], want[finite], rtol=1e-12,
                                           atol=1e-12 * scale, err_msg=f"{path.name}: {var}")
                compared += 1
    assert compared, f"{name}: no spectrum compared"
    assert not [p for p in two_out.glob("*.nc")
                if not (one_out / p.name).is_file()], "a file of one convention only"


@pytest.mark.parametrize("convention", CONVENTIONS)
@pytest.mark.parametrize("name", grouped(RUNS))
def test_every_variable_and_coordinate_has_a_udunits_unit(runs, name, convention):
    out, _ = runs[name, convention]
    files = sorted(out.glob("*.nc"))
    assert files
    for path in files:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            assert ds.attrs["psd_convention"] == convention, path.name
            for var_name, var in ds.variables.items():
                if var.dtype.kind in "OSU":
                    continue  # labels (method, panel, equation ...) have no unit
                unit = var.attrs.get("units")
                assert unit is not None, f"{path.name}: {var_name} has no units"
                assert _parses(str(unit)), f"{path.name}: {var_name} units {unit!r}"


_HEADER = re.compile(r"^.+ \[[^\[\]]+\]$")


@pytest.mark.parametrize("convention", CONVENTIONS)
@pytest.mark.parametrize("name", grouped(RUNS))
def test_every_csv_column_carries_a_unit(runs, name, convention):
    out, printed = runs[name, convention]
    tables = sorted(p for p in out.glob("*.csv") if p.name != "records.csv")
    assert tables, f"{name}: no table written"
    for path in tables:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
        header = rows[0]
        assert [h for h in header if not _HEADER.match(h)] == [], path.name
        assert all(len(r) == len(header) for r in rows[1:]), path.name
        assert all(h in printed for h in header), f"{path.name}: header not printed"


def _table(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.xdist_group(group("spectrum"))
def test_spectrum_rates_per_second_and_per_rev_are_rices_of_the_closed_form_moments(runs):
    # default gust = the [gust] table's first-order gust, sigma 1 m/s, b = 0.5 per rev, at
    # Omega = 30 rad/s; in azimuth S(nu) = I b^2/(b^2 + nu^2) with I = sigma^2/(pi b). Up
    # to the cutoff W = 5 per rev: m0 = 2 I b atan(W/b), m2 = 2 I b^2 (W - b atan(W/b))
    # (integrals of the rational spectrum); Rice: nu0+ = sqrt(m2/m0)/(2 pi) per rad
    b, sigma, cutoff, omega = 0.5, 1.0, 5.0, 30.0
    intensity = sigma**2 / (math.pi * b)
    m0 = 2 * intensity * b * math.atan(cutoff / b)
    m2 = 2 * intensity * b**2 * (cutoff - b * math.atan(cutoff / b))
    per_rad = math.sqrt(m2 / m0) / (2 * math.pi)
    for convention in CONVENTIONS:
        out, _ = runs["spectrum", convention]
        (row,) = [r for r in _table(out / "spectrum_statistics.csv")
                  if float(r["band limit |nu| [per rev]"]) == cutoff]
        # closed form against the package's quadrature of the same spectrum (1e-6:
        # the moments are integrated numerically to that relative accuracy or better)
        assert float(row["variance [(m/s)^2]"]) == pytest.approx(m0, rel=1e-6)
        assert float(row["zero up-crossings [per rev]"]) == pytest.approx(
            2 * math.pi * per_rad, rel=1e-6)
        assert float(row["zero up-crossings [1/s]"]) == pytest.approx(omega * per_rad, rel=1e-6)


@pytest.mark.xdist_group(group("spectrum-rotating"))
def test_rotating_station_table_holds_its_file_in_each_convention(runs):
    # the one-sided per-Hz PSD at nP is G = 4 pi S_rev / Omega of the two-sided per rev one
    omega = 30.0
    two = _table(runs["spectrum-rotating", "two-sided-rad"][0] / "rotational_sampling.csv")
    one = _table(runs["spectrum-rotating", "one-sided-hz"][0] / "rotational_sampling.csv")
    s = np.array([float(r["rotating PSD, two-sided [(m/s)^2 per (rad/rev)]"]) for r in two])
    g = np.array([float(r["rotating PSD, one-sided [(m/s)^2 per (Hz)]"]) for r in one])
    np.testing.assert_allclose(g, 4 * np.pi * s / omega, rtol=1e-12)
    harmonics = [float(r["harmonic [per rev]"]) for r in one]
    np.testing.assert_allclose(harmonics, [0.5, 1, 2, 3, 4], rtol=1e-12)
    with xr.open_dataset(runs["spectrum-rotating", "one-sided-hz"][0] / "spectrum.nc",
                         engine="h5netcdf") as ds:
        np.testing.assert_allclose(ds["psd_at_harmonics"].values, g, rtol=1e-12)
        # the harmonics are a frequency coordinate: in Hz in the one-sided file
        np.testing.assert_allclose(ds["frequency_harmonic"].values,
                                   np.array(harmonics) * omega / (2 * np.pi), rtol=1e-12)


def test_the_spectrum_command_gust_is_the_gust_tables_default(runs):
    # item 6: one set of gust defaults, those of the [gust] schema (cases/gust.py)
    from rotorrandom.cases.gust import GustCase

    default = GustCase()
    with xr.open_dataset(runs["spectrum", "two-sided-rad"][0] / "spectrum.nc",
                         engine="h5netcdf") as ds:
        assert ds.attrs["model"] == default.spectrum
        assert ds.attrs["gust_model"] == repr(default.build(30.0))
        for key in ("sigma", "scale_length", "airspeed", "bandwidth_per_rev"):
            assert float(ds.attrs[key]) == getattr(default, key), key
    # the rotating station takes the only model a [gust] table allows with sampling
    with xr.open_dataset(runs["spectrum-rotating", "two-sided-rad"][0] / "spectrum.nc",
                         engine="h5netcdf") as ds:
        assert ds.attrs["model"] == "von-karman"
        assert float(ds.attrs["scale_length"]) == default.scale_length
    help_text = CliRunner().invoke(main, ["spectrum", "--help"]).output
    assert f"default: {default.scale_length}" in " ".join(help_text.split())


@pytest.mark.xdist_group(group("figure2"))
def test_advance_ratio_sweep_figure_keeps_its_boundary_labels_inside_a_log_axis(runs):
    from rotorrandom.plotting.flapping import advance_ratio_sweep
    from rotorrandom.results import load_dataset

    sweep = load_dataset(runs["figure2", "two-sided-rad"][0] / "advance_ratio_sweep.nc")
    fig = advance_ratio_sweep(sweep)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    fig.canvas.draw()
    box = ax.get_window_extent()
    labels = [t for t in ax.texts if t.get_text().startswith("boundary")]
    assert len(labels) == sweep.sizes["equation"]
    for text, label in zip(labels, sweep["equation"].values, strict=True):
        assert label.split(",")[0] in text.get_text()
        extent = text.get_window_extent()
        inside = (box.x0 <= extent.x0, extent.x1 <= box.x1, box.y0 <= extent.y0,
                  extent.y1 <= box.y1)
        assert all(inside), (text.get_text(), inside)
    # every boundary is inside the x range drawn
    assert ax.get_xlim()[1] > float(sweep["stability_boundary"].max())


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_figure2_states_its_unit_input_and_its_axes_units(convention):
    from rotorrandom.flapping.figure2 import figure2_dataset
    from rotorrandom.plotting.flapping import figure2
    from rotorrandom.spectra.conventions import apply_psd_convention

    ds = apply_psd_convention(figure2_dataset(np.linspace(0, 2.5, 11), simulation=False),
                              convention)
    fig = figure2(ds)
    title = fig.get_suptitle()
    assert "S_alpha(0) = 1 rad^2 per (rad/rev)" in title
    unit = "rad/rev" if convention == "two-sided-rad" else "cycles/rev"
    for ax in fig.axes:
        assert f"[rad^2 per ({unit})]" in ax.get_ylabel()
    assert "[per rev]" in fig.axes[-1].get_xlabel() or "[cycles/rev]" in fig.axes[-1].get_xlabel()
