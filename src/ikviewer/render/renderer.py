"""The moderngl scene renderer: bones, joints, target, effector ring, ground grid.

Static meshes are uploaded once; a frame writes one small instance buffer and issues at
most six draw calls: the backdrop (gradient, contact shadow, grid lines), the ray-cast
bones/joints/target (one instanced call), the effector-target link line and the effector
ring.
"""

from __future__ import annotations

from dataclasses import replace

import moderngl
import numpy as np

from ..core.camera import OrbitCamera
from .backdrop import Backdrop
from .meshes import unit_cube, unit_quad
from .resources import load_program
from .rows import content_items, grid_layout, instance_rows
from .scene import EFFECTOR_SCALE, Scene

# key light direction in camera space (x right, y up, z toward the viewer)
_KEY_CAM = np.array([-0.42, 0.55, 1.0]) / np.linalg.norm([-0.42, 0.55, 1.0])
_SKY = (0.30, 0.33, 0.38)
_GROUND = (0.09, 0.085, 0.08)
_KEY = (0.95, 0.93, 0.88)


def _thin_in_meshes(scene: Scene) -> Scene:
    """A robot's scene with its bones thin inside its meshes (else the scene itself)."""
    if scene.meshes is None:
        return scene
    return replace(scene, bone_radius=0.3 * scene.radius(), partner=None)


def _mat(m: np.ndarray) -> bytes:
    """(4, 4) numpy matrix to the column-major float32 bytes GLSL expects."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


class SceneRenderer:
    """Draws a :class:`Scene` seen by an :class:`OrbitCamera` with moderngl.

    ``ctx`` is any moderngl context (a window's or a standalone EGL one); the renderer
    owns its programs and buffers and frees them in :meth:`release`. Bones, joints and
    the target are ray-cast impostors (exact round surfaces, 12 proxy triangles each)
    drawn in one instanced call; the instance buffer is the only per-frame upload.
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.programs = {
            "bg": load_program(ctx, "background.vert", "background.frag"),
            "shape": load_program(ctx, "impostor.vert", "impostor.frag"),
            "ring": load_program(ctx, "ring.vert", "ring.frag"),
            "line": load_program(ctx, "line.vert", "line.frag"),
            "grid": load_program(ctx, "grid.vert", "grid.frag"),
            "shadow": load_program(ctx, "shadow.vert", "shadow.frag"),
        }
        prog = self.programs
        cube_v, cube_i = unit_cube()
        self._cube_vbo = ctx.buffer(cube_v.tobytes())
        self._cube_ibo = ctx.buffer(cube_i.tobytes())
        self._quad_vbo = ctx.buffer(unit_quad().tobytes())
        self._line_vbo = ctx.buffer(reserve=2 * 4 * 4, dynamic=True)
        self._inst = None
        self._last_rows: tuple[Scene, np.ndarray] | None = None
        self._shape_vao = None
        self._capacity = 0
        self._grow(128)
        self._ring_vao = ctx.vertex_array(prog["ring"], [(self._quad_vbo, "2f", "in_pos")])
        #: gradient, contact shadow and grid (backdrop.py)
        self.backdrop = Backdrop(ctx, prog, self._quad_vbo)
        self._line_vao = ctx.vertex_array(
            prog["line"], [(self._line_vbo, "3f 1f", "in_pos", "in_along")]
        )
        #: robots' meshes (robot_meshes.RobotMeshes) by id of the robot, made when drawn
        self._meshes: dict = {}

    def _grow(self, rows: int) -> None:
        if self._inst is not None:
            self._shape_vao.release()
            self._inst.release()
        self._capacity = rows
        self._inst = self.ctx.buffer(reserve=rows * 12 * 4, dynamic=True)
        self._shape_vao = self.ctx.vertex_array(
            self.programs["shape"],
            [
                (self._cube_vbo, "3f", "in_pos"),
                (self._inst, "3f 3f 2f 4f/i", "i_a", "i_b", "i_radius", "i_color"),
            ],
            index_buffer=self._cube_ibo,
            index_element_size=4,
        )

    # ------------------------------------------------------------ instances
    def instances(self, scene: Scene) -> np.ndarray:
        """The per-frame instance rows (N, 12) float32 for ``scene``: segment start (3),
        end (3), radii at start and end (2), sRGB colour (3), emissive (1); bones first,
        then one joint sphere per distinct end point, then the target ball."""
        last = self._last_rows
        if last is not None and last[0] is scene:
            return last[1]  # the same scene object again (drawn and measured in a frame)
        rows = instance_rows(_thin_in_meshes(scene))
        if scene.partner is not None:  # the second character's rows after the first's
            rows = np.concatenate([rows, instance_rows(_thin_in_meshes(scene.partner))])
        self._last_rows = (scene, rows)
        return rows

    # ---------------------------------------------------------------- frame
    def render(
        self,
        scene: Scene,
        camera: OrbitCamera,
        viewport: tuple[int, int, int, int] | None = None,
        framebuffer: moderngl.Framebuffer | None = None,
        clear: bool = True,
        region: tuple[int, int, int, int] | None = None,
    ) -> None:
        """Draw ``scene`` into ``framebuffer`` (default: the one bound now) inside
        ``viewport`` = (x, y, width, height) in framebuffer pixels, origin bottom-left
        (default: the framebuffer's whole viewport). The projection uses the viewport's
        aspect. With ``clear`` the viewport is cleared and the gradient drawn first.
        ``region`` (x, y, width, height), framebuffer pixels: only these pixels are
        cleared and drawn, the rest of the framebuffer is left as it was (the pixels
        inside come out the same as in a whole draw)."""
        fbo = framebuffer if framebuffer is not None else self.ctx.fbo
        if region is not None:
            rx, ry, rw, rh = (int(v) for v in region)
            if rw <= 0 or rh <= 0:
                return
            fbo.scissor = (rx, ry, rw, rh)
        try:
            self._render(scene, camera, viewport, fbo, clear, region)
        finally:
            if region is not None:
                fbo.scissor = None

    def _render(self, scene, camera, viewport, fbo, clear, region) -> None:
        ctx = self.ctx
        fbo.use()
        if viewport is None:
            viewport = tuple(fbo.viewport)
        x, y, w, h = (int(v) for v in viewport)
        if w <= 0 or h <= 0:
            return
        ctx.viewport = (x, y, w, h)
        pal = scene.palette
        vp_bytes = _mat(camera.view_projection(w / h))
        if clear and region is not None:
            # the gradient writes the far depth as it covers every pixel: no clear (a
            # clear of part of a framebuffer is a slow path on llvmpipe)
            grid = grid_layout(scene) if scene.show_grid else None
            self.backdrop.draw(pal, grid, camera, h, vp_bytes, write_depth=True)
        elif clear:
            fbo.clear(depth=1.0, viewport=(x, y, w, h))
            grid = grid_layout(scene) if scene.show_grid else None
            self.backdrop.draw(pal, grid, camera, h, vp_bytes)

        self._draw_shapes(scene, camera, vp_bytes)
        for part in (scene, scene.partner):
            if part is not None and part.meshes is not None:
                self._draw_meshes(part.meshes, camera, vp_bytes)
        self._draw_overlays(scene, camera, vp_bytes)

    def _draw_shapes(self, scene: Scene, camera: OrbitCamera, vp_bytes: bytes) -> None:
        """The opaque ray-cast bones, joints and ball: one instanced draw call."""
        ctx = self.ctx
        right, up, fwd = camera.basis()
        rows = self.instances(scene)
        if rows.shape[0] > self._capacity:
            self._grow(max(rows.shape[0], 2 * self._capacity))
        self._inst.write(rows.tobytes())
        light = _KEY_CAM[0] * right + _KEY_CAM[1] * up - _KEY_CAM[2] * fwd
        p = self.programs["shape"]
        p["u_view_proj"].write(vp_bytes)
        p["u_eye"].value = tuple(float(v) for v in camera.eye)
        p["u_light_dir"].value = tuple(float(v) for v in light)
        p["u_sky"].value = _SKY
        p["u_ground"].value = _GROUND
        p["u_key"].value = _KEY
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.disable(moderngl.BLEND)
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        ctx.depth_func = "<"
        self._shape_vao.render(moderngl.TRIANGLES, instances=rows.shape[0])
        ctx.disable(moderngl.CULL_FACE)

    def _draw_meshes(self, pose, camera: OrbitCamera, vp_bytes: bytes) -> None:
        """A robot's meshes (one draw call; the GL buffers made once per robot)."""
        from .robot_meshes import RobotMeshes

        meshes = self._meshes.get(id(pose.robot))
        if meshes is None or meshes.robot is not pose.robot:
            if len(self._meshes) >= 2:  # two robots in a scene at most: the oldest goes
                self._meshes.pop(next(iter(self._meshes))).release()
            meshes = self._meshes[id(pose.robot)] = RobotMeshes(self.ctx, pose.robot)
        right, up, fwd = camera.basis()
        light = _KEY_CAM[0] * right + _KEY_CAM[1] * up - _KEY_CAM[2] * fwd
        lights = {"u_light_dir": tuple(float(v) for v in light), "u_sky": _SKY}
        lights.update(u_ground=_GROUND, u_key=_KEY)
        meshes.draw(pose, vp_bytes, camera.eye, lights)

    def _draw_overlays(self, scene: Scene, camera: OrbitCamera, vp_bytes: bytes) -> None:
        """The blended link line and effector ring (no depth writes)."""
        ctx, prog, pal = self.ctx, self.programs, scene.palette
        right, up, _ = camera.basis()
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        ctx.depth_mask = False
        r = scene.radius()
        if scene.end_effector is not None and scene.target is not None:
            a = scene.ends[scene.end_effector]
            b = scene.target
            length = float(np.linalg.norm(b - a))
            self._line_vbo.write(np.array([*a, 0.0, *b, length], dtype=np.float32).tobytes())
            p = prog["line"]
            p["u_view_proj"].write(vp_bytes)
            p["u_color"].value = (*pal["link"], 0.8)
            p["u_dash"].value = max(r * 1.6, 1e-9)
            self._line_vao.render(moderngl.LINES, vertices=2)
        if scene.end_effector is not None:
            p = prog["ring"]
            p["u_view_proj"].write(vp_bytes)
            p["u_cam_right"].value = tuple(float(v) for v in right)
            p["u_cam_up"].value = tuple(float(v) for v in up)
            p["u_center"].value = tuple(float(v) for v in scene.ends[scene.end_effector])
            p["u_radius"].value = r * EFFECTOR_SCALE
            p["u_inner"].value = 0.74
            p["u_color"].value = (*pal["effector"], 1.0)
            self._ring_vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        ctx.depth_mask = True
        ctx.disable(moderngl.BLEND)

    def layout_key(self, scene: Scene) -> tuple:
        """What of ``scene`` the whole picture depends on (palette, grid layout): when it
        is the same for two scenes, they differ only within :meth:`content_spheres`."""
        pal = scene.palette
        colours = (pal["background_top"], pal["background_bottom"], pal["grid"])
        g = grid_layout(scene)[:6] if scene.show_grid else None
        return (colours, g)

    def content_items(self, scene: Scene) -> np.ndarray:
        """:func:`rows.content_items` of ``scene`` (its instance rows reused)."""
        return content_items(scene, self.instances(scene))

    def release(self) -> None:
        """Free the GL objects (the context itself is not touched)."""
        self.backdrop.release()
        for meshes in self._meshes.values():
            meshes.release()
        self._meshes.clear()
        for vao in (self._shape_vao, self._ring_vao, self._line_vao):
            vao.release()
        for obj in (self._inst, self._cube_vbo, self._cube_ibo, self._quad_vbo, self._line_vbo):
            obj.release()
        for p in self.programs.values():
            p.release()
