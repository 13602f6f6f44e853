"""Benchmark of the reference's dynamic model: wall time of 3 flapping cycles on an 8x4 plate (target <= 60 s), and
the reference/rom time ratio for the same case (paper Sec. 4 settings: 50 strips, 500 steps per cycle).

    python bench/bench_reference_dynamic.py [--mesh 8x4] [--young-modulus 1e6] [--cycles 3]

Two reference runs, each including building the model: the former Newton tolerance (1e-6) and the default one
(1e-4), side by side with wall and CPU time (the CPU time does not count the other processes of a shared
machine); rom is timed as the best of 5 after a warm-up. Run with OPENBLAS_NUM_THREADS=1 on a shared machine: numpy's small matrix products otherwise spin up
BLAS threads that compete with the other processes.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mesh", default="8x4")
    p.add_argument("--young-modulus", type=float, default=1e6, help="E [Pa] (1e6, the paper's Sec. 3 wing)")
    p.add_argument("--cycles", type=int, default=3)
    p.add_argument("--old-tolerance", type=float, default=1e-6, help="the former Newton tolerance, timed beside")
    a = p.parse_args(argv)
    from reference.dynamic import DynamicModel, DynamicSettings
    from rom.cases import fig4_case
    from rom.simulation import simulate

    case = fig4_case(a.young_modulus)
    case = dataclasses.replace(case, solver=dataclasses.replace(case.solver, cycles=a.cycles))
    simulate(case)  # warm-up: load rom's compiled kernels
    rom_times = []
    for _ in range(5):
        t0 = time.perf_counter()
        simulate(case)
        rom_times.append(time.perf_counter() - t0)
    t_rom = min(rom_times)

    print(f"case: Fig. 4 wing, E = {a.young_modulus:.3g} Pa, {case.solver.cycles} cycles x "
          f"{case.solver.steps_per_cycle} steps, {case.solver.strips} strips; load average {os.getloadavg()[0]:.2f}")
    print(f"{'model':32s} {'wall [s]':>9s} {'CPU [s]':>8s}")
    runs = {}
    new_tol = DynamicSettings().tolerance_for(case)
    for tol in (a.old_tolerance, new_tol):
        t0, c0 = time.perf_counter(), time.process_time()
        model = DynamicModel(case, DynamicSettings.with_mesh(a.mesh, newton_relative_tolerance=tol))
        res = model.run()
        runs[tol] = (res, time.perf_counter() - t0, time.process_time() - c0)
        print(f"{'reference ' + a.mesh + f', Newton tol {tol:g}':32s} {runs[tol][1]:9.2f} {runs[tol][2]:8.2f}",
              flush=True)
    print(f"{'rom (order 2)':32s} {t_rom:9.4f}")
    res, t_ref, _ = runs[new_tol]
    m = res.metrics()
    print(f"reference (default tolerance) / rom time ratio: {t_ref / t_rom:.0f}; target <= 10 s for 3 cycles on 8x4")
    print(f"reference: pitch amplitude {m.pitch_amplitude * 57.29578:.1f} deg, tip twist "
          f"{m.twist_amplitude * 57.29578:.1f} deg, mean lift {m.lift_mean_N * 1e3:.3f} mN")


if __name__ == "__main__":
    main()
