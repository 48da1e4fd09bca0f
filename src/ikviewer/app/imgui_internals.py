"""Every use of ImGui's internals (the context's window list, the window switcher, error
recovery, popup stack) in one place: what the rest of the shell asks of them."""

from __future__ import annotations

from imgui_bundle import imgui

#: names ImGui and its add-ons give their own windows
DEBUG_WINDOW = "Debug##Default"  # ImGui's implicit window
MENU_BAR_WINDOW = "##MainMenuBar"
GIZMO_WINDOW = "gizmo"  # ImGuizmo's input window (it draws through the background list)
TOOLTIP_PREFIX = "##Tooltip"


def is_tooltip(name: str) -> bool:
    return name.startswith(TOOLTIP_PREFIX)


def last_frame_windows() -> list[tuple[str, tuple[float, float], tuple[float, float]]]:
    """(name, (x, y), (w, h)) of every ImGui window drawn in the last frame (asked
    after NewFrame, when ``was_active`` tells exactly that)."""
    wins = imgui.get_current_context().windows
    out = []
    for i in range(wins.size()):
        win = wins[i]
        if win.was_active:
            out.append((win.name, (win.pos.x, win.pos.y), (win.size.x, win.size.y)))
    return out


def whole_view_dimmed() -> bool:
    """Whether ImGui dims the whole window this frame (a modal popup, the window
    switcher)."""
    if imgui.internal.get_top_most_popup_modal() is not None:
        return True
    return imgui.get_current_context().nav_windowing_target is not None


def close_open_menus() -> bool:
    """Close every open popup and menu; True when one was open."""
    if not imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id):
        return False
    imgui.internal.close_popup_to_level(0, True)
    return True


def store_recovery():
    """ImGui's stacks now, for :func:`recover`."""
    state = imgui.internal.ErrorRecoveryState()
    imgui.internal.error_recovery_store_state(state)
    return state


def recover(state) -> None:
    """End the windows, popups and pushes a failed panel left open (ImGui's own error
    recovery, with its asserts off while it runs)."""
    io = imgui.get_io()
    was = io.config_error_recovery_enable_assert
    io.config_error_recovery_enable_assert = False
    try:
        imgui.internal.error_recovery_try_to_recover_state(state)
    finally:
        io.config_error_recovery_enable_assert = was
