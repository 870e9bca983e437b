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
