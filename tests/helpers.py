"""Small helpers shared by the core tests: synthetic ASF/AMC texts and a slow FK."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np

PAIRS = [
    ("01.asf", "01_01.amc"),
    ("11.asf", "11_01.amc"),
    ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc"),
    ("skeleton.asf", "IK.amc"),
    ("skeleton.asf", "walk.amc"),
    ("skeleton.asf", "running.amc"),
]
SKELETONS = ["01.asf", "11.asf", "HDM_dg.asf", "skeleton.asf"]


def asf_text(
    bones: str,
    hierarchy: str,
    root: str | None = None,
    units: str = "angle deg",
    head: str = ":version 1.10\n:name test\n",
) -> str:
    """A small ASF file from its parts."""
    root = root or "order TX TY TZ RX RY RZ\naxis XYZ\nposition 0 0 0\norientation 0 0 0"
    return (
        f"{head}:units\n{units}\n:root\n{root}\n:bonedata\n{bones}\n"
        f":hierarchy\nbegin\n{hierarchy}\nend\n"
    )


TWO_BONES = """begin
id 1
name a
direction 0 1 0
length 2
axis 0 0 0 XYZ
dof rx ry rz
limits (-90 90) (-90 90) (-90 90)
end
begin
id 2
name b
direction 1 0 0
length 1
axis 0 0 0 XYZ
dof rx
limits (-inf inf)
end"""
TWO_BONES_HIER = "root a\na b"


# ----- an independent slow FK: explicit matrices, recursion by name ---------------------
def _rot(axis: str, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def reference_fk(sk, pose: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{bone name: (start, end)} computed bone by bone from the notes' formulas, using
    only the raw fields of the skeleton (angles, orders, directions) and dicts."""
    deg = pose
    vals = {sk.names[i]: deg[sk.dof_slice(i)] for i in range(sk.n_bones)}

    def euler(order: str, angles_by_axis: dict[str, float]) -> np.ndarray:
        m = np.eye(3)
        for ax in order.lower():
            m = _rot(ax, angles_by_axis[ax]) @ m
        return m

    def frame(i: int) -> np.ndarray:
        a = sk.axis_angles[i]
        return euler(sk.axis_orders[i], {"x": a[0], "y": a[1], "z": a[2]})

    def motion(i: int) -> tuple[np.ndarray, np.ndarray, float]:
        m = np.eye(3)
        t = np.zeros(3)
        extra = 0.0
        for tok, v in zip(sk.dofs[i], vals[sk.names[i]], strict=True):
            if tok[0] == "r":
                m = _rot(tok[1], v) @ m
            elif tok[0] == "t":
                t["xyz".index(tok[1])] += v
            else:
                extra += v
        return m, t, extra

    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    g_of: dict[int, np.ndarray] = {}
    m0, t0, _ = motion(0)
    o = sk.root_orientation
    g_of[0] = m0 @ euler(sk.root_axis_order, {"x": o[0], "y": o[1], "z": o[2]})
    p0 = sk.root_position + t0
    out["root"] = (p0, p0)

    def visit(i: int) -> None:
        for c in sk.children[i]:
            cp = np.eye(3) if i == 0 else frame(i)
            cc = frame(c)
            m, t, extra = motion(c)
            a = g_of[i] @ np.linalg.inv(cp) @ cc
            g_of[c] = a @ m
            s = out[sk.names[i]][1] + a @ t
            d = sk.directions[c] / (np.linalg.norm(sk.directions[c]) or 1.0)
            e = s + g_of[c] @ (np.linalg.inv(cc) @ d) * (sk.lengths[c] + extra)
            out[sk.names[c]] = (s, e)
            visit(c)

    visit(0)
    return out


def run_ikviewer(*args, check: bool = True, cwd=None, timeout: float = 300):
    """``python -m ikviewer ARGS`` in a child process (``cwd``), output captured; with
    ``check``, a non-zero exit fails the test with its stderr."""
    proc = subprocess.run(
        [sys.executable, "-m", "ikviewer", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if check and proc.returncode != 0:
        raise AssertionError(proc.stderr)
    return proc


def run_ikviewer_on_a_terminal(*args, timeout: float = 300) -> tuple[int, str]:
    """``python -m ikviewer ARGS`` with stdout and stderr on a pseudo-terminal of 120
    columns (as in a user's shell); returns (exit status, everything it wrote)."""
    import fcntl
    import os
    import pty
    import struct
    import termios

    main, child = pty.openpty()
    fcntl.ioctl(child, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-m", "ikviewer", *map(str, args)],
        stdin=subprocess.DEVNULL,
        stdout=child,
        stderr=child,
    )
    os.close(child)
    out = b""
    while True:
        try:
            data = os.read(main, 65536)
        except OSError:  # the child closed its side
            break
        if not data:
            break
        out += data
    os.close(main)
    return proc.wait(timeout=timeout), out.decode("utf-8", "replace")


def run_in_window(app, test) -> dict:
    """Run ``test(app, ctx, out)`` in the app's real window (ImGui Test Engine); returns
    what it recorded in ``out``."""
    out: dict = {}
    app.run_test(lambda a, ctx: test(a, ctx, out))
    return out


def wait_for(ctx, cond, frames: int = 600) -> bool:
    """Yield window frames (Test Engine ``ctx``) until ``cond()`` holds, at most
    ``frames``; returns whether it held."""
    for _ in range(frames):
        if cond():
            return True
        ctx.yield_()
    return bool(cond())
