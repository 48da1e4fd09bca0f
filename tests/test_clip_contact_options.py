"""`edit` and `batch` take the contact-detection thresholds on the command line."""

from __future__ import annotations

import json

import pytest
from helpers import run_ikviewer


def _edit(assets_dir, tmp_path, *contact):
    report = tmp_path / "report.json"
    res = run_ikviewer(
        "edit",
        assets_dir / "default.asf",
        assets_dir / "wave.amc",
        "--cleanup-feet",
        *contact,
        "--out",
        tmp_path / "out.amc",
        "--report",
        report,
        cwd=tmp_path,
        check=False,
    )
    return res, report


def test_a_minimum_duration_longer_than_the_clip_finds_no_contacts(assets_dir, tmp_path):
    res, report = _edit(assets_dir, tmp_path, "--contact", "min_duration=1000")
    assert res.returncode == 0, res.stderr
    assert json.loads(report.read_text())["contacts"] == []


def test_the_default_thresholds_find_the_standing_feet(assets_dir, tmp_path):
    res, report = _edit(assets_dir, tmp_path)
    assert res.returncode == 0, res.stderr
    assert len(json.loads(report.read_text())["contacts"]) >= 2


@pytest.mark.parametrize(
    "spec, words",
    [
        ("speed=0.1", "expected NAME=VALUE with NAME one of height_on"),
        ("speed_on=x", "--contact speed_on: expected a number, found 'x'"),
        ("speed_on=0.9", "the 'off' thresholds must not be below the 'on' thresholds"),
    ],
)
def test_a_bad_threshold_is_one_line_and_exit_2(assets_dir, tmp_path, spec, words):
    res, _ = _edit(assets_dir, tmp_path, "--contact", spec)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0]
