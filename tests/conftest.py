"""Shared pytest fixtures: where the real ASF/AMC data and the default assets live.

The real data is never part of the repository. It is looked up in the directory named by
the ``IKVIEWER_DATA`` environment variable, else in ``../shared/data/asf_amc`` next to the
repository root; tests that need it are skipped when it is absent.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
ASSETS_DIR = REPO_ROOT / "assets" / "asf_amc"
_SKIP_MSG = "real ASF/AMC data not found: set IKVIEWER_DATA or put it at ../shared/data/asf_amc"


def pytest_sessionstart(session) -> None:
    """numba caches made from other kernel sources would run old code in an edited
    checkout: ``warmup.drop_stale_caches`` removes them before any test compiles."""
    from ikviewer.core.warmup import drop_stale_caches

    drop_stale_caches()


def _find_data_dir() -> Path | None:
    env = os.environ.get("IKVIEWER_DATA")
    candidate = Path(env) if env else REPO_ROOT.parent / "shared" / "data" / "asf_amc"
    return candidate if candidate.is_dir() else None


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """Directory of the real ASF/AMC files; skips the test when it is not there."""
    d = _find_data_dir()
    if d is None:
        pytest.skip(_SKIP_MSG)
    return d


@pytest.fixture(scope="session")
def data_file(data_dir: Path) -> Callable[[str], Path]:
    """Factory: ``data_file("01.asf")`` is the path of one real data file; skips the
    test when that file is missing."""

    def get(name: str) -> Path:
        p = data_dir / name
        if not p.is_file():
            pytest.skip(f"real data file {name!r} not found in {data_dir}")
        return p

    return get


@pytest.fixture(scope="session")
def assets_dir() -> Path:
    """The project's own default assets, ``assets/asf_amc``."""
    return ASSETS_DIR


@pytest.fixture(scope="session")
def default_asf() -> Path:
    """Path of the project's default skeleton, ``assets/asf_amc/default.asf``."""
    return ASSETS_DIR / "default.asf"


@pytest.fixture()
def config_dir(tmp_path, monkeypatch) -> Path:
    """A fresh settings folder for the viewer (``IKVIEWER_CONFIG_DIR``) and a fresh
    working folder, so a test neither reads nor writes the user's files. Window tests use
    it for every test (``pytestmark = pytest.mark.usefixtures("config_dir")``)."""
    d = tmp_path / "config"
    monkeypatch.setenv("IKVIEWER_CONFIG_DIR", str(d))
    monkeypatch.chdir(tmp_path)  # nothing may be written here
    return d


@pytest.fixture(scope="session")
def g1_dir(data_dir: Path) -> Path:
    """The Unitree G1 description in shared data (``robots/unitree_g1`` beside the ASF/AMC
    folder); skips the test when it is not there."""
    d = data_dir.parent / "robots" / "unitree_g1"
    if not (d / "g1_mocap_29dof.xml").is_file():
        pytest.skip(f"the G1 robot description was not found in {d}")
    return d
