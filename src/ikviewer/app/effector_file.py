"""The effector set as a small JSON file beside the motion (``01_01.amc`` ->
``01_01.effectors.json``; without a motion, beside the skeleton). docs/controls.md
documents the format. Angles in the file are degrees, ``G = Rz(RZ) @ Ry(RY) @ Rx(RX)``
as in ``ikviewer solve --orient``; positions in the file's length units."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.rotations import euler_degrees_xyz, matrix_xyz_degrees
from ..errors import InputError
from .effectors import EffectorSet, EffectorSpec, rot_matrix, set_specs

FORMAT = "ikviewer-effectors"
VERSION = 1
SUFFIX = ".effectors.json"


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


def _spec(d: dict, skeleton) -> EffectorSpec:
    if not isinstance(d, dict):
        raise InputError("an effector must be an object")
    b = skeleton.bone_index(d.get("bone", ""))

    def vec(key, default):
        v = np.asarray(d.get(key, default), dtype=np.float64)
        if v.shape != (3,) or not np.isfinite(v).all():
            raise InputError(f"effector on {skeleton.names[b]!r}: {key!r} must be 3 numbers")
        return tuple(float(x) for x in v)

    return EffectorSpec(
        b,
        vec("position", None),
        _matrix(vec("orientation_deg", (0, 0, 0))),
        kind=d.get("kind", "goal"),
        use_position=bool(d.get("use_position", True)),
        use_orientation=bool(d.get("use_orientation", False)),
        position_weight=float(d.get("position_weight", 1.0)),
        orientation_weight=float(d.get("orientation_weight", 1.0)),
        follow=bool(d.get("follow", False)),
        offset=vec("offset", (0, 0, 0)),
        rotation_offset=_matrix(vec("orientation_offset_deg", (0, 0, 0))),
        hidden=bool(d.get("hidden", False)),
    )


def from_json(doc, es: EffectorSet, skeleton) -> None:
    """Fill ``es`` from a document (InputError for anything malformed; ``es`` is left
    as it was then)."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f'not an effector set (a JSON object with "format": "{FORMAT}")')
    if doc.get("version") != VERSION:
        raise InputError(f"effector set version {doc.get('version')!r}; this reads {VERSION}")
    items = doc.get("effectors", [])
    if not isinstance(items, list):
        raise InputError("'effectors' must be a list")
    try:
        specs = [_spec(d, skeleton) for d in items]
    except (TypeError, ValueError) as exc:
        raise InputError(f"bad effector: {exc}") from None
    if len({s.bone for s in specs}) != len(specs):
        raise InputError("a bone has two effectors")
    trial = EffectorSet()
    trial.set_root(doc.get("root", "fixed"))
    trial.set_posture(doc.get("posture", "off"), float(doc.get("posture_weight", 0.5)))
    es.set_root(trial.root)
    es.set_posture(trial.posture, trial.posture_weight)
    set_specs(es, specs)


def save(es: EffectorSet, skeleton, path) -> None:
    Path(path).write_text(json.dumps(to_json(es, skeleton.names), indent=1) + "\n")


def load(es: EffectorSet, skeleton, path) -> None:
    """Read ``path`` into ``es``; errors name the file (InputError)."""
    try:
        doc = json.loads(Path(path).read_text())
        from_json(doc, es, skeleton)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: cannot read the effector set: {exc}") from None
