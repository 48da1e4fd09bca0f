"""OrbitCamera maths: projection, rays, framing, orbit/pan/zoom (pure numpy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikviewer.core.camera import PITCH_LIMIT, OrbitCamera, screen_to_ndc
from ikviewer.errors import InputError

W, H = 1280, 720


def make_camera(**kw) -> OrbitCamera:
    cam = OrbitCamera(pivot=(1.0, 2.0, -3.0), distance=10.0, yaw=0.7, pitch=0.3, **kw)
    cam.aspect = W / H
    return cam


def test_pivot_projects_to_screen_centre():
    cam = make_camera()
    px, depth = cam.project(cam.pivot, W, H)
    assert np.allclose(px[0], (W / 2, H / 2))
    assert depth[0] == pytest.approx(cam.distance)


def test_view_matrix_is_rigid_and_maps_eye_to_origin():
    cam = make_camera()
    v = cam.view_matrix()
    assert np.allclose(v[:3, :3] @ v[:3, :3].T, np.eye(3))
    assert np.linalg.det(v[:3, :3]) == pytest.approx(1.0)
    assert np.allclose((v @ np.append(cam.eye, 1.0))[:3], 0.0)
    # the pivot is straight ahead, down -Z in camera space
    assert np.allclose((v @ np.append(cam.pivot, 1.0))[:3], (0, 0, -cam.distance))


def test_basis_is_right_handed_and_looks_at_the_pivot_from_every_side():
    cam = make_camera()
    for yaw in np.linspace(-3.1, 3.1, 7):
        for pitch in np.linspace(-1.4, 1.4, 5):
            cam.yaw, cam.pitch = float(yaw), float(pitch)
            right, up, fwd = cam.basis()
            m = np.stack([right, up, fwd])
            assert np.allclose(m @ m.T, np.eye(3))
            assert np.allclose(np.cross(right, up), -fwd)  # x right, y up, z toward the eye
            assert right[1] == 0.0 and up[1] > 0.0  # level horizon, world up is up
            to_pivot = cam.pivot - cam.eye
            assert np.allclose(fwd, to_pivot / np.linalg.norm(to_pivot))


def test_projection_matrix_agrees_with_project():
    cam = make_camera()
    rng = np.random.default_rng(1)
    pts = cam.pivot + rng.uniform(-3, 3, size=(20, 3))
    clip = cam.view_projection(W / H) @ np.c_[pts, np.ones(len(pts))].T
    ndc = clip[:2] / clip[3]
    px, depth = cam.project(pts, W, H)
    assert np.allclose(px[:, 0], (ndc[0] + 1) / 2 * W)
    assert np.allclose(px[:, 1], (1 - ndc[1]) / 2 * H)
    assert np.allclose(depth, clip[3])
    # near maps to -1 and far to +1
    p = cam.projection_matrix()
    for z, want in ((cam.near, -1.0), (cam.far, 1.0)):
        c = p @ np.array([0.0, 0.0, -z, 1.0])
        assert c[2] / c[3] == pytest.approx(want)


def test_ray_through_projected_point_passes_through_it():
    cam = make_camera()
    rng = np.random.default_rng(2)
    pts = cam.pivot + rng.uniform(-4, 4, size=(30, 3))
    px, _ = cam.project(pts, W, H)
    for p, (x, y) in zip(pts, px, strict=True):
        o, d = cam.ray(*screen_to_ndc(x, y, W, H), aspect=W / H)
        assert np.linalg.norm(d) == pytest.approx(1.0)
        off = (p - o) - ((p - o) @ d) * d
        assert np.linalg.norm(off) < 1e-9


def test_screen_to_ndc_corners():
    assert screen_to_ndc(0, 0, W, H) == (-1.0, 1.0)
    assert screen_to_ndc(W, H, W, H) == (1.0, -1.0)
    assert screen_to_ndc(W / 2, H / 2, W, H) == (0.0, 0.0)
    with pytest.raises(InputError):
        screen_to_ndc(0, 0, 0, H)


@pytest.mark.parametrize("size", [1.8, 30.0, 100.0])
@pytest.mark.parametrize("aspect", [16 / 9, 0.6])
def test_frame_fits_points_with_margin(size, aspect):
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, size=(500, 3)) * (0.4 * size, size, 0.3 * size)
    pts += (5 * size, 0.0, -2 * size)
    w, h = int(720 * aspect), 720
    for yaw, pitch in ((0.0, 0.0), (0.5, 0.3), (2.5, -0.8), (-1.0, 1.4)):
        cam = OrbitCamera(yaw=yaw, pitch=pitch)
        cam.frame(pts, aspect=w / h)
        assert cam.scene_radius == pytest.approx(
            np.linalg.norm(pts - (pts.min(0) + pts.max(0)) / 2, axis=1).max()
        )
        px, depth = cam.project(pts, w, h)
        assert np.all(depth > cam.near) and np.all(depth < cam.far)
        margin = 0.03 * min(w, h)
        assert np.all(px >= margin) and np.all(px[:, 0] <= w - margin)
        assert np.all(px[:, 1] <= h - margin)
        assert cam.yaw == yaw and cam.pitch == pitch
        # not absurdly small either: the cloud spans a good part of the view
        span = px.max(0) - px.min(0)
        assert max(span[0] / w, span[1] / h) > 0.35


def test_frame_rejects_empty_and_handles_single_point():
    cam = OrbitCamera()
    with pytest.raises(InputError):
        cam.frame(np.zeros((0, 3)))
    cam.frame([[1.0, 2.0, 3.0]])
    assert np.allclose(cam.pivot, (1, 2, 3)) and cam.distance > 0


def test_orbit_keeps_distance_and_pivot_and_clamps_pitch():
    cam = make_camera()
    pivot = cam.pivot.copy()
    for dx, dy in ((100, 0), (0, 50), (-300, 2000), (10, -5000)):
        cam.orbit(dx, dy)
        assert np.linalg.norm(cam.eye - cam.pivot) == pytest.approx(10.0)
        assert np.allclose(cam.pivot, pivot)
        assert abs(cam.pitch) <= PITCH_LIMIT
    cam.orbit(0, 1e6)
    assert cam.pitch == pytest.approx(PITCH_LIMIT)
    # still a valid view at the clamp
    assert np.all(np.isfinite(cam.view_matrix()))


def test_pan_keeps_point_under_cursor():
    cam = make_camera()
    cam.aspect = W / H
    right, up, _ = cam.basis()
    p = cam.pivot + 1.5 * right - 0.7 * up  # a point at pivot depth
    (x0, y0), _ = cam.project(p, W, H)[0][0], None
    dx, dy = 123.0, -47.0
    cam.pan(dx, dy, H)
    px, _ = cam.project(p, W, H)
    assert np.allclose(px[0], (x0 + dx, y0 + dy), atol=1e-6)


@pytest.mark.parametrize("steps", [1, 3, -2, 0.5])
def test_zoom_toward_cursor_keeps_point_under_cursor(steps):
    cam = make_camera(scene_radius=5.0)
    cx, cy = 900.0, 200.0
    ndc = screen_to_ndc(cx, cy, W, H)
    o, d = cam.ray(*ndc, aspect=W / H)
    p = o + d * (cam.distance / (d @ cam.basis()[2]))  # under the cursor at pivot depth
    d0 = cam.distance
    cam.zoom(steps, cursor_ndc=ndc, aspect=W / H)
    assert cam.distance == pytest.approx(d0 * cam.zoom_step**steps)
    px, _ = cam.project(p, W, H)
    assert np.allclose(px[0], (cx, cy), atol=1e-6)
    # a point somewhat off the pivot depth stays close
    q = p + 0.3 * cam.basis()[2]
    assert np.all(np.isfinite(cam.project(q, W, H)[0]))


def test_zoom_is_clamped_by_scene_radius():
    cam = make_camera(scene_radius=2.0)
    cam.zoom(1000)
    assert cam.distance == pytest.approx(2e-3)
    cam.zoom(-10000)
    assert cam.distance == pytest.approx(2e3)


def test_reset_restores_framing_with_three_quarter_front_view():
    pts = np.array([[0, 0, 0], [0, 30, 0], [5, 15, 2.0]])
    cam = OrbitCamera()
    cam.frame(pts, aspect=W / H)
    pivot, dist = cam.pivot.copy(), cam.distance
    cam.orbit(400, -100)
    cam.pan(50, 50, H)
    cam.zoom(4)
    cam.reset()
    assert np.allclose(cam.pivot, pivot) and cam.distance == pytest.approx(dist)
    # the eye is in front of the skeleton (+Z side), off to one side and above
    back = cam.back
    assert back[2] > 0.5 and abs(back[0]) > 0.2 and back[1] > 0.05


def test_near_far_scale_with_scene():
    for size in (1.8, 30.0, 100.0):
        cam = OrbitCamera()
        cam.frame(np.array([[0, 0, 0], [0, size, 0]]))
        assert cam.near < cam.distance - cam.scene_radius
        assert cam.far > cam.distance + 4 * cam.scene_radius
        assert cam.far / cam.near < 1e4


def test_bad_arguments():
    with pytest.raises(InputError):
        OrbitCamera(distance=-1)
    with pytest.raises(InputError):
        OrbitCamera(pivot=(0, 0))
    with pytest.raises(InputError):
        OrbitCamera(fov_y=math.pi)
    with pytest.raises(InputError):
        OrbitCamera().projection_matrix(0.0)
