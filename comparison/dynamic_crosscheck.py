"""Dynamic cross-check, reduced model vs the Exudyn plate reference (the paper has none).

The four Fig. 4 wings (f = 25 Hz, k_eta = 5e-4 N m/rad, E = 1e8 ... 1e5 Pa, :func:`rom.cases.fig4_case`) under the
same quasi-steady strip loads (both models call :func:`rom.aero.strip_loads`' kernel), and the rigid limit (rom
with ``ModelParams(rigid=True)`` against the reference with a very stiff plate, same loads, no twist). rom runs
at twist order 2 (the paper's model). Per wing: histories of root pitch, tip twist, lift and total drive power
over the analysed cycle from both models, one figure each; and a table of the cycle metrics
(:class:`rom.metrics.CycleMetrics`) with relative differences (rom - ref) / |ref|.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rom.cases import FIG4_YOUNG_MODULI, fig4_case
from rom.io import save_figure, write_csv, write_json
from rom.params import Case, ModelParams
from rom.simulation import simulate

from .common import Timer, fmt_e, fmt_pct, outdir_path, plt, progress, rel_diff

#: Young's modulus of the reference's stand-in for a rigid wing [Pa] (tip twist ~0.03 deg at the Fig. 4 loads,
#: scaling from 3.2 deg at 1e8 Pa)
RIGID_PLATE_MODULUS = 1e10
#: metrics compared key by key (CycleMetrics field names)
METRICS = ("twist_amplitude", "pitch_amplitude", "tip_pitch_amplitude", "lift_mean_N", "drag_mean_N",
           "power_kers_W", "power_nonkers_W")


def reference_available() -> bool:
    try:
        from reference.dynamic import simulate_reference  # noqa: F401
    except ImportError:
        return False
    return True


def reference_simulate(case: Case, mesh):
    """Adapter to ``reference.dynamic.simulate_reference(case, mesh)``; returns (result, wall time [s])."""
    from reference.dynamic import simulate_reference

    with Timer() as tm:
        res = simulate_reference(case, mesh)
    return res, tm.s


def analysed_slice(res, case: Case) -> slice:
    """The last simulated cycle of a result (its own ``analysed`` if it has one)."""
    sl = getattr(res, "analysed", None)
    if isinstance(sl, slice):
        return sl
    t = np.asarray(res.t)
    T = case.kinematics.period
    t0 = (case.solver.cycles - 1) * T
    k0 = int(np.searchsorted(t, t0 - 1e-9 * T))
    return slice(k0, t.size)


def _with_solver(case: Case, steps_per_cycle, cycles) -> Case:
    kw = {}
    if steps_per_cycle:
        kw["steps_per_cycle"] = int(steps_per_cycle)
    if cycles:
        kw["cycles"] = int(cycles)
    return dataclasses.replace(case, solver=dataclasses.replace(case.solver, **kw)) if kw else case


def cases_for(young_moduli=FIG4_YOUNG_MODULI, include_rigid=True, steps_per_cycle=None, cycles=None):
    """[(label, rom case, reference case)] of the cross-check; the reference case of the rigid limit has a stiff
    plate (:data:`RIGID_PLATE_MODULUS`), rom's is the rigid model."""
    out = []
    for E in young_moduli:
        c = _with_solver(fig4_case(E, 2), steps_per_cycle, cycles)
        out.append((f"E={fmt_e(E)}", c, c))
    if include_rigid:
        base = _with_solver(fig4_case(FIG4_YOUNG_MODULI[0], 2), steps_per_cycle, cycles)
        rom_c = dataclasses.replace(base, model=ModelParams(rigid=True))
        ref_c = dataclasses.replace(base, wing=dataclasses.replace(base.wing, young_modulus=RIGID_PLATE_MODULUS))
        out.append(("rigid", rom_c, ref_c))
    return out


@dataclass(frozen=True)
class DynamicCrosscheckResults:
    rows: list  # one dict per wing: label, E_Pa, rom_*, ref_*, rel_* for METRICS, wall times
    histories: dict  # label -> {'t_over_T', 'rom_pitch', 'ref_pitch', ...} over the analysed cycle
    mesh: str
    reference: bool
    files: dict
    mesh_check: list = dataclasses.field(default_factory=list)  # reference on other meshes, see run()

    def row(self, label: str) -> dict:
        return next(r for r in self.rows if r["label"] == label)


def _hist(res, case):
    sl = analysed_slice(res, case)
    t = np.asarray(res.t)[sl]
    return {"t_over_T": (t - t[0]) / case.kinematics.period, "pitch": np.asarray(res.pitch)[sl],
            "tip_twist": np.asarray(res.tip_twist)[sl], "lift": np.asarray(res.lift)[sl],
            "power_total": np.asarray(res.power_total)[sl]}


def run(outdir, young_moduli=FIG4_YOUNG_MODULI, mesh="8x4", include_rigid=True, steps_per_cycle=None,
        cycles=None, reference: bool | None = None, mesh_check=(), quiet: bool = False) -> DynamicCrosscheckResults:
    """Simulate each wing with both models; write dynamic_<label>.png, dynamic_crosscheck.csv/.json.

    mesh_check: ((E, mesh), ...) extra reference runs of the wing of modulus E (one of ``young_moduli``) on
    another mesh, compared metric by metric with the main mesh (the reference's mesh sensitivity).
    """
    out = outdir_path(outdir)
    use_ref = reference_available() if reference is None else reference
    rows, hists = [], {}
    for label, rom_case, ref_case in cases_for(young_moduli, include_rigid, steps_per_cycle, cycles):
        rres = simulate(rom_case)
        rm = rres.metrics()
        row = {"label": label, "E_Pa": ref_case.wing.young_modulus, "rom_model":
               "rom-rigid" if rom_case.model.rigid else f"rom-order{rom_case.model.order}",
               "steps_per_cycle": rom_case.solver.steps_per_cycle, "cycles": rom_case.solver.cycles,
               "mesh": str(mesh), "rom_wall_time_s": rres.wall_time_s}
        h = {f"rom_{k}": v for k, v in _hist(rres, rom_case).items()}
        for k in METRICS:
            row[f"rom_{k}"] = getattr(rm, k)
        fres = None
        row["ref_error"] = ""
        if use_ref:
            try:
                fres, wall = reference_simulate(ref_case, mesh)
            except RuntimeError as exc:  # the reference did not converge: report it, go on with the others
                row["ref_error"] = str(exc)
                progress(f"dynamic {label}: reference failed: {exc}", quiet)
        if fres is not None:
            fm = fres.metrics()
            row["ref_wall_time_s"] = wall
            for k in METRICS:
                row[f"ref_{k}"] = getattr(fm, k)
                row[f"rel_{k}"] = rel_diff(row[f"rom_{k}"], row[f"ref_{k}"])
            h.update({f"ref_{k}": v for k, v in _hist(fres, ref_case).items()})
        else:
            row["ref_wall_time_s"] = math.nan
            for k in METRICS:
                row[f"ref_{k}"] = math.nan
                row[f"rel_{k}"] = math.nan
        row["time_ratio_ref_over_rom"] = row["ref_wall_time_s"] / row["rom_wall_time_s"]
        # high-frequency content of the drive power (rms of second differences over the analysed cycle),
        # plate / rom: > 1 when the plate's own modes (chordwise bending, higher torsion) show up, which rom lacks
        if "ref_power_total" in h:
            hf = [float(np.sqrt(np.mean(np.diff(h[f"{w}_power_total"], 2) ** 2))) for w in ("ref", "rom")]
            row["hf_power_ratio"] = hf[0] / hf[1] if hf[1] > 0 else math.nan
        else:
            row["hf_power_ratio"] = math.nan
        rows.append(row)
        hists[label] = h
        progress(f"dynamic {label}: twist ampl. rom {math.degrees(row['rom_twist_amplitude']):.2f} deg, ref "
                 f"{math.degrees(row['ref_twist_amplitude']):.2f} deg ({fmt_pct(row['rel_twist_amplitude'])}); "
                 f"mean lift {fmt_pct(row['rel_lift_mean_N'])}; KERS power {fmt_pct(row['rel_power_kers_W'])}; "
                 f"wall rom {row['rom_wall_time_s']:.2f} s, ref {row['ref_wall_time_s']:.1f} s", quiet)
    checks = []
    if use_ref:
        cases = {lab: rc for lab, _, rc in cases_for(young_moduli, False, steps_per_cycle, cycles)}
        for E, m2 in mesh_check:
            label = f"E={fmt_e(E)}"
            base = next((r for r in rows if r["label"] == label), None)
            if base is None or base.get("ref_error"):
                continue
            chk = {"label": label, "mesh": str(mesh), "other_mesh": str(m2), "ref_error": ""}
            try:
                fres, wall = reference_simulate(cases[label], m2)
            except RuntimeError as exc:
                chk["ref_error"] = str(exc)
                progress(f"dynamic mesh check {label} {m2}: reference failed: {exc}", quiet)
                checks.append(chk)
                continue
            fm = fres.metrics()
            chk["other_wall_time_s"] = wall
            for k in METRICS:
                chk[f"other_{k}"] = getattr(fm, k)
                chk[f"mesh_rel_{k}"] = rel_diff(base[f"ref_{k}"], getattr(fm, k))
            checks.append(chk)
            progress(f"dynamic mesh check {label}: {mesh} vs {m2}: twist ampl. "
                     f"{fmt_pct(chk['mesh_rel_twist_amplitude'], 2)}, mean lift {fmt_pct(chk['mesh_rel_lift_mean_N'], 2)}, "
                     f"KERS power {fmt_pct(chk['mesh_rel_power_kers_W'], 2)} ({wall:.0f} s)", quiet)
    files = {"json": str(write_json(out / "dynamic_crosscheck.json", {"mesh": str(mesh), "reference": use_ref,
                                                                       "rows": rows, "mesh_check": checks})),
             "csv": str(write_csv(out / "dynamic_crosscheck.csv", {k: [r[k] for r in rows] for k in rows[0]}))}
    for label, h in hists.items():
        safe = label.replace("=", "").replace("+", "")
        files[f"histories_{label}"] = str(write_csv(out / f"dynamic_{safe}.csv", _history_columns(h)))
        files[f"png_{label}"] = str(_plot(out / f"dynamic_{safe}.png", label, h, mesh))
    return DynamicCrosscheckResults(rows, hists, str(mesh), use_ref, files, checks)


def _history_columns(h):
    cols = {}
    for who in ("rom", "ref"):
        if f"{who}_t_over_T" not in h:
            continue
        cols[f"{who}_t_over_T"] = h[f"{who}_t_over_T"]
        cols[f"{who}_pitch_deg"] = np.degrees(h[f"{who}_pitch"])
        cols[f"{who}_tip_twist_deg"] = np.degrees(h[f"{who}_tip_twist"])
        cols[f"{who}_lift_N"] = h[f"{who}_lift"]
        cols[f"{who}_power_total_W"] = h[f"{who}_power_total"]
    n = min(len(v) for v in cols.values())  # the two models may sample differently: CSV of equal columns
    if any(len(v) != n for v in cols.values()):
        cols = {k: np.interp(np.linspace(0, 1, n), np.linspace(0, 1, len(v)), v) for k, v in cols.items()}
    return cols


def _plot(path, label, h, mesh):
    fig, ax = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    spec = (("pitch", "root pitch $\\eta$ [deg]", np.degrees), ("tip_twist", "tip twist [deg]", np.degrees),
            ("lift", "lift [mN]", lambda v: 1e3 * v), ("power_total", "drive power [mW]", lambda v: 1e3 * v))
    for a, (key, ylab, f) in zip(ax, spec):
        a.plot(h["rom_t_over_T"], f(h[f"rom_{key}"]), "-", label="rom (order 2)" if label != "rigid" else "rom rigid")
        if f"ref_{key}" in h:
            a.plot(h["ref_t_over_T"], f(h[f"ref_{key}"]), "--", label=f"Exudyn plate {mesh}")
        a.set_ylabel(ylab)
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[-1].set_xlabel("t / T (analysed cycle)")
    ax[0].set_title(f"rom vs reference, {label}")
    fig.tight_layout()
    save_figure(fig, path)
    return path


def markdown_table(res: DynamicCrosscheckResults) -> str:
    lines = ["| wing | twist ampl. rom / ref [deg] | diff | pitch ampl. rom / ref [deg] | diff | "
             "mean lift rom / ref [mN] | diff | KERS power rom / ref [mW] | diff | non-KERS power rom / ref [mW] | diff |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res.rows:
        def pair(k, f):
            return f"{f(r['rom_' + k]):.4g} / {f(r['ref_' + k]):.4g} | {fmt_pct(r['rel_' + k])}"
        lines.append(f"| {r['label']} | {pair('twist_amplitude', math.degrees)} | "
                     f"{pair('pitch_amplitude', math.degrees)} | {pair('lift_mean_N', lambda v: 1e3 * v)} | "
                     f"{pair('power_kers_W', lambda v: 1e3 * v)} | {pair('power_nonkers_W', lambda v: 1e3 * v)} |")
    return "\n".join(lines)


def mesh_table(res: DynamicCrosscheckResults) -> str:
    if not res.mesh_check:
        return "(no mesh check)"
    lines = ["| wing | meshes | twist ampl. | pitch ampl. | mean lift | KERS power | non-KERS power |",
             "|---|---|---|---|---|---|---|"]
    for c in res.mesh_check:
        if c.get("ref_error"):
            lines.append(f"| {c['label']} | {c['mesh']} vs {c['other_mesh']} | failed: {c['ref_error']} | | | | |")
            continue
        lines.append(f"| {c['label']} | {c['mesh']} vs {c['other_mesh']} | "
                     + " | ".join(fmt_pct(c[f"mesh_rel_{k}"], 2) for k in
                                  ("twist_amplitude", "pitch_amplitude", "lift_mean_N", "power_kers_W",
                                   "power_nonkers_W")) + " |")
    return "\n".join(lines)
