"""The one-engine issue's cleanup figures on takes made from 01_01 (see docs/ik.md).

    python benchmarks/bench_engine_takes.py [--repeats N]

Three takes, each cleaned whole with ``cleanup_feet``: 01_01 itself, 01_01 on a copy of
01.asf with tighter foot, toe and knee limits, and 01_01 with the knees nearly straight
and the root raised (the legs straight at mid-stance). The takes are built as
``tests/test_engine.py`` builds them. Per take: the largest contact slide after the
cleanup (x height; the figure is <= 1e-3), contacts made worse, the pop ratio (largest
frame-to-frame step of a dof over 1.2 x the source's plus 0.5 degree, or 1e-3 x height
for translations: <= 1 means no pop), how much further beyond a limit than the source
any dof goes (degrees), and the warm cleanup's CPU time (median). Prints a markdown table.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from _common import data_dir, median_time, table

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from test_engine import straight_legs, tight_asf  # noqa: E402

import ikviewer as ik  # noqa: E402
from ikviewer.core.clip import cleanup_feet, max_dof_steps  # noqa: E402


def row(name: str, sk: ik.Skeleton, values: np.ndarray, repeats: int) -> list:
    res = cleanup_feet(sk, values, 120.0)  # warm-up (loads the kernels)
    h = sk.height()
    src, out = max_dof_steps(values), max_dof_steps(res.values)
    allowance = np.where(sk.rotation_mask, np.radians(0.5), 1e-3 * h)
    pop = float(np.max(out / (1.2 * src + allowance)))
    lo, hi = sk.limits[:, 0], sk.limits[:, 1]
    beyond = lambda v: np.maximum(lo - v, v - hi).max(axis=0)  # noqa: E731
    extra = float(np.max(beyond(res.values) - np.maximum(beyond(values), 0.0)))
    worse = sum(a > b + 1e-9 for a, b in zip(res.slide_after, res.slide_before, strict=True))
    seconds = median_time(lambda: cleanup_feet(sk, values, 120.0), repeats, time.process_time)
    return [
        name,
        len(res.contacts),
        f"{max(res.slide_after) / h:.2e}",
        worse,
        f"{pop:.3f}",
        f"{np.degrees(max(extra, 0.0)):.2g}",
        f"{seconds:.2f} s",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    d = data_dir()
    asf = d / "01.asf"
    sk = ik.load_skeleton(asf)
    values = ik.load_motion(d / "01_01.amc", sk).values
    tight = ik.parse_asf(tight_asf(asf.read_text()))
    rows = [
        row("01_01", sk, values, args.repeats),
        row("01_01, tighter foot/toe/knee limits", tight, values, args.repeats),
        row("01_01, straight legs, root raised", sk, straight_legs(sk, values), args.repeats),
    ]
    heads = ["take", "contacts", "slide after (x height)", "contacts worse", "pop ratio"]
    print(table([*heads, "beyond the source (deg)", "cleanup CPU"], rows))


if __name__ == "__main__":
    main()
