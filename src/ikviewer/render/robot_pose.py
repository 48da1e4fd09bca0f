"""What a scene holds to draw a robot's meshes (no GL here: the app's scene code uses it)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.robot import Robot


@dataclass
class RobotPose:
    """What :class:`RobotMeshes` draws: the robot and its bodies' world frames
    ``rotations`` (N, 3, 3) and ``origins`` (N, 3), in the scene's (y-up) world; the
    meshes drawn ``scale`` times their size (a robot shown at another's size)."""

    robot: Robot
    rotations: np.ndarray
    origins: np.ndarray
    scale: float = 1.0


def robot_pose(robot: Robot, fk) -> RobotPose:
    """The :class:`RobotPose` of one FK result (rotations (B, 3, 3), starts (B, 3))."""
    rot, origin = robot.body_frames(fk.rotations, fk.starts)
    return RobotPose(robot, rot, origin)


def robot_meshes(skeleton, fk) -> RobotPose | None:
    """The :class:`RobotPose` to draw when ``skeleton`` is a robot's (read by
    ``core.robot_io.load_robot``), else None."""
    from ..core.robot_io import robot_of

    robot = robot_of(skeleton)
    return None if robot is None else robot_pose(robot, fk)
