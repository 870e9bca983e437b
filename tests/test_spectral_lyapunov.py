"""The harmonic-domain periodic Lyapunov route against the Magnus route and solve_ivp."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

from rotorrandom.errors import InputError, UnstableSystemError
from rotorrandom.periodic import PeriodicSystem, covariance
from rotorrandom.periodic.spectral_lyapunov import covariance_harmonics, evaluate_harmonics


def random_periodic(seed: int, n: int = 4, harmonics: int = 2, scale: float = 0.3):
    """A stable system with periodic A, B and C (all harmonics up to K)."""
    rng = np.random.default_rng(seed)
    k = 2 * harmonics + 1

    def coefficients(rows, cols):
        c = (rng.standard_normal((k, rows, cols)) + 1j * rng.standard_normal((k, rows, cols)))
        c = 0.5 * (c + np.conj(c[::-1]))
        return c

    a = scale * coefficients(n, n)
    a[harmonics] = rng.standard_normal((n, n)) - 2.5 * np.eye(n)
    return PeriodicSystem(a, coefficients(n, 2), coefficients(3, n))


def direct(system, revolutions: int = 14, samples: int = 16):
    """P(t) on a grid of the last revolution by solve_ivp of dP/dt = AP + PA^T + BB^T."""
    n = system.n_states

    def rhs(t, y):
        a, b, _, _ = system.matrices(t)
        p = y.reshape(n, n)
        return (a[0] @ p + p @ a[0].T + b[0] @ b[0].T).ravel()

    grid = 2 * np.pi * np.arange(samples) / samples
    sol = scipy.integrate.solve_ivp(
        rhs, (0, 2 * np.pi * revolutions), np.zeros(n * n), method="DOP853",
        rtol=1e-12, atol=1e-14, t_eval=2 * np.pi * (revolutions - 1) + grid,
    )
    return grid, sol.y.T.reshape(-1, n, n)


@pytest.mark.parametrize("seed", [0, 1])
def test_spectral_route_equals_magnus_route(seed):
    """Two independent routes: harmonic-domain GMRES and Magnus step maps + monodromy."""
    system = random_periodic(seed)
    spectral = covariance(system, steps=32, method="spectral")
    magnus = covariance(system, steps=32, method="magnus")
    assert spectral.attrs["covariance_method"] == "spectral"
    assert magnus.attrs["covariance_method"] == "magnus"
    for name in ("state_covariance", "mean_state_covariance", "mean_output_variance",
                 "output_variance"):
        want = magnus[name].values
        # measured 2e-14 (seed 0) and 4e-14 (seed 1) relative to the largest entry
        np.testing.assert_allclose(spectral[name].values, want, rtol=0,
                                   atol=1e-10 * np.abs(want).max())
    # off the grid too (the Fourier series, against Magnus maps from the nearest node)
    t = [0.1, 2.0, 5.5]
    np.testing.assert_allclose(
        covariance(system, azimuth=t, method="spectral").state_covariance.values,
        covariance(system, azimuth=t).state_covariance.values,
        atol=1e-10 * np.abs(magnus.state_covariance.values).max(),
    )


def test_spectral_route_matches_direct_integration():
    system = random_periodic(2)
    grid, reference = direct(system)
    got = covariance(system, azimuth=grid, method="spectral").state_covariance.values
    # solve_ivp rtol 1e-12; the transient after 13 revolutions is below 1e-20
    np.testing.assert_allclose(got, reference, rtol=0, atol=1e-9 * np.abs(reference).max())


def test_harmonics_are_real_symmetric_and_converged():
    system = random_periodic(0)
    p, info = covariance_harmonics(system)
    H = p.shape[0] // 2
    assert info["harmonics"] == H
    assert info["tail"] <= 1e-13
    np.testing.assert_allclose(p, np.conj(p[::-1]), atol=1e-15 * np.abs(p).max())
    np.testing.assert_allclose(p, np.swapaxes(p, 1, 2), atol=1e-15 * np.abs(p).max())
    values = evaluate_harmonics(p, np.linspace(0, 2 * np.pi, 7))
    assert values.dtype == float
    assert values.shape == (7, 4, 4)
    # the covariance is positive definite along the revolution (B B^T excites all states)
    assert np.linalg.eigvalsh(values).min() > 0


def test_constant_system_is_the_continuous_lyapunov_solution():
    system = PeriodicSystem.constant([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [1.0]], [[1.0, 0.0]])
    spectral = covariance(system, method="spectral")
    magnus = covariance(system, method="magnus")
    np.testing.assert_allclose(
        spectral.mean_state_covariance, magnus.mean_state_covariance, rtol=1e-13
    )


def test_unstable_system_is_refused_with_its_multiplier():
    # x' = (0.1 + cos t) x: Floquet exponent 0.1, multiplier exp(0.2 pi)
    a = np.array([[[0.5]], [[0.1]], [[0.5]]], dtype=complex)
    system = PeriodicSystem(a, [[[1.0]]], [[[1.0]]])
    with pytest.raises(UnstableSystemError) as info:
        covariance(system, method="spectral")
    assert abs(info.value.multiplier) == pytest.approx(np.exp(0.2 * np.pi), rel=1e-6)


def test_bad_method_names_itself():
    with pytest.raises(InputError, match=r"^method = 'fast'"):
        covariance(random_periodic(0), method="fast")
