"""The viewer's sidecar files (effector set, constraints) refused past their documented
limits, and their bad values named by file, field and bone."""

from __future__ import annotations

import json

import pytest
from conftest import ASSETS_DIR

import ikviewer as ik
from ikviewer.app import effector_file
from ikviewer.app.effectors import EffectorSet
from ikviewer.core.clip import jsonio, load_constraints
from ikviewer.errors import ConstraintsError, InputError

SK = ik.load_skeleton(ASSETS_DIR / "default.asf")


def _effectors(tmp_path, effectors, **top):
    doc = {"format": "ikviewer-effectors", "version": 1, "effectors": effectors, **top}
    path = tmp_path / "take.effectors.json"
    path.write_text(json.dumps(doc))
    return path


def test_an_effectors_file_past_its_size_limit_is_refused_unread(tmp_path):
    path = _effectors(tmp_path, [{"bone": "rhand", "position": [1, 2, 3]}])
    with open(path, "ab") as f:
        f.write(b" " * (20 * 1024 * 1024))  # 20 MB: valid JSON, past the limit
    es = EffectorSet()
    with pytest.raises(InputError, match=f"{path}: .*larger than 1 MiB"):
        effector_file.load(es, SK, path)
    assert len(es.items) == 0


@pytest.mark.parametrize(
    "effector, field",
    [
        ({"bone": "rhand", "position": [2e12, 0, 0]}, "effectors[0].position (bone 'rhand')"),
        ({"bone": "rhand", "position": [1, 2, 3], "offset": [0, -1e13, 0]},
         "effectors[0].offset (bone 'rhand')"),
        ({"bone": "rhand", "position": [1, 2, 3], "position_weight": float("nan")},
         "effectors[0].position_weight (bone 'rhand')"),
        ({"bone": "rhand", "position": [1, 2, 3], "follow": "yes"},
         "effectors[0].follow (bone 'rhand')"),
        ({"bone": 27, "position": [1, 2, 3]}, "effectors[0].bone"),
    ],
    ids=["position-past-bound", "offset-past-bound", "nan-weight", "flag-not-bool", "bone-index"],
)  # fmt: skip
def test_a_bad_effector_value_names_the_file_the_field_and_the_bone(tmp_path, effector, field):
    path = _effectors(tmp_path, [effector])
    with pytest.raises(InputError) as err:
        effector_file.load(EffectorSet(), SK, path)
    assert str(err.value).startswith(f"{path}: {field}"), str(err.value)


def test_a_nan_posture_weight_is_refused_naming_the_file_and_the_field(tmp_path):
    path = _effectors(tmp_path, [], posture="rest", posture_weight=float("nan"))
    es = EffectorSet()
    with pytest.raises(InputError, match=f"{path}: posture_weight: "):
        effector_file.load(es, SK, path)
    assert es.posture_weight == 0.5


def test_a_constraints_file_with_100000_constraints_is_refused_naming_the_limit(tmp_path):
    item = {"bone": "lhand", "frames": [0, 1]}
    path = tmp_path / "take.constraints.json"
    doc = {"format": "ikviewer-constraints", "version": 1, "constraints": [item] * 100_000}
    path.write_text(json.dumps(doc))
    with pytest.raises(ConstraintsError, match=f"{path}: constraints: 100,000 of them"):
        load_constraints(path, SK)


def test_a_constraints_file_past_its_size_limit_is_refused_unread(tmp_path):
    path = tmp_path / "take.constraints.json"
    with open(path, "wb") as f:
        f.truncate(jsonio.MAX_BYTES + 1)
    with pytest.raises(ConstraintsError, match="larger than 16 MiB"):
        load_constraints(path, SK)


# ----- in the viewer: a corrupt sidecar is a banner line, the motion opens -------------
def _take(tmp_path):
    import shutil

    asf, amc = tmp_path / "default.asf", tmp_path / "wave.amc"
    shutil.copy(ASSETS_DIR / "default.asf", asf)
    shutil.copy(ASSETS_DIR / "wave.amc", amc)
    return asf, amc


@pytest.mark.parametrize("sidecar", ["effectors", "constraints"])
def test_the_viewer_opens_a_motion_with_a_huge_sidecar_and_says_so_in_the_banner(tmp_path, sidecar):
    from ikviewer.app.clip_edit import ClipEditor
    from ikviewer.app.document import state_from_files

    asf, amc = _take(tmp_path)
    path = tmp_path / f"wave.{sidecar}.json"
    if sidecar == "effectors":
        path.write_text(
            json.dumps({"format": "ikviewer-effectors", "version": 1}) + " " * 20_000_000
        )
    else:
        item = {"bone": "lhand", "frames": [0, 1]}
        doc = {"format": "ikviewer-constraints", "version": 1, "constraints": [item] * 100_000}
        path.write_text(json.dumps(doc))
    state = state_from_files(asf, amc)
    ClipEditor().follow(state)  # what the window does once the motion is open
    assert state.motion is not None and state.motion.n_frames > 1
    assert state.error is not None and str(path) in state.error
    assert "\n" not in state.error


def test_the_viewer_names_the_file_field_and_bone_of_an_effector_past_the_bound(tmp_path):
    from ikviewer.app.document import state_from_files

    asf, amc = _take(tmp_path)
    path = _effectors(tmp_path, [{"bone": "rhand", "position": [1e13, 0, 0]}])
    path.rename(tmp_path / "wave.effectors.json")
    state = state_from_files(asf, amc)
    assert "wave.effectors.json: effectors[0].position (bone 'rhand')" in state.error
    assert len(state.effectors.items) == 0
