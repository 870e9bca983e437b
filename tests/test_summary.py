"""Tables with units and the run summary page (commands/output.py, commands/summary.py).

The page of every command is rendered in Chromium by tests/test_outputs.py; here
the pieces: a table's console text, CSV and HTML keep its units; the page is
static, escapes what it shows and names each NetCDF variable with its unit.
"""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
import xarray as xr

from rotorrandom.commands.output import Column, Table, rate_columns
from rotorrandom.commands.summary import summary_html
from rotorrandom.provenance import provenance_scope
from rotorrandom.results import save_dataset

TABLE = Table("rms", "RMS <along> the blade",
              [Column("radius", "m", ".3f"), Column("RMS stress", "Pa", ".4g"),
               *rate_columns("zero up-crossings")],
              [(1.5, 2.5e5, 6.0, 6.0 * 2 * np.pi / 23.1), (3.0, float("nan"), 0.0, 0.0)],
              notes=["exact: periodic Lyapunov"])


def test_console_table_has_a_unit_on_every_column():
    header = TABLE.text().splitlines()[1]
    for column in TABLE.columns:
        assert f"{column.name} [{column.unit}]" in header
    assert "nan" in TABLE.text()


def test_csv_round_trips_at_full_precision():
    rows = list(csv.reader(io.StringIO(TABLE.csv())))
    assert rows[0] == ["radius [m]", "RMS stress [Pa]", "zero up-crossings [1/s]",
                       "zero up-crossings [per rev]"]
    assert float(rows[1][3]) == 6.0 * 2 * np.pi / 23.1  # repr: no digits lost
    assert rows[2][1] == "nan"


def test_a_column_without_unit_or_a_short_row_is_refused():
    with pytest.raises(ValueError, match="a unit is required"):
        Column("stress", "")
    with pytest.raises(ValueError, match="row 0: 1 values for 2 columns"):
        Table("t", "t", [Column("a", "m"), Column("b", "m")], [(1.0,)])
    with pytest.raises(ValueError, match="table name"):
        Table("Bad Name", "t", [Column("a", "m")], [])


def test_page_is_static_escaped_and_lists_units(tmp_path):
    ds = xr.Dataset({"rms_stress": ("joint", [1.0, 2.0], {"units": "Pa", "long_name": "RMS"})},
                    coords={"joint": ("joint", [0.3, 4.0], {"units": "m"})})
    with provenance_scope("rotorrandom bending --out x"):
        save_dataset(ds, tmp_path / "bending.nc")
    (tmp_path / "rms.csv").write_text(TABLE.csv())
    (tmp_path / ".hidden").write_text("staging leftovers are not listed")
    text = summary_html(tmp_path, command="rotorrandom bending --out 'a<b'", cases={},
                        tables=[TABLE])
    assert "<script" not in text
    assert "http" not in text.replace("http-equiv", "")
    assert "RMS &lt;along&gt; the blade" in text
    assert "a&lt;b" in text
    assert '<a href="rms.csv">rms.csv</a>' in text
    assert "<td>rms_stress</td>" in text
    assert "<td>Pa</td>" in text
    assert "<td>m</td>" in text
    assert ".hidden" not in text
    assert "No case file" in text
    assert "@media print" in text


def test_the_browser_probe_sees_a_missing_image_and_a_blank_page(tmp_path):
    """The checks of tests/test_outputs.py can fail: a broken image and a blank page."""
    from browser import render, screenshot

    page = tmp_path / "page.html"
    page.write_text('<!DOCTYPE html><html><body><img src="missing.png"></body></html>')
    seen = render(page)
    assert seen.images == 1
    assert seen.broken == ["missing.png"]
    blank = tmp_path / "blank.html"
    blank.write_text("<!DOCTYPE html><html><body></body></html>")
    shot = screenshot(blank, tmp_path / "blank.png", width=400, height=300)
    assert np.mean(np.any(shot[..., :3] < 0.8, axis=-1)) < 0.001
