"""The bending, approximations and modes studies: one Dataset, the API's numbers."""

from __future__ import annotations

import numpy as np
import pytest

from rotorrandom import bending_response, bending_rms
from rotorrandom.cases.bending import load_blade_case
from rotorrandom.errors import InputError
from rotorrandom.options import BendingMethod, choices
from rotorrandom.response import METHODS
from rotorrandom.studies.approximations import approximations_study
from rotorrandom.studies.bending import bending_study
from rotorrandom.studies.modes import modes_study

CASE = """
[bending]
psd_stations = [1.0, 3.0]

[gust]
correlation = "exponential"
spanwise_scale = 1.5
spectrum = "dryden"
airspeed = 8.0
scale_length = 20.0
sigma = 2.0

[blade]
name = "study blade"
root = "hinged"
elements = 5
rotor_speed = 30.0
stations = [0.3, 4.0]
mass_per_length = [7.0, 5.0]
flap_stiffness = [3e4, 2e4]
section_modulus = 3e-5
chord = 0.3
"""


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    path = tmp_path_factory.mktemp("study") / "case.toml"
    path.write_text(CASE)
    return load_blade_case(path)


def test_method_registry_is_the_vocabulary():
    assert tuple(METHODS) == choices(BendingMethod)


@pytest.mark.parametrize("method", choices(BendingMethod))
def test_bending_study_merges_method_modes_and_lyapunov_once(case, method):
    study = bending_study(case, method=method)
    model = case.build().blade.discretize(5)
    loads = case.loads(model)
    own = bending_response(model, loads, method=method, spectra=False)
    modal = bending_response(model, loads, method="real-modes", spectra=False)
    exact = bending_rms(model, loads)
    assert study.attrs["method"] == method
    # the method's RMS, the exact real modes' contributions, the Lyapunov values:
    # each the API's own (same code path, round-off only)
    for key in ("deflection", "moment", "stress"):
        np.testing.assert_allclose(study[f"rms_{key}"], own[f"rms_{key}"], rtol=1e-12)
        np.testing.assert_allclose(
            study[f"mode_contribution_{key}"], modal[f"mode_contribution_{key}"], rtol=1e-12
        )
        np.testing.assert_allclose(study[f"lyapunov_rms_{key}"], exact[f"rms_{key}"], rtol=1e-12)
    check = study.attrs["lyapunov_check_deflection"]
    if method == "real-modes-uncoupled":
        assert check > 1e-6  # cross damping neglected: a measurable error
    else:
        assert check < 1e-8  # exact methods agree to the quadrature tolerance (1e-9)
    assert not any(str(v).endswith("_csd") for v in study.data_vars)
    assert study["deflection_psd"].attrs["sides"] == "two"
    np.testing.assert_array_equal(study["psd_station"], [1.0, 3.0])


def test_bending_study_arguments_override_the_case(case):
    study = bending_study(case, elements=4, method="complex-modes", stations=[2.0])
    assert study.sizes["station"] == 4
    assert study.attrs["elements"] == 4
    np.testing.assert_array_equal(study["psd_station"], [2.0])
    with pytest.raises(InputError, match=r"method = 'admitance'.*did you mean 'admittance'"):
        bending_study(case, method="admitance")
    with pytest.raises(InputError, match="elements = 1: allowed is an integer"):
        bending_study(case, elements=1)


def test_mode_shares_divide_by_the_exact_mean_square(case):
    study = bending_study(case, method="real-modes-uncoupled")
    share = study["mode_share_deflection"]
    modal = bending_response(
        case.build().blade.discretize(5), case.loads(case.build().blade.discretize(5)),
        method="real-modes", spectra=False,
    )
    np.testing.assert_allclose(
        share, modal["mode_contribution_deflection"] / modal["mean_square_deflection"],
        rtol=1e-12,
    )
    # the hinge carries no moment: no share there, not a division by zero
    assert np.all(np.isnan(study["mode_share_moment"].sel(joint=0.3)))


def test_approximations_study_reads_its_table(case):
    study = approximations_study(case, elements=4, max_modes=9)
    assert study.attrs["max_modes"] == 3  # capped at elements - 1
    assert study.sizes == {"lock_number": 3, "approximation": 8, "station": 4, "joint": 4}
    np.testing.assert_allclose(study["air_density"], 1.225 * np.array([0.5, 1.0, 2.0]))


def test_modes_study_merges_table_and_fan(case):
    study = modes_study(case, modes=3, speeds=4)
    assert study.sizes["mode"] == 3
    assert study["fan_frequency"].shape == (4, 3)
    blade = case.build().blade
    np.testing.assert_allclose(  # the API's numbers (same code path: round-off)
        study["natural_frequency"], blade.discretize(5).natural_frequencies()[:3], rtol=1e-12
    )
    np.testing.assert_allclose(study["rotor_speed"], np.linspace(0, 1.5 * 30.0, 4))
    with pytest.raises(InputError, match="speeds = 1: allowed is an integer >= 2"):
        modes_study(case, speeds=1)
