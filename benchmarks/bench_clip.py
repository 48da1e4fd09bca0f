"""Benchmark 4: whole-clip editing, foot-skate cleanup on the shared CMU, HDM05 and course clips.

    python benchmarks/bench_clip.py [--quick]

Per clip: frames, contacts found, the largest contact slide before and after (file units
and skeleton heights; the figure is <= 1e-3 heights after), the worst pop ratio (largest
frame-to-frame change of a dof in the edited clip over ``1.2 x`` the source's largest
change of that dof plus 0.5 degree (rotations) or 1e-3 heights (translations): <= 1
means no pop), whether every dof outside the contacts plus blends equals the source
exactly, and the warm cleanup time on one core (median of repeats; the process is pinned
to one CPU). Then ``ikviewer batch`` throughput in frames per second, for 1 and 2 jobs, on
a CMU-layout folder of copies of the clips (wall time of the command, process start and
file reading and writing included), and what that rate means for the ~4 M frames of the
CMU database. No peer library does foot-skate cleanup on ASF/AMC, so there are no peer
rows. Prints markdown tables.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import data_dir, fmt, machine, median_time, table

import ikviewer as ik
from ikviewer.core.clip import cleanup_feet, max_dof_steps

CLIPS = [
    ("01.asf", "01_01.amc"),
    ("11.asf", "11_01.amc"),
    ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc"),
    ("skeleton.asf", "walk.amc"),
    ("skeleton.asf", "running.amc"),
]
CMU_FRAMES = 4_000_000


def clip_row(d: Path, asf: str, amc: str, repeats: int) -> tuple[list, dict]:
    sk = ik.load_skeleton(d / asf)
    mo = ik.load_motion(d / amc, sk)
    h = sk.height()
    res = cleanup_feet(sk, mo.values, mo.frame_rate)  # warm-up (compiles on a cold cache)
    seconds = median_time(lambda: cleanup_feet(sk, mo.values, mo.frame_rate), repeats)
    edited = ik.Motion(sk, res.values, mo.frame_numbers, mo.frame_rate, mo.angle_unit)
    write = median_time(lambda: ik.format_amc(edited), repeats)  # what edit then writes
    src, out = max_dof_steps(mo.values), max_dof_steps(res.values)
    allowance = np.where(sk.rotation_mask, np.radians(0.5), 1e-3 * h)
    pop = float(np.max(out / (1.2 * src + allowance)))
    n = mo.n_frames
    cover = np.zeros(n, dtype=bool)
    for c in res.constraints:
        cover[c.first : c.last(n) + 1] = True
    exact = bool(np.array_equal(res.values[~cover], mo.values[~cover]))
    before, after = max(res.slide_before, default=0.0), max(res.slide_after, default=0.0)
    row = [
        amc,
        n,
        len(res.contacts),
        f"{fmt(before)} ({before / h:.2e})",
        f"{fmt(after)} ({after / h:.2e})",
        f"{pop:.2f}",
        f"{exact} ({100 * (~cover).mean():.0f} % of frames)",
        f"{seconds * 1e3:.0f}",
        fmt(n / seconds),
        f"{write * 1e3:.0f}",
    ]
    return row, {"after_h": after / h, "pop": pop, "exact": exact, "seconds": seconds, "n": n}


def batch_rate(d: Path, copies: int, jobs: int) -> tuple[int, float]:
    """(frames, seconds) of ``ikviewer batch`` over ``copies`` of every clip, CMU layout."""
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "in"
        frames = 0
        for k in range(copies):
            for asf, amc in CLIPS:
                folder = root / f"{Path(asf).stem}_{k}"
                folder.mkdir(parents=True, exist_ok=True)
                if not (folder / asf).exists():
                    shutil.copy(d / asf, folder / asf)
                shutil.copy(d / amc, folder / amc)
                frames += ik.load_motion(d / amc, ik.load_skeleton(d / asf)).n_frames
        cmd = [sys.executable, "-m", "ikviewer", "batch", str(root), "--cleanup-feet"]
        cmd += ["--out", str(Path(tmp) / "out"), "--jobs", str(jobs)]
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        return frames, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and copies")
    args = ap.parse_args()
    repeats, copies = (3, 1) if args.quick else (7, 8)
    d = data_dir()
    print(machine())
    try:
        one_cpu = sorted(os.sched_getaffinity(0))[:1]
        os.sched_setaffinity(0, one_cpu)
        print(f"cleanup timings pinned to CPU {one_cpu[0]}")
    except (AttributeError, OSError):
        print("cleanup timings not pinned to one CPU (no sched_setaffinity here)")
    rows, figures = [], []
    for asf, amc in CLIPS:
        row, fig = clip_row(d, asf, amc, repeats)
        rows.append(row)
        figures.append(fig)
    print("\n### Foot-skate cleanup, one core, warm\n")
    headers = ["clip", "frames", "contacts", "largest slide before (heights)",
               "after (heights)", "worst pop ratio", "outside exact", "ms", "frames/s",
               "write AMC ms"]  # fmt: skip
    print(table(headers, rows))
    ok = all(f["after_h"] <= 1e-3 and f["pop"] <= 1 and f["exact"] for f in figures)
    print(f"\nfigures (slide <= 1e-3 heights, pop ratio <= 1, outside exact): {ok}")
    with __import__("contextlib").suppress(AttributeError, OSError):
        os.sched_setaffinity(0, range(os.cpu_count() or 1))
    print("\n### `ikviewer batch --cleanup-feet`\n")
    brows = []
    for jobs in (1, 2):
        frames, seconds = batch_rate(d, copies, jobs)
        rate = frames / seconds
        minutes = CMU_FRAMES / rate / 60
        brows.append([jobs, frames, f"{seconds:.1f}", fmt(rate), f"{minutes:.0f}"])
    print(table(["jobs", "frames", "seconds", "frames/s", "CMU's ~4 M frames, minutes"], brows))


if __name__ == "__main__":
    main()
