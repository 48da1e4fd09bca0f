"""Small rooms: no class over 300 lines and no function over 60 in app/ and render/ (the
figures ``python tools/longest.py`` prints)."""

from __future__ import annotations

import importlib.util


def test_no_class_or_function_in_app_and_render_is_over_its_limit(repo_root, capsys):
    spec = importlib.util.spec_from_file_location("longest", repo_root / "tools" / "longest.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert tool.main([]) == 0, capsys.readouterr().out


#: over the limits today and being split (take an entry off when it is split)
PENDING = {
    "src/ikviewer/core/body.py:BodySolver.solve",
    "src/ikviewer/core/clip/_frames.py:frame_tasks",
}


def test_the_core_and_the_command_line_keep_the_same_limits(repo_root):
    spec = importlib.util.spec_from_file_location("longest", repo_root / "tools" / "longest.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    src = repo_root / "src" / "ikviewer"
    files = sorted((src / "core").rglob("*.py")) + sorted(src.glob("cli*.py"))
    over = set()
    for path in files:
        for kind, name, n in tool.definitions(path):
            if n > (300 if kind == "class" else 60):
                over.add(f"{path.relative_to(repo_root).as_posix()}:{name}")
    assert over - PENDING == set(), "over the limits (split it)"
