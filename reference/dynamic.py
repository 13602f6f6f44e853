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
  z0 = 0 along +x, TE at z0 = -c). Attachment by coordinate-vector constraints with Python constraint/Jacobian
  user functions that act on [phi, theta, eta] and one plate node's total coordinates [r, r_x, r_s] (r_s = dr/ds, s = -z0 from
  LE to TE, as ``reference.plate``; no rotational GenericJoint axes on slope nodes):
  - root chord nodes (x = 0, chord point z0): r = R_A R_x(eta) [0, 0, z0] and r_s = -R_A R_x(eta) e_z (the root
    chord is straight, unstretched and turns with the pitch; its spanwise slope is free: hinged root);
  - leading-edge nodes (z = 0): r and r_x have no component along R_A e_y, R_A e_z (the LE stays on the pitch
    axis, and straight, since the cubic LE interpolant of collinear nodes with collinear slopes is a line;
    spanwise stretch of the LE is free).
  These depend on the coordinates only (no explicit time), so the velocity-level forms are J q_t exactly.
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
  object's mass matrix, so the added mass is implicit (evaluated with the frames of t_n);
* everything else (at zero accelerations) becomes its ``forceVector``, constant over the step.
Why: the added mass is about 0.4 of the plate's mass per chord, and as a point load at its centre of pressure it
is larger than the nodal mass of fine chordwise meshes; explicit (lagged) it made the step blow up within 50 steps.
A load user function evaluated at every Newton iteration would be implicit in the rest too, but its state
dependence would be missing from the Jacobian and it cannot move its point of application (d_0 varies with the
angle of attack, d_2/d_3 switch with the flow direction), which a generalised force vector can.
Lag: the force vector applied over t_n -> t_{n+1} is that of the state at t_n: positions and velocities lag one
step h (0.72 deg of phase at 500 steps per cycle); the added mass has no lag in the accelerations. (A Taylor
prediction to t_{n+1}, ``DynamicSettings.load_predictor``, feeds the accelerations back explicitly through the
predicted velocities and is unstable on 4x2 and finer meshes; off by default.)
The recorded lift, drag and aerodynamic power are the exact quasi-steady loads of each recorded state.

Solver: generalised-alpha (spectral radius 0.8), index-3 constraints, EigenSparse, modified Newton (relative
tolerance 1e-6). The Jacobian (about 30 ms on 8x4, most of a step's cost) of a stiff, fast-turning plate is stale
after one step; measured on 8x4, one cycle of 500 steps: E = 1e10 Pa 14.5 s with a Jacobian every step against
16.6 s with Exudyn's update rule, E = 1e8 the same, E = 1e7 14.1 s against 8.5 s, E = 1e5 14.6 s against 7.3 s;
so ``jacobian_every_step`` defaults to E > 3e8 Pa.

Strip kinematics (reference's own modelling of rom's Eq. 6-9 on a deformable plate)
-----------------------------------------------------------------------------------
For strip j (centre x_j = (j + 1/2) R / n_s in the undeformed plate, width R / n_s): LE point p = r(x_j, 0);
e_x along the LE tangent r_x(x_j, 0); e_z along the chord secant p - r(x_j, -c) from TE to LE, made orthogonal
to e_x; e_y = e_z x e_x. Velocities and accelerations of p come from the velocity and acceleration coordinates
through the same shape functions; omega = 1/2 sum_i e_i x de_i/dt (exact, from the analytic rates of the
normalised vectors); the angular acceleration is the time derivative of omega along the state's rates
(q', q''), by a central directional difference of step 1e-6 T (truncation ~ (omega 1e-6 T)^2, negligible).
This frame gives the angle of attack, the centres of pressure and the reported kinematics. The rate-dependent
parts (rotation, coupling, added mass) read omega and alpha on the chord line from the LE to their own centre of
pressure instead (:class:`StripLoads`): the same for a straight chord, and on a bent chord each part then does
work on the motion it is computed from (symmetric damping and added mass). With the TE secant for all of them
a soft plate (E = 1e5 Pa, 8x4) found a mode of negative effective mass that grew by 30 % per step.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from rom._jit import njit
from rom.aero import strip_loads
from rom.kinematics import sweep_heave_frame
from rom.metrics import CycleMetrics, analysed_cycle, cycle_metrics
from rom.params import Case, ParameterError, _finite, _integer, _positive

from .plate import MeshParams, Plate, build_plate

DEFAULT_MESH = "8x4"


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
    load_predictor: bool = False  # True: loads from the Taylor-predicted state at t_{n+1} (else from t_n);
    #                               unstable on 4x2 and finer meshes (see the module docstring)
    frame_inertia_ratio: float = 1e-6  # inertia of each root angle / the wing's pitch inertia mu c^3 R/3 [-]
    newton_relative_tolerance: float = 1e-6  # Exudyn Newton relative tolerance [-] (1e-8 changed no metric
    #                                          beyond the 6th digit, at twice the time)
    newton_max_iterations: int = 25  # [-]
    jacobian_every_step: bool | None = None  # None: only for E > 3e8 Pa (see the module docstring)

    def __post_init__(self):
        if not isinstance(self.mesh, MeshParams):
            raise ParameterError(f"DynamicSettings.mesh must be a reference.plate.MeshParams, got {self.mesh!r}")
        r = _finite("DynamicSettings", "spectral_radius", self.spectral_radius)
        if not 0.0 <= r <= 1.0:
            raise ParameterError(f"DynamicSettings.spectral_radius must be in [0, 1], got {self.spectral_radius!r}")
        if not isinstance(self.load_predictor, (bool, np.bool_)):
            raise ParameterError(f"DynamicSettings.load_predictor must be True or False, got {self.load_predictor!r}")
        _positive("DynamicSettings", "frame_inertia_ratio", self.frame_inertia_ratio)
        _positive("DynamicSettings", "newton_relative_tolerance", self.newton_relative_tolerance)
        _integer("DynamicSettings", "newton_max_iterations", self.newton_max_iterations, 1)
        if self.jacobian_every_step is not None and not isinstance(self.jacobian_every_step, (bool, np.bool_)):
            raise ParameterError(f"DynamicSettings.jacobian_every_step must be None, True or False, "
                                 f"got {self.jacobian_every_step!r}")

    @classmethod
    def with_mesh(cls, mesh, **kw) -> "DynamicSettings":
        """Settings with a mesh given as 'NXxNY', a pair (nx, ny) or a MeshParams."""
        return cls(mesh=parse_mesh(mesh), **kw)


# --------------------------------------------------------------------------------------------------
# plate geometry: shape functions of ObjectANCFThinPlate and evaluation maps
# --------------------------------------------------------------------------------------------------
def _shape12(xi, eta, sx, sy):
    """The 12 position shape functions of ObjectANCFThinPlate at local (xi, eta) in [-1, 1]^2 (vectorised).

    Per node (order (-1,-1), (1,-1), (1,1), (-1,1)): [position, x-slope * sx, y-slope * sy]; sx, sy are the
    element side lengths (Exudyn's slopesScaling for flat elements). Returns (..., 12). Reference's own
    transcription; checked against Exudyn's ``GetObjectOutputBody(Position)`` in the tests.
    """
    xi = np.asarray(xi, float)
    eta = np.asarray(eta, float)
    Lx1, Lx2, Ly1, Ly2 = 0.5 * (1 - xi), 0.5 * (1 + xi), 0.5 * (1 - eta), 0.5 * (1 + eta)
    hx1, hx2 = 0.25 * (2 - 3 * xi + xi**3), 0.25 * (2 + 3 * xi - xi**3)
    hy1, hy2 = 0.25 * (2 - 3 * eta + eta**3), 0.25 * (2 + 3 * eta - eta**3)
    gx1, gx2 = 0.125 * (1 - xi - xi**2 + xi**3), 0.125 * (-1 - xi + xi**2 + xi**3)
    gy1, gy2 = 0.125 * (1 - eta - eta**2 + eta**3), 0.125 * (-1 - eta + eta**2 + eta**3)
    return np.stack([hx1 * Ly1 + hy1 * Lx1 - Lx1 * Ly1, gx1 * Ly1 * sx, gy1 * Lx1 * sy,
                     hx2 * Ly1 + hy1 * Lx2 - Lx2 * Ly1, gx2 * Ly1 * sx, gy1 * Lx2 * sy,
                     hx2 * Ly2 + hy2 * Lx2 - Lx2 * Ly2, gx2 * Ly2 * sx, gy2 * Lx2 * sy,
                     hx1 * Ly2 + hy2 * Lx1 - Lx1 * Ly2, gx1 * Ly2 * sx, gy2 * Lx1 * sy], axis=-1)


def _shape12_dxi(xi, eta, sx, sy):
    """d/dxi of :func:`_shape12` (vectorised)."""
    xi = np.asarray(xi, float)
    eta = np.asarray(eta, float)
    Ly1, Ly2 = 0.5 * (1 - eta), 0.5 * (1 + eta)
    dL1, dL2 = -0.5 + 0 * xi, 0.5 + 0 * xi
    dhx1, dhx2 = 0.75 * (xi**2 - 1), 0.75 * (1 - xi**2)
    hy1, hy2 = 0.25 * (2 - 3 * eta + eta**3), 0.25 * (2 + 3 * eta - eta**3)
    dgx1, dgx2 = 0.125 * (-1 - 2 * xi + 3 * xi**2), 0.125 * (-1 + 2 * xi + 3 * xi**2)
    gy1, gy2 = 0.125 * (1 - eta - eta**2 + eta**3), 0.125 * (-1 - eta + eta**2 + eta**3)
    return np.stack([dhx1 * Ly1 + hy1 * dL1 - dL1 * Ly1, dgx1 * Ly1 * sx, gy1 * dL1 * sy,
                     dhx2 * Ly1 + hy1 * dL2 - dL2 * Ly1, dgx2 * Ly1 * sx, gy1 * dL2 * sy,
                     dhx2 * Ly2 + hy2 * dL2 - dL2 * Ly2, dgx2 * Ly2 * sx, gy2 * dL2 * sy,
                     dhx1 * Ly2 + hy2 * dL1 - dL1 * Ly2, dgx1 * Ly2 * sx, gy2 * dL1 * sy], axis=-1)


class PlateMap:
    """Linear maps from the plate's nodal coordinates to mid-surface points given by undeformed (x, z0).

    ``reference.plate`` evaluates points one at a time through Exudyn outputs; the loads need, at every step,
    positions, velocities, accelerations and spanwise slopes at all strips and the generalised forces of loads at
    moving points, so this class holds the same interpolation as vectorised shape-function weights (reference's
    own addition to ``reference.plate``; checked against ``Plate.position`` in the tests).
    Nodal coordinates are held as Q of shape (3 n_nodes, 3): row 3 k + a is, for node ``nodes[k]`` (the plate's
    nodes in ``self.nodes`` order), a = 0 position, 1 spanwise slope dr/dx, 2 chordwise slope dr/ds (s = -z0);
    columns xyz. The value at a point is W @ Q for its weight row W.
    """

    def __init__(self, plate: Plate):
        self.plate = plate
        mbs = plate.mbs
        self.R, self.c = plate.wing.span, plate.wing.chord
        self.nx, self.ny = plate.mesh.spanwise, plate.mesh.chordwise
        self.dx, self.ds = plate.dx, plate.ds
        self.nodes = [int(n) for n in plate.nodes.T.ravel()]  # plate node numbers, x fastest
        row = {n: k for k, n in enumerate(self.nodes)}
        self.n_nodes = len(self.nodes)
        self.elem_nodes = np.empty((self.nx, self.ny, 4), dtype=int)  # rows of each element's 4 nodes
        for (i, j), e in np.ndenumerate(plate.elements):
            self.elem_nodes[i, j] = [row[int(n)] for n in mbs.GetObject(int(e))["nodeNumbers"]]

    def locate(self, x, z0):
        """Element node rows (..., 4) and local (xi, eta) of undeformed points (x [m], z0 [m] in [-c, 0]).

        The same element choice and local coordinates as ``Plate.locate``, vectorised.
        """
        x = np.clip(np.asarray(x, float), 0.0, self.R)
        sc = np.clip(-np.asarray(z0, float), 0.0, self.c)
        i = np.minimum((x / self.dx).astype(int), self.nx - 1)
        j = np.minimum((sc / self.ds).astype(int), self.ny - 1)
        xi = 2.0 * (x - i * self.dx) / self.dx - 1.0
        eta = 2.0 * (sc - j * self.ds) / self.ds - 1.0
        return self.elem_nodes[i, j], xi, eta

    def weights(self, x, z0, derivative: str | None = None):
        """Sparse weights of points: (rows (..., 12) into Q, values (..., 12)); derivative None or 'x' (d/dx)."""
        nodes, xi, eta = self.locate(x, z0)
        if derivative is None:
            S = _shape12(xi, eta, self.dx, self.ds)
        elif derivative == "x":
            S = _shape12_dxi(xi, eta, self.dx, self.ds) * (2.0 / self.dx)
        else:
            raise ValueError(f"derivative must be None or 'x', got {derivative!r}")
        rows = (3 * nodes[..., :, None] + np.arange(3)).reshape(nodes.shape[:-1] + (12,))
        return rows, S

    def dense(self, x, z0, derivative: str | None = None) -> np.ndarray:
        """Dense weight matrix (n_points, 3 n_nodes) of points given by 1-D arrays x, z0."""
        rows, S = self.weights(np.atleast_1d(x), np.atleast_1d(z0), derivative)
        W = np.zeros((rows.shape[0], 3 * self.n_nodes))
        for k in range(rows.shape[0]):
            np.add.at(W[k], rows[k], S[k])
        return W

    def matrix(self, x, z0, derivative: str | None = None):
        """The weight matrix of :meth:`dense` as a scipy CSR matrix (products without BLAS threads)."""
        from scipy.sparse import csr_matrix

        return csr_matrix(self.dense(x, z0, derivative))

    def scatter_forces(self, x, z0, forces) -> np.ndarray:
        """Work-consistent generalised forces (3 n_nodes, 3) of point forces (n, 3) [N] at undeformed (x, z0)."""
        rows, S = self.weights(x, z0)
        Q = np.zeros((3 * self.n_nodes, 3))
        np.add.at(Q, rows.ravel(), (S[..., None] * np.asarray(forces)[:, None, :]).reshape(-1, 3))
        return Q


# --------------------------------------------------------------------------------------------------
# strip kinematics on the deformed plate and the strip loads
# --------------------------------------------------------------------------------------------------
@njit
def _strip_frame_kernel(t, td, b, bd, E, om):
    n = t.shape[0]
    for j in range(n):
        # e_x = t/|t| and its rate
        nt = math.sqrt(t[j, 0] ** 2 + t[j, 1] ** 2 + t[j, 2] ** 2)
        ex0, ex1, ex2 = t[j, 0] / nt, t[j, 1] / nt, t[j, 2] / nt
        s = ex0 * td[j, 0] + ex1 * td[j, 1] + ex2 * td[j, 2]
        exd0, exd1, exd2 = (td[j, 0] - ex0 * s) / nt, (td[j, 1] - ex1 * s) / nt, (td[j, 2] - ex2 * s) / nt
        # u = b - (b.e_x) e_x, e_z = u/|u| and their rates
        bx = b[j, 0] * ex0 + b[j, 1] * ex1 + b[j, 2] * ex2
        bxd = bd[j, 0] * ex0 + bd[j, 1] * ex1 + bd[j, 2] * ex2 + b[j, 0] * exd0 + b[j, 1] * exd1 + b[j, 2] * exd2
        u0, u1, u2 = b[j, 0] - bx * ex0, b[j, 1] - bx * ex1, b[j, 2] - bx * ex2
        ud0 = bd[j, 0] - bxd * ex0 - bx * exd0
        ud1 = bd[j, 1] - bxd * ex1 - bx * exd1
        ud2 = bd[j, 2] - bxd * ex2 - bx * exd2
        nu = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        ez0, ez1, ez2 = u0 / nu, u1 / nu, u2 / nu
        s = ez0 * ud0 + ez1 * ud1 + ez2 * ud2
        ezd0, ezd1, ezd2 = (ud0 - ez0 * s) / nu, (ud1 - ez1 * s) / nu, (ud2 - ez2 * s) / nu
        # e_y = e_z x e_x and its rate
        ey0, ey1, ey2 = ez1 * ex2 - ez2 * ex1, ez2 * ex0 - ez0 * ex2, ez0 * ex1 - ez1 * ex0
        eyd0 = ezd1 * ex2 - ezd2 * ex1 + ez1 * exd2 - ez2 * exd1
        eyd1 = ezd2 * ex0 - ezd0 * ex2 + ez2 * exd0 - ez0 * exd2
        eyd2 = ezd0 * ex1 - ezd1 * ex0 + ez0 * exd1 - ez1 * exd0
        # omega = 1/2 sum_i e_i x de_i/dt
        om[j, 0] = 0.5 * ((ex1 * exd2 - ex2 * exd1) + (ey1 * eyd2 - ey2 * eyd1) + (ez1 * ezd2 - ez2 * ezd1))
        om[j, 1] = 0.5 * ((ex2 * exd0 - ex0 * exd2) + (ey2 * eyd0 - ey0 * eyd2) + (ez2 * ezd0 - ez0 * ezd2))
        om[j, 2] = 0.5 * ((ex0 * exd1 - ex1 * exd0) + (ey0 * eyd1 - ey1 * eyd0) + (ez0 * ezd1 - ez1 * ezd0))
        E[j, 0, 0], E[j, 1, 0], E[j, 2, 0] = ex0, ex1, ex2
        E[j, 0, 1], E[j, 1, 1], E[j, 2, 1] = ey0, ey1, ey2
        E[j, 0, 2], E[j, 1, 2], E[j, 2, 2] = ez0, ez1, ez2


def strip_frame(t, td, b, bd):
    """Elastic frames E (n, 3, 3) (columns e_x, e_y, e_z) and angular velocities omega (n, 3) [rad/s].

    t: LE tangent, b: chord secant TE -> LE, with their rates td, bd (arrays (n, 3)). e_x = t/|t|; e_z = the
    part of b normal to e_x, normalised; e_y = e_z x e_x; omega = 1/2 sum_i e_i x de_i/dt (reference's own
    modelling of the elastic frame of Eq. 6 on a deformed plate).
    """
    arrs = [np.ascontiguousarray(np.broadcast_to(np.asarray(v, float), np.shape(t))) for v in (t, td, b, bd)]
    n = arrs[0].shape[0]
    E = np.empty((n, 3, 3))
    om = np.empty((n, 3))
    _strip_frame_kernel(*arrs, E, om)
    return E, om


@dataclass(frozen=True)
class StripState:
    """Strip kinematics in the elastic frames (n_s, 3) each, the frames E (n_s, 3, 3), and LE positions."""

    E: np.ndarray
    p: np.ndarray  # LE point [m]
    v_e: np.ndarray  # [m/s]
    omega_e: np.ndarray  # [rad/s]
    a_e: np.ndarray  # [m/s^2]
    alpha_e: np.ndarray  # [rad/s^2]


class StripLoads:
    """Quasi-steady strip loads on the plate: rom.aero.strip_loads on the plate's strip kinematics.

    Chord lines. The strip frame (e_x along the LE tangent, e_z along the chord secant from the TE to the LE)
    gives the reported strip kinematics, the angle of attack and the centres of pressure d. On a bent chord the
    rate-dependent parts (rotation, coupling, added mass) read the chord's rotation on the line from the LE to
    their own centre of pressure instead (for a straight chord all these lines are the same): each part then
    does work on the motion it is computed from, so its damping and added mass act on the plate as symmetric,
    non-negative matrices. With the TE secant for all parts they were non-symmetric, and a soft plate (E = 1e5 Pa)
    found modes of negative effective mass that grew by 30 % a step.
    :meth:`split` separates the parts linear in the plate's accelerations (the added mass am_I, am_II, whose
    coefficients are read off ``strip_loads`` itself with unit accelerations) into a mass matrix.
    """

    def __init__(self, case: Case, pmap: PlateMap):
        w = case.wing
        self.case, self.pmap = case, pmap
        ns = case.solver.strips
        self.ns = ns
        self.x = (np.arange(ns) + 0.5) * w.span / ns  # strip centres [m], as rom
        self.width = w.span / ns  # [m]
        self.eps = 1e-6 * case.kinematics.period  # [s], directional-difference step of alpha
        self.active = case.fluid.density > 0.0
        zeros = np.zeros(ns)
        self.W_le = pmap.dense(self.x, zeros)
        self.W_tan = pmap.dense(self.x, zeros, derivative="x")
        # added-mass coefficients from strip_loads: F_am_I = c_a a_ye, F_am_II = c_al alpha_xe (Eq. A.7)
        z3 = np.zeros((ns, 3))
        unit_y = np.tile([0.0, 1.0, 0.0], (ns, 1))
        unit_x = np.tile([1.0, 0.0, 0.0], (ns, 1))
        Fa, da = strip_loads(z3, z3, unit_y, z3, w.chord, w.aspect_ratio, max(case.fluid.density, 1.0))
        Fal, dal = strip_loads(z3, z3, z3, unit_x, w.chord, w.aspect_ratio, max(case.fluid.density, 1.0))
        scale = case.fluid.density / max(case.fluid.density, 1.0)
        self.c_a, self.c_al = scale * Fa[:, 4], scale * Fal[:, 5]  # [kg/m], [kg]
        d_fixed = {1: float(dal[0, 1]), 4: float(da[0, 4]), 5: float(dal[0, 5])}
        # chord lines, as fractions of the chord behind the LE: 0 = the TE secant (strip frame), then the
        # centres of pressure of the rate-dependent parts (coupling parts: 1/4 or 3/4, by the flow direction)
        fr = [1.0]
        for f in (d_fixed[1], 0.25, 0.75, d_fixed[4], d_fixed[5]):
            if all(abs(f - g) > 1e-12 for g in fr):
                fr.append(f)
        self.fractions = np.array(fr)
        self.W_b = [self.W_le - pmap.dense(self.x, zeros - f * w.chord) for f in self.fractions]
        self._line_of = {f: i for i, f in enumerate(fr)}
        self._fixed_line = {k: self._line_of[d_fixed[k]] for k in (1, 4, 5)}
        self._fixed_line[0] = 0
        self.S_a = pmap.dense(self.x, -w.chord * da[:, 4])  # load points of am_I, am_II
        self.S_al = pmap.dense(self.x, -w.chord * dal[:, 5])
        nz = lambda *W: np.flatnonzero(np.sum([np.abs(m).sum(axis=0) for m in W], axis=0) > 0)  # noqa: E731
        self._rows = nz(self.S_a, self.S_al)  # node-slots the added-mass loads act on
        self._cols = nz(self.W_le, self.W_tan, self.W_b[self._fixed_line[5]])  # node-slots they read
        r, c = self._rows, self._cols
        self._blocks = (self.W_le[:, c], self.W_tan[:, c], self.W_b[self._fixed_line[5]][:, c], self.S_a[:, r],
                        self.S_al[:, r])
        from scipy.sparse import csr_matrix

        self.W_le, self.W_tan = csr_matrix(self.W_le), csr_matrix(self.W_tan)
        self.W_b = [csr_matrix(W) for W in self.W_b]

    # ---- kinematics ---------------------------------------------------------------------------
    def _line(self, i, Q, Qd, Qdd):
        """Frames, omega and alpha (alpha's velocity part only if Qdd is None) of chord line i."""
        W = self.W_b[i]
        t, td, b, bd = self.W_tan @ Q, self.W_tan @ Qd, W @ Q, W @ Qd
        E, om = strip_frame(t, td, b, bd)
        tdd, bdd = (0.0, 0.0) if Qdd is None else (self.W_tan @ Qdd, W @ Qdd)
        e = self.eps
        _, om_p = strip_frame(t + e * td, td + e * tdd, b + e * bd, bd + e * bdd)
        _, om_m = strip_frame(t - e * td, td - e * tdd, b - e * bd, bd - e * bdd)
        return E, om, (om_p - om_m) / (2.0 * e), (t, b)

    @staticmethod
    def _state(E, p, pd, pdd, om, al) -> StripState:
        Et = np.transpose(E, (0, 2, 1))
        loc = lambda v: np.einsum("nij,nj->ni", Et, v)  # noqa: E731
        return StripState(E=E, p=p, v_e=loc(pd), omega_e=loc(om), a_e=loc(pdd), alpha_e=loc(al))

    def kinematics(self, Q, Qd, Qdd, line: int = 0) -> StripState:
        """Strip kinematics (strip frame: line 0, the TE secant) from nodal coordinates, velocities and
        accelerations, each (3 n_nodes, 3)."""
        E, om, al, _ = self._line(line, Q, Qd, Qdd)
        return self._state(E, self.W_le @ Q, self.W_le @ Qd, self.W_le @ Qdd, om, al)

    def _strip_loads(self, st: StripState):
        w, f = self.case.wing, self.case.fluid
        if not self.active:
            return np.zeros((self.ns, 6)), np.full((self.ns, 6), 0.5)
        return strip_loads(st.v_e, st.omega_e, st.a_e, st.alpha_e, w.chord, w.aspect_ratio, f.density)

    def loads(self, Q, Qd, Qdd):
        """Loads of a state: F (n_s, 6) [N/m], d (n_s, 6) [chords], force directions e_y (n_s, 6, 3), strip state.

        Qdd None: accelerations zero and alpha's velocity part only (the rest of :meth:`split`).
        """
        p, pd = self.W_le @ Q, self.W_le @ Qd
        pdd = np.zeros_like(p) if Qdd is None else self.W_le @ Qdd
        lines = [self._line(i, Q, Qd, Qdd) for i in range(len(self.fractions))]
        states = [self._state(E, p, pd, pdd, om, al) for E, om, al, _ in lines]
        res = [self._strip_loads(st) for st in states]
        F0, d = res[0]
        F = np.empty_like(F0)
        ey = np.empty((self.ns, 6, 3))
        for k in range(6):
            if k in self._fixed_line:
                li = np.full(self.ns, self._fixed_line[k])
            else:  # coupling parts: the line through their own centre of pressure (1/4 or 3/4)
                li = np.where(d[:, k] < 0.5, self._line_of[0.25], self._line_of[0.75])
            for i in np.unique(li):
                m = li == i
                F[m, k] = res[i][0][m, k]
                ey[m, k] = states[i].E[m, :, 1]
        return F, d, ey, states[0]

    def point_forces(self, F, d, ey):
        """Each strip part's force (n_s * 6, 3) [N] along its e_y and its undeformed application point (x, z0)."""
        forces = (F[:, :, None] * self.width) * ey
        xs = np.repeat(self.x, F.shape[1])
        zs = -self.case.wing.chord * np.clip(d, 0.0, 1.0).ravel()
        return forces.reshape(-1, 3), xs, zs

    def generalised(self, Q, Qd, Qdd):
        """Generalised forces (3 n_nodes, 3), total force (3,) [N] and strip state (line 0) of one state."""
        F, d, ey, st = self.loads(Q, Qd, Qdd)
        forces, xs, zs = self.point_forces(F, d, ey)
        return self.pmap.scatter_forces(xs, zs, forces), forces.sum(axis=0), st

    def split(self, Q, Qd):
        """Loads of a state split into a force vector and an added-mass matrix (reference's own modelling).

        Returns (Q_rest (3 n_nodes, 3), rows, cols, M_block): the generalised forces at zero accelerations (all
        but the acceleration-proportional parts of am_I and am_II; alpha's velocity part stays in), and the
        block M_block (3 len(rows) x 3 len(cols); flat index 3 node-slot + xyz) of the matrix M_a with
        Q_am = -M_a q'' on the plate coordinates, exact for the frames of the given state.
        """
        F, d, ey, _ = self.loads(Q, Qd, None)
        forces, xs, zs = self.point_forces(F, d, ey)
        Q_rest = self.pmap.scatter_forces(xs, zs, forces)
        if not self.active:
            return Q_rest, self._rows, self._cols, None
        la, lal = self._fixed_line[4], self._fixed_line[5]
        Ea = self._line(la, Q, Qd, None)[0]
        Eal, _, _, (t, b) = self._line(lal, Q, Qd, None)
        ey_a, ex_al, ey_al = Ea[:, :, 1], Eal[:, :, 0], Eal[:, :, 1]
        # omega is linear in the rates (td, bd): omega = A td + B bd, so alpha_x's acceleration part is
        # e_x . (A tdd + B bdd)
        z = np.zeros_like(t)
        A = np.empty((self.ns, 3, 3))
        B = np.empty((self.ns, 3, 3))
        for k in range(3):
            u = z.copy()
            u[:, k] = 1.0
            A[:, :, k] = strip_frame(t, u, b, z)[1]
            B[:, :, k] = strip_frame(t, z, b, u)[1]
        gA = np.einsum("ni,nij->nj", ex_al, A)
        gB = np.einsum("ni,nij->nj", ex_al, B)
        r, c, w = self._rows, self._cols, self.width
        Wle, Wtan, Wb, Sa, Sal = self._blocks
        H = (Wle[:, :, None] * ey_a[:, None, :]).reshape(self.ns, -1)  # a_ye = H q''
        G = (Wtan[:, :, None] * gA[:, None, :] + Wb[:, :, None] * gB[:, None, :]).reshape(self.ns, -1)
        Ua = (Sa[:, :, None] * ey_a[:, None, :]).reshape(self.ns, -1)
        Ual = (Sal[:, :, None] * ey_al[:, None, :]).reshape(self.ns, -1)
        M_block = -(np.einsum("ni,nj->ij", Ua, (w * self.c_a)[:, None] * H)
                    + np.einsum("ni,nj->ij", Ual, (w * self.c_al)[:, None] * G))
        return Q_rest, r, c, M_block


# --------------------------------------------------------------------------------------------------
# rigid-frame helpers
# --------------------------------------------------------------------------------------------------
def frame_A(phi, theta, phid=0.0, thetad=0.0):
    """R_A = R_phi R_theta (Eq. 1) and the frame's angular velocity in inertial components [rad/s] (Eq. 8),
    from :func:`rom.kinematics.sweep_heave_frame`."""
    R_A, Om_A, _, _ = sweep_heave_frame(float(phi), float(theta), float(phid), float(thetad), 0.0, 0.0)
    return R_A, R_A @ Om_A


# --------------------------------------------------------------------------------------------------
# constraints of the plate attachment (user functions of ObjectConnectorCoordinateVector)
# --------------------------------------------------------------------------------------------------
@njit
def _node_constraint_kernel(q, root, z, n_le, le0, g, J):
    """g and dg/dq of :class:`_NodeConstraint` (see there) for q = [phi, theta, eta, r, r_x, r_s]."""
    phi, theta, eta = q[0], q[1], q[2]
    cp, sp, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    RA = np.array([[cp * ct, -sp, cp * st], [sp * ct, cp, sp * st], [-st, 0.0, ct]])
    dRp = np.array([[-sp * ct, -cp, -sp * st], [cp * ct, -sp, cp * st], [0.0, 0.0, 0.0]])
    dRt = np.array([[-cp * st, 0.0, cp * ct], [-sp * st, 0.0, sp * ct], [-ct, 0.0, -st]])
    ce, se = math.cos(eta), math.sin(eta)
    for i in range(g.shape[0]):
        for j in range(12):
            J[i, j] = 0.0
    k = 0
    if root:
        for part in range(2):
            col = 3 if part == 0 else 9
            if part == 0:
                tg = (0.0, -se * z, ce * z)
                dtg = (0.0, -ce * z, -se * z)
            else:  # r_s = dr/ds = -dr/dz0 of the root chord turned by eta
                tg = (0.0, se, -ce)
                dtg = (0.0, ce, se)
            for a in range(3):
                v = 0.0
                vp = 0.0
                vt = 0.0
                for m in range(3):
                    v += RA[m, a] * q[col + m]
                    vp += dRp[m, a] * q[col + m]
                    vt += dRt[m, a] * q[col + m]
                    J[k, col + m] = RA[m, a]
                g[k] = v - tg[a]
                J[k, 0] = vp
                J[k, 1] = vt
                J[k, 2] = -dtg[a]
                k += 1
    for li in range(n_le):
        col = le0 + 3 * li
        for a in (1, 2):
            v = 0.0
            vp = 0.0
            vt = 0.0
            for m in range(3):
                v += RA[m, a] * q[col + m]
                vp += dRp[m, a] * q[col + m]
                vt += dRt[m, a] * q[col + m]
                J[k, col + m] = RA[m, a]
            g[k] = v
            J[k, 0] = vp
            J[k, 1] = vt
            k += 1


class _NodeConstraint:
    """Constraint equations on q = [phi, theta, eta, r(3), r_x(3), r_s(3)] of one plate node (total coordinates;
    r_s = dr/ds is the chordwise slope from LE to TE, s = -z0, reference [0, 0, -1]).

    root (x = 0, chord point z0): R_A^T r - R_x(eta) [0,0,z0] = 0 and R_A^T r_s + R_x(eta) e_z = 0;
    le (z0 = 0): (R_A^T r)_{y,z} = 0 (except at the root, where the root equations already hold it) and
    (R_A^T r_x)_{y,z} = 0. Reference's own modelling.
    """

    def __init__(self, root: bool, le: bool, z: float):
        self.root, self.le, self.z = bool(root), bool(le), float(z)
        self.le_vectors = ((6,) if root else (3, 6)) if le else ()
        self.n = (6 if root else 0) + 2 * len(self.le_vectors)
        self._n_le = len(self.le_vectors)
        self._le0 = self.le_vectors[0] if self.le_vectors else 0
        self._g = np.empty(self.n)
        self._J = np.empty((self.n, 12))

    def _parts(self, q):
        g, J = np.empty(self.n), np.empty((self.n, 12))
        _node_constraint_kernel(np.asarray(q, float), self.root, self.z, self._n_le, self._le0, g, J)
        return g, J

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        _node_constraint_kernel(np.asarray(q, float), self.root, self.z, self._n_le, self._le0, self._g, self._J)
        return self._J @ np.asarray(q_t) if velocityLevel else self._g.copy()

    def jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        _node_constraint_kernel(np.asarray(q, float), self.root, self.z, self._n_le, self._le0, self._g, self._J)
        return self._J.copy()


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


# --------------------------------------------------------------------------------------------------
# the model
# --------------------------------------------------------------------------------------------------
class DynamicModel:
    """The Exudyn system of one case (built in __init__, run by :meth:`run`)."""

    def __init__(self, case: Case, settings: DynamicSettings | None = None):
        import exudyn as exu
        import exudyn.itemInterface as eii

        if not isinstance(case, Case):
            raise ParameterError(f"simulate_reference: case must be a rom.params.Case, got {case!r}")
        if case.model.prescribed_pitch is not None:
            raise ParameterError("the reference does not support a prescribed pitch (ModelParams.prescribed_pitch)")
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
        self.oSweep = mbs.AddObject(eii.CoordinateConstraint(
            markerNumbers=[mGround, mPhi],
            offsetUserFunction=lambda mbs_, t, item, off: float(kin.sweep(t)[0]),
            offsetUserFunction_t=lambda mbs_, t, item, off: float(kin.sweep(t)[1])))
        self.oHeave = mbs.AddObject(eii.CoordinateConstraint(
            markerNumbers=[mGround, mTheta],
            offsetUserFunction=lambda mbs_, t, item, off: float(kin.heave(t)[0]),
            offsetUserFunction_t=lambda mbs_, t, item, off: float(kin.heave(t)[1])))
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
        mFrame = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=self.nFrame))
        self._constraints = []
        for (i, j), node in np.ndenumerate(plate.nodes):
            root, le = i == 0, j == 0
            if root or le:
                con = _NodeConstraint(root, le, z=-j * plate.ds)
                mNode = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=int(node)))
                mbs.AddObject(eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[mFrame, mNode], scalingMarker0=np.zeros((con.n, 1)),
                    constraintUserFunction=con.constraint, jacobianUserFunction=con.jacobian,
                    visualization={"show": False}))
                self._constraints.append(con)

        # aerodynamic loads: a generic object on the plate nodes whose forceVector (all but the added mass) and
        # mass matrix (the added mass) are set before each step
        self.nq = nq = 9 * pmap.n_nodes
        self._M_add = exu.MatrixContainer()
        self._M_add.SetWithSparseMatrixCSR(nq, nq, np.zeros((0, 3)), useDenseMatrix=False)
        self._zero = exu.MatrixContainer()
        self._zero.SetWithSparseMatrixCSR(nq, nq, np.zeros((0, 3)), useDenseMatrix=False)
        # the loads do not depend on the state within a step: a zero Jacobian, which spares Exudyn a numerical
        # differentiation over all plate coordinates (~20 ms per Jacobian on 8x4)
        self.oLoads = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=list(self.plate_nodes), massMatrix=self._M_add, stiffnessMatrix=self._zero,
            forceVector=np.zeros(nq), jacobianUserFunction=lambda mbs_, t, item, q, q_t, f, f_t: self._zero))
        self.strips = StripLoads(case, pmap)
        mbs.Assemble()
        self.ltg = np.array([mbs.systemData.GetNodeLTGODE2(n) for n in self.plate_nodes])  # (n_nodes, 9)
        self.ltg_frame = np.array(mbs.systemData.GetNodeLTGODE2(self.nFrame))
        self.q_ref = np.array([mbs.GetNodeParameter(n, "referenceCoordinates") for n in self.plate_nodes])
        self.M_plate = None
        #: optional callable(exudyn.SimulationSettings), applied last before the solve (diagnostics)
        self.settings_hook = None

    # ---- state access -------------------------------------------------------------------------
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

    def set_loads(self, Q, Qd):
        """Aerodynamic force vector and added-mass matrix of the load object, from the state (Q, Qd)."""
        if not self.strips.active:
            return
        Q_rest, rows, cols, Mb = self.strips.split(Q, Qd)
        self.mbs.SetObjectParameter(self.oLoads, "forceVector", Q_rest.ravel())
        mc = self.exu.MatrixContainer()
        if Mb is None:
            trip = np.zeros((0, 3))
        else:
            fr = (3 * rows[:, None] + np.arange(3)).ravel()
            fc = (3 * cols[:, None] + np.arange(3)).ravel()
            i, j = np.nonzero(Mb)
            trip = np.column_stack([fr[i], fc[j], Mb[i, j]])
        mc.SetWithSparseMatrixCSR(self.nq, self.nq, trip, useDenseMatrix=False)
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
        rec = {k: np.zeros(nsteps + 1) for k in ("t", "phi", "theta", "eta", "twist", "lift", "drag", "tq_phi",
                                                  "tq_th", "p_aero", "p_iner", "ek", "u_tip", "phid", "thd")}
        k_step = [0]

        def record(k, t):
            Q, Qd, Qdd = self.plate_state()
            fq, fqd, fqdd = self.frame_state()
            if self.strips.active:
                Qg, Ftot, _ = self.strips.generalised(Q, Qd, Qdd)
            else:
                Qg, Ftot = np.zeros_like(Q), np.zeros(3)
            phi, th, eta = fq
            RA = frame_A(phi, th)[0]
            d = RA.T @ (W_tip_le @ Q - W_tip_te @ Q).ravel()  # tip chord TE -> LE in A components
            psi = math.atan2(-d[1], d[2])
            twist = (psi - eta + math.pi) % (2.0 * math.pi) - math.pi
            vdot = Qd.ravel()
            lam_phi = float(mbs.GetObjectOutput(self.oSweep, exu.OutputVariableType.Force))
            lam_th = float(mbs.GetObjectOutput(self.oHeave, exu.OutputVariableType.Force))
            rec["t"][k] = t
            rec["phi"][k], rec["theta"][k], rec["eta"][k] = phi, th, eta
            rec["phid"][k], rec["thd"][k] = fqd[0], fqd[1]
            rec["twist"][k] = twist
            rec["lift"][k], rec["drag"][k] = Ftot[2], Ftot[1]
            rec["tq_phi"][k] = self._torque_sign * lam_phi - self.J_frame * fqdd[0]
            rec["tq_th"][k] = self._torque_sign * lam_th - self.J_frame * fqdd[1]
            rec["p_aero"][k] = -float(Qg.ravel() @ vdot)
            rec["p_iner"][k] = float(vdot @ (Mp @ Qdd.ravel())) + self.J_frame * float(fqd[2] * fqdd[2])
            rec["ek"][k] = 0.5 * float(vdot @ (Mp @ vdot)) + 0.5 * self.J_frame * float(fqd[2] ** 2)
            rec["u_tip"][k] = float((RA.T @ (W_tip_le @ Q).ravel())[0] - case.wing.span)

        def apply_loads():
            Q, Qd, Qdd = self.plate_state()
            if s.load_predictor:
                Q, Qd = Q + h * Qd + 0.5 * h * h * Qdd, Qd + h * Qdd
            self.set_loads(Q, Qd)

        def pre_step(mbs_, t):
            k = k_step[0]
            if k <= nsteps:
                record(k, k * h)
            apply_loads()
            k_step[0] += 1
            if progress is not None and k > 0 and k % sol.steps_per_cycle == 0:
                progress(f"  cycle {k // sol.steps_per_cycle}/{sol.cycles} done, t = {k * h:.4g} s, "
                         f"eta = {math.degrees(rec['eta'][k]):+.1f} deg, wall {time.perf_counter() - t_start:.1f} s")
            return True

        # loads of the initial state (before Exudyn computes the initial accelerations, with the added mass)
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
        ti.newton.modifiedNewtonJacUpdatePerStep = bool(case.wing.young_modulus > 3e8 if jac is None else jac)
        ti.newton.relativeTolerance = s.newton_relative_tolerance
        ti.newton.maxIterations = s.newton_max_iterations
        ti.adaptiveStep = False
        ti.reuseConstantMassMatrix = False  # the added mass changes every step
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        ss.solution.file.write = False
        ss.solution.file.writeInitialValues = False
        ss.show.computationTime = False
        ss.show.statistics = False
        if self.settings_hook is not None:  # for diagnostics: e.g. verbose output, solver statistics
            self.settings_hook(ss)
        try:
            ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except Exception as err:  # Exudyn raises a generic error on Newton failure
            raise RuntimeError(f"reference dynamic solve failed at step {k_step[0] - 1} of {nsteps} "
                               f"(t = {(k_step[0] - 1) * h:.6g} s): {err}") from err
        if not ok or k_step[0] < nsteps:
            raise RuntimeError(f"reference dynamic solve stopped at step {k_step[0] - 1} of {nsteps} "
                               f"(t = {(k_step[0] - 1) * h:.6g} s); try more steps per cycle")
        record(nsteps, nsteps * h)
        if progress is not None:
            progress(f"  cycle {sol.cycles}/{sol.cycles} done, wall {time.perf_counter() - t_start:.1f} s")
        eta = np.unwrap(rec["eta"])
        ptot = rec["tq_phi"] * rec["phid"] + rec["tq_th"] * rec["thd"]
        return ReferenceResult(
            case=case, settings=s, t=rec["t"], phi=rec["phi"], theta=rec["theta"], pitch=eta,
            tip_twist=rec["twist"], lift=rec["lift"], drag=rec["drag"], torque_sweep=rec["tq_phi"],
            torque_heave=rec["tq_th"], power_total=ptot, power_aero=rec["p_aero"], power_inertial=rec["p_iner"],
            power_elastic=ptot - rec["p_aero"] - rec["p_iner"], kinetic_energy=rec["ek"],
            tip_shortening=rec["u_tip"], wall_time_s=time.perf_counter() - t_start)

    #: sign between the sweep constraint's output force and the drive torque on phi (checked in the tests)
    _torque_sign = -1.0


def simulate_reference(case: Case, mesh=DEFAULT_MESH, settings: DynamicSettings | None = None,
                       progress=None) -> ReferenceResult:
    """Run the reference dynamic model of ``case`` on an ``mesh`` ('NXxNY' or (nx, ny)) plate.

    ``settings`` (DynamicSettings) overrides the mesh if given. progress: None, True (print to stderr) or a
    callable(text) called once per cycle.
    """
    if case.solver.steady != "transient":
        raise ParameterError(f"simulate_reference: SolverSettings.steady must be 'transient' for the reference "
                             f"(it runs the paper's transient cycles), got {case.solver.steady!r}")
    if settings is None:
        settings = DynamicSettings.with_mesh(mesh)
    if progress is True:
        progress = lambda text: print(text, file=sys.stderr, flush=True)  # noqa: E731
    return DynamicModel(case, settings).run(progress=progress)
