"""Attachment of the plate to the root body in the dynamic reference: the rigid frame A and the node constraints
(user functions of ``ObjectConnectorCoordinateVector``; reference's own modelling, used by :mod:`reference.dynamic`).

The constraints act on [phi, theta, eta] of the root node and one plate node's total coordinates [r, r_x, r_s]
(r_s = dr/ds, s = -z0 from LE to TE, as ``reference.plate``; no rotational GenericJoint axes on slope nodes):

- root chord nodes (x = 0, chord point z0): r = R_A R_x(eta) [0, 0, z0] and r_s = -R_A R_x(eta) e_z (the root
  chord is straight, unstretched and turns with the pitch; its spanwise slope is free: hinged root);
- leading-edge nodes (z = 0): r and r_x have no component along R_A e_y, R_A e_z (the LE stays on the pitch
  axis, and straight, since the cubic LE interpolant of collinear nodes with collinear slopes is a line;
  spanwise stretch of the LE is free).

These depend on the coordinates only (no explicit time), so the velocity-level forms are J q_t exactly.
"""
from __future__ import annotations

import math

import numpy as np

from rom.jit import njit
from rom.kinematics import sweep_heave_frame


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
    """g and dg/dq of :class:`NodeConstraint` (see there) for q = [phi, theta, eta, r, r_x, r_s]."""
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


class NodeConstraint:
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
        self._q_last = None

    def _parts(self, q):
        g, J = np.empty(self.n), np.empty((self.n, 12))
        _node_constraint_kernel(np.asarray(q, float), self.root, self.z, self._n_le, self._le0, g, J)
        return g, J

    def _evaluate(self, q):
        """g and J of q into self._g, self._J; Exudyn asks for the equations and then the Jacobian at the same q
        (a list), so the kernel runs only when q changed (the same numbers either way)."""
        q = list(q)
        if q != self._q_last:
            _node_constraint_kernel(np.asarray(q, float), self.root, self.z, self._n_le, self._le0, self._g, self._J)
            self._q_last = q

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self._evaluate(q)
        return self._J @ np.asarray(q_t) if velocityLevel else self._g.copy()

    def jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self._evaluate(q)
        return self._J.copy()


@njit
def _plate_constraint_kernel(q, cols, root, z, n_le, le0, off, n_eq, g, J):
    """g and dg/dq of :class:`PlateAttachment` for q = [phi, theta, eta, plate coordinates]: for each constrained
    node c, :func:`_node_constraint_kernel` on [phi, theta, eta, its 9 coordinates q[cols[c]:cols[c] + 9]], its
    rows at off[c]; only those blocks of J are written (the other entries stay the zeros they were made with)."""
    qn = np.empty(12)
    for c in range(cols.shape[0]):
        qn[0], qn[1], qn[2] = q[0], q[1], q[2]
        for m in range(9):
            qn[3 + m] = q[cols[c] + m]
        a, b = off[c], off[c] + n_eq[c]
        Jc = np.empty((n_eq[c], 12))
        _node_constraint_kernel(qn, root[c], z[c], n_le[c], le0[c], g[a:b], Jc)
        for k in range(n_eq[c]):
            for m in range(3):
                J[a + k, m] = Jc[k, m]
            for m in range(9):
                J[a + k, cols[c] + m] = Jc[k, 3 + m]


class PlateAttachment:
    """All the :class:`NodeConstraint` equations of the plate as one constraint on q = [phi, theta, eta, the total
    coordinates of ``n_nodes`` plate nodes, 9 each]: the equations of ``constraints`` ((k, NodeConstraint) pairs,
    node k's coordinates at q[3 + 9 k : 12 + 9 k]) one after the other, the same numbers as the node constraints
    one by one. One user-function constraint instead of one per node: Exudyn calls its equations and its Jacobian
    at every Newton residual, two Python calls instead of two per node; the Jacobian's zero entries are not
    assembled (Exudyn skips exact zeros), so the system matrix is the same."""

    def __init__(self, constraints, n_nodes: int):
        self.constraints = [con for _, con in constraints]
        rows = np.array([r for r, _ in constraints], np.int64)
        self._cols = 3 + 9 * rows
        self._root = np.array([con.root for con in self.constraints], np.bool_)
        self._z = np.array([con.z for con in self.constraints], float)
        self._n_le = np.array([con._n_le for con in self.constraints], np.int64)
        self._le0 = np.array([con._le0 for con in self.constraints], np.int64)
        self._n_eq = np.array([con.n for con in self.constraints], np.int64)
        self._off = np.concatenate([[0], np.cumsum(self._n_eq)[:-1]]).astype(np.int64)
        self.n = int(self._n_eq.sum())
        self.n_q = 3 + 9 * int(n_nodes)
        self._g = np.zeros(self.n)
        self._J = np.zeros((self.n, self.n_q))
        self._q_last = None

    def _evaluate(self, q):
        """g and J of q into self._g, self._J; Exudyn asks for the equations and then the Jacobian at the same q
        (a list), so the kernel runs only when q changed (the same numbers either way)."""
        q = list(q)
        if q != self._q_last:
            _plate_constraint_kernel(np.fromiter(q, float, self.n_q), self._cols, self._root, self._z, self._n_le,
                                     self._le0, self._off, self._n_eq, self._g, self._J)
            self._q_last = q

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self._evaluate(q)
        return self._J @ np.fromiter(q_t, float, self.n_q) if velocityLevel else self._g.copy()

    def jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        self._evaluate(q)
        return self._J  # Exudyn copies it into its own matrix
