"""One loader for every file format: ``.asf``/``.amc`` (Acclaim) and ``.bvh``.

The extension (case-insensitive) picks the reader. A ``.bvh`` holds a skeleton and a motion,
so it can stand in for the ASF, for the AMC, or for both.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..errors import InputError
from .amc import load_motion, save_motion
from .asf import load_skeleton
from .bvh import load_bvh
from .bvh_write import save_bvh
from .defaults import DEFAULT_FRAME_RATE
from .skeleton import Motion, Skeleton


def is_bvh(path: str | Path) -> bool:
    """True when ``path`` names a BVH file (by its extension, case-insensitive)."""
    return Path(path).suffix.lower() == ".bvh"


def load_files(
    skeleton_path: str | Path,
    motion_path: str | Path | None = None,
    frame_rate: float | None = None,
) -> tuple[Skeleton, Motion | None]:
    """``(skeleton, motion)`` from an ASF (+ AMC) or a BVH (+ an AMC or BVH motion).

    - ``.asf`` [+ ``.amc``]: the Acclaim pair; the AMC's rate is ``frame_rate`` (default 120).
    - ``.bvh`` alone: its skeleton and motion (None if it has no frames); rate from
      ``Frame Time``.
    - ``.bvh`` + ``.amc``: an AMC written for that skeleton (e.g. by ``convert``).
    - ``.bvh`` + ``.bvh``: the second file's motion on the first's skeleton; both must have
      the same joints and channels.

    - ``.xml``/``.mjcf`` (MJCF) or ``.urdf`` [+ ``.npz``/``.csv`` qpos, or ``.amc``]: a
      robot's skeleton (``core/robot_io.py``).

    Other extensions read as ASF and AMC. Raises the readers' errors, or InputError.
    """
    rate = DEFAULT_FRAME_RATE if frame_rate is None else frame_rate
    from .robot_io import is_robot_file

    if is_robot_file(skeleton_path):
        return _load_robot_files(skeleton_path, motion_path, frame_rate)
    if is_bvh(skeleton_path):
        sk, mo = load_bvh(skeleton_path)
    else:
        sk, mo = load_skeleton(skeleton_path), None
        if motion_path is not None and is_bvh(motion_path):
            raise InputError(
                f"{motion_path}: a BVH holds its own skeleton; give it in place of the ASF"
            )
    if motion_path is None:
        return sk, mo
    if not is_bvh(motion_path):
        return sk, load_motion(motion_path, sk, frame_rate=rate)
    sk2, mo2 = load_bvh(motion_path)
    if sk2.names != sk.names or sk2.dofs != sk.dofs:
        raise InputError(
            f"{motion_path}: its joints or channels differ from those of {skeleton_path}"
        )
    if mo2 is None:
        return sk, None
    return sk, replace(mo2, skeleton=sk)


def _load_robot_files(skeleton_path, motion_path, frame_rate) -> tuple[Skeleton, Motion | None]:
    from .robot_io import load_robot, load_robot_motion

    robot = load_robot(skeleton_path)
    if motion_path is None:
        return robot.skeleton, None
    if Path(motion_path).suffix.lower() in (".npz", ".csv"):
        return robot.skeleton, load_robot_motion(robot, motion_path, frame_rate)
    if is_bvh(motion_path):
        raise InputError(f"{motion_path}: a BVH holds its own skeleton, not this robot's")
    rate = DEFAULT_FRAME_RATE if frame_rate is None else frame_rate
    return robot.skeleton, load_motion(motion_path, robot.skeleton, frame_rate=rate)


def acclaim_skeleton(skeleton: Skeleton) -> Skeleton:
    """``skeleton`` with names that ASF and AMC files can hold: the root named ``root``
    (a BVH root is usually called ``Hips``), and ``#``, ``,``, ``(`` and ``)`` (comment and
    separators to the Acclaim lexer) in a name replaced by ``_``, with a warning. The same
    object when nothing changes. A name taken already gets ``_2`` (or ``_3``...): another
    bone called ``root`` becomes ``root_2``."""
    names = [n.translate(_ACCLAIM_SAFE) for n in skeleton.names]
    names[0] = "root"
    if tuple(names) == skeleton.names:
        return skeleton
    warnings = list(skeleton.warnings)
    renamed = [
        i
        for i in range(1, len(names))
        if names[i].lower() == "root" or names[i] != skeleton.names[i]
    ]
    taken = {n.lower() for i, n in enumerate(names) if i not in renamed}
    for i in renamed:
        base, k = ("root" if names[i].lower() == "root" else names[i]), 1
        while names[i].lower() in taken:
            k += 1
            names[i] = f"{base}_{k}"
        taken.add(names[i].lower())
        if skeleton.names[i].lower() != "root":
            warnings.append(
                f"bone {skeleton.names[i]!r} written as {names[i]!r}: an ASF name cannot hold "
                "'#', ',', '(' or ')'"
            )
    return replace(skeleton, names=tuple(names), warnings=warnings)


_ACCLAIM_SAFE = str.maketrans({c: "_" for c in "#,()"})


def acclaim_motion(motion: Motion, skeleton: Skeleton) -> Motion:
    """``motion`` moved onto ``skeleton`` (same dof layout, e.g. :func:`acclaim_skeleton`'s
    result). Raises InputError when the layouts differ."""
    if skeleton.dofs != motion.skeleton.dofs:
        raise InputError("the motion's dofs differ from the skeleton's")
    return replace(motion, skeleton=skeleton)


def save_motion_file(
    motion: Motion,
    path: str | Path,
    order: str = "ZYX",
    decimals: int | None = None,
    angle_unit: str | None = None,
) -> None:
    """Write ``motion`` atomically by the extension of ``path``: ``.bvh`` (any case) as
    BVH with its skeleton (``order``, ``decimals``: see :func:`format_bvh`), anything else as
    AMC for ``motion.skeleton`` with its bone names as they are (so it reloads with the file
    that skeleton came from; ``angle_unit``: "deg" or "rad", default as read)."""
    if is_bvh(path):
        save_bvh(motion.skeleton, motion, path, order=order, decimals=decimals)
    else:
        save_motion(motion, path, angle_unit)
