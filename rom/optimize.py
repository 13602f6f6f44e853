"""Optimisation of the paper's Sec. 4.1: minimum hovering power per kg of lift under a lift constraint.

Problem (Sec. 4.1). Minimise the cycle-mean drive power per kg of lift, with ideal energy recovery (KERS,
Eq. 36) or without (non-KERS, Eq. 37), subject to a mean lift of at least ``lift_required_N`` (1 g per wing:
1e-3 kg * g0), over the root stiffness k_eta, the Young's modulus E and the frequency f (twistable wing) or
k_eta and f (rigid wing). Case 1 ("full optimisation") frees all of them, Case 2 prescribes f, Case 3
prescribes k_eta (:class:`OptimizationProblem.fixed`).

Our additions, each a parameter:

* Pitch-amplitude constraints ``max|eta| <= pitch_limit`` and ``max|eta + eta_ela(R)| <= tip_pitch_limit`` (root
  and tip, default 85 deg both): the model also admits 'flipped' wings (root pitch beyond 90 deg) with low KERS power
  but high non-KERS power, and very soft wings whose twist alone turns the tip beyond 90 deg (far outside the
  twist range the model was validated for); the search stays in the conventional regime and the best flipped
  design (root pitch above the limit) is reported separately (:attr:`OptimizationResult.flipped`).
* Smooth objective. With the paper's Newmark (gamma = 1/2, beta = 1/4) the almost undamped, very fast spanwise
  shortening mode leaves a ripple on the cycle-3 mean power that oscillates in the design variables (period of a
  few % in E). At k_eta = 5e-4, E = 1e6 Pa, f = 25 Hz, over +-3 % in E, the RMS of the second differences of the
  power is 8e-4 of its mean with an undeformed start and 1.6e-4 with rom's default relaxed start: finite-difference
  gradients see it. The optimiser therefore evaluates designs with the numerically damped Newmark
  gamma = 1/2 + alpha, beta = (1 + alpha)^2 / 4 (``newmark_damping`` alpha, default 0.1): 3e-7 there, with either
  start. It changes the power by <= 0.15 % and the lift by <= 0.3 % at E = 1e5, 1e6, 1e7 Pa (against the
  paper's Newmark at 2000 steps per cycle). The optimum is re-evaluated with the paper's integrator
  (:attr:`OptimizationResult.paper_metrics`). ``newmark_damping=0`` optimises the paper's objective as is.
* Scaled variables: log10 k_eta, log10 E and f, mapped to the unit box of the bounds.

Method: a coarse full-factorial grid (one batched call), then SLSQP from the best feasible grid points that are
apart from each other, with central finite-difference gradients (step ``fd_step`` in the unit box, all stencil
points of a gradient in one batched call), then a convergence check: SLSQP restarted from the optimum with
tighter tolerances and half the step must not move it by more than ``check_tol_x`` (unit box) nor change the
power by more than ``check_tol_power`` (relative). Deterministic: no random numbers.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from .batch import evaluate_cases, local_executor, simulate_metrics
from .metrics import CycleMetrics
from .params import G0, Case, ParameterError, _finite, _integer, _positive

DRIVES = ("kers", "nonkers")
WINGS = ("twistable", "rigid")
#: design-variable names, their Case fields and units
VARIABLES = ("root_stiffness", "young_modulus", "frequency")
_UNITS = {"root_stiffness": "N m/rad", "young_modulus": "Pa", "frequency": "Hz"}
_LOG = {"root_stiffness": True, "young_modulus": True, "frequency": False}
#: constraint tolerance of a feasible design (relative lift and pitch margins) [-]
FEAS_TOL = 1e-6
#: 1 g per wing [N] (paper Sec. 4.1)
ONE_GRAM_N = 1e-3 * G0


def _range(owner: str, name: str, pair) -> tuple[float, float]:
    try:
        lo, hi = pair
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}.{name} must be a pair (low, high), got {pair!r}") from None
    lo, hi = _positive(owner, f"{name}[0]", lo), _positive(owner, f"{name}[1]", hi)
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
    pitch_limit: float = math.radians(85.0)  # maximum root-pitch amplitude of a conventional wing [rad], < pi/2
    tip_pitch_limit: float | None = None  # maximum tip-pitch amplitude [rad], < pi/2; None: the same as pitch_limit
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
        _positive("OptimizationProblem", "lift_required_N", self.lift_required_N)
        p = _positive("OptimizationProblem", "pitch_limit", self.pitch_limit)
        if p >= math.pi / 2:
            raise ParameterError(f"OptimizationProblem.pitch_limit must be below pi/2 (90 deg), got {p!r} rad")
        if self.tip_pitch_limit is not None:
            tp = _positive("OptimizationProblem", "tip_pitch_limit", self.tip_pitch_limit)
            if tp >= math.pi / 2:
                raise ParameterError(f"OptimizationProblem.tip_pitch_limit must be below pi/2 (90 deg), got {tp!r} rad")
        a = _finite("OptimizationProblem", "newmark_damping", self.newmark_damping)
        if not 0.0 <= a <= 0.5:
            raise ParameterError(f"OptimizationProblem.newmark_damping must be in [0, 0.5], got {a!r}")
        _positive("OptimizationProblem", "power_scale_W_per_kg", self.power_scale_W_per_kg)
        if not isinstance(self.bounds, Bounds):
            raise ParameterError(f"OptimizationProblem.bounds must be a Bounds, got {self.bounds!r}")
        if not isinstance(self.base, Case):
            raise ParameterError(f"OptimizationProblem.base must be a rom.params.Case, got {self.base!r}")
        fixed = tuple(self.fixed.items()) if isinstance(self.fixed, dict) else tuple(self.fixed)
        norm = []
        for item in fixed:
            try:
                name, value = item
            except (TypeError, ValueError):
                raise ParameterError(f"OptimizationProblem.fixed items must be (name, value), got {item!r}") from None
            if name not in VARIABLES:
                raise ParameterError(f"OptimizationProblem.fixed: unknown variable {name!r} (one of {VARIABLES})")
            norm.append((name, _positive("OptimizationProblem", f"fixed[{name}]", value)))
        object.__setattr__(self, "fixed", tuple(norm))
        if not self.free:
            raise ParameterError("OptimizationProblem: every design variable is fixed; nothing to optimise")

    # ----------------------------------------------------------------------------------------------
    @property
    def rigid(self) -> bool:
        return self.wing == "rigid"

    @property
    def tip_limit(self) -> float:
        """The tip-pitch amplitude limit in force [rad]."""
        return self.pitch_limit if self.tip_pitch_limit is None else self.tip_pitch_limit

    @property
    def free(self) -> tuple[str, ...]:
        """Names of the optimised variables, in the order of the unit-box vector x."""
        names = ("root_stiffness", "frequency") if self.rigid else VARIABLES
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
            vals[name] = 10.0 ** (math.log10(lo) + xi * math.log10(hi / lo)) if _LOG[name] else lo + xi * (hi - lo)
        return vals

    def to_unit(self, values: dict[str, float]) -> np.ndarray:
        """Unit-box vector of the free variables from SI values."""
        out = []
        for name in self.free:
            lo, hi = getattr(self.bounds, name)
            v = float(values[name])
            out.append(math.log10(v / lo) / math.log10(hi / lo) if _LOG[name] else (v - lo) / (hi - lo))
        return np.array(out)

    def case(self, x) -> Case:
        """The Case of the design x (unit box): base case with k_eta, E, f, rigidity and the integrator set."""
        v = self.to_values(x)
        b = self.base
        a = self.newmark_damping
        return dataclasses.replace(
            b,
            wing=dataclasses.replace(b.wing, root_stiffness=v["root_stiffness"], young_modulus=v["young_modulus"]),
            kinematics=dataclasses.replace(b.kinematics, frequency=v["frequency"]),
            model=dataclasses.replace(b.model, rigid=self.rigid),
            solver=dataclasses.replace(b.solver, newmark_gamma=0.5 + a, newmark_beta=(1.0 + a) ** 2 / 4.0))

    def power_W(self, m: CycleMetrics) -> float:
        """Mean drive power of the chosen drive [W] (Eq. 36 or 37)."""
        return m.power_kers_W if self.drive == "kers" else m.power_nonkers_W

    def power_per_kg(self, m: CycleMetrics) -> float:
        """Objective: mean power per kg of lift [W/kg] (NaN for a failed design, inf without positive lift)."""
        if not math.isfinite(m.lift_mean_N):
            return math.nan
        return self.power_W(m) / (m.lift_mean_N / G0) if m.lift_mean_N > 0 else math.inf

    def constraints(self, m: CycleMetrics) -> np.ndarray:
        """[lift / required - 1, 1 - root-pitch amplitude / limit, 1 - tip-pitch amplitude / limit]: feasible when
        all >= 0 (the tip-pitch limit keeps out wings whose twist alone turns the tip beyond 90 deg)."""
        return np.array([m.lift_mean_N / self.lift_required_N - 1.0, 1.0 - m.pitch_amplitude / self.pitch_limit,
                         1.0 - m.tip_pitch_amplitude / self.tip_limit])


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

    def __post_init__(self):
        g = tuple(self.grid.items()) if isinstance(self.grid, dict) else tuple(self.grid)
        for name, n in g:
            if name not in VARIABLES:
                raise ParameterError(f"OptimizerSettings.grid: unknown variable {name!r}")
            _integer("OptimizerSettings", f"grid[{name}]", n, 1)
        object.__setattr__(self, "grid", g)
        _integer("OptimizerSettings", "n_starts", self.n_starts, 1)
        _integer("OptimizerSettings", "maxiter", self.maxiter, 1)
        _integer("OptimizerSettings", "check_maxiter", self.check_maxiter, 1)
        _integer("OptimizerSettings", "stall_iterations", self.stall_iterations, 2)
        for name in ("start_separation", "fd_step", "ftol", "check_ftol_factor", "check_tol_x", "check_tol_power"):
            _positive("OptimizerSettings", name, getattr(self, name))
        if self.fd_step > 0.05:
            raise ParameterError(f"OptimizerSettings.fd_step must be <= 0.05 (unit box), got {self.fd_step!r}")

    def grid_points(self, name: str) -> int:
        return dict(self.grid).get(name, 5)


# --------------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Design:
    """An evaluated design: SI variables, metrics, objective [W/kg] and constraint values."""

    values: dict  # {'root_stiffness': [N m/rad], 'young_modulus': [Pa], 'frequency': [Hz]}
    x: tuple  # unit-box vector of the free variables
    metrics: CycleMetrics
    power_W_per_kg: float
    constraints: tuple  # (lift, root-pitch, tip-pitch margins), feasible if all >= 0

    def record(self, problem: OptimizationProblem) -> dict:
        m = self.metrics
        d = {"f_Hz": self.values["frequency"], "k_eta_Nm_per_rad": self.values["root_stiffness"]}
        if not problem.rigid:
            d["E_Pa"] = self.values["young_modulus"]
        d.update(power_W_per_kg=self.power_W_per_kg, power_W=problem.power_W(m),
                 power_kers_W_per_kg=m.power_kers_W_per_kg, power_nonkers_W_per_kg=m.power_nonkers_W_per_kg,
                 lift_mean_g=m.lift_mean_g, lift_mean_N=m.lift_mean_N,
                 pitch_amplitude_deg=math.degrees(m.pitch_amplitude),
                 twist_amplitude_deg=math.degrees(m.twist_amplitude),
                 tip_pitch_amplitude_deg=math.degrees(m.tip_pitch_amplitude),
                 lift_margin=self.constraints[0], pitch_margin=self.constraints[1],
                 tip_pitch_margin=self.constraints[2])
        return d


@dataclass(frozen=True)
class LocalRun:
    """One SLSQP run."""

    start: Design
    end: Design
    success: bool
    message: str
    iterations: int


@dataclass(frozen=True)
class ConvergenceCheck:
    """The restart from the optimum with tightened tolerances."""

    ftol: float
    fd_step: float
    moved_x: float  # max-norm change of the unit-box design
    power_change_rel: float  # relative change of the objective
    tol_x: float
    tol_power: float
    passed: bool
    end: Design | None = None


@dataclass(frozen=True)
class OptimizationResult:
    problem: OptimizationProblem
    best: Design  # the optimum (conventional regime)
    feasible: bool  # the optimum satisfies the constraints (within FEAS_TOL)
    runs: tuple  # LocalRun of every start
    grid_best: Design | None  # best feasible grid point
    check: ConvergenceCheck | None
    flipped: Design | None  # best feasible flipped design (pitch amplitude > limit), if any
    paper_metrics: CycleMetrics | None  # the optimum re-evaluated with the paper's Newmark (gamma 1/2, beta 1/4)
    n_evaluations: int  # simulations run (cache misses)
    wall_time_s: float

    def record(self) -> dict:
        """The JSON/CSV record (CLI keys: f_Hz, k_eta_Nm_per_rad, E_Pa, power_W_per_kg, lift_mean_g, ...)."""
        p = self.problem
        d = {"wing": p.wing, "drive": p.drive, "free": list(p.free), "fixed": dict(p.fixed)}
        d.update(self.best.record(p))
        d.update(feasible=self.feasible, n_evaluations=self.n_evaluations, wall_time_s=self.wall_time_s,
                 lift_required_g=p.lift_required_N / G0 * 1e3,
                 pitch_limit_deg=math.degrees(p.pitch_limit), tip_pitch_limit_deg=math.degrees(p.tip_limit),
                 newmark_damping=p.newmark_damping)
        if self.paper_metrics is not None:
            pm = self.paper_metrics
            d["paper_integrator"] = {"power_W_per_kg": p.power_per_kg(pm), "lift_mean_g": pm.lift_mean_g,
                                     "pitch_amplitude_deg": math.degrees(pm.pitch_amplitude),
                                     "twist_amplitude_deg": math.degrees(pm.twist_amplitude)}
        if self.check is not None:
            c = self.check
            d["convergence_check"] = {"passed": c.passed, "moved_x": c.moved_x, "power_change_rel": c.power_change_rel,
                                      "tol_x": c.tol_x, "tol_power": c.tol_power, "ftol": c.ftol,
                                      "fd_step": c.fd_step}
        d["starts"] = [{"start": r.start.record(p), "end_power_W_per_kg": r.end.power_W_per_kg,
                        "end_feasible": _feasible(r.end), "success": r.success,
                        "message": r.message, "iterations": r.iterations} for r in self.runs]
        d["flipped"] = self.flipped.record(p) if self.flipped is not None else None
        return d


# --------------------------------------------------------------------------------------------------
# The evaluator: cached, batched
# --------------------------------------------------------------------------------------------------
class _Evaluator:
    """Designs of one problem, evaluated in batches over an executor and cached by their unit-box vector."""

    def __init__(self, problem, executor, evaluate, progress=None):
        self.problem, self.executor, self.evaluate, self.progress = problem, executor, evaluate, progress
        self.cache: dict[tuple, CycleMetrics] = {}
        self.n = 0

    @staticmethod
    def key(x) -> tuple:
        return tuple(round(float(v), 12) for v in np.asarray(x, dtype=float).ravel())

    def metrics(self, xs: Sequence) -> list[CycleMetrics]:
        keys = [self.key(x) for x in xs]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        if todo:
            cases = [self.problem.case(k) for k in todo]
            res = evaluate_cases(cases, self.executor, evaluate=self.evaluate,
                                 progress=self.progress if len(todo) > 16 else None, label="grid")
            self.cache.update(zip(todo, res))
            self.n += len(todo)
        return [self.cache[k] for k in keys]

    def design(self, x, m: CycleMetrics | None = None) -> Design:
        m = m if m is not None else self.metrics([x])[0]
        p = self.problem
        return Design(values=p.to_values(x), x=tuple(float(v) for v in np.ravel(x)), metrics=m,
                      power_W_per_kg=p.power_per_kg(m), constraints=tuple(float(c) for c in p.constraints(m)))

    # scaled functions seen by SLSQP: objective J = P/kg / scale, constraints c >= 0
    def funcs(self, m: CycleMetrics, flipped: bool = False) -> np.ndarray:
        """[J, lift margin, root-pitch margin, tip-pitch margin]; flipped: root pitch >= limit, no tip limit."""
        p = self.problem
        J = p.power_per_kg(m) / p.power_scale_W_per_kg
        c = p.constraints(m)
        if not (math.isfinite(J) and np.all(np.isfinite(c))):
            return np.array([1e3, -1.0, -1.0, -1.0])  # failed or lift-less design: bad and infeasible
        if flipped:
            return np.array([J, c[0], -c[1], 1.0])
        return np.array([J, c[0], c[1], c[2]])

    def values(self, x, flipped: bool = False) -> np.ndarray:
        return self.funcs(self.metrics([x])[0], flipped)

    def jacobian(self, x, h: float, flipped: bool = False) -> np.ndarray:
        """Central differences of :meth:`funcs`, all 2n stencil points in one batched call."""
        x = np.asarray(x, dtype=float)
        n = x.size
        pts = []
        for i in range(n):
            e = np.zeros(n)
            e[i] = h
            pts += [x + e, x - e]
        F = [self.funcs(m, flipped) for m in self.metrics(pts)]
        jac = np.empty((4, n))
        for i in range(n):
            jac[:, i] = (F[2 * i] - F[2 * i + 1]) / (2.0 * h)
        return jac


def _local(ev: _Evaluator, x0, *, h: float, ftol: float, maxiter: int, flipped: bool = False,
           stall: int = 15) -> LocalRun:
    """SLSQP from x0 in the unit box; ``flipped`` searches the flipped regime (root pitch above the limit)."""
    x0 = np.clip(np.asarray(x0, dtype=float), 0.0, 1.0)
    memo = {}

    def jac(x):
        k = ev.key(x)
        if k not in memo:
            memo[k] = ev.jacobian(x, h, flipped)
        return memo[k]

    cons = [{"type": "ineq", "fun": (lambda x, i=i: ev.values(x, flipped)[i]), "jac": (lambda x, i=i: jac(x)[i])}
            for i in (1, 2, 3)]
    iterates = [x0]
    best = [math.inf, 0]  # best feasible scaled objective so far, iterations since it last improved by > ftol

    def callback(xk):
        # SLSQP can zigzag along the active lift constraint at the objective's noise floor without meeting its own
        # test: stop when no feasible iterate has improved the objective by more than ftol for `stall` iterations
        iterates.append(xk.copy())
        F = ev.values(np.clip(xk, 0.0, 1.0), flipped)
        if np.min(F[1:]) >= -FEAS_TOL and F[0] < best[0] - ftol:
            best[0], best[1] = F[0], 0
        else:
            best[1] += 1
        if stall and math.isfinite(best[0]) and best[1] >= stall:
            raise StopIteration

    res = minimize(lambda x: ev.values(x, flipped)[0], x0, jac=lambda x: jac(x)[0], method="SLSQP",
                   bounds=[(0.0, 1.0)] * x0.size, constraints=cons, callback=callback,
                   options={"ftol": ftol, "maxiter": maxiter})
    stalled = "StopIteration" in str(res.message)
    message = f"stalled: no feasible improvement > ftol in {stall} iterations" if stalled else str(res.message)
    # SLSQP may end on an iterate slightly outside the lift constraint when it zigzags along it at its noise floor:
    # return the best iterate that satisfies the constraints within FEAS_TOL (else its last point)
    x = np.clip(res.x, 0.0, 1.0)
    pts = [np.clip(xi, 0.0, 1.0) for xi in iterates + [x]]
    ok = [xi for xi in pts if np.min(ev.values(xi, flipped)[1:]) >= -FEAS_TOL]
    if ok:
        x = min(ok, key=lambda xi: ev.values(xi, flipped)[0])
    return LocalRun(start=ev.design(x0), end=ev.design(x), success=bool(res.success or stalled), message=message,
                    iterations=int(res.nit))


def _feasible(d: Design, tol: float | None = None) -> bool:
    tol = FEAS_TOL if tol is None else tol
    return bool(np.all(np.isfinite(d.constraints)) and min(d.constraints) >= -tol and math.isfinite(d.power_W_per_kg))


def _pick_starts(designs: list[Design], n: int, sep: float) -> list[Design]:
    """Best designs by objective, each at least ``sep`` (max norm) from the ones already picked."""
    out: list[Design] = []
    for d in sorted(designs, key=lambda d: d.power_W_per_kg):
        if all(np.max(np.abs(np.subtract(d.x, o.x))) >= sep for o in out):
            out.append(d)
        if len(out) == n:
            break
    return out


def grid_designs(problem: OptimizationProblem, settings: OptimizerSettings) -> np.ndarray:
    """Full-factorial grid in the unit box of the free variables, (N, n_free)."""
    axes = [np.linspace(0.0, 1.0, settings.grid_points(n)) if settings.grid_points(n) > 1 else np.array([0.5])
            for n in problem.free]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)


def optimize(problem: OptimizationProblem, settings: OptimizerSettings | None = None, executor="local", *,
             workers: int = 2, evaluate: Callable[[Case], CycleMetrics] = simulate_metrics,
             extra_starts: Sequence[dict] = (), progress: Callable[[str], None] | None = None) -> OptimizationResult:
    """Solve one problem: grid, SLSQP from the best feasible points (and ``extra_starts``, SI value dicts),
    convergence check, flipped designs, paper-integrator re-evaluation. See the module docstring."""
    settings = settings or OptimizerSettings()
    if isinstance(executor, str):
        if executor != "local":
            raise ParameterError(f"optimize: executor must be 'local', None or an Executor, got {executor!r}")
        with local_executor(workers) as pool:
            return optimize(problem, settings, pool, evaluate=evaluate, extra_starts=extra_starts, progress=progress)
    t0 = time.perf_counter()
    say = progress or (lambda s: None)
    ev = _Evaluator(problem, executor, evaluate, progress)
    tag = f"{problem.wing}/{problem.drive}" + "".join(f" {k}={v:.4g}" for k, v in problem.fixed)
    X = grid_designs(problem, settings)
    ms = ev.metrics(list(X))
    grid = [ev.design(x, m) for x, m in zip(X, ms)]
    conv = [d for d in grid if _feasible(d)]
    say(f"[{tag}] grid of {len(grid)}: {len(conv)} feasible")
    starts = _pick_starts(conv, settings.n_starts, settings.start_separation)
    if not starts:  # nothing feasible on the grid: start from the least infeasible point
        ok = [d for d in grid if np.all(np.isfinite(d.constraints))]
        if ok:
            starts = [max(ok, key=lambda d: min(d.constraints))]
    starts = [d.x for d in starts] + [tuple(problem.to_unit(s)) for s in extra_starts]
    runs = []
    for k, x0 in enumerate(starts):
        r = _local(ev, x0, h=settings.fd_step, ftol=settings.ftol, maxiter=settings.maxiter,
                   stall=settings.stall_iterations)
        runs.append(r)
        say(f"[{tag}] start {k + 1}/{len(starts)}: {r.start.power_W_per_kg:.5g} -> {r.end.power_W_per_kg:.6g} W/kg, "
            f"lift {r.end.metrics.lift_mean_g:.4f} g, {r.iterations} it, {r.message}")
    if not runs:
        raise RuntimeError(f"optimize [{tag}]: every grid design failed; check the bounds and the base case")
    feas = [r.end for r in runs if _feasible(r.end)]
    best = min(feas, key=lambda d: d.power_W_per_kg) if feas else max(
        (r.end for r in runs), key=lambda d: min(d.constraints) if np.all(np.isfinite(d.constraints)) else -np.inf)
    check = None
    if settings.check:
        ftol2, h2 = settings.ftol * settings.check_ftol_factor, settings.fd_step / 2.0
        r2 = _local(ev, best.x, h=h2, ftol=ftol2, maxiter=settings.check_maxiter, stall=settings.stall_iterations)
        moved = float(np.max(np.abs(np.subtract(r2.end.x, best.x))))
        dP = float((r2.end.power_W_per_kg - best.power_W_per_kg) / best.power_W_per_kg)
        passed = bool(moved <= settings.check_tol_x and abs(dP) <= settings.check_tol_power)
        check = ConvergenceCheck(ftol=ftol2, fd_step=h2, moved_x=moved, power_change_rel=dP, tol_x=settings.check_tol_x,
                                 tol_power=settings.check_tol_power, passed=passed, end=r2.end)
        if _feasible(r2.end) and r2.end.power_W_per_kg < best.power_W_per_kg:
            best = r2.end  # keep the better of the two (the check reports how far it moved)
        say(f"[{tag}] convergence check: moved {moved:.2e} (tol {settings.check_tol_x}), power change {dP:+.2e} "
            f"(tol {settings.check_tol_power}): {'passed' if passed else 'FAILED'}")
    flipped = None
    if settings.flipped:
        fl = [d for d in grid if np.isfinite(d.power_W_per_kg) and d.constraints[0] >= 0 and d.constraints[1] < 0]
        if fl:
            f0 = min(fl, key=lambda d: d.power_W_per_kg)
            rf = _local(ev, f0.x, h=settings.fd_step, ftol=settings.ftol, maxiter=settings.maxiter, flipped=True,
                        stall=settings.stall_iterations)
            cand = [d for d in (f0, rf.end) if d.constraints[0] >= -FEAS_TOL and d.constraints[1] <= FEAS_TOL]
            flipped = min(cand, key=lambda d: d.power_W_per_kg) if cand else f0
            say(f"[{tag}] best flipped design: {flipped.power_W_per_kg:.5g} W/kg, pitch "
                f"{math.degrees(flipped.metrics.pitch_amplitude):.1f} deg")
    paper = None
    if problem.newmark_damping > 0:
        paper = evaluate_cases([problem.with_damping(0.0).case(best.x)], None, evaluate=evaluate)[0]
        ev.n += 1
    res = OptimizationResult(problem=problem, best=best, feasible=_feasible(best), runs=tuple(runs),
                             grid_best=min(conv, key=lambda d: d.power_W_per_kg) if conv else None, check=check,
                             flipped=flipped, paper_metrics=paper, n_evaluations=ev.n,
                             wall_time_s=time.perf_counter() - t0)
    say(f"[{tag}] optimum {best.power_W_per_kg:.6g} W/kg at " + ", ".join(
        f"{n}={best.values[n]:.5g} {_UNITS[n]}" for n in problem.free) +
        f"; lift {best.metrics.lift_mean_g:.4f} g; {ev.n} simulations, {res.wall_time_s:.1f} s")
    return res


# --------------------------------------------------------------------------------------------------
# The paper's cases
# --------------------------------------------------------------------------------------------------
#: Case 2 frequencies [Hz] and Case 3 root stiffnesses [N m/rad] (paper Sec. 4.1; the issue's ranges)
CASE2_FREQUENCIES = tuple(float(f) for f in range(20, 31))
CASE3_STIFFNESSES = tuple(round(k * 1e-4, 10) for k in range(3, 11))


def case_problem(case: int, wing: str, drive: str, value: float | None = None, **kw) -> OptimizationProblem:
    """The problem of the paper's Case 1 (all free), 2 (f = value [Hz]) or 3 (k_eta = value [N m/rad])."""
    if case == 1:
        fixed = ()
    elif case == 2:
        fixed = (("frequency", value),)
    elif case == 3:
        fixed = (("root_stiffness", value),)
    else:
        raise ParameterError(f"case must be 1, 2 or 3, got {case!r}")
    return OptimizationProblem(wing=wing, drive=drive, fixed=fixed, **kw)


def default_settings(problem: OptimizationProblem) -> OptimizerSettings:
    """Grid sizes per the number of free variables (the 3-variable Case 1 grid is the coarsest per axis)."""
    n = len(problem.free)
    if n == 3:
        return OptimizerSettings()
    if n == 2:
        return OptimizerSettings(grid=(("root_stiffness", 6), ("young_modulus", 6), ("frequency", 11)))
    return OptimizerSettings(grid=(("root_stiffness", 13), ("frequency", 16)))


def sweep(case: int, wing: str, drive: str, values: Sequence[float] | None = None, executor="local", *,
          workers: int = 2, settings: OptimizerSettings | None = None, progress=None,
          evaluate: Callable[[Case], CycleMetrics] = simulate_metrics, **problem_kw) -> list[OptimizationResult]:
    """Case 2 (over frequencies) or Case 3 (over root stiffnesses): one optimisation per prescribed value.

    Each optimisation also starts from the previous value's optimum (continuation), besides its own grid.
    """
    if case not in (2, 3):
        raise ParameterError(f"sweep: case must be 2 or 3, got {case!r}")
    values = list(values if values is not None else (CASE2_FREQUENCIES if case == 2 else CASE3_STIFFNESSES))
    if isinstance(executor, str):
        with local_executor(workers) as pool:
            return sweep(case, wing, drive, values, pool, settings=settings, progress=progress, evaluate=evaluate,
                         **problem_kw)
    out: list[OptimizationResult] = []
    say = progress or (lambda s: None)
    for i, v in enumerate(values):
        prob = case_problem(case, wing, drive, v, **problem_kw)
        extra = []
        if out and out[-1].feasible:
            prev = dict(out[-1].best.values)
            x = prob.to_unit(prev)
            if np.all((x >= 0) & (x <= 1)):
                extra = [prev]
        r = optimize(prob, settings or default_settings(prob), executor, evaluate=evaluate, extra_starts=extra,
                     progress=None)
        out.append(r)
        say(f"[case {case} {wing}/{drive}] {i + 1}/{len(values)}: "
            f"{'f' if case == 2 else 'k_eta'} = {v:.4g}: {r.best.power_W_per_kg:.5g} W/kg, lift "
            f"{r.best.metrics.lift_mean_g:.4f} g, {'feasible' if r.feasible else 'INFEASIBLE'}, "
            f"{r.n_evaluations} sims, {r.wall_time_s:.1f} s")
    return out


def sweep_table(results: Sequence[OptimizationResult]) -> dict[str, list]:
    """Columns of a Case 2/3 table of optima (one row per prescribed value)."""
    keys = ["f_Hz", "k_eta_Nm_per_rad", "E_Pa", "power_W_per_kg", "power_kers_W_per_kg", "power_nonkers_W_per_kg",
            "lift_mean_g", "pitch_amplitude_deg", "twist_amplitude_deg", "tip_pitch_amplitude_deg", "feasible",
            "check_passed", "n_evaluations", "wall_time_s"]
    cols: dict[str, list] = {k: [] for k in keys}
    for r in results:
        rec = r.record()
        rec.setdefault("E_Pa", math.nan)
        rec["check_passed"] = rec.get("convergence_check", {}).get("passed", None)
        for k in keys:
            cols[k].append(rec[k])
    return cols


# --------------------------------------------------------------------------------------------------
# Maps and lines (for the figures and the smoothness check)
# --------------------------------------------------------------------------------------------------
def stiffness_map(problem: OptimizationProblem, n: int, frequency: float, executor="local", *, workers: int = 2,
                  progress=None, evaluate=simulate_metrics) -> dict[str, np.ndarray]:
    """N x N metrics over (k_eta, E) (log-spaced over the problem's bounds) at ``frequency`` [Hz], twistable wing.

    Returns arrays [i_k, i_E]: k_eta_Nm_per_rad, E_Pa, lift_mean_g, power_kers_W_per_kg, power_nonkers_W_per_kg,
    pitch_amplitude_deg, twist_amplitude_deg.
    """
    _integer("stiffness_map", "n", n, 2)
    _positive("stiffness_map", "frequency", frequency)
    prob = dataclasses.replace(problem, wing="twistable", fixed=(("frequency", float(frequency)),))
    u = np.linspace(0.0, 1.0, n)
    X = np.stack([g.ravel() for g in np.meshgrid(u, u, indexing="ij")], axis=1)
    ms = evaluate_cases([prob.case(x) for x in X], executor, workers=workers, evaluate=evaluate, progress=progress,
                        label=f"map {n}x{n}")
    vals = [prob.to_values(x) for x in X]

    def arr(f):
        return np.array([f(v, m) for v, m in zip(vals, ms)]).reshape(n, n)

    return {"k_eta_Nm_per_rad": arr(lambda v, m: v["root_stiffness"]), "E_Pa": arr(lambda v, m: v["young_modulus"]),
            "lift_mean_g": arr(lambda v, m: m.lift_mean_g),
            "power_kers_W_per_kg": arr(lambda v, m: m.power_kers_W_per_kg if m.lift_mean_N > 0 else math.nan),
            "power_nonkers_W_per_kg": arr(lambda v, m: m.power_nonkers_W_per_kg if m.lift_mean_N > 0 else math.nan),
            "pitch_amplitude_deg": arr(lambda v, m: math.degrees(m.pitch_amplitude)),
            "twist_amplitude_deg": arr(lambda v, m: math.degrees(m.twist_amplitude))}


def objective_line(problem: OptimizationProblem, x0, direction, half_width: float, n: int, executor="local", *,
                   workers: int = 2, dampings: Sequence[float] = (0.0, 0.1),
                   evaluate=simulate_metrics) -> dict[str, np.ndarray]:
    """Objective [W/kg] and lift [g] along x0 + s * direction, s in [-half_width, half_width] (unit box), for each
    Newmark damping alpha (0 = the paper's integrator): the smoothness check of the objective."""
    x0, d = np.asarray(x0, dtype=float), np.asarray(direction, dtype=float)
    s = np.linspace(-half_width, half_width, n)
    out = {"s": s}
    for a in dampings:
        p = problem.with_damping(a)
        ms = evaluate_cases([p.case(x0 + si * d) for si in s], executor, workers=workers, evaluate=evaluate)
        out[f"power_W_per_kg_alpha{a:g}"] = np.array([p.power_per_kg(m) for m in ms])
        out[f"lift_g_alpha{a:g}"] = np.array([m.lift_mean_g for m in ms])
    return out


def roughness(y: np.ndarray) -> float:
    """RMS of the second differences of y relative to its mean: ~0 for a smooth sampled curve."""
    y = np.asarray(y, dtype=float)
    return float(np.sqrt(np.mean(np.diff(y, 2) ** 2)) / abs(np.mean(y)))


def frequency_sensitivity(result: OptimizationResult, rel: Sequence[float] = tuple(np.linspace(0.85, 1.15, 13)),
                          executor="local", *, workers: int = 2, evaluate=simulate_metrics) -> dict[str, np.ndarray]:
    """Power per kg and lift of the optimum's wing (k_eta, E fixed) at f = f_opt * rel."""
    p = result.problem
    v = result.best.values
    prob = dataclasses.replace(p, fixed=(("root_stiffness", v["root_stiffness"]),
                                         ("young_modulus", v["young_modulus"])),
                               bounds=dataclasses.replace(p.bounds, frequency=(v["frequency"] * min(rel) * 0.999,
                                                                               v["frequency"] * max(rel) * 1.001)))
    fs = np.array([v["frequency"] * r for r in rel])
    ms = evaluate_cases([prob.case(prob.to_unit({"frequency": f})) for f in fs], executor, workers=workers,
                        evaluate=evaluate)
    return {"f_Hz": fs, "power_kers_W_per_kg": np.array([m.power_kers_W_per_kg for m in ms]),
            "power_nonkers_W_per_kg": np.array([m.power_nonkers_W_per_kg for m in ms]),
            "lift_mean_g": np.array([m.lift_mean_g for m in ms]),
            "pitch_amplitude_deg": np.degrees([m.pitch_amplitude for m in ms])}
