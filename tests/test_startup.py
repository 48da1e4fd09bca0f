"""Start-up: ``import ikviewer`` and one-shot commands load only what they use."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ASSETS_DIR
from helpers import SKELETONS, TWO_BONES, TWO_BONES_HIER, asf_text

import ikviewer as ik
from ikviewer.core.fk import rest_positions

ASF, AMC = str(ASSETS_DIR / "default.asf"), str(ASSETS_DIR / "wave.amc")


def _modules_after(code: str) -> set[str]:
    """The top-level modules a fresh interpreter has loaded after running ``code``."""
    probe = code + "\nimport sys\nprint(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    return set(out.split("\n")[-2].split())


def test_import_ikviewer_loads_neither_numpy_nor_numba():
    loaded = _modules_after("import ikviewer")
    assert "ikviewer" in loaded and not {"numpy", "numba"} & loaded


def test_info_on_a_skeleton_and_motion_does_not_load_numba():
    code = "import contextlib, io\nfrom ikviewer.cli import main\n"
    code += f"with contextlib.redirect_stdout(io.StringIO()):\n    main(['info', {ASF!r}, {AMC!r}])"
    loaded = _modules_after(code)
    assert "numpy" in loaded and "numba" not in loaded


def test_the_help_loads_no_numpy():
    code = "from ikviewer.cli import build_parser\nbuild_parser().format_help()"
    assert "numpy" not in _modules_after(code)


def test_every_public_name_resolves_and_unknown_names_raise():
    for name in ik.__all__:
        assert getattr(ik, name) is not None
    assert set(ik.__all__) <= set(dir(ik))
    with pytest.raises(AttributeError, match="no_such_name"):
        ik.no_such_name  # noqa: B018


def _check_rest(sk) -> None:
    fk = ik.forward_kinematics(sk, sk.rest_pose())
    starts, ends = rest_positions(sk)
    assert np.allclose(starts, fk.starts, atol=1e-9) and np.allclose(ends, fk.ends, atol=1e-9)


def test_rest_positions_match_the_compiled_fk_on_the_bundled_skeleton():
    _check_rest(ik.load_skeleton(ASF))


@pytest.mark.parametrize("asf", SKELETONS)
def test_rest_positions_match_the_compiled_fk_on_real_skeletons(data_file, asf):
    _check_rest(ik.load_skeleton(data_file(asf)))


def test_rest_positions_follow_a_turned_and_moved_root():
    root = "order TX TY TZ RX RY RZ\naxis ZXY\nposition 1 -2 3\norientation 10 -35 80"
    bones = TWO_BONES.replace("axis 0 0 0 XYZ\ndof rx\n", "axis 20 30 40 YZX\ndof rx\n")
    _check_rest(ik.parse_asf(asf_text(bones, TWO_BONES_HIER, root=root)))


def test_a_fresh_copy_of_the_package_knows_its_kernel_cache_is_cold(tmp_path):
    src = Path(ik.__file__).parent
    shutil.copytree(src, tmp_path / "ikviewer", ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "from ikviewer.core.warmup import announce_if_cold, cache_is_cold\n"
        "print(cache_is_cold())\nannounce_if_cold()"
    )
    env = {"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert out.stdout.strip() == "True", out.stderr
    assert out.stderr == ""  # nothing compiled yet: no notice (test_compile_notice.py)


def test_the_installed_tree_with_a_warm_cache_says_nothing():
    from ikviewer.core.warmup import cache_is_cold

    if cache_is_cold():
        pytest.skip("numba's cache is cold here (run python -m ikviewer.core.warmup)")
    code = "from ikviewer.core.warmup import announce_if_cold\nannounce_if_cold()"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stderr == ""
