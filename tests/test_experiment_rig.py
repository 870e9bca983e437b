"""The virtual Section 5.2 rig: teeter equation, records, hot-wire coherence, CLI."""

from __future__ import annotations

import re

import numpy as np
import pytest
import xarray.testing as xr_testing
from click.testing import CliRunner
from scipy.integrate import quad

from rotorrandom.cases import validate
from rotorrandom.cases.rig import RigCase
from rotorrandom.errors import CaseError
from rotorrandom.experiment.analysis import analyze_records
from rotorrandom.experiment.formats import read_records
from rotorrandom.experiment.prediction import goodness_of_fit
from rotorrandom.experiment.response_basis import response_matrix
from rotorrandom.experiment.virtual_rig import _teeter_response, rig_truth, run_rig
from rotorrandom.flapping import TeeterRotor
from rotorrandom.periodic import covariance
from rotorrandom.spectra import FirstOrder


def _blade_moment(g, mu, psi, beta, beta_dot, alpha):
    """gamma M_F of one rigid blade (Johnson 1980 ch. 5) by numerical spanwise integration.

    Lift per span ~ u_T^2 alpha - u_T u_P, u_T = r + mu sin psi, u_P = r beta' + mu beta cos psi;
    moment about the hinge = (gamma/2) int_0^1 r (...) dr.
    """

    def integrand(r):
        ut = r + mu * np.sin(psi)
        up = r * beta_dot + mu * beta * np.cos(psi)
        return r * (ut**2 * alpha - ut * up)

    return 0.5 * g * quad(integrand, 0.0, 1.0, epsabs=1e-13)[0]


def test_teeter_equation_is_half_difference_of_blade_equations():
    g, mu = 6.5, 0.7
    system = TeeterRotor(g, mu).to_periodic_system()
    rng = np.random.default_rng(3)
    for psi in rng.uniform(0, 2 * np.pi, 5):
        beta, beta_dot, a1, a2 = rng.normal(size=4)
        A, B, C, D = (m[0].real for m in system.matrices(np.array([psi])))
        x, u = np.array([beta, beta_dot]), np.array([(a1 - a2) / 2, (a1 + a2) / 2])
        m1 = _blade_moment(g, mu, psi, beta, beta_dot, a1)
        m2 = _blade_moment(g, mu, psi + np.pi, -beta, -beta_dot, a2)
        # blade i: beta_i'' + beta_i = gamma M_F,i + hub moment; teeter hinge: half difference
        beta_ddot = (m1 - m2) / 2 - beta
        root = (m1 + m2) / 2  # beta_1 + beta_2 = 0, so inertia cancels in the half sum
        np.testing.assert_allclose((A @ x + B @ u)[1], beta_ddot, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose((C @ x + D @ u)[1], root, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose((C @ x + D @ u)[0], beta, rtol=1e-14)


def test_hover_teeter_and_root_moment_closed_form():
    g = 6.0
    rotor = TeeterRotor(g, 0.0)
    sa, ss = FirstOrder(0.7), FirstOrder(1.3, intensity=2.0)
    w = np.linspace(0.0, 3.0, 31)
    psd = rotor.response_psd(sa, ss, w)
    h = 1.0 / (1 - w**2 + 1j * g / 8 * w)  # eq. 3.2.2 with c1 = g/8, c2 = 1
    # mu = 0: a constant system, no harmonic truncation; round-off only (measured 2e-15)
    np.testing.assert_allclose(psd["teeter"], (g / 8) ** 2 * np.abs(h) ** 2 * sa(w), rtol=1e-9)
    np.testing.assert_allclose(psd["root_moment"], (g / 8) ** 2 * ss(w), rtol=1e-9)


def _case(**sections) -> RigCase:
    return validate(RigCase, sections)


@pytest.fixture(scope="module")
def high_mu_records():
    case = _case(
        rotor={"advance_ratio": 0.8},
        turbulence={"scale_length": 1.0},
        record={"revolutions": 300, "samples_per_rev": 32, "seed": 11},
    )
    record = run_rig(case)
    return case, record, analyze_records(record, samples_per_rev=32, resolution=0.125)


def test_rig_spectra_match_exact_model(high_mu_records):
    """Welch spectra of the rig records against the model smoothed by the Welch window."""
    case, _, analysis = high_mu_records
    omega = analysis["omega"].values
    band = (omega >= 0.25) & (omega <= 6.0)
    nodes = np.linspace(0.0, 16.0, 513)  # truth on a fine hat grid (Nyquist 16/rev)
    truth = rig_truth(case, nodes)
    x = np.concatenate([truth["alpha_antisymmetric"].values, truth["alpha_symmetric"].values])
    rotor = TeeterRotor(case.rotor.lock_number, case.rotor.advance_ratio)
    window = {
        "segment_length": analysis["teeter"].attrs["segment_length"],
        "sample_rate": analysis["teeter"].attrs["sample_rate"],
    }
    chi2 = {}
    for method in ("harmonic", "averaged"):
        m = response_matrix(rotor, omega[band], nodes, method, spectral_window=window)
        model = m.values.reshape(2, band.sum(), -1) @ x
        for p, name in enumerate(("teeter", "root_moment")):
            g = goodness_of_fit(model[p], analysis[name].values[band], analysis[name].attrs["dof"])
            chi2[method, name] = g["chi2_per_dof"]
    print("chi2 per dof of the rig spectra:", chi2)
    # Exact model: E = 1, spread sqrt((2 + 12/nu)/n) ~ 0.2 for n = 47 bins; 1.8 is 4 sigma.
    # (The rig synthesises the gusts with random phases and exact amplitudes, so its
    # estimates scatter a little less than chi-square: values near 0.6-0.9 are usual.)
    assert chi2["harmonic", "teeter"] < 1.8
    assert chi2["harmonic", "root_moment"] < 1.8
    # The constant-coefficient model misses the 1/rev couplings at mu = 0.8.
    assert chi2["averaged", "teeter"] > 5
    assert chi2["averaged", "root_moment"] > 5


def test_hotwire_coherence_recovers_scale_length():
    case = _case(
        turbulence={"scale_length": 4.0},
        record={"revolutions": 1500, "samples_per_rev": 16, "seed": 5},
    )
    analysis = analyze_records(run_rig(case), samples_per_rev=16)
    fit, err = analysis.attrs["scale_length"], analysis.attrs["scale_length_error"]
    print(f"scale length {fit:.3f} +- {err:.3f} m (true 4.0)")
    # 3 standard errors (least-squares error of the fit); and the record must pin L to 35 %
    assert abs(fit - 4.0) < 3 * err
    assert err / 4.0 < 0.35


def test_root_strains_equal_but_for_noise(high_mu_records):
    _, record, analysis = high_mu_records
    diff = record["root_strain_1"] - record["root_strain_2"]
    # the difference is the two gauges' independent noise: rms sqrt(2) x 1e-6
    assert float(diff.std()) == pytest.approx(np.sqrt(2) * 1e-6, rel=0.05)
    assert float(analysis["strain_coherence"].sel(omega=slice(0.2, 4)).min()) > 0.99


def test_rig_is_reproducible_and_case_is_validated():
    case = _case(record={"revolutions": 16, "samples_per_rev": 16, "seed": 2})
    a, b = run_rig(case), run_rig(case)
    np.testing.assert_array_equal(a["flapping"].values, b["flapping"].values)
    with pytest.raises(CaseError, match=r"lock_numbr.*did you mean 'lock_number'"):
        validate(RigCase, {"rotor": {"lock_numbr": 5}})
    with pytest.raises(CaseError, match="revolutions"):
        validate(RigCase, {"record": {"revolutions": 2}})


def test_cli_rig_and_analyze(tmp_path):
    from rotorrandom.cli import main
    from rotorrandom.results import save_dataset

    case = tmp_path / "rig.toml"
    case.write_text("[record]\nrevolutions = 500\nsamples_per_rev = 32\n"
                    "[rotor]\nadvance_ratio = 0.5\n")
    runner = CliRunner()
    res = runner.invoke(main, ["rig", str(case), "--out", str(tmp_path / "rig"),
                               "--no-figure", "--revolutions", "96"])
    assert res.exit_code == 0, res.output
    assert "96 revolutions" in res.output
    recs = {s: read_records(tmp_path / "rig" / f"records.{s}") for s in ("nc", "csv", "uff")}
    for s in ("csv", "uff"):
        np.testing.assert_array_equal(recs[s]["flapping"].values, recs["nc"]["flapping"].values)
    common = ["--case", str(case), "--samples-per-rev", "32", "--resolution", "0.25",
              "--bootstrap", "10"]
    res = runner.invoke(main, ["analyze", str(tmp_path / "rig" / "records.csv"), *common,
                               "--out", str(tmp_path / "an"), "--method", "harmonic"])
    assert res.exit_code == 0, res.output
    assert "harmonic" in res.output
    assert (tmp_path / "an" / "airload_harmonic.nc").is_file()
    # a real test's channel names, mapped onto the standard ones
    save_dataset(recs["nc"].rename(flapping="BETA", azimuth_pulse="OPR"), tmp_path / "daq.nc")
    res = runner.invoke(main, ["analyze", str(tmp_path / "daq.nc"), *common,
                               "--out", str(tmp_path / "an2"), "--method", "averaged",
                               "--channel", "flapping=BETA", "--channel", "azimuth_pulse=OPR"])
    assert res.exit_code == 0, res.output
    # a bad record: NaN in a channel -> clear error naming the channel, exit code 1
    bad = recs["nc"].copy(deep=True)
    bad["hotwire_2"].values[100] = np.nan
    save_dataset(bad, tmp_path / "bad.nc")
    res = runner.invoke(main, ["analyze", str(tmp_path / "bad.nc"), "--out", str(tmp_path / "x")])
    assert res.exit_code == 1
    assert "hotwire_2" in res.output
    assert "NaN" in res.output


def test_rig_response_equals_time_stepping_steady_state():
    """The rig's frequency-domain periodic steady state against solve_ivp on the same input."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import make_interp_spline

    revs, per_rev, psi0 = 8, 32, 0.7
    rotor = TeeterRotor(6.0, 0.8)
    m = revs * per_rev
    rng = np.random.default_rng(1)
    spec = np.zeros((m, 2), complex)
    k = np.arange(1, 3 * revs)  # smooth input: harmonics below 3/rev
    spec[k] = rng.normal(size=(k.size, 2)) + 1j * rng.normal(size=(k.size, 2))
    spec[-k] = np.conj(spec[k])
    u = np.fft.ifft(spec, axis=0).real
    y = _teeter_response(rotor, u, revs, psi0, 8)
    system = rotor.to_periodic_system()
    periods = 4  # transients decay as exp(-(g/16) psi): exp(-0.375 * 2 pi * 24) ~ 1e-25
    psi = psi0 + 2 * np.pi * np.arange(periods * m + 1) / per_rev
    spline = make_interp_spline(psi, np.vstack([np.tile(u, (periods, 1)), u[:1]]), k=3)

    def rhs(t, x):
        a, b, _, _ = system.matrices(np.array([t]))
        return a[0].real @ x + b[0].real @ spline(t)

    last = psi[(periods - 1) * m : periods * m]
    sol = solve_ivp(rhs, (psi0, last[-1]), [0.0, 0.0], t_eval=last, rtol=1e-10, atol=1e-13)
    # differences: spline vs trigonometric interpolation of the input (~(omega h)^4 / 384 at
    # 3/rev, h = 2 pi/32, about 1e-5) and the harmonic truncation N = 8 (below 1e-8)
    np.testing.assert_allclose(sol.y[0], y[:, 0], atol=1e-4 * np.abs(y[:, 0]).max())


def test_azimuth_statistics_of_a_modulated_process():
    """Mean 0.3 sin 2psi and rms (1 + 0.5 cos psi) sigma, known in closed form."""
    from rotorrandom.experiment.analysis import azimuth_statistics
    from rotorrandom.experiment.azimuth import to_azimuth
    from rotorrandom.experiment.records import make_record

    per_rev, revs, sigma = 64, 400, 0.2
    n = per_rev * revs
    psi = 2 * np.pi * (np.arange(n) + 0.5) / per_rev
    # unit-variance Gaussian noise band-limited to 8/rev (a response, not sensor noise:
    # resampling keeps it, as it does rotor responses, while it would filter white noise)
    spec = np.zeros(n // 2 + 1, complex)
    band = slice(1, 8 * revs)
    rng = np.random.default_rng(4)
    spec[band] = rng.normal(size=8 * revs - 1) + 1j * rng.normal(size=8 * revs - 1)
    noise = np.fft.irfft(spec, n)
    noise /= noise.std()
    x = 0.3 * np.sin(2 * psi) + (1 + 0.5 * np.cos(psi)) * sigma * noise
    pulse = np.where(np.mod(psi, 2 * np.pi) < 0.5, 5.0, 0.0)
    fs = per_rev * 10.0  # 10 rev/s
    rec = make_record({"flapping": x, "azimuth_pulse": pulse}, fs,
                      {"flapping": "rad", "azimuth_pulse": "V"})
    stats = azimuth_statistics(to_azimuth(rec, per_rev), bins=16)
    centre = stats["azimuth_bin"].values
    # bins are 4 samples wide: the exact bin averages of the mean and variance
    fine = centre[:, None] + (np.arange(4) - 1.5)[None, :] * 2 * np.pi / per_rev
    mean_exact = (0.3 * np.sin(2 * fine)).mean(axis=1)
    # variance over a bin's samples = mean modulated variance + spread of the mean
    var_exact = ((1 + 0.5 * np.cos(fine)) ** 2 * sigma**2).mean(axis=1) + (
        0.3 * np.sin(2 * fine)
    ).var(axis=1)
    z_mean = (stats["flapping_mean"] - mean_exact) / stats["flapping_mean_error"]
    z_var = (stats["flapping_variance"] - var_exact) / stats["flapping_variance_error"]
    # the stated standard errors (revolutions independent; the 4 samples of a bin in one
    # revolution are strongly correlated at 8/rev bandwidth): all bins within 4 errors
    assert float(np.max(np.abs(z_mean))) < 4
    assert float(np.max(np.abs(z_var))) < 4


def test_record_length_check_against_plan():
    from rotorrandom.estimation import psd
    from rotorrandom.experiment.analysis import record_length_check

    x = np.random.default_rng(0).standard_normal(8192)
    est = psd(x, 10.0, segment_length=256)
    achieved = est.attrs["random_error"]
    ok = record_length_check(est, 1.2 * achieved)
    assert ok["long_enough"]
    short = record_length_check(est, 0.5 * achieved)
    # halving the error needs four times the averages: about four times the record
    assert not short["long_enough"]
    assert short["needed_duration"] / short["record_duration"] == pytest.approx(4.0, rel=0.1)
    assert "TOO SHORT" in short["message"]


def test_rig_response_variance_over_azimuth_equals_periodic_lyapunov():
    """Cyclostationary check: variance against azimuth of the rig's periodic response vs
    the periodic Lyapunov covariance of T-1/T-2 with shaping filters for the inputs."""
    from rotorrandom.simulation import gaussian_record

    revs, per_rev = 600, 32
    rotor = TeeterRotor(6.0, 0.8)
    inputs = [FirstOrder(0.5), FirstOrder(0.8, intensity=2.0)]
    u = np.column_stack([
        gaussian_record(s, 2 * np.pi * revs, per_rev / (2 * np.pi), rng=seed).values
        for s, seed in zip(inputs, (1, 2), strict=True)
    ])
    y = _teeter_response(rotor, u, revs, 0.0, 8).reshape(revs, per_rev, 2)
    sampled = y.var(axis=0, ddof=1)
    system = rotor.to_periodic_system().series([s.shaping_filter() for s in inputs])
    exact = covariance(system, azimuth=2 * np.pi * np.arange(per_rev) / per_rev)
    exact = exact["output_variance"].values  # (azimuth, output)
    # the rig's synthesis drops the zero-frequency bin (zero-mean record): that removes
    # S(0) d_omega of the input variance, d_omega = 1/revs, negligible here.
    # Sampling error of a variance from R independent revolutions: sqrt(2/R) = 5.8 %
    # (the teeter mode decorrelates within ~0.4 rev at damping g/16 = 0.375 per rad).
    z = (sampled - exact) / (exact * np.sqrt(2 / revs))
    print("max |z| of variance over azimuth:", np.abs(z).max(axis=0))
    assert np.abs(z).max() < 4.5  # 64 points, 4.5 sigma
    # the modulation is real: the root-moment variance varies over the revolution
    assert exact[:, 1].max() / exact[:, 1].min() > 1.3


# ----------------------------------------------------------------------------- the rig case
def _write(tmp_path, text: str):
    path = tmp_path / "case.toml"
    path.write_text(text)
    return path


def test_packaged_rig_case_is_the_schema_defaults():
    from rotorrandom.cases.rig import load_rig_case

    # rig_default.toml lists the defaults; it must say what the schema says
    assert load_rig_case() == RigCase()
    assert load_rig_case("rig") == RigCase()
    rotor, gust = RigCase().build()
    assert rotor == TeeterRotor(6.0, 0.3)
    # sigma_w = intensity x tunnel speed, U = mu Omega R = 0.3 x 40 x 1.372 m/s
    assert gust.variance() == pytest.approx((0.1 * 0.3 * 40.0 * 1.372) ** 2, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[rotr]\nlock_number = 5.0\n", r"\[rotr\]: unknown table \(did you mean \[rotor\]\?\)"),
        ("[probe]\nseparation = 1.0\n", r"\[probe\]: unknown table \(did you mean \[probes\]\?\)"),
        ("[gust]\nsigma = 1.0\n", r"\[gust\]: unknown table; valid tables: rotor, turbulence"),
    ],
)
def test_unknown_or_misspelt_table_is_refused(tmp_path, text, message):
    from rotorrandom.cases.rig import load_rig_case

    with pytest.raises(CaseError, match=message):
        load_rig_case(_write(tmp_path, text))


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[rotor]\nlock_number = true\n", "rotor.lock_number = True"),
        ("[rotor]\nradius = \"1.3\"\n", "rotor.radius = '1.3'"),
        ("[rotor]\nrotor_speed = [40.0]\n", "rotor.rotor_speed = [40.0]"),
        ("[turbulence]\nintensity = false\n", "turbulence.intensity = False"),
    ],
)
def test_bool_string_or_list_for_a_float_is_refused(tmp_path, text, key):
    from rotorrandom.cases.rig import load_rig_case

    with pytest.raises(CaseError, match=re.escape(key) + ": Input should be a valid number"):
        load_rig_case(_write(tmp_path, text))


def test_lock_number_limit_is_one_rule_for_schema_and_rotor():
    from rotorrandom.errors import InputError

    with pytest.raises(InputError) as api:
        TeeterRotor(150.0, 0.3)
    with pytest.raises(CaseError) as case:
        validate(RigCase, {"rotor": {"lock_number": 150.0}})
    assert str(api.value) == "lock_number = 150.0: allowed is a finite number in (0, 100]"
    assert f"rotor.{api.value}" in str(case.value)
    # the same for the advance ratio; the rig itself also needs a flow (mu > 0)
    with pytest.raises(InputError, match=r"advance_ratio = 11.0: allowed is .* in \[0, 10\]"):
        TeeterRotor(6.0, 11.0)
    with pytest.raises(CaseError, match=r"rotor.advance_ratio = 11.0: allowed is .* in \[0, 10\]"):
        validate(RigCase, {"rotor": {"advance_ratio": 11.0}})
    with pytest.raises(CaseError, match=r"rotor.advance_ratio = 0.0: .*needs a flow"):
        validate(RigCase, {"rotor": {"advance_ratio": 0.0}})
    with pytest.raises(CaseError, match=r"rotor.rotor_speed = 0.0: .*spins"):
        validate(RigCase, {"rotor": {"rotor_speed": 0.0}})
    # values the rig's old own limits refused (le=30, le=1.0) are now inside the one rule
    assert validate(RigCase, {"rotor": {"lock_number": 40.0, "advance_ratio": 1.5}})


def test_overrides_are_validated_by_the_schema():
    from rotorrandom.studies.rig import rig_study

    with pytest.raises(CaseError, match=r"record.revolutions = 2: .*greater than or equal to 8"):
        rig_study(revolutions=2)
    case = _case(record={"revolutions": 16, "samples_per_rev": 16})
    assert case.with_record(seed=4, revolutions=None).record == case.record.model_copy(
        update={"seed": 4}
    )


def test_option_words_are_checked_in_one_phrasing():
    from rotorrandom.errors import InputError
    from rotorrandom.experiment.formats import write_records
    from rotorrandom.experiment.records import validate_record

    record = run_rig(_case(record={"revolutions": 8, "samples_per_rev": 16}))
    with pytest.raises(InputError, match=r"repair = 'interpolate': allowed values are 'none', "
                                         r"'interpolate-gaps' \(did you mean 'interpolate-gaps'"):
        validate_record(record, repair="interpolate")
    with pytest.raises(InputError, match=r"format = 'hdf5': allowed values are 'netcdf'"):
        write_records(record, "x.nc", format="hdf5")
    rotor = TeeterRotor(6.0, 0.3)
    with pytest.raises(InputError, match=r"method = 'harmonik': .*did you mean 'harmonic'"):
        rotor.to_periodic_system("harmonik")
    with pytest.raises(InputError, match=r"method = 'report': allowed values for a TeeterRotor"):
        response_matrix(rotor, [0.5], np.linspace(0, 2, 5), "report")
    with pytest.raises(InputError, match=r"channels = \{'flaping': 'B'\}: .*mean 'flapping'"):
        analyze_records(record, samples_per_rev=16, channels={"flaping": "B"})


def test_analysis_takes_the_calibration_from_the_case():
    """Without the rig attrs in the record, the study uses the case's one calibration."""
    from rotorrandom.studies.analysis import analysis_study

    case = _case(record={"revolutions": 64, "samples_per_rev": 16, "seed": 1})
    record = run_rig(case)
    bare = record.copy()
    for key in ("strain_per_moment", "probe_separation", "mean_speed"):
        del bare.attrs[key]
    kw = {"samples_per_rev": 16, "resolution": 0.25, "methods": ["harmonic"], "bootstrap": 0}
    full, calibrated = analysis_study(record, case, **kw), analysis_study(bare, case, **kw)
    assert record.attrs["strain_per_moment"] == case.strain_per_moment
    xr_testing.assert_identical(full.analysis, calibrated.analysis)
    where = {"stage": "inference", "method": "harmonic", "output": "teeter"}  # sel has method=
    assert float(full.fit["chi2_per_dof"].sel(where)) > 0
    assert "prediction" not in full.fit["stage"].values  # no airload pick-ups


def test_cli_bad_case_exits_1_without_output(tmp_path):
    from rotorrandom.cli import main

    runner = CliRunner()
    bad = _write(tmp_path, "[rotr]\nlock_number = 5.0\n")
    res = runner.invoke(main, ["rig", str(bad), "--out", str(tmp_path / "rig"), "--no-figure"])
    assert res.exit_code == 1
    assert "[rotr]: unknown table (did you mean [rotor]?)" in res.output
    assert not (tmp_path / "rig").exists()
    res = runner.invoke(main, ["rig", "--revolutions", "2", "--out", str(tmp_path / "rig")])
    assert res.exit_code == 1
    assert "record.revolutions = 2" in res.output
    assert not (tmp_path / "rig").exists()
    missing = str(tmp_path / "nosuch.toml")
    res = runner.invoke(main, ["rig", missing, "--out", str(tmp_path / "rig")])
    assert res.exit_code == 1
    assert "does not exist" in res.output
    assert not (tmp_path / "rig").exists()
    good = _write(tmp_path, "[record]\nrevolutions = 16\nsamples_per_rev = 16\n")
    res = runner.invoke(main, ["rig", str(good), "--out", str(tmp_path / "ok"), "--no-figure",
                               "--format", "netcdf"])
    assert res.exit_code == 0, res.output
    (tmp_path / "case.toml").write_text("[rotor]\nlock_number = true\n")
    res = runner.invoke(main, ["analyze", str(tmp_path / "ok" / "records.nc"), "--case",
                               str(tmp_path / "case.toml"), "--out", str(tmp_path / "an")])
    assert res.exit_code == 1
    assert "rotor.lock_number = True" in res.output
    assert not (tmp_path / "an").exists()
