"""``ikviewer edit`` and ``ikviewer batch`` on real files."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
from helpers import run_ikviewer as run

import ikviewer as ik


def _clip(tmp_path, data_file, frames=600):
    """11_01 cut to ``frames`` frames (a bounded real clip), with its skeleton."""
    asf = data_file("11.asf")
    sk = ik.load_skeleton(asf)
    mo = ik.load_motion(data_file("11_01.amc"), sk)
    amc = tmp_path / "take.amc"
    ik.save_motion(ik.Motion(sk, mo.values[:frames]), amc)
    return asf, amc, sk


def test_edit_cleanup_writes_the_motion_and_the_documented_report(tmp_path, data_file):
    asf, amc, sk = _clip(tmp_path, data_file)
    out, report = tmp_path / "clean.amc", tmp_path / "report.json"
    proc = run("edit", asf, amc, "--cleanup-feet", "--out", out, "--report", report)
    assert proc.stdout.startswith(f"wrote {out}: 597 frames, ")
    doc = json.loads(report.read_text())
    assert set(doc) == {
        "frames", "contacts", "slide_before", "slide_after", "max_dof_step_deg", "limits",
        "seconds",
    }  # fmt: skip
    assert doc["frames"] == 597
    assert doc["contacts"] and set(doc["contacts"][0]) == {"bone", "start", "end"}
    assert len(doc["slide_before"]) == len(doc["slide_after"]) == len(doc["contacts"])
    assert max(doc["slide_after"]) <= 1e-3 * sk.height() < max(doc["slide_before"])
    steps = doc["max_dof_step_deg"]
    assert set(steps) == {"source", "edited"} and steps["edited"] <= 1.2 * steps["source"] + 0.5
    edited = ik.load_motion(out, sk)
    assert edited.n_frames == 597
    assert (tmp_path / "clean.constraints.json").is_file()  # the constraints, beside it


def test_the_edit_report_says_how_far_the_take_leaves_its_limits(tmp_path, data_file):
    asf, amc, _sk = _clip(tmp_path, data_file)
    out, report = tmp_path / "clean.amc", tmp_path / "report.json"
    run("edit", asf, amc, "--cleanup-feet", "--out", out, "--report", report)
    lim = json.loads(report.read_text())["limits"]
    assert lim["policy"] == "take range"
    # a real take leaves its own limits; the edit takes no dof further beyond them
    assert lim["source"]["frames_outside"] > 0 and lim["source"]["largest_excess_deg"] > 1
    assert lim["further_beyond_deg"] == 0.0


def test_strict_limits_on_the_command_line_keep_the_edit_within_the_asf_limits(tmp_path, data_file):
    asf, amc, _sk = _clip(tmp_path, data_file, 300)
    out, report = tmp_path / "clean.amc", tmp_path / "report.json"
    run("edit", asf, amc, "--cleanup-feet", "--strict-limits", "--out", out, "--report", report)
    assert json.loads(report.read_text())["limits"]["policy"] == "asf"


def test_edit_applies_a_constraints_file(tmp_path, data_file):
    asf, amc, sk = _clip(tmp_path, data_file, 200)
    cons = tmp_path / "c.json"
    cons.write_text(
        json.dumps(
            {
                "format": "ikviewer-constraints",
                "version": 1,
                "constraints": [
                    {
                        "bone": "lhand",
                        "kind": "pin",
                        "frames": [50, 120],
                        "blend_in": 10,
                        "blend_out": 10,
                        "hold": "fixed",
                    }  # fmt: skip
                ],
            }
        )
    )
    out = tmp_path / "o.amc"
    run("edit", asf, amc, "--constraints", cons, "--out", out)
    src = ik.load_motion(amc, sk)
    ends = ik.forward_kinematics(sk, ik.load_motion(out, sk).values).ends
    hand = sk.bone_index("lhand")
    start = ik.forward_kinematics(sk, src.values[50]).ends[hand]
    assert np.abs(ends[50:121, hand] - start).max() < 1e-3


def test_edit_names_the_field_of_a_bad_constraints_file(tmp_path, data_file):
    asf, amc, _sk = _clip(tmp_path, data_file, 50)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "ikviewer-constraints", "version": 1, "constraints": '
                   '[{"bone": "lhand", "frames": [400, 410]}]}')  # fmt: skip
    proc = run("edit", asf, amc, "--constraints", bad, "--out", tmp_path / "o.amc", check=False)
    assert proc.returncode == 2
    assert proc.stderr == (
        f"ikviewer: {bad}: constraints[0].frames: first frame 400 is past the motion's "
        "last frame 49\n"
    )


def test_edit_without_default_feet_asks_for_feet(tmp_path, default_asf, assets_dir):
    asf = tmp_path / "nofeet.asf"
    text = default_asf.read_text()
    for a, b in (("lfoot", "lpaw"), ("rfoot", "rpaw"), ("ltoes", "lclaw"), ("rtoes", "rclaw")):
        text = text.replace(a, b)
    asf.write_text(text)
    amc = tmp_path / "m.amc"
    amc.write_text(
        (assets_dir / "wave.amc").read_text().replace("foot", "paw").replace("toes", "claw")
    )
    proc = run("edit", asf, amc, "--cleanup-feet", "--out", tmp_path / "o.amc", check=False)
    assert proc.returncode == 2 and "give --feet" in proc.stderr
    run("edit", asf, amc, "--cleanup-feet", "--feet", "lpaw,rpaw", "--out", tmp_path / "o.amc")


def _tree(tmp_path, data_file):
    """CMU layout: subject folders with one ASF and its AMCs; a bad AMC; an orphan AMC."""
    root = tmp_path / "in"
    (root / "11").mkdir(parents=True)
    (root / "course").mkdir()
    (root / "loose").mkdir()
    shutil.copy(data_file("11.asf"), root / "11")
    shutil.copy(data_file("11_01.amc"), root / "11")
    shutil.copy(data_file("skeleton.asf"), root / "course")
    shutil.copy(data_file("walk.amc"), root / "course")
    (root / "course" / "broken.amc").write_text(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0\n")
    shutil.copy(data_file("walk.amc"), root / "loose" / "orphan.amc")
    return root


def test_batch_mirrors_the_layout_lists_failures_and_exits_non_zero(tmp_path, data_file):
    root, out = _tree(tmp_path, data_file), tmp_path / "out"
    proc = run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "2", check=False)
    assert proc.returncode == 2
    assert (out / "11" / "11_01.amc").is_file() and (out / "course" / "walk.amc").is_file()
    assert not (out / "course" / "broken.amc").exists()
    assert "cleaned 2 clips (770 frames)" in proc.stdout and "2 failed" in proc.stdout
    failed = [ln for ln in proc.stderr.splitlines() if ln.startswith("ikviewer: ")]
    assert len(failed) == 2
    assert any("broken.amc" in ln for ln in failed)
    assert any("orphan.amc: no ASF file beside it" in ln for ln in failed)


def test_batch_skips_outputs_newer_than_their_input(tmp_path, data_file):
    root, out = _tree(tmp_path, data_file), tmp_path / "out"
    run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "1", check=False)
    walk = out / "course" / "walk.amc"
    first = walk.stat().st_mtime_ns
    proc = run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "1", check=False)
    assert "cleaned 0 clips" in proc.stdout and "2 up to date" in proc.stdout
    assert walk.stat().st_mtime_ns == first
    src = root / "course" / "walk.amc"
    later = walk.stat().st_mtime + 10
    os.utime(src, (later, later))  # the input changed after its output: redo it
    proc = run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "1", check=False)
    assert "cleaned 1 clip (" in proc.stdout and "1 up to date" in proc.stdout


def test_batch_output_equals_edit_output(tmp_path, data_file):
    root, out = _tree(tmp_path, data_file), tmp_path / "out"
    run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "1", check=False)
    one = tmp_path / "one.amc"
    run("edit", root / "course" / "skeleton.asf", root / "course" / "walk.amc",
        "--cleanup-feet", "--out", one)  # fmt: skip
    assert one.read_text() == (out / "course" / "walk.amc").read_text()


def test_batch_into_a_folder_inside_its_input_leaves_the_outputs_alone(tmp_path, data_file):
    root = _tree(tmp_path, data_file)
    out = root / "clean"
    run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "1", check=False)
    proc = run("batch", root, "--cleanup-feet", "--out", out, "--jobs", "1", check=False)
    assert "2 up to date; 2 failed" in proc.stdout  # the broken and the orphan AMC only
    assert not (out / "clean").exists()


def test_the_viewer_and_ikviewer_edit_write_the_same_cleaned_motion(tmp_path, data_file):
    from ikviewer.app.clip_edit import ClipEditor
    from ikviewer.app.document import state_from_files

    asf, amc = data_file("skeleton.asf"), data_file("walk.amc")
    (tmp_path / "cli").mkdir()
    (tmp_path / "window").mkdir()
    cli_out, window_out = tmp_path / "cli" / "clean.amc", tmp_path / "window" / "clean.amc"
    run("edit", asf, amc, "--cleanup-feet", "--out", cli_out)

    def fail(exc, path):
        raise exc

    state = state_from_files(asf, amc)
    clip = ClipEditor()
    clip.follow(state)
    for start in (lambda: clip.cleanup(state), lambda: clip.save(state, window_out)):
        job = start()
        assert job.wait(120)
        state.jobs.poll(fail)
    assert window_out.read_bytes() == cli_out.read_bytes()
    cons = "clean.constraints.json"
    assert (tmp_path / "window" / cons).read_bytes() == (tmp_path / "cli" / cons).read_bytes()
