"""Bad and edge inputs across the CLI and the API, as classes (issue 15).

Every case asserts the error class (a RotorRandomError subclass for the API; exit
status 1 for a CLI error and 2 for a usage error), that the message names the field
and the value, and for the CLI that ``--out`` holds nothing afterwards. The sweep and
record classes have their own modules (test_sweep_reliability.py,
test_record_reliability.py); test_cli_errors.py covers the error path itself (full
disk, read-only parents, bugs).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from rotorrandom.cli import main
from rotorrandom.errors import InputError, RotorRandomError

# ---------------------------------------------------------------- the API


def _api_cases():
    from rotorrandom import FlappingEquation
    from rotorrandom.blade.definition import Blade
    from rotorrandom.spectra import Dryden, FirstOrder, VonKarman, modulated

    alpha = FirstOrder(bandwidth=0.5)
    eq = FlappingEquation.from_rotor
    SPEED = {"rotor_speed": 30.0}
    return [
        ("sigma zero", lambda: Dryden(sigma=0.0, scale_length=150.0, airspeed=40.0),
         "sigma", "0"),
        ("sigma nan", lambda: Dryden(sigma=math.nan, scale_length=150.0, airspeed=40.0),
         "sigma", "nan"),
        ("scale negative", lambda: VonKarman(sigma=1.0, scale_length=-1.0, airspeed=40.0),
         "scale_length", "-1"),
        ("airspeed zero", lambda: VonKarman(sigma=1.0, scale_length=100.0, airspeed=0.0),
         "airspeed", "0"),
        ("bandwidth zero", lambda: FirstOrder(bandwidth=0.0), "bandwidth", "0"),
        ("bandwidth inf", lambda: FirstOrder(bandwidth=math.inf), "bandwidth", "inf"),
        ("bandwidth string", lambda: FirstOrder(bandwidth="0.5"), "bandwidth", "0.5"),
        ("lock number 1e300", lambda: eq(1e300, 0.3), "lock_number", "1e+300"),
        ("lock number 1e8", lambda: eq(1e8, 0.3), "lock_number", "100000000"),
        ("lock number zero", lambda: eq(0.0, 0.3), "lock_number", "0"),
        ("lock number bool", lambda: eq(True, 0.3), "lock_number", "True"),
        ("advance ratio negative", lambda: eq(4.0, -0.1), "advance_ratio", "-0.1"),
        ("advance ratio nan", lambda: eq(4.0, math.nan), "advance_ratio", "nan"),
        ("advance ratio 1e3", lambda: eq(4.0, 1e3), "advance_ratio", "1000"),
        ("modulation half harmonic", lambda: modulated(alpha, {0.5: 1.0}), "0.5", "integer"),
        ("modulation key text", lambda: modulated(alpha, {"1": 0.5}), "'1'", "integer"),
        ("modulation not real", lambda: modulated(alpha, {1: 0.5}), "c[-1]", "conj"),
        ("modulation even length", lambda: modulated(alpha, [1.0, 2.0]),
         "fourier_coefficients", "odd"),
        ("blade one station", lambda: Blade(
            stations=[1.0], flap_stiffness=[1.0], mass_per_length=[1.0], **SPEED), "stations", "1"),
        ("blade decreasing stations", lambda: Blade(
            stations=[2.0, 1.0], flap_stiffness=[1.0, 1.0], mass_per_length=[1.0, 1.0], **SPEED),
         "stations", "2"),
        ("blade negative stiffness", lambda: Blade(
            stations=[1.0, 2.0], flap_stiffness=[1.0, -1.0], mass_per_length=[1.0, 1.0], **SPEED),
         "flap_stiffness", "-1"),
    ]


API_CASES = list(_api_cases())


@pytest.mark.parametrize(("build", "field", "value"), [c[1:] for c in API_CASES],
                         ids=[c[0] for c in API_CASES])
def test_api_bad_input_is_named(build, field, value):
    with pytest.raises(RotorRandomError) as info:
        build()
    message = str(info.value)
    assert field in message
    assert value in message


def test_api_errors_are_also_value_errors():
    from rotorrandom.spectra import FirstOrder

    with pytest.raises(ValueError, match="bandwidth"):
        FirstOrder(bandwidth=-1.0)
    assert issubclass(InputError, ValueError)


def test_loads_of_another_model_are_refused():
    """bending_response with loads built for a model of another size (a gufunc error
    before): refused naming both sizes."""
    from rotorrandom import bending_response
    from rotorrandom.cases.bending import load_blade_case

    case = load_blade_case("articulated")
    blade = case.build().blade
    model4 = blade.discretize(4)
    model6 = blade.discretize(6)
    loads = case.loads(model6)
    with pytest.raises(InputError) as info:
        bending_response(model4, loads, np.linspace(0.0, 50.0, 8))
    assert "6" in str(info.value)
    assert "4" in str(info.value)


# ---------------------------------------------------------------- the CLI

CLI_CASES = [
    ("spectrum sigma 0", ["spectrum", "--sigma", "0"], 1, ("sigma", "0")),
    ("spectrum sigma -1", ["spectrum", "--sigma", "-1"], 1, ("sigma", "-1")),
    ("spectrum sigma nan", ["spectrum", "--sigma", "nan"], 1, ("sigma", "nan")),
    ("spectrum first-order bandwidth 0",
     ["spectrum", "--model", "first-order", "--bandwidth", "0"], 1, ("bandwidth", "0")),
    ("spectrum airspeed 0", ["spectrum", "--airspeed", "0"], 1, ("airspeed", "0")),
    ("spectrum rotor speed -3", ["spectrum", "--rotor-speed", "-3"], 1, ("rotor_speed", "-3")),
    ("spectrum unknown model", ["spectrum", "--model", "karman"], 2, ("--model", "karman")),
    ("spectrum sigma text", ["spectrum", "--sigma", "one"], 2, ("--sigma", "one")),
    ("figure2 lock number inf", ["figure2", "--lock-number", "inf", "--no-simulation"], 1,
     ("lock_number", "inf")),
    ("figure2 lock number 0", ["figure2", "--lock-number", "0", "--no-simulation"], 1,
     ("lock_number", "0")),
    ("figure2 lock number 1e8", ["figure2", "--lock-number", "1e8", "--no-simulation"], 1,
     ("lock_number", "100000000")),
    ("figure2 bandwidth 0", ["figure2", "--bandwidth", "0", "--no-simulation"], 1,
     ("bandwidth", "0")),
    ("figure2 realizations 1", ["figure2", "--realizations", "1"], 2, ("--realizations", "1")),
    ("bending station nan", ["bending", "--elements", "4", "--station", "nan"], 1,
     ("station", "nan")),
    ("bending station outside", ["bending", "--elements", "4", "--station", "100"], 1,
     ("station", "100")),
    ("bending station negative", ["bending", "--elements", "4", "--station", "-1"], 1,
     ("station", "-1")),
    ("bending elements 1", ["bending", "--elements", "1"], 1, ("elements", "1")),
    ("bending elements 100000", ["bending", "--elements", "100000"], 1,
     ("elements", "100000")),
    ("bending unknown case", ["bending", "no-such-case"], 1, ("no-such-case",)),
    ("bending unknown method", ["bending", "--method", "modal"], 2, ("--method", "modal")),
    ("modes elements 4000", ["modes", "--elements", "4000"], 1, ("elements", "4000")),
    ("modes modes 0", ["modes", "--elements", "6", "--modes", "0"], 1, ("modes", "0")),
    ("modes max speed ratio -1", ["modes", "--elements", "6", "--max-speed-ratio", "-1"], 1,
     ("max_speed_ratio", "-1")),
    ("modes speeds 0", ["modes", "--elements", "6", "--speeds", "0"], 1, ("speeds", "0")),
    ("approximations elements 1", ["approximations", "--elements", "1"], 1, ("elements", "1")),
    ("rig revolutions 1e11", ["rig", "--revolutions", "100000000000"], 1,
     ("revolutions", "100000000000", "allowed is up to")),
    ("rig revolutions 0", ["rig", "--revolutions", "0"], 1, ("revolutions", "0")),
    ("rig unknown format", ["rig", "--format", "xlsx"], 2, ("--format", "xlsx")),
    ("check unknown case", ["check", "no-such-case"], 1, ("no-such-case",)),
]


@pytest.mark.parametrize(("args", "status", "words"), [c[1:] for c in CLI_CASES],
                         ids=[c[0] for c in CLI_CASES])
def test_cli_bad_input(tmp_path, args, status, words):
    out = tmp_path / "out"
    command_takes_out = args[0] != "check"
    full = [*args, "--out", str(out)] if command_takes_out else args
    result = CliRunner().invoke(main, full)
    assert result.exit_code == status, result.output
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    for word in words:
        assert word in result.output, (word, result.output)
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == []


# ---------------------------------------------------------------- size guards


def test_memory_limit_variable_refuses_a_rig_record_before_it_starts(tmp_path, monkeypatch):
    """The estimate (1.5 kB per sample, measured) against a limit set below it."""
    monkeypatch.setenv("ROTORRANDOM_MEMORY_LIMIT", "1MiB")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["rig", "--revolutions", "100", "--out", str(out)])
    assert result.exit_code == 1
    assert "revolutions = 100" in result.output
    assert "ROTORRANDOM_MEMORY_LIMIT" in result.output
    assert not out.exists()


@pytest.mark.parametrize("text", ["lots", "-5GiB", "8 parsecs", "0"])
def test_memory_limit_variable_bad_value(monkeypatch, text):
    from rotorrandom.resources import memory_limit

    monkeypatch.setenv("ROTORRANDOM_MEMORY_LIMIT", text)
    with pytest.raises(InputError, match="ROTORRANDOM_MEMORY_LIMIT"):
        memory_limit()


@pytest.mark.parametrize(("text", "value"), [("8GiB", 8 * 2**30), ("500MB", 5e8), ("1024", 1024)])
def test_memory_limit_variable_units(monkeypatch, text, value):
    from rotorrandom.resources import memory_limit

    monkeypatch.setenv("ROTORRANDOM_MEMORY_LIMIT", text)
    assert memory_limit() == value


# ---------------------------------------------------------------- numerics


@pytest.mark.parametrize("steps", [1, 2, 4])
def test_simulate_refuses_steps_that_alias_the_periodic_variance(steps):
    """eq. 3.1.1 at mu = 0.3: the N-azimuth mean of the exact periodic variance differs
    from its time average by 55 %, 18 %, 0.2 % at N = 1, 2, 4 (> 1e-3): refused."""
    from rotorrandom import FlappingEquation
    from rotorrandom.simulation import simulate
    from rotorrandom.spectra import FirstOrder

    eq = FlappingEquation.from_rotor(4.0, 0.3)
    with pytest.raises(InputError) as info:
        simulate(eq, [FirstOrder(bandwidth=0.5)], revolutions=20, realizations=4,
                 steps_per_rev=steps, rng=1)
    assert f"steps_per_rev = {steps}" in str(info.value)
    assert "allowed is steps_per_rev >= 8" in str(info.value)


def test_simulate_accepts_the_steps_it_asks_for():
    from rotorrandom import FlappingEquation
    from rotorrandom.periodic import covariance
    from rotorrandom.simulation import simulate
    from rotorrandom.spectra import FirstOrder

    eq = FlappingEquation.from_rotor(4.0, 0.3)
    ds = simulate(eq, [FirstOrder(bandwidth=0.5)], revolutions=20, realizations=4,
                  steps_per_rev=8, rng=1)
    exact = float(covariance(eq.to_periodic_system().series([FirstOrder(bandwidth=0.5)]))[
        "mean_output_variance"][0])
    # the 8-azimuth mean of the exact discretised variance within the 1e-3 tolerance
    assert float(ds.exact_variance_by_azimuth[:, 0].mean()) == pytest.approx(exact, rel=1e-3)


def test_simulate_warns_when_the_difference_is_not_aliasing(monkeypatch):
    """A discretised variance 0.2 % off a periodic variance that its own azimuths resolve
    (seen at the outermost joint of the 20-element blade in forward flight: rounding in
    the discrete periodic Lyapunov solution) is said by a warning, not refused. Made
    here by scaling the continuous solution the check compares with by 1.002."""
    import rotorrandom.simulation.ensemble as ensemble
    from rotorrandom import FlappingEquation
    from rotorrandom.errors import RotorRandomWarning
    from rotorrandom.spectra import FirstOrder

    real = ensemble._continuous_variance

    def scaled(system, fine_steps):
        mean, by_azimuth = real(system, fine_steps)
        return mean * 1.002, lambda count: by_azimuth(count) * 1.002

    monkeypatch.setattr(ensemble, "_continuous_variance", scaled)
    eq = FlappingEquation.from_rotor(4.0, 0.3)
    with pytest.warns(RotorRandomWarning, match="not aliasing"):
        ensemble.simulate(eq, [FirstOrder(bandwidth=0.5)], revolutions=16, realizations=2,
                          steps_per_rev=64, rng=1)


@pytest.mark.parametrize("method", ["constant", "report"])
def test_approximate_flapping_methods_warn_beyond_the_floquet_boundary(method):
    """eq. 3.1.1 at Lock number 4 loses stability at mu = 2.7435 (Floquet); at 2.9 the
    approximations still give numbers, with an UnstableSystemWarning; the exact method
    refuses (UnstableSystemError)."""
    import warnings

    from rotorrandom import FlappingEquation, flapping_variance
    from rotorrandom.errors import RotorRandomWarning, UnstableSystemError, UnstableSystemWarning
    from rotorrandom.spectra import FirstOrder

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RotorRandomWarning)  # eq. 3.1.1 beyond mu = 0.3
        eq = FlappingEquation.from_rotor(4.0, 2.9)
    with pytest.warns(UnstableSystemWarning, match="unstable"):
        flapping_variance(eq, FirstOrder(bandwidth=0.5), method=method)
    with pytest.raises(UnstableSystemError):
        flapping_variance(eq, FirstOrder(bandwidth=0.5), method="harmonic")
