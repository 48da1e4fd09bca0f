"""Benchmark 3: full-body IK (pins, orientation goals, root free, limits) vs peers.

    python benchmarks/bench_fullbody.py [--quick] [--problems N]

The problem: CMU ``01.asf`` with start poses from ``01_01.amc`` (random frames, fixed
seed); both feet pinned (position and orientation, at their start-pose values); both hands
with position and orientation goals made by FK of a goal pose: the start pose with the
trunk and arms of another frame (clamped into the limits), so every goal is reachable with
the feet where they are; root free; limits on. A second case pushes the right hand's goal
two body heights away (out of reach).

Peers, on the URDF that ``urdf.skeleton_urdf`` generates (FK checked equal first): pink
(Pinocchio; the pins as QP equality constraints, the hands as frame tasks, solver daqp),
mink (MuJoCo, loading the same URDF; pins as constraints, daqp) and a weighted damped
least-squares loop on Pinocchio in numpy (pins weighted 1000). Each runs full steps (dt =
1) from the same start pose and stops on the same rule as ikviewer: every effector within
``tol x height`` and ``tol`` radians, or 100 iterations. Every solver goes over the
problems twice and the second pass is timed (steady state for all). Errors, pin drift and limit
violations are re-measured with ikviewer's FK outside the timed part.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np
from _common import data_dir, fmt, machine, optional, table
from urdf import skeleton_urdf

import ikviewer as ik
from ikviewer.core.body import BodySolver
from ikviewer.core.effectors import Effector
from ikviewer.core.options import SolverOptions

MAXIT = 100
PINS = ("lfoot", "rfoot")
HANDS = ("lhand", "rhand")
UPPER = ("lowerback", "upperback", "thorax", "lclavicle", "rclavicle", "lhumerus", "rhumerus")
UPPER += ("lradius", "rradius", "lwrist", "rwrist", "lhand", "rhand")


@dataclass
class Problem:
    start: np.ndarray
    pins: dict  # bone -> (p, R)
    goals: dict  # bone -> (p, R)


@dataclass
class Run:
    solver: str
    times: list = field(default_factory=list)
    iters: list = field(default_factory=list)
    pos_err: list = field(default_factory=list)  # worst goal position error / height
    near_err: list = field(default_factory=list)  # worst error of the left hand / height
    rot_err: list = field(default_factory=list)  # worst goal orientation error, rad
    drift: list = field(default_factory=list)  # worst pin drift / height
    violations: int = 0
    failures: int = 0  # solves ended by the peer's QP failing
    note: str = ""


def problems(sk, mo, n, seed, far=False):
    rng = np.random.default_rng(seed)
    h = sk.height()
    lim = sk.limits
    out = []
    for _ in range(n):
        a, b = (int(x) for x in rng.integers(0, mo.n_frames, 2))
        start = np.clip(mo.pose(a), lim[:, 0], lim[:, 1])
        goal = start.copy()
        for bone in UPPER:
            sl = sk.dof_slice(bone)
            goal[sl] = np.clip(mo.pose(b)[sl], lim[sl, 0], lim[sl, 1])
        f0, f1 = ik.forward_kinematics(sk, start), ik.forward_kinematics(sk, goal)
        pins = {p: (f0.ends[sk.bone_index(p)], f0.rotations[sk.bone_index(p)]) for p in PINS}
        goals = {g: (f1.ends[sk.bone_index(g)], f1.rotations[sk.bone_index(g)]) for g in HANDS}
        if far:
            p, r = goals["rhand"]
            goals["rhand"] = (p + np.array([2.0 * h, 0.0, 0.0]), r)
        out.append(Problem(start, pins, goals))
    return out


def measure(sk, pb: Problem, pose, run: Run, cols):
    """Errors of a final pose with ikviewer's FK (outside the timed part)."""
    h = sk.height()
    fk = ik.forward_kinematics(sk, pose)
    pe = re = dr = 0.0
    for bone, (p, r) in pb.goals.items():
        b = sk.bone_index(bone)
        pe = max(pe, np.linalg.norm(fk.ends[b] - p) / h)
        re = max(re, _angle(r @ fk.rotations[b].T))
    for bone, (p, r) in pb.pins.items():
        b = sk.bone_index(bone)
        dr = max(dr, np.linalg.norm(fk.ends[b] - p) / h, _angle(r @ fk.rotations[b].T))
    b = sk.bone_index("lhand")
    p, r = pb.goals["lhand"]
    run.near_err.append(max(np.linalg.norm(fk.ends[b] - p) / h, _angle(r @ fk.rotations[b].T)))
    run.pos_err.append(pe)
    run.rot_err.append(re)
    run.drift.append(dr)
    lim = sk.limits[cols]
    q = pose[cols]
    run.violations += int(np.sum((q < lim[:, 0] - 1e-9) | (q > lim[:, 1] + 1e-9)))


def _angle(r) -> float:
    """The angle of a rotation matrix, accurate near 0 (atan2 of sine and cosine)."""
    s = 0.5 * math.sqrt(
        (r[2, 1] - r[1, 2]) ** 2 + (r[0, 2] - r[2, 0]) ** 2 + (r[1, 0] - r[0, 1]) ** 2
    )
    return math.atan2(s, (np.trace(r) - 1) / 2)


# ----- ikviewer -----------------------------------------------------------------------
def run_ikviewer(sk, probs, tol, cols) -> Run:
    solver = BodySolver(sk, "free")
    h = sk.height()
    opts = SolverOptions(epsilon=tol * h, angle_epsilon=tol, max_iterations=MAXIT)
    run = Run("ikviewer solve_body (strict priorities)")

    def effs(pb):
        e = [Effector.pin(b) for b in pb.pins]
        return e + [Effector(b, p, r) for b, (p, r) in pb.goals.items()]

    solver.solve(probs[0].start, effs(probs[0]), opts)  # compile / load the cache
    for pb in probs:
        e = effs(pb)
        t0 = time.perf_counter()
        res = solver.solve(pb.start, e, opts)
        run.times.append(time.perf_counter() - t0)
        run.iters.append(res.iterations)
        measure(sk, pb, res.pose, run, cols)
    return run


# ----- peers: shared joint mapping ----------------------------------------------------
class Mapping:
    """ikviewer pose <-> a peer's joint vector, by URDF joint name."""

    def __init__(self, ex, index_of):
        self.dofs = np.array(sorted(ex.dof_joints))
        self.qi = np.array([index_of(ex.dof_joints[d]) for d in self.dofs])

    def to_q(self, pose, nq):
        q = np.zeros(nq)
        q[self.qi] = pose[self.dofs]
        return q

    def to_pose(self, q, start):
        pose = start.copy()
        pose[self.dofs] = q[self.qi]
        return pose


def _done(errs, tol_p, tol_r):
    return all(pe < tol_p and re < tol_r for pe, re in errs)


def run_pink(sk, probs, tol, cols, pin, pink) -> Run:
    ex = skeleton_urdf(sk)
    model = pin.buildModelFromXML(ex.xml)
    data = model.createData()
    mp = Mapping(ex, lambda j: model.joints[model.getJointId(j)].idx_q)
    h = sk.height()
    olen = 0.1 * h
    check_fk(sk, probs[0].start, mp, model.nq, _pin_fk(pin, model, data, ex))
    run = Run("pink 4.4 (QP, daqp; pins as equality constraints)")
    for pb in probs:
        pins, goals = [], []
        for bone, (p, r) in pb.pins.items():
            t = pink.tasks.FrameTask(ex.tips[bone], position_cost=1.0, orientation_cost=olen)
            t.set_target(pin.SE3(r, p))
            pins.append(t)
        for bone, (p, r) in pb.goals.items():
            t = pink.tasks.FrameTask(ex.tips[bone], position_cost=1.0, orientation_cost=olen)
            t.set_target(pin.SE3(r, p))
            goals.append(t)
        q = mp.to_q(pb.start, model.nq)
        t0 = time.perf_counter()
        conf = pink.Configuration(model, data, q)
        it = 0
        while it < MAXIT:
            errs = [_se3_err(pin, conf.get_transform_frame_to_world(t.frame), t) for t in goals]
            errs += [_se3_err(pin, conf.get_transform_frame_to_world(t.frame), t) for t in pins]
            if _done(errs, tol * h, tol):
                break
            try:
                v = pink.solve_ik(conf, goals, 1.0, solver="daqp", constraints=pins)
            except Exception:  # noqa: BLE001 - the QP failed: this solve ends here
                run.failures += 1
                break
            conf.integrate_inplace(v, 1.0)
            it += 1
        run.times.append(time.perf_counter() - t0)
        run.iters.append(it)
        measure(sk, pb, mp.to_pose(conf.q, pb.start), run, cols)
    return run


def _se3_err(pin, placement, task):
    tgt = task.transform_target_to_world
    pe = float(np.linalg.norm(placement.translation - tgt.translation))
    re = float(np.linalg.norm(pin.log3(tgt.rotation @ placement.rotation.T)))
    return pe, re


def _pin_fk(pin, model, data, ex):
    def fk(q):
        pin.framesForwardKinematics(model, data, q)
        return {b: data.oMf[model.getFrameId(t)].translation.copy() for b, t in ex.tips.items()}

    return fk


def check_fk(sk, pose, mp, nq, fk_peer):
    """The peer's FK of the exported model equals ikviewer's (else the run is wrong)."""
    mine = ik.forward_kinematics(sk, pose)
    theirs = fk_peer(mp.to_q(pose, nq))
    worst = max(np.linalg.norm(theirs[b] - mine.ends[sk.bone_index(b)]) for b in theirs)
    if worst > 1e-9 * sk.height():
        raise SystemExit(f"FK of the exported model differs by {worst:.3g}")
    return worst


def run_mink(sk, probs, tol, cols, mujoco, mink) -> Run:
    ex = skeleton_urdf(sk)
    xml = ex.xml.replace(
        '<robot name="skeleton">',
        '<robot name="skeleton">\n  <mujoco><compiler fusestatic="false"/></mujoco>',
    )
    model = mujoco.MjModel.from_xml_string(xml)
    mp = Mapping(ex, lambda j: int(model.joint(j).qposadr[0]))
    h = sk.height()
    olen = 0.1 * h

    def fk(q):
        data = mujoco.MjData(model)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        return {b: data.body(t).xpos.copy() for b, t in ex.tips.items()}

    check_fk(sk, probs[0].start, mp, model.nq, fk)
    limits = [mink.ConfigurationLimit(model)]
    run = Run("mink 1.3 (QP, daqp; pins as equality constraints)")
    for pb in probs:
        pins, goals = [], []
        for group, src in ((pins, pb.pins), (goals, pb.goals)):
            for bone, (p, r) in src.items():
                t = mink.FrameTask(ex.tips[bone], "body", position_cost=1.0, orientation_cost=olen)
                t.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r), p))
                group.append((t, p, r, ex.tips[bone]))
        q = mp.to_q(pb.start, model.nq)
        t0 = time.perf_counter()
        conf = mink.Configuration(model, q)
        it = 0
        while it < MAXIT:
            errs = []
            for _t, p, r, body in goals + pins:
                x = conf.data.body(body)
                errs.append(
                    (
                        float(np.linalg.norm(x.xpos - p)),
                        _angle(r @ x.xmat.reshape(3, 3).T),
                    )
                )
            if _done(errs, tol * h, tol):
                break
            try:
                v = mink.solve_ik(
                    conf,
                    [g[0] for g in goals],
                    1.0,
                    solver="daqp",
                    limits=limits,
                    constraints=[p[0] for p in pins],
                )
            except mink.exceptions.NoSolutionFound:  # the QP failed: this solve ends here
                run.failures += 1
                break
            conf.integrate_inplace(v, 1.0)
            it += 1
        run.times.append(time.perf_counter() - t0)
        run.iters.append(it)
        measure(sk, pb, mp.to_pose(conf.q, pb.start), run, cols)
    return run


def run_pin_dls(sk, probs, tol, cols, pin) -> Run:
    ex = skeleton_urdf(sk)
    model = pin.buildModelFromXML(ex.xml)
    data = model.createData()
    mp = Mapping(ex, lambda j: model.joints[model.getJointId(j)].idx_q)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    h = sk.height()
    olen = 0.1 * h
    lam2 = (1e-3 * h) ** 2
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    run = Run("Pinocchio + numpy weighted DLS (pins weight 1000)")
    for pb in probs:
        tasks = [(model.getFrameId(ex.tips[b]), p, r, 1000.0) for b, (p, r) in pb.pins.items()]
        tasks += [(model.getFrameId(ex.tips[b]), p, r, 1.0) for b, (p, r) in pb.goals.items()]
        q = mp.to_q(pb.start, model.nq)
        t0 = time.perf_counter()
        it = 0
        while True:
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            rows, jac, errs = [], [], []
            for fid, p, r, w in tasks:
                x = data.oMf[fid]
                ep = p - x.translation
                er = pin.log3(r @ x.rotation.T)
                errs.append((float(np.linalg.norm(ep)), float(np.linalg.norm(er))))
                rows.append(w * np.r_[ep, olen * er])
                j = pin.getFrameJacobian(model, data, fid, frame)
                jac.append(w * np.r_[j[:3], olen * j[3:]])
            if _done(errs, tol * h, tol) or it == MAXIT:
                break
            e, jm = np.concatenate(rows), np.vstack(jac)
            q = np.clip(q + jm.T @ np.linalg.solve(jm @ jm.T + lam2 * np.eye(e.size), e), lo, hi)
            it += 1
        run.times.append(time.perf_counter() - t0)
        run.iters.append(it)
        measure(sk, pb, mp.to_pose(q, pb.start), run, cols)
    return run


# ----- report -------------------------------------------------------------------------
HEAD = [
    "solver",
    "med us/converged",
    "p95 us/converged",
    "its med",
    "its p95",
    "success 1e-3",
    "success 1e-6",
    "worst pin drift x h",
    "limit violations",
    "QP failures",
]


FAR_HEAD = [
    "solver",
    "med us/solve",
    "p95 us/solve",
    "its med",
    "left hand within 1e-3",
    "worst pin drift x h",
    "limit violations",
    "QP failures",
]


def far_row(run: Run) -> list:
    t = np.asarray(run.times) * 1e6
    return [
        run.solver,
        fmt(float(np.median(t))),
        fmt(float(np.percentile(t, 95))),
        f"{np.median(run.iters):.0f}",
        f"{100 * np.mean(np.asarray(run.near_err) < 1e-3):.0f}%",
        f"{max(run.drift):.1e}",
        str(run.violations),
        str(run.failures),
    ]


def row(run: Run, tol: float) -> list:
    pe, re = np.asarray(run.pos_err), np.asarray(run.rot_err)
    ok3 = (pe < 1e-3) & (re < 1e-3)
    ok6 = (pe < 1e-6) & (re < 1e-6)
    ok = ok3 if tol >= 1e-3 else ok6
    t = np.asarray(run.times)[ok] * 1e6 if ok.any() else np.array([np.nan])
    return [
        run.solver,
        fmt(float(np.median(t))),
        fmt(float(np.percentile(t, 95))),
        f"{np.median(run.iters):.0f}",
        f"{np.percentile(run.iters, 95):.0f}",
        f"{100 * ok3.mean():.0f}%",
        f"{100 * ok6.mean():.0f}%",
        f"{max(run.drift):.1e}",
        str(run.violations),
        str(run.failures),
    ]


def _second(runner, *args) -> Run:
    """The Run of runner's second pass over the same problems (the first warms up)."""
    runner(*args)
    return runner(*args)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few problems, smoke run")
    ap.add_argument("--problems", type=int, default=None, help="problems per case (50)")
    args = ap.parse_args(argv)
    n = args.problems or (5 if args.quick else 50)
    d = data_dir()
    sk = ik.load_skeleton(d / "01.asf")
    mo = ik.load_motion(d / "01_01.amc", sk)
    cols = BodySolver(sk, "free").columns_for([sk.bone_index(b) for b in PINS + HANDS])
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"## bench_fullbody ({n} problems per case)\n\nMachine: {machine()}; load {load}\n")
    pin = optional("pinocchio", "Pinocchio")
    pink = optional("pink", "pink")
    mink = optional("mink", "mink")
    mujoco = optional("mujoco", "MuJoCo")
    for far, tol in ((False, 1e-3), (False, 1e-6), (True, 1e-3)):
        probs = problems(sk, mo, n, seed=11, far=far)
        # every solver runs the problems twice and keeps the second pass: steady state
        # (warm caches and dispatch) for all, as the viewer calls the solver every frame
        runs = [_second(run_ikviewer, sk, probs, tol, cols)]
        if pin is not None and pink is not None:
            runs.append(_second(run_pink, sk, probs, tol, cols, pin, pink))
        if mujoco is not None and mink is not None:
            runs.append(_second(run_mink, sk, probs, tol, cols, mujoco, mink))
        if pin is not None:
            runs.append(_second(run_pin_dls, sk, probs, tol, cols, pin))
        what = "right hand two heights out of reach" if far else "all goals reachable"
        print(f"### 4 effectors, {what}, stopping at {tol:g} x height and {tol:g} rad\n")
        if far:
            print(table(FAR_HEAD, [far_row(r) for r in runs]))
        else:
            print(table(HEAD, [row(r, tol) for r in runs]))
        if not far:
            base = np.median(runs[0].times)
            ratios = [
                f"{r.solver.split(' (')[0]}: {np.median(r.times) / base:.1f}x" for r in runs[1:]
            ]
            print("\nmedian time per solve, peer / ikviewer: " + "; ".join(ratios))
        print()


if __name__ == "__main__":
    main()
