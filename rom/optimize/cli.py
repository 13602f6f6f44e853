"""``twistwing optimize`` (the paper's Cases 1-3) and ``twistwing map`` (lift and power over (k_eta, E)).

Grams and degrees at this edge; SI inside. The wing, sweep and solver of the base case come from the usual case
options (``--steps-per-cycle``, ``--strips``, ``--order``, ...); an option that cannot act in the combination given
(the optimised or mapped variables' own options, Newmark's gamma and beta, which ``--newmark-damping`` sets, ...) is
refused by name before any run (``OPTIMIZE_RULES``, ``MAP_RULES``). Progress goes to stderr, a summary to stdout.
"""
from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from pathlib import Path

from ..checks import finite, finite_number, whole_number, integer, positive
from ..cli_options import CASE_RULES, WORKERS_RULE, Rule, newmark_model, refuse_inert
from ..cli_simulate import add_case_arguments, add_kinematics_argument, case_from_args
from ..executors import SCHEDULER_TIMEOUT_HELP
from ..io import write_csv, write_json
from ..outputs import OutputLock, check_outputs
from ..params import G0, ParameterError, as_dict
from ..structures import get_model, model_names
from .fidelity_cli import add_fidelity_arguments, runs_text

#: exit code of an optimisation whose best design violates a constraint (README: exit codes)
EXIT_INFEASIBLE = 4
#: defaults of --pitch-limit-deg [deg] and --newmark-damping [-] (rom.optimize.problem.OptimizationProblem's)
PITCH_LIMIT_DEG, NEWMARK_DAMPING = 85.0, 0.1


def _add_common(p) -> None:
    g = p.add_argument_group("optimisation problem")
    g.add_argument("--lift-g", type=finite_number, default=1.0, metavar="G", help="required mean lift per wing [g] (1)")
    g.add_argument("--objective", choices=("hover", "ratio"), default="hover",
                   help="hover: minimum power for the required lift, reported per kg of the required lift (the "
                        "paper's); ratio: minimum power per kg of the produced lift, lift >= required (hover)")
    g.add_argument("--pitch-limit-deg", type=finite_number, default=None, metavar="DEG",
                   help=f"root-pitch amplitude guard against flipped wings [deg], below 90 ({PITCH_LIMIT_DEG:g})")
    g.add_argument("--tip-pitch-limit-deg", type=finite_number, default=None, metavar="DEG",
                   help="tip-pitch amplitude limit [deg], below 90 (default: none)")
    g.add_argument("--newmark-damping", type=finite_number, default=None, metavar="ALPHA",
                   help="gamma = 1/2 + alpha, beta = (1 + alpha)^2/4 for a smooth objective; 0 = paper's Newmark "
                        f"({NEWMARK_DAMPING:g}; the paper model's integrator)")
    g.add_argument("--k-bounds", type=finite_number, nargs=2, default=None, metavar=("LO", "HI"),
                   help="k_eta [N m/rad] (also the range of case 3's --values)")
    g.add_argument("--E-bounds", type=finite_number, nargs=2, default=None, metavar=("LO", "HI"), help="E [Pa]")
    g.add_argument("--f-bounds", type=finite_number, nargs=2, default=None, metavar=("LO", "HI"),
                   help="f [Hz] (also the range of case 2's --values)")
    g = p.add_argument_group("execution")
    g.add_argument("--workers", type=whole_number, default=None, metavar="N",
                   help="1: this process, the designs on a threaded kernel over every core (the default for the "
                        "paper model); N > 1: N local worker processes of one thread each (default for --model "
                        "enriched: one per core, its designs having no threaded kernel)")
    g.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run the batches on a Dask distributed cluster (e.g. tcp://host:8786); needs dask; "
                        f"{SCHEDULER_TIMEOUT_HELP}")
    g.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--model", choices=model_names(), default=model_names()[0],
                   help="structural model: the paper's (default; threaded kernel) or the enriched one (rom.enriched: "
                        "about 0.3-1 s CPU per design, one by one in each of --workers processes, one per core by "
                        "default)")
    add_case_arguments(p)
    add_kinematics_argument(p)


def _twistable(a) -> bool:
    """Some wing of the run is twistable (``--wing twistable`` or ``both``)."""
    return a.wing != "rigid"


_NEWMARK_SET = ("the optimiser sets Newmark's gamma and beta from --newmark-damping (and re-evaluates each optimum "
                "with the paper's 1/2 and 1/4)")
#: when the options of ``twistwing optimize`` act (rom.cli_options)
OPTIMIZE_RULES = (
    Rule("--rigid", lambda a: False, "give --wing rigid"),
    Rule("--values", lambda a: a.case != 1, "--case 1 prescribes nothing (--values is for --case 2, frequencies "
                                            "[Hz], or 3, root stiffnesses [N m/rad])"),
    Rule("--frequency", lambda a: False, "f is a design variable (--case 1, 3: within --f-bounds) or prescribed by "
                                         "--values (--case 2)"),
    Rule("--root-stiffness", lambda a: False, "k_eta is a design variable (--case 1, 2: within --k-bounds) or "
                                              "prescribed by --values (--case 3)"),
    Rule("--young-modulus", lambda a: False, "E is a design variable of a twistable wing (within --E-bounds) and a "
                                             "rigid wing has none"),
    Rule("--E-bounds", _twistable, "a rigid wing (--wing rigid) has no E to optimise"),
    Rule("--newmark-gamma", lambda a: False, _NEWMARK_SET),
    Rule("--newmark-beta", lambda a: False, _NEWMARK_SET),
    Rule("--newmark-damping", newmark_model, "the {a.model} model integrates with the generalised-alpha method, "
                                             "not Newmark's gamma and beta"),
    Rule("--plot", lambda a: a.case != 1 or a.fidelity == "paper",
         "case 1's figure is of the paper model's optima; with --fidelity {a.fidelity} it is not drawn (--json, "
         "--csv, --out have the answers)"),
    WORKERS_RULE,
    *(Rule(r.option, _twistable if r.option in ("--order", "--start", "--poisson-ratio") else r.acts,
           r.reason.replace("a rigid wing (--rigid)", "a rigid wing (--wing rigid)"))
      for r in CASE_RULES if r.option != "--young-modulus"),
)
#: when the options of ``twistwing map`` act (rom.cli_options)
MAP_RULES = (
    Rule("--rigid", lambda a: False, "the map is over (k_eta, E) of a twistable wing"),
    Rule("--root-stiffness", lambda a: False, "the map spans k_eta over --k-bounds"),
    Rule("--young-modulus", lambda a: False, "the map spans E over --E-bounds"),
    Rule("--f-bounds", lambda a: False, "the map is at one frequency (--frequency, or the --optimum's)"),
    Rule("--optimum-drive", lambda a: a.optimum is not None, "it picks the optimum of an --optimum file"),
    Rule("--pitch-limit-deg", lambda a: False, "the map draws no pitch constraint (it reports the pitch amplitude)"),
    Rule("--tip-pitch-limit-deg", lambda a: False, "the map draws no pitch constraint (it reports the tip-pitch "
                                                   "amplitude)"),
    Rule("--newmark-gamma", lambda a: False, "the map sets Newmark's gamma and beta from --newmark-damping"),
    Rule("--newmark-beta", lambda a: False, "the map sets Newmark's gamma and beta from --newmark-damping"),
    Rule("--newmark-damping", newmark_model, "the {a.model} model integrates with the generalised-alpha method, "
                                             "not Newmark's gamma and beta"),
    WORKERS_RULE,
    *(r for r in CASE_RULES if r.option != "--young-modulus"),
)


def _check_values(a) -> None:
    """Case 2's frequencies and case 3's root stiffnesses lie within their bounds (--f-bounds, --k-bounds, or the
    defaults of rom.optimize.problem.Bounds), all of them before the first optimisation."""
    from .cases import CASE2_FREQUENCIES, CASE3_STIFFNESSES
    from .problem import Bounds

    if a.case == 1:
        return
    name, opt, unit = ("frequency", "--f-bounds", "Hz") if a.case == 2 else ("root_stiffness", "--k-bounds", "N m/rad")
    given = getattr(a, opt.lstrip("-").replace("-", "_"))
    lo, hi = tuple(given) if given is not None else getattr(Bounds(), name)
    values = a.values if a.values is not None else (CASE2_FREQUENCIES if a.case == 2 else CASE3_STIFFNESSES)
    for v in values:
        if not lo <= v <= hi:
            what = "--values" if a.values is not None else f"case {a.case}'s default value"
            bounds = (f"{opt} {lo:g} {hi:g}" if given is not None else f"the default {name} bounds {lo:g}..{hi:g} "
                      f"{unit} (widen them with {opt})")
            raise ParameterError(f"{what} {v:g} {unit} is outside {bounds}: a prescribed value lies "
                                 "within its variable's bounds")


def _problem_kw(a) -> dict:
    from .problem import Bounds

    from ..executors import check_workers

    if not (a.lift_g > 0 and math.isfinite(a.lift_g)):
        raise ParameterError(f"--lift-g must be a finite number > 0, got {a.lift_g!r}")
    if a.workers is None:  # the paper model's threaded kernel uses every core in one process; the enriched model
        a.workers = 1 if get_model(a.model).threaded else (os.cpu_count() or 1)  # does so through processes
    check_workers(a.workers, "--workers")
    base = case_from_args(a)
    structure = get_model(a.model)
    if not structure.threaded:
        import dataclasses

        defaults = structure.default_params
        if not structure.rigid and getattr(a, "wing", "twistable") != "twistable":
            raise ParameterError(f"--model {a.model} needs --wing twistable (the {a.model} model has no rigid wing), "
                                 f"got --wing {a.wing}")
        order = defaults.order if a.order is None else a.order
        base = dataclasses.replace(base, model=dataclasses.replace(defaults, order=order))
        if not a.quiet:
            print(f"note: --model {a.model}: each design is a full {a.model} simulation (about 0.3-1 s CPU for 3 "
                  f"cycles), run one by one in each of {a.workers} worker process{'es' if a.workers > 1 else ''} "
                  "(it has no threaded kernel)")
    b = {}
    for opt, name in (("k_bounds", "root_stiffness"), ("E_bounds", "young_modulus"), ("f_bounds", "frequency")):
        if getattr(a, opt) is not None:
            b[name] = tuple(getattr(a, opt))
    return dict(base=base, bounds=Bounds(**b), lift_required_N=a.lift_g * 1e-3 * G0,
                pitch_limit=math.radians(PITCH_LIMIT_DEG if a.pitch_limit_deg is None else a.pitch_limit_deg),
                newmark_damping=NEWMARK_DAMPING if a.newmark_damping is None else a.newmark_damping,
                objective=a.objective,
                tip_pitch_limit=None if a.tip_pitch_limit_deg is None else math.radians(a.tip_pitch_limit_deg))


@contextlib.contextmanager
def _executor(a):
    from ..executors import dask_executor, local_executor

    if a.scheduler:
        with dask_executor(a.scheduler) as ex:
            yield ex
    else:
        with local_executor(a.workers) as ex:
            yield ex


def _say(a):
    from ..batch import print_progress

    return (lambda s: None) if a.quiet else print_progress


def _both(value: str, options: tuple) -> tuple:
    return options if value == "both" else (value,)


# --------------------------------------------------------------------------------------------------
def _reeval_text(r: dict) -> str:
    parts = [f"{lab} {r[k]['power_W_per_kg']:.4f}" for k, lab in (("paper_integrator", "paper's procedure"),
                                                                  ("periodic_state", "periodic"),
                                                                  ("periodic_state_fine", "periodic fine"))
             if r.get(k)]
    return ("\n  re-evaluated [W/kg]: " + ", ".join(parts)) if parts else ""


def _case1(a, kw, ex, say, refine=None) -> int:
    import numpy as np

    from ..simulation import simulate
    from . import plots as op
    from .cases import case_problem
    from .maps import frequency_sensitivity, objective_line, roughness
    from .search import optimize

    wings, drives = _both(a.wing, ("twistable", "rigid")), _both(a.drive, ("kers", "nonkers"))
    results = {}
    for drive in drives:
        rigid_opt = None
        for wing in sorted(wings, key=lambda w: w != "rigid"):  # rigid first: its optimum seeds the twistable run
            prob = case_problem(1, wing, drive, **kw)
            extra = []
            if wing == "twistable" and rigid_opt is not None:
                v = dict(rigid_opt.best.values, young_modulus=prob.bounds.young_modulus[1])
                extra = [v]  # the rigid optimum as the stiffest twistable wing
            r = optimize(prob, executor=ex, extra_starts=extra, progress=say)
            if refine is not None:
                r = refine(r)
            results[(wing, drive)] = r
            if wing == "rigid":
                rigid_opt = r
    recs = [results[(w, d)].record() for d in drives for w in wings]
    for r in recs:
        if not r["feasible"]:
            print(f"case 1 {r['wing']}/{r['drive']}: INFEASIBLE: no design meets the constraints (lift >= "
                  f"{r['lift_required_g']:g} g, pitch <= {r['pitch_limit_deg']:g} deg); the best one found makes "
                  f"{r['lift_mean_g']:.4g} g at {r['power_W_per_kg']:.4g} W/kg, pitch {r['pitch_amplitude_deg']:.1f} "
                  f"deg; {r['n_evaluations']} simulations, {r['wall_time_s']:.1f} s")
            continue
        if "fidelity" in r:
            print(f"case 1 {r['wing']}/{r['drive']} [{r['fidelity']} level]: {r['power_W_per_kg']:.4f} W/kg at "
                  f"f = {r['f_Hz']:.3f} Hz, k_eta = {r['k_eta_Nm_per_rad']:.4g} N m/rad"
                  + (f", E = {r['E_Pa']:.4g} Pa" if "E_Pa" in r else "") + f"; lift {r['lift_mean_g']:.4f} g; "
                  f"{'converged' if r['converged'] else r['stop_reason']}; runs: {runs_text(r['n_evaluations'])}; "
                  f"{r['wall_time_s']:.1f} s; the paper model's optimum {r['paper_optimum']['power_W_per_kg']:.4f} "
                  "W/kg")
            continue
        print(f"case 1 {r['wing']}/{r['drive']}: {r['power_W_per_kg']:.4f} W/kg at f = {r['f_Hz']:.3f} Hz, "
              f"k_eta = {r['k_eta_Nm_per_rad']:.4g} N m/rad" + (f", E = {r['E_Pa']:.4g} Pa" if "E_Pa" in r else "") +
              f"; lift {r['lift_mean_g']:.4f} g, pitch {r['pitch_amplitude_deg']:.1f} deg, twist "
              f"{r['twist_amplitude_deg']:.1f} deg; active: {', '.join(r['active_constraints']) or 'none'}; "
              f"{r['n_evaluations']} simulations, {r['wall_time_s']:.1f} s; "
              f"check {'passed' if r.get('convergence_check', {}).get('passed') else 'FAILED'}" + _reeval_text(r))
    for r in recs:
        for key, sub in (("paper_power_W_per_kg", "paper_integrator"), ("periodic_power_W_per_kg", "periodic_state"),
                         ("periodic_fine_power_W_per_kg", "periodic_state_fine")):
            r_sub = r.get(sub) or {}
            r.setdefault(key, r_sub.get("power_W_per_kg", math.nan))
    table = {k: [r.get(k, math.nan) for r in recs] for k in
             ("wing", "drive", "f_Hz", "k_eta_Nm_per_rad", "E_Pa", "power_W_per_kg", "power_kers_W_per_kg",
              "power_nonkers_W_per_kg", "lift_mean_g", "pitch_amplitude_deg", "twist_amplitude_deg",
              "tip_pitch_amplitude_deg", "feasible", "n_evaluations", "wall_time_s", "lift_constraint_active",
              "root_pitch_limit_active", "tip_pitch_limit_active", "paper_power_W_per_kg", "periodic_power_W_per_kg",
              "periodic_fine_power_W_per_kg")}
    warnings = _warnings(recs)
    doc = recs[0] if len(recs) == 1 else {"results": recs, "warnings": warnings}
    out = Path(a.out) if a.out else None
    if a.json:
        write_json(a.json, doc)
    if a.csv:
        write_csv(a.csv, table)
    if out:
        write_json(out / "case1_optima.json", {"results": recs, "warnings": warnings})
        write_csv(out / "case1_optima.csv", table)
    want_hist = (a.plot or out) and refine is None  # the figures below are the paper model's
    for drive in drives:
        if not want_hist:
            break
        sims = {w: simulate(results[(w, drive)].problem.case(results[(w, drive)].best.x)) for w in wings}
        title = f"Case 1 optima, optimised for {drive}: " + "; ".join(
            f"{w} {results[(w, drive)].best.power_W_per_kg:.2f} W/kg" for w in wings)
        if a.plot and drive == drives[0]:
            op.plot_case1_histories(sims, a.plot, title=title)
        if out:
            op.plot_case1_histories(sims, out / f"case1_histories_{drive}.png", out / f"case1_histories_{drive}.csv",
                                    title=title)
            sens = {}
            for w in wings:
                r = results[(w, drive)]
                d = frequency_sensitivity(r, executor=ex)
                d["f_opt"] = r.best.values["frequency"]
                sens[w] = d
            op.plot_frequency_sensitivity(sens, a.lift_g, out / f"case1_frequency_{drive}.png",
                                          out / f"case1_frequency_{drive}.csv",
                                          title=f"Case 1 optima ({drive}): frequency sensitivity, k_eta and E fixed")
            say(f"[case 1] figures for {drive} written")
    if out and len(drives) == 2 and refine is None:
        op.plot_kers_vs_nonkers(recs, out / "case1_kers_vs_nonkers.png", out / "case1_kers_vs_nonkers.csv",
                                title="Case 1: KERS vs non-KERS optima")
    if out and refine is None and ("twistable", drives[0]) in results:
        r = results[("twistable", drives[0])]
        e = np.zeros(len(r.problem.free))
        e[r.problem.free.index("young_modulus")] = 1.0
        fd = 2e-3
        line = objective_line(r.problem, np.array(r.best.x), e, 0.01, 81, executor=ex,
                              dampings=(0.0, r.problem.newmark_damping))
        rough = {k: roughness(v) for k, v in line.items() if k.startswith("power")}
        op.plot_smoothness(line, out / "case1_smoothness.png", out / "case1_smoothness.csv", fd_step=fd,
                           title=f"objective along log10 E through the twistable {drives[0]} optimum; relative RMS of "
                                 "2nd differences: " + ", ".join(f"alpha = {k.split('_alpha')[-1]}: {v:.1e}"
                                                                  for k, v in rough.items()))
        write_json(out / "case1_smoothness.json", {
            "roughness_rms_second_difference_rel": rough, "fd_step": fd,
            "line": "x = x_opt + s e_E, unit box (log10 E over 4 decades), 81 points, |s| <= 0.01"})
    return _infeasible_exit(recs)


def _warnings(recs) -> list[str]:
    """The plausibility warnings of the optimisations' records (each summarised once over its designs, named by its
    wing, drive and fixed variables when there are several), printed once on stderr."""
    from ..plausibility import print_warnings

    out = []
    for r in recs:
        tag = f"{r['wing']}/{r['drive']}" + "".join(f" {k}={v:.4g}" for k, v in (r.get("fixed") or {}).items())
        out += [w if len(recs) == 1 else f"{tag}: {w}" for w in r.get("warnings", ())]
    print_warnings(out)
    return out


def _infeasible_exit(recs) -> int:
    """Exit code 4 with a message on stderr if any optimum is infeasible, else 0."""
    bad = [f"{r['wing']}/{r['drive']}" + (f" at {r['fixed']}" if r.get("fixed") else "")
           for r in recs if not r.get("feasible")]
    if bad:
        sys.stderr.write(f"twistwing optimize: infeasible: no design meets the constraints for {', '.join(bad)}; "
                         f"the JSON says feasible: false (exit code {EXIT_INFEASIBLE})\n")
        return EXIT_INFEASIBLE
    return 0


def _sweep(a, kw, ex, say, refine=None) -> int:
    from . import plots as op
    from .cases import sweep, sweep_table

    wings, drives = _both(a.wing, ("twistable", "rigid")), _both(a.drive, ("kers", "nonkers"))
    tables, allrecs = {}, []
    t0 = time.perf_counter()
    for drive in drives:
        for wing in wings:
            res = sweep(a.case, wing, drive, a.values, ex, progress=say, refine=refine, **kw)
            tables[(wing, drive)] = sweep_table(res)
            for r in res:
                rec = r.record()
                rec.pop("starts", None)
                allrecs.append(rec)
    key = "f_Hz" if a.case == 2 else "k_eta_Nm_per_rad"
    flat = {"wing": [], "drive": []}
    for (wing, drive), t in tables.items():
        n = len(t[key])
        flat["wing"] += [wing] * n
        flat["drive"] += [drive] * n
        for k, v in t.items():
            flat.setdefault(k, []).extend(v)
    for (wing, drive), t in tables.items():
        print(f"case {a.case} {wing}/{drive} [W/kg (lift g; active constraints)]: " + ", ".join(
            f"{x:.4g}->{p:.2f} ({lg:.3f} g; {_active_text(t, i)}){'' if ok else ' INFEASIBLE'}"
            for i, (x, p, lg, ok) in enumerate(zip(t[key], t["power_W_per_kg"], t["lift_mean_g"], t["feasible"]))))
    print(f"case {a.case}: {len(allrecs)} optimisations in {time.perf_counter() - t0:.1f} s")
    doc = {"case": a.case, "results": allrecs, "warnings": _warnings(allrecs)}
    if a.json:
        write_json(a.json, doc)
    if a.csv:
        write_csv(a.csv, flat)
    title = (f"Case {a.case}: optima at prescribed " + ("f (k_eta, E free)" if a.case == 2 else "k_eta (f, E free)")
             + f"; lift >= {a.lift_g:g} g")
    if a.plot:
        op.plot_sweep(tables, a.case, a.plot, title=title)
    if a.out:
        out = Path(a.out)
        write_json(out / f"case{a.case}_optima.json", doc)
        write_csv(out / f"case{a.case}_optima.csv", flat)
        op.plot_sweep(tables, a.case, out / f"case{a.case}_curves.png", title=title)
        if len(drives) == 2:
            op.plot_drive_comparison(tables, a.case, out / f"case{a.case}_kers_vs_nonkers.png",
                                     out / f"case{a.case}_kers_vs_nonkers.csv",
                                     title=f"Case {a.case}: KERS- vs non-KERS-optimal wings, both power measures "
                                           "(paper Fig. 16)")
    return _infeasible_exit(allrecs)


def _active_text(t: dict, i: int) -> str:
    act = [name for name, key in (("lift", "lift_constraint_active"), ("root pitch", "root_pitch_limit_active"),
                                  ("tip pitch", "tip_pitch_limit_active")) if t[key][i]]
    return ", ".join(act) or "none"


def _run_optimize(a) -> int:
    from ..executors import check_workers
    from .fidelity_cli import check_fidelity_args, level_chain

    refuse_inert(a, OPTIMIZE_RULES)
    _check_values(a)
    check_fidelity_args(a)
    level_workers = 1
    if a.fidelity != "paper":  # the paper model in this process on its threaded kernel, the levels on workers
        level_workers = a.workers if a.workers is not None else max(2, os.cpu_count() or 1)
        check_workers(level_workers, "--workers")
        a.workers = 1
    kw = _problem_kw(a)
    check_outputs({"--json": a.json, "--csv": a.csv}, figures={"--plot": a.plot},
                  dirs={"--out": a.out, "--cache": a.cache})
    say = _say(a)
    with contextlib.ExitStack() as stack:
        if a.out:
            stack.enter_context(OutputLock(a.out, "twistwing optimize"))
        ex = stack.enter_context(_executor(a))
        refine = None
        if a.fidelity != "paper":
            from .fidelity_cli import open_levels
            from .multifidelity import optimize_multifidelity

            names = tuple(dict.fromkeys(n for w in _both(a.wing, ("twistable", "rigid"))
                                        for n in level_chain(a.fidelity, w == "rigid")))
            levels = stack.enter_context(open_levels(a, names, level_workers))

            def refine(r):
                chain = level_chain(a.fidelity, r.problem.rigid)
                return optimize_multifidelity(r.problem, r, [levels[n] for n in chain], progress=say)

        return _case1(a, kw, ex, say, refine) if a.case == 1 else _sweep(a, kw, ex, say, refine)


def _run_map(a) -> int:
    import numpy as np

    from ..batch import rate_text
    from . import plots as op
    from .maps import stiffness_map
    from .problem import OptimizationProblem

    refuse_inert(a, MAP_RULES)
    check_outputs({"--json": a.json, "--csv": a.csv}, figures={"--plot": a.plot})
    optimum = None
    if a.optimum:
        rec = _read_optimum(a.optimum, a.optimum_drive or "kers")
        optimum = {"k_eta_Nm_per_rad": rec["k_eta_Nm_per_rad"], "E_Pa": rec["E_Pa"],
                   "label": f"optimum ({rec.get('drive', '?')}): {rec['power_W_per_kg']:.2f} W/kg"}
        freq = a.frequency if a.frequency is not None else rec["f_Hz"]
    elif a.frequency is None:
        raise ParameterError("give --frequency HZ or --optimum PATH (a case-1 JSON)")
    else:
        freq = a.frequency
    integer("twistwing map", "--grid", a.grid, 2, 1000)
    a.frequency = freq
    prob = OptimizationProblem(**_problem_kw(a))
    t0 = time.perf_counter()
    with _executor(a) as ex:
        data = stiffness_map(prob, a.grid, freq, ex, progress=_say(a))
    wall = time.perf_counter() - t0
    n = a.grid * a.grid
    print(f"map {a.grid} x {a.grid} at f = {freq:.4g} Hz: {n} designs in {wall:.1f} s ({rate_text(n, wall)}); "
          f"lift {np.nanmin(data['lift_mean_g']):.3g}..{np.nanmax(data['lift_mean_g']):.3g} g")
    from ..plausibility import print_warnings

    print_warnings(data.warnings)
    if a.json:
        write_json(a.json, {"grid": a.grid, "frequency_Hz": freq, "lift_required_g": a.lift_g, "wall_time_s": wall,
                            "optimum": optimum, "warnings": data.warnings, "wing": as_dict(prob.base.wing),
                            **{k: np.asarray(v).tolist() for k, v in data.items()}})
    if a.csv:
        write_csv(a.csv, op.map_table(data))
    if a.plot:
        op.plot_map(data, a.lift_g, a.plot, optimum=optimum,
                    title=f"(k_eta, E) map at f = {freq:.4g} Hz, {a.grid} x {a.grid}")
    return 0


def _read_optimum(path, drive: str) -> dict:
    """The twistable optimum of a case-1 JSON (``twistwing optimize --case 1 --json``), checked before the map."""
    import json

    p = Path(path)
    try:
        rec = json.loads(p.read_text())
    except FileNotFoundError:
        raise ParameterError(f"--optimum {path!r}: no such file") from None
    except IsADirectoryError:
        raise ParameterError(f"--optimum {path!r} is a folder; give a case-1 JSON file") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ParameterError(f"--optimum {path!r}: not a readable JSON file ({type(exc).__name__}: {exc})") from None
    where = f"--optimum {path!r}"
    if isinstance(rec, dict) and isinstance(rec.get("results"), list) and rec["results"]:
        results = rec["results"]
        i = next((i for i, r in enumerate(results) if isinstance(r, dict) and r.get("wing") == "twistable"
                  and r.get("drive") == drive), 0)
        rec, where = results[i], f"{where}: results[{i}]"
    keys = ("k_eta_Nm_per_rad", "E_Pa", "f_Hz", "power_W_per_kg")
    if not isinstance(rec, dict) or not all(k in rec for k in keys):
        raise ParameterError(f"--optimum {path!r}: needs a twistable case-1 optimum with numbers for "
                             f"{', '.join(keys)} (the JSON of twistwing optimize --case 1 --wing twistable)")
    # a boolean, a string, NaN or an infinity is refused by name
    return {**rec, **{k: positive(where, k, rec[k]) for k in keys[:3]},
            "power_W_per_kg": finite(where, "power_W_per_kg", rec["power_W_per_kg"])}


def register(sub) -> None:
    p = sub.add_parser("optimize", help="minimum hovering power for the required lift: the paper's Cases 1-3",
                       allow_abbrev=False)
    p.add_argument("--case", type=whole_number, choices=(1, 2, 3), required=True,
                   help="1: k_eta, E, f free; 2: f prescribed (--values, 20..30 Hz); 3: k_eta prescribed (3e-4..1e-3)")
    p.add_argument("--wing", choices=("twistable", "rigid", "both"), default="twistable",
                   help="twistable (k_eta, E, f free) or rigid wing (k_eta, f free), or both (%(default)s)")
    p.add_argument("--drive", choices=("kers", "nonkers", "both"), default="kers",
                   help="power measure: KERS (Eq. 36) or non-KERS (Eq. 37), or both (%(default)s)")
    p.add_argument("--values", type=finite_number, nargs="+", default=None, metavar="V",
                   help="prescribed f [Hz] (case 2) or k_eta [N m/rad] (case 3); default the paper's ranges")
    p.add_argument("--json", metavar="PATH", help="the optimum (case 1, one wing and drive) or a list of optima")
    p.add_argument("--csv", metavar="PATH", help="table of optima")
    p.add_argument("--plot", metavar="PATH", help="case 1: histories of the optima; cases 2/3: curves of the optima")
    p.add_argument("--out", metavar="DIR", help="write all tables and figures of the case to DIR (locked while "
                                                "written)")
    _add_common(p)
    add_fidelity_arguments(p)
    p.set_defaults(func=_run_optimize)

    m = sub.add_parser("map", help="N x N lift and power over (k_eta, E) at one frequency", allow_abbrev=False)
    m.add_argument("--grid", type=whole_number, default=50, metavar="N", help="points per axis (50)")
    m.add_argument("--optimum", metavar="PATH", help="case-1 JSON: mark its twistable optimum, use its frequency")
    m.add_argument("--optimum-drive", choices=("kers", "nonkers"), default=None,
                   help="which optimum of a multi-result --optimum file (kers)")
    m.add_argument("--json", metavar="PATH", help="write the map's arrays as JSON")
    m.add_argument("--csv", metavar="PATH", help="write the map as a table (one row per design)")
    m.add_argument("--plot", metavar="PATH", help="write a figure of the map (format by suffix: .png, .pdf, ...)")
    _add_common(m)
    m.set_defaults(func=_run_map, frequency=None)  # --frequency HZ: the map's frequency (default: the optimum's)
