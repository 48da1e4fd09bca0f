"""Ray picking and drag maths (pure numpy)."""

from __future__ import annotations

import numpy as np
import pytest

from ikviewer.core.camera import OrbitCamera, screen_to_ndc
from ikviewer.core.picking import (
    closest_point_on_axis,
    drag_plane_point,
    pick_bone,
    ray_capsules,
    ray_sphere,
)
from ikviewer.errors import InputError

W, H = 1280, 720


def humanoid(scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A stick figure ~ 1.8 * scale tall: (B, 3) starts and ends."""
    j = {
        "hip": (0, 0.95, 0),
        "spine": (0, 1.25, 0),
        "neck": (0, 1.5, 0),
        "head": (0, 1.75, 0),
        "lsh": (0.2, 1.45, 0),
        "lel": (0.45, 1.2, 0),
        "lwr": (0.6, 0.95, 0.1),
        "rsh": (-0.2, 1.45, 0),
        "rel": (-0.45, 1.2, 0),
        "rwr": (-0.6, 0.95, 0.1),
        "lhip": (0.12, 0.9, 0),
        "lkn": (0.14, 0.5, 0.02),
        "lan": (0.15, 0.08, 0),
        "rhip": (-0.12, 0.9, 0),
        "rkn": (-0.14, 0.5, 0.02),
        "ran": (-0.15, 0.08, 0),
    }
    pairs = [
        ("hip", "spine"), ("spine", "neck"), ("neck", "head"), ("neck", "lsh"),
        ("lsh", "lel"), ("lel", "lwr"), ("neck", "rsh"), ("rsh", "rel"), ("rel", "rwr"),
        ("hip", "lhip"), ("lhip", "lkn"), ("lkn", "lan"), ("hip", "rhip"), ("rhip", "rkn"),
        ("rkn", "ran"),
    ]  # fmt: skip
    s = np.array([j[a] for a, _ in pairs], dtype=float) * scale
    e = np.array([j[b] for _, b in pairs], dtype=float) * scale
    return s, e


def test_ray_sphere_hit_miss_inside_behind():
    assert ray_sphere((0, 0, 10), (0, 0, -1), (0, 0, 0), 1.0) == pytest.approx(9.0)
    assert ray_sphere((0, 0, 10), (0, 0, -5), (0, 0, 0), 1.0) == pytest.approx(9.0)
    assert ray_sphere((0, 2, 10), (0, 0, -1), (0, 0, 0), 1.0) is None
    assert ray_sphere((0, 0, 10), (0, 0, 1), (0, 0, 0), 1.0) is None
    assert ray_sphere((0, 0, 0.5), (0, 0, 1), (0, 0, 0), 1.0) == 0.0
    with pytest.raises(InputError):
        ray_sphere((0, 0, 0), (0, 0, 0), (0, 0, 0), 1.0)


def test_ray_capsules_body_caps_and_degenerate():
    starts = np.array([[0, 0, 0], [5, 0, 0], [10, 0, 0], [20, 0, 0.0]])
    ends = np.array([[0, 4, 0], [5, 0, 0], [10, 4, 0], [20, 4, 0.0]])
    r = np.array([0.5, 0.5, 0.5, 0.0])
    # body hit from the front
    t = ray_capsules((0, 2, 10), (0, 0, -1), starts, ends, r)
    assert t[0] == pytest.approx(9.5) and np.isinf(t[1:]).all()
    # cap above the end
    t = ray_capsules((0, 4.3, 10), (0, 0, -1), starts, ends, r)
    assert t[0] == pytest.approx(10 - np.sqrt(0.25 - 0.09))
    # zero-length bone is its sphere
    t = ray_capsules((5, 0, 10), (0, 0, -1), starts, ends, r)
    assert t[1] == pytest.approx(9.5)
    # along the axis: hits the cap
    t = ray_capsules((10, -10, 0), (0, 1, 0), starts, ends, r)
    assert t[2] == pytest.approx(9.5)
    # a zero-radius bone is never hit
    t = ray_capsules((20, 2, 10), (0, 0, -1), starts, ends, r)
    assert np.isinf(t).all()


@pytest.mark.parametrize("scale", [1.0, 30 / 1.8, 100 / 1.8])
def test_rays_through_bone_midpoints_pick_that_bone(scale):
    s, e = humanoid(scale)
    radius = 0.025 * 1.8 * scale
    pts = np.r_[s, e]
    for yaw, pitch in ((0.0, 0.0), (0.6, 0.25), (2.0, -0.3)):
        cam = OrbitCamera(yaw=yaw, pitch=pitch)
        cam.frame(pts, aspect=W / H)
        mids = (s + e) / 2
        px, _ = cam.project(mids, W, H)
        hits = 0
        for i, (x, y) in enumerate(px):
            o, d = cam.ray(*screen_to_ndc(x, y, W, H), aspect=W / H)
            got = pick_bone(o, d, s, e, radius)
            assert got is not None
            # another bone may sit in front of this one in this view; then it must
            # really be nearer along the ray
            if got != i:
                t = ray_capsules(o, d, s, e, radius)
                assert t[got] <= t[i]
            else:
                hits += 1
        assert hits >= len(s) - 3


def test_pick_misses_return_none():
    s, e = humanoid(30 / 1.8)
    cam = OrbitCamera()
    cam.frame(np.r_[s, e], aspect=W / H)
    for x, y in ((5, 5), (W - 5, 5), (W - 5, H - 5), (5, H - 5)):
        o, d = cam.ray(*screen_to_ndc(x, y, W, H), aspect=W / H)
        assert pick_bone(o, d, s, e, 0.75) is None
    assert pick_bone((0, 0, 0), (0, 0, 1), np.zeros((0, 3)), np.zeros((0, 3)), 1.0) is None


def test_drag_plane_point():
    p = drag_plane_point((0, 0, 10), (0, 0.1, -1), (0, 0, 0), (0, 0, 1))
    assert np.allclose(p, (0, 1.0, 0))
    assert drag_plane_point((0, 0, 10), (1, 0, 0), (0, 0, 0), (0, 0, 1)) is None
    assert drag_plane_point((0, 0, 10), (0, 0, 1), (0, 0, 0), (0, 0, 1)) is None
    # dragging a target: the camera-facing plane through the ball keeps its depth
    cam = OrbitCamera(pivot=(1, 2, 3), distance=20, yaw=0.4, pitch=0.2)
    ball = np.array([2.0, 3.0, 2.0])
    fwd = cam.basis()[2]
    o, d = cam.ray(0.3, -0.2)
    q = drag_plane_point(o, d, ball, fwd)
    assert (q - ball) @ fwd == pytest.approx(0.0, abs=1e-9)
    assert np.linalg.norm(np.cross(q - o, d)) < 1e-9


def test_closest_point_on_axis():
    # a ray along -Z through x = 3 and the X axis: closest point (3, 0, 0)
    q = closest_point_on_axis((3, 1, 10), (0, 0, -1), (0, 0, 0), (2, 0, 0))
    assert np.allclose(q, (3, 0, 0))
    # skew lines
    q = closest_point_on_axis((0, 0, 5), (1, 1, -1), (0, 0, 0), (0, 1, 0))
    # brute force over the axis
    s = np.linspace(-20, 20, 400001)
    cand = np.c_[np.zeros_like(s), s, np.zeros_like(s)]
    d = np.array([1, 1, -1]) / np.sqrt(3)
    rel = cand - (0, 0, 5)
    dist = np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)
    assert np.allclose(q, cand[np.argmin(dist)], atol=1e-3)
    # parallel: foot of the origin
    q = closest_point_on_axis((1, 2, 3), (0, 1, 0), (0, 0, 0), (0, 1, 0))
    assert np.allclose(q, (0, 2, 0))
