"""Robot files at the edge: which reader by extension, and robot motions as NPZ or CSV.

A robot motion file holds, per frame, MuJoCo's qpos layout (free-joint position in metres,
quaternion w x y z, then each joint in the robot's qpos order; z up):

- ``.npz``: arrays ``qpos`` (F, nq), ``root_pos`` (F, 3), ``root_quat`` (F, 4, w x y z),
  ``dof_pos`` (F, J), ``joint_names`` (J,), ``fps`` (scalar);
- ``.csv``: a header row, then one row a frame: ``root_pos_x, root_pos_y, root_pos_z,
  root_quat_w, root_quat_x, root_quat_y, root_quat_z``, then one column per joint (its
  name), all in qpos order; the rate is not stored (given, or 30 frames/s).
"""

from __future__ import annotations

import io
import weakref
from pathlib import Path

import numpy as np

from ..errors import InputError, RobotError
from .lexer import read_bytes
from .robot import Robot
from .skeleton import Motion, Skeleton

ROBOT_SUFFIXES = (".xml", ".mjcf", ".urdf")
_ROBOTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_ROOT_COLUMNS = ("root_pos_x", "root_pos_y", "root_pos_z") + tuple(f"root_quat_{c}" for c in "wxyz")


def is_robot_file(path: str | Path) -> bool:
    """True when ``path`` names an MJCF (``.xml``, ``.mjcf``) or URDF file."""
    return Path(path).suffix.lower() in ROBOT_SUFFIXES


def load_robot(path: str | Path) -> Robot:
    """A robot from an MJCF or URDF file (by extension); its skeleton is remembered so
    that :func:`robot_of` finds the robot again (for drawing its meshes)."""
    if Path(path).suffix.lower() == ".urdf":
        from .urdf import load_urdf

        robot = load_urdf(path)
    else:
        from .mjcf import load_mjcf

        robot = load_mjcf(path)
    _ROBOTS[robot.skeleton] = robot
    return robot


def robot_of(skeleton: Skeleton) -> Robot | None:
    """The robot whose skeleton this is (from :func:`load_robot`), or None."""
    return _ROBOTS.get(skeleton)


def csv_header(robot: Robot) -> list[str]:
    """The CSV columns of a robot motion (qpos order)."""
    return list(_ROOT_COLUMNS if robot.free else ()) + list(robot.joint_names)


def motion_arrays(robot: Robot, motion: Motion) -> dict[str, np.ndarray]:
    """The NPZ arrays of a motion on ``robot``'s skeleton (see the module's docstring)."""
    qpos = robot.qpos_from_pose(motion.values)
    j0 = 7 if robot.free else 0
    out = {"qpos": qpos}
    if robot.free:
        out["root_pos"], out["root_quat"] = qpos[:, 0:3], qpos[:, 3:7]
    else:
        out["root_pos"] = np.zeros((qpos.shape[0], 3))
        out["root_quat"] = np.tile([1.0, 0.0, 0.0, 0.0], (qpos.shape[0], 1))
    out["dof_pos"] = qpos[:, j0:]
    out["joint_names"] = np.array(robot.joint_names)
    out["fps"] = np.array(float(motion.frame_rate))
    return out


def save_robot_motion(robot: Robot, motion: Motion, path: str | Path) -> None:
    """Write ``motion`` as ``.npz`` or ``.csv`` (by extension), atomically."""
    from .files import write_atomic

    arrays = motion_arrays(robot, motion)
    if Path(path).suffix.lower() == ".csv":
        buf = io.StringIO()
        np.savetxt(
            buf,
            arrays["qpos"],
            delimiter=",",
            fmt="%.17g",
            header=",".join(csv_header(robot)),
            comments="",
        )
        write_atomic(path, buf.getvalue())
        return
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    write_atomic(path, buf.getvalue())


def load_robot_motion(robot: Robot, path: str | Path, fps: float | None = None) -> Motion:
    """A motion on ``robot``'s skeleton from a ``.npz`` or ``.csv`` qpos file."""
    p = Path(path)
    try:
        if p.suffix.lower() == ".csv":
            text = read_bytes(p).decode("utf-8")
            header = text.splitlines()[0].split(",") if text else []
            if [h.strip() for h in header] != csv_header(robot):
                raise RobotError("the header row is not this robot's qpos columns", p, 1)
            qpos = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
            rate = 30.0 if fps is None else fps
        else:
            with np.load(io.BytesIO(read_bytes(p)), allow_pickle=False) as z:
                qpos = np.asarray(z["qpos"], dtype=np.float64)
                rate = float(z["fps"]) if fps is None and "fps" in z else (fps or 30.0)
    except (OSError, ValueError, KeyError) as e:
        raise RobotError(f"cannot read the robot motion: {e}", p) from None
    if qpos.ndim != 2 or qpos.shape[1] != robot.nq or not np.all(np.isfinite(qpos)):
        raise RobotError(f"qpos must be finite, (frames, {robot.nq}); got {qpos.shape}", p)
    try:
        return Motion(robot.skeleton, robot.pose_from_qpos(qpos), frame_rate=rate, path=str(p))
    except InputError as e:
        raise RobotError(str(e), p) from None
