"""Kernel caches made from other kernel sources are dropped: numba checks a cached
kernel against its own file only, so the clip loop's cache kept the old engine after
``_body_kernel.py`` changed (seen in a developer checkout)."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from ikviewer.core import warmup


def _fake_caches(root: Path) -> list[Path]:
    """Cache files as numba lays them out under NUMBA_CACHE_DIR (a folder per source
    folder, ``NAME_<sha1 of its path>``), for two kernel modules of the package and one
    of another package's folder of the same name."""
    core = os.path.dirname(os.path.abspath(warmup.__file__))
    clip = os.path.join(core, "clip")

    def sub(folder: str) -> Path:
        return root / f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"

    mine = [
        sub(core) / "_body_kernel.body_solve-1000.py311.nbi",
        sub(clip) / "_frames.solve_frames-150.py311.1.nbc",
    ]
    other = sub("/elsewhere/pkg/clip") / "_frames.f-1.py311.nbi"
    for p in [*mine, other]:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"x")
    return [*mine, other]


def test_caches_from_other_sources_are_removed_once(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    body, frames, other = _fake_caches(tmp_path)
    (tmp_path / warmup.STAMP).write_text("0" * 20 + "\n")  # made from other sources
    assert warmup.drop_stale_caches() == 2
    assert not body.exists() and not frames.exists() and other.exists()
    assert (tmp_path / warmup.STAMP).read_text().strip() == warmup.kernel_sources_digest()
    again = _fake_caches(tmp_path)  # caches written from today's sources
    assert warmup.drop_stale_caches() == 0 and all(p.exists() for p in again)


def test_caches_with_no_stamp_are_not_trusted(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    body, frames, _other = _fake_caches(tmp_path)
    assert warmup.drop_stale_caches() == 2 and not body.exists() and not frames.exists()
