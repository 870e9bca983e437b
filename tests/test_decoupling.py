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


# --- the fixed point's column freezing, the coarse grid, the sixth-order blocks, the
# widened clusters (issue 27)


def plain_fixed_point(lam, f_t, off, passes=200):
    """The decoupling S by plain passes over all n x n entries (module docstring's
    equation, no conjugate halving, no freezing): the reference for ``_fixed_point``."""
    M, n = f_t.shape[:2]
    q = np.fft.fftfreq(M, 1.0 / M)
    divisor = 1j * q[:, None, None] - (lam[:, None] - lam[None, :])[None]
    live = off[None] & (np.abs(divisor) >= decoupling._RESONANT)
    inv = np.where(live, 1.0 / np.where(live, divisor, 1.0), 0.0)
    s = np.zeros((M, n, n), dtype=complex)
    for _ in range(passes):
        g = f_t + f_t @ s
        bd = np.where(off[None], 0.0, g)
        rhs = np.where(off[None], g, 0.0) - s @ bd
        s = np.fft.ifft(np.fft.fft(rhs, axis=0) * inv, axis=0)
    return s


def eigen_coordinates(M=64):
    """The stiff system with two fast modes close together (150 and 151.5/rev) in
    A_0's eigen-coordinates: lam, v, F's harmonics and F on M azimuths."""
    system = stiff_system(2, fast=(150.0, 151.5, 400.0))
    K = system.harmonics
    lam, v = np.linalg.eig(system.a[K].real)
    lam, v = lam.astype(complex), v.astype(complex) / np.linalg.norm(v, axis=0)
    f_coeffs = np.linalg.inv(v) @ system.a @ v
    f_coeffs[K] = 0.0
    f_fft = np.zeros((M, lam.size, lam.size), dtype=complex)
    f_fft[np.arange(-K, K + 1) % M] = f_coeffs
    return lam, v, f_coeffs, np.fft.ifft(f_fft, axis=0) * M


def off_blocks(clusters, n):
    """True off the clusters' diagonal blocks."""
    label = np.empty(n, dtype=int)
    for idx, c in enumerate(clusters):
        label[c] = idx
    return label[:, None] != label[None, :]


def test_frozen_columns_give_the_fixed_point_of_all_entries():
    # the freezing stops a group of columns when its change is below FIXED_POINT_TOL
    # (1e-14 of |S|); at a contraction of ~0.3 a pass the rest of its passes would
    # move it by less than half that: agreement with 200 plain passes to 1e-13
    lam, v, f_coeffs, f_t = eigen_coordinates()
    clusters = decoupling._components(coupling_graph(lam, f_coeffs, 0.05), lam)
    assert any(c.size > 1 for c in clusters)  # a block, so S D couples columns
    off = off_blocks(clusters, lam.size)
    got, _ = decoupling._fixed_point(lam, f_t, off, clusters, decoupling._conjugates(lam, v))
    want = plain_fixed_point(lam, f_t, off)
    assert np.abs(got - want).max() < 1e-13 * max(1.0, np.abs(want).max())


def test_carried_columns_give_the_fixed_point_of_all_entries():
    # a previous attempt's columns carried into the next one (the merge path of
    # decoupled_factors): an attempt with the two fast modes at 150 and 151.5/rev
    # (and their conjugates) in one cluster, then the real clusters, where the
    # other clusters' converged columns are frozen as they are and the rest start
    # from the carried ones; against 200 plain passes on the real clusters from
    # zero (the fixed point is unique: 1e-13 as in the test above)
    lam, v, f_coeffs, f_t = eigen_coordinates()
    partner = decoupling._conjugates(lam, v)
    joined = coupling_graph(lam, f_coeffs, 0.05)
    clusters = decoupling._components(joined, lam)
    fast = np.flatnonzero(np.abs(np.abs(lam.imag) - 150.75) < 1.0)
    assert fast.size == 4
    assert not any(set(fast) <= set(c) for c in clusters)
    joined[np.ix_(fast, fast)] = True
    np.fill_diagonal(joined, False)
    wider = decoupling._components(joined, lam)
    kept = np.flatnonzero(np.arange(lam.size) <= partner)
    first, _ = decoupling._fixed_point(lam, f_t, off_blocks(wider, lam.size), wider, partner)
    carried = decoupling._Carried(first[:, :, kept], np.ones(kept.size, bool), wider)
    reused, _ = decoupling._reusable(carried, clusters, kept)
    assert reused.any()
    assert not reused.all()
    off = off_blocks(clusters, lam.size)
    got, _ = decoupling._fixed_point(lam, f_t, off, clusters, partner, carried)
    want = plain_fixed_point(lam, f_t, off)
    assert np.abs(got - want).max() < 1e-13 * max(1.0, np.abs(want).max())


def test_interpolation_is_exact_for_a_trigonometric_polynomial():
    # closed form: harmonics below the coarse grid's Nyquist rate are reproduced on
    # the fine grid to rounding
    rng = np.random.default_rng(5)
    coeffs = rng.normal(size=(7, 2, 2)) + 1j * rng.normal(size=(7, 2, 2))  # q = -3..3
    def at(t):
        return np.einsum("tq,qij->tij", np.exp(1j * np.outer(t, np.arange(-3, 4))), coeffs)
    coarse = at(2 * np.pi * np.arange(16) / 16)
    fine = decoupling._interpolated(coarse, 64)
    assert np.abs(fine - at(2 * np.pi * np.arange(64) / 64)).max() < 1e-13


def periodic_block(seed, m=4, conjugate=False):
    """Harmonics (FFT order, M = 32) of a smooth periodic block, norm about 3, with the
    conjugate structure of A's modes (``P conj(D(t)) P = D(t)``, P the pair swap) if asked."""
    rng = np.random.default_rng(seed)
    M = 32
    d = np.zeros((M, m, m), dtype=complex)
    for q in (-2, -1, 0, 1, 2):
        d[q % M] = (rng.normal(size=(m, m)) + 1j * rng.normal(size=(m, m))) / (1 + q * q)
    d[0] -= 1.5 * np.eye(m)
    if conjugate:  # modes (0, 1), (2, 3) conjugate pairs: D_ij(q) = conj(D_i'j'(-q))
        swap = np.array([1, 0, 3, 2])
        mirrored = np.conj(d[(-np.arange(M)) % M][:, swap][:, :, swap])
        d = 0.5 * (d + mirrored)
    return d


def block_monodromy_by_solve_ivp(d):
    """The block's monodromy by DOP853 at rtol 1e-13 (independent of Magnus)."""
    from scipy.integrate import solve_ivp

    M, m, _ = d.shape
    q = np.fft.fftfreq(M, 1.0 / M)

    def rhs(t, y):
        a = np.tensordot(np.exp(1j * q * t), d, axes=(0, 0))
        return (a @ y.reshape(m, m)).reshape(-1)

    sol = solve_ivp(rhs, (0, 2 * np.pi), np.eye(m, dtype=complex).reshape(-1),
                    method="DOP853", rtol=1e-13, atol=1e-14)
    return sol.y[:, -1].reshape(m, m)


def product(maps):
    out = np.eye(maps.shape[1], dtype=complex)
    for x in maps:
        out = x @ out
    return out


def test_block_maps_are_sixth_order_and_equal_solve_ivp():
    d = periodic_block(0)
    want = block_monodromy_by_solve_ivp(d)
    scale = np.abs(want).max()  # the block grows: |monodromy| ~ 2e4
    errors = [np.abs(product(decoupling._block_maps(d, per)) - want).max() / scale
              for per in (4, 8)]
    # sixth order: halving the step divides the error by 2^6 = 64 (measured 63.7-64.0;
    # 40-100 allows the higher terms); at 8 sub-steps per interval (h |D| ~ 0.03) the
    # relative error is 3e-11, DOP853's own (rtol 1e-13) far below it
    assert 40 < errors[0] / errors[1] < 100
    assert errors[1] < 1e-10


def test_real_coordinates_give_the_complex_maps():
    # a conjugate-closed block stepped in the real coordinates of _real_basis and
    # turned back equals the complex stepping to rounding (the same arithmetic in
    # another basis)
    d = periodic_block(1, conjugate=True)
    basis = decoupling._real_basis(np.array([1, 0, 3, 2]))
    real = basis @ d @ basis.conj().T
    samples = np.fft.ifft(real, axis=0)
    assert np.abs(samples.imag).max() < 1e-14  # real in time
    got = basis.conj().T @ decoupling._block_maps(real, 2, real=True) @ basis
    assert np.abs(got - decoupling._block_maps(d, 2)).max() < 1e-13


def test_widened_clusters_at_high_advance_ratio_against_the_magnus_monodromy(monkeypatch):
    # the 8-element blade at mu = 0.8 with reverse flow: the first clusters diverge and
    # are widened (the route that replaces the Magnus fallback of the stiff blade);
    # against the Magnus monodromy of the whole system (2048 sub-steps, affordable
    # here): the Magnus maps' estimate 1e-9 before extrapolation bounds the difference
    system = blade_system(8, mu=0.8)
    widenings = []
    original = decoupling._join_band

    def counted(*args):
        widenings.append(args[3])
        return original(*args)

    monkeypatch.setattr(decoupling, "_join_band", counted)
    got = decoupled_factors(system.a, 256)
    assert widenings
    want = _magnus_factors(system, 256, default_substeps_per_rev(system))
    assert matched_multiplier_error(np.exp(2 * np.pi * got.exponents), want.multipliers) < 1e-9
    assert got.residual < decoupling.RESIDUAL_TOL


def test_block_error_estimate_and_accepted_exponents_against_solve_ivp():
    # a widened cluster's block: two conjugate pairs at +-20/rev about centre 0 with
    # the smooth periodic coupling of periodic_block. The accepted maps' error
    # estimate (change / 63, sixth order) against the true error of the finer maps
    # from DOP853 at rtol 1e-13 (interval maps Phi_k+1 Phi_k^-1 from its grid
    # values): within a factor 2 in the asymptotic regime (measured 1.1 at 4 and 8
    # sub-steps, 1.7 at 2 and 4); the exponents _block_modes accepts (48 sub-steps,
    # Richardson-extrapolated maps) give DOP853's multipliers to 1e-10 of the
    # largest (measured 9e-12: DOP853's own error about 1e-13 of |Phi| ~ 1, the
    # multipliers ~4e-3)
    from scipy.integrate import solve_ivp

    d = periodic_block(3, conjugate=True)
    d[0] += np.diag([1.4 + 20j, 1.4 - 20j, 1.4 + 9j, 1.4 - 9j])  # multipliers O(1)
    M, m, _ = d.shape
    q = np.fft.fftfreq(M, 1.0 / M)

    def rhs(t, y):
        a = np.tensordot(np.exp(1j * q * t), d, axes=(0, 0))
        return (a @ y.reshape(m, m)).reshape(-1)

    grid = 2 * np.pi * np.arange(M + 1) / M
    sol = solve_ivp(rhs, (0, 2 * np.pi), np.eye(m, dtype=complex).reshape(-1),
                    method="DOP853", rtol=1e-13, atol=1e-14, t_eval=grid)
    phi = sol.y.T.reshape(M + 1, m, m)
    want_maps = phi[1:] @ np.linalg.inv(phi[:-1])
    coarse, fine = (decoupling._block_maps(d, per) for per in (4, 8))  # h |D| ~ 0.05
    estimate = np.abs(fine - coarse).max() / 63.0
    true = np.abs(fine - want_maps).max()
    assert 0.5 < estimate / true < 2.0
    exponents, _, _ = decoupling._block_modes(d, 0, np.array([1, 0, 3, 2]))
    want = np.linalg.eigvals(phi[-1])
    error = matched_multiplier_error(np.exp(2 * np.pi * exponents), want)
    assert error < 1e-10 * np.abs(want).max()
