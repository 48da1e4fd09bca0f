"""The effector set as a small JSON file beside the motion (``01_01.amc`` ->
``01_01.effectors.json``; without a motion, beside the skeleton). docs/controls.md
documents the format. Angles in the file are degrees, ``G = Rz(RZ) @ Ry(RY) @ Rx(RX)``
as in ``ikviewer solve --orient``; positions in the file's length units."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..core.files import write_atomic
from ..core.ik import MAX_COORDINATE
from ..core.lexer import read_bytes
from ..core.rotations import euler_degrees_xyz, matrix_xyz_degrees
from ..errors import InputError
from .effectors import EffectorSet, EffectorSpec, rot_matrix, set_specs

FORMAT = "ikviewer-effectors"
VERSION = 1
SUFFIX = ".effectors.json"
#: the largest effectors file read (one effector is ~400 bytes; docs/controls.md)
MAX_BYTES = 1024 * 1024
#: the largest angle read, degrees
MAX_ANGLE_DEG = 1e6


def path_beside(motion_path, skeleton_path=None) -> Path | None:
    """Where the set of a motion (else of a skeleton) is kept."""
    base = motion_path or skeleton_path
    return None if base is None else Path(base).with_suffix(SUFFIX)


def _matrix(deg) -> tuple[float, ...]:
    return tuple(matrix_xyz_degrees(deg).ravel())


def to_json(es: EffectorSet, names) -> dict:
    """The document of ``es`` (bone names from ``names``)."""
    effs = []
    for e in es.items:
        effs.append(
            {
                "bone": names[e.bone],
                "kind": e.kind,
                "position": list(e.position),
                "use_position": e.use_position,
                "orientation_deg": euler_degrees_xyz(rot_matrix(e.rotation)),
                "use_orientation": e.use_orientation,
                "position_weight": e.position_weight,
                "orientation_weight": e.orientation_weight,
                "follow": e.follow,
                "offset": list(e.offset),
                "orientation_offset_deg": euler_degrees_xyz(rot_matrix(e.rotation_offset)),
                "hidden": e.hidden,
            }
        )
    return {
        "format": FORMAT,
        "version": VERSION,
        "root": es.root,
        "posture": es.posture,
        "posture_weight": es.posture_weight,
        "effectors": effs,
    }


def _spec(d, where: str, skeleton) -> EffectorSpec:
    """The effector of entry ``d`` (``where``: ``effectors[i]``, named in errors)."""
    if not isinstance(d, dict):
        raise InputError(f"{where}: expected an object")
    name = d.get("bone")
    try:
        b = skeleton.bone_index(name) if isinstance(name, str) else None
    except InputError:
        b = None
    if b is None:
        raise InputError(f"{where}.bone: expected a bone name of the skeleton, found {name!r}")
    bone = skeleton.names[b]

    def vec(key, default, bound=math.inf):
        v = d.get(key, default)
        ok = isinstance(v, list) and len(v) == 3
        ok = ok and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
        if not ok or not all(abs(x) <= bound for x in v):
            within = f" within +-{bound:g}" if bound < math.inf else ""
            raise InputError(
                f"{where}.{key} (bone {bone!r}): expected 3 finite numbers{within}, found {v!r}"
            )
        return tuple(float(x) for x in v)

    def flag(key, default):
        v = d.get(key, default)
        if not isinstance(v, bool):
            raise InputError(f"{where}.{key} (bone {bone!r}): expected true or false, found {v!r}")
        return v

    def weight(key):
        v = d.get(key, 1.0)
        if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v < math.inf:
            raise InputError(
                f"{where}.{key} (bone {bone!r}): expected a finite number > 0, found {v!r}"
            )
        return float(v)

    try:
        return EffectorSpec(
            b,
            vec("position", None, MAX_COORDINATE),
            _matrix(vec("orientation_deg", [0, 0, 0], MAX_ANGLE_DEG)),
            kind=d.get("kind", "goal"),
            use_position=flag("use_position", True),
            use_orientation=flag("use_orientation", False),
            position_weight=weight("position_weight"),
            orientation_weight=weight("orientation_weight"),
            follow=flag("follow", False),
            offset=vec("offset", [0, 0, 0], MAX_COORDINATE),
            rotation_offset=_matrix(vec("orientation_offset_deg", [0, 0, 0], MAX_ANGLE_DEG)),
            hidden=flag("hidden", False),
        )
    except InputError as exc:
        if str(exc).startswith(where):
            raise
        raise InputError(f"{where} (bone {bone!r}): {exc}") from None


def from_json(doc, es: EffectorSet, skeleton) -> None:
    """Fill ``es`` from a document (InputError naming the field for anything malformed;
    ``es`` is left as it was then)."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f'not an effector set (a JSON object with "format": "{FORMAT}")')
    if doc.get("version") != VERSION:
        raise InputError(f"version: {doc.get('version')!r}; this reads {VERSION}")
    items = doc.get("effectors", [])
    if not isinstance(items, list):
        raise InputError("effectors: expected a list")
    if len(items) > skeleton.n_bones:
        raise InputError(f"effectors: {len(items)} of them, more than the {skeleton.n_bones} bones")
    specs = [_spec(d, f"effectors[{i}]", skeleton) for i, d in enumerate(items)]
    if len({s.bone for s in specs}) != len(specs):
        raise InputError("effectors: a bone has two effectors")
    weight = doc.get("posture_weight", 0.5)
    if isinstance(weight, bool) or not isinstance(weight, int | float) or not 0 <= weight <= 1:
        raise InputError(f"posture_weight: expected a number from 0 to 1, found {weight!r}")
    trial = EffectorSet()
    try:
        trial.set_root(doc.get("root", "fixed"))
    except InputError as exc:
        raise InputError(f"root: {exc}") from None
    try:
        trial.set_posture(doc.get("posture", "off"), float(weight))
    except InputError as exc:
        raise InputError(f"posture: {exc}") from None
    es.set_root(trial.root)
    es.set_posture(trial.posture, trial.posture_weight)
    set_specs(es, specs)


def save(es: EffectorSet, skeleton, path) -> None:
    """Write the set to ``path`` atomically (IkViewerError naming the file when it fails;
    the old file is then kept)."""
    write_atomic(path, json.dumps(to_json(es, skeleton.names), indent=1) + "\n")


def load(es: EffectorSet, skeleton, path) -> None:
    """Read ``path`` into ``es``; errors name the file and the field (InputError). A file
    that is not a regular file of at most :data:`MAX_BYTES` is refused without reading it."""
    try:
        doc = json.loads(read_bytes(path, MAX_BYTES).decode("utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot read the effector set: {exc.strerror or exc}") from None
    except (ValueError, RecursionError) as exc:
        raise InputError(f"{path}: not a JSON effector set: {exc}") from None
    try:
        from_json(doc, es, skeleton)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
