"""The bone map of a retarget: which source bone drives which target bone.

A map is ``{source bone: target bone}`` (names as written in the files). Several source
bones may drive one target bone (``lowerback`` + ``upperback`` -> ``Spine``); a target
bone no source bone drives keeps its rest rotation. :func:`auto_map` finds one:

1. a preset shipped with the package (``presets/*.json``) whose bones both skeletons
   have;
2. else by name: each bone's *role* (a CMU name without its side, e.g. ``femur``) and
   side from its name, case-insensitive, after any ``namespace:`` prefix
   (``mixamorig:LeftUpLeg``); sides as ``l``/``r`` prefixes, ``Left``/``Right``,
   ``_L``/``.L``/``-L`` suffixes; common BVH names (``Hips``, ``LeftUpLeg``, ``LeftLeg``,
   ``LeftFoot``, ``Spine1``, ``LeftForeArm`` ...) have roles too. The trunk (the bones
   from the root to the head) is matched by position along it, so 5 source spine and
   neck bones go onto 3 target ones many-to-one;
3. by topology where names fail (:mod:`.topology`): each limb of one skeleton onto the
   same limb of the other, each bone by where its middle falls along the limb.

The JSON file (``save_map``/``load_map``)::

    {"format": "ikviewer-bonemap", "version": 1, "source": "01.asf",
     "target": "rig.bvh", "map": {"lfemur": "LeftUpLeg", ...}}
"""

from __future__ import annotations

import json
import re
from importlib import resources
from pathlib import Path

from ...errors import InputError
from ..files import write_atomic
from ..lexer import read_bytes
from ..skeleton import Skeleton
from .topology import Limbs, find_limbs

#: the largest bone map file read (a map of 300 bones is ~10 kB)
MAX_MAP_BYTES = 1024 * 1024

FORMAT = "ikviewer-bonemap"
VERSION = 1

#: role of each bone name (side removed, lower case, separators dropped)
_ALIASES: dict[str, str] = {}
for _role, _names in {
    "root": "root hips hip pelvis",
    "hipjoint": "hipjoint",
    "femur": "femur upleg upperleg thigh",
    "tibia": "tibia leg lowerleg shin calf knee",
    "foot": "foot ankle",
    "toes": "toes toe toebase ball",
    "clavicle": "clavicle shoulder collar",
    "humerus": "humerus arm upperarm",
    "radius": "radius forearm lowerarm elbow",
    "wrist": "wrist hand",
    "hand": "fingerbase palm",
    "fingers": "fingers handindex1 index1 index",
    "thumb": "thumb handthumb1 thumb1",
    "head": "head",
}.items():
    for _n in _names.split():
        _ALIASES[_n] = _role
#: CMU ASF names are read as they are (``lhand`` is CMU's hand, BVH ``LeftHand`` a wrist)
_CMU_BASES = {
    "hipjoint", "femur", "tibia", "foot", "toes", "clavicle", "humerus", "radius",
    "wrist", "hand", "fingers", "thumb",
}  # fmt: skip
#: roles of the trunk, matched by position along it rather than by name
TRUNK_WORDS = ("lowerback", "upperback", "thorax", "lowerneck", "upperneck", "spine",
               "chest", "neck", "abdomen", "torso", "waist")  # fmt: skip
_SIDE_PATTERNS = (
    (re.compile(r"^(left|right)[_.\- ]?(.+)$"), 1, 2),
    (re.compile(r"^(.+?)[_.\- ]?(left|right)$"), 2, 1),
    (re.compile(r"^(l|r)[_.\-](.+)$"), 1, 2),
    (re.compile(r"^(.+?)[_.\-](l|r)$"), 2, 1),
)


def _clean(name: str) -> str:
    base = name.rsplit(":", 1)[-1].lower()
    return base.removeprefix("mixamorig").strip("_.- ")


def bone_role(name: str) -> tuple[str | None, str | None]:
    """(side, role) of a bone name: side "l", "r" or None; role a CMU base name (or
    "root"/"head"), "trunk" for a spine or neck bone, or None when the name says nothing."""
    n = _clean(name)
    side = None
    for pat, gs, gb in _SIDE_PATTERNS:
        m = pat.match(n)
        if m:
            side, n = m.group(gs)[0], m.group(gb)
            break
    else:
        if n[:1] in ("l", "r") and n[1:] in _CMU_BASES | set(_ALIASES):
            side, n = n[0], n[1:]
    flat = re.sub(r"[_.\- ]", "", n)
    if side is None and re.sub(r"\d+$", "", flat) in TRUNK_WORDS:
        return None, "trunk"
    role = flat if flat in _CMU_BASES and name.lower() == name else _ALIASES.get(flat)
    if role is None:
        role = _ALIASES.get(re.sub(r"\d+$", "", flat)) if side else None
    if role in ("root", "head") or role is None:
        return (None, role) if side is None or role is None else (side, role)
    return (side, role) if side else (None, None)


def check_map(source: Skeleton, target: Skeleton, mapping: dict) -> dict[str, str]:
    """``mapping`` with every name checked and written as in the files; InputError naming
    the first bone either skeleton does not have."""
    if not isinstance(mapping, dict):
        raise InputError("a bone map must be an object {source bone: target bone}")
    out = {}
    for s, t in mapping.items():
        if not isinstance(s, str) or not isinstance(t, str):
            raise InputError(f"bone map entry {s!r}: {t!r}: names must be strings")
        try:
            si = source.bone_index(s)
        except InputError:
            raise InputError(f"bone map: the source has no bone {s!r}") from None
        try:
            ti = target.bone_index(t)
        except InputError:
            raise InputError(f"bone map: the target has no bone {t!r}") from None
        out[source.names[si]] = target.names[ti]
    return out


def auto_map(source: Skeleton, target: Skeleton) -> dict[str, str]:
    """The map :func:`retarget` uses when given none (see the module docstring)."""
    preset = find_preset(source, target)
    if preset is not None:
        return preset
    ls, lt = find_limbs(source), find_limbs(target)
    out = _by_role(source, target)
    for limb in ("lleg", "rleg", "larm", "rarm"):
        s_ch, t_ch = getattr(ls, limb), getattr(lt, limb)
        if not any(source.names[b] in out for b in s_ch):
            out.update(_along(source, target, s_ch, t_ch))
    out.update(_along(source, target, _unmapped(source, ls.trunk, out), lt.trunk, by_role=True,
                      mapped_target=set(out.values())))  # fmt: skip
    out[source.names[0]] = target.names[0]
    return {s: out[s] for s in source.names if s in out}


def _by_role(source: Skeleton, target: Skeleton) -> dict[str, str]:
    """Source -> target for every (side, role) both skeletons name exactly once."""

    def table(sk):
        seen: dict = {}
        for name in sk.names[1:]:
            key = bone_role(name)
            if key[1] not in (None, "trunk", "root"):
                seen.setdefault(key, []).append(name)
        return {k: v[0] for k, v in seen.items() if len(v) == 1}

    ts = table(target)
    return {name: ts[key] for key, name in table(source).items() if key in ts}


def _unmapped(sk: Skeleton, chain, out) -> list[int]:
    return [b for b in chain if sk.names[b] not in out]


def _along(source, target, s_chain, t_chain, by_role=False, mapped_target=()) -> dict:
    """Each source bone of ``s_chain`` (with length) onto the target bone of ``t_chain``
    in whose length interval its middle falls (fractions of the chains' lengths)."""
    t_chain = [b for b in t_chain if target.names[b] not in mapped_target]
    s_chain = [b for b in s_chain if source.lengths[b] > 0]
    t_chain = [b for b in t_chain if target.lengths[b] > 0 and target.dof_count[b]]
    if not s_chain or not t_chain:
        return {}
    ls, lt = source.lengths[s_chain], target.lengths[t_chain]
    cs, ct = ls.cumsum() / ls.sum(), lt.cumsum() / lt.sum()
    out = {}
    for k, b in enumerate(s_chain):
        mid = cs[k] - 0.5 * ls[k] / ls.sum()
        j = min(int((ct < mid).sum()), len(t_chain) - 1)
        out[source.names[b]] = target.names[t_chain[j]]
    return out


def limbs(skeleton: Skeleton) -> Limbs:
    """The skeleton's legs, arms and trunk found by topology (InputError without legs)."""
    return find_limbs(skeleton)


# ----- presets and files --------------------------------------------------------------
def preset_names() -> list[str]:
    """Names of the presets shipped with the package (``presets/NAME.json``)."""
    folder = resources.files(__package__) / "presets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json"))


def load_preset(name: str) -> dict[str, str]:
    """The map of preset ``name`` (unchecked: its names as written)."""
    path = resources.files(__package__) / "presets" / f"{name}.json"
    if not path.is_file():
        raise InputError(f"no bone map preset {name!r}; presets: {', '.join(preset_names())}")
    return parse_map(path.read_text(encoding="utf-8"), f"preset {name}")


def find_preset(source: Skeleton, target: Skeleton) -> dict[str, str] | None:
    """The first preset whose source bones all exist in ``source`` and target bones in
    ``target``, checked and with the names as the files write them; or None."""
    src = {n.lower() for n in source.names}
    tgt = {n.lower() for n in target.names}
    for name in preset_names():
        m = load_preset(name)
        if all(s.lower() in src for s in m) and all(t.lower() in tgt for t in m.values()):
            m = check_map(source, target, m)
            m.setdefault(source.names[0], target.names[0])
            return m
    return None


def parse_map(text: str, where: str = "<bone map>") -> dict[str, str]:
    """The ``map`` object of a bone-map JSON text; InputError naming ``where``."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"{where}:{e.lineno}: not JSON: {e.msg}") from None
    except (ValueError, RecursionError):  # 4,300-digit integers, deep nesting
        raise InputError(f"{where}: not JSON that can be read") from None
    if isinstance(doc, dict) and "map" in doc:
        if doc.get("format", FORMAT) != FORMAT:
            raise InputError(f"{where}: format must be {FORMAT!r}, got {doc.get('format')!r}")
        doc = doc["map"]
    if not isinstance(doc, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in doc.items()
    ):
        raise InputError(f"{where}: 'map' must be an object of bone names {{source: target}}")
    return dict(doc)


def load_map(path: str | Path, source: Skeleton, target: Skeleton) -> dict[str, str]:
    """A bone map file read and checked against both skeletons (InputError)."""
    try:
        text = read_bytes(path, MAX_MAP_BYTES).decode("utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read the bone map: {e.strerror or e}") from None
    try:
        return check_map(source, target, parse_map(text, str(path)))
    except InputError as e:
        msg = str(e)
        raise InputError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None


def map_document(mapping: dict[str, str], source: str = "", target: str = "") -> dict:
    """The JSON document of a map (what :func:`save_map` writes)."""
    return {"format": FORMAT, "version": VERSION, "source": source, "target": target,
            "map": dict(mapping)}  # fmt: skip


def save_map(mapping: dict[str, str], path: str | Path, source: str = "", target: str = "") -> None:
    """Write ``mapping`` as a bone-map JSON file (atomically, the package's one writer)."""
    write_atomic(path, json.dumps(map_document(mapping, source, target), indent=2) + "\n")
