"""The core stays pure: importing the package and its core loads no GL or GUI package."""

from __future__ import annotations

import subprocess
import sys


def test_core_imports_without_any_gl_or_gui_package():
    code = (
        "import sys, ikviewer, ikviewer.core.ik, ikviewer.core.camera, ikviewer.core.picking\n"
        "import ikviewer.cli\n"
        "bad = [m for m in ('moderngl', 'glfw', 'imgui_bundle', 'pyrr', 'glcontext', 'OpenGL')"
        " if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert out == "", f"the core pulled in: {out}"
