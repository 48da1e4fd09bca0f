"""The Retarget window (File > Retarget onto...): the layout, picking, the report's
figures, the bone map (a row per source bone; a row picked, then its target chosen in the
combo or clicked in the view) and the saves. A function of the window's
``retarget_session.RetargetSession``."""

from __future__ import annotations

from pathlib import Path

from imgui_bundle import imgui

from ..layout import MENU_HEIGHT
from ..retarget_state import report_lines
from ..widgets import tip

#: the window's size when it first shows (ImGui pixels)
SIZE = (350.0, 420.0)
#: its top, below the menu and the banner
TOP = MENU_HEIGHT + 58.0
#: what the map's combo offers for "no target bone"
UNMAPPED = "(not mapped)"


def retarget_window(app) -> None:
    """Follow the state (once a frame) and draw the window while a target is open."""
    rs = app.retarget
    rs.update(app)
    if not rs.active:
        return
    imgui.set_next_window_pos((8.0, TOP), imgui.Cond_.first_use_ever)
    imgui.set_next_window_size(SIZE, imgui.Cond_.first_use_ever)
    opened, keep = imgui.begin("Retarget", True)
    rs.window_right = imgui.get_window_pos().x + imgui.get_window_width() if opened else 0.0
    if opened:
        _header(app)
        _figures(app)
        _map_table(app)
    imgui.end()
    if not keep:
        rs.close()


def _header(app) -> None:
    rs, st = app.retarget, app.state
    kind = "robot" if rs.target.robot is not None else "skeleton"
    imgui.text(f"onto {Path(rs.target.path).name} ({kind})")
    if imgui.radio_button("side by side", rs.layout == "side"):
        rs.set_layout("side")
    imgui.same_line()
    if imgui.radio_button("overlaid", rs.layout == "overlay"):
        rs.set_layout("overlay")
    tip("the target beside the source, or over it (drawn at the source's height)")
    _, rs.picking = imgui.checkbox("pick in the view", rs.picking)
    tip("click a source bone, then a target bone: the map sends one onto the other (Ctrl+Z)")
    imgui.same_line()
    imgui.begin_disabled(st.busy is not None)
    if imgui.button("Retarget again"):
        rs.start(st)
    imgui.end_disabled()
    tip("run the retarget again on the take as it is now")
    imgui.begin_disabled(rs.outcome is None)
    if imgui.button("Save motion..."):
        app.do("save_retarget")
    tip("the target's motion: AMC or BVH; a robot's also NPZ or CSV (MuJoCo qpos)")
    imgui.end_disabled()
    imgui.same_line()
    if imgui.button("Save map..."):
        app.do("save_map")
    tip("the bone map as JSON (docs/retargeting.md), for --map")


def _figures(app) -> None:
    rs = app.retarget
    imgui.separator_text("Report")
    if rs.outcome is None:
        imgui.text_disabled("retargeting ..." if rs.job is not None else "no result")
        return
    if rs.stale:
        imgui.text_colored((1.0, 0.75, 0.3, 1.0), "the take changed: Retarget again")
    for line in report_lines(rs.outcome.report):
        imgui.text_wrapped(line)


def _map_table(app) -> None:
    rs, st = app.retarget, app.state
    imgui.separator_text("Bone map (source -> target)")
    # the combo's line is kept when no row is picked, so that picking one does not move
    # the rows under the mouse
    if rs.selected is not None:
        _target_combo(app)
    else:
        imgui.align_text_to_frame_padding()
        imgui.text_disabled("pick a row, then its target bone here or in the view")
    flags = imgui.TableFlags_.row_bg | imgui.TableFlags_.borders_inner_v
    flags |= imgui.TableFlags_.scroll_y
    if not imgui.begin_table("##bonemap", 2, flags, (0.0, -1.0)):
        return
    imgui.table_setup_column("source")
    imgui.table_setup_column("target")
    imgui.table_headers_row()
    for name in st.skeleton.names:
        imgui.table_next_row()
        imgui.table_next_column()
        picked = imgui.selectable(
            f"{name}##map", rs.selected == name, imgui.SelectableFlags_.span_all_columns
        )[0]
        if picked:
            rs.selected = None if rs.selected == name else name
        imgui.table_next_column()
        imgui.text(rs.bone_map.get(name, "-"))
    imgui.end_table()


def _target_combo(app) -> None:
    rs, st = app.retarget, app.state
    current = rs.bone_map.get(rs.selected, UNMAPPED)
    imgui.set_next_item_width(-90)
    if imgui.begin_combo(f"{rs.selected} ->##target", current):
        for name in (UNMAPPED, *rs.target.names):
            if imgui.selectable(name, name == current)[0]:
                rs.set_pair(st, rs.selected, None if name == UNMAPPED else name)
        imgui.end_combo()
    tip("the target bone (a robot's body) this source bone drives; or click it in the view")
