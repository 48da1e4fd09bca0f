"""Two versions of ikviewer's full-body solver on the same problems, interleaved.

    python benchmarks/bench_body_versions.py OLD_SRC [NEW_SRC] [--problems N]

OLD_SRC and NEW_SRC are the ``src`` folders of two checkouts (e.g. one made with
``git worktree add --detach ../old COMMIT``; NEW_SRC defaults to this checkout's). Each
version runs in its own process (its own numba cache, in its checkout); both solve the
problems of ``bench_fullbody.py`` (the standard reachable set and the independent set,
same seeds, tolerance 1e-3 x height and 1e-3 rad, 100 iterations, root free), problem by
problem in turns, the order swapped every problem. Each solves a problem three times in a
row: the first right after the other version ran (caches cold for it), the best of the
next two warm. Reported per version: converged solves, median iterations (accepted and
done), CPU medians per converged solve (``process_time``), CPU per iteration done (the
sums over converged solves) and the worst pin drift (x height).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
TOL, MAXIT, REPEATS = 1e-3, 100, 3
SETS = ("standard", "independent")


def make_problems(n: int, folder: Path) -> None:
    """The problem sets of bench_fullbody.py, saved as ``folder/SET.npz``."""
    sys.path.insert(0, str(HERE))
    import bench_fullbody as bf
    from _common import data_dir

    import ikviewer as ik

    d = data_dir()
    sk = ik.load_skeleton(d / "01.asf")
    mo = ik.load_motion(d / "01_01.amc", sk)
    made = {
        "standard": bf.problems(sk, mo, n, seed=11),
        "independent": bf.independent_problems(sk, mo, n, seed=17),
    }
    for name, probs in made.items():
        np.savez(
            folder / f"{name}.npz",
            start=np.array([p.start for p in probs]),
            pp=np.array([[p.pins[b][0] for b in bf.PINS] for p in probs]),
            pr=np.array([[p.pins[b][1] for b in bf.PINS] for p in probs]),
            gp=np.array([[p.goals[b][0] for b in bf.HANDS] for p in probs]),
            gr=np.array([[p.goals[b][1] for b in bf.HANDS] for p in probs]),
        )
    (folder / "asf").write_text(str(d / "01.asf"))


def worker(folder: Path) -> None:
    """Solve on command (``SET INDEX`` per line on stdin), one JSON line back each."""
    import ikviewer as ik
    from ikviewer.core.body import BodySolver
    from ikviewer.core.effectors import Effector
    from ikviewer.core.options import SolverOptions

    sk = ik.load_skeleton((folder / "asf").read_text())
    h = sk.height()
    solver = BodySolver(sk, "free")
    opts = SolverOptions(epsilon=TOL * h, angle_epsilon=TOL, max_iterations=MAXIT)
    sets = {s: dict(np.load(folder / f"{s}.npz")) for s in SETS}

    def effectors(z, k):
        e = [Effector.pin(b, z["pp"][k, i], z["pr"][k, i]) for i, b in enumerate(PINS)]
        return e + [Effector(b, z["gp"][k, i], z["gr"][k, i]) for i, b in enumerate(HANDS)]

    for z in sets.values():  # untimed first calls
        for k in range(min(3, len(z["start"]))):
            solver.solve(z["start"][k], effectors(z, k), opts)
    print("ready", flush=True)
    for line in sys.stdin:
        name, k = line.split()
        z, k = sets[name], int(k)
        cpu = []
        for _ in range(REPEATS):
            start, effs = z["start"][k], effectors(z, k)
            c0 = time.process_time()
            res = solver.solve(start, effs, opts)
            cpu.append(time.process_time() - c0)
        out = dict(cpu=cpu, it=res.iterations, done=getattr(res, "iterations_done", None))
        out.update(errors(sk, res.pose, z, k))
        print(json.dumps(out), flush=True)


PINS = ("lfoot", "rfoot")
HANDS = ("lhand", "rhand")


def errors(sk, pose, z, k) -> dict:
    """Worst goal position (x height) and orientation (rad) error, worst pin drift."""
    import ikviewer as ik

    h = sk.height()
    fk = ik.forward_kinematics(sk, pose)
    pe = re = dr = 0.0
    for i, b in enumerate(HANDS):
        j = sk.bone_index(b)
        pe = max(pe, float(np.linalg.norm(fk.ends[j] - z["gp"][k, i])) / h)
        c = (np.trace(z["gr"][k, i] @ fk.rotations[j].T) - 1.0) / 2.0
        re = max(re, float(np.arccos(np.clip(c, -1.0, 1.0))))
    for i, b in enumerate(PINS):
        dr = max(dr, float(np.linalg.norm(fk.ends[sk.bone_index(b)] - z["pp"][k, i])) / h)
    return dict(pe=pe, re=re, drift=dr)


def start_worker(src: str, folder: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(Path(src).resolve()))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(folder)]
    p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    if p.stdout.readline().strip() != "ready":
        raise SystemExit(f"the worker for {src} did not start")
    return p


def summary(label: str, rows: list) -> str:
    ok = np.array([r["pe"] < TOL and r["re"] < TOL for r in rows])
    cold = np.array([r["cpu"][0] for r in rows])[ok] * 1e6
    warm = np.array([min(r["cpu"][1:]) for r in rows])[ok] * 1e6
    its = np.array([r["it"] for r in rows])[ok]
    done = np.array([r["done"] if r["done"] is not None else r["it"] for r in rows])[ok]
    per = warm.sum() / max(done.sum(), 1)
    return (
        f"| {label} | {ok.sum()}/{len(rows)} | {np.median(its):.0f} | {np.median(done):.0f} "
        f"({done.mean():.2f}) | {np.median(cold):.0f} | {np.median(warm):.0f} | {per:.1f} | "
        f"{max(r['drift'] for r in rows):.1e} |"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", help="src folder of the first version")
    ap.add_argument("new", nargs="?", default=str(HERE.parent / "src"), help="the second")
    ap.add_argument("--problems", type=int, default=50, help="problems per set (50)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(Path(args.old))
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        make_problems(args.problems, folder)
        procs = {src: start_worker(src, folder) for src in (args.old, args.new)}
        print(f"load {', '.join(f'{x:.1f}' for x in os.getloadavg())}\n")
        head = "| version | converged | its med | done med (mean) | cold CPU med us "
        head += "| warm CPU med us | warm us / iteration done | worst pin drift x h |"
        for name in SETS:
            rows = {src: [] for src in procs}
            for k in range(args.problems):
                for src in list(procs)[:: 1 if k % 2 == 0 else -1]:
                    procs[src].stdin.write(f"{name} {k}\n")
                    procs[src].stdin.flush()
                    rows[src].append(json.loads(procs[src].stdout.readline()))
            print(f"### {name} set\n\n{head}\n|{'---|' * 8}")
            for src, r in rows.items():
                print(summary(src, r))
            print()
        for p in procs.values():
            p.stdin.close()
            p.wait()
        print(f"load at the end {', '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
