"""Ray picking and drag maths (pure numpy).

Rays are ``(origin (3,), direction (3,))`` in world space, file length units; the
direction need not be unit length (it is normalised here), distances returned along a
ray are in file units for the normalised direction.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

_EPS = 1e-12


def _ray(origin, direction) -> tuple[np.ndarray, np.ndarray]:
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    if o.shape != (3,) or d.shape != (3,):
        raise InputError(f"ray origin and direction must be (3,), got {o.shape} and {d.shape}")
    n = float(np.sqrt(d @ d))
    if not (n > _EPS and np.all(np.isfinite(o)) and np.isfinite(n)):
        raise InputError("ray direction must be a finite non-zero vector")
    return o, d / n


def ray_sphere(origin, direction, center, radius: float) -> float | None:
    """Distance along the ray to the first hit of a sphere ``center`` (3,), ``radius``;
    0.0 when the origin is inside it, None when the ray misses (or the sphere is behind)."""
    o, d = _ray(origin, direction)
    oc = o - np.asarray(center, dtype=np.float64)
    b = float(oc @ d)
    c = float(oc @ oc) - radius * radius
    if c <= 0.0:
        return 0.0
    h = b * b - c
    if h < 0.0 or b > 0.0:
        return None
    return -b - float(np.sqrt(h))


def ray_capsules(origin, direction, starts, ends, radius) -> np.ndarray:
    """Distances along the ray to the first hit of each capsule (B,) float64, ``inf`` for
    a miss, 0 when the origin is inside. Capsule i is the segment ``starts[i]`` ->
    ``ends[i]`` ((B, 3) each) swept by a sphere of ``radius`` (scalar or (B,)); a
    zero-length segment is a sphere. Capsules of radius <= 0 are never hit."""
    o, d = _ray(origin, direction)
    a = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
    if a.shape != b.shape:
        raise InputError(f"starts and ends must have the same shape, got {a.shape}, {b.shape}")
    r = np.broadcast_to(np.asarray(radius, dtype=np.float64), (a.shape[0],))
    r2 = r * r
    out = np.full(a.shape[0], np.inf)

    # spheres at both ends: t = -b' - sqrt(b'^2 - c) for b' = oc.d, c = |oc|^2 - r^2
    for p in (a, b):
        oc = o - p
        bb = oc @ d
        cc = np.einsum("ij,ij->i", oc, oc) - r2
        h = bb * bb - cc
        with np.errstate(invalid="ignore"):
            t = -bb - np.sqrt(h)
        ok = (h >= 0.0) & (t >= 0.0)
        out = np.where(ok, np.minimum(out, t), out)

    # cylinder body: the part of |(o + t d - a) x u|^2 = r^2 with 0 <= axial <= L
    axis = b - a
    length = np.sqrt(np.einsum("ij,ij->i", axis, axis))
    has_len = length > _EPS
    u = axis / np.where(has_len, length, 1.0)[:, None]
    oa = o - a
    du = u @ d
    oau = np.einsum("ij,ij->i", oa, u)
    dp = d[None, :] - du[:, None] * u  # direction component across the axis
    op = oa - oau[:, None] * u  # origin offset across the axis
    qa = np.einsum("ij,ij->i", dp, dp)
    qb = np.einsum("ij,ij->i", dp, op)
    qc = np.einsum("ij,ij->i", op, op) - r2
    h = qb * qb - qa * qc
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (-qb - np.sqrt(h)) / qa
    y = oau + t * du
    ok = has_len & (qa > _EPS) & (h >= 0.0) & (t >= 0.0) & (y >= 0.0) & (y <= length)
    out = np.where(ok, np.minimum(out, t), out)

    # origin inside the capsule: distance from the origin to the segment <= r
    s = np.clip(oau, 0.0, length)
    near = oa - s[:, None] * u
    inside = np.einsum("ij,ij->i", near, near) <= r2
    out = np.where(inside & (r > 0.0), 0.0, out)
    out = np.where(r > 0.0, out, np.inf)
    return out


def pick_bone(origin, direction, starts, ends, radius) -> int | None:
    """Index of the bone (capsule ``starts[i]`` -> ``ends[i]``, (B, 3) each, of
    ``radius``, scalar or (B,), file units) hit first along the ray, or None. A
    zero-length bone with a radius counts as its joint sphere."""
    t = ray_capsules(origin, direction, starts, ends, radius)
    if t.size == 0:
        return None
    i = int(np.argmin(t))
    return i if np.isfinite(t[i]) else None


def drag_plane_point(origin, direction, plane_point, plane_normal) -> np.ndarray | None:
    """(3,) point where the ray meets the plane through ``plane_point`` (3,) with
    ``plane_normal`` (3,), or None when the ray is parallel to it or the plane is behind
    the origin. For dragging a target in the plane facing the camera through it, pass
    the camera's forward vector as the normal."""
    o, d = _ray(origin, direction)
    p = np.asarray(plane_point, dtype=np.float64)
    n = np.asarray(plane_normal, dtype=np.float64)
    nn = float(np.sqrt(n @ n))
    if nn <= _EPS:
        raise InputError("plane_normal must be non-zero")
    n = n / nn
    denom = float(d @ n)
    if abs(denom) < 1e-9:
        return None
    t = float((p - o) @ n) / denom
    if t < 0.0:
        return None
    return o + t * d


def closest_point_on_axis(origin, direction, axis_point, axis_dir) -> np.ndarray:
    """(3,) point on the world line ``axis_point + s * axis_dir`` closest to the ray's
    line (both lines unbounded), for dragging along one axis or along the view axis.
    When the two are parallel, the foot of the ray origin on the axis."""
    o, d = _ray(origin, direction)
    p = np.asarray(axis_point, dtype=np.float64)
    a = np.asarray(axis_dir, dtype=np.float64)
    na = float(np.sqrt(a @ a))
    if na <= _EPS:
        raise InputError("axis_dir must be non-zero")
    a = a / na
    w = p - o
    ad = float(a @ d)
    denom = 1.0 - ad * ad
    if denom < 1e-10:
        s = -float(w @ a)
    else:
        s = (ad * float(w @ d) - float(w @ a)) / denom
    return p + s * a
