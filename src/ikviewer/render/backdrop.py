"""The backdrop behind the bones: the background gradient, the contact shadow and the
ground grid."""

from __future__ import annotations

import math

import moderngl

from ..core.camera import OrbitCamera
from .meshes import grid_lines
from .rows import MINOR_FADE


class Backdrop:
    """Draws the backdrop with the renderer's ``programs`` ("bg", "shadow", "grid") and
    its unit quad buffer."""

    def __init__(self, ctx: moderngl.Context, programs: dict, quad_vbo) -> None:
        self.ctx = ctx
        self.programs = programs
        self._bg_vao = ctx.vertex_array(programs["bg"], [])
        self._shadow_vao = ctx.vertex_array(programs["shadow"], [(quad_vbo, "2f", "in_pos")])
        self._grid_key = None
        self._grid_vbo = None
        self._grid_vao = None
        self._grid_count = 0

    def draw(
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
        for vao in (self._bg_vao, self._shadow_vao):
            vao.release()
        if self._grid_vbo is not None:
            self._grid_vao.release()
            self._grid_vbo.release()
