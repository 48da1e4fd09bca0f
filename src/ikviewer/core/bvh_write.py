"""Writing any skeleton and motion as BVH (conventions: ``docs/conventions.md``, BVH).

A joint per bone, at the bone's start. Its OFFSET is the rest vector ``d_p * length_p`` of
the parent bone (root children: 0); a leaf bone's End Site is its own rest vector. The
rotation channels hold the bone's motion expressed in BVH's world-aligned rest frame,
``C @ M @ C^-1`` (root: ``M_root @ O``), as intrinsic Euler angles in the chosen order. The
root's position channels hold ``position + t`` (its OFFSET is 0). A bone with translation
dofs gets position channels holding its whole offset (OFFSET written 0, so readers that add
the channels to the OFFSET and readers that replace it agree).

Every bone is a joint by default, as the public CMU BVH releases write them (tools and
retargeting presets key on names like ``lhipjoint``). ``keep_empty_joints=False`` writes
the compact form: bones with no dofs whose joint would coincide with its parent joint (zero
OFFSET, e.g. CMU's ``lhipjoint``) are left out, their children hang from the nearest
written ancestor with the summed offset. FK is exact either way.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .bvh import rate_of_frame_time
from .defaults import DEFAULT_FRAME_RATE
from .files import write_atomic
from .floattext import number_text, texts
from .rotations import AXIS_INDEX, axis_rotations, matrix_to_euler
from .skeleton import Motion, Skeleton, check_frame_rate

ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


def _motion_matrices(sk: Skeleton, values: np.ndarray, bone: int) -> np.ndarray:
    """(F, 3, 3) motion matrix M of ``bone`` (its rotation dofs, first listed acts first)."""
    m = np.broadcast_to(np.eye(3), (values.shape[0], 3, 3)).copy()
    start = int(sk.dof_start[bone])
    for k, tok in enumerate(sk.dofs[bone]):
        if tok[0] == "r":
            m = axis_rotations(AXIS_INDEX[tok[1]], values[:, start + k]) @ m
    return m


def euler_from_matrices(r: np.ndarray, order: str) -> np.ndarray:
    """(F, 3) angles (a, b, c) in radians with ``R = R_A(a) @ R_B(b) @ R_C(c)`` for the
    intrinsic ``order`` "ABC" (e.g. "ZYX"), from rotations ``r`` (F, 3, 3): the fixed-axis
    sequence "CBA" of ``rotations.matrix_to_euler``, read backwards."""
    return matrix_to_euler(r, order[::-1].lower())[..., ::-1]


def _check(sk: Skeleton, order: str | None, decimals: int | None) -> str | None:
    order = None if order is None else str(order).upper()
    if order is not None and order not in ORDERS:
        raise InputError(f"rotation order must be one of {', '.join(ORDERS)}, got {order!r}")
    if decimals is not None and not (isinstance(decimals, int) and 0 <= decimals <= 17):
        raise InputError(f"decimals must be a whole number from 0 to 17, got {decimals!r}")
    for i in range(sk.n_bones):
        if "l" in sk.dofs[i]:
            raise InputError(f"bone {sk.names[i]!r} has a length dof 'l', which BVH cannot hold")
    return order


def _plain(sk: Skeleton, i: int) -> bool:
    """Whether bone ``i`` can be written as it is: its axis frame (the root's: its
    orientation too) is the identity and its dofs are translations, then rotations."""
    eye = np.eye(3)
    if not np.array_equal(sk.frames[i], eye) or (i == 0 and not np.array_equal(sk.root_frame, eye)):
        return False
    kinds = "".join(t[0] for t in sk.dofs[i])
    return kinds == "t" * kinds.count("t") + "r" * kinds.count("r")


def rest_vector(direction: np.ndarray, length: float) -> np.ndarray:
    """The rest vector ``direction * length`` (3,), moved by at most 2 ulps per coordinate
    so that the BVH reader's ``norm`` and ``v / norm`` give ``length`` and ``direction``
    back exactly where such a vector exists (it does for every bone the reader made)."""
    v = direction * length
    if length == 0.0 or not np.isfinite(v).all():
        return v
    for combo in itertools.product((0, -1, 1, -2, 2), repeat=3):
        c = np.array([_ulps(x, k) for x, k in zip(v.tolist(), combo, strict=True)])
        n = float(np.linalg.norm(c))
        if n == length and np.array_equal(c / n, direction):
            return c
    return v


def _ulps(x: float, k: int) -> float:
    for _ in range(abs(k)):
        x = math.nextafter(x, math.copysign(math.inf, k))
    return x


def _layout(sk: Skeleton, keep_empty: bool, exact: bool):
    """(written bones in depth-first file order, their written parent, OFFSET of each, the
    rest vectors; ``exact``: as :func:`rest_vector`)."""
    vec = sk.directions * sk.lengths[:, None]
    if exact:
        vec = np.array([rest_vector(d, n) for d, n in zip(sk.directions, sk.lengths, strict=True)])
        vec = vec.reshape(-1, 3)
    written: list[int] = []
    parent: dict[int, int] = {}
    offset: dict[int, np.ndarray] = {}
    kids = {i: sorted(sk.children[i], key=sk.file_order.index) for i in range(sk.n_bones)}

    stack = [(0, -1, np.zeros(3))]  # depth-first without recursion: any depth
    while stack:
        i, wp, off = stack.pop()
        empty = i > 0 and sk.dof_count[i] == 0 and not off.any()
        if empty and not keep_empty and (kids[i] or not vec[i].any()):
            stack.extend((c, wp, off + vec[i]) for c in reversed(kids[i]))
            continue
        written.append(i)
        parent[i] = wp
        offset[i] = off
        stack.extend((c, i, vec[i].copy()) for c in reversed(kids[i]))
    return written, parent, offset, vec


def _channels(sk: Skeleton, i: int, order: str, plain: bool = False) -> list[str]:
    dofs = sk.dofs[i]
    if plain:
        names = [f"{t[1].upper()}{'position' if t[0] == 't' else 'rotation'}" for t in dofs]
        return [n for n in names if n.endswith("position")] + [
            n for n in reversed(names) if n.endswith("rotation")
        ]
    out = []
    if i == 0 or any(t[0] == "t" for t in dofs):
        out += ["Xposition", "Yposition", "Zposition"]
    if i == 0 or any(t[0] == "r" for t in dofs):
        out += [f"{a}rotation" for a in order]
    return out


def _bone_columns(sk, values, i, order, offset) -> list[np.ndarray]:
    """The channel columns (each (F,)) of bone ``i``: positions then rotations (degrees)."""
    nf = values.shape[0]
    dofs = sk.dofs[i]
    start = int(sk.dof_start[i])
    t = np.zeros((nf, 3))
    for k, tok in enumerate(dofs):
        if tok[0] == "t":
            t[:, "xyz".index(tok[1])] += values[:, start + k]
    cols: list[np.ndarray] = []
    m = _motion_matrices(sk, values, i)
    if i == 0:
        pos = sk.root_position + t
        cols += [pos[:, 0], pos[:, 1], pos[:, 2]]
        rot = m @ sk.root_frame
    else:
        c = sk.frames[i]
        if any(tok[0] == "t" for tok in dofs):
            pos = offset + t @ c.T
            cols += [pos[:, 0], pos[:, 1], pos[:, 2]]
        rot = c @ m @ c.T
    if i == 0 or any(tok[0] == "r" for tok in dofs):
        # whole turns added where an angle wraps, so players interpolate the short way
        ang = np.degrees(np.unwrap(euler_from_matrices(rot, order), axis=0))
        cols += [ang[:, 0], ang[:, 1], ang[:, 2]]
    return cols


def _fmt(decimals: int | None):
    if decimals is None:
        return lambda v: repr(v + 0.0)  # shortest text that reads back exactly; no "-0.0"
    return lambda v: f"{v + 0.0:.{decimals}f}"


def format_bvh(
    skeleton: Skeleton,
    motion: Motion | None = None,
    order: str | None = "ZYX",
    decimals: int | None = None,
    frame_rate: float | None = None,
    keep_empty_joints: bool = True,
) -> str:
    """BVH text (LF line ends) of ``skeleton`` with ``motion`` (None: one rest-pose frame).

    ``order``: rotation channel order of every joint, e.g. "ZYX" (``R = Rz @ Ry @ Rx``);
    None: each bone whose axis frame is the identity keeps its own dofs as channels and
    its values as they are, others "ZYX" (so a skeleton and motion read from a BVH and
    written with ``order=None, keep_empty_joints=True`` read back bit for bit);
    ``decimals``: digits after the point (None: the shortest text that reads back as the
    same float); ``frame_rate``: frames per second for ``Frame Time`` (default: the
    motion's); ``keep_empty_joints`` (default True): write dof-less bones at zero offset too
    (False: the compact form without them)."""
    order = _check(skeleton, order, decimals)
    sk = skeleton
    values, rate = _frames_and_rate(sk, motion, frame_rate)
    written, parent, offset, vec = _layout(sk, keep_empty_joints, exact=order is None)
    num = _fmt(decimals) if order is not None or decimals is not None else number_text
    out = ["HIERARCHY"]
    kids: dict[int, list[int]] = {i: [] for i in written}
    for i in written[1:]:
        kids[parent[i]].append(i)
    columns: list[tuple[np.ndarray, bool]] = []  # (values, radians to write in degrees)
    stack: list[tuple[bool, int, int]] = [(True, 0, 0)]  # (opening?, bone, depth)
    while stack:
        opening, i, depth = stack.pop()
        pad = "  " * depth
        if opening:
            plain = order is None and _plain(sk, i)
            ch = _channels(sk, i, order or "ZYX", plain)
            off = _joint_offset(sk, i, ch, offset[i], plain)
            out.append(f"{pad}{'ROOT' if i == 0 else 'JOINT'} {sk.names[i]}")
            out.append(pad + "{")
            out.append(f"{pad}  OFFSET {' '.join(num(float(v)) for v in off)}")
            out.append(f"{pad}  CHANNELS {len(ch)}" + "".join(" " + c for c in ch))
            if plain:
                columns += [(values[:, k], sk.rotation_mask[k]) for k in _plain_columns(sk, i)]
            else:
                columns += [
                    (c, False) for c in _bone_columns(sk, values, i, order or "ZYX", offset[i])
                ]
            stack.append((False, i, depth))
            stack.extend((True, c, depth + 1) for c in reversed(kids[i]))
            continue
        if not kids[i]:
            site = vec[i] if i else np.zeros(3)
            out += [f"{pad}  End Site", f"{pad}  {{"]
            out += [f"{pad}    OFFSET {' '.join(num(float(v)) for v in site)}", f"{pad}  }}"]
        out.append(pad + "}")
    out += ["MOTION", f"Frames: {values.shape[0]}", f"Frame Time: {_frame_time(rate)}"]
    out += _frame_lines(columns, values.shape[0], decimals)
    return "\n".join(out) + "\n"


def _frames_and_rate(sk: Skeleton, motion: Motion | None, frame_rate: float | None):
    """(values (F, D), frames per second) format_bvh writes: the motion's (one rest-pose
    frame without one), at ``frame_rate``, else the motion's rate, else the default."""
    if motion is not None and motion.skeleton is not sk:
        sk.check_pose(motion.values, "motion values")
    values = sk.rest_pose()[None] if motion is None else motion.values
    rate = frame_rate if frame_rate is not None else (motion.frame_rate if motion else None)
    return values, check_frame_rate(DEFAULT_FRAME_RATE if rate is None else rate)


def _joint_offset(sk: Skeleton, i: int, channels: list[str], offset: np.ndarray, plain: bool):
    """The OFFSET written for bone ``i``: as it is for a plain bone (the root: its
    position), else 0 where the position channels hold it."""
    if plain:
        return sk.root_position if i == 0 else offset
    return np.zeros(3) if any(c.endswith("position") for c in channels) else offset


def _plain_columns(sk: Skeleton, i: int) -> list[int]:
    """The pose columns of a plain bone's channels: translations, then rotations reversed."""
    start, dofs = int(sk.dof_start[i]), sk.dofs[i]
    ts = [start + k for k, t in enumerate(dofs) if t[0] == "t"]
    rs = [start + k for k, t in enumerate(dofs) if t[0] == "r"]
    return ts + rs[::-1]


def _frame_time(rate: float) -> str:
    """The shortest ``Frame Time`` text that the reader takes back as ``rate``."""
    dt = 1.0 / rate
    for k in (0, -1, 1, -2, 2, -3, 3):
        cand = _ulps(dt, k)
        if cand > 0 and rate_of_frame_time(cand) == rate:
            return number_text(cand)
    return number_text(dt)


def _frame_lines(columns, n_frames: int, decimals: int | None) -> list[str]:
    """One text line per frame of the channel ``columns`` ((values (F,), radians?) each)."""
    if not columns:
        return [""] * n_frames
    table = np.stack([c for c, _ in columns], axis=1)
    to_deg = np.array([r for _, r in columns], dtype=bool)
    if decimals is None:
        table[:, ~to_deg] += 0.0  # no "-0" where the value was computed
        words = np.array(texts(table, to_deg), dtype=object).reshape(table.shape)
        return [" ".join(row) for row in words.tolist()]
    table[:, to_deg] = np.degrees(table[:, to_deg])
    line = " ".join([f"%.{decimals}f"] * table.shape[1])
    return [line % tuple(row) for row in (table + 0.0).tolist()]


def save_bvh(
    skeleton: Skeleton,
    motion: Motion | None,
    path: str | Path,
    order: str = "ZYX",
    decimals: int | None = None,
    frame_rate: float | None = None,
    keep_empty_joints: bool = True,
) -> None:
    """Write ``skeleton`` and ``motion`` to ``path`` as BVH, atomically (see
    :func:`format_bvh` for the options)."""
    text = format_bvh(skeleton, motion, order, decimals, frame_rate, keep_empty_joints)
    write_atomic(path, text)
