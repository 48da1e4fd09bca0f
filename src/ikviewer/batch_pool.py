"""Worker processes for ``ikviewer batch`` that never outlive the batch.

``run_tasks`` runs a function over tasks in up to N forked workers (in this process when
N is 1) and yields the results as they finish. Each worker asks the kernel to kill it when
its parent dies (Linux ``prctl(PR_SET_PDEATHSIG)`` through ctypes; elsewhere a watchdog
thread that watches the parent's pid), so a batch killed at any moment, even by
``kill -9``, leaves no process behind, and no worker goes on writing outputs.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _ask_the_kernel() -> bool:
    """Linux: SIGKILL this process when its parent dies. Whether it was armed."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch(parent: int, every: float = 0.2) -> None:
    """Elsewhere: a thread that ends this process once its parent is gone."""

    def loop() -> None:
        while os.getppid() == parent:
            threading.Event().wait(every)
        os._exit(1)

    threading.Thread(target=loop, name="parent-watchdog", daemon=True).start()


def die_with_parent(parent: int) -> None:
    """Worker initializer: end this process when ``parent`` (the batch) ends. A parent
    that died before the signal was armed is caught by the pid check."""
    armed = _ask_the_kernel()
    if os.getppid() != parent:
        os._exit(1)
    if not armed:
        _watch(parent)


def run_tasks(fn: Callable, tasks: Iterable, workers: int) -> Iterator:
    """Yield ``fn(task)`` for every task as each finishes, in at most ``workers``
    processes (never more than there are tasks; this process alone when 1)."""
    tasks = list(tasks)
    workers = max(1, min(int(workers), len(tasks)))
    if workers == 1:
        for t in tasks:
            yield fn(t)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = None  # fork where there is fork: workers start with what this process loaded
    if "fork" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=die_with_parent, initargs=(os.getpid(),)
    ) as pool:
        futures = [pool.submit(fn, t) for t in tasks]
        for fut in as_completed(futures):
            yield fut.result()
