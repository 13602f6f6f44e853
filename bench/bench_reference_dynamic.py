"""Benchmark of the reference's dynamic model: wall time of 3 flapping cycles on an 8x4 plate (target <= 60 s), and
the reference/rom time ratio for the same case (paper Sec. 4 settings: 50 strips, 500 steps per cycle).

    python bench/bench_reference_dynamic.py [--mesh 8x4] [--young-modulus 1e6] [--cycles 3]

One reference run (it takes tens of seconds), including building the model; rom is timed as the best of 5 after
a warm-up. Run with OPENBLAS_NUM_THREADS=1 on a shared machine: numpy's small matrix products otherwise spin up
BLAS threads that compete with the other processes.
"""
from __future__ import annotations

import argparse
import dataclasses
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mesh", default="8x4")
    p.add_argument("--young-modulus", type=float, default=1e6, help="E [Pa] (1e6, the paper's Sec. 3 wing)")
    p.add_argument("--cycles", type=int, default=3)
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

    t0 = time.perf_counter()
    model = DynamicModel(case, DynamicSettings.with_mesh(a.mesh))
    t_build = time.perf_counter() - t0
    res = model.run()
    t_ref = res.wall_time_s + t_build
    m = res.metrics()
    print(f"case: Fig. 4 wing, E = {a.young_modulus:.3g} Pa, {case.solver.cycles} cycles x "
          f"{case.solver.steps_per_cycle} steps, {case.solver.strips} strips")
    print(f"{'model':24s} {'wall [s]':>9s}")
    print(f"{'reference ' + a.mesh:24s} {t_ref:9.2f}   (build {t_build:.2f} s; target <= 60 s for 3 cycles on 8x4)")
    print(f"{'rom (order 2)':24s} {t_rom:9.4f}")
    print(f"reference / rom time ratio: {t_ref / t_rom:.0f}")
    print(f"reference: pitch amplitude {m.pitch_amplitude * 57.29578:.1f} deg, tip twist "
          f"{m.twist_amplitude * 57.29578:.1f} deg, mean lift {m.lift_mean_N * 1e3:.3f} mN")


if __name__ == "__main__":
    main()
