"""``ikviewer retarget SOURCE_SKELETON SOURCE_MOTION --to ROBOT.xml|ROBOT.urdf --out OUT``:
a human take put onto a robot (``docs/robots.md``); ``cli_retarget`` hands a robot ``--to``
over here, and ``batch --retarget-to ROBOT`` runs :func:`retarget_one` per take.

``--out`` by extension: ``.npz`` or ``.csv`` (MuJoCo qpos layout, ``core/robot_io.py``),
``.amc`` (for the robot's skeleton: view it with ``ikviewer ROBOT.xml OUT.amc``) or
``.bvh``. ``--report R.json`` writes the report.
"""

from __future__ import annotations

import json
from pathlib import Path

from .errors import InputError

ROBOT_OUTPUTS = (".npz", ".csv", ".amc", ".bvh")


def run_robot_retarget(args) -> int:
    """Run ``retarget ... --to ROBOT``; prints one line with the figures."""
    from .cli_common import check_output
    from .core.formats import load_files
    from .core.robot_io import is_robot_file, load_robot
    from .core.robot_retarget import RobotRetargetOptions, load_robot_map, retarget_to_robot

    if not is_robot_file(args.to):
        raise InputError("--to: give the robot as an MJCF (.xml) or URDF (.urdf) file")
    if getattr(args, "print_map", False) or getattr(args, "no_ik", False):
        raise InputError("retarget onto a robot: --print-map and --no-ik are not supported")
    if not args.out:
        raise InputError("retarget: give --out OUT.npz, OUT.csv, OUT.amc or OUT.bvh")
    check_output(args.out, "--out", ROBOT_OUTPUTS)
    if args.report:
        check_output(args.report, "--report", (".json",))
    fps = args.frame_rate
    sk, mo = load_files(args.source, args.motion, fps)
    if mo is None:
        raise InputError(f"{args.source}: no motion to retarget (give SOURCE_MOTION)")
    robot = load_robot(args.to)
    mapping = load_robot_map(args.map) if args.map else None
    res = retarget_to_robot(sk, mo, robot, mapping, RobotRetargetOptions(frame_rate=fps))
    write_robot_output(robot, res.motion, args.out)
    if args.report:
        from .core.files import write_atomic

        write_atomic(args.report, json.dumps(res.report, indent=1) + "\n")
    r = res.report
    print(
        f"wrote {args.out}: {r['frames']} frames onto {Path(args.to).name}, "
        f"{r['frames_per_second']:.0f} frames/s, {r['limit_violations']} limit violations, "
        f"foot slide {r['foot_slide_mm']:.2f} mm"
    )
    return 0


def write_robot_output(robot, motion, path) -> None:
    """The robot's motion to ``path`` by its extension (see the module's docstring)."""
    from .core.robot_io import save_robot_motion

    suffix = Path(path).suffix.lower()
    if suffix in (".npz", ".csv"):
        save_robot_motion(robot, motion, path)
    elif suffix == ".bvh":
        from .core.bvh_write import save_bvh

        save_bvh(robot.skeleton, motion, path)
    else:
        from .core.amc import save_motion

        save_motion(motion, path, "rad")


def robot_file(path: str) -> str:
    """``path`` checked to be a readable robot description (read once here, so a bad
    robot is one error before any take runs)."""
    from .core.robot_io import is_robot_file, load_robot

    if not is_robot_file(path):
        raise InputError(f"--retarget-to: {path}: give an MJCF (.xml) or URDF (.urdf) file")
    load_robot(path)
    return str(path)


_ROBOT_CACHE: dict = {}


def retarget_one(task: tuple) -> tuple[str, int, str | None]:
    """``batch --retarget-to`` worker: one (ASF, AMC, ROBOT, MAP or None, OUT.npz) task;
    returns (AMC, frames, error message or None), as the batch's other workers."""
    from .core.formats import load_files
    from .core.robot_io import load_robot
    from .core.robot_retarget import retarget_to_robot
    from .errors import IkViewerError

    asf, amc, robot_path, map_path, out = task
    try:
        robot = _ROBOT_CACHE.get(robot_path)
        if robot is None:
            robot = _ROBOT_CACHE[robot_path] = load_robot(robot_path)
        sk, mo = load_files(asf, amc)
        from .core.robot_retarget import load_robot_map

        mapping = load_robot_map(map_path) if map_path else None
        res = retarget_to_robot(sk, mo, robot, mapping)
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        write_robot_output(robot, res.motion, out)
        return amc, mo.n_frames, None
    except IkViewerError as exc:
        return amc, 0, str(exc)
    except Exception as exc:  # one bad take must not end the batch: report it, go on
        return amc, 0, f"{amc}: {type(exc).__name__}: {exc}"
