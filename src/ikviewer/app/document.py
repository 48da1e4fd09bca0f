"""Document operations on an :class:`AppState`: open a file (the one function that maps a
file to what it loads), save the pose, bake the motion with IK (a cancellable job whose
inputs are snapshotted on the GUI thread)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.amc import load_motion
from ..core.asf import load_skeleton
from ..core.clip.bake import bake_chain
from ..core.formats import load_files
from ..core.options import SolverOptions
from ..core.skeleton import Motion, Skeleton
from ..errors import InputError
from . import effector_edits, effector_solve, saving
from .jobs import Job, frames_progress, writing
from .state import AppState, describe_exception

#: what an opened file holds, by suffix (lower case): the Open dialog's filter is built
#: from this table too (dialogs.py)
OPENABLE = {".asf": "skeleton", ".amc": "motion", ".bvh": "skeleton and motion"}
#: what a motion can be saved as, by suffix (the Save dialogs' filters too)
SAVEABLE = {".amc": "AMC motion", ".bvh": "BVH motion"}


def state_from_files(asf: str | Path, amc: str | Path | None = None, *, settings=None) -> AppState:
    """Load files (raising ikviewer errors) and build a state on them: an ASF (+ AMC) or
    a BVH (its own motion, or the one of ``amc``)."""
    sk, mo = load_files(asf, amc)
    st = AppState(sk, mo, settings=settings)
    st.skeleton_path, st.motion_path = str(asf), (str(amc) if amc else None)
    remember(st, asf)
    if amc:
        remember(st, amc)
    effector_edits.restore_beside(st)
    return st


def remember(state: AppState, path: str | Path) -> None:
    """Add ``path`` to the recent files (when the state has settings)."""
    if state.settings is not None:
        state.settings.add_recent(path)


def open_path(state: AppState, path: str | Path, background: bool = False) -> bool | Job:
    """Open a dropped or chosen file by its suffix (see :data:`OPENABLE`); errors go to
    the banner and the scene stays. A motion loads in a thread with ``background``."""
    kind = OPENABLE.get(Path(path).suffix.lower())
    if kind == "skeleton":
        return load_skeleton_file(state, path)
    if kind == "motion":
        return load_motion_file(state, path, background=background)
    if kind == "skeleton and motion":
        return load_bvh_file(state, path)
    *first, last = OPENABLE
    names = f"{', '.join(first)} or {last}"
    state.report_error(f"{path}: not an {names} file")
    return False


def load_skeleton_file(state: AppState, path: str | Path) -> bool:
    """Load an ASF (dropping the motion); on any error the scene stays and the error
    is recorded. True on success."""
    try:
        state.set_scene(load_skeleton(path), None)
    except Exception as exc:  # noqa: BLE001 - the app must not die of bad input
        state.report_error(describe_exception(exc, path))
        return False
    state.skeleton_path, state.motion_path = str(path), None
    state.clear_error()
    remember(state, path)
    return True


def load_bvh_file(state: AppState, path: str | Path) -> bool:
    """Load a BVH: its skeleton and its motion (if it has frames) replace the scene."""
    try:
        sk, mo = load_files(path)
        state.set_scene(sk, mo)
    except Exception as exc:  # noqa: BLE001 - the app must not die of bad input
        state.report_error(describe_exception(exc, path))
        return False
    state.skeleton_path = str(path)
    state.motion_path = str(path) if mo is not None else None
    state.clear_error()
    remember(state, path)
    if mo is not None:
        effector_edits.restore_beside(state)
    return True


def _apply_motion(state: AppState, motion: Motion, path: str | Path) -> None:
    if motion.skeleton is not state.skeleton:
        raise InputError(f"{path}: the skeleton changed while the motion was loading")
    state.set_motion(motion)
    state.motion_path = str(path)
    state.clear_error()
    remember(state, path)
    effector_edits.restore_beside(state)


def load_motion_file(state: AppState, path: str | Path, background: bool = False) -> bool | Job:
    """Load an AMC for the current skeleton; with ``background`` it runs in a thread
    (returns the :class:`Job`; ``state.update`` applies it when done)."""
    sk = state.skeleton
    if background:
        job = Job(
            "load",
            lambda progress: load_motion(path, sk, progress=progress),
            lambda motion: _apply_motion(state, motion, path),
            str(path),
        )
        return state.jobs.add(job)
    try:
        _apply_motion(state, load_motion(path, sk), path)
    except Exception as exc:  # noqa: BLE001
        state.report_error(describe_exception(exc, path))
        return False
    return True


def save_pose(state: AppState, path: str | Path) -> bool:
    """The pose shown now as a one-frame motion, AMC or BVH by the suffix of ``path``
    (see ``saving.write_motion``)."""
    try:
        pose = Motion(skeleton=state.skeleton, values=state.pose[None].copy())
        asf = saving.write_motion(pose, path, state.skeleton_path)
    except Exception as exc:  # noqa: BLE001
        state.report_error(describe_exception(exc, path))
        return False
    state.notice = saving.saved_line("the pose", path, asf)
    return True


@dataclass(frozen=True)
class BakeInputs:
    """What a bake reads, copied on the GUI thread before the worker starts."""

    skeleton: Skeleton
    motion: Motion
    start: int
    end: int
    include_root: bool
    target: np.ndarray
    options: SolverOptions
    #: the effectors (effector_solve.BodyBake) or None: the chain toward the target
    body: object = None

    @classmethod
    def of(cls, state: AppState) -> BakeInputs:
        if state.motion is None:
            raise InputError("no motion loaded: save the pose instead")
        return cls(
            state.skeleton,
            state.motion,
            state.start_bone,
            state.end_bone,
            state.include_root,
            state.target.copy(),
            state.options,
            effector_solve.BodyBake.of(state.effectors),
        )


def bake_motion(inp: BakeInputs, progress: Callable[[float], None] | None = None) -> Motion:
    """The whole motion with the effectors applied (when there are any, else the chain
    solved toward the target) on every frame (each frame starts from the motion's pose,
    as in playback); ``progress(f)`` every 16 frames (it may raise to stop the bake)."""
    sk, mo = inp.skeleton, inp.motion
    if inp.body is not None:  # the effectors on every frame
        out = effector_solve.bake(inp.body, sk, mo, inp.options, progress)
    else:
        out = _bake_chain(inp, progress)
    return Motion(
        skeleton=sk,
        values=out,
        frame_numbers=mo.frame_numbers.copy(),
        frame_rate=mo.frame_rate,
        angle_unit=mo.angle_unit,
    )


def _bake_chain(inp: BakeInputs, progress) -> np.ndarray:
    return bake_chain(
        inp.skeleton,
        inp.motion.values,
        inp.start,
        inp.end,
        inp.target,
        include_root=inp.include_root,
        options=inp.options,
        progress=progress,
    )


def save_baked_motion(state: AppState, path: str | Path, background: bool = False) -> bool | Job:
    """Save :func:`bake_motion` of the state as it is now, AMC or BVH by the suffix of
    ``path``; in a cancellable thread with ``background``."""
    try:
        inputs = BakeInputs.of(state)
    except InputError as exc:
        state.report_error(str(exc))
        return False

    skeleton_path = state.skeleton_path

    def run(progress):
        if progress is None:
            return saving.write_motion(bake_motion(inputs), path, skeleton_path)
        baked = bake_motion(inputs, frames_progress(progress, inputs.motion.n_frames))
        writing(progress, path)
        return saving.write_motion(baked, path, skeleton_path)

    def done(asf):
        state.notice = saving.saved_line("the motion with IK", path, asf)

    if background:
        return state.jobs.add(Job("save", run, done, str(path)))
    try:
        asf = run(None)
    except Exception as exc:  # noqa: BLE001
        state.report_error(describe_exception(exc, path))
        return False
    done(asf)
    return True
