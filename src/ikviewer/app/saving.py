"""Writing a motion the viewer saves (the pose, the motion with IK, the edited clip): the
kind the file name says (``core.formats.save_motion_file``), and, for an AMC of a
skeleton that came from a BVH, that skeleton as an ASF beside it (as ``ikviewer convert``
does), so that the AMC can be opened again without the BVH."""

from __future__ import annotations

from pathlib import Path

from ..core.asf import save_skeleton
from ..core.formats import acclaim_motion, acclaim_skeleton, is_bvh, save_motion_file
from ..core.skeleton import Motion


def skeleton_beside(path: str | Path, skeleton_path: str | Path | None) -> Path | None:
    """Where the ASF written with an AMC at ``path`` goes (``NAME.asf``), None when the
    skeleton has a file an AMC can be opened with (``skeleton_path`` is no BVH) or
    ``path`` is a BVH (it holds its skeleton)."""
    if skeleton_path is None or not is_bvh(skeleton_path) or is_bvh(path):
        return None
    return Path(path).with_suffix(".asf")


def write_motion(motion: Motion, path: str | Path, skeleton_path: str | Path | None) -> Path | None:
    """Write ``motion`` at ``path`` by its suffix (``.bvh``: BVH, else AMC); with
    :func:`skeleton_beside`, the skeleton as ASF there too. Returns that ASF's path or
    None. Raises the writers' errors."""
    asf = skeleton_beside(path, skeleton_path)
    if asf is None:
        save_motion_file(motion, path)
        return None
    sk = acclaim_skeleton(motion.skeleton)
    save_skeleton(sk, asf)
    save_motion_file(acclaim_motion(motion, sk), path)
    return asf


def saved_line(what: str, path: str | Path, asf: Path | None) -> str:
    """The notice after a save: ``saved the pose to P`` (``, its skeleton to A``)."""
    line = f"saved {what} to {path}"
    return line if asf is None else f"{line} (its skeleton to {asf.name} beside it)"
