"""Benchmark: loading a 5,000-frame BVH of a 31-joint skeleton, ikviewer vs bvhio and bvh.

    python benchmarks/bench_bvh.py [--quick]

The file is made from CMU ``01.asf`` + ``01_01.amc`` (2,751 frames, looped to 5,000) by
ikviewer's writer, twice: with the default shortest exact numbers (up to 17 digits) and with
6 decimals (as most public BVH files). Each reader loads it to numbers a program can use:

- ikviewer ``load_bvh``: skeleton + (F, D) float64 motion in radians
- ``bvh`` package: ``Bvh(text)`` plus the frames as one float array (its frames are strings)
- bvhio ``readAsBvh``: its parsed container with per-joint keyframes (the faster of its two
  readers); ``readAsHierarchy`` (the one its docs lead with) once, in the full run

Median of a few runs each; prints a markdown table with the ratios, measured in one run.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from _common import data_dir, fmt, machine, median_time, optional, table

import ikviewer as ik

FRAMES = 5000


def make_file(folder: Path, decimals: int | None) -> Path:
    d = data_dir()
    sk, mo = ik.load_files(d / "01.asf", d / "01_01.amc")
    reps = -(-FRAMES // mo.n_frames)
    values = np.concatenate([mo.values] * reps)[:FRAMES]
    path = folder / f"cmu01_{FRAMES}_{decimals or 'exact'}.bvh"
    motion = ik.Motion(skeleton=sk, values=values)
    ik.save_bvh(sk, motion, path, decimals=decimals, keep_empty_joints=True)  # all 31
    return path


def readers(quick: bool):
    out = [("ikviewer load_bvh", lambda p: ik.load_bvh(p))]
    bvh = optional("bvh", "the bvh package")
    if bvh is not None:

        def bvh_load(p):
            mocap = bvh.Bvh(Path(p).read_text())
            return np.array(mocap.frames, dtype=np.float64)

        out.append(("bvh 0.3 Bvh(text) + frames as floats", bvh_load))
    bvhio = optional("bvhio", "bvhio")
    if bvhio is not None:
        out.append(("bvhio readAsBvh", lambda p: bvhio.readAsBvh(str(p))))
        if not quick:
            out.append(("bvhio readAsHierarchy (1 run)", lambda p: bvhio.readAsHierarchy(str(p))))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no readAsHierarchy")
    args = ap.parse_args()
    repeats = 3 if args.quick else 7
    print(machine())
    with tempfile.TemporaryDirectory() as tmp:
        files = [make_file(Path(tmp), None), make_file(Path(tmp), 6)]
        ik.load_bvh(files[1])  # compile (or load from the cache) the scanner first
        rows = []
        for path in files:
            sk, mo = ik.load_bvh(path)
            label = f"{path.stat().st_size / 1e6:.1f} MB, {mo.n_frames} frames, "
            label += f"{sk.n_bones} joints, {sk.n_dofs} channels"
            times = {}
            for name, fn in readers(args.quick):
                n = 1 if "1 run" in name else repeats
                times[name] = median_time(lambda fn=fn, path=path: fn(path), n)
            base = times["ikviewer load_bvh"]
            for name, t in times.items():
                rows.append([path.name, label, name, fmt(t * 1e3), fmt(t / base, 3)])
    print()
    print(table(["file", "size", "reader", "median ms", "x ikviewer"], rows))


if __name__ == "__main__":
    main()
