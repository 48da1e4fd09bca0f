"""Hardening the command line and the files it reads: the one reader refuses what is not
a small regular file, every output is checked before any work, numbers are whatever
Python's ``float`` reads, and ``edit`` refuses what it cannot do right."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from conftest import ASSETS_DIR

from ikviewer.cli import build_parser, main
from ikviewer.core.lexer import MAX_FILE_BYTES

ASF, AMC = ASSETS_DIR / "default.asf", ASSETS_DIR / "wave.amc"


def _run(capsys, *args) -> tuple[int, str]:
    status = main([str(a) for a in args])
    err = capsys.readouterr().err
    # the one-off notice of a first run that compiles the kernels is not an error line
    lines = [x for x in err.splitlines(keepends=True) if not x.startswith("ikviewer: first use")]
    return status, "".join(lines)


def _bad_file(tmp_path: Path, kind: str, suffix: str) -> Path:
    """A file that the reader must refuse at once: a FIFO, a link to /dev/zero, a sparse
    file past the size limit, a folder."""
    path = tmp_path / f"bad-{kind}{suffix}"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        path.symlink_to("/dev/zero")
    elif kind == "huge":
        with open(path, "wb") as f:
            f.truncate(MAX_FILE_BYTES + 1)
    else:
        path.mkdir()
    return path


def _bvh(tmp_path: Path) -> Path:
    import ikviewer as ik

    path = tmp_path / "take.bvh"
    if not path.exists():
        sk, mo = ik.load_files(ASF, AMC)
        ik.save_bvh(sk, ik.Motion(sk, mo.values[:30]), path)
    return path


# (command line with BAD where the bad file goes, the suffix the bad file has)
READS = {
    "info-asf": (["info", "BAD"], ".asf"),
    "info-amc": (["info", ASF, "BAD"], ".amc"),
    "info-bvh": (["info", "BAD"], ".bvh"),
    "fk-amc": (["fk", ASF, "BAD"], ".amc"),
    "solve-asf": (["solve", "BAD", "--effector", "rhand", "1", "2", "3"], ".asf"),
    "solve-motion": (["solve", ASF, "--motion", "BAD", "--pin", "rhand"], ".amc"),
    "convert-asf": (["convert", "BAD", "OUT/x.asf"], ".asf"),
    "convert-amc": (["convert", "BAD", "OUT/x.bvh", "--skeleton", ASF], ".amc"),
    "convert-skeleton": (["convert", AMC, "OUT/x.bvh", "--skeleton", "BAD"], ".asf"),
    "convert-bvh": (["convert", "BAD", "OUT/x.amc"], ".bvh"),
    "edit-asf": (["edit", "BAD", AMC, "--cleanup-feet", "--out", "OUT/x.amc"], ".asf"),
    "edit-amc": (["edit", ASF, "BAD", "--cleanup-feet", "--out", "OUT/x.amc"], ".amc"),
    "edit-bvh": (["edit", "BAD", "--cleanup-feet", "--out", "OUT/x.bvh"], ".bvh"),
    "render-asf": (["render", "BAD", "--out", "OUT/x.png"], ".asf"),
    "render-amc": (["render", ASF, "BAD", "--out", "OUT/x.png"], ".amc"),
    "render-bvh": (["render", "BAD", "--out", "OUT/x.png"], ".bvh"),
    "retarget-source": (["retarget", "BAD", AMC, "--to", ASF, "--out", "OUT/x.amc"], ".asf"),
    "retarget-target": (["retarget", ASF, AMC, "--to", "BAD", "--out", "OUT/x.amc"], ".asf"),
    "retarget-map": (["retarget", ASF, AMC, "--to", ASF, "--map", "BAD", "--out", "OUT/x.amc"],
                     ".json"),
    "edit-constraints": (["edit", ASF, AMC, "--constraints", "BAD", "--out", "OUT/x.amc"], ".json"),
}  # fmt: skip
KINDS = ["fifo", "device", "huge", "folder"]
WHY = {
    "fifo": "not a regular file",
    "device": "not a regular file",
    "huge": "larger than",
    "folder": "folder",
}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("case", list(READS))
def test_every_command_refuses_a_file_that_is_not_a_small_regular_file(
    case, kind, tmp_path, capsys
):
    line, suffix = READS[case]
    bad = _bad_file(tmp_path, kind, suffix)
    (tmp_path / "OUT").mkdir()
    args = [bad if a == "BAD" else str(a).replace("OUT", str(tmp_path / "OUT")) for a in line]
    status, err = _run(capsys, *args)
    assert status == 2
    assert err.count("\n") == 1 and str(bad) in err and WHY[kind] in err, err
    assert not any((tmp_path / "OUT").iterdir())


@pytest.mark.parametrize("kind", KINDS)
def test_the_viewer_sidecars_and_settings_are_read_by_the_one_reader(kind, tmp_path, monkeypatch):
    import ikviewer as ik
    from ikviewer.app import effector_file, settings
    from ikviewer.app.effectors import EffectorSet
    from ikviewer.core.clip import load_constraints
    from ikviewer.errors import IkViewerError

    sk = ik.load_skeleton(ASF)
    if kind == "huge":  # the sidecars' own limits, far below the motion files'
        for path in (tmp_path / "a.effectors.json", tmp_path / "a.constraints.json"):
            with open(path, "wb") as f:
                f.truncate(20 * 1024 * 1024)
        eff, cons = tmp_path / "a.effectors.json", tmp_path / "a.constraints.json"
    else:
        eff = _bad_file(tmp_path, kind, ".effectors.json")
        cons = _bad_file(tmp_path, kind, ".constraints.json")
    with pytest.raises(IkViewerError, match=WHY[kind]):
        effector_file.load(EffectorSet(), sk, eff)
    with pytest.raises(IkViewerError, match=WHY[kind]):
        load_constraints(cons, sk)
    conf = tmp_path / "conf"
    conf.mkdir()
    monkeypatch.setenv(settings.ENV_VAR, str(conf))
    target = conf / settings.SETTINGS_NAME
    if kind == "huge":
        with open(target, "wb") as f:
            f.truncate(settings.MAX_SETTINGS_BYTES + 1)
    elif kind == "fifo":
        os.mkfifo(target)
    elif kind == "device":
        target.symlink_to("/dev/zero")
    else:
        target.mkdir()
    loaded = settings.Settings.load()
    assert loaded.notices and "set aside" in loaded.notices[0]


# ----- outputs checked before the work ------------------------------------------------
OUTPUTS = {
    "solve": ["solve", ASF, "--effector", "rhand", "1", "2", "3", "--out", "OUT"],
    "convert": ["convert", ASF, "OUT"],
    "edit-out": ["edit", ASF, AMC, "--cleanup-feet", "--out", "OUT"],
    "edit-report": ["edit", ASF, AMC, "--cleanup-feet", "--out", "GOOD.amc", "--report", "OUT"],
    "render": ["render", ASF, "--out", "OUT"],
    "render-video": ["render", ASF, AMC, "--video", "OUT"],
    "retarget-out": ["retarget", ASF, AMC, "--to", ASF, "--out", "OUT"],
    "retarget-report": ["retarget", ASF, AMC, "--to", ASF, "--out", "GOOD.amc", "--report", "OUT"],
    "view-screenshot": ["view", ASF, "--screenshot", "OUT"],
    "view-save-pose": ["view", ASF, "--save-pose", "OUT"],
}
SUFFIX = {"render": ".png", "view-screenshot": ".png", "render-video": ".mp4",
          "retarget-out": ".amc", "retarget-report": ".json"}  # fmt: skip
WHERE = {"missing-folder": "MISSING/out", "a-folder": ".", "trailing-slash": "new/"}


@pytest.mark.parametrize("where", list(WHERE))
@pytest.mark.parametrize("case", list(OUTPUTS))
def test_every_output_path_is_checked_before_any_work(case, where, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = WHERE[where]
    if where == "missing-folder":
        out += SUFFIX.get(case, "")
    args = [out if a == "OUT" else a for a in OUTPUTS[case]]
    status, err = _run(capsys, *args)
    assert status == 2 and err.count("\n") == 1, err
    assert "folder" in err
    assert list(tmp_path.iterdir()) == []  # nothing written


# ----- numbers ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "line, field, value",
    [
        (["solve", ASF, "--start", "rhumerus", "--end", "rhand", "--target", "-1e-3", "5", "3"],
         "target", [-1e-3, 5.0, 3.0]),
        (["solve", ASF, "--effector", "rhand", "-1e-3", "5", "3"], "effector",
         [["rhand", "-1e-3", "5", "3"]]),
        (["solve", ASF, "--orient", "rhand", "-2E1", "0", "0"], "orient",
         [["rhand", "-2E1", "0", "0"]]),
        (["solve", ASF, "--pin", "lfoot", "--damping", "-1e-3"], "damping", -1e-3),
        (["view", ASF, "--effector", "rhand", "-1E+1", "-.5", "-inf"], "effector",
         [["rhand", "-1E+1", "-.5", "-inf"]]),
        (["render", ASF, "--out", "x.png", "--target", "-1e-3", "-5e0", "3"], "target",
         [-1e-3, -5.0, 3.0]),
        (["fk", ASF, "--frame-rate", "-1e2"], "frame_rate", -100.0),
        (["edit", ASF, AMC, "--out", "x.amc", "--contact", "speed_on=-1e-3"], "contact",
         ["speed_on=-1e-3"]),
    ],
    ids=["solve-target", "solve-effector", "solve-orient", "solve-damping", "view-effector",
         "render-target", "fk-frame-rate", "edit-contact"],
)  # fmt: skip
def test_every_number_option_takes_negative_and_scientific_numbers(line, field, value):
    args = build_parser().parse_args([str(a) for a in line])
    assert getattr(args, field) == value


def test_solve_reaches_a_target_given_with_a_negative_exponent(capsys):
    status, _ = _run(
        capsys, "solve", ASF, "--start", "rhumerus", "--end", "rhand", "--target", "-1e-3", "5", "3"
    )
    assert status == 0


def test_a_negative_frame_rate_is_one_error_line_naming_the_range(capsys):
    status, err = _run(capsys, "info", ASF, AMC, "--frame-rate", "-1e2")
    assert status == 2 and "from 0.001 to 1e+06 frames per second" in err


# ----- edit -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "value",
    ["speed_on=1_0", "speed_on=nan", "speed_on=1e400", "speed_on=-1", "speed_on=", "=1",
     "speed_on=0.1 speed_on=0.2", "speed_on=\u0661"],
    ids=["underscore", "nan", "overflow", "negative", "empty", "no-name", "twice",
         "arabic-digit"],
)  # fmt: skip
def test_edit_refuses_a_bad_contact_value_before_reading_the_files(value, tmp_path, capsys):
    contacts = [a for v in value.split(" ") for a in ("--contact", v)]
    status, err = _run(
        capsys, "edit", tmp_path / "missing.asf", "--cleanup-feet", "--out", tmp_path / "x.amc",
        *contacts,
    )  # fmt: skip
    assert status == 2 and err.startswith("ikviewer: --contact"), err
    assert list(tmp_path.iterdir()) == []


def _document(tmp_path, *constraints) -> Path:
    path = tmp_path / "c.json"
    doc = {"format": "ikviewer-constraints", "version": 1, "constraints": list(constraints)}
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize(
    "constraints, field",
    [
        ([{"bone": "lhand", "frames": [10, 10_000]}], "constraints[0].frames"),
        ([{"bone": "lhand", "frames": [0, 5], "hold": "keyframes",
           "keys": [{"frame": 9999, "position": [0, 0, 0]}]}], "constraints[0].keys[0].frame"),
        ([{"bone": "lhand", "frames": [0, 20]}, {"bone": "LHAND", "frames": [20, 30]}],
         "constraints[1].frames"),
    ],
    ids=["range-past-the-end", "key-past-the-end", "overlapping-ranges"],
)  # fmt: skip
def test_edit_refuses_a_document_it_cannot_apply_naming_the_field(
    constraints, field, tmp_path, capsys
):
    path = _document(tmp_path, *constraints)
    out = tmp_path / "x.amc"
    status, err = _run(capsys, "edit", ASF, AMC, "--constraints", path, "--out", out)
    assert status == 2 and f"{path}: {field}" in err, err
    assert not out.exists()


def test_a_skeleton_without_feet_is_named_and_the_message_says_how_to_name_them(tmp_path, capsys):
    bvh = tmp_path / "nofeet.bvh"
    bvh.write_text(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
        " JOINT Leg\n {\n  OFFSET 0 -1 0\n  CHANNELS 1 Xrotation\n  End Site\n  {\n"
        "   OFFSET 0 -1 0\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.01\n" + "0 0 0 0\n" * 3
    )
    status, err = _run(capsys, "edit", bvh, "--cleanup-feet", "--out", tmp_path / "x.bvh")
    assert status == 2 and str(bvh) in err and "--feet" in err, err


def _api_loaders():
    import ikviewer as ik
    from ikviewer.core.retarget.bonemap import load_map
    from ikviewer.core.robot_xml import parse_xml
    from ikviewer.core.stl import load_stl

    sk = ik.load_skeleton(ASF)
    return {
        "bone-map": lambda p: load_map(p, sk, sk),
        "stl": load_stl,
        "robot-xml": lambda p: parse_xml(Path(p)),
    }


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("loader", ["bone-map", "stl", "robot-xml"])
def test_the_other_loaders_use_the_one_reader_too(loader, kind, tmp_path):
    from ikviewer.errors import IkViewerError

    bad = _bad_file(tmp_path, kind, {"stl": ".stl", "robot-xml": ".xml"}.get(loader, ".json"))
    with pytest.raises(IkViewerError, match=WHY[kind]):
        _api_loaders()[loader](bad)


@pytest.mark.parametrize("name", ["a#b", "a,b", "l(hand)", "Root"])
def test_bvh_joint_names_the_asf_lexer_splits_are_written_so_they_read_back(name, tmp_path, capsys):
    import numpy as np

    import ikviewer as ik

    bvh = tmp_path / "odd.bvh"
    bvh.write_text(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
        f" JOINT {name}\n {{\n  OFFSET 0 -1 0\n  CHANNELS 1 Xrotation\n  End Site\n  {{\n"
        "   OFFSET 0 -1 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 5\n0 0 0 7\n"
    )
    status, err = _run(capsys, "convert", bvh, tmp_path / "odd.amc")
    assert status == 0, err
    sk, mo = ik.load_files(tmp_path / "odd.asf", tmp_path / "odd.amc")
    assert sk.n_bones == 3 and np.allclose(np.degrees(mo.values[:, -1]), [5, 7])
