"""Benchmark: a CMU take retargeted onto the Unitree G1, ikviewer beside GMR, both checked
with MuJoCo's FK of their output.

    python benchmarks/bench_robot.py [--take 01_01] [--gmr-src DIR --gmr-venv DIR] [--json F]

GMR (General Motion Retargeting, MIT; mink + MuJoCo, one QP-based IK a frame) is set up once,
outside the repository, in a venv of its own (nothing of it enters ikviewer's):

    git clone https://github.com/YanjieZe/GMR gmr && git -C gmr checkout 4f9e8b7
    python3 -m venv gmr-venv
    gmr-venv/bin/pip install mink mujoco numpy scipy qpsolvers daqp rich tqdm \\
        loop_rate_limiters natsort psutil imageio
    python benchmarks/bench_robot.py --gmr-src gmr --gmr-venv gmr-venv

(GMR's ``setup.py`` also lists smplx, opencv, redis and torch-using modules that its BVH
path does not import; ``benchmarks/gmr_driver.py`` runs it without them.) GMR reads the take
as a BVH with LAFAN1's joint names in centimetres: this script writes one from the AMC
(ikviewer's BVH writer, bones renamed, lengths scaled to cm) and GMR retargets every frame
with its own defaults (``GeneralMotionRetargeting(src_human="bvh", tgt_robot="unitree_g1")``,
one ``retarget`` call a frame, as its ``scripts/bvh_to_robot.py``).

The run, all on one core (BLAS threads 1): ikviewer, GMR, ikviewer again (each figure of
ikviewer the better of its two, so load spikes hurt both alike); wall time and CPU time.
Quality from MuJoCo's FK of each qpos: joint-limit violations, the largest joint step per
frame (and the source's), and in the source's foot contacts (the same frames for both) the
ankle's slide from where the contact began and its height above the floor (the sole: 0.035
m under the ankle), the spread of those heights, and the first frame's foot height.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402
from _common import data_dir, machine, table  # noqa: E402

#: CMU ASF bones -> LAFAN1 joint names (what GMR's BVH loader and bvh_to_g1.json expect)
GMR_NAMES = {
    "root": "Hips", "lfemur": "LeftUpLeg", "ltibia": "LeftLeg", "lfoot": "LeftFoot",
    "ltoes": "LeftToe", "rfemur": "RightUpLeg", "rtibia": "RightLeg", "rfoot": "RightFoot",
    "rtoes": "RightToe", "lowerback": "Spine", "upperback": "Spine1", "thorax": "Spine2",
    "lowerneck": "Neck", "head": "Head", "lclavicle": "LeftShoulder", "lhumerus": "LeftArm",
    "lradius": "LeftForeArm", "lwrist": "LeftHand", "rclavicle": "RightShoulder",
    "rhumerus": "RightArm", "rradius": "RightForeArm", "rwrist": "RightHand",
}  # fmt: skip
FOOT = ("left_ankle_roll_link", "right_ankle_roll_link")


def gmr_bvh(sk, mo, path: Path) -> None:
    """The take as GMR reads a BVH: LAFAN1 names, centimetres (CMU: inches / 0.45)."""
    from ikviewer.core.bvh_write import save_bvh

    cm = 2.54 / sk.length_unit
    names = tuple(GMR_NAMES.get(n.lower(), n) for n in sk.names)
    sk2 = replace(sk, names=names, lengths=sk.lengths * cm, root_position=sk.root_position * cm,
                  length_unit=1.0, warnings=[])  # fmt: skip
    values = mo.values.copy()  # frames x dofs
    values[:, ~sk.rotation_mask] *= cm
    save_bvh(sk2, replace(mo, skeleton=sk2, values=values), path, order="ZYX")


def run_ikviewer(sk, mo, robot):
    from ikviewer.core.robot_retarget import retarget_to_robot

    w, c = time.perf_counter(), time.process_time()
    res = retarget_to_robot(sk, mo, robot)
    return res, time.perf_counter() - w, time.process_time() - c


def run_gmr(args, bvh: Path, xml: Path, tmp: Path):
    out = tmp / "gmr.npz"
    py = Path(args.gmr_venv) / "bin" / "python"
    driver = Path(__file__).with_name("gmr_driver.py")
    proc = subprocess.run([str(py), str(driver), str(args.gmr_src), str(bvh), str(xml),
                           str(out)], capture_output=True, text=True)  # fmt: skip
    if proc.returncode != 0:
        print("GMR failed:\n" + proc.stderr[-3000:])
        return None
    with np.load(out) as z:
        return z["qpos"], float(z["wall"]), float(z["cpu"])


def quality(model, qpos, report, sole: float) -> dict:
    """Figures of one output from MuJoCo's FK (see the module's docstring)."""
    import mujoco

    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in FOOT]
    feet = np.empty((qpos.shape[0], 2, 3))
    for f, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        feet[f] = data.xpos[ids]
    lo, hi = model.jnt_range[1:].T
    q = qpos[:, 7:]
    slide, heights = 0.0, []
    for k, foot in enumerate(FOOT):
        for a, b in report["foot_contacts"][foot]:
            p = feet[a : b + 1, k]
            slide = max(slide, float(np.linalg.norm(p[:, :2] - p[0, :2], axis=1).max()))
            heights.append(p[:, 2] - sole)
    h = np.concatenate(heights) if heights else np.zeros(1)
    return {
        "limit_violations": int(((q < lo - 1e-9) | (q > hi + 1e-9)).sum()),
        "max_joint_step_deg": float(np.degrees(np.abs(np.diff(q, axis=0)).max())),
        "foot_slide_mm": 1000 * slide,
        "foot_height_max_mm": 1000 * float(np.abs(h).max()),
        "foot_height_spread_mm": 1000 * float(np.ptp(h)),
        "first_frame_foot_height_mm": 1000 * float(np.abs(feet[0, :, 2] - sole).max()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--take", default="01_01", help="CMU take of subject 01 (default 01_01)")
    ap.add_argument("--gmr-src", help="a GMR checkout (see the module's docstring)")
    ap.add_argument("--gmr-venv", help="GMR's venv")
    ap.add_argument("--json", help="write the figures as JSON")
    args = ap.parse_args()
    import mujoco

    from ikviewer.core.formats import load_files
    from ikviewer.core.robot_io import load_robot

    d = data_dir()
    xml = d.parent / "robots" / "unitree_g1" / "g1_mocap_29dof.xml"
    sk, mo = load_files(d / "01.asf", d / f"{args.take}.amc")
    robot = load_robot(xml)
    model = mujoco.MjModel.from_xml_path(str(xml))
    run_ikviewer(sk, mo.values[:10], robot)  # compile, caches
    print(machine())
    print(f"load before: {os.getloadavg()}")
    runs = [run_ikviewer(sk, mo, robot)]
    gmr = None
    with tempfile.TemporaryDirectory() as tmp:
        if args.gmr_src and args.gmr_venv:
            bvh = Path(tmp) / f"{args.take}_lafan_names.bvh"
            gmr_bvh(sk, mo, bvh)
            gmr = run_gmr(args, bvh, xml, Path(tmp))
        runs.append(run_ikviewer(sk, mo, robot))
    print(f"load after: {os.getloadavg()}")
    res = runs[0][0]
    n = mo.n_frames
    wall = min(r[1] for r in runs)
    cpu = min(r[2] for r in runs)
    sole = res.report["sole_height_m"][FOOT[0]]
    rows, doc = [], {"take": args.take, "frames": n, "load": os.getloadavg()}
    ours = quality(model, res.qpos, res.report, sole)
    doc["ikviewer"] = {"wall_fps": n / wall, "cpu_fps": n / cpu, **ours}
    rows.append(["ikviewer", f"{n / wall:.0f}", f"{n / cpu:.0f}", *_cells(ours)])
    if gmr is not None:
        theirs = quality(model, gmr[0], res.report, sole)
        doc["gmr"] = {"wall_fps": n / gmr[1], "cpu_fps": n / gmr[2], **theirs}
        rows.append(["GMR", f"{n / gmr[1]:.1f}", f"{n / gmr[2]:.1f}", *_cells(theirs)])
        doc["speedup_wall"] = gmr[1] / wall
        doc["speedup_cpu"] = gmr[2] / cpu
    doc["source_max_step_deg"] = res.report["source_max_step_deg"]
    print(f"{args.take} onto the G1: {n} frames; source's largest step "
          f"{res.report['source_max_step_deg']:.1f} deg")  # fmt: skip
    heads = [
        "",
        "frames/s (wall)",
        "frames/s (CPU)",
        "limit violations",
        "max step (deg)",
        "slide (mm)",
        "height max (mm)",
        "height spread (mm)",
        "frame 0 height (mm)",
    ]
    print(table(heads, rows))
    if gmr is not None:
        print(f"ikviewer / GMR: {doc['speedup_wall']:.1f}x wall, {doc['speedup_cpu']:.1f}x CPU")
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")


def _cells(q: dict) -> list[str]:
    return [
        str(q["limit_violations"]),
        f"{q['max_joint_step_deg']:.1f}",
        f"{q['foot_slide_mm']:.2f}",
        f"{q['foot_height_max_mm']:.2f}",
        f"{q['foot_height_spread_mm']:.2f}",
        f"{q['first_frame_foot_height_mm']:.2f}",
    ]


if __name__ == "__main__":
    sys.exit(main())
