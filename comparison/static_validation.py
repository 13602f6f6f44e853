"""Static plate validation (paper Fig. 6): out-of-plane displacement at points A and B, reduced model vs plate.

For the load cases a, b, c (:data:`rom.cases.STATIC_CASES`, loads of fixed direction +y_c) and log-spaced
Young's moduli, the trailing-edge displacements u_yc at the tip (A) and at mid-span (B) from
:func:`rom.statics.solve_static` (twist order 2, and the higher orders) and from the Exudyn ANCF-plate static
solution (``reference.static``), with the relative errors err = (rom - ref) / |ref|. A second, finer plate mesh is
solved at a few moduli to show the reference's mesh convergence.

Diagnostics of the reduced model's assumptions, from the plate's deformed mid-surface where the reference
provides it: the chordwise camber of the tip chord (rom: straight chords) and the difference of the spanwise
tip displacement between LE and TE (rom: one linear shortening u_tip x/R for the whole chord).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rom.cases import STATIC_CASES, static_case
from rom.io import save_figure, write_csv, write_json
from rom.params import WingParams
from rom.statics import solve_static

from .common import Timer, fmt_e, fmt_pct, outdir_path, plt, progress, rel_diff

#: the paper's Fig. 6 range: 9 log-spaced moduli from 1e4 to 1e8 Pa
FULL_MODULI = tuple(float(x) for x in np.logspace(4, 8, 9))
QUICK_MODULI = (1e4, 1e6, 1e8)
ROM_ORDERS = (2, 3, 4, 5)  # order 2 is the paper's model; the others show the twist-order convergence


def reference_available() -> bool:
    try:
        import reference.static  # noqa: F401
    except ImportError:
        return False
    return True


def reference_static(load, wing: WingParams, mesh) -> dict:
    """Adapter to ``reference.static.solve_static`` (fixed +y loads, hinged root).

    Returns {'u_A_m', 'u_B_m', 'tip_twist_rad', 'wall_time_s'} and diagnostics of rom's kinematic assumptions read
    off the plate's deformed nodes: 'u_tip_LE_m' / 'u_tip_TE_m' (spanwise displacement of the tip chord's LE and
    TE; rom has one value, u_tip, for the whole chord), 'tip_camber' (largest distance of the deformed tip chord's
    nodes from its LE-TE line, over c; rom's chords stay straight) and 'tip_chord_stretch' (relative change of
    the tip chord's LE-TE distance; rom's chords keep their length).
    """
    from reference import static as rs

    with Timer() as tm:
        r = rs.solve_static(wing, load, mesh)
    out = {"u_A_m": float(r.u_A_m), "u_B_m": float(r.u_B_m), "tip_twist_rad": float(r.tip_twist_rad),
           "wall_time_s": tm.s}
    pos = np.stack([r.node_x, np.zeros_like(r.node_x), r.node_z], axis=-1) + r.node_displacement
    tip = pos[-1]  # nodes of the tip chord, LE (j = 0) to TE
    chord = tip[-1] - tip[0]
    L = float(np.linalg.norm(chord))
    d = tip - tip[0]
    perp = d - np.outer(d @ chord / L**2, chord)
    out.update(u_tip_LE_m=float(r.node_displacement[-1, 0, 0]), u_tip_TE_m=float(r.node_displacement[-1, -1, 0]),
               tip_camber=float(np.max(np.linalg.norm(perp, axis=1)) / wing.chord),
               tip_chord_stretch=L / wing.chord - 1.0)
    return out


@dataclass(frozen=True)
class StaticValidationResults:
    rows: list  # one dict per (case, E), keys below
    mesh_check: list  # reference at two mesh levels, a few (case, E)
    mesh: str  # reference mesh of the rows
    fine_mesh: str | None
    reference: bool  # False: reference not available, ref_* are NaN
    files: dict
    extension: list = field(default_factory=list)  # scaled-load solves (see run)

    def max_abs_err(self, key: str = "err_u_A", case: str | None = None) -> float:
        v = [abs(r[key]) for r in self.rows if (case is None or r["case"] == case) and math.isfinite(r[key])]
        return max(v) if v else math.nan


def run(outdir, cases=("a", "b", "c"), young_moduli=FULL_MODULI, mesh="16x8", fine_mesh="32x16",
        mesh_check_moduli=(1e4, 1e6), orders=ROM_ORDERS, reference: bool | None = None,
        extension=(), quiet: bool = False) -> StaticValidationResults:
    """Solve every (case, E) with rom (each order) and the reference; write static_validation.png/.csv/.json.

    extension: ((case, E, load factor), ...) extra solves with the case's loads scaled, to reach the tip twists of
    the soft dynamic wings (60-80 deg) statically; reported in ``.extension`` (rom order 2 only), not in the figure.
    """
    out = outdir_path(outdir)
    use_ref = reference_available() if reference is None else reference
    wing0 = WingParams()
    rows = []
    for name in cases:
        load = static_case(name)
        for E in young_moduli:
            wing = WingParams(young_modulus=E)
            row = {"case": name, "E_Pa": float(E)}
            for n in orders:
                with Timer() as tm:
                    r = solve_static(load, wing, n)
                sfx = "" if n == 2 else f"_n{n}"
                row[f"rom{sfx}_u_A_m"] = r.u_A_m
                row[f"rom{sfx}_u_B_m"] = r.u_B_m
                row[f"rom{sfx}_tip_twist_deg"] = math.degrees(r.tip_twist)
                row[f"rom{sfx}_wall_time_s"] = tm.s
                if n == 2:
                    row["rom_u_tip_m"] = r.u_tip
                    # the linear (small-twist) response, scaled up: how much the membrane coupling of Eq. 20
                    # (trapeze effect, ~(c/h)^2 (c e')^2) stiffens the wing at this load
                    eps = 1e-6 * E / 1e4
                    lin = solve_static(load.scaled(eps), wing, 2).tip_twist / eps
                    row["rom_linear_tip_twist_deg"] = math.degrees(lin)
                    row["rom_nonlinear_stiffening"] = 1.0 - r.tip_twist / lin
            if use_ref:
                ref = reference_static(load, wing, mesh)
                row.update(ref_u_A_m=ref["u_A_m"], ref_u_B_m=ref["u_B_m"],
                           ref_tip_twist_deg=math.degrees(ref["tip_twist_rad"]),
                           ref_wall_time_s=ref["wall_time_s"])
                for k, v in ref.items():
                    if k not in ("u_A_m", "u_B_m", "tip_twist_rad", "wall_time_s"):
                        row[f"ref_{k}"] = v
            else:
                row.update(ref_u_A_m=math.nan, ref_u_B_m=math.nan, ref_tip_twist_deg=math.nan,
                           ref_wall_time_s=math.nan)
            for pt in ("A", "B"):
                row[f"err_u_{pt}"] = rel_diff(row[f"rom_u_{pt}_m"], row[f"ref_u_{pt}_m"])
                for n in orders:
                    if n != 2:
                        row[f"err_n{n}_u_{pt}"] = rel_diff(row[f"rom_n{n}_u_{pt}_m"], row[f"ref_u_{pt}_m"])
            rows.append(row)
            progress(f"static {name}: E = {fmt_e(E)} Pa: u_A rom {row['rom_u_A_m'] * 1e3:.4g} mm, ref "
                     f"{row['ref_u_A_m'] * 1e3:.4g} mm ({fmt_pct(row['err_u_A'])}); u_B rom "
                     f"{row['rom_u_B_m'] * 1e3:.4g} mm, ref {row['ref_u_B_m'] * 1e3:.4g} mm "
                     f"({fmt_pct(row['err_u_B'])}); tip twist rom {row['rom_tip_twist_deg']:.2f} deg", quiet)
    ext_rows = []
    if use_ref:
        for name, E, factor in extension:
            load, wing = static_case(name).scaled(factor), WingParams(young_modulus=E)
            r = solve_static(load, wing, 2)
            ref = reference_static(load, wing, mesh)
            row = {"case": name, "E_Pa": float(E), "load_factor": float(factor), "rom_u_A_m": r.u_A_m,
                   "rom_u_B_m": r.u_B_m, "rom_tip_twist_deg": math.degrees(r.tip_twist), "rom_u_tip_m": r.u_tip,
                   "ref_u_A_m": ref["u_A_m"], "ref_u_B_m": ref["u_B_m"],
                   "ref_tip_twist_deg": math.degrees(ref["tip_twist_rad"]), "ref_wall_time_s": ref["wall_time_s"]}
            row.update({f"ref_{k}": v for k, v in ref.items()
                        if k not in ("u_A_m", "u_B_m", "tip_twist_rad", "wall_time_s")})
            row["err_u_A"] = rel_diff(row["rom_u_A_m"], row["ref_u_A_m"])
            row["err_u_B"] = rel_diff(row["rom_u_B_m"], row["ref_u_B_m"])
            row["err_tip_twist"] = rel_diff(row["rom_tip_twist_deg"], row["ref_tip_twist_deg"])
            ext_rows.append(row)
            progress(f"static {name} x{factor:g}: E = {fmt_e(E)} Pa: tip twist rom {row['rom_tip_twist_deg']:.1f} deg, "
                     f"ref {row['ref_tip_twist_deg']:.1f} deg ({fmt_pct(row['err_tip_twist'])}); u_A "
                     f"{fmt_pct(row['err_u_A'])}, u_B {fmt_pct(row['err_u_B'])}", quiet)
    mesh_check = []
    if use_ref and fine_mesh:
        for name in cases:
            for E in mesh_check_moduli:
                base = next((r for r in rows if r["case"] == name and r["E_Pa"] == float(E)), None)
                if base is None:
                    continue
                fine = reference_static(static_case(name), WingParams(young_modulus=E), fine_mesh)
                chk = {"case": name, "E_Pa": float(E), "mesh": str(mesh), "fine_mesh": str(fine_mesh),
                       "u_A_m": base["ref_u_A_m"], "u_B_m": base["ref_u_B_m"],
                       "fine_u_A_m": fine["u_A_m"], "fine_u_B_m": fine["u_B_m"],
                       "mesh_diff_u_A": rel_diff(base["ref_u_A_m"], fine["u_A_m"]),
                       "mesh_diff_u_B": rel_diff(base["ref_u_B_m"], fine["u_B_m"]),
                       "fine_wall_time_s": fine["wall_time_s"]}
                mesh_check.append(chk)
                progress(f"static mesh check {name}: E = {fmt_e(E)} Pa: {mesh} vs {fine_mesh}: u_A "
                         f"{fmt_pct(chk['mesh_diff_u_A'], 2)}, u_B {fmt_pct(chk['mesh_diff_u_B'], 2)}", quiet)
    files = {"csv": str(write_csv(out / "static_validation.csv", {k: [r.get(k, math.nan) for r in rows]
                                                                  for k in rows[0]})),
             "json": str(write_json(out / "static_validation.json",
                                    {"mesh": str(mesh), "fine_mesh": fine_mesh, "reference": use_ref,
                                     "wing": {"span_m": wing0.span, "chord_m": wing0.chord,
                                              "thickness_m": wing0.thickness, "poisson_ratio": wing0.poisson_ratio},
                                     "loads": {k: {"A0_N_per_m": STATIC_CASES[k].A0,
                                                   "B0_N_per_m2": STATIC_CASES[k].B0} for k in cases},
                                     "rows": rows, "mesh_check": mesh_check, "extension": ext_rows}))}
    files["png"] = str(_plot(out / "static_validation.png", rows, cases, orders, use_ref, mesh))
    return StaticValidationResults(rows, mesh_check, str(mesh), fine_mesh if use_ref else None, use_ref, files,
                                   ext_rows)


def _plot(path, rows, cases, orders, use_ref, mesh):
    fig, axes = plt.subplots(2, len(cases), figsize=(4.3 * len(cases), 6.6), squeeze=False, sharex=True)
    for k, name in enumerate(cases):
        rr = [r for r in rows if r["case"] == name]
        E = np.array([r["E_Pa"] for r in rr])
        ax = axes[0][k]
        for pt, col in (("A", "C0"), ("B", "C1")):
            ax.loglog(E, [r[f"rom_u_{pt}_m"] * 1e3 for r in rr], "-", color=col, label=f"rom n=2, {pt}")
            ax.loglog(E, [r[f"rom_n5_u_{pt}_m"] * 1e3 for r in rr], ":", color=col, label=f"rom n=5, {pt}")
            if use_ref:
                ax.loglog(E, [r[f"ref_u_{pt}_m"] * 1e3 for r in rr], "o", mfc="none", color=col,
                          label=f"plate {mesh}, {pt}")
        ax.set_title(f"case ({name})")
        ax.grid(True, which="both", alpha=0.3)
        ax2 = axes[1][k]
        if use_ref:
            for pt, col in (("A", "C0"), ("B", "C1")):
                ax2.semilogx(E, [100 * r[f"err_u_{pt}"] for r in rr], "-o", color=col, label=f"n=2, {pt}")
                ax2.semilogx(E, [100 * r[f"err_n5_u_{pt}"] for r in rr], ":s", color=col, ms=3,
                             label=f"n=5, {pt}")
            ax2.axhspan(-15, 15, color="0.9", zorder=0)
        ax2.set_xlabel("E [Pa]")
        ax2.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("$u_{y_c}$ [mm]")
    axes[1][0].set_ylabel("(rom - plate) / plate [%]")
    axes[0][-1].legend(fontsize=7)
    if use_ref:
        axes[1][-1].legend(fontsize=7)
    fig.suptitle("Static validation (paper Fig. 6): trailing edge at the tip (A) and mid-span (B)")
    fig.tight_layout()
    save_figure(fig, path)
    return path


def markdown_table(res: StaticValidationResults) -> str:
    lines = ["| case | E [Pa] | rom u_A [mm] | plate u_A [mm] | err u_A | rom u_B [mm] | plate u_B [mm] | err u_B | "
             "err u_A (n=5) | err u_B (n=5) | tip twist rom / plate [deg] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res.rows:
        lines.append(
            f"| {r['case']} | {fmt_e(r['E_Pa'])} | {r['rom_u_A_m'] * 1e3:.4g} | {r['ref_u_A_m'] * 1e3:.4g} | "
            f"{fmt_pct(r['err_u_A'])} | {r['rom_u_B_m'] * 1e3:.4g} | {r['ref_u_B_m'] * 1e3:.4g} | "
            f"{fmt_pct(r['err_u_B'])} | {fmt_pct(r.get('err_n5_u_A', math.nan))} | "
            f"{fmt_pct(r.get('err_n5_u_B', math.nan))} | {r['rom_tip_twist_deg']:.2f} / "
            f"{r['ref_tip_twist_deg']:.2f} |")
    return "\n".join(lines)


def mesh_table(res: StaticValidationResults) -> str:
    if not res.mesh_check:
        return "(no mesh check)"
    lines = ["| case | E [Pa] | u_A mesh / fine [mm] | diff | u_B mesh / fine [mm] | diff |", "|---|---|---|---|---|---|"]
    for c in res.mesh_check:
        lines.append(f"| {c['case']} | {fmt_e(c['E_Pa'])} | {c['u_A_m'] * 1e3:.4g} / {c['fine_u_A_m'] * 1e3:.4g} | "
                     f"{fmt_pct(c['mesh_diff_u_A'], 2)} | {c['u_B_m'] * 1e3:.4g} / {c['fine_u_B_m'] * 1e3:.4g} | "
                     f"{fmt_pct(c['mesh_diff_u_B'], 2)} |")
    return "\n".join(lines)


def extension_table(res: StaticValidationResults) -> str:
    if not res.extension:
        return "(no scaled-load solves)"
    lines = ["| case | load factor | E [Pa] | tip twist rom / plate [deg] | diff | err u_A | err u_B | "
             "plate camber [% c] | plate TE/LE tip shortening |", "|---|---|---|---|---|---|---|---|---|"]
    for r in res.extension:
        lines.append(f"| {r['case']} | {r['load_factor']:g} | {fmt_e(r['E_Pa'])} | {r['rom_tip_twist_deg']:.1f} / "
                     f"{r['ref_tip_twist_deg']:.1f} | {fmt_pct(r['err_tip_twist'])} | {fmt_pct(r['err_u_A'])} | "
                     f"{fmt_pct(r['err_u_B'])} | {100 * r['ref_tip_camber']:.1f} | "
                     f"{r['ref_u_tip_TE_m'] / r['ref_u_tip_LE_m']:.2f} |")
    return "\n".join(lines)
