"""Build the ahead-of-time cache of the kernels (``core/_aot.py`` explains it).

``python -m ikviewer.core.aot_build [--force]`` (``python -m ikviewer.core.warmup`` calls
:func:`build` after compiling the JIT kernels). Each kernel of ``_aot.KERNELS`` is
exported with the argument types numba compiled it for in the warm-up (the mutable,
C-contiguous ones), for this machine's CPU name and features, as numba's JIT compiles
it; needs a C compiler (numba's ``pycc`` links the module with it). Without one, or
with an error, nothing is written and the JIT kernels run as before.
"""

from __future__ import annotations

import importlib
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from . import _aot


def spec_of(t):
    """The type description ``_aot._matches`` checks for the numba type ``t``, or None
    when the cache does not take that type."""
    import numpy as np
    from numba import types
    from numba.np.numpy_support import as_dtype

    if isinstance(t, types.Array):
        return ("a", np.dtype(as_dtype(t.dtype)).str, t.ndim, t.layout, bool(t.mutable))
    if isinstance(t, types.BaseTuple) and not isinstance(t, types.BaseNamedTuple):
        items = tuple(spec_of(x) for x in t.types)
        return None if None in items else ("t", items)
    if isinstance(t, (types.Integer, types.Float, types.Boolean)):
        return ("s", np.dtype(as_dtype(t)).str)
    return None


def _chosen_signature(dispatcher, reads):
    """(signature, argument specs) to export for ``dispatcher``: one of the warm-up's
    compilations whose arrays are all mutable but those of the arguments ``reads`` (made
    mutable: the same code), C-contiguous ones first; or None."""
    best = None
    for sig, cres in dispatcher.overloads.items():
        args = tuple(_writable(a) if i in reads else a for i, a in enumerate(sig))
        specs = tuple(spec_of(a) for a in args)
        if None in specs or not all(_mutable(s) for s in specs):
            continue
        score = sum(_loose(s) for s in specs)
        if best is None or score < best[0]:
            best = (score, cres.signature.return_type(*args), specs)
    return None if best is None else best[1:]


def _writable(t):
    """The numba type ``t`` with its arrays mutable."""
    from numba import types

    if isinstance(t, types.Array) and not t.mutable:
        return t.copy(readonly=False)
    if isinstance(t, types.Tuple):
        return types.Tuple(tuple(_writable(x) for x in t.types))
    if isinstance(t, types.UniTuple):
        return types.UniTuple(_writable(t.dtype), t.count)
    return t


def _mutable(spec) -> bool:
    """Whether every array in ``spec`` is mutable."""
    if spec[0] == "t":
        return all(_mutable(s) for s in spec[1])
    return spec[0] != "a" or spec[4]


def _loose(spec) -> int:
    """How many arrays in ``spec`` are not C-contiguous."""
    if spec[0] == "t":
        return sum(_loose(s) for s in spec[1])
    return int(spec[0] == "a" and spec[3] != "C")


@contextmanager
def _as_the_jit():
    """numba's ahead-of-time codegen with the CPU features its JIT uses (pycc gives the
    CPU's name only, and a VM's CPU may lack some of its model's features), and no
    listener of numba's compile events (the warm-up's "first use: compiling" notice)."""
    from numba.core import codegen, event

    cls = codegen.AOTCPUCodegen
    old = cls._customize_tm_features
    cls._customize_tm_features = codegen.JITCPUCodegen._customize_tm_features
    listeners = list(event._registered["numba:compile"])
    for listener in listeners:
        event.unregister("numba:compile", listener)
    try:
        yield
    finally:
        cls._customize_tm_features = old
        for listener in listeners:
            event.register("numba:compile", listener)


def _target_dir() -> Path:
    """The first writable directory of ``_aot.cache_dirs()``."""
    for d in _aot.cache_dirs():
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(d, os.W_OK):
            return d
    raise OSError("no writable cache directory for the ahead-of-time kernels")


def build(force: bool = False, verbose: bool = True) -> Path | None:
    """Build today's module unless it exists (or ``force``); returns its path, or None
    when the build failed (the reason on stderr) or is disabled (``IKVIEWER_AOT=0``)."""
    if not _aot.enabled():
        return None
    have = _aot.find()
    if have is not None and not force:
        if verbose:
            print(f"ikviewer: ahead-of-time kernels up to date: {have}")
        return have
    try:
        return _build(verbose)
    except Exception as exc:  # no C compiler, a numba without pycc...: the JIT stays
        print(f"ikviewer: ahead-of-time kernels not built ({exc})", file=sys.stderr)
        return None


def _build(verbose: bool) -> Path:
    from numba.pycc import CC

    from .warmup import compile_all

    with _aot.jit_only():
        compile_all()  # the JIT kernels' signatures, as the package calls them
    t0 = time.perf_counter()
    key = _aot.cache_key()
    out_dir = _target_dir()
    cc = CC(_aot.MODULE)
    cc.target_cpu = "host"
    cc.verbose = False
    types = {}
    for name, (module, func, reads) in _aot.KERNELS.items():
        dispatcher = getattr(importlib.import_module(f"{__package__}.{module}"), func)
        chosen = _chosen_signature(dispatcher, reads)
        if chosen is None:
            continue
        sig, specs = chosen
        cc.export(name, sig)(dispatcher.py_func)
        types[name] = specs
    final = out_dir / _aot.file_name(key)
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=".aot-build-") as tmp:
        cc.output_dir = tmp
        cc.output_file = final.name
        with _as_the_jit():
            cc.compile()
        final.with_suffix(".types").write_text(repr(types) + "\n")
        os.replace(Path(tmp) / final.name, final)
    for old in out_dir.glob(f"{_aot.MODULE}-*"):
        if not old.name.startswith(final.stem):
            old.unlink(missing_ok=True)
    if verbose:
        print(
            f"ikviewer: ahead-of-time kernels ({', '.join(types)}) built in "
            f"{time.perf_counter() - t0:.1f} s: {final}"
        )
    return final


if __name__ == "__main__":
    build(force="--force" in sys.argv[1:])
