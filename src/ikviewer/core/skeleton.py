"""The skeleton and motion model: bones as arrays in breadth-first order.

Conventions (see ``docs/conventions.md``): angles are radians inside; positions and
lengths are in the file's own length units, never scaled. Bone 0 is the root; every
bone's parent index is smaller than its own index.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .defaults import DEFAULT_FRAME_RATE
from .rotations import axis_frame, euler_matrix

#: dof tokens, in the code order used by the compiled kernels
DOF_KINDS = ("rx", "ry", "rz", "tx", "ty", "tz", "l")
DOF_CODE = {name: i for i, name in enumerate(DOF_KINDS)}
ROTATION_DOFS = frozenset(("rx", "ry", "rz"))
#: the frame rates a motion may have, frames per second (BVH Frame Time: their inverses)
FRAME_RATE_RANGE = (1e-3, 1e6)


def check_frame_rate(rate, what: str = "frame rate") -> float:
    """``rate`` as a float when it lies in :data:`FRAME_RATE_RANGE`, else InputError."""
    lo, hi = FRAME_RATE_RANGE
    if isinstance(rate, bool) or not isinstance(rate, int | float | np.floating | np.integer):
        raise InputError(f"{what} must be a number of frames per second, got {rate!r}")
    if not lo <= rate <= hi:
        raise InputError(f"{what} must be from {lo:g} to {hi:g} frames per second, got {rate!r}")
    return float(rate)


@dataclass(eq=False)
class Skeleton:
    """An Acclaim skeleton.

    Per-bone arrays (B bones, breadth-first, root at index 0):

    - ``names``: (B,) bone names as written in the file (the root is ``"root"``)
    - ``parents``: (B,) int64, parent index, -1 for the root
    - ``directions``: (B, 3) float64, unit direction of the bone in rest-pose world axes
    - ``lengths``: (B,) float64, file length units
    - ``axis_angles``: (B, 3) float64 radians, the ``axis`` angles (x, y, z)
    - ``axis_orders``: (B,) str, the ``axis`` order token, e.g. ``"XYZ"``
    - ``dofs``: (B,) tuples of lower-case dof tokens in file order (root: its ``order``)

    Per-dof arrays (D dofs, the pose vector's layout: bones in breadth-first order, each
    bone's dofs in its file order): ``limits`` (D, 2) float64, radians for rotations and
    length units for ``tx ty tz l``, +-inf where the file gives none.
    """

    names: tuple[str, ...]
    parents: np.ndarray
    directions: np.ndarray
    lengths: np.ndarray
    axis_angles: np.ndarray
    axis_orders: tuple[str, ...]
    dofs: tuple[tuple[str, ...], ...]
    limits: np.ndarray
    root_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    root_orientation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    root_axis_order: str = "XYZ"
    length_unit: float = 1.0
    mass_unit: float = 1.0
    angle_unit: str = "deg"
    name: str = ""
    version: str = "1.10"
    documentation: str = ""
    file_order: tuple[int, ...] = ()
    bone_ids: tuple[str | None, ...] = ()
    warnings: list[str] = field(default_factory=list)
    path: str | None = None

    def __post_init__(self) -> None:
        b = len(self.names)
        self.parents = np.asarray(self.parents, dtype=np.int64).reshape(b)
        self.directions = np.asarray(self.directions, dtype=np.float64).reshape(b, 3)
        self.lengths = np.asarray(self.lengths, dtype=np.float64).reshape(b)
        self.axis_angles = np.asarray(self.axis_angles, dtype=np.float64).reshape(b, 3)
        self.root_position = np.asarray(self.root_position, dtype=np.float64).reshape(3)
        self.root_orientation = np.asarray(self.root_orientation, dtype=np.float64).reshape(3)
        if not self.file_order:
            self.file_order = tuple(range(b))
        if not self.bone_ids:
            self.bone_ids = (None,) * b
        for i in range(1, b):
            if not 0 <= self.parents[i] < i:
                raise InputError(f"bone {self.names[i]!r}: parent index must precede it")
        counts = np.array([len(d) for d in self.dofs], dtype=np.int64)
        self.dof_count = counts
        self.dof_start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        self.n_dofs = int(counts.sum())
        self.limits = np.asarray(self.limits, dtype=np.float64).reshape(self.n_dofs, 2)
        self.dof_bone = np.repeat(np.arange(b, dtype=np.int64), counts)
        self.dof_kind = np.array(
            [DOF_CODE[t] for d in self.dofs for t in d], dtype=np.int64
        ).reshape(self.n_dofs)
        self.dof_names = tuple(f"{self.names[i]}.{t}" for i in range(b) for t in self.dofs[i])
        self._index = {n.lower(): i for i, n in enumerate(self.names)}
        # rest axis frames C and the pre-set root orientation O
        self.frames = np.empty((b, 3, 3))
        for order in set(self.axis_orders):  # one batched call per axis order
            sel = [i for i, o in enumerate(self.axis_orders) if o == order]
            seq = order.lower()  # axis_frame's rule, for all these bones at once
            angles = self.axis_angles[sel][:, ["xyz".index(a) for a in seq]]
            self.frames[sel] = euler_matrix(seq, angles)
        self.frames[0] = np.eye(3)
        self.root_frame = axis_frame(self.root_axis_order, self.root_orientation)
        kids: list[list[int]] = [[] for _ in range(b)]
        for i, p in enumerate(self.parents.tolist()[1:], start=1):
            kids[p].append(i)  # one pass: a skeleton of many bones builds in linear time
        self.children: tuple[tuple[int, ...], ...] = tuple(tuple(k) for k in kids)
        self._kernel_data: tuple | None = None
        self._fk_pack: tuple | None = None  # fk.py's one-pose kernel data

    # ----- lookup -------------------------------------------------------------------
    @property
    def n_bones(self) -> int:
        return len(self.names)

    def bone_index(self, name: str | int) -> int:
        """Index of a bone by name (case-insensitive) or by index; InputError if unknown."""
        if isinstance(name, int | np.integer):
            if 0 <= int(name) < self.n_bones:
                return int(name)
            raise InputError(f"bone index {name} out of range 0..{self.n_bones - 1}")
        i = self._index.get(str(name).lower())
        if i is None:
            raise InputError(f"unknown bone {name!r}; bones are: {', '.join(self.names)}")
        return i

    def ancestors(self, bone: str | int) -> list[int]:
        """Indices from ``bone`` up to the root, both included."""
        i = self.bone_index(bone)
        out = [i]
        while self.parents[i] >= 0:
            i = int(self.parents[i])
            out.append(i)
        return out

    def dof_slice(self, bone: str | int) -> slice:
        """The slice of the pose vector holding ``bone``'s dofs."""
        i = self.bone_index(bone)
        s = int(self.dof_start[i])
        return slice(s, s + int(self.dof_count[i]))

    @property
    def rotation_mask(self) -> np.ndarray:
        """(D,) bool, True where the dof is a rotation (radians inside)."""
        return self.dof_kind < 3

    # ----- poses --------------------------------------------------------------------
    def rest_pose(self) -> np.ndarray:
        """(D,) float64 zeros: the ASF's rest pose."""
        return np.zeros(self.n_dofs)

    def check_pose(self, pose, name: str = "pose") -> np.ndarray:
        """``pose`` as a float64 array of shape (D,) or (F, D); InputError otherwise."""
        arr = np.asarray(pose, dtype=np.float64)
        if arr.ndim not in (1, 2) or arr.shape[-1] != self.n_dofs:
            raise InputError(
                f"{name} must have shape ({self.n_dofs},) or (frames, {self.n_dofs}) "
                f"for this skeleton, got {arr.shape}"
            )
        return arr

    def pose_to_dict(self, pose, angle_unit: str = "deg") -> dict[str, list[float]]:
        """{bone name: values in dof order} for every bone with dofs, rotations in
        ``angle_unit`` ("deg" or "rad"), translations in file length units."""
        p = self.check_pose(pose)
        if p.ndim != 1:
            raise InputError(f"pose_to_dict takes one pose, got shape {p.shape}")
        p = to_file_units(self, p, angle_unit)
        return {
            self.names[i]: [float(v) for v in p[self.dof_slice(i)]]
            for i in range(self.n_bones)
            if self.dof_count[i]
        }

    def pose_from_dict(
        self, values: Mapping[str, Sequence[float]], angle_unit: str = "deg", base=None
    ) -> np.ndarray:
        """A (D,) pose from {bone name: values in dof order}; bones not given keep
        ``base`` (default: the rest pose)."""
        pose = self.rest_pose() if base is None else self.check_pose(base).copy()
        scale = np.where(self.rotation_mask, np.pi / 180.0 if angle_unit == "deg" else 1.0, 1.0)
        for name, vals in values.items():
            sl = self.dof_slice(name)
            v = np.asarray(vals, dtype=np.float64).ravel()
            if v.size != sl.stop - sl.start:
                raise InputError(
                    f"bone {name!r} has {sl.stop - sl.start} dofs, got {v.size} values"
                )
            pose[sl] = v * scale[sl]
        return pose

    def height(self) -> float:
        """Rest-pose extent along the world Y axis, file length units (for framing)."""
        from .fk import rest_positions  # plain numpy: no compiled kernel needed

        starts, ends = rest_positions(self)
        return float(np.ptp(np.concatenate([starts, ends])[:, 1]))


def to_file_units(skeleton: Skeleton, values: np.ndarray, angle_unit: str) -> np.ndarray:
    """Copy of ``values`` ((D,) or (F, D)) with rotations converted from radians to
    ``angle_unit`` ("deg" or "rad")."""
    if angle_unit not in ("deg", "rad"):
        raise InputError(f"angle unit must be 'deg' or 'rad', got {angle_unit!r}")
    out = np.array(values, dtype=np.float64, copy=True)
    if angle_unit == "deg":
        out[..., skeleton.rotation_mask] *= 180.0 / np.pi
    return out


@dataclass(eq=False)
class Motion:
    """A motion on a skeleton.

    - ``values``: (F, D) float64, one pose per frame: rotations in radians,
      translations in file length units, columns in the skeleton's dof layout
    - ``frame_numbers``: (F,) int64, the numbers written in the file
    - ``frame_rate``: frames per second (AMC stores none; CMU and HDM05 are 120)
    """

    skeleton: Skeleton
    values: np.ndarray
    frame_numbers: np.ndarray | None = None
    frame_rate: float = DEFAULT_FRAME_RATE
    angle_unit: str = "deg"
    header: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    path: str | None = None

    def __post_init__(self) -> None:
        v = np.asarray(self.values, dtype=np.float64)
        if v.ndim == 1:
            v = v[None, :]
        if v.ndim != 2 or v.shape[1] != self.skeleton.n_dofs:
            raise InputError(
                f"motion values must have shape (frames, {self.skeleton.n_dofs}), got {v.shape}"
            )
        self.values = v
        if self.frame_numbers is None:
            self.frame_numbers = np.arange(1, v.shape[0] + 1, dtype=np.int64)
        self.frame_numbers = np.asarray(self.frame_numbers, dtype=np.int64).reshape(v.shape[0])
        self.frame_rate = check_frame_rate(self.frame_rate)

    @property
    def n_frames(self) -> int:
        return int(self.values.shape[0])

    @property
    def duration(self) -> float:
        """Seconds from the first frame to the last."""
        return (self.n_frames - 1) / self.frame_rate

    def pose(self, frame: int) -> np.ndarray:
        """(D,) copy of the pose of frame ``frame`` (0-based index)."""
        if not -self.n_frames <= frame < self.n_frames:
            raise InputError(f"frame index {frame} out of range 0..{self.n_frames - 1}")
        return self.values[frame].copy()
