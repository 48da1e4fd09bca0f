"""The viewer's document state, without GL: skeleton, motion, pose, chain, target, solver
options, undo/redo, the playback clock, background jobs and the messages shown.

Everything here is plain python + numpy so it can be unit-tested; the window
(``ikviewer.app.viewer``) reads and drives one :class:`AppState`. Files are opened and
saved by ``ikviewer.app.document``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.fk import FKResult, forward_kinematics
from ..core.ik import IKResult, IKSolver
from ..core.limit_excess import limit_excess
from ..core.options import SolverOptions
from ..core.skeleton import Motion, Skeleton
from ..errors import IkViewerError, InputError
from . import effector_edits, effector_solve
from .chains import chain_for_choice, default_chain, reach_point
from .effectors import EffectorSet
from .history import UndoHistory, restore_into, snapshot_of
from .jobs import Job, JobQueue
from .playback import PlaybackClock

MAX_HISTORY = 4000
#: the viewer's iteration budget per frame (the options' max_iterations is a whole solve's)
ITERATIONS_PER_FRAME = 10


def describe_exception(exc: BaseException, path: str | Path | None = None) -> str:
    """One line for the error banner: ikviewer errors print as ``file:line: message``;
    anything else is named as unexpected, with the file when known."""
    if isinstance(exc, IkViewerError):
        return str(exc)
    where = f"{path}: " if path is not None else ""
    return f"{where}unexpected error: {type(exc).__name__}: {exc}"


def limits_warning(motion: Motion | None) -> str | None:
    """``NAME: N of M frames outside the skeleton's joint limits ...`` when the motion
    leaves them (a motion on the wrong skeleton shows at once), else None."""
    if motion is None or motion.n_frames == 0:
        return None
    excess = limit_excess(motion)
    if not excess.outside:
        return None
    name = Path(motion.path).name if getattr(motion, "path", None) else "the motion"
    return f"{name}: {excess.line()}"


def covered_space(sk: Skeleton, motion: Motion | None) -> tuple[np.ndarray, np.ndarray]:
    """(lo (3,), hi (3,)) corners of the box the joints cover over the motion (every
    ``n // 400``-th frame) or in the rest pose, file units."""
    values = motion.values[:: max(1, motion.n_frames // 400)] if motion else sk.rest_pose()
    fk = forward_kinematics(sk, values)
    pts = np.concatenate([fk.starts.reshape(-1, 3), fk.ends.reshape(-1, 3)])
    return pts.min(axis=0), pts.max(axis=0)


def extend_history(history: list[float], more) -> None:
    """Append a solve's error history to the plot's (the first value of a continued
    solve is the last one of the previous frame), keeping the last ``MAX_HISTORY``."""
    more = np.asarray(more, dtype=np.float64).ravel()
    history.extend(float(h) for h in (more[1:] if history and more.size else more))
    del history[:-MAX_HISTORY]


class AppState:
    """Everything the window shows and edits, on a skeleton (and a motion; files load
    through ``document.state_from_files``). Call :meth:`update` once per frame.

    - ``options``: the :class:`SolverOptions` of the solve (``SolverOptions()`` as in the
      API and CLI); ``iterations_per_frame`` caps each frame's share of it
    - ``error``: the banner's message (None: no banner); ``notice``: a line the panel
      shows (a bone that changed with a choice, a file saved)
    """

    def __init__(self, skeleton: Skeleton, motion: Motion | None = None, *, settings=None) -> None:
        self.settings = settings  # an app.settings.Settings, or None (tests)
        self.options = SolverOptions()
        self.iterations_per_frame = ITERATIONS_PER_FRAME
        self.ik_enabled = True
        self.pick_mode = "none"  # "none" | "start" | "end": what a click on a bone sets
        self.error: str | None = None
        self.warning: str | None = None  # the banner without an error: limits_warning
        self.notice: str | None = None
        self.jobs = JobQueue()
        self.history_of_edits = UndoHistory()
        self.undo_parts: list[tuple] = []  # (get, put) of more undo state: history.py
        self.clock = PlaybackClock()
        self.generation = 0  # bumped whenever the skeleton or motion changes
        self.include_root = False
        #: the full-body effectors (app/effectors.py); empty: the single-chain solve
        self.effectors = EffectorSet()
        self.skeleton_path: str | None = getattr(skeleton, "path", None)
        self.motion_path: str | None = getattr(motion, "path", None)
        self.set_scene(skeleton, motion)

    # ------------------------------------------------------------------ scene
    def set_scene(self, skeleton: Skeleton, motion: Motion | None = None) -> None:
        """Replace the skeleton (and motion): default chain, target, fresh history."""
        if motion is not None and motion.skeleton is not skeleton:
            raise InputError("the motion belongs to another skeleton")
        start, end = default_chain(skeleton)
        self.solver = IKSolver(skeleton, start, end, weights=self.options.weights)
        self.skeleton = skeleton
        self.include_root = False
        self.effectors.clear()
        rest = forward_kinematics(skeleton, skeleton.rest_pose())
        pts = np.concatenate([rest.starts, rest.ends])
        self.size = max(float(np.ptp(pts, axis=0).max()), 1e-6)
        self.set_motion(motion)
        self.history_of_edits.clear()

    def set_motion(self, motion: Motion | None) -> None:
        """Show ``motion`` (None: the rest pose) from its first frame; the ball goes
        within reach of the chain."""
        sk = self.skeleton
        if motion is not None and motion.skeleton is not sk:
            raise InputError("the motion belongs to another skeleton")
        self.motion = motion
        self.generation += 1
        self.notice, self.warning = None, limits_warning(motion)  # (none of the last file's)
        # the effectors' correction carried over from the last motion knots this one
        self.effectors.results = self.effectors.goals = self.effectors.carry = None
        self.clock = (
            PlaybackClock(motion.n_frames, motion.frame_rate) if motion else PlaybackClock()
        )
        pose = motion.pose(0) if motion is not None else sk.rest_pose()
        #: (lo, hi) corners of the space the skeleton and motion cover, file units
        self.extent = covered_space(sk, motion)
        margin = 0.6 * self.size
        self.bounds = (self.extent[0] - margin, self.extent[1] + margin)
        self.shown_frame = self.clock.frame
        self._set_pose(pose)
        self.result: IKResult | None = None
        self.history: list[float] = []
        self.target = self.default_target()
        self.touch()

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
        """Where the ball starts: within easy reach of the chain (``chains.reach_point``)."""
        pt = reach_point(self.skeleton, self.fk, self.start_bone, self.end_bone)
        return self.clamp_target(pt)

    # ----------------------------------------------------------------- target
    def clamp_target(self, xyz) -> np.ndarray:
        lo, hi = self.bounds
        v = np.asarray(xyz, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(v)):
            raise InputError(f"target must be 3 finite numbers, got {xyz!r}")
        return np.clip(v, lo, hi)

    def set_target(self, xyz, clamp: bool = True) -> None:
        """Move the ball (clamped to :attr:`bounds` unless ``clamp`` is False: a target
        given on the command line); IK resumes toward it."""
        t = self.clamp_target(xyz) if clamp else np.asarray(xyz, dtype=np.float64).reshape(3)
        if not np.array_equal(t, getattr(self, "target", None)):
            self.target = t
            if self.effectors:
                effector_edits.move_selected(self, t)
            self.touch()

    def touch(self) -> None:
        """Something the solve depends on changed: solve again, restart the plot."""
        self.dirty = True
        self.history = []
        self.status = "iterating" if self.ik_enabled else "off"

    # ------------------------------------------------------------------ chain
    def set_chain(self, start: str | int, end: str | int, include_root: bool | None = None) -> bool:
        """Select any chain the solver accepts; the ball goes to its end effector. A bad
        choice is recorded in :attr:`error` and the old chain stays. True on success."""
        inc = self.include_root if include_root is None else bool(include_root)
        try:
            solver = IKSolver(
                self.skeleton, start, end, include_root=inc, weights=self.options.weights
            )
        except Exception as exc:  # noqa: BLE001 - shown in the window
            self.report_error(describe_exception(exc))
            return False
        self.solver = solver
        self.include_root = inc
        self.notice = None
        self.set_target(self.end_position)
        self.touch()
        return True

    def set_start(self, bone: str | int) -> bool:
        """New start bone, the end kept; if it is the end itself, the end changes too
        (:attr:`notice` says so)."""
        return self._set_one(bone, "start")

    def set_end(self, bone: str | int) -> bool:
        """New end bone, the start kept; if it is the start itself, the start changes too
        (:attr:`notice` says so)."""
        return self._set_one(bone, "end")

    def _set_one(self, bone: str | int, role: str) -> bool:
        sk = self.skeleton
        try:
            b = sk.bone_index(bone)
        except InputError as exc:
            self.report_error(str(exc))
            return False
        s, e, changed = chain_for_choice(sk, b, role, self.start_bone, self.end_bone)
        ok = self.set_chain(s, e)
        if ok and changed is not None:
            which = "end" if role == "start" else "start"
            self.notice = f"{which} bone changed to {sk.names[changed]} (it was the {role} bone)"
        return ok

    def pick(self, bone: int | None, role: str | None = None) -> bool:
        """A click on ``bone`` (None: on nothing) as start or end bone (``role``, default:
        :attr:`pick_mode`)."""
        role = role or self.pick_mode
        if bone is not None and role == "effector":
            return effector_edits.add_bone(self, bone) is not None
        if bone is None or role not in ("start", "end"):
            return False
        return self.set_start(bone) if role == "start" else self.set_end(bone)

    # ---------------------------------------------------------------- options
    def set_options(self, **changes) -> None:
        """Change solver options (fields of :class:`SolverOptions`); solving resumes."""
        new = self.options.replace(**changes)
        if new.weights != self.options.weights:
            self.solver.set_weights(new.weights)
        self.options = new
        self.touch()

    # ------------------------------------------------------------- undo / redo
    @property
    def undo_stack(self) -> list:
        return self.history_of_edits.undo_stack

    @property
    def redo_stack(self) -> list:
        return self.history_of_edits.redo_stack

    def checkpoint(self, snap: tuple | None = None) -> None:
        """Remember the pose and target before an edit (a drag start, a slider, a reset);
        ``snap``: a :meth:`snapshot` taken earlier (a drag remembers the press)."""
        self.history_of_edits.checkpoint(self.snapshot() if snap is None else snap)

    def snapshot(self) -> tuple:
        """What an undo step brings back (``history.snapshot_of``)."""
        return snapshot_of(self)

    def undo(self) -> bool:
        return restore_into(self, self.history_of_edits.undo(self.snapshot()))

    def redo(self) -> bool:
        return restore_into(self, self.history_of_edits.redo(self.snapshot()))

    def reset_pose(self) -> None:
        """Back to the rest pose (or the motion's pose of this frame), with the ball at
        that pose's end effector; undoable."""
        self.checkpoint()
        if self.motion is not None:
            self._set_pose(self.motion.pose(self.clock.frame))
        else:
            self._set_pose(self.skeleton.rest_pose())
        self.target = self.clamp_target(self.end_position)
        if self.effectors:  # their goals to that pose's bones, so that it stays
            effector_edits.goals_to_pose(self)
        self.touch()

    def reset_target(self) -> None:
        """The ball to the end effector as it is now; undoable."""
        self.checkpoint()
        e = self.effectors.current
        self.set_target(self.end_position if e is None else self.fk.ends[e.bone])

    # ---------------------------------------------------------------- solving
    def update(self, dt: float = 0.0) -> None:
        """One frame: finish background jobs, advance playback, run the IK budget."""
        self.poll_jobs()
        if self.motion is not None:
            self.clock.advance(dt)
            if self.clock.frame != self.shown_frame:
                self.show_frame(self.clock.frame)
        if self.ik_enabled and self.dirty:
            self.solve_step()

    def show_frame(self, frame: int) -> None:
        """The motion's pose of ``frame``; the solve starts again from it."""
        self.clock.seek(frame)
        self.shown_frame = self.clock.frame
        self._set_pose(self.motion.pose(self.shown_frame))
        self.dirty = True
        self.history = []  # a new frame is a new solve: the plot starts again

    def solve_step(self) -> IKResult | None:
        """Run the solver from the current pose for one frame's iteration budget."""
        opts = self.options.replace(max_iterations=self.iterations_per_frame)
        try:
            if self.effectors:  # the full-body solve of the effectors
                res = effector_solve.solve(self, opts)
            else:
                res = self.solver.solve(self.pose, self.target, **opts.solve_kwargs())
        except Exception as exc:  # noqa: BLE001 - shown in the window
            self.report_error("IK: " + describe_exception(exc))
            self.dirty = False
            return None
        self._set_pose(res.pose)
        self.result = res
        extend_history(self.history, res.history)
        self.status = res.status if res.status in ("converged", "unreachable") else "iterating"
        self.dirty = self.status == "iterating"
        return res

    def solve_until_done(self, max_frames: int = 1000) -> str:
        """Call :meth:`solve_step` until it converges or gives up (tests, render)."""
        for _ in range(max_frames):
            self.solve_step()
            if not self.dirty:
                break
        return self.status

    # ------------------------------------------------------------ errors, jobs
    def report_error(self, message: str) -> None:
        self.error = message

    def clear_error(self) -> None:
        self.error = None

    def poll_jobs(self) -> None:
        """Apply finished background jobs (errors go to the banner)."""
        self.jobs.poll(lambda exc, path: self.report_error(describe_exception(exc, path)))

    @property
    def busy(self) -> Job | None:
        return self.jobs.busy
