"""Cycle metrics of the analysed cycle: mean lift, KERS and non-KERS power (Eq. 35-37), amplitudes.

Definitions (``docs/theory.md``, readings): the analysed cycle is the last simulated one; a mean is
the periodic trapezoidal mean over its samples; an amplitude is max |signal| over it; power per kg of lift is
mean power / (mean lift / g0).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .params import G0


@dataclass(frozen=True)
class CycleMetrics:
    lift_mean_N: float  # mean lift [N]
    drag_mean_N: float  # mean drag [N]
    power_kers_W: float  # mean total drive power, ideal energy recovery [W] (Eq. 36)
    power_nonkers_W: float  # mean of the positive part of the drive power [W] (Eq. 37)
    power_aero_W: float  # mean aerodynamic power [W]
    power_inertial_W: float  # mean inertial power (0 in a periodic state) [W]
    power_elastic_W: float  # mean elastic power (0 in a periodic state) [W]
    pitch_amplitude: float  # max |eta| [rad]
    twist_amplitude: float  # max |eta_ela(R)| [rad]
    tip_pitch_amplitude: float  # max |eta + eta_ela(R)| [rad]
    lift_first_half_N: float  # mean lift over the first half of the cycle [N]
    lift_second_half_N: float  # mean lift over the second half [N]
    #: periodic runs only (None otherwise): largest scaled change of the state over the cycle (rom.periodic) [-]
    periodicity_residual: float | None = None

    @property
    def lift_mean_g(self) -> float:
        """Mean lift in grams-force: L / g0 * 1000."""
        return self.lift_mean_N / G0 * 1e3

    def per_kg(self, power_W: float) -> float:
        """Power per kg of lift [W/kg]; inf if the wing makes no positive lift."""
        return power_W / (self.lift_mean_N / G0) if self.lift_mean_N > 0 else math.inf

    @property
    def power_kers_W_per_kg(self) -> float:
        return self.per_kg(self.power_kers_W)

    @property
    def power_nonkers_W_per_kg(self) -> float:
        return self.per_kg(self.power_nonkers_W)

    def as_dict(self) -> dict:
        d = asdict(self)
        d.update(lift_mean_g=self.lift_mean_g, power_kers_W_per_kg=self.power_kers_W_per_kg,
                 power_nonkers_W_per_kg=self.power_nonkers_W_per_kg)
        return d


def analysed_cycle(solver) -> slice:
    """Samples of the analysed cycle of a run with these SolverSettings, both ends included: the last one of a
    transient run, the only one of a periodic run (``steady == "periodic"``)."""
    if getattr(solver, "steady", "transient") == "periodic":
        return slice(0, solver.steps_per_cycle + 1)
    k0 = (solver.cycles - 1) * solver.steps_per_cycle
    return slice(k0, k0 + solver.steps_per_cycle + 1)


def cycle_mean(x: np.ndarray) -> float:
    """Periodic trapezoidal mean of samples x[0..N] of one cycle (x[N] duplicates x[0] in a periodic state)."""
    x = np.asarray(x, dtype=float)
    return float(0.5 * (x[0] + x[-1]) + x[1:-1].sum()) / (x.size - 1)


def _periodic(res) -> bool:
    return getattr(res.case.solver, "steady", "transient") == "periodic" and hasattr(res, "periodicity_residual")


def cycle_metrics(res) -> CycleMetrics:
    """Metrics of the analysed cycle of a :class:`rom.simulation.SimulationResult` (Eq. 35-37)."""
    sl = res.analysed
    N = sl.stop - sl.start - 1
    half = sl.start + N // 2
    lift = res.lift
    return CycleMetrics(
        lift_mean_N=cycle_mean(lift[sl]),
        drag_mean_N=cycle_mean(res.drag[sl]),
        power_kers_W=cycle_mean(res.power_total[sl]),
        power_nonkers_W=cycle_mean(np.maximum(res.power_total[sl], 0.0)),
        power_aero_W=cycle_mean(res.power_aero[sl]),
        power_inertial_W=cycle_mean(res.power_inertial[sl]),
        power_elastic_W=cycle_mean(res.power_elastic[sl]),
        pitch_amplitude=float(np.max(np.abs(res.pitch[sl]))),
        twist_amplitude=float(np.max(np.abs(res.tip_twist[sl]))),
        tip_pitch_amplitude=float(np.max(np.abs(res.tip_pitch[sl]))),
        lift_first_half_N=cycle_mean(lift[sl.start:half + 1]),
        lift_second_half_N=cycle_mean(lift[half:sl.stop]),
        periodicity_residual=float(res.periodicity_residual) if _periodic(res) else None,
    )
