"""``forward_kinematics(sk, pose, out=res)`` writes one pose's FK into an earlier result's
arrays: the same numbers as a fresh call, no new arrays."""

from __future__ import annotations

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.errors import InputError


def test_out_receives_exactly_what_a_fresh_call_returns(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    res = ik.forward_kinematics(sk, mo.values[0].copy())
    ends = res.ends
    for f in (5, 700, 2000):
        pose = np.ascontiguousarray(mo.values[f])
        fresh = ik.forward_kinematics(sk, pose)
        assert ik.forward_kinematics(sk, pose, out=res) is res and res.ends is ends
        for name in ("rotations", "starts", "ends"):
            assert np.array_equal(getattr(res, name), getattr(fresh, name))


def test_out_refuses_other_skeletons_batches_and_bad_poses(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    other = ik.load_skeleton(data_file("01.asf"))
    res = ik.forward_kinematics(sk, sk.rest_pose())
    batch = ik.forward_kinematics(sk, np.zeros((2, sk.n_dofs)))
    for skel, pose, out in (
        (other, sk.rest_pose(), res),
        (sk, sk.rest_pose(), batch),
        (sk, np.zeros((2, sk.n_dofs)), res),
        (sk, np.zeros(sk.n_dofs, dtype=np.float32), res),
        (sk, np.zeros(sk.n_dofs + 1), res),
        (sk, np.full(sk.n_dofs, np.nan), res),
    ):
        with pytest.raises(InputError):
            ik.forward_kinematics(skel, pose, out=out)


def _misaligned(values: np.ndarray) -> np.ndarray:
    """A contiguous float64 copy of ``values`` whose data is not 8-byte aligned."""
    raw = np.zeros(values.nbytes + 1, dtype=np.uint8)[1:]
    a = raw.view(np.float64).reshape(values.shape)
    a[...] = values
    assert not a.flags.aligned
    return a


def test_read_only_and_misaligned_poses_give_the_same_numbers(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    pose = np.ascontiguousarray(mo.values[300])
    ref = ik.forward_kinematics(sk, pose)
    frozen = pose.copy()
    frozen.flags.writeable = False
    res = ik.forward_kinematics(sk, mo.values[0].copy())
    for p in (frozen, _misaligned(pose)):
        for got in (ik.forward_kinematics(sk, p), ik.forward_kinematics(sk, p, out=res)):
            for name in ("rotations", "starts", "ends"):
                assert np.array_equal(getattr(got, name), getattr(ref, name))
    clip = ik.forward_kinematics(sk, _misaligned(mo.values[:5]))
    assert np.array_equal(clip.ends, ik.forward_kinematics(sk, mo.values[:5]).ends)
