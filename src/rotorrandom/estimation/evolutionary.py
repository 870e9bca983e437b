"""Evolutionary spectra estimated from an ensemble of records (issue 17, item 3).

The short-time Fourier estimate of a non-stationary process from records of
repeated manoeuvres. Frame k (samples x_{k s + j}, j = 0..N-1, Hann window w_j,
time step h, hop s) gives the two-sided estimate per rad/s

    S_hat(t_k, w) = h / (2 pi sum w^2) |sum_j w_j x_{ks+j} exp(-i w j h)|^2,

averaged over the realisations, at the frame's centre time t_k; its standard
error is the spread over the realisations / sqrt(N_r).

Resolution and bias (stated, and measured in the tests): the estimate is not the
evolutionary (Priestley) spectrum S(t, w) but its expectation,

    E S_hat(t_k, w) = h / (2 pi sum w^2) sum_{j, l} w_j w_l E[x_{ks+j} x_{ks+l}]
                      exp(-i w (j - l) h),

a smoothing of S over the frame in time (length N h) and over the window's
spectral main lobe in frequency (Hann: +-2 / (N h) Hz, equivalent noise
bandwidth 1.5 / (N h) Hz), plus the aliasing of the sampling. The product of the
two resolutions is fixed by the frame length (the uncertainty relation of the
STFT; Priestley, *Spectral Analysis and Time Series*, 1981, sec. 11.2), so the
estimate resolves a schedule only on times longer than the frame. The
expectation is computed exactly from the two-time covariance of a time-varying
system by :func:`expected_evolutionary_estimate`, which is what the tests compare
the estimate with.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from rotorrandom.errors import InputError
from rotorrandom.quantities import check_integer

__all__ = ["evolutionary_estimate", "expected_evolutionary_estimate", "periodic_hann"]


def periodic_hann(n: int) -> np.ndarray:
    """The periodic (DFT-even) Hann window ``0.5 - 0.5 cos(2 pi k / n)``, k = 0..n-1.

    Harris (1978), "On the use of windows for harmonic analysis with the discrete
    Fourier transform", Proc. IEEE 66(1), eq. (27a); ``scipy.signal.windows.hann(n,
    sym=False)`` to rounding (tests), without importing scipy.signal (0.4 s).

    Parameters
    ----------
    n : int
        Length.

    Returns
    -------
    ndarray (n,)
    """
    return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)


def _frames(count: int, length: int, hop: int) -> np.ndarray:
    if length > count:
        raise InputError(
            f"frame_samples = {length}: allowed is at most the record length {count}"
        )
    return np.arange(0, count - length + 1, hop)


def evolutionary_estimate(
    records: Any,
    time_step: float,
    omega: Any,
    *,
    frame_samples: int,
    hop: int | None = None,
    start_time: float = 0.0,
) -> xr.Dataset:
    """Short-time Fourier estimate of the evolutionary PSD from an ensemble (module docstring).

    Parameters
    ----------
    records : array_like (realization, time)
        Records of the same manoeuvre, sampled every ``time_step``.
    time_step : float
        h [s] (> 0).
    omega : array_like
        Angular frequencies [rad/s] of the estimate.
    frame_samples : int
        N, samples per frame (Hann window); >= 8.
    hop : int, optional
        Samples between frames (default N // 2).
    start_time : float
        Time of the first sample [s].

    Returns
    -------
    xarray.Dataset
        ``psd(time, omega)`` (two-sided, per rad/s) and ``psd_standard_error``;
        ``time`` the frame centres. Attrs ``frame_seconds``, ``frequency_resolution``
        (the Hann window's equivalent noise bandwidth [rad/s]).
    """
    x = np.asarray(records, dtype=float)
    if x.ndim != 2 or x.shape[0] < 2:
        raise InputError(f"records: shape {x.shape}; allowed is (realization >= 2, time)")
    if not np.all(np.isfinite(x)):
        raise InputError("records: allowed are finite values")
    h = float(time_step)
    if not h > 0:
        raise InputError(f"time_step = {time_step!r}: allowed is a step > 0 [s]")
    n = check_integer("frame_samples", frame_samples, minimum=8)
    step = n // 2 if hop is None else check_integer("hop", hop, minimum=1)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    starts = _frames(x.shape[1], n, step)
    window = periodic_hann(n)
    phase = np.exp(-1j * np.outer(np.arange(n), w) * h)  # (N, n_omega)
    index = starts[:, None] + np.arange(n)[None, :]
    frames = (x[:, index] * window).reshape(-1, n)  # (realization * frame, N)
    # two real products of one 2-D array (BLAS) instead of a real stack times a complex
    # matrix, which numpy ran in its own loop (13 s of the run-down's 200 records)
    real, imag = frames @ phase.real, frames @ phase.imag
    spectra = (real**2 + imag**2).reshape(x.shape[0], starts.size, w.size)
    spectra *= h / (2 * np.pi * np.sum(window**2))
    count = x.shape[0]
    return xr.Dataset(
        {
            "psd": (("time", "omega"), spectra.mean(axis=0), {"sides": "two"}),
            "psd_standard_error": (("time", "omega"),
                                   spectra.std(axis=0, ddof=1) / np.sqrt(count)),
        },
        coords={
            "time": ("time", start_time + (starts + (n - 1) / 2) * h, {"units": "s"}),
            "omega": ("omega", w, {"units": "rad s-1"}),
        },
        attrs={
            "method": "short-time Fourier transform, Hann window, ensemble average",
            "frame_seconds": n * h,
            "frequency_resolution": 2 * np.pi * 1.5 / (n * h),
            "realizations": count,
        },
    )


def expected_evolutionary_estimate(
    transition: Any,
    covariance: Any,
    output: Any,
    time_step: float,
    omega: Any,
    *,
    frame_samples: int,
    hop: int | None = None,
) -> np.ndarray:
    """The exact expectation of :func:`evolutionary_estimate` for a linear system.

    From the two-time covariance E[x_j x_l^T] = Phi(t_j, t_l) P(t_l) (j >= l) of a
    time-varying system sampled every h (module docstring).

    Parameters
    ----------
    transition : array_like (nt-1, n, n)
        Phi_k from sample k to k+1 (``step_maps(...).transition``).
    covariance : array_like (nt, n, n)
        P(t_k) (``propagate_covariance(...)["state_covariance"]``).
    output : array_like (n,)
        The output row c (y = c x).
    time_step : float
        h [s].
    omega : array_like
        Angular frequencies [rad/s].
    frame_samples, hop : int
        As in :func:`evolutionary_estimate`.

    Returns
    -------
    ndarray (frame, n_omega)
    """
    phi = np.asarray(transition, dtype=float)
    p = np.asarray(covariance, dtype=float)
    c = np.asarray(output, dtype=float).reshape(-1)
    n = check_integer("frame_samples", frame_samples, minimum=8)
    step = n // 2 if hop is None else check_integer("hop", hop, minimum=1)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    h = float(time_step)
    window = periodic_hann(n)
    starts = _frames(p.shape[0], n, step)
    phase = np.exp(-1j * np.outer(np.arange(n), w) * h)
    # all frames at once, the lags of a frame in a loop over its N samples: frame f
    # starts at sample k_f, and state[f, l] = c Phi(k_f + j <- k_f + l) P_{k_f + l}
    # advances every column l <= j to sample j (N iterations, not frames x N)
    index = starts[:, None] + np.arange(n)[None, :]  # (F, N)
    state = p[index] @ c  # (F, N, n): P_l c for every l of every frame
    lagged = np.zeros((starts.size, n, n))  # lagged[f, j, l] = c Phi(j <- l) P_l c, j >= l
    for j in range(n):
        lagged[:, j, : j + 1] = state[:, : j + 1] @ c
        if j + 1 < n:
            state[:, : j + 1] = state[:, : j + 1] @ np.swapaxes(phi[starts + j], 1, 2)
    cov = np.tril(lagged) + np.swapaxes(np.tril(lagged, -1), 1, 2)
    weighted = window[:, None] * cov * window[None, :]
    # sum_jl conj(e_jw) W_jl e_lw through one batched product (W e), then the j sum
    out = np.real(np.sum(np.conj(phase) * (weighted @ phase), axis=1))
    return out * h / (2 * np.pi * np.sum(window**2))
