"""What a second process gains on this machine: the ceiling for ``batch --jobs 2``.

    python benchmarks/bench_cores.py [--rounds N] [--seconds S]

Copies of one pure-CPU job run at once as separate processes, 1 copy and then 2 in each
round, the rounds repeated so that the machine's load weighs on both. Three jobs: a plain
Python loop (no numpy), a compiled numba loop (integer and float arithmetic in registers,
no memory traffic), and a numpy job that streams arrays larger than the L2 cache (memory
bound, as parts of a whole-take cleanup are). Each worker starts, imports and compiles
first, says it is ready, and times only its work from a common start signal; the parent
times from the signal to the last worker's end. The speed-up of 2 copies is
``2 x (1 copy's wall) / (2 copies' wall)``: 2.0 when the second process has a free core of
its own, less when the two share something (a busy machine, hyperthreads of one physical
core, the memory bus). Beside it: each copy's CPU time against its wall time (1.0: it ran
all the time it waited; less: other processes had the cores), the CPU time one copy's work
takes when two run against when one runs (1.0: a second process does not slow the first
down; ~1.3: two hyperthreads of one physical core, or a shared memory bus), and the load
average at the start and end. Only a quiet machine gives the hardware's figure: on a busy
one a second process mostly waits for a core. Prints a markdown table.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

from _common import machine, table

#: iterations of each job for about one second of one core, scaled by --seconds
JOBS = {"python": 6_000_000, "numba": 200_000_000, "numpy": 400}


def python_job(n: int) -> int:
    s = 0
    for i in range(n):
        s = (s + i * i) % 1_000_003
    return s


def _numba_job():
    import numba

    @numba.njit(cache=False)
    def loop(n):
        s, x = 0, 1.0
        for i in range(n):
            s = (s * 31 + i) & 0xFFFFFFFF
            x = x * 0.999999 + 1e-9
        return s + x

    loop(10)  # compiled before the start signal
    return loop


def _numpy_job():
    import numpy as np

    a = np.random.default_rng(0).random(2_000_000)  # 16 MB: well past the L2 cache
    b = np.empty_like(a)

    def loop(n):
        for _ in range(n):
            np.multiply(a, 1.000001, out=b)
            np.add(b, a, out=b)
        return float(b[0])

    return loop


def worker(kind: str, n: int) -> None:
    """Set up, say ready, wait for the start line, work, report (wall s, CPU s)."""
    fn = {"python": lambda: python_job, "numba": _numba_job, "numpy": _numpy_job}[kind]()
    print("ready", flush=True)
    sys.stdin.readline()
    t, c = time.perf_counter(), time.process_time()
    fn(n)
    print(f"{time.perf_counter() - t} {time.process_time() - c}", flush=True)


def run(kind: str, n: int, copies: int) -> tuple[float, list[float], list[float]]:
    """(wall s from the start signal to the last end, each copy's CPU / wall, each
    copy's CPU s)."""
    procs = [
        subprocess.Popen(
            [sys.executable, __file__, "--worker", kind, str(n)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        for _ in range(copies)
    ]
    for p in procs:
        if p.stdout.readline().strip() != "ready":
            raise RuntimeError(f"{kind} worker failed to start")
    t = time.perf_counter()
    for p in procs:
        p.stdin.write("go\n")
        p.stdin.flush()
    shares, cpus = [], []
    for p in procs:
        wall, cpu = map(float, p.stdout.readline().split())
        shares.append(cpu / wall)
        cpus.append(cpu)
        p.wait()
    return time.perf_counter() - t, shares, cpus


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="rounds of 1 and 2 copies")
    ap.add_argument("--seconds", type=float, default=1.0, help="work per copy, about")
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.worker[0], int(args.worker[1]))
        return
    load0 = os.getloadavg()
    rows = []
    for kind, base in JOBS.items():
        n = max(1, int(base * args.seconds))
        speedups, one, two, shares1, shares2, cpu1, cpu2 = ([] for _ in range(7))
        for _ in range(args.rounds):
            w1, s1, c1 = run(kind, n, 1)
            w2, s2, c2 = run(kind, n, 2)
            one.append(w1)
            two.append(w2)
            speedups.append(2 * w1 / w2)
            shares1 += s1
            shares2 += s2
            cpu1 += c1
            cpu2 += c2
        med = statistics.median
        rows.append(
            [
                kind,
                f"{med(one):.2f}",
                f"{med(two):.2f}",
                f"{med(speedups):.2f}x",
                f"{min(speedups):.2f}-{max(speedups):.2f}x",
                f"{med(shares1):.2f} / {med(shares2):.2f}",
                f"{med(cpu2) / med(cpu1):.2f}",
            ]
        )
    load1 = os.getloadavg()
    print(f"\n### Two processes against one ({args.rounds} rounds, interleaved)\n")
    head = [
        "job",
        "1 copy wall s",
        "2 copies wall s",
        "speed-up",
        "range",
        "CPU/wall, 1 / 2 copies",
        "CPU s a copy, 2 over 1",
    ]
    print(table(head, rows))
    print(f"\n{machine()}; load {load0[0]:.1f} at the start, {load1[0]:.1f} at the end")


if __name__ == "__main__":
    main()
