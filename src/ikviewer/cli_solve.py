"""``ikviewer solve``: one chain (``--start/--end/--target``) or the full body
(``--effector``, ``--orient``, ``--pin``, ``--root``); docs/cli.md has the reference.

Angles on the command line and in the output are degrees; orientation goals are
``G = Rz(RZ) @ Ry(RY) @ Rx(RX)``; positions in the file's length units.
"""

from __future__ import annotations

import json
import math
import sys

from .cli_common import add_option_args, load, print_warnings, solver_options
from .errors import InputError


def _start_pose(args, sk, mo):
    if mo is not None:
        if not 0 <= args.frame < mo.n_frames:
            raise InputError(f"--frame {args.frame} out of range 0..{mo.n_frames - 1}")
        return mo.pose(args.frame), mo.angle_unit
    return sk.rest_pose(), sk.angle_unit


def _numbers(values, what: str) -> list[float]:
    out = []
    for v in values:
        try:
            x = float(v)
        except ValueError:
            raise InputError(f"{what}: expected a number, got {v!r}") from None
        if not math.isfinite(x):
            raise InputError(f"{what}: values must be finite, got {v!r}")
        out.append(x)
    return out


def effectors_from_args(args, sk) -> list:
    """The Effector list of --effector/--orient/--pin (a bone with both --effector and
    --orient is one goal; a bone given twice, or as pin and goal, is an error)."""
    from .core.effectors import Effector

    goals: dict[int, dict] = {}
    for flag, items, key in (
        ("--effector", args.effector or [], "position"),
        ("--orient", args.orient or [], "orientation"),
    ):
        for bone, *vals in items:
            b = sk.bone_index(bone)
            nums = _numbers(vals, f"{flag} {bone}")
            if key == "orientation":
                nums = [math.radians(v) for v in nums]
            g = goals.setdefault(b, {})
            if key in g:
                raise InputError(f"{flag}: bone {sk.names[b]!r} is given twice")
            g[key] = nums
    pins: list[int] = []
    for bone in args.pin or []:
        b = sk.bone_index(bone)
        if b in pins:
            raise InputError(f"--pin: bone {sk.names[b]!r} is given twice")
        if b in goals:
            raise InputError(f"bone {sk.names[b]!r} is given both as a pin and as a goal")
        pins.append(b)
    effs = [Effector.pin(sk.names[b]) for b in pins]
    effs += [
        Effector(sk.names[b], g.get("position"), g.get("orientation")) for b, g in goals.items()
    ]
    return effs


def _effector_doc(e) -> dict:
    from .core.rotations import euler_degrees_xyz

    return {
        "bone": e.bone,
        "kind": e.kind,
        "target": None if e.target is None else e.target.tolist(),
        "orientation": None
        if e.target_orientation is None
        else euler_degrees_xyz(e.target_orientation),
        "position": e.position.tolist(),
        "error": e.error,
        "orientation_error_deg": None
        if e.orientation_error is None
        else math.degrees(e.orientation_error),
        "status": e.status,
    }


def _all_bones(sk, pose, unit) -> dict:
    values = sk.pose_to_dict(pose, unit)
    return {name: values.get(name, []) for name in sk.names}


def _solve_body(args, sk, pose, unit, options):
    from .core.body import solve_body

    if args.include_root:
        raise InputError("--include-root is for --start/--end chains; use --root")
    effs = effectors_from_args(args, sk)
    res = solve_body(sk, pose, effs, root=args.root or "fixed", options=options)
    if args.json:
        doc = {
            "status": res.status,
            "iterations": res.iterations,
            "effectors": [_effector_doc(e) for e in res.effectors],
            "notices": list(res.notices),
            "pose": _all_bones(sk, res.pose, unit),
        }
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
        return res.pose
    print(f"status: {res.status}  iterations: {res.iterations}  error: {res.error:.6g}")
    for e in res.effectors:
        p = e.position
        line = f"{e.kind} {e.bone}: position {p[0]:.6g} {p[1]:.6g} {p[2]:.6g}"
        if e.target is not None:
            line += f"  error {e.error:.3g}"
        if e.orientation_error is not None:
            line += f"  orientation error {math.degrees(e.orientation_error):.3g} deg"
        print(f"{line}  {e.status}")
    for n in res.notices:
        print(f"note: {n}")
    _print_pose(sk, res.pose, unit)
    return res.pose


def _solve_chain(args, sk, pose, unit, options):
    from .core.ik import IKSolver

    if args.root is not None:
        raise InputError("--root is for --effector/--orient/--pin; a chain uses --include-root")
    solver = IKSolver(sk, args.start, args.end, include_root=args.include_root)
    res = solver.solve(pose, args.target, options)
    if args.json:
        doc = {
            "status": res.status,
            "iterations": res.iterations,
            "error": res.error,
            "end_position": res.end_position.tolist(),
            "chain": list(solver.chain_names),
            "pose": sk.pose_to_dict(res.pose, unit),
        }
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
        return res.pose
    p = res.end_position
    print(f"status: {res.status}  iterations: {res.iterations}  error: {res.error:.6g}")
    print(f"end position: {p[0]:.6g} {p[1]:.6g} {p[2]:.6g}")
    print(f"chain: {' -> '.join(solver.chain_names)}")
    _print_pose(sk, res.pose, unit)
    return res.pose


def _print_pose(sk, pose, unit) -> None:
    for name, vals in sk.pose_to_dict(pose, unit).items():
        print(f"  {name} {' '.join(f'{v:.6g}' for v in vals)}")


def run_solve(args) -> int:
    import numpy as np

    from .core.amc import save_motion
    from .core.skeleton import Motion

    chain = [args.start, args.end, args.target]
    body = args.effector or args.orient or args.pin
    if any(v is not None for v in chain) and body:
        raise InputError("give either --start/--end/--target or --effector/--orient/--pin")
    if not body and any(v is None for v in chain):
        raise InputError(
            "solve needs --start, --end and --target, or at least one --effector, --orient or --pin"
        )
    sk, mo = load(args.skeleton, args.motion)
    print_warnings(sk, mo)
    pose, unit = _start_pose(args, sk, mo)
    options = solver_options(args)
    solve = _solve_body if body else _solve_chain
    solved = solve(args, sk, pose, unit, options)
    if args.out:
        save_motion(Motion(skeleton=sk, values=np.asarray(solved)[None], angle_unit=unit), args.out)
        if not args.json:
            print(f"wrote {args.out}")
    return 0


def add_solve_parser(sub, func) -> None:
    """The ``solve`` subcommand; argparse defaults of the solver options come from
    SolverOptions (shown in the help), never a copy."""
    sp = sub.add_parser("solve", help="solve IK: a chain and a target, or several effectors")
    sp.add_argument("skeleton", help="ASF skeleton file")
    sp.add_argument("--motion", help="AMC file whose frame is the start pose")
    sp.add_argument("--frame", type=int, default=0, help="0-based frame index (default 0)")
    sp.add_argument("--start", help="chain: start bone (the last bone that moves)")
    sp.add_argument("--end", help="chain: end bone (its end point reaches the target)")
    sp.add_argument(
        "--target", type=float, nargs=3, metavar=("X", "Y", "Z"), help="chain: target, file units"
    )
    add_effector_args(sp)
    add_option_args(sp)
    sp.add_argument("--include-root", action="store_true", help="chain: let the root rotate too")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.add_argument("--out", help="write the solved pose as a one-frame AMC")
    sp.set_defaults(func=func)


def add_effector_args(sp) -> None:
    """--effector, --orient, --pin and --root: one definition for ``solve`` and ``view``."""
    sp.add_argument(
        "--effector",
        action="append",
        nargs=4,
        metavar=("BONE", "X", "Y", "Z"),
        help="a position goal for BONE's end point, file units (repeatable)",
    )
    sp.add_argument(
        "--orient",
        action="append",
        nargs=4,
        metavar=("BONE", "RX", "RY", "RZ"),
        help="an orientation goal for BONE, degrees, G = Rz @ Ry @ Rx (repeatable)",
    )
    sp.add_argument(
        "--pin",
        action="append",
        metavar="BONE",
        help="hold BONE's end point and rotation where they are in the start pose (repeatable)",
    )
    sp.add_argument(
        "--root",
        choices=["fixed", "rotate", "free"],
        help="effectors: the root holds still (default), may rotate, or rotate and translate",
    )
