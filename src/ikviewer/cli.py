"""The ``ikviewer`` command line: a thin layer over the Python API.

Subcommands: ``view`` (the window; the default), ``render`` (one frame offscreen),
``info``, ``fk``, ``solve``, ``convert``. Bad input prints one line ``file:line: message``
and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from .errors import IkViewerError, InputError

EXIT_BAD_INPUT = 2


def _load(asf: str, amc: str | None, frame_rate: float = 120.0):
    from .core.amc import load_motion
    from .core.asf import load_skeleton

    sk = load_skeleton(asf)
    mo = load_motion(amc, sk, frame_rate=frame_rate) if amc else None
    return sk, mo


def _print_warnings(*objs) -> None:
    for o in objs:
        for w in getattr(o, "warnings", None) or []:
            print(f"warning: {w}", file=sys.stderr)


def _deg(v: float) -> str:
    return "inf" if np.isinf(v) and v > 0 else "-inf" if np.isinf(v) else f"{np.degrees(v):g}"


# ----- info ---------------------------------------------------------------------------
def cmd_info(args) -> int:
    sk, mo = _load(args.skeleton, args.motion, args.frame_rate)
    _print_warnings(sk, mo)
    print(f"skeleton: {args.skeleton}")
    print(f"  name: {sk.name or '-'}   version: {sk.version}")
    print(f"  units: mass {sk.mass_unit:g}, length {sk.length_unit:g}, angle {sk.angle_unit}")
    print(
        f"  bones: {sk.n_bones} (root included), dofs: {sk.n_dofs}, "
        f"rest height: {sk.height():.4g} file units"
    )
    print(
        f"  root: order {' '.join(t.upper() for t in sk.dofs[0])}, axis "
        f"{sk.root_axis_order}, position {' '.join(f'{v:g}' for v in sk.root_position)}, "
        f"orientation {' '.join(f'{np.degrees(v):g}' for v in sk.root_orientation)} deg"
    )
    width = max(len(n) for n in sk.names)
    print(f"  {'bone':<{width}}  {'parent':<{width}}  {'length':>9}  dofs (limits, deg)")
    for i in sk.file_order:
        parent = sk.names[sk.parents[i]] if sk.parents[i] >= 0 else "-"
        lims = sk.limits[sk.dof_slice(i)]
        dofs = []
        for t, (lo, hi) in zip(sk.dofs[i], lims, strict=True):
            if i == 0 or np.all(np.isinf([lo, hi])):
                dofs.append(t)
            elif t in ("rx", "ry", "rz"):
                dofs.append(f"{t} [{_deg(lo)}, {_deg(hi)}]")
            else:
                dofs.append(f"{t} [{lo:g}, {hi:g}]")
        print(
            f"  {sk.names[i]:<{width}}  {parent:<{width}}  {sk.lengths[i]:>9.4g}  "
            f"{', '.join(dofs) or '-'}"
        )
    if mo is not None:
        print(f"motion: {args.motion}")
        print(
            f"  frames: {mo.n_frames} (numbers {mo.frame_numbers[0]}..{mo.frame_numbers[-1]})"
            f", frame rate: {mo.frame_rate:g} Hz, duration: {mo.duration:.3f} s, "
            f"angles in file: {mo.angle_unit}"
        )
    return 0


# ----- fk -----------------------------------------------------------------------------
def _parse_frames(spec: str | None, n: int) -> list[int]:
    if spec is None:
        return list(range(n))
    out = []
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if "-" in part[1:]:
                a, b = part.split("-", 1)
                out.extend(range(int(a), int(b) + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise InputError(
                f"--frames: expected indices like 0,10,99 or 5-20, found {part!r}"
            ) from None
    for f in out:
        if not 0 <= f < n:
            raise InputError(f"--frames: index {f} out of range 0..{n - 1}")
    return out


def cmd_fk(args) -> int:
    from .core.fk import forward_kinematics

    sk, mo = _load(args.skeleton, args.motion, args.frame_rate)
    _print_warnings(sk, mo)
    if mo is None:
        values, numbers = sk.rest_pose()[None], [0]
        frames = _parse_frames(args.frames, 1)
    else:
        frames = _parse_frames(args.frames, mo.n_frames)
        values, numbers = mo.values[frames], [int(mo.frame_numbers[f]) for f in frames]
    fk = forward_kinematics(sk, values)
    order = list(sk.file_order)
    if args.json:
        doc = {
            "bones": [sk.names[i] for i in order],
            "frames": [
                {
                    "index": int(f),
                    "number": int(num),
                    "start": fk.starts[k][order].tolist(),
                    "end": fk.ends[k][order].tolist(),
                }
                for k, (f, num) in enumerate(zip(frames, numbers, strict=True))
            ],
        }
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
        return 0
    width = max(len(n) for n in sk.names)
    for k, (f, num) in enumerate(zip(frames, numbers, strict=True)):
        print(f"frame index {f} (number {num})")
        for i in order:
            s, e = fk.starts[k][i], fk.ends[k][i]
            print(
                f"  {sk.names[i]:<{width}}  start {s[0]:10.4f} {s[1]:10.4f} {s[2]:10.4f}"
                f"   end {e[0]:10.4f} {e[1]:10.4f} {e[2]:10.4f}"
            )
    return 0


# ----- convert ------------------------------------------------------------------------
def cmd_convert(args) -> int:
    from .core.amc import load_motion, save_motion
    from .core.asf import load_skeleton, save_skeleton

    src = Path(args.input)
    unit = {"degrees": "deg", "radians": "rad", None: None}[args.angles]
    if src.suffix.lower() == ".asf":
        sk = load_skeleton(src)
        _print_warnings(sk)
        save_skeleton(sk, args.output, unit)
    else:
        if not args.skeleton:
            raise InputError("convert: an AMC file needs --skeleton FILE.asf")
        sk = load_skeleton(args.skeleton)
        mo = load_motion(src, sk)
        _print_warnings(sk, mo)
        save_motion(mo, args.output, unit)
    print(f"wrote {args.output}")
    return 0


# ----- solve --------------------------------------------------------------------------
def _max_angle(degrees: float) -> float:
    if not degrees > 0:
        raise InputError(f"--max-angle must be a number of degrees > 0, got {degrees}")
    return math.radians(degrees)


def cmd_solve(args) -> int:
    from .core.amc import save_motion
    from .core.ik import IKSolver
    from .core.skeleton import Motion

    sk, mo = _load(args.skeleton, args.motion)
    _print_warnings(sk, mo)
    if mo is not None:
        if not 0 <= args.frame < mo.n_frames:
            raise InputError(f"--frame {args.frame} out of range 0..{mo.n_frames - 1}")
        pose = mo.pose(args.frame)
        unit = mo.angle_unit
    else:
        pose, unit = sk.rest_pose(), sk.angle_unit
    solver = IKSolver(
        sk, args.start, args.end, include_root=args.include_root, weights=args.weights
    )
    res = solver.solve(
        pose,
        args.target,
        step=args.step,
        epsilon=args.epsilon,
        max_iterations=args.max_iterations,
        method=args.method,
        damping=args.damping,
        use_limits=not args.no_limits,
        max_angle=_max_angle(args.max_angle),
    )
    if args.out:
        save_motion(Motion(skeleton=sk, values=res.pose[None], angle_unit=unit), args.out)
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
    else:
        p = res.end_position
        print(f"status: {res.status}  iterations: {res.iterations}  error: {res.error:.6g}")
        print(f"end position: {p[0]:.6g} {p[1]:.6g} {p[2]:.6g}")
        print(f"chain: {' -> '.join(solver.chain_names)}")
        for name, vals in sk.pose_to_dict(res.pose, unit).items():
            print(f"  {name} {' '.join(f'{v:.6g}' for v in vals)}")
        if args.out:
            print(f"wrote {args.out}")
    return 0


# ----- parser -------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ikviewer",
        description=(
            "Interactive inverse kinematics on Acclaim ASF/AMC skeletons. "
            "With no subcommand, opens the viewer on the built-in skeleton."
        ),
    )
    sub = p.add_subparsers(dest="command")

    def files(sp, motion=True):
        sp.add_argument("skeleton", help="ASF skeleton file")
        if motion:
            sp.add_argument("motion", nargs="?", help="AMC motion file")
        sp.add_argument(
            "--frame-rate",
            type=float,
            default=120.0,
            help="frames per second of the motion (AMC stores none; default 120)",
        )

    sp = sub.add_parser("info", help="bones, dofs, limits, units, frames, frame rate")
    files(sp)
    sp.set_defaults(func=cmd_info)

    sp = sub.add_parser("fk", help="forward kinematics: bone start and end positions")
    files(sp)
    sp.add_argument("--frames", help="0-based frame indices, e.g. 0,10,99 or 5-20")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.set_defaults(func=cmd_fk)

    sp = sub.add_parser("convert", help="re-write an ASF or AMC file canonically")
    sp.add_argument("input", help="ASF or AMC file")
    sp.add_argument("output", help="file to write (atomically)")
    sp.add_argument("--skeleton", help="the ASF an AMC input belongs to")
    sp.add_argument(
        "--angles", choices=["degrees", "radians"], help="angle unit to write (default: as read)"
    )
    sp.set_defaults(func=cmd_convert)

    sp = sub.add_parser("solve", help="solve IK for a chain and a target")
    sp.add_argument("skeleton", help="ASF skeleton file")
    sp.add_argument("--motion", help="AMC file whose frame is the start pose")
    sp.add_argument("--frame", type=int, default=0, help="0-based frame index (default 0)")
    sp.add_argument("--frame-rate", type=float, default=120.0, help=argparse.SUPPRESS)
    sp.add_argument("--start", required=True, help="start bone (the last bone that moves)")
    sp.add_argument("--end", required=True, help="end bone (its end point reaches the target)")
    sp.add_argument(
        "--target",
        required=True,
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="target, in the file's length units",
    )
    sp.add_argument("--step", type=float, default=1.0)
    sp.add_argument("--epsilon", type=float, default=1e-3)
    sp.add_argument("--max-iterations", type=int, default=100)
    sp.add_argument("--method", choices=["pinv", "dls", "dls-adaptive"], default="pinv")
    sp.add_argument(
        "--damping",
        type=float,
        default=0.05,
        help="damped least squares: lambda as a fraction of the chain length",
    )
    sp.add_argument("--include-root", action="store_true", help="let the root rotate too")
    sp.add_argument(
        "--weights",
        choices=["uniform", "natural"],
        default="uniform",
        help="joint weights: uniform (the plain minimum-norm step, default) or "
        "natural (trunk, neck and clavicles stiff, as the viewer does)",
    )
    sp.add_argument("--no-limits", action="store_true", help="ignore the ASF joint limits")
    sp.add_argument(
        "--max-angle",
        type=float,
        default=math.degrees(1.0),
        help="largest turn of any dof in one iteration, degrees (default 57.3 = 1 radian; "
        "inf for the plain step)",
    )
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.add_argument("--out", help="write the solved pose as a one-frame AMC")
    sp.set_defaults(func=cmd_solve)
    from . import cli_clip

    cli_clip.add_parsers(sub)
    try:
        from .app import commands as app_commands
    except ImportError:
        app_commands = None
    if app_commands is not None:
        app_commands.add_parsers(sub)
    return p


def with_default_command(argv: list[str]) -> list[str]:
    """``view`` is the default: ``ikviewer``, ``ikviewer FILE.asf [FILE.amc]`` and
    ``ikviewer --option ...`` all open the viewer."""
    known = {"view", "render", "info", "fk", "solve", "convert", "edit", "batch", "-h", "--help"}
    if (
        not argv
        or argv[0] not in known
        and (argv[0].startswith("-") or argv[0].lower().endswith((".asf", ".amc")))
    ):
        return ["view", *argv]
    return list(argv)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    argv = with_default_command(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return int(args.func(args) or 0)
    except IkViewerError as exc:
        print(f"ikviewer: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
