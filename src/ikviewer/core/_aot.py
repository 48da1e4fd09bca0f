"""The ahead-of-time cache of the kernels: the same numba kernels compiled into one
extension module by numba's own ahead-of-time compiler (``numba.pycc``), so that a
process can run them without importing numba or loading its cache (~0.8 s of CPU for a
one-shot ``ikviewer edit``).

It is a cache, as numba's: ``python -m ikviewer.core.warmup`` builds it
(``core/aot_build.py``) into ``core/__pycache__`` (or the user cache directory when the
package's directory is read-only), under a name holding a hash of the kernels' sources,
numba's, llvmlite's and numpy's versions, the Python ABI and the CPU. A module whose
hash is not today's is never loaded; when there is none (or it fails to load, or
``IKVIEWER_AOT=0``), :func:`entry` returns None and the caller runs the numba kernel,
exactly as without this module. A kernel enters only with the argument types numba
gives the JIT kernel in the warm-up (recorded beside the module): other types take the
JIT kernel too. Same source, same compiler, same CPU features: the same numbers.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import platform
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

import numpy as np

#: this Python's extension module suffix (what sysconfig's EXT_SUFFIX says, without
#: importing sysconfig: ~5 ms of a one-shot command)
_EXT_SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]

#: exported name -> (module under ``core/``, function, the arguments it only reads): the
#: kernels the cache holds. An argument it only reads may also be a read-only array (numba
#: compiles a read-only variant for it, the same code: it differs in typing only)
KERNELS = {
    "solve_frames": ("clip._frames", "solve_frames", (0, 1, 2, 3, 4, 5, 6, 7)),
    "fk_into": ("_fk_kernel", "fk_into", (0, 1, 2)),
    "decimal_parts": ("_amc_kernel", "decimal_parts", (0, 1)),
    "write_frames": ("_amc_kernel", "write_frames", tuple(range(11))),
}
#: the extension module's name (its ``PyInit_`` symbol); the file adds the hash
MODULE = "_ikviewer_aot"
_HERE = Path(__file__).resolve().parent
#: sources whose change makes the cache stale besides the kernel modules (constants the
#: kernels fold in, and the two halves of this cache)
PLAIN_SOURCES = ("solver_constants", "rotations")
EXTRA_SOURCES = (*PLAIN_SOURCES, "_aot", "aot_build")

_loaded: dict | None = None  # name -> (function, spec), once looked for
_LOCK = threading.Lock()


def enabled() -> bool:
    """False when ``IKVIEWER_AOT=0`` (every kernel call then takes numba's JIT)."""
    return os.environ.get("IKVIEWER_AOT", "1") != "0"


def cache_dirs() -> list[Path]:
    """The directories searched for the module, in order (the first writable one is
    where ``aot_build`` writes it): ``IKVIEWER_CACHE_DIR`` alone if set (as numba's
    ``NUMBA_CACHE_DIR``), else ``core/__pycache__`` and the user cache directory."""
    if os.environ.get("IKVIEWER_CACHE_DIR"):
        return [Path(os.environ["IKVIEWER_CACHE_DIR"])]
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return [_HERE / "__pycache__", Path(base) / "ikviewer"]


def _sources(extra: tuple[str, ...] | None = None) -> list[Path]:
    """The kernel modules' files and the ``extra`` ones (names under ``core/``; default
    EXTRA_SOURCES)."""
    from .warmup import KERNEL_MODULES

    return [_HERE / f"{m}.py" for m in (*KERNEL_MODULES, *(extra or EXTRA_SOURCES))]


def hash_sources(h, paths: list[Path] | None = None):
    """``h`` (a hashlib object) updated with the name and text of each of ``paths``
    (default: every source the cache is made from)."""
    for p in _sources() if paths is None else paths:
        h.update(p.name.encode())
        try:
            h.update(p.read_bytes())
        except OSError:
            h.update(b"missing")
    return h


def _version_file(package: str) -> bytes:
    """The text of ``package/_version.py`` (its version), found without importing it
    (nor asking the import hooks: ``_numba_import`` watches for numba)."""
    spec = importlib.machinery.PathFinder.find_spec(package)
    if spec is None or spec.origin is None:
        return b"none"
    try:
        return (Path(spec.origin).parent / "_version.py").read_bytes()
    except OSError:
        return b"unknown"


def cpu_identity() -> str:
    """The CPU as this process can tell it cheaply: on Linux the first processor's
    vendor, model and flags from ``/proc/cpuinfo``; elsewhere ``platform``'s names."""
    keep = ("vendor_id", "model name", "flags", "features", "cpu model", "isa")
    lines = []
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if not line.strip():
                    break
                key = line.split(":", 1)[0].strip().lower()
                if key in keep:
                    lines.append(line.strip())
    except OSError:
        pass
    return "\n".join(lines) or f"{platform.machine()} {platform.processor()}"


def cache_key() -> str:
    """The hash naming today's module (20 hex digits)."""
    h = hash_sources(hashlib.sha256())
    for package in ("numba", "llvmlite"):
        h.update(_version_file(package))
    h.update(np.__version__.encode())
    h.update(f"{sys.version} {_EXT_SUFFIX}".encode())
    h.update(cpu_identity().encode())
    return h.hexdigest()[:20]


def file_name(key: str) -> str:
    return f"{MODULE}-{key}{_EXT_SUFFIX}"


def find() -> Path | None:
    """Today's module file (with its types file beside it), or None."""
    name = file_name(cache_key())
    for d in cache_dirs():
        p = d / name
        if p.is_file() and p.with_suffix(".types").is_file():
            return p
    return None


def _load() -> dict:
    """name -> (function, argument types) of the cache's kernels (empty without one);
    looked for once per process, by one thread."""
    global _loaded
    if _loaded is not None:
        return _loaded
    with _LOCK:
        if _loaded is None:
            _loaded = _read() if enabled() else {}
    return _loaded


def _read() -> dict:
    try:
        path = find()
        if path is None:
            return {}
        import ast

        types = ast.literal_eval(path.with_suffix(".types").read_text())
        spec = importlib.util.spec_from_file_location(f"{__package__}.{MODULE}", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return {n: (getattr(mod, n), t) for n, t in types.items() if hasattr(mod, n)}
    except Exception:  # a broken or foreign file: the JIT kernels, as without a cache
        return {}


@contextmanager
def jit_only():
    """Within: every kernel call takes numba's JIT (the cache is not looked at)."""
    global _loaded
    was, _loaded = _loaded, {}
    try:
        yield
    finally:
        _loaded = was


def available(name: str) -> bool:
    """Whether the cache holds kernel ``name`` (loads the module on the first call)."""
    return name in _load()


def entry(name: str, args: tuple):
    """The ahead-of-time kernel ``name`` if the cache holds it for exactly the types of
    ``args`` (as numba would type them), else None (the caller runs the JIT kernel)."""
    got = _load().get(name)
    if got is None or len(args) != len(got[1]):
        return None
    reads = KERNELS[name][2]
    for i, (spec, x) in enumerate(zip(got[1], args, strict=True)):
        if not _matches(spec, x, i in reads):
            return None
    return got[0]


def _matches(spec, x, read_only_ok: bool) -> bool:
    """Whether ``x`` has the numba type described by ``spec`` (see ``aot_build.spec_of``):
    ``("a", dtype, ndim, layout, mutable)``, ``("t", items)``, ``("s", dtype)``; with
    ``read_only_ok`` an array may also be read-only."""
    kind = spec[0]
    if kind == "a":
        if type(x) is not np.ndarray or x.dtype.str != spec[1] or x.ndim != spec[2]:
            return False
        fl = x.flags
        layout = "C" if fl.c_contiguous else "F" if fl.f_contiguous else "A"
        mutable_ok = fl.writeable == spec[4] or (read_only_ok and not fl.writeable)
        return layout == spec[3] and mutable_ok and fl.aligned
    if kind == "t":
        items = spec[1]
        return (
            type(x) is tuple
            and len(x) == len(items)
            and all(_matches(s, v, read_only_ok) for s, v in zip(items, x, strict=True))
        )
    if kind == "s":
        return _scalar_dtype(x) == spec[1]
    return False


def _scalar_dtype(x) -> str | None:
    """The dtype numba types the scalar ``x`` as (Python bool/int/float as numba does)."""
    t = type(x)
    if t is bool:
        return "|b1"
    if t is int:
        return "<i8" if -(2**63) <= x < 2**63 else None
    if t is float:
        return "<f8"
    if isinstance(x, np.generic) and not isinstance(x, np.ndarray):
        return x.dtype.str
    return None
