"""One BLAS thread around the package's small-matrix work.

The periodic core propagates, solves and multiplies matrices of a few to a few
hundred rows, one after another (Magnus sub-steps, per-frequency Hill solves,
Lyapunov sweeps, simulation steps). OpenBLAS's default of one thread per core
cannot speed such calls up, and on a machine where another process is busy its
threads wait for each other at every call: measured on a 2-core machine,
``forward_flight_rms`` of an 8-element blade took 104 s with the default threads
beside one busy process and 0.93 s with one thread (issue 11).

:func:`one_blas_thread` limits the BLAS libraries loaded in the process to one
thread while a block (or a decorated function) runs, with ``threadpoolctl``
(https://github.com/joblib/threadpoolctl), and restores the previous limits
after. No environment variable is set: the user's own numpy work outside the
package keeps the user's settings.

Nesting is cheap: a process-wide depth counter makes only the outermost entry
change the limits (OpenBLAS's pthreads pool is process-wide, so the count is
too: while any thread of the process is inside, BLAS stays at one thread).
One caveat, measured with the OpenBLAS 0.3.30/0.3.31 of the numpy and scipy
wheels: once the main thread has set a thread count, a count set from another
thread is ignored (threadpoolctl reports the main thread's). Entered from the
main thread, as scripts, notebooks and the CLI do, the limit holds; the sweep's
dask workers therefore get theirs from their own environment and from a worker
plugin (:mod:`rotorrandom.sweep.runner`).

>>> from threadpoolctl import threadpool_info
>>> from rotorrandom.threads import one_blas_thread
>>> with one_blas_thread():
...     inside = {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}
>>> inside <= {1}
True
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

# the BLAS libraries the package calls are those of numpy and scipy.linalg: load both
# before the controller lists the loaded libraries
import numpy  # noqa: F401
import scipy.linalg  # noqa: F401
from threadpoolctl import ThreadpoolController

__all__ = ["one_blas_thread"]

_LOCK = threading.Lock()
_depth = 0
_limiter: Any = None
_controller: ThreadpoolController | None = None


def _blas_controller() -> ThreadpoolController:
    """The process's thread-pool controller, listed once (about 0.7 ms)."""
    global _controller
    if _controller is None:
        _controller = ThreadpoolController()
    return _controller


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Limit BLAS to one thread inside the block; restore the previous limits after.

    Usable as ``with one_blas_thread():`` and as a decorator,
    ``@one_blas_thread()``. Only the outermost of nested entries changes the
    limits (a counter, shared by the threads of the process); the inner ones
    cost a lock.

    Yields
    ------
    None
    """
    global _depth, _limiter
    with _LOCK:
        if _depth == 0:
            _limiter = _blas_controller().limit(limits=1, user_api="blas")
        _depth += 1
    try:
        yield
    finally:
        with _LOCK:
            _depth -= 1
            if _depth == 0:
                _limiter.restore_original_limits()
                _limiter = None
