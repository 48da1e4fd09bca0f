"""The window's file actions: drops, the file dialogs' choices, open/save/bake through
``document``, screenshots. Everything chosen is done at the start of the next frame, on
the GUI thread (GL calls need it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import document, retarget_menu
from .dialogs import DIALOGS, FileDialogs, with_suffix
from .retarget_menu import RETARGET_DIALOGS
from .state import describe_exception


class FileActions:
    """File actions of ``app`` (its state, view and GL context)."""

    def __init__(self, app) -> None:
        self.app = app
        self.dialogs = FileDialogs()
        self._pending: list[tuple[str, str]] = []  # (action, path) for the next frame

    def dropped(self, paths) -> None:
        """Files dropped together open skeletons first, whatever order the file manager
        sent them in (alphabetical: ``jump.amc`` before ``nycu_skeleton.asf``), so that
        each motion loads onto the skeleton dropped with it."""
        self._pending.extend(("open", str(p)) for p in sorted(map(str, paths), key=_open_rank))

    def open_path(self, path: str | Path):
        """Open a file as if dropped on the window or chosen in the dialog."""
        return document.open_path(self.app.state, path, background=self.app.background_loads)

    def show_dialog(self, action: str, folder: str | None = None) -> None:
        """Show the dialog of ``action`` (dialogs.DIALOGS), in ``folder``, else (a save
        dialog) the folder saved to last, else the folder of the files open now."""
        st = self.app.state
        if folder is None:
            saved = self.app.settings.save_folder if DIALOGS[action].save else ""
            folder = saved if saved and Path(saved).is_dir() else ""
        if not folder:
            folder = next(
                (str(Path(p).resolve().parent) for p in (st.motion_path, st.skeleton_path) if p),
                "",
            )
        try:
            self.dialogs.show(action, folder)
        except Exception as exc:  # noqa: BLE001
            st.report_error(f"file dialog unavailable: {exc}")

    def chosen(self, action: str, path: str) -> None:
        """A dialog chose ``path``: a folder chosen to open shows the dialog again in
        it; anything else is done at the start of the next frame."""
        if action == "open" and Path(path).is_dir():
            self.show_dialog(action, str(path))
        else:
            self._pending.append((action, path))

    def run_pending(self) -> None:
        """Do what was chosen or dropped since the last frame; poll the dialogs."""
        pending, self._pending = self._pending, []
        for action, path in pending:
            if DIALOGS[action].save:
                self.app.settings.save_folder = str(Path(path).resolve().parent)
            self._run(action, with_suffix(action, path))
        for action, path in self.dialogs.poll():
            self.chosen(action, path)
        if self.dialogs.failure:
            self.app.state.notice, self.dialogs.failure = self.dialogs.failure, None
        if self.app.state.jobs:
            from .video_export import step_window_exports

            step_window_exports(self.app)  # GL work: on this thread, a share each frame

    def _run(self, action: str, path: str) -> None:
        st = self.app.state
        if action == "open":
            self.open_path(path)
        elif action == "save_pose":
            document.save_pose(st, path)
        elif action == "save_motion":
            document.save_baked_motion(st, path, background=True)
        elif action == "save_clip":
            self.app.clip.save(st, path)
        elif action == "screenshot":
            self.save_view_png(path)
        elif action in RETARGET_DIALOGS:
            retarget_menu.chosen(self.app, action, path)
        elif action == "export_video":
            from .video_export import start_window_export

            start_window_export(self.app, path)

    def save_view_png(self, path: str | Path) -> bool:
        """Render the 3D view (no panels) at the window's size into a PNG."""
        from imgui_bundle import imgui

        from ..render import OffscreenTarget, save_png

        app = self.app
        try:
            io = imgui.get_io()
            w = int(io.display_size.x * io.display_framebuffer_scale.x)
            h = int(io.display_size.y * io.display_framebuffer_scale.y)
            target = OffscreenTarget(app.ctx, (w, h))
            target.render(app.build_scene(), app.view.camera)
            save_png(target.read(), path)
            target.renderer.release()
            target.fbo.release()
            app.ctx.screen.use()
        except Exception as exc:  # noqa: BLE001
            app.state.report_error(describe_exception(exc, path))
            return False
        app.state.notice = f"saved a screenshot to {path}"
        return True


def _open_rank(path: str) -> int:
    """0 for what holds a skeleton (.asf, .bvh), 1 for the rest (motions)."""
    return 0 if "skeleton" in document.OPENABLE.get(Path(path).suffix.lower(), "") else 1


def save_window_png(path: Path) -> None:
    """The last frame of the whole window (panels included) as PNG."""
    from imgui_bundle import hello_imgui

    from ..render import save_png

    img = np.asarray(hello_imgui.final_app_window_screenshot())
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[:, :, :3]
    save_png(np.ascontiguousarray(img, dtype=np.uint8), path)
