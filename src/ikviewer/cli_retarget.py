"""``ikviewer retarget``: a take put onto another skeleton (``docs/retargeting.md``).

::

    ikviewer retarget SOURCE_SKELETON [SOURCE_MOTION] --to TARGET_SKELETON [--map MAP.json]
        [--in-place] [--no-ik] --out OUT.amc|OUT.bvh [--report R.json]
    ikviewer retarget --print-map SOURCE --to TARGET

Skeletons and motions are ASF/AMC or BVH; a BVH source is skeleton and motion in one
(no SOURCE_MOTION), a BVH target gives its skeleton.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from .errors import InputError


def add_parser(sub) -> None:
    """Register ``retarget`` on the ``ikviewer`` subparsers."""
    sp = sub.add_parser("retarget", help="put a take onto another skeleton (bone map, IK pass)")
    sp.add_argument("source", help="source skeleton: ASF, or a BVH (skeleton and motion)")
    sp.add_argument("motion", nargs="?", help="source motion: AMC (none for a BVH source)")
    sp.add_argument(
        "--to", required=True, metavar="TARGET", help="target: ASF or BVH, or a robot (MJCF/URDF)"
    )
    sp.add_argument("--map", help="bone map JSON file (default: found by names and shape)")
    sp.add_argument("--in-place", action="store_true", help="hold the root's horizontal place")
    sp.add_argument("--no-ik", action="store_true", help="transfer only, no IK pass")
    sp.add_argument("--out", help="target motion to write: .amc or .bvh")
    sp.add_argument("--report", help="write the JSON report (docs/retargeting.md)")
    sp.add_argument(
        "--print-map", action="store_true", help="print the bone map it would use, as JSON"
    )
    sp.add_argument(
        "--frame-rate", type=float, help="frames per second of an AMC source (default 120)"
    )
    sp.set_defaults(func=cmd_retarget)


def load_pair(source: str, motion: str | None, target: str, frame_rate=None, need_motion=True):
    """(source skeleton, source motion or None, target skeleton) from the files."""
    from .core.formats import is_bvh, load_files

    sk, mo = load_files(source, motion, frame_rate)
    if need_motion and mo is None:
        what = "the BVH has no frames" if is_bvh(source) else "give the AMC motion after the ASF"
        raise InputError(f"{source}: no source motion: {what}")
    tk, _ = load_files(target)
    return sk, mo, tk


def cmd_retarget(args) -> int:
    from .cli_common import check_output
    from .core.retarget import RetargetOptions, auto_map, load_map, map_document, retarget

    t0 = time.perf_counter()
    from .core.robot_io import is_robot_file

    if is_robot_file(args.to):  # onto a robot: docs/robots.md
        from .cli_robot import run_robot_retarget

        return run_robot_retarget(args)
    if args.print_map:
        if args.out:
            raise InputError("retarget: --print-map prints the map only; leave out --out")
        sk, _, tk = load_pair(args.source, args.motion, args.to, need_motion=False)
        mapping = load_map(args.map, sk, tk) if args.map else auto_map(sk, tk)
        names = Path(args.source).name, Path(args.to).name  # as the viewer's Save map writes
        print(json.dumps(map_document(mapping, *names), indent=2))
        return 0
    if not args.out:
        raise InputError("retarget: give --out OUT.amc or OUT.bvh (or --print-map)")
    check_output(args.out, "--out", (".amc", ".bvh"))
    if args.report:
        check_output(args.report, "--report", (".json",))
    sk, mo, tk = load_pair(args.source, args.motion, args.to, args.frame_rate)
    mapping = load_map(args.map, sk, tk) if args.map else None
    opts = RetargetOptions(ik=not args.no_ik, in_place=args.in_place)
    res = retarget(sk, mo, tk, mapping, opts)
    write_motion(res.motion, args.out)
    report = dict(res.report)
    report["seconds"] = time.perf_counter() - t0
    if args.report:
        from .core.files import write_atomic

        write_atomic(args.report, json.dumps(report, indent=2) + "\n")
    print(summary(args.out, report))
    return 0


def write_motion(motion, path: str) -> None:
    """Write a retargeted motion by the extension of ``path`` (.amc or .bvh)."""
    from .core.formats import save_motion_file

    save_motion_file(motion, path)


def summary(out: str, report: dict) -> str:
    """The one line ``retarget`` prints."""
    before = max(report["slide_before"], default=0.0)
    after = max(report["slide_after"], default=0.0)
    return (
        f"wrote {out}: {report['frames']} frames, {len(report['bone_map'])} bones mapped, "
        f"{len(report['contacts'])} contacts, largest slide {before:.3g} -> {after:.3g} "
        f"file units, {report['seconds']:.2f} s"
    )


def retarget_file(task: tuple) -> tuple[str, int, str | None]:
    """Batch worker: ``(skeleton, motion, target, map path or None, out)`` retargeted;
    returns (motion path, frames, error message or None)."""
    from pathlib import Path

    from .core.retarget import load_map, retarget
    from .errors import IkViewerError

    asf, amc, target, map_path, out = task
    try:
        sk, mo, tk = load_pair(asf, amc, target)
        mapping = load_map(map_path, sk, tk) if map_path else None
        res = retarget(sk, mo, tk, mapping)
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        write_motion(res.motion, out)
        return amc, mo.n_frames, None
    except IkViewerError as exc:
        return amc, 0, str(exc)
    except Exception as exc:  # one bad take must not end the batch: report it, go on
        return amc, 0, f"{amc}: {type(exc).__name__}: {exc}"


def check_batch_target(target: str, map_path: str | None) -> None:
    """Fail at once (InputError) on a batch target without legs or a map that names
    bones the target does not have."""
    from .core.formats import load_files
    from .core.lexer import read_bytes
    from .core.retarget import find_limbs, parse_map
    from .core.retarget.bonemap import MAX_MAP_BYTES

    tk, _ = load_files(target)
    find_limbs(tk)
    if map_path:
        try:
            text = read_bytes(map_path, MAX_MAP_BYTES).decode("utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise InputError(f"{map_path}: cannot read the bone map: {e.strerror or e}") from None
        for t in parse_map(text, map_path).values():
            try:
                tk.bone_index(t)
            except InputError:
                raise InputError(f"{map_path}: bone map: the target has no bone {t!r}") from None
