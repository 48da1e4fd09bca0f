"""Draw the before/after figure of docs/retargeting.md offscreen (EGL, no window).

    python tools/retarget_figure.py [DATA_DIR] [--out docs/images/retarget_before_after.png]

CMU 01_01 (its first 600 frames) retargeted onto a rig made from 01.asf with thighs and
shins 20 % longer. Two panels, each the source (thin, grey) beside the target on one
frame, with the target's toe and foot traces over the take (contact frames darker):
left the transfer alone (``--no-ik``: the longer legs slide), right with the IK pass
(the contacts pinned).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from pathlib import Path

import numpy as np

import ikviewer as ik
from ikviewer.core.camera import OrbitCamera
from ikviewer.core.retarget import RetargetOptions, retarget
from ikviewer.render import render_offscreen, save_png
from ikviewer.render.scene import Scene

FRAMES, SHOW = 600, 330
SIDE = 40.0  # the source stands this far to the side, file units
SLIDE, HELD = (0.85, 0.25, 0.2), (0.1, 0.45, 0.9)


def longer_legs(sk):
    lengths = sk.lengths.copy()
    for name in ("lfemur", "rfemur", "ltibia", "rtibia"):
        lengths[sk.bone_index(name)] *= 1.2
    return dataclasses.replace(sk, lengths=lengths, warnings=[])


def traces(fk, sk, contacts, bones, step=2):
    """Marker rows: a thin segment per ``step`` frames of each bone's end point, darker
    and blue inside the contacts (where the foot should hold still)."""
    rows = []
    for name in bones:
        b = sk.bone_index(name)
        held = np.zeros(fk.ends.shape[0], dtype=bool)
        for c in contacts:
            if c.bone == sk.names[b]:
                held[c.start : c.end + 1] = True
        p = fk.ends[:, b]
        for f in range(0, p.shape[0] - step, step):
            colour = HELD if held[f] else SLIDE
            r = 0.22 if held[f] else 0.12
            rows.append([*p[f], *p[f + step], r, r, *colour, 0.3])
    return np.array(rows)


def panel(src, values, tgt, res, size):
    fs = ik.forward_kinematics(src, values[SHOW])
    ft = ik.forward_kinematics(tgt, res.motion.values)
    shift = np.array([-SIDE, 0.0, 0.0])
    scene = Scene(
        ft.starts[SHOW],
        ft.ends[SHOW],
        ghost=(fs.starts + shift, fs.ends + shift),
        markers=traces(ft, tgt, res.contacts, ("lfoot", "ltoes", "rfoot", "rtoes")),
    )
    cam = OrbitCamera()
    cam.frame(np.concatenate([scene.points(), fs.ends + shift]), aspect=size[0] / size[1])
    return render_offscreen(scene, cam, size=size)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = os.environ.get("IKVIEWER_DATA", "../shared/data/asf_amc")
    ap.add_argument("data", nargs="?", default=default)
    ap.add_argument("--out", default="docs/images/retarget_before_after.png")
    args = ap.parse_args()
    d = Path(args.data)
    src = ik.load_skeleton(d / "01.asf")
    values = ik.load_motion(d / "01_01.amc", src).values[:FRAMES]
    tgt = longer_legs(ik.load_skeleton(d / "01.asf"))
    before = retarget(src, values, tgt, options=RetargetOptions(ik=False))
    after = retarget(src, values, tgt)
    size = (800, 600)
    image = np.concatenate([panel(src, values, tgt, r, size) for r in (before, after)], axis=1)
    save_png(image, args.out)
    worst = (max(before.report["slide_after"]), max(after.report["slide_after"]))
    print(f"wrote {args.out}: largest slide {worst[0]:.3g} -> {worst[1]:.3g} file units")


if __name__ == "__main__":
    main()
