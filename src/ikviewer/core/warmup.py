"""Compile every numba kernel once (or load it from numba's on-disk cache).

The first call of a kernel in a fresh install compiles it (several seconds for the IK
loop); after that numba's cache makes it a fraction of a second. ``scripts/setup`` runs
``python -m ikviewer.core.warmup`` so that the viewer's first frame never waits for the
compiler. The work is a tiny two-bone skeleton read from text, so every kernel is compiled
for exactly the argument types the package uses. Then it builds the ahead-of-time cache
of the kernels a one-shot command runs (``core/_aot.py``), when it is not fresh.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

#: the modules of compiled kernels, as paths under ``core/`` without ``.py`` (add a new
#: kernel module here); ``cache_is_cold`` checks their numba cache (the notice of a cold
#: start comes from numba's compile events)
KERNEL_MODULES = (
    "_kernels",
    "_fk_kernel",
    "_ik_kernel",
    "_amc_kernel",
    "_body_kernel",
    "_bvh_kernel",
    "_rotations_kernel",
    "clip/_frames",
    "retarget/_kernel",
    "tasks/position",
    "tasks/orientation",
    "tasks/pin",
    "tasks/posture",
    "limits/_joint_kernel",
    "limits/_velocity_kernel",
)
_announced = False


def cache_is_cold() -> bool:
    """True when some kernel module has no numba cache index newer than its source
    (then its first call compiles, ~10 s in all)."""
    here = Path(__file__).parent
    for name in KERNEL_MODULES:
        src = here / f"{name}.py"
        places = [src.parent / "__pycache__"]
        if os.environ.get("NUMBA_CACHE_DIR"):
            places.append(Path(os.environ["NUMBA_CACHE_DIR"]))
        try:
            newest_src = src.stat().st_mtime
        except OSError:
            continue
        found = False
        for place in places:
            pattern = f"{src.stem}.*.nbi"
            hits = place.glob(pattern) if place.name == "__pycache__" else place.rglob(pattern)
            if any(_mtime(p) >= newest_src for p in hits):
                found = True
                break
        if not found:
            return True
    return False


#: the file beside the numba caches that records which kernel sources they were made from
STAMP = "ikviewer-kernels.stamp"


def kernel_sources_digest() -> str:
    """A hash of every kernel module's source and of the plain modules they take
    constants from (``_aot.PLAIN_SOURCES``), 20 hex digits."""
    import hashlib

    from ._aot import PLAIN_SOURCES, _sources, hash_sources

    return hash_sources(hashlib.sha256(), _sources(PLAIN_SOURCES)).hexdigest()[:20]


def _cache_files(name: str) -> list[Path]:
    """numba's cache files (index and data) of the kernel module ``name`` (a path under
    ``core/``): in ``NUMBA_CACHE_DIR`` when it is set (numba then uses it alone, one
    folder per source folder, named ``FOLDER_<sha1 of its path>``), else in the module's
    ``__pycache__``."""
    import hashlib

    src = Path(__file__).parent / f"{name}.py"
    pattern = f"{src.stem}.*.nb[ic]"
    root = os.environ.get("NUMBA_CACHE_DIR")
    if not root:
        return sorted((src.parent / "__pycache__").glob(pattern))
    folder = os.path.dirname(os.path.abspath(src))
    sub = f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"
    return sorted((Path(root) / sub).glob(pattern))


def drop_stale_caches() -> int:
    """numba checks a cached kernel against its own file only, so a kernel compiled with
    another module's code in it (the clip loop with the engine's, every kernel with
    ``solver_constants``) keeps running the old code when only that module changes, in a
    checkout being edited. When the kernel sources differ from what the stamp beside the
    caches says they were made from, this removes every kernel module's numba cache (the
    kernels compile again at their next call) and writes the new stamp. Run by the
    warm-up and at the start of the tests; an installed package never changes its
    sources. Returns how many cache files it removed."""
    root = os.environ.get("NUMBA_CACHE_DIR")
    stamp = Path(root or Path(__file__).parent / "__pycache__") / STAMP
    digest = kernel_sources_digest()
    try:
        if stamp.read_text(encoding="ascii").strip() == digest:
            return 0
    except (OSError, UnicodeDecodeError):
        pass
    removed = 0
    for name in KERNEL_MODULES:
        for f in _cache_files(name):
            try:
                f.unlink()
                removed += 1
            except OSError:
                pass
    try:
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest + "\n", encoding="ascii")
    except OSError:
        pass
    return removed


def _mtime(p: Path) -> float:
    try:
        return p.stat().st_mtime
    except OSError:
        return 0.0


def announce_if_cold() -> None:
    """From now on, say once on stderr that the kernels are being compiled, at the moment
    numba really starts compiling one (a cache miss), and never when every kernel comes
    from numba's cache (``IKVIEWER_QUIET=1`` silences it). Called before a kernel's first
    use; cheap after the first call."""
    global _announced
    if _announced:
        return
    _announced = True
    if os.environ.get("IKVIEWER_QUIET"):
        return
    from numba.core import event

    class CompileNotice(event.Listener):
        """Prints the notice at the first compile it sees (numba's ``numba:compile``
        event fires on a cache miss only)."""

        said = False

        def on_start(self, ev) -> None:
            if self.said:
                return
            self.said = True
            print(
                "ikviewer: first use: compiling the numba kernels "
                "(2-3 minutes on 2 cores, once; cached afterwards)",
                file=sys.stderr,
                flush=True,
            )

        def on_end(self, ev) -> None:
            pass

    event.register("numba:compile", CompileNotice())


_ASF = """:version 1.10
:units
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    name a
    direction 0 1 0
    length 1
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-90 90) (-90 90) (-90 90)
  end
  begin
    name b
    direction 1 0 0
    length 1
    axis 0 0 0 XYZ
    dof rx
  end
:hierarchy
  begin
    root a
    a b
  end
"""
_AMC = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\na 1 2 3\nb 4\n"


def compile_all() -> float:
    """Run every kernel once; returns the seconds it took."""
    from .amc import format_amc, parse_amc
    from .asf import parse_asf
    from .body import solve_body
    from .bvh import parse_bvh
    from .bvh_write import format_bvh
    from .effectors import Effector
    from .fk import forward_kinematics
    from .ik import IKSolver

    drop_stale_caches()
    t0 = time.perf_counter()
    sk = parse_asf(_ASF)
    mo = parse_amc(_AMC * 1, sk, fast=True)
    format_amc(mo)  # the compiled writer (numba is loaded by now)
    forward_kinematics(sk, mo.values)
    forward_kinematics(sk, mo.values[0])
    solver = IKSolver(sk, "a", "b")
    solver.jacobian(mo.values[0])
    solver.solve(mo.values[0], [0.5, 1.2, 0.3])
    solve_body(sk, mo.values[0], [Effector("b", position=[0.5, 1.2, 0.3])])
    parse_bvh(format_bvh(sk, mo))
    import numpy as np

    from ._rotations_kernel import exp_many, log_many

    rot = forward_kinematics(sk, mo.values).rotations[0]
    vec = np.zeros((rot.shape[0], 3))
    log_many(rot, vec)
    exp_many(vec, rot)
    from .clip import warm_up as warm_up_clip
    from .retarget.rest import pairs
    from .retarget.transfer import transfer_rotations

    warm_up_clip()
    transfer_rotations(sk, mo.values, forward_kinematics(sk, mo.values), sk,
                       pairs(sk, sk, {"a": "a", "b": "b"}))  # fmt: skip
    return time.perf_counter() - t0


if __name__ == "__main__":
    from . import _aot
    from .aot_build import build

    with _aot.jit_only():  # numba's own cache complete, whatever the ahead-of-time one holds
        print(f"ikviewer kernels ready in {compile_all():.2f} s")
    build()  # the ahead-of-time cache of the kernels a one-shot command runs (core/_aot.py)
