"""The window's retarget session (File > Retarget onto...): the target, the bone map (part
of the window's undo steps), the core's result, the layout, the pick in the view. The
files and the figures: ``retarget_state``; the panel: ``panels/retarget_panel``."""

from __future__ import annotations

from pathlib import Path

from ..core.retarget import save_map
from .retarget_state import (
    LAYOUTS,
    Outcome,
    Placement,
    Target,
    default_map,
    load_target,
    partner_scene,
    report_error,
    retarget_job,
    write_target_motion,
)
from .saving import saved_line
from .screen_pick import pick_on_screen
from .state import AppState

#: how far from a robot's bone a click on its meshes still takes it, in the robot's sizes
MESH_PICK = 0.05


class RetargetSession:
    """One window's retarget: ``target`` (None: none open), ``bone_map`` {source bone:
    target bone or robot body}, ``outcome`` (the core's motion and report, None until a
    retarget finished), ``layout`` ("side" or "overlay"), ``picking`` (clicks in the view
    edit the map), ``selected`` (the source bone picked, waiting for its target),
    ``stale`` (the take changed since the retarget)."""

    def __init__(self, state: AppState) -> None:
        self.target: Target | None = None
        self.bone_map: dict[str, str] = {}
        self.outcome: Outcome | None = None
        self.placement: Placement | None = None
        self.layout = "side"
        self.picking = False
        self.selected: str | None = None
        self.hovered: int | None = None  # the target's bone under the mouse
        self.stale = False
        self.job = None
        self._source = self._take = None  # the skeleton and motion retargeted
        self._reframe = self._restart = False
        self.window_right = 0.0  # where the Retarget window ends (ImGui pixels)
        state.undo_parts.append((self.undo_value, self.undo_put))

    @property
    def active(self) -> bool:
        return self.target is not None

    # ------------------------------------------------------------- opening
    def open(self, state: AppState, path: str | Path) -> bool:
        """Open ``path`` as the target of the state's take and retarget onto it; errors
        go to the banner (the session stays as it was)."""
        if state.motion is None or state.motion.n_frames < 1:
            state.report_error("Retarget onto: open a take (a motion) first")
            return False
        try:
            target = load_target(path)
            mapping = default_map(state.skeleton, target)
        except Exception as exc:  # noqa: BLE001 - shown in the window
            report_error(state, exc, path)
            return False
        self.close()
        self.target, self.bone_map = target, mapping
        self.start(state)
        return True

    def close(self) -> None:
        """Drop the target (its job is cancelled)."""
        if self.job is not None:
            self.job.cancel()
        self.target = self.outcome = self.placement = self.job = None
        self.bone_map, self.selected, self.hovered, self.stale = {}, None, None, False

    def start(self, state: AppState) -> None:
        """Retarget the state's take now (a job; one running for an older map stops)."""
        if self.job is not None and not self.job.done:
            self.job.cancel()
        target, take = self.target, state.motion

        def done(outcome: Outcome) -> None:
            if self.target is not target:
                return  # closed or replaced meanwhile
            self.outcome, self.stale, self.job = outcome, False, None
            self._source, self._take = state.skeleton, take
            self.placement = Placement.of(state, target, outcome.motion, self.bone_map)
            self._reframe = True
            r = outcome.report
            state.notice = f"retargeted onto {Path(target.path).name}: {r['frames']} frames"

        self.job = retarget_job(state, target, self.bone_map, done)

    # ------------------------------------------------------------------ map
    def set_pair(self, state: AppState, source_bone: str, target_name: str | None) -> None:
        """Map ``source_bone`` onto ``target_name`` (None: unmap it); an undo step; the
        retarget runs again."""
        mapping = dict(self.bone_map)
        if target_name is None:
            mapping.pop(source_bone, None)
        else:
            mapping[source_bone] = target_name
        if mapping == self.bone_map:
            return
        state.checkpoint()
        self.bone_map = mapping
        self.start(state)

    def undo_value(self) -> tuple:
        """The map as an undo step holds it (``AppState.undo_parts``)."""
        path = None if self.target is None else self.target.path
        return (path, tuple(self.bone_map.items()))

    def undo_put(self, value: tuple) -> None:
        """Bring back a map an undo step held (only for the target it was of)."""
        path, items = value
        if self.target is None or path != self.target.path or dict(items) == self.bone_map:
            return
        self.bone_map = dict(items)
        self._restart = True

    # ---------------------------------------------------------------- frame
    def update(self, app) -> None:
        """Once a frame: follow the state (a new skeleton closes the session, a new
        take makes it stale), rerun after an undo, set the view's second character."""
        st, view = app.state, app.view
        if self.target is not None and self._source is not None and st.skeleton is not self._source:
            self.close()
        if self._restart:
            self._restart = False
            if self.target is not None:
                self.start(st)
        self.stale = self.outcome is not None and st.motion is not self._take
        view.partner = self.partner(st)
        if self._reframe and view.partner is not None:
            self._reframe = False
            self.frame_both(app)

    def frame_both(self, app) -> None:
        """Frame the source and the target in the free part right of the Retarget window."""
        from .layout import frame_in_rect
        from .scene_view import framing_points

        x0, y0, x1, y1 = app.free_rect()
        rect = (min(x0 + self.window_right, x1 - 0.4 * (x1 - x0)), y0, x1, y1)
        frame_in_rect(app.view.camera, framing_points(app.state, app.view), app.view_size, rect)

    def partner(self, state: AppState):
        """The target's scene at the frame shown, or None."""
        if self.outcome is None or self.placement is None:
            return None
        marked = None
        if self.selected is not None and self.selected in self.bone_map:
            marked = self._target_bone(self.bone_map[self.selected])
        return partner_scene(
            state,
            self.target,
            self.outcome.motion,
            self.placement,
            frame=state.shown_frame,
            layout=self.layout,
            marked=marked,
            hovered=self.hovered if self.picking else None,
        )

    def _target_bone(self, name: str) -> int | None:
        t = self.target
        try:
            if t.robot is not None:
                return t.robot.origin_bone(t.robot.body_index(name))
            return t.skeleton.bone_index(name)
        except Exception:  # noqa: BLE001 - a name the map holds but the target lacks
            return None

    def set_layout(self, layout: str) -> None:
        if layout in LAYOUTS:
            self.layout = layout

    # -------------------------------------------------------------- picking
    def hit_partner(self, app, mx: float, my: float) -> int | None:
        """The target's bone under pixel (mx, my), or None (a robot's bones are thin
        inside its meshes: a click on a part within :data:`MESH_PICK` of its sizes of a
        bone takes it)."""
        p = app.view.partner
        if p is None:
            return None
        r = p.radius() if p.meshes is None else max(p.radius(), MESH_PICK * p.size())
        return pick_on_screen(app.view.camera, app.view_size, (mx, my), p.starts, p.ends, r)

    def click(self, app, mx: float, my: float, source_bone: int | None) -> bool:
        """A left click in the view while picking: a source bone selects it, then a
        target bone maps the selected one onto it. True when the click was taken."""
        if not self.picking or self.outcome is None:
            return False
        tb = self.hit_partner(app, mx, my)
        if self.selected is not None and tb is not None:
            self.set_pair(app.state, self.selected, self.target.name_of_bone(tb))
            return True
        if source_bone is not None:
            self.selected = app.state.skeleton.names[source_bone]
            return True
        return False

    # --------------------------------------------------------------- saving
    def save_motion(self, state: AppState, path: str | Path) -> bool:
        """Write the target motion (see ``retarget_state.write_target_motion``)."""
        if self.outcome is None:
            state.report_error("no retargeted motion to save yet")
            return False
        try:
            asf = write_target_motion(self.target, self.outcome.motion, path)
        except Exception as exc:  # noqa: BLE001
            report_error(state, exc, path)
            return False
        state.notice = saved_line("the retargeted motion", path, asf)
        return True

    def save_map(self, state: AppState, path: str | Path) -> bool:
        """Write the bone map as JSON (``docs/retargeting.md``'s format)."""
        if self.target is None:
            state.report_error("no bone map to save: retarget onto a skeleton first")
            return False
        source = Path(state.skeleton_path).name if state.skeleton_path else ""
        try:
            save_map(self.bone_map, path, source=source, target=Path(self.target.path).name)
        except Exception as exc:  # noqa: BLE001
            report_error(state, exc, path)
            return False
        state.notice = f"saved the bone map to {path}"
        return True
