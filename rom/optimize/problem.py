"""The optimisation problem of the paper's Sec. 4.1: design variables, their bounds, objective and constraints.

Problem (Sec. 4.1, "the cycle-averaged power consumption during hovering flight"). Minimise the cycle-mean drive
power itself, with ideal energy recovery (KERS, Eq. 36) or without (non-KERS, Eq. 37), subject to a mean lift of at
least ``lift_required_N`` (1 g per wing: 1e-3 kg * g0), over the root stiffness k_eta, the Young's modulus E and
the frequency f (twistable wing) or k_eta and f (rigid wing). Case 1 ("full optimisation") frees all of them,
Case 2 prescribes f, Case 3 prescribes k_eta (:class:`OptimizationProblem.fixed`). The power is reported per kg of
the *required* lift, P / (L_req / g0) (``objective="hover"``, default): at an active lift constraint that is the
power per kg of lift. ``objective="ratio"`` minimises the power per kg of the *produced* lift, P / (L / g0),
under the same constraint: it may buy a lower ratio by lifting more than required.

Our additions, each a parameter:

* A guard against flipped wings, ``max|eta| <= pitch_limit`` (root-pitch amplitude, default 85 deg, below 90 deg):
  the model also admits 'flipped' wings (root pitch beyond 90 deg) with low KERS power but high non-KERS power;
  the search stays in the conventional regime and the best flipped design (root pitch above the limit) is
  reported separately (:attr:`OptimizationResult.flipped`).
* An optional tip-pitch limit ``max|eta + eta_ela(R)| <= tip_pitch_limit`` (off by default, None): the paper has
  none. Every optimum reports which constraints are active (:meth:`OptimizationProblem.active`).
* Smooth objective. With the paper's Newmark (gamma = 1/2, beta = 1/4) the almost undamped, very fast spanwise
  shortening mode leaves a ripple on the cycle-3 mean power that oscillates in the design variables (period of a
  few % in E). At k_eta = 5e-4, E = 1e6 Pa, f = 25 Hz, over +-3 % in E, the RMS of the second differences of the
  power is 8e-4 of its mean with an undeformed start and 1.6e-4 with rom's default relaxed start: finite-difference
  gradients see it. The optimiser therefore evaluates designs with the numerically damped Newmark
  gamma = 1/2 + alpha, beta = (1 + alpha)^2 / 4 (``newmark_damping`` alpha, default 0.1): 3e-7 there, with either
  start. It changes the power by <= 0.15 % and the lift by <= 0.3 % at E = 1e5, 1e6, 1e7 Pa (against the
  paper's Newmark at 2000 steps per cycle). The damped 3-cycle power is start- and cycle-independent and smooth in
  the design, where the periodic state of the paper's Newmark is not smooth in non-KERS power (resonances of the
  undamped shortening mode with high harmonics of the flapping; ``docs/optimisation/periodic.md``), so it stays the
  objective. The optimum is re-evaluated with the paper's exact procedure (:attr:`OptimizationResult.paper_metrics`)
  and in the periodic state of the paper's Newmark at the base and at 4x the steps per cycle
  (:attr:`OptimizationResult.periodic_metrics`). ``newmark_damping=0`` optimises the paper's objective as is.
* Scaled variables: log10 k_eta, log10 E and f, mapped to the unit box of the bounds.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import boolean, finite, integer, positive, sequence
from ..metrics import CycleMetrics
from ..params import G0, RIGID_ORDER, Case, ParameterError

DRIVES = ("kers", "nonkers")
WINGS = ("twistable", "rigid")
#: design-variable names, their Case fields and units
VARIABLES = ("root_stiffness", "young_modulus", "frequency")
#: those of a rigid wing (it has no E)
RIGID_VARIABLES = ("root_stiffness", "frequency")
#: relative slack of the bounds check of a prescribed value (the round-off of a value mapped from the unit box)
BOUNDS_RTOL = 1e-9
UNITS = {"root_stiffness": "N m/rad", "young_modulus": "Pa", "frequency": "Hz"}
LOG_SCALED = {"root_stiffness": True, "young_modulus": True, "frequency": False}
#: constraint tolerance of a feasible design (relative lift and pitch margins) [-]
FEAS_TOL = 1e-6
#: a constraint is reported active when its relative margin is below this [-] (1e-4: lift within 0.01 % of the
#: requirement, pitch within 0.009 deg of an 85 deg limit); SLSQP ends on active constraints to ~1e-7
ACTIVE_TOL = 1e-4
OBJECTIVES = ("hover", "ratio")
#: 1 g per wing [N] (paper Sec. 4.1)
ONE_GRAM_N = 1e-3 * G0


def _range(owner: str, name: str, pair) -> tuple[float, float]:
    try:
        lo, hi = pair
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}.{name} must be a pair (low, high), got {pair!r}") from None
    lo, hi = positive(owner, f"{name}[0]", lo), positive(owner, f"{name}[1]", hi)
    if not lo < hi:
        raise ParameterError(f"{owner}.{name} must have low < high, got {pair!r}")
    return lo, hi


@dataclass(frozen=True)
class Bounds:
    """Search box of the design variables (defaults contain the Case 1 optima of both wings and drives)."""

    root_stiffness: tuple[float, float] = (1.0e-4, 3.0e-3)  # k_eta [N m/rad]
    young_modulus: tuple[float, float] = (1.0e5, 1.0e9)  # E [Pa]
    frequency: tuple[float, float] = (10.0, 60.0)  # f [Hz] (Case 3 rigid wings at k_eta = 1e-3 need ~40 Hz)

    def __post_init__(self):
        for name in VARIABLES:
            object.__setattr__(self, name, _range("Bounds", name, getattr(self, name)))


def default_base_case() -> Case:
    """The paper's Sec. 3/4 wing and solver (50 strips, 500 steps per cycle, 3 cycles, quadratic twist)."""
    return Case()


@dataclass(frozen=True)
class OptimizationProblem:
    """One optimisation of Sec. 4.1. ``fixed`` prescribes variables (Case 2: frequency, Case 3: root_stiffness)."""

    drive: str = "kers"  # 'kers' (Eq. 36) or 'nonkers' (Eq. 37)
    wing: str = "twistable"  # 'twistable' (k_eta, E, f) or 'rigid' (k_eta, f)
    lift_required_N: float = ONE_GRAM_N  # minimum mean lift per wing [N]
    pitch_limit: float = math.radians(85.0)  # guard: maximum root-pitch amplitude of a conventional wing [rad], < pi/2
    tip_pitch_limit: float | None = None  # maximum tip-pitch amplitude [rad], < pi/2; None: no tip limit (default)
    objective: str = "hover"  # 'hover': power per kg of the required lift; 'ratio': per kg of the produced lift
    bounds: Bounds = field(default_factory=Bounds)
    fixed: tuple[tuple[str, float], ...] = ()  # ((name, value [SI]), ...) of prescribed variables
    base: Case = field(default_factory=default_base_case)  # everything else (wing geometry, sweep, solver, order)
    newmark_damping: float = 0.1  # alpha [-]: gamma = 1/2 + alpha, beta = (1 + alpha)^2/4; 0 = paper's Newmark
    power_scale_W_per_kg: float = 50.0  # objective scale [W/kg] (the objective seen by SLSQP is ~1)

    def __post_init__(self):
        if self.drive not in DRIVES:
            raise ParameterError(f"OptimizationProblem.drive must be one of {DRIVES}, got {self.drive!r}")
        if self.wing not in WINGS:
            raise ParameterError(f"OptimizationProblem.wing must be one of {WINGS}, got {self.wing!r}")
        if self.objective not in OBJECTIVES:
            raise ParameterError(f"OptimizationProblem.objective must be one of {OBJECTIVES}, got {self.objective!r}")
        positive("OptimizationProblem", "lift_required_N", self.lift_required_N)
        p = positive("OptimizationProblem", "pitch_limit", self.pitch_limit)
        if p >= math.pi / 2:
            raise ParameterError(f"OptimizationProblem.pitch_limit must be below pi/2 (90 deg), got {p!r} rad")
        if self.tip_pitch_limit is not None:
            tp = positive("OptimizationProblem", "tip_pitch_limit", self.tip_pitch_limit)
            if tp >= math.pi / 2:
                raise ParameterError(f"OptimizationProblem.tip_pitch_limit must be below pi/2 (90 deg), got {tp!r} rad")
        a = finite("OptimizationProblem", "newmark_damping", self.newmark_damping)
        if not 0.0 <= a <= 0.5:
            raise ParameterError(f"OptimizationProblem.newmark_damping must be in [0, 0.5], got {a!r}")
        positive("OptimizationProblem", "power_scale_W_per_kg", self.power_scale_W_per_kg)
        if not isinstance(self.bounds, Bounds):
            raise ParameterError(f"OptimizationProblem.bounds must be a Bounds, got {self.bounds!r}")
        if not isinstance(self.base, Case):
            raise ParameterError(f"OptimizationProblem.base must be a rom.params.Case, got {self.base!r}")
        fixed = (tuple(self.fixed.items()) if isinstance(self.fixed, dict)
                 else sequence("OptimizationProblem", "fixed", self.fixed))
        norm = []
        for item in fixed:
            try:
                name, value = item
            except (TypeError, ValueError):
                raise ParameterError(f"OptimizationProblem.fixed items must be (name, value), got {item!r}") from None
            if not isinstance(name, str) or name not in VARIABLES:
                raise ParameterError(f"OptimizationProblem.fixed: unknown variable {name!r} (one of {VARIABLES})")
            value = positive("OptimizationProblem", f"fixed[{name}]", value)
            lo, hi = getattr(self.bounds, name)
            wing_has = name in (RIGID_VARIABLES if self.wing == "rigid" else VARIABLES)
            if wing_has and not lo * (1 - BOUNDS_RTOL) <= value <= hi * (1 + BOUNDS_RTOL):
                raise ParameterError(f"OptimizationProblem.fixed[{name}]={value!r} is outside bounds.{name} "
                                     f"({lo:g}, {hi:g}) [{UNITS[name]}]: a prescribed variable lies within its "
                                     "bounds (widen Bounds." + name + ")")
            norm.append((name, value))
        object.__setattr__(self, "fixed", tuple(norm))
        if not self.free:
            raise ParameterError("OptimizationProblem: every design variable is fixed; nothing to optimise")

    # ----------------------------------------------------------------------------------------------
    @property
    def rigid(self) -> bool:
        return self.wing == "rigid"

    @property
    def tip_limit(self) -> float:
        """The tip-pitch amplitude limit in force [rad] (inf: none)."""
        return math.inf if self.tip_pitch_limit is None else self.tip_pitch_limit

    @property
    def free(self) -> tuple[str, ...]:
        """Names of the optimised variables, in the order of the unit-box vector x."""
        names = RIGID_VARIABLES if self.rigid else VARIABLES
        fixed = dict(self.fixed)
        return tuple(n for n in names if n not in fixed)

    def with_damping(self, alpha: float) -> "OptimizationProblem":
        return dataclasses.replace(self, newmark_damping=alpha)

    def to_values(self, x) -> dict[str, float]:
        """SI values of all three variables for a unit-box vector x (fixed ones and the base case's E if rigid)."""
        x = np.asarray(x, dtype=float).ravel()
        vals = {"root_stiffness": self.base.wing.root_stiffness, "young_modulus": self.base.wing.young_modulus,
                "frequency": self.base.kinematics.frequency}
        vals.update(dict(self.fixed))
        for xi, name in zip(x, self.free):
            lo, hi = getattr(self.bounds, name)
            vals[name] = 10.0 ** (math.log10(lo) + xi * math.log10(hi / lo)) if LOG_SCALED[name] else lo + xi * (hi - lo)
        return vals

    def to_unit(self, values: dict[str, float]) -> np.ndarray:
        """Unit-box vector of the free variables from SI values."""
        out = []
        for name in self.free:
            lo, hi = getattr(self.bounds, name)
            v = float(values[name])
            out.append(math.log10(v / lo) / math.log10(hi / lo) if LOG_SCALED[name] else (v - lo) / (hi - lo))
        return np.array(out)

    def case(self, x) -> Case:
        """The Case of the design x (unit box): base case with k_eta, E, f, rigidity and the integrator set."""
        v = self.to_values(x)
        b = self.base
        a = self.newmark_damping
        return dataclasses.replace(
            b,
            wing=dataclasses.replace(b.wing, root_stiffness=v["root_stiffness"], young_modulus=v["young_modulus"]),
            kinematics=b.kinematics.at_frequency(v["frequency"]),
            model=dataclasses.replace(b.model, rigid=self.rigid, **({"order": RIGID_ORDER} if self.rigid else {})),
            solver=dataclasses.replace(b.solver, newmark_gamma=0.5 + a, newmark_beta=(1.0 + a) ** 2 / 4.0))

    def power_W(self, m: CycleMetrics) -> float:
        """Mean drive power of the chosen drive [W] (Eq. 36 or 37)."""
        return m.power_kers_W if self.drive == "kers" else m.power_nonkers_W

    def per_kg_lift_N(self, m: CycleMetrics) -> float:
        """The lift [N] the power is divided by: the required one (hover) or the produced one (ratio)."""
        return self.lift_required_N if self.objective == "hover" else m.lift_mean_N

    def per_kg(self, power_W: float, m: CycleMetrics) -> float:
        """power_W per kg of :meth:`per_kg_lift_N` [W/kg] (NaN for a failed design, inf without positive lift)."""
        if not (math.isfinite(m.lift_mean_N) and math.isfinite(power_W)):
            return math.nan
        lift = self.per_kg_lift_N(m)
        return power_W / (lift / G0) if lift > 0 else math.inf

    def power_per_kg(self, m: CycleMetrics) -> float:
        """Objective [W/kg]: mean power of the drive per kg of the required lift (hover, i.e. the power itself up to
        a constant) or of the produced lift (ratio); NaN for a failed design, inf without positive lift (ratio)."""
        return self.per_kg(self.power_W(m), m)

    def constraints(self, m: CycleMetrics) -> np.ndarray:
        """[lift / required - 1, 1 - root-pitch amplitude / limit, 1 - tip-pitch amplitude / limit]: feasible when
        all >= 0 (the last is 1 when there is no tip-pitch limit)."""
        return np.array([m.lift_mean_N / self.lift_required_N - 1.0, 1.0 - m.pitch_amplitude / self.pitch_limit,
                         1.0 - m.tip_pitch_amplitude / self.tip_limit])

    def active(self, constraints) -> dict[str, bool]:
        """Which constraints are active (relative margin below ACTIVE_TOL): 'lift', 'root_pitch', 'tip_pitch'."""
        c = np.asarray(constraints, dtype=float)
        act = {"lift": bool(c[0] < ACTIVE_TOL), "root_pitch": bool(c[1] < ACTIVE_TOL),
               "tip_pitch": bool(self.tip_pitch_limit is not None and c[2] < ACTIVE_TOL)}
        return act


@dataclass(frozen=True)
class OptimizerSettings:
    """Grid, SLSQP and convergence-check settings (all in the unit box of the free variables)."""

    grid: tuple[tuple[str, int], ...] = (("root_stiffness", 5), ("young_modulus", 5), ("frequency", 8))
    n_starts: int = 2  # local runs from the best feasible grid points
    start_separation: float = 0.3  # minimum max-norm distance between starts (unit box)
    fd_step: float = 2e-3  # central finite-difference step (unit box)
    ftol: float = 1e-6  # SLSQP tolerance on the scaled objective
    maxiter: int = 60  # SLSQP iterations per run
    stall_iterations: int = 15  # stop a run when the best feasible objective has not improved by ftol for this many
    check: bool = True  # run the convergence check
    check_ftol_factor: float = 0.1  # tightened ftol = ftol * factor (ftol 1e-7 is at the objective's noise floor)
    check_maxiter: int = 30  # SLSQP iterations of the check run
    check_tol_x: float = 0.02  # the optimum must not move more than this (max norm, unit box)...
    check_tol_power: float = 1e-3  # ...nor its power change by more than this (relative)
    flipped: bool = True  # also look for (and refine) the best flipped design (pitch > limit)
    reevaluate_periodic: bool = True  # re-evaluate the optimum in the periodic state (paper's Newmark, rom.periodic)
    periodic_fine_factor: int = 4  # ... also at this many times the base case's steps per cycle (0: not)

    def __post_init__(self):
        g = (tuple(self.grid.items()) if isinstance(self.grid, dict)
             else sequence("OptimizerSettings", "grid", self.grid))
        for item in g:
            try:
                name, n = item
            except (TypeError, ValueError):
                raise ParameterError(f"OptimizerSettings.grid items must be (name, points), got {item!r}") from None
            if not isinstance(name, str) or name not in VARIABLES:
                raise ParameterError(f"OptimizerSettings.grid: unknown variable {name!r}")
            integer("OptimizerSettings", f"grid[{name}]", n, 1)
        object.__setattr__(self, "grid", tuple((name, int(n)) for name, n in g))
        for name in ("check", "flipped", "reevaluate_periodic"):
            boolean("OptimizerSettings", name, getattr(self, name))
        integer("OptimizerSettings", "n_starts", self.n_starts, 1)
        integer("OptimizerSettings", "maxiter", self.maxiter, 1)
        integer("OptimizerSettings", "check_maxiter", self.check_maxiter, 1)
        integer("OptimizerSettings", "stall_iterations", self.stall_iterations, 2)
        integer("OptimizerSettings", "periodic_fine_factor", self.periodic_fine_factor, 0, 64)
        for name in ("start_separation", "fd_step", "ftol", "check_ftol_factor", "check_tol_x", "check_tol_power"):
            positive("OptimizerSettings", name, getattr(self, name))
        if self.fd_step > 0.05:
            raise ParameterError(f"OptimizerSettings.fd_step must be <= 0.05 (unit box), got {self.fd_step!r}")

    def grid_points(self, name: str) -> int:
        return dict(self.grid).get(name, 5)


