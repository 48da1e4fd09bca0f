"""The moderngl scene renderer: bones, joints, target, effector ring, ground grid.

Static meshes are uploaded once; a frame writes one small instance buffer and issues at
most six draw calls: the backdrop (gradient, contact shadow, grid lines; copied from a
cache while the camera is still), the ray-cast bones/joints/target (one instanced
call), the effector-target link line and the effector ring.
"""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ..core.camera import OrbitCamera
from .meshes import grid_lines, unit_cube, unit_quad
from .resources import load_program
from .scene import EFFECTOR_SCALE, JOINT_SCALE, TAPER, TARGET_SCALE, Scene

# key light direction in camera space (x right, y up, z toward the viewer)
_KEY_CAM = np.array([-0.42, 0.55, 1.0]) / np.linalg.norm([-0.42, 0.55, 1.0])
_SKY = (0.30, 0.33, 0.38)
_GROUND = (0.09, 0.085, 0.08)
_KEY = (0.95, 0.93, 0.88)


#: Minor grid lines fade out by this fraction of the grid radius (major lines by 1).
MINOR_FADE = 0.6
#: Radius of the ground grid in skeleton sizes.
GRID_RADIUS = 2.2


def nice_step(x: float) -> float:
    """The 1-2-5 series number (..., 0.1, 0.2, 0.5, 1, 2, 5, 10, ...) nearest ``x`` > 0
    in log scale: grid spacings that read well at any skeleton size."""
    e = math.floor(math.log10(x))
    m = x / 10.0**e
    best = min((1.0, 2.0, 5.0, 10.0), key=lambda c: abs(math.log(m / c)))
    return best * 10.0**e


def _mat(m: np.ndarray) -> bytes:
    """(4, 4) numpy matrix to the column-major float32 bytes GLSL expects."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


#: viewports smaller than this draw their backdrop instead of copying a cached one
BACKDROP_CACHE_MIN_PIXELS = 500_000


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
        self._bg_vao = ctx.vertex_array(prog["bg"], [])
        self._ring_vao = ctx.vertex_array(prog["ring"], [(self._quad_vbo, "2f", "in_pos")])
        self._shadow_vao = ctx.vertex_array(prog["shadow"], [(self._quad_vbo, "2f", "in_pos")])
        self._grid_key = None
        self._grid_vbo = None
        self._grid_vao = None
        self._grid_count = 0
        #: copy the backdrop from a cache when camera and grid repeat (see _backdrop)
        self.cache_backdrop = True
        self._bd_fbo = None
        self._bd_key = None
        self._bd_pending = None
        self._line_vao = ctx.vertex_array(
            prog["line"], [(self._line_vbo, "3f 1f", "in_pos", "in_along")]
        )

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
        rows = self._instances(scene)
        self._last_rows = (scene, rows)
        return rows

    def _instances(self, scene: Scene) -> np.ndarray:
        pal = scene.palette
        b = scene.starts.shape[0]
        r = scene.radius()
        # highlight priority: 0 plain, 1 chain, 2 hovered, 3 selected
        prio = scene.chain_mask.astype(np.int8)
        if scene.hovered is not None:
            prio[scene.hovered] = 2
        if scene.selected is not None:
            prio[scene.selected] = 3
        emissive = np.where(prio >= 2, 0.22, 0.0)

        lengths = np.sqrt(((scene.ends - scene.starts) ** 2).sum(axis=1))
        real = np.flatnonzero(lengths > 1e-6 * r)  # zero-length bones: only a joint
        nb = real.size

        # joint spheres at bone end points, one per distinct position, coloured by the
        # highest-priority bone touching it
        pts = np.concatenate([scene.starts, scene.ends])
        jp = np.concatenate([prio, prio])
        order = np.argsort(-jp, kind="stable")
        key = np.round(pts[order] / (0.05 * r)).astype(np.int64)
        _, first = np.unique(key, axis=0, return_index=True)
        keep = order[first]
        nj = keep.size
        n = nb + nj + (scene.target is not None)
        rows = np.empty((n, 12), dtype=np.float32)

        bone_rgb = np.empty((b, 3))
        joint_rgb = np.empty((2 * b, 3))
        if scene.bone_colors is not None:
            bone_rgb[:] = scene.bone_colors
            joint_rgb[:] = np.concatenate([scene.bone_colors, scene.bone_colors])
        else:
            bone_rgb[:] = pal["bone"]
            bone_rgb[prio == 1] = pal["chain"]
            joint_rgb[:] = pal["joint"]
            joint_rgb[jp == 1] = pal["chain_joint"]
        for level, name in ((2, "hovered"), (3, "selected")):
            bone_rgb[prio == level] = pal[name]
            joint_rgb[jp == level] = pal[name]

        rows[:nb, 0:3] = scene.starts[real]
        rows[:nb, 3:6] = scene.ends[real]
        rows[:nb, 6] = r
        rows[:nb, 7] = r * TAPER
        rows[:nb, 8:11] = bone_rgb[real]
        rows[:nb, 11] = emissive[real]

        j = slice(nb, nb + nj)
        rows[j, 0:3] = pts[keep]
        rows[j, 3:6] = pts[keep]
        rows[j, 6:8] = r * JOINT_SCALE
        rows[j, 8:11] = joint_rgb[keep]
        rows[j, 11] = np.where(jp[keep] >= 2, 0.22, 0.0)
        if scene.target is not None:
            rows[-1, 0:3] = scene.target
            rows[-1, 3:6] = scene.target
            rows[-1, 6:8] = r * TARGET_SCALE
            rows[-1, 8:11] = pal["target"]
            rows[-1, 11] = 0.45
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
        right, up, fwd = camera.basis()
        eye = tuple(float(v) for v in camera.eye)
        prog = self.programs

        if clear and region is not None:
            # the gradient writes the far depth as it covers every pixel: no clear (a
            # clear of part of a framebuffer is a slow path on llvmpipe)
            grid = self._grid_params(scene) if scene.show_grid else None
            self._draw_backdrop(pal, grid, camera, h, vp_bytes, write_depth=True)
        elif clear:
            fbo.clear(depth=1.0, viewport=(x, y, w, h))
            self._backdrop(scene, camera, fbo, (x, y, w, h), vp_bytes)

        # opaque ray-cast shapes: one draw call
        rows = self.instances(scene)
        if rows.shape[0] > self._capacity:
            self._grow(max(rows.shape[0], 2 * self._capacity))
        self._inst.write(rows.tobytes())
        light = _KEY_CAM[0] * right + _KEY_CAM[1] * up - _KEY_CAM[2] * fwd
        p = prog["shape"]
        p["u_view_proj"].write(vp_bytes)
        p["u_eye"].value = eye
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

        # blended overlays: link line, effector ring (no depth writes)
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

    def _grid_params(self, scene: Scene) -> tuple:
        """Ground grid layout (file units): ``(height, center_x, center_z, extent, minor,
        major, shadow_radius, shadow_x, shadow_z)``: the plane under the skeleton, centre
        and fade radius of the grid, 1-2-5 line spacing tied to the skeleton size (or
        the scene's ``grid_center``/``grid_size``), and the contact shadow under the pose
        (or ``shadow``). Continuous values are rounded to 1 % of a major cell so that small
        pose changes (an IK drag) keep the grid, and the cached backdrop, unchanged."""
        size = scene.grid_size if scene.grid_size else scene.size()
        if scene.starts.shape[0]:
            pts = np.concatenate([scene.starts, scene.ends])
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            center = 0.5 * (lo + hi)
            foot = max(float(hi[0] - lo[0]), float(hi[2] - lo[2]))
        else:
            center, foot = np.zeros(3), size
        gx, gz = scene.grid_center if scene.grid_center is not None else (center[0], center[2])
        if scene.shadow is not None:
            shx, shz, shr = (float(v) for v in scene.shadow)
        else:
            shx, shz, shr = float(center[0]), float(center[2]), max(0.45 * foot, 0.16 * size)
        minor = nice_step(size / 6.0)
        major = 5.0 * minor
        q = 0.01 * major

        def snap(v: float) -> float:
            return round(v / q) * q

        return (
            snap(scene.ground_height()),
            snap(float(gx)),
            snap(float(gz)),
            major * math.ceil(GRID_RADIUS * size / major),
            minor,
            major,
            snap(shr),
            snap(shx),
            snap(shz),
        )

    def layout_key(self, scene: Scene) -> tuple:
        """What of ``scene`` the whole picture depends on (palette, grid layout): when it
        is the same for two scenes, they differ only within :meth:`content_spheres`."""
        pal = scene.palette
        colours = (pal["background_top"], pal["background_bottom"], pal["grid"])
        g = self._grid_params(scene)[:6] if scene.show_grid else None
        return (colours, g)

    def content_items(self, scene: Scene) -> np.ndarray:
        """Everything drawn for ``scene`` apart from the backdrop, one row per item:
        (K, 11) float64 ``[ax, ay, az, bx, by, bz, r, look (4)]``. The item lies within
        the spheres of radius ``r`` (file units) around ``a`` and ``b``; ``look`` holds
        what else decides its pixels (colour). Items are the bones, joints and target
        (the instance rows), the effector ring, the link line and the contact shadow
        (two rows, opposite corners of its ground quad, ``r`` 0). Two scenes with the
        same :meth:`layout_key` differ in their pictures only where rows differ."""
        rows = self.instances(scene).astype(np.float64)
        out = [
            np.concatenate(
                [rows[:, 0:6], np.maximum(rows[:, 6], rows[:, 7])[:, None], rows[:, 8:12]],
                axis=1,
            )
        ]
        r = scene.radius()
        pal = scene.palette
        if scene.end_effector is not None:
            e = scene.ends[scene.end_effector]
            out.append(np.array([[*e, *e, r * EFFECTOR_SCALE, *pal["effector"], 1.0]]))
            if scene.target is not None:
                out.append(np.array([[*e, *scene.target, 0.0, *pal["link"], 2.0]]))
        if scene.show_grid:
            # the shadow fades to nothing at the circle inscribed in its quad (1.6 x its
            # radius): eight points on a slightly larger circle bound it
            height, _, _, _, _, _, sr, cx, cz = self._grid_params(scene)
            e = sr * 1.6 * 1.02 / math.cos(math.pi / 8)
            a = np.arange(8) * (math.pi / 4)
            ring = np.stack([cx + e * np.cos(a), np.full(8, height), cz + e * np.sin(a)], axis=1)
            look = np.zeros((4, 4))
            look[:, 3] = 3.0
            out.append(np.concatenate([ring[:4], ring[4:], np.zeros((4, 1)), look], axis=1))
        return np.concatenate(out)

    def _backdrop(self, scene: Scene, camera: OrbitCamera, fbo, viewport, vp_bytes) -> None:
        """Gradient, contact shadow and grid lines, everything behind the bones.

        The backdrop only depends on the camera, the viewport and the (rounded) grid
        layout, so when they repeat (the camera is still while the user drags the
        target) it is copied from a cached image instead of redrawn: on software GL a
        copy costs a third of drawing it. It is cached on the second identical frame
        in a row, so a moving camera pays nothing extra. Viewports not at the
        framebuffer's origin are always drawn directly."""
        ctx = self.ctx
        x, y, w, h = viewport
        pal = scene.palette
        grid = self._grid_params(scene) if scene.show_grid else None
        key = None
        # below about half a megapixel drawing beats the copy (a blit flushes llvmpipe)
        if self.cache_backdrop and x == 0 and y == 0 and w * h >= BACKDROP_CACHE_MIN_PIXELS:
            colours = (pal["background_top"], pal["background_bottom"], pal["grid"])
            key = (w, h, vp_bytes, colours, grid)
        if key is not None and key in (self._bd_key, self._bd_pending):
            _ = ctx.error  # drop an error left pending by someone else
        if key is not None and key == self._bd_key:
            ctx.copy_framebuffer(fbo, self._bd_fbo)
            if ctx.error == "GL_NO_ERROR":
                return
            self.cache_backdrop = False  # e.g. a multisampled target: draw from now on
            self._bd_key = None
        if key is not None and key == self._bd_pending:
            if self._bd_fbo is None or self._bd_fbo.size != (w, h):
                if self._bd_fbo is not None:
                    self._bd_fbo.release()
                self._bd_fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4)])
            self._bd_fbo.use()
            ctx.viewport = (0, 0, w, h)
            self._draw_backdrop(pal, grid, camera, h, vp_bytes)
            fbo.use()
            ctx.viewport = (x, y, w, h)
            self._bd_key = key
            ctx.copy_framebuffer(fbo, self._bd_fbo)
            if ctx.error == "GL_NO_ERROR":
                return
            self.cache_backdrop = False
            self._bd_key = None
        self._bd_pending = key
        self._draw_backdrop(pal, grid, camera, h, vp_bytes)

    def _draw_backdrop(
        self, pal: dict, grid, camera: OrbitCamera, h: int, vp_bytes, write_depth: bool = False
    ) -> None:
        ctx = self.ctx
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        bg = self.programs["bg"]
        bg["u_top"].value = pal["background_top"]
        bg["u_bottom"].value = pal["background_bottom"]
        if write_depth:
            # the gradient sits at the far plane: drawn with the depth test passing
            # always, it sets the depth buffer as a clear would
            ctx.enable(moderngl.DEPTH_TEST)
            ctx.depth_func = "1"
            ctx.depth_mask = True
        self._bg_vao.render(moderngl.TRIANGLES, vertices=3)
        if write_depth:
            ctx.depth_func = "<"
            ctx.disable(moderngl.DEPTH_TEST)
        if grid is not None:
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self._draw_shadow(grid, vp_bytes)
            self._draw_grid(grid, camera, h, vp_bytes, pal["grid"])
            ctx.disable(moderngl.BLEND)

    def _draw_shadow(self, g: tuple, vp_bytes: bytes) -> None:
        height, _, _, _, _, _, shadow_radius, cx, cz = g
        p = self.programs["shadow"]
        p["u_view_proj"].write(vp_bytes)
        p["u_center"].value = (cx, cz)
        p["u_radius"].value = shadow_radius
        p["u_height"].value = height
        p["u_strength"].value = 0.38
        self._shadow_vao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    def _draw_grid(
        self, g: tuple, camera: OrbitCamera, height_px: int, vp_bytes: bytes, color
    ) -> None:
        height, cx, cz, extent, minor, major = g[:6]
        # the line geometry only changes when the grid moves by a major cell or rescales
        snap = (round(cx / major), round(cz / major))
        key = (snap, extent, minor)
        if key != self._grid_key:
            lines = grid_lines(
                (snap[0] * major, snap[1] * major),
                extent + major,
                minor,
                minor_radius=MINOR_FADE * extent + major,
            )
            if self._grid_vbo is not None:
                self._grid_vao.release()
                self._grid_vbo.release()
            self._grid_vbo = self.ctx.buffer(lines.tobytes())
            self._grid_vao = self.ctx.vertex_array(
                self.programs["grid"], [(self._grid_vbo, "3f 1f", "in_pos", "in_kind")]
            )
            self._grid_count = lines.shape[0]
            self._grid_key = key
        p = self.programs["grid"]
        p["u_view_proj"].write(vp_bytes)
        p["u_height"].value = height
        p["u_color"].value = color
        p["u_center"].value = (cx, cz)
        p["u_extent"].value = extent
        p["u_eye"].value = tuple(float(v) for v in camera.eye)
        p["u_forward"].value = tuple(float(v) for v in camera.basis()[2])
        p["u_px_per_unit"].value = height_px / (2.0 * math.tan(camera.fov_y / 2.0))
        p["u_minor"].value = minor
        p["u_minor_fade"].value = MINOR_FADE
        self._grid_vao.render(moderngl.LINES, vertices=self._grid_count)

    def release(self) -> None:
        """Free the GL objects (the context itself is not touched)."""
        vaos = (self._shape_vao, self._bg_vao, self._ring_vao, self._line_vao, self._shadow_vao)
        for vao in vaos:
            vao.release()
        for obj in (self._inst, self._cube_vbo, self._cube_ibo, self._quad_vbo, self._line_vbo):
            obj.release()
        if self._grid_vbo is not None:
            self._grid_vao.release()
            self._grid_vbo.release()
        if self._bd_fbo is not None:
            self._bd_fbo.release()
        for p in self.programs.values():
            p.release()
