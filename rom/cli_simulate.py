"""``twistwing simulate``: one reduced-model simulation; also the case options shared with the reference."""
from __future__ import annotations

import dataclasses
import math
import time

from .checks import finite_number, whole_number
from .io import write_csv, write_json
from .outputs import check_outputs
from .params import (MIN_NEWTON_ITER, Case, FluidParams, Kinematics, ModelParams, ParameterError, SolverSettings,
                     WingParams)
from .cli_options import CASE_RULES, NEWMARK_RULES, Rule, refuse_inert
from .cli_planform import add_wing_shape_arguments, wing_of_args
from .structures import get_model, model_names, model_of

_W, _K, _S = WingParams(), Kinematics(), SolverSettings()


def add_case_arguments(p) -> None:
    """Options for every parameter of a :class:`rom.params.Case` (angles in degrees here, radians inside)."""
    g = p.add_argument_group("wing")
    g.add_argument("--span", type=finite_number, default=_W.span, metavar="M", help="span R [m] (%(default)s)")
    g.add_argument("--chord", type=finite_number, default=None, metavar="M",
                   help=f"chord c [m], of a --planform shape its root chord ({_W.chord})")
    g.add_argument("--thickness", type=finite_number, default=None, metavar="M",
                   help=f"uniform thickness h [m] ({_W.thickness})")
    add_wing_shape_arguments(g)
    m = g.add_mutually_exclusive_group()
    m.add_argument("--density", type=finite_number, default=None, metavar="KG_PER_M3",
                   help=f"wing density [kg/m^3] ({_W.density})")
    m.add_argument("--mass", type=finite_number, default=None, metavar="KG", help="wing mass [kg] (instead of --density)")
    g.add_argument("--young-modulus", type=finite_number, default=None, metavar="PA",
                   help=f"Young's modulus E [Pa] ({_W.young_modulus:g})")
    g.add_argument("--poisson-ratio", type=finite_number, default=None, metavar="NU",
                   help=f"Poisson's ratio nu [-], in (-1, 0.5) ({_W.poisson_ratio:g})")
    g.add_argument("--root-stiffness", type=finite_number, default=None, metavar="NM_PER_RAD",
                   help=f"root torsional stiffness k_eta [N m/rad] ({_W.root_stiffness:g})")
    g = p.add_argument_group("kinematics and fluid")
    g.add_argument("--frequency", type=finite_number, default=None, metavar="HZ",
                   help=f"flapping frequency f [Hz] ({_K.frequency:g})")
    g.add_argument("--sweep-amplitude", type=finite_number, default=math.degrees(_K.sweep_amplitude), metavar="DEG",
                   help="sweep amplitude phi_m [deg] (%(default)s)")
    g.add_argument("--heave-amplitude", type=finite_number, default=0.0, metavar="DEG", help="heave amplitude [deg] (0)")
    g.add_argument("--heave-phase", type=finite_number, default=None, metavar="DEG",
                   help="heave phase [deg] (0; with a --heave-amplitude)")
    g.add_argument("--heave-harmonic", type=whole_number, default=None, metavar="N",
                   help=f"heave frequency / flapping frequency ({_K.heave_harmonic}; with a --heave-amplitude)")
    g.add_argument("--fluid-density", type=finite_number, default=FluidParams().density, metavar="KG_PER_M3",
                   help="air density [kg/m^3] (%(default)s); 0 for vacuum")
    g = p.add_argument_group("model and discretisation")
    g.add_argument("--order", type=whole_number, default=None, metavar="N",
                   help=f"twist order 1..5 ({ModelParams().order}; enriched model: rom.enriched.DEFAULT_ENRICHED's)")
    g.add_argument("--rigid", action="store_true", help="rigid wing (no twist, no shortening)")
    g.add_argument("--strips", type=whole_number, default=_S.strips, metavar="N",
                   help="aerodynamic strips, 1..10000 (%(default)s)")
    g.add_argument("--gauss-points", type=whole_number, default=_S.gauss_points, metavar="N",
                   help="spanwise Gauss points of the structural integrals (default: 2 x order + 4)")
    g.add_argument("--steps-per-cycle", type=whole_number, default=_S.steps_per_cycle, metavar="N",
                   help="Newmark time steps per flapping cycle, >= 20 (%(default)s)")
    g.add_argument("--cycles", type=whole_number, default=_S.cycles, metavar="N",
                   help="simulated cycles; the last is analysed, so use >= 2 (%(default)s)")
    g.add_argument("--newton-tol", type=finite_number, default=None, metavar="TOL",
                   help=f"Newton tolerance on the coordinate update [rad], <= 1e-2 ({_S.newton_tol:g})")
    g.add_argument("--newton-max-iter", type=whole_number, default=None, metavar="N",
                   help=f"Newton iterations per step, {MIN_NEWTON_ITER}..1000 ({_S.newton_max_iter}; coarse steps "
                        "need more: about 5 at 100 steps per cycle)")
    g.add_argument("--newmark-gamma", type=finite_number, default=None, metavar="GAMMA",
                   help=f"Newmark gamma, >= 1/2 ({_S.newmark_gamma:g}; the paper model's integrator)")
    g.add_argument("--newmark-beta", type=finite_number, default=None, metavar="BETA",
                   help=f"Newmark beta, >= (gamma + 1/2)^2 / 4 ({_S.newmark_beta:g}; the paper model's integrator)")
    g.add_argument("--start", choices=("relaxed", "undeformed"), default=None,
                   help=f"initial elastic state ({_S.start}; see rom.params.SolverSettings)")


def add_steady_argument(p) -> None:
    """``--steady``: only for the reduced model (the Exudyn reference always runs the paper's transient cycles)."""
    p.add_argument("--steady", choices=("transient", "periodic"), default=_S.steady,
                   help="transient: analyse the last of --cycles cycles (the paper's); periodic: one cycle from the "
                        "periodic state found by shooting (rom.periodic) (%(default)s)")


def _or(value, default):
    """An option's value, or its default when it was not given (the parser's None)."""
    return default if value is None else value


def case_from_args(a) -> Case:
    """Build (and so validate) the Case named by the options of :func:`add_case_arguments`."""
    wing = wing_of_args(a, density=_or(a.density, _W.density), young_modulus=_or(a.young_modulus, _W.young_modulus),
                        poisson_ratio=_or(a.poisson_ratio, _W.poisson_ratio),
                        root_stiffness=_or(a.root_stiffness, _W.root_stiffness))
    kin = Kinematics(frequency=_or(a.frequency, _K.frequency), sweep_amplitude=math.radians(a.sweep_amplitude),
                     heave_amplitude=math.radians(a.heave_amplitude),
                     heave_phase=math.radians(_or(a.heave_phase, 0.0)),
                     heave_harmonic=_or(a.heave_harmonic, _K.heave_harmonic))
    if getattr(a, "kinematics", None) is not None:
        kin = kinematics_of_file(a, kin)
    return Case(wing=wing, kinematics=kin, fluid=FluidParams(density=a.fluid_density),
                model=ModelParams(order=ModelParams().order if a.order is None else a.order, rigid=a.rigid),
                solver=SolverSettings(strips=a.strips, gauss_points=a.gauss_points,
                                      steps_per_cycle=a.steps_per_cycle, cycles=a.cycles,
                                      newton_tol=_or(a.newton_tol, _S.newton_tol),
                                      newton_max_iter=_or(a.newton_max_iter, _S.newton_max_iter),
                                      newmark_gamma=_or(a.newmark_gamma, _S.newmark_gamma),
                                      newmark_beta=_or(a.newmark_beta, _S.newmark_beta),
                                      start=_or(a.start, _S.start),
                                      steady=getattr(a, "steady", _S.steady)))


def add_kinematics_argument(p) -> None:
    """``--kinematics FILE``: the sweep (and heave) from a CSV kinematics file (rom.motion_laws, docs/wings.md)."""
    p.add_argument("--kinematics", metavar="FILE", default=None,
                   help="the sweep, and the heave if the file has it, from a CSV kinematics file of one period "
                        "(t_over_T,sweep_deg[,heave_deg], or harmonic,sweep_cos_deg,sweep_sin_deg[,heave_cos_deg,"
                        "heave_sin_deg]; docs/wings.md), at --frequency; replaces --sweep-amplitude")


def kinematics_of_file(a, kin: Kinematics) -> Kinematics:
    """``kin`` with the laws of ``--kinematics`` (rom.motion_laws.kinematics_from_csv); the options the file
    replaces must be left at their defaults."""
    from .motion_laws import kinematics_from_csv

    if a.sweep_amplitude != math.degrees(_K.sweep_amplitude):
        raise ParameterError(f"--sweep-amplitude {a.sweep_amplitude!r} and --kinematics {a.kinematics!r} "
                             "both give the sweep; give one or the other")
    out = kinematics_from_csv(a.kinematics, kin)
    if out.heave_law is not None and (a.heave_amplitude, a.heave_phase, a.heave_harmonic) != (0.0, None, None):
        raise ParameterError(f"--kinematics {a.kinematics!r} gives the heave; --heave-amplitude, "
                             "--heave-phase and --heave-harmonic would contradict it (leave them out)")
    return out


def add_output_arguments(p) -> None:
    p.add_argument("--json", metavar="PATH", help="write the cycle metrics and parameters as JSON")
    p.add_argument("--csv", metavar="PATH", help="write the time histories as CSV")
    p.add_argument("--plot", metavar="PATH",
                   help="write a figure of pitch, twist, lift, drag and power (format by suffix: .png, .pdf, ...)")


def check_output_arguments(a) -> None:
    """Check --json, --csv and --plot before the run (rom.outputs: exit 2 for a path that cannot be written)."""
    check_outputs({"--json": a.json, "--csv": a.csv}, figures={"--plot": a.plot})


def warn(warnings) -> None:
    """Warnings of a run on stderr, one line each (rom.plausibility.print_warnings)."""
    from .plausibility import print_warnings

    print_warnings(warnings)


def metrics_record(metrics, case: Case, wall_time_s: float, model: str) -> dict:
    """The JSON object of ``twistwing simulate`` (and ``twistwing reference simulate``): same keys for both, plus
    ``periodicity_residual`` for a periodic run (largest scaled change of the state over the cycle, rom.periodic)."""
    rec = {
        "model": model,
        "steady": case.solver.steady,
        "lift_mean_N": metrics.lift_mean_N,
        "lift_mean_g": metrics.lift_mean_g,
        "drag_mean_N": metrics.drag_mean_N,
        "power_kers_W": metrics.power_kers_W,
        "power_nonkers_W": metrics.power_nonkers_W,
        "power_kers_W_per_kg": metrics.power_kers_W_per_kg,
        "power_nonkers_W_per_kg": metrics.power_nonkers_W_per_kg,
        "power_aero_W": metrics.power_aero_W,
        "power_inertial_W": metrics.power_inertial_W,
        "power_elastic_W": metrics.power_elastic_W,
        "pitch_amplitude_deg": math.degrees(metrics.pitch_amplitude),
        "twist_amplitude_deg": math.degrees(metrics.twist_amplitude),
        "tip_pitch_amplitude_deg": math.degrees(metrics.tip_pitch_amplitude),
        "wall_time_s": wall_time_s,
        "warnings": [],
        "parameters": case.as_dict(),
    }
    if case.solver.steady == "periodic":
        rec["periodicity_residual"] = metrics.periodicity_residual
    return rec


def history_columns(res) -> dict:
    """CSV columns of a simulation's histories (SI units, radians)."""
    cols = {"t_s": res.t}
    structure = model_of(res.case)
    names = ["phi_rad", "theta_rad", "eta_rad"] + [f"q{i + 1}_rad" for i in range(res.n_twist)]
    names += structure.coordinate_names(res)
    for j, nm in enumerate(names):
        cols[nm] = res.q[:, j]
    for j, nm in enumerate(names):
        cols[nm.replace("_rad", "_dot_rad_per_s").replace("_m", "_dot_m_per_s")] = res.qd[:, j]
    cols.update(structure.extra_columns(res))
    cols.update(tip_twist_rad=res.tip_twist, lift_N=res.lift, drag_N=res.drag, torque_sweep_Nm=res.torque_sweep,
                torque_heave_Nm=res.torque_heave, torque_pitch_Nm=res.torque_pitch, power_total_W=res.power_total,
                power_aero_W=res.power_aero, power_inertial_W=res.power_inertial,
                power_elastic_W=res.power_elastic)
    return cols


def summary_text(rec: dict) -> str:
    return (f"{rec['model']}: mean lift {rec['lift_mean_g']:.4g} g ({rec['lift_mean_N'] * 1e3:.4g} mN); "
            f"power KERS {rec['power_kers_W'] * 1e3:.4g} mW ({rec['power_kers_W_per_kg']:.4g} W/kg), "
            f"non-KERS {rec['power_nonkers_W'] * 1e3:.4g} mW ({rec['power_nonkers_W_per_kg']:.4g} W/kg)\n"
            f"  amplitudes: root pitch {rec['pitch_amplitude_deg']:.2f} deg, tip twist "
            f"{rec['twist_amplitude_deg']:.2f} deg, tip pitch {rec['tip_pitch_amplitude_deg']:.2f} deg; "
            f"wall time {rec['wall_time_s']:.3g} s"
            + (f"\n  periodic state: residual {rec['periodicity_residual']:.2e}" if "periodicity_residual" in rec
               else ""))


def _run(a) -> int:
    from .plausibility import settings_warnings
    from .simulation import simulate

    refuse_inert(a, SIMULATE_RULES)
    case = case_from_args(a)
    structure = get_model(a.model)
    defaults = structure.default_params
    order = defaults.order if a.order is None else a.order
    case = dataclasses.replace(case, model=dataclasses.replace(defaults, order=order, rigid=case.model.rigid))
    label = structure.label(case.model)
    check_output_arguments(a)
    pre = settings_warnings(case)
    warn(pre)
    t0 = time.perf_counter()
    res = simulate(case)
    wall = time.perf_counter() - t0
    rec = metrics_record(res.metrics(), case, wall, label)
    write_outputs(a, rec, res, history_columns(res), pre, res.pitch[res.analysed])
    return 0


def write_outputs(a, rec: dict, res, columns: dict, warnings=(), pitch=None) -> None:
    """Print the summary and write what --json, --csv and --plot ask for (rom and reference alike).

    ``warnings``: those of the settings (already printed); the result's own (rom.plausibility) are added here,
    printed on stderr and listed under ``warnings`` in the JSON.
    """
    from .plausibility import result_warnings

    post = result_warnings(res.case, res.metrics(), pitch)
    warn(post)
    rec["warnings"] = [*warnings, *post]
    print(summary_text(rec))
    if a.json:
        write_json(a.json, rec)
    if a.csv:
        write_csv(a.csv, columns)
    if a.plot:
        from .plots import plot_histories

        plot_histories(res, a.plot, title=rec["model"])


#: when the options of ``twistwing simulate`` act (rom.cli_options)
SIMULATE_RULES = (
    Rule("--rigid", lambda a: get_model(a.model).rigid, "--model {a.model} needs an elastic wing"),
    *CASE_RULES, *NEWMARK_RULES)


def register(sub) -> None:
    p = sub.add_parser("simulate", help="simulate the reduced model for one wing", allow_abbrev=False)
    p.add_argument("--model", choices=model_names(), default=model_names()[0],
                   help="structural model: the paper's (Eq. 3, default) or the enriched one (rom.enriched; slow)")
    add_case_arguments(p)
    add_kinematics_argument(p)
    add_steady_argument(p)
    add_output_arguments(p)
    p.set_defaults(func=_run)
