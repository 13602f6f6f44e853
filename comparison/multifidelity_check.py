"""The optima of ``twistwing optimize --fidelity enriched|plate`` beside the paper model's, with the plate's verdict.

No physics and no runs here: a table and a figure from JSON files that other commands wrote.

* ``optima``: ``twistwing optimize --fidelity ... --json/--out`` files. Each record carries the paper model's own
  optimum (``paper_optimum``), the answer of the top level and the runs per level (``n_evaluations``).
* ``crosschecks``: ``twistwing crosscheck --optima <those files>`` results (``crosscheck.json``): the plate's
  lift and power at an answer whose top level is not the plate (matched by file name and record index).
* ``baseline``: the cross-check of the paper model's optima (``docs/crosscheck/crosscheck.json``): the plate's
  lift at the paper model's answer (matched by case, wing, drive and prescribed value).

A row's plate verdict is the plate's mean lift against the requirement: it *holds* within ``LIFT_TOL``. Writes
multifidelity.csv, multifidelity.json, multifidelity.md and multifidelity.png (plate lift at the paper model's
answer and at the corrected one; runs per level).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from rom.checks import boolean, finite, integer, positive
from rom.io import atomic_write_bytes, save_figure, write_csv, write_json
from rom.params import G0, ParameterError

from .common import outdir_path, plt
from .crosscheck.designs import check_optimum

#: the plate's mean lift holds the requirement within this (relative) [-]: the target, 5x the 0.1 % by
#: which the plate's own mesh (8x4 against 16x8) moves the lift
LIFT_TOL = 5e-3
#: two prescribed values are the same optimum's within this (relative) [-] (JSON round trip of a float)
_SAME = 1e-9
LEVELS = ("paper", "enriched", "plate")


@dataclass(frozen=True)
class MultiFidelityCheck:
    rows: list  # one dict per optimum (the CSV's columns)
    summary: dict  # counts: optima, plate verdicts, lift holds within LIFT_TOL, runs per level
    files: dict


def _case_of(doc: dict, rec: dict) -> int:
    if isinstance(doc.get("case"), int):
        return doc["case"]
    fixed = rec.get("fixed") or {}
    return 2 if "frequency" in fixed else 3 if "root_stiffness" in fixed else 1


def _fixed_value(rec: dict) -> float:
    fixed = rec.get("fixed") or {}
    return float(next(iter(fixed.values()))) if fixed else math.nan


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= _SAME * max(abs(a), abs(b))


def _read(path: Path) -> dict:
    if not path.is_file():
        raise ParameterError(f"{str(path)!r}: no such file")
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{str(path)!r}: not a readable JSON file ({exc})") from None
    if not isinstance(doc, dict):
        raise ParameterError(f"{str(path)!r}: expected a JSON object, got {type(doc).__name__}")
    return doc


def _mapping(where: str, value) -> dict:
    if not isinstance(value, dict):
        raise ParameterError(f"{where} must be a mapping, got {type(value).__name__} {value!r}")
    return value


def _list(where: str, value) -> list:
    if not isinstance(value, list):
        raise ParameterError(f"{where} must be a list, got {type(value).__name__} {value!r}")
    return value


def _number(where: str, name: str, value) -> float:
    """A metric as written: a finite number, or null (NaN: a non-finite value as written, or none); a boolean, a
    string, NaN or an infinity given as a number is refused naming ``where`` and ``name``."""
    return math.nan if value is None else finite(where, name, value)


def _metrics(where: str, m, keys) -> dict:
    m = _mapping(where, m)
    return {**m, **{k: _number(where, k, m[k]) for k in keys if k in m}}


def _designs(path: Path, doc: dict) -> list:
    """The 'designs' of a crosscheck.json, each checked against the fields read here (ParameterError naming the
    file, the record and the field)."""
    out = []
    for i, d in enumerate(_list(f"{str(path)!r}: designs", doc.get("designs", []))):
        where = f"{str(path)!r}: designs[{i}]"
        d = dict(_mapping(where, d))
        p = dict(_mapping(f"{where}.parameters", d.get("parameters") or {}))
        src = p.get("source", "")
        if not isinstance(src, str):
            raise ParameterError(f"{where}.parameters.source must be a string, got {type(src).__name__} {src!r}")
        for k in ("k_eta_Nm_per_rad", "f_Hz", "lift_required_g"):
            if k in p:
                p[k] = positive(f"{where}.parameters", k, p[k])
        d["parameters"] = p
        d["reference"] = _metrics(f"{where}.reference", d.get("reference") or {}, ("lift_mean_g", "power_kers_W",
                                                                                    "power_nonkers_W"))
        out.append(d)
    return out


def check_record(where: str, rec) -> dict:
    """One record of a ``twistwing optimize --fidelity`` JSON, checked against the fields read here before any
    row is built: the optimum's own fields (:func:`comparison.crosscheck.designs.check_optimum`), then
    ``fidelity``, ``n_evaluations`` (counts), ``levels`` and ``paper_optimum`` (metrics), ``lift_mean_g``,
    ``converged``. ParameterError naming ``where`` (file and record) and the field."""
    rec = _mapping(where, rec)
    for key in ("fidelity", "n_evaluations", "paper_optimum", "levels"):
        if key not in rec:
            raise ParameterError(f"{where}: no {key!r}: not a twistwing optimize --fidelity enriched|plate result")
    out = {**rec, **check_optimum(where, {"lift_required_g": 1.0, **rec})}
    if rec["fidelity"] not in LEVELS[1:]:
        raise ParameterError(f"{where}.fidelity must be one of {LEVELS[1:]}, got {rec['fidelity']!r}")
    runs = _mapping(f"{where}.n_evaluations", rec["n_evaluations"])
    out["n_evaluations"] = {lev: integer(f"{where}.n_evaluations", lev, runs[lev], 0) for lev in runs}
    keys = ("power_W_per_kg", "f_Hz", "E_Pa", "k_eta_Nm_per_rad", "lift_mean_g")
    out["paper_optimum"] = _metrics(f"{where}.paper_optimum", rec["paper_optimum"], keys)
    for k in keys[:-1]:
        if k not in out["paper_optimum"]:
            raise ParameterError(f"{where}.paper_optimum has no {k!r}")
    levels = _mapping(f"{where}.levels", rec["levels"])
    out["levels"] = {lev: _metrics(f"{where}.levels.{lev}", m, keys) for lev, m in levels.items()}
    if "plate" in levels and not all(k in out["levels"]["plate"] for k in ("lift_mean_g", "power_W_per_kg")):
        raise ParameterError(f"{where}.levels.plate needs lift_mean_g and power_W_per_kg")
    if "lift_mean_g" not in rec:
        raise ParameterError(f"{where} has no 'lift_mean_g'")
    out["lift_mean_g"] = _number(where, "lift_mean_g", rec["lift_mean_g"])
    out["converged"] = boolean(where, "converged", rec.get("converged", False))
    for k in ("stop_reason",):
        if not isinstance(rec.get(k, ""), str):
            raise ParameterError(f"{where}.{k} must be a string, got {rec[k]!r}")
    return out


def _plate_of_crosscheck(docs) -> dict:
    """{(file name, record index): plate reference metrics} of crosscheck.json files."""
    out = {}
    for path, doc in docs:
        for d in _designs(path, doc):
            src = d["parameters"].get("source", "")
            ref = d["reference"]
            if d.get("check") == "optima" and "#" in src and src.rsplit("#", 1)[1].isdigit() and ref:
                name, idx = src.rsplit("#", 1)
                out[(Path(name).name, int(idx))] = d
    return out


def _baseline_lifts(path: Path | None, doc: dict | None) -> list:
    """(case, wing, drive, prescribed value, plate lift [g], required lift [g]) of the paper optima's cross-check."""
    if doc is None:
        return []
    rows = []
    for d in _designs(path, doc):
        p = d.get("parameters") or {}
        if d.get("check") != "optima" or d.get("model") != "paper" or "#" not in p.get("source", ""):
            continue
        case = p["source"].split("_")[0]
        value = p["k_eta_Nm_per_rad"] if case == "case3" else p["f_Hz"] if case == "case2" else math.nan
        rows.append((case, p["wing"], p["drive"], float(value), d["reference"].get("lift_mean_g", math.nan),
                     p.get("lift_required_g", 1.0)))
    return rows


def _power_per_kg(metrics: dict, drive: str, lift_required_g: float) -> float:
    """Plate drive power per kg of the required lift [W/kg] (the optimiser's 'hover' measure)."""
    p = metrics.get("power_kers_W" if drive == "kers" else "power_nonkers_W", math.nan)
    return float(p) / (lift_required_g * 1e-3) if p is not None and math.isfinite(p) else math.nan


def row_of(path: Path, index: int, doc: dict, rec: dict, plate_xc: dict, baseline: list) -> dict:
    """One optimum's row: the paper model's answer, the corrected answer, the plate's verdict, the runs."""
    rec = check_record(f"{str(path)!r}: results[{index}]", rec)
    case, wing, drive = _case_of(doc, rec), rec["wing"], rec["drive"]
    value, req = _fixed_value(rec), float(rec.get("lift_required_g", 1.0))
    paper = rec["paper_optimum"]
    runs = rec["n_evaluations"]
    row = {"case": case, "wing": wing, "drive": drive, "prescribed": value, "fidelity": rec["fidelity"],
           "paper_power_W_per_kg": paper["power_W_per_kg"], "paper_f_Hz": paper["f_Hz"], "paper_E_Pa": paper["E_Pa"],
           "paper_k_eta_Nm_per_rad": paper["k_eta_Nm_per_rad"], "paper_plate_lift_g": math.nan,
           "power_W_per_kg": rec["power_W_per_kg"], "f_Hz": rec["f_Hz"], "E_Pa": rec["E_Pa"],
           "k_eta_Nm_per_rad": rec["k_eta_Nm_per_rad"], "lift_g": rec["lift_mean_g"],
           "converged": bool(rec.get("converged")), "stop_reason": rec.get("stop_reason", ""),
           "plate_lift_g": math.nan, "plate_power_W_per_kg": math.nan, "plate_from": "",
           **{f"runs_{lev}": int(runs.get(lev, 0)) for lev in LEVELS}, "lift_required_g": req}
    for c, w, dr, v, lift, _ in baseline:
        if (c, w, dr) == (f"case{case}", wing, drive) and _same(v, value if case != 1 else math.nan):
            row["paper_plate_lift_g"] = lift
    if "plate" in rec["levels"]:
        m = rec["levels"]["plate"]
        row.update(plate_lift_g=m["lift_mean_g"], plate_power_W_per_kg=m["power_W_per_kg"], plate_from="optimize")
    elif (path.name, index) in plate_xc:
        ref = plate_xc[(path.name, index)]["reference"]
        row.update(plate_lift_g=ref.get("lift_mean_g", math.nan),
                   plate_power_W_per_kg=_power_per_kg(ref, drive, req), plate_from="crosscheck")
    lift = row["plate_lift_g"]
    row["plate_lift_holds"] = bool(math.isfinite(lift) and abs(lift / req - 1.0) <= LIFT_TOL)
    return row


def _markdown(rows: list, summary: dict) -> str:
    def f(x, spec):
        return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)

    head = ("| case | wing | drive | prescribed | paper model: W/kg | its plate lift [g] | fidelity | W/kg | f [Hz] | "
            "E [Pa] | k_eta [N m/rad] | converged | plate lift [g] | plate W/kg | runs paper / enriched / plate |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        lines.append(f"| {r['case']} | {r['wing']} | {r['drive']} | {f(r['prescribed'], '.4g')} | "
                     f"{f(r['paper_power_W_per_kg'], '.2f')} | {f(r['paper_plate_lift_g'], '.3f')} | {r['fidelity']} | "
                     f"{f(r['power_W_per_kg'], '.2f')} | {f(r['f_Hz'], '.3f')} | {f(r['E_Pa'], '.3g')} | "
                     f"{f(r['k_eta_Nm_per_rad'], '.3g')} | {'yes' if r['converged'] else 'NO'} | "
                     f"{f(r['plate_lift_g'], '.4f')} | {f(r['plate_power_W_per_kg'], '.2f')} | "
                     f"{r['runs_paper']} / {r['runs_enriched']} / {r['runs_plate']} |")
    s = summary
    return ("Optima of `twistwing optimize --fidelity enriched|plate` beside the paper model's "
            f"(`python -m comparison.multifidelity_check`). Plate verdict: mean lift within {100 * LIFT_TOL:g} % "
            f"of the requirement. {s['plate_lift_holds']} of {s['with_plate_verdict']} corrected optima with a "
            f"plate verdict hold their lift (the paper model's answers: {s['paper_plate_lift_holds']} of "
            f"{s['paper_with_plate_verdict']}); {s['converged']} of {s['optima']} converged by the stationarity "
            f"test. The table has {s['rows']} rows for {s['optima']} optima: an optimum run at two fidelities "
            f"counts once, at the higher. Of all {s['all_optima']} optima of the baseline, each as corrected here "
            "or else as the paper "
            f"model gave it, {s['all_optima_lift_holds']} hold their lift on the plate.\n\n" + "\n".join(lines) + "\n")


def _figure(rows: list, path: Path) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    labels = [f"{r['case']}/{r['wing'][0]}/{r['drive'][0]}/{r['prescribed']:.3g}" for r in rows]
    x = range(len(rows))
    ax1.plot(x, [r["paper_plate_lift_g"] / r["lift_required_g"] for r in rows], "o", label="paper model's answer")
    ax1.plot(x, [r["plate_lift_g"] / r["lift_required_g"] for r in rows], "s", label="corrected answer")
    ax1.axhspan(1 - LIFT_TOL, 1 + LIFT_TOL, color="0.85", label=f"±{100 * LIFT_TOL:g} %")
    ax1.set_ylabel("plate mean lift / required [-]")
    ax1.set_xticks(list(x), labels, rotation=90, fontsize=6)
    ax1.legend(fontsize=7)
    bottom = [0.0] * len(rows)
    for lev in ("enriched", "plate"):
        vals = [r[f"runs_{lev}"] for r in rows]
        ax2.bar(list(x), vals, bottom=bottom, label=f"{lev} runs")
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax2.set_ylabel("runs per optimum")
    ax2.set_xticks(list(x), labels, rotation=90, fontsize=6)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def _top_level(rows: list) -> list:
    """The rows with one per optimum (case, wing, drive, prescribed value): of an optimum run at several
    fidelities, the row of the highest level (LEVELS' order), in the order of first appearance."""
    best: dict = {}
    for r in rows:
        key = (r["case"], r["wing"], r["drive"], None if math.isnan(r["prescribed"]) else r["prescribed"])
        have = best.get(key)
        if have is None or LEVELS.index(r["fidelity"]) > LEVELS.index(have["fidelity"]):
            best[key] = r
    return list(best.values())


def run(outdir, optima, crosschecks=(), baseline=None) -> MultiFidelityCheck:
    """The table of the optima files ``optima`` (paths), the plate verdicts from ``crosschecks`` (crosscheck.json
    paths) and the paper model's answers' plate lift from ``baseline`` (a crosscheck.json path or None)."""
    if not optima:
        raise ParameterError("multifidelity_check: give at least one optima file")
    docs = [(Path(p), _read(Path(p))) for p in optima]
    plate_xc = _plate_of_crosscheck([(Path(p), _read(Path(p))) for p in crosschecks])
    base = _baseline_lifts(Path(baseline) if baseline else None, _read(Path(baseline)) if baseline else None)
    for path, doc in docs:  # every record of every file is checked before any row is built
        recs = doc.get("results", [doc])
        if not isinstance(recs, list):
            raise ParameterError(f"{str(path)!r}: 'results' must be a list, got {type(recs).__name__}")
        if doc.get("case") is not None:
            integer(f"{str(path)!r}", "case", doc["case"], 1, 3)
        for i, rec in enumerate(recs):
            check_record(f"{str(path)!r}: results[{i}]", rec)
    rows = []
    for path, doc in docs:
        recs = doc.get("results", [doc])
        rows += [row_of(path, i, doc, rec, plate_xc, base) for i, rec in enumerate(recs)]
    top = _top_level(rows)  # one row per optimum: an optimum run at several fidelities counts at its highest
    verdict = [r for r in top if math.isfinite(r["plate_lift_g"])]
    pverdict = [r for r in top if math.isfinite(r["paper_plate_lift_g"])]
    summary = {"optima": len(top), "rows": len(rows), "converged": sum(r["converged"] for r in top),
               "with_plate_verdict": len(verdict), "plate_lift_holds": sum(r["plate_lift_holds"] for r in verdict),
               "paper_with_plate_verdict": len(pverdict),
               "paper_plate_lift_holds": sum(abs(r["paper_plate_lift_g"] / r["lift_required_g"] - 1) <= LIFT_TOL
                                             for r in pverdict),
               "runs": {lev: sum(r[f"runs_{lev}"] for r in rows) for lev in LEVELS}, "lift_tol": LIFT_TOL}
    # every optimum of the baseline, the corrected answer where there is one (the rest as the paper model gave it)
    def corrected(b):
        return any((b[0], b[1], b[2]) == (f"case{r['case']}", r["wing"], r["drive"])
                   and (b[0] == "case1" or _same(b[3], r["prescribed"])) for r in rows)

    rest = [b for b in base if not corrected(b)]
    summary["all_optima"] = len(top) + len(rest)  # a corrected answer without a plate verdict counts as failing
    summary["all_optima_lift_holds"] = summary["plate_lift_holds"] + sum(abs(b[4] / b[5] - 1) <= LIFT_TOL for b in rest)
    out = outdir_path(outdir)
    files = {"csv": out / "multifidelity.csv", "json": out / "multifidelity.json", "md": out / "multifidelity.md",
             "png": out / "multifidelity.png"}
    write_csv(files["csv"], {k: [r[k] for r in rows] for k in rows[0]})
    write_json(files["json"], {"summary": summary, "rows": rows})
    atomic_write_bytes(files["md"], _markdown(rows, summary).encode())
    _figure(rows, files["png"])
    return MultiFidelityCheck(rows=rows, summary=summary, files={k: str(v) for k, v in files.items()})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m comparison.multifidelity_check", description=__doc__.split("\n")[0])
    ap.add_argument("--optima", nargs="+", required=True, help="twistwing optimize --fidelity ... JSON files")
    ap.add_argument("--crosscheck", nargs="*", default=[], help="crosscheck.json of those optima (plate verdicts)")
    ap.add_argument("--baseline", default=None, help="crosscheck.json of the paper model's optima")
    ap.add_argument("--out", required=True, help="folder for multifidelity.{csv,json,md,png}")
    a = ap.parse_args(argv)
    try:
        r = run(a.out, a.optima, a.crosscheck, a.baseline)
    except ParameterError as exc:
        sys.stderr.write(f"multifidelity_check: {exc}\n")
        return 2
    print(json.dumps(r.summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
