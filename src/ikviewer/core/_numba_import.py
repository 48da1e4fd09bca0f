"""numba's first import without SciPy's BLAS (0.2-0.4 s less for every process that
runs a kernel, when SciPy is installed).

When numba sets up its CPU target (at the first kernel call or cache load) it imports
``scipy.linalg.cython_blas`` if SciPy is installed, only to decide whether
``np.convolve``-style inner products inside compiled code may call BLAS: that import
loads all of ``scipy.linalg`` and costs more than numba's own import. None of ikviewer's
kernels use BLAS. So the first ``import numba`` after ``ikviewer.core`` is imported runs
with that module marked missing, sets the target up at once, and unmarks it: SciPy
imports normally afterwards (also into numba, which imports it again whenever a kernel
needs BLAS); only those inner products in the process's own compiled code then use
numba's plain loop. A process that imported numba before ikviewer is left as it is.
"""

from __future__ import annotations

import sys

_BLAS = "scipy.linalg.cython_blas"


class _FirstNumbaImport:
    """A meta path finder (no ``importlib.abc`` base: importing that costs more than this
    whole module) that finds nothing itself: it wraps the loader of the first ``numba``
    import."""

    def find_spec(self, name, path=None, target=None):
        if name != "numba":
            return None
        uninstall()
        import importlib.util

        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        real = spec.loader.exec_module

        def exec_module(module):
            blocked = "scipy.linalg" not in sys.modules and _BLAS not in sys.modules
            if not blocked or importlib.util.find_spec("scipy") is None:
                return real(module)
            sys.modules[_BLAS] = None  # "not installed", for this import only
            try:
                real(module)
                try:
                    from numba.core.registry import cpu_target
                except ImportError:  # another numba layout: set up at the first call
                    return
                cpu_target.target_context.refresh()  # what the first kernel call does
            finally:
                if _BLAS in sys.modules and sys.modules[_BLAS] is None:
                    del sys.modules[_BLAS]

        spec.loader.exec_module = exec_module
        return spec


_finder = _FirstNumbaImport()


def install() -> None:
    """Wrap the process's first ``import numba`` (nothing when numba is loaded)."""
    if "numba" not in sys.modules and _finder not in sys.meta_path:
        sys.meta_path.insert(0, _finder)


def uninstall() -> None:
    if _finder in sys.meta_path:
        sys.meta_path.remove(_finder)
