"""Dynamics of the enriched model (beyond the paper): inertia, strip loads and a Newmark loop (Eq. 11-16, 25-29).

Coordinates z = [eta, field coordinates of :class:`rom.enriched.field.EnrichedField`]. The root pitch, the twist
and the camber are dynamic; the in-plane coordinates (u, v, u_tip among them) are treated as massless and solved
with the others in each Newton iteration (condensed): their modes lie far above the flapping frequency.

Inertia (Eq. 12-16 on the enriched field). In frame A a material point is at
r = (x + u) e_x + (z + v) n(psi) + d m(psi), psi = eta + e(x). With the in-plane rates dropped (massless u, v):

    r'_rel  = psi' (d n - (z + v) m) + d' m
    r''_rel = (-(z + v) psi'' + d'' - d psi'^2) m + (-(z + v) psi'^2 + 2 d' psi' + d psi'') n
    a       = Omd x r + Om x (Om x r) + 2 Om x r'_rel + r''_rel

and the generalised inertial force on coordinate k is int mu a . dr/dq_k dA (d'Alembert; dr/dq_k = N_k (d n -
(z + v) m) for eta and the twist, phi_k m for camber, phi_k e_x for u, phi_k n for v). The in-plane coordinates are
loaded by the centrifugal, Coriolis and frame-acceleration forces only: a without its psi'' and d'' terms
((-(z + v) psi'' + d'') m + d psi'' n). (With them, a massless row carries the others' accelerations, and its
condensation gave the soft wing's pitch, twist and camber a non-symmetric mass that was not positive: E = 1e5
blew up within 0.2 ms at any step size.) Chordwise Gauss rules exact for the polynomial
integrands, spanwise Gauss.

Aerodynamics (Appendix A through rom.aero.qs_terms, as the plate reference takes its strips): per strip, the LE
point at x + u(x, 0); the chord line from the LE to the chord point at fraction f of the chord behind it has the
angle chi_f = psi + atan2(d_f, f c - v_f); the TE secant (f = 1) gives the angle of attack, the centres of pressure
and the translational part; the rotational, coupling and added-mass parts read the rotation of the line through
their own centre of pressure (0.75; 0.25 or 0.75; 0.5; 9/16). Each part's force acts along that line's normal at
its material centre-of-pressure point, and its generalised force is through that point.

Newton: unknowns are the accelerations of the dynamic coordinates and the positions of the massless ones; the
Jacobian has the mass matrix (inertia and the added mass of am_II), gamma h times the inertial forces' velocity
derivatives, beta h^2 times the strain-energy Hessian and the root spring, and the inertial forces' derivatives by
the massless coordinates, beta h^2 times their position derivatives, and the strip loads' derivatives through the
chord-line angles, the LE position and the load points; left out are the loads' turning directions and moving
centres of pressure (beta h^2 times them is small against the mass terms), so Newton converges linearly but
fast, on the coordinate update as rom's, or when the residual is below 1e-12 of the forces (the soft wing's
near-singular directions can keep the update above the tolerance at a residual of round-off size). After the
start the iteration is a modified Newton one: the Jacobian (inverted) is kept across iterations and steps while
the updates contract by REFRESH_CONTRACTION or better, and the kernels are called without their derivative work
(``jac=False``) in between; it stops on the same criteria, so the states are the same to the Newton tolerance.

Loop: compiled in one kernel (:func:`integrate`: steps, Newton iterations, residual assembly :func:`forces`,
LU factors, history), which returns a status code instead of raising (a failure policy can act on it;
:func:`simulate_enriched` turns it into NewtonError). It records the forces of each step's last evaluation, at a
state within the Newton tolerance of the converged one (as rom.newmark.integrate). The same iteration in Python
(:func:`_integrate_python` on :func:`_forces`, the monomial tables and the T transforms, recording at the
converged state) is kept to check it (``compiled=False``). Exact speed-ups (the same sums, reordered or with
their zero terms skipped): T folded into the basis tables (the field is linear in the coordinates, and T maps
each field's coordinates to that field's monomials only); the fields summed field by field with the points or
strips innermost; the strip loads' generalised forces assembled from per-strip moments of the loads in zeta; the
strain energy with its nonzero rows compacted (rom.enriched.structure) and a gradient-only density kernel for the
residual-only calls; work arrays allocated once per simulation.
"""
from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from ..jit import njit
from ..aero import N_TERMS, force_coefficient_slope, qs_terms
from ..inertia import cross, dot, lin
from ..kinematics import chord_load_rates, frame_rates
from ..params import Case, ParameterError
from ..simulation import SimulationResult, prescribed_motion, time_grid
from ..twist import shape_functions
from .field import EnrichedField
from .structure import assemble_energy, compact_rows, energy_quadrature, strain_energy

K_ETA, K_TWIST, K_U, K_V, K_D = range(5)
#: chord lines of the strip loads, fractions of the chord behind the LE: TE secant, then the centres of pressure
LINES = np.array([1.0, 0.75, 0.25, 0.5, 9.0 / 16.0])


class EnrichedModel:
    """Precomputed arrays of one enriched case (coordinates z = [eta, field coordinates])."""

    def __init__(self, case: Case):
        w, m, s = case.wing, case.model, case.solver
        if m.structure != "enriched":
            raise ParameterError(f"EnrichedModel: case.model.structure must be 'enriched', got {m.structure!r}")
        self.case = case
        self.field = fld = EnrichedField.build(w, m)
        R, c = w.span, w.chord
        self.R, self.c = R, c
        self.nz = 1 + fld.nq
        kinds = {"twist": K_TWIST, "u": K_U, "v": K_V, "d": K_D}
        self.kind = np.array([K_ETA] + [kinds[k] for k, _, _ in fld.terms], dtype=np.int64)
        self.pi = np.array([0] + [i for _, i, _ in fld.terms], dtype=np.int64)
        self.pj = np.array([0] + [j for _, _, j in fld.terms], dtype=np.int64)
        self.dynamic = np.array([k in (K_ETA, K_TWIST, K_D) for k in self.kind])
        # the coordinates come field by field (eta, twist, u, v, d): the first of u, v and d
        if np.any(np.diff(self.kind) < 0):
            raise AssertionError("EnrichedModel: the field's coordinates must come field by field")
        self.first = tuple(int(np.searchsorted(self.kind, kk)) for kk in (K_U, K_V, K_D))
        steady = getattr(s, "steady", "transient")  # SolverSettings.steady where the periodic solve exists
        if steady != "transient":
            raise ParameterError(f"SolverSettings.steady={steady!r} is not supported by the enriched model (its "
                                 "Newmark loop runs 'transient' only)")
        if s.gauss_points is not None and s.gauss_points < 8:  # refused rather than silently raised to 8
            raise ParameterError(f"SolverSettings.gauss_points must be >= 8 (or None) for the enriched model, got "
                                 f"{s.gauss_points!r}")
        ng = s.gauss_points or 2 * m.order + 4
        self.quad = energy_quadrature(fld, max(ng, 8))
        a, wa = np.polynomial.legendre.leggauss(max(ng, 8))
        b, wb = np.polynomial.legendre.leggauss(fld.chord_degree + 1)  # integrands of degree 2p
        xg, wx = 0.5 * R * (a + 1.0), 0.5 * R * wa
        zeta, wz = 0.5 * (b - 1.0), 0.5 * wb
        X, Z = np.meshgrid(xg, zeta, indexing="ij")
        self.xi_in = X.ravel()
        self.zeta_in = Z.ravel()
        self.w_in = (wx[:, None] * wz[None, :] * c).ravel() * w.areal_density  # [kg]
        self.N_in = np.ascontiguousarray(shape_functions(self.xi_in, m.order, R)[0])
        self.xs = (np.arange(s.strips) + 0.5) * R / s.strips
        self.ws = np.full(s.strips, R / s.strips)
        self.N_s = np.ascontiguousarray(shape_functions(self.xs, m.order, R)[0])
        self.K = force_coefficient_slope(w.aspect_ratio)
        self.rho = case.fluid.density
        self.k_eta = w.root_stiffness
        self.scale = np.concatenate([[1.0], fld.scale])
        self.T = np.eye(self.nz)  # z_monomial = T z (eta, then the field's T)
        self.T[1:, 1:] = fld.T
        # basis values at the fixed points (computed once; the kernels sum them with the coordinates): the inertia
        # points, and per strip its LE (zeta = 0) and the chord-line points (zeta = -LINES); of the monomials
        # (PHI_in, PHI_s: the Python loop maps the coordinates with T) and of the coordinates themselves
        # (PHI_in_c, PHI_s_c = PHI T: exact, the field is linear in the coordinates, and T maps each field's
        # coordinates to its own monomials only, so the kind of each column is unchanged)
        self.PHI_in = self._basis_table(self.N_in, self.xi_in / R, self.zeta_in)
        zl = np.concatenate([[0.0], -LINES])
        xsr, zr = np.repeat(self.xs, zl.size), np.tile(zl, self.xs.size)
        self.PHI_s = self._basis_table(np.repeat(self.N_s, zl.size, axis=0), xsr / R, zr).reshape(
            self.xs.size, zl.size, self.nz)
        # per strip the basis as polynomials in zeta (PZ_s[j, k, p]: coefficient of zeta^p), for the moving
        # centre of pressure of the translational load
        self.PZ_s = np.zeros((self.xs.size, self.nz, fld.chord_degree + 1))
        for k in range(self.nz):
            kk = self.kind[k]
            if kk == K_ETA:
                self.PZ_s[:, k, 0] = 1.0
            elif kk == K_TWIST:
                self.PZ_s[:, k, 0] = self.N_s[:, self.pi[k] - 1]
            else:
                self.PZ_s[:, k, self.pj[k]] = (self.xs / R) ** self.pi[k]
        self.PHI_in_c = np.ascontiguousarray(self.PHI_in @ self.T)
        self.PHI_inT = np.ascontiguousarray(self.PHI_in.T)  # the points innermost
        self.PHI_inT_c = np.ascontiguousarray(self.PHI_in_c.T)
        self.PHI_s_c = np.ascontiguousarray(self.PHI_s @ self.T)
        self.PZ_s_c = np.ascontiguousarray(np.einsum("jkp,kl->jlp", self.PZ_s, self.T))
        self.PZT_s = np.ascontiguousarray(self.PZ_s.transpose(1, 2, 0))  # [k, p, j]: the strips innermost
        self.PZT_s_c = np.ascontiguousarray(self.PZ_s_c.transpose(1, 2, 0))

    def _basis_table(self, N, xi, zeta):
        """Monomial basis values at points (xi, zeta), shape (points, nz): 1 for eta, N_j(x) for a twist angle,
        xi^i zeta^j otherwise."""
        P = np.empty((xi.size, self.nz))
        for k in range(self.nz):
            kk = self.kind[k]
            if kk == K_ETA:
                P[:, k] = 1.0
            elif kk == K_TWIST:
                P[:, k] = N[:, self.pi[k] - 1]
            else:
                P[:, k] = xi ** self.pi[k] * zeta ** self.pj[k]
        return P

    def arrays(self) -> "EnrichedArrays":
        """The arrays of the compiled loop (:func:`integrate`)."""
        w, q = self.case.wing, self.quad
        return EnrichedArrays(
            kind=self.kind, first=self.first, dynamic=self.dynamic, scale=self.scale, c=float(self.c),
            k_eta=float(self.k_eta), x_in=self.xi_in, zeta_in=self.zeta_in, w_in=self.w_in,
            PHI_inT=self.PHI_inT_c, xs=self.xs, ws=self.ws, PHI_s=self.PHI_s_c, PZ_s=self.PZ_s_c,
            PZT_s=self.PZT_s_c, K=float(self.K), rho=float(self.rho), Bc=compact_rows(q), qw=q.w, qz=q.z,
            rows=q.rows, nrows=q.nrows, Dm=float(w.membrane_stiffness), Db=float(w.bending_stiffness),
            nu=float(w.poisson_ratio))

    def elastic(self, z, jac=True):
        """E_p [J] (root spring Eq. 18 + strain energy), its gradient and Hessian (None unless ``jac``) over z."""
        U, g, H = strain_energy(self.field, self.quad, self.case.wing, z[1:], jac)
        grad = np.empty(self.nz)
        grad[0] = self.k_eta * z[0]
        grad[1:] = g
        hess = None
        if jac:
            hess = np.zeros((self.nz, self.nz))
            hess[0, 0] = self.k_eta
            hess[1:, 1:] = H
        return U + 0.5 * self.k_eta * z[0] ** 2, grad, hess


@njit
def _basis_at(PZ, zeta, phi):
    """phi[k] = coordinate k's basis value at chord coordinate zeta of a strip whose basis polynomials in zeta
    are PZ[k, :] (EnrichedModel.PZ_s; Horner)."""
    npow = PZ.shape[1]
    for k in range(PZ.shape[0]):
        f = PZ[k, npow - 1]
        for p in range(npow - 2, -1, -1):
            f = f * zeta + PZ[k, p]
        phi[k] = f


@njit
def inertia(Om, Omd, z, zd, zdd, first, c, xi_in, zeta_in, w_in, PHI_inT, G, Mm, C, Kd, Kg, jac=True):
    """Generalised inertial forces G (d'Alembert, module docstring) and their derivatives for Newton: the mass
    matrix Mm[k, l] = dG_k/dz''_l, C[k, l] = dG_k/dz'_l and Kd[k, l] = dG_k/dz_l (l dynamic; Coriolis and
    centrifugal forces), Kg[k, l] = dG_k/dz_l (l massless: the inertial forces move with the in-plane displacements). Returns
    the moment of the inertial forces about the origin (A components) and E_k (Eq. 12). Without ``jac`` only G
    (the matrices are left untouched).

    first = (iu, iv, id) as in :func:`aero` (eta, twist and camber have mass, u and v none); xi_in, zeta_in,
    w_in: the points' span positions [m], chord fractions and masses [kg]; PHI_inT[k, p]: coordinate k's basis
    value at point p (EnrichedModel.PHI_inT). Speed, exact (the same sums,
    reordered): the fields at all points are summed field by field with the points innermost; G_k = sum_p
    phi_k(p) w_p a_p . dir_k(p) is assembled at the end from the four projections of each point; and each
    derivative's point term is phi_k phi_l times a product of the two coordinates' fields' vectors, so those
    products are tabulated per point and field pair and the matrices summed over the points at the end."""
    nz = z.shape[0]
    npt = w_in.shape[0]
    iu, iv, id_ = first
    for i in range(nz):
        G[i] = 0.0
        if not jac:
            continue
        for j in range(nz):
            Mm[i, j] = 0.0
            C[i, j] = 0.0
            Kd[i, j] = 0.0
            Kg[i, j] = 0.0
    # per point the kind-pair factors of Mm, C, Kd and Kg (zero where the pair has none)
    shape = (4, 4, npt) if jac else (1, 1, 1)
    TM, TC, TK, TG = np.zeros(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape)
    GTh = np.zeros(3)
    Ek = 0.0
    ex = (1.0, 0.0, 0.0)
    Fp = np.zeros((8, npt))  # psi, psi', psi'', u, v, d, d', d'' at every point
    for k in range(nz):
        if k < iu or k >= id_:  # eta, twist, camber: positions and rates
            row = 0 if k < iu else 5
            for p in range(npt):
                f = PHI_inT[k, p]
                Fp[row, p] += f * z[k]
                Fp[row + 1, p] += f * zd[k]
                Fp[row + 2, p] += f * zdd[k]
        else:  # u, v: massless, positions only
            row = 3 if k < iv else 4
            for p in range(npt):
                Fp[row, p] += PHI_inT[k, p] * z[k]
    S = np.empty((4, npt))  # per point w (a . e_psi, aW . e_x, aW . n, a . m)
    for p in range(npt):
        x = xi_in[p]
        zeta = zeta_in[p]
        psi, psid, psidd, u, v, d, dd, ddd = Fp[0, p], Fp[1, p], Fp[2, p], Fp[3, p], Fp[4, p], Fp[5, p], \
            Fp[6, p], Fp[7, p]
        Z = zeta * c + v
        cs, sn = math.cos(psi), math.sin(psi)
        n = (0.0, -sn, cs)
        m = (0.0, cs, sn)
        r = lin(Z, n, d, m)
        r = (r[0] + x + u, r[1], r[2])
        e_psi = lin(d, n, -Z, m)
        rr = lin(psid, e_psi, dd, m)
        rrr = lin(-Z * psidd + ddd - d * psid * psid, m, -Z * psid * psid + 2.0 * dd * psid + d * psidd, n)
        a = lin(1.0, cross(Omd, r), 1.0, cross(Om, cross(Om, r)))
        a = lin(1.0, a, 2.0, cross(Om, rr))
        a = lin(1.0, a, 1.0, rrr)
        V = lin(1.0, cross(Om, r), 1.0, rr)
        # the massless in-plane coordinates are loaded without the relative accelerations psi'', d''
        acc = lin(-Z * psidd + ddd, m, d * psidd, n)
        aW = lin(1.0, a, -1.0, acc)
        wp = w_in[p]
        Ek += 0.5 * wp * dot(V, V)
        mo = cross(r, a)
        for i in range(3):
            GTh[i] += wp * mo[i]
        S[0, p], S[1, p], S[2, p], S[3, p] = wp * dot(a, e_psi), wp * aW[0], wp * dot(aW, n), wp * dot(a, m)
        if not jac:
            continue
        # derivatives of a: by psi' and d' (per unit basis value), by u and v
        a_psid = lin(1.0, lin(2.0, cross(Om, e_psi), -2.0 * d * psid, m), 2.0 * (dd - Z * psid), n)
        a_dd = lin(2.0, cross(Om, m), 2.0 * psid, n)
        a_u = lin(1.0, cross(Omd, ex), 1.0, cross(Om, cross(Om, ex)))
        a_v = lin(1.0, cross(Omd, n), 1.0, cross(Om, cross(Om, n)))
        a_v = lin(1.0, a_v, -2.0 * psid, cross(Om, m))
        a_v = lin(1.0, a_v, 1.0, lin(-psidd, m, -psid * psid, n))
        # by psi and d (positions of the dynamic coordinates)
        A1 = -Z * psidd + ddd - d * psid * psid
        A2 = -Z * psid * psid + 2.0 * dd * psid + d * psidd
        e_pp = lin(-d, m, -Z, n)  # d e_psi / d psi
        a_psi = lin(1.0, cross(Omd, e_psi), 1.0, cross(Om, cross(Om, e_psi)))
        a_psi = lin(1.0, a_psi, 2.0, cross(Om, lin(psid, e_pp, dd, n)))
        a_psi = lin(1.0, a_psi, 1.0, lin(A1, n, -A2, m))
        a_d = lin(1.0, cross(Omd, m), 1.0, cross(Om, cross(Om, m)))
        a_d = lin(1.0, a_d, 2.0 * psid, cross(Om, n))
        a_d = lin(1.0, a_d, 1.0, lin(-psid * psid, m, psidd, n))
        a_n, a_epp = dot(a, n), dot(a, e_pp)
        aW_psi = lin(1.0, a_psi, -1.0, lin(-Z * psidd + ddd, n, -d * psidd, m))
        aW_d = lin(1.0, a_d, -psidd, n)
        aW_v = lin(1.0, a_v, psidd, m)
        a_m, aW_m = dot(a, m), dot(aW, m)
        # every derivative is w phi_k phi_l times a product of the kinds' vectors: tabulate those per point
        # (fields F = 0 eta and twist, 1 u, 2 v, 3 camber; dr/dq_k = phi_k dirs[F(k)])
        dirs = (e_psi, ex, n, m)
        for f in range(4):
            dk = dirs[f]
            if f == 0 or f == 3:  # dynamic rows: mass, and the derivatives of a
                for g in (0, 3):
                    dg = dirs[g]
                    TM[f, g, p] = wp * dot(dk, dg)
                    TC[f, g, p] = wp * dot(dk, a_psid if g == 0 else a_dd)
                    # position derivative: a by z_l, and the virtual displacement dr/dq_k by z_l
                    sp = dot(dk, a_psi if g == 0 else a_d)
                    if f == 0:
                        sp += a_epp if g == 0 else a_n
                    elif g == 0:  # d m / d psi = n
                        sp += a_n
                    TK[f, g, p] = wp * sp
                TG[f, 1, p] = wp * dot(dk, a_u)
                TG[f, 2, p] = wp * (dot(dk, a_v) - (a_m if f == 0 else 0.0))  # d e_psi / dv = -m
            else:  # massless rows: derivatives of aW
                TC[f, 0, p] = wp * dot(dk, a_psid)
                TK[f, 0, p] = wp * (dot(dk, aW_psi) - (aW_m if f == 2 else 0.0))  # d n / d psi = -m
                TC[f, 3, p] = wp * dot(dk, a_dd)
                TK[f, 3, p] = wp * dot(dk, aW_d)
                TG[f, 1, p] = wp * dot(dk, a_u)
                TG[f, 2, p] = wp * dot(dk, aW_v)
    if jac:
        # Mm, C, Kd (dynamic columns) and Kg (massless columns): sum_p phi_k(p) phi_l(p) T[F(k), F(l), p]
        for k in range(nz):
            f = 0 if k < iu else (1 if k < iv else (2 if k < id_ else 3))
            for l in range(nz):
                g = 0 if l < iu else (1 if l < iv else (2 if l < id_ else 3))
                if g == 0 or g == 3:
                    sm = sc = sk = 0.0
                    for p in range(npt):
                        t = PHI_inT[k, p] * PHI_inT[l, p]
                        sm += t * TM[f, g, p]
                        sc += t * TC[f, g, p]
                        sk += t * TK[f, g, p]
                    Mm[k, l] = sm
                    C[k, l] = sc
                    Kd[k, l] = sk
                else:
                    sg = 0.0
                    for p in range(npt):
                        sg += PHI_inT[k, p] * PHI_inT[l, p] * TG[f, g, p]
                    Kg[k, l] = sg
    # G_k = sum_p phi_k(p) w_p a_p . dir_k(p): dir e_psi (eta, twist), e_x (u), n (v), m (camber)
    for k in range(nz):
        row = 0 if k < iu else (1 if k < iv else (2 if k < id_ else 3))
        g = 0.0
        for p in range(npt):
            g += PHI_inT[k, p] * S[row, p]
        G[k] = g
    return GTh, Ek


@njit
def _poly(C, zeta):
    """sum_p C[p] zeta^p (Horner)."""
    f = 0.0
    for p in range(C.shape[0] - 1, -1, -1):
        f = f * zeta + C[p]
    return f


@njit
def _line(f, c, v, d, dd, ddd, cs, sn, psid, psidd):
    """Cosine and sine of the angle chi = psi + atan2(d, f c - v) of the chord line to fraction f whose point has
    chordwise displacement v and camber d (rates dd, ddd), chi's rates, dchi/dd (= dchi''/dd'') and dchi/dv there
    (massless v: v' = 0). cs, sn: cos psi, sin psi (chi itself is not needed: its cosine and sine by the angle sum,
    exact, instead of atan2, cos and sin)."""
    L = f * c - v
    D2 = L * L + d * d
    rD = 1.0 / math.sqrt(D2)
    ca, sa = L * rD, d * rD  # cos, sin of atan2(d, L)
    chid = psid + L * dd / D2
    chidd = psidd + L * ddd / D2 - 2.0 * L * d * dd * dd / (D2 * D2)
    return cs * ca - sn * sa, sn * ca + cs * sa, chid, chidd, L / D2, d / D2


@njit
def aero(Om, Omd, R_A, z, zd, zdd, first, c, xs, ws, PHI_s, PZ_s, PZT_s, K, rho, cv, cq, A, AJ, AW, jac=True):
    """Generalised strip loads A (module docstring), their Newmark-effective derivative AJ = dA/dz'' + cv dA/dz'
    + cq dA/dz on the dynamic coordinates through the line angles (each part's force at its fixed point and
    direction), AW = dA/dz on the massless coordinates (line angles, LE position, load points), the moment of the
    loads about the origin (A components), lift and drag [N] (Eq. A.8). Without ``jac`` only A (AJ, AW are left
    untouched).

    first = (iu, iv, id): the first u, v and d coordinates (EnrichedModel.first: the coordinates are eta, the
    twist angles, then u, v and d, each field's together). PZ_s[j, k, p] (and PZT_s[k, p, j], the same numbers)
    are coordinate k's basis on strip j as a polynomial in zeta (EnrichedModel.PZ_s). Speed, all exact (the
    same sums, reordered): the fields of every strip are first summed into their zeta polynomials, field by
    field, over all strips at once, and evaluated at the chord lines' points (all strips at once) and at the
    moving centre of pressure; the generalised forces sum_t phi_k(zeta_t)
    f_t are assembled at the end as sum_p PZ[j, k, p] sum_t zeta_t^p f_t (the field is linear in the coordinates).
    """
    nz = z.shape[0]
    iu, iv, id_ = first
    ns = xs.shape[0]
    npw = PZT_s.shape[1]
    for i in range(nz):
        A[i] = 0.0
        if not jac:
            continue
        for j in range(nz):
            AJ[i, j] = 0.0
            AW[i, j] = 0.0
    # per strip the fields as polynomials in zeta: psi, psi', psi'' (no zeta), u, v, d, d', d''
    Cf = np.zeros((8, npw, ns))
    for k in range(iu):
        for j in range(ns):
            f = PZT_s[k, 0, j]
            Cf[0, 0, j] += f * z[k]
            Cf[1, 0, j] += f * zd[k]
            Cf[2, 0, j] += f * zdd[k]
    for k in range(iu, id_):
        row = 3 if k < iv else 4
        for p in range(npw):
            for j in range(ns):
                Cf[row, p, j] += PZT_s[k, p, j] * z[k]
    for k in range(id_, nz):
        for p in range(npw):
            for j in range(ns):
                f = PZT_s[k, p, j]
                Cf[5, p, j] += f * z[k]
                Cf[6, p, j] += f * zd[k]
                Cf[7, p, j] += f * zdd[k]
    nl = LINES.shape[0]
    Vl = np.zeros((nl, 5, ns))  # u, v, d, d', d'' at each chord line's point, every strip (the same polynomials)
    for i in range(nl):
        zp = 1.0
        for p in range(npw):
            for f in range(5):
                for j in range(ns):
                    Vl[i, f, j] += Cf[3 + f, p, j] * zp
            zp *= -LINES[i]
    Lf = np.zeros((3, npw, ns))  # per strip sum_t zeta_t^p (f_t . e_psi, f_t . n, f_t . m) over the load parts
    dchv = np.empty(LINES.shape[0])
    phi = np.empty(nz)
    ATh = np.zeros(3)
    lift = drag = 0.0
    Fl = np.empty((nl, N_TERMS))
    dl = np.empty((nl, N_TERMS))
    cchi = np.empty(nl)
    schi = np.empty(nl)
    dchi = np.empty(nl)
    kin = np.empty((nl, 6))  # per line: v_ye, v_ze, omega_xe, a_ye, alpha_xe, d a_ye / d chi
    pq = math.pi * rho * c * c
    F = np.empty(N_TERMS)
    dcp = np.empty(N_TERMS)
    # the derivatives' factors per (strip, line) q = j nl + li (jac only): the rows' basis at the load point, the
    # LE's and the line point's basis (columns), the coefficients per row field (eta/twist, v, camber)
    Q = ns * nl if jac else 1
    RP, PHL = np.zeros((nz, Q)), np.empty((nz, Q))
    PH0 = np.empty((nz, ns if jac else 1))
    CJ, CU, CW = np.zeros((3, Q)), np.zeros((3, Q)), np.zeros((3, Q))
    FMq, DCH = np.zeros(Q), np.zeros(Q)
    if jac:
        for jj in range(ns):
            for k in range(nz):
                PH0[k, jj] = PHI_s[jj, 0, k]
            for i in range(nl):
                for k in range(nz):
                    PHL[k, jj * nl + i] = PHI_s[jj, 1 + i, k]
                    RP[k, jj * nl + i] = PHI_s[jj, 1 + i, k]  # the line's point (the moving one overwrites)
    for j in range(ns):
        x = xs[j]
        psi, psid, psidd = Cf[0, 0, j], Cf[1, 0, j], Cf[2, 0, j]
        s = x + Cf[3, 0, j]  # the LE's spanwise position; ds/du there: the LE's basis on the u coordinates
        cs, sn = math.cos(psi), math.sin(psi)  # once per strip: every load point of the strip has this psi
        n = (0.0, -sn, cs)
        m = (0.0, cs, sn)
        for i in range(nl):
            cchi[i], schi[i], chid, chidd, gL, gv = _line(LINES[i], c, Vl[i, 1, j], Vl[i, 2, j], Vl[i, 3, j],
                                                          Vl[i, 4, j], cs, sn, psid, psidd)
            dchi[i] = gL
            dchv[i] = gv
            vy, vz, wx, ay, alx, _, _, day = chord_load_rates(Om, Omd, cchi[i], schi[i], chid, chidd, s)
            kin[i, 0], kin[i, 1], kin[i, 2], kin[i, 3], kin[i, 4], kin[i, 5] = vy, vz, wx, ay, alx, day
            qs_terms(vy, vz, wx, ay, alx, c, K, rho, F, dcp)
            for t in range(N_TERMS):
                Fl[i, t] = F[t]
                dl[i, t] = dcp[t]
        for t in range(N_TERMS):
            if t == 0:
                li = 0
            elif t == 1:
                li = 1
            elif t == 2 or t == 3:
                li = 2 if dl[0, t] < 0.5 else 1
            elif t == 4:
                li = 3
            else:
                li = 4
            Ft = Fl[li, t] * ws[j]
            ey = (0.0, cchi[li], schi[li])
            fv = (0.0, Ft * ey[1], Ft * ey[2])
            zc = -min(max(dl[0, t], 0.0), 1.0)
            moving = not (t > 0 and dl[0, t] == LINES[li])  # only the translational part's (qs_terms)
            if not moving:  # a fixed centre of pressure: its line's point
                ph = PHI_s[j, 1 + li]
                u, v, d = Vl[li, 0, j], Vl[li, 1, j], Vl[li, 2, j]
            else:
                ph = phi
                if jac:
                    _basis_at(PZ_s[j], zc, phi)
                u, v, d = _poly(Cf[3, :, j], zc), _poly(Cf[4, :, j], zc), _poly(Cf[5, :, j], zc)
            Z = zc * c + v
            e_psi = lin(d, n, -Z, m)
            rc = lin(Z, n, d, m)
            rc = (rc[0] + x + u, rc[1], rc[2])
            mo = cross(rc, fv)
            for i in range(3):
                ATh[i] += mo[i]
            lift += R_A[2][1] * fv[1] + R_A[2][2] * fv[2]
            drag += R_A[1][1] * fv[1] + R_A[1][2] * fv[2]
            # dr/dq_k is ph_k e_psi (eta, twist), ph_k e_x (u), ph_k n (v), ph_k m (d); fv has no e_x part
            fe, fn, fm = dot(fv, e_psi), dot(fv, n), dot(fv, m)
            Lf[0, 0, j] += fe
            zp = 1.0
            for p in range(npw):
                Lf[1, p, j] += fn * zp
                Lf[2, p, j] += fm * zp
                zp *= zc
            if not jac:
                continue
            # the derivatives are sums over (strip, line) of the load point's basis (rows) times the LE's or the
            # line point's basis (columns): their factors are collected here, the sums made after the strips
            q = j * nl + li
            if moving:  # the moving point's basis, computed above (alone on its line: t = 0 on the TE secant)
                for k in range(nz):
                    RP[k, q] = ph[k]
            FMq[q] += fm  # d e_psi / dv = -m
            if rho > 0.0:
                # dF_t / d(v_ye, v_ze, omega_xe, a_ye, alpha_xe) of this part on its line (Eq. A.2-A.7)
                vy, vz, wx = kin[li, 0], kin[li, 1], kin[li, 2]
                fy = fz = fw = fa = fal = 0.0
                if t == 0:
                    vb = math.sqrt(vy * vy + vz * vz)
                    if vb > 0.0:
                        ah = 0.5 * rho * c * K
                        fy = -ah * (vb + vy * vy / vb)
                        fz = -ah * vy * vz / vb
                elif t == 1:
                    fw = -rho * K * c**3 / 3.0 * abs(wx)
                elif t == 2 or t == 3:
                    cI = -0.25 if t == 3 else (-0.75 if vz >= 0.0 else 0.25)
                    fw = cI * pq * vz
                    fz = cI * pq * wx
                elif t == 4:
                    fa = -0.25 * pq
                else:
                    fal = -0.125 * pq * c
                # chi -> v_ye: v_ze, v_ze: -v_ye, a_ye: day; chi' -> omega_xe; chi'' -> alpha_xe (unit)
                dF_chi = fy * vz - fz * vy + fa * kin[li, 5]
                eff = ws[j] * (fal + cv * fw + cq * dF_chi)
                # the LE position s scales v_ye, v_ze, a_ye
                dF_s = (fy * vy + fz * vz + fa * kin[li, 3]) / s
                cu = ws[j] * dF_s
                cw = ws[j] * dF_chi * dchv[li]
                # projections on the rows' directions (eta, twist: e_psi; v: n; camber: m; u: none, ey has no
                # e_x part)
                ys = (dot(ey, e_psi), dot(ey, n), dot(ey, m))
                for f in range(3):
                    CJ[f, q] += eff * ys[f]
                    CU[f, q] += cu * ys[f]
                    CW[f, q] += cw * ys[f]
                DCH[q] = dchi[li]
    if jac:
        # AJ[k, l] = sum_q RP[k, q] CJ[F(k), q] (PH0[l, j(q)] for eta, twist; dchi_q PHL[l, q] for camber);
        # AW[k, l] = sum_q RP[k, q] (CU[F(k), q] PH0[l, j(q)] for u; CW[F(k), q] PHL[l, q] for v)
        #            - sum_q RP[k, q] FM_q RP[l, q] (eta and twist rows, v columns)
        wJ, wU, wW, wF = np.empty(Q), np.empty(Q), np.empty(Q), np.empty(Q)
        wJj, wUj = np.empty(ns), np.empty(ns)
        for k in range(nz):
            if iu <= k < iv:
                continue  # u rows: zero
            f = 0 if k < iu else (1 if k < id_ else 2)
            for qq in range(Q):
                r = RP[k, qq]
                wJ[qq] = r * CJ[f, qq]
                wU[qq] = r * CU[f, qq]
                wW[qq] = r * CW[f, qq]
                wF[qq] = r * FMq[qq]
            for jj in range(ns):
                sj = su = 0.0
                for i in range(nl):
                    sj += wJ[jj * nl + i]
                    su += wU[jj * nl + i]
                wJj[jj], wUj[jj] = sj, su
            for l in range(iu):
                sa = 0.0
                for jj in range(ns):
                    sa += wJj[jj] * PH0[l, jj]
                AJ[k, l] += sa
            for l in range(iu, iv):
                sa = 0.0
                for jj in range(ns):
                    sa += wUj[jj] * PH0[l, jj]
                AW[k, l] += sa
            for l in range(iv, id_):
                sa = 0.0
                for qq in range(Q):
                    sa += wW[qq] * PHL[l, qq]
                if k < iu:
                    for qq in range(Q):
                        sa -= wF[qq] * RP[l, qq]
                AW[k, l] += sa
            for l in range(id_, nz):
                sa = 0.0
                for qq in range(Q):
                    sa += wJ[qq] * DCH[qq] * PHL[l, qq]
                AJ[k, l] += sa
    # the generalised forces: A_k = sum_j sum_p PZ[j, k, p] Lf[field of k, p, j]
    for k in range(iu):
        a = 0.0
        for j in range(ns):
            a += PZT_s[k, 0, j] * Lf[0, 0, j]
        A[k] = a
    for k in range(iv, nz):
        fk = 1 if k < id_ else 2
        a = 0.0
        for p in range(npw):
            for j in range(ns):
                a += PZT_s[k, p, j] * Lf[fk, p, j]
        A[k] = a
    return ATh, lift, drag


def _forces(EM: EnrichedModel, fr, z, zd, zdd, cv=0.0, cq=0.0, jac=True):
    """(R = G + K - A, G, K, A, Mm, AJ, H, out) at one instant; fr = frame_rates(...); cv, cq: Newmark's
    gamma h and beta h^2 for the effective aerodynamic derivative AJ. Without ``jac`` the matrices (Mm, AJ, H
    and out's C, Kd, Kg, AW) are None: the kernels skip their derivatives (most of their work).

    The kernels work on monomial coefficients (z_m = T z); their forces and matrices are mapped back with T.
    """
    R_A, Om, Omd, dTh = fr
    nz = EM.nz
    T = EM.T
    z_c = z
    z, zd, zdd = T @ z, T @ zd, T @ zdd
    shape = (nz, nz) if jac else (1, 1)
    G, Mm, C, Kd, Kg = (np.empty(nz),) + tuple(np.empty(shape) for _ in range(4))
    GTh, Ek = inertia(Om, Omd, z, zd, zdd, EM.first, EM.c, EM.xi_in, EM.zeta_in, EM.w_in, EM.PHI_inT, G, Mm, C,
                      Kd, Kg, jac)
    A, AJ, AW = np.zeros(nz), np.zeros(shape), np.zeros(shape)
    ATh, lift, drag = np.zeros(3), 0.0, 0.0
    if EM.rho > 0.0:
        ATh, lift, drag = aero(Om, Omd, R_A, z, zd, zdd, EM.first, EM.c, EM.xs, EM.ws, EM.PHI_s, EM.PZ_s,
                               EM.PZT_s, EM.K, EM.rho, cv, cq, A, AJ, AW, jac)
    G, A = T.T @ G, T.T @ A
    if jac:
        Mm, AJ, AW, C, Kd, Kg = (T.T @ X @ T for X in (Mm, AJ, AW, C, Kd, Kg))
    else:
        Mm = AJ = AW = C = Kd = Kg = None
    Ep, Kf, H = EM.elastic(z_c, jac)
    out = dict(GTh=GTh, ATh=ATh, lift=lift, drag=drag, Ek=Ek, Ep=Ep, dTh=dTh, C=C, Kd=Kd, Kg=Kg, AW=AW)
    return G + Kf - A, G, Kf, A, Mm, AJ, H, out


# --------------------------------------------------------------------------------------------------
# the compiled Newmark / modified-Newton loop (the same iteration as _integrate_python, in one kernel)
# --------------------------------------------------------------------------------------------------
class EnrichedArrays(NamedTuple):
    """What the compiled loop needs of an :class:`EnrichedModel` (SI units); basis tables in the coordinates."""

    kind: np.ndarray  # (nz,) K_ETA, K_TWIST, K_U, K_V or K_D per coordinate
    first: tuple  # (iu, iv, id): the first u, v and d coordinates (EnrichedModel.first)
    dynamic: np.ndarray  # (nz,) bool: has mass (eta, twist, camber)
    scale: np.ndarray  # (nz,) coordinate sizes of the convergence test [rad or m]
    c: float  # chord [m]
    k_eta: float  # root spring [N m/rad]
    x_in: np.ndarray  # inertia points: span position [m]
    zeta_in: np.ndarray  # and chord fraction [-]
    w_in: np.ndarray  # their masses [kg]
    PHI_inT: np.ndarray  # (nz, points) basis values there (EnrichedModel.PHI_inT_c)
    xs: np.ndarray  # strip centres [m]
    ws: np.ndarray  # strip widths [m]
    PHI_s: np.ndarray  # (strips, 1 + lines, nz) (EnrichedModel.PHI_s_c)
    PZ_s: np.ndarray  # (strips, nz, powers) (EnrichedModel.PZ_s_c)
    PZT_s: np.ndarray  # the same, (nz, powers, strips)
    K: float  # C_trans slope (Eq. A.3) [-]
    rho: float  # fluid density [kg/m^3]
    Bc: np.ndarray  # strain-energy quadrature (rom.enriched.structure.EnergyQuadrature, compact_rows)
    qw: np.ndarray  # [m^2]
    qz: np.ndarray  # [m]
    rows: np.ndarray
    nrows: np.ndarray
    Dm: float  # membrane stiffness [N/m]
    Db: float  # bending stiffness [N m]
    nu: float  # Poisson's ratio [-]


#: status codes of :func:`integrate` (the caller turns them into NewtonError; a step policy can act on them)
ST_OK, ST_NONFINITE, ST_NOT_CONVERGED, ST_SINGULAR = range(4)
#: entries of the scalar outputs of :func:`forces`: moments of the inertial and aerodynamic forces about the
#: origin (A components), lift, drag, E_k, E_p
O_GTH, O_ATH, O_LIFT, O_DRAG, O_EK, O_EP, O_SIZE = 0, 3, 6, 7, 8, 9, 10


class Work(NamedTuple):
    """Preallocated force vectors and matrices of :func:`forces` (allocated once per simulation)."""

    Rv: np.ndarray  # residual G + Kf - A
    G: np.ndarray  # inertial forces
    Kf: np.ndarray  # elastic forces (root spring and strain-energy gradient)
    A: np.ndarray  # strip loads
    Mm: np.ndarray  # (nz, nz) the derivatives of :func:`inertia`, :func:`aero` and the strain-energy Hessian
    C: np.ndarray
    Kd: np.ndarray
    Kg: np.ndarray
    AJ: np.ndarray
    AW: np.ndarray
    H: np.ndarray
    out: np.ndarray  # (O_SIZE,)


@njit
def work(nz):
    """A :class:`Work` for nz coordinates."""
    return Work(np.empty(nz), np.empty(nz), np.empty(nz), np.empty(nz), np.empty((nz, nz)), np.empty((nz, nz)),
                np.empty((nz, nz)), np.empty((nz, nz)), np.empty((nz, nz)), np.empty((nz, nz)), np.empty((nz, nz)),
                np.empty(O_SIZE))


@njit
def forces(EA, R_A, Om, Omd, z, zd, zdd, cv, cq, jac, W):
    """Residual R = G + K - A (Eq. 33 on the enriched field) and, with ``jac``, the matrices of its Jacobian, in
    W; the same quantities as :func:`_forces`, with the kernels summing the coordinates directly (W.out: the
    moments, lift, drag and energies)."""
    nz = z.shape[0]
    GTh, Ek = inertia(Om, Omd, z, zd, zdd, EA.first, EA.c, EA.x_in, EA.zeta_in, EA.w_in, EA.PHI_inT, W.G, W.Mm,
                      W.C, W.Kd, W.Kg, jac)
    if EA.rho > 0.0:
        ATh, lift, drag = aero(Om, Omd, R_A, z, zd, zdd, EA.first, EA.c, EA.xs, EA.ws, EA.PHI_s, EA.PZ_s,
                               EA.PZT_s, EA.K, EA.rho, cv, cq, W.A, W.AJ, W.AW, jac)
    else:
        ATh, lift, drag = np.zeros(3), 0.0, 0.0
        W.A[:] = 0.0
        if jac:
            W.AJ[:, :] = 0.0
            W.AW[:, :] = 0.0
    U = assemble_energy(z[1:], EA.Bc, EA.qw, EA.qz, EA.Dm, EA.Db, EA.nu, EA.rows, EA.nrows, W.Kf[1:],
                        W.H[1:, 1:], jac)
    W.Kf[0] = EA.k_eta * z[0]  # root spring (Eq. 18)
    if jac:
        W.H[0, :] = 0.0
        W.H[:, 0] = 0.0
        W.H[0, 0] = EA.k_eta
    for i in range(nz):
        W.Rv[i] = W.G[i] + W.Kf[i] - W.A[i]
    for i in range(3):
        W.out[O_GTH + i] = GTh[i]
        W.out[O_ATH + i] = ATh[i]
    W.out[O_LIFT], W.out[O_DRAG], W.out[O_EK] = lift, drag, Ek
    W.out[O_EP] = U + 0.5 * EA.k_eta * z[0] ** 2


@njit
def lu_factor(A, piv):
    """LU factorisation with partial pivoting of the square A in place (piv: the row swaps); False if a pivot
    is zero or not finite."""
    n = A.shape[0]
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(A[i, k]) > abs(A[p, k]):
                p = i
        piv[k] = p
        if not (abs(A[p, k]) > 0.0) or not math.isfinite(A[p, k]):
            return False
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
        r = 1.0 / A[k, k]
        for i in range(k + 1, n):
            A[i, k] *= r
            f = A[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= f * A[k, j]
    return True


@njit
def lu_solve(LU, piv, b):
    """Solve (the factored) A x = b in place."""
    n = b.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= LU[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * b[j]
        b[i] = s / LU[i, i]


@njit
def _newmark_update(k, free0, dyn, h, gam, beta, z, zd, zdd):
    """Newmark's positions and velocities of the dynamic coordinates at step k from their accelerations."""
    for i in range(free0, z.shape[1]):
        if dyn[i]:
            z[k, i] = z[k - 1, i] + h * zd[k - 1, i] + h * h * ((0.5 - beta) * zdd[k - 1, i] + beta * zdd[k, i])
            zd[k, i] = zd[k - 1, i] + h * ((1 - gam) * zdd[k - 1, i] + gam * zdd[k, i])


@njit
def integrate(EA, pres, free0, relaxed, h, gam, beta, tol, maxit, modified, z, zd, zdd, hist, iters):
    """Newmark-Newton time loop of the enriched model over the steps of ``pres`` (in place; the iteration of
    :func:`_integrate_python`, see :func:`simulate_enriched`).

    pres[k] = (phi, theta, eta, phid, thetad, etad, phidd, thetadd, etadd); free0 = 1 if the pitch is
    prescribed; relaxed: the start in equilibrium with the loads at t = 0; modified: the modified Newton
    iteration (the LU factors kept across iterations and steps while the updates contract by
    REFRESH_CONTRACTION or better). z, zd, zdd (nt, nz) with row 0 the initial state; hist (nt, 12), iters (nt,).
    Returns (status, step, residual norm, Jacobian evaluations): status ST_OK, or the reason Newton stopped at
    ``step`` (ST_NONFINITE, ST_NOT_CONVERGED, ST_SINGULAR: a failure policy acts on it; nothing is raised here).
    """
    nt, nz = z.shape
    W = work(nz)
    W1 = work(nz)  # the relaxed start's second evaluation (its load stiffness)
    dyn = EA.dynamic
    nf = nz - free0
    pos = np.empty(nz, dtype=np.bool_)
    J = np.empty((nz, nz))
    LU = np.empty((nf, nf))
    piv = np.empty(nf, dtype=np.int64)
    dx = np.empty(nf)
    z_pred = np.empty(nz)
    zdd_pred = np.empty(nz)
    have_lu = False  # LU holds the kept Jacobian (modified Newton)
    n_jac = 0
    for k in range(nt):
        if free0 == 1:
            z[k, 0], zd[k, 0], zdd[k, 0] = pres[k, 2], pres[k, 5], pres[k, 8]
        R_A, Om, Omd, dTh = frame_rates(pres[k, 0], pres[k, 1], pres[k, 3], pres[k, 4], pres[k, 6], pres[k, 7])
        if k == 0:
            cv = cq = 0.0
            # unknown: accelerations of dynamic coordinates, positions of massless ones (and of the elastic
            # dynamic ones for the relaxed start, with their accelerations 0)
            for i in range(nz):
                pos[i] = not dyn[i] or (relaxed and EA.kind[i] != K_ETA)
        else:
            cv, cq = gam * h, beta * h * h
            for i in range(nz):
                pos[i] = not dyn[i]
            for i in range(free0, nz):
                if dyn[i]:
                    zdd[k, i] = 2 * zdd[k - 1, i] - zdd[k - 2, i] if k > 1 else zdd[k - 1, i]
                else:
                    z[k, i] = 2 * z[k - 1, i] - z[k - 2, i] if k > 1 else z[k - 1, i]
        it = 0
        prev_step = math.inf
        full_step = False  # set when the modified iteration runs out of iterations: the step again, full Newton
        z_pred[:] = z[k]
        zdd_pred[:] = zdd[k]
        while True:
            if k > 0:
                _newmark_update(k, free0, dyn, h, gam, beta, z, zd, zdd)
            new_J = k == 0 or not modified or not have_lu or full_step
            forces(EA, R_A, Om, Omd, z[k], zd[k], zdd[k], cv, cq, new_J, W)
            n_jac += new_J
            # relative residual: the coordinate update alone can stall on ill-conditioned directions
            rn = gn = kn = an = 0.0
            finite = True
            for i in range(free0, nz):
                rn += W.Rv[i] ** 2
                gn += W.G[i] ** 2
                kn += W.Kf[i] ** 2
                an += W.A[i] ** 2
                finite = finite and math.isfinite(W.Rv[i])
            rel = math.sqrt(rn) / max(math.sqrt(gn) + math.sqrt(kn) + math.sqrt(an), 1e-300)
            if it > 0 and rel < 1e-12:
                break
            if not finite or it >= (maxit if k > 0 else 10 * maxit):
                if k > 0 and modified and not full_step:
                    full_step, it, prev_step = True, 0, math.inf
                    z[k] = z_pred
                    zdd[k] = zdd_pred
                    continue
                return (ST_NONFINITE if not finite else ST_NOT_CONVERGED), k, math.sqrt(rn), n_jac
            if new_J:
                for i in range(nz):
                    for l in range(nz):
                        if pos[l]:
                            J[i, l] = W.H[i, l] + W.Kg[i, l] - W.AW[i, l]
                        else:
                            J[i, l] = W.Mm[i, l] - W.AJ[i, l] + cv * W.C[i, l] + cq * (W.H[i, l] + W.Kd[i, l])
                if k == 0:  # relaxed start: position unknowns of dynamic coordinates, and their load stiffness
                    sel = False
                    for l in range(nz):
                        sel = sel or (pos[l] and dyn[l])
                    if sel:
                        forces(EA, R_A, Om, Omd, z[k], zd[k], zdd[k], 0.0, 1.0, True, W1)
                        for i in range(nz):
                            for l in range(nz):
                                if pos[l] and dyn[l]:
                                    J[i, l] += W.Kd[i, l] - (W1.AJ[i, l] - W.AJ[i, l])
                for i in range(nf):
                    for l in range(nf):
                        LU[i, l] = J[free0 + i, free0 + l]
                if not lu_factor(LU, piv):
                    return ST_SINGULAR, k, math.sqrt(rn), n_jac
                have_lu = k > 0 and modified
            for i in range(nf):
                dx[i] = -W.Rv[free0 + i]
            lu_solve(LU, piv, dx)
            if k == 0:  # the start's quasi-static solve may begin far from its solution: limit the step
                big = 0.0
                for i in range(nf):
                    if pos[free0 + i]:
                        big = max(big, abs(dx[i]) / EA.scale[free0 + i])
                if big > 0.05:
                    for i in range(nf):
                        dx[i] *= 0.05 / big
            it += 1
            step = 0.0
            for i in range(nf):
                g = free0 + i
                if pos[g]:
                    z[k, g] += dx[i]
                    s = abs(dx[i]) / EA.scale[g]
                else:
                    zdd[k, g] += dx[i]
                    s = abs(dx[i]) * (cq if k > 0 else h * h) / EA.scale[g]
                step = max(step, s) if math.isfinite(s) else math.inf
            if step < tol:
                break
            if modified and not new_J and step > REFRESH_CONTRACTION * prev_step:
                have_lu = False  # slow contraction: a fresh Jacobian at the next iteration
            prev_step = step
        if k > 0:
            _newmark_update(k, free0, dyn, h, gam, beta, z, zd, zdd)
            for i in range(nz):
                if not dyn[i]:
                    zd[k, i] = (z[k, i] - z[k - 1, i]) / h  # massless: for the power record only
        # recorded: the forces of the last evaluation, at a state within the Newton tolerance of the converged
        # one (as rom.newmark.integrate records; an evaluation at the converged state would cost 1 in 6)
        iters[k] = it
        _record(k, free0, pres, zd, W, dTh, it, hist)
    return ST_OK, nt - 1, 0.0, n_jac


@njit
def _record(k, free0, pres, zd, W, dTh, it, hist):
    """Drive torques (Eq. 32) and the power split P_total = P_iner + P_ela + P_aero (Eq. 35) of step k."""
    o = W.out
    Qphi_I = dTh[0] * o[O_GTH] + dTh[1] * o[O_GTH + 1] + dTh[2] * o[O_GTH + 2]
    Qphi_A = dTh[0] * o[O_ATH] + dTh[1] * o[O_ATH + 1] + dTh[2] * o[O_ATH + 2]
    Q_phi = Qphi_I - Qphi_A
    Q_th = o[O_GTH + 1] - o[O_ATH + 1]
    Q_eta = W.G[0] + W.Kf[0] - W.A[0] if free0 == 1 else 0.0
    phid, thd = pres[k, 3], pres[k, 4]
    p_iner = phid * Qphi_I + thd * o[O_GTH + 1]
    p_aero = -(phid * Qphi_A + thd * o[O_ATH + 1])
    p_ela = 0.0
    for i in range(zd.shape[1]):
        p_iner += W.G[i] * zd[k, i]
        p_aero -= W.A[i] * zd[k, i]
        p_ela += W.Kf[i] * zd[k, i]
    hist[k, 0], hist[k, 1], hist[k, 2], hist[k, 3], hist[k, 4] = o[O_LIFT], o[O_DRAG], Q_phi, Q_th, Q_eta
    hist[k, 5] = phid * Q_phi + thd * Q_th + zd[k, 0] * Q_eta
    hist[k, 6], hist[k, 7], hist[k, 8], hist[k, 9], hist[k, 10], hist[k, 11] = (p_aero, p_iner, p_ela, o[O_EK],
                                                                                 o[O_EP], it)


class EnrichedSimulationResult(SimulationResult):
    """SimulationResult of the enriched model: q columns phi, theta, eta, the field coordinates; the tip twist is
    the tip chord's LE-TE secant angle minus eta (as the plate reference measures it), the tip shortening u at the
    tip LE."""

    def __init__(self, *, secant_tip_twist, tip_u, **kw):
        super().__init__(**kw)
        object.__setattr__(self, "_tip_twist", secant_tip_twist)
        object.__setattr__(self, "_tip_u", tip_u)

    @property
    def n_twist(self) -> int:
        return self.case.model.order

    @property
    def tip_twist(self) -> np.ndarray:
        return self._tip_twist

    @property
    def tip_shortening(self) -> np.ndarray:
        return self._tip_u


#: modified Newton: the Jacobian is kept (inverted) across iterations and steps while the updates contract at
#: least by this factor per iteration; a slower iteration refreshes it at once
REFRESH_CONTRACTION = 0.25


def simulate_enriched(case: Case, zd0=None, modified_newton: bool = True,
                      compiled: bool = True) -> EnrichedSimulationResult:
    """Newmark-Newton time integration of the enriched model (module docstring); same outputs as rom.simulate.

    zd0: initial body rates (default: at rest, the sweep at its prescribed velocity). The start is undeformed,
    or (``solver.start == 'relaxed'``) with the elastic coordinates in equilibrium with the loads at t = 0.
    modified_newton: after the start, keep the factored Jacobian across iterations and steps while the updates
    contract by REFRESH_CONTRACTION per iteration or better (the converged state is the same to the Newton
    tolerance; residual-only evaluations skip most of the kernels' work). False: the Jacobian at every iteration
    (the loop as first written; for benchmarks).
    compiled: the loop compiled in one kernel (:func:`integrate`); False: the same iteration in Python
    (:func:`_integrate_python`, on the monomial tables and the T transforms: kept to check the compiled loop).
    Raises NewtonError with the time and step if a step does not converge.
    """
    from ..newmark import NewtonError

    t_wall = time.perf_counter()
    EM = EnrichedModel(case)
    if zd0 is not None:
        zd0 = np.asarray(zd0, float)
        if zd0.shape != (EM.nz,) or not np.all(np.isfinite(zd0)):
            raise ParameterError(f"simulate_enriched: zd0 must be {EM.nz} finite rates [eta, field coordinates], "
                                 f"got shape {zd0.shape}")
    s = case.solver
    t = time_grid(case)
    pres = prescribed_motion(case, t)
    nt, nz = t.size, EM.nz
    z, zd, zdd = np.zeros((nt, nz)), np.zeros((nt, nz)), np.zeros((nt, nz))
    if zd0 is not None:
        zd[0] = zd0
    hist = np.zeros((nt, 12))
    iters = np.zeros(nt, dtype=np.int64)
    if compiled:
        free0 = 1 if case.model.prescribed_pitch is not None else 0
        status, kf, res, n_jac = integrate(EM.arrays(), pres, free0, s.start == "relaxed", float(t[1] - t[0]),
                                           s.newmark_gamma, s.newmark_beta, s.newton_tol, s.newton_max_iter,
                                           modified_newton, z, zd, zdd, hist, iters)
        if status == ST_NONFINITE:
            raise NewtonError(f"enriched model: non-finite residual at t = {t[kf]:.6g} s (step {kf})")
        if status == ST_SINGULAR:
            raise NewtonError(f"enriched model: singular Jacobian at t = {t[kf]:.6g} s (step {kf})")
        if status != ST_OK:
            raise NewtonError(f"enriched model: Newton did not converge at t = {t[kf]:.6g} s (step {kf} of "
                              f"{nt - 1}); residual norm {res:.3e}")
    else:
        n_jac = _integrate_python(EM, case, t, pres, z, zd, zdd, hist, iters, modified_newton)
    return _result(EM, case, t, pres, z, zd, zdd, hist, iters, n_jac, t_wall)


def _integrate_python(EM, case, t, pres, z, zd, zdd, hist, iters, modified_newton):
    """The loop of :func:`integrate` in Python on :func:`_forces` (monomial tables, T transforms); returns the
    number of Jacobian evaluations. Raises NewtonError."""
    from ..newmark import NewtonError

    s = case.solver
    nt, nz = t.size, EM.nz
    h = float(t[1] - t[0])
    gam, beta = s.newmark_gamma, s.newmark_beta
    free0 = 1 if case.model.prescribed_pitch is not None else 0
    dyn = EM.dynamic.copy()
    free = np.arange(free0, nz)
    Jinv = None  # the kept Jacobian's inverse (modified Newton; 44 x 44: a product is cheaper than a solve call)
    n_jac = 0  # Jacobian evaluations
    for k in range(nt):
        if free0:
            z[k, 0], zd[k, 0], zdd[k, 0] = pres[k, 2], pres[k, 5], pres[k, 8]
        fr = frame_rates(pres[k, 0], pres[k, 1], pres[k, 3], pres[k, 4], pres[k, 6], pres[k, 7])
        if k == 0:
            cv = cq = 0.0
            # unknown: accelerations of dynamic coordinates, positions of massless ones (and of the elastic
            # dynamic ones for the relaxed start, with their accelerations 0)
            pos = ~dyn.copy()
            if s.start == "relaxed":
                pos |= np.array([kk != K_ETA for kk in EM.kind])
        else:
            cv, cq = gam * h, beta * h * h
            pos = ~dyn
            for i in free:
                if dyn[i]:
                    zdd[k, i] = 2 * zdd[k - 1, i] - zdd[k - 2, i] if k > 1 else zdd[k - 1, i]
                else:
                    z[k, i] = 2 * z[k - 1, i] - z[k - 2, i] if k > 1 else z[k - 1, i]
        it = 0
        prev_step = math.inf
        full_step = False  # set when the modified iteration runs out of iterations: the step again, full Newton
        z_pred, zdd_pred = z[k].copy(), zdd[k].copy()
        while True:
            if k > 0:
                y = dyn & (np.arange(nz) >= free0)
                z[k, y] = z[k - 1, y] + h * zd[k - 1, y] + h * h * ((0.5 - beta) * zdd[k - 1, y] + beta * zdd[k, y])
                zd[k, y] = zd[k - 1, y] + h * ((1 - gam) * zdd[k - 1, y] + gam * zdd[k, y])
            new_J = k == 0 or not modified_newton or Jinv is None or full_step
            with np.errstate(over="ignore", invalid="ignore"):  # non-finite: handled below (the step redone)
                Rv, G, Kf, A, Mm, AJ, H, out = _forces(EM, fr, z[k], zd[k], zdd[k], cv, cq, jac=new_J)
                n_jac += new_J
                Rf = Rv[free]
                # relative residual: the coordinate update alone can stall on ill-conditioned directions
                rel = np.linalg.norm(Rf) / max(np.linalg.norm(G[free]) + np.linalg.norm(Kf[free])
                                               + np.linalg.norm(A[free]), 1e-300)
            if it > 0 and rel < 1e-12:
                break
            finite = np.all(np.isfinite(Rf))
            if not finite or it >= (s.newton_max_iter if k > 0 else 10 * s.newton_max_iter):
                if k > 0 and modified_newton and not full_step:
                    full_step, it, prev_step = True, 0, math.inf
                    z[k], zdd[k] = z_pred, zdd_pred
                    z_pred, zdd_pred = z_pred.copy(), zdd_pred.copy()
                    continue
                if not finite:
                    raise NewtonError(f"enriched model: non-finite residual at t = {t[k]:.6g} s (step {k})")
                raise NewtonError(f"enriched model: Newton did not converge at t = {t[k]:.6g} s (step {k} of "
                                  f"{nt - 1}); residual norm {np.linalg.norm(Rf):.3e}")
            if not new_J:
                dx = -(Jinv @ Rf)
            else:
                J = Mm - AJ + cv * out["C"] + cq * (H + out["Kd"])
                J[:, pos] = H[:, pos] + out["Kg"][:, pos] - out["AW"][:, pos]
                if k == 0 and np.any(pos & dyn):  # relaxed start: position unknowns of dynamic coordinates
                    AJ1 = _forces(EM, fr, z[k], zd[k], zdd[k], 0.0, 1.0)[5] - AJ  # their load stiffness
                    sel = pos & dyn
                    J[:, sel] += out["Kd"][:, sel] - AJ1[:, sel]
                Jf = J[np.ix_(free, free)]
                if k > 0 and modified_newton:
                    Jinv = np.linalg.inv(Jf)
                    dx = -(Jinv @ Rf)
                else:
                    dx = -np.linalg.solve(Jf, Rf)
            if k == 0:  # the start's quasi-static solve may begin far from its solution: limit the step
                big = np.max(np.abs(dx) / EM.scale[free] * pos[free])
                if big > 0.05:
                    dx *= 0.05 / big
            it += 1
            pf = pos[free]
            ip, ia = free[pf], free[~pf]
            z[k, ip] += dx[pf]
            zdd[k, ia] += dx[~pf]
            step = max(np.max(np.abs(dx[pf]) / EM.scale[ip], initial=0.0),
                       np.max(np.abs(dx[~pf]) * (cq if k > 0 else h * h) / EM.scale[ia], initial=0.0))
            if step < s.newton_tol:
                break
            if modified_newton and not new_J and step > REFRESH_CONTRACTION * prev_step:
                Jinv = None  # slow contraction: a fresh Jacobian at the next iteration
            prev_step = step
        if k > 0:
            y = dyn & (np.arange(nz) >= free0)
            z[k, y] = z[k - 1, y] + h * zd[k - 1, y] + h * h * ((0.5 - beta) * zdd[k - 1, y] + beta * zdd[k, y])
            zd[k, y] = zd[k - 1, y] + h * ((1 - gam) * zdd[k - 1, y] + gam * zdd[k, y])
            zd[k, ~dyn] = (z[k, ~dyn] - z[k - 1, ~dyn]) / h  # massless: for the power record only
        Rv, G, Kf, A, Mm, AJ, H, out = _forces(EM, fr, z[k], zd[k], zdd[k], jac=False)
        iters[k] = it
        dTh = out["dTh"]
        GTh, ATh = out["GTh"], out["ATh"]
        Qphi_I = float(np.dot(dTh, GTh))
        Qphi_A = float(np.dot(dTh, ATh))
        Q_phi = Qphi_I - Qphi_A
        Q_th = GTh[1] - ATh[1]
        Q_eta = G[0] + Kf[0] - A[0] if free0 else 0.0
        phid, thd = pres[k, 3], pres[k, 4]
        p_iner = phid * Qphi_I + thd * GTh[1] + float(G @ zd[k])
        p_aero = -(phid * Qphi_A + thd * ATh[1]) - float(A @ zd[k])
        p_ela = float(Kf @ zd[k])
        hist[k] = (out["lift"], out["drag"], Q_phi, Q_th, Q_eta, phid * Q_phi + thd * Q_th + zd[k, 0] * Q_eta,
                   p_aero, p_iner, p_ela, out["Ek"], out["Ep"], it)
    return n_jac


def _result(EM, case, t, pres, z, zd, zdd, hist, iters, n_jac, t_wall):
    """The EnrichedSimulationResult of a finished loop."""
    fld = EM.field
    R, c = EM.R, EM.c
    # psi, u, v, d at the tip LE and TE are linear in the field coordinates: their map from the unit vectors
    L = np.array([np.concatenate(fld.displacement(e, np.array([R, R]), np.array([0.0, -1.0])))
                  for e in np.eye(fld.nq)])  # (nq, 8)
    psi_t, u_t, v_t, d_t = np.split(z[:, 1:] @ L, 4, axis=1)
    secant = psi_t[:, 1] + np.arctan2(d_t[:, 1], c - v_t[:, 1])
    q = np.concatenate([pres[:, [0, 1]], z], axis=1)
    qd = np.concatenate([pres[:, [3, 4]], zd], axis=1)
    qdd = np.concatenate([pres[:, [6, 7]], zdd], axis=1)
    res = EnrichedSimulationResult(
        secant_tip_twist=secant, tip_u=u_t[:, 0],
        case=case, t=t, q=q, qd=qd, qdd=qdd, lift=hist[:, 0], drag=hist[:, 1], torque_sweep=hist[:, 2],
        torque_heave=hist[:, 3], torque_pitch=hist[:, 4], power_total=hist[:, 5], power_aero=hist[:, 6],
        power_inertial=hist[:, 7], power_elastic=hist[:, 8], kinetic_energy=hist[:, 9],
        potential_energy=hist[:, 10], newton_iterations=iters, wall_time_s=time.perf_counter() - t_wall)
    object.__setattr__(res, "jacobian_evaluations", n_jac)
    return res
