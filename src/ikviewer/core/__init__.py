"""The pure core: parsing, skeleton, FK, IK, camera maths and picking (numpy + numba only)."""

from ._numba_import import install as _install_numba_import

_install_numba_import()  # numba's first import skips SciPy's BLAS (see _numba_import)
