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


def _imports(path, package: str) -> set[str]:
    """The ikviewer modules a file of ``package`` imports anywhere (inside functions too),
    as absolute names."""
    import ast

    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return {m for m in out if m.startswith("ikviewer")}


def test_the_command_line_modules_import_each_other_in_no_circle():
    from pathlib import Path

    import ikviewer

    root = Path(ikviewer.__file__).parent
    files = {f"ikviewer.{p.stem}": p for p in root.glob("cli*.py")}
    for name in ("commands", "video_export"):
        files[f"ikviewer.app.{name}"] = root / "app" / f"{name}.py"
    graph = {}
    for name, path in files.items():
        graph[name] = _imports(path, name.rpartition(".")[0]) & set(files)
    seen, stack = set(), []

    def visit(n):
        assert n not in stack, f"import circle: {' -> '.join(stack[stack.index(n) :] + [n])}"
        if n in seen:
            return
        stack.append(n)
        for m in sorted(graph[n]):
            visit(m)
        stack.pop()
        seen.add(n)

    for n in sorted(graph):
        visit(n)


def test_the_default_frame_rate_is_written_once():
    import ast
    from pathlib import Path

    import ikviewer

    root = Path(ikviewer.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        if path.name == "defaults.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value == 120.0 and type(node.value) is float:
                found.append(f"{path.relative_to(root)}:{node.lineno}")
    assert found == [], "use core.defaults.DEFAULT_FRAME_RATE"
