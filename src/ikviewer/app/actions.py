"""The named actions of the window: what the key map, the menus and the panels' buttons
call (``app.do(name)``), each with the test of whether it can be done now."""

from __future__ import annotations

from collections.abc import Callable

Action = tuple[Callable[[], object], Callable[[], bool]]


def action_table(app) -> dict[str, Action]:
    """Every action of ``app``: name -> (do it, is it possible now)."""
    st = lambda: app.state  # noqa: E731 - the state may be replaced
    always = lambda: True  # noqa: E731
    files = app.files

    def has_motion() -> bool:
        return st().motion is not None and st().motion.n_frames > 1

    def escape() -> None:
        from .imgui_internals import close_open_menus
        from .panels.overlays import dismiss_banner

        if not close_open_menus():
            dismiss_banner(st())

    from .effector_input import effector_actions
    from .retarget_menu import retarget_actions

    return {
        **clip_actions(app),
        **effector_actions(app),
        **retarget_actions(app),
        "frame": (app.frame_camera, always),
        "reset_view": (app.reset_view, always),
        "play": (lambda: st().clock.toggle(), has_motion),
        "prev_frame": (lambda: st().clock.step(-1), has_motion),
        "next_frame": (lambda: st().clock.step(1), has_motion),
        "undo": (lambda: st().undo(), lambda: bool(st().undo_stack)),
        "redo": (lambda: st().redo(), lambda: bool(st().redo_stack)),
        "reset_pose": (lambda: st().reset_pose(), always),
        "reset_target": (lambda: st().reset_target(), always),
        "open": (lambda: files.show_dialog("open"), always),
        "save_pose": (lambda: files.show_dialog("save_pose"), always),
        "save_motion": (lambda: files.show_dialog("save_motion"), has_motion),
        "screenshot": (lambda: files.show_dialog("screenshot"), always),
        "export_video": (lambda: files.show_dialog("export_video"), always),
        "controls": (lambda: setattr(app.ui, "show_controls", True), always),
        "quit": (app.quit, always),
        "escape": (escape, always),
    }


def clip_actions(app) -> dict[str, Action]:
    """The clip edit's actions (``app.clip``, an ``clip_edit.ClipEditor``)."""
    st = lambda: app.state  # noqa: E731
    clip = app.clip

    def editable() -> bool:
        return clip.n_frames > 1 and st().busy is None

    def selected() -> bool:
        return clip.selected is not None and st().busy is None

    return {
        "cleanup_feet": (lambda: clip.cleanup(st()), lambda: editable() and bool(clip.feet)),
        "add_constraint": (lambda: clip.add(st()), editable),
        "set_key": (lambda: clip.set_key(st()), selected),
        "delete_constraint": (lambda: clip.delete(st()), selected),
        "solve_clip": (lambda: clip.solve(st()), lambda: editable() and bool(clip.constraints)),
        "save_clip": (lambda: app.files.show_dialog("save_clip"), editable),
        "toggle_ghost": (lambda: setattr(clip, "show_ghost", not clip.show_ghost), editable),
    }
