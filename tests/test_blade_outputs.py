"""Outputs of the blade commands (issue 16, items 1-2): PSD conventions, units, rates.

``bending`` in forward flight, ``fatigue``, ``manoeuvre``, ``modes`` and
``approximations`` run through click's ``CliRunner`` with small settings (4
elements, a 2 s manoeuvre); the commands that write spectra run twice, with
``--psd-convention two-sided-rad`` and with the default, ``one-sided-hz``. These are
the runs of tests/test_outputs.py (the same arguments), run once a session
(tests/commands.py). Checked against independent facts, not stored numbers:

- the variance of every spectrum is the same in both files: the one-sided
  spectrum integrated over Hz (trapezoid) against the two-sided one integrated
  over omega, twice the half-line integral when its grid starts at or above 0
  (an even spectrum), to 1e-12 relative (the conversion is a scaling of the
  values and of the grid, so only rounding separates the two trapezoid sums);
- every variable and coordinate has a ``units`` attribute UDUNITS-2 parses
  (``cf_units``), and the file says which convention it holds;
- every CSV column header is ``name [unit]``;
- a rate given per second and per rev: per rev / per s = 2 pi / Omega, with
  Omega the rotor speed the NetCDF file records (1e-12: both columns are written
  with full precision from the same number).
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import cf_units
import numpy as np
import pytest
import xarray as xr

from commands import RUNS as COMMANDS
from commands import Lazy, group, grouped, inputs, run_command, shared_root

# name -> (the run of tests/test_outputs.py, NetCDF file written, writes spectra)
RUNS: dict[str, tuple[list[str], str, bool]] = {
    "bending-flight": (COMMANDS["bending-flight"], "forward_flight.nc", True),
    "fatigue": (COMMANDS["fatigue"], "fatigue.nc", True),
    "manoeuvre": (COMMANDS["manoeuvre"], "manoeuvre.nc", True),
    "modes": (COMMANDS["modes"], "modes.nc", False),
    "approximations": (COMMANDS["approximations"], "approximations.nc", False),
}
CONVENTIONS = ("two-sided-rad", "one-sided-hz")
HEADER = re.compile(r"^(?P<name>.+) \[(?P<unit>[^\]]+)\]$")


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[tuple[str, str], tuple[Path, str]]:
    """(name, convention) -> (output folder, console output), run when first asked for.

    One-sided per Hz is the default convention: those runs pass no ``--psd-convention``.
    """
    root = shared_root(tmp_path_factory)

    def make(key):
        name, convention = key
        flag = ["--psd-convention", convention] if convention == "two-sided-rad" else []
        run = run_command(root, RUNS[name][0] + flag, inputs())
        return run.out, run.output

    return Lazy(make)


def _open(runs, name, convention=None) -> xr.Dataset:
    out, _ = runs[(name, convention)]
    return xr.load_dataset(out / RUNS[name][1], engine="h5netcdf")


def _spectra(ds: xr.Dataset, sides: str) -> list[str]:
    return [n for n in ds.data_vars if ds[n].attrs.get("sides") == sides]


def _frequency_dim(da: xr.DataArray) -> str:
    (dim,) = [d for d in da.dims if "frequency_unit" in da[d].attrs]
    return str(dim)


def _variance(da: xr.DataArray) -> np.ndarray:
    """Trapezoid integral over the frequency coordinate; twice on a half-line two-sided grid."""
    dim = _frequency_dim(da)
    x = da[dim].values
    integral = np.trapezoid(da.values, x, axis=da.dims.index(dim))
    if da.attrs["sides"] == "two" and x.min() >= 0:
        integral = 2 * integral  # an even spectrum held on omega >= 0 only
    return integral


SPECTRAL = [n for n, (_, _, spectral) in RUNS.items() if spectral]
#: every (name, convention) run, each with its run's xdist_group
KEYS = [pytest.param((n, c), marks=pytest.mark.xdist_group(group(n)), id=f"{n}-{c}")
        for n in RUNS for c in (CONVENTIONS if RUNS[n][2] else (None,))]


@pytest.mark.parametrize("name", grouped(SPECTRAL))
def test_one_sided_file_has_the_variance_of_the_two_sided_file(runs, name):
    two, one = _open(runs, name, "two-sided-rad"), _open(runs, name, "one-sided-hz")
    assert two.attrs["psd_convention"] == "two-sided-rad"
    assert one.attrs["psd_convention"] == "one-sided-hz"
    names = _spectra(two, "two")
    assert names, f"{name}: no two-sided spectrum in the file"
    assert _spectra(one, "one") == names
    assert _spectra(one, "two") == []
    for var in names:
        g, s = one[var], two[var]
        assert "frequency" in _frequency_dim(g)
        assert g[_frequency_dim(g)].attrs["units"] == "Hz"
        assert g.attrs["units"].endswith("/Hz")
        assert g.attrs["quantity_unit"] == s.attrs["quantity_unit"]
        np.testing.assert_allclose(_variance(g), _variance(s), rtol=1e-12, atol=0,
                                   err_msg=f"{name}: {var}")


@pytest.mark.parametrize("key", KEYS)
def test_units_on_every_variable_and_coordinate(runs, key):
    ds = _open(runs, *key)
    for var_name, var in ds.variables.items():
        if var.dtype.kind in "OSU":
            continue  # labels (estimate, approximation) have no unit
        if "no UDUNITS form" in var.attrs.get("long_name", ""):
            continue  # mass-normalised mode shapes (kg^-1/2)
        unit = var.attrs.get("units")
        assert unit is not None, f"{key}: {var_name} has no units"
        cf_units.Unit(str(unit))  # raises ValueError when UDUNITS-2 cannot parse it


def _csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open(newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    return rows[0], rows[1:]


@pytest.mark.parametrize("key", KEYS)
def test_csv_headers_carry_units_and_rates_agree(runs, key):
    out, _ = runs[key]
    tables = sorted(out.glob("*.csv"))
    assert tables, f"{key}: no table written"
    ds = _open(runs, *key)
    checked = 0
    for path in tables:
        header, rows = _csv(path)
        parsed = [HEADER.match(h) for h in header]
        assert all(parsed), f"{path.name}: a header without [unit]: {header}"
        assert rows, f"{path.name}: no rows"
        columns = {(m["name"], m["unit"]): j for j, m in enumerate(parsed)}
        for (what, unit), j in columns.items():
            if unit != "1/s" or (what, "per rev") not in columns:
                continue
            per_s = np.array([float(r[j]) for r in rows])
            per_rev = np.array([float(r[columns[(what, "per rev")]]) for r in rows])
            omega = float(ds.attrs["rotor_speed"])
            np.testing.assert_allclose(per_rev, per_s * 2 * np.pi / omega, rtol=1e-12,
                                       err_msg=f"{path.name}: {what}")
            checked += 1
    if key[0] in ("bending-flight", "fatigue"):
        assert checked >= 1, f"{key}: no rate given per s and per rev"


@pytest.mark.xdist_group(group("modes"))
def test_modes_prints_lengths_with_units(runs):
    _, output = runs[("modes", None)]
    assert "R = 8.53 m, hub radius 0.305 m" in output


@pytest.mark.xdist_group(group("approximations"))
def test_approximations_table_has_numbers_not_pairs(runs):
    out, output = runs[("approximations", None)]
    header, rows = _csv(out / "approximations.csv")
    assert header[:2] == ["approximation [-]", "Lock number [1]"]
    ds = _open(runs, "approximations")
    assert len(rows) == ds.sizes["approximation"] * ds.sizes["lock_number"]
    for row in rows:
        [float(v) for v in row[1:]]  # every value a number (no "a / b" strings)
    assert "1 mode" in {r[0] for r in rows}
    assert "1 modes" not in output
    # the file's numbers, unrounded: the first row is the first approximation, first gamma
    first = ds.isel(approximation=0, lock_number=0)
    assert float(rows[0][2]) == float(first["max_deflection_error"])


@pytest.mark.xdist_group(group("bending-flight"))
def test_psd_figures_in_both_conventions_keep_the_log_axis_on_the_data(runs):
    """The hinge joint (zero moment) asked for does not stretch the axis to 1e-300."""
    from rotorrandom.plotting.forward_flight import psd_at_joints

    for convention in CONVENTIONS:
        ds = _open(runs, "bending-flight", convention)
        hinge = float(ds["joint"][0])
        assert float(np.abs(ds["stress_psd"].sel(joint=hinge)).max()) == 0.0
        fig = psd_at_joints(ds, radii=[hinge, float(ds["joint"][-1])])
        for ax in fig.axes[:2]:
            low, high = ax.get_ylim()
            assert np.log10(high / low) <= 8.5  # limit_decades: 8 decades below the top
        xlabel = fig.axes[1].get_xlabel()
        assert ("[Hz]" in xlabel) == (convention == "one-sided-hz")


@pytest.mark.xdist_group(group("fatigue"))
def test_fatigue_shares_do_not_depend_on_the_convention(runs):
    """Share of variance per Hz = share per rad/rev x 2 pi / Omega, on the same frequencies.

    psd_sensitivity builds the share from each file's own spectrum (two-sided per
    rad/rev counted twice on the half line; one-sided per Hz); the share of a band
    is a property of the process, so the densities differ only by d omega_rev / d f.
    """
    from rotorrandom.plotting.fatigue import psd_sensitivity

    shares = {}
    for convention in CONVENTIONS:
        ds = _open(runs, "fatigue", convention)
        variance_line = psd_sensitivity(ds).axes[1].get_lines()[0]
        shares[convention] = np.asarray(variance_line.get_ydata())
    omega = float(_open(runs, "fatigue", "two-sided-rad").attrs["rotor_speed"])
    np.testing.assert_allclose(shares["one-sided-hz"],
                               shares["two-sided-rad"] * 2 * np.pi / omega, rtol=1e-12)


def _titles(fig) -> str:
    texts = [fig._suptitle.get_text()] if fig._suptitle is not None else []
    return "\n".join(texts + [ax.get_title() for ax in fig.axes])


def test_every_figure_names_the_blade_and_the_gust(runs):
    from rotorrandom.plotting import bending, fatigue, forward_flight, manoeuvre, modes

    figures = {
        ("bending-flight", "one-sided-hz"): [
            forward_flight.rms_disk, forward_flight.rms_along_blade,
            forward_flight.rms_against_azimuth, forward_flight.psd_at_joints,
            forward_flight.crossing_rates],
        ("fatigue", "one-sided-hz"): [fatigue.damage_along_span, fatigue.psd_sensitivity,
                                      fatigue.extreme_distribution],
        ("manoeuvre", "one-sided-hz"): [manoeuvre.variance_history,
                                        manoeuvre.evolutionary_figure,
                                        manoeuvre.estimate_figure],
        ("approximations", None): [bending.approximation_errors],
        ("modes", None): [modes.mode_shapes, modes.fan_diagram],
    }
    for key, draws in figures.items():
        ds = _open(runs, *key)
        for draw in draws:
            text = _titles(draw(ds))
            assert ds.attrs["blade"] in text, (key, draw.__name__, text)
            if "gust_spectrum" in ds.attrs:
                assert f"gust {ds.attrs['gust_spectrum']}" in text, (key, draw.__name__, text)
