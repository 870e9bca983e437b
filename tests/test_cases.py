"""Case-file validation: unknown keys with suggestions, types and ranges named."""

import re

import pytest
from pydantic import Field

from rotorrandom.cases import CaseModel, load_case, validate
from rotorrandom.errors import CaseError


class Rotor(CaseModel):
    lock_number: float = Field(gt=0)
    advance_ratio: float = Field(default=0.0, ge=0)


class Case(CaseModel):
    rotor: Rotor


def test_unknown_key_names_nearest_valid_key():
    expected = r"rotor.advance_ratoi: unknown key \(did you mean 'advance_ratio'"
    with pytest.raises(CaseError, match=expected):
        validate(Case, {"rotor": {"lock_number": 8, "advance_ratoi": 0.3}})


def test_range_error_names_key_value_and_bound():
    with pytest.raises(CaseError, match=r"rotor.lock_number = -1: Input should be greater than 0"):
        validate(Case, {"rotor": {"lock_number": -1}})


def test_missing_and_wrong_type_reported_together():
    with pytest.raises(CaseError, match="2 problems") as info:
        validate(Case, {"rotor": {"advance_ratio": "fast"}})
    assert "rotor.lock_number: missing required key" in str(info.value)
    assert "rotor.advance_ratio = 'fast'" in str(info.value)


def test_load_case_reads_toml(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text("[rotor]\nlock_number = 8.0\nadvance_ratio = 0.2\n")
    case = load_case(path, Case)
    assert case.rotor.lock_number == 8.0
    assert case.rotor.advance_ratio == 0.2


def test_bad_toml_and_missing_file(tmp_path):
    with pytest.raises(CaseError, match="does not exist"):
        load_case(tmp_path / "nope.toml", Case)
    path = tmp_path / "bad.toml"
    path.write_text("[rotor\n")
    with pytest.raises(CaseError, match="not valid TOML"):
        load_case(path, Case)


def test_flapping_point_schema_uses_the_rotor_quantities_and_builds_eq_3_1_1():
    from rotorrandom.cases.sweep import FlappingPoint
    from rotorrandom.flapping import FlappingEquation

    point = validate(FlappingPoint, {"lock_number": 4, "advance_ratio": 0.3, "bandwidth": 0.5})
    equation, spectrum = point.build()
    assert equation == FlappingEquation.from_rotor(4, 0.3)
    assert (spectrum.bandwidth, spectrum.intensity) == (0.5, 1.0)
    assert spectrum.frequency_unit == "per rev"
    # strict: a bool, a string, a list are not a Lock number; the limit is LOCK_NUMBER's
    for bad in (True, "4", [4.0]):
        with pytest.raises(CaseError, match=re.escape(f"lock_number = {bad!r}: ")):
            validate(FlappingPoint, {"lock_number": bad, "advance_ratio": 0.3, "bandwidth": 0.5})
    with pytest.raises(CaseError, match=r"advance_ratio = 11: allowed is a finite number in \["):
        validate(FlappingPoint, {"lock_number": 4, "advance_ratio": 11, "bandwidth": 0.5})
    with pytest.raises(CaseError, match=r"method = 'lyapunov'"):
        validate(FlappingPoint, {"lock_number": 4, "advance_ratio": 0.3, "bandwidth": 0.5,
                                 "method": "lyapunov"})


# ------------------------------------------------------------------ blade case files
BLADE = """
[blade]
rotor_speed = 30.0
stations = [0.2, 3.0]
flap_stiffness = 2e4
mass_per_length = 6.0
chord = 0.3
"""


@pytest.mark.parametrize(("table", "nearest"), [("bendng", "bending"), ("gusts", "gust")])
def test_blade_case_file_refuses_a_misspelt_table(table, nearest):
    import tomllib

    from rotorrandom.cases.bending import BladeCaseFile

    data = tomllib.loads(BLADE + f"\n[{table}]\n")
    expected = rf"\[{table}\]: unknown table \(did you mean \[{nearest}\]"
    with pytest.raises(CaseError, match=expected):
        validate(BladeCaseFile, data)


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ("rotor_speed = true", "blade.rotor_speed = True: Input should be a valid number"),
        ('rotor_speed = "30"', "blade.rotor_speed = '30': Input should be a valid number"),
        ("rotor_speed = [30.0]", r"blade.rotor_speed = \[30.0\]: Input should be a valid number"),
        ("elements = 2.5", "blade.elements = 2.5: Input should be a valid integer"),
        ("lift_slope = 0", r"blade.lift_slope = 0: allowed is a finite number > 0 \[rad-1\]"),
    ],
)
def test_blade_table_refuses_wrong_types_and_values(tmp_path, line, expected):
    from rotorrandom.cases.bending import load_blade_case

    key = line.split(" = ")[0]
    text = "\n".join(x for x in BLADE.splitlines() if not x.startswith(key + " "))
    path = tmp_path / "case.toml"
    path.write_text(text.replace("[blade]", f"[blade]\n{line}"))
    with pytest.raises(CaseError, match=expected):
        load_blade_case(path)


def test_blade_table_and_blade_refuse_a_value_by_one_rule():
    from rotorrandom.blade import Blade
    from rotorrandom.cases.blade import BladeCase
    from rotorrandom.errors import InputError

    with pytest.raises(InputError) as api:
        Blade.uniform(2.0, 6.0, 2e4, 30.0, air_density=-1.0)
    with pytest.raises(CaseError) as case:
        validate(BladeCase, {"rotor_speed": 30.0, "air_density": -1.0})
    allowed = str(api.value).split(": ", 1)[1]
    assert allowed == "allowed is a finite number >= 0 [kg m-3]"
    assert allowed in str(case.value)


@pytest.mark.parametrize(("name", "root"), [("articulated", "hinged"), ("hingeless", "cantilever")])
def test_packaged_blade_cases_load_and_build(name, root):
    from rotorrandom.cases.bending import load_blade_case
    from rotorrandom.spectra import FirstOrder

    case = load_blade_case(name)
    built = case.build()
    assert built.blade.root == root
    assert built.blade.elements == case.blade.elements == case.bending_elements == 20
    assert case.approximations.elements == 10  # its own default
    # the default [gust]: first-order, b = 0.5 Omega, variance sigma^2 = 1
    assert isinstance(built.gust_spectrum, FirstOrder)
    assert built.gust_spectrum.variance() == pytest.approx(1.0, rel=1e-12)
    model = built.blade.discretize(4)
    assert case.loads(model).correlation == "full"


def test_bending_elements_fall_back_to_the_blade_table():
    from rotorrandom.cases.bending import BladeCaseFile

    blade = {"rotor_speed": 30.0, "stations": [0.0, 1.0], "flap_stiffness": 1.0,
             "mass_per_length": 1.0, "elements": 12}
    assert validate(BladeCaseFile, {"blade": blade}).bending_elements == 12
    given = validate(BladeCaseFile, {"blade": blade, "bending": {"elements": 7}})
    assert given.bending_elements == 7
    assert given.build().blade.elements == 12


def test_bending_command_refuses_a_misspelt_table_before_writing(tmp_path):
    from click.testing import CliRunner

    from rotorrandom.cli import main

    path = tmp_path / "case.toml"
    path.write_text(BLADE + '\n[bendng]\nmethod = "real-modes"\n')
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["bending", str(path), "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert "[bendng]: unknown table (did you mean [bending]?)" in result.output
    assert not out.exists()


def test_readme_blade_case_blocks_load_and_build(tmp_path):
    import re
    from pathlib import Path

    from rotorrandom.cases.bending import load_blade_case

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    blocks = [b for b in re.findall(r"```toml\n(.*?)```", readme, re.S) if "[blade]" in b]
    assert blocks
    for i, text in enumerate(blocks):
        path = tmp_path / f"block{i}.toml"
        path.write_text(text)
        assert load_blade_case(path).build().blade.chord is not None
