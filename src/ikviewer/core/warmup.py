"""Compile every numba kernel once (or load it from numba's on-disk cache).

The first call of a kernel in a fresh install compiles it (several seconds for the IK
loop); after that numba's cache makes it a fraction of a second. ``scripts/setup`` runs
``python -m ikviewer.core.warmup`` so that the viewer's first frame never waits for the
compiler. The work is a tiny two-bone skeleton read from text, so every kernel is compiled
for exactly the argument types the package uses.
"""

from __future__ import annotations

import time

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
    from .amc import parse_amc
    from .asf import parse_asf
    from .fk import forward_kinematics
    from .ik import IKSolver

    t0 = time.perf_counter()
    sk = parse_asf(_ASF)
    mo = parse_amc(_AMC * 1, sk)
    forward_kinematics(sk, mo.values)
    forward_kinematics(sk, mo.values[0])
    solver = IKSolver(sk, "a", "b")
    solver.jacobian(mo.values[0])
    solver.solve(mo.values[0], [0.5, 1.2, 0.3])
    return time.perf_counter() - t0


if __name__ == "__main__":
    print(f"ikviewer kernels ready in {compile_all():.2f} s")
