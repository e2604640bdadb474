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


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: work not started is cancelled and the workers are ended (Ctrl-C, a fatal error),
    rather than waited for. ``terminate_workers`` where Python has it (3.14+), else each process's own
    ``terminate`` (the same on every platform)."""
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
        return
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=5)
