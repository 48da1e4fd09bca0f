"""Robot kinematic trees (read from MJCF or URDF) as ikviewer skeletons.

A robot is a tree of rigid bodies; each body has a pose relative to its parent (``pos``,
``rot``), zero or more joints (hinges and slides about an axis through an anchor, both in
the body's frame, applied in order), and geoms to draw. :func:`build_robot` turns it into a
:class:`~ikviewer.core.skeleton.Skeleton` whose FK is the robot's FK, exactly:

- the root bone is the body with the free joint (dofs ``tx ty tz rz rx ry``: yaw, about the
  skeleton's vertical axis, is applied last, so turning never meets gimbal lock), or the
  world (no dofs) for a fixed base;
- each joint is a bone starting at its anchor with one dof; the bone's axis frame is the
  body's rest frame turned so that the joint axis is the dof's axis (``rx``/``ry``/``rz``
  for a hinge, ``tx``/``ty``/``tz`` for a slide);
- a body's last joint bone (its *frame bone*; a dof-less bone for a body without joints)
  reaches to its first child's attachment point; other children hang from dof-less
  connector bones (named ``<child>_attach``) from there;
- robots are z up; the skeleton world is y up like ASF/BVH: the root's pre-set orientation
  ``O`` holds the turn (x stays x, z becomes y), so every other rest quantity is in the
  robot's own axes and metres.

Units: metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, RobotError
from .rotations import (
    axis_frame_angles,
    best_axis_order,
    euler_matrix,
    matrix_quat,
    quat_matrix,
    vector_turn,
)
from .skeleton import Skeleton

#: z-up robot coordinates -> the skeleton's y-up world (a turn of -90 degrees about x)
Z_TO_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
ROOT_DOFS = ("tx", "ty", "tz", "rz", "rx", "ry")
_ROOT_ORDER = "ZXY"  # the fixed-axis order of ROOT_DOFS' rotations


@dataclass
class RobotJoint:
    """A hinge (``kind`` "hinge", radians) or slide ("slide", metres) joint: unit
    ``axis`` (3,) and ``anchor`` (3,) in the body frame, ``limits`` (2,) (+-inf if none)."""

    name: str
    kind: str
    axis: np.ndarray
    anchor: np.ndarray
    limits: np.ndarray


@dataclass
class RobotGeom:
    """A shape to draw on a body: ``kind`` "mesh" (``mesh`` a file path, ``scale`` (3,)),
    "capsule"/"cylinder" (``size`` radius, half-length along local z), "sphere" (radius)
    or "box" (half-sizes); placed at ``pos`` (3,) metres, ``rot`` (3, 3) in the body frame."""

    kind: str
    pos: np.ndarray
    rot: np.ndarray
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    mesh: str | None = None
    scale: np.ndarray = field(default_factory=lambda: np.ones(3))
    rgba: np.ndarray = field(default_factory=lambda: np.array([0.7, 0.7, 0.7, 1.0]))


@dataclass
class RobotBody:
    """A rigid body: ``parent`` index (-1 for a body of the world), ``pos`` (3,) metres
    and ``rot`` (3, 3) relative to the parent's frame, ``joints`` in order, ``geoms``;
    ``free`` when it carries a free joint (named ``free_name``)."""

    name: str
    parent: int
    pos: np.ndarray
    rot: np.ndarray
    joints: list[RobotJoint] = field(default_factory=list)
    geoms: list[RobotGeom] = field(default_factory=list)
    free: bool = False
    free_name: str = ""


@dataclass
class RobotTree:
    """A robot as read from a file: ``bodies`` with parents before children;
    ``joint_order`` the joints' qpos order when it is not the bodies' (URDF: file order)."""

    name: str
    bodies: list[RobotBody]
    path: str | None = None
    fmt: str = "mjcf"
    joint_order: tuple[str, ...] = ()


@dataclass(eq=False)
class Robot:
    """A robot and the skeleton that carries its kinematics.

    - ``skeleton``: the :class:`Skeleton` (metres, radians, y up)
    - ``joint_names``: (J,) the joints in qpos order (MJCF: MuJoCo's; URDF: file order)
    - ``joint_dof``: (J,) int64, each joint's index in the skeleton's pose vector
    - ``body_names``: (N,) every body; ``body_bone``: (N,) its frame bone; ``body_align``
      (N, 3, 3): ``G_frame_bone = W_body @ align``; ``body_anchor`` (N, 3): where the frame
      bone starts, in the body frame
    - ``free``: True when qpos starts with a free joint (position, quaternion w x y z)
    """

    tree: RobotTree
    skeleton: Skeleton
    joint_names: tuple[str, ...]
    joint_dof: np.ndarray
    body_names: tuple[str, ...]
    body_bone: np.ndarray
    body_align: np.ndarray
    body_anchor: np.ndarray
    free: bool
    body_first: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    _root_rest: np.ndarray = field(default_factory=lambda: np.eye(3))

    def origin_bone(self, body: int) -> int:
        """The bone whose end point is ``body``'s origin (its first joint's anchor)."""
        first = int(self.body_first[body])
        return 0 if first == 0 else int(self.skeleton.parents[first])

    def exit_point(self, body: int) -> np.ndarray:
        """(3,) the end point of ``body``'s frame bone in the body's frame, metres."""
        sk = self.skeleton
        bone = int(self.body_bone[body])
        rest = sk.frames[bone] @ self.body_align[body].T if bone else np.eye(3)
        return rest.T @ (sk.directions[bone] * sk.lengths[bone]) + self.body_anchor[body]

    @property
    def nq(self) -> int:
        """Length of a qpos vector: 7 + joints with a free root, else joints."""
        return len(self.joint_names) + (7 if self.free else 0)

    @property
    def joint_limits(self) -> np.ndarray:
        """(J, 2) limits of the joints in qpos order (radians or metres)."""
        return self.skeleton.limits[self.joint_dof]

    def body_index(self, name: str) -> int:
        """Index of a body by name (case-insensitive); InputError if unknown."""
        low = [n.lower() for n in self.body_names]
        if name.lower() not in low:
            raise InputError(f"unknown body {name!r}; bodies are: {', '.join(self.body_names)}")
        return low.index(name.lower())

    def pose_from_qpos(self, qpos) -> np.ndarray:
        """Skeleton poses (F, D) (or (D,)) from MuJoCo-layout qpos (F, nq) (or (nq,))."""
        q = np.asarray(qpos, dtype=np.float64)
        q2 = q.reshape(-1, q.shape[-1])
        if q2.shape[1] != self.nq:
            raise InputError(f"qpos must have {self.nq} columns, got {q2.shape[1]}")
        pose = np.zeros((q2.shape[0], self.skeleton.n_dofs))
        j0 = 0
        if self.free:
            j0 = 7
            sk = self.skeleton
            pose[:, 0:3] = q2[:, 0:3] @ Z_TO_Y.T - sk.root_position
            for f in range(q2.shape[0]):
                m = Z_TO_Y @ quat_matrix(q2[f, 3:7]) @ self._root_rest.T @ Z_TO_Y.T
                a = axis_frame_angles(m, _ROOT_ORDER)
                pose[f, 3:6] = a[2], a[0], a[1]
        pose[:, self.joint_dof] = q2[:, j0:]
        return pose[0] if q.ndim == 1 else pose

    def qpos_from_pose(self, pose) -> np.ndarray:
        """MuJoCo-layout qpos (F, nq) (or (nq,)) from skeleton poses (F, D) (or (D,))."""
        p = self.skeleton.check_pose(pose)
        p2 = p.reshape(-1, self.skeleton.n_dofs)
        parts = []
        if self.free:
            pos = (p2[:, 0:3] + self.skeleton.root_position) @ Z_TO_Y
            by_axis = {"x": p2[:, 4], "y": p2[:, 5], "z": p2[:, 3]}
            seq = _ROOT_ORDER.lower()
            turn = euler_matrix(seq, np.stack([by_axis[a] for a in seq], axis=-1))
            rot = Z_TO_Y.T @ turn @ Z_TO_Y @ self._root_rest
            parts += [pos, matrix_quat(rot)]
        parts.append(p2[:, self.joint_dof])
        out = np.concatenate(parts, axis=1)
        return out[0] if p.ndim == 1 else out

    def body_frames(self, rotations: np.ndarray, starts: np.ndarray):
        """World frames of every body from an FK result's ``rotations`` (..., B, 3, 3) and
        ``starts`` (..., B, 3), y up: (rot (..., N, 3, 3), origin (..., N, 3))."""
        g = rotations[..., self.body_bone, :, :]
        w = g @ np.swapaxes(self.body_align, -1, -2)
        origin = starts[..., self.body_bone, :] - np.einsum("...ij,...j->...i", w, self.body_anchor)
        return w, origin


class _Builder:
    """Assembles the bones of a :class:`Robot` from a :class:`RobotTree`."""

    def __init__(self, tree: RobotTree):
        self.tree = tree
        self.names: list[str] = []
        self.parents: list[int] = []
        self.dirs: list[np.ndarray] = []
        self.lengths: list[float] = []
        self.frames: list[np.ndarray] = []
        self.dofs: list[tuple[str, ...]] = []
        self.limits: list[np.ndarray] = []
        self.joint_bone: dict[str, int] = {}
        n = len(tree.bodies)
        self.body_bone = np.zeros(n, dtype=np.int64)
        self.body_align = np.tile(np.eye(3), (n, 1, 1))
        self.body_anchor = np.zeros((n, 3))
        self.body_first = np.zeros(n, dtype=np.int64)
        self.rest = [np.eye(3)] * n  # body rest rotation in the root's frame
        self.exit = [np.zeros(3)] * n  # body-frame point where the frame bone ends

    def add(self, name, parent, frame, offset, dofs=(), limits=()) -> int:
        length = float(np.linalg.norm(offset))
        d = offset / length if length > 0 else frame[:, 0]
        self.names.append(name)
        self.parents.append(parent)
        self.dirs.append(d)
        self.lengths.append(length)
        self.frames.append(frame)
        self.dofs.append(tuple(dofs))
        self.limits.extend(limits)
        return len(self.names) - 1

    def attach_point(self, b: int) -> np.ndarray:
        """Where body ``b``'s first bone starts, in its parent's frame."""
        body = self.tree.bodies[b]
        anchor = body.joints[0].anchor if body.joints else np.zeros(3)
        return body.pos + body.rot @ anchor

    def build(self) -> tuple[Skeleton, np.ndarray]:
        bodies = self.tree.bodies
        kids: list[list[int]] = [[] for _ in bodies]
        tops = []
        for i, b in enumerate(bodies):
            (kids[b.parent] if b.parent >= 0 else tops).append(i)
        root = _root_body(self.tree, tops)
        if root is not None:
            rest_root = bodies[root].rot
            position = Z_TO_Y @ bodies[root].pos
            self.add("root", -1, np.eye(3), np.zeros(3), ROOT_DOFS, [(-np.inf, np.inf)] * 6)
            self.body_bone[root] = 0
            queue = [(c, 0, np.zeros(3)) for c in kids[root]]
        else:  # a fixed base: the root is the world
            rest_root, position = np.eye(3), np.zeros(3)
            self.add("root", -1, np.eye(3), np.zeros(3))
            queue = [(c, 0, np.zeros(3)) for c in tops]
        self.set_exit_offsets(root, kids)
        while queue:
            b, parent_bone, parent_exit = queue.pop(0)
            bone = self.body_chain(b, parent_bone, parent_exit, kids[b])
            queue += [(c, bone, self.exit[b]) for c in kids[b]]
        o = Z_TO_Y @ rest_root
        order = best_axis_order(o)
        angles = np.array([axis_frame_angles(f, best_axis_order(f)) for f in self.frames])
        sk = Skeleton(
            names=tuple(self.names),
            parents=np.array(self.parents),
            directions=np.array(self.dirs),
            lengths=np.array(self.lengths),
            axis_angles=angles,
            axis_orders=tuple(best_axis_order(f) for f in self.frames),
            dofs=tuple(self.dofs),
            limits=np.array(self.limits, dtype=np.float64).reshape(-1, 2),
            root_position=position,
            root_orientation=axis_frame_angles(o, order),
            root_axis_order=order,
            length_unit=1.0,
            angle_unit="rad",
            name=self.tree.name,
            path=self.tree.path,
        )
        return sk, rest_root

    def set_exit_offsets(self, root, kids) -> None:
        """Rest rotations of all bodies relative to the root body's frame."""
        for i, b in enumerate(self.tree.bodies):
            if i == root:
                self.rest[i] = np.eye(3)
            elif b.parent >= 0:
                self.rest[i] = self.rest[b.parent] @ b.rot
            else:
                self.rest[i] = b.rot
            if i != root and kids[i]:
                self.exit[i] = self.attach_point(kids[i][0])

    def body_chain(self, b: int, parent_bone: int, parent_exit: np.ndarray, kids) -> int:
        """The bones of body ``b`` (connector, joints); returns its frame bone."""
        body = self.tree.bodies[b]
        parent_rest = self.rest[body.parent] if body.parent >= 0 else np.eye(3)
        gap = self.attach_point(b) - parent_exit
        bone = parent_bone
        if np.any(gap != 0.0):
            bone = self.add(f"{body.name}_attach", bone, parent_rest, parent_rest @ gap)
        rest = self.rest[b]
        self.body_first[b] = len(self.names)
        anchors = [j.anchor for j in body.joints] + [self.exit[b]]
        if not body.joints:
            bone = self.add(body.name, bone, rest, rest @ self.exit[b])
        for k, j in enumerate(body.joints):
            align, token = joint_alignment(j.axis)
            kind = "r" if j.kind == "hinge" else "t"
            name = body.name if k == len(body.joints) - 1 else j.name
            bone = self.add(
                name,
                bone,
                rest @ align,
                rest @ (anchors[k + 1] - j.anchor),
                (kind + token,),
                [j.limits],
            )
            self.joint_bone[j.name] = bone
            self.body_align[b] = align
            self.body_anchor[b] = j.anchor
        self.body_bone[b] = bone
        return bone


def _root_body(tree: RobotTree, tops: list[int]) -> int | None:
    """The body carrying the free joint (the skeleton's root), or None for a fixed base."""
    free = [i for i, b in enumerate(tree.bodies) if b.free]
    if not free:
        return None
    if len(free) > 1 or tops != free[:1]:
        raise RobotError(
            "a free joint is supported only on the one top-level body (found it on "
            f"{', '.join(tree.bodies[i].name for i in free)})",
            tree.path,
        )
    return free[0]


def joint_alignment(axis: np.ndarray) -> tuple[np.ndarray, str]:
    """(A, token): a rotation A taking the principal axis nearest ``axis`` (token "x", "y"
    or "z") onto ``axis``, exactly the identity or a half turn when they are aligned."""
    k = int(np.argmax(np.abs(axis)))
    token = "xyz"[k]
    e = np.zeros(3)
    e[k] = 1.0
    return vector_turn(e, axis), token


def build_robot(tree: RobotTree) -> Robot:
    """The :class:`Robot` of a parsed tree; joint order = the tree's (qpos order)."""
    if not tree.bodies:
        raise RobotError("the robot has no bodies", tree.path)
    b = _Builder(tree)
    sk, rest_root = b.build()
    names = tree.joint_order or tuple(j.name for body in tree.bodies for j in body.joints)
    dof = np.array([int(sk.dof_start[b.joint_bone[n]]) for n in names], dtype=np.int64)
    return Robot(
        tree=tree,
        skeleton=sk,
        joint_names=names,
        joint_dof=dof,
        body_names=tuple(body.name for body in tree.bodies),
        body_bone=b.body_bone,
        body_align=b.body_align,
        body_anchor=b.body_anchor,
        free=any(body.free for body in tree.bodies),
        body_first=b.body_first,
        _root_rest=rest_root,
    )
