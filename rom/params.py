"""Parameters of the reduced model as frozen dataclasses (SI units, radians).

Vary them with :func:`dataclasses.replace`; every field is validated in ``__post_init__`` so that a
non-physical value is refused where it is given, with a message naming the field and the value.
The defaults are the paper's Sec. 3 wing (see ``docs/theory.md``).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Callable, Protocol

from .checks import (MAX_WING_SIZE, ParameterError, at_most, boolean, finite, integer,  # noqa: F401
                     nonnegative, numpy_if_loaded, positive)
from .planform import Planform

if TYPE_CHECKING:
    import numpy as np

# numpy is imported inside the methods that compute: the classes and their defaults load without it (the command
# line builds its options' defaults from them)

G0 = 9.80665  # standard gravity [m/s^2], used to express lift in grams and power per kg of lift

#: fewest Newmark steps per flapping cycle (fewer cannot follow a harmonic sweep; < 50 gives a warning)
MIN_STEPS_PER_CYCLE = 20
#: fewest Newton iterations per step (SolverSettings.newton_max_iter): the smallest count with which the default
#: run (500 steps per cycle, newton_tol 1e-10) converges on every wing measured, of both models. Newton stops when an
#: update is below the tolerance, so the last iteration only confirms convergence; with 2 the first update from the
#: predictor would already have to be converged, and the paper model fails on three of the wings measured (the
#: paper's wing and the Fig. 4 wing of E = 1e6 Pa at step 158, E = 1e7 Pa at step 374). 3 runs the paper's wing, the
#: four Fig. 4 wings (E = 1e5..1e8 Pa) and the rigid wing with the paper model, the paper's and the Fig. 4 wings of
#: E = 1e7 and 1e8 Pa with the enriched model, and a 6 x 6 map over the optimiser's box at 25 Hz with the values of
#: 30 iterations. Coarser steps need more: at 100 steps per cycle 4-5, at 50 up to 6.
MIN_NEWTON_ITER = 3
#: largest number of time steps of one run (cycles x steps_per_cycle): every step's state is kept in memory
MAX_TOTAL_STEPS = 1_000_000


#: field metadata key: a field whose None is left out of :func:`as_dict` and of the cross-check's cache keys
#: (comparison.tasks), so that a field added with the default None keeps the records of every existing design
OMITTED_WHEN_NONE = "omitted_when_none"


def as_dict(obj) -> dict:
    """Plain-dict view of a parameter dataclass (laws shown by their repr), for JSON output; a field marked
    :data:`OMITTED_WHEN_NONE` is left out when None."""
    out = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        if v is None and f.metadata.get(OMITTED_WHEN_NONE):
            continue
        if hasattr(v, "__dataclass_fields__"):
            v = as_dict(v)
        elif callable(v) or (v is not None and not isinstance(v, (int, float, str, bool))):
            v = repr(v)
        out[f.name] = v
    return out


# --------------------------------------------------------------------------------------------------
# Prescribed angle laws
# --------------------------------------------------------------------------------------------------
class AngleLaw(Protocol):
    """A prescribed angle: ``law(t) -> (angle [rad], rate [rad/s], acceleration [rad/s^2])``, vectorised in t."""

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class Harmonic:
    """angle(t) = offset + amplitude * sin(2 pi frequency t + phase).

    amplitude: [rad]; frequency: [Hz]; phase: [rad]; offset: [rad].
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        nonnegative("Harmonic", "amplitude", self.amplitude)
        positive("Harmonic", "frequency", self.frequency)
        finite("Harmonic", "phase", self.phase)
        finite("Harmonic", "offset", self.offset)

    def __call__(self, t):
        import numpy as np

        t = np.asarray(t, dtype=float)
        w = 2.0 * math.pi * self.frequency
        arg = w * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        return (self.offset + self.amplitude * s, self.amplitude * w * c, -self.amplitude * w * w * s)


@dataclass(frozen=True)
class CustomLaw:
    """Any periodic law from three callables of t: angle [rad], rate [rad/s], acceleration [rad/s^2]."""

    angle: Callable
    rate: Callable
    acceleration: Callable
    name: str = "custom"

    def __call__(self, t):
        import numpy as np

        t = np.asarray(t, dtype=float)
        out = tuple(np.broadcast_to(np.asarray(f(t), dtype=float), t.shape).copy()
                    for f in (self.angle, self.rate, self.acceleration))
        for label, arr in zip(("angle", "rate", "acceleration"), out):
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"CustomLaw {self.name!r}: {label} is not finite for some t")
        return out


# --------------------------------------------------------------------------------------------------
# The wing, its motion, the fluid, the model and the solver
# --------------------------------------------------------------------------------------------------
#: relative tolerance of a planform wing's span, mean chord and mean thickness against its planform's
PLANFORM_RTOL = 1e-12


@dataclass(frozen=True)
class WingParams:
    """Plate wing on a torsion-sprung root: the paper's rectangular, uniform plate (Sec. 2-3), or, beyond the paper,
    the planform ``planform`` (rom.planform: chord and thickness tables along a straight leading edge).

    With a planform, ``span`` is its span, ``chord`` its mean chord S/R and ``thickness`` its chord-weighted mean
    thickness int c h dx / S if it has a thickness table (else the uniform thickness it is given), each to
    :data:`PLANFORM_RTOL` (a ParameterError otherwise; :meth:`from_planform` sets them): then ``mass`` (rho h R c =
    rho int c h dx) and ``aspect_ratio`` (R/c = R^2/S, Eq. A.3) are the planform's, and rom.span gives the chord
    and the thickness per station. Which models take a planform: docs/wings.md.
    """

    span: float = 0.05  # R [m], root to tip
    chord: float = 0.02  # c [m], leading to trailing edge
    thickness: float = 1.0e-3  # h [m]
    density: float = 50.0  # rho_w [kg/m^3]; 50 mg for the paper's 50 x 20 x 1 mm wing
    young_modulus: float = 1.0e6  # E [Pa]
    poisson_ratio: float = 0.3  # nu [-], not given in the paper
    root_stiffness: float = 5.0e-4  # k_eta [N m/rad], torsional spring of the pitch joint
    # the planform (chord and thickness per station); None: the rectangle span x chord of uniform thickness
    planform: Planform | None = field(default=None, metadata={OMITTED_WHEN_NONE: True})

    def __post_init__(self):
        for name in ("span", "chord", "thickness", "density", "young_modulus", "root_stiffness"):
            positive("WingParams", name, getattr(self, name))
        nu = finite("WingParams", "poisson_ratio", self.poisson_ratio)
        if not (-1.0 < nu < 0.5):
            raise ParameterError(f"WingParams.poisson_ratio must be in (-1, 0.5), got {self.poisson_ratio!r}")
        for name in ("span", "chord"):
            at_most("WingParams", name, getattr(self, name), MAX_WING_SIZE, "a wing, in metres")
        if not self.thickness < min(self.span, self.chord):
            raise ParameterError(f"WingParams.thickness must be < the chord and the span (a plate: "
                                 f"< {min(self.span, self.chord):g} m here), got {self.thickness!r}")
        if self.planform is not None:
            self._check_planform()

    def _check_planform(self) -> None:
        """A planform wing's span, chord and thickness are its planform's (class docstring)."""
        pf = self.planform
        if not isinstance(pf, Planform):
            raise ParameterError(f"WingParams.planform must be a rom.planform.Planform or None, got {pf!r}")
        if pf.spar is not None:
            raise ParameterError("WingParams.planform: a planform with a leading-edge spar (LESpar) is not read by "
                                 "the models yet; give the planform without its spar")
        h = pf.mean_thickness
        for name, value, want, what in (("span", self.span, pf.span, "its span"),
                                        ("chord", self.chord, pf.mean_chord, "its mean chord S/R"),
                                        ("thickness", self.thickness, h, "the chord-weighted mean of its thickness "
                                                                         "table, int c h dx / S")):
            if want is not None and not math.isclose(value, want, rel_tol=PLANFORM_RTOL, abs_tol=0.0):
                raise ParameterError(f"WingParams.{name}={value!r} contradicts the planform: a planform wing's {name} "
                                     f"is {what}, {want!r} m (WingParams.from_planform sets it)")

    @classmethod
    def from_planform(cls, planform: Planform, thickness: float | None = None, **kw) -> "WingParams":
        """The wing of a planform: span R, mean chord S/R and thickness set from it (class docstring); ``thickness``
        [m]: the uniform thickness of a planform without a thickness table (default WingParams'), refused beside
        one; ``kw``: the other fields (density, young_modulus, poisson_ratio, root_stiffness)."""
        if not isinstance(planform, Planform):
            raise ParameterError(f"WingParams.from_planform: needs a rom.planform.Planform, got {planform!r}")
        for name in ("span", "chord", "planform"):
            if name in kw:
                raise ParameterError(f"WingParams.from_planform: {name} comes from the planform, got {name}="
                                     f"{kw[name]!r}")
        h = planform.mean_thickness
        if h is not None and thickness is not None:
            raise ParameterError(f"WingParams.from_planform: the planform has a thickness table; a uniform thickness "
                                 f"({thickness!r}) would contradict it (give one or the other)")
        if h is None:
            h = cls.thickness if thickness is None else thickness
        return cls(span=planform.span, chord=planform.mean_chord, thickness=h, planform=planform, **kw)

    @classmethod
    def from_mass(cls, mass: float, **kw) -> "WingParams":
        """Wing with a given total mass [kg] instead of a density (giving both is refused)."""
        if "density" in kw:
            raise ParameterError(f"WingParams.from_mass: give the mass or the density, not both "
                                 f"(mass={mass!r}, density={kw['density']!r})")
        base = cls(**kw)
        m = positive("WingParams", "mass", mass)
        return cls(**{**kw, "density": m / (base.span * base.chord * base.thickness)})

    @property
    def mass(self) -> float:
        """Wing mass [kg] (a planform's too: class docstring)."""
        return self.density * self.thickness * self.span * self.chord

    @property
    def aspect_ratio(self) -> float:
        """R/c [-] (Eq. A.3); a planform's R^2/S (class docstring)."""
        return self.span / self.chord

    @property
    def areal_density(self) -> float:
        """mu = rho_w h [kg/m^2] of the uniform thickness (a thickness table's per station: rom.span.sections)."""
        return self.density * self.thickness

    @property
    def membrane_stiffness(self) -> float:
        """E h / (1 - nu^2) [N/m] (Eq. 21 integrated over the thickness)."""
        return self.young_modulus * self.thickness / (1.0 - self.poisson_ratio**2)

    @property
    def bending_stiffness(self) -> float:
        """D = E h^3 / (12 (1 - nu^2)) [N m] (Eq. 21 integrated over the thickness)."""
        return self.young_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))


@dataclass(frozen=True)
class Kinematics:
    """Prescribed sweep phi(t) and heave theta(t) (paper Sec. 3: phi = phi_m sin(2 pi f t), theta = 0).

    ``sweep_law``/``heave_law`` override the harmonic defaults with any law of period 1/frequency.
    """

    frequency: float = 25.0  # f [Hz], flapping frequency
    sweep_amplitude: float = math.radians(60.0)  # phi_m [rad]
    heave_amplitude: float = 0.0  # theta_m [rad]
    heave_phase: float = 0.0  # [rad], phase of the heave against the sweep
    heave_harmonic: int = 2  # heave frequency as a multiple of f (2 for a figure-of-eight)
    sweep_law: AngleLaw | None = None
    heave_law: AngleLaw | None = None

    def __post_init__(self):
        positive("Kinematics", "frequency", self.frequency)
        nonnegative("Kinematics", "sweep_amplitude", self.sweep_amplitude)
        nonnegative("Kinematics", "heave_amplitude", self.heave_amplitude)
        finite("Kinematics", "heave_phase", self.heave_phase)
        integer("Kinematics", "heave_harmonic", self.heave_harmonic, 1)
        for name in ("sweep_law", "heave_law"):
            law = getattr(self, name)
            if law is None:
                continue
            if not callable(law):
                raise ParameterError(f"Kinematics.{name} must be callable, got {law!r}")
            import numpy as np

            t = np.array([0.0, 0.37 / self.frequency, 1.0 / self.frequency, 1.37 / self.frequency])
            vals = np.asarray(law(t), dtype=float)
            if vals.shape != (3, 4) or not np.all(np.isfinite(vals)):
                raise ParameterError(f"Kinematics.{name} must return finite (angle, rate, acceleration)")
            if not np.allclose(vals[:, :2], vals[:, 2:], atol=1e-9 * (1 + np.abs(vals).max())):
                raise ParameterError(f"Kinematics.{name} is not periodic with period 1/frequency")

    @property
    def period(self) -> float:
        """T = 1/f [s]."""
        return 1.0 / self.frequency

    def at_frequency(self, frequency: float) -> "Kinematics":
        """The same motion at the flapping frequency ``frequency`` [Hz]: the laws keep their shape in t/T, each
        law's own frequency scaled by frequency / f (one of f exactly: the new one). Laws without a ``frequency``
        field cannot follow and are refused (ParameterError). Beyond the paper (its sine has no law)."""
        positive("Kinematics.at_frequency", "frequency", frequency)
        if frequency == self.frequency:
            return self
        laws = {}
        for name in ("sweep_law", "heave_law"):
            law = getattr(self, name)
            if law is None:
                continue
            if not (dataclasses.is_dataclass(law) and "frequency" in {f.name for f in dataclasses.fields(law)}):
                raise ParameterError(f"Kinematics.{name} {law!r} has no frequency field, so it cannot follow a new "
                                     f"flapping frequency ({frequency!r} Hz)")
            f_law = frequency if law.frequency == self.frequency else law.frequency * (frequency / self.frequency)
            laws[name] = dataclasses.replace(law, frequency=f_law)
        return dataclasses.replace(self, frequency=frequency, **laws)

    def sweep(self, t):
        """phi, phi_dot, phi_ddot at times t [rad, rad/s, rad/s^2]."""
        law = self.sweep_law or Harmonic(self.sweep_amplitude, self.frequency)
        return law(t)

    def heave(self, t):
        """theta, theta_dot, theta_ddot at times t [rad, rad/s, rad/s^2]."""
        law = self.heave_law or Harmonic(self.heave_amplitude, self.frequency * self.heave_harmonic,
                                         self.heave_phase)
        return law(t)


@dataclass(frozen=True)
class FluidParams:
    """The surrounding fluid; density 0 is vacuum (no aerodynamic load)."""

    density: float = 1.225  # rho_f [kg/m^3], not given in the paper

    def __post_init__(self):
        nonnegative("FluidParams", "density", self.density)


@dataclass(frozen=True)
class StructureRules:
    """What the parameters of one structural model may be (checked by :class:`ModelParams` and :class:`Case`; the
    model itself is ``rom.structures.get_model(name)``)."""

    name: str  # ModelParams.structure
    rigid: bool  # it has a rigid wing (ModelParams.rigid=True)
    periodic: bool  # it has a periodic solver (SolverSettings.steady="periodic")
    generalised_alpha: bool  # it integrates with SolverSettings.spectral_radius, not newmark_gamma/newmark_beta
    min_gauss_points: int = 2  # fewest SolverSettings.gauss_points it accepts
    planform: bool = False  # it takes a planform wing (WingParams.planform)

    def check_wing(self, wing: WingParams) -> None:
        """Refuse a planform wing if this model takes rectangular wings only (ParameterError)."""
        if wing.planform is not None and not self.planform:
            takers = " or ".join(repr(r.name) for r in STRUCTURE_RULES.values() if r.planform)
            raise ParameterError(f"the {self.name} model takes rectangular wings (WingParams.planform=None); "
                                 f"planforms: the structure={takers} model")

    def check_solver(self, solver: SolverSettings) -> None:
        """Refuse solver settings this model does not have (ParameterError naming the field and the value)."""
        if not self.generalised_alpha and solver.spectral_radius is not None:
            readers = " or ".join(r.name for r in STRUCTURE_RULES.values() if r.generalised_alpha)
            raise ParameterError(f"SolverSettings.spectral_radius={solver.spectral_radius!r} is for the {readers} "
                                 f"model's generalised-alpha integrator; the {self.name} model integrates with "
                                 "newmark_gamma/newmark_beta (leave spectral_radius None)")
        if not self.periodic and solver.steady != "transient":
            periodic = " or ".join(repr(r.name) for r in STRUCTURE_RULES.values() if r.periodic)
            raise ParameterError(f"SolverSettings.steady={solver.steady!r} is for ModelParams.structure={periodic} "
                                 f"only, got structure={self.name!r} (its loop runs 'transient' only)")
        if solver.gauss_points is not None and solver.gauss_points < self.min_gauss_points:
            raise ParameterError(f"SolverSettings.gauss_points must be >= {self.min_gauss_points} (or None) for the "
                                 f"{self.name} model, got {solver.gauss_points!r}")


#: the parameter rules of each structural model (:class:`ModelParams` ``structure``), the default first
STRUCTURE_RULES = {r.name: r for r in (
    StructureRules("paper", rigid=True, periodic=True, generalised_alpha=False, planform=True),
    StructureRules("enriched", rigid=False, periodic=False, generalised_alpha=True, min_gauss_points=8))}
#: structural models of :class:`ModelParams` (``structure``)
STRUCTURES = tuple(STRUCTURE_RULES)
#: bending measures of the enriched model (:class:`ModelParams` ``curvature``; rom.enriched.structure)
CURVATURES = ("paper", "plate")
#: (field, lowest, highest) of the enriched field's orders
ENRICHED_ORDER_RANGES = (("u_span_order", 1, 6), ("u_chord_order", 0, 5), ("v_span_order", 0, 6),
                         ("v_chord_order", 1, 5), ("camber_span_order", 0, 6), ("camber_chord_order", 2, 6))


#: the only ModelParams.order of a rigid wing (the field's default: a rigid wing has no twist to give an order)
RIGID_ORDER = 2


@dataclass(frozen=True)
class ModelParams:
    """Which reduced model: polynomial twist of order 1..5 (Eq. 4) or a rigid wing; passive or prescribed pitch."""

    order: int = 2  # n, degree of the twist polynomial (Eq. 4); a rigid wing has none (only the default is accepted)
    rigid: bool = False  # True: no elastic DOFs (no twist, no shortening)
    prescribed_pitch: AngleLaw | None = None  # None: passive pitch on k_eta; else eta(t) is prescribed
    # Structural model: "paper" (Eq. 3: straight chords, uniform shortening) or "enriched" (rom.enriched, beyond
    # the paper: in-plane displacements u, v and camber d over the same twist). The orders below are the enriched
    # field's polynomial powers (xi = x/R, zeta = z/c in [-1, 0]); they are ignored by the paper model. Defaults
    # chosen by the convergence study of docs/validation/enriched_static.md.
    structure: str = "paper"
    u_span_order: int = 4  # spanwise in-plane displacement u: xi^1..this [-] (xi^1 zeta^0 is the paper's u_tip)
    u_chord_order: int = 5  # u: zeta^0..this [-]
    v_span_order: int = 5  # chordwise in-plane displacement v: xi^1..this; 0 = no v [-]
    v_chord_order: int = 5  # v: zeta^1..this (v = 0 on the LE) [-]
    camber_span_order: int = 3  # camber d along the chord normal: xi^1..this; 0 = no camber [-]
    camber_chord_order: int = 5  # d: zeta^2..this (zero with zero slope on the LE) [-]
    # enriched model: True (default) gives the in-plane coordinates u, v their inertia (every coordinate dynamic);
    # False treats them as massless, condensed in each Newton iteration (not energy-consistent: soft wings blow
    # up, rom.enriched.inertia)
    inplane_inertia: bool = True
    # enriched model's bending measure: "paper" (Eq. 20's curvatures of the twisted chord plus the camber's; not
    # invariant under rotation) or "plate" (the geometrically exact Kirchhoff measure of the reference's ANCF
    # thin plate); derivation in rom/derivations/enriched_energy.py. Ignored by the paper model.
    curvature: str = "plate"

    def __post_init__(self):
        integer("ModelParams", "order", self.order, 1, 5)
        if self.structure not in STRUCTURE_RULES:
            raise ParameterError(f"ModelParams.structure must be one of {tuple(STRUCTURE_RULES)}, got "
                                 f"{self.structure!r}")
        if self.curvature not in CURVATURES:
            raise ParameterError(f"ModelParams.curvature must be one of {CURVATURES}, got {self.curvature!r}")
        for name, lo, hi in ENRICHED_ORDER_RANGES:
            integer("ModelParams", name, getattr(self, name), lo, hi)
        boolean("ModelParams", "inplane_inertia", self.inplane_inertia)
        boolean("ModelParams", "rigid", self.rigid)
        if self.rigid and not STRUCTURE_RULES[self.structure].rigid:
            raise ParameterError(f"ModelParams.structure={self.structure!r} needs an elastic wing, got rigid=True")
        if self.rigid and self.order != RIGID_ORDER:
            raise ParameterError(f"ModelParams.order={self.order!r} cannot act with rigid=True (a rigid wing has no "
                                 f"twist); leave order at its default, {RIGID_ORDER}")
        if self.prescribed_pitch is not None and not callable(self.prescribed_pitch):
            raise ParameterError(f"ModelParams.prescribed_pitch must be callable, got {self.prescribed_pitch!r}")

    @property
    def n_elastic(self) -> int:
        """Number of elastic DOFs: n twist angles + the tip shortening (Eq. 10), 0 if rigid."""
        return 0 if self.rigid else self.order + 1


@dataclass(frozen=True)
class SolverSettings:
    """Discretisation and Newmark-Newton settings.

    Chordwise integrals are done in closed form (the chordwise coordinate enters Eq. 3 linearly), so there is no
    chordwise quadrature to choose; ``gauss_points`` sets the spanwise Gauss-Legendre rule of the structural
    (mass, inertia, strain-energy) integrals and ``strips`` the blade-element strips of the loads. The automatic
    rule, 2 n + 4 points for twist order n (6 for a rigid wing), integrates the paper's wings to 1e-12 relative
    (measured against 20 points; the integrands are polynomials of degree up to 4 n times sin/cos of the twist).

    ``start``: the motion starts at eta = 0, at rest but for the prescribed sweep velocity (an impulsive start).
    "undeformed" also starts the twist and shortening at zero, as the notes read the paper; "relaxed" (default)
    starts them in quasi-static equilibrium with the initial loads (zero elastic accelerations). The impulsive
    start of an undeformed wing kicks the elastic modes, and Newmark's trapezoidal rule keeps the modes it cannot
    resolve (omega h >> 1: stiff wings, the shortening mode) as a period-2 oscillation of the accelerations that
    never decays and does not vanish as E grows; the relaxed start does not excite it.

    ``steady``: "transient" (default, the paper's Sec. 4) analyses the last of ``cycles`` cycles from the start;
    "periodic" (beyond the paper, :mod:`rom.periodic`) finds the periodic state of the same discrete system by
    shooting from the end of those cycles and analyses one cycle from it.
    """

    strips: int = 50  # number of blade-element strips (midpoint rule over the span), 1..10000
    gauss_points: int | None = None  # spanwise Gauss-Legendre points of the structural integrals; None: 2 n + 4
    steps_per_cycle: int = 500  # Newmark steps per flapping cycle, >= MIN_STEPS_PER_CYCLE
    cycles: int = 3  # simulated cycles; the last one is analysed
    newmark_gamma: float = 0.5  # [-]
    newmark_beta: float = 0.25  # [-]
    # generalised-alpha spectral radius at infinity [-] of the enriched model's integrator (beyond the paper; Arnold
    # & Bruels' form, as the plate reference's Exudyn solver): None = that model's default (rom.enriched.integrator.
    # SPECTRAL_RADIUS), 1 = Newmark's trapezoidal rule. The paper model integrates with newmark_gamma/beta and
    # refuses a value here; the enriched model does not read newmark_gamma/beta.
    spectral_radius: float | None = None
    newton_tol: float = 1e-10  # on the update of the coordinates (angles in rad, u_tip/R) [-]
    # Newton iterations per step, MIN_NEWTON_ITER..1000 (see MIN_NEWTON_ITER)
    newton_max_iter: int = 30
    start: str = "relaxed"  # "relaxed" or "undeformed": how the elastic coordinates start (see below)
    steady: str = "transient"  # "transient": analyse the last of `cycles`; "periodic": shoot for the periodic state
    periodic_tol: float = 1e-8  # periodicity residual of the shooting (scaled as in rom.periodic) [-]
    periodic_max_iter: int = 10  # Newton iterations of the shooting

    def __post_init__(self):
        if self.gauss_points is not None:
            integer("SolverSettings", "gauss_points", self.gauss_points, 2, 64)
        integer("SolverSettings", "strips", self.strips, 1, 10_000)
        integer("SolverSettings", "steps_per_cycle", self.steps_per_cycle, MIN_STEPS_PER_CYCLE)
        integer("SolverSettings", "cycles", self.cycles, 1, MAX_TOTAL_STEPS // MIN_STEPS_PER_CYCLE)
        if self.cycles * self.steps_per_cycle > MAX_TOTAL_STEPS:
            raise ParameterError(f"SolverSettings: cycles x steps_per_cycle must be <= {MAX_TOTAL_STEPS} (every "
                                 f"step is kept in memory), got {self.cycles} x {self.steps_per_cycle}")
        integer("SolverSettings", "newton_max_iter", self.newton_max_iter, MIN_NEWTON_ITER, 1000)
        positive("SolverSettings", "newton_tol", self.newton_tol)
        at_most("SolverSettings", "newton_tol", self.newton_tol, 1e-2,
                "on angles in rad; default 1e-10, looser than 1e-6 gives a warning")
        if self.start not in ("relaxed", "undeformed"):
            raise ParameterError(f"SolverSettings.start must be 'relaxed' or 'undeformed', got {self.start!r}")
        if self.steady not in ("transient", "periodic"):
            raise ParameterError(f"SolverSettings.steady must be 'transient' or 'periodic', got {self.steady!r}")
        positive("SolverSettings", "periodic_tol", self.periodic_tol)
        integer("SolverSettings", "periodic_max_iter", self.periodic_max_iter, 1)
        if self.spectral_radius is not None:
            r = finite("SolverSettings", "spectral_radius", self.spectral_radius)
            if not 0.0 <= r <= 1.0:
                raise ParameterError(f"SolverSettings.spectral_radius must be in [0, 1] (or None), got "
                                     f"{self.spectral_radius!r}")
        g = positive("SolverSettings", "newmark_gamma", self.newmark_gamma)
        b = positive("SolverSettings", "newmark_beta", self.newmark_beta)
        if g < 0.5 or b < 0.25 * (g + 0.5) ** 2 - 1e-12:
            raise ParameterError(
                f"SolverSettings: Newmark (gamma={g!r}, beta={b!r}) is not unconditionally stable; "
                "need gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4")


#: why the periodic steady state is refused in vacuum (Case checks it, so every command and batch refuses it before
#: a run). Without the air nothing in the model dissipates (no structural damping; the trapezoidal Newmark adds
#: none), so the start-up's free vibrations never decay and no periodic state attracts the motion. Measured
#: (500 steps per cycle): where the shooting converges in vacuum (rigid wing, Fig. 4 wing of E = 1e8 Pa) the
#: orbit's monodromy has eigenvalues of modulus 1.000 (neutral: a transient run never reaches it), against 0.81
#: at most in air on the paper's wing; on the Fig. 4 wings of E = 1e5..1e7 Pa it does not converge (its first
#: Newton step diverges in the cycle, or no step reduces the residual; on the paper's wing also with Newmark
#: gamma up to 0.7).
VACUUM_PERIODIC = ("SolverSettings.steady='periodic' needs a fluid (FluidParams.density > 0), got density 0 "
                   "(vacuum): without aerodynamic damping nothing dissipates the start-up's free vibrations, so no "
                   "periodic state attracts the motion for the shooting to find; run the transient cycles instead "
                   "(steady='transient', --steady transient)")


@dataclass(frozen=True)
class Case:
    """Everything one simulation needs."""

    wing: WingParams = field(default_factory=WingParams)
    kinematics: Kinematics = field(default_factory=Kinematics)
    fluid: FluidParams = field(default_factory=FluidParams)
    model: ModelParams = field(default_factory=ModelParams)
    solver: SolverSettings = field(default_factory=SolverSettings)

    def __post_init__(self):
        for name, cls in (("wing", WingParams), ("kinematics", Kinematics), ("fluid", FluidParams),
                          ("model", ModelParams), ("solver", SolverSettings)):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(f"Case.{name} must be a {cls.__name__}, got {getattr(self, name)!r}")
        # here, so that a batch refuses them before its first run
        STRUCTURE_RULES[self.model.structure].check_solver(self.solver)
        STRUCTURE_RULES[self.model.structure].check_wing(self.wing)
        if self.solver.steady == "periodic" and self.fluid.density == 0.0:
            raise ParameterError(VACUUM_PERIODIC)

    def as_dict(self) -> dict:
        return as_dict(self)
