"""Benchmark of the reduced model: wall time of the standard 3-cycle simulation (paper Sec. 4: quadratic twist,
50 strips, 500 steps per cycle) and of the rigid wing, on one core.

    python bench/bench_rom.py [--repeat N] [--interpreted]

Prints the best and median of N runs (after one warm-up run that loads the compiled kernels), Newton iterations
per step, the ratio to the paper's MATLAB time (about 4 minutes per simulation), and the throughput of the threaded
batch kernel (rom.simulate_many) on 1 and 2 threads. ``--interpreted`` also
times one run of the very same code with numba disabled (plain Python), for the ratio compiled/interpreted.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

PAPER_MATLAB_S = 240.0


def timed(case, repeat):
    from rom import simulate

    simulate(case)  # warm-up: load the cached machine code
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = simulate(case)
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), r.newton_iterations[1:].mean()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=20)
    p.add_argument("--interpreted", action="store_true")
    a = p.parse_args(argv)
    from rom.params import Case, ModelParams

    rows = [("twistable (order 2)", Case()), ("rigid", Case(model=ModelParams(rigid=True)))]
    print(f"{'case':22s} {'best [s]':>9s} {'median [s]':>10s} {'Newton it/step':>14s} {'paper/this':>10s}")
    for name, case in rows:
        best, med, it = timed(case, a.repeat)
        print(f"{name:22s} {best:9.4f} {med:10.4f} {it:14.2f} {PAPER_MATLAB_S / best:10.0f}")
    from rom import simulate_many

    case = rows[0][1]
    simulate_many([case] * 4)  # load the threaded kernel
    n = 40
    for threads in (1, 2):
        times, cpus = [], []
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            simulate_many([case] * n, threads=threads)
            times.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        print(f"simulate_many, {n} x twistable, {threads} thread(s): {min(times) / n * 1e3:.2f} ms wall per design "
              f"({n / min(times):.0f} designs/s), {min(cpus) / n * 1e3:.2f} ms CPU per design")
    if a.interpreted:
        code = ("import time; from rom import simulate; from rom.params import Case, SolverSettings;"
                "c = Case(solver=SolverSettings(cycles=1)); t = time.perf_counter(); simulate(c);"
                "print(3 * (time.perf_counter() - t))")
        env = dict(os.environ, NUMBA_DISABLE_JIT="1")
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        t_py = float(out.stdout.strip())
        best, _, _ = timed(rows[0][1], 3)
        print(f"same code interpreted (numba disabled; 1 cycle x 3): {t_py:.1f} s -> compiled is {t_py / best:.0f}x faster")


if __name__ == "__main__":
    main()
