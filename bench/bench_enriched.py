"""Benchmark of the enriched model against the paper model in the same run: the standard 3-cycle simulation
(Fig. 4 wing, f = 25 Hz, k_eta = 5e-4 N m/rad, 500 steps per cycle, 50 strips) and one static solve.

    OPENBLAS_NUM_THREADS=1 python bench/bench_enriched.py [--young-modulus PA] [--repeat N]

Prints each model's best wall time (after a warm-up run that loads the compiled kernels), Newton iterations per
step and the ratio enriched / paper (issue 12's target: at most 3).
"""
from __future__ import annotations

import argparse
import dataclasses
import time


def best_of(fn, repeat):
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--young-modulus", type=float, default=1e7)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    from rom import simulate
    from rom.cases import fig4_case, static_case
    from rom.enriched import DEFAULT_ENRICHED
    from rom.enriched.statics import solve_static_enriched
    from rom.params import WingParams
    from rom.statics import solve_static

    paper = fig4_case(a.young_modulus)
    enriched = dataclasses.replace(paper, model=DEFAULT_ENRICHED)
    tp, rp = best_of(lambda: simulate(paper), max(a.repeat, 10))
    te, re_ = best_of(lambda: simulate(enriched), a.repeat)
    print(f"3-cycle simulation, E = {a.young_modulus:.3g} Pa: paper {tp:.4f} s ({rp.newton_iterations[1:].mean():.2f} "
          f"Newton it/step), enriched {te:.2f} s ({re_.newton_iterations[1:].mean():.2f} it/step, "
          f"{len(re_.q[0]) - 2} body coordinates): ratio {te / tp:.0f}")
    w = WingParams(young_modulus=1e4)
    sp, _ = best_of(lambda: solve_static(static_case("b"), w), 10)
    se, _ = best_of(lambda: solve_static_enriched(static_case("b"), w), a.repeat)
    print(f"static case b, E = 1e4 Pa: paper {sp:.4f} s, enriched {se:.3f} s: ratio {se / sp:.0f}")


if __name__ == "__main__":
    main()
