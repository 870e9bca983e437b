"""Sweeps: validation, stable point keys, the store, resume after SIGKILL, dask workers."""

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from rotorrandom.errors import CaseError
from rotorrandom.flapping import FlappingEquation, flapping_variance
from rotorrandom.provenance import PROVENANCE_KEYS
from rotorrandom.results import load_dataset
from rotorrandom.spectra import FirstOrder
from rotorrandom.sweep import SweepDefinition, load_sweep, point_key, run_sweep

# A trivial model registered by a plugin module, as a user would add one. It
# can sleep (to be killed mid-sweep), fail (error records) and, on a dask
# worker, kill its own process once (worker death and retry).
PLUGIN = '''
import os, time
import numpy as np, xarray as xr
from pydantic import Field
from rotorrandom.cases import CaseModel
from rotorrandom.sweep import register_model

class Quadratic(CaseModel):
    a: float
    b: float = 1.0
    delay: float = Field(default=0.0, ge=0)
    die_once: str = ""
    die_always: bool = False

@register_model("quadratic", Quadratic)
def quadratic(p):
    if p.die_always:
        os._exit(1)
    if p.die_once and not os.path.exists(p.die_once):
        open(p.die_once, "w").close()
        os._exit(1)
    time.sleep(p.delay)
    if p.a < 0:
        raise ValueError(f"a = {p.a} is negative")
    x = np.linspace(0.0, 1.0, 5)
    return xr.Dataset({"y": ("x", p.a * x**2 + p.b), "total": ((), p.a + p.b)}, coords={"x": x})
'''


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "sweep_test_models.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(folder))
    # workers and subprocesses find the module through the environment
    path = os.pathsep.join([str(folder), os.environ.get("PYTHONPATH", "")])
    monkeypatch.setenv("PYTHONPATH", path)
    return folder


def sweep_text(a=(1.0, 2.0, -1.0), b=(0.0, 1.0), **fixed):
    fixed_lines = "\n".join(f"{k} = {v!r}" for k, v in fixed.items())
    return textwrap.dedent(f"""\
        [sweep]
        model = "quadratic"
        imports = ["sweep_test_models"]
        [grid]
        a = {list(a)!r}
        b = {list(b)!r}
        [fixed]
        """) + fixed_lines + "\n"


def write_sweep(folder, text):
    path = Path(folder) / "sweep.toml"
    path.write_text(text)
    return path


def test_point_key_is_canonical_and_process_independent(plugin, tmp_path):
    sweep = load_sweep(write_sweep(tmp_path, sweep_text()), allow_imports=True)
    first = sweep.points[0]
    assert first.parameters == {"a": 1.0, "b": 0.0, "delay": 0.0, "die_once": "",
                                "die_always": False}
    # key order and defaults written out do not change the key
    assert point_key("quadratic", dict(reversed(first.parameters.items()))) == first.key
    explicit = load_sweep(write_sweep(tmp_path, sweep_text(delay=0.0)), allow_imports=True)
    assert [p.key for p in explicit.points] == [p.key for p in sweep.points]
    # same key in a fresh interpreter with another hash seed
    code = ("from rotorrandom.sweep import point_key; "
            f"print(point_key('quadratic', {first.parameters!r}))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env=env)
    assert out.stdout.strip() == first.key
    assert len({p.key for p in sweep.points}) == len(sweep.points) == 6


def test_bad_sweep_files_name_key_value_and_allowed(plugin, tmp_path):
    # unknown model: lists the registered ones
    bad_model = sweep_text().replace('model = "quadratic"', 'model = "quadratik"')
    with pytest.raises(CaseError, match=r"quadratik.*did you mean 'quadratic'"):
        load_sweep(write_sweep(tmp_path, bad_model), allow_imports=True)
    # unknown parameter: the model schema suggests the nearest key
    with pytest.raises(CaseError, match=r"dealy: unknown key \(did you mean 'delay'\?\)"):
        load_sweep(write_sweep(tmp_path, sweep_text(dealy=1.0)), allow_imports=True)
    # bad value: key, value and the rule
    with pytest.raises(CaseError, match=r"delay = -1.0: .*greater than or equal to 0"):
        load_sweep(write_sweep(tmp_path, sweep_text(delay=-1.0)), allow_imports=True)
    # a key in both [grid] and [fixed]
    with pytest.raises(CaseError, match="keys in both"):
        load_sweep(write_sweep(tmp_path, sweep_text(b=(2.0,)) + "a = 0.5\n"), allow_imports=True)
    with pytest.raises(CaseError, match="repeats"):
        load_sweep(write_sweep(tmp_path, sweep_text(a=(1.0, 1.0))), allow_imports=True)


def test_misspelt_or_unknown_table_is_refused_with_the_nearest_one(plugin, tmp_path):
    misspelt = sweep_text().replace("[grid]", "[grd]")
    with pytest.raises(CaseError, match=r"\[grd\]: unknown table \(did you mean \[grid\]\?\)"):
        load_sweep(write_sweep(tmp_path, misspelt), allow_imports=True)
    unknown = sweep_text() + "[output]\nfolder = 'x'\n"
    with pytest.raises(CaseError, match=r"\[output\]: unknown table; valid tables: sweep, grid"):
        load_sweep(write_sweep(tmp_path, unknown), allow_imports=True)


def _flapping_file(grid: str) -> dict:
    return {"sweep": {"model": "flapping"}, "grid": grid,
            "fixed": {"advance_ratio": 0.1, "bandwidth": 0.5}}


def test_grid_values_equal_after_validation_are_refused():
    # 4 and 4.0 are one Lock number: the second point would overwrite the first
    with pytest.raises(CaseError, match=r"grid\.lock_number = \[4, 4\.0\]: repeats a value"):
        SweepDefinition.from_dict(_flapping_file({"lock_number": [4, 4.0]}))
    # distinct values pass, and an int is a float
    sweep = SweepDefinition.from_dict(_flapping_file({"lock_number": [4, 8.0]}))
    assert [p.parameters["lock_number"] for p in sweep.points] == [4.0, 8.0]


def test_flapping_point_limits_are_the_rotor_quantities():
    # a bool is not a Lock number; the limits are LOCK_NUMBER, ADVANCE_RATIO, BANDWIDTH
    with pytest.raises(CaseError, match=r"lock_number = True"):
        SweepDefinition.from_dict(_flapping_file({"lock_number": [True]}))
    with pytest.raises(CaseError, match=r"lock_number = 1e\+300: allowed is a finite number in "
                                        r"\(0, 100\]"):
        SweepDefinition.from_dict(_flapping_file({"lock_number": [1e300]}))
    with pytest.raises(CaseError, match=r"advance_ratio = 11\.0: allowed is"):
        SweepDefinition.from_dict({**_flapping_file({"lock_number": [4.0]}),
                                   "fixed": {"advance_ratio": 11.0, "bandwidth": 0.5}})
    with pytest.raises(CaseError, match=r"bandwidth = 0\.0: allowed is a finite number > 0"):
        SweepDefinition.from_dict({**_flapping_file({"lock_number": [4.0]}),
                                   "fixed": {"advance_ratio": 0.1, "bandwidth": 0.0}})
    with pytest.raises(CaseError, match=r"method = 'lyapunov'"):
        SweepDefinition.from_dict(_flapping_file({"lock_number": [4.0], "method": ["lyapunov"]}))


def test_store_resume_and_error_records(plugin, tmp_path):
    sweep = load_sweep(write_sweep(tmp_path, sweep_text()), allow_imports=True)
    out = tmp_path / "store"
    run = run_sweep(sweep, out, workers=0)
    assert (run.computed, run.reused, run.failed) == (6, 0, 2)
    combined = run.combined
    assert list(combined.status.sel(a=-1.0).values) == ["error", "error"]
    assert "ValueError: a = -1.0 is negative" in str(combined.error.sel(a=-1.0, b=0.0).values)
    assert bool(combined.y.sel(a=-1.0).isnull().all())
    np.testing.assert_array_equal(combined.total.sel(a=2.0).values, [2.0, 3.0])  # a + b
    # delete two finished points: a rerun computes exactly those, errors are not redone
    for point in sweep.points[:2]:
        (out / "points" / f"{point.key}.nc").unlink()
    again = run_sweep(sweep, out, workers=0)
    assert (again.computed, again.reused) == (2, 4)
    xr.testing.assert_identical(again.combined, combined)
    assert run_sweep(sweep, out, workers=0, retry_errors=True).computed == 2
    # a store made by another sweep is refused
    other = load_sweep(write_sweep(tmp_path, sweep_text(a=(5.0,))), allow_imports=True)
    with pytest.raises(CaseError, match="different sweep"):
        run_sweep(other, out, workers=0)


def _cli(*args):
    exe = Path(sys.executable).with_name("rotorrandom")
    return [str(exe), "sweep", *map(str, args), "--no-progress", "--allow-imports"]


def test_killed_sweep_resumes_to_the_uninterrupted_result(plugin, tmp_path):
    # 0.2 s per point: the 12 points take 2.4 s after the cluster starts, ~50 polls of
    # 0.05 s, so the kill after 3 points lands mid-sweep with a wide margin
    text = sweep_text(a=(1.0, 2.0, 3.0, 4.0, 5.0, -1.0), b=(0.0, 1.0), delay=0.2)
    path = write_sweep(tmp_path, text)
    reference = run_sweep(load_sweep(path, allow_imports=True), tmp_path / "reference",
                          workers=0, psd_convention="one-sided-hz").combined  # the CLI's default
    store = tmp_path / "killed"
    proc = subprocess.Popen(_cli(path, "--out", store, "--workers", "1"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.monotonic() + 180  # generous: the machine may be shared
    points = store / "points"
    while time.monotonic() < deadline and proc.poll() is None:
        if points.is_dir() and len(list(points.glob("*.nc"))) >= 3:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep finished before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)  # the CLI, its scheduler and its worker processes
    proc.wait(timeout=30)
    survived = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in points.glob("*.nc")}
    assert 3 <= len(survived) < 12
    assert not (store / "combined.nc").exists()
    done = subprocess.run(_cli(path, "--out", store, "--workers", "1"),
                          capture_output=True, text=True, timeout=300, check=True)
    assert f"computed {12 - len(survived)}, reused {len(survived)}" in done.stdout
    for name, (content, mtime) in survived.items():  # nothing recomputed or rewritten
        assert (points / name).read_bytes() == content
        assert (points / name).stat().st_mtime_ns == mtime
    assert sorted(p.name for p in points.iterdir()) == sorted(
        p.name for p in (tmp_path / "reference" / "points").iterdir()
    )
    written = load_dataset(store / "combined.nc")  # the same, but for its provenance attrs
    written.attrs = {k: v for k, v in written.attrs.items() if k not in PROVENANCE_KEYS}
    xr.testing.assert_identical(written, reference)


def test_existing_scheduler_two_workers_retries_a_dead_worker(plugin, tmp_path):
    distributed = pytest.importorskip("distributed")
    marker = tmp_path / "died-once"
    sweep = load_sweep(write_sweep(tmp_path, sweep_text(a=(1.0, 2.0), b=(0.0, 1.0))),
                       allow_imports=True)
    dying = SweepDefinition.from_dict(
        {"sweep": {"model": "quadratic", "imports": ["sweep_test_models"]},
         "grid": {"a": [1.0, 2.0], "b": [0.0, 1.0]}, "fixed": {"die_once": str(marker)}},
        allow_imports=True,
    )
    serial = run_sweep(sweep, tmp_path / "serial", workers=0).combined
    # a real LocalCluster, reached by its address as `--scheduler ADDRESS` would
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        run = run_sweep(dying, tmp_path / "dask", scheduler=cluster.scheduler_address,
                        progress=True)
        # a Monte Carlo point on a worker splits its ensemble into block tasks
        # (worker_client); the numbers equal those computed in one process
        flapping = SweepDefinition.from_dict(_flapping_sweep(["simulation"], realization_block=16))
        on_cluster = run_sweep(flapping, tmp_path / "flap-dask",
                               scheduler=cluster.scheduler_address).combined
    in_process = run_sweep(flapping, tmp_path / "flap-serial", workers=0).combined
    xr.testing.assert_identical(on_cluster, in_process)
    assert marker.exists()  # one worker process did die (os._exit) and was replaced
    assert run.failed == 0
    assert run.computed == 4
    xr.testing.assert_identical(run.combined.drop_attrs(), serial.drop_attrs())


# a few seconds when it passes; once under load (2-core machine, load 5) its re-run of
# the dying point hung in run_sweep's second future.result(), which has no timeout
# (src/rotorrandom/sweep/runner.py), until the suite's 600 s timeout: 120 s fails it sooner
@pytest.mark.timeout(120)
def test_a_worker_that_keeps_dying_is_recorded_and_the_sweep_goes_on(plugin, tmp_path):
    sweep = SweepDefinition.from_dict(
        {"sweep": {"model": "quadratic", "imports": ["sweep_test_models"]},
         "grid": {"a": [1.0, 2.0], "die_always": [False, True]}},
        allow_imports=True,
    )
    run = run_sweep(sweep, tmp_path / "store", workers=1, retries=0)  # own LocalCluster
    assert run.failed == 2
    status = run.combined.status
    assert list(status.sel(die_always=False).values) == ["ok", "ok"]
    assert all("worker died" in e for e in run.combined.error.sel(die_always=True).values)
    # a store in which every point failed still combines (status and messages only)
    failing = SweepDefinition.from_dict(
        {"sweep": {"model": "quadratic", "imports": ["sweep_test_models"]},
         "grid": {"a": [-1.0, -2.0]}},
        allow_imports=True,
    )
    combined = run_sweep(failing, tmp_path / "all-failed", workers=0).combined
    assert list(combined.status.values) == ["error", "error"]
    assert set(combined.data_vars) == {"status", "error"}


def test_shipped_example_sweep_is_valid():
    from importlib.resources import files

    sweep = load_sweep(files("rotorrandom") / "data" / "sweep_flapping.toml")
    assert sweep.model == "flapping"
    assert len(sweep.points) == 2 * 4 * 2 * 5
    assert len({p.key for p in sweep.points}) == len(sweep.points)
    # the packaged sweep by name is the same file
    assert [p.key for p in load_sweep("sweep-flapping").points] == [p.key for p in sweep.points]


def test_packaged_sweep_point_keys_and_definition_unchanged():
    # Existing stores resume only if the point keys (hash of the validated parameters) and
    # the canonical definition (sweep.json) stay as they were: values computed before the
    # schemas moved to rotorrandom.cases (issue 10).
    import hashlib

    sweep = load_sweep("sweep-flapping")
    keys = [p.key for p in sweep.points]
    assert (keys[0], keys[-1]) == ("96b816ab7bdbb82eb5cb", "3091863dbc01666a1fea")
    assert hashlib.sha256(" ".join(keys).encode()).hexdigest() == (
        "c88637c5a6b1c1957851555e81331523f0e0ef00f09e025930ec49e12f2ac88a"
    )
    assert hashlib.sha256(sweep.canonical().encode()).hexdigest() == (
        "bed8e6b720fb8e26163e29fc3f85eccb699459047e40d979b4ef537515a728ee"
    )


def test_sweep_command_names_a_missing_file_and_writes_nothing(tmp_path):
    from click.testing import CliRunner

    from rotorrandom.cli import main

    out = tmp_path / "store"
    result = CliRunner().invoke(main, ["sweep", str(tmp_path / "nope.toml"), "--out", str(out)])
    assert result.exit_code == 1
    assert "does not exist" in result.output
    assert not out.exists()


def _flapping_sweep(methods, **fixed):
    return {
        "sweep": {"model": "flapping"},
        "grid": {"method": methods},
        "fixed": {"lock_number": 4.0, "advance_ratio": 0.3, "bandwidth": 0.5,
                  "omega_max": 6.0, "omega_points": 121, "realizations": 64,
                  "revolutions": 64, "seed": 3, **fixed},
    }


def test_flapping_model_points(tmp_path):
    data = _flapping_sweep(["harmonic", "variance", "simulation"])
    run = run_sweep(SweepDefinition.from_dict(data), tmp_path / "flap", workers=0)
    ds = run.combined
    assert run.failed == 0
    exact = float(flapping_variance(FlappingEquation.from_rotor(4.0, 0.3),
                                    FirstOrder(bandwidth=0.5)).mean)
    variance = ds.variance.to_series()
    assert variance["variance"] == pytest.approx(exact, rel=1e-12)  # the same exact method
    # PSD integral over |omega| <= 6 misses the tail (S ~ w^-6 beyond resonance: < 0.5 %)
    assert variance["harmonic"] == pytest.approx(exact, rel=5e-3)
    sim_se = float(ds.variance_standard_error.sel({"method": "simulation"}))
    assert abs(variance["simulation"] - exact) < 4 * sim_se
    assert set(ds.status.values) == {"ok"}
    # the exact variance says how it was obtained in the options.SolutionRoute word
    lyapunov = next(p for p in SweepDefinition.from_dict(data).points
                    if p.coordinates["method"] == "variance")
    stored = load_dataset(tmp_path / "flap" / "points" / f"{lyapunov.key}.nc")
    assert stored["variance"].attrs["method"] == "periodic-lyapunov"
    shutil.rmtree(tmp_path / "flap")


def test_sweep_command_takes_the_packaged_sweep_by_name(tmp_path):
    # the name resolves and the 80 points validate; a store of another sweep is refused
    # before anything is computed (exit 1)
    from click.testing import CliRunner

    from rotorrandom.cli import main

    out = tmp_path / "store"
    (out / "points").mkdir(parents=True)
    (out / "sweep.json").write_text("{}")
    result = CliRunner().invoke(main, ["sweep", "sweep-flapping", "--out", str(out),
                                       "--workers", "0", "--no-progress"])
    assert result.exit_code == 1, result.output
    assert "sweep: 80 points of model 'flapping'" in result.output
    assert "holds a different sweep" in result.output
    assert list((out / "points").iterdir()) == []


def _thread_report(dask_worker=None) -> dict:
    """On a worker: its pools' thread limits and task threads
    (``dask_worker`` is passed by ``client.run``; a task finds its worker)."""
    from distributed import get_worker
    from threadpoolctl import threadpool_info

    return {
        "pools": {lib["num_threads"] for lib in threadpool_info()},
        "task_threads": (dask_worker or get_worker()).state.nthreads,
    }


def test_local_cluster_threads_times_workers_fit_the_cores(monkeypatch):
    """The runner's LocalCluster: threads per worker x BLAS threads x workers <= cores,
    as each worker reports it (client.run and a task), even when the user's environment
    asks for 8 BLAS threads; this process's environment is left as it was."""
    from rotorrandom.sweep.runner import _cores, dask_client

    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "8")
    before = {"OMP_NUM_THREADS": None, "OPENBLAS_NUM_THREADS": "8"}
    workers = 2
    expected = max(1, _cores() // workers)
    with dask_client(workers=workers) as client:
        by_run = client.run(_thread_report)
        by_task = client.gather([client.submit(_thread_report, pure=False, workers=[w])
                                 for w in by_run])
    assert len(by_run) == workers
    for report in [*by_run.values(), *by_task]:
        assert report["task_threads"] == 1
        assert report["pools"] == {expected}
        assert report["task_threads"] * max(report["pools"]) * workers <= max(_cores(), workers)
    assert {k: os.environ.get(k) for k in before} == before
