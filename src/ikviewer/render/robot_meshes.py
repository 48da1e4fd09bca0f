"""Robots drawn with their meshes: one vertex buffer per robot, one draw call a frame.

:func:`robot_geometry` gathers every geom of a robot into triangles in its body's frame
(STL meshes as the description names them, once each; capsules, cylinders, spheres and
boxes as tessellated shapes; a capsule along the body where a mesh file is missing or
unreadable). :class:`RobotMeshes` uploads them once and draws them each frame from the
bodies' world frames (a small float texture), lit like the bones.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..core.robot import Robot, RobotGeom
from ..core.stl import load_stl
from ..errors import IkViewerError
from .meshes import unit_cube
from .resources import load_program
from .robot_pose import RobotPose

#: radius of the stand-in capsule of a body whose mesh is missing, metres
MISSING_RADIUS = 0.025


def _sphere_grid(n_around: int = 16, n_up: int = 9) -> tuple[np.ndarray, np.ndarray]:
    """Unit-sphere points (n_up + 1, n_around, 3) on a latitude grid and its triangles."""
    th = np.linspace(0.0, np.pi, n_up + 1)[:, None]
    ph = np.linspace(0.0, 2 * np.pi, n_around, endpoint=False)[None, :]
    pts = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th) + 0 * ph], axis=-1)
    i, j = np.meshgrid(np.arange(n_up), np.arange(n_around), indexing="ij")
    a = i * n_around + j
    b = i * n_around + (j + 1) % n_around
    c, d = a + n_around, b + n_around
    tris = np.concatenate([np.stack([a, c, b], -1), np.stack([b, c, d], -1)]).reshape(-1, 3)
    return pts, tris


def shape_triangles(kind: str, size: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3, 3) triangles and (T, 3, 3) corner normals of a primitive centred at the
    origin along z: capsule/cylinder (radius, half-length), sphere (radius), box (halves)."""
    if kind == "box":
        v, idx = unit_cube()
        tri = (v.astype(np.float64) * size)[idx.reshape(-1, 3)]
        return tri, _flat_normals(tri)
    pts, tris = _sphere_grid()
    n = pts.copy()
    if kind == "sphere":
        p = pts * size[0]
    else:
        r, half = size[0], size[1]
        p = pts * r
        p[..., 2] += np.where(pts[..., 2] >= 0, half, -half)
        if kind == "cylinder":
            p[..., 2] = np.clip(p[..., 2], -half, half)
    flat_p, flat_n = p.reshape(-1, 3), n.reshape(-1, 3)
    return flat_p[tris], flat_n[tris]


def _mesh_triangles(path: str, cache: dict) -> np.ndarray | None:
    if path not in cache:
        try:
            cache[path] = load_stl(path)
        except IkViewerError:
            cache[path] = None
    return cache[path]


def _flat_normals(tri: np.ndarray) -> np.ndarray:
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(ln > 0, n / np.where(ln > 0, ln, 1.0), [0.0, 0.0, 1.0])
    return np.repeat(n[:, None, :], 3, axis=1)


def _stand_in(robot: Robot, body: int) -> tuple[np.ndarray, np.ndarray]:
    """A capsule from the body's origin to its frame bone's end (a sphere for a leaf)."""
    local = robot.exit_point(body)
    half = 0.5 * float(np.linalg.norm(local))
    tri, nrm = shape_triangles("capsule", np.array([MISSING_RADIUS, half, 0.0]))
    if half > 0:
        from ..core.rotations import vector_turn

        turn = vector_turn([0.0, 0.0, 1.0], local / (2 * half))
        tri, nrm = tri @ turn.T + 0.5 * local, nrm @ turn.T
    return tri, nrm


def robot_geometry(robot: Robot) -> np.ndarray:
    """(V, 10) float32 vertex rows: body-frame position (3), normal (3), body index (1),
    sRGB colour (3); three rows a triangle. Geoms repeated on a body (MJCF's visual and
    collision copies of one mesh) are kept once."""
    cache: dict = {}
    parts = []
    for b, body in enumerate(robot.tree.bodies):
        seen = set()
        for g in body.geoms:
            key = (g.kind, g.mesh, g.pos.tobytes(), g.rot.tobytes(), g.size.tobytes())
            if key in seen:
                continue
            seen.add(key)
            tri_nrm = _geom_triangles(robot, b, g, cache)
            if tri_nrm is None:
                continue
            tri, nrm = tri_nrm
            rows = np.empty((tri.shape[0] * 3, 10), dtype=np.float32)
            rows[:, 0:3] = tri.reshape(-1, 3)
            rows[:, 3:6] = nrm.reshape(-1, 3)
            rows[:, 6] = b
            rows[:, 7:10] = g.rgba[:3]
            parts.append(rows)
    if not parts:
        return np.zeros((0, 10), dtype=np.float32)
    return np.concatenate(parts)


def _geom_triangles(robot: Robot, b: int, g: RobotGeom, cache: dict):
    if g.kind == "mesh":
        tri = _mesh_triangles(g.mesh, cache) if g.mesh else None
        if tri is None:
            return _stand_in(robot, b)
        tri = tri.astype(np.float64) * g.scale
        nrm = _flat_normals(tri)
    else:
        tri, nrm = shape_triangles(g.kind, g.size)
    return tri @ g.rot.T + g.pos, nrm @ g.rot.T


class RobotMeshes:
    """The GL side: one robot's vertex buffer, its frame texture and the mesh program."""

    def __init__(self, ctx: moderngl.Context, robot: Robot) -> None:
        self.ctx = ctx
        self.robot = robot
        self.program = load_program(ctx, "mesh.vert", "mesh.frag")
        rows = robot_geometry(robot)
        self.vertices = rows.shape[0]
        self._vbo = ctx.buffer(rows.tobytes() if self.vertices else b"\0" * 40)
        self._vao = ctx.vertex_array(
            self.program,
            [(self._vbo, "3f 3f 1f 3f", "in_pos", "in_normal", "in_body", "in_color")],
        )
        n = len(robot.body_names)
        self._frames = ctx.texture((3, n), 4, dtype="f4")
        self._frames.filter = (moderngl.NEAREST, moderngl.NEAREST)

    def draw(self, pose: RobotPose, vp_bytes: bytes, eye, lights: dict) -> None:
        """Draw the robot at ``pose`` (depth-tested, into the bound framebuffer)."""
        if not self.vertices:
            return
        n = pose.rotations.shape[0]
        frames = np.zeros((n, 3, 4), dtype=np.float32)
        frames[:, :, :3] = pose.rotations * pose.scale
        frames[:, :, 3] = pose.origins
        self._frames.write(frames.tobytes())
        p = self.program
        p["u_view_proj"].write(vp_bytes)
        p["u_eye"].value = tuple(float(v) for v in eye)
        for k, v in lights.items():
            p[k].value = v
        self._frames.use(location=0)
        p["u_frames"].value = 0
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        self._vao.render(moderngl.TRIANGLES)

    def release(self) -> None:
        """Free the GL objects."""
        for obj in (self._vao, self._vbo, self._frames, self.program):
            obj.release()
