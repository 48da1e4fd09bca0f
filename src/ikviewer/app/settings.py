"""User settings of the viewer: a JSON file and the ImGui ini in the user's config dir.

The directory is ``$IKVIEWER_CONFIG_DIR`` when set (tests), else
``$XDG_CONFIG_HOME/ikviewer``, else ``~/.config/ikviewer``. Nothing is ever written to
the working directory.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from ..core.files import write_atomic
from ..errors import IkViewerError
from .config_files import MAX_SETTINGS_BYTES, BadConfig, check_imgui_ini, read_small_text, set_aside

ENV_VAR = "IKVIEWER_CONFIG_DIR"
SETTINGS_NAME = "settings.json"
IMGUI_INI_NAME = "imgui.ini"
MAX_RECENT = 10


def config_dir() -> Path:
    """The directory holding the viewer's settings (not created here)."""
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CONFIG_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".config"
    return base / "ikviewer"


@dataclass
class Settings:
    """What the viewer remembers between runs."""

    window_width: int = 1280
    window_height: int = 720
    recent_files: list[str] = field(default_factory=list)
    #: the folder of the last file saved through a save dialog ("" before the first)
    save_folder: str = ""
    #: one line each about config files set aside (shown in the window; never saved)
    notices: list[str] = field(default_factory=list, compare=False)

    # ------------------------------------------------------------------ files
    @staticmethod
    def path() -> Path:
        return config_dir() / SETTINGS_NAME

    @staticmethod
    def imgui_ini_path() -> Path:
        return config_dir() / IMGUI_INI_NAME

    @classmethod
    def load(cls) -> Settings:
        """Read the settings file; a missing one gives the defaults. A damaged or odd one
        (not JSON, not an object, nested too deep, a FIFO, a folder, a device, over
        64 kB) is set aside and gives the defaults, with a line in ``notices``. Never
        raises, never blocks."""
        path = cls.path()
        try:
            text = read_small_text(path, MAX_SETTINGS_BYTES)
            if text is None:
                return cls()
            try:
                data = json.loads(text)
            except (ValueError, RecursionError):
                raise BadConfig("is not valid JSON") from None
            if not isinstance(data, dict):
                raise BadConfig("does not hold a JSON object")
        except BadConfig as exc:
            return cls(notices=[set_aside(path, str(exc))])
        return cls._from_dict(data)

    @classmethod
    def _from_dict(cls, data: dict) -> Settings:
        out = cls()
        names = {f.name for f in fields(cls)} - {"notices"}
        for k, v in data.items():
            if k in names and isinstance(v, type(getattr(out, k))):
                setattr(out, k, v)
        out.recent_files = [str(p) for p in out.recent_files if isinstance(p, str)][:MAX_RECENT]
        out.window_width = max(200, min(int(out.window_width), 16384))
        out.window_height = max(150, min(int(out.window_height), 16384))
        return out

    def usable_imgui_ini(self) -> Path | None:
        """The imgui.ini path ImGui may use, or None (then ImGui keeps no ini). A bad or
        odd file there (a folder, a FIFO, over 256 kB, repeated sections) is set aside
        first, with a line in ``notices``."""
        path = self.imgui_ini_path()
        usable, notice = check_imgui_ini(path)
        if notice:
            self.notices.append(notice)
        return path if usable else None

    def banner(self, error: str | None = None) -> str | None:
        """``error`` and the notices as one line for the window, or None."""
        parts = ([error] if error else []) + self.notices
        return "; ".join(parts) or None

    def save(self) -> bool:
        """Write the settings atomically; returns False (silently) when it cannot."""
        d = config_dir()
        data = {k: v for k, v in asdict(self).items() if k != "notices"}
        try:
            d.mkdir(parents=True, exist_ok=True)
            write_atomic(d / SETTINGS_NAME, json.dumps(data, indent=2) + "\n")
        except (OSError, IkViewerError):
            return False
        return True

    # ------------------------------------------------------------ recent files
    def add_recent(self, path: str | os.PathLike) -> None:
        """Put ``path`` (made absolute) first in the recent files list."""
        p = str(Path(path).expanduser().resolve())
        self.recent_files = [p] + [r for r in self.recent_files if r != p]
        del self.recent_files[MAX_RECENT:]
