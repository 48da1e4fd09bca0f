"""The one rotations module: Euler angles in every order, log/exp, quaternions, axis-angle,
on the edge cases (gimbal lock, the identity, a half turn)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikviewer.core import rotations as rot
from ikviewer.errors import InputError

ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
RNG = np.random.default_rng(7)


def _random_rotations(n: int) -> np.ndarray:
    return rot.quaternion_to_matrix(RNG.normal(size=(n, 4)))


def _deg_matrix(axes: str, deg) -> np.ndarray:
    return rot.euler_matrix(axes, np.radians(deg))


def test_rz30_after_ry90_keeps_the_30_degree_turn():
    r = rot.axis_rotation(2, math.radians(30)) @ rot.axis_rotation(1, math.radians(90))
    got = rot.euler_degrees_xyz(r)
    assert got == pytest.approx([0.0, 90.0, 30.0], abs=1e-9)
    assert np.abs(rot.matrix_xyz_degrees(got) - r).max() < 1e-15


@pytest.mark.parametrize("order", ORDERS)
def test_euler_angles_rebuild_random_rotations_in_every_order(order):
    r = _random_rotations(200)
    a = rot.matrix_to_euler(r, order)
    assert np.abs(rot.euler_matrix(order, a) - r).max() < 1e-14
    assert np.all(np.abs(a[:, 1]) <= math.pi / 2 + 1e-12)


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("tilt", [90.0, -90.0, 90.0 - 1e-8, -90.0 + 1e-7])
def test_euler_angles_rebuild_exactly_at_and_near_gimbal_lock(order, tilt):
    deg = np.array([[a, tilt, c] for a in (-170, -20, 0, 45) for c in (-135, 0, 30, 180)])
    r = _deg_matrix(order, deg)
    a = rot.matrix_to_euler(r, order)
    assert np.abs(rot.euler_matrix(order, a) - r).max() < 1e-14


@pytest.mark.parametrize("order", ORDERS)
def test_at_the_lock_the_whole_turn_goes_to_the_last_angle(order):
    r = _deg_matrix(order, [0.0, 90.0, 30.0])
    assert np.degrees(rot.matrix_to_euler(r, order)) == pytest.approx([0, 90, 30], abs=1e-9)


def test_euler_angles_are_the_inputs_away_from_the_lock():
    deg = np.array([10.0, -40.0, 120.0])
    assert np.degrees(rot.matrix_to_euler(_deg_matrix("zxy", deg), "zxy")) == pytest.approx(deg)


def test_a_bvh_channel_order_is_the_reversed_sequence():
    # BVH "ZXY" means Rz @ Rx @ Ry, the same as the fixed-axis sequence "yxz"
    z, x, y = np.radians([20.0, -30.0, 50.0])
    r = rot.axis_rotation(2, z) @ rot.axis_rotation(0, x) @ rot.axis_rotation(1, y)
    assert rot.matrix_to_euler(r, "yxz")[::-1] == pytest.approx([z, x, y])


def test_euler_needs_three_different_axes():
    with pytest.raises(InputError):
        rot.matrix_to_euler(np.eye(3), "xyx")
    with pytest.raises(InputError):
        rot.euler_matrix("xyw", [0, 0, 0])


def test_log_of_the_identity_is_exactly_zero_and_exp_of_zero_the_identity():
    assert np.array_equal(rot.log_rotation(np.eye(3)), np.zeros(3))
    assert np.array_equal(rot.exp_rotation(np.zeros(3)), np.eye(3))


def test_log_of_a_tiny_turn_keeps_its_size():
    for ang in (1e-12, 1e-8, 1e-4):
        v = rot.log_rotation(rot.axis_rotation(1, ang))
        assert v == pytest.approx([0.0, ang, 0.0], rel=1e-9, abs=1e-300)
        assert np.abs(rot.exp_rotation(v) - rot.axis_rotation(1, ang)).max() < 1e-16


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 2, -2], [-3, 0.5, 1]])
def test_a_half_turn_logs_to_length_pi_about_its_axis(axis):
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    r = rot.from_axis_angle(k, math.pi)
    v = rot.log_rotation(r)
    assert np.linalg.norm(v) == pytest.approx(math.pi)
    assert abs(abs(v @ k) - math.pi) < 1e-12  # +k pi and -k pi are the same turn
    assert np.abs(rot.exp_rotation(v) - r).max() < 1e-14


def test_log_near_a_half_turn_keeps_the_sign_of_the_axis():
    k = np.array([2.0, -1.0, 0.5]) / np.linalg.norm([2.0, -1.0, 0.5])
    for ang in (math.pi - 1e-3, math.pi - 1e-7, math.pi - 1e-10):
        v = rot.log_rotation(rot.from_axis_angle(k, ang))
        assert v == pytest.approx(k * ang, abs=1e-9)


def test_log_and_exp_are_inverse_on_random_rotations():
    r = _random_rotations(500)
    v = rot.log_rotation(r)
    assert np.all(np.linalg.norm(v, axis=-1) <= math.pi + 1e-12)
    assert np.abs(rot.exp_rotation(v) - r).max() < 1e-14


def test_log_takes_one_matrix_or_a_batch_of_any_shape():
    r = _random_rotations(6).reshape(2, 3, 3, 3)
    assert rot.log_rotation(r[0, 0]).shape == (3,)
    assert rot.log_rotation(r).shape == (2, 3, 3)
    assert rot.exp_rotation(rot.log_rotation(r)).shape == (2, 3, 3, 3)
    with pytest.raises(InputError):
        rot.log_rotation(np.eye(4))


def test_quaternions_round_trip_with_w_first_and_non_negative():
    r = _random_rotations(300)
    q = rot.matrix_to_quaternion(r)
    assert np.all(q[:, 0] >= 0.0)
    assert np.linalg.norm(q, axis=-1) == pytest.approx(np.ones(300))
    assert np.abs(rot.quaternion_to_matrix(q) - r).max() < 1e-14


def test_quaternion_of_known_turns():
    assert rot.matrix_to_quaternion(np.eye(3)) == pytest.approx([1, 0, 0, 0])
    q = rot.matrix_to_quaternion(rot.axis_rotation(2, math.radians(90)))
    assert q == pytest.approx([math.sqrt(0.5), 0, 0, math.sqrt(0.5)])
    half = rot.matrix_to_quaternion(rot.axis_rotation(0, math.pi))
    assert np.abs(half) == pytest.approx([0, 1, 0, 0], abs=1e-15)
    # a quaternion and its negative are the same rotation
    q = np.array([0.3, -0.5, 0.1, 0.8])
    assert np.abs(rot.quaternion_to_matrix(q) - rot.quaternion_to_matrix(-q)).max() < 1e-15
    with pytest.raises(InputError):
        rot.quaternion_to_matrix([0.0, 0.0, 0.0, 0.0])


def test_axis_angle_round_trip_and_the_identity():
    axis, ang = rot.axis_angle(np.eye(3))
    assert ang == 0.0 and axis == pytest.approx([1, 0, 0])
    r = _random_rotations(50)
    axis, ang = rot.axis_angle(r)
    assert np.linalg.norm(axis, axis=-1) == pytest.approx(np.ones(50))
    assert np.abs(rot.from_axis_angle(axis, ang) - r).max() < 1e-14
    assert rot.rotation_angle(rot.axis_rotation(0, 2.5)) == pytest.approx(2.5)
    with pytest.raises(InputError):
        rot.from_axis_angle([0, 0, 0], 1.0)


def test_nearest_rotation_of_a_drifted_matrix():
    r = _random_rotations(1)[0]
    got = rot.nearest_rotation(r + 1e-4 * RNG.normal(size=(3, 3)))
    assert np.abs(got @ got.T - np.eye(3)).max() < 1e-15 and np.linalg.det(got) > 0
    assert np.abs(got - r).max() < 1e-3


def test_the_kernels_log_of_a_relative_turn_is_the_log_of_a_times_b_transposed():
    from ikviewer.core._rotations_kernel import log_relative

    a, b = _random_rotations(2)
    assert np.array(log_relative(a, b)) == pytest.approx(rot.log_rotation(a @ b.T), abs=1e-14)
    half = rot.axis_rotation(2, math.pi) @ b
    assert np.linalg.norm(log_relative(half, b)) == pytest.approx(math.pi)


def test_the_kernels_log_and_exp_equal_the_numpy_ones_on_random_and_edge_turns():
    from ikviewer.core._rotations_kernel import exp_many, log_many

    edge = [np.eye(3), rot.axis_rotation(0, math.pi), rot.axis_rotation(2, math.pi - 1e-9)]
    edge.append(rot.from_axis_angle([1.0, -2.0, 0.5], math.pi))
    r = np.concatenate([_random_rotations(200), np.array(edge)])
    v = np.empty((r.shape[0], 3))
    log_many(r, v)
    assert np.abs(v - rot.log_rotation(r)).max() < 1e-14
    back = np.empty_like(r)
    exp_many(v, back)
    assert np.abs(back - rot.exp_rotation(v)).max() < 1e-15


@pytest.mark.parametrize("order", ORDERS)
def test_the_kernels_euler_angles_equal_the_numpy_ones_at_and_off_the_lock(order):
    from ikviewer.core._rotations_kernel import euler_into

    i, j, k = (rot.AXIS_INDEX[a] for a in order)
    lock = _deg_matrix(order, [[a, t, c] for a in (0, 40) for t in (90, -90) for c in (30, -120)])
    r = np.concatenate([_random_rotations(50), lock])
    got, scratch = np.empty((r.shape[0], 3)), np.empty((3, 3))
    for n in range(r.shape[0]):
        euler_into(r[n], i, j, k, scratch, got[n])
    assert np.abs(got - rot.matrix_to_euler(r, order)).max() < 1e-12
    assert np.abs(rot.euler_matrix(order, got) - r).max() < 1e-14
