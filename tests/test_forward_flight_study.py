"""The forward-flight study and ``rotorrandom bending --advance-ratio`` / ``[flight]``."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from rotorrandom.cases.bending import load_blade_case
from rotorrandom.cli import main
from rotorrandom.errors import InputError
from rotorrandom.loads import GustLoads
from rotorrandom.response import bending_rms
from rotorrandom.studies.bending import bending_study
from rotorrandom.studies.forward_flight import forward_flight_study

ELEMENTS = 6


@pytest.fixture(scope="module")
def hover_limit():
    return forward_flight_study("articulated", 0.0, elements=ELEMENTS, azimuth_steps=16)


def test_zero_advance_ratio_is_the_hover_result(hover_limit):
    """mu = 0 (periodic route) against bending_rms of the hover case (constant Lyapunov)."""
    built = load_blade_case("articulated").build()
    model = built.blade.discretize(ELEMENTS)
    hover = bending_rms(model, GustLoads(model, built.gust_spectrum, correlation="full"))
    study = bending_study("articulated", ELEMENTS)
    for q in ("deflection", "moment", "stress"):
        want = hover[f"rms_{q}"].values
        # two exact routes for a constant system: round-off (measured 2e-13)
        np.testing.assert_allclose(hover_limit[f"rms_{q}"].values, want, rtol=1e-10,
                                   atol=1e-12 * want.max())
        np.testing.assert_allclose(
            hover_limit[f"rms_{q}_by_azimuth"].values, np.broadcast_to(want, (16, want.size)),
            rtol=1e-10, atol=1e-12 * want.max(),
        )
        # Rice's rates: the stationary formula of the hover study against the azimuth
        # form with the derivative covariance (r = 0 at mu = 0), measured 2e-13
        for name in (f"zero_crossing_rate_{q}", f"level_crossing_rate_{q}"):
            np.testing.assert_allclose(hover_limit[name].values, study[name].values,
                                       rtol=1e-9, atol=1e-12 * study[name].values.max())
        # harmonic transfer of a constant system = |H|^2 S of the admittance method
        psd, ref = hover_limit[f"{q}_psd"].values, study[f"{q}_psd"].values
        np.testing.assert_allclose(psd, ref, rtol=1e-6, atol=1e-9 * ref.max())


def test_forward_flight_changes_the_result_and_varies_over_azimuth():
    study = forward_flight_study("articulated", 0.3, elements=ELEMENTS, azimuth_steps=32)
    assert study.attrs["reverse_flow"] == 1
    assert study.attrs["theory"] == "strip"
    assert study.attrs["coefficient_harmonics"] > 2
    by_az = study.rms_moment_by_azimuth.values[:, 1:]
    assert np.all(by_az.max(axis=0) > 1.3 * by_az.min(axis=0))
    # the time average of the variance is the mean over the uniform azimuth grid
    # of the periodic variance (its harmonics are far below 32/2, measured 1e-6)
    np.testing.assert_allclose(np.sqrt((by_az**2).mean(axis=0)),
                               study.rms_moment.values[1:], rtol=1e-4)
    off = forward_flight_study("articulated", 0.3, elements=ELEMENTS, azimuth_steps=32,
                               reverse_flow=False)
    assert off.attrs["reverse_flow"] == 0
    assert off.attrs["coefficient_harmonics"] == 2
    assert np.abs(off.rms_moment.values[1:] / study.rms_moment.values[1:] - 1).max() > 0.01



def test_forward_flight_psds_keep_all_modes_and_equal_the_hill_route():
    """The study's PSDs (all modes, Floquet factorisation) against the Hill route.

    The Hill matrix's eigen-decomposition of the same 10-element system (more
    modes than the former 8-mode PSD system, whose error was 3e-4 of the peak)
    under the gust spectrum as given (2K harmonics); both exact, so they agree to
    rounding (1e-8 of each output's peak, issue 27's bound).
    """
    elements = 10
    from rotorrandom.blade.forward_flight import forward_flight_system
    from rotorrandom.periodic import harmonic_psd
    from rotorrandom.studies.forward_flight import _with_stress

    study = forward_flight_study("articulated", 0.3, elements=elements, azimuth_steps=16)
    assert study.attrs["psd_modes"] == elements
    built = load_blade_case("articulated").build()
    model = built.blade.discretize(elements)
    system = _with_stress(forward_flight_system(model, 0.3, modes=elements, input="gust",
                                                reverse_flow=True, theory="strip"), model)
    omega_rotor = float(model.rotor_speed)
    omega_rev = study.omega.values / omega_rotor
    hill = harmonic_psd(system, built.gust_spectrum.to_azimuth(omega_rotor), omega_rev,
                        harmonics=2 * system.harmonics, method="hill", diagonal=True).values
    m = model.elements
    for j, q in enumerate(("deflection", "moment", "stress")):
        ref = hill[:, j * m:(j + 1) * m] / omega_rotor  # per rad/s, as the study
        got = study[f"{q}_psd"].values
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-8 * ref.max())


def test_the_flight_table_of_a_case_file(tmp_path):
    text = load_blade_case("articulated")  # the packaged file's [blade] with a [flight]
    source = (tmp_path / "case.toml")
    from rotorrandom.cases.base import resolve_case

    source.write_text(resolve_case("articulated").read_text() + "\n[flight]\n"
                      "advance_ratio = 0.2\ntheory = \"report\"\ninput = \"pitch\"\n"
                      "azimuth_steps = 16\n")
    assert text.flight is None
    case = load_blade_case(source)
    assert case.flight.advance_ratio == 0.2
    assert case.flight.resolved_reverse_flow is False
    study = forward_flight_study(source, elements=4)
    assert study.attrs["theory"] == "report"
    assert study.attrs["input"] == "pitch"
    assert study.attrs["input_unit"] == "rad"
    assert study.sizes["azimuth"] == 16


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ("advance_ratio = -0.1", "advance_ratio"),
        ("advance_ratio = 0.2\ntheory = \"blade\"", "theory"),
        ("advance_ratio = 0.2\nreverse = true", "reverse"),
    ],
)
def test_bad_flight_tables_are_named(tmp_path, table, match):
    from rotorrandom.cases.base import resolve_case

    source = tmp_path / "case.toml"
    source.write_text(resolve_case("articulated").read_text() + "\n[flight]\n" + table + "\n")
    with pytest.raises(InputError, match=match):
        load_blade_case(source)


def test_impossible_combinations_are_named():
    with pytest.raises(InputError, match="theory = 'report' with input = 'gust'"):
        forward_flight_study("articulated", 0.2, elements=4, theory="report")
    with pytest.raises(InputError, match=r"reverse_flow = True with flight.theory = 'report'"):
        forward_flight_study("articulated", 0.2, elements=4, theory="report", input="pitch",
                             reverse_flow=True)
    with pytest.raises(InputError, match="no \\[flight\\] table"):
        forward_flight_study("articulated")


def test_command_runs_forward_flight_and_writes_netcdf_and_figures(tmp_path):
    out = tmp_path / "out"
    result = CliRunner().invoke(
        main, ["bending", "articulated", "--advance-ratio", "0.3", "--elements", "5",
               "--out", str(out)], catch_exceptions=False,
    )
    assert result.exit_code == 0, result.output
    assert "mu = 0.3, strip theory with reverse flow" in result.output
    assert "RMS moment [N m]" in result.output
    ds = xr.load_dataset(out / "forward_flight.nc")
    assert ds.attrs["advance_ratio"] == 0.3
    for name in ("disk", "rms", "azimuth", "psd", "crossings"):
        assert (out / f"forward_flight_{name}.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--advance-ratio", "-0.5"], "advance_ratio = -0.5: allowed is a finite number"),
        (["--advance-ratio", "nan"], "advance_ratio = nan: allowed is a finite number"),
        (["--advance-ratio", "inf"], "advance_ratio = inf: allowed is a finite number"),
        (["--advance-ratio", "0.2", "--theory", "report"], "theory = 'report' with input"),
        (["--theory", "report"], "forward-flight options"),
    ],
)
def test_command_refuses_bad_input(tmp_path, args, match):
    result = CliRunner().invoke(main, ["bending", "articulated", "--elements", "4", *args,
                                       "--out", str(tmp_path)])
    assert result.exit_code != 0
    assert match in result.output, result.output
