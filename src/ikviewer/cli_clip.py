"""``ikviewer edit`` and ``ikviewer batch``: whole-clip editing from the command line.

``edit`` cleans one take (foot contacts pinned) and/or applies a constraints file;
``batch`` (``cli_batch.py``) cleans every ASF/AMC pair under a folder in parallel
(``docs/cli.md``).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from .cli_common import add_option_args, solver_options
from .errors import InputError

#: the help of ``--contact`` (``edit`` and ``batch``)
CONTACT_HELP = (
    "a contact-detection threshold, e.g. speed_on=0.2 (repeatable; the names and "
    "defaults of ContactThresholds: docs/clip-editing.md)"
)


def add_parsers(sub) -> None:
    """Register ``edit`` on the ``ikviewer`` subparsers (``batch``: cli_batch.py)."""
    sp = sub.add_parser("edit", help="edit a whole clip: foot-skate cleanup, constraints")
    sp.add_argument("skeleton", help="ASF skeleton file, or a BVH (skeleton and motion)")
    sp.add_argument("motion", nargs="?", help="AMC motion file (none for a BVH)")
    sp.add_argument("--cleanup-feet", action="store_true", help="pin every foot contact")
    sp.add_argument(
        "--feet",
        help="comma-separated foot/toe bones (default: lfoot,ltoes,rfoot,rtoes when present)",
    )
    sp.add_argument(
        "--contact",
        action="append",
        metavar="NAME=VALUE",
        help=CONTACT_HELP,
    )
    sp.add_argument("--constraints", help="constraints JSON file (docs/clip-editing.md)")
    sp.add_argument("--out", required=True, help="edited motion to write (.amc, or .bvh)")
    sp.add_argument("--report", help="write a JSON report of contacts, slide and steps")
    add_option_args(sp)
    sp.set_defaults(func=cmd_edit)


# ----- edit ---------------------------------------------------------------------------
def contact_thresholds(specs: list[str] | None):
    """``--contact NAME=VALUE``... as a ContactThresholds (defaults for the rest); each
    NAME at most once, each VALUE a plain finite decimal number."""
    import dataclasses

    from .core.clip import ContactThresholds
    from .core.lexer import finite_float

    names = [f.name for f in dataclasses.fields(ContactThresholds)]
    changes: dict[str, float] = {}
    for spec in specs or ():
        name, sep, value = (part.strip() for part in spec.partition("="))
        if not sep or name not in names:
            raise InputError(f"--contact: expected NAME=VALUE with NAME one of {', '.join(names)}")
        if name in changes:
            raise InputError(f"--contact {name}: given twice")
        number = finite_float(value)
        if number is None:
            raise InputError(f"--contact {name}: expected a number, found {value[:40]!r}")
        changes[name] = number
    try:
        return ContactThresholds(**changes)
    except InputError as exc:
        raise InputError(f"--contact: {exc}") from None


def _feet(sk, spec: str | None) -> tuple[str, ...]:
    from .core.clip import default_feet

    if spec is None:
        return default_feet(sk)
    names = [s.strip() for s in spec.split(",") if s.strip()]
    if not names:
        raise InputError("--feet: expected bone names like lfoot,rfoot")
    for n in names:
        try:
            sk.bone_index(n)
        except InputError:
            raise InputError(f"--feet: no bone {n!r} in the skeleton") from None
    return tuple(sk.names[sk.bone_index(n)] for n in names)


def edit_clip(sk, mo, cleanup: bool, feet, constraints=(), thresholds=None, options=None):
    """The edit of ``edit`` (``core.clip.edit_clip``, the viewer's too): returns (edited
    values, contacts, all constraints, slide before, slide after, seconds)."""
    from .core.clip import edit_clip as edit

    t0 = time.perf_counter()
    res = edit(
        sk, mo.values, mo.frame_rate, constraints, cleanup=cleanup, feet=feet,
        thresholds=thresholds, options=options,
    )  # fmt: skip
    seconds = time.perf_counter() - t0
    return res.values, res.contacts, res.constraints, res.slide_before, res.slide_after, seconds


def max_rotation_step_deg(sk, values) -> float:
    """Largest frame-to-frame change of any rotation dof, degrees."""
    import numpy as np

    if values.shape[0] < 2:
        return 0.0
    rot = values[:, sk.rotation_mask]
    return float(np.degrees(np.abs(np.diff(rot, axis=0)).max())) if rot.size else 0.0


def cmd_edit(args) -> int:
    from .core.clip import constraints_path, load_constraints, save_constraints
    from .core.clip.jsonio import check_frames
    from .core.formats import load_files, save_motion_file
    from .core.skeleton import Motion

    if not args.cleanup_feet and not args.constraints:
        raise InputError("edit: nothing to do; give --cleanup-feet and/or --constraints")
    thresholds = contact_thresholds(args.contact)
    sk, mo = load_files(args.skeleton, args.motion)
    if mo is None:
        raise InputError(f"edit: {args.skeleton} has no frames: give its motion (AMC or BVH)")
    feet = _feet(sk, args.feet)
    if args.cleanup_feet and not feet:
        raise InputError(
            f"{args.skeleton}: the skeleton has none of lfoot, ltoes, rfoot, rtoes: give --feet "
            "with its foot and toe bones, e.g. --feet LeftFoot,RightFoot"
        )
    cons = []
    if args.constraints:
        cons = load_constraints(args.constraints, sk)
        check_frames(cons, mo.n_frames, args.constraints)
    values, contacts, used, before, after, seconds = edit_clip(
        sk, mo, args.cleanup_feet, feet, cons, thresholds, solver_options(args)
    )
    out = Motion(sk, values, mo.frame_numbers, mo.frame_rate, mo.angle_unit)
    save_motion_file(out, args.out)
    save_constraints(used, constraints_path(args.out), Path(args.out).name)
    if args.report:
        report = {
            "frames": mo.n_frames,
            "contacts": [c.as_dict() for c in contacts],
            "slide_before": before,
            "slide_after": after,
            "max_dof_step_deg": {
                "source": max_rotation_step_deg(sk, mo.values),
                "edited": max_rotation_step_deg(sk, values),
            },
            "limits": _limits_doc(sk, mo, out, solver_options(args).strict_limits),
            "seconds": seconds,
        }
        _write_json(args.report, report)
    worst_b = max(before, default=0.0)
    worst_a = max(after, default=0.0)
    print(
        f"wrote {args.out}: {mo.n_frames} frames, {len(contacts)} contacts, "
        f"largest slide {worst_b:.3g} -> {worst_a:.3g} file units, {len(used)} constraints"
    )
    return 0


def _limits_doc(sk, source, edited, strict: bool) -> dict:
    """The report's ``limits``: the policy, how far the source and the edit leave the
    ASF limits, and the most the edit goes further beyond one than the source does."""
    from .core.limit_excess import excess_doc, further_beyond, limit_excess

    extra = further_beyond(sk, source.values, edited.values)
    return {
        "policy": "asf" if strict else "take range",
        "source": excess_doc(limit_excess(source)),
        "edited": excess_doc(limit_excess(edited)),
        "further_beyond_deg": round(math.degrees(extra), 9),
    }


def _write_json(path: str, doc) -> None:
    from .core.files import write_atomic

    write_atomic(path, json.dumps(doc, indent=2) + "\n")
