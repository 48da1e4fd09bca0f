"""Export an ikviewer skeleton, or one chain of it, to URDF for the peer libraries.

ikviewer's FK (``docs/conventions.md``): ``G_i = G_p @ L_i @ M_i`` with ``L_i = C_p^T C_i``
and, for ``dof rx ry rz`` with values (a, b, c), ``M_i = Rz(c) @ Ry(b) @ Rx(a)`` (the first
listed acts first). Start ``s_i = e_p``; end ``e_i = s_i + G_i @ (C_i^T d_i) * len_i``.

In URDF each bone becomes a run of joints from its parent's link:

- the first joint carries the fixed part: origin translation = the parent's local bone
  vector ``C_p^T d_p * len_p`` (zero for the root and for the first bone of a chain) and
  origin rotation ``L_i``;
- then one revolute joint per rotation dof, in *reverse* dof order (``rz``, ``ry``,
  ``rx`` for ``dof rx ry rz``), because the joint nearest the parent multiplies first
  from the left;
- the link after the last joint is named after the bone: its frame is ``(G_i, s_i)``;
- a fixed joint to a link ``<bone>_end`` at ``C_i^T d_i * len_i``: the bone's end point.

The whole skeleton (``skeleton_urdf``) puts the root on a fixed world base: a fixed
offset to ``root.position``, prismatic joints for the root translations (world axes),
revolute joints for its rotations (reversed), then ``O`` as a fixed rotation. A chain
(``chain_urdf``) is rooted at the start bone's start point, in its parent's world
rotation at a given pose; bones above the chain stay frozen there.

Only rotation dofs on bones, plus root translations, are supported (all the real files).
Each export also returns ``dof_joints``: for each pose index it covers, the URDF joint name,
so a caller can map an ikviewer pose to the peer's own joint vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ikviewer.core._kernels import pack_skeleton
from ikviewer.core.fk import forward_kinematics

_AXIS = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
#: limit used for dofs without one (+-inf in ikviewer): URDF revolute joints need a number
FREE_LIMIT = 1.0e4


@dataclass
class UrdfExport:
    """``xml``: the URDF text; ``dof_joints``: {pose index: joint name};
    ``base``: the base link's name; ``tips``: {bone name: its end link name};
    ``links``: {bone name: its link name}."""

    xml: str
    dof_joints: dict[int, str]
    base: str
    tips: dict[str, str] = field(default_factory=dict)
    links: dict[str, str] = field(default_factory=dict)

    @property
    def joint_names(self) -> list[str]:
        """Movable joints, in pose-index order."""
        return [self.dof_joints[k] for k in sorted(self.dof_joints)]

    def write(self, path) -> str:
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.xml)
        return str(path)


def rpy_from_matrix(r: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw (``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``) of a rotation matrix;
    checked to reproduce ``r`` to 1e-12."""
    r = np.asarray(r, dtype=np.float64)
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) > 1e-9:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put it all in roll
        yaw = 0.0
        roll = math.atan2(-r[1, 2], r[1, 1])
    back = matrix_from_rpy(roll, pitch, yaw)
    if np.max(np.abs(back - r)) > 1e-12:
        raise ValueError(f"rpy round trip lost precision: {np.max(np.abs(back - r)):.3g}")
    return roll, pitch, yaw


def matrix_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _f(x: float) -> str:
    return repr(float(x))


class _Builder:
    def __init__(self, name: str):
        self.name = name
        self.parts: list[str] = []
        self.dof_joints: dict[int, str] = {}

    def link(self, name: str) -> str:
        # a tiny inertia at the link origin: pybullet then uses the URDF frame as the
        # link frame (its IK works on the inertial frame), and nobody warns
        self.parts.append(
            f'  <link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/>'
            f'<mass value="0.001"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" '
            f'iyz="0" izz="1e-6"/></inertial></link>'
        )
        return name

    def joint(
        self,
        name: str,
        kind: str,
        parent: str,
        child: str,
        xyz=(0.0, 0.0, 0.0),
        rot=None,
        axis=None,
        limit=None,
    ) -> None:
        rpy = (0.0, 0.0, 0.0) if rot is None else rpy_from_matrix(rot)
        s = (
            f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{" ".join(map(_f, xyz))}" '
            f'rpy="{" ".join(map(_f, rpy))}"/>'
        )
        if axis is not None:
            s += f'<axis xyz="{" ".join(str(a) for a in axis)}"/>'
        if limit is not None:
            lo, hi = (
                max(float(v), -FREE_LIMIT) if i == 0 else min(float(v), FREE_LIMIT)
                for i, v in enumerate(limit)
            )
            s += f'<limit lower="{_f(lo)}" upper="{_f(hi)}" effort="100" velocity="100"/>'
        s += "</joint>"
        self.parts.append(s)

    def xml(self) -> str:
        return (
            f'<?xml version="1.0"?>\n<robot name="{self.name}">\n'
            + "\n".join(self.parts)
            + "\n</robot>\n"
        )


def _bone_joints(b: _Builder, sk, i: int, parent_link: str, xyz, rot) -> str:
    """Joints of bone i from ``parent_link``; returns the bone's link name."""
    name = sk.names[i]
    d0 = int(sk.dof_start[i])
    dofs = list(sk.dofs[i])
    for t in dofs:
        if t not in ("rx", "ry", "rz"):
            raise ValueError(f"bone {name!r}: dof {t!r} is not supported by the URDF export")
    prev = parent_link
    order = list(range(len(dofs)))[::-1]  # reverse dof order from the parent outwards
    if not order:
        b.joint(f"{name}__fixed", "fixed", prev, b.link(name), xyz, rot)
        return name
    for n, k in enumerate(order):
        last = n == len(order) - 1
        child = b.link(name if last else f"{name}__{dofs[k]}")
        jname = f"{name}_{dofs[k]}"
        b.joint(
            jname,
            "revolute",
            prev,
            child,
            xyz if n == 0 else (0.0, 0.0, 0.0),
            rot if n == 0 else None,
            axis=_AXIS[dofs[k][1]],
            limit=sk.limits[d0 + k],
        )
        b.dof_joints[d0 + k] = jname
        prev = child
    return name


def _tip(b: _Builder, sk, i: int, ldir: np.ndarray) -> str:
    name = sk.names[i]
    tip = b.link(f"{name}_end")
    b.joint(f"{name}__tip", "fixed", name, tip, ldir * sk.lengths[i])
    return tip


def skeleton_urdf(sk, name: str = "skeleton") -> UrdfExport:
    """The whole skeleton, root dofs included, on a fixed world base ``world``."""
    _ip, fp, _kind = pack_skeleton(sk)
    b = _Builder(name)
    base = b.link("world")
    # root: position, translations (world axes), rotations (reversed), then O
    root_dofs = list(sk.dofs[0])
    trans = [k for k, t in enumerate(root_dofs) if t in ("tx", "ty", "tz")]
    rots = [k for k, t in enumerate(root_dofs) if t in ("rx", "ry", "rz")]
    prev = base
    first = True
    for k in trans + rots[::-1]:
        t = root_dofs[k]
        child = b.link(f"root__{t}")
        jname = f"root_{t}"
        b.joint(
            jname,
            "prismatic" if t[0] == "t" else "revolute",
            prev,
            child,
            sk.root_position if first else (0.0, 0.0, 0.0),
            axis=_AXIS[t[1]],
            limit=sk.limits[k],
        )
        b.dof_joints[int(sk.dof_start[0]) + k] = jname
        prev, first = child, False
    b.joint(
        "root__O",
        "fixed",
        prev,
        b.link("root"),
        sk.root_position if first else (0.0, 0.0, 0.0),
        sk.root_frame,
    )
    out = UrdfExport("", {}, base, {}, {"root": "root"})
    for i in range(1, sk.n_bones):
        p = int(sk.parents[i])
        xyz = np.zeros(3) if p == 0 else fp[p, 9:12] * sk.lengths[p]
        out.links[sk.names[i]] = _bone_joints(b, sk, i, sk.names[p], xyz, fp[i, :9].reshape(3, 3))
    for i in range(1, sk.n_bones):
        out.tips[sk.names[i]] = _tip(b, sk, i, fp[i, 9:12])
    out.xml = b.xml()
    out.dof_joints = dict(b.dof_joints)
    return out


def chain_bones(sk, start, end) -> list[int]:
    """Bone indices from ``start`` down to ``end`` (both included)."""
    s, e = sk.bone_index(start), sk.bone_index(end)
    up = sk.ancestors(e)
    if s not in up:
        raise ValueError(f"{sk.names[s]!r} is not an ancestor of {sk.names[e]!r}")
    return up[: up.index(s) + 1][::-1]


def chain_urdf(sk, start, end, pose=None, name: str = "chain") -> UrdfExport:
    """The chain ``start .. end`` as a serial URDF robot: base link ``base`` at the start
    bone's start point with its parent's world rotation at ``pose`` (default rest), tip
    link ``<end>_end`` at the end bone's end point. ``dof_joints`` maps the chain's pose
    indices (in the skeleton's own pose layout) to joints."""
    pose = sk.rest_pose() if pose is None else np.asarray(pose, dtype=np.float64)
    bones = chain_bones(sk, start, end)
    if bones[0] == 0:
        raise ValueError("chain_urdf starts below the root; use skeleton_urdf for the root")
    _ip, fp, _kind = pack_skeleton(sk)
    fk = forward_kinematics(sk, pose)
    p0 = int(sk.parents[bones[0]])
    b = _Builder(name)
    base = b.link("world")
    b.joint("base__pose", "fixed", base, b.link("base"), fk.starts[bones[0]], fk.rotations[p0])
    out = UrdfExport("", {}, base)
    prev_link, prev_bone = "base", None
    for i in bones:
        xyz = np.zeros(3) if prev_bone is None else fp[prev_bone, 9:12] * sk.lengths[prev_bone]
        prev_link = _bone_joints(b, sk, i, prev_link, xyz, fp[i, :9].reshape(3, 3))
        out.links[sk.names[i]] = prev_link
        prev_bone = i
    out.tips[sk.names[bones[-1]]] = _tip(b, sk, bones[-1], fp[bones[-1], 9:12])
    out.xml = b.xml()
    out.dof_joints = dict(b.dof_joints)
    return out
