"""What the renderer draws of a scene, as numbers (pure numpy): the instance rows of the
ray-cast shapes, the ground grid's layout, the content items a cached view compares."""

from __future__ import annotations

import math

import numpy as np

from .scene import EFFECTOR_SCALE, JOINT_SCALE, TAPER, TARGET_SCALE, Scene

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


def instance_rows(scene: Scene) -> np.ndarray:
    """The per-frame instance rows (N, 12) float32 for ``scene``: segment start (3),
    end (3), radii at start and end (2), sRGB colour (3), emissive (1); bones first,
    then one joint sphere per distinct end point, then the target ball, then the
    scene's ``markers``."""
    pal = scene.palette
    r = scene.radius()
    # highlight priority: 0 plain, 1 chain, 2 hovered
    prio = scene.chain_mask.astype(np.int8)
    if scene.hovered is not None:
        prio[scene.hovered] = 2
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
    n = nb + nj + (scene.target is not None) + _ghost_count(scene)
    rows = np.empty((n, 12), dtype=np.float32)

    bone_rgb, joint_rgb = _colours(pal, prio, jp)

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
    if scene.ghost is not None:
        rows = _with_ghost(rows, scene, nb + nj, r)
    if scene.target is not None:
        rows[-1, 0:3] = scene.target
        rows[-1, 3:6] = scene.target
        rows[-1, 6:8] = r * TARGET_SCALE
        rows[-1, 8:11] = pal["target"]
        rows[-1, 11] = 0.45
    if scene.markers is not None and scene.markers.shape[0]:
        rows = np.concatenate([rows, scene.markers.astype(np.float32)])
    return rows


def grid_layout(scene: Scene) -> tuple:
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


def content_items(scene: Scene, rows: np.ndarray) -> np.ndarray:
    """Everything drawn for ``scene`` apart from the backdrop, one row per item:
    (K, 11) float64 ``[ax, ay, az, bx, by, bz, r, look (4)]``. The item lies within
    the spheres of radius ``r`` (file units) around ``a`` and ``b``; ``look`` holds
    what else decides its pixels (colour). Items are the bones, joints and target
    (the instance rows), the effector ring, the link line and the contact shadow
    (two rows, opposite corners of its ground quad, ``r`` 0), and a robot's bodies (a
    sphere of :data:`MESH_REACH` x its size around each body's origin; ``look``: part of
    its rotation). The partner's rows come with the instance rows. Two scenes with the
    same ``SceneRenderer.layout_key`` differ in their pictures only where rows differ."""
    rows = rows.astype(np.float64)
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
    for part in (scene, scene.partner):
        if part is not None and part.meshes is not None:
            out.append(_mesh_items(part))
    if scene.show_grid:
        # the shadow fades to nothing at the circle inscribed in its quad (1.6 x its
        # radius): eight points on a slightly larger circle bound it
        height, _, _, _, _, _, sr, cx, cz = grid_layout(scene)
        e = sr * 1.6 * 1.02 / math.cos(math.pi / 8)
        a = np.arange(8) * (math.pi / 4)
        ring = np.stack([cx + e * np.cos(a), np.full(8, height), cz + e * np.sin(a)], axis=1)
        look = np.zeros((4, 4))
        look[:, 3] = 3.0
        out.append(np.concatenate([ring[:4], ring[4:], np.zeros((4, 1)), look], axis=1))
    return np.concatenate(out)


#: how far a robot's meshes reach from a body's origin, in the robot's sizes
MESH_REACH = 0.2


def _mesh_items(scene: Scene) -> np.ndarray:
    """Content items of a robot's meshes (see :func:`content_items`)."""
    pose = scene.meshes
    o = np.asarray(pose.origins, dtype=np.float64).reshape(-1, 3)
    rot = np.asarray(pose.rotations, dtype=np.float64).reshape(-1, 9)
    r = np.full((o.shape[0], 1), MESH_REACH * scene.size())
    return np.concatenate([o, o, r, rot[:, [0, 4, 8, 1]]], axis=1)


def _colours(pal: dict, prio: np.ndarray, jp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(bone (B, 3), joint (2B, 3)) sRGB colours by highlight priority."""
    looks = (("bone", "joint"), ("chain", "chain_joint"), ("hovered", "hovered"))
    bone = np.asarray([pal[looks[p][0]] for p in prio], dtype=np.float64).reshape(-1, 3)
    joint = np.asarray([pal[looks[p][1]] for p in jp], dtype=np.float64).reshape(-1, 3)
    return bone, joint


#: a ghost bone's radius, in bone radii
GHOST_SCALE = 0.55


def _ghost_count(scene: Scene) -> int:
    return 0 if scene.ghost is None else int(scene.ghost[0].shape[0])


def _with_ghost(rows: np.ndarray, scene: Scene, at: int, r: float) -> np.ndarray:
    """Fill rows ``at..`` with the ghost's bones: thin capsules in the ghost colour (a
    zero-length bone is a small sphere)."""
    gs, ge = scene.ghost
    g = slice(at, at + gs.shape[0])
    rows[g, 0:3] = gs
    rows[g, 3:6] = ge
    rows[g, 6:8] = r * GHOST_SCALE
    rows[g, 8:11] = scene.palette["ghost"]
    rows[g, 11] = 0.1
    return rows
