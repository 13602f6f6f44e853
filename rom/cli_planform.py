"""``twistwing planform``: a wing planform's area, aspect ratio, radii of the moments of area and mass, printed,
drawn and written (rom.planform; millimetres and milligrams on the screen, SI units in the JSON)."""
from __future__ import annotations

import re

from .checks import finite_number, whole_number
from .cli_options import Rule, refuse_inert
from .io import write_json
from .outputs import check_outputs
from .params import ParameterError, WingParams
from .planform import DEFAULT_SHAPE_STATIONS

_W = WingParams()
#: the shapes by name (anything else is a CSV planform file)
SHAPES = "FILE | rectangle | taper:RATIO | elliptic | beta:R1,R2"
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
#: the smallest chord of the shapes that have one, as a fraction of --chord [-]
DEFAULT_MIN_CHORD_RATIO = 0.02


def _sampled(shape: str) -> bool:
    """The shape is sampled at stations, down to a smallest chord (elliptic, beta:R1,R2)."""
    return shape == "elliptic" or shape.startswith("beta:")


def _a_file(shape: str) -> bool:
    """SHAPE names a CSV planform file (not one of the shapes)."""
    return shape not in ("rectangle", "elliptic") and not shape.startswith(("taper:", "beta:"))


#: when an option of the planform command acts (rom.cli_options)
PLANFORM_RULES = (
    Rule("--min-chord-ratio", lambda a: _sampled(a.shape), "only the elliptic and beta shapes end at a smallest "
                                                           "chord; {a.shape} does not"),
    Rule("--stations", lambda a: _sampled(a.shape), "only the elliptic and beta shapes are sampled at stations; "
                                                    "{a.shape} has its own table"),
    Rule("--chord", lambda a: not _a_file(a.shape), "a planform file gives the chords (its chord_m column)"),
)


def planform_from_args(a):
    """The Planform named by the SHAPE argument and the options (validated by rom.planform)."""
    return shape_planform(a.shape, a.span, _W.chord if a.chord is None else a.chord, a.min_chord_ratio, a.stations)


def shape_planform(shape: str, span: float, chord: float, min_chord_ratio: float | None = None,
                   stations: int | None = None):
    """The Planform of SHAPE (:data:`SHAPES`) of span ``span`` [m] and root chord ``chord`` [m] (beta: the mean
    chord S/R); a file gives its own chords. ``min_chord_ratio`` and ``stations``: elliptic and beta (defaults
    :data:`DEFAULT_MIN_CHORD_RATIO`, rom.planform.DEFAULT_SHAPE_STATIONS)."""
    from .planform import Planform

    ratio = DEFAULT_MIN_CHORD_RATIO if min_chord_ratio is None else min_chord_ratio
    stations = DEFAULT_SHAPE_STATIONS if stations is None else stations
    if shape == "rectangle":
        return Planform.rectangle(span, chord)
    if shape == "elliptic":
        return Planform.elliptic(span, chord, min_chord_ratio=ratio, stations=stations)
    m = re.fullmatch(rf"taper:({_NUMBER})", shape)
    if m:
        return Planform.taper(span, chord, float(m.group(1)))
    m = re.fullmatch(rf"beta:({_NUMBER}),({_NUMBER})", shape)
    if m:
        from .checks import positive

        c = positive("planform", "chord", chord)
        return Planform.beta(span, span * c, float(m.group(1)), float(m.group(2)), ratio * c,
                             stations=stations)
    if shape.startswith(("taper", "beta")) and not shape.startswith(("./", "/")):
        raise ParameterError(f"planform: {shape!r}: the shapes are {SHAPES} (taper:0.5, beta:0.5,0.55; a file "
                             "of that name: ./NAME)")
    return Planform.from_csv(shape, span)


# --------------------------------------------------------------------------------------------------
# the wing options of the commands that run a model (simulate, static, optimize, map, reference ...)
# --------------------------------------------------------------------------------------------------
def add_wing_shape_arguments(g) -> None:
    """``--planform SHAPE`` and ``--thickness-file FILE`` in the argument group ``g`` (:func:`wing_of_args`)."""
    g.add_argument("--planform", metavar="SHAPE", default=None,
                   help=f"{SHAPES}: the wing's planform (docs/wings.md): a CSV planform file (x_over_R,chord_m"
                        "[,thickness_m]) or a shape of --span and --chord (the root chord; beta: the mean chord); "
                        "default: the rectangle --span x --chord. The paper model only")
    g.add_argument("--thickness-file", metavar="FILE", default=None,
                   help="a thickness table h(x/R) from a CSV thickness file (x_over_R,thickness_m) on the planform "
                        "(default: the rectangle's); replaces --thickness. The paper model only")


def wing_of_args(a, **fields) -> WingParams:
    """The WingParams of the options: --span, --chord, --thickness (None: not given), --planform,
    --thickness-file, and --mass or ``fields['density']``; ``fields``: the others (E, nu, k_eta)."""
    chord = _W.chord if a.chord is None else a.chord
    mass = getattr(a, "mass", None)
    if a.planform is None and a.thickness_file is None:
        kw = dict(span=a.span, chord=chord, thickness=_W.thickness if a.thickness is None else a.thickness, **fields)
        if mass is not None:
            kw.pop("density", None)
            return WingParams.from_mass(mass, **kw)
        return WingParams(**kw)
    shape = "rectangle" if a.planform is None else a.planform
    if a.chord is not None and _a_file(shape):
        raise ParameterError(f"--planform {shape!r} is a planform file, which gives the chords; "
                             f"--chord {a.chord!r} would contradict it (leave it out)")
    pf = shape_planform(shape, a.span, chord)
    if a.thickness_file is not None:
        if a.thickness is not None:
            raise ParameterError(f"--thickness-file {a.thickness_file!r} gives the thickness; "
                                 f"--thickness {a.thickness!r} would contradict it (give one or the other)")
        if pf.thickness is not None:
            raise ParameterError(f"--planform {shape!r} has a thickness_m column; --thickness-file "
                                 f"{a.thickness_file!r} would contradict it (give one or the other)")
        pf = pf.with_thickness_csv(a.thickness_file)
    elif pf.thickness is not None and a.thickness is not None:
        raise ParameterError(f"--planform {shape!r} has a thickness_m column; --thickness "
                             f"{a.thickness!r} would contradict it (give one or the other)")
    thickness = None if pf.thickness is not None else (_W.thickness if a.thickness is None else a.thickness)
    if mass is not None:
        from .checks import positive

        m = positive("WingParams", "mass", mass)
        fields = {**fields, "density": m / pf.mass(1.0, thickness)}  # the mass is linear in the density
    return WingParams.from_planform(pf, thickness, **fields)


def planform_record(pf, shape: str, density: float, thickness) -> dict:
    """The JSON object of ``twistwing planform`` (SI units)."""
    rec = {
        "shape": shape,
        "span_m": pf.span,
        "area_m2": pf.area,
        "aspect_ratio": pf.aspect_ratio,
        "mean_chord_m": pf.mean_chord,
        "root_chord_m": pf.chords[0],
        "tip_chord_m": pf.chords[-1],
        "max_chord_m": max(pf.chords),
        "r1": pf.r1,
        "r2": pf.r2,
        "r3": pf.r3,
        "density_kg_per_m3": density,
        "thickness_m": "table" if thickness is None else thickness,
        "mass_kg": pf.mass(density, thickness),
        "stations": len(pf.stations),
        "x_over_R": list(pf.stations),
        "chord_m": list(pf.chords),
    }
    if pf.thickness is not None:
        rec["thickness_table_m"] = list(pf.thickness)
    return rec


def summary_text(rec: dict) -> str:
    h = rec["thickness_m"]
    thick = "the file's thickness table" if h == "table" else f"thickness {h * 1e3:.4g} mm"
    return (f"planform {rec['shape']}: span {rec['span_m'] * 1e3:.4g} mm, area {rec['area_m2'] * 1e6:.5g} mm^2, "
            f"aspect ratio R^2/S {rec['aspect_ratio']:.4g}\n"
            f"  radii of the moments of area: r1 {rec['r1']:.4f}, r2 {rec['r2']:.4f}, r3 {rec['r3']:.4f}\n"
            f"  chord: root {rec['root_chord_m'] * 1e3:.4g} mm, tip {rec['tip_chord_m'] * 1e3:.4g} mm, mean "
            f"{rec['mean_chord_m'] * 1e3:.4g} mm, largest {rec['max_chord_m'] * 1e3:.4g} mm "
            f"({rec['stations']} stations)\n"
            f"  mass {rec['mass_kg'] * 1e6:.4g} mg (density {rec['density_kg_per_m3']:g} kg/m^3, {thick})")


def _run(a) -> int:
    from .checks import positive

    refuse_inert(a, PLANFORM_RULES)
    pf = planform_from_args(a)
    density = positive("planform", "density", a.density)
    if a.thickness is not None and pf.thickness is not None:
        raise ParameterError(f"planform: --thickness {a.thickness!r} and the file's thickness_m column contradict "
                             "each other; give one or the other")
    thickness = (_W.thickness if a.thickness is None else a.thickness) if pf.thickness is None else None
    if thickness is not None:
        positive("planform", "thickness", thickness)
        if not thickness < pf.span:
            raise ParameterError(f"planform: --thickness must be < the span ({pf.span:g} m), got {thickness!r}")
    check_outputs({"--json": a.json, "--csv": a.csv}, figures={"--plot": a.plot})
    rec = planform_record(pf, a.shape, density, thickness)
    print(summary_text(rec))
    if a.json:
        write_json(a.json, rec)
    if a.csv:
        pf.to_csv(a.csv)
    if a.plot:
        from .plots import plot_planform

        plot_planform(pf, a.plot, title=f"planform {a.shape}", thickness=thickness)
    return 0


def register(sub) -> None:
    p = sub.add_parser("planform", help="a wing planform's area, aspect ratio, r1, r2, r3 and mass (rom.planform)",
                       allow_abbrev=False,
                       description="A wing planform (straight leading edge = pitch axis; docs/wings.md): its area, "
                                   "aspect ratio, non-dimensional radii r1, r2, r3 of the area and its mass.")
    p.add_argument("shape", metavar="SHAPE",
                   help=f"{SHAPES}: a CSV planform file (x_over_R,chord_m[,thickness_m]) or a shape of --span and "
                        "--chord (the root chord; beta: area --span x --chord, r1 and r2 the radii of its first and "
                        "second moments of area)")
    p.add_argument("--span", type=finite_number, default=_W.span, metavar="M", help="span R [m] (%(default)s)")
    p.add_argument("--chord", type=finite_number, default=None, metavar="M",
                   help=f"root chord c_0 [m] of the shapes ({_W.chord}); beta: the mean chord S/R")
    p.add_argument("--thickness", type=finite_number, default=None, metavar="M",
                   help=f"uniform thickness h [m] for the mass (default: the file's thickness_m column, else "
                        f"{_W.thickness})")
    p.add_argument("--density", type=finite_number, default=_W.density, metavar="KG_PER_M3",
                   help="wing density [kg/m^3] for the mass (%(default)s)")
    p.add_argument("--min-chord-ratio", type=finite_number, default=None, metavar="X",
                   help="elliptic and beta: the smallest chord, as a fraction of --chord (a zero chord is not "
                        f"representable) ({DEFAULT_MIN_CHORD_RATIO})")
    p.add_argument("--stations", type=whole_number, default=None, metavar="N",
                   help=f"elliptic and beta: stations of the table the shape is sampled at ({DEFAULT_SHAPE_STATIONS})")
    p.add_argument("--json", metavar="PATH", help="write the properties and the table (SI units) as JSON")
    p.add_argument("--csv", metavar="PATH", help="write the table as a CSV planform file (x_over_R,chord_m[,...])")
    p.add_argument("--plot", metavar="PATH", help="draw the planform (format by suffix: .png, .pdf, ...)")
    p.set_defaults(func=_run)
