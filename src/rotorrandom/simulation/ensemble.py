"""Monte Carlo ensembles of a linear periodic system driven by white noise (simulator studies).

The system ``x' = A(t) x + B(t) w``, ``y = C(t) x`` (w unit white noise; a system
with coloured inputs is first put in series with their shaping filters) is
stepped with its exact discretisation over one revolution,
``x_{k+1} = F_k x_k + L_k z_k`` (:func:`rotorrandom.periodic.discretize`), which is
computed once and reused every revolution.

Vectorisation. Within a block of revolutions, write ``x_{r,k} = Phi_k x_{r,0} +
s_{r,k}`` with ``Phi_k = F_{k-1} ... F_0`` and ``s`` the response to the noise
from a zero start of revolution r. The recursion ``s_{r,k+1} = F_k s_{r,k} +
L_k z_{r,k}`` runs over the ``steps_per_rev`` steps once, batched over all
revolutions of the block and all realisations; then ``x_{r+1,0} = Phi x_{r,0} +
s_{r,steps}`` runs over the revolutions (one small batched product each). So a
block costs ``steps_per_rev + block_revolutions`` Python iterations, each a
batched matrix product, instead of ``steps_per_rev * block_revolutions``.

Initial state: drawn from the stationary periodic covariance at azimuth 0,
``P_0 = Phi P_0 Phi^T + Q``, the discrete Lyapunov equation of the exact
one-revolution map (``scipy.linalg.solve_discrete_lyapunov``; ``Q`` is the
noise covariance accumulated over the revolution). The discretisation being
exact, this is the continuous system's ``P(0)``, so there is **no settling
transient** and nothing is discarded.

Randomness: realisations are processed in blocks of ``realization_block``
(a fixed size, independent of the number of workers); block ``b`` draws from its
own stream ``SeedSequence(seed).spawn(n_blocks)[b]``, first the initial states,
then the noise revolution by revolution. Results therefore do not depend on
``block_revolutions``, on the number of workers, or on the order in which blocks
finish (their statistics are combined in block order).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
import xarray as xr
from tqdm.auto import tqdm

from rotorrandom import units
from rotorrandom.errors import InputError, RotorRandomWarning, user_stacklevel
from rotorrandom.periodic import as_periodic_system, covariance, discretize
from rotorrandom.periodic.discretization import psd_square_root
from rotorrandom.periodic.floquet import require_stable_multipliers
from rotorrandom.periodic.floquet_factor import FloquetFactorisationError, floquet_covariance
from rotorrandom.periodic.propagation import prefix_sequence
from rotorrandom.progress import stage
from rotorrandom.randomness import RandomArgument, as_seed_sequence
from rotorrandom.simulation.statistics import (
    StatisticsConfig,
    StreamingStatistics,
    combine,
    ensemble_dataset,
)
from rotorrandom.threads import one_blas_thread

__all__ = ["EnsembleProblem", "simulate", "simulate_block"]


def _positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InputError(f"{name} = {value!r}: allowed is a positive int")
    return int(value)


@dataclass(frozen=True, eq=False)
class EnsembleProblem:
    """The arrays one block of realisations needs (small, picklable for dask workers).

    Attributes
    ----------
    transition, noise_cholesky : ndarray (steps, n, n)
        Exact one-step maps of the revolution.
    output : ndarray (steps, p, n)
    prefix : ndarray (steps + 1, n, n)
        ``Phi_k = F_{k-1} ... F_0`` (``Phi_0 = I``, ``Phi_steps`` the monodromy).
    initial_root : ndarray (n, n)
        ``R R^T = P_0``, the stationary covariance at azimuth 0.
    stationary_covariance : ndarray (steps, n, n)
        ``P_k`` at each step's azimuth (discrete periodic Lyapunov).
    """

    transition: np.ndarray
    noise_cholesky: np.ndarray
    output: np.ndarray
    prefix: np.ndarray
    initial_root: np.ndarray
    stationary_covariance: np.ndarray

    @property
    def steps_per_rev(self) -> int:
        """Steps per revolution."""
        return self.transition.shape[0]

    @classmethod
    def from_discrete(cls, discrete: Any) -> EnsembleProblem:
        """Build from a :class:`~rotorrandom.periodic.DiscretePeriodic`; raise if unstable."""
        F = np.asarray(discrete.transition, dtype=float)
        L = np.asarray(discrete.noise_cholesky, dtype=float)
        n = F.shape[1]
        # maps from azimuth 0 to the end of each step (scan over the revolution)
        prefix_phi, prefix_q = prefix_sequence(F, L @ np.swapaxes(L, 1, 2))
        prefix = np.concatenate([np.eye(n)[None], prefix_phi])
        # multipliers from the exact discretisation's product (the monodromy), so no
        # second monodromy computation is needed; the rule of periodic.require_stable
        require_stable_multipliers(np.linalg.eigvals(prefix[-1]))
        p0 = scipy.linalg.solve_discrete_lyapunov(prefix[-1], prefix_q[-1])
        p0 = 0.5 * (p0 + p0.T)
        covariance = np.concatenate(
            [p0[None], prefix_phi[:-1] @ p0 @ np.swapaxes(prefix_phi[:-1], 1, 2) + prefix_q[:-1]]
        )
        # the stationary start's root: the symmetric one, unique and continuous in p0
        # like the steps' (periodic.discretization.psd_square_root)
        root = psd_square_root(p0[None])[0]
        return cls(F, L, np.asarray(discrete.output, dtype=float), prefix, root, covariance)


@one_blas_thread()
def simulate_block(
    problem: EnsembleProblem,
    realizations: int,
    revolutions: int,
    seed: np.random.SeedSequence,
    config: StatisticsConfig,
    block_revolutions: int = 50,
    store_records: bool = False,
) -> tuple[StreamingStatistics, np.ndarray | None]:
    """Simulate one block of realisations and accumulate its statistics.

    Parameters
    ----------
    problem : EnsembleProblem
    realizations, revolutions : int
        Size of this block and record length.
    seed : numpy.random.SeedSequence
        This block's stream.
    config : StatisticsConfig
    block_revolutions : int
        Revolutions generated per step of the loop (bounds the memory; no effect on results).
    store_records : bool
        Also return the output records ``(realization, time, output)``.

    Returns
    -------
    (StreamingStatistics, ndarray or None)
    """
    rng = np.random.default_rng(seed)
    F_t = np.swapaxes(problem.transition, 1, 2)
    L_t = np.swapaxes(problem.noise_cholesky, 1, 2)
    # y_{r,k} = C_k Phi_k x_{r,0} + C_k s_{r,k}
    start_to_output_t = np.swapaxes(problem.output @ problem.prefix[:-1], 1, 2)  # (S, n, p)
    C_t = np.swapaxes(problem.output, 1, 2)  # (S, n, p)
    monodromy_t = problem.prefix[-1].T
    steps, n = F_t.shape[0], F_t.shape[1]
    p = C_t.shape[2]
    stats = StreamingStatistics(config, realizations, p)
    records = [] if store_records else None
    x0 = rng.standard_normal((realizations, n)) @ problem.initial_root.T
    done = 0
    while done < revolutions:
        nb = min(block_revolutions, revolutions - done)
        rows = nb * realizations
        # drawn revolution-major (the stream does not depend on nb), then laid out
        # step-major so that each step below is one 2-D product over all rows
        z = rng.standard_normal((nb, steps, realizations, n))
        z = np.ascontiguousarray(np.swapaxes(z, 0, 1)).reshape(steps, rows, n)
        kicks = np.matmul(z, L_t)  # (S, rows, n): L_k z_k for every step at once
        history = np.empty((steps, rows, n))
        s = np.zeros((rows, n))
        for k in range(steps):
            history[k] = s
            s = s @ F_t[k]
            s += kicks[k]
        ends = s.reshape(nb, realizations, n)
        starts = np.empty((nb, realizations, n))
        for r in range(nb):
            starts[r] = x0
            x0 = x0 @ monodromy_t + ends[r]
        y = np.matmul(history, C_t)  # (S, rows, p)
        y += np.matmul(starts.reshape(rows, n), start_to_output_t)
        # -> (realization, output, time) with time = revolution-major
        block = np.transpose(y.reshape(steps, nb, realizations, p), (2, 3, 1, 0))
        block = block.reshape(realizations, p, nb * steps)
        stats.update(block)
        if records is not None:
            records.append(np.swapaxes(block, 1, 2))
        done += nb
    return stats, (np.concatenate(records, axis=1) if records is not None else None)


def _as_system(system: Any, inputs: Sequence[Any] | None) -> Any:
    system = as_periodic_system(system)
    if inputs is not None:
        system = _with_filters(system, inputs)
    if np.any(system.d != 0):
        raise InputError(
            "system: has a feed-through D of the white-noise input, so the output has "
            "infinite variance; simulate a system whose output is a state (D = 0)"
        )
    return system


def _with_filters(system: Any, inputs: Sequence[Any]) -> Any:
    filters = []
    for i, item in enumerate(inputs):
        if hasattr(item, "shaping_filter"):
            item = item.shaping_filter()
        if not all(hasattr(item, name) for name in ("a", "b", "c", "d")):
            raise InputError(
                f"inputs[{i}] = {item!r}: allowed are a rotorrandom.spectra.Spectrum with a "
                "rational shaping filter, or a ShapingFilter"
            )
        filters.append(item)
    if len(filters) != system.n_inputs:
        raise InputError(
            f"inputs: {len(filters)} given; the system has {system.n_inputs} input(s)"
        )
    return system.series(filters)


#: Largest relative difference allowed between the average of the exact periodic
#: variance over the ``steps_per_rev`` sampled azimuths (what the ensemble's
#: ``variance`` estimates) and its time average over the revolution.
SAMPLING_TOLERANCE = 1e-3


def _continuous_variance(system: Any, fine_steps: int
                         ) -> tuple[np.ndarray, Callable[[int], np.ndarray]]:
    """The continuous output variance's time average, and its values on a grid later.

    By the Floquet factorisation
    (:func:`~rotorrandom.periodic.floquet_factor.floquet_covariance`), else the
    spectral route of :func:`rotorrandom.periodic.covariance` on ``fine_steps``
    azimuths: independent of the time stepping that :func:`_check_sampling` checks.
    The factorisation's time average is exact whatever the azimuths asked for, so it
    is asked at one azimuth, and at a grid only when the check needs it (the
    20-element blade: 2048 azimuths cost 1 s of a 2 s covariance). No stability
    confirmation by the Hill matrix here: the caller has required the
    discretisation's own multipliers to be stable
    (:meth:`EnsembleProblem.from_discrete`), and the Hill check cost more than the
    covariance (3.5 s on that blade).

    Parameters
    ----------
    system : PeriodicSystem
        The stable system, driven by unit white noise.
    fine_steps : int
        Azimuths of the finest grid that ``by_azimuth`` may be asked for.

    Returns
    -------
    mean : ndarray (p,)
        Time average of the output variances.
    by_azimuth : callable
        ``by_azimuth(count) -> ndarray (count, p)``: the output variances at
        ``2 pi k / count`` (``count`` dividing ``fine_steps``).
    """
    try:
        first = floquet_covariance(system, [0.0])
    except FloquetFactorisationError:
        fine = covariance(system, steps=fine_steps, method="spectral")
        values = np.asarray(fine["output_variance"], dtype=float)
        return (np.asarray(fine["mean_output_variance"], dtype=float),
                lambda count: values[:: fine_steps // count])

    def by_azimuth(count: int) -> np.ndarray:
        out = floquet_covariance(system, 2 * np.pi * np.arange(count) / count).output
        return np.real(np.diagonal(out, axis1=1, axis2=2))

    return np.asarray(first.mean_output_variance, dtype=float).real, by_azimuth


def _check_sampling(system: Any, problem: EnsembleProblem) -> None:
    """Refuse a ``steps_per_rev`` too small for the time-averaged variance (issue 15).

    The ensemble's ``variance`` is the mean over the N sampled azimuths of the
    periodic variance ``P(psi) = sum_n P_n exp(i n psi)``. That N-point mean is
    ``sum_{j} P_{jN}`` (the discrete orthogonality of ``exp(i n psi)`` on the grid),
    so it equals the time average ``P_0`` only up to the harmonics of P at
    multiples of N, which alias into it. The exact P at the N azimuths (the
    discrete periodic Lyapunov solution of the exact discretisation) is compared
    with ``P_0`` of the continuous system (:func:`_continuous_variance`); when
    they differ by more than :data:`SAMPLING_TOLERANCE` the estimate would be of
    another quantity (0.33 and 0.86 against 0.74 at N = 1, 2 for eq. 3.1.1; issue
    15), so the call is refused with the smallest power of two that suffices. When
    the fine P subsampled at N already averages to ``P_0`` (no aliasing) but the
    discrete solution still differs, the difference is rounding in the discrete
    periodic Lyapunov solution of a stiff system, and a
    :class:`~rotorrandom.errors.RotorRandomWarning` says how large it is. A
    constant system has a constant P, and any N is accepted.
    """
    if system.is_constant:
        return
    steps = problem.output.shape[0]
    sampled = np.einsum("kpn,knm,kpm->p", problem.output, problem.stationary_covariance,
                        problem.output) / steps
    fine_steps = max(256, 4 * steps)
    mean, by_azimuth = _continuous_variance(system, fine_steps)
    error = np.abs(sampled - mean) / np.maximum(np.abs(mean), np.finfo(float).tiny)
    if error.max() <= SAMPLING_TOLERANCE:
        return
    # the candidates 2, 4, ..., 256 that divide fine_steps are all sub-grids of one
    # grid of `coarsest` azimuths: P(psi) there, and only now that it is needed
    candidates = [n for n in (2**j for j in range(1, 9)) if fine_steps % n == 0]
    coarsest = max(candidates, default=1)
    values = by_azimuth(coarsest)
    needed = next(
        (n for n in candidates
         if (np.abs(values[:: coarsest // n].mean(axis=0) - mean)
             <= SAMPLING_TOLERANCE * np.abs(mean)).all()),
        fine_steps,
    )
    if needed <= steps:
        # the continuous P is resolved at this sampling, so the difference is not
        # aliasing: rounding in the discrete periodic Lyapunov solution of a stiff
        # system (the 20-element articulated blade at mu = 0.3: 1.5e-3 to 1.9e-3 at the
        # outermost joint's moment, which wanders with the step, 256 to 2048, instead of
        # converging; deflections agree to 1e-12). Said, not refused.
        worst = int(np.argmax(error))
        names = list(getattr(system, "output_names", []))
        label = names[worst] if worst < len(names) else f"output {worst}"
        warnings.warn(
            f"{steps} samples per rev: the variance of the {label} in the records differs "
            f"from the exact periodic variance by {error.max():.3g} (relative), more than "
            f"{SAMPLING_TOLERANCE:g}; this is not aliasing ({needed} samples per rev resolve "
            "the variance) but rounding in the solution for a stiff system: the records "
            "and their exact RMS are accurate to that",
            RotorRandomWarning, stacklevel=user_stacklevel(),
        )
        return
    raise InputError(
        f"steps_per_rev = {steps}: the variance averaged over {steps} sampled azimuths differs "
        f"from its time average over the revolution by {error.max():.3g} (relative; the "
        f"periodic variance's harmonics at multiples of {steps} alias into it); allowed is "
        f"steps_per_rev >= {needed} for this system (relative difference <= "
        f"{SAMPLING_TOLERANCE:g})"
    )


@one_blas_thread()
def simulate(
    system: Any,
    inputs: Sequence[Any] | None = None,
    *,
    revolutions: int = 400,
    realizations: int = 200,
    steps_per_rev: int = 64,
    rng: RandomArgument = None,
    block_revolutions: int = 50,
    realization_block: int = 128,
    segment_revolutions: int = 16,
    levels: Sequence[float] | None = None,
    store_records: bool = False,
    client: Any = None,
    progress: bool = False,
) -> xr.Dataset:
    """Ensemble simulation of a linear periodic system in stationary random excitation.

    Exact discretisation (module docstring), stationary start (no transient),
    batched over realisations, streaming statistics
    (:mod:`rotorrandom.simulation.statistics`). The report's "simulator studies"
    (Section 3.3) done digitally; results are checked against the exact periodic
    Lyapunov covariance and harmonic-transfer PSD in the tests.

    Parameters
    ----------
    system : PeriodicSystem or object with ``to_periodic_system()``
        Driven by unit white noise (contracts: E[w(t) w(t+tau)] = delta(tau)), or,
        with ``inputs``, a system whose inputs are the given processes.
    inputs : sequence of Spectrum or ShapingFilter, optional
        One per system input; connected in series (``system.series``).
    revolutions : int
        Record length per realisation, in revolutions (time = azimuth).
    realizations : int
        Ensemble size.
    steps_per_rev : int
        Time steps per revolution (exact discretisation, so only the sampling of
        the output and the PSD's Nyquist frequency ``steps_per_rev / 2`` per rev
        depend on it).
    rng : int, SeedSequence, Generator or None
        Seed of the ensemble; its entropy is recorded in attrs ``seed_entropy``.
    block_revolutions : int
        Revolutions generated at a time (memory ~ block_revolutions *
        steps_per_rev * realization_block * states * 8 bytes * 3); no effect on results.
    realization_block : int
        Realisations per independent random stream and per task; results depend
        on it (it fixes which stream each realisation uses), not on the workers.
    segment_revolutions : int
        Welch segment length; PSD resolution ``1 / segment_revolutions`` per rev.
    levels : sequence of float, optional
        Levels (output units) for up-crossing counts; default ``[0.0]``.
    store_records : bool
        Also return ``record(realization, time, output)`` (memory: the whole ensemble).
    client : distributed.Client, optional
        Run the realisation blocks as dask tasks on this client; same numbers as
        without it.
    progress : bool
        tqdm progress bar over the blocks.

    Returns
    -------
    xarray.Dataset
        ``variance`` and ``variance_standard_error`` (output), ``psd`` and
        ``psd_standard_error`` (omega, output; two-sided in omega, per rev,
        time-averaged), ``variance_by_azimuth`` (azimuth, output) and its standard
        error, ``exact_variance_by_azimuth`` (azimuth, output; of the discretised
        system, for comparison), ``upcrossings``, ``crossing_rate`` (level,
        output), ``maximum``, ``minimum`` (realization, output), optional
        ``record``. Attrs: ``sides="two"``, ``frequency_unit="per rev"``,
        ``initial="stationary"``, ``seed_entropy``, sizes.

    Raises
    ------
    UnstableSystemError
        If a Floquet multiplier has modulus >= 1 (no stationary response).
    InputError
        For bad arguments (the message names the argument).

    Examples
    --------
    ``x' = -x + w``: stationary variance 1/2 (Lyapunov).

    >>> from rotorrandom.periodic import PeriodicSystem
    >>> system = PeriodicSystem.constant([[-1.0]], [[1.0]], [[1.0]])
    >>> ds = simulate(system, revolutions=32, realizations=16, rng=0)
    >>> round(float(ds.variance[0]), 1), ds.psd.attrs["sides"]
    (0.5, 'two')
    """
    revolutions = _positive_int("revolutions", revolutions)
    realizations = _positive_int("realizations", realizations)
    steps_per_rev = _positive_int("steps_per_rev", steps_per_rev)
    block_revolutions = _positive_int("block_revolutions", block_revolutions)
    realization_block = _positive_int("realization_block", realization_block)
    segment_revolutions = _positive_int("segment_revolutions", segment_revolutions)
    if segment_revolutions > revolutions:
        raise InputError(
            f"segment_revolutions = {segment_revolutions}: must not exceed revolutions = "
            f"{revolutions} (one Welch segment at least)"
        )
    level_values = (0.0,) if levels is None else tuple(float(v) for v in np.atleast_1d(levels))
    if not all(np.isfinite(level_values)) or len(set(level_values)) != len(level_values):
        raise InputError(f"levels = {levels!r}: allowed are distinct finite numbers")
    seed = as_seed_sequence(rng)
    full = _as_system(system, inputs)
    # the maps in closed form from the Floquet factorisation where it is formed (no
    # sub-steps at the highest mode: 0.2 s against 8 s for the 20-element blade), else
    # the Magnus reference; they agree to 1e-10 (tests)
    problem = EnsembleProblem.from_discrete(discretize(full, steps_per_rev, method="auto"))
    _check_sampling(full, problem)
    config = StatisticsConfig(steps_per_rev, segment_revolutions, level_values)
    n_blocks = math.ceil(realizations / realization_block)
    sizes = [min(realization_block, realizations - b * realization_block) for b in range(n_blocks)]
    streams = seed.spawn(n_blocks)
    args = (revolutions,)
    kwargs = {"block_revolutions": block_revolutions, "store_records": store_records}

    with (tqdm(total=n_blocks, desc="simulate", unit="block", disable=not progress) as bar,
          stage("Monte Carlo records", total=realizations, unit="realisations") as done):
        if client is None:
            results = []
            for size, stream in zip(sizes, streams, strict=True):
                results.append(simulate_block(problem, size, *args, stream, config, **kwargs))
                bar.update(1)
                done(size)
        else:
            # lazily: distributed costs 0.3 s to import (measured), paid only with a client
            from distributed import as_completed

            # a fresh key each call (hash=False): with the content hash, a second call on
            # the same problem re-used the key that the first call's release was
            # removing, and its blocks failed with "lost dependencies"
            # (benchmarks/bench_simulate.py, two identical problems in a row)
            shared = client.scatter(problem, broadcast=True, hash=False)
            futures = [
                client.submit(simulate_block, shared, size, *args, stream, config, **kwargs,
                              pure=False)
                for size, stream in zip(sizes, streams, strict=True)
            ]
            for _ in as_completed(futures):
                bar.update(1)
            results = client.gather(futures)  # in block order
    stats = combine([r[0] for r in results])
    output_names = list(getattr(full, "output_names", range(problem.output.shape[1])))
    ds = ensemble_dataset(
        stats,
        output_names,
        attrs={
            "method": "exact discretisation, Monte Carlo ensemble",
            "initial": "stationary",
            "settling_revolutions": 0,
            "seed_entropy": str(seed.entropy),
            "seed_spawn_key": str(tuple(seed.spawn_key)),
            "realization_block": realization_block,
            "time_step": 2 * np.pi / steps_per_rev,
        },
    )
    exact = np.einsum("kpn,knm,kqm->kpq", problem.output, problem.stationary_covariance,
                      problem.output)
    ds["exact_variance_by_azimuth"] = (
        ("azimuth", "output"),
        np.diagonal(exact, axis1=1, axis2=2),
        {"long_name": "variance of the discretised system (discrete periodic Lyapunov)"},
    )
    if store_records:
        record = np.concatenate([r[1] for r in results], axis=0)
        ds["record"] = (
            ("realization", "time", "output"),
            record,
            {"long_name": "output record (in the output's own unit)"},
        )
        ds = ds.assign_coords(time=("time", np.arange(record.shape[1]) * 2 * np.pi / steps_per_rev,
                                    {"units": units.time("per rev"), "long_name": "azimuth"}))
    return ds
