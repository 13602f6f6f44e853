"""Wall time of each model per case, and the reference/rom ratio.

The reference's times are those of the validation runs themselves (one run each: minutes, so noise does not
matter). rom's runs take milliseconds, so they are re-timed here warm (the numba kernels compiled and loaded
first) as the best of ``repeats`` runs, which is what a user of rom in a loop (e.g. an optimisation) sees.
The first, cold call is reported too.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

from rom.cases import static_case
from rom.io import write_csv, write_json
from rom.params import WingParams
from rom.simulation import simulate
from rom.statics import solve_static

from .common import fmt_e, outdir_path, progress


@dataclass(frozen=True)
class TimingResults:
    rows: list  # kind, case, rom_wall_time_s (warm, best of repeats), ref_wall_time_s, ratio
    files: dict


def _best(f, repeats):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def run(outdir, static_results=None, dynamic_results=None, repeats: int = 5, quiet: bool = False) -> TimingResults:
    """Timing table from the results of :mod:`comparison.static_validation` and :mod:`comparison.dynamic_crosscheck`
    (either may be None); writes timing.csv/.json."""
    from . import dynamic_crosscheck as dc

    out = outdir_path(outdir)
    rows = []
    if static_results is not None:
        for r in static_results.rows:
            load, wing = static_case(r["case"]), WingParams(young_modulus=r["E_Pa"])
            t0 = time.perf_counter()
            solve_static(load, wing, 2)
            cold = time.perf_counter() - t0
            warm = _best(lambda: solve_static(load, wing, 2), repeats)
            ref = r.get("ref_wall_time_s", math.nan)
            rows.append({"kind": "static", "case": f"{r['case']} E={fmt_e(r['E_Pa'])}", "rom_model": "rom-order2",
                         "ref_mesh": static_results.mesh, "rom_wall_time_s": warm, "rom_cold_wall_time_s": cold,
                         "ref_wall_time_s": ref, "ratio_ref_over_rom": ref / warm})
    if dynamic_results is not None:
        lookup = {lab: rc for lab, rc, _ in dc.cases_for(
            [r["E_Pa"] for r in dynamic_results.rows if r["label"] != "rigid"],
            include_rigid=any(r["label"] == "rigid" for r in dynamic_results.rows),
            steps_per_cycle=dynamic_results.rows[0]["steps_per_cycle"], cycles=dynamic_results.rows[0]["cycles"])}
        for r in dynamic_results.rows:
            case = lookup[r["label"]]
            warm = _best(lambda: simulate(case), repeats)
            ref = r.get("ref_wall_time_s", math.nan)
            rows.append({"kind": "dynamic", "case": r["label"], "rom_model": r["rom_model"],
                         "ref_mesh": dynamic_results.mesh, "rom_wall_time_s": warm,
                         "rom_cold_wall_time_s": r["rom_wall_time_s"], "ref_wall_time_s": ref,
                         "ratio_ref_over_rom": ref / warm})
    for r in rows:
        progress(f"timing {r['kind']} {r['case']}: rom {r['rom_wall_time_s'] * 1e3:.3g} ms, ref "
                 f"{r['ref_wall_time_s']:.3g} s, ratio {r['ratio_ref_over_rom']:.3g}", quiet)
    files = {}
    if rows:
        files["csv"] = str(write_csv(out / "timing.csv", {k: [r[k] for r in rows] for k in rows[0]}))
    files["json"] = str(write_json(out / "timing.json", {"rows": rows, "repeats": repeats}))
    return TimingResults(rows, files)


def markdown_table(res: TimingResults) -> str:
    lines = ["| kind | case | rom (warm) [ms] | rom (first call) [ms] | reference [s] | mesh | reference / rom |",
             "|---|---|---|---|---|---|---|"]
    for r in res.rows:
        ratio = r["ratio_ref_over_rom"]
        lines.append(f"| {r['kind']} | {r['case']} | {r['rom_wall_time_s'] * 1e3:.3g} | "
                     f"{r['rom_cold_wall_time_s'] * 1e3:.3g} | {r['ref_wall_time_s']:.3g} | {r['ref_mesh']} | "
                     f"{ratio:.3g} |" if math.isfinite(ratio) else
                     f"| {r['kind']} | {r['case']} | {r['rom_wall_time_s'] * 1e3:.3g} | "
                     f"{r['rom_cold_wall_time_s'] * 1e3:.3g} | n/a | {r['ref_mesh']} | n/a |")
    return "\n".join(lines)
