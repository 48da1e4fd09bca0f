"""Seeded random full-body problems on the shared skeletons (issue 19): escapes,
non-finite results, pin drift in strict mode, idempotence of ``unreachable`` results and
the time per iteration.

    python benchmarks/fuzz_body.py [N] [SEED]

N problems (default 2000) spread over the skeletons of ``$IKVIEWER_DATA/asf_amc`` (or
../shared/data/asf_amc) and the bundled default skeleton. Prints one summary line per
figure; times are the thread's CPU time (on a loaded machine wall-clock times of short
calls are mostly preemption) per iteration done (a call's time over
max(iterations_done, 1): with the iterations of retries it did not keep; and, as before,
over the accepted iterations ``iterations``)
and per iteration of its budget, p50/p99/max, with the load average.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

import ikviewer as ik
from ikviewer import InputError
from ikviewer.core.body import solve_body
from ikviewer.core.effectors import Effector
from ikviewer.core.options import SolverOptions
from ikviewer.core.rotations import exp_rotation

ROOT = Path(__file__).resolve().parents[1]


def skeletons() -> list:
    data = Path(os.environ.get("IKVIEWER_DATA", ROOT.parent / "shared" / "data"))
    paths = sorted((data / "asf_amc").glob("*.asf")) + [ROOT / "assets/asf_amc/default.asf"]
    return [(p.name, ik.load_skeleton(p)) for p in paths]


def problem(sk, rng):
    """(effectors, options, root, start pose) of one random problem."""
    h = sk.height()
    leaves = sorted(set(range(1, sk.n_bones)) - set(sk.parents.tolist()))
    bones = rng.choice(leaves + [int(rng.integers(1, sk.n_bones))], size=int(rng.integers(1, 5)))
    effs, seen = [], set()
    for b in bones.tolist():
        if b in seen:
            continue
        seen.add(b)
        bone = b if rng.random() < 0.3 else sk.names[b]
        r = rng.random()
        if r < 0.35:
            effs.append(Effector.pin(bone))
            continue
        w = float(10.0 ** rng.uniform(-6, 6)) if rng.random() < 0.5 else 1.0
        scale = h * float(rng.choice([0.1, 0.5, 1.0, 3.0]))
        pos = rng.normal(0, scale, 3)
        rot = None
        if rng.random() < 0.3:
            rot = exp_rotation(rng.normal(0, 1.0, 3))
        effs.append(Effector(bone, pos, orientation=rot, position_weight=w))
    opts = SolverOptions(
        priorities=str(rng.choice(["strict", "weighted"])),
        damping=float(rng.choice([0.0, 0.01, 0.05, 1.0, 10.0])),
        max_iterations=int(rng.choice([20, 100, 100, 513])),
        method=str(rng.choice(["pinv", "dls", "dls-adaptive"])),
        use_limits=bool(rng.random() < 0.7),
    )
    root = str(rng.choice(["fixed", "rotate", "free"]))
    pose = sk.rest_pose() if rng.random() < 0.5 else rng.normal(0, 0.5, sk.n_dofs)
    if opts.use_limits:  # a start pose within the limits (bare pins can hold there)
        pose = np.clip(pose, sk.limits[:, 0], sk.limits[:, 1])
    return effs, opts, root, pose


def same_problem(effs, res) -> list:
    """The effectors with each bare pin holding what it held in ``res`` (the start
    pose's values): the same problem, to solve again from the result."""
    out = []
    for e, r in zip(effs, res.effectors, strict=True):
        bare = e.kind == "pin" and e.position is None and e.orientation is None
        out.append(Effector.pin(e.bone, r.target, r.target_orientation) if bare else e)
    return out


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 19
    rng = np.random.default_rng(seed)
    sks = skeletons()
    for _name, sk in sks:  # compile and warm up
        solve_body(sk, sk.rest_pose(), [Effector(sk.names[-1], [0.0, 1.0, 0.0])])
    per_it, escapes, nonfinite, drift, idem, unreach, worst = [], 0, 0, 0.0, 0, 0, (0.0, None)
    creep, per_budget, dearest, gains, per_kept = 0.0, [], [], [], []
    for i in range(n):
        name, sk = sks[i % len(sks)]
        effs, opts, root, pose = problem(sk, rng)
        h = sk.height()
        try:
            t0 = time.thread_time()
            res = solve_body(sk, pose, effs, root=root, options=opts)
            dt = time.thread_time() - t0
        except InputError:
            continue
        except Exception as exc:  # noqa: BLE001
            escapes += 1
            print(f"escape {i} {name}: {type(exc).__name__}: {exc}")
            continue
        t = dt / max(res.iterations_done, 1)
        per_it.append(t)
        per_kept.append(dt / max(res.iterations, 1))
        per_budget.append(dt / opts.max_iterations)
        dearest = sorted(dearest + [(t, i, name, res.iterations_done, res.status)])[-5:]
        if dt > worst[0]:
            worst = (dt, (i, name, res.iterations, opts.max_iterations, res.status))
        if res.history[0] > 0:
            gains.append(np.log10(max(res.error, 1e-300) / res.history[0]))
        if not (np.isfinite(res.pose).all() and np.isfinite(res.error)):
            nonfinite += 1
        if opts.priorities == "strict":
            for e in res.effectors:
                if e.kind == "pin":
                    drift = max(drift, e.error / h)
        if res.status == "unreachable":
            unreach += 1
            again = solve_body(sk, res.pose, same_problem(effs, res), root=root, options=opts)
            moved = np.abs(again.pose - res.pose)
            rot = sk.rotation_mask
            far = moved[rot].max(initial=0.0) > 1e-6 or moved[~rot].max(initial=0.0) > 1e-6 * h
            gain = (res.error - again.error) / max(res.error, 1e-300)
            if far and gain > 1e-4:
                idem += 1
                creep = max(creep, float(moved.max()))
                print(
                    f"idempotence {i} {name}: moved {moved.max():.3g} gain {gain:.3g} "
                    f"{opts.priorities} {opts.method} damping {opts.damping} root {root} "
                    f"limits {opts.use_limits} iterations {res.iterations}/{again.iterations} "
                    f"again {again.status}"
                )
    p = np.percentile(np.array(per_it) * 1e3, [50, 99])
    print(f"problems {n} seed {seed} solved {len(per_it)} load {os.getloadavg()}")
    print(f"escapes {escapes} non-finite {nonfinite} unreachable {unreach}")
    print(f"worst strict pin drift (bare pins) {drift:.3g} x height")
    print(f"mean log10(final error / start error) {np.mean(gains):.4f}")
    print(f"idempotence violations {idem} (largest move {creep:.3g})")
    print(f"ms per iteration done p50 {p[0]:.3f} p99 {p[1]:.3f} max {max(per_it) * 1e3:.3f}")
    k = np.percentile(np.array(per_kept) * 1e3, [50, 99])
    print(
        f"ms per accepted iteration (iterations kept) p50 {k[0]:.3f} p99 {k[1]:.3f} "
        f"max {max(per_kept) * 1e3:.3f}"
    )
    b = np.percentile(np.array(per_budget) * 1e3, [50, 99])
    print(
        f"ms per budgeted iteration p50 {b[0]:.4f} p99 {b[1]:.3f} max {max(per_budget) * 1e3:.3f}"
    )
    print(f"slowest call {worst[0] * 1e3:.1f} ms: {worst[1]}")
    print("dearest iterations (ms, problem, skeleton, iterations, status):")
    for t, *what in dearest[::-1]:
        print(f"  {t * 1e3:.3f} {what}")


if __name__ == "__main__":
    main()
