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

    # ------------------------------------------------------------------ files
    @staticmethod
    def path() -> Path:
        return config_dir() / SETTINGS_NAME

    @staticmethod
    def imgui_ini_path() -> Path:
        return config_dir() / IMGUI_INI_NAME

    @classmethod
    def load(cls) -> Settings:
        """Read the settings file; a missing or damaged file gives the defaults."""
        try:
            data = json.loads(cls.path().read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return cls()
        if not isinstance(data, dict):
            return cls()
        out = cls()
        names = {f.name for f in fields(cls)}
        for k, v in data.items():
            if k in names and isinstance(v, type(getattr(out, k))):
                setattr(out, k, v)
        out.recent_files = [str(p) for p in out.recent_files if isinstance(p, str)][:MAX_RECENT]
        out.window_width = max(200, min(int(out.window_width), 16384))
        out.window_height = max(150, min(int(out.window_height), 16384))
        return out

    def save(self) -> bool:
        """Write the settings atomically; returns False (silently) when it cannot."""
        d = config_dir()
        try:
            d.mkdir(parents=True, exist_ok=True)
            tmp = d / (SETTINGS_NAME + ".tmp")
            tmp.write_text(json.dumps(asdict(self), indent=2) + "\n", encoding="utf-8")
            os.replace(tmp, d / SETTINGS_NAME)
        except OSError:
            return False
        return True

    # ------------------------------------------------------------ recent files
    def add_recent(self, path: str | os.PathLike) -> None:
        """Put ``path`` (made absolute) first in the recent files list."""
        p = str(Path(path).expanduser().resolve())
        self.recent_files = [p] + [r for r in self.recent_files if r != p]
        del self.recent_files[MAX_RECENT:]
