"""The ahead-of-time kernels (``core/_aot.py``) against numba's JIT kernels, in one
process, warm, the two taking turns call by call (so that a change in the machine's load
falls on both): the whole foot-skate cleanup of a take (``cleanup_feet``: FK, contacts,
the frame loop), FK of the whole take in one call, and writing it as AMC text
(``format_amc``). CPU time of the process (``time.process_time``) beside wall time,
medians; each result checked equal between the two first. The build time of the cache is
printed by ``python -m ikviewer.core.aot_build --force``. Usage::

    .venv/bin/python benchmarks/bench_aot.py [--quick] [--take 01_01]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
from _common import data_dir, machine, table

import ikviewer as ik
from ikviewer.core import _aot
from ikviewer.core.clip import cleanup_feet


def _cases(sk, mo):
    """(label, function returning the result to compare) per case."""
    return [
        (f"cleanup_feet, {mo.n_frames} frames", lambda: cleanup_feet(sk, mo.values).values),
        (f"FK of {mo.n_frames} frames", lambda: ik.forward_kinematics(sk, mo.values).ends),
        (f"format_amc, {mo.n_frames} frames", lambda: ik.format_amc(mo, fast=True)),
    ]  # fmt: skip


def _timed(fn) -> tuple[float, float]:
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 rounds (default 9)")
    ap.add_argument("--take", default="01_01", help="CMU take of subject 01 (default 01_01)")
    args = ap.parse_args()
    if _aot.find() is None:
        raise SystemExit("no fresh ahead-of-time cache: run python -m ikviewer.core.warmup")
    d = data_dir()
    sk = ik.load_skeleton(d / f"{args.take.split('_')[0]}.asf")
    mo = ik.load_motion(d / f"{args.take}.amc", sk)
    rounds = 3 if args.quick else 9
    load0 = os.getloadavg()
    rows = []
    for label, fn in _cases(sk, mo):
        aot = fn()
        with _aot.jit_only():
            jit = fn()
        same = np.array_equal(aot, jit) if isinstance(aot, np.ndarray) else aot == jit
        t = {"aot": [], "jit": []}
        for _ in range(rounds):
            t["aot"].append(_timed(fn))
            with _aot.jit_only():
                t["jit"].append(_timed(fn))
        med = {k: [statistics.median(x[i] for x in v) for i in (0, 1)] for k, v in t.items()}
        rows.append([
            label, f"{med['aot'][1] * 1e3:.1f}", f"{med['jit'][1] * 1e3:.1f}",
            f"{med['aot'][0] * 1e3:.1f}", f"{med['jit'][0] * 1e3:.1f}",
            f"{med['jit'][1] / med['aot'][1]:.2f}x", "yes" if same else "NO",
        ])  # fmt: skip
    print(f"\n### Ahead-of-time kernels vs numba's JIT (ms; medians of {rounds} rounds, warm)\n")
    head = ["work", "AOT CPU", "JIT CPU", "AOT wall", "JIT wall", "JIT/AOT (CPU)", "same result"]
    print(table(head, rows))
    load1 = os.getloadavg()
    print(f"\n{machine()}; load {load0[0]:.1f} at the start, {load1[0]:.1f} at the end")


if __name__ == "__main__":
    main()
