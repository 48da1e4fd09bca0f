"""Benchmark: ``ikviewer batch --cleanup-feet`` of 6 takes with ``--jobs 1`` and ``--jobs 2``.

    python benchmarks/bench_batch.py [--repeats N]

Six takes (01_01, 11_01, HDM_dg_06-03_03_120, walk, running and a second 01_01) in a
CMU-layout folder, cleaned by the command as a user runs it (process start, reading and
writing included), 1 and 2 jobs interleaved in one run so the machine's load weighs on
both. Per run: wall seconds, CPU seconds of the command (its children's rusage), the
batch's own summary of how many cores were busy, and the load average beside it. The
speed-up of 2 jobs is set against the cores that were free: ``min(2, cores - load)`` at
the start of the run, which is what "near-linear in free cores" is measured against.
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


def run_batch(root: Path, out: Path, jobs: int) -> dict:
    """One batch: wall and CPU seconds, the summary line's busy cores, the load before."""
    shutil.rmtree(out, ignore_errors=True)
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd = [sys.executable, "-m", "ikviewer", "batch", str(root), "--cleanup-feet"]
    cmd += ["--out", str(out), "--jobs", str(jobs)]
    t = time.perf_counter()
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    busy = re.search(r"([0-9.]+) of [0-9]+ cores? busy", proc.stdout)
    return {"wall": wall, "cpu": cpu, "busy": float(busy.group(1)) if busy else float("nan"),
            "load": load, "summary": proc.stdout.strip()}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    d = data_dir()
    cores = len(os.sched_getaffinity(0))
    print(machine())
    runs: dict[int, list[dict]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory() as tmp:
        root, out = Path(tmp) / "in", Path(tmp) / "out"
        make_tree(d, root)
        for _ in range(args.repeats):
            for jobs in (1, 2):
                runs[jobs].append(run_batch(root, out, jobs))
                print(f"jobs {jobs}: {runs[jobs][-1]['summary']}", flush=True)
    rows = []
    for jobs, rs in runs.items():
        med = statistics.median(r["wall"] for r in rs)
        rows.append([jobs, f"{med:.1f}", f"{statistics.median(r['cpu'] for r in rs):.1f}",
                     f"{statistics.median(r['busy'] for r in rs):.2f}",
                     f"{statistics.median(r['load'] for r in rs):.1f}"])  # fmt: skip
    print("\n### `ikviewer batch --cleanup-feet`, 6 takes\n")
    print(table(["jobs", "wall s (median)", "CPU s", "cores busy (summary)", "load avg"], rows))
    speedups = [a["wall"] / b["wall"] for a, b in zip(runs[1], runs[2], strict=True)]
    free = [max(0.0, min(2.0, cores - r["load"])) for r in runs[2]]
    print(f"\nspeed-up of --jobs 2 over --jobs 1, per interleaved pair: "
          f"{', '.join(f'{s:.2f}' for s in speedups)} (median {statistics.median(speedups):.2f}); "
          f"free cores at the start of each 2-job run: {', '.join(f'{f:.1f}' for f in free)} "
          f"of {cores}")  # fmt: skip


if __name__ == "__main__":
    main()
