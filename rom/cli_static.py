"""``twistwing static``: the reduced model (paper or enriched) under a static plate-validation load case (Sec. 3)."""
from __future__ import annotations

from .cases import STATIC_CASES, static_case
from .io import write_json
from .outputs import check_outputs
from .checks import finite_number, whole_number, positive
from .cli_options import Rule, refuse_inert
from .cli_planform import add_wing_shape_arguments, wing_of_args
from .params import ENRICHED_ORDER_RANGES, ModelParams, WingParams, as_dict
from .structures import get_model, model_names

_W = WingParams()


#: when the options of ``twistwing static`` act (rom.cli_options): the enriched field's orders, by the models that
#: read them
STATIC_RULES = tuple(
    Rule("--" + name.replace("_", "-"), lambda a: get_model(a.model).field_orders,
         "it applies to --model " + " or ".join(n for n in model_names() if get_model(n).field_orders)
         + " only (the {a.model} model has no enriched field)")
    for name, _, _ in ENRICHED_ORDER_RANGES)


def _run(a) -> int:
    refuse_inert(a, STATIC_RULES)
    wing = wing_of_args(a, young_modulus=a.young_modulus, poisson_ratio=a.poisson_ratio)
    factor = positive("static", "load_factor", a.load_factor)
    load = static_case(a.case).scaled(factor)
    orders = {name: getattr(a, name) for name, _, _ in ENRICHED_ORDER_RANGES if getattr(a, name) is not None}
    check_outputs({"--json": a.json})
    structure = get_model(a.model)
    structure.rules.check_wing(wing)  # a planform only where the model takes one, before any solve
    model = ModelParams(**{**as_dict(structure.default_params), "prescribed_pitch": None, **orders,
                           **({} if a.order is None else {"order": a.order})})
    rec = structure.static_record(load, wing, model)
    from .plausibility import print_warnings, static_findings, texts

    warnings = texts(static_findings(wing, rec["u_A_m"], rec["u_B_m"]))
    print_warnings(warnings)
    rec = {"model": a.model, "case": a.case, "young_modulus_Pa": wing.young_modulus, "load_factor": factor, **rec,
           "warnings": warnings,
           "parameters": {"wing": as_dict(wing), "load_case": as_dict(load), "model": as_dict(model)}}
    print(f"rom-{a.model} static case {a.case} x {factor:g}, E = {wing.young_modulus:.3g} Pa: "
          f"u_A = {rec['u_A_m'] * 1e3:.5g} mm, u_B = {rec['u_B_m'] * 1e3:.5g} mm, tip twist "
          f"{rec['tip_twist_deg']:.4g} deg; wall time {rec['wall_time_s']:.3g} s")
    if a.json:
        write_json(a.json, rec)
    return 0


def register(sub) -> None:
    p = sub.add_parser("static", help="reduced model (paper or enriched) under a static load case (paper Sec. 3)",
                       allow_abbrev=False)
    p.add_argument("--case", required=True, choices=sorted(STATIC_CASES), help="load case (paper Fig. 6)")
    p.add_argument("--young-modulus", type=finite_number, required=True, metavar="PA", help="Young's modulus E [Pa]")
    p.add_argument("--model", choices=model_names(), default=model_names()[0],
                   help="structural model: the paper's (Eq. 3) or the enriched one (rom.enriched) (%(default)s)")
    p.add_argument("--load-factor", type=finite_number, default=1.0, metavar="X", help="multiplies both loads of the case (%(default)s)")
    p.add_argument("--order", type=whole_number, default=None, metavar="N",
                   help="twist order 1..5 (default: 2 for paper, rom.enriched.DEFAULT_ENRICHED's for enriched)")
    g = p.add_argument_group("enriched field orders (default: rom.params.ModelParams)")
    for name, lo, hi in ENRICHED_ORDER_RANGES:
        what, direction = name.split("_")[0], name.split("_")[1]
        g.add_argument("--" + name.replace("_", "-"), type=whole_number, default=None, metavar=f"{lo}..{hi}",
                       help=f"enriched field: polynomial order of {what} in the {direction}wise direction, "
                            f"{lo}..{hi} (default: ModelParams.{name})")
    g = p.add_argument_group("wing")
    g.add_argument("--span", type=finite_number, default=_W.span, metavar="M", help="span R [m] (%(default)s)")
    g.add_argument("--chord", type=finite_number, default=None, metavar="M",
                   help=f"chord c [m], of a --planform shape its root chord ({_W.chord})")
    g.add_argument("--thickness", type=finite_number, default=None, metavar="M",
                   help=f"uniform thickness h [m] ({_W.thickness})")
    add_wing_shape_arguments(g)
    g.add_argument("--poisson-ratio", type=finite_number, default=_W.poisson_ratio, metavar="NU",
                   help="Poisson's ratio (%(default)s)")
    p.add_argument("--json", metavar="PATH", help="write u_A_m, u_B_m, tip_twist_deg, wall_time_s and the parameters")
    p.set_defaults(func=_run)
