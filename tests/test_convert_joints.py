"""``convert`` to BVH: one joint per ASF bone by default (as CMU's BVH releases), the
compact form on request; the FK of the file exact either way."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_ikviewer as run

import ikviewer as ik


@pytest.mark.parametrize("compact", [False, True])
def test_convert_writes_every_bone_as_a_joint_unless_compact(tmp_path, data_file, compact):
    asf, amc = data_file("01.asf"), tmp_path / "short.amc"
    sk = ik.load_skeleton(asf)
    ik.save_motion(ik.Motion(sk, ik.load_motion(data_file("01_01.amc"), sk).values[:30]), amc)
    out = tmp_path / "take.bvh"
    run("convert", amc, out, "--skeleton", asf, *(["--compact"] if compact else []))
    bsk, bmo = ik.load_bvh(out)
    names = {n.lower() for n in bsk.names}
    assert ("lhipjoint" in names) is not compact and ("rhipjoint" in names) is not compact
    if not compact:
        assert names == {n.lower() for n in sk.names}  # every ASF bone, by name
    mo = ik.load_motion(amc, sk)
    a = ik.forward_kinematics(sk, mo.values).ends
    b = ik.forward_kinematics(bsk, bmo.values).ends
    rows = [i for i, n in enumerate(sk.names) if n.lower() in names]
    cols = [bsk.bone_index(sk.names[i]) for i in rows]
    assert np.abs(a[:, rows] - b[:, cols]).max() < 1e-9 * sk.height()
