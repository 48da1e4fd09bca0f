"""Does the chain's own kernel pay? A chain solve through the full-body engine against
the chain's fast path, on the same problems, taking turns in one run.

    python benchmarks/bench_chain_paths.py [--targets N] [--repeats R]

The chain solve is one position task over the chain's dofs: ``IKSolver(sk, start,
end).solve(pose, target)`` (the fast path, ``core/_ik_kernel.py``) and
``BodySolver(sk, "fixed").solve(pose, [Effector(end, position=target)])`` (the engine,
``core/_body_kernel.py``), with the same options, limits policy and retry. Chains: CMU
01.asf ``lowerback -> rhand`` (the engine moves the same bones: the path to the root,
whose rotation stays fixed) and the course's ``skeleton.asf`` ``lowerback ->
rfingers``. Targets: the end point's rest position plus N(0, 6 units) per axis (seeded),
so that about a third are out of reach. Per path: how many converge, the median
iterations, the median final error of the converged, and the CPU time per solve
(median over repeats, both paths interleaved). Prints a markdown table.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _common import data_dir, table

import ikviewer as ik
from ikviewer.core.body import BodySolver
from ikviewer.core.effectors import Effector

CHAINS = [("01.asf", "lowerback", "rhand"), ("skeleton.asf", "lowerback", "rfingers")]


def _problems(sk, end: str, n: int) -> list[np.ndarray]:
    rng = np.random.default_rng(1)
    rest = ik.forward_kinematics(sk, sk.rest_pose()).ends[sk.bone_index(end)]
    return [rest + rng.normal(0.0, 6.0, 3) for _ in range(n)]


def _row(asf: str, start: str, end: str, targets: int, repeats: int) -> list[list]:
    sk = ik.load_skeleton(data_dir() / asf)
    pose = sk.rest_pose()
    chain = ik.IKSolver(sk, start, end)
    body = BodySolver(sk, "fixed")
    goals = _problems(sk, end, targets)
    paths = {
        "fast path (IKSolver)": lambda t: chain.solve(pose, t),
        "engine (BodySolver)": lambda t: body.solve(pose, [Effector(end, position=t)]),
    }
    results = {name: [f(t) for t in goals] for name, f in paths.items()}  # warm-up too
    times: dict[str, list[float]] = {name: [] for name in paths}
    for _ in range(repeats):
        for name, f in paths.items():
            t0 = time.process_time()
            for t in goals:
                f(t)
            times[name].append((time.process_time() - t0) / len(goals) * 1e6)
    rows = []
    for name, res in results.items():
        ok = [r for r in res if r.status == "converged"]
        rows.append(
            [
                f"{asf} {start} -> {end}",
                name,
                f"{len(ok)} / {len(res)}",
                f"{np.median([r.iterations for r in res]):.0f}",
                f"{np.median([r.error for r in ok]):.2g}" if ok else "-",
                f"{np.median(times[name]):.1f} us",
            ]
        )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--targets", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rows = [r for c in CHAINS for r in _row(*c, args.targets, args.repeats)]
    heads = ["chain", "path", "converged", "median iterations", "median error", "CPU / solve"]
    print(table(heads, rows))


if __name__ == "__main__":
    main()
