"""``ikviewer edit`` and ``ikviewer batch``: whole-clip editing from the command line.

``edit`` cleans one take (foot contacts pinned) and/or applies a constraints file;
``batch`` cleans every ASF/AMC pair under a folder in parallel (``docs/cli.md``).
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from .errors import IkViewerError, InputError

#: exit status of ``batch`` when some files failed (bad input, like every CLI failure)
EXIT_FAILED = 2


def add_parsers(sub) -> None:
    """Register ``edit`` and ``batch`` on the ``ikviewer`` subparsers."""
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
        help="a contact-detection threshold, e.g. speed_on=0.2 (repeatable; the names and "
        "defaults of ContactThresholds: docs/clip-editing.md)",
    )
    sp.add_argument("--constraints", help="constraints JSON file (docs/clip-editing.md)")
    sp.add_argument("--out", required=True, help="edited motion to write (.amc, or .bvh)")
    sp.add_argument("--report", help="write a JSON report of contacts, slide and steps")
    sp.set_defaults(func=cmd_edit)

    sp = sub.add_parser("batch", help="clean up the feet of every ASF/AMC pair under a folder")
    sp.add_argument("input", help="folder of ASF/AMC files (CMU layout)")
    sp.add_argument("--cleanup-feet", action="store_true", help="pin every foot contact")
    sp.add_argument(
        "--retarget-to",
        metavar="ROBOT",
        help="instead, retarget every take onto this robot (MJCF or URDF): OUT/.../take.npz",
    )
    sp.add_argument("--out", required=True, help="output folder (mirrors the input's layout)")
    sp.add_argument("--jobs", type=int, help="parallel processes (default: all cores)")
    sp.add_argument(
        "--ray",
        nargs="?",
        const="local",
        metavar="ADDRESS",
        help="run the takes on a Ray cluster (a local one when no address is given)",
    )
    sp.add_argument(
        "--contact",
        action="append",
        metavar="NAME=VALUE",
        help="a contact-detection threshold, e.g. speed_on=0.2 (repeatable; the names and "
        "defaults of ContactThresholds: docs/clip-editing.md)",
    )
    sp.set_defaults(func=cmd_batch)


# ----- edit ---------------------------------------------------------------------------
def contact_thresholds(specs: list[str] | None):
    """``--contact NAME=VALUE``... as a ContactThresholds (defaults for the rest)."""
    import dataclasses

    from .core.clip import ContactThresholds

    names = [f.name for f in dataclasses.fields(ContactThresholds)]
    changes = {}
    for spec in specs or ():
        name, sep, value = spec.partition("=")
        if not sep or name.strip() not in names:
            raise InputError(f"--contact: expected NAME=VALUE with NAME one of {', '.join(names)}")
        try:
            changes[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--contact {name}: expected a number, found {value!r}") from None
    return ContactThresholds(**changes)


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


def edit_clip(sk, mo, cleanup: bool, feet, constraints=(), thresholds=None):
    """The edit of ``edit``: returns (edited values, contacts, all constraints, slide
    before, slide after, seconds)."""
    from .core.clip import contact_constraints, contact_slide, detect_contacts, solve_clip
    from .core.fk import forward_kinematics

    t0 = time.perf_counter()
    fk = forward_kinematics(sk, mo.values)
    contacts = detect_contacts(sk, fk.ends, feet, mo.frame_rate, thresholds) if feet else []
    cons = list(constraints)
    if cleanup:
        cons = contact_constraints(sk, mo.values, contacts, mo.frame_rate, fk=fk) + cons
    edit = solve_clip(sk, mo.values, cons)
    seconds = time.perf_counter() - t0
    after = forward_kinematics(sk, edit.values)
    before_s = contact_slide(fk.ends, sk, contacts)
    after_s = contact_slide(after.ends, sk, contacts)
    return edit.values, contacts, cons, before_s, after_s, seconds


def _check_frames(constraints, n_frames: int, path: str) -> None:
    from .errors import ConstraintsError

    for i, c in enumerate(constraints):
        if c.start >= n_frames:
            raise ConstraintsError(
                f"constraints[{i}].frames: first frame {c.start} is past the motion's last "
                f"frame {n_frames - 1}",
                path,
            )


def max_rotation_step_deg(sk, values) -> float:
    """Largest frame-to-frame change of any rotation dof, degrees."""
    import numpy as np

    if values.shape[0] < 2:
        return 0.0
    rot = values[:, sk.rotation_mask]
    return float(np.degrees(np.abs(np.diff(rot, axis=0)).max())) if rot.size else 0.0


def cmd_edit(args) -> int:
    from .core.clip import constraints_path, load_constraints, save_constraints
    from .core.formats import load_files, save_motion_file
    from .core.skeleton import Motion

    sk, mo = load_files(args.skeleton, args.motion)
    if mo is None:
        raise InputError(f"edit: {args.skeleton} has no frames: give its motion (AMC or BVH)")
    feet = _feet(sk, args.feet)
    if args.cleanup_feet and not feet:
        raise InputError("this skeleton has none of lfoot, ltoes, rfoot, rtoes: give --feet")
    if not args.cleanup_feet and not args.constraints:
        raise InputError("edit: nothing to do; give --cleanup-feet and/or --constraints")
    cons = []
    if args.constraints:
        cons = load_constraints(args.constraints, sk)
        _check_frames(cons, mo.n_frames, args.constraints)
    values, contacts, used, before, after, seconds = edit_clip(
        sk, mo, args.cleanup_feet, feet, cons, contact_thresholds(args.contact)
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


def _write_json(path: str, doc) -> None:
    from .core.files import write_atomic

    write_atomic(path, json.dumps(doc, indent=2) + "\n")


# ----- batch --------------------------------------------------------------------------
def find_pairs(
    root: Path, skip: Path | None = None
) -> tuple[list[tuple[Path, Path]], list[tuple[Path, str]]]:
    """Every (ASF, AMC) pair under ``root`` (not looking inside ``skip``, the output
    folder): an AMC takes the only ASF beside it, else the one whose name is the longest
    prefix of its own (``01.asf`` for ``01_02.amc``). Returns the pairs and the AMCs
    without an ASF (with the reason)."""
    pairs, orphans = [], []
    skip_r = skip.resolve() if skip is not None else None
    for folder, dirs, files in os.walk(root):
        folder_p = Path(folder)
        dirs[:] = sorted(d for d in dirs if (folder_p / d).resolve() != skip_r)
        asfs = sorted(f for f in files if f.lower().endswith(".asf"))
        for f in sorted(f for f in files if f.lower().endswith(".amc")):
            stem = Path(f).stem.lower()
            if len(asfs) == 1:
                pairs.append((folder_p / asfs[0], folder_p / f))
                continue
            match = [a for a in asfs if stem.startswith(Path(a).stem.lower())]
            if match:
                best = max(match, key=lambda a: len(Path(a).stem))
                pairs.append((folder_p / best, folder_p / f))
            elif asfs:
                orphans.append((folder_p / f, "several ASF files beside it, none named like it"))
            else:
                orphans.append((folder_p / f, "no ASF file beside it"))
    return pairs, orphans


def _clean_one(task: tuple) -> tuple[str, int, str | None]:
    """Worker: clean one pair; returns (AMC, frames, error message or None)."""
    from .core.amc import load_motion, save_motion
    from .core.asf import load_skeleton
    from .core.clip import default_feet
    from .core.skeleton import Motion

    asf, amc, out, thresholds = task
    try:
        sk = load_skeleton(asf)
        mo = load_motion(amc, sk)
        feet = default_feet(sk)
        if not feet:
            raise InputError("the skeleton has none of lfoot, ltoes, rfoot, rtoes")
        values = edit_clip(sk, mo, True, feet, thresholds=thresholds)[0]
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        save_motion(Motion(sk, values, mo.frame_numbers, mo.frame_rate, mo.angle_unit), out)
        return amc, mo.n_frames, None
    except IkViewerError as exc:
        return amc, 0, str(exc)
    except Exception as exc:  # one bad take must not end the batch: report it, go on
        return amc, 0, f"{amc}: {type(exc).__name__}: {exc}"


def _up_to_date(out: Path, inputs: tuple[Path, ...]) -> bool:
    try:
        t = out.stat().st_mtime
    except OSError:
        return False
    return all(t > p.stat().st_mtime for p in inputs)


def cmd_batch(args) -> int:
    from tqdm import tqdm

    root, dest = Path(args.input), Path(args.out)
    if not args.cleanup_feet and not args.retarget_to:
        raise InputError("batch: nothing to do; give --cleanup-feet or --retarget-to ROBOT")
    if args.cleanup_feet and args.retarget_to:
        raise InputError("batch: give --cleanup-feet or --retarget-to, not both")
    if not root.is_dir():
        raise InputError(f"{root}: not a folder")
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}")
    thresholds = contact_thresholds(args.contact)
    pairs, orphans = find_pairs(root, dest)
    tasks, skipped = [], 0
    worker, robot = _clean_one, None
    if args.retarget_to:
        from .cli_robot import retarget_one, robot_file

        worker, robot = retarget_one, robot_file(args.retarget_to)
    for asf, amc in pairs:
        out = dest / amc.relative_to(root)
        if robot is not None:
            out = out.with_suffix(".npz")
        if _up_to_date(out, (asf, amc)):
            skipped += 1
        else:
            tasks.append((str(asf), str(amc), str(out), robot or thresholds))
    failed = [(str(p), f"{p}: {why}") for p, why in orphans]
    frames, done, t0 = 0, 0, time.perf_counter()
    bar = tqdm(total=len(tasks), unit="file", file=sys.stderr, dynamic_ncols=True)
    try:
        if getattr(args, "ray", None):
            from .batch_ray import run_on_ray

            results = run_on_ray(tasks, worker, args.ray, jobs)
        else:
            results = _run(tasks, jobs, worker)
        for amc, n, error in results:
            if error is None:
                frames += n
                done += 1
            else:
                failed.append((amc, error))
            bar.update(1)
            bar.set_postfix_str(f"{frames / max(time.perf_counter() - t0, 1e-9):.0f} frames/s")
    except KeyboardInterrupt:
        bar.close()
        raise InputError(
            f"stopped after {done} clips; run the same command again to go on"
        ) from None
    bar.close()
    seconds = time.perf_counter() - t0
    print(
        f"{'retargeted' if robot else 'cleaned'} {done} clips ({frames} frames) in {seconds:.1f} s "
        f"({frames / max(seconds, 1e-9):.0f} frames/s, {jobs} jobs); "
        f"{skipped} up to date; {len(failed)} failed"
    )
    for _amc, msg in failed:
        print(f"ikviewer: {msg}", file=sys.stderr)
    return EXIT_FAILED if failed else 0


def _run(tasks, jobs: int, worker=_clean_one):
    """Yield each task's result as it finishes (in this process when ``jobs`` is 1)."""
    if jobs == 1 or len(tasks) <= 1:
        for t in tasks:
            yield worker(t)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from .core.clip import warm_up

    ctx = None
    if "fork" in multiprocessing.get_all_start_methods():
        warm_up()  # load the kernels once here: forked workers start with them loaded
        ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        futures = [pool.submit(worker, t) for t in tasks]
        for fut in as_completed(futures):
            yield fut.result()
