#!/usr/bin/env python3
"""Generate ikviewer's own default skeleton and motions (``assets/asf_amc/``).

Writes three files, deterministically (same bytes on every run):

- ``default.asf``: a synthetic humanoid with the usual CMU bone names and topology
  (31 bones including the root), proportions from a simple anthropometric table for a
  1.75 m person, lengths in inches * 0.45 (``:units length 0.45`` like CMU), Y up,
  facing +Z, the person's left side at +X, rest pose with the arms straight out sideways.
- ``default_pose.amc``: one frame, a relaxed standing pose.
- ``wave.amc``: 480 frames (4 s at 120 Hz) of a right-hand wave over a gentle idle sway;
  the clip is periodic (frame 481 would equal frame 1).

Every value written stays inside the limits the ASF declares (checked before writing).
The forward kinematics here is a small independent copy of the convention in
``docs/conventions.md`` (only needed to put the feet on the floor).

Usage: ``python tools/make_assets.py [--out DIR]`` (default: ``assets/asf_amc`` next to
this script's repository root). Pure Python + numpy.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# ---------------------------------------------------------------------------------------
# Anthropometry: fractions of standing height H (rounded textbook-style values).
# ---------------------------------------------------------------------------------------
HEIGHT_M = 1.75
INCH_M = 0.0254
LENGTH_UNIT = 0.45  # file units per inch, as in the CMU files
H = HEIGHT_M / INCH_M  # standing height in inches

ANTHRO = {
    "ankle_height": 0.039,  # ankle joint above the floor
    "knee_height": 0.285,
    "hip_height": 0.530,  # hip joint centre
    "hip_half_width": 0.050,  # hip joint centre from the mid-plane
    "pelvis_above_hip": 0.035,  # root (pelvis centre) above the hip joints
    "pelvis_behind_hip": 0.012,  # root behind the hip joints
    "shoulder_height": 0.810,  # shoulder joint centre
    "shoulder_half_width": 0.112,
    "clavicle_rise": 0.016,  # shoulder joint above the sternal end of the clavicle
    "clavicle_back": 0.010,  # shoulder joint behind the sternal end
    "neck_length": 0.090,  # clavicle level to the skull base
    "upper_arm": 0.186,
    "forearm": 0.146,
    "hand": 0.108,
    "ankle_to_ball": 0.078,  # horizontal, along the foot
    "ball_height": 0.012,
    "toe_length": 0.036,
}
LEG_SPLAY_DEG = 5.0  # rest-pose tilt of thigh and shank away from the mid-plane

# ---------------------------------------------------------------------------------------
# Rotations (column vectors, angles in degrees)
# ---------------------------------------------------------------------------------------


def rot(axis: str, deg: float) -> np.ndarray:
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    if axis == "y":
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def axis_xyz(ax: float, ay: float, az: float) -> np.ndarray:
    """The frame of ``axis ax ay az XYZ``: Rz(az) @ Ry(ay) @ Rx(ax)."""
    return rot("z", az) @ rot("y", ay) @ rot("x", ax)


# ---------------------------------------------------------------------------------------
# The skeleton
# ---------------------------------------------------------------------------------------


@dataclass
class Bone:
    name: str
    parent: str
    vector: tuple[float, float, float]  # rest-pose offset start -> end, inches, world axes
    axis: tuple[float, float, float] = (0.0, 0.0, 0.0)
    dofs: tuple[str, ...] = ()
    limits: tuple[tuple[float, float], ...] = ()

    @property
    def length_in(self) -> float:
        return float(np.linalg.norm(self.vector))

    @property
    def direction(self) -> np.ndarray:
        v = np.asarray(self.vector, dtype=float)
        return v / np.linalg.norm(v)


def _splayed_down(drop: float, side: float, tilt: float) -> tuple[float, float, float]:
    """A segment going down by ``drop`` inches, tilted ``tilt`` degrees away from the
    mid-plane (side +1: left, towards +X; -1: right)."""
    t = math.radians(tilt)
    length = drop / math.cos(t)
    return (side * length * math.sin(t), -drop, 0.0)


def _splayed_foot(fwd: float, down: float, side: float, tilt: float):
    """A foot segment (forward ``fwd``, down ``down``) turned with the leg's splay, so it
    has the same offset in the leg's frame as an unsplayed foot."""
    v = rot("z", side * tilt) @ np.array([0.0, -down, fwd])
    return (float(v[0]), float(v[1]), float(v[2]))


def build_bones() -> list[Bone]:
    a = {k: v * H for k, v in ANTHRO.items()}  # inches
    t = LEG_SPLAY_DEG

    thigh = a["hip_height"] - a["knee_height"]
    shank = a["knee_height"] - a["ankle_height"]
    pelvis_y = a["hip_height"] + a["pelvis_above_hip"]
    neck_base_y = a["shoulder_height"] - a["clavicle_rise"]
    spine = neck_base_y - pelvis_y
    head_base_y = neck_base_y + a["neck_length"]
    head = H - head_base_y
    forearm, hand = a["forearm"], a["hand"]

    bones: list[Bone] = []
    for side, p in ((1.0, "l"), (-1.0, "r")):
        # limits of dofs whose positive direction is mirrored between the sides
        def mirror(lo: float, hi: float, s: float = side) -> tuple[float, float]:
            return (lo, hi) if s > 0 else (-hi, -lo)

        bones += [
            Bone(
                f"{p}hipjoint",
                "root",
                (side * a["hip_half_width"], -a["pelvis_above_hip"], a["pelvis_behind_hip"]),
            ),
            # thigh and shank: local -y along the bone; rx > 0 swings it backwards,
            # rz > 0 towards local +x (outwards on the left, inwards on the right)
            Bone(
                f"{p}femur",
                f"{p}hipjoint",
                _splayed_down(thigh, side, t),
                (0, 0, side * t),
                ("rx", "ry", "rz"),
                ((-120.0, 20.0), mirror(-45.0, 40.0), mirror(-30.0, 45.0)),
            ),
            Bone(
                f"{p}tibia",
                f"{p}femur",
                _splayed_down(shank, side, t),
                (0, 0, side * t),
                ("rx",),
                ((-10.0, 150.0),),
            ),
            # foot and toes: local -y points forward along the foot, local z up;
            # rx > 0 points the toes down, rz turns the foot about the shin
            Bone(
                f"{p}foot",
                f"{p}tibia",
                _splayed_foot(a["ankle_to_ball"], a["ankle_height"] - a["ball_height"], side, t),
                (-90, 0, side * t),
                ("rx", "rz"),
                ((-30.0, 50.0), mirror(-20.0, 30.0)),
            ),
            Bone(
                f"{p}toes",
                f"{p}foot",
                _splayed_foot(a["toe_length"], 0.35 * a["ball_height"], side, t),
                (-90, 0, side * t),
                ("rx",),
                ((-60.0, 35.0),),
            ),
        ]

    # spine, neck and head: world-aligned frames (rx > 0 bends forward, ry twists,
    # rz > 0 leans towards the right side)
    bones += [
        Bone(
            "lowerback",
            "root",
            (0.0, 0.34 * spine, -0.40),
            (0, 0, 0),
            ("rx", "ry", "rz"),
            ((-20.0, 40.0), (-15.0, 15.0), (-20.0, 20.0)),
        ),
        Bone(
            "upperback",
            "lowerback",
            (0.0, 0.33 * spine, -0.10),
            (0, 0, 0),
            ("rx", "ry", "rz"),
            ((-15.0, 30.0), (-20.0, 20.0), (-20.0, 20.0)),
        ),
        Bone(
            "thorax",
            "upperback",
            (0.0, 0.33 * spine, 0.30),
            (0, 0, 0),
            ("rx", "ry", "rz"),
            ((-15.0, 25.0), (-25.0, 25.0), (-15.0, 15.0)),
        ),
        Bone(
            "lowerneck",
            "thorax",
            (0.0, 0.5 * a["neck_length"], 0.45),
            (0, 0, 0),
            ("rx", "ry", "rz"),
            ((-30.0, 40.0), (-40.0, 40.0), (-30.0, 30.0)),
        ),
        Bone(
            "upperneck",
            "lowerneck",
            (0.0, 0.5 * a["neck_length"], 0.15),
            (0, 0, 0),
            ("rx", "ry", "rz"),
            ((-30.0, 35.0), (-40.0, 40.0), (-25.0, 25.0)),
        ),
        Bone(
            "head",
            "upperneck",
            (0.0, head, -0.20),
            (0, 0, 0),
            ("rx", "ry", "rz"),
            ((-25.0, 30.0), (-30.0, 30.0), (-20.0, 20.0)),
        ),
    ]

    for side, p in ((1.0, "l"), (-1.0, "r")):

        def mirror(lo: float, hi: float, s: float = side) -> tuple[float, float]:
            return (lo, hi) if s > 0 else (-hi, -lo)

        out = a["shoulder_half_width"]
        # upper arm and forearm: local +y along the bone, local z forward; rx > 0 swings
        # forwards (elbow: flexion), ry twists, rz > 0 raises the left / lowers the right
        arm_axis = (0, 0, -90 * side)
        # hand, fingers and thumb: local +y along the bone, local +z out of the palm
        # (palm down in the rest pose), so rx > 0 flexes towards the palm
        hand_axis = (0, 90 * side, -90 * side)
        bones += [
            Bone(
                f"{p}clavicle",
                "thorax",
                (side * out, a["clavicle_rise"], -a["clavicle_back"]),
                (0, 0, 0),
                ("ry", "rz"),
                (mirror(-20.0, 15.0), mirror(-10.0, 30.0)),
            ),
            Bone(
                f"{p}humerus",
                f"{p}clavicle",
                (side * a["upper_arm"], 0.0, 0.0),
                arm_axis,
                ("rx", "ry", "rz"),
                ((-60.0, 120.0), mirror(-90.0, 90.0), mirror(-100.0, 100.0)),
            ),
            Bone(
                f"{p}radius",
                f"{p}humerus",
                (side * 0.67 * forearm, 0.0, 0.0),
                arm_axis,
                ("rx",),
                ((-5.0, 150.0),),
            ),
            # the distal forearm: its ry is pronation / supination
            Bone(
                f"{p}wrist",
                f"{p}radius",
                (side * 0.33 * forearm, 0.0, 0.0),
                arm_axis,
                ("ry",),
                (mirror(-90.0, 80.0),),
            ),
            Bone(
                f"{p}hand",
                f"{p}wrist",
                (side * 0.45 * hand, 0.0, 0.0),
                hand_axis,
                ("rx", "rz"),
                ((-70.0, 80.0), mirror(-30.0, 25.0)),
            ),
            Bone(
                f"{p}fingers",
                f"{p}hand",
                (side * 0.55 * hand, 0.0, 0.0),
                hand_axis,
                ("rx",),
                ((0.0, 90.0),),
            ),
            Bone(
                f"{p}thumb",
                f"{p}wrist",
                tuple(float(c) for c in 0.33 * hand * np.array([side * 0.55, -0.15, 0.82])),
                hand_axis,
                ("rx", "rz"),
                ((-20.0, 50.0), mirror(-40.0, 40.0)),
            ),
        ]
    return bones


# CMU's file order of the bones (ids 1..30)
FILE_ORDER = (
    "lhipjoint lfemur ltibia lfoot ltoes rhipjoint rfemur rtibia rfoot rtoes "
    "lowerback upperback thorax lowerneck upperneck head "
    "lclavicle lhumerus lradius lwrist lhand lfingers lthumb "
    "rclavicle rhumerus rradius rwrist rhand rfingers rthumb"
).split()

# the order bones are listed in an AMC frame
AMC_ORDER = (
    "root lowerback upperback thorax lowerneck upperneck head "
    "lclavicle lhumerus lradius lwrist lhand lfingers lthumb "
    "rclavicle rhumerus rradius rwrist rhand rfingers rthumb "
    "lfemur ltibia lfoot ltoes rfemur rtibia rfoot rtoes"
).split()

ROOT_ORDER = ("tx", "ty", "tz", "rx", "ry", "rz")


# ---------------------------------------------------------------------------------------
# Formatting
# ---------------------------------------------------------------------------------------


def num(x: float, digits: int) -> str:
    """Fixed-point text with trailing zeros trimmed; never '-0'."""
    s = f"{x:.{digits}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    if s in ("-0", ""):
        s = "0"
    return s


def lim(x: float) -> str:
    return f"{x:.1f}"


def asf_text(bones: list[Bone]) -> str:
    by_name = {b.name: b for b in bones}
    lines = [
        "# ikviewer default skeleton: a synthetic 1.75 m humanoid with CMU bone names.",
        "# Written by tools/make_assets.py; edit that script, not this file.",
        ":version 1.10",
        ":name ikviewer_default",
        ":units",
        "  mass 1.0",
        f"  length {LENGTH_UNIT}",
        "  angle deg",
        ":documentation",
        "  Generated by ikviewer's tools/make_assets.py from a simple anthropometric table",
        f"  (standing height {HEIGHT_M} m; lengths in inches * {LENGTH_UNIT}). Y up, facing +Z,",
        "  the left side at +X; rest pose with the arms held out sideways, palms down.",
        ":root",
        "  order TX TY TZ RX RY RZ",
        "  axis XYZ",
        "  position 0 0 0",
        "  orientation 0 0 0",
        ":bonedata",
    ]
    for i, name in enumerate(FILE_ORDER, start=1):
        b = by_name[name]
        d = b.direction
        lines += [
            "  begin",
            f"    id {i}",
            f"    name {b.name}",
            "    direction " + " ".join(num(c, 6) for c in d),
            f"    length {num(b.length_in * LENGTH_UNIT, 5)}",
            "    axis " + " ".join(num(c, 4) for c in b.axis) + " XYZ",
        ]
        if b.dofs:
            lines.append("    dof " + " ".join(b.dofs))
            for k, (lo, hi) in enumerate(b.limits):
                head = "    limits " if k == 0 else "           "
                lines.append(f"{head}({lim(lo)} {lim(hi)})")
        lines.append("  end")
    lines += [":hierarchy", "  begin"]
    parents = ["root"] + FILE_ORDER
    for p in parents:
        kids = [n for n in FILE_ORDER if by_name[n].parent == p]
        if kids:
            lines.append(f"    {p} " + " ".join(kids))
    lines += ["  end", ""]
    return "\n".join(lines)


def amc_text(frames: list[dict[str, list[float]]], comment: str) -> str:
    lines = [
        f"# {comment}",
        "# Written by ikviewer's tools/make_assets.py; 120 frames per second.",
        ":FULLY-SPECIFIED",
        ":DEGREES",
    ]
    for k, frame in enumerate(frames, start=1):
        lines.append(str(k))
        for name in AMC_ORDER:
            lines.append(name + " " + " ".join(num(v, 4) for v in frame[name]))
    lines.append("")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------
# Forward kinematics (rest frames C, motion M = Rz Ry Rx over the bone's dofs)
# ---------------------------------------------------------------------------------------


class Rig:
    def __init__(self, bones: list[Bone]):
        self.bones = {b.name: b for b in bones}
        # parent before child: breadth-first from the root
        order, queue = [], ["root"]
        while queue:
            n = queue.pop(0)
            order.append(n)
            queue += [b for b in FILE_ORDER if self.bones[b].parent == n]
        self.order = order[1:]
        self.frames = {n: axis_xyz(*self.bones[n].axis) for n in self.order}
        self.frames["root"] = np.eye(3)

    def points(self, frame: dict[str, list[float]]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """{bone: (start, end)} in file units (inches * 0.45)."""
        tx, ty, tz, rx_, ry_, rz_ = frame["root"]
        g = {"root": rot("z", rz_) @ rot("y", ry_) @ rot("x", rx_)}
        root = np.array([tx, ty, tz], dtype=float)
        out = {"root": (root, root)}
        for n in self.order:
            b = self.bones[n]
            m = np.eye(3)
            for dof, v in zip(b.dofs, frame.get(n, ()), strict=True):
                m = rot(dof[1], v) @ m
            c = self.frames[n]
            g[n] = g[b.parent] @ self.frames[b.parent].T @ c @ m
            s = out[b.parent][1]
            e = s + g[n] @ (c.T @ b.direction) * (b.length_in * LENGTH_UNIT)
            out[n] = (s, e)
        return out


# ---------------------------------------------------------------------------------------
# Poses and motion (degrees; root translation in file units)
# ---------------------------------------------------------------------------------------


def standing_pose() -> dict[str, list[float]]:
    t = LEG_SPLAY_DEG
    return {
        "root": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "lowerback": [-2.0, 0.0, 0.0],
        "upperback": [1.0, 0.0, 0.0],
        "thorax": [1.5, 0.0, 0.0],
        "lowerneck": [-4.0, 0.0, 0.0],
        "upperneck": [2.0, 0.0, 0.0],
        "head": [1.0, 0.0, 0.0],
        "lclavicle": [-3.0, -5.0],
        "lhumerus": [6.0, 0.0, -76.0],
        "lradius": [14.0],
        "lwrist": [-10.0],
        "lhand": [8.0, -4.0],
        "lfingers": [15.0],
        "lthumb": [12.0, 6.0],
        "rclavicle": [3.0, 5.0],
        "rhumerus": [6.0, 0.0, 76.0],
        "rradius": [14.0],
        "rwrist": [10.0],
        "rhand": [8.0, 4.0],
        "rfingers": [15.0],
        "rthumb": [12.0, -6.0],
        # legs nearly vertical (2 deg of the rest splay kept), soft knees, feet flat and
        # turned out a little
        "lfemur": [-5.0, 0.0, -(t - 2.0)],
        "ltibia": [8.0],
        "lfoot": [-3.0, 7.0],
        "ltoes": [0.0],
        "rfemur": [-5.0, 0.0, t - 2.0],
        "rtibia": [8.0],
        "rfoot": [-3.0, -7.0],
        "rtoes": [0.0],
    }


def smootherstep(x: float) -> float:
    x = min(max(x, 0.0), 1.0)
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0)


WAVE_SECONDS = 4.0
FPS = 120
WAVE_HZ = 2.5  # a whole number of cycles in the clip
RAISE = (0.15, 0.95)  # seconds: arm goes up
LOWER = (3.05, 3.85)  # seconds: arm comes down


def wave_frame(t: float, leg_length: float) -> dict[str, list[float]]:
    pose = standing_pose()
    tau = 2.0 * math.pi
    phase = tau * t / WAVE_SECONDS  # one idle cycle per clip

    # idle: weight shift from side to side, the pelvis moving parallel to the floor and
    # both legs tilting with it (feet stay put), the trunk leaning back against it,
    # breathing and a small look around
    shift = 0.55 * LENGTH_UNIT * math.sin(phase)  # root sideways, file units
    lean = math.degrees(math.asin(shift / leg_length))
    pose["root"][0] += shift
    pose["lfemur"][2] -= lean
    pose["rfemur"][2] -= lean
    pose["lowerback"][2] += 1.5 * math.sin(phase)
    pose["upperback"][1] += 2.0 * math.sin(phase + 0.8)
    pose["thorax"][0] += 1.0 * math.sin(2.0 * phase)
    pose["head"][1] += 6.0 * math.sin(phase + 1.7)
    pose["head"][0] += 2.0 * math.sin(2.0 * phase + 0.5)

    # right-hand wave: raise (clavicle up, upper arm out to the side and rotated so the
    # bent elbow points the forearm up), wave by rolling the upper arm and flapping the
    # hand, lower again
    w = smootherstep((t - RAISE[0]) / (RAISE[1] - RAISE[0])) - smootherstep(
        (t - LOWER[0]) / (LOWER[1] - LOWER[0])
    )
    raised = {
        "rclavicle": [-2.0, -14.0],
        "rhumerus": [20.0, 76.0, 40.0],
        "rradius": [100.0],
        "rwrist": [-10.0],
        "rhand": [-10.0, 0.0],
        "rfingers": [4.0],
        "rthumb": [0.0, -15.0],
        "head": [pose["head"][0] - 3.0, pose["head"][1] - 8.0, -3.0],
        "upperback": [pose["upperback"][0], pose["upperback"][1], -2.0],
    }
    for name, target in raised.items():
        pose[name] = [a + w * (b - a) for a, b in zip(pose[name], target, strict=True)]
    osc = math.sin(tau * WAVE_HZ * t)
    pose["rhumerus"][1] += w * 12.0 * osc
    pose["rhumerus"][2] += w * 4.0 * osc
    pose["rradius"][0] -= w * 8.0 * math.sin(tau * WAVE_HZ * t + 0.6)
    pose["rhand"][0] += w * 18.0 * math.sin(tau * WAVE_HZ * t - 0.9)
    return pose


# ---------------------------------------------------------------------------------------


def rounded(frame: dict[str, list[float]]) -> dict[str, list[float]]:
    return {k: [float(num(v, 4)) for v in vals] for k, vals in frame.items()}


def ground(rig: Rig, frame: dict[str, list[float]]) -> dict[str, list[float]]:
    """Set the root height so the lowest point of the skeleton touches y = 0."""
    pts = rig.points(frame)
    low = min(min(s[1], e[1]) for s, e in pts.values())
    frame = dict(frame)
    frame["root"] = list(frame["root"])
    frame["root"][1] -= low
    return frame


def check_limits(bones: list[Bone], frames: list[dict[str, list[float]]], what: str) -> None:
    by_name = {b.name: b for b in bones}
    for k, frame in enumerate(frames, start=1):
        for name, vals in frame.items():
            if name == "root":
                continue
            for dof, v, (lo, hi) in zip(
                by_name[name].dofs, vals, by_name[name].limits, strict=True
            ):
                if not lo <= v <= hi:
                    raise SystemExit(f"{what} frame {k}: {name}.{dof} = {v} outside ({lo}, {hi})")


def make(out_dir: Path) -> list[Path]:
    bones = build_bones()
    rig = Rig(bones)
    stand = rounded(ground(rig, standing_pose()))
    # hip to ankle, for the parallel weight shift
    p = rig.points(stand)
    leg_length = float(np.linalg.norm(p["ltibia"][1] - p["lfemur"][0]))
    n = int(round(WAVE_SECONDS * FPS))
    wave = [rounded(ground(rig, wave_frame(k / FPS, leg_length))) for k in range(n)]
    check_limits(bones, [stand], "default_pose")
    check_limits(bones, wave, "wave")

    out_dir.mkdir(parents=True, exist_ok=True)
    files = {
        "default.asf": asf_text(bones),
        "default_pose.amc": amc_text([stand], "ikviewer default pose: relaxed standing."),
        "wave.amc": amc_text(
            wave,
            "ikviewer demo motion: a right-hand wave over an idle sway, 4 s, loops seamlessly.",
        ),
    }
    written = []
    for name, text in files.items():
        path = out_dir / name
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    default_out = Path(__file__).resolve().parent.parent / "assets" / "asf_amc"
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=default_out,
        help="output directory (default: the repository's assets/asf_amc)",
    )
    args = ap.parse_args(argv)
    for path in make(args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
