"""Benchmark of the reference's dynamic model: wall time of 3 flapping cycles on an 8x4 plate (target <= 60 s), and
the reference/rom time ratio for the same case (paper Sec. 4 settings: 50 strips, 500 steps per cycle).

    python bench/bench_reference_dynamic.py [--mesh 8x4] [--young-modulus 1e6] [--cycles 3]
    python bench/bench_reference_dynamic.py --ref COMMIT [--moduli 1e6 1e7] [--repeat 2] [--coupling implicit]

Without ``--ref``: reference runs in this process, each including building the model, side by side with wall and
CPU time (the CPU time does not count the other processes of a shared machine): the default (implicit) load
coupling and the lagged one, each at its default Newton tolerance (3e-5 and 1e-4), and with ``--old-tolerance
TOL`` the implicit one at TOL too; rom is timed as the best of 5 after a warm-up.

With ``--ref COMMIT``: the same run (one load coupling, default settings) of this tree and of COMMIT (``git
archive`` into a folder under the temporary directory, kept so that its numba cache stays warm), each in a fresh
subprocess, interleaved (this tree, the other, repeated), at each Young's modulus of ``--moduli``: wall and CPU
time (best of the repeats), their ratios this / COMMIT, the Newton iterations and Jacobians, and the largest
relative difference of the cycle metrics (mean lift, KERS and non-KERS power, pitch, twist and tip-pitch
amplitudes) from COMMIT's. Before timing, each tree runs one cycle once (fills its numba cache if empty; minutes for a
fresh ``--ref`` folder).

Run with OPENBLAS_NUM_THREADS=1 on a shared machine: numpy's small matrix products otherwise spin up BLAS threads
that compete with the other processes.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from ref_tree import extract  # bench/ is the script folder on sys.path

ROOT = Path(__file__).resolve().parents[1]
#: the cycle metrics compared between the trees (rom.metrics.CycleMetrics fields)
METRICS = ("lift_mean_N", "power_kers_W", "power_nonkers_W", "pitch_amplitude", "twist_amplitude",
           "tip_pitch_amplitude")

#: one timed run in a fresh process: argv[1] a JSON dict (mesh, E, cycles, coupling)
CHILD = r"""
import dataclasses, json, sys, time
import reference, reference.dynamic as rd
from rom.cases import fig4_case
a = json.loads(sys.argv[1])
case = fig4_case(a["E"])
case = dataclasses.replace(case, solver=dataclasses.replace(case.solver, cycles=a["cycles"]))
settings = rd.DynamicSettings.with_mesh(a["mesh"], load_coupling=a["coupling"])
t0, c0 = time.perf_counter(), time.process_time()
model = rd.DynamicModel(case, settings)
res = model.run()
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
it = model.mbs.sys["dynamicSolver"].it
m = res.metrics().as_dict()
sys.stderr.write("\nCHILD " + json.dumps({"reference": reference.__file__, "wall": wall, "cpu": cpu,
                 "newton": it.newtonStepsCount, "jacobians": it.newtonJacobiCount, "metrics": m}) + "\n")
"""


def child(tree: Path, args: dict) -> dict:
    """One run of the reference in ``tree`` in a fresh process: its CHILD record."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    r = subprocess.run([sys.executable, "-c", CHILD, json.dumps(args)], cwd=tree, env=env, capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise SystemExit(f"the run in {tree} exited {r.returncode}:\n{r.stderr[-3000:]}")
    rec = json.loads(r.stderr.rsplit("CHILD ", 1)[1])
    if not Path(rec["reference"]).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"the child imported {rec['reference']}, not the tree {tree}")
    return rec


def compare(a) -> int:
    trees = {"this tree": ROOT, f"ref {a.ref}": extract(a.ref)}
    base = dict(mesh=a.mesh, cycles=a.cycles, coupling=a.coupling)
    for name, tree in trees.items():
        t0 = time.perf_counter()
        child(tree, dict(base, E=1e6, cycles=1))
        print(f"{name}: warm-up (1 cycle; fills the numba cache if empty) {time.perf_counter() - t0:.1f} s "
              f"[{tree}]", flush=True)
    print(f"cores {os.cpu_count()}, load average at start {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{a.mesh}, {a.cycles} cycles, {a.coupling} loads, best of {a.repeat}")
    (new, old) = trees
    for E in a.moduli:
        runs = {name: [] for name in trees}
        for k in range(a.repeat):
            for name, tree in trees.items():
                rec = child(tree, dict(base, E=E))
                runs[name].append(rec)
                print(f"  E = {E:.3g} Pa, repeat {k + 1}, {name}: wall {rec['wall']:.2f} s, CPU {rec['cpu']:.2f} s, "
                      f"{rec['newton']} Newton iterations, {rec['jacobians']} Jacobians, "
                      f"load {os.getloadavg()[0]:.2f}", flush=True)
        best = {name: (min(r["wall"] for r in rs), min(r["cpu"] for r in rs)) for name, rs in runs.items()}
        rn, ro = runs[new][0], runs[old][0]
        print(f"E = {E:.3g} Pa: wall {best[new][0]:.2f} / {best[old][0]:.2f} s = {best[new][0] / best[old][0]:.3f}, "
              f"CPU {best[new][1]:.2f} / {best[old][1]:.2f} s = {best[new][1] / best[old][1]:.3f} "
              f"(this tree / ref, best of {a.repeat}); Newton iterations {rn['newton']} / {ro['newton']}, "
              f"Jacobians {rn['jacobians']} / {ro['jacobians']}")
        worst = 0.0
        for key in METRICS:
            x, y = rn["metrics"][key], ro["metrics"][key]
            rel = abs(x - y) / abs(y) if y else abs(x - y)
            worst = max(worst, rel)
            print(f"    {key:22s} {x:+.10e} {y:+.10e} relative difference {rel:.2e}")
        print(f"  largest relative metric difference {worst:.2e} (target <= 1e-6); target time ratio <= 0.8")
    print(f"load average at end {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mesh", default="8x4")
    p.add_argument("--young-modulus", type=float, default=1e6, help="E [Pa] (1e6, the paper's Sec. 3 wing)")
    p.add_argument("--cycles", type=int, default=3)
    p.add_argument("--old-tolerance", type=float, default=None, help="also time the implicit coupling at this "
                   "Newton tolerance (e.g. 1e-6, the default for plates stiffer than 3e8 Pa)")
    p.add_argument("--ref", metavar="COMMIT", help="time this tree against COMMIT, interleaved in subprocesses")
    p.add_argument("--moduli", type=float, nargs="+", default=[1e6, 1e7], help="with --ref: E [Pa] (1e6 1e7)")
    p.add_argument("--repeat", type=int, default=2, help="with --ref: repeats per tree and modulus (2)")
    p.add_argument("--coupling", default="implicit", help="with --ref: the load coupling (implicit)")
    a = p.parse_args(argv)
    if a.ref:
        return compare(a)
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
    print(f"{'model':44s} {'wall [s]':>9s} {'CPU [s]':>8s}")
    runs = {}
    variants = [("implicit", None), ("lagged", None)] + ([("implicit", a.old_tolerance)] if a.old_tolerance else [])
    for coupling, tol in variants:
        settings = DynamicSettings.with_mesh(a.mesh, load_coupling=coupling, newton_relative_tolerance=tol)
        t0, c0 = time.perf_counter(), time.process_time()
        model = DynamicModel(case, settings)
        res = model.run()
        runs[coupling, tol] = (res, time.perf_counter() - t0, time.process_time() - c0)
        it = model.mbs.sys["dynamicSolver"].it
        label = f"reference {a.mesh}, {coupling}, tol {settings.tolerance_for(case):g}"
        print(f"{label:44s} {runs[coupling, tol][1]:9.2f} {runs[coupling, tol][2]:8.2f}   "
              f"{it.newtonStepsCount} Newton iterations, {it.newtonJacobiCount} Jacobians", flush=True)
    print(f"{'rom (order 2)':44s} {t_rom:9.4f}")
    res, t_ref, _ = runs["implicit", None]
    m = res.metrics()
    print(f"reference (default tolerance) / rom time ratio: {t_ref / t_rom:.0f}; target <= 10 s for 3 cycles on 8x4")
    print(f"reference: pitch amplitude {m.pitch_amplitude * 57.29578:.1f} deg, tip twist "
          f"{m.twist_amplitude * 57.29578:.1f} deg, mean lift {m.lift_mean_N * 1e3:.3f} mN")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
