"""The "first use: compiling the numba kernels" notice appears when numba compiles, and
only then (not in an install whose cache holds the kernels a command uses, though others
were never used)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from conftest import ASSETS_DIR

import ikviewer as ik

NOTICE = "compiling the numba kernels"


def _fresh_copy(tmp_path: Path, cached: tuple[str, ...] = ()) -> Path:
    """The package copied without numba's cache, but for the kernel modules ``cached``
    (their cache files copied with their times, so numba takes them)."""
    src = Path(ik.__file__).parent
    dst = tmp_path / "ikviewer"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
    (dst / "core" / "__pycache__").mkdir()
    for name in cached:
        for f in (src / "core" / "__pycache__").glob(f"{name}.*.nb[ic]"):
            shutil.copy2(f, dst / "core" / "__pycache__" / f.name)
    return tmp_path


def _stderr(root: Path, code: str) -> str:
    env = {"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return out.stderr


def test_no_notice_when_the_kernels_used_come_from_the_cache(tmp_path):
    # FK of one pose (_fk_kernel, which calls _kernels); the IK kernels were never used
    root = _fresh_copy(tmp_path, cached=("_kernels", "_fk_kernel"))
    code = (
        "import ikviewer as ik\n"
        f"sk = ik.load_skeleton({str(ASSETS_DIR / 'default.asf')!r})\n"
        "ik.forward_kinematics(sk, sk.rest_pose())\n"
    )
    assert NOTICE not in _stderr(root, code)


def test_the_notice_comes_once_when_numba_compiles(tmp_path):
    root = _fresh_copy(tmp_path)
    code = (
        "import numba\n"
        "from ikviewer.core.warmup import announce_if_cold\n"
        "announce_if_cold()\nannounce_if_cold()\n"
        "print('before', flush=True)\n"
        "numba.njit(lambda x: x + 1)(1)\nnumba.njit(lambda x: x * 2)(1.5)\n"
    )
    lines = _stderr(root, code).splitlines()
    assert len(lines) == 1 and NOTICE in lines[0]
