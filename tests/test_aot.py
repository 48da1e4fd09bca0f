"""The ahead-of-time cache of the kernels (``core/_aot.py``): a fresh one gives the JIT
kernels' numbers without loading numba; a missing, stale, broken or disabled one leaves
every command to the JIT kernels, with the same results."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core import _aot
from ikviewer.core.clip import cleanup_feet


@pytest.fixture(scope="module")
def cache() -> Path:
    path = _aot.find()
    if path is None:
        pytest.skip("no fresh ahead-of-time cache here (run python -m ikviewer.core.warmup)")
    return path


@pytest.fixture(scope="module")
def take(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    return sk, ik.load_motion(data_file("01_01.amc"), sk)


def test_a_cleanup_through_the_cache_equals_the_jit_kernels_bit_for_bit(cache, take):
    sk, mo = take
    values = mo.values[300:540]  # a read-only slice of the take, as a command passes it
    aot = cleanup_feet(sk, values)
    with _aot.jit_only():
        jit = cleanup_feet(sk, values)
    assert _aot.available("solve_frames") and _aot.available("fk_into")
    assert np.array_equal(aot.values, jit.values) and aot.contacts == jit.contacts
    assert aot.slide_after == jit.slide_after


def test_the_amc_writer_through_the_cache_writes_the_jit_writers_text(cache, take):
    sk, mo = take
    short = ik.Motion(sk, mo.values[:200], mo.frame_numbers[:200], mo.frame_rate)
    aot = ik.format_amc(short, fast=True)
    with _aot.jit_only():
        assert ik.format_amc(short, fast=True) == aot == ik.format_amc(short, fast=False)


def _run(code: str, cache_dir: Path | None = None, **env) -> list[str]:
    full = dict(os.environ, **env)
    if cache_dir is not None:
        full["IKVIEWER_CACHE_DIR"] = str(cache_dir)
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=full, timeout=300
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.splitlines()[-1].split()


def _edit_code(asf: Path, amc: Path, out: Path) -> str:
    return (
        "import sys\nfrom ikviewer.cli import main\n"
        f"code = main(['edit', {str(asf)!r}, {str(amc)!r}, '--cleanup-feet', "
        f"'--out', {str(out)!r}])\n"
        "print(code, 'numba' in sys.modules)\n"
    )


def test_edit_cleanup_feet_never_loads_numba_with_a_fresh_cache(cache, data_file, tmp_path):
    code = _edit_code(data_file("01.asf"), data_file("01_01.amc"), tmp_path / "a.amc")
    assert _run(code) == ["0", "False"]
    jit = _edit_code(data_file("01.asf"), data_file("01_01.amc"), tmp_path / "j.amc")
    assert _run(jit, IKVIEWER_AOT="0") == ["0", "True"]
    assert (tmp_path / "a.amc").read_bytes() == (tmp_path / "j.amc").read_bytes()


_SOLVE = (
    "import sys\nimport ikviewer as ik\nfrom ikviewer.core.clip import cleanup_feet\n"
    "sk = ik.load_skeleton({asf!r})\nmo = ik.load_motion({amc!r}, sk)\n"
    "r = cleanup_feet(sk, mo.values[:120])\n"
    "print(r.values.tobytes().hex()[:4000], 'numba' in sys.modules)\n"
)


@pytest.mark.parametrize("state", ["stale", "broken", "missing"])
def test_a_stale_broken_or_missing_cache_leaves_the_work_to_the_jit(
    cache, data_file, tmp_path, state
):
    code = _SOLVE.format(asf=str(data_file("01.asf")), amc=str(data_file("01_01.amc")))
    here = tmp_path / "fresh"
    here.mkdir()
    for f in (cache, cache.with_suffix(".types")):
        shutil.copy(f, here / f.name)
    fresh = _run(code, here)
    assert fresh[1] == "False"
    bad = tmp_path / state
    bad.mkdir()
    if state == "stale":  # the module of other sources (another key in its name)
        other = cache.name.replace(cache.name.split("-")[1].split(".")[0], "0" * 20)
        shutil.copy(cache, bad / other)
        shutil.copy(cache.with_suffix(".types"), (bad / other).with_suffix(".types"))
    elif state == "broken":  # today's name, but not a loadable module
        (bad / cache.name).write_bytes(b"not a shared object")
        shutil.copy(cache.with_suffix(".types"), bad / cache.with_suffix(".types").name)
    assert _run(code, bad) == [fresh[0], "True"]


def test_the_cache_key_follows_the_sources_and_the_cpu(cache, monkeypatch):
    key = _aot.cache_key()
    assert cache.name == _aot.file_name(key)
    monkeypatch.setattr(_aot, "cpu_identity", lambda: "another cpu")
    assert _aot.cache_key() != key
    monkeypatch.undo()
    monkeypatch.setattr(_aot, "EXTRA_SOURCES", (*_aot.EXTRA_SOURCES, "options"))
    assert _aot.cache_key() != key


def _relative_imports(path: Path, package: str) -> set[str]:
    """The ikviewer.core modules (as ``tasks/position``) a file imports relatively."""
    import ast

    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            names = [node.module] if node.module else [a.name for a in node.names]
            for n in names:
                out.add(".".join([*base, n]).removeprefix("ikviewer.core.").replace(".", "/"))
    return out


def test_the_cache_key_covers_every_kernel_module_and_what_they_import():
    # a kernel module missing from the key would leave a stale cache in use
    import ast

    from ikviewer.core.warmup import KERNEL_MODULES

    core = Path(_aot.__file__).parent
    numba_users = {
        p.relative_to(core).with_suffix("").as_posix()
        for p in core.rglob("*.py")
        for node in ast.parse(p.read_text()).body  # numba imported at module level
        if isinstance(node, ast.Import) and any(a.name == "numba" for a in node.names)
    }
    assert numba_users <= set(KERNEL_MODULES)
    hashed = {*KERNEL_MODULES, *_aot.EXTRA_SOURCES}
    for m in KERNEL_MODULES:
        package = "ikviewer.core." + m.replace("/", ".").rpartition(".")[0]
        imported = _relative_imports(core / f"{m}.py", package.rstrip("."))
        imported = {i for i in imported if (core / f"{i}.py").is_file()}
        assert imported <= hashed, (m, imported - hashed)
