"""Cycle metrics of the enriched model on the Fig. 4 wings, saved on one code version and compared on another:
the check that a speed-up leaves the results unchanged (3 cycles, 500 steps per cycle, E = 1e5, 1e6, 1e7, 1e8 Pa,
rom.cases.fig4_case with model=rom.enriched.DEFAULT_ENRICHED).

    OPENBLAS_NUM_THREADS=1 python bench/compare_enriched_metrics.py save before.json     # on the code before
    OPENBLAS_NUM_THREADS=1 python bench/compare_enriched_metrics.py compare before.json  # on the code after

``compare`` prints, per wing, the relative difference of every metric and of the final state, the Newton
evaluations of both runs, and the largest relative difference overall (drag_mean_N and power_inertial_W are
cycle means of sign-changing quantities, near zero: their relative differences are the largest).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib

import numpy as np

MODULI = (1e5, 1e6, 1e7, 1e8)


def run() -> dict:
    from rom import simulate
    from rom.cases import fig4_case
    from rom.enriched import DEFAULT_ENRICHED

    out = {}
    for E in MODULI:
        r = simulate(dataclasses.replace(fig4_case(E), model=DEFAULT_ENRICHED))
        m = {k: float(v) for k, v in dataclasses.asdict(r.metrics()).items()
             if isinstance(v, (int, float, np.floating))}
        out[f"{E:.0e}"] = {"metrics": m, "evaluations": int(r.newton_iterations.sum()), "q_end": r.q[-1].tolist()}
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("action", choices=("save", "compare"))
    p.add_argument("path", type=pathlib.Path)
    a = p.parse_args(argv)
    now = run()
    if a.action == "save":
        a.path.write_text(json.dumps(now, indent=1))
        print(f"wrote {a.path}")
        return 0
    ref = json.loads(a.path.read_text())
    worst = 0.0
    for E, cur in now.items():
        old = ref[E]
        rel = {k: (abs(v - old["metrics"][k]) / abs(old["metrics"][k]) if v != old["metrics"][k] else 0.0)
               for k, v in cur["metrics"].items()}
        q0, q1 = np.array(old["q_end"]), np.array(cur["q_end"])
        dq = np.max(np.abs(q1 - q0)) / np.max(np.abs(q0))
        worst = max(worst, max(rel.values()))
        print(f"E = {E} Pa: evaluations {cur['evaluations']} (before {old['evaluations']}), largest metric "
              f"difference {max(rel.values()):.1e} ({max(rel, key=rel.get)}), final state {dq:.1e}")
        print("   " + " ".join(f"{k}={d:.1e}" for k, d in rel.items()))
    print(f"largest relative difference of the cycle metrics: {worst:.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
