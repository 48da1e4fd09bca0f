"""Help > About: the version, where the settings live and where the documentation is."""

from __future__ import annotations

from pathlib import Path

from imgui_bundle import imgui

from ... import __version__
from ..settings import Settings, config_dir
from ..widgets import tip

#: the documentation pages, by file name, and what each covers
DOCS = (
    ("controls.md", "mouse, keys, menus and panels of the viewer"),
    ("clip-editing.md", "constraints over time, the timeline, foot-skate cleanup"),
    ("ik.md", "the solvers, their options and presets"),
    ("cli.md", "every ikviewer command and option"),
    ("conventions.md", "units, axes and file formats"),
)


def docs_folder() -> Path | None:
    """The ``docs`` folder of the checkout the package runs from, None when there is none
    (an installed wheel: then ``ikviewer --help`` and the project's pages)."""
    d = Path(__file__).resolve().parents[4] / "docs"
    return d if (d / "controls.md").is_file() else None


def about_lines() -> list[tuple[str, str]]:
    """(label, text) rows of the About window."""
    rows = [
        ("version", f"ikviewer {__version__}"),
        ("settings", str(config_dir())),
        (
            "",
            f"{Settings.path().name} (window size, recent files, save folder), "
            f"{Settings.imgui_ini_path().name} (panel layout); "
            "IKVIEWER_CONFIG_DIR moves them",
        ),
    ]
    docs = docs_folder()
    rows.append(("docs", str(docs) if docs else "not installed: see 'ikviewer --help'"))
    rows += [("", f"{name}: {what}") for name, what in DOCS]
    return rows


def about_window(app) -> None:
    """The About window, while ``app.ui.show_about``."""
    ui = app.ui
    if not ui.show_about:
        return
    imgui.set_next_window_size((620, 0), imgui.Cond_.appearing)
    _, ui.show_about = imgui.begin("About ikviewer", True)
    if imgui.begin_table("##about", 2, imgui.TableFlags_.sizing_fixed_fit):
        for label, text in about_lines():
            imgui.table_next_row()
            imgui.table_next_column()
            imgui.text_disabled(label)
            imgui.table_next_column()
            imgui.text_wrapped(text)
        imgui.end_table()
    if imgui.button("Copy settings folder"):
        imgui.set_clipboard_text(str(config_dir()))
    tip("put the settings folder's path on the clipboard")
    docs = docs_folder()
    if docs is not None:
        imgui.same_line()
        if imgui.button("Copy docs folder"):
            imgui.set_clipboard_text(str(docs))
        tip("put the documentation folder's path on the clipboard")
    imgui.end()
