"""Every file the package writes goes through the one atomic writer: under a file-size
limit (``ulimit -f``; a full disk behaves the same) the write fails with the package's
error and the old file is kept whole; a writer killed at any moment leaves the old or the
new file and no temporary beside it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import ASSETS_DIR

# each writer: code defining write(path) (its output is larger than LIMIT bytes)
PREAMBLE = f"""
import os, sys, numpy as np
import ikviewer as ik
ASSETS = {str(ASSETS_DIR)!r}
sk, mo = ik.load_files(ASSETS + "/default.asf", ASSETS + "/wave.amc")
"""
WRITERS = {
    "asf": "def write(path): ik.save_skeleton(sk, path)",
    "amc": "def write(path): ik.save_motion(mo, path)",
    "bvh": "def write(path): ik.save_bvh(sk, mo, path)",
    "constraints": """
from ikviewer.core.clip import Constraint, save_constraints
cons = [Constraint("lhand", k, k + 1, position=np.ones(3)) for k in range(0, 40, 2)]
def write(path): save_constraints(cons, path, "wave.amc")
""",
    "effectors": """
from ikviewer.app import effector_file
from ikviewer.app.effectors import EffectorSet
es = EffectorSet()
doc = {"format": "ikviewer-effectors", "version": 1, "effectors": [
    {"bone": b, "position": [1, 2, 3]} for b in ("lhand", "rhand", "lfoot", "rfoot")]}
effector_file.from_json(doc, es, sk)
def write(path): effector_file.save(es, sk, path)
""",
    "settings": """
from ikviewer.app import settings
def write(path):
    os.environ[settings.ENV_VAR] = str(os.path.dirname(path))
    s = settings.Settings(recent_files=["/r/" + "x" * 60 + str(k) for k in range(20)])
    if not s.save():
        raise ik.IkViewerError(f"{path}: cannot write")
""",
    "report": """
from ikviewer.cli_clip import _write_json
def write(path): _write_json(path, {"contacts": list(range(2000))})
""",
    "bone-map": """
from ikviewer.core.retarget.bonemap import save_map
def write(path): save_map({f"bone{k}": f"other{k}" for k in range(80)}, path, "a", "b")
""",
    "png": """
from ikviewer.render.offscreen import save_png
img = np.random.default_rng(0).integers(0, 255, (64, 64, 3), dtype=np.uint8)
def write(path): save_png(img, path)
""",
}
NAMES = {"settings": "settings.json", "png": "shot.png", "report": "r.json"}
LIMIT = 1000
OLD = b"old file " * 300  # bigger than LIMIT: written before the limit is set


def _script(kind: str, body: str) -> str:
    return PREAMBLE + textwrap.dedent(WRITERS[kind]) + "\n" + textwrap.dedent(body)


def _target(tmp_path: Path, kind: str) -> Path:
    return tmp_path / NAMES.get(kind, f"take.{kind}")


@pytest.mark.parametrize("kind", list(WRITERS))
def test_a_write_past_the_file_size_limit_is_an_error_and_keeps_the_old_file(kind, tmp_path):
    path = _target(tmp_path, kind)
    path.write_bytes(OLD)
    body = f"""
import resource, signal
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, ({LIMIT}, {LIMIT}))
try:
    write({str(path)!r})
except ik.IkViewerError as exc:
    print("refused:", exc)
"""
    proc = subprocess.run(
        [sys.executable, "-c", _script(kind, body)], capture_output=True, text=True
    )
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert proc.stdout.startswith("refused:") and str(path) in proc.stdout
    assert path.read_bytes() == OLD
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


@pytest.mark.parametrize("kind", list(WRITERS))
def test_a_writer_killed_while_saving_leaves_the_old_or_the_new_file_and_nothing_else(
    kind, tmp_path
):
    path = _target(tmp_path, kind)
    ref = tmp_path / "ref" / path.name
    ref.parent.mkdir()
    path.write_bytes(OLD)
    body = f"""
write({str(ref)!r})
print("ready", flush=True)
while True:
    write({str(path)!r})
"""
    proc = subprocess.Popen(
        [sys.executable, "-c", _script(kind, body)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline() == "ready\n"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    proc.stdout.close()
    assert path.read_bytes() in (OLD, ref.read_bytes())
    # a kill between naming the finished file and renaming it (two system calls in a
    # row) may leave that hidden name; the next save of the same file removes it
    left = {p.name for p in tmp_path.iterdir()} - {path.name, "ref"}
    assert all(n.startswith(f".{path.name}.{proc.pid}.") and n.endswith(".tmp") for n in left)
    again = subprocess.run(
        [sys.executable, "-c", _script(kind, f"write({str(path)!r})")], capture_output=True
    )
    assert again.returncode == 0, again.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([path.name, "ref"])


@pytest.mark.parametrize("kind", list(WRITERS))
def test_the_next_save_removes_what_a_killed_save_left_and_keeps_a_live_ones(kind, tmp_path):
    """The hidden name a kill between naming and renaming leaves (made here by hand, its
    writer's process gone) is removed by the next save of that file; a temporary of a
    save still running in another process is left alone."""
    path = _target(tmp_path, kind)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()  # fmt: skip
    stale = tmp_path / f".{path.name}.{dead}.0a1b2c3d.tmp"
    live = tmp_path / f".{path.name}.{os.getpid()}.0a1b2c3d.tmp"  # this test: alive
    stale.write_bytes(b"half")
    live.write_bytes(b"busy")
    done = subprocess.run(
        [sys.executable, "-c", _script(kind, f"write({str(path)!r})")], capture_output=True
    )
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([path.name, live.name])
