"""A process's first chain solves run the kernel's own source interpreted (no numba to
load), with the compiled kernel's results, and later solves run compiled."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core import _interpreted
from ikviewer.core.ik import IKSolver


def _fresh(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    return out.stdout


def test_a_one_shot_solve_command_does_not_load_numba(data_file):
    asf = str(data_file("01.asf"))
    code = (
        "import contextlib, io, sys\nfrom ikviewer.cli import main\nbuf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf):\n"
        f"    main(['solve', {asf!r}, '--start', 'lowerback', '--end', 'rhand',"
        " '--target', '5', '15', '-10'])\n"
        "print('numba' in sys.modules)\nprint(buf.getvalue())\n"
    )
    out = _fresh(code)
    assert out.startswith("False\n") and "status: converged" in out


def test_solves_go_compiled_after_the_first_few(data_file):
    asf = str(data_file("01.asf"))
    code = (
        "import sys\nimport ikviewer as ik\nfrom ikviewer.core import _interpreted\n"
        f"sk = ik.load_skeleton({asf!r})\ns = ik.IKSolver(sk, 'lowerback', 'rhand')\n"
        "seen = []\n"
        "for k in range(_interpreted.INTERPRETED_CALLS + 1):\n"
        "    s.solve(sk.rest_pose(), [5, 15, -10 + k])\n"
        "    seen.append('numba' in sys.modules)\n"
        "print(seen.count(False), seen[-1])\n"
    )
    assert _fresh(code).split() == [str(_interpreted.INTERPRETED_CALLS), "True"]


@pytest.mark.parametrize(
    "chain, options",
    [
        (("lowerback", "rhand"), {}),
        (("root", "lfoot"), {"method": "pinv", "use_limits": False}),
        (("thorax", "lthumb"), {"method": "dls-adaptive", "max_iterations": 300}),
    ],
)
def test_the_interpreted_kernel_gives_the_compiled_results_bit_for_bit(data_file, chain, options):
    sk = ik.load_skeleton(data_file("01.asf"))
    rng = np.random.default_rng(7)
    solver = IKSolver(sk, *chain, include_root=chain[0] == "root")
    solver.solve(sk.rest_pose(), [0, 10, 0], **options)  # packs the options
    from ikviewer.core._ik_kernel import ik_solve_packed as compiled

    interpreted = _interpreted.interpreted("_ik_kernel").ik_solve_packed
    for _ in range(6):
        pose = sk.rest_pose() + rng.uniform(-0.3, 0.3, sk.n_dofs)
        target = rng.uniform(-25, 25, 3)  # some out of reach
        runs = []
        for kernel in (compiled, interpreted):
            q, out = pose.copy(), np.zeros(3 + 200 + 1)
            runs.append((kernel(q, target, solver._iw, solver._fw.copy(), out), q, out))
        (r1, q1, o1), (r2, q2, o2) = runs
        assert r1 == r2 and np.array_equal(q1, q2) and np.array_equal(o1, o2)
