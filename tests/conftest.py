"""Suite-wide settings.

Hypothesis draws the same examples on every run (``derandomize``: its seed is a hash
of the test), and keeps no example database between runs, so a verdict never depends
on a run's random seed or on what an earlier run found (issue 26: fixed seeds
everywhere). A property test that should search wider says so in its own
``@settings``.
"""

from __future__ import annotations

import pytest
from hypothesis import settings

settings.register_profile("rotorrandom", derandomize=True, database=None)
settings.load_profile("rotorrandom")


def pytest_configure(config):
    """One BLAS thread in each pytest-xdist worker (``make test`` runs one per core).

    Two workers with OpenBLAS's default of a thread per core put four threads on two
    cores; the reference routes the package does not wrap in
    :func:`rotorrandom.threads.one_blas_thread` (the Hill matrices of the tests) then
    wait for each other: measured, the random-system side-band check took 33 s in a
    loaded full run against 0.4 s at one thread. The limit is process-wide and stays
    for the session; ``tests/test_threads.py`` sets its own limit of 2 where it checks
    the decorator. A run without xdist keeps the user's setting.
    """
    import os

    if os.environ.get("PYTEST_XDIST_WORKER"):
        import numpy  # noqa: F401  (numpy's and scipy's BLAS loaded before the limit)
        import scipy.linalg  # noqa: F401
        from threadpoolctl import threadpool_limits

        config._rotorrandom_blas_limit = threadpool_limits(limits=1, user_api="blas")


# ------------------------------------------------------------- how make test shares work
#: test files whose tests are long (dask clusters, subprocesses, command runs): started
#: first, so that the last tests of `make test` are short ones and both workers finish
#: together (measured with --durations; a test file missing here only starts later)
LONG_FIRST = ("test_sweep.py", "test_sweep_reliability.py", "test_readme.py",
              "test_sweep_models.py", "test_floquet_factor.py", "test_strip_theory.py",
              "test_fatigue_command.py", "test_experiment_rig.py", "test_simulate.py")


def _shares_a_fixture_beyond_the_test(item) -> bool:
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return False
    return any(defs[-1].scope in ("class", "module", "package")
               for defs in info.name2fixturedefs.values() if defs)


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Decide which tests pytest-xdist's ``--dist loadgroup`` (``make test``) keeps together.

    A test with an ``xdist_group`` mark runs with the rest of its group (the command runs
    of tests/commands.py). A test that uses a class-, module- or package-scoped fixture
    runs on the worker that runs its file's other tests (``--dist loadfile``): the
    fixture is then built once. Any other test goes to whichever worker is free, one by
    one, so that a long file no longer keeps one worker busy while the other waits.
    """
    del config
    for item in items:
        if item.get_closest_marker("xdist_group") is None and _shares_a_fixture_beyond_the_test(
                item):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
    items.sort(key=lambda item: item.nodeid.split("::")[0].rsplit("/", 1)[-1] not in LONG_FIRST)
