"""PSD conventions of written results (rotorrandom.spectra.conventions, issue 16).

Checked against closed forms and scipy: the Ornstein-Uhlenbeck process with
correlation sigma^2 exp(-b |tau|) has the two-sided S(omega) = sigma^2 b / (pi
(b^2 + omega^2)) and the one-sided G(f) = 4 sigma^2 b / (b^2 + (2 pi f)^2) per
Hz (Bendat & Piersol, *Random Data*, 4th ed., Table 5.2 and eq. 5.63), which is
what ``scipy.signal.welch(..., scaling="density")`` estimates from a record.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
import xarray as xr

from rotorrandom import units
from rotorrandom.errors import InputError, RotorRandomError
from rotorrandom.spectra import FirstOrder, to_one_sided_hz
from rotorrandom.spectra.conventions import apply_psd_convention, quantity_unit

SIGMA, B = 2.0, 3.0  # m/s, rad/s


def _ou(omega: np.ndarray, frequency_unit: str = "rad/s", quantity: str = "m/s") -> xr.Dataset:
    s = SIGMA**2 * B / (np.pi * (B**2 + omega**2))
    return xr.Dataset(
        {"gust_psd": ("omega", s, units.spectrum_attrs(quantity, frequency_unit)),
         "coherence": ("omega", np.ones_like(omega), {"units": "1"})},
        coords={"omega": ("omega", omega, units.frequency_attrs(frequency_unit))},
    )


def test_one_sided_per_hz_is_the_closed_form():
    omega = np.linspace(-60.0, 60.0, 2401)
    g = apply_psd_convention(_ou(omega), "one-sided-hz")
    f = g["frequency"].values
    expected = 4 * SIGMA**2 * B / (B**2 + (2 * np.pi * f) ** 2)
    np.testing.assert_allclose(g["gust_psd"].values, expected, rtol=1e-14)
    assert f.min() == 0.0
    assert g["gust_psd"].attrs["units"] == "(m/s)2/Hz"
    assert g["gust_psd"].attrs["sides"] == "one"
    assert g["frequency"].attrs["units"] == "Hz"
    assert g.attrs["psd_convention"] == "one-sided-hz"
    # a variable along the frequency that is not a spectrum keeps its values
    np.testing.assert_array_equal(g["coherence"].values, 1.0)


def test_the_variance_is_kept_on_a_symmetric_and_on_a_half_grid():
    full = _ou(np.linspace(-40.0, 40.0, 801))
    half = _ou(np.linspace(0.0, 40.0, 401))
    two = float(full["gust_psd"].integrate("omega"))
    for ds, want in ((full, two), (half, 2 * float(half["gust_psd"].integrate("omega")))):
        got = float(apply_psd_convention(ds, "one-sided-hz")["gust_psd"].integrate("frequency"))
        assert got == pytest.approx(want, rel=1e-13)  # the same trapezoid sums, rescaled
    # and both approach sigma^2 as the band widens (the tail beyond 40 rad/s: 4.8 %)
    assert two == pytest.approx(SIGMA**2 * (2 / np.pi) * np.arctan(40.0 / B), rel=1e-3)


def test_one_sided_matches_scipy_welch_on_a_simulated_record():
    """welch's density of an Ornstein-Uhlenbeck record against the converted closed form.

    The record is 2^20 exact-discretisation steps (dt = 0.01 s); welch with 2^12-point
    Hann segments and 50 % overlap averages ~500 segments, so each bin has a relative
    standard error of about 1/sqrt(500 * 0.7) = 5 %; averaging 20 bins (1-3 Hz) gives
    ~1.2 %, and the band mean is checked to 5 % (4 standard errors).
    """
    rng = np.random.default_rng(16)
    dt, n = 0.01, 2**20
    a = np.exp(-B * dt)
    noise = rng.standard_normal(n) * SIGMA * np.sqrt(1 - a**2)
    x = scipy.signal.lfilter([1.0], [1.0, -a], noise)
    f, pxx = scipy.signal.welch(x, fs=1 / dt, nperseg=2**12, scaling="density")
    band = (f > 1.0) & (f < 3.0)
    omega = 2 * np.pi * f[band]
    g = apply_psd_convention(_ou(omega), "one-sided-hz")["gust_psd"].values
    assert np.mean(pxx[band] / g) == pytest.approx(1.0, abs=0.05)


def test_azimuth_time_is_per_cycle_per_rev_or_per_hz_with_the_rotor_speed():
    nu = np.linspace(0.0, 6.0, 601)
    ds = _ou(nu, "per rev", "rad")
    per_rev = apply_psd_convention(ds, "one-sided-hz")
    assert per_rev["frequency"].attrs["frequency_unit"] == "cycles/rev"
    # n rad per rad of azimuth is n cycles per rev: the same numbers, G = 2 S
    np.testing.assert_array_equal(per_rev["frequency"].values, nu)
    np.testing.assert_allclose(per_rev["gust_psd"].values, 2 * ds["gust_psd"].values,
                               rtol=1e-15)
    assert per_rev["gust_psd"].attrs["units"] == "rad2"
    omega_rotor = 23.1
    hz = apply_psd_convention(ds, "one-sided-hz", rotor_speed=omega_rotor)
    np.testing.assert_allclose(hz["frequency"].values, nu * omega_rotor / (2 * np.pi))
    assert hz["gust_psd"].attrs["units"] == "rad2/Hz"
    for one in (per_rev, hz):
        assert float(one["gust_psd"].integrate("frequency")) == pytest.approx(
            2 * float(ds["gust_psd"].integrate("omega")), rel=1e-13)


def test_per_cycle_per_rev_matches_welch_on_a_record_sampled_in_azimuth():
    """An Ornstein-Uhlenbeck record in azimuth time, b = 0.5 per rev, 64 samples/rev.

    ``welch(fs=64)`` gives the density per cycle/rev; the converted closed form must
    agree in level and in where the spectrum falls (its half-power point is at
    f = b = 0.5 cycles/rev, not at b / 2 pi). 2^20 samples, 2^12-point segments:
    ~500 averages, 5 % per bin; bands of ~20 bins checked to 5 % (4 standard errors).
    """
    rng = np.random.default_rng(61)
    b, spr, n = 0.5, 64, 2**20
    a = np.exp(-b * 2 * np.pi / spr)  # one sample is 2 pi / 64 rad of azimuth
    x = scipy.signal.lfilter([1.0], [1.0, -a], rng.standard_normal(n) * np.sqrt(1 - a**2))
    f, pxx = scipy.signal.welch(x, fs=spr, nperseg=2**12, scaling="density")
    nu = np.linspace(0.0, 8.0, 4001)
    s = b / (np.pi * (b**2 + nu**2))  # unit variance, two-sided per rad/rev
    ds = xr.Dataset({"flap_psd": ("omega", s, units.spectrum_attrs("rad", "per rev"))},
                    coords={"omega": ("omega", nu, units.frequency_attrs("per rev"))})
    g = apply_psd_convention(ds, "one-sided-hz")["flap_psd"]
    for low, high in ((0.1, 0.3), (0.4, 0.6), (1.0, 1.5), (2.0, 3.0)):
        band = (f > low) & (f < high)
        model = np.interp(f[band], g["frequency"].values, g.values)
        assert np.mean(pxx[band] / model) == pytest.approx(1.0, abs=0.05), (low, high)


def test_two_sided_leaves_the_values_and_says_so():
    ds = _ou(np.linspace(-5.0, 5.0, 11))
    same = apply_psd_convention(ds, "two-sided-rad")
    xr.testing.assert_identical(same["gust_psd"], ds["gust_psd"])
    assert same.attrs["psd_convention"] == "two-sided-rad"
    assert "psd_convention" not in ds.attrs  # the input is not changed


@pytest.mark.parametrize(("unit", "frequency_unit", "quantity"), [
    ("Pa2/(rad s-1)", "rad/s", "Pa"), ("(N m)2/(rad s-1)", "rad/s", "N m"),
    ("rad2", "per rev", "rad"), ("1", "per rev", "1"), ("(m/s)2/Hz", "Hz", "m/s"),
])
def test_quantity_unit_is_recovered_from_the_density_unit(unit, frequency_unit, quantity):
    da = xr.DataArray([1.0], name="s", attrs={"units": unit, "frequency_unit": frequency_unit})
    assert quantity_unit(da) == quantity


def test_to_one_sided_hz_keeps_the_quantity_unit_of_a_result():
    """The issue's report: a bending result converted to '(1)^2/Hz' instead of 'Pa2/Hz'."""
    omega = np.linspace(0.0, 10.0, 11)
    da = xr.DataArray(np.ones(11), dims="omega", name="stress_psd",
                      coords={"omega": ("omega", omega, units.frequency_attrs("rad/s"))},
                      attrs={"units": "Pa2/(rad s-1)", "sides": "two", "frequency_unit": "rad/s"})
    assert to_one_sided_hz(da).attrs["units"] == "Pa2/Hz"
    spectrum = FirstOrder(bandwidth=0.5)
    assert to_one_sided_hz(spectrum, [0.0, 1.0]).attrs["units"] == units.spectrum(
        spectrum.quantity_unit, "cycles/rev")


def test_bad_inputs_name_the_field():
    ds = _ou(np.linspace(-1.0, 1.0, 5))
    with pytest.raises(RotorRandomError, match="psd_convention = 'one-sided'"):
        apply_psd_convention(ds, "one-sided")
    with pytest.raises(InputError, match="rotor_speed = -1"):
        apply_psd_convention(ds, "one-sided-hz", rotor_speed=-1.0)
    bare = xr.Dataset({"p": ("x", [1.0, 2.0], {"sides": "two", "units": "1"})})
    with pytest.raises(InputError, match="frequency coordinate"):
        apply_psd_convention(bare, "one-sided-hz")
    wrong = xr.DataArray([1.0], name="s", attrs={"units": "Pa", "frequency_unit": "rad/s"})
    with pytest.raises(InputError, match="not a spectral density"):
        quantity_unit(wrong)


def test_a_coordinate_without_attrs_takes_the_spectrum_frequency_unit():
    omega = np.linspace(-3.0, 3.0, 7)
    da = xr.DataArray(np.ones(7), dims="omega", coords={"omega": omega}, name="s",
                      attrs=units.spectrum_attrs("m", "rad/s"))
    one = to_one_sided_hz(da)
    np.testing.assert_allclose(one["frequency"].values, omega[3:] / (2 * np.pi))
    assert one.attrs["units"] == "m2/Hz"
    assert "frequency_unit" not in da["omega"].attrs  # the input is not changed


def test_only_bounds_of_a_dataarray_are_converted_with_it():
    omega = np.linspace(0.0, 2.0, 3)
    da = xr.DataArray(
        np.ones(3), dims="omega", name="s", attrs=units.spectrum_attrs("m", "rad/s"),
        coords={"omega": ("omega", omega, units.frequency_attrs("rad/s")),
                "lower": ("omega", np.full(3, 0.5)), "period": ("omega", [1.0, 2.0, 3.0])})
    one = to_one_sided_hz(da)
    np.testing.assert_allclose(one["lower"].values, 4 * np.pi * 0.5)  # a bound: converted
    np.testing.assert_array_equal(one["period"].values, [1.0, 2.0, 3.0])  # not a bound
