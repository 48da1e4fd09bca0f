"""The viewer's config files: a bad or odd one never stops or stalls the viewer; it is
set aside (renamed) and the defaults are used, with a notice for the window."""

from __future__ import annotations

import json
import os

import pytest

from ikviewer.app.settings import Settings


@pytest.fixture
def config(tmp_path, monkeypatch):
    d = tmp_path / "config"
    d.mkdir()
    monkeypatch.setenv("IKVIEWER_CONFIG_DIR", str(d))
    return d


def _bad_settings(kind: str, path) -> None:
    if kind == "deep":
        path.write_text("[" * 100_000)
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "zero":
        path.symlink_to("/dev/zero")
    elif kind == "folder":
        path.mkdir()
    elif kind == "huge":
        path.write_text(json.dumps({"recent_files": ["x" * 1000] * 1000}))
    elif kind == "list":
        path.write_text("[1, 2]")
    elif kind == "latin1":
        path.write_bytes(b'{"a": "\xe9"}')


@pytest.mark.parametrize("kind", ["deep", "fifo", "zero", "folder", "huge", "list", "latin1"])
def test_a_bad_settings_file_is_set_aside_and_defaults_used(config, kind):
    path = config / "settings.json"
    _bad_settings(kind, path)
    s = Settings.load()
    assert (s.window_width, s.window_height, s.recent_files) == (1280, 720, [])
    assert not os.path.lexists(path) and os.path.lexists(config / "settings.json.bad")
    assert len(s.notices) == 1 and "settings.json" in s.notices[0]
    assert "settings.json.bad" in s.notices[0]


def test_a_second_bad_file_does_not_overwrite_the_first_set_aside(config):
    for _ in range(2):
        (config / "settings.json").write_text("{not json")
        Settings.load()
    assert sorted(p.name for p in config.iterdir()) == ["settings.json.bad", "settings.json.bad-2"]


def test_good_settings_load_without_notice_and_save_without_it(config):
    (config / "settings.json").write_text(json.dumps({"window_width": 999}))
    s = Settings.load()
    assert s.window_width == 999 and s.notices == []
    s.notices.append("something")
    assert s.save()
    assert "notices" not in json.loads((config / "settings.json").read_text())


def _bad_ini(kind: str, path) -> None:
    if kind == "repeated":
        path.write_text("[Window][IK]\nPos=0,0\nSize=10,10\n\n" * 100_000)  # ~4 MB
    elif kind == "repeated-small":
        path.write_text("[Window][IK]\nPos=0,0\n\n[Window][IK]\nPos=1,1\n")
    elif kind == "folder":
        path.mkdir()
        (path / "inside").write_text("x")
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "zero":
        path.symlink_to("/dev/zero")


@pytest.mark.parametrize("kind", ["repeated", "repeated-small", "folder", "fifo", "zero"])
def test_a_bad_imgui_ini_is_set_aside_and_the_path_stays_usable(config, kind):
    path = config / "imgui.ini"
    _bad_ini(kind, path)
    s = Settings.load()
    assert s.usable_imgui_ini() == path
    assert not os.path.lexists(path) and os.path.lexists(config / "imgui.ini.bad")
    assert len(s.notices) == 1 and "imgui.ini.bad" in s.notices[0]


def test_a_good_imgui_ini_is_kept(config):
    text = "[Window][IK]\nPos=0,0\n\n[Docking][Data]\n\n[Layout]\nx=1\n"
    (config / "imgui.ini").write_text(text)
    s = Settings.load()
    assert s.usable_imgui_ini() == config / "imgui.ini" and s.notices == []
    assert (config / "imgui.ini").read_text() == text


def test_an_imgui_ini_that_cannot_be_set_aside_is_not_used(config):
    (config / "imgui.ini").mkdir()
    config.chmod(0o500)  # no renaming inside
    try:
        if os.access(config, os.W_OK):
            pytest.skip("running as a user who may write anywhere")
        s = Settings.load()
        assert s.usable_imgui_ini() is None and "ignored" in s.notices[0]
    finally:
        config.chmod(0o700)


def test_the_notices_make_one_banner_line_after_any_error():
    s = Settings(notices=["settings.json is not valid JSON: set aside"])
    assert s.banner() == "settings.json is not valid JSON: set aside"
    assert (
        s.banner("bad.amc:3: oops") == "bad.amc:3: oops; settings.json is not valid JSON: set aside"
    )
    assert Settings().banner() is None


def test_the_viewer_shows_the_notice_and_uses_the_freed_ini_path(config, default_asf):
    pytest.importorskip("imgui_bundle")
    from ikviewer.app.document import state_from_files
    from ikviewer.app.viewer import ViewerApp

    (config / "settings.json").write_text("[" * 100_000)
    _bad_ini("repeated", config / "imgui.ini")
    settings = Settings.load()
    app = ViewerApp(state_from_files(default_asf), settings=settings, save_settings=False)
    params = app.build_runner_params()
    assert params.ini_filename == str(config / "imgui.ini") and not params.ini_disable
    assert "settings.json.bad" in app.state.error and "imgui.ini.bad" in app.state.error
