"""Real X input for window tests: xdotool sends the key and mouse events through the X
server (pytest-xvfb's), so they reach the viewer as a user's do, through GLFW's event
poll and ImGui's input queue (the ImGui Test Engine bypasses both)."""

from __future__ import annotations

import shutil
import subprocess

import pytest


def need_xdotool() -> None:
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed")


def xdotool(*args: str) -> None:
    """Run one xdotool command line to its end (its events are then queued in X)."""
    subprocess.run(["xdotool", *args], check=True, timeout=30)


def screen_point(app, x: float, y: float) -> tuple[int, int]:
    """Screen pixel of the window point (x, y) (ImGui coordinates)."""
    import glfw

    wx, wy = glfw.get_window_pos(app.window)
    return int(wx + x), int(wy + y)


def item_centres(app_factory, *refs: str) -> list[tuple[float, float]]:
    """Where the ImGui Test Engine finds the items ``refs`` in a window of a fresh
    ``app_factory()`` (window coordinates of their centres): the plain runs that real input
    needs cannot ask the engine."""
    out = []

    def find(app, ctx):
        ctx.yield_(10)
        for ref in refs:
            c = ctx.item_info(ref).rect_full.get_center()
            out.append((float(c.x), float(c.y)))

    app_factory().run_test(find)
    return out
