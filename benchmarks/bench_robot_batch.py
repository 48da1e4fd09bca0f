"""Benchmark: ``ikviewer batch DIR --retarget-to g1_mocap_29dof.xml`` of 6 takes with
``--jobs 1``, ``--jobs 2`` and a local Ray with 2 workers (``--ray --jobs 2``).

    python benchmarks/bench_robot_batch.py [--repeats N] [--no-ray]

The takes of ``bench_batch.py`` (01_01 twice, 11_01, HDM_dg_06-03_03_120, walk, running:
6,622 frames) in a CMU-layout folder, retargeted onto the Unitree G1 by the command as a
user runs it (process start, reading and writing included), the three ways interleaved in
one run so the machine's load weighs on each. Per run: wall seconds, CPU seconds of the
command and the processes it waited for (``RUSAGE_CHILDREN``: the local workers' CPU; Ray's
workers belong to Ray's own processes and may not all be counted), frames per wall second
and per CPU second, the load average before it. The CMU database's time per core is its
~4 M frames over the frames per CPU second of ``--jobs 1``.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import data_dir, machine, table
from bench_batch import TAKES, make_tree

#: frames in the CMU motion-capture database (about 2,600 takes at 120 frames/s)
CMU_FRAMES = 4_000_000


def frames_of(d: Path) -> int:
    from ikviewer.core.formats import load_files

    return sum(load_files(d / asf, d / amc)[1].n_frames for asf, amc, _ in TAKES)


def run_batch(root: Path, out: Path, robot: Path, jobs: int, ray: bool) -> dict:
    shutil.rmtree(out, ignore_errors=True)
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd = [sys.executable, "-m", "ikviewer", "batch", str(root), "--retarget-to", str(robot)]
    cmd += ["--out", str(out), "--jobs", str(jobs)] + (["--ray"] if ray else [])
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"batch failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, "load": load, "summary": proc.stdout.strip()[-200:]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--no-ray", action="store_true", help="leave the Ray runs out")
    args = ap.parse_args()
    d = data_dir()
    robot = d.parent / "robots" / "unitree_g1" / "g1_mocap_29dof.xml"
    n = frames_of(d)
    print(machine())
    ways = {"--jobs 1": (1, False), "--jobs 2": (2, False)}
    if not args.no_ray:
        ways["--ray --jobs 2"] = (2, True)
    runs: dict[str, list[dict]] = {k: [] for k in ways}
    with tempfile.TemporaryDirectory() as tmp:
        root, out = Path(tmp) / "in", Path(tmp) / "out"
        make_tree(d, root)
        for _ in range(args.repeats):
            for name, (jobs, ray) in ways.items():
                r = run_batch(root, out, robot, jobs, ray)
                runs[name].append(r)
                print(f"{name}: wall {r['wall']:.1f} s, CPU {r['cpu']:.1f} s, load "
                      f"{r['load']:.1f}: {r['summary']}", flush=True)  # fmt: skip
    rows = []
    for name, rs in runs.items():
        w = statistics.median(r["wall"] for r in rs)
        c = statistics.median(r["cpu"] for r in rs)
        rows.append([name, f"{w:.1f}", f"{c:.1f}", f"{n / w:.0f}", f"{n / c:.0f}",
                     f"{statistics.median(r['load'] for r in rs):.1f}"])  # fmt: skip
    print(f"\n### `ikviewer batch --retarget-to` the G1, 6 takes, {n} frames, median of "
          f"{args.repeats}\n")  # fmt: skip
    print(table(["run", "wall s", "CPU s", "frames/s (wall)", "frames/s (CPU)", "load"], rows))
    c1 = statistics.median(r["cpu"] for r in runs["--jobs 1"])
    print(f"\nCMU database (~{CMU_FRAMES / 1e6:.0f} M frames) at --jobs 1's frames per CPU "
          f"second: {CMU_FRAMES / (n / c1) / 60:.0f} minutes of one core")  # fmt: skip


if __name__ == "__main__":
    main()
