"""Benchmark of the enriched model against the paper model in the same run: the standard 3-cycle simulation
(Fig. 4 wing, f = 25 Hz, k_eta = 5e-4 N m/rad, 500 steps per cycle, 50 strips) and one static solve.

    OPENBLAS_NUM_THREADS=1 python bench/bench_enriched.py [--young-modulus PA] [--repeat N] [--no-python]
    OPENBLAS_NUM_THREADS=1 python bench/bench_enriched.py --ref COMMIT [--rounds N] [--repeat N]

With ``--ref COMMIT``: this tree and that commit (``git archive`` into a folder kept under the temporary
directory, as bench_map_command.py; its first run compiles its kernels, minutes) run the same measurement in
fresh processes, interleaved (this tree, then the commit, ``--rounds`` times): each process times the paper
model and the enriched model in it (CPU time, best of its repeats, after a warm-up run), so each round gives
one ratio enriched / paper per tree; the best and the median ratio of the rounds are printed for both trees
(target: this tree at most 70). Then each tree runs the enriched model once at E = 1e5, 1e6 and 1e7 Pa, and the
relative differences of the cycle metrics (mean lift, KERS and non-KERS power, pitch, twist and tip-pitch
amplitudes) between the trees are printed (target: at most 1e-4).

Prints each model's best wall time and its CPU time (time.process_time; the machine may be shared) after a
warm-up run that loads the compiled kernels, Newton iterations per step and the ratio enriched / paper (target: at
most 70). The enriched model runs in the same process with the compiled loop and the modified Newton
iteration (the default, rom.enriched.integrator.IterationSettings: the factored Jacobian kept across iterations
and steps with Broyden's corrections, residual-only kernel evaluations), the compiled loop with the Jacobian at every iteration, and the Python loop kept beside the compiled
one (``compiled=False``: the same iteration and kernels, the loop and the T transforms in Python). Then the
breakdown: CPU time per call of the residual and of the Jacobian evaluation and of each kernel (inertia, strip
loads: aero_loads for the residual, aero with the derivatives; strain energy) at a state of the run, times the
number of calls the run made (the rest of an evaluation: the T transforms and the root spring; with the Jacobian
the matrices as the loop makes them: the inertia's and the loads' Newton combinations on the monomials, mapped
back at once by the loop).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from ref_tree import extract  # bench/ is the script folder on sys.path

ROOT = Path(__file__).resolve().parents[1]
#: the cycle metrics compared between trees (CycleMetrics fields)
METRICS = ("lift_mean_N", "power_kers_W", "power_nonkers_W", "pitch_amplitude", "twist_amplitude",
           "tip_pitch_amplitude")
#: the moduli of the metrics' comparison [Pa]
MODULI = (1e5, 1e6, 1e7)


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


def per_call(fn, n=300, repeat=5):
    """Best CPU time per call [s] of fn() over ``repeat`` batches of n calls."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        c0 = time.process_time()
        for _ in range(n):
            fn()
        best = min(best, (time.process_time() - c0) / n)
    return best


def breakdown(case, res):
    """Per-call CPU times of the kernels at the state of step 400 of ``res`` (rows: name, residual-only call [s],
    call with the Jacobian [s])."""
    from rom.enriched.arrays import EnrichedModel
    from rom.enriched.assembly import forces, work
    from rom.enriched.inertia import inertia, inertia_full
    from rom.enriched.loads import aero, aero_loads
    from rom.enriched.structure import assemble_energy
    from rom.kinematics import frame_rates
    from rom.simulation import prescribed_motion, time_grid

    EM = EnrichedModel(case)
    EA = EM.arrays()
    k = min(400, res.t.size - 1)
    z, zd, zdd = (a[k, 2:].copy() for a in (res.q, res.qd, res.qdd))
    zm, zdm, zddm = EM.T @ z, EM.T @ zd, EM.T @ zdd
    p = prescribed_motion(case, time_grid(case))[k]
    R_A, Om, Omd, _ = frame_rates(p[0], p[1], p[3], p[4], p[6], p[7])
    W = work(EM.nz)
    h = 1.0 / (case.kinematics.frequency * case.solver.steps_per_cycle)
    cv, cq = 0.5 * h, 0.25 * h * h
    q = z[1:].copy()
    G, Mm, C, Kd, Kg, A, AJ, AW = (W.Xm[0][0].copy(),) + tuple(W.Xm[i].copy() for i in range(4)) + (
        W.Xm[0][0].copy(), W.Xm[4].copy(), W.Xm[5].copy())
    if EA.inplane:
        iner = ("  inertia (full)", lambda jac: inertia_full(Om, Omd, zm, zdm, zddm, EA.kind, EA.pi, EA.pj, EA.R,
                                                             EA.c, EA.xi_in, EA.zeta_in, EA.w_in, EA.PHI_in, G, Mm,
                                                             C, Kd, jac, jac, cv, cq))
    else:
        iner = ("  inertia", lambda jac: inertia(Om, Omd, zm, zdm, zddm, EA.kind, EA.pi, EA.pj, EA.dynamic, EA.R,
                                                 EA.c, EA.xi_in, EA.zeta_in, EA.w_in, EA.PHI_in, G, Mm, C, Kd, Kg,
                                                 jac))
    rows = []
    for name, fn in (
            ("forces (all)", lambda jac: forces(EA, R_A, Om, Omd, z, zd, zdd, cv, cq, jac, W, not EA.inplane)),
            iner,
            ("  strip loads", lambda jac: (aero(Om, Omd, R_A, zm, zdm, zddm, EA.kind, EA.pi, EA.pj, EA.R, EA.c, EA.xs,
                                                EA.ws, EA.N_s, EA.PHI_s, EA.K, EA.rho, cv, cq, A, AJ, AW, jac,
                                                EA.inplane) if jac
                                           else aero_loads(Om, Omd, R_A, zm, zdm, zddm, EA.first, EA.pj, EA.c, EA.xs,
                                                           EA.ws, EA.PZT_s, EA.K, EA.rho, A))),
            ("  strain energy", lambda jac: assemble_energy(q, EA.Bc, EA.qw, EA.qz, EA.Dm, EA.Db, EA.nu, EA.rows,
                                                            EA.nrows, W.Kf[1:], W.H[1:, 1:], jac, EA.measure,
                                                            EA.blocks))):
        rows.append((name, per_call(lambda: fn(False)), per_call(lambda: fn(True), n=50)))
    return rows


def _cases(young_modulus, cycles):
    """(paper case, enriched case): the Fig. 4 wing of ``young_modulus`` [Pa], ``cycles`` cycles."""
    from rom.cases import fig4_case
    from rom.enriched import DEFAULT_ENRICHED

    paper = fig4_case(young_modulus)
    paper = dataclasses.replace(paper, solver=dataclasses.replace(paper.solver, cycles=cycles))
    return paper, dataclasses.replace(paper, model=DEFAULT_ENRICHED)


def worker(a) -> None:
    """One process's measurement (``--worker``), printed as one JSON line: with ``--repeat`` > 0 the CPU times
    of the paper and the enriched model (best of the repeats after a warm-up run), then the enriched model's
    cycle metrics at each of ``--moduli``. Uses only what both trees have (rom.simulate, the result's metrics)."""
    from rom import simulate

    out = {"root": str(Path(sys.modules["rom"].__file__).resolve().parents[1])}
    if a.repeat > 0:
        paper, enriched = _cases(a.young_modulus, a.cycles)
        tp, cp, _ = best_of(lambda: simulate(paper), max(a.repeat, 10))
        te, ce, re_ = best_of(lambda: simulate(enriched), a.repeat)
        out.update(paper_cpu=cp, paper_wall=tp, enriched_cpu=ce, enriched_wall=te,
                   evaluations=int(re_.newton_iterations.sum()), jacobians=int(re_.jacobian_evaluations))
    out["metrics"] = {}
    for E in a.moduli:
        r = simulate(_cases(E, a.cycles)[1])
        m = r.metrics()
        out["metrics"][repr(E)] = {k: getattr(m, k) for k in METRICS}
    print(json.dumps(out))


def run_worker(tree: Path, args) -> dict:
    """:func:`worker` in a fresh process on ``tree`` (its rom package first on the path)."""
    env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1")
    r = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", *args], cwd=tree, env=env,
                       capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(f"worker on {tree} failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def compare(a) -> None:
    """``--ref``: this tree against the commit, interleaved (module docstring)."""
    trees = {"this tree": ROOT, f"ref {a.ref}": extract(a.ref)}
    common = ["--young-modulus", repr(a.young_modulus), "--cycles", str(a.cycles)]
    for name, tree in trees.items():  # compile (a fresh folder: minutes) and check which rom each one runs
        got = run_worker(tree, common + ["--repeat", "0", "--moduli"])["root"]
        if Path(got) != tree.resolve():
            raise RuntimeError(f"{name}: the worker imported rom from {got}, not {tree}")
    ratios = {name: [] for name in trees}
    rows = {name: [] for name in trees}
    print(f"{a.cycles}-cycle simulation, E = {a.young_modulus:.3g} Pa, CPU time, best of {a.repeat} per process, "
          f"{a.rounds} rounds interleaved:")
    for rnd in range(a.rounds):
        for name, tree in trees.items():
            w = run_worker(tree, common + ["--repeat", str(a.repeat), "--moduli"])
            ratios[name].append(w["enriched_cpu"] / w["paper_cpu"])
            rows[name].append(w)
            print(f"  round {rnd + 1} {name:22s} paper {w['paper_cpu'] * 1e3:6.2f} ms, enriched "
                  f"{w['enriched_cpu']:6.3f} s ({w['evaluations']} evaluations, {w['jacobians']} Jacobians): "
                  f"ratio {ratios[name][-1]:5.1f}   (load {os.getloadavg()[0]:.1f})")
    for name in trees:
        print(f"  {name:22s} ratio enriched / paper: best {min(ratios[name]):5.1f}, median "
              f"{statistics.median(ratios[name]):5.1f}")
    (n0, r0), (n1, r1) = ((n, ratios[n]) for n in trees)
    print(f"  speed-up of the enriched model (median ratio {n1} / {n0}): "
          f"{statistics.median(r1) / statistics.median(r0):.2f}x; target ratio <= 70: "
          f"{'met' if statistics.median(r0) <= 70 else 'not met'} (median), "
          f"{'met' if min(r0) <= 70 else 'not met'} (best)")
    mods = [repr(E) for E in MODULI]
    got = {name: run_worker(tree, common + ["--repeat", "0", "--moduli", *mods])["metrics"]
           for name, tree in trees.items()}
    print(f"cycle metrics, {n0} against {n1} (relative differences; target at most 1e-4):")
    worst = 0.0
    for E in mods:
        d = {k: abs(got[n0][E][k] / got[n1][E][k] - 1.0) if got[n1][E][k] else abs(got[n0][E][k])
             for k in METRICS}
        worst = max(worst, *d.values())
        print(f"  E = {float(E):.0e} Pa: " + ", ".join(f"{k} {v:.1e}" for k, v in d.items()))
    print(f"  largest: {worst:.1e}: {'met' if worst <= 1e-4 else 'not met'}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--young-modulus", type=float, default=1e7)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--cycles", type=int, default=3)
    p.add_argument("--no-python", action="store_true", help="skip the Python loop (about 10 s)")
    p.add_argument("--ref", metavar="COMMIT", help="also run this commit, interleaved (module docstring)")
    p.add_argument("--rounds", type=int, default=3, help="--ref: interleaved rounds (3)")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--moduli", type=float, nargs="*", default=[], help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        return worker(a)
    if a.ref:
        return compare(a)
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
    n_res = int(re_.newton_iterations.sum())
    print(f"  enriched, compiled, modified Newton  {te:7.3f} s wall {ce:7.3f} s CPU "
          f"({re_.newton_iterations[1:].mean():.2f} it/step, {n_res} evaluations of which {re_.jacobian_evaluations} "
          f"with the Jacobian, {n} body coordinates): ratio to paper {te / tp:.0f} (CPU {ce / cp:.0f}); target 70")
    to, co, ro = best_of(lambda: simulate_enriched(enriched, modified_newton=False), 1)
    print(f"  enriched, compiled, Jacobian every iteration {to:7.3f} s wall {co:7.3f} s CPU "
          f"({ro.newton_iterations[1:].mean():.2f} it/step): modified Newton is {to / te:.1f}x faster "
          f"(CPU {co / ce:.1f}x)")
    d = max(abs(getattr(re_.metrics(), k) / getattr(ro.metrics(), k) - 1)
            for k in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "twist_amplitude", "pitch_amplitude"))
    print(f"  largest relative difference of the cycle metrics between the two: {d:.1e}")
    if not a.no_python:
        tq, cq_, rq = best_of(lambda: simulate_enriched(enriched, compiled=False), 1, warm_up=False)
        d = max(abs(getattr(re_.metrics(), k) / getattr(rq.metrics(), k) - 1)
                for k in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "twist_amplitude", "pitch_amplitude"))
        print(f"  enriched, Python loop (same kernels)  {tq:7.3f} s wall {cq_:7.3f} s CPU: the compiled loop is "
              f"{tq / te:.1f}x faster (CPU {cq_ / ce:.1f}x); cycle metrics within {d:.1e}")
    print(f"  breakdown (CPU per call at step 400; x the run's {n_res} residual evaluations, "
          f"{re_.jacobian_evaluations} of them with the Jacobian):")
    n_jac = re_.jacobian_evaluations
    for name, t_res, t_jac in breakdown(enriched, re_):
        total = (n_res - n_jac) * t_res + n_jac * t_jac
        print(f"    {name:16s} residual {t_res * 1e6:7.1f} us, with Jacobian {t_jac * 1e6:7.1f} us: "
              f"{total:6.3f} s ({total / ce * 100:3.0f} % of the run's CPU)")
    w = WingParams(young_modulus=1e4)
    sp, _, _ = best_of(lambda: solve_static(static_case("b"), w), 10)
    se, _, _ = best_of(lambda: solve_static_enriched(static_case("b"), w), a.repeat)
    print(f"static case b, E = 1e4 Pa: paper {sp:.4f} s, enriched {se:.3f} s: ratio {se / sp:.0f}")


if __name__ == "__main__":
    main()
