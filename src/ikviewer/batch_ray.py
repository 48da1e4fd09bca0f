"""``ikviewer batch ... --ray [ADDRESS]``: the batch's tasks run on a Ray cluster.

Ray is an optional extra (``pip install 'ikviewer[ray]'``). Without an address a local Ray
is started for the run (``--jobs`` workers) and shut down after it; with one, the run joins
that cluster (``ray://host:10001`` or ``auto``). Each task is the same function the local
run calls, writing its output file at the same path, so the outputs are identical to a
local run's; the batch's up-to-date check makes a stopped run resumable the same way.
The output folder must be one the workers can write (a local Ray, or a shared disk).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from .errors import InputError

LOCAL = "local"


def run_on_ray(tasks: list, worker: Callable, address: str, jobs: int) -> Iterator:
    """Yield ``worker(task)`` of every task as each finishes on Ray."""
    try:
        import ray
    except ImportError:
        raise InputError("--ray needs Ray: pip install 'ikviewer[ray]'") from None
    started = not ray.is_initialized()
    if started:
        opts = {"include_dashboard": False, "log_to_driver": False, "logging_level": "ERROR"}
        if address == LOCAL:
            ray.init(num_cpus=jobs, **opts)
        else:
            ray.init(address=address, **opts)
    try:
        remote = ray.remote(num_cpus=1, max_retries=1)(worker)
        pending = [remote.remote(t) for t in tasks]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        if started:
            ray.shutdown()
