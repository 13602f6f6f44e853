"""Benchmark of the optimisation (issue 5 targets on a 2-core machine): Case 1 (twistable, KERS) wall time
(target <= 30 s) and a 50 x 50 (k_eta, E) map (target <= 15 s, >= 200 designs/s).

    python bench/bench_optimize.py [--workers 2] [--grid 50] [--skip-case1]

Prints the figures; the paper's resolution (500 steps per cycle, 50 strips, 3 cycles) throughout.
"""
from __future__ import annotations

import argparse
import os
import time

from rom.batch import evaluate_cases, local_executor
from rom.optimize import OptimizationProblem, optimize, stiffness_map
from rom.simulation import simulate


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--grid", type=int, default=50)
    ap.add_argument("--frequency", type=float, default=20.56, help="map frequency [Hz] (the Case 1 optimum's)")
    ap.add_argument("--skip-case1", action="store_true")
    a = ap.parse_args(argv)
    print(f"cores: {os.cpu_count()}, workers: {a.workers}, load average: {os.getloadavg()[0]:.2f}")
    prob = OptimizationProblem()
    c = prob.case([0.5, 0.5, 0.5])
    simulate(c)  # compile / load the numba cache
    t0 = time.perf_counter()
    n = 20
    evaluate_cases([c] * n, None)
    one = (time.perf_counter() - t0) / n
    print(f"one simulation in-process (twistable, 500 steps x 3 cycles, 50 strips): {one * 1e3:.1f} ms "
          f"({1 / one:.0f} designs/s per core)")
    with local_executor(a.workers) as ex:
        evaluate_cases([c] * (2 * a.workers), ex)  # start the workers (imports, numba cache) before timing
        if not a.skip_case1:
            t0 = time.perf_counter()
            r = optimize(prob, executor=ex)
            wall = time.perf_counter() - t0
            print(f"Case 1 twistable KERS: {wall:.1f} s (target <= 30 s), {r.n_evaluations} simulations, "
                  f"{r.best.power_W_per_kg:.4f} W/kg at f = {r.best.values['frequency']:.3f} Hz, "
                  f"k_eta = {r.best.values['root_stiffness']:.4g} N m/rad, E = {r.best.values['young_modulus']:.4g} Pa; "
                  f"check {'passed' if r.check and r.check.passed else 'FAILED'}")
        t0 = time.perf_counter()
        stiffness_map(prob, a.grid, a.frequency, ex)
        wall = time.perf_counter() - t0
        nd = a.grid * a.grid
        print(f"map {a.grid} x {a.grid}: {wall:.1f} s (target <= 15 s for 50 x 50), {nd / wall:.0f} designs/s "
              f"(target >= 200/s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
