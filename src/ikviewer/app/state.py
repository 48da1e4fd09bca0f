"""The viewer's state, without GL: scene, pose, chain, target, solver settings, undo/redo,
playback clock, background jobs and the error banner.

Everything here is plain python + numpy so it can be unit-tested; the window
(``ikviewer.app.viewer``) reads and drives one :class:`AppState`.
"""

from __future__ import annotations

import math
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..core.amc import load_motion, save_motion
from ..core.asf import load_skeleton
from ..core.fk import FKResult, forward_kinematics
from ..core.ik import IKResult, IKSolver
from ..core.skeleton import Motion, Skeleton
from ..errors import IkViewerError, InputError

METHODS = ("pinv", "dls")
METHOD_LABELS = {"pinv": "pseudo-inverse", "dls": "damped least squares"}
MAX_UNDO = 200
MAX_HISTORY = 4000
#: chains tried in order for the default selection: (start, end)
PREFERRED_CHAINS = (("lowerback", "rhand"), ("lowerback", "rfingers"), ("lowerback", "rwrist"))


# ---------------------------------------------------------------------------- helpers
#: bone radius as a fraction of the skeleton's size (render.scene.BONE_RADIUS_FRACTION;
#: not imported: the state stays free of rendering)
BONE_RADIUS = 0.022
#: the ground grid sits this fraction of the skeleton size below the lowest joint: the
#: bottom of the lowest joint sphere (JOINT_SCALE 1.25 bone radii)
GROUND_CLEARANCE = BONE_RADIUS * 1.25
#: radius of the contact shadow, as a fraction of the skeleton's size
SHADOW_RADIUS = 0.18


def describe_exception(exc: BaseException, path: str | Path | None = None) -> str:
    """One line for the error banner: ikviewer errors print as ``file:line: message``;
    anything else is named as unexpected, with the file when known."""
    if isinstance(exc, IkViewerError):
        return str(exc)
    where = f"{path}: " if path is not None else ""
    return f"{where}unexpected error: {type(exc).__name__}: {exc}"


def default_chain(sk: Skeleton) -> tuple[int, int]:
    """(start, end) bone indices: lowerback -> rhand when the skeleton has them, else
    the longest path from a child of the root to a leaf."""
    for s, e in PREFERRED_CHAINS:
        try:
            si, ei = sk.bone_index(s), sk.bone_index(e)
        except InputError:
            continue
        if si in sk.ancestors(ei)[1:]:
            return si, ei
    if sk.n_bones < 2:
        raise InputError("the skeleton has no bone besides the root: nothing to solve")
    depth = np.zeros(sk.n_bones, dtype=np.int64)
    reach = np.zeros(sk.n_bones)
    for i in range(1, sk.n_bones):
        depth[i] = depth[sk.parents[i]] + 1
        reach[i] = reach[sk.parents[i]] + sk.lengths[i]
    leaves = [i for i in range(1, sk.n_bones) if not sk.children[i]]
    end = max(leaves, key=lambda i: (depth[i], reach[i]))
    anc = sk.ancestors(end)
    start = anc[-2] if len(anc) >= 3 else 0  # the root's child on the path
    if start == end:
        start = 0
    return start, end


def chain_reach(sk: Skeleton, start: int, end: int) -> float:
    """Sum of the bone lengths from ``start`` to ``end`` (both included)."""
    total = 0.0
    for i in sk.ancestors(end):
        total += float(sk.lengths[i])
        if i == start:
            break
    return total


# --------------------------------------------------------------------------- settings
@dataclass
class SolverParams:
    """What the panel sets; lengths (epsilon) in file units."""

    step: float = 1.0
    epsilon: float = 1e-3
    iterations_per_frame: int = 10
    method: str = "pinv"
    damping: float = 0.1
    use_limits: bool = True

    def kwargs(self, max_iterations: int | None = None) -> dict:
        return dict(
            step=float(self.step),
            epsilon=float(self.epsilon),
            max_iterations=int(max_iterations or self.iterations_per_frame),
            method=self.method,
            damping=float(self.damping),
            use_limits=bool(self.use_limits),
        )


# --------------------------------------------------------------------------- playback
class PlaybackClock:
    """Time and frame index of a motion's playback (``n_frames`` at ``frame_rate``).

    Frame ``i`` is shown for ``t`` in ``[i / rate, (i + 1) / rate)``; with ``loop`` the
    clock wraps after the last frame's period, without it playback stops on the last frame.
    """

    def __init__(self, n_frames: int = 1, frame_rate: float = 120.0) -> None:
        self.n_frames = max(1, int(n_frames))
        self.frame_rate = float(frame_rate)
        self.speed = 1.0
        self.loop = True
        self.playing = False
        self.time = 0.0

    @property
    def frame(self) -> int:
        return int(min(self.n_frames - 1, max(0, math.floor(self.time * self.frame_rate + 1e-9))))

    @property
    def duration(self) -> float:
        return self.n_frames / self.frame_rate

    def seek(self, frame: int) -> None:
        self.time = int(min(self.n_frames - 1, max(0, frame))) / self.frame_rate

    def step(self, frames: int) -> None:
        """Move ``frames`` frames (wrapping when looping) and pause."""
        self.playing = False
        f = self.frame + int(frames)
        if self.loop:
            f %= self.n_frames
        self.seek(f)

    def toggle(self) -> None:
        if not self.playing and not self.loop and self.frame >= self.n_frames - 1:
            self.seek(0)  # play again from the start
        self.playing = not self.playing

    def advance(self, dt: float) -> bool:
        """Advance by ``dt`` wall seconds (times ``speed``) when playing; True when the
        frame index changed."""
        if not self.playing or self.n_frames <= 1 or not dt > 0:
            return False
        before = self.frame
        self.time += dt * max(0.0, self.speed)
        if self.time >= self.duration:
            if self.loop:
                self.time %= self.duration
            else:
                self.seek(self.n_frames - 1)
                self.playing = False
        return self.frame != before


# ----------------------------------------------------------------------- background
class Job:
    """A function run in a daemon thread, reporting progress in [0, 1]."""

    def __init__(
        self,
        label: str,
        fn: Callable[[Callable[[float], None]], object],
        on_done: Callable[[object], None],
        path: str | None = None,
    ) -> None:
        self.label = label
        self.path = path
        self.progress = 0.0
        self.result: object = None
        self.exception: BaseException | None = None
        self.done = False
        self._fn = fn
        self._on_done = on_done
        self.cancelled = False
        self._thread = threading.Thread(target=self._run, name=f"ikviewer-{label}", daemon=True)

    def start(self) -> Job:
        self._thread.start()
        return self

    def _set_progress(self, f: float) -> None:
        self.progress = float(min(1.0, max(0.0, f)))

    def _run(self) -> None:
        try:
            self.result = self._fn(self._set_progress)
        except BaseException as exc:  # noqa: BLE001 - reported in the window
            self.exception = exc
        self.done = True

    def wait(self, timeout: float | None = None) -> bool:
        self._thread.join(timeout)
        return self.done


# ------------------------------------------------------------------------- the state
class AppState:
    """Everything the window shows and edits. Construct with a skeleton (and a motion),
    or use :meth:`from_files`. Call :meth:`update` once per frame."""

    def __init__(self, skeleton: Skeleton, motion: Motion | None = None, *, settings=None) -> None:
        self.settings = settings  # an app.settings.Settings, or None (tests)
        self.params = SolverParams()
        self.ik_enabled = True
        self.pick_mode = "none"  # "none" | "start" | "end": what a click on a bone sets
        self.error: str | None = None
        self.error_count = 0
        self.log: list[str] = []
        self.jobs: list[Job] = []
        self.undo_stack: list[tuple[np.ndarray, np.ndarray]] = []
        self.redo_stack: list[tuple[np.ndarray, np.ndarray]] = []
        self.clock = PlaybackClock()
        self.generation = 0  # bumped whenever the skeleton changes (renderer rebuilds)
        self.include_root = False
        #: "natural" (trunk, neck and clavicles stiff) or "uniform" (the plain method)
        self.weights = "natural"
        self.warm_start_chain = False
        self.skeleton_path: str | None = getattr(skeleton, "path", None)
        self.motion_path: str | None = getattr(motion, "path", None)
        self.set_scene(skeleton, motion)

    @classmethod
    def from_files(
        cls, asf: str | Path, amc: str | Path | None = None, *, settings=None
    ) -> AppState:
        """Load files (raising ikviewer errors) and build a state on them."""
        sk = load_skeleton(asf)
        mo = load_motion(amc, sk) if amc else None
        st = cls(sk, mo, settings=settings)
        st._remember(asf)
        if amc:
            st._remember(amc)
        return st

    # ------------------------------------------------------------------ scene
    def set_scene(self, skeleton: Skeleton, motion: Motion | None = None) -> None:
        """Replace the skeleton (and motion): default chain, target, fresh history."""
        if motion is not None and motion.skeleton is not skeleton:
            raise InputError("the motion belongs to another skeleton")
        start, end = default_chain(skeleton)
        solver = IKSolver(skeleton, start, end, include_root=False, weights=self.weights)
        self.skeleton = skeleton
        self.motion = motion
        self.solver = solver
        self.include_root = False
        self.generation += 1
        rest = forward_kinematics(skeleton, skeleton.rest_pose())
        pts = np.concatenate([rest.starts, rest.ends])
        self.size = max(float(np.ptp(pts, axis=0).max()), 1e-6)
        self.params = replace(self.params, epsilon=1e-4 * self.size)
        self._set_motion(motion)
        self.target = self.default_target()
        self.undo_stack.clear()
        self.redo_stack.clear()

    def _set_motion(self, motion: Motion | None) -> None:
        sk = self.skeleton
        self.motion = motion
        if motion is not None:
            self.clock = PlaybackClock(motion.n_frames, motion.frame_rate)
            fk = forward_kinematics(sk, motion.values[:: max(1, motion.n_frames // 400)])
            pts = np.concatenate([fk.starts.reshape(-1, 3), fk.ends.reshape(-1, 3)])
            self.pose = motion.pose(0)
        else:
            self.clock = PlaybackClock(1, 120.0)
            rest = forward_kinematics(sk, sk.rest_pose())
            pts = np.concatenate([rest.starts, rest.ends])
            self.pose = sk.rest_pose()
        margin = 0.6 * self.size
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.bounds = (lo - margin, hi + margin)
        #: where the ground grid goes, fixed for the skeleton and motion so that it stays
        #: put while the pose changes: (ground height, centre x, centre z, size), file units
        self.layout = (
            float(lo[1]) - GROUND_CLEARANCE * self.size,
            float(0.5 * (lo[0] + hi[0])),
            float(0.5 * (lo[2] + hi[2])),
            float(self.size),
        )
        self.shown_frame = self.clock.frame
        self._fk: FKResult | None = None
        self.result: IKResult | None = None
        self.status = "idle"
        self.history: list[float] = []
        self.dirty = True

    def scene_style(self) -> dict:
        """Keywords for ``render.Scene`` that fix the look for this skeleton and motion:
        bone radius, ground grid (height, centre, size) and the contact shadow under the
        root. With them fixed, a pose change alters the picture only around the bones
        that moved (the viewer redraws just that), and the grid stays put under a walk."""
        ground, gx, gz, size = self.layout
        root = self.fk.starts[0]
        return {
            "bone_radius": BONE_RADIUS * size,
            "ground_y": ground,
            "grid_center": (gx, gz),
            "grid_size": size,
            "shadow": (float(root[0]), float(root[2]), SHADOW_RADIUS * size),
        }

    def scene_points(self) -> np.ndarray:
        """(N, 3) points to frame the camera on: the current pose's joints and the target."""
        fk = self.fk
        return np.concatenate([fk.starts, fk.ends, self.target[None]])

    @property
    def fk(self) -> FKResult:
        if self._fk is None:
            self._fk = forward_kinematics(self.skeleton, self.pose)
        return self._fk

    @property
    def chain(self) -> tuple[int, ...]:
        return tuple(self.solver.chain)

    @property
    def start_bone(self) -> int:
        return int(self.solver.start)

    @property
    def end_bone(self) -> int:
        return int(self.solver.end)

    @property
    def end_position(self) -> np.ndarray:
        return self.fk.ends[self.end_bone].copy()

    def _set_pose(self, pose: np.ndarray) -> None:
        self.pose = np.array(pose, dtype=np.float64)
        self._fk = None

    def default_target(self) -> np.ndarray:
        """A point the chain reaches with a gentle move: from the end effector, 30% of the
        chain's reach forward and up (the root's +Z, the CMU front, and +Y)."""
        sk, fk = self.skeleton, self.fk
        reach = chain_reach(sk, self.start_bone, self.end_bone)
        rot = fk.rotations[0] if sk.n_bones else np.eye(3)
        forward, up = rot @ np.array([0.0, 0.0, 1.0]), rot @ np.array([0.0, 1.0, 0.0])
        d = forward + 0.6 * up
        t = fk.ends[self.end_bone] + 0.3 * reach * d / np.linalg.norm(d)
        return self.clamp_target(t)

    # ----------------------------------------------------------------- target
    def clamp_target(self, xyz) -> np.ndarray:
        lo, hi = self.bounds
        v = np.asarray(xyz, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(v)):
            raise InputError(f"target must be 3 finite numbers, got {xyz!r}")
        return np.clip(v, lo, hi)

    def set_target(self, xyz) -> None:
        """Move the ball (clamped to :attr:`bounds`); IK resumes toward it."""
        t = self.clamp_target(xyz)
        if not np.array_equal(t, self.target):
            self.target = t
            self.touch()

    def touch(self) -> None:
        """Something the solve depends on changed: solve again, restart the plot."""
        self.dirty = True
        self.history = []
        if self.ik_enabled:
            self.status = "iterating"

    # ------------------------------------------------------------------ chain
    def set_chain(self, start: str | int, end: str | int, include_root: bool | None = None) -> bool:
        """Select a new chain; a bad choice is recorded in :attr:`error` and the old
        chain stays. Returns True on success."""
        inc = self.include_root if include_root is None else bool(include_root)
        try:
            sk = self.skeleton
            s, e = sk.bone_index(start), sk.bone_index(end)
            if e == 0:
                raise InputError("the end bone cannot be the root")
            if s not in sk.ancestors(e):
                raise InputError(
                    f"start bone {sk.names[s]!r} is not above end bone {sk.names[e]!r}"
                )
            solver = IKSolver(sk, s, e, include_root=inc, weights=self.weights)
        except Exception as exc:  # noqa: BLE001 - shown in the window
            self.report_error(describe_exception(exc))
            return False
        self.solver = solver
        self.include_root = inc
        self.touch()
        return True

    def set_weights(self, weights: str) -> None:
        """Switch between the "natural" and "uniform" joint weights."""
        self.weights = weights
        self.solver.set_weights(weights)
        self.touch()

    def set_start(self, bone: str | int) -> bool:
        """New start bone; if the end is not below it, the end becomes the deepest leaf
        under it."""
        sk = self.skeleton
        try:
            s = sk.bone_index(bone)
        except InputError as exc:
            self.report_error(str(exc))
            return False
        e = self.end_bone
        if s == e or s not in sk.ancestors(e):
            e = self._deepest_leaf(s)
            if e == s:
                self.report_error(f"bone {sk.names[s]!r} has no bone below it to reach with")
                return False
        return self.set_chain(s, e)

    def set_end(self, bone: str | int) -> bool:
        """New end bone; if the start is not above it, the start becomes the root's child
        on its path (or the root)."""
        sk = self.skeleton
        try:
            e = sk.bone_index(bone)
        except InputError as exc:
            self.report_error(str(exc))
            return False
        s = self.start_bone
        anc = sk.ancestors(e)
        if s not in anc:
            s = anc[-2] if len(anc) >= 3 else 0
        return self.set_chain(s, e)

    def _deepest_leaf(self, bone: int) -> int:
        sk = self.skeleton
        best, best_key = bone, (0, 0.0)
        stack = [(bone, 0, 0.0)]
        while stack:
            i, d, r = stack.pop()
            if (d, r) > best_key:
                best, best_key = i, (d, r)
            for c in sk.children[i]:
                stack.append((c, d + 1, r + float(sk.lengths[c])))
        return best

    def pick(self, bone: int | None, role: str | None = None) -> bool:
        """A click on ``bone`` (None: on nothing) as start or end bone (``role``, default:
        :attr:`pick_mode`)."""
        role = role or self.pick_mode
        if bone is None or role not in ("start", "end"):
            return False
        return self.set_start(bone) if role == "start" else self.set_end(bone)

    # ------------------------------------------------------------- undo / redo
    def _snapshot(self) -> tuple[np.ndarray, np.ndarray]:
        return self.pose.copy(), self.target.copy()

    def checkpoint(self) -> None:
        """Remember the pose and target before an edit (a drag start, a slider, a reset)."""
        snap = self._snapshot()
        if self.undo_stack:
            p, t = self.undo_stack[-1]
            if np.array_equal(p, snap[0]) and np.array_equal(t, snap[1]):
                return
        self.undo_stack.append(snap)
        del self.undo_stack[:-MAX_UNDO]
        self.redo_stack.clear()

    def _restore(self, snap: tuple[np.ndarray, np.ndarray]) -> None:
        pose, target = snap
        if pose.shape == self.pose.shape:
            self._set_pose(pose)
        self.target = self.clamp_target(target)
        self.touch()

    def undo(self) -> bool:
        if not self.undo_stack:
            return False
        self.redo_stack.append(self._snapshot())
        self._restore(self.undo_stack.pop())
        return True

    def redo(self) -> bool:
        if not self.redo_stack:
            return False
        self.undo_stack.append(self._snapshot())
        self._restore(self.redo_stack.pop())
        return True

    def reset_pose(self) -> None:
        """Back to the rest pose (or the motion's pose of this frame); undoable."""
        self.checkpoint()
        if self.motion is not None:
            self._set_pose(self.motion.pose(self.clock.frame))
        else:
            self._set_pose(self.skeleton.rest_pose())
        self.touch()

    def reset_target(self) -> None:
        self.checkpoint()
        self.set_target(self.default_target())

    # ---------------------------------------------------------------- solving
    def _frame_start_pose(self, frame: int) -> np.ndarray:
        """Where the solve of a new motion frame starts: the motion's pose of ``frame``
        (with :attr:`warm_start_chain`, the chain's dofs come from the pose shown now)."""
        if self.motion is None:
            return self.pose.copy()
        p = self.motion.pose(frame)
        if self.warm_start_chain and self.ik_enabled and not self.include_root:
            for b in self.chain:
                if b == 0:
                    continue
                sl = self.skeleton.dof_slice(b)
                p[sl] = self.pose[sl]
        return p

    def update(self, dt: float = 0.0) -> None:
        """One frame: finish background jobs, advance playback, run the IK budget."""
        self.poll_jobs()
        if self.motion is not None:
            self.clock.advance(dt)
            if self.clock.frame != self.shown_frame:
                self.shown_frame = self.clock.frame
                self._set_pose(self._frame_start_pose(self.shown_frame))
                self.dirty = True
                self.history = []  # a new frame is a new solve: the plot starts again
        if self.ik_enabled and self.dirty:
            self.solve_step()
        elif not self.ik_enabled:
            self.status = "off"

    def solve_step(self, max_iterations: int | None = None) -> IKResult | None:
        """Run the solver from the current pose for one frame's iteration budget."""
        try:
            res = self.solver.solve(self.pose, self.target, **self.params.kwargs(max_iterations))
        except Exception as exc:  # noqa: BLE001 - shown in the window
            self.report_error("IK: " + describe_exception(exc))
            self.dirty = False
            return None
        self._set_pose(res.pose)
        self.result = res
        hist = np.asarray(res.history, dtype=np.float64).ravel()
        if self.history and hist.size:
            hist = hist[1:]  # its first value is the last one of the previous frame
        self.history.extend(float(h) for h in hist)
        del self.history[:-MAX_HISTORY]
        if res.status == "converged":
            self.status, self.dirty = "converged", False
        elif res.status == "unreachable":
            self.status, self.dirty = "unreachable", False
        else:
            self.status = "iterating"
        return res

    def solve_until_done(self, max_frames: int = 1000) -> str:
        """Call :meth:`solve_step` until it converges or gives up (tests, CLI)."""
        for _ in range(max_frames):
            self.solve_step()
            if not self.dirty:
                break
        return self.status

    def set_params(self, **kw) -> None:
        """Change solver parameters (``step``, ``epsilon``, ...); solving resumes."""
        if "method" in kw and kw["method"] not in METHODS:
            raise InputError(f"method must be one of {METHODS}, got {kw['method']!r}")
        self.params = replace(self.params, **kw)
        self.touch()

    # ------------------------------------------------------------ files, errors
    def report_error(self, message: str) -> None:
        self.error = message
        self.error_count += 1
        self.log.append(message)
        del self.log[:-50]

    def clear_error(self) -> None:
        self.error = None

    def _remember(self, path: str | Path) -> None:
        if self.settings is not None:
            self.settings.add_recent(path)

    def load_skeleton_file(self, path: str | Path) -> bool:
        """Load an ASF (dropping the motion); on any error the scene stays and the error
        is recorded. True on success."""
        try:
            sk = load_skeleton(path)
            self.set_scene(sk, None)
        except Exception as exc:  # noqa: BLE001 - the app must not die of bad input
            self.report_error(describe_exception(exc, path))
            return False
        self.skeleton_path = str(path)
        self.motion_path = None
        self.error = None
        self._remember(path)
        return True

    def _apply_motion(self, motion: Motion, path: str | Path) -> None:
        if motion.skeleton is not self.skeleton:
            raise InputError(f"{path}: the skeleton changed while the motion was loading")
        self._set_motion(motion)
        self.motion_path = str(path)
        self.error = None
        self._remember(path)

    def load_motion_file(self, path: str | Path, background: bool = False) -> bool | Job:
        """Load an AMC for the current skeleton; with ``background`` it runs in a thread
        (returns the :class:`Job`; :meth:`update` applies it when done)."""
        sk = self.skeleton
        if background:

            def run(progress):
                return load_motion(path, sk, progress=progress)

            def done(motion):
                self._apply_motion(motion, path)

            job = Job("load", run, done, str(path)).start()
            self.jobs.append(job)
            return job
        try:
            self._apply_motion(load_motion(path, sk), path)
        except Exception as exc:  # noqa: BLE001
            self.report_error(describe_exception(exc, path))
            return False
        return True

    def open_path(self, path: str | Path, background: bool = False) -> bool | Job:
        """Open a dropped or chosen file by its extension (.asf or .amc)."""
        ext = Path(path).suffix.lower()
        if ext == ".asf":
            return self.load_skeleton_file(path)
        if ext == ".amc":
            return self.load_motion_file(path, background=background)
        self.report_error(f"{path}: not an .asf or .amc file")
        return False

    def poll_jobs(self) -> None:
        """Apply finished background jobs (errors go to the banner)."""
        for job in list(self.jobs):
            if not job.done:
                continue
            self.jobs.remove(job)
            if job.cancelled:
                continue
            if job.exception is not None:
                self.report_error(describe_exception(job.exception, job.path))
                continue
            try:
                job._on_done(job.result)
            except Exception as exc:  # noqa: BLE001
                self.report_error(describe_exception(exc, job.path))

    def wait_jobs(self, timeout: float = 30.0) -> None:
        """Block until the background jobs finish and apply them (tests)."""
        t_end = time.monotonic() + timeout
        for job in list(self.jobs):
            job.wait(max(0.0, t_end - time.monotonic()))
        self.poll_jobs()

    @property
    def busy(self) -> Job | None:
        return self.jobs[0] if self.jobs else None

    # ------------------------------------------------------------------ saving
    def save_pose(self, path: str | Path) -> bool:
        """The pose shown now as a one-frame AMC (atomic)."""
        try:
            save_motion(Motion(skeleton=self.skeleton, values=self.pose[None].copy()), path)
        except Exception as exc:  # noqa: BLE001
            self.report_error(describe_exception(exc, path))
            return False
        self.log.append(f"saved pose to {path}")
        return True

    def bake_motion(
        self, progress: Callable[[float], None] | None = None, max_iterations: int = 100
    ) -> Motion:
        """The whole motion with the chain solved toward the target on every frame (each
        frame starts from the motion's pose, as in playback)."""
        if self.motion is None:
            raise InputError("no motion loaded: save the pose instead")
        sk, mo = self.skeleton, self.motion
        solver = IKSolver(
            sk, self.start_bone, self.end_bone, include_root=self.include_root, weights=self.weights
        )
        target = self.target.copy()
        kw = self.params.kwargs(max_iterations)
        out = mo.values.copy()
        prev: np.ndarray | None = None
        chain_sl = [sk.dof_slice(b) for b in solver.chain if b != 0]
        for f in range(mo.n_frames):
            p = mo.values[f].copy()
            if prev is not None and self.warm_start_chain and not self.include_root:
                for sl in chain_sl:
                    p[sl] = prev[sl]
            res = solver.solve(p, target, **kw)
            out[f] = res.pose
            prev = res.pose
            if progress is not None and f % 16 == 0:
                progress(f / mo.n_frames)
        return Motion(
            skeleton=sk,
            values=out,
            frame_numbers=mo.frame_numbers.copy(),
            frame_rate=mo.frame_rate,
            angle_unit=mo.angle_unit,
        )

    def save_baked_motion(self, path: str | Path, background: bool = False) -> bool | Job:
        """Save :meth:`bake_motion` as AMC (atomic), in a thread with ``background``."""

        def run(progress):
            mo = self.bake_motion(progress)
            save_motion(mo, path)
            return path

        def done(_):
            self.log.append(f"saved motion with IK to {path}")

        if background:
            job = Job("save", run, done, str(path)).start()
            self.jobs.append(job)
            return job
        try:
            run(None)
        except Exception as exc:  # noqa: BLE001
            self.report_error(describe_exception(exc, path))
            return False
        done(None)
        return True


def format_exception_details(exc: BaseException) -> str:
    """The traceback text of an unexpected exception (the log window)."""
    return "".join(traceback.format_exception(exc))
