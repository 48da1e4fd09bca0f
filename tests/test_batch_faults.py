"""``ikviewer batch`` on bad folders: every bad take listed, the batch always reaching its
summary, workers bounded by the takes and never outliving the batch, plain progress lines
in a log."""

from __future__ import annotations

import multiprocessing
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import run_ikviewer as run
from helpers import run_ikviewer_on_a_terminal

import ikviewer as ik
from ikviewer.batch_pool import run_tasks


def _take(folder: Path, data_file, name: str = "walk.amc", frames: int = 120) -> Path:
    """The course walk cut to ``frames`` frames, with its skeleton, in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    asf = folder / "skeleton.asf"
    if not asf.exists():
        asf.write_text(Path(data_file("skeleton.asf")).read_text())
    sk = ik.load_skeleton(asf)
    mo = ik.load_motion(data_file("walk.amc"), sk)
    ik.save_motion(ik.Motion(sk, mo.values[:frames]), folder / name)
    return folder / name


def _failed_lines(stderr: str) -> list[str]:
    return [ln for ln in stderr.splitlines() if ln.startswith("ikviewer: ")]


def test_progress_in_a_log_is_one_line_per_take_and_a_summary(tmp_path, data_file):
    _take(tmp_path / "in" / "a", data_file, "one.amc")
    _take(tmp_path / "in" / "a", data_file, "two.amc")
    proc = run("batch", tmp_path / "in", "--cleanup-feet", "--out", tmp_path / "out",
               "--jobs", "1")  # fmt: skip
    assert "\r" not in proc.stderr  # no carriage-return bar in a redirected log
    lines = [ln for ln in proc.stderr.splitlines() if "compiling the numba" not in ln]
    assert len(lines) == 2 and lines[0].startswith("[1/2] ") and lines[1].startswith("[2/2] ")
    assert all(ln.endswith(": 120 frames") for ln in lines)
    assert proc.stdout.startswith("cleaned 2 clips (240 frames) in ")


def test_a_terminal_shows_a_progress_bar(tmp_path, data_file):
    _take(tmp_path / "in", data_file)
    rc, text = run_ikviewer_on_a_terminal(
        "batch", tmp_path / "in", "--cleanup-feet", "--out", tmp_path / "out"
    )
    assert rc == 0 and "1/1 [" in text and "frames/s]" in text and "[1/1] " not in text


def test_one_clip_is_one_clip(tmp_path, data_file):
    _take(tmp_path / "in", data_file)
    proc = run("batch", tmp_path / "in", "--cleanup-feet", "--out", tmp_path / "out")
    assert proc.stdout.startswith("cleaned 1 clip (120 frames) in ")
    assert "1 worker," in proc.stdout and "core" in proc.stdout  # the cores it got


def test_nothing_to_do_says_so_in_one_line(tmp_path):
    (tmp_path / "in").mkdir()
    proc = run("batch", tmp_path / "in", "--cleanup-feet", "--out", tmp_path / "out")
    assert proc.stdout == f"nothing to clean under {tmp_path / 'in'}: 0 up to date; 0 failed\n"
    assert proc.stderr == ""


def test_dangling_links_and_bad_takes_are_listed_and_the_batch_goes_on(tmp_path, data_file):
    root = tmp_path / "in"
    _take(root / "good", data_file)
    (root / "good" / "ghost.amc").symlink_to(root / "good" / "missing.amc")
    broken = root / "broken"
    _take(broken, data_file)
    (broken / "skeleton.asf").write_text(":version 1.10\n:root\n  order TX TY\n")
    feetless = root / "feetless"
    _take(feetless, data_file)
    for f in (feetless / "skeleton.asf", feetless / "walk.amc"):
        f.write_text(f.read_text().replace("foot", "paw").replace("toes", "claw"))
    (root / "lost").mkdir()
    (root / "lost" / "lost.asf").symlink_to(root / "nowhere.asf")
    _take(root / "lost2", data_file, "lost.amc")
    os.replace(root / "lost2" / "lost.amc", root / "lost" / "lost.amc")
    proc = run("batch", root, "--cleanup-feet", "--out", tmp_path / "out", "--jobs", "2",
               check=False)  # fmt: skip
    assert proc.returncode == 2
    assert "cleaned 1 clip (120 frames)" in proc.stdout and "; 4 failed" in proc.stdout
    failed = _failed_lines(proc.stderr)
    assert len(failed) == 4, proc.stderr
    for name in ("ghost.amc", "broken/walk.amc", "feetless/walk.amc", "lost/lost.amc"):
        assert sum(name in ln for ln in failed) == 1, (name, failed)
    assert "has none of lfoot" in next(ln for ln in failed if "feetless" in ln)
    assert (tmp_path / "out" / "good" / "walk.amc").is_file()


def _pid(_task) -> int:
    return os.getpid()


def test_workers_are_bounded_by_the_takes():
    seen = []
    for pid in run_tasks(_pid, range(2), 64):
        seen.append(pid)
        assert len(multiprocessing.active_children()) <= 2
    assert len(seen) == 2 and os.getpid() not in seen


def _children(pid: int) -> list[int]:
    """The live (not zombie) processes whose parent is ``pid``."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rpartition(")")[2].split()
        if fields[0] != "Z" and int(fields[1]) == pid:
            out.append(int(entry))
    return out


def _alive(pid: int) -> bool:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    except OSError:
        return False
    return fields[0] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_the_batch_leaves_no_worker_behind(tmp_path, data_file):
    root = tmp_path / "in"
    for k in range(4):
        _take(root, data_file, f"take{k}.amc", frames=400)
    cmd = [sys.executable, "-m", "ikviewer", "batch", str(root), "--cleanup-feet",
           "--out", str(tmp_path / "out"), "--jobs", "2"]  # fmt: skip
    batch = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers: list[int] = []
    try:
        for _ in range(6000):  # bounded: until both workers run (or the batch ended)
            workers = _children(batch.pid)
            if len(workers) >= 2 or batch.poll() is not None:
                break
            time.sleep(0.02)
        assert len(workers) == 2, "the batch did not start its two workers"
        os.kill(batch.pid, signal.SIGKILL)
        batch.wait()
        for _ in range(3000):  # bounded: until the kernel has ended them
            if not any(_alive(w) for w in workers):
                break
            time.sleep(0.02)
        assert not any(_alive(w) for w in workers)
    finally:
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)
        if batch.poll() is None:
            batch.kill()
    out = tmp_path / "out"
    leftovers = [p.name for p in out.rglob("*") if p.suffix != ".amc"] if out.exists() else []
    assert leftovers == []  # no temporaries
    sk = ik.load_skeleton(root / "skeleton.asf")
    for done in out.glob("*.amc") if out.exists() else []:  # whole outputs only
        assert ik.load_motion(done, sk).n_frames == ik.load_motion(root / done.name, sk).n_frames


def test_seeded_damaged_takes_each_end_cleaned_or_listed(tmp_path, data_file):
    """A bounded fuzz of a batch folder: takes cut, garbled or emptied at seeded places;
    every take is either cleaned or listed once as failed, and the summary adds up."""
    rng = random.Random(19)
    root = tmp_path / "in"
    good = _take(root, data_file, "take0.amc", frames=60).read_bytes()
    names = ["take0.amc"]
    for k in range(1, 7):
        data = bytearray(good)
        kind = k % 3
        if kind == 0:
            data = data[: rng.randrange(len(data))]  # cut anywhere
        elif kind == 1:
            for _ in range(5):
                data[rng.randrange(len(data))] = rng.randrange(256)  # garbled bytes
        else:
            data = bytearray(b"\x00" * rng.randrange(64))  # empty or zeros
        (root / f"take{k}.amc").write_bytes(bytes(data))
        names.append(f"take{k}.amc")
    proc = run("batch", root, "--cleanup-feet", "--out", tmp_path / "out", "--jobs", "2",
               check=False)  # fmt: skip
    m = re.search(r"cleaned (\d+) clips? .*; (\d+) failed", proc.stdout)
    assert m, proc.stdout + proc.stderr
    cleaned, failed = int(m.group(1)), int(m.group(2))
    listed = _failed_lines(proc.stderr)
    assert cleaned + failed == len(names) and len(listed) == failed >= 2
    for name in names:
        done = (tmp_path / "out" / name).is_file()
        assert done != any(name in ln for ln in listed), name
    assert proc.returncode == (2 if failed else 0)
