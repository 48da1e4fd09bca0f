"""Contact detection's ground level: the 5th percentile of a foot's height, computed
without ``np.percentile`` (which imports numpy.ma, 10-13 ms of a one-shot edit) and to
the same bits as numpy's default method."""

from __future__ import annotations

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core.clip.contacts import percentile


def _same(a: float, b: float) -> bool:
    return np.float64(a).tobytes() == np.float64(b).tobytes()


def test_the_ground_level_of_every_real_take_is_numpys_percentile(data_file):
    for asf, amc in [("01.asf", "01_01.amc"), ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc")]:
        sk = ik.load_skeleton(data_file(asf))
        fk = ik.forward_kinematics(sk, ik.load_motion(data_file(amc), sk).values)
        for b in range(sk.n_bones):
            y = np.ascontiguousarray(fk.ends[:, b, 1])
            for q in (0.0, 5.0, 50.0, 99.5, 100.0):
                assert _same(percentile(y, q), np.percentile(y, q)), (asf, b, q)


def test_percentile_matches_numpy_on_random_and_signed_zero_values():
    rng = np.random.default_rng(3)
    for _ in range(3000):
        v = rng.normal(size=int(rng.integers(1, 200))) * 10 ** rng.uniform(-3, 3)
        if rng.random() < 0.3:
            v = np.round(v, 1)  # many equal values, 0.0 beside -0.0
        q = float(rng.choice([0.0, 5.0, 100.0, rng.uniform(0, 100)]))
        assert _same(percentile(v, q), np.percentile(v, q)), (v, q)


@pytest.mark.parametrize("values", [[np.nan, 1.0, 2.0], [3.0, np.nan]])
def test_a_nan_height_gives_a_nan_ground_as_numpy_does(values):
    assert np.isnan(percentile(np.array(values), 5.0))


def test_no_frames_give_a_nan_ground_not_an_error():
    assert np.isnan(percentile(np.zeros(0), 5.0))
