"""``ikviewer batch``: clean up the feet of every ASF/AMC pair under a folder, in parallel.

Every take is its own task: a bad one (unreadable, broken skeleton, no feet, a dangling
link) is listed as failed and the batch goes on to its summary. Outputs are written
atomically and skipped when newer than their inputs, so a stopped batch is resumed by
running it again. Workers are bounded by the takes, and end when the main process ends,
however it ends (``batch_pool.py``). Progress: a bar on a terminal, else one line a take.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from .errors import IkViewerError, InputError

#: exit status of ``batch`` when some files failed (bad input, like every CLI failure)
EXIT_FAILED = 2


def add_parser(sub) -> None:
    """Register ``batch`` on the ``ikviewer`` subparsers."""
    from .cli_clip import CONTACT_HELP

    sp = sub.add_parser("batch", help="clean up the feet of every ASF/AMC pair under a folder")
    sp.add_argument("input", help="folder of ASF/AMC files (CMU layout)")
    sp.add_argument("--cleanup-feet", action="store_true", help="pin every foot contact")
    sp.add_argument("--out", required=True, help="output folder (mirrors the input's layout)")
    sp.add_argument(
        "--jobs", type=int, help="parallel processes (default: the cores this process may use)"
    )
    sp.add_argument("--contact", action="append", metavar="NAME=VALUE", help=CONTACT_HELP)
    sp.add_argument(
        "--retarget-to",
        metavar="TARGET",
        help="retarget every take onto this ASF or BVH skeleton, or robot (MJCF/URDF)",
    )
    sp.add_argument("--map", help="with --retarget-to: bone map JSON (docs/retargeting.md)")
    sp.add_argument(
        "--ray",
        nargs="?",
        const="local",
        metavar="ADDRESS",
        help="run the takes on a Ray cluster (a local one when no address is given)",
    )
    sp.set_defaults(func=cmd_batch)


def plural(n: int, word: str) -> str:
    """``"1 clip"``, ``"2 clips"``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


# ----- finding the takes --------------------------------------------------------------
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


def _up_to_date(out: Path, inputs: tuple[Path, ...]) -> bool:
    """Whether ``out`` is newer than every input (False when any of them cannot be
    read: the take is then tried, and fails with its own message)."""
    try:
        t = out.stat().st_mtime
        return all(t > p.stat().st_mtime for p in inputs)
    except OSError:
        return False


# ----- one take -----------------------------------------------------------------------
def _named(amc: str, message: str) -> str:
    """A failure line that names the take, whatever the error named."""
    return message if message.startswith(amc) else f"{amc}: {message}"


def clean_one(task: tuple) -> tuple[str, int, str | None]:
    """Clean one take; returns (AMC, frames, error message naming the AMC, or None).
    Never raises for a bad take: one bad take must not end the batch."""
    from .cli_clip import edit_clip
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
            raise InputError(
                f"its skeleton {asf} has none of lfoot, ltoes, rfoot, rtoes "
                "(clean it alone with 'ikviewer edit ... --feet NAMES')"
            )
        values = edit_clip(sk, mo, True, feet, thresholds=thresholds)[0]
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        save_motion(Motion(sk, values, mo.frame_numbers, mo.frame_rate, mo.angle_unit), out)
        return amc, mo.n_frames, None
    except IkViewerError as exc:
        return amc, 0, _named(amc, str(exc))
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        return amc, 0, _named(amc, f"{where}{exc.strerror or exc}")
    except Exception as exc:  # a bug: still this take only
        return amc, 0, _named(amc, f"{type(exc).__name__}: {exc}")


# ----- progress -----------------------------------------------------------------------
class Progress:
    """A tqdm bar on a terminal; elsewhere (a log, a pipe) one line per take."""

    def __init__(self, total: int, stream=None) -> None:
        self.stream = stream or sys.stderr
        self.total, self.count, self.bar = total, 0, None
        if total and _on_terminal(self.stream):
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="clip", file=self.stream, dynamic_ncols=True)

    def update(self, amc: str, frames: int, error: str | None, rate: float) -> None:
        """One take finished (``rate``: frames per second so far)."""
        self.count += 1
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(f"{rate:.0f} frames/s")
            return
        what = "failed" if error is not None else f"{frames} frames"
        print(f"[{self.count}/{self.total}] {amc}: {what}", file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _on_terminal(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


# ----- the command --------------------------------------------------------------------
def _tasks(root: Path, dest: Path, thresholds, retarget=None):
    """(tasks, up-to-date count, failed list) for the takes under ``root``; the tasks
    largest file first. ``retarget``: (target, map or None) for ``--retarget-to``."""
    from .core.robot_io import is_robot_file

    pairs, orphans = find_pairs(root, dest)
    tasks, skipped = [], 0
    extra = tuple(Path(p) for p in retarget or () if p)
    for asf, amc in pairs:
        out = dest / amc.relative_to(root)
        if retarget and is_robot_file(retarget[0]):
            out = out.with_suffix(".npz")  # a robot's qpos
        if _up_to_date(out, (asf, amc, *extra)):
            skipped += 1
        elif retarget:
            tasks.append((str(asf), str(amc), *retarget, str(out)))
        else:
            tasks.append((str(asf), str(amc), str(out), thresholds))
    tasks.sort(key=lambda t: -_size(t[1]))  # longest first: the workers end together
    failed = [(str(p), f"{p}: {why}") for p, why in orphans]
    return tasks, skipped, failed


def _size(path: str) -> int:
    try:
        return os.stat(path).st_size
    except OSError:
        return 0


def load_kernels(cleanup: bool = True) -> None:
    """Load the compiled kernels a take needs before the clock starts and before workers
    are forked (so that each starts with them): for a cleanup, the ahead-of-time cache
    when it holds them all (a take then runs without numba, as a one-shot ``edit``: no
    ~1 s of numba import and cache loading before the first take); else numba's cache
    (AMC scanner and writer, FK, clip solver)."""
    from .core import _aot

    if cleanup and all(_aot.available(name) for name in _aot.KERNELS):
        # what a take imports, imported before the workers are forked
        from .core import amc, asf, clip  # noqa: F401
        from .core.clip import solve  # noqa: F401

        return
    from .core.amc import format_amc, parse_amc
    from .core.asf import parse_asf
    from .core.clip import warm_up
    from .core.warmup import _AMC, _ASF

    warm_up()
    format_amc(parse_amc(_AMC, parse_asf(_ASF), fast=True))


def _cpu_seconds() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def cmd_batch(args) -> int:
    from .cli_clip import contact_thresholds

    root, dest = Path(args.input), Path(args.out)
    worker, retarget = _job_kind(args)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder")
    jobs = args.jobs if args.jobs is not None else usable_cores()
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}")
    tasks, skipped, failed = _tasks(root, dest, contact_thresholds(args.contact), retarget)
    tail = f"{skipped} up to date; {len(failed)} failed"
    if not tasks:
        print(f"nothing to clean under {root}: {tail}")
        return _list_failed(failed)
    workers = min(jobs, len(tasks))
    load_kernels(cleanup=retarget is None)
    frames, done = 0, 0
    t0, cpu0 = time.perf_counter(), _cpu_seconds()
    progress = Progress(len(tasks))
    try:
        for amc, n, error in _results(args, worker, tasks, workers):
            if error is None:
                frames, done = frames + n, done + 1
            else:
                failed.append((amc, error))
            progress.update(amc, n, error, frames / max(time.perf_counter() - t0, 1e-9))
    except KeyboardInterrupt:
        progress.close()
        raise InputError(
            f"stopped after {plural(done, 'clip')}; run the same command again to go on"
        ) from None
    progress.close()
    seconds = time.perf_counter() - t0
    busy = (_cpu_seconds() - cpu0) / max(seconds, 1e-9)
    verb = "retargeted" if retarget else "cleaned"
    print(
        f"{verb} {plural(done, 'clip')} ({frames} frames) in {seconds:.1f} s "
        f"({frames / max(seconds, 1e-9):.0f} frames/s; {plural(workers, 'worker')}, "
        f"{busy:.1f} of {plural(usable_cores(), 'core')} busy); "
        f"{skipped} up to date; {len(failed)} failed"
    )
    return _list_failed(failed)


def _job_kind(args):
    """The worker function and its retarget argument (None when cleaning feet)."""
    if args.cleanup_feet == bool(args.retarget_to):
        raise InputError("batch: give --cleanup-feet or --retarget-to TARGET (one of them)")
    if not args.retarget_to:
        return clean_one, None
    from .cli_retarget import check_batch_target, retarget_file
    from .core.robot_io import is_robot_file

    if is_robot_file(args.retarget_to):  # onto a robot: OUT/.../take.npz (robots.md)
        from .cli_robot import retarget_one, robot_file

        return retarget_one, (robot_file(args.retarget_to), args.map)
    check_batch_target(args.retarget_to, args.map)
    return retarget_file, (args.retarget_to, args.map)


def _results(args, worker, tasks, workers):
    """(amc, frames, error) of each task as it ends, on a local Ray or the local pool."""
    if getattr(args, "ray", None):
        from .batch_ray import run_on_ray

        return run_on_ray(tasks, worker, args.ray, workers)
    from .batch_pool import run_tasks

    return run_tasks(worker, tasks, workers)


def _list_failed(failed: list[tuple[str, str]]) -> int:
    for _amc, msg in failed:
        print(f"ikviewer: {msg}", file=sys.stderr)
    return EXIT_FAILED if failed else 0
