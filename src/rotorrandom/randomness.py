"""The one randomness argument ``rng`` (STYLE item 12), turned into numpy objects.

Shared by every package that draws random numbers (Monte Carlo in
:mod:`rotorrandom.simulation`, the virtual rig and the bootstrap in
:mod:`rotorrandom.experiment`), so an ``rng`` means the same everywhere.
"""

from __future__ import annotations

import numpy as np

from rotorrandom.errors import InputError

__all__ = ["RandomArgument", "as_generator", "as_seed_sequence"]

RandomArgument = int | np.random.SeedSequence | np.random.Generator | None


def as_seed_sequence(rng: RandomArgument) -> np.random.SeedSequence:
    """Return a SeedSequence for ``rng``.

    An int or SeedSequence gives a reproducible sequence; a Generator is asked for
    128 bits of entropy (so its state advances and the result is reproducible from
    that state); None draws fresh OS entropy, which the caller should record
    (``seed_sequence.entropy``) so the run can be repeated.

    Parameters
    ----------
    rng : int, numpy.random.SeedSequence, numpy.random.Generator or None
        The randomness argument; an int must be a non-negative seed.

    Returns
    -------
    numpy.random.SeedSequence
        ``rng`` itself when it is a SeedSequence, so ensembles can ``spawn`` from it.
    """
    if isinstance(rng, np.random.SeedSequence):
        return rng
    if isinstance(rng, np.random.Generator):
        return np.random.SeedSequence(rng.integers(0, 2**63, size=2, dtype=np.int64).tolist())
    if rng is None:
        return np.random.SeedSequence()
    if isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng >= 0:
        return np.random.SeedSequence(int(rng))
    raise InputError(
        f"rng = {rng!r}: allowed are a non-negative int seed, a numpy.random.SeedSequence, "
        "a numpy.random.Generator or None"
    )


def as_generator(rng: RandomArgument) -> np.random.Generator:
    """Return a Generator for ``rng`` (a Generator is used as it is).

    Parameters
    ----------
    rng : int, numpy.random.SeedSequence, numpy.random.Generator or None
        The randomness argument, as for :func:`as_seed_sequence`.

    Returns
    -------
    numpy.random.Generator
        ``rng`` itself, or ``default_rng(as_seed_sequence(rng))``.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(as_seed_sequence(rng))
