"""Benchmark 2: the IK solver vs peers (ikpy, Pinocchio from Python, pybullet).

    python benchmarks/bench_ik.py [--quick] [--targets N]
    python benchmarks/bench_ik.py --kept [--old CHECKOUT] [--targets N] [--repeats R]

Chains (ASF-style bones: axis frame, direction, length, ``dof rx ry rz``): ``arm15``
(5 bones, lengths 0, 2, 1.5, 1.2, 0.5), ``chain30`` (10 bones), ``chain63`` (21 bones), and
``lowerback -> rfingers`` of the course's ``skeleton.asf`` with its limits. Targets: FK of
random angles (fixed seed; within the limits for the real chain, (-pi/2, pi/2) otherwise),
solved from one fixed start pose. Every solver stops at 1e-6 x chain length; success is the
final error, re-measured with ikviewer's FK outside the timed part, below 1e-3 x length
(and below 1e-6 x length). The peers get the same chain exported to URDF, FK checked equal
before timing. A missing peer is skipped with a line.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numba  # noqa: F401 (loaded first: a kept solver runs compiled from its first call)
import numpy as np
from _common import REPO, data_dir, fmt, machine, optional, pct, table

import ikviewer
from ikviewer import Skeleton

TOL = 1e-6  # stop criterion for every solver, x chain length
SUCCESS = 1e-3  # success threshold, x chain length
MAXIT = 100


# ----- chains --------------------------------------------------------------------------
@dataclass
class Case:
    name: str
    sk: Skeleton
    start: str
    end: str
    start_pose: np.ndarray
    targets: np.ndarray  # (N, 3)
    target_poses: np.ndarray  # (N, D)
    length: float
    columns: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    pkg: object = ikviewer  # the ikviewer package the skeleton was made with


def synthetic_chain(n_bones: int, lengths=None, seed: int = 7, pkg=ikviewer) -> Skeleton:
    """A serial chain of ``n_bones`` ASF-style bones of ``dof rx ry rz`` under a root with
    no dofs: directions near -x (an arm), non-trivial axis angles, no limits."""
    rng = np.random.default_rng(seed)
    if lengths is None:
        lengths = [0.0, *np.linspace(2.0, 0.5, n_bones - 1)]
    names = ["root"] + [f"b{i}" for i in range(1, n_bones + 1)]
    dirs = np.vstack(
        [[0.0, 0.0, 0.0], np.array([-1.0, 0.0, 0.0]) + 0.35 * rng.normal(size=(n_bones, 3))]
    )
    dirs[1:] /= np.linalg.norm(dirs[1:], axis=1, keepdims=True)
    axis = np.vstack([[0.0, 0.0, 0.0], rng.uniform(-np.pi / 3, np.pi / 3, size=(n_bones, 3))])
    return pkg.Skeleton(
        names=tuple(names),
        parents=np.arange(-1, n_bones),
        directions=dirs,
        lengths=np.array([0.0, *lengths]),
        axis_angles=axis,
        axis_orders=("XYZ",) * (n_bones + 1),
        dofs=((),) + (("rx", "ry", "rz"),) * n_bones,
        limits=np.tile([-np.inf, np.inf], (3 * n_bones, 1)),
        name=f"chain{3 * n_bones}",
    )


def make_case(name, sk, start, end, start_pose, n_targets, seed=2024, pkg=ikviewer) -> Case:
    solver = pkg.IKSolver(sk, start, end)
    cols = solver.columns
    rng = np.random.default_rng(seed)
    lo = np.clip(sk.limits[cols, 0], -np.pi / 2, np.pi / 2)
    hi = np.clip(sk.limits[cols, 1], -np.pi / 2, np.pi / 2)
    poses = np.repeat(start_pose[None], n_targets, axis=0)
    poses[:, cols] = rng.uniform(lo, hi, size=(n_targets, cols.size))
    ends = pkg.forward_kinematics(sk, poses).ends[:, solver.end]
    return Case(name, sk, start, end, start_pose.copy(), ends, poses, solver.reach, cols, pkg)


def cases(n_targets: int, only=None) -> list[Case]:
    out = []
    for name, nb, lengths in (
        ("arm15", 5, [0.0, 2.0, 1.5, 1.2, 0.5]),
        ("chain30", 10, None),
        ("chain63", 21, None),
    ):
        if only and name not in only:
            continue
        sk = synthetic_chain(nb, lengths)
        start = np.random.default_rng(11).uniform(-0.3, 0.3, sk.n_dofs)
        out.append(make_case(name, sk, "b1", f"b{nb}", start, n_targets))
    if not only or "skeleton.asf" in only:
        d = data_dir()
        sk = ikviewer.load_skeleton(d / "skeleton.asf")
        start = ikviewer.load_motion(d / "IK.amc", sk).pose(0)
        solver = ikviewer.IKSolver(sk, "lowerback", "rfingers")
        c = solver.columns
        start[c] = np.clip(start[c], sk.limits[c, 0], sk.limits[c, 1])
        out.append(
            make_case(
                "skeleton.asf lowerback->rfingers", sk, "lowerback", "rfingers", start, n_targets
            )
        )
    return out


def final_error(case: Case, pose) -> float:
    e = case.pkg.forward_kinematics(case.sk, pose).ends[case.sk.bone_index(case.end)]
    return float(np.linalg.norm(e - case.target_now))


# ----- results -------------------------------------------------------------------------
@dataclass
class Run:
    solver: str
    times: list = field(default_factory=list)  # seconds
    cpu: list = field(default_factory=list)  # seconds of the thread's CPU time, per solve
    iters: list = field(default_factory=list)  # may stay empty (unknown)
    errors: list = field(default_factory=list)  # re-measured with ikviewer FK
    note: str = ""


def row(run: Run, length: float) -> list:
    t = np.asarray(run.times) * 1e6
    e = np.asarray(run.errors)
    it = np.asarray(run.iters, dtype=np.float64)
    s3 = 100.0 * np.mean(e < SUCCESS * length)
    s6 = 100.0 * np.mean(e < TOL * length * (1 + 1e-9))
    per_it = np.median(t / np.maximum(it, 1)) if it.size == t.size and it.size else np.nan
    return [
        run.solver + (f" ({run.note})" if run.note else ""),
        len(t),
        f"{s3:.1f}%",
        f"{s6:.1f}%",
        f"{np.median(it):.0f} / {pct(it, 95):.0f}" if it.size else "-",
        f"{fmt(np.median(t))} / {fmt(pct(t, 95))}",
        fmt(per_it),
    ]


HEAD = [
    "solver",
    "solves",
    "success 1e-3 L",
    "success 1e-6 L",
    "iterations med / p95",
    "solve us med / p95",
    "us / iteration",
]


# ----- solvers -------------------------------------------------------------------------
def run_ikviewer(case: Case, n: int, **kw) -> Run:
    solver = case.pkg.IKSolver(case.sk, case.start, case.end)
    opts = dict(epsilon=TOL * case.length, max_iterations=MAXIT)
    opts.update(kw)
    solver.solve(case.start_pose, case.targets[0], **opts)  # compile / load cache
    run = Run("ikviewer")
    for k in range(n):
        tgt = case.targets[k]
        c0, t0 = time.thread_time(), time.perf_counter()
        res = solver.solve(case.start_pose, tgt, **opts)
        run.times.append(time.perf_counter() - t0)
        run.cpu.append(time.thread_time() - c0)
        run.iters.append(res.iterations)
        case.target_now = tgt
        run.errors.append(final_error(case, res.pose))
    return run


def check_equal(case: Case, fk_peer, what: str, n: int = 5, tol: float = 1e-9) -> float:
    """Compare the peer's tip position with ikviewer's at a few poses; assert ``tol``
    relative to the chain length."""
    sk = case.sk
    rng = np.random.default_rng(5)
    worst = 0.0
    end = sk.bone_index(case.end)
    for k in range(n):
        pose = case.start_pose.copy()
        if k:
            pose[case.columns] += rng.uniform(-1, 1, case.columns.size)
        ref = ikviewer.forward_kinematics(sk, pose).ends[end]
        worst = max(worst, float(np.abs(fk_peer(pose) - ref).max()) / case.length)
    assert worst < tol, f"{what}: FK differs from ikviewer's ({worst:.3g} x length)"
    return worst


def export(case: Case):
    from urdf import chain_urdf

    return chain_urdf(case.sk, case.start, case.end, case.start_pose, name="chain")


def run_pinocchio(case: Case, n: int, pin) -> Run:
    ex = export(case)
    model = pin.buildModelFromXML(ex.xml)
    data = model.createData()
    fid = model.getFrameId(ex.tips[case.end])
    idx = {k: model.joints[model.getJointId(j)].idx_q for k, j in ex.dof_joints.items()}
    dofs = np.array(sorted(idx))
    qi = np.array([idx[k] for k in dofs])

    def to_q(pose):
        q = np.zeros(model.nq)
        q[qi] = pose[dofs]
        return q

    def fk(pose):
        pin.framesForwardKinematics(model, data, to_q(pose))
        return data.oMf[fid].translation.copy()

    worst = check_equal(case, fk, "Pinocchio")
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    tol2 = (TOL * case.length) ** 2
    lam2 = (1e-3 * case.length) ** 2
    eye3 = np.eye(3)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def solve(q, target):
        """Lean damped least squares, position only: one FK + Jacobian per iteration."""
        it = 0
        while True:
            pin.computeJointJacobians(model, data, q)  # runs forward kinematics too
            pin.updateFramePlacement(model, data, fid)
            e = target - data.oMf[fid].translation
            if e @ e < tol2 or it == MAXIT:
                return q, it
            jac = pin.getFrameJacobian(model, data, fid, frame)[:3]
            q = np.clip(q + jac.T @ np.linalg.solve(jac @ jac.T + lam2 * eye3, e), lo, hi)
            it += 1

    q0 = to_q(case.start_pose)
    run = Run("Pinocchio from Python, lean DLS", note=f"FK check {worst:.0e}")
    for k in range(n):
        tgt = case.targets[k]
        c0, t0 = time.thread_time(), time.perf_counter()
        q, it = solve(q0.copy(), tgt)
        run.times.append(time.perf_counter() - t0)
        run.cpu.append(time.thread_time() - c0)
        run.iters.append(it)
        pose = case.start_pose.copy()
        pose[dofs] = q[qi]
        case.target_now = tgt
        run.errors.append(final_error(case, pose))
    return run


def run_pybullet(case: Case, n: int, pb, use_limits: bool = True, iterations=True) -> Run:
    ex = export(case)
    cid = pb.connect(pb.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as td:
            path = ex.write(os.path.join(td, "chain.urdf"))
            body = pb.loadURDF(path, useFixedBase=True, physicsClientId=cid)
        names = {}
        movable = []
        for j in range(pb.getNumJoints(body, physicsClientId=cid)):
            info = pb.getJointInfo(body, j, physicsClientId=cid)
            names[info[1].decode()] = j
            if info[2] != pb.JOINT_FIXED:
                movable.append(j)
        tip = names[f"{case.end}__tip"]
        by_joint = {j: k for k, j in ex.dof_joints.items()}
        dof_of = np.array(
            [by_joint[pb.getJointInfo(body, j, physicsClientId=cid)[1].decode()] for j in movable]
        )

        def set_pose(pose):
            for j, k in zip(movable, dof_of, strict=True):
                pb.resetJointState(body, j, pose[k], physicsClientId=cid)

        def fk(pose):
            set_pose(pose)
            st = pb.getLinkState(body, tip, computeForwardKinematics=True, physicsClientId=cid)
            return np.array(st[4])

        # pybullet keeps joint frames in single precision somewhere: ~1e-8 x length
        worst = check_equal(case, fk, "pybullet", tol=1e-6)
        limited = use_limits and bool(np.isfinite(case.sk.limits[case.columns]).any())
        kw = dict(maxNumIterations=MAXIT, residualThreshold=TOL * case.length, physicsClientId=cid)
        if limited:
            lo = case.sk.limits[dof_of, 0].tolist()
            hi = case.sk.limits[dof_of, 1].tolist()
            kw.update(
                lowerLimits=lo,
                upperLimits=hi,
                jointRanges=(np.array(hi) - np.array(lo)).tolist(),
                restPoses=case.start_pose[dof_of].tolist(),
            )

        def solve(target, maxit=MAXIT):
            set_pose(case.start_pose)
            return pb.calculateInverseKinematics(
                body, tip, target.tolist(), **{**kw, "maxNumIterations": maxit}
            )

        note = f"FK check {worst:.0e}" + (
            "; null-space variant with the limits"
            if limited
            else ""
            if use_limits
            else "; limits ignored"
        )
        run = Run("pybullet calculateInverseKinematics", note=note)
        for k in range(n):
            tgt = case.targets[k]
            set_pose(case.start_pose)  # untimed: the start state
            c0, t0 = time.thread_time(), time.perf_counter()
            sol = pb.calculateInverseKinematics(body, tip, tgt.tolist(), **kw)
            run.times.append(time.perf_counter() - t0)
            run.cpu.append(time.thread_time() - c0)
            pose = case.start_pose.copy()
            pose[dof_of] = sol
            case.target_now = tgt
            run.errors.append(final_error(case, pose))
            if not iterations:
                continue
            # iterations (untimed): the smallest budget that gives the same answer
            lo_it, hi_it = 0, MAXIT
            ref = np.array(sol)
            while lo_it + 1 < hi_it:
                mid = (lo_it + hi_it) // 2
                if np.abs(np.array(solve(tgt, mid)) - ref).max() < 1e-12:
                    hi_it = mid
                else:
                    lo_it = mid
            run.iters.append(hi_it)
        return run
    finally:
        pb.disconnect(cid)


def run_ikpy(case: Case, n: int, ikpy_chain) -> Run:
    import warnings

    ex = export(case)
    with tempfile.TemporaryDirectory() as td, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        path = ex.write(os.path.join(td, "chain.urdf"))
        probe = ikpy_chain.Chain.from_urdf_file(path, base_elements=["world"], symbolic=False)
        mask = [lk.joint_type == "revolute" for lk in probe.links]
        chain = ikpy_chain.Chain.from_urdf_file(
            path, base_elements=["world"], active_links_mask=mask
        )
    pos = {lk.name: i for i, lk in enumerate(chain.links)}
    by_dof = {k: pos[j] for k, j in ex.dof_joints.items()}
    dofs = np.array(sorted(by_dof))
    li = np.array([by_dof[k] for k in dofs])

    def to_vec(pose):
        v = np.zeros(len(chain.links))
        v[li] = pose[dofs]
        return v

    def fk(pose):
        return chain.forward_kinematics(to_vec(pose))[:3, 3]

    worst = check_equal(case, fk, "ikpy")
    v0 = to_vec(case.start_pose)
    run = Run("ikpy inverse_kinematics", note=f"FK check {worst:.0e}; iterations = FK calls")
    real_fk = chain.forward_kinematics
    calls = [0]

    def counting(*a, **kw):  # counts ikpy's FK calls; costs ~0.2 us of ~100+ us each
        calls[0] += 1
        return real_fk(*a, **kw)

    chain.forward_kinematics = counting
    for k in range(n):
        tgt = case.targets[k]
        calls[0] = 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            sol = chain.inverse_kinematics(target_position=tgt, initial_position=v0, max_iter=MAXIT)
            run.times.append(time.perf_counter() - t0)
        run.iters.append(calls[0])
        pose = case.start_pose.copy()
        pose[dofs] = np.asarray(sol)[li]
        case.target_now = tgt
        run.errors.append(final_error(case, pose))
    return run


# ----- where the time of one solve goes ---------------------------------------------------
def overhead_rows(case: Case, n: int) -> list:
    """Split an ikviewer solve into the Python wrapper, the compiled call's fixed cost and
    the cost per iteration (uses the solver's internals: skipped if they change)."""
    from ikviewer.core import _ik_kernel as K

    s = ikviewer.IKSolver(case.sk, case.start, case.end)
    eps = TOL * case.length
    s.solve(case.start_pose, case.targets[0], epsilon=eps)
    prm = s._params  # a view into s._fw, the kernel's packed float data
    out = np.zeros(3 + MAXIT + 1)
    q0 = case.start_pose
    kern = s._entry or K.ik_solve_packed  # the compiled entry point solve() calls

    def bare(t, maxit):
        prm[K.P_MAXIT] = maxit
        return kern(q0.copy(), t, s._iw, s._fw, out)

    def per_call(fn, reps=200):
        # the thread's CPU time, best of 3 (wall time on a shared machine is mostly waiting)
        fn()
        best = np.inf
        for _ in range(3):
            t0 = time.thread_time()
            for _ in range(reps):
                fn()
            best = min(best, (time.thread_time() - t0) / reps * 1e6)
        return best

    t_wrap0 = per_call(
        lambda: s.solve(case.start_pose, case.targets[0], epsilon=eps, max_iterations=0), 2000
    )
    s._opts = object()  # bare() edits the packed options: make solve() re-pack them
    t_bare0 = per_call(lambda: bare(case.targets[0], 0), 2000)
    m = min(n, 50)
    t_full = np.array(
        [
            per_call(lambda t=t: s.solve(case.start_pose, t, epsilon=eps), 20)
            for t in case.targets[:m]
        ]
    )
    s._opts = object()
    t_bare = np.array([per_call(lambda t=t: bare(t, MAXIT), 20) for t in case.targets[:m]])
    its = np.array([bare(t, MAXIT)[1] for t in case.targets[:m]])
    marg = np.median((t_bare - t_bare0) / np.maximum(its, 1))
    return [
        ["solve(), max_iterations=0 (checks, one FK, result)", fmt(t_wrap0)],
        [
            "compiled ik_solve_packed alone (entry point), max_iterations=0 (5 arguments + one FK)",
            fmt(t_bare0),
        ],
        ["Python wrapper alone (difference)", fmt(t_wrap0 - t_bare0)],
        [f"solve() to 1e-6 x length, median over {m} targets", fmt(np.median(t_full))],
        [
            f"compiled ik_solve_packed alone, same targets "
            f"(median {np.median(its):.0f} iterations)",
            fmt(np.median(t_bare)),
        ],
        ["compiled cost per iteration (marginal)", fmt(marg)],
    ]


# ----- kept solvers against the peers and an older ikviewer, taking turns -----------------
def load_old(checkout: str):
    """The ``ikviewer`` package of another checkout (``CHECKOUT/src/ikviewer``), imported
    as ``ikviewer_old`` beside this tree's (its kernels compile into numba's cache under
    their own file names)."""
    import importlib.util
    from pathlib import Path

    pkg = Path(checkout).resolve() / "src" / "ikviewer"
    spec = importlib.util.spec_from_file_location(
        "ikviewer_old", pkg / "__init__.py", submodule_search_locations=[str(pkg)]
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["ikviewer_old"] = mod
    spec.loader.exec_module(mod)
    return mod


def kept_cases(n: int, pkg=ikviewer) -> list[Case]:
    """arm15 and CMU 01.asf lowerback->rhand (from 01_01's first frame, clamped into the
    limits), built with ``pkg`` (this tree's ikviewer or an older one)."""
    arm = synthetic_chain(5, [0.0, 2.0, 1.5, 1.2, 0.5], pkg=pkg)
    start = np.random.default_rng(11).uniform(-0.3, 0.3, arm.n_dofs)
    d = data_dir()
    sk = pkg.load_skeleton(d / "01.asf")
    pose = pkg.load_motion(d / "01_01.amc", sk).pose(0)
    c = pkg.IKSolver(sk, "lowerback", "rhand").columns
    pose[c] = np.clip(pose[c], sk.limits[c, 0], sk.limits[c, 1])
    return [
        make_case("arm15", arm, "b1", "b5", start, n, pkg=pkg),
        make_case("01.asf lowerback->rhand", sk, "lowerback", "rhand", pose, n, pkg=pkg),
    ]


def clock_cost(samples: int = 20000) -> float:
    """The median thread CPU time, seconds, between two back-to-back ``time.thread_time()``
    calls: what timing one solve adds to its figure (a system call: 0.3-1.6 us on a VM)."""
    d = np.empty(samples)
    for i in range(samples):
        c0 = time.thread_time()
        d[i] = time.thread_time() - c0
    return float(np.median(d))


def kept_rows(n: int, pb, pin, old=None, repeats: int = 5) -> list:
    """Per chain: a kept IKSolver of this tree (and of ``old``, when given), pybullet
    (limits ignored: its limited variant is another algorithm) and Pinocchio's lean loop
    over the same targets, taking turns ``repeats`` times; the median per-solve thread
    CPU time of each turn less the clock's own cost (:func:`clock_cost`, the same for
    every solver), then the median and range over turns."""
    news = kept_cases(n)
    olds = kept_cases(n, pkg=old) if old is not None else [None] * len(news)
    rows = []
    for case, ocase in zip(news, olds, strict=True):
        runs = {"ikviewer (this tree)": lambda c=case: run_ikviewer(c, n)}
        if ocase is not None:
            runs["ikviewer (old checkout)"] = lambda c=ocase: run_ikviewer(c, n)
        if pb is not None:
            runs["pybullet (limits ignored)"] = lambda c=case: run_pybullet(
                c, n, pb, use_limits=False, iterations=False
            )
        if pin is not None:
            runs["Pinocchio, lean DLS loop"] = lambda c=case: run_pinocchio(c, n, pin)
        cpu: dict[str, list] = {k: [] for k in runs}
        its: dict[str, list] = {k: [] for k in runs}
        for _ in range(repeats):
            clock = clock_cost()
            for name, fn in runs.items():
                with contextlib.redirect_stdout(io.StringIO()):
                    r = fn()
                cpu[name].append((np.median(r.cpu) - clock) * 1e6)
                its[name] = r.iters
        ref = np.median(cpu["ikviewer (this tree)"])
        for name in runs:
            med = float(np.median(cpu[name]))
            rows.append(
                [
                    case.name,
                    name,
                    f"{np.median(its[name]):.0f}" if len(its[name]) else "-",
                    f"{fmt(med)} ({fmt(min(cpu[name]))}-{fmt(max(cpu[name]))})",
                    "-" if name.startswith("ikviewer (this") else f"{med / ref:.2f}x",
                ]
            )
    return rows


KEPT_HEAD = ["chain", "solver", "iterations med", "thread CPU us med (range)", "its time / ours"]


def kept_main(n: int, args) -> None:
    """``--kept``: the kept-solver table alone, with the load average before and after."""
    old = load_old(args.old) if args.old else None
    pin = optional("pinocchio", "Pinocchio IK")
    pb = optional("pybullet", "pybullet IK")
    print(f"Machine: {machine()}\n")
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print(f"the clock's own cost, taken off every solve's time: {clock_cost() * 1e6:.2f} us")
    rows = kept_rows(n, pb, pin, old=old, repeats=args.repeats)
    print(f"load average after: {os.getloadavg()[0]:.2f}\n")
    what = f"{args.repeats} turns of {n} targets, 1e-6 x chain length, max {MAXIT} iterations"
    print(f"### Kept solvers, taking turns ({what}); old checkout: {args.old or '-'}\n")
    print(table(KEPT_HEAD, rows))


# ----- compile time ----------------------------------------------------------------------
_COLD = r"""
import json, sys, time
t0 = time.perf_counter()
import numba  # a session's solves run compiled (a one-shot's first ones are interpreted)
import numpy as np
import ikviewer
t1 = time.perf_counter()
sk = ikviewer.load_skeleton(sys.argv[1])
solver = ikviewer.IKSolver(sk, "lowerback", "rfingers")
pose = sk.rest_pose()
t2 = time.perf_counter()
solver.solve(pose, np.array([5.0, 15.0, 5.0]))
t3 = time.perf_counter()
solver.solve(pose, np.array([5.0, 15.0, 5.0]))
t4 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "first": t3 - t2, "second": t4 - t3}))
"""


def compile_times() -> list:
    asf = str(data_dir() / "skeleton.asf")
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold (empty numba cache)", "warm (cache filled by the cold run)"):
            out = subprocess.run(
                [sys.executable, "-c", _COLD, asf],
                env=env,
                check=True,
                capture_output=True,
                text=True,
                cwd=REPO,
            ).stdout
            r = json.loads(out.strip().splitlines()[-1])
            rows.append(
                [label, f"{r['import']:.2f}", f"{r['first']:.2f}", f"{r['second'] * 1e6:.0f}"]
            )
    return rows


# ----- main ------------------------------------------------------------------------------
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few targets, smoke run")
    ap.add_argument("--targets", type=int, default=None, help="targets per chain (200)")
    ap.add_argument(
        "--kept", action="store_true", help="only the kept solvers against the peers, in turns"
    )
    ap.add_argument("--old", metavar="CHECKOUT", help="--kept: also an older checkout's solver")
    ap.add_argument("--repeats", type=int, default=5, help="--kept: turns (5)")
    args = ap.parse_args(argv)
    n = args.targets or (20 if args.quick else 200)
    if args.kept:
        return kept_main(n, args)
    t_start = time.perf_counter()
    print(f"## bench_ik ({'quick' if args.quick else 'full'} run, {n} targets per chain)\n")
    print(f"Machine: {machine()}\n")
    print(
        f"Every solver stops at 1e-6 x chain length or {MAXIT} iterations; errors are "
        "re-measured with ikviewer's FK.\n"
    )
    pin = optional("pinocchio", "Pinocchio IK")
    pb = optional("pybullet", "pybullet IK")
    ikc = optional("ikpy.chain", "ikpy IK")
    summary = {}
    for case in cases(n):
        rows = []
        runs = [run_ikviewer(case, n)]
        loose = run_ikviewer(case, n, epsilon=SUCCESS * case.length)
        loose.solver = "ikviewer, stopping at 1e-3 x length"
        runs.append(loose)
        if pin is not None:
            runs.append(run_pinocchio(case, n, pin))
        if pb is not None:
            with contextlib.redirect_stdout(io.StringIO()):
                runs.append(run_pybullet(case, n, pb))
                if np.isfinite(case.sk.limits[case.columns]).any():
                    runs.append(run_pybullet(case, n, pb, use_limits=False))
        if ikc is not None:
            # ikpy costs tens of ms per solve: a subset keeps the run short
            k = case.columns.size
            m = min(n, 3 if args.quick else (50 if k <= 15 else 20 if k <= 30 else 10))
            runs.append(run_ikpy(case, m, ikc))
        rows = [row(r, case.length) for r in runs]
        summary[case.name] = {r.solver: r for r in runs}
        print(f"### {case.name}: {case.columns.size} dofs, chain length {case.length:.4g}\n")
        print(table(HEAD, rows))
        ikv = runs[0]
        med = np.median(ikv.times)

        def label(r):
            tag = (
                " [with limits]"
                if "null-space" in r.note
                else " [limits ignored]"
                if "limits ignored" in r.note
                else ""
            )
            return r.solver + tag

        ratios = [f"{label(r)}: {np.median(r.times) / med:.1f}x" for r in runs[2:]]
        if ratios:
            print("\nikviewer speed-up (peer median / ikviewer median): " + "; ".join(ratios))
        print()

    # step / epsilon on arm15
    arm = cases(n, only=("arm15",))[0]
    rows = []
    for step in (0.25, 0.5, 1.0):
        for eps in (1e-2, 1e-4, 1e-6):
            r = run_ikviewer(arm, n, step=step, epsilon=eps * arm.length, max_iterations=200)
            e = np.asarray(r.errors)
            rows.append(
                [
                    step,
                    f"{eps:g}",
                    f"{np.median(r.iters):.0f}",
                    fmt(np.median(r.times) * 1e6),
                    f"{100 * np.mean(e < eps * arm.length * (1 + 1e-9)):.1f}%",
                ]
            )
    print("### ikviewer on arm15: step and epsilon (epsilon x chain length, max 200 iterations)\n")
    print(table(["step", "epsilon", "iterations med", "solve us med", "success at epsilon"], rows))

    try:
        rows = overhead_rows(arm, n)
        print("\n### Where an ikviewer solve's time goes (arm15, us of thread CPU per call)\n")
        print(table(["part", "us"], rows))
    except Exception as exc:  # internals changed: not worth failing the run
        print(f"\nSKIP time breakdown: solver internals changed ({type(exc).__name__}: {exc})")

    print(
        f"\n### Kept solvers against the peers, taking turns (3 turns of {n} targets; "
        "thread CPU per solve; goals: pybullet >= 5x, Pinocchio >= 10x)\n"
    )
    print(table(KEPT_HEAD, kept_rows(n, pb, pin, repeats=3)))

    print("\n### ikviewer numba compile (subprocess; skeleton.asf lowerback->rfingers)\n")
    print(
        table(["cache", "import ikviewer s", "first solve s", "second solve us"], compile_times())
    )
    print(f"\n(total {time.perf_counter() - t_start:.0f} s)")


if __name__ == "__main__":
    main()
