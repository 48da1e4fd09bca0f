"""A clip's constraints as JSON (the format is described exactly in docs/clip-editing.md).

The file sits beside the AMC: ``walk.amc`` -> ``walk.constraints.json``
(:func:`constraints_path`). Positions are file length units, frames 0-based, blends in
frames, orientations XYZ Euler angles in degrees (world axes, x applied first:
``R = Rz @ Ry @ Rx``). A bad file raises :class:`~ikviewer.errors.ConstraintsError`
naming the file and the field (``constraints[2].frames: ...``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...errors import ConstraintsError, InputError
from ..files import write_atomic
from ..ik import MAX_COORDINATE
from ..lexer import read_bytes
from ..rotations import euler_degrees_xyz, matrix_xyz_degrees
from ..skeleton import Skeleton
from .constraints import HOLDS, KINDS, Constraint, Key

FORMAT = "ikviewer-constraints"
VERSION = 1
_FIELDS = {
    "bone", "kind", "frames", "blend_in", "blend_out", "hold", "position", "orientation",
    "orient", "keys", "offset",
}  # fmt: skip
_KEY_FIELDS = {"frame", "position", "orientation"}
#: the largest constraints file read, bytes (100,000 keys as written are ~12 MB)
MAX_BYTES = 16 * 1024 * 1024
#: the most constraints a file may hold, and the most keys in all
MAX_CONSTRAINTS = 5_000
MAX_KEYS = 100_000
#: the largest frame index or blend length read
MAX_FRAME = 10**9
#: the largest orientation angle read, degrees
MAX_ANGLE_DEG = 1e6


def constraints_path(motion_path: str | Path) -> Path:
    """Where a motion's constraints live: ``NAME.amc`` -> ``NAME.constraints.json``."""
    p = Path(motion_path)
    return p.with_name(p.stem + ".constraints.json")


def constraints_to_dict(constraints, motion: str | None = None) -> dict:
    """The JSON document (a dict) of ``constraints``."""
    out = []
    for c in constraints:
        d: dict = {"bone": c.bone, "kind": c.kind, "frames": [c.start, c.end]}
        d["blend_in"], d["blend_out"], d["hold"] = c.blend_in, c.blend_out, c.hold
        if c.hold == "fixed":
            if c.position is not None:
                d["position"] = [float(v) for v in c.position]
            if c.orientation is not None:
                d["orientation"] = euler_degrees_xyz(c.orientation)
            d["orient"] = bool(c.orient)
        elif c.hold == "keyframes":
            d["keys"] = [_key_dict(k) for k in c.keys]
        else:
            d["offset"] = [float(v) for v in c.offset]
            d["orient"] = bool(c.orient)
        out.append(d)
    doc: dict = {"format": FORMAT, "version": VERSION}
    if motion is not None:
        doc["motion"] = motion
    doc["constraints"] = out
    return doc


def _key_dict(k: Key) -> dict:
    d: dict = {"frame": k.frame, "position": [float(v) for v in k.position]}
    if k.orientation is not None:
        d["orientation"] = euler_degrees_xyz(k.orientation)
    return d


def save_constraints(constraints, path: str | Path, motion: str | None = None) -> None:
    """Write ``constraints`` as JSON to ``path`` (atomically)."""
    text = json.dumps(constraints_to_dict(constraints, motion), indent=2) + "\n"
    write_atomic(path, text)


def load_constraints(path: str | Path, skeleton: Skeleton | None = None) -> list[Constraint]:
    """Read a constraints file; with ``skeleton``, every bone must be one of its bones."""
    where = str(path)
    try:
        text = read_bytes(path, MAX_BYTES).decode("utf-8")
    except OSError as exc:
        raise ConstraintsError(f"cannot read: {exc.strerror or exc}", where) from None
    except UnicodeDecodeError:
        raise ConstraintsError("not UTF-8 text", where) from None
    return parse_constraints(text, skeleton, where)


def parse_constraints(text: str, skeleton: Skeleton | None = None, path: str | None = None):
    """Constraints from JSON text; ``path`` only names the source in messages."""
    _check_counts(text.count('"bone"'), text.count('"frame"'), path)  # before the parse
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConstraintsError(f"not valid JSON: {exc.msg}", path, exc.lineno) from None
    except RecursionError:
        raise ConstraintsError("not valid JSON: nested too deeply", path) from None
    except ValueError:  # an integer of more than 4,300 digits
        raise ConstraintsError("not valid JSON: a number with too many digits", path) from None
    if not isinstance(doc, dict):
        raise ConstraintsError("expected a JSON object at the top", path)
    if doc.get("format") != FORMAT:
        raise ConstraintsError(f"format: expected {FORMAT!r}, found {doc.get('format')!r}", path)
    if doc.get("version") != VERSION:
        raise ConstraintsError(f"version: expected {VERSION}, found {doc.get('version')!r}", path)
    extra = set(doc) - {"format", "version", "motion", "constraints"}
    if extra:
        raise ConstraintsError(f"unknown field {sorted(extra)[0]!r}", path)
    items = doc.get("constraints")
    if not isinstance(items, list):
        raise ConstraintsError("constraints: expected a list", path)
    keys = sum(
        len(c["keys"]) for c in items if isinstance(c, dict) and isinstance(c.get("keys"), list)
    )
    _check_counts(len(items), keys, path)
    return [_constraint(item, f"constraints[{i}]", skeleton, path) for i, item in enumerate(items)]


def _check_counts(constraints: int, keys: int, path) -> None:
    """ConstraintsError past :data:`MAX_CONSTRAINTS` or :data:`MAX_KEYS` (before the JSON
    is parsed, the counts of ``"bone"`` and ``"frame"`` in the text bound them)."""
    if constraints > MAX_CONSTRAINTS:
        raise ConstraintsError(
            f"constraints: {constraints:,} of them, more than the limit of {MAX_CONSTRAINTS:,}",
            path,
        )
    if keys > MAX_KEYS:
        raise ConstraintsError(
            f"constraints: {keys:,} keys, more than the limit of {MAX_KEYS:,}", path
        )


def _constraint(d, where: str, skeleton, path) -> Constraint:
    def err(field: str, msg: str) -> ConstraintsError:
        return ConstraintsError(f"{where}.{field}: {msg}" if field else f"{where}: {msg}", path)

    if not isinstance(d, dict):
        raise err("", "expected an object")
    extra = set(d) - _FIELDS
    if extra:
        raise err(sorted(extra)[0], "unknown field")
    bone = d.get("bone")
    if not isinstance(bone, str) or not bone:
        raise err("bone", f"expected a bone name, found {bone!r}")
    if skeleton is not None:
        try:
            bone = skeleton.names[skeleton.bone_index(bone)]
        except InputError:
            raise err("bone", f"no bone {bone!r} in the skeleton") from None
        if skeleton.bone_index(bone) == 0:
            raise err("bone", "the root has no end point to hold")
    kind = d.get("kind", "pin")
    if kind not in KINDS:
        raise err("kind", f"expected one of {', '.join(KINDS)}, found {kind!r}")
    frames = d.get("frames")
    if not (isinstance(frames, list) and len(frames) == 2 and all(_is_int(f) for f in frames)):
        raise err("frames", f"expected [first, last] frame indices, found {frames!r}")
    start, end = frames
    if start < 0 or end < start or end > MAX_FRAME:
        raise err("frames", f"expected 0 <= first <= last <= {MAX_FRAME:,}, found {frames!r}")
    blends = []
    for name in ("blend_in", "blend_out"):
        v = d.get(name, 0)
        if not _is_int(v) or not 0 <= v <= MAX_FRAME:
            raise err(
                name, f"expected a whole number of frames from 0 to {MAX_FRAME:,}, found {v!r}"
            )
        blends.append(v)
    hold = d.get("hold", "fixed")
    if hold not in HOLDS:
        raise err("hold", f"expected one of {', '.join(HOLDS)}, found {hold!r}")
    orient = d.get("orient", False)
    if not isinstance(orient, bool):
        raise err("orient", f"expected true or false, found {orient!r}")
    allowed = {"fixed": {"position", "orientation", "orient"}, "keyframes": {"keys"},
               "follow": {"offset", "orient"}}[hold]  # fmt: skip
    for f in ("position", "orientation", "orient", "keys", "offset"):
        if f in d and f not in allowed:
            raise err(f, f"not used by hold {hold!r}")
    pos = _vec(d["position"], err, "position") if "position" in d else None
    ori = _euler(d["orientation"], err, "orientation") if "orientation" in d else None
    offset = _vec(d.get("offset", [0, 0, 0]), err, "offset")
    keys = ()
    if hold == "keyframes":
        keys = _keys(d.get("keys"), err)
    try:
        return Constraint(
            bone, int(start), int(end), kind, int(blends[0]), int(blends[1]), hold,
            orient or ori is not None, pos, ori, keys, offset,
        )  # fmt: skip
    except InputError as exc:
        raise err("", str(exc)) from None


def _keys(items, err) -> tuple[Key, ...]:
    if not isinstance(items, list) or not items:
        raise err("keys", "expected a non-empty list of {frame, position[, orientation]}")
    out, seen = [], set()
    for i, k in enumerate(items):
        name = f"keys[{i}]"
        if not isinstance(k, dict):
            raise err(name, "expected an object")
        extra = set(k) - _KEY_FIELDS
        if extra:
            raise err(f"{name}.{sorted(extra)[0]}", "unknown field")
        f = k.get("frame")
        if not _is_int(f) or not 0 <= f <= MAX_FRAME:
            raise err(
                f"{name}.frame", f"expected a frame index from 0 to {MAX_FRAME:,}, found {f!r}"
            )
        if f in seen:
            raise err(f"{name}.frame", f"a second key on frame {f}")
        seen.add(f)
        if "position" not in k:
            raise err(f"{name}.position", "missing")
        pos = _vec(k["position"], err, f"{name}.position")
        ori = _euler(k["orientation"], err, f"{name}.orientation") if "orientation" in k else None
        out.append(Key(int(f), pos, ori))
    return tuple(out)


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _vec(v, err, field: str, bound: float = MAX_COORDINATE) -> np.ndarray:
    ok = isinstance(v, list) and len(v) == 3
    ok = ok and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
    if not ok or not all(abs(x) <= bound for x in v):  # also refuses NaN and huge ints
        raise err(field, f"expected 3 finite numbers [x, y, z] within +-{bound:g}, found {v!r}")
    return np.array(v, dtype=np.float64)


def _euler(v, err, field: str) -> np.ndarray:
    return matrix_xyz_degrees(_vec(v, err, field, MAX_ANGLE_DEG))


def check_frames(constraints, n_frames: int, path: str | None = None) -> None:
    """ConstraintsError naming the field unless every range and key of ``constraints``
    lies within a motion of ``n_frames`` frames and no two constraints on one bone have
    overlapping ranges (which of them would hold?)."""
    last = n_frames - 1
    spans: dict[str, list[tuple[int, int, int]]] = {}
    for i, c in enumerate(constraints):
        where = f"constraints[{i}]"
        if c.end > last:
            which = f"first frame {c.start}" if c.start > last else f"last frame {c.end}"
            raise ConstraintsError(
                f"{where}.frames: {which} is past the motion's last frame {last}", path
            )
        for k, key in enumerate(c.keys):
            if key.frame > last:
                raise ConstraintsError(
                    f"{where}.keys[{k}].frame: {key.frame} is past the motion's last frame {last}",
                    path,
                )
        for j, a, b in spans.get(c.bone.lower(), []):
            if a <= c.end and c.start <= b:
                raise ConstraintsError(
                    f"{where}.frames: [{c.start}, {c.end}] overlaps constraints[{j}] "
                    f"[{a}, {b}] on the same bone {c.bone!r}",
                    path,
                )
        spans.setdefault(c.bone.lower(), []).append((i, c.start, c.end))
