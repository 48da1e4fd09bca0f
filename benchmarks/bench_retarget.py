"""Benchmark: retargeting CMU 01_01 (2,751 frames) onto other CMU-named skeletons.

    python benchmarks/bench_retarget.py [--repeats N] [--frames N]

For each target (11.asf, HDM_dg.asf, the course's skeleton.asf) it times ``retarget``
with the IK pass and without it (transfer only), interleaved target by target so the
machine's load falls on both, and prints the median wall time, the thread CPU time, the
frames per second and the time split (map, contacts, transfer, IK; CPU and wall) of the
run with the IK pass. Reading and writing are timed too (``seconds`` in the report includes them in
``ikviewer retarget``). Pin it to one core with ``taskset -c 0`` for the one-core figure.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from _common import data_dir, fmt, machine, table

import ikviewer as ik
from ikviewer.core.retarget import RetargetOptions, retarget

TARGETS = ("11.asf", "HDM_dg.asf", "skeleton.asf")


def _timed(fn):
    w, c = time.perf_counter(), time.thread_time()
    out = fn()
    return out, time.perf_counter() - w, time.thread_time() - c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--frames", type=int, default=0, help="use the first N frames (0: all)")
    args = ap.parse_args()
    d = data_dir()
    src = ik.load_skeleton(d / "01.asf")
    mo = ik.load_motion(d / "01_01.amc", src)
    values = mo.values[: args.frames] if args.frames else mo.values
    n = values.shape[0]
    targets = {t: ik.load_skeleton(d / t) for t in TARGETS}
    for t in targets.values():  # compile / load the kernels outside the clock
        retarget(src, values[:50], t)
    runs = {(t, k): [] for t in targets for k in ("ik", "plain", "files")}
    splits = {t: [] for t in targets}
    tmp = Path(tempfile.mkdtemp())
    for _ in range(args.repeats):
        for name, tk in targets.items():
            res, w, c = _timed(lambda tk=tk: retarget(src, values, tk))
            runs[(name, "ik")].append((w, c))
            splits[name].append((res.timings, res.cpu_timings))
            _, w, c = _timed(
                lambda tk=tk: retarget(src, values, tk, None, RetargetOptions(ik=False))
            )
            runs[(name, "plain")].append((w, c))

            def files(name=name):
                s = ik.load_skeleton(d / "01.asf")
                m = ik.load_motion(d / "01_01.amc", s)
                r = retarget(s, m.values[:n], ik.load_skeleton(d / name))
                ik.save_motion(r.motion, tmp / "out.amc")

            _, w, c = _timed(files)
            runs[(name, "files")].append((w, c))
    rows = []
    for name in targets:
        for kind, label in (("ik", "with IK"), ("plain", "transfer only"),
                            ("files", "with IK, read + write")):  # fmt: skip
            w = statistics.median(x[0] for x in runs[(name, kind)])
            c = statistics.median(x[1] for x in runs[(name, kind)])
            rows.append([name, label, fmt(w * 1e3), fmt(c * 1e3), fmt(n / w), fmt(n / c)])
    print(f"01_01 ({n} frames) onto each target, median of {args.repeats}; load "
          f"{os.getloadavg()[0]:.2f}\n")  # fmt: skip
    print(table(["target", "run", "wall ms", "CPU ms", "frames/s (wall)", "frames/s (CPU)"], rows))
    print()
    rows = []
    phases = ("map", "contacts", "transfer", "ik")
    for name in targets:
        for i, clock in ((1, "CPU"), (0, "wall")):
            parts = [statistics.median(s[i].get(k, 0.0) for s in splits[name]) for k in phases]
            rows.append([name, clock] + [fmt(p * 1e3) for p in parts])
    print("where the time goes (the run with IK, median):\n")
    print(table(["target", "clock", "map ms", "contacts ms", "transfer ms", "IK ms"], rows))
    print()
    print(machine())


if __name__ == "__main__":
    main()
