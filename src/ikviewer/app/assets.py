"""Where the default skeleton and motions are: one lookup for wheel and editable installs."""

from __future__ import annotations

from pathlib import Path

from ..errors import IkViewerError

DEFAULT_SKELETON = "default.asf"
DEFAULT_POSE = "default_pose.amc"


def assets_dir() -> Path:
    """The ``asf_amc`` assets folder: ``ikviewer/_data/assets/asf_amc`` inside the
    installed package (wheels), else the repository's ``assets/asf_amc`` (editable)."""
    import ikviewer

    candidates = [
        Path(ikviewer.__file__).resolve().parent / "_data" / "assets" / "asf_amc",
        Path(__file__).resolve().parents[3] / "assets" / "asf_amc",
    ]
    for c in candidates:
        if (c / DEFAULT_SKELETON).is_file():
            return c
    raise IkViewerError(
        "default assets not found; looked in: " + ", ".join(str(c) for c in candidates)
    )


def default_files() -> tuple[Path, Path | None]:
    """(default skeleton, its default pose or None)."""
    d = assets_dir()
    pose = d / DEFAULT_POSE
    return d / DEFAULT_SKELETON, pose if pose.is_file() else None
