"""``ikviewer render --video``: the offscreen render of a motion as H.264 MP4 or GIF,
checked by decoding the file and counting its frames."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_ikviewer_on_a_terminal

from ikviewer.cli import main
from ikviewer.render.video import count_frames, sample_frames


def _frames(path) -> list[np.ndarray]:
    import av

    with av.open(str(path)) as c:
        return [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]


def test_mp4_of_a_frame_range_has_every_frame(data_file, tmp_path, capsys):
    out = tmp_path / "walk.mp4"
    args = ["render", str(data_file("01.asf")), str(data_file("01_01.amc")),
            "--video", str(out), "--frames", "0-29", "--size", "160x90"]  # fmt: skip
    assert main(args) == 0
    frames = _frames(out)
    assert len(frames) == 30 and frames[0].shape == (90, 160, 3)
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).max() > 40  # it moves
    assert capsys.readouterr().out.startswith(f"wrote {out} (30 frames, 160x90, 120 frames/s)")


def test_gif_plays_in_real_time_at_its_frame_rate(data_file, tmp_path):
    out = tmp_path / "walk.gif"
    args = ["render", str(data_file("01.asf")), str(data_file("01_01.amc")), "--video",
            str(out), "--frames", "0-119", "--fps", "30", "--size", "96x64", "--ball"]  # fmt: skip
    assert main(args) == 0
    assert count_frames(out) == 30  # 1 s of a 120 Hz take at 30 frames/s


def test_effectors_are_solved_on_every_frame(data_file, tmp_path):
    effectors = tmp_path / "set.json"
    doc = {"format": "ikviewer-effectors", "version": 1,
           "effectors": [{"bone": "rhand", "position": [0.0, 30.0, 0.0]}]}  # fmt: skip
    effectors.write_text(json.dumps(doc))
    plain, solved = tmp_path / "plain.mp4", tmp_path / "solved.mp4"
    common = [str(data_file("01.asf")), str(data_file("01_01.amc")), "--frames", "0-3",
              "--size", "96x64"]  # fmt: skip
    assert main(["render", *common, "--video", str(plain)]) == 0
    assert main(["render", *common, "--video", str(solved), "--effectors", str(effectors)]) == 0
    a, b = _frames(plain), _frames(solved)
    assert len(a) == len(b) == 4 and np.abs(a[0].astype(int) - b[0].astype(int)).max() > 40


def test_a_terminal_shows_a_progress_bar(data_file, tmp_path):
    out = tmp_path / "walk.mp4"
    rc, text = run_ikviewer_on_a_terminal(
        "render", data_file("01.asf"), data_file("01_01.amc"), "--video", out,
        "--frames", "0-99", "--size", "96x64",
    )  # fmt: skip
    assert rc == 0 and "100/100" in text and "frame/s" in text and "\r" in text
    assert count_frames(out) == 100


def test_sampled_frames_follow_the_clock():
    assert sample_frames(0, 9, 120.0, 120.0) == list(range(10))
    assert sample_frames(0, 119, 120.0, 30.0) == list(range(0, 120, 4))
    assert sample_frames(10, 10, 120.0, 25.0) == [10]


@pytest.mark.parametrize(
    ("extra", "pattern"),
    [
        (["--video", "{tmp}/v.avi"], "ending in .mp4 or .gif"),
        (["--video", "{tmp}/v.mp4", "--size", "161x90"], "even width and height"),
        (["--video", "{tmp}/v.gif", "--fps", "60"], "at most 50 frames/s"),
        (["--video", "{tmp}/v.mp4", "--frames", "0,5"], "one range A-B"),
        (["--video", "{tmp}/v.mp4", "--out", "{tmp}/v.png"], "--out FILE.png .*or --video"),
        (["--video", "{tmp}/missing/v.mp4"], "does not exist"),
        (["--out", "{tmp}/v.png", "--fps", "30"], "go with --video"),
    ],
)
def test_bad_video_arguments_exit_2_and_write_nothing(data_file, tmp_path, capsys, extra, pattern):
    import re

    args = [a.replace("{tmp}", str(tmp_path)) for a in extra]
    rc = main(["render", str(data_file("01.asf")), str(data_file("01_01.amc")), *args])
    assert rc == 2
    assert re.search(pattern, capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []
