"""Airload-spectrum inversion (Section 5.2) and the goodness measure (Section 5.1)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from rotorrandom.cases import validate
from rotorrandom.cases.rig import RigCase
from rotorrandom.errors import InputError
from rotorrandom.estimation import psd
from rotorrandom.experiment.analysis import analyze_records
from rotorrandom.experiment.identification import infer_airload_spectrum
from rotorrandom.experiment.prediction import goodness_of_fit, predict_response
from rotorrandom.experiment.response_basis import hat_basis, response_matrix, welch_kernel
from rotorrandom.experiment.virtual_rig import rig_truth, run_rig
from rotorrandom.flapping import FlappingEquation, TeeterRotor, flapping_psd
from rotorrandom.spectra import FirstOrder, Tabulated

NODES = np.linspace(0.0, 3.0, 13)


def test_harmonic_matrix_equals_flapping_psd_of_each_hat():
    """Vectorised harmonic sum against rotorrandom.flapping's harmonic_psd route."""
    eq = FlappingEquation.from_rotor(6.0, 0.3)
    w = np.linspace(0.05, 3.0, 20)
    m = response_matrix(eq, w, NODES, "harmonic")
    for k in (0, 4, 9):
        direct = flapping_psd(eq, hat_basis(NODES, k), w, method="harmonic").values
        # both exact up to the harmonic truncation (rtol 1e-6 automatic / 1e-8)
        np.testing.assert_allclose(m.values[0, :, 0, k], direct, rtol=1e-5, atol=1e-12)


@pytest.mark.parametrize("method", ["constant", "report"])
def test_matrix_is_linear_map_of_the_input_spectrum(method):
    eq = FlappingEquation.from_rotor(6.0, 0.3)
    w = np.linspace(0.05, 2.5, 12)
    x = np.random.default_rng(0).uniform(0.1, 1.0, NODES.size)
    m = response_matrix(eq, w, NODES, method)
    direct = flapping_psd(eq, Tabulated(NODES, x), w, method=method).values
    # flapping_psd on the summed spectrum vs the sum of basis responses: linearity of the
    # method; "report" solves a sparse system per call (residual ~1e-10 relative)
    np.testing.assert_allclose(m.values[0, :, 0] @ x, direct, rtol=1e-7)


def test_teeter_matrix_equals_response_psd():
    rotor = TeeterRotor(6.0, 0.8)
    w = np.linspace(0.1, 3.0, 15)
    m = response_matrix(rotor, w, NODES, "harmonic")
    direct = rotor.response_psd(None, hat_basis(NODES, 5), w)
    # same harmonic transfer functions, assembled for all hats at once vs per spectrum by
    # harmonic_psd; each truncation is converged to rtol 1e-6 (measured difference 8e-15)
    np.testing.assert_allclose(m.sel(input="alpha_symmetric").values[:, :, 5],
                               np.vstack([direct["teeter"], direct["root_moment"]]),
                               rtol=1e-6, atol=1e-14)


def test_welch_kernel_against_scipy_welch_of_a_sinusoid():
    """E[S_hat] = int K S: a cosine of variance 1/2 has S = (delta(w-w0) + delta(w+w0))/4."""
    fs, nseg, w0 = 8.0, 256, 2.0
    t = np.arange(2**15) / fs
    est = psd(np.cos(w0 * t + 0.3), fs, segment_length=nseg)
    w = est.omega.values
    expected = 0.25 * (welch_kernel(w - w0, nseg, fs) + welch_kernel(w + w0, nseg, fs))
    near = np.abs(est.omega.values - w0) < 3 * 2 * np.pi * fs / nseg
    # deterministic signal, 255 segments of 128 cycles: the average over segments of the
    # phase-dependent cross term of the +-w0 lines leaves ~1e-5 (measured 1.7e-5, down to
    # bins where K is 1e-4 of its peak); 1e-4 would catch a wrong normalisation or shape
    np.testing.assert_allclose(est.values[near], expected[near], rtol=1e-4)
    offsets = np.linspace(-np.pi * fs, np.pi * fs, 20001)
    # trapezoid on 20001 points over one period of a smooth periodic kernel: round-off
    assert np.trapezoid(welch_kernel(offsets, nseg, fs), offsets) == pytest.approx(1, rel=1e-6)


def _synthetic_measurement(eq, spectrum, omega, dof, rng):
    exact = flapping_psd(eq, spectrum, omega, method="harmonic").values
    scatter = rng.chisquare(dof, omega.size) / dof  # Welch estimates: S chi2_nu / nu
    da = xr.DataArray(exact * scatter, dims="omega", attrs={"dof": dof})
    return xr.Dataset({"flapping": da}, coords={"omega": omega}), exact


def test_inversion_recovers_spectrum_from_chi_square_scattered_psd():
    eq = FlappingEquation.from_rotor(6.0, 0.3)
    truth = FirstOrder(0.8)
    omega = np.arange(1, 33) * 0.125
    nodes = np.linspace(0.0, 4.0, 17)
    measured, _ = _synthetic_measurement(eq, truth, omega, 100.0, np.random.default_rng(2))
    res = infer_airload_spectrum(measured, eq, nodes, "harmonic", rng=3, bootstrap=100,
                                 spectral_window=False)
    true_band = truth.moment(0, cutoff=4.0)  # integral over |omega| <= 4 (two-sided)
    lo, hi = float(res.band_variance_lower[0]), float(res.band_variance_upper[0])
    print(f"band variance {float(res.band_variance[0]):.4f} in [{lo:.4f}, {hi:.4f}], "
          f"true {true_band:.4f}")
    assert lo <= true_band <= hi
    inside = (res.lower[0] <= truth(nodes)) & (truth(nodes) <= res.upper[0])
    assert float(inside[1:13].mean()) >= 0.75  # well-determined nodes, 95 % bounds


def test_closed_loop_rig_records_high_advance_ratio():
    """Rig records -> analysis -> inversion: exact model recovers, constant models do not."""
    case = validate(RigCase, {
        "rotor": {"advance_ratio": 0.8},
        "turbulence": {"scale_length": 1.0},
        "record": {"revolutions": 400, "samples_per_rev": 32, "seed": 21},
    })
    analysis = analyze_records(run_rig(case), samples_per_rev=32, resolution=0.125)
    omega = analysis["omega"].values
    measured = analysis[["teeter", "root_moment"]].sel(omega=omega[(omega > 0.2) & (omega <= 4)])
    nodes = np.linspace(0.0, 4.0, 17)
    fine = np.linspace(0.0, 4.0, 4001)
    truth = rig_truth(case, fine)
    rotor = TeeterRotor(case.rotor.lock_number, case.rotor.advance_ratio)
    report = {}
    for method in ("harmonic", "constant", "averaged"):
        res = infer_airload_spectrum(measured, rotor, nodes, method, rng=4, bootstrap=60)
        for name in ("alpha_antisymmetric", "alpha_symmetric"):
            true_band = 2 * np.trapezoid(truth[name].values, fine)
            sel = res.sel(input=name)
            report[method, name] = (
                float(sel.band_variance) / true_band,
                float(sel.band_variance_lower) / true_band,
                float(sel.band_variance_upper) / true_band,
            )
    for key, (ratio, lo, hi) in report.items():
        print(f"{key[0]:>9} {key[1]:>20}: inferred/true band variance {ratio:.3f} "
              f"(95 % bootstrap [{lo:.3f}, {hi:.3f}])")
    for name in ("alpha_antisymmetric", "alpha_symmetric"):
        ratio, lo, hi = report["harmonic", name]
        assert lo <= 1.0 <= hi  # truth inside the stated uncertainty
        ratio, lo, hi = report["averaged", name]
        assert lo > 1.5  # constant-coefficient model: more than 50 % too much, outside bounds
    # eq. 3.2.3 analogue (left side's 2/rev stiffness dropped): the symmetric input,
    # seen by the teeter only through the 1/rev modulation, comes out too large
    # (1.44-1.72 x over seeds 21-24, truth at or below the lower bound)
    assert report["constant", "alpha_symmetric"][1] > 1.0


def test_goodness_of_fit_expected_value_for_correct_prediction():
    rng = np.random.default_rng(7)
    nu, n = 60.0, 4000
    predicted = np.exp(rng.uniform(-5, 0, n))
    measured = predicted * rng.chisquare(nu, n) / nu
    g = goodness_of_fit(predicted, measured, nu)
    # E[chi2/n] = 1, sd sqrt((2 + 12/nu)/n) = 0.023; 4 sd
    assert g["chi2_per_dof"] == pytest.approx(1.0, abs=4 * np.sqrt((2 + 12 / nu) / n))
    # log-spectral distance ~ 4.34 sqrt(2/nu) dB for small scatter (delta method), 5 %
    assert g["log_spectral_distance_db"] == pytest.approx(4.343 * np.sqrt(2 / nu), rel=0.05)
    assert goodness_of_fit(2 * predicted, measured, nu)["chi2_per_dof"] > 5


def test_bad_arguments_name_themselves():
    eq = FlappingEquation.from_rotor(6.0, 0.3)
    with pytest.raises(InputError, match="method = 'averaged'"):
        response_matrix(eq, [0.5], NODES, "averaged")
    with pytest.raises(InputError, match="nodes"):
        response_matrix(eq, [0.5], [0.1, 0.5, 1.0], "harmonic")
    measured = xr.Dataset({"flapping": ("omega", [1.0, 2.0])}, coords={"omega": [0.5, 1.0]})
    with pytest.raises(InputError, match="dof"):
        infer_airload_spectrum(measured, eq, NODES)


def test_section_5_1_substantiation_with_measured_airloads():
    """Records with airload pick-ups: responses predicted from the measured load spectra."""
    case = validate(RigCase, {
        "rotor": {"advance_ratio": 0.8},
        "turbulence": {"scale_length": 1.0},
        "instrumentation": {"airload_pickups": True},
        "record": {"revolutions": 400, "samples_per_rev": 32, "seed": 3},
    })
    # scale 1 m: a broad airload spectrum, so 1/8-rev bins resolve it without bias and
    # carry enough degrees of freedom to tell the models apart (at 1/16 the constant
    # model's chi-square falls to ~2.5 on the teeter channel)
    analysis = analyze_records(run_rig(case), samples_per_rev=32, resolution=0.125)
    omega = analysis["omega"].values
    band = omega[(omega >= 0.25) & (omega <= 4)]
    rotor = TeeterRotor(case.rotor.lock_number, case.rotor.advance_ratio)
    inputs = analysis[["alpha_antisymmetric", "alpha_symmetric"]]
    chi2 = {}
    for method in ("harmonic", "constant", "averaged"):
        pred = predict_response(rotor, inputs, band, method)
        for name in ("teeter", "root_moment"):
            g = goodness_of_fit(pred[name].values, analysis[name].sel(omega=band).values,
                                analysis[name].attrs["dof"], pred[f"{name}_variance"].values)
            chi2[method, name] = round(g["chi2_per_dof"], 2)
    print("chi2 per dof, predicted from measured airloads:", chi2)
    # exact model: E ~ 1 (spread ~0.25 for 31 bins; rig estimates scatter a little less
    # than chi-square, see test_experiment_rig); the approximations fail at mu = 0.8
    assert chi2["harmonic", "teeter"] < 2
    assert chi2["harmonic", "root_moment"] < 2
    assert min(chi2["constant", "teeter"], chi2["constant", "root_moment"]) > 3
    assert min(chi2["averaged", "teeter"], chi2["averaged", "root_moment"]) > 20


def test_methods_infer_differently_for_articulated_blade_at_high_advance_ratio():
    """Eq. 3.1.1 at mu = 0.6 (built directly: from_rotor warns beyond mu = 0.3): from exact
    response spectra, the exact method recovers the input; the report's eq. 3.3.13 infers
    about 50 % too much (cf. the Phase II finding that it gives the wrong trend with mu)."""
    g, mu = 6.0, 0.6
    eq = FlappingEquation(c1=g / 8, a1=g * mu / 6, c2=1.0, a2=g * mu / 6, c3=g / 8, a3=g * mu / 3,
                          th1=0.0, th2=np.pi / 2, th3=0.0)
    truth = FirstOrder(0.8)
    omega = np.arange(1, 33) * 0.125
    nodes = np.linspace(0.0, 4.0, 17)
    measured, _ = _synthetic_measurement(eq, truth, omega, 100.0, np.random.default_rng(2))
    true_band = truth.moment(0, cutoff=4.0)
    found = {}
    for method in ("harmonic", "constant", "report"):
        res = infer_airload_spectrum(measured, eq, nodes, method, rng=3, bootstrap=100,
                                     spectral_window=False)
        found[method] = [float(res[v][0]) / true_band for v in
                         ("band_variance", "band_variance_lower", "band_variance_upper")]
    print("inferred / true band variance [95 % bounds]:", found)
    assert found["harmonic"][1] <= 1.0 <= found["harmonic"][2]
    assert found["report"][1] > 1.2


def test_hat_values_equal_the_tabulated_hat_spectra():
    """The vectorised hat weights against each hat as a rotorrandom.spectra.Tabulated."""
    from rotorrandom.experiment.response_basis import _hat_values

    nodes = np.array([0.0, 0.3, 0.5, 1.0, 2.0, 4.0])
    w = np.concatenate([np.linspace(-5.0, 5.0, 401), nodes, -nodes])
    values = _hat_values(nodes, w)
    for k in range(nodes.size):
        # linear interpolation both ways: round-off
        np.testing.assert_allclose(values[:, k], hat_basis(nodes, k)(w), rtol=0, atol=1e-15)
    # a partition of unity on |omega| <= last node, zero beyond
    inside = np.abs(w) <= nodes[-1]
    np.testing.assert_allclose(values[inside].sum(axis=1), 1.0, rtol=1e-15)
    assert not values[~inside].any()


def test_prediction_from_mean_removed_airload_estimates_at_low_advance_ratio():
    """Section 5.1 at the default rig (mu = 0.3, airload bandwidth U/L ~ 0.1/rev): the
    mean removal of the Welch segments biases the two lowest input bins; left in, the
    1/rev modulation carries the error to the response near 1/rev (bug, fixed)."""
    case = validate(RigCase, {
        "instrumentation": {"airload_pickups": True},
        "record": {"revolutions": 500, "samples_per_rev": 32, "seed": 0},
    })
    analysis = analyze_records(run_rig(case), samples_per_rev=32, resolution=0.0625)
    omega = analysis["omega"].values
    band = omega[(omega >= 0.125) & (omega <= 4)]
    rotor = TeeterRotor(case.rotor.lock_number, case.rotor.advance_ratio)
    inputs = analysis[["alpha_antisymmetric", "alpha_symmetric"]]
    assert inputs["alpha_symmetric"].attrs["detrend"] == "constant"

    def chi2(spectra):
        pred = predict_response(rotor, spectra, band, "harmonic")
        return [goodness_of_fit(pred[n].values, analysis[n].sel(omega=band).values,
                                analysis[n].attrs["dof"], pred[f"{n}_variance"].values)
                ["chi2_per_dof"] for n in ("teeter", "root_moment")]

    fixed = chi2(inputs)
    raw = inputs.copy()
    for name in raw.data_vars:
        raw[name].attrs["detrend"] = "False"  # the biased bins kept as measured
    kept = chi2(raw)
    print("chi2 per dof with the low bins replaced / kept:", fixed, kept)
    # exact model, 63 bins: E = 1 with spread ~0.2 (measured 1.2, 1.2); kept: 5.6, 5.6
    assert max(fixed) < 2
    assert min(kept) > 3
