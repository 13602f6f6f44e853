"""The plate's strip kinematics and strip loads: interpolation maps of the ANCF plate, the strip frames on the
deformed plate, and :func:`rom.aero.strip_loads` applied to them, split into a force vector and an added-mass
matrix (used by :mod:`reference.dynamic`; the reference's own modelling of rom's Eq. 6-9 on a deformable plate).

Strip kinematics
----------------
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
from dataclasses import dataclass

import numpy as np

from rom.aero import force_coefficient_slope, qs_terms, strip_loads
from rom.jit import njit, njit_inline
from rom.params import Case
from rom.span import strip_rule

from .plate import Plate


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
        Q = np.zeros((3 * self.n_nodes, 3))
        x, z0 = (np.ascontiguousarray(np.ravel(v), dtype=float) for v in (x, z0))
        _scatter_kernel(self.elem_nodes, self.dx, self.ds, self.R, self.c, x, z0,
                        np.ascontiguousarray(forces, dtype=float).reshape(-1, 3), Q)
        return Q


@njit_inline
def _point_shape(elem_nodes, dx, ds, R, c, x, z0, S):
    """:meth:`PlateMap.locate` and :func:`_shape12` of one undeformed point (x, z0) into S (12,); returns the
    element's (i, j)."""
    nx, ny = elem_nodes.shape[0], elem_nodes.shape[1]
    xp = min(max(x, 0.0), R)
    sc = min(max(-z0, 0.0), c)
    i = min(int(xp / dx), nx - 1)
    j = min(int(sc / ds), ny - 1)
    xi = 2.0 * (xp - i * dx) / dx - 1.0
    eta = 2.0 * (sc - j * ds) / ds - 1.0
    Lx1, Lx2, Ly1, Ly2 = 0.5 * (1 - xi), 0.5 * (1 + xi), 0.5 * (1 - eta), 0.5 * (1 + eta)
    hx1, hx2 = 0.25 * (2 - 3 * xi + xi**3), 0.25 * (2 + 3 * xi - xi**3)
    hy1, hy2 = 0.25 * (2 - 3 * eta + eta**3), 0.25 * (2 + 3 * eta - eta**3)
    gx1, gx2 = 0.125 * (1 - xi - xi**2 + xi**3), 0.125 * (-1 - xi + xi**2 + xi**3)
    gy1, gy2 = 0.125 * (1 - eta - eta**2 + eta**3), 0.125 * (-1 - eta + eta**2 + eta**3)
    S[0], S[1], S[2] = hx1 * Ly1 + hy1 * Lx1 - Lx1 * Ly1, gx1 * Ly1 * dx, gy1 * Lx1 * ds
    S[3], S[4], S[5] = hx2 * Ly1 + hy1 * Lx2 - Lx2 * Ly1, gx2 * Ly1 * dx, gy1 * Lx2 * ds
    S[6], S[7], S[8] = hx2 * Ly2 + hy2 * Lx2 - Lx2 * Ly2, gx2 * Ly2 * dx, gy2 * Lx2 * ds
    S[9], S[10], S[11] = hx1 * Ly2 + hy2 * Lx1 - Lx1 * Ly2, gx1 * Ly2 * dx, gy2 * Lx1 * ds
    return i, j


@njit_inline
def _add_point_force(elem_nodes, i, j, S, f0, f1, f2, Q):
    """Q += S^T f: the work-consistent nodal forces of a point force f = (f0, f1, f2) [N] in element (i, j) with
    the point's shape functions S (12,)."""
    for a in range(4):
        r = 3 * elem_nodes[i, j, a]
        for slot in range(3):
            w = S[3 * a + slot]
            Q[r + slot, 0] += w * f0
            Q[r + slot, 1] += w * f1
            Q[r + slot, 2] += w * f2


@njit
def _scatter_kernel(elem_nodes, dx, ds, R, c, x, z0, forces, Q):
    """Q += S^T f for point forces f at undeformed (x, z0): :meth:`PlateMap.locate` and :func:`_shape12` per point,
    compiled (the reference's pre-step scatters ~300 load points every step)."""
    S = np.empty(12)
    for p in range(x.shape[0]):
        i, j = _point_shape(elem_nodes, dx, ds, R, c, x[p], z0[p], S)
        _add_point_force(elem_nodes, i, j, S, forces[p, 0], forces[p, 1], forces[p, 2], Q)


@njit
def _point_power_kernel(elem_nodes, dx, ds, R, c, x, z0, forces, state, Qd, out):
    """out[state[p]] += f_p . v(x_p, z0_p) with v = S Qd[state[p]] (the power of point forces on their points'
    velocities; the same shape functions as :func:`_scatter_kernel`, so it equals Q_aero . q')."""
    S = np.empty(12)
    for p in range(x.shape[0]):
        i, j = _point_shape(elem_nodes, dx, ds, R, c, x[p], z0[p], S)
        s = state[p]
        acc = 0.0
        for a in range(4):
            r = 3 * elem_nodes[i, j, a]
            for slot in range(3):
                w = S[3 * a + slot]
                for col in range(3):
                    acc += w * Qd[s, r + slot, col] * forces[p, col]
        out[s] += acc


# --------------------------------------------------------------------------------------------------
# strip kinematics on the deformed plate and the strip loads
# --------------------------------------------------------------------------------------------------
@njit_inline
def _frame_one(t0, t1, t2, td0, td1, td2, b0, b1, b2, bd0, bd1, bd2, E, om):
    """One strip's frame E (3, 3) (columns e_x, e_y, e_z) and omega (3,) from t, t', b, b' (see :func:`strip_frame`)."""
    # e_x = t/|t| and its rate
    nt = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    ex0, ex1, ex2 = t0 / nt, t1 / nt, t2 / nt
    s = ex0 * td0 + ex1 * td1 + ex2 * td2
    exd0, exd1, exd2 = (td0 - ex0 * s) / nt, (td1 - ex1 * s) / nt, (td2 - ex2 * s) / nt
    # u = b - (b.e_x) e_x, e_z = u/|u| and their rates
    bx = b0 * ex0 + b1 * ex1 + b2 * ex2
    bxd = bd0 * ex0 + bd1 * ex1 + bd2 * ex2 + b0 * exd0 + b1 * exd1 + b2 * exd2
    u0, u1, u2 = b0 - bx * ex0, b1 - bx * ex1, b2 - bx * ex2
    ud0 = bd0 - bxd * ex0 - bx * exd0
    ud1 = bd1 - bxd * ex1 - bx * exd1
    ud2 = bd2 - bxd * ex2 - bx * exd2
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
    om[0] = 0.5 * ((ex1 * exd2 - ex2 * exd1) + (ey1 * eyd2 - ey2 * eyd1) + (ez1 * ezd2 - ez2 * ezd1))
    om[1] = 0.5 * ((ex2 * exd0 - ex0 * exd2) + (ey2 * eyd0 - ey0 * eyd2) + (ez2 * ezd0 - ez0 * ezd2))
    om[2] = 0.5 * ((ex0 * exd1 - ex1 * exd0) + (ey0 * eyd1 - ey1 * eyd0) + (ez0 * ezd1 - ez1 * ezd0))
    E[0, 0], E[1, 0], E[2, 0] = ex0, ex1, ex2
    E[0, 1], E[1, 1], E[2, 1] = ey0, ey1, ey2
    E[0, 2], E[1, 2], E[2, 2] = ez0, ez1, ez2


@njit
def _strip_frame_kernel(t, td, b, bd, E, om):
    for j in range(t.shape[0]):
        _frame_one(t[j, 0], t[j, 1], t[j, 2], td[j, 0], td[j, 1], td[j, 2], b[j, 0], b[j, 1], b[j, 2],
                   bd[j, 0], bd[j, 1], bd[j, 2], E[j], om[j])


def strip_frame(t, td, b, bd):
    """Elastic frames E (n, 3, 3) (columns e_x, e_y, e_z) and angular velocities omega (n, 3) [rad/s].

    t: LE tangent, b: chord secant TE -> LE, with their rates td, bd (arrays (n, 3)). e_x = t/|t|; e_z = the
    part of b normal to e_x, normalised; e_y = e_z x e_x; omega = 1/2 sum_i e_i x de_i/dt (reference's own
    modelling of the elastic frame of Eq. 6 on a deformed plate).
    """
    shape = np.shape(t)
    arrs = [v if isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == shape and v.flags.c_contiguous
            else np.ascontiguousarray(np.broadcast_to(np.asarray(v, float), shape)) for v in (t, td, b, bd)]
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
    non-negative matrices. With the TE secant for all parts they are non-symmetric, and a soft plate (E = 1e5 Pa)
    finds modes of negative effective mass that grow by 30 % a step.
    :meth:`split` separates the parts linear in the plate's accelerations (the added mass am_I, am_II, whose
    coefficients are read off ``strip_loads`` itself with unit accelerations) into a mass matrix.
    """

    def __init__(self, case: Case, pmap: PlateMap):
        w = case.wing
        self.case, self.pmap = case, pmap
        ns = case.solver.strips
        self.ns = ns
        self.x, widths = strip_rule(w.span, ns)  # strip centres [m], as rom's (rom.span)
        self.width = float(widths[0])  # [m], the same for every strip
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
        self.W_B = csr_matrix(np.vstack(self.W_b))  # all lines' secant weights, line-major
        self.W_b = [csr_matrix(W) for W in self.W_b]

    # ---- kinematics ---------------------------------------------------------------------------
    def _lines(self, Q, Qd, Qdd):
        """Frames (L, n_s, 3, 3), omega and alpha (L, n_s, 3) of all L chord lines at once (alpha's velocity
        part only if Qdd is None), and the tangent and secants (t (n_s, 3), b (L, n_s, 3)).

        One call of the frame kernel for every line and both directional-difference states (the lines share
        the LE tangent; their secants are one stacked sparse product).
        """
        L, ns = len(self.fractions), self.ns
        t, td = self.W_tan @ Q, self.W_tan @ Qd
        b, bd = self.W_B @ Q, self.W_B @ Qd
        tdd, bdd = (np.zeros_like(t), np.zeros_like(b)) if Qdd is None else (self.W_tan @ Qdd, self.W_B @ Qdd)
        e = self.eps
        T = np.tile(t, (L, 1))
        Td, Tdd = np.tile(td, (L, 1)), np.tile(tdd, (L, 1))
        E, om = strip_frame(np.concatenate([T, T + e * Td, T - e * Td]),
                            np.concatenate([Td, Td + e * Tdd, Td - e * Tdd]),
                            np.concatenate([b, b + e * bd, b - e * bd]),
                            np.concatenate([bd, bd + e * bdd, bd - e * bdd]))
        n = L * ns
        al = (om[n:2 * n] - om[2 * n:]) / (2.0 * e)
        return (E[:n].reshape(L, ns, 3, 3), om[:n].reshape(L, ns, 3), al.reshape(L, ns, 3), t,
                b.reshape(L, ns, 3))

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

    def _loads_all_lines(self, Q, Qd, Qdd):
        """:meth:`loads` and, besides, the frames of all lines and the tangent and secants (for :meth:`split`)."""
        w, f = self.case.wing, self.case.fluid
        L, ns = len(self.fractions), self.ns
        p, pd = self.W_le @ Q, self.W_le @ Qd
        pdd = np.zeros_like(p) if Qdd is None else self.W_le @ Qdd
        E, om, al, t, b = self._lines(Q, Qd, Qdd)
        # every line's kinematics in its own frame (rows: line-major), then the loads of all lines in one call
        loc = lambda v: np.einsum("lnji,lnj->lni", E, v).reshape(L * ns, 3)  # noqa: E731
        loc1 = lambda v: np.einsum("lnji,nj->lni", E, v).reshape(L * ns, 3)  # noqa: E731  (the same v on every line)
        v_e, om_e, a_e, al_e = loc1(pd), loc(om), loc1(pdd), loc(al)
        if self.active:
            F_all, d_all = strip_loads(v_e, om_e, a_e, al_e, w.chord, w.aspect_ratio, f.density)
        else:
            F_all, d_all = np.zeros((L * ns, 6)), np.full((L * ns, 6), 0.5)
        F_all, d_all = F_all.reshape(L, ns, 6), d_all.reshape(L, ns, 6)
        d = d_all[0]
        F = np.empty((ns, 6))
        ey = np.empty((ns, 6, 3))
        j = np.arange(ns)
        for k in range(6):
            if k in self._fixed_line:
                li = np.full(ns, self._fixed_line[k])
            else:  # coupling parts: the line through their own centre of pressure (1/4 or 3/4)
                li = np.where(d[:, k] < 0.5, self._line_of[0.25], self._line_of[0.75])
            F[:, k] = F_all[li, j, k]
            ey[:, k] = E[li, j, :, 1]
        st = StripState(E=E[0], p=p, v_e=v_e[:ns], omega_e=om_e[:ns], a_e=a_e[:ns], alpha_e=al_e[:ns])
        return F, d, ey, st, E, t, b

    def loads(self, Q, Qd, Qdd):
        """Loads of a state: F (n_s, 6) [N/m], d (n_s, 6) [chords], force directions e_y (n_s, 6, 3), strip state.

        Qdd None: accelerations zero and alpha's velocity part only (the rest of :meth:`split`).
        """
        return self._loads_all_lines(Q, Qd, Qdd)[:4]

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

    def forces_many(self, Q, Qd, Qdd):
        """Total aerodynamic force (S, 3) [N] and aerodynamic power -Q_aero . q' (S,) [W] of S states at once
        (Q, Qd, Qdd: (S, 3 n_nodes, 3)): what :meth:`generalised` gives state by state, vectorised over the
        states (the reference records its loads after the run from the stored states with it).

        The power of the generalised forces is that of the point forces on their points' velocities,
        Q_aero . q' = sum_k f_k . v(x_k, z_k), so the generalised force vectors are never formed.
        """
        w, f = self.case.wing, self.case.fluid
        S, L, ns = Q.shape[0], len(self.fractions), self.ns
        if not self.active:
            return np.zeros((S, 3)), np.zeros(S)
        dense = self._dense_maps()
        Wle, Wtan, WB = dense
        p, pd, pdd = Wle @ Q, Wle @ Qd, Wle @ Qdd  # (S, ns, 3)
        t, td, tdd = (np.repeat((Wtan @ X)[:, None], L, axis=1) for X in (Q, Qd, Qdd))  # (S, L, ns, 3)
        b, bd, bdd = ((WB @ X).reshape(S, L, ns, 3) for X in (Q, Qd, Qdd))
        e = self.eps
        flat = lambda *v: np.concatenate([x.reshape(-1, 3) for x in v])  # noqa: E731
        E, om = strip_frame(flat(t, t + e * td, t - e * td), flat(td, td + e * tdd, td - e * tdd),
                            flat(b, b + e * bd, b - e * bd), flat(bd, bd + e * bdd, bd - e * bdd))
        n = S * L * ns
        al = ((om[n:2 * n] - om[2 * n:]) / (2.0 * e)).reshape(S, L, ns, 3)
        E, om = E[:n].reshape(S, L, ns, 3, 3), om[:n].reshape(S, L, ns, 3)
        loc = lambda v: np.einsum("slnji,slnj->slni", E, v).reshape(-1, 3)  # noqa: E731
        rep = lambda v: np.broadcast_to(v[:, None], (S, L, ns, 3))  # noqa: E731
        F_all, d_all = strip_loads(loc(rep(pd)), loc(om), loc(rep(pdd)), loc(al), w.chord, w.aspect_ratio,
                                   f.density)
        F_all, d_all = F_all.reshape(S, L, ns, 6), d_all.reshape(S, L, ns, 6)
        d = d_all[:, 0]  # (S, ns, 6)
        F = np.empty((S, ns, 6))
        ey = np.empty((S, ns, 6, 3))
        si, j = np.arange(S)[:, None], np.arange(ns)[None, :]
        for k in range(6):
            if k in self._fixed_line:
                li = np.full((S, ns), self._fixed_line[k])
            else:  # coupling parts: the line through their own centre of pressure (1/4 or 3/4)
                li = np.where(d[:, :, k] < 0.5, self._line_of[0.25], self._line_of[0.75])
            F[:, :, k] = F_all[si, li, j, k]
            ey[:, :, k] = E[si, li, j, :, 1]
        forces = (F[..., None] * self.width) * ey  # (S, ns, 6, 3), as point_forces
        xs = np.broadcast_to(np.repeat(self.x, 6)[None], (S, ns * 6)).ravel()
        zs = -w.chord * np.clip(d, 0.0, 1.0).ravel()
        state = np.repeat(np.arange(S), ns * 6)
        power = np.zeros(S)
        pm = self.pmap
        _point_power_kernel(pm.elem_nodes, pm.dx, pm.ds, pm.R, pm.c, np.ascontiguousarray(xs),
                            np.ascontiguousarray(zs), np.ascontiguousarray(forces.reshape(-1, 3)), state,
                            np.ascontiguousarray(Qd, dtype=float), power)
        power = -power
        return forces.sum(axis=(1, 2)), power

    def forces_many_compiled(self, Q, Qd, Qdd):
        """:meth:`forces_many` by one compiled kernel over the states (the same numbers to round-off; checked in
        the tests): the reference's recorded loads of every step, where the vectorised numpy path's temporaries
        (S x lines x strips x 3 x 3) cost more than the loads."""
        S = Q.shape[0]
        force, power = np.zeros((S, 3)), np.zeros(S)
        if not self.active:
            return force, power
        a = self._rest_kernel_args()
        X = [np.ascontiguousarray(v, dtype=float) for v in (Q, Qd, Qdd)]
        _totals_kernel(*a[:9], *X, *a[9:], force, power)
        return force, power

    def _dense_maps(self):
        if getattr(self, "_dense", None) is None:
            self._dense = (self.W_le.toarray(), self.W_tan.toarray(), self.W_B.toarray())
        return self._dense

    def added_mass_pattern(self) -> np.ndarray:
        """Boolean mask of the entries of :meth:`split`'s M_block that can be nonzero: node-slot pairs (row, col)
        that share a strip (a load point's shape function times a read point's one), each a full 3 x 3 block.
        The other entries are exact zeros for every state (sums of products with a zero factor)."""
        Wle, Wtan, Wb, Sa, Sal = (np.abs(X) > 0 for X in self._blocks)
        slots = (Sa.T.astype(float) @ Wle + Sal.T.astype(float) @ (Wtan | Wb)) > 0
        return np.kron(slots, np.ones((3, 3), bool)).astype(bool)

    def _split_parts(self, Q, Qd):
        """Q_rest and the state-dependent factors of the added-mass block (see :meth:`split`)."""
        F, d, ey, _, E, t, b_all = self._loads_all_lines(Q, Qd, None)
        Q_rest = self._generalised(F, d, ey)
        if not self.active:
            return Q_rest, None
        la, lal = self._fixed_line[4], self._fixed_line[5]
        ey_a, ex_al, ey_al = E[la, :, :, 1], E[lal, :, :, 0], E[lal, :, :, 1]
        b = b_all[lal]
        # omega is linear in the rates (td, bd): omega = A td + B bd, so alpha_x's acceleration part is
        # e_x . (A tdd + B bdd); the six unit-rate columns of A and B in one call of the frame kernel
        ns = self.ns
        z = np.zeros((3 * ns, 3))
        U = np.zeros((3 * ns, 3))
        for k in range(3):
            U[k * ns:(k + 1) * ns, k] = 1.0
        T, Bm = np.tile(t, (6, 1)), np.tile(b, (6, 1))
        om = strip_frame(T, np.concatenate([U, z]), Bm, np.concatenate([z, U]))[1].reshape(2, 3, ns, 3)
        A = np.transpose(om[0], (1, 2, 0))  # A[n, :, k] = omega for unit td_k
        B = np.transpose(om[1], (1, 2, 0))
        gA = np.einsum("ni,nij->nj", ex_al, A)
        gB = np.einsum("ni,nij->nj", ex_al, B)
        return Q_rest, (ey_a, ey_al, gA, gB)

    def rest_forces(self, Q, Qd):
        """Q_rest of :meth:`split` alone (3 n_nodes, 3): the generalised forces at zero plate accelerations.

        The same numbers as ``_generalised(*_loads_all_lines(Q, Qd, None)[:3])`` (to round-off; checked in the
        tests), by one compiled kernel: the implicit coupling calls this at every Newton residual, where the
        numpy path's small-array overhead (~0.3 ms) would be most of the call.
        """
        out = np.zeros((3 * self.pmap.n_nodes, 3))
        if not self.active:
            return out
        a = self._rest_kernel_args()
        _rest_forces_kernel(*a[:9], np.ascontiguousarray(Q, dtype=float), np.ascontiguousarray(Qd, dtype=float),
                            *a[9:], out)
        return out

    def _rest_kernel_args(self):
        """The constant arguments of :func:`_rest_forces_kernel` and :func:`_totals_kernel` (made once)."""
        if getattr(self, "_kernel_args", None) is None:
            csr = lambda M: (M.indptr.astype(np.int64), M.indices.astype(np.int64), M.data.astype(float))  # noqa: E731
            part_line = np.array([self._fixed_line.get(k, -1) for k in range(6)], np.int64)
            w, pm = self.case.wing, self.pmap  # pm.c is the wing's chord
            self._kernel_args = (*csr(self.W_tan), *csr(self.W_le), *csr(self.W_B), len(self.fractions), self.eps,
                                 force_coefficient_slope(float(w.aspect_ratio)),
                                 float(self.case.fluid.density), self.width, self.x, part_line,
                                 self._line_of[0.25], self._line_of[0.75], pm.elem_nodes, pm.dx, pm.ds, pm.R, pm.c)
        return self._kernel_args

    def _generalised(self, F, d, ey):
        """Work-consistent generalised forces (3 n_nodes, 3) of the strip load parts F, d, ey."""
        forces, xs, zs = self.point_forces(F, d, ey)
        return self.pmap.scatter_forces(xs, zs, forces)

    def split(self, Q, Qd):
        """Loads of a state split into a force vector and an added-mass matrix (reference's own modelling).

        Returns (Q_rest (3 n_nodes, 3), rows, cols, M_block): the generalised forces at zero accelerations (all
        but the acceleration-proportional parts of am_I and am_II; alpha's velocity part stays in), and the
        block M_block (3 len(rows) x 3 len(cols); flat index 3 node-slot + xyz) of the matrix M_a with
        Q_am = -M_a q'' on the plate coordinates, exact for the frames of the given state:
        M_a = -(Ua^T diag(w c_a) H + Ual^T diag(w c_al) G) with a_ye = H q'', alpha_xe's acceleration part G q''
        and the load points' virtual displacements Ua, Ual along e_y.
        """
        Q_rest, parts = self._split_parts(Q, Qd)
        if parts is None:
            return Q_rest, self._rows, self._cols, None
        ey_a, ey_al, gA, gB = parts
        r, c, w = self._rows, self._cols, self.width
        Wle, Wtan, Wb, Sa, Sal = self._blocks
        H = (Wle[:, :, None] * ey_a[:, None, :]).reshape(self.ns, -1)  # a_ye = H q''
        G = (Wtan[:, :, None] * gA[:, None, :] + Wb[:, :, None] * gB[:, None, :]).reshape(self.ns, -1)
        Ua = (Sa[:, :, None] * ey_a[:, None, :]).reshape(self.ns, -1)
        Ual = (Sal[:, :, None] * ey_al[:, None, :]).reshape(self.ns, -1)
        M_block = -(Ua.T @ ((w * self.c_a)[:, None] * H) + Ual.T @ ((w * self.c_al)[:, None] * G))
        return Q_rest, r, c, M_block

    def added_mass_triplets(self):
        """Flat plate indices (rows, cols) of the entries of M_a that can be nonzero (:meth:`added_mass_pattern`),
        in the order of the values of :meth:`split_sparse`: node-slot pairs, each as 9 entries (a, b) row-major."""
        if getattr(self, "_sparse", None) is None:
            slots = self.added_mass_pattern()[::3, ::3]  # node-slot pairs
            pos = np.full(slots.shape, -1, np.int64)
            pr, pc = np.nonzero(slots)
            pos[pr, pc] = 9 * np.arange(pr.size)
            a, b = np.divmod(np.arange(9), 3)
            fr = (3 * self._rows[pr][:, None] + a).ravel()
            fc = (3 * self._cols[pc][:, None] + b).ravel()
            Wle, Wtan, Wb, Sa, Sal = self._blocks
            nz = lambda M: [np.flatnonzero(row) for row in M]  # noqa: E731
            csr = lambda lists: (np.cumsum([0] + [len(x) for x in lists]).astype(np.int64),  # noqa: E731
                                 np.concatenate(lists).astype(np.int64))
            self._sparse = (fr, fc, pos, csr(nz(Sa)), csr(nz(Sal)), csr(nz(Wle)),
                            csr(nz(np.abs(Wtan) + np.abs(Wb))))
        return self._sparse[0], self._sparse[1]

    def added_mass_values(self, Q, values):
        """The entries of :meth:`split_sparse`'s M_a alone into ``values`` (no force vector): the added mass depends
        on the positions only (the frames of the am_I and am_II lines and omega's unit-rate columns), so Q is all
        it reads. The same numbers as :meth:`split_sparse`'s ``values`` (to round-off; checked in the tests), by
        compiled kernels: the implicit coupling's pre-step needs these and nothing else."""
        values[:] = 0.0
        if not self.active:
            return
        self.added_mass_triplets()
        if getattr(self, "_am_args", None) is None:
            csr = lambda M: (M.indptr.astype(np.int64), M.indices.astype(np.int64), M.data.astype(float))  # noqa: E731
            Wle, Wtan, Wb, Sa, Sal = self._blocks
            _, _, pos, (ra_p, ra_i), (ral_p, ral_i), (ca_p, ca_i), (cal_p, cal_i) = self._sparse
            ns = self.ns
            self._am_args = ((*csr(self.W_tan), *csr(self.W_B), self._fixed_line[4] * ns, self._fixed_line[5] * ns),
                             (self.width * self.c_a, self.width * self.c_al),
                             (Sa, Sal, Wle, Wtan, Wb, ra_p, ra_i, ral_p, ral_i, ca_p, ca_i, cal_p, cal_i, pos),
                             tuple(np.empty((self.ns, 3)) for _ in range(4)))
        frames, coef, pattern, (ey_a, ey_al, gA, gB) = self._am_args
        _added_mass_frames_kernel(*frames, np.ascontiguousarray(Q, dtype=float), ey_a, ey_al, gA, gB)
        _added_mass_kernel(*coef, ey_a, ey_al, gA, gB, *pattern, values)

    def split_sparse(self, Q, Qd, values):
        """:meth:`split` with M_a written as its possibly nonzero entries into ``values`` (in the order of
        :meth:`added_mass_triplets`; the same numbers as M_block, summed in another order) by a compiled kernel
        that visits, strip by strip, only the node slots the strip touches. Returns Q_rest, or (if the loads are
        inactive) Q_rest with ``values`` zeroed."""
        Q_rest, parts = self._split_parts(Q, Qd)
        values[:] = 0.0
        if parts is None:
            return Q_rest
        self.added_mass_triplets()
        _, _, pos, (ra_p, ra_i), (ral_p, ral_i), (ca_p, ca_i), (cal_p, cal_i) = self._sparse
        Wle, Wtan, Wb, Sa, Sal = self._blocks
        ey_a, ey_al, gA, gB = parts
        _added_mass_kernel(self.width * self.c_a, self.width * self.c_al, ey_a, ey_al, gA, gB, Sa, Sal, Wle,
                           Wtan, Wb, ra_p, ra_i, ral_p, ral_i, ca_p, ca_i, cal_p, cal_i, pos, values)
        return Q_rest


@njit
def _added_mass_kernel(wca, wcal, ey_a, ey_al, gA, gB, Sa, Sal, Wle, Wtan, Wb, ra_p, ra_i, ral_p, ral_i, ca_p,
                       ca_i, cal_p, cal_i, pos, out):
    """out[pos[r, c] + 3 a + b] += M_a entries of every strip n (see StripLoads.split):
    am_I  -w c_a[n]  Sa[n, r]  ey_a[n, a]  Wle[n, c] ey_a[n, b],
    am_II -w c_al[n] Sal[n, r] ey_al[n, a] (Wtan[n, c] gA[n, b] + Wb[n, c] gB[n, b]);
    the loops run over the strip's nonzero slots only (CSR lists), which is exact: the others add zeros."""
    for n in range(ey_a.shape[0]):
        for i in range(ra_p[n], ra_p[n + 1]):
            r = ra_i[i]
            fr = -wca[n] * Sa[n, r]
            for j in range(ca_p[n], ca_p[n + 1]):
                c = ca_i[j]
                f = fr * Wle[n, c]
                k = pos[r, c]
                for a in range(3):
                    fa = f * ey_a[n, a]
                    for b in range(3):
                        out[k + 3 * a + b] += fa * ey_a[n, b]
        for i in range(ral_p[n], ral_p[n + 1]):
            r = ral_i[i]
            fr = -wcal[n] * Sal[n, r]
            for j in range(cal_p[n], cal_p[n + 1]):
                c = cal_i[j]
                wt, wb = Wtan[n, c], Wb[n, c]
                k = pos[r, c]
                for a in range(3):
                    fa = fr * ey_al[n, a]
                    for b in range(3):
                        out[k + 3 * a + b] += fa * (wt * gA[n, b] + wb * gB[n, b])


@njit
def _added_mass_frames_kernel(tp, ti, tv, bp, bi, bv, row_a, row_al, Q, ey_a, ey_al, gA, gB):
    """The state-dependent factors of the added mass (StripLoads._split_parts), strip by strip: e_y of the am_I
    line's frame (secant rows row_a + j of W_B), e_y of the am_II line's frame, and e_x . A, e_x . B on the am_II
    line, where omega = A t' + B b' (omega is linear in the rates: A's and B's columns are omega of unit rates)."""
    t, b, z = np.empty(3), np.empty(3), np.zeros(3)
    E = np.empty((3, 3))
    om = np.empty(3)
    u = np.zeros(3)
    for j in range(ey_a.shape[0]):
        _csr_row(tp, ti, tv, j, Q, t)
        _csr_row(bp, bi, bv, row_a + j, Q, b)
        _frame_one(t[0], t[1], t[2], 0.0, 0.0, 0.0, b[0], b[1], b[2], 0.0, 0.0, 0.0, E, om)
        for i in range(3):
            ey_a[j, i] = E[i, 1]
        _csr_row(bp, bi, bv, row_al + j, Q, b)
        for k in range(6):  # unit t'_k (k < 3) or b'_{k-3}
            u[:] = 0.0
            u[k % 3] = 1.0
            td, bd = (u, z) if k < 3 else (z, u)
            _frame_one(t[0], t[1], t[2], td[0], td[1], td[2], b[0], b[1], b[2], bd[0], bd[1], bd[2], E, om)
            g = E[0, 0] * om[0] + E[1, 0] * om[1] + E[2, 0] * om[2]
            if k < 3:
                gA[j, k] = g
            else:
                gB[j, k - 3] = g
        for i in range(3):
            ey_al[j, i] = E[i, 1]


@njit_inline
def _csr_row(ptr, idx, val, row, X, out):
    """out (3,) = W[row] @ X for a CSR matrix W (ptr, idx, val) and X (n, 3)."""
    out[0] = out[1] = out[2] = 0.0
    for k in range(ptr[row], ptr[row + 1]):
        r, w = idx[k], val[k]
        out[0] += w * X[r, 0]
        out[1] += w * X[r, 1]
        out[2] += w * X[r, 2]


@njit
def _rest_forces_kernel(tp, ti, tv, lp, li, lv, bp, bi, bv, Q, Qd, L, eps, K, rho, width, xs, part_line, l25, l75,
                        elem_nodes, dx, ds, R, c, out):
    """out += StripLoads.rest_forces(Q, Qd), strip by strip: on each chord line l the frame and omega of the
    tangent t = W_tan Q and secant b = W_B[l] Q, alpha's velocity part by the directional difference of
    :meth:`StripLoads._lines`, rom.aero's qs_terms (Eq. A.2-A.7) at zero accelerations a_ye, the acceleration
    part of alpha_xe; then each part k from its own line (``part_line[k]``, or the 1/4 or 3/4 line by the line-0
    centre of pressure for the coupling parts) scattered as F_k w e_y at (x_j, -c d_k) (:func:`_scatter_kernel`).
    Only what a scattered part reads is computed (exact: the rest is never read): the lines of parts 0-3 and 5
    (line 0 for the centres of pressure), alpha on part 5's line alone; part 4 (am_I, -pi/4 rho c^2 a_ye, Eq. A.7)
    is zero at zero accelerations, and its scatter would add zeros."""
    ns = xs.shape[0]
    E = np.empty((L, 3, 3))
    Ed = np.empty((3, 3))
    om, omp, omm = np.empty(3), np.empty(3), np.empty(3)
    t, td, pd, b, bd = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    F = np.empty((L, 6))
    d = np.empty((L, 6))
    S = np.empty(12)
    used = np.zeros(L, np.bool_)
    used[0] = used[l25] = used[l75] = True
    for k in (0, 1, 2, 3, 5):
        if part_line[k] >= 0:
            used[part_line[k]] = True
    l_alpha = part_line[5]
    for j in range(ns):
        _csr_row(tp, ti, tv, j, Q, t)
        _csr_row(tp, ti, tv, j, Qd, td)
        _csr_row(lp, li, lv, j, Qd, pd)
        for ln in range(L):
            if not used[ln]:
                continue
            _csr_row(bp, bi, bv, ln * ns + j, Q, b)
            _csr_row(bp, bi, bv, ln * ns + j, Qd, bd)
            _frame_one(t[0], t[1], t[2], td[0], td[1], td[2], b[0], b[1], b[2], bd[0], bd[1], bd[2], E[ln], om)
            alx = 0.0
            if ln == l_alpha:
                _frame_one(t[0] + eps * td[0], t[1] + eps * td[1], t[2] + eps * td[2], td[0], td[1], td[2],
                           b[0] + eps * bd[0], b[1] + eps * bd[1], b[2] + eps * bd[2], bd[0], bd[1], bd[2], Ed, omp)
                _frame_one(t[0] - eps * td[0], t[1] - eps * td[1], t[2] - eps * td[2], td[0], td[1], td[2],
                           b[0] - eps * bd[0], b[1] - eps * bd[1], b[2] - eps * bd[2], bd[0], bd[1], bd[2], Ed, omm)
                for i in range(3):
                    alx += E[ln, i, 0] * (omp[i] - omm[i]) / (2.0 * eps)
            vy = vz = wx = 0.0
            for i in range(3):
                vy += E[ln, i, 1] * pd[i]
                vz += E[ln, i, 2] * pd[i]
                wx += E[ln, i, 0] * om[i]
            qs_terms(vy, vz, wx, 0.0, alx, c, K, rho, F[ln], d[ln])
        for k in range(6):
            if k == 4:
                continue
            ln = part_line[k]
            if ln < 0:
                ln = l25 if d[0, k] < 0.5 else l75
            f = F[ln, k] * width
            dk = min(max(d[0, k], 0.0), 1.0)
            i, jj = _point_shape(elem_nodes, dx, ds, R, c, xs[j], -c * dk, S)
            _add_point_force(elem_nodes, i, jj, S, f * E[ln, 0, 1], f * E[ln, 1, 1], f * E[ln, 2, 1], out)


@njit
def _totals_kernel(tp, ti, tv, lp, li, lv, bp, bi, bv, Q, Qd, Qdd, L, eps, K, rho, width, xs, part_line, l25, l75,
                   elem_nodes, dx, ds, R, c, force, power):
    """force[s] (3,) and power[s] of StripLoads.forces_many for each state s (Q[s], Qd[s], Qdd[s]): per strip,
    the loads of :func:`_rest_forces_kernel` with the accelerations in (a_ye = e_y . p'' on each line, alpha's
    directional difference along (q', q'')), each part's force F_k w e_y summed and its power f . v on the
    velocity v = S q' of its point (x_j, -c d_k); power = -sum (the power given to the air)."""
    ns = xs.shape[0]
    E = np.empty((L, 3, 3))
    Ed = np.empty((3, 3))
    om, omp, omm = np.empty(3), np.empty(3), np.empty(3)
    t, td, tdd, pd, pdd = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    b, bd, bdd = np.empty(3), np.empty(3), np.empty(3)
    F = np.empty((L, 6))
    d = np.empty((L, 6))
    S = np.empty(12)
    for s in range(Q.shape[0]):
        X, Xd, Xdd = Q[s], Qd[s], Qdd[s]
        f0 = f1 = f2 = pw = 0.0
        for j in range(ns):
            _csr_row(tp, ti, tv, j, X, t)
            _csr_row(tp, ti, tv, j, Xd, td)
            _csr_row(tp, ti, tv, j, Xdd, tdd)
            _csr_row(lp, li, lv, j, Xd, pd)
            _csr_row(lp, li, lv, j, Xdd, pdd)
            for ln in range(L):
                _csr_row(bp, bi, bv, ln * ns + j, X, b)
                _csr_row(bp, bi, bv, ln * ns + j, Xd, bd)
                _csr_row(bp, bi, bv, ln * ns + j, Xdd, bdd)
                _frame_one(t[0], t[1], t[2], td[0], td[1], td[2], b[0], b[1], b[2], bd[0], bd[1], bd[2], E[ln], om)
                _frame_one(t[0] + eps * td[0], t[1] + eps * td[1], t[2] + eps * td[2],
                           td[0] + eps * tdd[0], td[1] + eps * tdd[1], td[2] + eps * tdd[2],
                           b[0] + eps * bd[0], b[1] + eps * bd[1], b[2] + eps * bd[2],
                           bd[0] + eps * bdd[0], bd[1] + eps * bdd[1], bd[2] + eps * bdd[2], Ed, omp)
                _frame_one(t[0] - eps * td[0], t[1] - eps * td[1], t[2] - eps * td[2],
                           td[0] - eps * tdd[0], td[1] - eps * tdd[1], td[2] - eps * tdd[2],
                           b[0] - eps * bd[0], b[1] - eps * bd[1], b[2] - eps * bd[2],
                           bd[0] - eps * bdd[0], bd[1] - eps * bdd[1], bd[2] - eps * bdd[2], Ed, omm)
                vy = vz = wx = ay = alx = 0.0
                for i in range(3):
                    vy += E[ln, i, 1] * pd[i]
                    vz += E[ln, i, 2] * pd[i]
                    wx += E[ln, i, 0] * om[i]
                    ay += E[ln, i, 1] * pdd[i]
                    alx += E[ln, i, 0] * (omp[i] - omm[i]) / (2.0 * eps)
                qs_terms(vy, vz, wx, ay, alx, c, K, rho, F[ln], d[ln])
            for k in range(6):
                ln = part_line[k]
                if ln < 0:
                    ln = l25 if d[0, k] < 0.5 else l75
                f = F[ln, k] * width
                fx, fy, fz = f * E[ln, 0, 1], f * E[ln, 1, 1], f * E[ln, 2, 1]
                f0 += fx
                f1 += fy
                f2 += fz
                dk = min(max(d[0, k], 0.0), 1.0)
                i, jj = _point_shape(elem_nodes, dx, ds, R, c, xs[j], -c * dk, S)
                for a in range(4):
                    r = 3 * elem_nodes[i, jj, a]
                    for slot in range(3):
                        w = S[3 * a + slot]
                        pw += w * (Xd[r + slot, 0] * fx + Xd[r + slot, 1] * fy + Xd[r + slot, 2] * fz)
        force[s, 0], force[s, 1], force[s, 2] = f0, f1, f2
        power[s] = -pw
