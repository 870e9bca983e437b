"""Sample records of stationary Gaussian turbulence (or loads) from a spectrum.

The spectral representation method (Shinozuka & Deodatis, "Simulation of
stochastic processes by spectral representation", Appl. Mech. Rev. 44(4),
1991, eqs. 40-46 for the multi-variate case): on the FFT grid
``omega_l = l * d_omega`` a record of point ``j`` is

    x_j(t) = 2 sum_m sum_l |H_jm(omega_l)| sqrt(d_omega) cos(omega_l t - theta_jm(omega_l) + phi_ml)

with independent phases ``phi_ml`` uniform on [0, 2 pi) and ``H`` a factor of the
cross-spectral matrix at each frequency. It is evaluated with one inverse real
FFT per point (``numpy.fft.irfft``), and the factorisation is one batched call
over all frequencies (``numpy.linalg.cholesky`` or ``numpy.linalg.eigh``).

Conventions of this package: spectra are two-sided in angular frequency
(variance = integral over all omega), and a cross-spectrum is
``S_jk(omega) = E[X_j*(omega) X_k(omega)]`` (eq. 2.1.6, the convention of
``scipy.signal.csd(x_j, x_k)``). Time is in the unit of the spectrum's
frequency: azimuth (Omega = 1, frequency per rev) or seconds (rad/s).

Departures and properties, stated:

- The record is periodic with period ``duration`` (FFT synthesis), and its
  variance is not random: it equals ``2 sum_l S(omega_l) d_omega`` exactly
  (a property of random-phase synthesis; the values are Gaussian only
  asymptotically, by the central limit theorem over the many harmonics).
- Power above the Nyquist frequency ``pi * sample_rate`` is left out (not
  aliased), and so are the zero-frequency and Nyquist bins (the record has zero
  mean); the variance lost is ``2 * integral_{omega_N}^inf S`` plus ``O(d_omega)``.
- Shinozuka & Deodatis use double-indexed frequencies ``(l + m/p) d_omega`` so
  that each record is ergodic in correlation; here all points share the FFT
  grid, so cross-correlations are ergodic only over an ensemble of records
  (cross-spectra are still exact in expectation).

For one point the method is that of ``pyExSi.random_gaussian`` (Newland,
*An Introduction to Random Vibrations*, 2005), and with the same Generator this
module reproduces that function's output exactly (tested). pyExSi itself is not
a runtime dependency: it is one point only, works in one-sided spectra per Hz,
and declares pytest and pylint as its runtime requirements.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.options import Factorization, check_option
from rotorrandom.randomness import RandomArgument, as_generator

__all__ = ["correlated_records", "gaussian_record", "synthesis_grid"]

def synthesis_grid(duration: float, sample_rate: float) -> tuple[int, np.ndarray]:
    """Number of samples and the angular frequencies ``omega_l`` of the FFT grid.

    Parameters
    ----------
    duration : float
        Record length (azimuth, or seconds for an SI spectrum).
    sample_rate : float
        Samples per unit time.

    Returns
    -------
    n_samples : int
    omega : ndarray, shape (n_samples // 2 + 1,)
        ``2 pi * numpy.fft.rfftfreq(n_samples, 1 / sample_rate)``.
    """
    for name, value in (("duration", duration), ("sample_rate", sample_rate)):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{name} = {value!r}: must be a positive finite number")
    n_samples = round(duration * sample_rate)
    if n_samples < 4:
        raise InputError(
            f"duration * sample_rate = {duration * sample_rate!r} samples: at least 4 are needed"
        )
    return n_samples, 2 * np.pi * np.fft.rfftfreq(n_samples, 1.0 / sample_rate)


def _factor(csd: np.ndarray, factorization: str) -> np.ndarray:
    """Batched factor ``H`` with ``H H^H = conj(S)`` for every frequency (see module doc)."""
    target = np.conj(csd)
    if factorization == "cholesky":
        try:
            return np.linalg.cholesky(target)
        except np.linalg.LinAlgError:
            raise InputError(
                "csd_function: the cross-spectral matrix is not positive definite at some "
                "frequency, so factorization='cholesky' fails; use factorization='eigen' for "
                "positive semidefinite (e.g. fully coherent) matrices"
            ) from None
    values, vectors = np.linalg.eigh(target)
    scale = np.max(np.abs(values), axis=-1, keepdims=True)
    if np.any(values < -1e-10 * scale - 1e-300):
        worst = float(np.min(values / np.where(scale > 0, scale, 1)))
        raise InputError(
            "csd_function: the cross-spectral matrix has a negative eigenvalue "
            f"(relative {worst:.3g}) at some frequency; allowed is a Hermitian positive "
            "semidefinite matrix"
        )
    # Eigenvalues at rounding level (|lambda| < 1e-10 max) are zero: their square roots
    # (~1e-8 of the amplitude) would otherwise add noise to a rank-deficient matrix.
    values = np.where(values < 1e-10 * scale, 0.0, values)
    return vectors * np.sqrt(values)[..., None, :]


def correlated_records(
    csd_function: Callable[[np.ndarray], np.ndarray],
    duration: float,
    sample_rate: float,
    rng: RandomArgument = None,
    *,
    records: int = 1,
    factorization: Factorization = "cholesky",
    frequency_unit: str = "per rev",
    points: np.ndarray | None = None,
) -> xr.DataArray:
    """Records at many points with a given cross-spectral matrix (spectral representation).

    Shinozuka & Deodatis (1991), eqs. 40-46, evaluated by FFT; see the module
    docstring for the conventions and the properties of the records.

    Parameters
    ----------
    csd_function : callable
        ``omega (n,) -> (n, p, p)`` complex Hermitian cross-spectral matrix, two-sided
        in omega, ``S_jk = E[X_j* X_k]`` (eq. 2.1.6; e.g.
        ``GustLoads.cross_spectral_matrix``).
    duration, sample_rate : float
        Record length and samples per unit time; the grid is
        :func:`synthesis_grid`.
    rng : int, SeedSequence, Generator or None
        Randomness (STYLE item 12).
    records : int
        Number of independent records (ensemble members).
    factorization : {"cholesky", "eigen"}
        Factor of the matrix at each frequency: Cholesky (Shinozuka & Deodatis)
        needs it positive definite; "eigen" (``V sqrt(Lambda)``) also takes
        semidefinite matrices, e.g. fully correlated points.
    frequency_unit : str
        Recorded in attrs ("per rev": time is azimuth; "rad/s": seconds).
    points : array, optional
        Coordinate values of the points (default 0..p-1).

    Returns
    -------
    xarray.DataArray
        Dims ``(record, time, point)``.
    """
    check_option("factorization", factorization, Factorization)
    if not (isinstance(records, int | np.integer) and records >= 1):
        raise InputError(f"records = {records!r}: must be a positive int")
    n_samples, omega = synthesis_grid(duration, sample_rate)
    generator = as_generator(rng)
    csd = np.asarray(csd_function(omega))
    if csd.ndim != 3 or csd.shape[0] != omega.size or csd.shape[1] != csd.shape[2]:
        raise InputError(
            f"csd_function returned shape {csd.shape}: allowed is (n_omega, p, p) = "
            f"({omega.size}, p, p)"
        )
    if not np.allclose(csd, np.conj(np.swapaxes(csd, 1, 2)), rtol=1e-10, atol=1e-300):
        raise InputError("csd_function: the cross-spectral matrix is not Hermitian")
    n_points = csd.shape[1]
    # Zero-frequency and Nyquist bins carry no power (zero-mean records, see module doc).
    csd = csd.copy()
    csd[0] = 0.0
    if n_samples % 2 == 0:
        csd[-1] = 0.0
    factor = np.zeros_like(csd, dtype=complex)
    keep = np.any(np.abs(csd) > 0, axis=(1, 2))
    factor[keep] = _factor(csd[keep], factorization)
    # Phases drawn per record as (frequency, point), the order pyExSi uses for one point.
    phases = generator.uniform(0.0, 1.0, size=(records, omega.size, n_points)) * (2 * np.pi)
    # Amplitude of bin l: sqrt(2 pi N fs) H e^{i phi}; irfft then gives variance
    # sum_l 2 S(omega_l) d_omega (pyExSi's sqrt(G N fs / 2) with G = 4 pi S one-sided per Hz).
    spectra = np.einsum("fpm,rfm->rfp", factor, np.exp(1j * phases))
    spectra *= np.sqrt(2 * np.pi * n_samples * sample_rate)
    values = np.fft.irfft(spectra, n=n_samples, axis=1)
    time = np.arange(n_samples) / sample_rate
    return xr.DataArray(
        values,
        dims=("record", "time", "point"),
        coords={
            "record": np.arange(records),
            "time": time,
            "point": np.arange(n_points) if points is None else np.asarray(points),
        },
        name="record",
        attrs={
            "method": "spectral representation (Shinozuka & Deodatis 1991), FFT",
            "factorization": factorization,
            "frequency_unit": frequency_unit,
            "time_unit": "azimuth (rad)" if frequency_unit == "per rev" else "s",
            "sample_rate": float(sample_rate),
            # n_samples = round(duration * sample_rate): the record's true length
            "duration": n_samples / float(sample_rate),
            "frequency_spacing": float(omega[1]),
        },
    )


def gaussian_record(
    spectrum: Callable[[np.ndarray], np.ndarray],
    duration: float,
    sample_rate: float,
    rng: RandomArgument = None,
) -> xr.DataArray:
    """One stationary Gaussian record with the given two-sided PSD (spectral representation).

    The one-point case of :func:`correlated_records`; identical to
    ``pyExSi.random_gaussian(N, 4 pi S(2 pi f), sample_rate, rng)`` with the
    zero-frequency and Nyquist values set to zero (Newland 2005; pyExSi takes a
    one-sided PSD per Hz, ours is two-sided in omega: ``G(f) = 4 pi S(omega)``).

    Parameters
    ----------
    spectrum : rotorrandom.spectra.Spectrum or callable
        ``omega -> S(omega)``, two-sided in omega (any spectrum of
        :mod:`rotorrandom.spectra`, including tabulated ones).
    duration, sample_rate : float
        Record length and samples per unit time (azimuth if the spectrum is per
        rev).
    rng : int, SeedSequence, Generator or None
        Randomness.

    Returns
    -------
    xarray.DataArray
        Dim ``time``; attrs as :func:`correlated_records`, plus ``units`` (the quantity's).
    """
    unit = getattr(spectrum, "frequency_unit", "per rev")

    def csd(omega: np.ndarray) -> np.ndarray:
        return np.asarray(spectrum(omega), dtype=float).reshape(-1, 1, 1)

    out = correlated_records(csd, duration, sample_rate, rng, frequency_unit=unit)
    record = out.isel(record=0, point=0, drop=True)
    if hasattr(spectrum, "quantity_unit"):  # the record is the quantity, not its spectrum
        record.attrs["units"] = spectrum.quantity_unit
    return record
