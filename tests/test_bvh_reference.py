"""A slow, independent BVH reader and FK for the exactness tests (and its own check).

It shares no code with ikviewer: its own tokenizer, explicit matrices, recursion by joint.
Conventions: channels ``A B C`` give ``R = R_A(a) @ R_B(b) @ R_C(c)`` (degrees);
``p = p_parent + R_parent_world @ (OFFSET + position channels)``.
"""

from __future__ import annotations

import math

import numpy as np


def _rot(axis: str, deg: float) -> np.ndarray:
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def reference_bvh_fk(text: str) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], float]:
    """({joint: (F, 3) positions}, {joint with an End Site: (F, 3) site positions},
    frame time) of BVH text."""
    toks = text.replace("{", " { ").replace("}", " } ").split()
    pos = 0
    joints = []  # (name, parent index, offset, channels, end site or None)

    def joint(parent: int) -> None:
        nonlocal pos
        name = toks[pos]
        pos += 2  # name, {
        me = len(joints)
        joints.append([name, parent, None, [], None])
        while toks[pos] != "}":
            t = toks[pos]
            if t == "OFFSET":
                joints[me][2] = np.array([float(v) for v in toks[pos + 1 : pos + 4]])
                pos += 4
            elif t == "CHANNELS":
                n = int(toks[pos + 1])
                joints[me][3] = toks[pos + 2 : pos + 2 + n]
                pos += 2 + n
            elif t == "JOINT":
                pos += 1
                joint(me)
            elif t == "End":
                joints[me][4] = np.array([float(v) for v in toks[pos + 4 : pos + 7]])
                pos += 8  # End Site { OFFSET x y z }
            else:
                raise ValueError(t)
        pos += 1

    assert toks[0] == "HIERARCHY" and toks[1] == "ROOT"
    pos = 2
    joint(-1)
    assert toks[pos] == "MOTION"
    n_frames = int(toks[pos + 2])
    dt = float(toks[pos + 5])
    data = [float(v) for v in toks[pos + 6 :]]
    n_ch = sum(len(j[3]) for j in joints)
    assert len(data) == n_frames * n_ch
    where = {j[0]: np.zeros((n_frames, 3)) for j in joints}
    sites = {j[0]: np.zeros((n_frames, 3)) for j in joints if j[4] is not None}
    for f in range(n_frames):
        row = data[f * n_ch : (f + 1) * n_ch]
        k = 0
        world = []
        for name, parent, offset, channels, site in joints:
            t = np.zeros(3)
            r = np.eye(3)
            for ch in channels:
                v = row[k]
                k += 1
                if ch.endswith("position"):
                    t["XYZ".index(ch[0])] += v
                else:
                    r = r @ _rot(ch[0], v)
            if parent < 0:
                p, g = offset + t, r
            else:
                gp = world[parent][1]
                p = world[parent][0] + gp @ (offset + t)
                g = gp @ r
            world.append((p, g))
            where[name][f] = p
            if site is not None:
                sites[name][f] = p + g @ site
    return where, sites, dt


def test_reference_applies_the_first_listed_channel_outermost():
    text = """HIERARCHY
ROOT a
{
  OFFSET 1 0 0
  CHANNELS 2 Zrotation Xrotation
  End Site
  {
    OFFSET 0 1 0
  }
}
MOTION
Frames: 1
Frame Time: 0.5
90 90
"""
    where, sites, dt = reference_bvh_fk(text)
    # Rz(90) @ Rx(90) @ (0, 1, 0) = Rz(90) @ (0, 0, 1) = (0, 0, 1)
    np.testing.assert_allclose(sites["a"][0], [1, 0, 1], atol=1e-12)
    np.testing.assert_allclose(where["a"][0], [1, 0, 0])
    assert dt == 0.5
