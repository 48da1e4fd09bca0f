"""Small rooms: no class over 300 lines and no function over 60 in app/ and render/ (the
figures ``python tools/longest.py`` prints)."""

from __future__ import annotations

import importlib.util


def test_no_class_or_function_in_app_and_render_is_over_its_limit(repo_root, capsys):
    spec = importlib.util.spec_from_file_location("longest", repo_root / "tools" / "longest.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert tool.main([]) == 0, capsys.readouterr().out
