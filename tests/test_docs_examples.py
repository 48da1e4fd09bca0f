"""Every command and code example in README.md and docs/*.md runs and prints what it shows.

The forms that count as examples are described in ``tests/docs_examples.py``. Each runs
in a fresh folder holding links to the real data files (``01.asf``, ...) and to the
repository's ``assets``, so the paths the documents use resolve; examples that name a data
file skip when the shared data is absent.
"""

from __future__ import annotations

import contextlib
import io
import os
import runpy
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO_ROOT, _find_data_dir
from docs_examples import Example, examples_in, matches

DOCS = [REPO_ROOT / "README.md", *sorted((REPO_ROOT / "docs").glob("*.md"))]
EXAMPLES = [ex for doc in DOCS for ex in examples_in(doc)]
#: a viewer example closes by itself after this many frames
VIEW_FRAMES = 5


def _workdir(tmp_path: Path, text: str) -> Path:
    data = _find_data_dir()
    if data is not None:
        for f in data.iterdir():
            (tmp_path / f.name).symlink_to(f)
        if (data.parent / "robots").is_dir():  # the robot descriptions (docs/robots.md)
            (tmp_path / "robots").symlink_to(data.parent / "robots")
    else:
        names = {w for w in text.replace('"', " ").replace("'", " ").split() if "." in w}
        needed = [w for w in names if w.lower().endswith((".asf", ".amc"))]
        if any(not w.startswith("assets/") for w in needed):
            pytest.skip("the example reads shared data files, which are not here")
    (tmp_path / "assets").symlink_to(REPO_ROOT / "assets")
    (tmp_path / "docs" / "images").mkdir(parents=True)
    return tmp_path


def _argv(cmd: str) -> list[str]:
    words = shlex.split(cmd)
    if words[0] != "ikviewer":
        pytest.fail(f"an example command must start with 'ikviewer': {cmd!r}")
    argv = [sys.executable, "-m", "ikviewer", *words[1:]]
    if len(words) == 1 or words[1] == "view":
        argv += ["--quit-after-frames", str(VIEW_FRAMES)]
    return argv


def _run_command(cmd: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, IKVIEWER_CONFIG_DIR=str(cwd / ".config"))
    return subprocess.run(_argv(cmd), cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def _check_commands(ex: Example, cwd: Path) -> None:
    for cmd, shown in ex.commands:
        res = _run_command(cmd, cwd)
        assert res.returncode == 0, f"{ex.id}: {cmd!r} exited {res.returncode}:\n{res.stderr}"
        if shown.strip():
            assert matches(shown, res.stdout), (
                f"{ex.id}: {cmd!r} printed\n{res.stdout}\nbut the document shows\n{shown}"
            )


def _check_python(ex: Example, cwd: Path) -> None:
    script = cwd / "example.py"
    script.write_text(ex.code, encoding="utf-8")
    printed = io.StringIO()
    old = Path.cwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(printed):
            runpy.run_path(str(script), run_name="__main__")
    finally:
        os.chdir(old)
    if ex.output is not None:
        assert matches(ex.output, printed.getvalue()), (
            f"{ex.id}: the example printed\n{printed.getvalue()}\n"
            f"but the document shows\n{ex.output}"
        )


@pytest.mark.parametrize("ex", EXAMPLES, ids=[ex.id for ex in EXAMPLES])
def test_documented_example_runs_as_shown(ex: Example, tmp_path: Path) -> None:
    text = ex.code + " ".join(c for c, _ in ex.commands)
    cwd = _workdir(tmp_path, text)
    if ex.kind == "python":
        _check_python(ex, cwd)
    else:
        _check_commands(ex, cwd)


def test_the_documents_hold_examples() -> None:
    kinds = {ex.kind for ex in EXAMPLES}
    assert {"console", "python", "inline"} <= kinds
