"""The clip-editing examples in README.md and docs/ are true: they run and print what they show."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys

import pytest

import ikviewer as ik
from ikviewer.core.clip import parse_constraints

COMMAND = "ikviewer edit 01.asf 01_01.amc --cleanup-feet --out 01_01_clean.amc --report report.json"


def _blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


@pytest.fixture(scope="module")
def take(tmp_path_factory, data_file):
    """A folder holding 01.asf and 01_01.amc, as the examples assume."""
    d = tmp_path_factory.mktemp("take")
    for name in ("01.asf", "01_01.amc"):
        shutil.copy(data_file(name), d / name)
    return d


def test_the_edit_example_prints_what_the_docs_show(take, repo_root):
    args = COMMAND.split()[1:]
    out = subprocess.run(
        [sys.executable, "-m", "ikviewer", *args], cwd=take, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    line = out.stdout.strip()
    for doc in ("docs/clip-editing.md", "docs/cli.md", "README.md"):
        text = (repo_root / doc).read_text()
        assert COMMAND.split(" --report")[0] in text.replace("\n", " ")
        assert line in text.replace("--report\nreport.json", "--report report.json"), doc


def test_the_python_example_runs(take, repo_root):
    code = _blocks((repo_root / "docs" / "clip-editing.md").read_text(), "python")[0]
    cwd = os.getcwd()
    os.chdir(take)
    try:
        ns: dict = {}
        exec(compile(code, "clip-editing.md", "exec"), ns)
    finally:
        os.chdir(cwd)
    assert repr(ns["res"].contacts[0]) == "Contact(bone='lfoot', start=0, end=218)"
    assert (take / "out.amc").is_file()


def test_the_json_example_is_a_valid_constraints_file(repo_root, data_file):
    text = _blocks((repo_root / "docs" / "clip-editing.md").read_text(), "json")[0]
    cons = parse_constraints(text, ik.load_skeleton(data_file("01.asf")))
    assert [c.hold for c in cons] == ["fixed", "keyframes", "follow"]
