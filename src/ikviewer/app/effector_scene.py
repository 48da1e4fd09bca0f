"""The effectors in the 3D scene, as marker rows of ``render.scene.Scene`` (drawn like
the bones, so the cached view redraws exactly where they change): a ball per effector
at its goal, coloured by state; a dashed line from the ball to its bone's end point when
off target; the bone's current and goal frames as small axis triads when its
orientation is on. Pure numpy."""

from __future__ import annotations

import numpy as np

from ..render.scene import TARGET_SCALE

#: ball colours by state (sRGB)
STATE_COLORS = {
    "pinned": (0.30, 0.55, 1.00),
    "reached": (0.25, 0.90, 0.45),
    "unreachable": (1.00, 0.30, 0.25),
    "iterating": (1.00, 0.80, 0.25),
    "misses": (1.00, 0.30, 0.25),
}
#: a hovered or selected ball
ACTIVE_COLOR = (1.0, 0.72, 0.35)
#: ball radius in bone radii (the selected one is TARGET_SCALE, like the chain's ball)
BALL_SCALE = 0.8 * TARGET_SCALE
SELECTED_SCALE = TARGET_SCALE
#: axis triads: length and radii in bone radii; colours of x, y, z
TRIAD_LENGTH = 4.0
TRIAD_RADIUS = (0.16, 0.24)  # current frame, goal frame
AXIS_COLORS = ((0.95, 0.30, 0.28), (0.35, 0.90, 0.35), (0.35, 0.50, 1.00))
#: dashes of the off-target line: length, gap and radius in bone radii; at most this many
DASH, GAP, DASH_RADIUS, MAX_DASHES = 1.6, 1.2, 0.22, 60


def ball_state(state, i: int) -> str:
    """ "pinned", "misses", "reached", "unreachable" or "iterating" for effector ``i``,
    from the last solve's errors (by FK): a pin is "pinned" only while within the
    solver's tolerance of its goal, else it "misses"."""
    es = state.effectors
    e = es.items[i]
    res = es.results
    if res is None or len(res) != len(es.items):
        return "iterating"
    s = res[i].status
    if e.kind == "pin":
        return "pinned" if s == "converged" else "misses"
    if s == "converged":
        return "reached"
    return "unreachable" if state.status == "unreachable" else "iterating"


def ball_radius(state, i: int, bone_r: float) -> float:
    """The radius of effector ``i``'s ball, file units (also what picking uses)."""
    return bone_r * (SELECTED_SCALE if i == state.effectors.selected else BALL_SCALE)


def ball_centres(state) -> list[np.ndarray]:
    """(3,) the ball of each effector: its position goal, or its bone's end point when
    it has none."""
    es = state.effectors
    goals = es.goals if es.goals is not None and len(es.goals) == len(es.items) else None
    fk = state.fk
    out = []
    for i, e in enumerate(es.items):
        if e.use_position or e.kind == "pin":
            out.append(np.asarray(goals[i][0] if goals else e.position, dtype=np.float64))
        else:
            out.append(fk.ends[e.bone].copy())
    return out


def _row(a, b, r0, r1, rgb, emissive) -> list[float]:
    return [*a, *b, r0, r1, *rgb, emissive]


def _dashes(a, b, r: float, rgb) -> list[list[float]]:
    d = np.asarray(b) - np.asarray(a)
    length = float(np.linalg.norm(d))
    period = (DASH + GAP) * r
    n = int(min(MAX_DASHES, length // period))
    if n < 1:
        return []
    u = d / length
    step = length / n
    dash = step * DASH / (DASH + GAP)
    rad = DASH_RADIUS * r
    return [
        _row(a + u * (k * step), a + u * (k * step + dash), rad, rad, rgb, 0.3) for k in range(n)
    ]


def _triad(origin, rot, r: float, radius: float, emissive: float) -> list[list[float]]:
    length = TRIAD_LENGTH * r
    rot = np.asarray(rot, dtype=np.float64)
    return [
        _row(origin, origin + rot[:, k] * length, radius, radius * 0.7, AXIS_COLORS[k], emissive)
        for k in range(3)
    ]


def markers(state, bone_r: float) -> np.ndarray:
    """(M, 12) marker rows of every shown effector (see ``render.scene.Scene``)."""
    es = state.effectors
    fk = state.fk
    goals = es.goals if es.goals is not None and len(es.goals) == len(es.items) else None
    rows: list[list[float]] = []
    for i, (e, c) in enumerate(zip(es.items, ball_centres(state), strict=True)):
        if e.hidden:
            continue
        look = ball_state(state, i)
        active = i in (es.selected, es.hovered)
        rgb = ACTIVE_COLOR if i == es.hovered else STATE_COLORS[look]
        rad = ball_radius(state, i, bone_r)
        rows.append(_row(c, c, rad, rad, rgb, 0.6 if active else 0.35))
        end = fk.ends[e.bone]
        if float(np.linalg.norm(c - end)) > max(state.options.epsilon, 0.5 * rad):
            rows += _dashes(end, c, bone_r, STATE_COLORS[look])
        if e.use_orientation or e.kind == "pin":
            goal_rot = goals[i][1] if goals else e.goal()[1]
            rows += _triad(end, fk.rotations[e.bone], bone_r, TRIAD_RADIUS[0] * bone_r, 0.0)
            rows += _triad(c, goal_rot, bone_r, TRIAD_RADIUS[1] * bone_r, 0.5)
    return np.asarray(rows, dtype=np.float64).reshape(-1, 12)


def scene_key(state) -> tuple:
    """What of the effectors the picture depends on (beyond the pose)."""
    es = state.effectors
    if not es.items:
        return ()
    looks = tuple(ball_state(state, i) for i in range(len(es.items)))
    goals = b"" if es.goals is None else b"".join(p.tobytes() + r.tobytes() for p, r in es.goals)
    return (es.items, es.selected, es.hovered, looks, goals)
