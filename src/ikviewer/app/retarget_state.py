"""The viewer's retarget (File > Retarget onto...): a target skeleton (ASF, BVH) or robot
(MJCF, URDF) beside the take, the core's retarget run as a job with progress, its bone
map edited (undo steps of the window), the target drawn beside the source or over it in
sync, the results saved.

Every figure and motion is the core's (``core.retarget.retarget``,
``core.robot_retarget.retarget_to_robot``); here: which files, which map, where the
second character is drawn (:class:`Placement`) and what the panel says.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.fk import forward_kinematics
from ..core.formats import load_files
from ..core.robot import Robot
from ..core.robot_io import is_robot_file, load_robot
from ..core.skeleton import Motion, Skeleton
from ..errors import InputError
from ..render.robot_pose import RobotPose
from ..render.scene import Scene
from . import saving
from .jobs import Job
from .state import AppState, covered_space, describe_exception

#: the second character's bones and joints (sRGB), apart from the source's grey
PARTNER_COLOURS = {"bone": (0.93, 0.63, 0.36), "joint": (0.98, 0.76, 0.52)}
#: how far beside the source the target stands, in the source's sizes
BESIDE = 0.8
LAYOUTS = ("side", "overlay")


@dataclass(frozen=True)
class Target:
    """A retarget's target: its ``skeleton``, the file it came from, the robot (or None)."""

    skeleton: Skeleton
    path: str
    robot: Robot | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """What a bone map may send a source bone to: bones, or a robot's bodies."""
        return self.robot.body_names if self.robot is not None else self.skeleton.names

    def name_of_bone(self, bone: int) -> str:
        """The map's name for a picked bone: the bone's, or its robot body's."""
        if self.robot is None:
            return self.skeleton.names[bone]
        return self.robot.body_names[body_of_bone(self.robot, bone)]


def load_target(path: str | Path) -> Target:
    """The target at ``path``: MJCF/URDF as a robot, else ASF or BVH (its skeleton)."""
    if is_robot_file(path):
        robot = load_robot(path)
        return Target(robot.skeleton, str(path), robot)
    sk, _ = load_files(path)
    return Target(sk, str(path))


def beside_scene(state: AppState, target_path, motion_path, frame: int, layout: str = "side"):
    """A target and its motion read from files (a retarget's output: ASF/BVH + AMC/BVH,
    or a robot + NPZ/CSV/AMC) as the second character of ``state``'s scene at ``frame``,
    placed as the window places it (``ikviewer render --beside``)."""
    if is_robot_file(target_path):
        from ..core.robot_io import load_robot_motion

        target = load_target(target_path)
        if Path(motion_path).suffix.lower() in (".npz", ".csv"):
            motion = load_robot_motion(target.robot, motion_path)
        else:
            motion = load_files(target_path, motion_path)[1]
            motion = Motion(target.skeleton, motion.values, frame_rate=motion.frame_rate)
    else:
        sk, motion = load_files(target_path, motion_path)
        target = Target(sk, str(target_path))
    if motion is None:
        raise InputError(f"--beside: {motion_path}: no frames to show")
    placement = Placement.of(state, target, motion)
    return partner_scene(state, target, motion, placement, frame=frame, layout=layout)


def body_of_bone(robot: Robot, bone: int) -> int:
    """The robot body a bone of its skeleton belongs to (a connector bone: its parent's)."""
    sk = robot.skeleton
    owner: dict[int, int] = {}
    for n, last in enumerate(robot.body_bone):
        b, first = int(last), int(robot.body_first[n])
        while b not in owner:
            owner[b] = n
            if b in (first, 0):
                break
            b = int(sk.parents[b])
    b = int(bone)
    while b not in owner and b > 0:
        b = int(sk.parents[b])
    return owner.get(b, 0)


def default_map(source: Skeleton, target: Target) -> dict[str, str]:
    """The map a retarget starts with: the core's (a preset, names, topology)."""
    if target.robot is not None:
        from ..core.robot_retarget import preset_map

        return preset_map(source, target.robot)
    from ..core.retarget import auto_map

    return auto_map(source, target.skeleton)


@dataclass(frozen=True)
class Outcome:
    """A finished retarget: the target ``motion`` and the core's ``report``."""

    motion: Motion
    report: dict


def run_retarget(source: Skeleton, take: Motion, target: Target, mapping, progress=None):
    """The core's retarget of ``take`` onto ``target`` with ``mapping`` (an
    :class:`Outcome`); ``progress(fraction)`` as it goes (it may raise: Cancel)."""
    if target.robot is not None:
        from ..core.robot_retarget import RobotRetargetOptions, retarget_to_robot

        opts = RobotRetargetOptions(frame_rate=take.frame_rate)
        res = retarget_to_robot(source, take, target.robot, mapping, opts, progress=progress)
        return Outcome(res.motion, res.report)
    from ..core.retarget import RetargetOptions, check_map, retarget

    mapping = check_map(source, target.skeleton, mapping)
    opts = RetargetOptions(frame_rate=take.frame_rate)
    res = retarget(source, take, target.skeleton, mapping, opts, progress=progress)
    return Outcome(res.motion, res.report)


def report_lines(report: dict) -> list[str]:
    """The report's figures as the panel shows them (a rig's or a robot's report)."""
    n = report["frames"]
    lines = [f"{n} frames, {len(report['bone_map'])} bones mapped"]
    if "foot_slide_mm" in report:  # a robot's (docs/robots.md)
        lines += [
            f"foot slide {report['foot_slide_mm']:.2f} mm, off the floor "
            f"{report['foot_height_mm']:.2f} mm ({len(report['contacts'])} contacts)",
            f"effector error median {1000 * report['median_error_m']:.1f} mm, "
            f"first frame {1000 * report['first_frame_error_m']:.1f} mm",
            f"limit violations {report['limit_violations']}, largest joint step "
            f"{report['max_joint_step_deg']:.1f} deg (source {report['source_max_step_deg']:.1f})",
        ]
    else:
        before = max(report["slide_before"], default=0.0)
        after = max(report["slide_after"], default=0.0)
        err = report["effector_error"]
        lines += [
            f"foot slide {before:.3g} -> {after:.3g} file units ({len(report['contacts'])} "
            "contacts)",
            f"effector error median {err['median']:.2g}, max {err['max']:.2g} x height",
            f"limit clamps {report['limit_clamps']}, largest dof step "
            f"{report['max_dof_step_deg']:.1f} deg",
        ]
        if report["unmapped"]:
            lines.append(f"unmapped (rest rotation): {', '.join(report['unmapped'])}")
    lines.append(f"{report['seconds']:.2f} s ({n / max(report['seconds'], 1e-9):.0f} frames/s)")
    return lines


@dataclass(frozen=True)
class Placement:
    """Where the second character is drawn in the source's world: ``p' = turn (p -
    anchor) scale + to + offset`` (``turn``: back to the source's way, for a robot the
    inverse of the turn its retarget gave the source; ``scale``: drawn at the source's
    height; ``anchor``/``to``: the first frame's root over each one's floor; ``offset``:
    beside, across the take's way, or none when overlaid)."""

    scale: float
    anchor: np.ndarray
    to: np.ndarray
    beside: np.ndarray
    turn: np.ndarray

    @classmethod
    def of(cls, state: AppState, target: Target, motion: Motion, mapping=None) -> Placement:
        src = forward_kinematics(state.skeleton, state.motion.values[[0, -1]]).starts[:, 0]
        tgt0 = forward_kinematics(target.skeleton, motion.values[0]).starts[0]
        floor_t = 0.0 if target.robot is not None else covered_space(target.skeleton, motion)[0][1]
        anchor = np.array([tgt0[0], floor_t, tgt0[2]])
        to = np.array([src[0, 0], state.extent[0][1], src[0, 2]])
        way = src[1] - src[0]
        way[1] = 0.0
        across = np.array([1.0, 0.0, 0.0])
        if np.linalg.norm(way) > 0.5 * state.size:
            across = np.array([-way[2], 0.0, way[0]]) / np.linalg.norm(way)
        scale = state.skeleton.height() / max(target.skeleton.height(), 1e-12)
        turn = np.eye(3)
        if target.robot is not None:
            from ..core.robot_retarget import facing_turn

            mapping = mapping if mapping is not None else default_map(state.skeleton, target)
            turn = facing_turn(state.skeleton, target.robot, mapping).T
        return cls(float(scale), anchor, to, BESIDE * state.size * across, turn)

    def apply(self, points: np.ndarray, layout: str) -> np.ndarray:
        """(..., 3) target-world points where the source's scene draws them."""
        shift = self.to + (self.beside if layout == "side" else 0.0)
        return ((points - self.anchor) @ self.turn.T) * self.scale + shift


def partner_scene(
    state: AppState,
    target: Target,
    motion: Motion,
    placement: Placement,
    *,
    frame: int,
    layout: str = "side",
    marked: int | None = None,
    hovered: int | None = None,
) -> Scene:
    """The target at ``frame`` as the second character of ``state``'s scene, the bone
    ``marked`` (the selected source bone's target) in the chain colour."""
    from .scene_view import bone_radius

    f = min(max(int(frame), 0), motion.n_frames - 1)
    fk = forward_kinematics(target.skeleton, motion.values[f])
    starts = placement.apply(fk.starts, layout)
    ends = placement.apply(fk.ends, layout)
    meshes = None
    if target.robot is not None:
        rot, origin = target.robot.body_frames(fk.rotations, fk.starts)
        rot = placement.turn @ rot
        meshes = RobotPose(target.robot, rot, placement.apply(origin, layout), placement.scale)
    return Scene.from_positions(
        starts,
        ends,
        chain=[] if marked is None else [marked],
        hovered=hovered,
        bone_radius=bone_radius(state),
        colors=PARTNER_COLOURS,
        show_grid=False,
        meshes=meshes,
    )


def write_target_motion(target: Target, motion: Motion, path: str | Path) -> Path | None:
    """The target motion at ``path`` as the command line writes it: a robot's ``.npz``,
    ``.csv``, ``.amc`` or ``.bvh`` (``cli_robot.write_robot_output``), a rig's AMC or BVH
    (``saving.write_motion``: an ASF beside an AMC of a BVH rig). Returns that ASF."""
    suffix = Path(path).suffix.lower()
    if target.robot is not None:
        from ..cli_robot import write_robot_output

        write_robot_output(target.robot, motion, path)
        return None
    if suffix in (".npz", ".csv"):
        raise InputError(f"{path}: NPZ and CSV hold a robot's qpos; save this rig as AMC or BVH")
    return saving.write_motion(motion, path, target.path)


def report_error(state: AppState, exc: BaseException, path=None) -> None:
    state.report_error(describe_exception(exc, path))


def retarget_job(state: AppState, target: Target, mapping: dict, done) -> Job:
    """The retarget of the state's take as a job (inputs copied now, on the GUI
    thread); ``done(outcome)`` on the GUI thread when it finishes."""
    source, take = state.skeleton, state.motion
    values = Motion(source, take.values.copy(), frame_rate=take.frame_rate)
    mapping = dict(mapping)

    def run(progress):
        return run_retarget(source, values, target, mapping, progress)

    return state.jobs.add(Job("retarget", run, done, target.path))
