"""Benchmark 3: full-body IK (pins, orientation goals, root free, limits) vs peers.

    python benchmarks/bench_fullbody.py [--quick] [--problems N] [--qp daqp] [--cpu K]
        [--case all|standard|independent]

The problem: CMU ``01.asf`` with start poses from ``01_01.amc`` (random frames, fixed
seed); both feet pinned (position and orientation, at their start-pose values); both hands
with position and orientation goals made by FK of a goal pose: the start pose with the
trunk and arms of another frame (clamped into the limits), so every goal is reachable with
the feet where they are; root free; limits on. A second case pushes the right hand's goal
two body heights away (out of reach). A third, independent set (issue 17) is made another
way: start poses straight from the take, so most leave the ASF limits, feet pinned there
(every solver then starts from that pose clamped into the limits: the feet must first come
back to their pins), and each hand's goal its start position moved by 0.15 x
height (normal per axis) with its start orientation turned by 1 to 2.5 rad about a random
axis: orientation goals far from the start, not all reachable.

Peers, on the URDF that ``urdf.skeleton_urdf`` generates (FK checked equal first), each
run the way its own docs and examples write the loop:

- pink (Pinocchio): one ``pink.Configuration`` made once and moved to each start pose with
  ``update(q)``; frame tasks made once (``set_target`` per problem); the pins as
  ``constraints=``; ``solve_ik`` with its default limits (configuration *and* velocity
  limits, as documented) and the QP solver of ``--qp``; ``integrate_inplace(v, dt=1)``.
- mink (MuJoCo, same URDF): one ``mink.Configuration`` kept and ``update(q)``-ed, tasks
  and ``[ConfigurationLimit]`` made once, pins as ``constraints=``, same QP solver.
- both stop as mink's examples do (``converge_ik``): after a step, every task's
  ``compute_error`` within ``tol x height`` (linear part) and ``tol`` rad (angular part),
  or 100 steps. Only ``solve_ik`` + ``integrate_inplace`` are timed: making the
  configuration, setting targets and the stopping check are not.
- a weighted damped least-squares loop on Pinocchio in numpy (pins weighted 1000): not a
  library's loop; its error check is part of its step and timed.

ikviewer: one ``BodySolver`` kept, ``solve(start, effectors, options)`` timed whole (its
checks, set-up and stopping test included), same tolerances, the pins given by value.

The contenders are interleaved: problem by problem, each solves it three times in a row,
the order of the contenders rotating: *after another solver* (the first solve, right after
another contender ran: caches cold for this one), *warm* (the same problem again, back to
back) and *after gc.collect()*. Wall time (``perf_counter``) and CPU time of the thread
(``process_time``: every thread of the process, so a peer's BLAS threads count too)
are reported side by side. A few untimed solves per contender come first
(imports, numba's cache, first-call dispatch). Errors, pin drift and limit violations are
re-measured with ikviewer's FK outside the timed part.
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import time
from dataclasses import dataclass, field
from importlib import metadata

import numpy as np
from _common import data_dir, fmt, machine, optional, table
from urdf import skeleton_urdf

import ikviewer as ik
from ikviewer.core.body import BodySolver
from ikviewer.core.effectors import Effector
from ikviewer.core.options import SolverOptions
from ikviewer.core.rotations import exp_rotation

MAXIT = 100
WARMUP = 3  # untimed solves per contender before the timed ones
PINS = ("lfoot", "rfoot")
HANDS = ("lhand", "rhand")
UPPER = ("lowerback", "upperback", "thorax", "lclavicle", "rclavicle", "lhumerus", "rhumerus")
UPPER += ("lradius", "rradius", "lwrist", "rwrist", "lhand", "rhand")
#: the timing conditions, in the order each problem is solved
COLD, WARM, GC = "after another solver", "warm", "after gc.collect()"
CONDITIONS = (WARM, COLD, GC)


@dataclass
class Run:
    solver: str
    wall: dict = field(default_factory=lambda: {c: [] for c in CONDITIONS})  # seconds
    cpu: dict = field(default_factory=lambda: {c: [] for c in CONDITIONS})  # seconds
    iters: list = field(default_factory=list)  # the quality lists: from the warm solve
    pos_err: list = field(default_factory=list)  # worst goal position error / height
    near_err: list = field(default_factory=list)  # worst error of the left hand / height
    rot_err: list = field(default_factory=list)  # worst goal orientation error, rad
    drift: list = field(default_factory=list)  # worst pin drift / height
    violations: int = 0
    failures: int = 0  # solves ended by the peer's QP failing


@dataclass
class Problem:
    start: np.ndarray
    pins: dict  # bone -> (p, R)
    goals: dict  # bone -> (p, R)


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


def independent_problems(sk, mo, n, seed):
    """The independent set (see the module docstring)."""
    rng = np.random.default_rng(seed)
    h = sk.height()
    out = []
    for _ in range(n):
        start = mo.pose(int(rng.integers(0, mo.n_frames)))
        f0 = ik.forward_kinematics(sk, start)
        start = np.clip(start, sk.limits[:, 0], sk.limits[:, 1])
        pins = {p: (f0.ends[sk.bone_index(p)], f0.rotations[sk.bone_index(p)]) for p in PINS}
        goals = {}
        for g in HANDS:
            b = sk.bone_index(g)
            axis = rng.normal(size=3)
            turn = exp_rotation(axis / np.linalg.norm(axis) * rng.uniform(1.0, 2.5))
            goals[g] = (f0.ends[b] + rng.normal(0.0, 0.15 * h, 3), turn @ f0.rotations[b])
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


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "?"


def _timed(fn, *args):
    """(result, wall s, CPU s) of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    c1, w1 = time.process_time(), time.perf_counter()
    return out, w1 - w0, c1 - c0


# ----- ikviewer -----------------------------------------------------------------------
class IkviewerContender:
    """ikviewer's ``BodySolver``, kept; one ``solve`` call timed whole."""

    def __init__(self, sk, tol):
        self.solver = BodySolver(sk, "free")
        h = sk.height()
        self.opts = SolverOptions(epsilon=tol * h, angle_epsilon=tol, max_iterations=MAXIT)
        self.name = "ikviewer BodySolver.solve (strict priorities)"
        self.short = "ikviewer"

    def prepare(self, pb: Problem) -> None:
        self.start = pb.start
        self.effs = [Effector.pin(b, p, r) for b, (p, r) in pb.pins.items()]
        self.effs += [Effector(b, p, r) for b, (p, r) in pb.goals.items()]

    def solve(self):
        res, wall, cpu = _timed(self.solver.solve, self.start, self.effs, self.opts)
        return wall, cpu, res.iterations, res.pose, False


# ----- peers: shared joint mapping and loop ------------------------------------------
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


def check_fk(sk, pose, mp, nq, fk_peer):
    """The peer's FK of the exported model equals ikviewer's (else the run is wrong)."""
    mine = ik.forward_kinematics(sk, pose)
    theirs = fk_peer(mp.to_q(pose, nq))
    worst = max(np.linalg.norm(theirs[b] - mine.ends[sk.bone_index(b)]) for b in theirs)
    if worst > 1e-9 * sk.height():
        raise SystemExit(f"FK of the exported model differs by {worst:.3g}")
    return worst


class QpPeer:
    """What pink and mink share: tasks made once, a configuration kept, the loop of
    their examples. Subclasses set ``conf``, ``pins``, ``goals`` (bone -> task),
    ``mp``, ``nq``, ``failure`` (the peer's no-solution exception) and ``step()``."""

    def __init__(self, sk, tol):
        self.tol_p, self.tol_r = tol * sk.height(), tol

    def prepare(self, pb: Problem) -> None:
        for tasks, src in ((self.pins, pb.pins), (self.goals, pb.goals)):
            for bone, (p, r) in src.items():
                tasks[bone].set_target(self.target(p, r))
        self.start = pb.start
        self.conf.update(self.mp.to_q(pb.start, self.nq))

    def converged(self) -> bool:
        """mink's ``converge_ik`` rule, over every task (untimed)."""
        for task in (*self.pins.values(), *self.goals.values()):
            e = task.compute_error(self.conf)
            if np.linalg.norm(e[:3]) > self.tol_p or np.linalg.norm(e[3:]) > self.tol_r:
                return False
        return True

    def solve(self):
        wall = cpu = 0.0
        it, failed = 0, False
        while it < MAXIT and not self.converged():
            w0, c0 = time.perf_counter(), time.process_time()
            try:
                self.step()
            except self.failure:  # the QP has no solution: this solve ends here
                failed = True
            cpu += time.process_time() - c0
            wall += time.perf_counter() - w0
            if failed:
                break
            it += 1
        return wall, cpu, it, self.mp.to_pose(np.asarray(self.conf.q), self.start), failed


class PinkContender(QpPeer):
    def __init__(self, sk, tol, probe, pin, pink, qp):
        super().__init__(sk, tol)
        ex = skeleton_urdf(sk)
        model = pin.buildModelFromXML(ex.xml)
        data = model.createData()
        self.mp = Mapping(ex, lambda j: model.joints[model.getJointId(j)].idx_q)
        self.nq = model.nq
        check_fk(sk, probe, self.mp, self.nq, _pin_fk(pin, model, data, ex))
        olen = 0.1 * sk.height()

        def task(bone):
            return pink.tasks.FrameTask(ex.tips[bone], position_cost=1.0, orientation_cost=olen)

        self.pins = {b: task(b) for b in PINS}
        self.goals = {b: task(b) for b in HANDS}
        self.pin_list, self.goal_list = list(self.pins.values()), list(self.goals.values())
        self.conf = pink.Configuration(model, data, pin.neutral(model))
        self.pin, self.pink, self.qp = pin, pink, qp
        self.failure = pink.exceptions.PinkError
        self.name = (
            f"pink {_version('pin-pink')} + {qp} {_version(qp)} (pins as constraints; "
            "default limits: configuration + velocity)"
        )
        self.short = f"pink {_version('pin-pink')}"

    def target(self, p, r):
        return self.pin.SE3(r, p)

    def step(self) -> None:
        conf = self.conf
        v = self.pink.solve_ik(conf, self.goal_list, 1.0, solver=self.qp, constraints=self.pin_list)
        conf.integrate_inplace(v, 1.0)


def _pin_fk(pin, model, data, ex):
    def fk(q):
        pin.framesForwardKinematics(model, data, q)
        return {b: data.oMf[model.getFrameId(t)].translation.copy() for b, t in ex.tips.items()}

    return fk


class MinkContender(QpPeer):
    def __init__(self, sk, tol, probe, mujoco, mink, qp):
        super().__init__(sk, tol)
        ex = skeleton_urdf(sk)
        xml = ex.xml.replace(
            '<robot name="skeleton">',
            '<robot name="skeleton">\n  <mujoco><compiler fusestatic="false"/></mujoco>',
        )
        model = mujoco.MjModel.from_xml_string(xml)
        self.mp = Mapping(ex, lambda j: int(model.joint(j).qposadr[0]))
        self.nq = model.nq

        def fk(q):
            data = mujoco.MjData(model)
            data.qpos[:] = q
            mujoco.mj_kinematics(model, data)
            return {b: data.body(t).xpos.copy() for b, t in ex.tips.items()}

        check_fk(sk, probe, self.mp, self.nq, fk)
        olen = 0.1 * sk.height()

        def task(bone):
            return mink.FrameTask(ex.tips[bone], "body", position_cost=1.0, orientation_cost=olen)

        self.pins = {b: task(b) for b in PINS}
        self.goals = {b: task(b) for b in HANDS}
        self.pin_list, self.goal_list = list(self.pins.values()), list(self.goals.values())
        self.limits = [mink.ConfigurationLimit(model)]
        self.conf = mink.Configuration(model)
        self.mink, self.qp = mink, qp
        self.failure = mink.exceptions.NoSolutionFound
        self.name = (
            f"mink {_version('mink')} (MuJoCo {_version('mujoco')}) + {qp} {_version(qp)} "
            "(pins as constraints; ConfigurationLimit)"
        )
        self.short = f"mink {_version('mink')}"

    def target(self, p, r):
        return self.mink.SE3.from_rotation_and_translation(self.mink.SO3.from_matrix(r), p)

    def step(self) -> None:
        conf = self.conf
        v = self.mink.solve_ik(
            conf, self.goal_list, 1.0, self.qp, limits=self.limits, constraints=self.pin_list
        )
        conf.integrate_inplace(v, 1.0)


class PinDlsContender:
    """A weighted damped least-squares loop on Pinocchio in numpy (pins weight 1000): not
    a library's loop; its error check is part of its step, so it is timed."""

    def __init__(self, sk, tol, pin):
        ex = skeleton_urdf(sk)
        self.pin, self.ex = pin, ex
        self.model = pin.buildModelFromXML(ex.xml)
        self.data = self.model.createData()
        self.mp = Mapping(ex, lambda j: self.model.joints[self.model.getJointId(j)].idx_q)
        self.lo = self.model.lowerPositionLimit.copy()
        self.hi = self.model.upperPositionLimit.copy()
        self.h, self.tol = sk.height(), tol
        self.name = "Pinocchio + numpy weighted DLS (pins weight 1000)"
        self.short = "Pinocchio + numpy weighted DLS"

    def prepare(self, pb: Problem) -> None:
        fid = self.model.getFrameId
        tips = self.ex.tips
        self.tasks = [(fid(tips[b]), p, r, 1000.0) for b, (p, r) in pb.pins.items()]
        self.tasks += [(fid(tips[b]), p, r, 1.0) for b, (p, r) in pb.goals.items()]
        self.start = pb.start
        self.q0 = self.mp.to_q(pb.start, self.model.nq)

    def solve(self):
        (q, it), wall, cpu = _timed(self._loop)
        return wall, cpu, it, self.mp.to_pose(q, self.start), False

    def _loop(self):
        pin, model, data = self.pin, self.model, self.data
        olen, lam2, tp = 0.1 * self.h, (1e-3 * self.h) ** 2, self.tol * self.h
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        q, it = self.q0.copy(), 0
        while True:
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            rows, jac, done = [], [], True
            for fid, p, r, w in self.tasks:
                x = data.oMf[fid]
                ep = p - x.translation
                er = pin.log3(r @ x.rotation.T)
                done = done and np.linalg.norm(ep) < tp and np.linalg.norm(er) < self.tol
                rows.append(w * np.r_[ep, olen * er])
                j = pin.getFrameJacobian(model, data, fid, frame)
                jac.append(w * np.r_[j[:3], olen * j[3:]])
            if done or it == MAXIT:
                return q, it
            e, jm = np.concatenate(rows), np.vstack(jac)
            dq = jm.T @ np.linalg.solve(jm @ jm.T + lam2 * np.eye(e.size), e)
            q = np.clip(q + dq, self.lo, self.hi)
            it += 1


# ----- the interleaved runs -----------------------------------------------------------
def run_case(sk, contenders, probs, cols) -> list[Run]:
    """Every contender on every problem, interleaved (see the module docstring)."""
    runs = [Run(c.name) for c in contenders]
    for c in contenders:  # untimed first calls
        for pb in probs[:WARMUP]:
            c.prepare(pb)
            c.solve()
    n = len(contenders)
    for k, pb in enumerate(probs):
        for j in [(k + i) % n for i in range(n)]:
            c, run = contenders[j], runs[j]
            for cond in (COLD, WARM, GC):
                c.prepare(pb)
                if cond == GC:
                    gc.collect()
                wall, cpu, iters, pose, failed = c.solve()
                run.wall[cond].append(wall)
                run.cpu[cond].append(cpu)
                if cond == WARM:
                    run.iters.append(iters)
                    run.failures += failed
                    measure(sk, pb, pose, run, cols)
    return runs


# ----- report -------------------------------------------------------------------------
QUALITY_HEAD = [
    "solver",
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
    "its med",
    "left hand within 1e-3",
    "worst pin drift x h",
    "limit violations",
    "QP failures",
]


def converged(run: Run, tol: float | None) -> np.ndarray:
    """Which solves reached ``tol`` (all of them when ``tol`` is None)."""
    pe, re = np.asarray(run.pos_err), np.asarray(run.rot_err)
    if tol is None:
        return np.ones(pe.size, bool)
    return (pe < tol) & (re < tol)


def quality_row(run: Run) -> list:
    ok3, ok6 = converged(run, 1e-3), converged(run, 1e-6)
    return [
        run.solver,
        f"{np.median(run.iters):.0f}",
        f"{np.percentile(run.iters, 95):.0f}",
        f"{100 * ok3.mean():.0f}%",
        f"{100 * ok6.mean():.0f}%",
        f"{max(run.drift):.1e}",
        str(run.violations),
        str(run.failures),
    ]


def far_row(run: Run) -> list:
    return [
        run.solver,
        f"{np.median(run.iters):.0f}",
        f"{100 * np.mean(np.asarray(run.near_err) < 1e-3):.0f}%",
        f"{max(run.drift):.1e}",
        str(run.violations),
        str(run.failures),
    ]


def _us(values, ok) -> np.ndarray:
    v = np.asarray(values)[ok] * 1e6
    return v if v.size else np.array([np.nan])


def time_table(runs: list[Run], tol: float | None) -> str:
    """Wall median / p95 and CPU median per (converged) solve, us, per condition."""
    head = ["solver"]
    for cond in CONDITIONS:
        head += [f"{cond}: wall med / p95", "CPU med"]
    rows = []
    for run in runs:
        ok = converged(run, tol)
        row = [run.solver.split(" (")[0]]
        for cond in CONDITIONS:
            w, c = _us(run.wall[cond], ok), _us(run.cpu[cond], ok)
            row += [f"{fmt(float(np.median(w)))} / {fmt(float(np.percentile(w, 95)))}"]
            row += [fmt(float(np.median(c)))]
        rows.append(row)
    return table(head, rows)


def ratio_lines(runs: list[Run], contenders, tol: float | None) -> list[str]:
    """Peer median / ikviewer median, wall and CPU, for each condition."""
    base = runs[0]
    ok0 = converged(base, tol)
    out = []
    for cond in CONDITIONS:
        parts = []
        bw = np.median(_us(base.wall[cond], ok0))
        bc = np.median(_us(base.cpu[cond], ok0))
        for run, c in zip(runs[1:], contenders[1:], strict=True):
            ok = converged(run, tol)
            w = np.median(_us(run.wall[cond], ok)) / bw
            cp = np.median(_us(run.cpu[cond], ok)) / bc
            parts.append(f"{c.short}: {w:.1f}x (CPU {cp:.1f}x)")
        what = "converged solve" if tol is not None else "solve"
        out.append(f"median time per {what}, peer / ikviewer, {cond}: " + "; ".join(parts))
    return out


def contenders_for(sk, tol, probe, mods, qp) -> list:
    """ikviewer first (the ratios' base), then the peers that import; ``probe``: the pose
    their FK is checked on."""
    pin, pink, mujoco, mink = mods
    out = [IkviewerContender(sk, tol)]
    if pin is not None and pink is not None:
        out.append(PinkContender(sk, tol, probe, pin, pink, qp))
    if mujoco is not None and mink is not None:
        out.append(MinkContender(sk, tol, probe, mujoco, mink, qp))
    if pin is not None:
        out.append(PinDlsContender(sk, tol, pin))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few problems, smoke run")
    ap.add_argument("--problems", type=int, default=None, help="problems per case (50)")
    ap.add_argument("--qp", default="daqp", help="the peers' QP solver (qpsolvers name)")
    ap.add_argument("--cpu", type=int, default=None, help="pin the process to this core")
    ap.add_argument(
        "--case",
        choices=("all", "standard", "independent"),
        default="all",
        help="cases run (standard: the reachable set at 1e-3 alone)",
    )
    args = ap.parse_args(argv)
    if args.cpu is not None:
        os.sched_setaffinity(0, {args.cpu})
    n = args.problems or (5 if args.quick else 50)
    d = data_dir()
    sk = ik.load_skeleton(d / "01.asf")
    mo = ik.load_motion(d / "01_01.amc", sk)
    cols = BodySolver(sk, "free").columns_for([sk.bone_index(b) for b in PINS + HANDS])
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    pinned = f"; pinned to core {args.cpu}" if args.cpu is not None else ""
    print(f"## bench_fullbody ({n} problems per case)\n\nMachine: {machine()}; load {load}")
    print(f"{pinned}\n" if pinned else "")
    mods = (
        optional("pinocchio", "Pinocchio"),
        optional("pink", "pink"),
        optional("mujoco", "MuJoCo"),
        optional("mink", "mink"),
    )
    cases = [(False, 1e-3, None), (False, 1e-6, None), (True, 1e-3, None)]
    cases.append((False, 1e-3, "independent"))
    if args.case == "independent":
        cases = cases[-1:]
    elif args.case == "standard":
        cases = cases[:1]
    for far, tol, other in cases:
        if other:
            probs = independent_problems(sk, mo, n, seed=17)
        else:
            probs = problems(sk, mo, n, seed=11, far=far)
        contenders = contenders_for(sk, tol, probs[0].start, mods, args.qp)
        runs = run_case(sk, contenders, probs, cols)
        what = "right hand two heights out of reach" if far else "all goals reachable"
        if other:
            what = (
                "independent set: starts outside the limits, hands' orientation goals "
                "1-2.5 rad from the start"
            )
        print(f"### 4 effectors, {what}, stopping at {tol:g} x height and {tol:g} rad\n")
        print(
            table(
                FAR_HEAD if far else QUALITY_HEAD,
                [(far_row if far else quality_row)(r) for r in runs],
            )
        )
        timed = None if far else tol
        print(f"\nus per {'solve' if far else 'converged solve'}:\n")
        print(time_table(runs, timed))
        print("\n" + "\n".join(ratio_lines(runs, contenders, timed)) + "\n")
    print(f"load average at the end: {', '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
