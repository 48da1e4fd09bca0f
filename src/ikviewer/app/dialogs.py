"""File dialogs: one table of actions (title, save or open, file kinds), shown by the
system's dialog (portable-file-dialogs) when there is one, else ImGui's ImFileDialog.

A chosen path is handed back as ``(action, path)`` through :meth:`FileDialogs.poll` (the
window opens a folder chosen in the Open dialog, typed + Enter, in the dialog again).
"""

from __future__ import annotations

import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from .document import OPENABLE, SAVEABLE


@dataclass(frozen=True)
class DialogSpec:
    title: str
    save: bool
    #: (filter name, suffixes with the dot, lower case)
    kinds: tuple[tuple[str, tuple[str, ...]], ...]


_MOTION_KINDS = tuple((name, (suffix,)) for suffix, name in SAVEABLE.items())

DIALOGS: dict[str, DialogSpec] = {
    "open": DialogSpec("Open skeleton or motion", False, (("Mocap files", tuple(OPENABLE)),)),
    "save_pose": DialogSpec("Save pose as AMC or BVH", True, _MOTION_KINDS),
    "save_motion": DialogSpec("Save motion with IK as AMC or BVH", True, _MOTION_KINDS),
    "save_clip": DialogSpec("Save edited motion as AMC or BVH", True, _MOTION_KINDS),
    "screenshot": DialogSpec("Save screenshot", True, (("PNG image", (".png",)),)),
    "export_video": DialogSpec(
        "Export video", True, (("MP4 video", (".mp4",)), ("GIF animation", (".gif",)))
    ),
    # the retarget's (retarget_menu.py)
    "retarget_to": DialogSpec(
        "Retarget onto a skeleton or robot",
        False,
        (("Skeletons and robots", (".asf", ".bvh", ".xml", ".mjcf", ".urdf")),),
    ),
    "save_retarget": DialogSpec(
        "Save the retargeted motion",
        True,
        (*_MOTION_KINDS, ("Robot qpos NPZ", (".npz",)), ("Robot qpos CSV", (".csv",))),
    ),
    "save_map": DialogSpec("Save the bone map", True, (("Bone map JSON", (".json",)),)),
}


def _cases(suffixes) -> list[str]:
    out = []
    for s in suffixes:
        for v in (s.lower(), s.upper()):
            if v not in out:
                out.append(v)
    return out


def imgui_filter(action: str) -> str:
    """ImFileDialog's filter string: each kind in lower and upper case (its match is
    case-sensitive), then every file. It always ends with every file (``.*``): ImFileDialog
    shows the text after the last ``}`` as one more filter, so a string ending in a kind
    showed it twice, once with its braces ("BVH motion (*.bvh){.bvh,.BVH}")."""
    parts = []
    for name, suffixes in DIALOGS[action].kinds:
        shown = " ".join(f"*{s}" for s in suffixes)
        parts.append(f"{name} ({shown}){{{','.join(_cases(suffixes))}}}")
    parts.append(".*")
    return ",".join(parts)


def native_filters(action: str) -> list[str]:
    """portable-file-dialogs' filters: name, patterns, ... (both cases)."""
    out = []
    for name, suffixes in DIALOGS[action].kinds:
        out += [f"{name} ({' '.join(suffixes)})", " ".join(f"*{s}" for s in _cases(suffixes))]
    if not DIALOGS[action].save:
        out += ["All files", "*"]
    return out


def with_suffix(action: str, path: str) -> str:
    """A save path as typed when it ends in a suffix of any of the action's kinds (the
    dialog adds the chosen filter's suffix to a bare name), else with the first kind's
    suffix added."""
    if not DIALOGS[action].save:
        return path
    kinds = DIALOGS[action].kinds
    if any(Path(path).suffix.lower() in suffixes for _, suffixes in kinds):
        return path
    return path + kinds[0][1][0]


def native_dialogs_available() -> bool:
    """Whether portable-file-dialogs has a system dialog to show: on Linux it runs
    zenity, kdialog, matedialog or qarma, so one of them must be installed."""
    if sys.platform in ("win32", "darwin"):
        return True
    return any(shutil.which(p) for p in ("zenity", "kdialog", "matedialog", "qarma"))


#: ImFileDialog's zoom for its icon view (1 is its details view)
ICON_ZOOM = 2.0


class FileDialogs:
    """The open dialogs of a window; ``native`` chooses the system's when there is one."""

    def __init__(self, native: bool | None = None) -> None:
        self.native = native_dialogs_available() if native is None else native
        self._native: dict[str, object] = {}  # system dialogs still open, by action
        self.failure: str | None = None  # why the system dialog was not used, if so
        self._imgui: dict[str, str] = {}  # ImGui dialogs open, by action: their folder

    def showing_at(self, action: str) -> str | None:
        """The folder ImGui's dialog for ``action`` is showing, None when it is closed."""
        return self._imgui.get(action)

    def show(self, action: str, folder: str = "") -> None:
        spec = DIALOGS[action]
        if self.native and action not in self._native and native_dialogs_available():
            try:
                from imgui_bundle import portable_file_dialogs as pfd

                kind = pfd.save_file if spec.save else pfd.open_file
                self._native[action] = kind(spec.title, folder, native_filters(action))
                return
            except Exception as exc:  # noqa: BLE001 - fall back to ImGui's dialog
                self.failure = f"system file dialog failed, using ImGui's: {exc}"
        from imgui_bundle import im_file_dialog as ifd

        dlg = ifd.FileDialog.instance()
        if action in self._imgui:
            dlg.close()
        if not self._imgui:  # its icon view: the details view says every folder's size
            dlg.set_zoom(ICON_ZOOM)  # is 18014398509481984.000 KiB (ImFileDialog's C++)
        if spec.save:
            dlg.save(action, spec.title, imgui_filter(action), folder)
        else:
            dlg.open(action, spec.title, imgui_filter(action), False, folder)
        self._imgui[action] = folder

    def close_all(self) -> None:
        """End the system dialogs still open (at quit: nothing waits for them)."""
        for native in self._native.values():
            try:
                native.kill()
            except Exception:  # noqa: BLE001 - it may have ended already
                pass
        self._native.clear()

    def poll(self) -> list[tuple[str, str]]:
        """(action, path) of the dialogs that closed with a choice this frame."""
        from imgui_bundle import im_file_dialog as ifd
        from imgui_bundle import imgui

        got = []
        for action, native in list(self._native.items()):
            if native.ready(0):  # system dialogs run in their own process: no waiting
                del self._native[action]
                res = native.result()
                path = res[0] if isinstance(res, list) and res else res
                if isinstance(path, str) and path:
                    got.append((action, path))
        dlg = ifd.FileDialog.instance()
        cols = (imgui.Col_.window_bg, imgui.Col_.popup_bg)  # opaque over the 3D view
        for col in cols:
            bg = imgui.get_style().color_(col)
            imgui.push_style_color(col, (bg.x, bg.y, bg.z, 1.0))
        try:
            done = [a for a in DIALOGS if dlg.is_done(a)]
        finally:
            imgui.pop_style_color(len(cols))
        for action in done:
            path = dlg.get_result().path() if dlg.has_result() else None
            dlg.close()
            self._imgui.pop(action, None)
            if path:
                got.append((action, str(path)))
        return got
