"""Benchmark: ``ikviewer batch --cleanup-feet`` of 6 takes with ``--jobs 1`` and ``--jobs 2``.

    python benchmarks/bench_batch.py [--repeats N] [--jit]

Six takes (01_01, 11_01, HDM_dg_06-03_03_120, walk, running and a second 01_01) in a
CMU-layout folder, cleaned by the command as a user runs it (process start, reading and
writing included), 1 and 2 jobs interleaved in one run so the machine's load weighs on
both. Per run: wall seconds, CPU seconds of the command (its children's rusage), the
batch's own summary of how many cores were busy, and the load average beside it. The
speed-up of 2 jobs is set against the cores that were free: ``min(2, cores - load)`` at
the start of the run, which is what "near-linear in free cores" is measured against.
``--jit`` adds 1 and 2 jobs with the ahead-of-time kernel cache off (numba loaded first).
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import data_dir, machine, table

TAKES = [
    ("01.asf", "01_01.amc", "01"),
    ("11.asf", "11_01.amc", "11"),
    ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc", "hdm"),
    ("skeleton.asf", "walk.amc", "course"),
    ("skeleton.asf", "running.amc", "course"),
    ("01.asf", "01_01.amc", "01b"),
]


def make_tree(d: Path, root: Path) -> None:
    for asf, amc, folder in TAKES:
        f = root / folder
        f.mkdir(parents=True, exist_ok=True)
        if not (f / asf).exists():
            shutil.copy(d / asf, f / asf)
        shutil.copy(d / amc, f / amc)


def run_batch(root: Path, out: Path, jobs: int, jit: bool = False) -> dict:
    """One batch: wall and CPU seconds, the summary line's busy cores, the load before.
    ``jit``: with the ahead-of-time kernel cache turned off (``IKVIEWER_AOT=0``: numba's
    import and cache loading before the first take, as before that cache)."""
    shutil.rmtree(out, ignore_errors=True)
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd = [sys.executable, "-m", "ikviewer", "batch", str(root), "--cleanup-feet"]
    cmd += ["--out", str(out), "--jobs", str(jobs)]
    t = time.perf_counter()
    env = dict(os.environ, IKVIEWER_AOT="0") if jit else None
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    busy = re.search(r"([0-9.]+) of [0-9]+ cores? busy", proc.stdout)
    return {"wall": wall, "cpu": cpu, "busy": float(busy.group(1)) if busy else float("nan"),
            "load": load, "summary": proc.stdout.strip()}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--jit", action="store_true", help="also 1 and 2 jobs without the ahead-of-time cache"
    )
    args = ap.parse_args()
    d = data_dir()
    cores = len(os.sched_getaffinity(0))
    print(machine())
    kinds = [(1, False), (2, False)] + ([(1, True), (2, True)] if args.jit else [])
    runs: dict[tuple, list[dict]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory() as tmp:
        root, out = Path(tmp) / "in", Path(tmp) / "out"
        make_tree(d, root)
        for _ in range(args.repeats):
            for jobs, jit in kinds:
                runs[jobs, jit].append(run_batch(root, out, jobs, jit))
                print(f"jobs {jobs}{' JIT' if jit else ''}: {runs[jobs, jit][-1]['summary']}")
    rows = []
    for (jobs, jit), rs in runs.items():
        med = statistics.median(r["wall"] for r in rs)
        label = f"{jobs}{' (JIT: IKVIEWER_AOT=0)' if jit else ''}"
        rows.append([label, f"{med:.1f}", f"{statistics.median(r['cpu'] for r in rs):.1f}",
                     f"{statistics.median(r['busy'] for r in rs):.2f}",
                     f"{statistics.median(r['load'] for r in rs):.1f}"])  # fmt: skip
    print("\n### `ikviewer batch --cleanup-feet`, 6 takes\n")
    print(table(["jobs", "wall s (median)", "CPU s", "cores busy (summary)", "load avg"], rows))
    for jit in sorted({jit for _, jit in kinds}):
        one, two = runs[1, jit], runs[2, jit]
        speedups = [a["wall"] / b["wall"] for a, b in zip(one, two, strict=True)]
        free = [max(0.0, min(2.0, cores - r["load"])) for r in two]
        print(f"\nspeed-up of --jobs 2 over --jobs 1{' (JIT)' if jit else ''}, per interleaved "
              f"pair: {', '.join(f'{s:.2f}' for s in speedups)} "
              f"(median {statistics.median(speedups):.2f}); free cores at the start of each "
              f"2-job run: {', '.join(f'{f:.1f}' for f in free)} of {cores}")  # fmt: skip


if __name__ == "__main__":
    main()
