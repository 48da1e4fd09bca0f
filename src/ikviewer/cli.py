"""The ``ikviewer`` command line: a thin layer over the Python API.

Subcommands: ``view`` (the window; the default), ``render`` (one frame offscreen),
``info``, ``fk``, ``solve``, ``convert``. Bad input prints one line ``file:line: message``
and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from .cli_common import check_output
from .cli_common import load as _load
from .cli_common import parse_frames as _parse_frames
from .cli_common import print_warnings as _print_warnings
from .core.defaults import DEFAULT_FRAME_RATE
from .errors import IkViewerError, InputError

EXIT_BAD_INPUT = 2


def _deg(v: float) -> str:
    return "inf" if v == math.inf else "-inf" if v == -math.inf else f"{math.degrees(v):g}"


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
        f"orientation {' '.join(f'{math.degrees(v):g}' for v in sk.root_orientation)} deg"
    )
    width = max(len(n) for n in sk.names)
    print(f"  {'bone':<{width}}  {'parent':<{width}}  {'length':>9}  dofs (limits, deg)")
    for i in sk.file_order:
        parent = sk.names[sk.parents[i]] if sk.parents[i] >= 0 else "-"
        lims = sk.limits[sk.dof_slice(i)]
        dofs = []
        for t, (lo, hi) in zip(sk.dofs[i], lims, strict=True):
            if i == 0 or (math.isinf(lo) and math.isinf(hi)):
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
        print(f"motion: {args.motion or args.skeleton}")
        print(
            f"  frames: {mo.n_frames} (numbers {mo.frame_numbers[0]}..{mo.frame_numbers[-1]})"
            f", frame rate: {mo.frame_rate:g} Hz, duration: {mo.duration:.3f} s, "
            f"angles in file: {mo.angle_unit}"
        )
        from .core.limit_excess import limit_excess

        print(f"  limits: {limit_excess(mo).line()}")
    return 0


# ----- fk -----------------------------------------------------------------------------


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
    from .core.formats import is_bvh, load_files

    src, dst = Path(args.input), Path(args.output)
    if src.suffix.lower() == ".amc":
        if not args.skeleton:
            raise InputError("convert: an AMC file needs --skeleton FILE.asf (or FILE.bvh)")
        sk, mo = load_files(args.skeleton, src, args.fps)
    else:
        sk, mo = load_files(src)
    _print_warnings(sk, mo)
    if args.fps is not None and mo is not None:
        if not (math.isfinite(args.fps) and args.fps > 0):
            raise InputError(f"--fps must be a positive number, got {args.fps}")
        mo.frame_rate = args.fps
    if is_bvh(dst):
        from .core.bvh_write import save_bvh

        save_bvh(
            sk,
            mo,
            dst,
            order=args.order,
            decimals=args.decimals,
            keep_empty_joints=not args.compact,
        )
    elif dst.suffix.lower() == ".asf" or src.suffix.lower() == ".asf":
        from .core.asf import save_skeleton

        save_skeleton(_acclaim(sk), dst, _angle_unit(args))
    else:
        _convert_to_amc(args, sk, mo, dst)
    print(f"wrote {dst}")
    return 0


def _acclaim(sk):
    """``acclaim_skeleton(sk)``, its renamings printed as warnings."""
    from .core.formats import acclaim_skeleton

    out = acclaim_skeleton(sk)
    for w in out.warnings[len(sk.warnings) :]:
        print(f"warning: {w}", file=sys.stderr)
    return out


def _angle_unit(args) -> str | None:
    return {"degrees": "deg", "radians": "rad", None: None}[args.angles]


def _convert_to_amc(args, sk, mo, dst: Path) -> None:
    """The motion as AMC; from a BVH, also its skeleton as ASF beside it, unless
    --skeleton names an ASF with the same bones and dofs."""
    import numpy as np

    from .core.amc import save_motion
    from .core.asf import load_skeleton, save_skeleton
    from .core.formats import acclaim_motion, is_bvh

    if mo is None:
        raise InputError(f"convert: {args.input} has no frames to write as AMC")
    if is_bvh(args.input):
        target = _acclaim(sk)
        if args.skeleton:
            given = load_skeleton(args.skeleton)
            if (
                tuple(n.lower() for n in given.names) != tuple(n.lower() for n in target.names)
                or given.dofs != target.dofs
                or not np.array_equal(given.parents, target.parents)
            ):
                raise InputError(
                    f"convert: {args.skeleton} does not match the skeleton of {args.input} "
                    "(bones, parents or dofs differ); leave out --skeleton to write one"
                )
            target = given
        else:
            asf = dst.with_suffix(".asf")
            save_skeleton(target, asf, _angle_unit(args))
            print(f"wrote {asf}")
        mo = acclaim_motion(mo, target)
    save_motion(mo, dst, _angle_unit(args))


# ----- solve --------------------------------------------------------------------------
def cmd_solve(args) -> int:
    """``ikviewer solve``: see ``cli_solve.py`` and docs/cli.md."""
    from .cli_solve import run_solve

    return run_solve(args)


# ----- argument checks ----------------------------------------------------------------
#: output files per command: (argument, its option name, required suffixes or None)...
OUTPUTS = {
    "render": [("out", "--out", (".png",)), ("video", "--video", (".mp4", ".gif"))],
    "view": [("screenshot", "--screenshot", (".png",)), ("save_pose", "--save-pose", None)],
    "solve": [("out", "--out", None)],
    "convert": [("output", "OUT", None)],
    "edit": [("out", "--out", None), ("report", "--report", None)],
    # the extension is the command's to check: .amc/.bvh onto a skeleton, more onto a robot
    "retarget": [("out", "--out", None), ("report", "--report", (".json",))],
}


def _check_outputs(args) -> None:
    """Every output path of the command checked before any work (``check_output``)."""
    for name, option, suffixes in OUTPUTS.get(getattr(args, "command", None) or "", []):
        if getattr(args, name, None):
            check_output(getattr(args, name), option, suffixes)


class _UsageError(IkViewerError):
    """A malformed command line (what argparse would print with the usage)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``ikviewer: PROG: message`` (the usage is what
    ``--help`` is for)."""

    def error(self, message: str):
        command = self.prog.partition(" ")[2]  # "" for the top level
        raise _UsageError(f"{command}: {message}" if command else message)

    def _parse_optional(self, arg_string):
        """A word that Python's ``float`` reads (``-1e-3``, ``-2E1``, ``-inf``) is a value,
        never an option: argparse alone takes only ``-1`` and ``-1.5`` as numbers."""
        if arg_string[:1] == "-" and _is_float(arg_string):
            return None
        return super()._parse_optional(arg_string)


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# ----- parser -------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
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
            default=DEFAULT_FRAME_RATE,
            help=f"frames per second of the motion (AMC stores none; default "
            f"{DEFAULT_FRAME_RATE:g})",
        )

    sp = sub.add_parser("info", help="bones, dofs, limits, units, frames, frame rate")
    files(sp)
    sp.set_defaults(func=cmd_info)

    sp = sub.add_parser("fk", help="forward kinematics: bone start and end positions")
    files(sp)
    sp.add_argument("--frames", help="0-based frame indices, e.g. 0,10,99 or 5-20")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.set_defaults(func=cmd_fk)

    _add_convert_parser(sub)

    from .cli_solve import add_solve_parser

    add_solve_parser(sub, cmd_solve)

    from . import cli_clip

    cli_clip.add_parsers(sub)
    from .cli_batch import add_parser as add_batch_parser

    add_batch_parser(sub)
    from . import cli_retarget

    cli_retarget.add_parser(sub)
    try:
        from .app import commands as app_commands
    except ImportError:
        app_commands = None
    if app_commands is not None:
        app_commands.add_parsers(sub)
    return p


def _add_convert_parser(sub) -> None:
    sp = sub.add_parser(
        "convert", help="convert between ASF/AMC and BVH, or re-write a file canonically"
    )
    sp.add_argument("input", help="ASF, AMC or BVH file")
    sp.add_argument("output", help="file to write (atomically): .asf, .amc or .bvh")
    sp.add_argument("--skeleton", help="the ASF (or BVH) an AMC input belongs to")
    sp.add_argument(
        "--angles", choices=["degrees", "radians"], help="angle unit to write (default: as read)"
    )
    sp.add_argument(
        "--fps",
        type=float,
        help=f"frame rate of the motion (default: the BVH's; AMC: {DEFAULT_FRAME_RATE:g})",
    )
    sp.add_argument(
        "--order",
        default="ZYX",
        type=str.upper,
        choices=["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"],
        help="BVH output: rotation channel order of every joint (default ZYX)",
    )
    sp.add_argument(
        "--decimals",
        type=int,
        help="BVH output: digits after the point (default: the shortest exact text)",
    )
    sp.add_argument(
        "--compact",
        action="store_true",
        help="BVH output: leave out dof-less bones that sit on their parent's joint (e.g. "
        "CMU's lhipjoint); by default every bone is a joint, as in CMU's BVH releases",
    )
    sp.add_argument("--keep-empty-joints", action="store_true", help=argparse.SUPPRESS)
    sp.set_defaults(func=cmd_convert)


def with_default_command(argv: list[str]) -> list[str]:
    """``view`` is the default: ``ikviewer``, ``ikviewer FILE.asf [FILE.amc]``,
    ``ikviewer FILE.bvh`` and
    ``ikviewer --option ...`` all open the viewer."""
    known = {"view", "render", "info", "fk", "solve", "convert", "edit", "batch", "retarget"}
    known |= {"-h", "--help"}
    if (
        not argv
        or argv[0] not in known
        and (argv[0].startswith("-") or argv[0].lower().endswith((".asf", ".amc", ".bvh")))
    ):
        return ["view", *argv]
    return list(argv)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for any bad input, with one
    ``ikviewer: ...`` line on stderr; ``IKVIEWER_DEBUG=1`` shows tracebacks of bugs)."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        parser = build_parser()
        args = parser.parse_args(with_default_command(argv))
        if not getattr(args, "func", None):
            parser.print_help()
            return EXIT_BAD_INPUT
        _check_outputs(args)
        order_files(args)
        return int(args.func(args) or 0)
    except IkViewerError as exc:
        _fail(str(exc))
    except BrokenPipeError:
        return 0
    except (MemoryError, RecursionError) as exc:
        _fail(f"out of memory or too deeply nested input ({type(exc).__name__})")
    except OSError as exc:
        _fail(f"{exc.filename + ': ' if exc.filename else ''}{exc.strerror or exc}")
    except Exception as exc:  # a bug: still one line, unless debugging
        if os.environ.get("IKVIEWER_DEBUG"):
            raise
        _fail(f"internal error ({type(exc).__name__}: {exc}); IKVIEWER_DEBUG=1 shows where")
    return EXIT_BAD_INPUT


def order_files(args) -> None:
    """The skeleton before its motion, whatever order they were given in (``info
    01_01.amc 01.asf``); a motion (.amc) given without a skeleton is an InputError that
    says so (an AMC read as an ASF only says the ``:root`` section is missing)."""
    sk, mo = getattr(args, "skeleton", None), getattr(args, "motion", None)
    if not isinstance(sk, str) or not sk.lower().endswith(".amc"):
        return
    if isinstance(mo, str) and mo.lower().endswith((".asf", ".bvh")):
        args.skeleton, args.motion = mo, sk
    elif mo is None:
        raise InputError(f"{sk} is a motion; give its skeleton (.asf) first")


def _fail(message: str) -> None:
    first = message.strip().splitlines()[0] if message.strip() else "failed"
    print(f"ikviewer: {first}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
