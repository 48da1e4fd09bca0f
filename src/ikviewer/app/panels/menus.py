"""The main menu bar: File, Edit, View, Help. Shortcut texts come from the key map."""

from __future__ import annotations

from pathlib import Path

from imgui_bundle import imgui

from ..dialogs import native_dialogs_available
from ..keymap import shortcut
from ..widgets import tip


def _item(app, label: str, action: str) -> None:
    if imgui.menu_item_simple(label, shortcut(action), enabled=app.action_enabled(action)):
        app.do(action)


def menu_bar(app) -> None:
    if not imgui.begin_main_menu_bar():
        return
    if imgui.begin_menu("File"):
        file_menu(app)
        imgui.end_menu()
    if imgui.begin_menu("Edit"):
        for label, action in (
            ("Undo", "undo"),
            ("Redo", "redo"),
            ("Reset pose", "reset_pose"),
            ("Reset target", "reset_target"),
        ):
            _item(app, label, action)
        imgui.end_menu()
    if imgui.begin_menu("Clip"):
        clip_menu(app)
        imgui.end_menu()
    if imgui.begin_menu("View"):
        view_menu(app)
        imgui.end_menu()
    if imgui.begin_menu("Help"):
        _item(app, "Controls", "controls")
        if imgui.menu_item_simple("Documentation, version, settings folder..."):
            app.ui.show_about = True
        tip("where the docs and settings live, and the version")
        imgui.end_menu()
    st = app.state
    name = Path(st.skeleton_path).name if st.skeleton_path else "skeleton"
    if st.motion_path and st.motion_path != st.skeleton_path:  # a BVH holds both: once
        name += f"  +  {Path(st.motion_path).name}"
    imgui.text_disabled(f"   {name}")
    imgui.end_main_menu_bar()


def file_menu(app) -> None:
    _item(app, "Open skeleton or motion...", "open")
    _item(app, "Retarget onto...", "retarget")
    tip("put the take onto another skeleton (ASF, BVH) or a robot (MJCF, URDF) beside it")
    if imgui.begin_menu("Recent files", bool(app.settings.recent_files)):
        for p in list(app.settings.recent_files):
            if imgui.menu_item_simple(p):
                app.open_path(p)
        imgui.end_menu()
    imgui.separator()
    _item(app, "Save pose (AMC or BVH)...", "save_pose")
    _item(app, "Save motion with IK (AMC or BVH)...", "save_motion")
    _item(app, "Save screenshot (PNG)...", "screenshot")
    _item(app, "Export video (MP4 or GIF)...", "export_video")
    imgui.separator()
    changed, native = imgui.menu_item(
        "System file dialogs", "", app.dialogs.native, enabled=native_dialogs_available()
    )
    if changed:
        app.dialogs.native = native
    _item(app, "Quit", "quit")


def view_menu(app) -> None:
    view, pres = app.view, app.presenter
    _item(app, "Frame skeleton", "frame")
    _item(app, "Reset view", "reset_view")
    _, view.show_grid = imgui.menu_item("Ground grid", "", view.show_grid)
    _, view.show_gizmo = imgui.menu_item("Translate gizmo", "", view.show_gizmo)
    changed, full_rate = imgui.menu_item("Panels at full frame rate", "", not pres.throttle_panels)
    if changed:
        pres.throttle_panels = not full_rate
    if imgui.begin_menu("Resolution while moving"):
        for scale, label in ((1.0, "full"), (0.5, "half (default)"), (0.35, "a third")):
            if imgui.menu_item(label, "", pres.interactive_scale == scale)[0]:
                pres.set_interactive_scale(scale)
        imgui.end_menu()


def clip_menu(app) -> None:
    """The clip edit (the timeline's buttons, panels/timeline.py)."""
    for label, action, help_text in (
        ("Clean up feet", "cleanup_feet", "pin every detected foot contact and solve the clip"),
        ("Add constraint", "add_constraint", "a pin on the end bone from this frame, 0.5 s"),
        ("Keyframe at the ball", "set_key", "key the selected constraint here at the ball"),
        ("Delete constraint", "delete_constraint", "delete the selected constraint"),
        ("Solve constraints (preview)", "solve_clip", "solve the clip and show the edit"),
        ("Save edited motion (AMC/BVH + constraints)...", "save_clip", "bake, save + JSON"),
    ):
        _item(app, label, action)
        tip(help_text)
    on = app.clip.show_ghost
    if imgui.menu_item("Ghost of the source", "", on, app.action_enabled("toggle_ghost"))[0]:
        app.do("toggle_ghost")
    tip("draw the source motion's pose beside the edited one")
