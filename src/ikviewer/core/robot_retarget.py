"""A human take retargeted onto a robot (``docs/robots.md``).

1. The map: source bones -> robot bodies (the bone-map JSON format of the rig-to-rig
   retargeting; presets for the G1 from CMU ASF and common BVH names). Each mapped body
   has a role by its name (pelvis, torso, head, hips, knees, feet, toes, shoulders, elbows,
   hands); a source bone's *start* (its joint) corresponds to the body's origin.
2. The goals, frame by frame, in the robot's world (y up, metres): the source turned to
   face the robot's way, every offset scaled per limb by the ratio of the robot's to the
   human's segment lengths (legs, trunk, arms); the pelvis (position and orientation), the
   torso (orientation), the feet (position and orientation), the hands, elbows, knees and
   the head (positions). Orientations follow the source bones' turns from their rest pose.
3. The source's foot contacts (``core/clip/contacts.py``) pin the feet flat on the floor
   (yaw only, soles at height 0), held where the contact's goals are on average; the goals
   blend into and out of the pins over ``blend`` seconds.
4. The first frame solved from the rest pose with the full-body solver
   (:class:`~ikviewer.core.body.BodySolver`, root free, up to 800 iterations); then the
   clip solve's compiled frame loop (``core/clip/_frames.py``, the same IK engine): one
   solve a frame of ``iterations`` iterations from the previous frame's solution, pins
   exact, joint limits hard, and the per-frame velocity limit a hard bound inside the
   solve (a pin is never traded for a clamp after it).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .body import BodySolver
from .clip.contacts import detect_contacts
from .defaults import DEFAULT_FRAME_RATE
from .effectors import Effector
from .fk import forward_kinematics
from .lexer import read_bytes
from .options import SolverOptions
from .retarget.bonemap import MAX_MAP_BYTES
from .robot import Robot
from .skeleton import Motion, Skeleton

PRESET_DIR = Path(__file__).parent / "robot_presets"
ROLES = ("pelvis", "torso", "head", "hip", "knee", "foot", "toe", "shoulder", "elbow", "hand")
_KEYWORDS = {
    "pelvis": ("pelvis", "base", "hips"),
    "torso": ("torso", "chest", "waist_pitch"),
    "head": ("head",),
    "hip": ("hip_pitch", "hip"),
    "knee": ("knee",),
    "foot": ("ankle_roll", "ankle", "foot"),
    "toe": ("toe",),
    "shoulder": ("shoulder_pitch", "shoulder"),
    "elbow": ("elbow",),
    "hand": ("wrist_roll", "wrist", "hand"),
}


@dataclass(frozen=True)
class RobotRetargetOptions:
    """How a take is put onto a robot.

    - ``frame_rate``: of the take when the motion does not say (frames per second)
    - ``max_speed``: the per-frame velocity limit, radians per second for every joint
    - ``blend``: seconds over which the feet's goals blend into and out of a contact's pin
    - ``iterations``: IK iterations per frame, from the previous frame's solution (the
      first frame, from the rest pose, gets up to 800)
    - ``epsilon``: metres; a frame's goals count as reached within it
    """

    frame_rate: float | None = None
    max_speed: float = 20.0
    blend: float = 0.15
    iterations: int = 3
    epsilon: float = 1e-4


@dataclass
class RobotRetargetResult:
    """The robot's ``motion`` (on ``robot.skeleton``), its ``qpos`` (F, nq) and the
    ``report`` (dict; see docs/robots.md)."""

    motion: Motion
    qpos: np.ndarray
    report: dict
    contacts: list = field(default_factory=list)


def body_role(name: str) -> tuple[str | None, str]:
    """(role, side) of a robot body by its name: side "l", "r" or ""."""
    low = name.lower()
    side = "l" if low.startswith(("left", "l_")) else "r" if low.startswith(("right", "r_")) else ""
    for role in ROLES:
        if any(k in low for k in _KEYWORDS[role]):
            return role, side
    return None, side


def load_robot_map(path: str | Path) -> dict[str, str]:
    """{source bone: robot body} from a bone-map JSON file (``{"map": {...}}``)."""
    try:
        doc = json.loads(read_bytes(path, MAX_MAP_BYTES).decode("utf-8"))
    except (OSError, ValueError, RecursionError) as e:
        raise InputError(
            f"{path}: cannot read the bone map: {getattr(e, 'strerror', None) or e}"
        ) from None
    m = doc.get("map") if isinstance(doc, dict) else None
    if not isinstance(m, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in m.items()
    ):
        raise InputError(f'{path}: a bone map needs "map": {{source bone: robot body}}')
    return dict(m)


def preset_map(source: Skeleton, robot: Robot) -> dict[str, str]:
    """The first preset in ``robot_presets/`` whose source bones the skeleton has and whose
    bodies the robot has (most bones matched)."""
    names = {n.lower() for n in source.names}
    best: dict[str, str] = {}
    for p in sorted(PRESET_DIR.glob("*.json")):
        m = load_robot_map(p)
        hit = {s: t for s, t in m.items() if s.lower() in names and t in robot.body_names}
        if len(hit) > len(best):
            best = hit
    if not best:
        raise InputError("no robot bone-map preset fits this skeleton and robot: give --map")
    return best


@dataclass
class _Task:
    role: str
    side: str
    body: int
    src: int  # source bone index


def _tasks(source: Skeleton, robot: Robot, mapping: dict[str, str]) -> dict[str, _Task]:
    out: dict[str, _Task] = {}
    for s, t in mapping.items():
        b = robot.body_index(t)
        role, side = body_role(robot.body_names[b])
        if b == 0:
            role, side = "pelvis", ""
        if role is None:
            raise InputError(f"robot body {t!r} has no role (pelvis, torso, foot, hand...)")
        out[side + role] = _Task(role, side, b, source.bone_index(s))
    for need in ("pelvis", "lfoot", "rfoot"):
        if need not in out:
            raise InputError(f"the bone map must drive the robot's {need}")
    return out


def _facing(tasks, s_start, r_origin) -> np.ndarray:
    """The turn about y taking the source's left (right hip -> left hip) onto the robot's."""

    def left(p):
        for a, b in (("lhip", "rhip"), ("lshoulder", "rshoulder"), ("lfoot", "rfoot")):
            if a in tasks and b in tasks:
                return p(tasks[a]) - p(tasks[b])
        raise InputError("the bone map needs a left and a right hip, shoulder or foot")

    ls, lr = left(lambda t: s_start[t.src]), left(lambda t: r_origin[t.body])
    ang = np.arctan2(ls[0], ls[2]) - np.arctan2(lr[0], lr[2])
    c, s = np.cos(ang), np.sin(ang)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def facing_turn(source: Skeleton, robot: Robot, bone_map: dict[str, str]) -> np.ndarray:
    """(3, 3) the turn about the vertical that :func:`retarget_to_robot` gives the source
    to face the robot's way (its goals are the source's positions turned by it)."""
    tasks = _tasks(source, robot, bone_map)
    rest_s = forward_kinematics(source, source.rest_pose())
    fk_r = forward_kinematics(robot.skeleton, robot.skeleton.rest_pose())
    return _facing(tasks, rest_s.starts, robot.body_frames(fk_r.rotations, fk_r.starts)[1])


def _chain(tasks, names, points_s, points_r) -> float:
    """Ratio robot / source of the summed segment lengths along the named tasks."""
    got = [n for n in names if n in tasks]
    if len(got) < 2:
        return np.nan
    pairs = list(zip(got[:-1], got[1:], strict=True))
    ls = sum(np.linalg.norm(points_s(tasks[a]) - points_s(tasks[b])) for a, b in pairs)
    lr = sum(np.linalg.norm(points_r(tasks[a]) - points_r(tasks[b])) for a, b in pairs)
    return lr / ls if ls > 0 else np.nan


def _sole_height(robot: Robot, body: int) -> float:
    """Height of ``body``'s origin above the lowest point of its geoms in the rest pose
    (the sole under the ankle), metres; 0 without geoms."""
    from .stl import load_stl

    sk = robot.skeleton
    fk = forward_kinematics(sk, sk.rest_pose())
    w, o = robot.body_frames(fk.rotations, fk.starts)
    low = None
    for g in robot.tree.bodies[body].geoms:
        if g.kind == "mesh":
            try:
                pts = load_stl(g.mesh).reshape(-1, 3).astype(np.float64) * g.scale
            except Exception:  # noqa: BLE001 - a missing mesh just does not count
                continue
        else:
            r = g.size[0] if g.kind != "box" else float(np.linalg.norm(g.size))
            pts = np.array([[0.0, 0.0, 0.0]]) + np.array([[0.0, 0.0, -r]])
        world = (pts @ g.rot.T + g.pos) @ w[body].T + o[body]
        y = float(world[:, 1].min())
        low = y if low is None else min(low, y)
    return 0.0 if low is None else float(o[body][1] - low)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True))


def _yaw_only(r: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """The rest rotation turned about y so its forward (x) axis heads as ``r``'s does."""
    f, f0 = r[..., :, 0], rest[:, 0]
    a = np.arctan2(-f[..., 2], f[..., 0]) - np.arctan2(-f0[2], f0[0])
    c, s = np.cos(a), np.sin(a)
    ry = np.zeros(a.shape + (3, 3))
    ry[..., 0, 0] = ry[..., 2, 2] = c
    ry[..., 0, 2], ry[..., 2, 0], ry[..., 1, 1] = s, -s, 1.0
    return ry @ rest


class _Goals:
    """The robot's goals over the take: positions (F, 3) and orientations (F, 3, 3) per
    task, the feet's contact masks and pins."""

    def __init__(self, source, values, robot: Robot, tasks, rate, o: RobotRetargetOptions):
        self.robot, self.tasks, self.rate = robot, tasks, rate
        sk = robot.skeleton
        rest_s = forward_kinematics(source, source.rest_pose())
        fk_r = forward_kinematics(sk, sk.rest_pose())
        self.rest_w, rest_o = robot.body_frames(fk_r.rotations, fk_r.starts)
        turn = _facing(tasks, rest_s.starts, rest_o)
        ps, pr = (lambda t: rest_s.starts[t.src]), (lambda t: rest_o[t.body])
        legs = [_chain(tasks, [f"{s}hip", f"{s}knee", f"{s}foot"], ps, pr) for s in "lr"]
        leg = float(np.nanmean(legs)) if not np.all(np.isnan(legs)) else np.nan
        if np.isnan(leg):
            leg = _chain(tasks, ["pelvis", "lfoot"], ps, pr)
        arms = [_chain(tasks, [f"{s}shoulder", f"{s}elbow", f"{s}hand"], ps, pr) for s in "lr"]
        arm = float(np.nanmean(arms)) if not np.all(np.isnan(arms)) else leg
        trunk = _chain(tasks, ["pelvis", "lshoulder"], ps, pr)
        self.scales = {"leg": leg, "arm": arm, "trunk": leg if np.isnan(trunk) else trunk}
        fk = forward_kinematics(source, values)
        self.fk = fk
        n = values.shape[0]
        self.n = n
        self.contacts = self._contacts(source, fk, rate)
        starts = fk.starts @ turn.T  # the source turned to face the robot's way
        feet = [tasks[f"{s}foot"] for s in "lr"]
        planted = [starts[m, t.src, 1] for t, m in zip(feet, self.masks, strict=True) if m.any()]
        h_s = (
            float(np.median(np.concatenate(planted)))
            if planted
            else float(starts[:, [t.src for t in feet], 1].min())
        )
        self.sole = {s: _sole_height(robot, tasks[f"{s}foot"].body) for s in "lr"}
        h_r = 0.5 * (self.sole["l"] + self.sole["r"])
        root_s = starts[:, tasks["pelvis"].src]
        root = np.empty((n, 3))
        root[:, [0, 2]] = root_s[:, [0, 2]] * leg
        root[:, 1] = h_r + leg * (root_s[:, 1] - h_s)
        self.pos: dict[str, np.ndarray] = {"pelvis": root}
        base = {"hip": "leg", "knee": "leg", "foot": "leg", "toe": "leg", "torso": "trunk",
                "head": "trunk", "shoulder": "trunk"}  # fmt: skip
        for key, t in tasks.items():
            if key == "pelvis":
                continue
            off = starts[:, t.src] - root_s
            if t.role in ("elbow", "hand") and f"{t.side}shoulder" in tasks:
                sh = starts[:, tasks[f"{t.side}shoulder"].src]
                self.pos[key] = (
                    root
                    + (sh - root_s) * self.scales["trunk"]
                    + (starts[:, t.src] - sh) * self.scales["arm"]
                )
            else:
                self.pos[key] = root + off * self.scales[base.get(t.role, "arm")]
        rest_g = rest_s.rotations
        self.rot = {}
        for key in ("pelvis", "torso", "lfoot", "rfoot"):
            if key in tasks:
                t = tasks[key]
                delta = turn @ fk.rotations[:, t.src] @ rest_g[t.src].T @ turn.T
                self.rot[key] = delta @ self.rest_w[t.body]
        self._pin_feet(o.blend)

    def _contacts(self, source, fk, rate) -> list:
        """The source's foot contacts and, per side, a (F,) mask of frames in contact."""
        names = [source.names[t.src] for t in self.tasks.values() if t.role in ("foot", "toe")]
        found = detect_contacts(source, fk.ends, names, rate)
        self.masks = []
        for s in "lr":
            mine = {source.names[t.src] for t in self.tasks.values()
                    if t.role in ("foot", "toe") and t.side == s}  # fmt: skip
            m = np.zeros(self.n, dtype=bool)
            for c in found:
                if c.bone in mine:
                    m[c.start : c.end + 1] = True
            self.masks.append(m)
        return found

    def _pin_feet(self, blend: float) -> None:
        """Feet goals held flat on the floor over each contact, blended in and out."""
        from .rotations import exp_rotation, log_rotation

        k = max(int(round(blend * self.rate)), 1)
        self.pins = []
        for s, mask in zip("lr", self.masks, strict=True):
            key = f"{s}foot"
            pos, rot = self.pos[key], self.rot[key]
            rest = self.rest_w[self.tasks[key].body]
            new_p, new_r = pos.copy(), rot.copy()
            runs = _runs(mask)
            self.pins.append(runs)
            for a, b in runs:
                flat = _yaw_only(rot[a : b + 1], rest)
                fwd = flat[:, :, 0].mean(axis=0)
                held = _yaw_only(np.array([np.column_stack([fwd, [0, 1, 0], [0, 0, 1]])]),
                                 rest)[0]  # fmt: skip
                p = pos[a : b + 1].mean(axis=0)
                p[1] = self.sole[s]
                new_p[a : b + 1], new_r[a : b + 1] = p, held
                i = np.arange(1, k + 1)
                fs, w = np.concatenate([a - i, b + i]), np.tile(1.0 - i / (k + 1), 2)
                ok = (fs >= 0) & (fs < self.n)
                fs, w = fs[ok], w[ok]
                ok = ~mask[fs]
                fs, w = fs[ok], w[ok]
                if fs.size:
                    new_p[fs] = (1 - w)[:, None] * pos[fs] + w[:, None] * p
                    turn = log_rotation(np.swapaxes(rot[fs], -1, -2) @ held)
                    new_r[fs] = rot[fs] @ exp_rotation(w[:, None] * turn)
            self.pos[key], self.rot[key] = new_p, new_r


#: each IK iteration turns a joint at most this share of the frame's velocity limit (a
#: quarter: with 3 or 4 iterations the feet hold in every contact of the CMU, HDM05 and
#: course takes in the data; a larger share, fewer steps, can leave a foot behind its goal
#: as a contact begins, and both pins of a double support then miss)
STEP_SHARE = 0.25
#: a run whose pins miss by more than this (metres) anywhere is solved again with up to
#: RETRY_ITERATIONS more iterations a frame, and the run whose pins miss least is kept
PIN_MISS = 1e-5
RETRY_ITERATIONS = 2
#: goal weights (position per metre, orientation per radian x 0.1 x height)
WEIGHTS = {"pelvis": (1.0, 1.0), "torso": (0.0, 0.5), "foot": (1.0, 0.5), "hand": (0.5, 0.0),
           "elbow": (0.2, 0.0), "knee": (0.0, 0.0), "head": (0.0, 0.0)}  # fmt: skip


def _task_plan(g: _Goals) -> list[tuple]:
    """Per task, once: (key, role, side index, bone, exit point, align, weights)."""
    robot, plan = g.robot, []
    for key, t in g.tasks.items():
        wp, wr = WEIGHTS.get(t.role, (0.0, 0.0))
        if wp == 0 and wr == 0:
            continue
        if key in g.rot:
            bone, ex, al = int(robot.body_bone[t.body]), robot.exit_point(t.body), None
            al = robot.body_align[t.body]
        else:
            bone, ex, al = robot.origin_bone(t.body), None, None
        plan.append((key, t.role, "lr".index(t.side) if t.side else -1, bone, ex, al, wp, wr))
    return plan


def _frame_effectors(g: _Goals, plan: list[tuple], f: int) -> list[Effector]:
    out = []
    for key, role, side, bone, ex, al, wp, wr in plan:
        if al is None:
            out.append(Effector(bone, g.pos[key][f], None, "goal", wp))
            continue
        r = g.rot[key][f]
        pos = g.pos[key][f] + r @ ex
        if role == "foot" and g.masks[side][f]:
            out.append(Effector.pin(bone, pos, r @ al))
        else:
            out.append(Effector(bone, pos if wp else None, r @ al, "goal", max(wp, 1e-3),
                                max(wr, 1e-3)))  # fmt: skip
    return out


def _goal_arrays(g: _Goals, plan: list[tuple]):
    """The frames' goals as the clip frame loop takes them: positions (F, E, 3),
    orientations (F, E, 3, 3), their weights (F, E) (0: no such goal) and the pins (F, E)
    bool, one effector per task of ``plan`` (the feet pinned in their contacts)."""
    n, e = g.n, len(plan)
    gp, gr = np.zeros((n, e, 3)), np.broadcast_to(np.eye(3), (n, e, 3, 3)).copy()
    wp, wr = np.zeros((n, e)), np.zeros((n, e))
    pins = np.zeros((n, e), dtype=bool)
    for k, (key, role, side, _bone, ex, al, w_p, w_r) in enumerate(plan):
        if al is None:
            gp[:, k], wp[:, k] = g.pos[key], w_p
            continue
        r = g.rot[key]
        gp[:, k] = g.pos[key] + r @ ex
        gr[:, k] = r @ al
        wp[:, k] = max(w_p, 1e-3) if w_p else 0.0
        wr[:, k] = max(w_r, 1e-3)
        if role == "foot":
            held = g.masks[side]
            pins[:, k] = held
            wp[held, k] = wr[held, k] = 1.0
    return gp, gr, wp, wr, pins


def _solve_frames(robot: Robot, g: _Goals, o: RobotRetargetOptions, rate: float,
                  progress=None) -> np.ndarray:  # fmt: skip
    """(F, D) the robot's poses: the first frame solved from the rest pose (up to 800
    iterations), then the clip solve's compiled frame loop (``core/clip/_frames.py``: the
    IK engine once a frame from the previous frame's solution, ``o.iterations``
    iterations, each joint within its limits and within ``o.max_speed / rate`` of the
    previous frame inside the solve, no posture pull; again with more iterations where a
    pin misses, see :data:`PIN_MISS`); then the first half second again,
    backward from where the forward pass has it, kept when that puts the first frame
    nearer its goals (the first frame then has a past, as every other has).
    ``progress(fraction)`` every ``CLIP_CHUNK`` frames of the forward pass (it may raise
    to stop)."""
    from .body import engine_params

    sk = robot.skeleton
    plan = _task_plan(g)
    solver = BodySolver(sk, root="free")
    step = o.max_speed / rate  # radians a frame
    opts = SolverOptions(epsilon=o.epsilon, max_iterations=o.iterations, method="dls",
                         damping=0.01, angle_epsilon=1e-3,
                         max_angle=step * STEP_SHARE)  # fmt: skip
    first = opts.replace(max_iterations=200, max_angle=1.0)
    q = sk.rest_pose()
    q[:3] = g.pos["pelvis"][0] - sk.root_position
    effs = _frame_effectors(g, plan, 0)
    res = solver.solve(q, effs, first)
    for _ in range(3):  # the first frame from the rest pose: settle it as if it had a past
        res = solver.solve(res.pose, effs, first)
    loop = _FrameLoop(robot, solver, [p[3] for p in plan], step)
    prm = engine_params(opts, loop.height, False)
    goals = _goal_arrays(g, plan)
    out = loop.run(res.pose, goals, prm, progress)
    for extra in range(1, RETRY_ITERATIONS + 1):  # a pin missed: more iterations a frame
        if loop.pin_miss(out, goals) <= PIN_MISS:
            break
        more = engine_params(opts.replace(max_iterations=o.iterations + extra), loop.height, False)
        again = loop.run(res.pose, goals, more)
        if loop.pin_miss(again, goals) < loop.pin_miss(out, goals):
            out = again
    back = min(g.n - 1, int(round(0.5 * rate)))
    if back >= 1:
        idx = np.arange(back, -1, -1)
        again = loop.run(out[back], tuple(x[idx] for x in goals), prm)[1:][::-1]
        if loop.miss(again[0], goals, 0) < loop.miss(out[0], goals, 0):
            out[:back] = again
    return out


class _FrameLoop:
    """The clip solve's compiled frame loop set up for the robot's effector ``bones``:
    the engine's layout, the joints' limits and the velocity limit ``step`` (radians a
    frame; the root's free)."""

    def __init__(self, robot: Robot, solver: BodySolver, bones: list[int], step: float):
        from .fk import kernel_data
        from .ik import dof_weights
        from .solver_constants import ORIENTATION_LENGTH

        sk = self.skeleton = robot.skeleton
        cols = solver.columns_for(bones)
        col_of_dof = np.full(sk.n_dofs, -1, dtype=np.int64)
        col_of_dof[cols] = np.arange(cols.size)
        anc = np.zeros((len(bones), sk.n_bones), dtype=np.uint8)
        for k, b in enumerate(bones):
            anc[k, sk.ancestors(b)] = 1
        ip, fp, kind = kernel_data(sk)
        self.height = max(float(sk.height()), 1e-9)
        self.cols = cols
        self.lay = (ip, fp, kind, cols, col_of_dof, np.sqrt(dof_weights(sk, cols, None)), anc,
                    ORIENTATION_LENGTH * self.height, np.array(bones, dtype=np.int64))  # fmt: skip
        self.vmax = np.full(cols.size, np.inf)
        joints = col_of_dof[robot.joint_dof]
        self.vmax[joints[joints >= 0]] = step
        self.lo = np.ascontiguousarray(sk.limits[cols, 0])
        self.hi = np.ascontiguousarray(sk.limits[cols, 1])

    def pin_miss(self, poses: np.ndarray, goals) -> float:
        """The largest distance of a pinned effector from its pin over the frames of
        ``poses`` (N, D) and ``goals``, file units (metres)."""
        pins = goals[4]
        if not pins.any():
            return 0.0
        ends = forward_kinematics(self.skeleton, poses).ends[:, self.lay[8]]
        return float(np.linalg.norm(ends - goals[0], axis=-1)[pins].max())

    def miss(self, pose: np.ndarray, goals, f: int) -> float:
        """The largest distance of an effector from its position goal of frame ``f``
        (pins and goals alike)."""
        fk = forward_kinematics(self.skeleton, pose)
        gp, wp = goals[0][f], goals[2][f]
        d = np.linalg.norm(fk.ends[self.lay[8]] - gp, axis=1)
        return float(d[wp > 0].max()) if (wp > 0).any() else 0.0

    def run(self, start: np.ndarray, goals, prm: np.ndarray, progress=None) -> np.ndarray:
        """(N, D) poses for the N frames of ``goals`` (positions, orientations, their
        weights, pins; see :func:`_goal_arrays`): the first is ``start``, each next one
        solved from the one before; ``progress(fraction)`` between chunks of frames."""
        from .clip import _frames
        from .solver_constants import CLIP_CHUNK

        gp, gr, wp, wr, pins = goals
        n = gp.shape[0]
        src = np.broadcast_to(start, (n, start.shape[0])).copy()
        disp, err = np.zeros((n, self.cols.size)), np.zeros((n, 2))
        frames = np.arange(n, dtype=np.int64)
        arrays = (gp, gr, wp, wr, np.ones_like(wp), pins)
        arrays = tuple(np.ascontiguousarray(x) for x in arrays)
        for n0 in range(1, n, CLIP_CHUNK):
            if progress is not None:
                progress(n0 / n)
            _frames.solve_frames(src, frames, self.lay, self.lo, self.hi, self.vmax, arrays,
                                 prm, disp, err, n0, min(n, n0 + CLIP_CHUNK))  # fmt: skip
        src[:, self.cols] += disp
        return src


def retarget_to_robot(
    source_skeleton: Skeleton,
    source_motion: Motion | np.ndarray,
    robot: Robot,
    bone_map: dict[str, str] | None = None,
    options: RobotRetargetOptions | None = None,
    progress: Callable[[float], object] | None = None,
) -> RobotRetargetResult:
    """The take put onto ``robot`` (see the module's docstring); ``bone_map`` {source
    bone: robot body} (default: the preset that fits); ``progress(fraction)`` as the frames
    are solved (it may raise to stop: the viewer's Cancel)."""
    t0 = time.perf_counter()
    o = options or RobotRetargetOptions()
    src = source_skeleton
    rate = o.frame_rate or getattr(source_motion, "frame_rate", None) or DEFAULT_FRAME_RATE
    values = source_motion.values if isinstance(source_motion, Motion) else source_motion
    values = np.ascontiguousarray(src.check_pose(values), dtype=np.float64).reshape(-1, src.n_dofs)
    if not np.isfinite(values).all():
        raise InputError("the source motion holds NaN or infinite values")
    mapping = preset_map(src, robot) if bone_map is None else dict(bone_map)
    for s in mapping:
        src.bone_index(s)
    tasks = _tasks(src, robot, mapping)
    g = _Goals(src, values, robot, tasks, rate, o)
    out = _solve_frames(robot, g, o, rate, progress)
    sk = robot.skeleton
    motion = Motion(sk, out, frame_rate=rate)
    report = robot_report(robot, g, out, values, src, mapping)
    report["seconds"] = time.perf_counter() - t0
    report["frames_per_second"] = g.n / report["seconds"]
    return RobotRetargetResult(motion, robot.qpos_from_pose(out), report, g.contacts)


def robot_report(robot: Robot, g: _Goals, out: np.ndarray, values, src, mapping) -> dict:
    """The report's figures (with our FK, which equals MuJoCo's to 1e-15 m)."""
    sk = robot.skeleton
    fk = forward_kinematics(sk, out)
    _, origin = robot.body_frames(fk.rotations, fk.starts)
    lo, hi = robot.joint_limits.T
    q = out[:, robot.joint_dof]
    viol = int(((q < lo - 1e-9) | (q > hi + 1e-9)).sum())
    step = float(np.abs(np.diff(q, axis=0)).max()) if g.n > 1 else 0.0
    mapped = [d for t in g.tasks.values() for d in range(*_dofs(src, t.src))]
    mapped = [d for d in mapped if src.dof_kind[d] < 3]
    src_step = float(np.abs(np.diff(values[:, mapped], axis=0)).max()) if g.n > 1 else 0.0
    slide, height = 0.0, 0.0
    first_err, errs = [], []
    slide_before, slide_after = [], []
    for s, runs in zip("lr", g.pins, strict=True):
        b = g.tasks[f"{s}foot"].body
        for a, e in runs:
            p = origin[a : e + 1, b]
            slide = max(slide, float(np.linalg.norm(p[:, [0, 2]] - p[0, [0, 2]], axis=1).max()))
            height = max(height, float(np.abs(p[:, 1] - g.sole[s]).max()))
            # the rig report's slides: largest distance from the mean over the run, metres
            goal = g.pos[f"{s}foot"][a : e + 1]
            slide_before.append(float(np.linalg.norm(goal - goal.mean(axis=0), axis=1).max()))
            slide_after.append(float(np.linalg.norm(p - p.mean(axis=0), axis=1).max()))
    for key, t in g.tasks.items():
        if key in g.pos and t.role in ("pelvis", "foot", "hand"):
            err = np.linalg.norm(origin[:, t.body] - g.pos[key], axis=1)
            first_err.append((err[0], float(np.median(err))))
            errs.append(err)
    at_limit = (np.abs(q - lo) < 1e-9) | (np.abs(q - hi) < 1e-9)
    driven = set(mapping.values())
    tall = max(float(sk.height()), 1e-9)
    every = np.concatenate(errs) / tall if errs else np.zeros(1)
    return {
        "frames": int(g.n),
        "bone_map": dict(mapping),
        # the rig retargeting's keys (docs/retargeting.md), in the robot's metres
        "unmapped": [n for n in robot.body_names if n not in driven],
        "slide_before": slide_before,
        "slide_after": slide_after,
        "effector_error": {"median": float(np.median(every)), "max": float(every.max())},
        "limit_clamps": int(at_limit.sum()),
        "max_dof_step_deg": float(np.degrees(step)),
        "joints": list(robot.joint_names),
        "contacts": [c.as_dict() for c in g.contacts],
        "foot_contacts": {
            robot.body_names[g.tasks[f"{s}foot"].body]: [[int(a), int(b)] for a, b in runs]
            for s, runs in zip("lr", g.pins, strict=True)
        },
        "sole_height_m": {robot.body_names[g.tasks[f"{s}foot"].body]: g.sole[s] for s in "lr"},
        "scales": {k: float(v) for k, v in g.scales.items()},
        "limit_violations": viol,
        "max_joint_step_deg": float(np.degrees(step)),
        "source_max_step_deg": float(np.degrees(src_step)),
        "foot_slide_mm": 1000.0 * slide,
        "foot_height_mm": 1000.0 * height,
        "first_frame_error_m": float(max(e[0] for e in first_err)),
        "median_error_m": float(max(e[1] for e in first_err)),
    }


def _dofs(sk: Skeleton, bone: int) -> tuple[int, int]:
    s = int(sk.dof_start[bone])
    return s, s + int(sk.dof_count[bone])
