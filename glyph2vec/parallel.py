"""Worker processes that start safely on Linux, macOS and Windows, and the CPUs a process may use.

Workers are always spawned (a fresh interpreter, as Windows and macOS require): forking a process
whose torch has started its threads is unsafe. A spawned worker imports only the module of the
function it runs, so work handed to one must live in a module that does not import torch (the
outline back end, the dataset's font rendering)."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor


def usable_cpus() -> int:
    """The CPUs this process may run on: ``os.process_cpu_count`` (Python 3.13+), else the affinity
    mask where the system has one (Linux), else every CPU."""
    counted = getattr(os, "process_cpu_count", None)
    if counted is not None:
        return counted() or 1
    affinity = getattr(os, "sched_getaffinity", None)  # Linux only: absent on macOS and Windows
    if affinity is not None:
        return len(affinity(0)) or 1
    return os.cpu_count() or 1


def _ignore_interrupts() -> None:
    """A worker leaves Ctrl-C to its parent (which reports it once and stops the pool)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes (the same start method on every platform) that leave
    Ctrl-C to this process."""
    import multiprocessing

    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_ignore_interrupts)
