"""Every file a command writes: provenance, CF units, permissions, CSV, summary page.

Each command runs once (small settings) through click's ``CliRunner`` under
umask 022 (issue 10, item 6; issue 16), when a test first asks for it, and only once
in a session (tests/commands.py: tests/test_flapping_outputs.py and
tests/test_blade_outputs.py read the same runs); each command's tests carry its
``xdist_group``, so that ``make test`` spreads the commands over its workers:

- every ``.nc`` it wrote is opened with xarray and checked for ``Conventions``,
  the provenance attributes, a ``units`` attribute that UDUNITS-2 (``cf_units``)
  parses on every coordinate and variable, and mode 0644;
- a command that writes spectra (one-sided per Hz by default) runs a second time
  with ``--psd-convention two-sided-rad``: each one-sided spectrum integrates over
  its cyclic frequency to the variance of the two-sided one over omega (1e-12: the
  same trapezoid sums, scaled by 4 pi / 2 pi), keeps its quantity unit, and the
  file says its convention;
- every CSV has ``name [unit]`` on every column;
- its ``summary.html`` is static (no script, no network address), links only
  files that exist, lists every NetCDF variable with its unit, renders in
  headless Chromium with every image loaded, and its screenshot is not blank.

Written against the command-line interface only (names and options).
"""

from __future__ import annotations

import csv
import re
import shlex
import stat
from pathlib import Path

import cf_units
import numpy as np
import pytest
import xarray as xr

from commands import RUNS, Lazy, grouped, inputs, run_command, shared_root
from rotorrandom import __version__

# commands whose inputs are a case file (packaged by default, or given)
# (analyze reads a case only with --case: the rig's record carries the rotor's values)
WITH_CASE = {"modes", "bending", "bending-flight", "approximations", "rig", "sweep", "manoeuvre",
             "fatigue", "sweep-bending", "simulate", "trim"}
# commands that write spectra (one-sided per Hz by default, issue 25), run again with
# --psd-convention two-sided-rad, the package's own
ONE_SIDED = ["spectrum", "spectrum-rotating", "figure2", "bending", "bending-flight", "rig",
             "analyze", "manoeuvre", "sweep", "fatigue"]


@pytest.fixture(scope="module")
def outputs(tmp_path_factory) -> dict[str, tuple[list[str], Path]]:
    """name (or name-two-sided) -> (arguments, output folder), each run when first asked for.

    The two-sided runs are the same with ``--psd-convention two-sided-rad``.
    """
    root = shared_root(tmp_path_factory)

    def make(name):
        base = name.removesuffix("-two-sided")
        template = RUNS[base] + (["--psd-convention", "two-sided-rad"] if base != name else [])
        rig = {"rig": run_command(root, RUNS["rig"]).out} if base == "analyze" else {}
        run = run_command(root, template, inputs(), **rig)
        return run.args, run.out

    return Lazy(make)


def _datasets(outputs, name):
    args, out = outputs[name]
    files = sorted(out.rglob("*.nc"))
    assert files, f"{name} wrote no NetCDF file"
    for path in files:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            yield args, path, ds


def _parses(unit: str) -> bool:
    try:
        cf_units.Unit(unit)
    except ValueError:
        return False
    return True


@pytest.mark.parametrize("name", grouped(RUNS))
def test_provenance_attributes(outputs, name):
    for args, path, ds in _datasets(outputs, name):
        attrs = ds.attrs
        assert attrs["Conventions"] == "CF-1.10", path
        assert attrs["rotorrandom_version"] == __version__
        assert attrs["command"] == shlex.join(["rotorrandom", *args])
        created = np.datetime64(attrs["date_created"].removesuffix("Z"))
        assert abs(np.datetime64("now") - created) < np.timedelta64(15, "m")
        assert attrs["history"].splitlines()[-1] == f"{attrs['date_created']} {attrs['command']}"
        if name in WITH_CASE:
            case_file = Path(attrs["case_file"].splitlines()[0])
            assert case_file.is_file()
            assert attrs["case"].startswith(("# case file:", case_file.read_text()))
        else:
            assert "case_file" not in attrs
            assert attrs["command"] in attrs["case"]


@pytest.mark.parametrize("name", grouped(RUNS))
def test_units_on_every_coordinate_and_variable(outputs, name):
    for _, path, ds in _datasets(outputs, name):
        for var_name, var in ds.variables.items():
            if var.dtype.kind in "OSU":
                continue  # labels (method, channel, status ...) have no unit
            if "no UDUNITS form" in var.attrs.get("long_name", ""):
                # mass-normalised mode shapes (kg^-1/2): UDUNITS has no fractional powers
                assert "units" not in var.attrs
                continue
            unit = var.attrs.get("units")
            assert unit is not None, f"{path.name}: {var_name} has no units"
            assert _parses(str(unit)), f"{path.name}: {var_name} units {unit!r} (UDUNITS-2)"


@pytest.mark.parametrize("name", grouped(RUNS))
def test_files_respect_the_umask(outputs, name):
    files = [p for p in outputs[name][1].rglob("*") if p.is_file()]
    assert files
    for path in files:
        assert stat.S_IMODE(path.stat().st_mode) == 0o644, path


# ------------------------------------------------------------- the unit builder itself
QUANTITIES = ["rad", "m", "N m", "Pa", "m/s", "1", "kg m-3"]
FREQUENCIES = ["rad/s", "per rev", "Hz", "cycles/rev"]


@pytest.mark.parametrize("frequency_unit", FREQUENCIES)
@pytest.mark.parametrize("quantity", QUANTITIES)
def test_a_spectrum_integrated_over_its_frequency_is_the_quantity_squared(quantity,
                                                                          frequency_unit):
    from rotorrandom import units

    density = cf_units.Unit(units.spectrum(quantity, frequency_unit))
    axis = cf_units.Unit(units.frequency(frequency_unit))
    squared = cf_units.Unit(units.power(quantity, 2))
    assert (density * axis).convert(1.0, squared) == pytest.approx(1.0)
    # the moments m_k carry the frequency to the k-th power; rates are per unit time
    for k in (0, 1, 2, 4):
        moment = cf_units.Unit(units.moment(quantity, frequency_unit, k))
        assert moment.convert(1.0, squared * axis**k) == pytest.approx(1.0)
    rate = cf_units.Unit(units.rate(frequency_unit))
    assert (rate * cf_units.Unit(units.time(frequency_unit))).is_dimensionless()


def test_per_rev_is_dimensionless_and_rad_per_second_keeps_its_radian():
    from rotorrandom import units

    assert units.frequency("per rev") == "1"  # rad per rad of azimuth
    assert cf_units.Unit(units.frequency("rad/s")).definition == "s-1.rad"
    assert units.spectrum("rad", "per rev") == "rad2"
    assert units.spectrum_label("rad", "per rev") == "rad^2 per (rad/rev)"
    attrs = units.frequency_attrs("per rev")
    assert attrs["frequency_unit"] == "per rev"
    assert "per rev" in attrs["long_name"]
    with pytest.raises(ValueError, match="frequency_unit = 'rpm'"):
        units.frequency("rpm")


# ------------------------------------------------------------- PSD conventions (issue 16)
def _two_sided(ds: xr.Dataset) -> list[str]:
    return [str(n) for n in ds.data_vars if ds[n].attrs.get("sides") == "two"]


@pytest.mark.parametrize("name", grouped(RUNS))
def test_every_command_writing_spectra_offers_both_conventions(outputs, name):
    """Every command that writes spectra takes --psd-convention, and writes them one-sided
    per Hz by default (the field's convention, issue 25); the sweep's point files keep
    the package's two-sided one (any run resumes them)."""
    spectra = [(path, ds[n].attrs["sides"]) for _, path, ds in _datasets(outputs, name)
               for n in ds.data_vars if "sides" in ds[n].attrs] if list(
        outputs[name][1].rglob("*.nc")) else []
    assert not spectra or name in ONE_SIDED, f"{name} writes spectra"
    assert all(sides == "one" for path, sides in spectra if path.parent.name != "points")


def _variance(da: xr.DataArray, dim: str) -> np.ndarray:
    """Trapezoid variance of a spectrum on its grid: both half-lines if it holds them."""
    values = np.real(da.transpose(dim, ...).values)
    x = da[dim].values
    if x.min() < 0 or da.attrs.get("sides") == "one":
        return np.trapezoid(values, x, axis=0)
    return 2.0 * np.trapezoid(values, x, axis=0)  # an even spectrum given on omega >= 0


@pytest.mark.parametrize("name", grouped(ONE_SIDED))
def test_one_sided_output_keeps_the_variance_and_the_quantity_unit(outputs, name):
    from rotorrandom.spectra.conventions import quantity_unit

    _, two_out = outputs[f"{name}-two-sided"]
    _, one_out = outputs[name]
    compared = 0
    for path in sorted(two_out.rglob("*.nc")):
        if path.parent.name == "points" and name == "sweep":
            continue  # the sweep store's point files: two-sided whatever the run's convention
        with xr.open_dataset(path, engine="h5netcdf") as two, xr.open_dataset(
                one_out / path.relative_to(two_out), engine="h5netcdf") as one:
            assert one.attrs["psd_convention"] == "one-sided-hz", path.name
            for var in _two_sided(two):
                g = one[var]
                assert g.attrs["sides"] == "one", (path.name, var)
                assert quantity_unit(g) == quantity_unit(two[var]), (path.name, var)
                assert _parses(g.attrs["units"]), g.attrs["units"]
                fdim = next(d for d in g.dims if "frequency_unit" in one[d].attrs)
                odim = next(d for d in two[var].dims if d not in g.dims)
                assert one[fdim].attrs["frequency_unit"] in ("Hz", "cycles/rev")
                want, got = _variance(two[var], odim), _variance(g, fdim)
                finite = np.isfinite(want)
                scale = np.max(np.abs(want[finite]), initial=0.0)
                if scale == 0:
                    continue
                # the same trapezoid sums, scaled by 4 pi over 2 pi: rounding only
                np.testing.assert_allclose(got[finite], want[finite], rtol=1e-12,
                                           atol=1e-12 * scale, err_msg=f"{path.name}: {var}")
                compared += 1
    assert compared, f"{name}: no spectrum compared"


# ------------------------------------------------------------- CSV tables (issue 16)
_HEADER = re.compile(r"^.+ \[[^\[\]]+\]$")


@pytest.mark.parametrize("name", grouped(RUNS))
def test_every_csv_column_carries_a_unit(outputs, name):
    for path in sorted(outputs[name][1].rglob("*.csv")):
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
        assert rows, path
        header = rows[0]
        if path.name == "records.csv":  # the rig's record: its own documented format
            continue
        bad = [h for h in header if not _HEADER.match(h)]
        assert not bad, f"{path.name}: columns without [unit]: {bad}"
        assert all(len(r) == len(header) for r in rows[1:]), path.name


# ------------------------------------------------------------- summary page (issue 16)
@pytest.mark.parametrize("name", grouped(RUNS))
def test_summary_page_is_static_and_links_only_its_files(outputs, name):
    out = outputs[name][1]
    page = out / "summary.html"
    assert page.is_file(), f"{name} wrote no summary.html"
    text = page.read_text(encoding="utf-8")
    assert "<script" not in text.lower()
    assert not re.search(r"(src|href)=\"(https?:)?//", text), "a network address"
    for link in re.findall(r'(?:src|href)="([^"]+)"', text):
        assert (out / link).is_file(), f"{name}: {link} linked but missing"
    pngs = {p.relative_to(out).as_posix() for p in out.rglob("*.png")}
    assert pngs <= set(re.findall(r'<img src="([^"]+)"', text)), "a figure not shown"
    for _, path, ds in _datasets(outputs, name) if list(out.rglob("*.nc")) else ():
        if "/" in path.relative_to(out).as_posix():
            continue  # a sweep's point files: listed, not described
        for var in [*ds.coords, *ds.data_vars]:
            unit = ds[var].attrs.get("units")
            if unit is not None:
                assert f"<td>{var}</td>" in text, f"{path.name}: {var} not on the page"


@pytest.mark.parametrize("name", grouped(RUNS))
def test_summary_page_renders_in_chromium_with_every_image(outputs, name, tmp_path):
    from browser import render, screenshot

    out = outputs[name][1]
    page = out / "summary.html"
    seen = render(page)
    assert seen.broken == [], f"images that did not load: {seen.broken}"
    assert seen.images == len(list(out.rglob("*.png")))
    shot = screenshot(page, tmp_path / "shot.png")
    rgb = shot[..., :3]
    # share of pixels that are not near white: a blank page has none (tests/test_summary.py
    # measures < 0.1 %), a page of tables and figures several percent; 2 % and a pixel
    # spread of 0.05 leave a wide margin on both sides
    ink = np.mean(np.any(rgb < 0.8, axis=-1))
    assert ink > 0.02, f"the screenshot is blank ({ink:.3%} ink)"
    assert float(rgb.std()) > 0.05
