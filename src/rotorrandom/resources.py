"""Size guards: a job's memory estimated before it is allocated (issue 15, item 2).

A job that would need more memory than the machine has is refused before it
starts, with the estimate, what it comes from and the limit, instead of a
``MemoryError`` (or the kernel's OOM killer) minutes later. The limit is 80 % of
the memory available when the job starts (``MemAvailable`` of ``/proc/meminfo``,
else the physical memory), or the value of the environment variable
``ROTORRANDOM_MEMORY_LIMIT`` (bytes, or with a unit: ``8GiB``, ``500MB``).
"""

from __future__ import annotations

import os
import re

from rotorrandom.errors import InputError

__all__ = ["LIMIT_VARIABLE", "ResourceError", "available_memory", "keep_freed_memory",
           "memory_limit", "require_memory"]

#: Environment variable overriding the memory limit.
LIMIT_VARIABLE = "ROTORRANDOM_MEMORY_LIMIT"

#: Share of the available memory a job may use.
SHARE = 0.8

_UNITS = {"": 1, "b": 1, "kb": 1e3, "mb": 1e6, "gb": 1e9, "tb": 1e12,
          "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}


class ResourceError(InputError):
    """The inputs ask for a job larger than the machine (memory) allows."""


def available_memory() -> int:
    """Memory available to a new job.

    Returns
    -------
    int
        ``MemAvailable`` of ``/proc/meminfo``, else the physical memory [bytes].
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def _parse(text: str) -> float:
    match = re.fullmatch(r"\s*([0-9.eE+]+)\s*([A-Za-z]*)\s*", text)
    unit = match.group(2).lower() if match else None
    if match is None or unit not in _UNITS:
        raise InputError(
            f"{LIMIT_VARIABLE} = {text!r}: allowed is a number of bytes, optionally with a "
            f"unit ({', '.join(u for u in _UNITS if u)}), e.g. '8GiB'"
        )
    value = float(match.group(1)) * _UNITS[unit]
    if not value > 0:
        raise InputError(f"{LIMIT_VARIABLE} = {text!r}: allowed is a size > 0")
    return value


def memory_limit() -> float:
    """The most memory one job may use.

    Returns
    -------
    float
        ``ROTORRANDOM_MEMORY_LIMIT`` if set, else 80 % of :func:`available_memory`
        [bytes].
    """
    text = os.environ.get(LIMIT_VARIABLE)
    if text:
        return _parse(text)
    return SHARE * available_memory()


def _format(nbytes: float) -> str:
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{nbytes / 2**10:.3g} KiB"


def require_memory(job: str, nbytes: float, detail: str) -> None:
    """Refuse a job whose estimated memory exceeds :func:`memory_limit`.

    Parameters
    ----------
    job : str
        The input that sets the size, as the user gave it (``"revolutions = 1e11"``).
    nbytes : float
        Estimated peak memory of the job [bytes].
    detail : str
        What the estimate is made of (``"6.4e12 samples x 1.5 kB"``).

    Raises
    ------
    ResourceError
        When ``nbytes`` is above the limit; the message has the estimate, its
        make-up, the limit and how to change it.
    """
    limit = memory_limit()
    if nbytes > limit:
        source = (f"{LIMIT_VARIABLE}" if os.environ.get(LIMIT_VARIABLE)
                  else f"{SHARE:.0%} of the memory available now; set {LIMIT_VARIABLE} to change")
        raise ResourceError(
            f"{job}: the job needs about {_format(nbytes)} of memory ({detail}); allowed is "
            f"up to {_format(limit)} ({source})"
        )


#: glibc's mallopt parameters (malloc.h) and the values :func:`keep_freed_memory` sets.
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: Largest fixed mmap threshold glibc accepts on 64-bit (HEAP_MAX_SIZE / 2).
MMAP_THRESHOLD = 32 * 2**20
#: Free memory at the top of the heap kept before it is returned to the system.
TRIM_THRESHOLD = 256 * 2**20


def keep_freed_memory() -> bool:
    """Let this process reuse the memory it frees instead of faulting in fresh pages.

    The package's batched numerical work (Magnus sub-step maps, Pade exponentials)
    allocates and frees arrays of a few hundred kB to a few MB thousands of times.
    With glibc's defaults each such array is mapped afresh (above the dynamic mmap
    threshold) or the heap top holding it is trimmed (above twice that), so every
    allocation faults in zeroed pages: measured on the run-down blade's step maps,
    400 000 - 600 000 minor page faults and 1.0 - 1.5 s of system time beside 3.2 s
    of user time; with the thresholds below 500 faults and no system time, the maps
    bit for bit the same. The thresholds are glibc's ``mallopt``
    (``M_MMAP_THRESHOLD`` 32 MiB, its largest; ``M_TRIM_THRESHOLD`` 256 MiB), set for
    the whole process: the command line calls this at its start; a library user may
    call it too, or set ``MALLOC_MMAP_THRESHOLD_`` / ``MALLOC_TRIM_THRESHOLD_``.
    Elsewhere (not glibc) nothing happens.

    Returns
    -------
    bool
        Whether the thresholds were set.
    """
    import ctypes
    import ctypes.util
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(
        mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
