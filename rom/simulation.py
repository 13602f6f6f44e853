"""Run the reduced model: time histories and cycle metrics of one case."""
from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import numpy as np

from . import newmark as nm
from .metrics import CycleMetrics, analysed_cycle, cycle_metrics
from .model import ModelArrays, build_model
from .params import Case, ModelParams, ParameterError, SolverSettings


@dataclass(frozen=True)
class SimulationResult:
    """Time histories of a simulation (SI units, radians). q columns: phi, theta, eta, q_1..q_n, u_tip (Eq. 10)."""

    case: Case
    t: np.ndarray  # [s]
    q: np.ndarray  # generalised coordinates [rad, m]
    qd: np.ndarray  # rates [rad/s, m/s]
    qdd: np.ndarray  # accelerations [rad/s^2, m/s^2]
    lift: np.ndarray  # L along z_i [N] (Eq. A.8)
    drag: np.ndarray  # D along y_i [N] (Eq. A.8)
    torque_sweep: np.ndarray  # drive torque on phi [N m] (Eq. 32)
    torque_heave: np.ndarray  # drive torque on theta [N m] (Eq. 32)
    torque_pitch: np.ndarray  # drive torque on eta if the pitch is prescribed, else 0 [N m]
    power_total: np.ndarray  # q_c' . Q_drive [W] (Eq. 35)
    power_aero: np.ndarray  # power given to the air, -q' . Q_aero [W]
    power_inertial: np.ndarray  # d E_k / dt [W]
    power_elastic: np.ndarray  # d E_p / dt [W]
    kinetic_energy: np.ndarray  # E_k [J] (Eq. 12)
    potential_energy: np.ndarray  # E_p [J] (Eq. 17)
    newton_iterations: np.ndarray  # per step
    wall_time_s: float

    @property
    def n_twist(self) -> int:
        return 0 if self.case.model.rigid else self.case.model.order

    @property
    def pitch(self) -> np.ndarray:
        """Root pitch eta [rad]."""
        return self.q[:, 2]

    @property
    def tip_twist(self) -> np.ndarray:
        """Tip twist eta_ela(R) [rad]: the last twist DOF, at x = nR/n = R (Eq. 5)."""
        n = self.n_twist
        return self.q[:, 2 + n] if n else np.zeros_like(self.t)

    @property
    def tip_pitch(self) -> np.ndarray:
        """eta + eta_ela(R) [rad]."""
        return self.pitch + self.tip_twist

    @property
    def tip_shortening(self) -> np.ndarray:
        """u_tip [m] (negative when the wing shortens)."""
        return self.q[:, -1] if self.n_twist else np.zeros_like(self.t)

    @property
    def analysed(self) -> slice:
        """Samples of the analysed (last) cycle, both ends included."""
        return analysed_cycle(self.case.solver)

    @property
    def periodicity_residual(self) -> float:
        """Largest scaled change of the state (z, z') over the analysed cycle (scaling: rom.periodic) [-]."""
        from .periodic import periodicity_residual

        sl = self.analysed
        return periodicity_residual(self.case, self.q[sl, 2:], self.qd[sl, 2:])

    def metrics(self) -> CycleMetrics:
        return cycle_metrics(self)


def time_grid(case: Case) -> np.ndarray:
    s = case.solver
    nt = s.cycles * s.steps_per_cycle + 1
    return np.arange(nt) * (case.kinematics.period / s.steps_per_cycle)


def prescribed_motion(case: Case, t: np.ndarray) -> np.ndarray:
    """pres[k] = (phi, theta, eta, phid, thetad, etad, phidd, thetadd, etadd) at the times t."""
    phi = case.kinematics.sweep(t)
    theta = case.kinematics.heave(t)
    law = case.model.prescribed_pitch
    eta = law(t) if law is not None else (np.zeros_like(t),) * 3
    pres = np.empty((t.size, 9))
    for j in range(3):
        pres[:, 3 * j + 0] = phi[j]
        pres[:, 3 * j + 1] = theta[j]
        pres[:, 3 * j + 2] = eta[j]
    return pres


_MOTION_COLUMNS = ("sweep_law", "heave_law", "prescribed_pitch")
_MOTION_PARTS = ("angle", "rate", "acceleration")


def check_prescribed_motion(case: Case, t: np.ndarray, pres: np.ndarray) -> None:
    """Refuse prescribed laws that are not finite at some step (Kinematics checks only a few sample times)."""
    bad = ~np.isfinite(pres)
    if not bad.any():
        return
    k, col = np.argwhere(bad)[0]
    part, which = divmod(int(col), 3)
    owner = "ModelParams" if which == 2 else "Kinematics"
    raise ParameterError(f"{owner}.{_MOTION_COLUMNS[which]}: its {_MOTION_PARTS[part]} is not finite at "
                         f"t = {t[k]:.6g} s (step {k}); a prescribed law must be finite at every time step")


def newton_failure_message(case: Case, t: np.ndarray, k: int, res: float, finite_update: bool) -> str:
    """Why Newton failed at step k, with the hint that fits the cause."""
    s = case.solver
    where = f"Newton did not converge at t = {t[k]:.6g} s (step {k} of {t.size - 1}); free-residual norm {res:.3e}"
    if not (np.isfinite(res) and finite_update):
        return (f"{where}: the residual or the update became non-finite (NaN or inf). The time step may be far "
                f"too large for this wing (steps_per_cycle={s.steps_per_cycle}; try more), or a parameter "
                "drives the model out of range (a very soft or very light wing, a huge frequency)")
    if np.isfinite(res) and res < 1e-8 and s.newton_max_iter < 5:
        return (f"{where} after {s.newton_max_iter} iterations: the residual is small but newton_max_iter="
                f"{s.newton_max_iter} leaves no iteration to confirm convergence; raise it (default 30)")
    return (f"{where} after newton_max_iter={s.newton_max_iter} iterations. Try more steps per cycle "
            f"(steps_per_cycle={s.steps_per_cycle}) or more iterations, or check the parameters")


@functools.lru_cache(maxsize=32)
def _cached_motion(kinematics, prescribed_pitch, steps_per_cycle: int, cycles: int) -> np.ndarray:
    case = Case(kinematics=kinematics, model=ModelParams(prescribed_pitch=prescribed_pitch),
                solver=SolverSettings(steps_per_cycle=steps_per_cycle, cycles=cycles))
    pres = prescribed_motion(case, time_grid(case))
    pres.setflags(write=False)
    return pres


def motion_of(case: Case) -> np.ndarray:
    """:func:`prescribed_motion` on :func:`time_grid`, cached (read-only) for cases that share the kinematics,
    the pitch law and the time grid (a map or a sweep over the wing)."""
    s = case.solver
    try:
        return _cached_motion(case.kinematics, case.model.prescribed_pitch, s.steps_per_cycle, s.cycles)
    except TypeError:  # a law that cannot be hashed
        pres = prescribed_motion(case, time_grid(case))
        pres.setflags(write=False)
        return pres


def relaxed_start(case: Case, M: ModelArrays, pres0: np.ndarray, z: np.ndarray, zd: np.ndarray) -> np.ndarray:
    """Elastic coordinates in quasi-static equilibrium with the loads at t = 0 (SolverSettings.start = 'relaxed').

    Solves the body equations (Eq. 33) at the initial state for (eta'', q_1..q_n, u_tip) with zero elastic
    accelerations (:func:`rom.newmark.relaxed_state`); eta'' is left to the integrator. Returns the new z (eta
    and the velocities unchanged).
    """
    if M.nz == 1:
        return z
    free0 = 1 if case.model.prescribed_pitch is not None else 0
    z = np.array(z, dtype=float)
    p0 = np.array(pres0, dtype=float)
    p0.setflags(write=False)  # read-only, as rom.threaded passes it: one compiled version of the kernel for both
    if not nm.relaxed_state(M, p0, free0, case.solver.newton_tol, 50, z,
                            np.ascontiguousarray(zd, dtype=float)):
        raise nm.NewtonError("the relaxed start (quasi-static elastic state at t = 0) did not converge; "
                             "try SolverSettings(start='undeformed')")
    return z


def simulate(case: Case | None = None, z0=None, zd0=None, model: ModelArrays | None = None) -> SimulationResult:
    """Integrate the equations of motion (Eq. 33) with Newmark-Newton and return the histories.

    z0, zd0: initial body coordinates [eta, q_1..q_n, u_tip] and rates (default: eta = 0 at rest, an impulsive
    start at the sweep's prescribed velocity, the elastic coordinates as ``case.solver.start`` says; a given z0
    is used as it is). With a prescribed pitch, eta comes from the law. Raises :class:`NewtonError` with the time, step and residual if a step does not converge.
    """
    case = case or Case()
    if not isinstance(case, Case):
        raise ParameterError(f"simulate: case must be a rom.params.Case, got {case!r}")
    if case.solver.steady == "periodic":  # one cycle from the periodic state (rom.periodic)
        # (the enriched model with steady='periodic' is refused by Case itself)
        if z0 is not None or zd0 is not None:
            raise ParameterError("simulate: z0/zd0 are for steady='transient'; the periodic state is found by shooting")
        from .periodic import simulate_periodic

        return simulate_periodic(case, model=model)
    if case.model.structure == "enriched":  # its own Newmark loop (rom.enriched.dynamics)
        if z0 is not None or model is not None:
            raise ParameterError("simulate: z0 and model apply to structure='paper' only")
        from .enriched.dynamics import simulate_enriched

        return simulate_enriched(case, zd0=zd0)
    t0 = time.perf_counter()
    M = model if model is not None else build_model(case)
    t = time_grid(case)
    pres = motion_of(case)  # read-only, as rom.threaded's: numba compiles integrate once for both (~25 s)
    check_prescribed_motion(case, t, pres)
    nt, nz = t.size, M.nz
    z = np.zeros((nt, nz))
    zd = np.zeros((nt, nz))
    zdd = np.zeros((nt, nz))
    for name, init, arr in (("z0", z0, z), ("zd0", zd0, zd)):
        if init is not None:
            v = np.asarray(init, dtype=float).ravel()
            if v.size != nz or not np.all(np.isfinite(v)):
                raise ParameterError(f"simulate: {name} must be {nz} finite numbers, got {init!r}")
            arr[0] = v
    free0 = 1 if case.model.prescribed_pitch is not None else 0
    if free0:
        z[0, 0], zd[0, 0] = pres[0, 2], pres[0, 5]
    if z0 is None and case.solver.start == "relaxed":
        z[0] = relaxed_start(case, M, pres[0], z[0], zd[0])
    hist = np.zeros((nt, nm.H_SIZE))
    s = case.solver
    h = float(t[1] - t[0])
    status, k, res = nm.integrate(M, pres, free0, h, s.newmark_gamma, s.newmark_beta, s.newton_tol,
                                  s.newton_max_iter, z, zd, zdd, hist)
    if status != 0:
        raise nm.NewtonError(newton_failure_message(case, t, k, res, np.all(np.isfinite(zdd[k]))))
    q = np.concatenate([pres[:, [0, 1]], z], axis=1)
    qd = np.concatenate([pres[:, [3, 4]], zd], axis=1)
    qdd = np.concatenate([pres[:, [6, 7]], zdd], axis=1)
    return SimulationResult(
        case=case, t=t, q=q, qd=qd, qdd=qdd,
        lift=hist[:, nm.H_LIFT], drag=hist[:, nm.H_DRAG], torque_sweep=hist[:, nm.H_QPHI],
        torque_heave=hist[:, nm.H_QTH], torque_pitch=hist[:, nm.H_QETA], power_total=hist[:, nm.H_PTOT],
        power_aero=hist[:, nm.H_PAERO], power_inertial=hist[:, nm.H_PINER], power_elastic=hist[:, nm.H_PELA],
        kinetic_energy=hist[:, nm.H_EK], potential_energy=hist[:, nm.H_EP],
        newton_iterations=hist[:, nm.H_ITER].astype(int), wall_time_s=time.perf_counter() - t0)
