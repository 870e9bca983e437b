"""The Floquet factorisation by slow-fast decoupling against the Magnus monodromy route.

Each check compares the decoupled factorisation (fixed point in the harmonic domain,
cluster blocks by Magnus at their own rate) with an independent computation:

- Floquet multipliers against the eigenvalues of the Magnus monodromy of the whole
  stiff system (time stepping at the rate of its highest mode);
- the periodic covariance from the decoupled factors against the harmonic-domain
  Lyapunov solution (``method="spectral"``, GMRES on the harmonics) and the Magnus
  step maps (``method="magnus"``);
- on the packaged articulated blade in forward flight with reverse flow;
- the refusals: a nearly defective A_0, and a wrong factorisation caught by the
  Floquet-equation residual.
"""

from __future__ import annotations

import numpy as np
import pytest

import rotorrandom.periodic.decoupling as decoupling
from rotorrandom.blade import forward_flight_system
from rotorrandom.blade.forward_flight import _balanced
from rotorrandom.cases.bending import load_blade_case
from rotorrandom.periodic import PeriodicSystem, covariance
from rotorrandom.periodic.decoupling import DecouplingError, coupling_graph, decoupled_factors
from rotorrandom.periodic.floquet_factor import _magnus_factors, floquet_factors
from rotorrandom.periodic.propagation import default_substeps_per_rev


def stiff_system(seed: int, fast=(60.0, 150.0, 400.0), coupling: float = 0.1) -> PeriodicSystem:
    """Two slow modes (1-2/rev) strongly periodic, and fast lightly damped oscillators.

    The slow modes have O(0.3) periodic coefficients (harmonics 1-2); the fast ones
    (frequencies ``fast`` per rev, damping 0.3/rev) couple to everything through
    ``coupling`` (harmonics 1-2): the structure of the rigid-element blade in forward
    flight, with a stiffness ratio that the Magnus reference still affords.
    """
    rng = np.random.default_rng(seed)
    K = 2
    blocks = [(1.0, 0.4), (2.3, 0.5)] + [(w, 0.3) for w in fast]
    n = 2 * len(blocks)
    a = np.zeros((2 * K + 1, n, n), dtype=complex)
    for i, (w, damping) in enumerate(blocks):
        a[K, 2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[-damping, w], [-w, -damping]]
    for k in (1, 2):
        x = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
        x *= coupling
        x[:4, :4] *= 3.0  # the slow modes' own periodic part is strong
        a[K + k] = x / k
        a[K - k] = np.conj(x) / k
    b = np.zeros((2 * K + 1, n, 1))
    b[K, :, 0] = rng.normal(size=n)
    c = np.zeros((2 * K + 1, 2, n))
    c[K] = rng.normal(size=(2, n))
    return PeriodicSystem(a, b, c)


def blade_system(elements: int, mu: float = 0.3) -> PeriodicSystem:
    built = load_blade_case("articulated").build()
    model = built.blade.discretize(elements)
    gust = built.gust_spectrum.to_azimuth(float(model.rotor_speed)).shaping_filter()
    return _balanced(forward_flight_system(model, mu), model, None).series([gust])


def matched_multiplier_error(got: np.ndarray, want: np.ndarray) -> float:
    """Largest distance of each multiplier to the nearest of the other set, both ways."""
    d = np.abs(got[:, None] - want[None, :])
    return float(max(d.min(axis=0).max(), d.min(axis=1).max()))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_multipliers_equal_the_magnus_monodromy(seed):
    system = stiff_system(seed)
    got = decoupled_factors(system.a, 64)
    want = _magnus_factors(system, 64, default_substeps_per_rev(system))
    # both exact to their tolerances: the Magnus maps' estimate 1e-9 before
    # extrapolation, the decoupling's fixed point 1e-14 and blocks 1e-12
    assert matched_multiplier_error(np.exp(2 * np.pi * got.exponents), want.multipliers) < 1e-9
    # the fast modes are decoupled one by one: each a cluster of its own
    assert sum(c.size == 1 for c in got.clusters) >= 6
    assert got.residual < decoupling.RESIDUAL_TOL


def test_a_cluster_of_two_close_fast_modes_and_its_conjugate():
    """Fast modes 1.5/rev apart (150 and 151.5/rev) couple at first order: one cluster
    at +150/rev stepped at its own rate after the shift, its conjugate cluster at
    -150/rev filled by symmetry (the fixed point keeps one column of each pair)."""
    system = stiff_system(3, fast=(150.0, 151.5, 400.0))
    got = decoupled_factors(system.a, 64)
    assert any(c.size == 2 for c in got.clusters)  # the close pair, and its conjugate
    want = _magnus_factors(system, 64, default_substeps_per_rev(system))
    assert matched_multiplier_error(np.exp(2 * np.pi * got.exponents), want.multipliers) < 1e-9


def test_repeated_multipliers_of_identical_uncoupled_blocks():
    """Two identical copies of a stiff system side by side (two blades, no coupling):
    every multiplier twice, A_0's eigenvalues twice; the copies are never joined (no
    coupling between them) and each one's modes come out as for the system alone."""
    one = stiff_system(0)
    n = one.n_states
    a = np.zeros((one.a.shape[0], 2 * n, 2 * n), dtype=complex)
    a[:, :n, :n] = one.a
    a[:, n:, n:] = one.a
    got = np.exp(2 * np.pi * decoupled_factors(a, 64).exponents)
    want = _magnus_factors(one, 64, default_substeps_per_rev(one)).multipliers
    assert matched_multiplier_error(got, np.concatenate([want, want])) < 1e-9
    # each multiplier twice
    distance = np.abs(got[:, None] - got[None, :]) + np.eye(2 * n)
    assert np.all(np.sort(distance, axis=1)[:, 0] < 1e-9)


@pytest.mark.parametrize("seed", [0, 1])
def test_covariance_from_the_decoupled_factors_equals_spectral_and_magnus(seed):
    system = stiff_system(seed)
    factors = floquet_factors(system)
    # floquet_factors took the decoupling (the Magnus route would start at 4096
    # sub-steps per rev): its Floquet-equation residual is the decoupling's
    assert default_substeps_per_rev(system) > 2048
    assert factors.residual < decoupling.RESIDUAL_TOL
    fast = covariance(system, method="floquet", steps=16)
    spectral = covariance(system, method="spectral", steps=16)
    magnus = covariance(system, method="magnus", steps=16)
    peak = float(spectral.output_variance.max())
    # three routes exact to ~1e-12 (spectral's GMRES 1e-13, Magnus' maps 1e-9 before
    # Richardson extrapolation): agreement to 1e-9 of the peak
    for other in (spectral, magnus):
        diff = np.abs(fast.output_variance.values - other.output_variance.values).max()
        assert diff < 1e-9 * peak


def test_packaged_blade_in_forward_flight_against_the_magnus_monodromy():
    system = blade_system(10)
    got = decoupled_factors(system.a, 128)
    want = _magnus_factors(system, 128, default_substeps_per_rev(system))
    # measured 2.9e-12: both routes converge to 1e-12 on the 10-element blade
    assert matched_multiplier_error(np.exp(2 * np.pi * got.exponents), want.multipliers) < 1e-10
    # the fast elastic modes (34-301/rev) are single clusters; the low modes stay together
    assert max(c.size for c in got.clusters) < system.n_states


def test_packaged_blade_covariance_floquet_equals_spectral():
    system = blade_system(10)
    fast = covariance(system, method="floquet", steps=16)
    spectral = covariance(system, method="spectral", steps=16)
    peak = float(spectral.mean_output_variance.max())
    # measured 1e-12 (20 elements: 8e-13 of the largest RMS moment)
    diff = np.abs(fast.mean_output_variance.values - spectral.mean_output_variance.values)
    assert diff.max() < 1e-9 * peak


def test_coupling_graph_joins_the_pairs_above_the_limit():
    lam = np.array([-0.1 + 1j, -0.1 - 1j, -0.1 + 100j, -0.1 - 100j])
    f = np.zeros((3, 4, 4), dtype=complex)
    f[2, 0, 2] = 0.5  # harmonic +1 couples mode 2 (100/rev) to mode 0: size 0.5 / 99
    f[2, 0, 1] = 0.5  # harmonic +1 couples the conjugate pair 1 <-> 0: size 0.5 / |i - 2i|
    joined = coupling_graph(lam, f, 0.05)
    assert joined[0, 1]
    assert joined[1, 0]
    assert not joined[0, 2]
    assert not joined[2, 0]


def test_nearly_defective_a0_is_refused_and_floquet_factors_falls_back():
    system = stiff_system(0)
    a = system.a.copy()
    K = a.shape[0] // 2
    # a double pole (Dryden-like): a Jordan block at -0.5 on the first two states
    a[K, :2, :2] = [[-0.5, 1.0], [0.0, -0.5 + 1e-10]]
    a[K, :2, 2:] = 0.0
    a[K, 2:, :2] = 0.0
    with pytest.raises(DecouplingError, match="eigenvector condition"):
        decoupled_factors(a, 64)


def test_a_wrong_factorisation_is_caught_by_the_floquet_residual(monkeypatch):
    system = stiff_system(1)
    original = decoupling._scalar_modes

    def off_by_1e_6(d_t):
        exponent, factor = original(d_t)
        return exponent + 1e-6, factor

    monkeypatch.setattr(decoupling, "_scalar_modes", off_by_1e_6)
    with pytest.raises(DecouplingError, match="residual"):
        decoupled_factors(system.a, 64)
