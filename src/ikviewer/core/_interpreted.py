"""The kernels' own Python source run by the interpreter, without numba.

A process that makes one small call (a one-shot ``ikviewer solve``, a script solving one
chain) would spend far more on ``import numba`` and loading its cache (0.6-0.8 s of CPU)
than on the work (a chain solve takes ~10 ms interpreted). :func:`interpreted` returns a
copy of a kernel module (``_ik_kernel``, ``_kernels``...) executed from the same source
(and the same cached bytecode) with ``numba.njit`` standing for "no decorator": the same
functions, the same arithmetic in the same order, one source. Its relative imports of
other kernel modules get their interpreted copies too; every other import (numpy,
``solver_constants``...) is the real module. The copies are kept apart from the compiled
modules (``sys.modules`` never holds them), so both can be used in one process.

The rule (:func:`interpreted_call`): a kernel call runs interpreted only while the
process has not imported numba, for its first :data:`INTERPRETED_CALLS` calls; after that
numba is loaded and every call is compiled, as a loop or a session wants.
"""

from __future__ import annotations

import builtins
import importlib
import importlib.machinery
import sys
import threading
import types
from pathlib import Path

#: kernel calls a process makes interpreted before it loads numba (a chain solve costs
#: ~10 ms interpreted, importing numba and its cache ~0.6 s: 8 calls stay well under it)
INTERPRETED_CALLS = 8

_HERE = Path(__file__).resolve().parent
_COPIES: dict[str, types.ModuleType] = {}
_LOCK = threading.RLock()  # a copy is made by one thread; the others wait for it whole
_calls = 0


def _njit(*args, **kwargs):
    """``numba.njit`` as "no decorator": ``@njit`` and ``@njit(...)`` both return the
    function itself."""
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return args[0]
    return lambda f: f


#: what ``import numba as nb`` gives inside an interpreted copy
NUMBA_STANDIN = types.SimpleNamespace(njit=_njit, prange=range)


def _import(name, globals=None, locals=None, fromlist=(), level=0):
    """``__import__`` inside an interpreted copy: numba is the stand-in, a relative
    import of a kernel module (``_kernels``, ``_rotations_kernel``...) its copy."""
    if level == 0 and name.split(".")[0] == "numba":
        return NUMBA_STANDIN
    kernel = _kernel_module(name, globals, level)
    if kernel is not None:
        return interpreted(kernel)
    return builtins.__import__(name, globals, locals, fromlist, level)


def _kernel_module(name: str, globals, level: int) -> str | None:
    """The kernel module (a path under ``core/`` without ``.py``, as in
    ``warmup.KERNEL_MODULES``: ``_kernels``, ``tasks/position``...) that a relative
    import inside a copy names, or None."""
    if level == 0:
        return None
    from .warmup import KERNEL_MODULES

    parts = ((globals or {}).get("__package__") or "").split(".")
    parts = parts[: len(parts) - (level - 1)] + (name.split(".") if name else [])
    head = __package__.split(".")
    if parts[: len(head)] != head:
        return None
    rel = "/".join(parts[len(head) :])
    return rel if rel in KERNEL_MODULES else None


def interpreted(name: str) -> types.ModuleType:
    """The interpreted copy of the kernel module ``ikviewer.core.<name>`` (made once;
    ``name`` a path under ``core/`` such as ``_ik_kernel`` or ``tasks/position``)."""
    mod = _COPIES.get(name)
    if mod is not None:
        return mod
    with _LOCK:
        mod = _COPIES.get(name)
        return mod if mod is not None else _make_copy(name)


def _make_copy(name: str) -> types.ModuleType:
    full = f"{__package__}.{name.replace('/', '.')}"
    loader = importlib.machinery.SourceFileLoader(full, str(_HERE / f"{name}.py"))
    mod = types.ModuleType(full)
    mod.__dict__.update(
        __file__=loader.path,
        __package__=full.rpartition(".")[0],
        __builtins__=dict(vars(builtins), __import__=_import),
    )
    _COPIES[name] = mod  # before it runs: the kernel modules it imports may import it
    try:
        exec(loader.get_code(full), mod.__dict__)
    except BaseException:
        del _COPIES[name]
        raise
    return mod


def kernels(name: str) -> types.ModuleType:
    """The kernel module ``ikviewer.core.<name>``: the compiled one once numba is loaded,
    else its interpreted copy (for its constants and plain-Python helpers)."""
    if "numba" in sys.modules:
        return importlib.import_module(f"{__package__}.{name}")
    return interpreted(name)


def interpreted_call() -> bool:
    """Whether the kernel call about to be made runs interpreted (see the module doc);
    counts it."""
    global _calls
    if "numba" in sys.modules or _calls >= INTERPRETED_CALLS:
        return False
    _calls += 1
    return True
