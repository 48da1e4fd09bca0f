#!/usr/bin/env python3
"""Draw the before/after plot of a foot's height and speed for docs/clip-editing.md.

    python tools/plot_foot_contacts.py [--data DIR] [--bone rfoot] [--frames 1950-2300]
                                       [--out docs/images/clip_foot_cleanup.png]

Reads ``01.asf`` and ``01_01.amc`` from ``DIR`` (default ``$IKVIEWER_DATA`` or
``../shared/data/asf_amc``), runs ``cleanup_feet`` and plots, over the frame window, the
bone end point's height above the clip's ground and its speed, in the source (grey) and
after cleanup (blue), with the detected contacts of that bone shaded. Drawn with numpy
and Pillow only (the project's own dependencies).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "src"))

import ikviewer as ik  # noqa: E402
from ikviewer.core.clip import ContactThresholds, cleanup_feet, point_speed  # noqa: E402

W, H = 1200, 720
GREY, BLUE, SHADE, INK, GRID = (150, 150, 150), (30, 90, 200), (255, 226, 170), (20, 20, 20), (
    225, 225, 225
)  # fmt: skip


def panel(draw, font, box, x, series, title, unit, shades):
    """One plot: ``series`` [(values, colour, label)] over frames ``x`` in ``box``."""
    left, top, right, bottom = box
    lo = min(float(np.min(v)) for v, _c, _l in series)
    hi = max(float(np.max(v)) for v, _c, _l in series)
    pad = 0.05 * (hi - lo or 1.0)
    lo, hi = (lo - pad if lo < 0 else max(0.0, lo - pad)), hi + pad

    def px(f):
        return left + (f - x[0]) / (x[-1] - x[0]) * (right - left)

    def py(v):
        return bottom - (v - lo) / (hi - lo) * (bottom - top)

    for a, b in shades:
        if b < x[0] or a > x[-1]:
            continue
        draw.rectangle([px(max(a, x[0])), top, px(min(b, x[-1])), bottom], fill=SHADE)
    for k in range(6):
        v = lo + (hi - lo) * k / 5
        draw.line([left, py(v), right, py(v)], fill=GRID)
        draw.text((left - 8, py(v)), f"{v:.2f}", fill=INK, font=font, anchor="rm")
    for f in np.linspace(x[0], x[-1], 8):
        draw.text((px(f), bottom + 6), f"{int(round(f))}", fill=INK, font=font, anchor="mt")
    draw.rectangle(box, outline=INK)
    for values, colour, _label in series:
        pts = [(px(f), py(v)) for f, v in zip(x, values, strict=True)]
        draw.line(pts, fill=colour, width=2)
    draw.text((left, top - 8), f"{title} ({unit})", fill=INK, font=font, anchor="lb")
    lx = right - 330
    for i, (_v, colour, label) in enumerate(series):
        draw.line([lx + 170 * i, top - 14, lx + 170 * i + 30, top - 14], fill=colour, width=3)
        draw.text((lx + 170 * i + 36, top - 14), label, fill=INK, font=font, anchor="lm")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    env = os.environ.get("IKVIEWER_DATA")
    ap.add_argument("--data", default=env or str(REPO.parent / "shared" / "data" / "asf_amc"))
    ap.add_argument("--bone", default="rfoot")
    ap.add_argument("--frames", default="1950-2300")
    ap.add_argument("--out", default=str(REPO / "docs" / "images" / "clip_foot_cleanup.png"))
    args = ap.parse_args()
    d = Path(args.data)
    sk = ik.load_skeleton(d / "01.asf")
    mo = ik.load_motion(d / "01_01.amc", sk)
    res = cleanup_feet(sk, mo.values, mo.frame_rate)
    a, b = (int(v) for v in args.frames.split("-"))
    x = np.arange(a, b + 1, dtype=np.float64)
    bone = sk.bone_index(args.bone)
    before = ik.forward_kinematics(sk, mo.values).ends[:, bone]
    after = ik.forward_kinematics(sk, res.values).ends[:, bone]
    ground = np.percentile(before[:, 1], ContactThresholds().ground_percentile)
    speeds = [point_speed(p, mo.frame_rate)[a : b + 1] for p in (before, after)]
    shades = [(c.start, c.end) for c in res.contacts if c.bone == sk.names[bone]]
    img = Image.new("RGB", (W, H), "white")
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=15)
    draw.text(
        (W // 2, 16),
        f"01_01.amc, {sk.names[bone]} end point, frames {a}-{b} (shaded: detected contacts)",
        fill=INK, font=font, anchor="mt",
    )  # fmt: skip
    panel(draw, font, (90, 80, W - 30, 340), x,
          [(before[a : b + 1, 1] - ground, GREY, "source"),
           (after[a : b + 1, 1] - ground, BLUE, "after cleanup")],
          "height above the clip's ground", "file units", shades)  # fmt: skip
    panel(draw, font, (90, 420, W - 30, 680), x,
          [(speeds[0], GREY, "source"), (speeds[1], BLUE, "after cleanup")],
          "speed", "file units per second", shades)  # fmt: skip
    draw.text((W // 2, H - 12), "frame", fill=INK, font=font, anchor="mb")
    img.save(args.out, optimize=True)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
