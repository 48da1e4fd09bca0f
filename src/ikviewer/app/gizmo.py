"""ImGuizmo's translate arrows on the ball (View > Translate gizmo): drag an arrow to move
the target along that world axis, a plane square to move it in that plane. The ball itself
stays the viewer's own drag (with its Shift and X/Y/Z modifiers): the gizmo takes the mouse
only over the parts of its arrows and squares that stick out of the ball."""

from __future__ import annotations

import math

import numpy as np
from imgui_bundle import imgui, imguizmo

from . import effector_input


class Gizmo:
    def __init__(self) -> None:
        #: the mouse is over an arrow or the gizmo is being dragged
        self.active = False
        self.using = False
        #: where it was drawn last frame: (x0, y0, x1, y1) framebuffer pixels, origin
        #: bottom-left; "all" while it is dragged (it then draws labels too)
        self.rect: tuple | str | None = None

    def update(self, app) -> None:
        gz = imguizmo.im_guizmo
        view = app.view
        self.rect = None
        w, h = app.view_size
        if not view.show_gizmo or view.drag is not None or w <= 0 or h <= 0:
            self.active = False
            return
        gz.begin_frame()
        gz.set_drawlist(imgui.get_background_draw_list())
        gz.set_rect(0.0, 0.0, w, h)
        gz.set_orthographic(False)
        gz.enable(True)
        cam = view.camera
        vm = gz.Matrix16(cam.view_matrix().T.ravel().tolist())
        proj = gz.Matrix16(cam.projection_matrix(w / h).T.ravel().tolist())
        model = np.eye(4)
        model[:3, 3] = app.state.target
        turn = effector_input.gizmo_rotation(app)  # rotate mode on an effector
        op, mode = gz.OPERATION.translate, gz.MODE.world
        if turn is not None:
            model[:3, :3] = turn
            op = gz.OPERATION.rotate
            mode = gz.MODE.local if app.state.effectors.gizmo_local else gz.MODE.world
        obj = gz.Matrix16(model.T.ravel().tolist())
        was_using = self.using
        changed = gz.manipulate(vm, proj, op, mode, obj)
        self.using = gz.is_using()
        if self.using and not was_using:
            app.state.checkpoint()  # one undo step per gizmo drag, taken before it moves
        if changed and turn is not None:
            effector_input.gizmo_turned(
                app, np.asarray(obj.values, dtype=np.float64).reshape(4, 4).T
            )
        elif changed:
            app.state.set_target(np.asarray(obj.values[12:15], dtype=np.float64))
        op = gz.OPERATION
        parts = (op.translate_x, op.translate_y, op.translate_z)
        if turn is not None:
            parts = (op.rotate_x, op.rotate_y, op.rotate_z, op.rotate_screen)
        self.active = self.using or any(gz.is_over(o) for o in parts)
        self.rect = "all" if self.using else self._bounds(app)

    @staticmethod
    def _bounds(app) -> tuple | None:
        """Framebuffer rectangle around the arrows and planes (ImGuizmo's arrows reach
        about 0.1 of the view's height from the ball), with room to spare."""
        _, h = app.view_size
        x, y = app.screen_position(app.state.target)
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        io = imgui.get_io()
        sx, sy = io.display_framebuffer_scale.x, io.display_framebuffer_scale.y
        r = 0.14 * h + 16.0
        fh = h * sy
        return (
            int(math.floor((x - r) * sx)),
            int(math.floor(fh - (y + r) * sy)),
            int(math.ceil((x + r) * sx)),
            int(math.ceil(fh - (y - r) * sy)),
        )
