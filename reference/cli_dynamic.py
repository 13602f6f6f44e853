"""``twistwing reference simulate``: the Exudyn plate reference for one wing, same options and JSON as
``twistwing simulate``.

Of rom's discretisation options the reference uses --strips, --steps-per-cycle and --cycles; --order,
--gauss-points, --newton-tol, --newton-max-iter, --newmark-gamma/beta and --start belong to rom's solver and are
refused by name (the reference's integrator is generalised-alpha, --spectral-radius; its plate starts at rest).
"""
from __future__ import annotations

import sys
import time

from rom.cli_simulate import (add_case_arguments, add_kinematics_argument, add_output_arguments, case_from_args,
                              check_output_arguments, metrics_record, warn, write_outputs)
from rom.checks import finite_number
from rom.cli_options import CASE_RULES, Rule, refuse_inert

_ROM_SOLVER = "it is rom's solver setting; the plate has its own discretisation (--mesh) and generalised-alpha " \
              "integrator (--spectral-radius)"
#: when the options of ``twistwing reference simulate`` act (rom.cli_options)
REFERENCE_RULES = (
    Rule("--rigid", lambda a: False, "the reference has no rigid wing; use a large --young-modulus (e.g. 1e10)"),
    *(Rule(opt, lambda a: False, _ROM_SOLVER) for opt in (
        "--order", "--gauss-points", "--newton-tol", "--newton-max-iter", "--newmark-gamma", "--newmark-beta")),
    Rule("--start", lambda a: False, "the plate starts undeformed, moving rigidly with the frame (reference.dynamic)"),
    *(r for r in CASE_RULES if r.option.startswith("--heave")),
)


def history_columns(res) -> dict:
    """CSV columns of a reference run's histories (SI units, radians)."""
    return {"t_s": res.t, "phi_rad": res.phi, "theta_rad": res.theta, "eta_rad": res.pitch,
            "tip_twist_rad": res.tip_twist, "tip_shortening_m": res.tip_shortening, "lift_N": res.lift,
            "drag_N": res.drag, "torque_sweep_Nm": res.torque_sweep, "torque_heave_Nm": res.torque_heave,
            "power_total_W": res.power_total, "power_aero_W": res.power_aero,
            "power_inertial_W": res.power_inertial, "power_elastic_W": res.power_elastic}


def _run(a) -> int:
    from .dynamic import DynamicSettings, simulate_reference
    from .plate import MeshParams, check_rectangular

    refuse_inert(a, REFERENCE_RULES)
    case = case_from_args(a)
    check_rectangular(case.wing)
    mesh = MeshParams.parse(a.mesh)
    settings = DynamicSettings(mesh=mesh, spectral_radius=a.spectral_radius,
                               load_coupling="lagged" if a.lagged_loads else "implicit")
    check_output_arguments(a)
    from rom.plausibility import settings_warnings

    pre = [w for w in settings_warnings(case) if not w.startswith("newton_tol")]  # rom's Newton: not used here
    warn(pre)
    print(f"reference {mesh.label}: {case.solver.cycles} cycles x {case.solver.steps_per_cycle} steps, "
          f"E = {case.wing.young_modulus:.3g} Pa", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    res = simulate_reference(case, settings=settings, progress=True)
    wall = time.perf_counter() - t0
    rec = metrics_record(res.metrics(), case, wall, f"reference-{mesh.label}")
    rec["reference_settings"] = {"mesh": mesh.label, "reduced_integration": mesh.reduced_integration,
                                 "spectral_radius": settings.spectral_radius,
                                 "load_coupling": settings.load_coupling,
                                 "root": "hinged (root chord rigid, turns with the pitch)",
                                 "loads": "quasi-steady strip loads (rom.aero.strip_loads), follower, "
                                          + ("implicit (the added mass extrapolated to each step's end)"
                                             if settings.load_coupling == "implicit"
                                             else "applied from the pre-step state")}
    write_outputs(a, rec, res, history_columns(res), pre, res.pitch[res.analysed])
    return 0


def register(rsub) -> None:
    p = rsub.add_parser("simulate", help="simulate the Exudyn plate reference for one wing",
                        description=__doc__.split("\n\n")[1].replace("\n", " "), allow_abbrev=False)
    add_case_arguments(p)
    add_kinematics_argument(p)
    g = p.add_argument_group("reference")
    g.add_argument("--mesh", default="8x4", metavar="NXxNY",
                   help="plate elements spanwise x chordwise (%(default)s)")
    g.add_argument("--spectral-radius", type=finite_number, default=0.8, metavar="RHO",
                   help="generalised-alpha spectral radius (%(default)s)")
    g.add_argument("--lagged-loads", action="store_true",
                   help="each step's loads from the state at its start (first order in the step; default: "
                        "implicit, second order, see reference.dynamic)")
    add_output_arguments(p)
    p.set_defaults(func=_run)
