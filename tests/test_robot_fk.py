"""Robots read from MJCF and URDF move exactly as MuJoCo moves them."""

from __future__ import annotations

import numpy as np
import pytest

from ikviewer.core.fk import forward_kinematics
from ikviewer.core.mjcf import load_mjcf
from ikviewer.core.robot import Z_TO_Y
from ikviewer.core.urdf import load_urdf

mujoco = pytest.importorskip("mujoco")

G1_MJCF = "g1_mocap_29dof.xml"
G1_URDF = "g1_custom_collision_29dof.urdf"


def random_qpos(robot, rng, n):
    """(n, nq) qpos: a random free-root pose and joints uniform within their limits."""
    q = np.zeros((n, robot.nq))
    j0 = 0
    if robot.free:
        q[:, :3] = rng.normal(size=(n, 3))
        quat = rng.normal(size=(n, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
        j0 = 7
    lo, hi = robot.joint_limits.T
    lo, hi = np.maximum(lo, -3.0), np.minimum(hi, 3.0)
    q[:, j0:] = rng.uniform(lo, hi, size=(n, len(lo)))
    return q


def our_bodies(robot, qpos):
    """World positions (F, N, 3) and rotations (F, N, 3, 3) of every body, z up."""
    fk = forward_kinematics(robot.skeleton, robot.pose_from_qpos(qpos))
    w, o = robot.body_frames(fk.rotations, fk.starts)
    return o @ Z_TO_Y, Z_TO_Y.T @ w


def mujoco_bodies(model, robot, qpos, names):
    """MuJoCo's body positions and rotations for our qpos (joints mapped by name)."""
    data = mujoco.MjData(model)
    adr = {model.joint(i).name: model.jnt_qposadr[i] for i in range(model.njnt)}
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names]
    pos, rot = [], []
    for q in qpos:
        j0 = 7 if robot.free else 0
        for name, v in zip(robot.joint_names, q[j0:], strict=True):
            data.qpos[adr[name]] = v
        if robot.free and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE:
            data.qpos[:7] = q[:7]
        mujoco.mj_kinematics(model, data)
        pos.append(data.xpos[ids].copy())
        rot.append(data.xmat[ids].reshape(-1, 3, 3).copy())
    return np.array(pos), np.array(rot)


def test_g1_mjcf_fk_equals_mujoco_on_random_joint_vectors(g1_dir):
    path = g1_dir / G1_MJCF
    robot = load_mjcf(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    assert robot.nq == model.nq == 36
    assert robot.joint_names == tuple(model.joint(i).name for i in range(1, model.njnt))
    qpos = random_qpos(robot, np.random.default_rng(7), 200)
    pos, rot = our_bodies(robot, qpos)
    ref_pos, ref_rot = mujoco_bodies(model, robot, qpos, robot.body_names)
    assert np.abs(pos - ref_pos).max() <= 1e-12
    assert np.abs(rot - ref_rot).max() <= 1e-12


def test_qpos_round_trips_through_the_skeleton_pose(g1_dir):
    robot = load_mjcf(g1_dir / G1_MJCF)
    qpos = random_qpos(robot, np.random.default_rng(3), 50)
    back = robot.qpos_from_pose(robot.pose_from_qpos(qpos))
    back[:, 3:7] *= np.sign(back[:, 3:4] * qpos[:, 3:4])  # q and -q are one rotation
    assert np.abs(back - qpos).max() <= 1e-12


def test_g1_urdf_and_mjcf_give_the_same_fk(g1_dir):
    mj = load_mjcf(g1_dir / G1_MJCF)
    ur = load_urdf(g1_dir / G1_URDF)
    assert ur.joint_names == mj.joint_names and ur.nq == mj.nq
    qpos = random_qpos(mj, np.random.default_rng(11), 100)
    p_mj, r_mj = our_bodies(mj, qpos)
    p_ur, r_ur = our_bodies(ur, qpos)
    # the two files round their angles differently (rpy 0.1749 vs quat 0.0873386): ~1e-6 m;
    # their toe links differ by design (0.10 vs 0.12 m ahead of the ankle)
    common = [n for n in ur.body_names if "toe" not in n]
    i_mj = [mj.body_index(n) for n in common]
    i_ur = [ur.body_index(n) for n in common]
    assert len(common) == 36
    assert np.abs(p_mj[:, i_mj] - p_ur[:, i_ur]).max() <= 1e-5
    assert np.abs(r_mj[:, i_mj] - r_ur[:, i_ur]).max() <= 1e-5


SYNTHETIC_MJCF = """<mujoco model="synthetic">
  <compiler angle="degree" eulerseq="zyx"/>
  <default>
    <joint type="hinge" axis="0 0 1"/>
    <default class="tilted">
      <joint axis="0.3 -0.5 0.8" range="-40 70"/>
      <default class="slider"><joint type="slide" axis="1 1 0" range="-0.1 0.2"/></default>
    </default>
  </default>
  <worldbody>
    <geom type="plane" size="5 5 0.1"/>
    <body name="base" pos="0.1 0.2 1.0" euler="10 20 30">
      <freejoint name="float"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.4" size="0.05"/>
      <body name="a" pos="0 0.1 0.4" axisangle="1 2 3 40" childclass="tilted">
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <joint name="j1"/>
        <joint name="j2" pos="0.05 0 0.02" axis="0 -1 0" class="main"/>
        <body name="b" pos="0.2 0 0" quat="0.9 0.1 -0.2 0.3">
          <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
          <joint name="j3" class="slider"/>
          <body name="c" pos="0 0 -0.3" xyaxes="0 1 0 -1 0 0.2">
            <joint name="j4" axis="-1 0 0" range="-90 90"/>
            <geom type="sphere" size="0.03"/>
          </body>
          <body name="d" pos="0.1 0.1 0" zaxis="0 1 1">
            <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><joint name="j5"/>
          </body>
        </body>
      </body>
      <frame pos="0 -0.2 0" euler="0 0 90">
        <body name="e" pos="0.1 0 0">
          <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
          <joint name="j6" axis="0 1 0" range="-10 10"/>
        </body>
      </frame>
    </body>
  </worldbody>
</mujoco>
"""


def test_synthetic_mjcf_with_classes_euler_degrees_slides_and_anchors_equals_mujoco(tmp_path):
    path = tmp_path / "synthetic.xml"
    path.write_text(SYNTHETIC_MJCF)
    robot = load_mjcf(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    assert robot.nq == model.nq
    np.testing.assert_allclose(robot.joint_limits[0], np.deg2rad([-40, 70]))
    assert robot.joint_limits[2].tolist() == [-0.1, 0.2]  # slides in metres, never scaled
    qpos = random_qpos(robot, np.random.default_rng(5), 100)
    pos, rot = our_bodies(robot, qpos)
    ref_pos, ref_rot = mujoco_bodies(model, robot, qpos, robot.body_names)
    assert np.abs(pos - ref_pos).max() <= 1e-12
    assert np.abs(rot - ref_rot).max() <= 1e-12


SYNTHETIC_URDF = """<robot name="arm">
  <link name="base"/>
  <link name="l1">{I}</link><link name="l2">{I}</link><link name="l3">{I}</link>
  <link name="tip">{I}</link>
  <joint name="slide" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.2 0.3" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-0.1" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0.5" rpy="0 0.4 0"/>
    <axis xyz="1 1 1"/><limit lower="-1" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0" rpy="1.2 0 -0.7"/>
  </joint>
  <joint name="weld" type="fixed">
    <parent link="l3"/><child link="tip"/><origin xyz="0 0 0.1" rpy="0 0 1.0"/>
  </joint>
</robot>
""".replace(
    "{I}",
    '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
    "</inertial>",
)


def test_synthetic_urdf_with_prismatic_continuous_and_any_axis_equals_mujoco(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(SYNTHETIC_URDF)
    robot = load_urdf(path)
    assert robot.joint_names == ("slide", "turn", "spin")  # file order
    model = mujoco.MjModel.from_xml_path(str(path))
    qpos = random_qpos(robot, np.random.default_rng(9), 100)
    qpos[:, :7] = [0, 0, 0, 1, 0, 0, 0]  # MuJoCo loads a URDF with a fixed base
    names = ["l1", "l2", "l3"]  # MuJoCo fuses the fixed base and the welded tip
    pos, rot = our_bodies(robot, qpos)
    ref_pos, ref_rot = mujoco_bodies(model, robot, qpos, names)
    idx = [robot.body_index(n) for n in names]
    assert np.abs(pos[:, idx] - ref_pos).max() <= 1e-12
    assert np.abs(rot[:, idx] - ref_rot).max() <= 1e-12
