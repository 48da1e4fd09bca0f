"""Helpers shared by the command-line modules (``cli``, ``cli_solve``, ``cli_clip`` and the
app's ``view``/``render``): loading files with their warnings, the solver options, argument
checks. It imports no other command module, so the command modules form no import circle.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path

from .core.defaults import DEFAULT_FRAME_RATE
from .errors import InputError

#: a whole number as the command line takes it (no sign, no exponent)
WHOLE_NUMBER = re.compile(r"[0-9]+")
#: a range of 0-based frames, ``5-20``
FRAME_RANGE = re.compile(r"([0-9]+)-([0-9]+)")


def load(asf: str, amc: str | None, frame_rate: float = DEFAULT_FRAME_RATE):
    """(skeleton, motion or None) of the files (``core.formats.load_files``)."""
    from .core.formats import load_files

    return load_files(asf, amc, frame_rate)


def print_warnings(*objs) -> None:
    """Each object's ``warnings`` on stderr, one line each."""
    for o in objs:
        for w in getattr(o, "warnings", None) or []:
            print(f"warning: {w}", file=sys.stderr)


def parse_frames(spec: str | None, n: int) -> list[int]:
    """0-based frame indices from ``--frames`` ("0,10,99", "5-20"); every index and range
    is checked against the ``n`` frames before any range is expanded."""
    if spec is None:
        return list(range(n))
    spans: list[tuple[int, int]] = []
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        single, span = WHOLE_NUMBER.fullmatch(part), FRAME_RANGE.fullmatch(part)
        if not (single or span):
            shown = part if len(part) <= 30 else part[:30] + "..."
            raise InputError(
                f"--frames: expected indices like 0,10,99 or ranges like 5-20, found {shown!r}"
            )
        a, b = (part, part) if single else span.groups()
        if len(a) > 12 or len(b) > 12 or not int(a) < n or not int(b) < n:
            raise InputError(f"--frames: {part} out of range 0..{n - 1}")
        if int(b) < int(a):
            raise InputError(f"--frames: range {part} runs backwards (write {b}-{a})")
        spans.append((int(a), int(b)))
    if not spans:
        raise InputError("--frames: no frame given")
    return [f for a, b in spans for f in range(a, b + 1)]


def iteration_budget(text: str) -> int:
    """``--max-iterations``: a whole number 0..MAX_ITERATIONS_LIMIT (not 1e3, not 2.5)."""
    from .core.options import MAX_ITERATIONS_LIMIT as MAX_ITERATIONS

    if not WHOLE_NUMBER.fullmatch(text.strip()) or len(text.strip()) > 12:
        raise argparse.ArgumentTypeError(f"expected a whole number of iterations, found {text!r}")
    n = int(text)
    if n > MAX_ITERATIONS:
        raise argparse.ArgumentTypeError(f"{n} is more than the limit of {MAX_ITERATIONS:,}")
    return n


def check_output(path: str, option: str, suffixes: tuple[str, ...] | None = None) -> None:
    """The one policy for files a command writes: not a folder, the right extension, and
    a parent folder that exists (none is created). InputError otherwise."""
    p = Path(path)
    if not p.name or path.endswith(os.sep) or p.is_dir():
        raise InputError(f"{option}: {path} is a folder; give a file name")
    if suffixes and p.suffix.lower() not in suffixes:
        raise InputError(
            f"{option}: {path}: expected a file name ending in {' or '.join(suffixes)}"
        )
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(
            f"{option}: folder {parent} does not exist (it is not created: make it first)"
        )


def _max_angle(degrees: float) -> float:
    if not degrees > 0:
        raise InputError(f"--max-angle must be a number of degrees > 0, got {degrees}")
    return math.radians(degrees)


def solver_options(args):
    """The SolverOptions of a ``solve`` or ``edit`` call: ``--preset`` (default
    ``"default"``) with the options given on the command line applied (their defaults come
    from the preset)."""
    from .core.options import PRESETS

    changes = {
        "step": args.step,
        "epsilon": args.epsilon,
        "max_iterations": args.max_iterations,
        "method": args.method,
        "damping": args.damping,
        "weights": args.weights,
        "max_angle": None if args.max_angle is None else _max_angle(args.max_angle),
        "priorities": args.priorities,
    }
    if args.no_limits:
        changes["use_limits"] = False
    if getattr(args, "strict_limits", False):
        changes["strict_limits"] = True
    return PRESETS[args.preset].replace(**{k: v for k, v in changes.items() if v is not None})


def add_option_args(sp) -> None:
    """The solver options of ``solve`` and ``edit``; their defaults (shown in the help)
    are SolverOptions', never a copy."""
    from .core.options import METHODS, PRESETS, PRIORITIES, WEIGHTS, SolverOptions

    d = SolverOptions()
    sp.add_argument(
        "--preset",
        choices=list(PRESETS),
        default="default",
        help="named solver options that the options below change (default: default)",
    )
    sp.add_argument("--step", type=float, help=f"fraction of the step taken (default {d.step})")
    sp.add_argument(
        "--epsilon", type=float, help=f"converged below this error, file units ({d.epsilon})"
    )
    sp.add_argument(
        "--max-iterations",
        metavar="N",
        type=iteration_budget,
        help=f"iteration budget (default {d.max_iterations})",
    )
    sp.add_argument("--method", choices=list(METHODS), help=f"(default {d.method})")
    sp.add_argument(
        "--damping",
        type=float,
        help=f"damped least squares: lambda as a fraction of the chain length ({d.damping})",
    )
    sp.add_argument(
        "--priorities",
        choices=list(PRIORITIES),
        help=f"effectors: pins before goals, or one weighted sum (default {d.priorities})",
    )
    sp.add_argument(
        "--weights",
        choices=list(WEIGHTS),
        help=f"joint weights (default {d.weights}): uniform, the plain minimum-norm step, or "
        "natural, trunk, neck and clavicles stiff",
    )
    sp.add_argument("--no-limits", action="store_true", help="ignore the ASF joint limits")
    sp.add_argument(
        "--strict-limits",
        action="store_true",
        help="keep every dof within its ASF limits, also where the take (or start pose) is "
        "beyond them (by default no dof goes further beyond a limit than the source does)",
    )
    sp.add_argument(
        "--max-angle",
        type=float,
        help="largest turn of any dof in one iteration, degrees (default "
        f"{math.degrees(d.max_angle):.3g}; inf for the plain step)",
    )
