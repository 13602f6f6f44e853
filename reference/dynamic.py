"""Dynamic flapping model of the reference: the ANCF plate wing on a torsion-sprung pitch joint, driven by a
prescribed sweep (and heave), under the quasi-steady strip loads of :func:`rom.aero.strip_loads` (the reference's
own modelling of the paper's Sec. 2-3 wing; the loads are the paper's Appendix A through rom).

Model (Exudyn, one fresh SystemContainer per run)
-------------------------------------------------
* Root body. One generic node ``nFrame`` carries three angle coordinates [phi, theta, eta]: sweep about z_i,
  heave about y, pitch about the leading edge (the frame A = R_phi R_theta, Eq. 1; the root chord's frame
  A R_x(eta)). A diagonal tiny inertia (``DynamicSettings.frame_inertia_ratio`` times the wing's pitch inertia
  mu c^3 R / 3) keeps its mass matrix regular; it is subtracted from the reported drive torques.
* Prescribed sweep and heave: ``CoordinateConstraint`` of phi and theta to the ground with ``offsetUserFunction``
  and ``offsetUserFunction_t`` from ``case.kinematics.sweep/heave``. The drive torque on the sweep axis is that
  constraint's reaction (its Lagrange multiplier is the generalised force on phi, i.e. the torque about z_i).
* Pitch joint: eta is the joint angle itself, so a ``CoordinateSpringDamper`` on eta of stiffness k_eta is a
  torsional spring that is exact at any angle (no linearisation in slopes).
* Plate: ``ObjectANCFThinPlate`` elements (``reference.plate.build_plate``), undeformed in the x-z plane (LE
  z0 = 0 along +x, TE at z0 = -c), attached to the root body by one coordinate-vector constraint holding the
  equations of all the root chord and leading-edge nodes (:mod:`reference.attachment`: hinged root chord turning
  with the pitch, LE on the pitch axis and straight; one compiled kernel, two Python calls per Newton residual).
* Start (as rom): undeformed, eta = 0, the whole wing at the prescribed phi(0), theta(0) and moving rigidly with
  the frame's prescribed angular velocity (impulsive start); initial accelerations from the equations of motion.

Loads: a pre-step user function, a force vector and an added-mass matrix
-------------------------------------------------------------------------
Once per time step, a ``PreStepUserFunction`` reads the converged state of t_n (coordinates and velocities; for
the recorded loads also the solver's acceleration coordinates), evaluates each strip's kinematics on the deformed
plate, calls :func:`rom.aero.strip_loads`, and writes the work-consistent generalised forces of the strip load
parts (each part's force F_k w e_y at its own centre of pressure, the material chord point c d_k behind the LE,
times the plate's shape functions there) into a generic object on the plate nodes:
* the parts that are linear in the plate's accelerations (added mass am_I and the acceleration part of am_II;
  their coefficients are read off ``strip_loads`` itself with unit accelerations, not re-typed) become that
  object's mass matrix, so the added mass is implicit in the accelerations;
* everything else (at zero accelerations) becomes its ``forceVector``, constant over the step.
Why: the added mass is about 0.4 of the plate's mass per chord, and as a point load at its centre of pressure it
is larger than the nodal mass of fine chordwise meshes; explicit (lagged) it makes the step blow up within 50 steps.
A load user function evaluated at every Newton iteration would be implicit in the rest too, but its state
dependence would be missing from the Jacobian and it cannot move its point of application (d_0 varies with the
angle of attack, d_2/d_3 switch with the flow direction), which a generalised force vector can.
Time accuracy (``DynamicSettings.load_coupling``):
* ``"implicit"`` (default): the force vector is that object's ``forceUserFunction``, evaluated by Exudyn at every
  Newton residual from the iterate's plate state (t_{n+1}); the added-mass entries are extrapolated linearly from
  the states of t_n and t_{n-1}, M_a = 2 M_a(t_n) - M_a(t_{n-1}) = M_a(t_{n+1}) + O(h^2) (the first step: M_a(t_0)).
  The loads' state derivatives are left out of the Jacobian (modified Newton converges on them linearly: about
  6 force evaluations per step at 500 steps per cycle). The force function is one compiled kernel
  (``StripLoads.rest_forces``, 36 us a call, 48 us with the conversion of Exudyn's lists); the pre-step computes
  the added mass alone (``StripLoads.added_mass_values``, 0.12 ms). 8098 Newton iterations for 3 cycles on 8x4 at
  E = 1e6 against 7546 for the lagged coupling at the same tolerance 3e-5 (6724 at its 1e-4). Second order, as the
  integrator.
* ``"lagged"`` (``--lagged-loads``): the force vector of the state at t_n, constant over the step, and the
  added mass of t_n: positions and velocities lag one step h (0.72 deg of phase at 500 steps per cycle), an error
  of first order in the step.
Measured on 8x4, the E = 1e5 wing's mean lift at 500 / 1000 / 2000 steps per cycle: lagged 5.947 / 5.814 / 5.749
mN (first order, extrapolated 5.684); implicit 5.678 / 5.681 / 5.683 mN. Robustness (E = 1e5, 8x4): implicit runs
at 300 steps per cycle, lagged fails below 500; linear extrapolation of the force vector too (explicit, as
Adams-Bashforth) is second order but unstable at 400 steps per cycle; a Taylor prediction of the state to
t_{n+1} feeds the accelerations back through the predicted velocities and is unstable on 4x2 and finer meshes.
The recorded lift, drag and aerodynamic power are the exact quasi-steady loads of each recorded state.

Solver: generalised-alpha (spectral radius 0.8), index-3 constraints, EigenSparse, modified Newton (relative
tolerance 3e-5 with the implicit loads, 1e-4 with the lagged ones: every cycle metric within 1e-4 of 1e-6, measured
at 200 steps per cycle, where the implicit loads' linear convergence leaves 1.2e-4 in the twist amplitude at 1e-4;
1e-6 kept for plates stiffer than 3e8 Pa).
The Jacobian (about 30 ms on 8x4, most of a step's cost) of a stiff, fast-turning plate is stale after one step;
measured on 8x4, one cycle of 500 steps: E = 1e10 Pa 14.5 s with a Jacobian every step against 16.6 s with
Exudyn's update rule, E = 1e8 the same, E = 1e7 14.1 s against 8.5 s, E = 1e5 14.6 s against 7.3 s;
so ``jacobian_every_step`` defaults to E > 3e8 Pa. Exudyn's other Newton settings change the iterates, and with
them the metrics by about the Newton error (measured on 8x4, one cycle, E = 1e7: ``modifiedNewtonContractivity``
0.8 or 0.95 instead of 0.5, 34 % fewer Jacobians and 0.85x the CPU time, 3.0e-6 and 4.1e-6 relative; tolerance
1e-7, 2.1e-6; E = 1e6: ``numericalDifferentiation.forODE2``, 7e-6 at 2.8x the CPU time), so they stay Exudyn's.
The system mass matrix (plate + added mass) is computed once per step, in the pre-step after the added mass is
set (``reuseConstantMassMatrix`` keeps Exudyn from recomputing it at every Newton residual; exact, the added mass
is constant over the step), and Eigen's sparsity analysis is reused (bench/bench_reference_speed.py times a run
and compares its metrics with another version's).

The strip kinematics on the deformed plate and the split of the loads: :mod:`reference.plate_strips`.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from rom.checks import finite, integer, positive
from rom.interrupts import foreign_call
from rom.metrics import CycleMetrics, analysed_cycle, cycle_metrics
from rom.params import Case, Harmonic, ParameterError
from rom.simulation import check_prescribed_motion, prescribed_motion, time_grid

from .attachment import NodeConstraint, PlateAttachment, frame_A
from .plate import MeshParams, build_plate, check_rectangular
from .plate_strips import PlateMap, StripLoads, StripState, strip_frame

__all__ = ["DEFAULT_MESH", "parse_mesh", "DynamicSettings", "ReferenceResult", "RecordedStates", "DynamicModel",
           "simulate_reference",
           # defined in reference.plate_strips / reference.attachment, importable from here too
           "PlateMap", "StripLoads", "StripState", "strip_frame", "NodeConstraint", "frame_A"]

DEFAULT_MESH = "8x4"
#: DynamicSettings.load_coupling's values (module docstring)
LOAD_COUPLINGS = ("implicit", "lagged")
#: above this Young's modulus [Pa] the defaults update the Jacobian every step and keep Newton's tolerance at 1e-6
STIFF_PLATE_E = 3e8


# --------------------------------------------------------------------------------------------------
# settings
# --------------------------------------------------------------------------------------------------
def parse_mesh(mesh) -> MeshParams:
    """A MeshParams from 'NXxNY' (e.g. '8x4'), a pair (nx, ny) or a MeshParams (spanwise x chordwise elements)."""
    if isinstance(mesh, (tuple, list)):
        if len(mesh) != 2:
            raise ParameterError(f"mesh must be 'NXxNY' or a pair (nx, ny), got {mesh!r}")
        return MeshParams(*mesh)
    return MeshParams.parse(mesh)


@dataclass(frozen=True)
class DynamicSettings:
    """Settings of the Exudyn dynamic run that rom's SolverSettings do not cover."""

    mesh: MeshParams = MeshParams()  # plate elements spanwise x chordwise, and the integration rule
    spectral_radius: float = 0.8  # generalised-alpha spectral radius at infinity [-]
    load_coupling: str = "implicit"  # "implicit": the force part at every Newton residual, the added mass
    #                                  extrapolated to t_{n+1} (second order); "lagged": both from t_n (first
    #                                  order; module docstring)
    frame_inertia_ratio: float = 1e-6  # inertia of each root angle / the wing's pitch inertia mu c^3 R/3 [-]
    newton_relative_tolerance: float | None = None  # Exudyn Newton relative tolerance [-]; None: for
    #   E <= 3e8 Pa 3e-5 (implicit loads) or 1e-4 (lagged; against 1e-6 no cycle metric of the Fig. 4 wings moves
    #   by 1e-4: bench/bench_reference_tolerance.py, tests/test_reference_dynamic.py; 1e-3 moves the power history
    #   by 1.9 %), 1e-6 for stiffer plates, whose elastic twist (< 0.1 deg) is of the size of a 1e-4
    #   Newton error
    newton_max_iterations: int = 25  # [-]
    jacobian_every_step: bool | None = None  # None: only for E > 3e8 Pa (see the module docstring)

    def __post_init__(self):
        if not isinstance(self.mesh, MeshParams):
            raise ParameterError(f"DynamicSettings.mesh must be a reference.plate.MeshParams, got {self.mesh!r}")
        r = finite("DynamicSettings", "spectral_radius", self.spectral_radius)
        if not 0.0 <= r <= 1.0:
            raise ParameterError(f"DynamicSettings.spectral_radius must be in [0, 1], got {self.spectral_radius!r}")
        if self.load_coupling not in LOAD_COUPLINGS:
            raise ParameterError(f"DynamicSettings.load_coupling must be one of {', '.join(LOAD_COUPLINGS)}, "
                                 f"got {self.load_coupling!r}")
        positive("DynamicSettings", "frame_inertia_ratio", self.frame_inertia_ratio)
        if self.newton_relative_tolerance is not None:
            positive("DynamicSettings", "newton_relative_tolerance", self.newton_relative_tolerance)
        integer("DynamicSettings", "newton_max_iterations", self.newton_max_iterations, 1)
        if self.jacobian_every_step is not None and not isinstance(self.jacobian_every_step, (bool, np.bool_)):
            raise ParameterError(f"DynamicSettings.jacobian_every_step must be None, True or False, "
                                 f"got {self.jacobian_every_step!r}")

    def tolerance_for(self, case: Case) -> float:
        """The Newton relative tolerance used for ``case`` (see ``newton_relative_tolerance``)."""
        if self.newton_relative_tolerance is not None:
            return float(self.newton_relative_tolerance)
        if case.wing.young_modulus > STIFF_PLATE_E:
            return 1e-6
        return 3e-5 if self.load_coupling == "implicit" else 1e-4

    @classmethod
    def with_mesh(cls, mesh, **kw) -> "DynamicSettings":
        """Settings with a mesh given as 'NXxNY', a pair (nx, ny) or a MeshParams."""
        return cls(mesh=parse_mesh(mesh), **kw)


# --------------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReferenceResult:
    """Histories of a reference run, named as rom's SimulationResult where they mean the same (SI, radians)."""

    case: Case
    settings: DynamicSettings
    t: np.ndarray  # [s]
    phi: np.ndarray  # sweep [rad]
    theta: np.ndarray  # heave [rad]
    pitch: np.ndarray  # root pitch eta [rad]
    tip_twist: np.ndarray  # tip chord angle about the LE minus eta [rad]
    lift: np.ndarray  # z_i component of the total aerodynamic force [N]
    drag: np.ndarray  # y_i component [N]
    torque_sweep: np.ndarray  # drive torque on the sweep axis (constraint reaction) [N m]
    torque_heave: np.ndarray  # drive torque on the heave axis [N m]
    power_total: np.ndarray  # drive power torque_sweep phi' + torque_heave theta' [W]
    power_aero: np.ndarray  # power given to the air, -Q_aero . q' [W]
    power_inertial: np.ndarray  # d E_k/dt = q' M q'' (constant ANCF mass matrix) [W]
    power_elastic: np.ndarray  # remainder P_total - P_aero - P_inertial: elastic + numerical dissipation [W]
    kinetic_energy: np.ndarray  # E_k [J]
    tip_shortening: np.ndarray  # spanwise displacement of the tip LE point along the LE axis [m]
    wall_time_s: float

    @property
    def q(self) -> np.ndarray:
        """Columns [phi, theta, eta] [rad] (rom's first three coordinates; the plate has no twist DOFs)."""
        return np.column_stack([self.phi, self.theta, self.pitch])

    @property
    def tip_pitch(self) -> np.ndarray:
        """eta + tip twist [rad]."""
        return self.pitch + self.tip_twist

    @property
    def analysed(self) -> slice:
        """Samples of the analysed (last) cycle, both ends included."""
        return analysed_cycle(self.case.solver)

    def metrics(self) -> CycleMetrics:
        return cycle_metrics(self)


@dataclass(frozen=True)
class RecordedStates:
    """The states of every recorded step of a run (:attr:`DynamicModel.recorded`, set by :meth:`DynamicModel.run`):
    the root body's [phi, theta, eta] with rates and accelerations (n, 3) [rad, rad/s, rad/s^2], and the plate's
    nodal coordinates (total), velocities and accelerations (n, 3 n_nodes, 3) [m, m/s, m/s^2] in
    :class:`reference.plate_strips.PlateMap` order (the values at a material point are W @ Q for its weights W);
    the state of step k is the converged state of t_k = t[k] (what the recorded loads are computed from)."""

    t: np.ndarray  # [s]
    frame: np.ndarray
    frame_t: np.ndarray
    frame_tt: np.ndarray
    Q: np.ndarray
    Q_t: np.ndarray
    Q_tt: np.ndarray


# --------------------------------------------------------------------------------------------------
# the model
# --------------------------------------------------------------------------------------------------
class DynamicModel:
    """The Exudyn system of one case (built in __init__, run by :meth:`run`)."""

    def __init__(self, case: Case, settings: DynamicSettings | None = None):
        # Exudyn's AddObject turns a Ctrl-C during the build into its own error, which a caller catching "reference
        # failed" would swallow: the build, like the solve, keeps it a KeyboardInterrupt
        with foreign_call():
            self._build(case, settings)

    def _build(self, case: Case, settings: DynamicSettings | None):
        import exudyn as exu
        import exudyn.itemInterface as eii

        if not isinstance(case, Case):
            raise ParameterError(f"simulate_reference: case must be a rom.params.Case, got {case!r}")
        if case.model.prescribed_pitch is not None:
            raise ParameterError("the reference does not support a prescribed pitch (ModelParams.prescribed_pitch)")
        check_rectangular(case.wing)
        if case.solver.steady != "transient":
            raise ParameterError(f"the reference runs the paper's transient cycles only: SolverSettings.steady must be "
                                 f"'transient', got {case.solver.steady!r}")
        t_grid = time_grid(case)  # the sweep and heave laws finite at every step, before Exudyn calls them
        check_prescribed_motion(case, t_grid, prescribed_motion(case, t_grid))
        self.settings = settings = settings or DynamicSettings()
        if not isinstance(settings, DynamicSettings):
            raise ParameterError(f"settings must be a DynamicSettings, got {settings!r}")
        self.case = case
        self.exu = exu
        w, kin = case.wing, case.kinematics
        R, c = w.span, w.chord
        self.SC = exu.SystemContainer()
        self.mbs = mbs = self.SC.AddSystem()

        # initial frame state (rom's start)
        phi0, phid0, _ = (float(v) for v in kin.sweep(0.0))
        th0, thd0, _ = (float(v) for v in kin.heave(0.0))
        RA0, om0 = frame_A(phi0, th0, phid0, thd0)

        # root body: [phi, theta, eta]
        self.J_frame = settings.frame_inertia_ratio * w.areal_density * c**3 * R / 3.0
        self.nFrame = mbs.AddNode(eii.NodeGenericODE2(
            numberOfODE2Coordinates=3, referenceCoordinates=[0.0] * 3, initialCoordinates=[phi0, th0, 0.0],
            initialCoordinates_t=[phid0, thd0, 0.0]))
        self.oFrame = mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[self.nFrame],
                                                          massMatrix=np.eye(3) * self.J_frame))
        nGround = mbs.AddNode(eii.NodePointGround())
        mGround = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=nGround, coordinate=0))
        mPhi, mTheta, mEta = (mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=self.nFrame, coordinate=i))
                              for i in range(3))
        sweep, sweep_t = _angle_and_rate(kin.sweep)
        heave, heave_t = _angle_and_rate(kin.heave)
        self.oSweep = mbs.AddObject(eii.CoordinateConstraint(
            markerNumbers=[mGround, mPhi],
            offsetUserFunction=lambda mbs_, t, item, off: sweep(t),
            offsetUserFunction_t=lambda mbs_, t, item, off: sweep_t(t)))
        self.oHeave = mbs.AddObject(eii.CoordinateConstraint(
            markerNumbers=[mGround, mTheta],
            offsetUserFunction=lambda mbs_, t, item, off: heave(t),
            offsetUserFunction_t=lambda mbs_, t, item, off: heave_t(t)))
        self.oPitchSpring = mbs.AddObject(eii.CoordinateSpringDamper(markerNumbers=[mGround, mEta],
                                                                     stiffness=w.root_stiffness))

        # plate (reference.plate), at the start's frame position and rigid-frame velocity
        self.plate = plate = build_plate(mbs, w, settings.mesh)
        self.pmap = pmap = PlateMap(plate)
        self.plate_nodes = pmap.nodes
        for n in self.plate_nodes:
            ref = np.array(mbs.GetNodeParameter(n, "referenceCoordinates"), float).reshape(3, 3)
            cur = ref @ RA0.T  # rows r, r_x, r_s rotated by R_A(0)
            mbs.SetNodeParameter(n, "initialCoordinates", (cur - ref).ravel().tolist())
            mbs.SetNodeParameter(n, "initialVelocities", np.cross(om0, cur).ravel().tolist())

        # aerodynamic loads: a generic object on the plate nodes whose mass matrix (the added mass) is set before
        # each step, and whose force (all but the added mass) is its force user function (implicit coupling) or
        # its forceVector, set before each step (lagged)
        self._implicit = settings.load_coupling == "implicit"
        self.nq = nq = 9 * pmap.n_nodes
        self._M_add = exu.MatrixContainer()
        self._M_add.SetWithSparseMatrixCSR(nq, nq, np.zeros((0, 3)), useDenseMatrix=False)
        self._zero = exu.MatrixContainer()
        self._zero.SetWithSparseMatrixCSR(nq, nq, np.zeros((0, 3)), useDenseMatrix=False)
        # a zero Jacobian (the loads' state derivatives are left out, module docstring), which spares Exudyn a
        # numerical differentiation over all plate coordinates (~20 ms per Jacobian on 8x4)
        extra = {"forceUserFunction": self._force_function} if self._implicit else {}
        self.oLoads = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=list(self.plate_nodes), massMatrix=self._M_add, stiffnessMatrix=self._zero,
            forceVector=np.zeros(nq), jacobianUserFunction=lambda mbs_, t, item, q, q_t, f, f_t: self._zero,
            **extra))
        # the attachment (reference.attachment): the node constraints of the root chord and LE nodes as one
        # constraint between the root node and the constrained nodes' coordinates, which a generic object without
        # matrices (no terms in the equations of motion) carries for the constraint's marker (a marker on all
        # the plate's coordinates would make Exudyn set up its identity Jacobian, 405 x 405 on 8x4, at every call)
        con_nodes = [(int(node), NodeConstraint(i == 0, j == 0, z=-j * plate.ds))
                     for (i, j), node in np.ndenumerate(plate.nodes) if i == 0 or j == 0]
        self._constraints = [(k, con) for k, (_, con) in enumerate(con_nodes)]
        self.attachment = att = PlateAttachment(self._constraints, len(con_nodes))
        n_con = 9 * len(con_nodes)
        no_mass = exu.MatrixContainer()
        no_mass.SetWithSparseMatrixCSR(n_con, n_con, np.zeros((0, 3)), useDenseMatrix=False)
        self.oCarrier = oCarrier = mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[n for n, _ in con_nodes],
                                                                       massMatrix=no_mass))
        mFrame = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=self.nFrame))
        mPlate = mbs.AddMarker(eii.MarkerObjectODE2Coordinates(objectNumber=oCarrier))
        mbs.AddObject(eii.ObjectConnectorCoordinateVector(
            markerNumbers=[mFrame, mPlate], scalingMarker0=np.zeros((att.n, 1)), constraintUserFunction=att.constraint,
            jacobianUserFunction=att.jacobian, visualization={"show": False}))
        self.strips = StripLoads(case, pmap)
        self._zero_force = np.zeros(nq)
        mbs.Assemble()
        self.ltg = np.array([mbs.systemData.GetNodeLTGODE2(n) for n in self.plate_nodes])  # (n_nodes, 9)
        self.ltg_frame = np.array(mbs.systemData.GetNodeLTGODE2(self.nFrame))
        self.q_ref = np.array([mbs.GetNodeParameter(n, "referenceCoordinates") for n in self.plate_nodes])
        self._q_ref3 = self.q_ref.reshape(-1, 3)
        self._q_ref_flat = self.q_ref.ravel().copy()
        self.M_plate = None
        self._trip = None
        self._prev_mass = None  # the added-mass entries of the last step, for the extrapolation
        #: optional callable(exudyn.SimulationSettings), applied last before the solve (diagnostics)
        self.settings_hook = None
        #: the states of every recorded step of the last run (RecordedStates; None before a run)
        self.recorded = None

    # ---- state access -------------------------------------------------------------------------
    def _force_function(self, mbs_, t, item, q, q_t):
        """The load object's force user function (implicit coupling): the strip loads at zero plate accelerations
        (all but the added mass) of the iterate's plate state; q, q_t: the plate nodes' coordinates (displacements
        from the reference) and velocities, node by node."""
        if not self.strips.active:
            return self._zero_force
        n = self.nq
        Q = np.fromiter(q, float, n)  # q, q_t come as lists: fromiter is their quickest conversion
        Q += self._q_ref_flat
        return self.strips.rest_forces(Q.reshape(-1, 3), np.fromiter(q_t, float, n).reshape(-1, 3)).ravel()

    def plate_state(self):
        """Current nodal coordinates (total), velocities, accelerations, each (3 n_nodes, 3)."""
        sd = self.mbs.systemData
        q = np.asarray(sd.GetODE2Coordinates())
        qd = np.asarray(sd.GetODE2Coordinates_t())
        qdd = np.asarray(sd.GetODE2Coordinates_tt())
        shp = (-1, 3)
        return ((q[self.ltg] + self.q_ref).reshape(shp), qd[self.ltg].reshape(shp), qdd[self.ltg].reshape(shp))

    def frame_state(self):
        """Current [phi, theta, eta], their rates and accelerations [rad, rad/s, rad/s^2]."""
        sd, i = self.mbs.systemData, self.ltg_frame
        return (np.asarray(sd.GetODE2Coordinates())[i], np.asarray(sd.GetODE2Coordinates_t())[i],
                np.asarray(sd.GetODE2Coordinates_tt())[i])

    def _plate_mass_matrix(self):
        exu = self.exu
        solver = exu.MainSolverStatic()
        ss = exu.SimulationSettings()
        ss.staticSolver.verboseMode = 0
        ss.solution.file.write = False
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        solver.InitializeSolver(self.mbs, ss)
        solver.ComputeMassMatrix(self.mbs)
        from scipy.sparse import csr_matrix

        M = np.asarray(solver.GetSystemMassMatrix())
        idx = self.ltg.ravel()
        return csr_matrix(M[np.ix_(idx, idx)])

    def set_loads(self, Q, Qd, extrapolate=False):
        """The load object's added-mass matrix and (lagged coupling) force vector, from the state (Q, Qd); with
        ``extrapolate``, the added mass 2 M_a(Q, Qd) - M_a(previous call's state) (at the step's end, to O(h^2))."""
        if not self.strips.active:
            return
        if self._trip is None:  # the added mass's possibly nonzero entries (fixed pattern; the others are exact
            # zeros at every state, StripLoads.added_mass_pattern): [row, col, value] triplets, values per step
            fr, fc = self.strips.added_mass_triplets()
            self._trip = np.column_stack([fr, fc, np.zeros(fr.size)]).astype(float)
            self._trip_values = np.zeros(fr.size)
        if self._implicit:  # the force vector is the force user function's: the added mass alone
            self.strips.added_mass_values(Q, self._trip_values)
        else:
            Q_rest = self.strips.split_sparse(Q, Qd, self._trip_values)
        if extrapolate:
            prev, self._prev_mass = self._prev_mass, self._trip_values.copy()
            if prev is not None:  # linear in time through t_{n-1}, t_n to t_{n+1} = t_n + h (equal steps)
                self._trip_values *= 2.0
                self._trip_values -= prev
        self._trip[:, 2] = self._trip_values
        if not self._implicit:
            self.mbs.SetObjectParameter(self.oLoads, "forceVector", Q_rest.ravel())
        mc = self.exu.MatrixContainer()
        mc.SetWithSparseMatrixCSR(self.nq, self.nq, self._trip, useDenseMatrix=False)
        self._M_add = mc
        self.mbs.SetObjectParameter(self.oLoads, "massMatrix", mc)

    # ---- run ----------------------------------------------------------------------------------
    def run(self, progress=None) -> ReferenceResult:
        """Integrate the case's cycles with generalised-alpha; progress(text) is called once per cycle."""
        exu, mbs, case, s = self.exu, self.mbs, self.case, self.settings
        t_start = time.perf_counter()
        sol = case.solver
        T = case.kinematics.period
        nsteps = sol.cycles * sol.steps_per_cycle
        h = T / sol.steps_per_cycle
        if self.M_plate is None:
            self.M_plate = self._plate_mass_matrix()
        Mp = self.M_plate
        pm = self.pmap
        W_tip_le = pm.dense([case.wing.span], [0.0])
        W_tip_te = pm.dense([case.wing.span], [-case.wing.chord])
        rec = {k: np.zeros(nsteps + 1) for k in ("t", "phi", "theta", "eta", "phid", "thd", "etad", "phidd",
                                                  "thdd", "etadd", "lam_phi", "lam_th")}
        states = np.zeros((3, nsteps + 1) + (3 * pm.n_nodes, 3))  # plate Q, Q', Q'' of every recorded step
        k_step = [0]

        sd, ltg, ltg_frame, q_ref = mbs.systemData, self.ltg, self.ltg_frame, self.q_ref

        def record(k, t):
            """Store the state of step k (read once: :meth:`plate_state` and :meth:`frame_state` in one); the loads,
            energies and powers follow after the run (:func:`_derived`). Returns the plate's Q, Q'."""
            q, qd, qdd = (np.asarray(v) for v in (sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(),
                                                   sd.GetODE2Coordinates_tt()))
            states[0, k] = (q[ltg] + q_ref).reshape(-1, 3)
            states[1, k] = qd[ltg].reshape(-1, 3)
            states[2, k] = qdd[ltg].reshape(-1, 3)
            rec["t"][k] = t
            rec["phi"][k], rec["theta"][k], rec["eta"][k] = q[ltg_frame]
            rec["phid"][k], rec["thd"][k], rec["etad"][k] = qd[ltg_frame]
            rec["phidd"][k], rec["thdd"][k], rec["etadd"][k] = qdd[ltg_frame]
            rec["lam_phi"][k] = float(mbs.GetObjectOutput(self.oSweep, exu.OutputVariableType.Force))
            rec["lam_th"][k] = float(mbs.GetObjectOutput(self.oHeave, exu.OutputVariableType.Force))
            return states[0, k], states[1, k]

        def pre_step(mbs_, t):
            k = k_step[0]
            Q, Qd = record(k, k * h) if k <= nsteps else self.plate_state()[:2]
            self.set_loads(Q, Qd, extrapolate=self._implicit)
            # the system mass matrix (plate + added mass) once per step, here, instead of at every Newton
            # residual (reuseConstantMassMatrix below): the added mass is constant over the step, so this is exact
            mbs_.sys["dynamicSolver"].ComputeMassMatrix(mbs_)
            k_step[0] += 1
            if progress is not None and k > 0 and k % sol.steps_per_cycle == 0:
                progress(f"  cycle {k // sol.steps_per_cycle}/{sol.cycles} done, t = {k * h:.4g} s, "
                         f"eta = {math.degrees(rec['eta'][k]):+.1f} deg, wall {time.perf_counter() - t_start:.1f} s")
            return True

        # loads of the initial state (before Exudyn computes the initial accelerations, with the added mass)
        self._prev_mass = None
        self.set_loads(*self.plate_state()[:2])

        mbs.SetPreStepUserFunction(pre_step)
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.numberOfSteps = nsteps
        ti.endTime = nsteps * h
        ti.verboseMode = 0
        ti.generalizedAlpha.spectralRadius = s.spectral_radius
        ti.generalizedAlpha.computeInitialAccelerations = True
        ti.newton.useModifiedNewton = True
        jac = s.jacobian_every_step
        ti.newton.modifiedNewtonJacUpdatePerStep = bool(case.wing.young_modulus > STIFF_PLATE_E if jac is None else jac)
        ti.newton.relativeTolerance = s.tolerance_for(case)
        ti.newton.maxIterations = s.newton_max_iterations
        ti.adaptiveStep = False
        ti.reuseConstantMassMatrix = True  # the added mass changes every step: recomputed in pre_step
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        # the Jacobian's sparsity pattern hardly changes (fixed mesh, constraints and added-mass pattern): Eigen's
        # pattern analysis is reused (Exudyn redoes it when the number of nonzeros changes or a factorisation fails;
        # the residual decides convergence either way)
        ss.linearSolver.reuseAnalyzedPattern = True
        ss.solution.file.write = False
        ss.solution.file.writeInitialValues = False
        ss.show.computationTime = False
        ss.show.statistics = False
        if self.settings_hook is not None:  # for diagnostics: e.g. verbose output, solver statistics
            self.settings_hook(ss)
        import exudyn.solver as exu_solver

        # the pre-step user function allocates a few numpy arrays every step by design (the strip loads);
        # Exudyn's "large amount of memory allocations" warning about it is expected here, so it is not shown
        threshold = exu_solver.solverCheckMemoryAllocationsThreshold
        exu_solver.solverCheckMemoryAllocationsThreshold = 1 << 62
        # Exudyn's generic "DYNAMIC SOLVER FAILED ... use showHints=True" box (also printed on Ctrl-C) is
        # replaced by the error raised below, which names the step and the hint that fits
        exu.config.printToConsole = False
        try:
            with foreign_call():  # a Ctrl-C inside Exudyn stays a KeyboardInterrupt, never a solver failure
                ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha, storeSolver=True,
                                      showHints=False, showCausingItems=False)
        except Exception as err:  # Exudyn raises a generic error on Newton failure
            raise RuntimeError(f"reference dynamic solve failed at step {k_step[0] - 1} of {nsteps} "
                               f"(t = {(k_step[0] - 1) * h:.6g} s): {err}. Try more steps per cycle, a finer mesh "
                               "or a stiffer wing") from err
        finally:
            exu.config.printToConsole = True
            exu_solver.solverCheckMemoryAllocationsThreshold = threshold
        if not ok or k_step[0] < nsteps:
            raise RuntimeError(f"reference dynamic solve stopped at step {k_step[0] - 1} of {nsteps} "
                               f"(t = {(k_step[0] - 1) * h:.6g} s); try more steps per cycle")
        record(nsteps, nsteps * h)
        if progress is not None:
            progress(f"  cycle {sol.cycles}/{sol.cycles} done, wall {time.perf_counter() - t_start:.1f} s")
        d = self._derived(rec, states, W_tip_le, W_tip_te, Mp)
        self.recorded = RecordedStates(
            t=rec["t"], frame=np.column_stack([rec["phi"], rec["theta"], rec["eta"]]),
            frame_t=np.column_stack([rec["phid"], rec["thd"], rec["etad"]]),
            frame_tt=np.column_stack([rec["phidd"], rec["thdd"], rec["etadd"]]), Q=states[0], Q_t=states[1],
            Q_tt=states[2])
        eta = np.unwrap(rec["eta"])
        ptot = d["tq_phi"] * rec["phid"] + d["tq_th"] * rec["thd"]
        return ReferenceResult(
            case=case, settings=s, t=rec["t"], phi=rec["phi"], theta=rec["theta"], pitch=eta,
            tip_twist=d["twist"], lift=d["lift"], drag=d["drag"], torque_sweep=d["tq_phi"],
            torque_heave=d["tq_th"], power_total=ptot, power_aero=d["p_aero"], power_inertial=d["p_iner"],
            power_elastic=ptot - d["p_aero"] - d["p_iner"], kinetic_energy=d["ek"],
            tip_shortening=d["u_tip"], wall_time_s=time.perf_counter() - t_start)

    def _derived(self, rec, states, W_tip_le, W_tip_te, Mp) -> dict:
        """Loads, drive torques, tip twist and shortening, energies and powers of the recorded steps, from their
        stored states, vectorised over the steps (the exact quasi-steady loads of each recorded state)."""
        Q, Qd, Qdd = states
        n = Q.shape[0]
        lift, drag, p_aero = np.zeros(n), np.zeros(n), np.zeros(n)
        if self.strips.active:
            F, p_aero = self.strips.forces_many_compiled(Q, Qd, Qdd)
            lift, drag = F[:, 2], F[:, 1]
        RA = np.array([frame_A(ph, th)[0] for ph, th in zip(rec["phi"], rec["theta"])])  # (n, 3, 3)
        le, te = (W_tip_le @ Q)[:, 0], (W_tip_te @ Q)[:, 0]  # tip chord's LE and TE points (n, 3)
        dA = np.einsum("nji,nj->ni", RA, le - te)  # tip chord TE -> LE in A components
        psi = np.arctan2(-dA[:, 1], dA[:, 2])
        twist = (psi - rec["eta"] + math.pi) % (2.0 * math.pi) - math.pi
        v, acc = Qd.reshape(n, -1), Qdd.reshape(n, -1)
        J = self.J_frame
        return {
            "lift": lift, "drag": drag, "p_aero": p_aero, "twist": twist,
            "tq_phi": self._torque_sign * rec["lam_phi"] - J * rec["phidd"],
            "tq_th": self._torque_sign * rec["lam_th"] - J * rec["thdd"],
            "p_iner": np.einsum("ni,ni->n", v, (Mp @ acc.T).T) + J * rec["etad"] * rec["etadd"],
            "ek": 0.5 * np.einsum("ni,ni->n", v, (Mp @ v.T).T) + 0.5 * J * rec["etad"] ** 2,
            "u_tip": np.einsum("ni,ni->n", RA[:, :, 0], le) - self.case.wing.span}

    #: sign between the sweep constraint's output force and the drive torque on phi (checked in the tests)
    _torque_sign = -1.0


def _angle_and_rate(law):
    """Scalar angle(t) and rate(t) of a prescribed law (Kinematics.sweep or .heave), for Exudyn's user functions
    (called several times per Newton iteration): a Harmonic law in plain math, any other law through its
    vectorised call."""
    h = getattr(law, "__self__", None)
    harmonic = None
    if h is not None:
        name = law.__name__
        own = h.sweep_law if name == "sweep" else h.heave_law
        if own is None:  # the default harmonic law of Kinematics
            harmonic = (Harmonic(h.sweep_amplitude, h.frequency) if name == "sweep"
                        else Harmonic(h.heave_amplitude, h.frequency * h.heave_harmonic, h.heave_phase))
        elif isinstance(own, Harmonic):
            harmonic = own
    if harmonic is None:
        return (lambda t: float(law(t)[0])), (lambda t: float(law(t)[1]))
    A, w, ph, off = harmonic.amplitude, 2.0 * math.pi * harmonic.frequency, harmonic.phase, harmonic.offset
    return (lambda t: off + A * math.sin(w * t + ph)), (lambda t: A * w * math.cos(w * t + ph))


def simulate_reference(case: Case, mesh=DEFAULT_MESH, settings: DynamicSettings | None = None,
                       progress=None) -> ReferenceResult:
    """Run the reference dynamic model of ``case`` on an ``mesh`` ('NXxNY' or (nx, ny)) plate.

    ``settings`` (DynamicSettings) overrides the mesh if given. progress: None, True (print to stderr) or a
    callable(text) called once per cycle.
    """
    if settings is None:
        settings = DynamicSettings.with_mesh(mesh)
    if progress is True:
        progress = lambda text: print(text, file=sys.stderr, flush=True)  # noqa: E731
    return DynamicModel(case, settings).run(progress=progress)
