"""Benchmark: a CMU take retargeted onto the Unitree G1, ikviewer beside GMR, both checked
with MuJoCo's FK of their output.

    python benchmarks/bench_robot.py [--take 01_01] [--gmr-src DIR --gmr-venv DIR]
        [--gmr-bvh lafan,plain] [--json F]

GMR (General Motion Retargeting, MIT; mink + MuJoCo, one QP-based IK a frame) is set up once,
outside the repository, in a venv of its own (nothing of it enters ikviewer's):

    git clone https://github.com/YanjieZe/GMR gmr && git -C gmr checkout 4f9e8b7
    python3 -m venv gmr-venv
    gmr-venv/bin/pip install mink mujoco numpy scipy qpsolvers daqp rich tqdm \\
        loop_rate_limiters natsort psutil imageio
    python benchmarks/bench_robot.py --gmr-src gmr --gmr-venv gmr-venv

(GMR's ``setup.py`` also lists smplx, opencv, redis and torch-using modules that its BVH
path does not import; ``benchmarks/gmr_driver.py`` runs it without them.) GMR reads the take
as a BVH with LAFAN1's joint names in centimetres, three rotation channels on every joint;
this script writes two from the AMC (``--gmr-bvh lafan,plain``): one whose joint frames are
LAFAN1's, the ones GMR's ``bvh_to_g1.json`` rotation offsets are tuned for (built from the
offsets and the robot's zero pose: see :func:`lafan_frames`), and the plain rename with
world-aligned rest frames. GMR retargets every frame with its own defaults
(``GeneralMotionRetargeting(src_human="bvh", tgt_robot="unitree_g1")``, one ``retarget``
call a frame, as its ``scripts/bvh_to_robot.py``).

The run, all on one core (BLAS threads 1): ikviewer, GMR on each BVH, ikviewer again (each figure of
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
BVH_KINDS = {"lafan": "LAFAN1 joint frames", "plain": "world-aligned rest frames"}


def gmr_bvh(sk, mo, path: Path, frames: dict | None = None) -> None:
    """The take as GMR reads a BVH: LAFAN1 names, centimetres (CMU: inches / 0.45), three
    rotation channels on every joint (GMR's reader takes no other layout). ``frames``:
    {bone: (3, 3) its joint's world frame at the rest pose, y up}, each joint's frame then
    turning with its bone; without, every joint's rest frame is the world's (the plain
    rename)."""
    _write_framed_bvh(sk, mo, path, frames or {}, 2.54 / sk.length_unit)


def lafan_frames(sk, robot, gmr_src: Path) -> dict:
    """{bone index: (3, 3)} the joint frames at the skeleton's rest pose (y up) that make
    GMR's ``bvh_to_g1.json`` rotation offsets hold: each robot link's frame at the robot's
    zero pose equals (the human joint's frame turned z up) @ offset when the human stands
    as the robot does (facing the same way, legs down, upper arms down, forearms forward,
    as the robot's zero pose), then each limb turned from that stance to the skeleton's
    rest (forearms: the elbow straightened, then the arm raised)."""
    from ikviewer.core.fk import forward_kinematics
    from ikviewer.core.rotations import quaternion_to_matrix, vector_turn

    cfg = json.loads((Path(gmr_src) / "general_motion_retargeting" / "ik_configs" /
                      "bvh_to_g1.json").read_text())  # fmt: skip
    rsk = robot.skeleton
    fk_r = forward_kinematics(rsk, rsk.rest_pose())
    link, _ = robot.body_frames(fk_r.rotations, fk_r.starts)
    rest = forward_kinematics(sk, sk.rest_pose())
    s0, e0 = rest.starts, rest.ends
    left = s0[sk.bone_index("lfemur")] - s0[sk.bone_index("rfemur")]
    left[1] = 0.0
    fwd = np.cross(left, [0.0, 1.0, 0.0])
    a = np.arctan2(-fwd[2], fwd[0])  # the robot faces +x (y up)
    yaw = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    by_name = {v.lower(): k for k, v in GMR_NAMES.items()}
    down = np.array([0.0, -1.0, 0.0])
    out = {}
    for body, entry in cfg["ik_match_table1"].items():
        human = entry[0].replace("FootMod", "Toe")  # GMR takes the foot's turn from the toe
        b = sk.bone_index(by_name[human.lower()])
        off = quaternion_to_matrix(np.array(entry[4], dtype=np.float64))
        c = yaw @ link[robot.body_index(body)] @ off.T  # link: body axes -> y-up world
        if b != 0 and not human.startswith("Spine"):
            d1 = (e0[b] - s0[b]) / np.linalg.norm(e0[b] - s0[b])
            d0 = c[:, 0]
            if human.endswith("Toe"):
                c = vector_turn(d0, d1) @ c
            else:
                c = vector_turn(down, d1) @ vector_turn(d0, down) @ c
        out[b] = c
    return out


def _write_framed_bvh(sk, mo, path: Path, frames: dict, cm: float) -> None:
    """A BVH of the take with the given joint frames (see :func:`gmr_bvh`): ZYX channels,
    offsets in the parent joint's frame, one space between numbers (GMR's reader splits
    on single spaces)."""
    from ikviewer.core.fk import forward_kinematics
    from ikviewer.core.rotations import matrix_to_euler

    fk = forward_kinematics(sk, mo.values)
    rest = forward_kinematics(sk, sk.rest_pose())
    nb_ = sk.n_bones
    c = np.stack([frames.get(b, np.eye(3)) for b in range(nb_)])
    w = fk.rotations @ np.swapaxes(rest.rotations, -1, -2) @ c  # (F, B, 3, 3)
    par = sk.parents
    local = w.copy()
    local[:, 1:] = np.swapaxes(w[:, par[1:]], -1, -2) @ w[:, 1:]
    ang = np.degrees(matrix_to_euler(local, "xyz"))[..., ::-1]  # z, y, x
    lines = ["HIERARCHY"]

    def joint(b: int, depth: int) -> None:
        pad = "  " * depth
        name = GMR_NAMES.get(sk.names[b].lower(), sk.names[b])
        if b == 0:
            lines.append(f"ROOT {name}")
            off = np.zeros(3)
        else:
            lines.append(f"{pad}JOINT {name}")
            off = c[par[b]].T @ (rest.starts[b] - rest.starts[par[b]]) * cm
        lines.append(pad + "{")
        lines.append(f"{pad}  OFFSET {off[0]:.6f} {off[1]:.6f} {off[2]:.6f}")
        ch = "Xposition Yposition Zposition " if b == 0 else ""
        lines.append(f"{pad}  CHANNELS {6 if b == 0 else 3} {ch}Zrotation Yrotation Xrotation")
        kids = [k for k in range(nb_) if par[k] == b and k != b]
        for k in kids:
            joint(k, depth + 1)
        if not kids:
            end = c[b].T @ (rest.ends[b] - rest.starts[b]) * cm
            lines.extend(
                [
                    f"{pad}  End Site",
                    pad + "  {",
                    f"{pad}    OFFSET {end[0]:.6f} {end[1]:.6f} {end[2]:.6f}",
                    pad + "  }",
                ]
            )
        lines.append(pad + "}")

    joint(0, 0)
    order = []

    def walk(b: int) -> None:
        order.append(b)
        for k in range(nb_):
            if par[k] == b and k != b:
                walk(k)

    walk(0)
    rate = getattr(mo, "frame_rate", None) or 120.0
    lines += ["MOTION", f"Frames: {len(w)}", f"Frame Time: {1.0 / rate:.8f}"]
    root = fk.starts[:, 0] * cm
    for f in range(len(w)):
        vals = [*root[f], *ang[f, order].ravel()]
        lines.append(" ".join(f"{v:.6f}" for v in vals))
    path.write_text("\n".join(lines) + "\n")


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
    ap.add_argument(
        "--gmr-bvh",
        default="lafan,plain",
        help="which BVHs GMR gets, comma-separated: lafan (LAFAN1's joint frames, "
        "what GMR's tables are tuned for), plain (world-aligned rest frames)",
    )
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
    gmr = {}
    with tempfile.TemporaryDirectory() as tmp:
        if args.gmr_src and args.gmr_venv:
            for kind in args.gmr_bvh.split(","):
                bvh = Path(tmp) / f"{args.take}_{kind}.bvh"
                frames = lafan_frames(sk, robot, Path(args.gmr_src)) if kind == "lafan" else None
                gmr_bvh(sk, mo, bvh, frames)
                gmr[kind] = run_gmr(args, bvh, xml, Path(tmp))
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
    for kind, out in gmr.items():
        if out is None:
            continue
        theirs = quality(model, out[0], res.report, sole)
        doc[f"gmr_{kind}"] = {
            "wall_fps": n / out[1],
            "cpu_fps": n / out[2],
            **theirs,
            "speedup_wall": out[1] / wall,
            "speedup_cpu": out[2] / cpu,
        }
        rows.append(
            [f"GMR ({BVH_KINDS[kind]})", f"{n / out[1]:.1f}", f"{n / out[2]:.1f}", *_cells(theirs)]
        )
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
    for kind in gmr:
        if f"gmr_{kind}" in doc:
            g = doc[f"gmr_{kind}"]
            print(f"ikviewer / GMR ({BVH_KINDS[kind]}): {g['speedup_wall']:.1f}x wall, "
                  f"{g['speedup_cpu']:.1f}x CPU")  # fmt: skip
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
