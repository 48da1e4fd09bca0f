"""Runs GMR (General Motion Retargeting) on one BVH inside GMR's own venv, for
``bench_robot.py`` (this file is ours; GMR's code is imported from its checkout).

    GMR_VENV/bin/python benchmarks/gmr_driver.py GMR_CHECKOUT TAKE.bvh G1.xml OUT.npz

Times each frame's ``retarget`` (wall and this process's CPU time), as GMR's own
``scripts/bvh_to_robot.py`` calls it (one call a frame, its default solver and
iterations), and saves the qpos. GMR's package ``__init__`` imports torch for a module
the BVH path never uses; an empty stand-in module is put in its place so torch need not be
installed. GMR's asset folder is not needed: the G1 MJCF given (the same file as GMR's)
replaces its entry in GMR's robot table.
"""

import sys
import time
import types

import numpy as np


def main() -> None:
    checkout, bvh, xml, out = sys.argv[1:5]
    sys.path.insert(0, checkout)
    stub = types.ModuleType("torch")
    stub.Tensor = object
    stub.jit = types.SimpleNamespace(script=lambda fn: fn)
    sys.modules.setdefault("torch", stub)
    from general_motion_retargeting import params
    from general_motion_retargeting.motion_retarget import GeneralMotionRetargeting
    from general_motion_retargeting.utils.lafan1 import load_lafan1_file

    params.ROBOT_XML_DICT["unitree_g1"] = xml
    frames, height = load_lafan1_file(bvh)
    gmr = GeneralMotionRetargeting(
        src_human="bvh", tgt_robot="unitree_g1", actual_human_height=height, verbose=False
    )
    gmr.retarget(frames[0])  # untimed: first-call set-up
    gmr = GeneralMotionRetargeting(
        src_human="bvh", tgt_robot="unitree_g1", actual_human_height=height, verbose=False
    )
    qpos = []
    w0, c0 = time.perf_counter(), time.process_time()
    for f in frames:
        qpos.append(gmr.retarget(f))
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    np.savez(out, qpos=np.array(qpos), wall=wall, cpu=cpu)
    print(f"GMR: {len(frames)} frames, wall {wall:.2f} s, cpu {cpu:.2f} s")


if __name__ == "__main__":
    main()
