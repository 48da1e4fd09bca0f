"""Retargeting: a take from one skeleton put onto another (``docs/retargeting.md``).

``retarget(source_skeleton, source_motion, target_skeleton, bone_map=None, options=None)``
returns a :class:`RetargetResult` (the target motion and the report).
"""

from .bonemap import (
    auto_map,
    bone_role,
    check_map,
    load_map,
    load_preset,
    map_document,
    parse_map,
    preset_names,
    save_map,
)
from .retarget import REPORT_KEYS, RetargetOptions, RetargetResult, retarget, same_skeleton
from .topology import Limbs, find_limbs, hip_height

__all__ = [
    "REPORT_KEYS",
    "Limbs",
    "RetargetOptions",
    "RetargetResult",
    "auto_map",
    "bone_role",
    "check_map",
    "find_limbs",
    "hip_height",
    "load_map",
    "load_preset",
    "map_document",
    "parse_map",
    "preset_names",
    "retarget",
    "same_skeleton",
    "save_map",
]
