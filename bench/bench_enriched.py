"""Benchmark of the enriched model against the paper model in the same run: the standard 3-cycle simulation
(Fig. 4 wing, f = 25 Hz, k_eta = 5e-4 N m/rad, 500 steps per cycle, 50 strips) and one static solve.

    OPENBLAS_NUM_THREADS=1 python bench/bench_enriched.py [--young-modulus PA] [--repeat N]

Prints each model's best wall time and its CPU time (time.process_time; the machine may be shared) after a
warm-up run that loads the compiled kernels, Newton iterations per step and the ratio enriched / paper (issue 12's
target: at most 3). The enriched model runs twice in the same process: with the modified Newton iteration (the
default: the factored Jacobian kept across iterations and steps, residual-only kernel evaluations) and with the
Jacobian evaluated at every iteration (the loop as first written, on the same kernels).
"""
from __future__ import annotations

import argparse
import dataclasses
import time


def best_of(fn, repeat, warm_up=True):
    """(best wall time [s], CPU time [s] of that run, its output)."""
    if warm_up:
        fn()
    best = (float("inf"), 0.0, None)
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        t = time.perf_counter() - t0
        if t < best[0]:
            best = (t, time.process_time() - c0, out)
    return best


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--young-modulus", type=float, default=1e7)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--cycles", type=int, default=3)
    a = p.parse_args(argv)
    from rom import simulate
    from rom.cases import fig4_case, static_case
    from rom.enriched import DEFAULT_ENRICHED
    from rom.enriched.dynamics import simulate_enriched
    from rom.enriched.statics import solve_static_enriched
    from rom.params import WingParams
    from rom.statics import solve_static

    paper = fig4_case(a.young_modulus)
    paper = dataclasses.replace(paper, solver=dataclasses.replace(paper.solver, cycles=a.cycles))
    enriched = dataclasses.replace(paper, model=DEFAULT_ENRICHED)
    tp, cp, rp = best_of(lambda: simulate(paper), max(a.repeat, 10))
    print(f"{a.cycles}-cycle simulation, E = {a.young_modulus:.3g} Pa, best of {a.repeat}:")
    print(f"  paper model      {tp * 1e3:9.2f} ms wall {cp * 1e3:9.2f} ms CPU "
          f"({rp.newton_iterations[1:].mean():.2f} Newton it/step)")
    te, ce, re_ = best_of(lambda: simulate(enriched), a.repeat)
    n = len(re_.q[0]) - 2
    print(f"  enriched, modified Newton  {te:7.3f} s wall {ce:7.3f} s CPU ({re_.newton_iterations[1:].mean():.2f} "
          f"it/step, {re_.jacobian_evaluations} Jacobians, {n} body coordinates): ratio to paper {te / tp:.0f} "
          f"(CPU {ce / cp:.0f}); target 3")
    to, co, ro = best_of(lambda: simulate_enriched(enriched, modified_newton=False), 1, warm_up=False)
    print(f"  enriched, Jacobian every iteration {to:7.3f} s wall {co:7.3f} s CPU "
          f"({ro.newton_iterations[1:].mean():.2f} it/step): modified Newton is {to / te:.1f}x faster "
          f"(CPU {co / ce:.1f}x); ratio to paper {to / tp:.0f}")
    d = max(abs(getattr(re_.metrics(), k) / getattr(ro.metrics(), k) - 1)
            for k in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "twist_amplitude", "pitch_amplitude"))
    print(f"  largest relative difference of the cycle metrics between the two: {d:.1e}")
    w = WingParams(young_modulus=1e4)
    sp, _, _ = best_of(lambda: solve_static(static_case("b"), w), 10)
    se, _, _ = best_of(lambda: solve_static_enriched(static_case("b"), w), a.repeat)
    print(f"static case b, E = 1e4 Pa: paper {sp:.4f} s, enriched {se:.3f} s: ratio {se / sp:.0f}")


if __name__ == "__main__":
    main()
