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


def _worker_start() -> None:
    """A worker leaves stops from outside (Ctrl-C, SIGTERM, SIGHUP) to its parent, which reports them once
    and ends the pool; and it watches its parent, ending itself when the parent is gone."""
    import atexit
    import gc
    import signal
    import threading

    from .interrupts import STOP_SIGNALS

    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    atexit.register(gc.freeze)  # at its end, the collector's last passes over what it built are skipped
    threading.Thread(target=_watch_parent, name="glyph2vec-parent-watch", daemon=True).start()


def _watch_parent() -> None:
    """End this worker as soon as its parent process has ended, however it ended (SIGKILL, a crash, out of
    memory): the parent's sentinel becomes ready then, on every platform."""
    import multiprocessing
    from multiprocessing.connection import wait

    parent = multiprocessing.parent_process()
    if parent is not None:  # a spawned worker always has one
        wait([parent.sentinel])
        os._exit(1)


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes (the same start method on every platform) that leave
    stops from outside to this process and end themselves when it is gone."""
    import multiprocessing

    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_worker_start)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: work not started is cancelled and the workers are ended (Ctrl-C, a fatal error),
    rather than waited for. The workers ignore SIGTERM (:func:`_worker_start`), so they are killed:
    ``kill_workers`` where Python has it (3.14+), else each process's own ``kill`` (the same on every
    platform)."""
    kill = getattr(pool, "kill_workers", None)
    if kill is not None:
        kill()
        return
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.kill()
    for p in processes:
        p.join(timeout=5)
