"""The retarget's actions and file dialogs (File > Retarget onto..., the Retarget
window's saves): what the menus, buttons and dialogs call (the dialogs are
``dialogs.DIALOGS``'s ``retarget_to``, ``save_retarget``, ``save_map``); the session is
``app.retarget`` (retarget_session.py)."""

from __future__ import annotations

#: the dialogs whose choice :func:`chosen` takes
RETARGET_DIALOGS = ("retarget_to", "save_retarget", "save_map")


def retarget_actions(app) -> dict:
    """The actions: name -> (do it, is it possible now)."""
    files = app.files

    def has_take() -> bool:
        st = app.state
        return st.motion is not None and st.busy is None

    return {
        "retarget": (lambda: files.show_dialog("retarget_to"), has_take),
        "save_retarget": (
            lambda: files.show_dialog("save_retarget"),
            lambda: app.retarget.outcome is not None,
        ),
        "save_map": (lambda: files.show_dialog("save_map"), lambda: app.retarget.active),
    }


def chosen(app, action: str, path: str) -> None:
    """What a retarget dialog does with the path chosen."""
    rs, st = app.retarget, app.state
    if action == "retarget_to":
        rs.open(st, path)
    elif action == "save_retarget":
        rs.save_motion(st, path)
    elif action == "save_map":
        rs.save_map(st, path)
