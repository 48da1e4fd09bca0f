"""The moderngl renderer on a real GL context (Mesa llvmpipe through EGL, no display).

Skipped, with the reason, only when no EGL OpenGL 3.3 context can be created at all.
Pixel checks find where to look with the camera's own ``project``.
"""

from __future__ import annotations

import numpy as np
import pytest

from ikviewer.core.camera import OrbitCamera
from ikviewer.errors import IkViewerError, InputError
from ikviewer.render import (
    DEFAULT_COLORS,
    Scene,
    SceneRenderer,
    render_offscreen,
    save_png,
    shader_dir,
)
from ikviewer.render.offscreen import egl_context
from ikviewer.render.scene import EFFECTOR_SCALE

W, H = 640, 360


@pytest.fixture(scope="module")
def ctx():
    try:
        return egl_context()
    except IkViewerError as exc:
        pytest.skip(f"no EGL OpenGL 3.3 context on this machine: {exc}")


def chain_scene(size: float, **kw) -> Scene:
    """A vertical chain of 4 bones from y=0 to y=size at x=z=0, bones 1 and 2 in the IK
    chain with the effector at the end of bone 2, the target off to the side."""
    ys = np.linspace(0.0, size, 5)
    starts = np.c_[np.zeros(4), ys[:-1], np.zeros(4)]
    ends = np.c_[np.zeros(4), ys[1:], np.zeros(4)]
    args = dict(chain=[1, 2], end_effector=2, target=(0.55 * size, 0.8 * size, 0.1 * size))
    args.update(kw)
    return Scene.from_positions(starts, ends, **args)


def framed(scene: Scene, w: int = W, h: int = H, yaw: float | None = None) -> OrbitCamera:
    cam = OrbitCamera()
    cam.frame(scene.points(), aspect=w / h)
    cam.reset()
    if yaw is not None:
        cam.yaw = yaw
    return cam


def pixel(img: np.ndarray, xy) -> np.ndarray:
    x, y = (int(v) for v in np.floor(xy))
    return img[y, x].astype(int)


def is_target(c) -> bool:
    r, g, b = c
    return r > 170 and r > 1.4 * g and g > 1.2 * b


def is_chain(c) -> bool:
    r, g, b = c
    return b > 130 and b > r + 50


def is_plain_bone(c) -> bool:
    return c.max() - c.min() < 45 and c.mean() > 100


def is_hovered(c) -> bool:
    r, g, b = c
    return r > 200 and g > 170 and r > b + 25


def test_shader_dir_is_found():
    d = shader_dir()
    assert (d / "impostor.frag").is_file() and (d / "lighting.glsl").is_file()


@pytest.mark.parametrize("size", [1.8, 30.0, 100.0])
def test_known_scene_pixels(ctx, size):
    scene = chain_scene(size)
    cam = framed(scene)
    img = render_offscreen(scene, cam, size=(W, H))
    assert img.shape == (H, W, 3) and img.dtype == np.uint8
    # the ball at its projected centre
    px, depth = cam.project(scene.target, W, H)
    bx, by = px[0]
    assert depth[0] > 0 and 0 <= bx < W and 0 <= by < H
    assert is_target(pixel(img, (bx, by))), pixel(img, (bx, by))
    # every bone midpoint inside the frame, in the chain or plain colour
    mids, _ = cam.project((scene.starts + scene.ends) / 2, W, H)
    assert np.all((mids > 0) & (mids < (W, H)))
    for i, m in enumerate(mids):
        c = pixel(img, m)
        if scene.chain_mask[i]:
            assert is_chain(c), (i, c)
        else:
            assert is_plain_bone(c), (i, c)
    # top corners: the background gradient (top rows are near the top colour)
    top = np.array(DEFAULT_COLORS["background_top"]) * 255
    for x in (1, W - 2):
        assert np.abs(img[1, x].astype(float) - top).max() < 20, img[1, x]
    # a bottom corner is dark background (possibly with faint grid), never geometry
    assert img[H - 2, 1].mean() < 90


def test_effector_ring_and_hovered_bone(ctx):
    size = 30.0
    scene = chain_scene(size, hovered=0)
    cam = framed(scene, yaw=0.0)
    img = render_offscreen(scene, cam, size=(W, H))
    right = cam.basis()[0]
    eff = scene.ends[2]
    ring_pt = eff + right * scene.radius() * EFFECTOR_SCALE * 0.87
    c = pixel(img, cam.project(ring_pt, W, H)[0][0])
    assert c[1] > c[0] + 60 and c[1] > c[2] + 20, c  # green ring
    m = cam.project((scene.starts[0] + scene.ends[0]) / 2, W, H)[0][0]
    assert is_hovered(pixel(img, m)), pixel(img, m)


def test_colour_overrides(ctx):
    scene = chain_scene(1.8, colors={"target": (0.1, 0.9, 0.1), "chain": (0.9, 0.1, 0.1)})
    cam = framed(scene)
    img = render_offscreen(scene, cam, size=(W, H))
    c = pixel(img, cam.project(scene.target, W, H)[0][0])
    assert c[1] > c[0] + 80 and c[1] > c[2] + 80, c
    c = pixel(img, cam.project((scene.starts[1] + scene.ends[1]) / 2, W, H)[0][0])
    assert c[0] > c[1] + 80, c
    with pytest.raises(InputError):
        chain_scene(1.8, colors={"nope": (1, 1, 1)})


def test_ball_occludes_and_depth_is_right(ctx):
    # the target placed right in front of bone 3's midpoint (toward the camera) hides it
    size = 30.0
    scene = chain_scene(size)
    cam = framed(scene)
    mid = (scene.starts[3] + scene.ends[3]) / 2
    front = Scene.from_positions(
        scene.starts, scene.ends, chain=[1, 2], target=mid + cam.back * size * 0.1
    )
    img = render_offscreen(front, cam, size=(W, H))
    assert is_target(pixel(img, cam.project(mid, W, H)[0][0]))
    behind = Scene.from_positions(
        scene.starts, scene.ends, chain=[1, 2], target=mid - cam.back * size * 0.1
    )
    img = render_offscreen(behind, cam, size=(W, H))
    assert is_plain_bone(pixel(img, cam.project(mid, W, H)[0][0]))


def test_render_into_given_framebuffer_and_viewport(ctx):
    renderer = SceneRenderer(ctx)
    try:
        fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer((W, H), 4)],
            depth_attachment=ctx.depth_renderbuffer((W, H)),
        )
        fbo.use()
        fbo.clear(1.0, 0.0, 1.0, 1.0)  # magenta everywhere
        scene = chain_scene(30.0)
        half = W // 2
        cam = framed(scene, half, H)
        renderer.render(scene, cam, viewport=(half, 0, half, H), framebuffer=fbo)
        data = fbo.read(components=3, alignment=1)
        img = np.frombuffer(data, np.uint8).reshape(H, W, 3)[::-1]
        assert np.all(img[:, : half - 1] == (255, 0, 255))  # left half untouched
        bx, by = cam.project(scene.target, half, H)[0][0]
        assert is_target(pixel(img, (bx + half, by)))
        # (not released: moderngl rebinds the last bound framebuffer on later creations,
        # and a released bound one leaves GL_INVALID_OPERATION for the next user)
    finally:
        renderer.release()


def test_instances_dedupe_joints_and_skip_zero_length_bones(ctx):
    scene = chain_scene(30.0)
    renderer = SceneRenderer(ctx)
    try:
        rows = renderer.instances(scene)
        assert rows.shape == (4 + 5 + 1, 12)  # 4 bones, 5 distinct joints, the ball
        # a zero-length root bone adds no tube, and no extra joint
        s = np.r_[[[0, 0, 0.0]], scene.starts]
        e = np.r_[[[0, 0, 0.0]], scene.ends]
        rows = renderer.instances(Scene.from_positions(s, e))
        assert rows.shape == (4 + 5, 12)
        # empty scene renders (background only)
        empty = Scene(np.zeros((0, 3)), np.zeros((0, 3)))
        assert renderer.instances(empty).shape == (0, 12)
        img = render_offscreen(empty, OrbitCamera(), size=(64, 48))
        assert img.shape == (48, 64, 3)
    finally:
        renderer.release()


def test_scene_validation():
    with pytest.raises(InputError):
        Scene(np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(InputError):
        Scene(np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(InputError):
        Scene.from_positions(np.zeros((3, 3)), np.ones((3, 3)), chain=[5])
    with pytest.raises(InputError):
        Scene(np.zeros((3, 3)), np.ones((3, 3)), hovered=3)
    with pytest.raises(InputError):
        Scene(np.zeros((1, 3)), np.ones((1, 3)), target=(0, np.nan, 0))
    sc = Scene.from_positions([[0, 0, 0]], [[0, 2, 0]], chain=np.array([True]))
    assert sc.chain_mask.tolist() == [True]
    assert sc.radius() == pytest.approx(0.022 * 2)
    assert sc.ground_height() < 0


def test_save_png_round_trip(ctx, tmp_path):
    from PIL import Image

    scene = chain_scene(1.8)
    img = render_offscreen(scene, framed(scene, 160, 90), size=(160, 90))
    path = save_png(img, tmp_path / "shot.png")
    back = np.asarray(Image.open(path).convert("RGB"))
    assert np.array_equal(back, img)
    with pytest.raises(InputError):
        save_png(np.zeros((4, 4), np.float32), tmp_path / "bad.png")


def test_cached_view_redraws_only_on_change_and_low_res_while_changing(ctx):
    from ikviewer.render.cached import CachedSceneView

    scene = chain_scene(30.0)
    cam = framed(scene)
    view = CachedSceneView(ctx, SceneRenderer(ctx), interactive_scale=0.5)
    out = ctx.framebuffer(color_attachments=[ctx.renderbuffer((W, H), 4)])

    def shot():
        data = out.read(viewport=(0, 0, W, H), components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(H, W, 3)[::-1]

    view.draw("a", lambda: scene, cam, (W, H), out)
    full = shot()
    view.draw("a", lambda: pytest.fail("an unchanged scene must not be rebuilt"), cam, (W, H), out)
    assert (view.draws, view.low_draws) == (1, 0)
    assert np.array_equal(shot(), full)
    view.draw("b", lambda: scene, cam, (W, H), out)  # changing: half resolution
    assert (view.draws, view.low_draws) == (2, 1)
    low = shot()
    assert not np.array_equal(low, full)
    assert np.abs(low.astype(int) - full.astype(int)).mean() < 8  # the same picture, softer
    view.draw("b", lambda: scene, cam, (W, H), out)  # still again: full resolution
    assert (view.draws, view.low_draws) == (3, 1)
    assert np.array_equal(shot(), full)
    view.release()


def _target_at(scene: Scene, target) -> Scene:
    return Scene.from_positions(
        scene.starts,
        scene.ends,
        chain=[1, 2],
        end_effector=2,
        target=target,
        grid_center=(0.0, 0.0),
        grid_size=30.0,
        shadow=(0.0, 0.0, 5.0),
    )


def _view_shot(out, w, h):
    data = out.read(viewport=(0, 0, w, h), components=3, alignment=1)
    return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1]


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_partial_redraw_of_moving_content_gives_the_same_image_as_a_whole_draw(ctx, scale):
    """The ball moves under a still camera: the view redraws and puts on screen only the
    rectangle that changed (at full resolution for a small change, in the low-resolution
    image while it keeps changing), and the screen ends up exactly as after drawing
    everything."""
    from ikviewer.render.cached import CachedSceneView

    w, h = 1280, 720
    base = chain_scene(30.0)
    t0 = np.array(base.target)
    scenes = [_target_at(base, t0 + [0.4 * k, 0.1 * k, 0.0]) for k in range(4)]
    cam = framed(scenes[0], w, h)
    out = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4)])
    view = CachedSceneView(ctx, SceneRenderer(ctx), interactive_scale=scale)
    view.screen_keeps_content = True  # the framebuffer keeps its pixels, like the window
    view.draw(0, lambda: scenes[0], cam, (w, h), out, visible_width=900, view_key="v")
    view.draw(1, lambda: scenes[1], cam, (w, h), out, visible_width=900, view_key="v")
    vk = "v"
    if scale < 1.0:  # get the view into its low-resolution mode first (a view change)
        vk = "v2"
        view.draw("x", lambda: scenes[1], cam, (w, h), out, visible_width=900, view_key=vk)
    for k in (2, 3):
        view.draw(k, lambda k=k: scenes[k], cam, (w, h), out, visible_width=900, view_key=vk)
        assert 0 < view.presented_pixels < 0.25 * 900 * h  # only the ball's surroundings
    assert view.partial_draws >= 2
    got = _view_shot(out, w, h)[:, :900]

    # the same last picture from scratch, drawn whole at the same resolution
    ref_view = CachedSceneView(ctx, SceneRenderer(ctx), interactive_scale=scale)
    ref = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4)])
    ref_view.draw(0, lambda: scenes[0], cam, (w, h), ref, visible_width=900, view_key="a")
    if scale < 1.0:
        ref_view.draw(3, lambda: scenes[3], cam, (w, h), ref, visible_width=900, view_key="b")
        assert ref_view.low_draws == 1
    else:
        ref_view.draw(3, lambda: scenes[3], cam, (w, h), ref, visible_width=900, view_key="a")
    want = _view_shot(ref, w, h)[:, :900]
    assert np.array_equal(got, want)
    # and the ball did move: the first picture differs
    view.invalidate()
    view.draw(0, lambda: scenes[0], cam, (w, h), out, visible_width=900, view_key="v")
    assert not np.array_equal(_view_shot(out, w, h)[:, :900], want)
    for v in (view, ref_view):
        v.release()


def test_gui_covered_rectangles_are_put_back_on_screen(ctx):
    """Pixels a GUI window blended over the scene last frame are restored from the cached
    image, so that window does not build up over frames; the rest is left alone."""
    from ikviewer.render.cached import CachedSceneView

    scene = chain_scene(30.0)
    cam = framed(scene)
    out = ctx.framebuffer(color_attachments=[ctx.renderbuffer((W, H), 4)])
    view = CachedSceneView(ctx, SceneRenderer(ctx))
    view.screen_keeps_content = True
    view.draw("a", lambda: scene, cam, (W, H), out, view_key="v")
    clean = _view_shot(out, W, H).copy()
    out.use()
    out.clear(1.0, 0.0, 1.0, 1.0, viewport=(10, 10, 50, 40))  # a "window" over the scene
    out.clear(1.0, 0.0, 1.0, 1.0, viewport=(300, 200, 20, 20))  # pixels nobody reported
    view.draw(
        "a", lambda: pytest.fail("nothing changed"), cam, (W, H), out, covered=[(10, 10, 60, 50)]
    )
    img = _view_shot(out, W, H)
    assert np.array_equal(img[H - 50 : H - 10, 10:60], clean[H - 50 : H - 10, 10:60])
    assert (img[H - 210, 310] == [255, 0, 255]).all()  # outside any rectangle: untouched
    assert view.presented_pixels == 50 * 40
    view.release()


def test_rectangles_to_put_on_screen_merge_only_where_that_adds_few_pixels():
    from ikviewer.render.cached import _merge

    # two overlapping views of the same window: one rectangle
    assert _merge([(10, 10, 110, 60), (12, 8, 112, 58)]) == [(10, 8, 112, 60)]
    # a thin strip along the panel crossing the menu bar: kept apart, not a whole-view box
    strip, bar = (900, 0, 906, 720), (0, 696, 906, 720)
    assert sorted(_merge([strip, bar])) == sorted([strip, bar])
    # apart stays apart
    assert len(_merge([(0, 0, 10, 10), (20, 20, 30, 30)])) == 2
