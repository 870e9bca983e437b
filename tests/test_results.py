"""NetCDF results: round trip (real and complex) and atomic writes."""

import numpy as np
import pytest
import xarray as xr

from rotorrandom.results import atomic_path, load_dataset, save_dataset, save_figure


def test_round_trip_real_and_complex(tmp_path):
    omega = np.linspace(0, 2, 5)
    ds = xr.Dataset(
        {
            "psd": ("omega", np.arange(5.0), {"sides": "two", "frequency_unit": "per rev"}),
            "csd": ("omega", np.arange(5.0) * (1 + 2j)),
        },
        coords={"omega": omega},
        attrs={"method": "harmonic", "converged": True},
    )
    path = save_dataset(ds, tmp_path / "sub" / "r.nc")
    back = load_dataset(path)
    xr.testing.assert_allclose(back[["psd", "csd"]], ds[["psd", "csd"]])
    assert back.psd.attrs["sides"] == "two"
    assert back.attrs["converged"] == "True"


def test_failed_write_leaves_target_untouched(tmp_path):
    target = tmp_path / "r.nc"
    target.write_text("old")
    def write_then_fail():
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        write_then_fail()
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


def test_save_figure_writes_png(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure()
    fig.subplots().plot([0, 1], [1, 0])
    path = save_figure(fig, tmp_path / "f.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]


# --------------------------------------------------------------------------- provenance
def _tiny() -> xr.Dataset:
    return xr.Dataset({"x": ("t", np.arange(3.0), {"units": "m"})},
                      coords={"t": ("t", np.arange(3.0), {"units": "s"})})


def test_save_dataset_outside_the_cli_has_version_time_and_conventions(tmp_path):
    from rotorrandom import __version__

    ds = _tiny()
    back = load_dataset(save_dataset(ds, tmp_path / "r.nc"))
    assert back.attrs["Conventions"] == "CF-1.10"
    assert back.attrs["rotorrandom_version"] == __version__
    created = np.datetime64(back.attrs["date_created"].removesuffix("Z"))
    assert abs(np.datetime64("now") - created) < np.timedelta64(5, "m")
    assert back.attrs["date_created"].endswith("Z")  # ISO 8601, UTC
    assert back.attrs["history"].endswith("rotorrandom.results.save_dataset")
    assert "command" not in back.attrs
    assert "case" not in back.attrs
    assert ds.attrs == {}  # the caller's Dataset is not changed


def test_provenance_scope_records_the_command_and_the_case_text(tmp_path):
    from rotorrandom.cases.base import read_toml
    from rotorrandom.provenance import provenance_scope

    case = tmp_path / "case.toml"
    case.write_text("# my rotor\n[blade]\nelements = 8\n")
    with provenance_scope(command="rotorrandom bending case.toml"):
        read_toml(case)
        read_toml(case)  # read twice, recorded once
        back = load_dataset(save_dataset(_tiny(), tmp_path / "r.nc"))
    assert back.attrs["command"] == "rotorrandom bending case.toml"
    assert back.attrs["case"] == case.read_text()
    assert back.attrs["case_file"] == str(case.resolve())
    assert back.attrs["history"].endswith(" rotorrandom bending case.toml")
    # outside the scope nothing is recorded any more
    read_toml(case)
    assert "case" not in load_dataset(save_dataset(_tiny(), tmp_path / "s.nc")).attrs


def test_provenance_of_a_later_step_replaces_the_earlier_and_extends_history(tmp_path):
    from rotorrandom.cases.base import read_toml
    from rotorrandom.provenance import provenance_scope

    case = tmp_path / "rig.toml"
    case.write_text("[record]\nrevolutions = 16\n")
    with provenance_scope(command="rotorrandom rig rig.toml"):
        read_toml(case)
        first = load_dataset(save_dataset(_tiny(), tmp_path / "a.nc"))
    with provenance_scope(command="rotorrandom analyze a.nc"):
        second = load_dataset(save_dataset(first, tmp_path / "b.nc"))
    assert "case_file" not in second.attrs  # not the rig's case: analyze read none
    assert "analyze" in second.attrs["case"]
    assert "no case file" in second.attrs["case"]
    lines = second.attrs["history"].splitlines()
    assert [line.split(" ", 1)[1] for line in lines] == [
        "rotorrandom rig rig.toml", "rotorrandom analyze a.nc"]


def test_several_case_files_are_all_recorded(tmp_path):
    from rotorrandom.cases.base import read_toml
    from rotorrandom.provenance import provenance_scope

    paths = [tmp_path / "a.toml", tmp_path / "b.toml"]
    for i, p in enumerate(paths):
        p.write_text(f"x = {i}\n")
    with provenance_scope(command="rotorrandom x"):
        for p in paths:
            read_toml(p)
        back = load_dataset(save_dataset(_tiny(), tmp_path / "r.nc"))
    assert back.attrs["case_file"].splitlines() == [str(p.resolve()) for p in paths]
    assert back.attrs["case"] == "\n".join(
        f"# case file: {p.resolve()}\n{p.read_text()}" for p in paths)


# --------------------------------------------------------------------------- permissions
@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077, 0o002])
def test_written_files_respect_the_umask(tmp_path, mask):
    import os
    import stat

    from matplotlib.figure import Figure

    fig = Figure()
    fig.subplots().plot([0, 1])
    old = os.umask(mask)
    try:
        save_dataset(_tiny(), tmp_path / "r.nc")
        save_figure(fig, tmp_path / "f.png")
        with atomic_path(tmp_path / "t.txt") as tmp:
            tmp.write_text("text")
        save_dataset(_tiny(), tmp_path / "r.nc")  # overwriting keeps the rule
    finally:
        os.umask(old)
    assert os.umask(old) == old  # the umask itself is left as it was
    for name in ("r.nc", "f.png", "t.txt"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~mask, name


def test_umask_is_read_without_proc_too(monkeypatch):
    import builtins
    import os

    from rotorrandom import results

    real_open = builtins.open

    def no_proc(path, *args, **kwargs):
        if str(path).startswith("/proc"):
            raise OSError("no /proc here")
        return real_open(path, *args, **kwargs)

    old = os.umask(0o027)
    try:
        with_proc = results._umask()
        monkeypatch.setattr(builtins, "open", no_proc)
        assert results._umask() == with_proc == 0o027
        assert os.umask(0o027) == 0o027  # and it is left unchanged
    finally:
        os.umask(old)
