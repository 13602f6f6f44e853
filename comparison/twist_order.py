"""Dynamic convergence in the twist order (paper Fig. 4): tip-twist histories of orders 1..5 per Young's modulus.

f = 25 Hz, k_eta = 5e-4 N m/rad, E = 1e8, 1e7, 1e6, 1e5 Pa (:func:`rom.cases.fig4_case`). For each wing and order
the reduced model is simulated (3 cycles, the last analysed); the figure shows the tip twist eta_ela(R) over the
analysed cycle, one panel per E, and the table the differences to order 5 (max over the cycle of the tip-twist
difference, and the relative differences of the cycle metrics).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rom.cases import FIG4_YOUNG_MODULI, fig4_case
from rom.io import save_figure, write_csv, write_json
from rom.simulation import simulate

from .common import fmt_e, outdir_path, plt, progress, rel_diff

ORDERS = (1, 2, 3, 4, 5)


@dataclass(frozen=True)
class TwistOrderResults:
    young_moduli: tuple  # [Pa]
    orders: tuple
    t_over_T: np.ndarray  # time in the analysed cycle / period [-]
    tip_twist: dict  # (E, order) -> tip twist over the analysed cycle [rad]
    rows: list  # one dict per (E, order), see _row
    files: dict  # name -> path written


def _row(E, order, m, m5, tt, tt5, wall):
    return {
        "E_Pa": E, "order": order, "wall_time_s": wall,
        "twist_amplitude_deg": math.degrees(m.twist_amplitude),
        "pitch_amplitude_deg": math.degrees(m.pitch_amplitude),
        "lift_mean_N": m.lift_mean_N, "power_kers_W": m.power_kers_W, "power_nonkers_W": m.power_nonkers_W,
        # differences to order 5
        "max_twist_diff_deg": math.degrees(float(np.max(np.abs(tt - tt5)))),
        "max_twist_diff_rel": float(np.max(np.abs(tt - tt5)) / max(np.max(np.abs(tt5)), 1e-300)),
        "twist_amplitude_rel": rel_diff(m.twist_amplitude, m5.twist_amplitude),
        "pitch_amplitude_rel": rel_diff(m.pitch_amplitude, m5.pitch_amplitude),
        "lift_mean_rel": rel_diff(m.lift_mean_N, m5.lift_mean_N),
        "power_kers_rel": rel_diff(m.power_kers_W, m5.power_kers_W),
    }


def run(outdir, young_moduli=FIG4_YOUNG_MODULI, orders=ORDERS, steps_per_cycle: int | None = None,
        quiet: bool = False) -> TwistOrderResults:
    """Simulate every (E, order), write twist_order.png/.csv/.json into ``outdir``; orders must include 5."""
    out = outdir_path(outdir)
    orders = tuple(orders)
    if 5 not in orders:
        raise ValueError("twist_order.run: orders must include 5 (the reference order of the table)")
    hist, metrics, walls = {}, {}, {}
    tT = None
    for E in young_moduli:
        for n in orders:
            case = fig4_case(E, n)
            if steps_per_cycle:
                case = dataclasses.replace(case, solver=dataclasses.replace(case.solver,
                                                                            steps_per_cycle=steps_per_cycle))
            res = simulate(case)
            sl = res.analysed
            hist[(E, n)] = res.tip_twist[sl].copy()
            metrics[(E, n)] = res.metrics()
            walls[(E, n)] = res.wall_time_s
            if tT is None:
                tT = (res.t[sl] - res.t[sl.start]) / case.kinematics.period
            progress(f"twist order: E = {fmt_e(E)} Pa, order {n}: tip-twist amplitude "
                     f"{math.degrees(metrics[(E, n)].twist_amplitude):.2f} deg ({res.wall_time_s:.2f} s)", quiet)
    rows = [_row(E, n, metrics[(E, n)], metrics[(E, 5)], hist[(E, n)], hist[(E, 5)], walls[(E, n)])
            for E in young_moduli for n in orders]
    files = {}
    cols = {"t_over_T": tT}
    for (E, n), tt in hist.items():
        cols[f"tip_twist_deg_E{fmt_e(E)}_n{n}"] = np.degrees(tt)
    files["csv"] = str(write_csv(out / "twist_order.csv", cols))
    files["json"] = str(write_json(out / "twist_order.json", {"rows": rows}))
    files["png"] = str(_plot(out / "twist_order.png", young_moduli, orders, tT, hist))
    return TwistOrderResults(tuple(young_moduli), orders, tT, hist, rows, files)


def _plot(path, young_moduli, orders, tT, hist):
    k = len(young_moduli)
    fig, axes = plt.subplots(1, k, figsize=(3.6 * k, 3.4), squeeze=False)
    for ax, E in zip(axes[0], young_moduli):
        for n in orders:
            ax.plot(tT, np.degrees(hist[(E, n)]), label=f"n = {n}", lw=1.2 if n < 5 else 2.0,
                    ls="-" if n != 5 else "--")
        ax.set_title(f"E = {fmt_e(E)} Pa")
        ax.set_xlabel("t / T (analysed cycle)")
        ax.grid(True, alpha=0.3)
    axes[0][0].set_ylabel("tip twist $\\eta^{ela}(R)$ [deg]")
    axes[0][-1].legend(fontsize=8)
    fig.suptitle("Twist-order convergence (paper Fig. 4): f = 25 Hz, $k_\\eta$ = 5e-4 N m/rad")
    fig.tight_layout()
    save_figure(fig, path)
    return path


def markdown_table(res: TwistOrderResults) -> str:
    lines = ["| E [Pa] | order | tip-twist ampl. [deg] | max abs diff to n=5 [deg] | ampl. vs n=5 | "
             "mean lift vs n=5 | KERS power vs n=5 |", "|---|---|---|---|---|---|---|"]
    for r in res.rows:
        lines.append(f"| {fmt_e(r['E_Pa'])} | {r['order']} | {r['twist_amplitude_deg']:.2f} | "
                     f"{r['max_twist_diff_deg']:.2f} | {100 * r['twist_amplitude_rel']:+.2f} % | "
                     f"{100 * r['lift_mean_rel']:+.2f} % | {100 * r['power_kers_rel']:+.2f} % |")
    return "\n".join(lines)
