"""Small ImGui helpers shared by the panels: tooltips, a logarithmic slider that moves
smoothly with the mouse, the convergence plot's axes (a pure function)."""

from __future__ import annotations

import math

import numpy as np
from imgui_bundle import imgui

#: the smallest error the plot shows (log scale)
PLOT_FLOOR = 1e-12


def tip(text: str) -> None:
    """A tooltip on the last item: what it does and its unit."""
    imgui.set_item_tooltip(text)


def fit_line(text: str, width: float, measure=None) -> str:
    """``text``'s first line, cut to fit ``width`` pixels with "..." at its end when it
    is wider (``measure(text)``: its width, ImGui's text size by default)."""
    measure = measure or (lambda t: imgui.calc_text_size(t).x)
    line = text.split("\n", 1)[0]
    cut = line != text
    if not cut and measure(line) <= width:
        return line
    lo, hi = 0, len(line)  # the longest prefix that fits with the dots
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if measure(line[:mid].rstrip() + "...") <= width:
            lo = mid
        else:
            hi = mid - 1
    return line[:lo].rstrip() + "..."


def log_slider(label: str, value: float, lo: float, hi: float, shown: str) -> tuple[bool, float]:
    """A slider over ``[lo, hi]`` (> 0) on a log scale that moves smoothly with the mouse:
    it slides ``log10(value)`` linearly and shows ``shown`` (already formatted) as its
    text, so ImGui neither rounds the value to a format nor applies its logarithmic
    slider's decimal-precision dead zone (which an ``%e`` format sets to 10)."""
    a, b = math.log10(lo), math.log10(hi)
    v = min(max(value, lo), hi)
    text = shown.replace("%", "%%")
    changed, x = imgui.slider_float(label, math.log10(v), a, b, text)
    return changed, float(min(max(10.0**x, lo), hi))


def plot_axes(history) -> tuple[tuple[float, float], tuple[float, float], list[float]]:
    """The convergence plot's axes for an error history (iterations since the last
    change): ``((x0, x1), (y0, y1), y_ticks)``. x runs from iteration 0 to at least 1; y
    is a log range of whole decades around the finite positive errors (at least one
    decade); the ticks are labelled values: 1, 2 and 5 per decade over up to two decades
    (so an error within one decade still has labels), else every decade or so, at most
    five. An empty history gives the decade 1e-3..1e-2."""
    h = np.asarray(history, dtype=np.float64).ravel()
    h = np.maximum(h[np.isfinite(h)], PLOT_FLOOR)
    x1 = float(max(1, h.size - 1))
    if h.size == 0:
        lo, hi = -3, -2
    else:
        lo = math.floor(math.log10(float(h.min())))
        hi = max(lo + 1, math.ceil(math.log10(float(h.max()))))
    if h.size and float(h.max()) <= PLOT_FLOOR:  # solved exactly: one tick, "0"
        return (0.0, x1), (PLOT_FLOOR, 10.0 * PLOT_FLOOR), [PLOT_FLOOR]
    if hi - lo <= 2:
        ticks = [m * 10.0**k for k in range(lo, hi) for m in (1, 2, 5)] + [10.0**hi]
    else:
        step = math.ceil((hi - lo) / 4)
        ticks = [10.0**k for k in range(lo, hi + 1, step)]
    return (0.0, x1), (10.0**lo, 10.0**hi), ticks


def tick_labels(ticks) -> list[str]:
    """The plot's y labels: ``1e-3``, ``5e-4``...; the floor (an error of 0) is ``0``."""
    out = []
    for t in ticks:
        text = f"{t:.0e}".replace("e-0", "e-").replace("e+0", "e")
        out.append("0" if t <= PLOT_FLOOR else text)
    return out
