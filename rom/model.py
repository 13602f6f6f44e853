"""The coupling of the pieces: equations of motion of the wing with prescribed rotations (Eq. 30-34).

Coordinates. The full q of Eq. 10 is [phi, theta, eta, q_1..q_n, u_tip]. Sweep and heave are always prescribed
(they move the frame A); the "body" coordinates z = [eta, q_1..q_n, u_tip] (z = [eta] for a rigid wing) are free,
except eta when the pitch is prescribed too. Each chord's local variables are linear in z:
psi(x) = eta + N(x) . q and s(x) = x (1 + u_tip/R), so every generalised force is an integral over the span of a
chord-level force times the rows B_psi(x) = [1, N(x), 0] and B_s(x) = [0, 0, x/R].

Residual. :func:`assemble` evaluates, for one instant, the body residual G + K - A (inertial, elastic and
aerodynamic generalised forces: Eq. 30 as M q'' + Q_v + Q_ela - Q_aero = Q_drive), the moments of the inertial
and aerodynamic forces on the frame A (which give the drive torques of Eq. 32), and the Newmark-effective
Jacobian d(G + K - A)/dz'' = d/dz'' + cv d/dz' + cq d/dz, analytic throughout; :func:`assemble_frame` is the
same with the frame quantities of the instant given (the time loop computes them once per step), and
:func:`kinetic_energy` gives E_k (Eq. 12), which the time loop needs once per step only.
"""
from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from .jit import njit, njit_inline
from .aero import force_coefficient_slope, qs_strip
from .inertia import station_inertia, station_kinetic_energy
from .kinematics import frame_rates
from .params import Case
from .span import gauss_rule, sections, strip_rule
from .structure import add_strain_point, chord_moments, strain_point
from .twist import shape_functions


class ModelArrays(NamedTuple):
    """Everything the kernels need about one wing, precomputed once per design (SI units)."""

    n: int  # twist DOFs (0 for a rigid wing)
    nz: int  # body coordinates: 1 (rigid) or n + 2
    span: float  # R [m]
    sec: np.ndarray  # (SEC_ROWS, ng): the sections at the Gauss points xg, rows SEC_* below (build_model)
    chord_s: np.ndarray  # c at the strip centres xs [m] (Eq. 25-29)
    nu: float  # [-]
    k_eta: float  # [N m/rad]
    rho_f: float  # [kg/m^3]
    K: float  # C_trans = K sin(alpha) (Eq. A.3) [-]
    xg: np.ndarray  # spanwise Gauss points [m]
    wg: np.ndarray  # their weights [m]
    Ng: np.ndarray  # twist shape functions there, (ng, n)
    dNg: np.ndarray  # [1/m]
    ddNg: np.ndarray  # [1/m^2]
    xs: np.ndarray  # strip centres [m]
    ws: np.ndarray  # strip widths [m]
    Ns: np.ndarray  # shape functions at the strip centres, (ns, n)
    NgT: np.ndarray  # Ng transposed, (n, ng): the kernels run over the points in their inner loops
    dNgT: np.ndarray
    ddNgT: np.ndarray
    NsT: np.ndarray  # Ns transposed, (n, ns)

    # the rows of sec by name, for Python-level callers (rom.statics, the tests)
    chord = property(lambda self: self.sec[SEC_C])
    Dm = property(lambda self: self.sec[SEC_DM])
    Db = property(lambda self: self.sec[SEC_DB])
    m0 = property(lambda self: self.sec[SEC_M0])
    m1 = property(lambda self: self.sec[SEC_M1])
    m2 = property(lambda self: self.sec[SEC_M2])


# rows of ModelArrays.sec, per Gauss point: chord c [m], membrane and bending stiffness Dm = E h/(1-nu^2) [N/m] and
# Db = E h^3/(12 (1-nu^2)) [N m]; the chordwise mass moments m0 = mu c [kg/m], m1 = -mu c^2/2 [kg], m2 = mu c^3/3
# [kg m] (Eq. 13-16); the stiffness chord moments of Eq. 19-21 (rom.structure.chord_moments): Dm c, Dm c^3/3,
# Dm c^5/5, Db c^3/3, 2 (1-nu) Db c
SEC_C, SEC_DM, SEC_DB, SEC_M0, SEC_M1, SEC_M2, SEC_S1, SEC_S3, SEC_S5, SEC_KK, SEC_KT, SEC_ROWS = range(12)


def build_model(case: Case) -> ModelArrays:
    """Precompute quadrature, shape functions, the sections at the stations and the constants of a case.

    The quadrature and shape-function arrays depend only on the span, the twist order and the strip and Gauss
    point counts: they are cached and shared (read-only) by all cases with the same ones (a map over k_eta and
    E builds them once). The sections (rom.span.sections) are the wing's: per Gauss point the chord, the
    chordwise mass moments m0 = mu c, m1 = -mu c^2/2, m2 = mu c^3/3 (Eq. 13-16) and the stiffnesses Dm, Db whose
    chord moments c, c^3/3, c^5/5 make the strain energy (Eq. 19-21, rom.structure); per strip the chord
    (Eq. 25-29). The loads' K (Eq. A.3) takes WingParams.aspect_ratio, R/c, which is R^2/S for a planform.
    """
    w, m, s = case.wing, case.model, case.solver
    R = float(w.span)
    n = 0 if m.rigid else int(m.order)
    xg, wg, Ng, dNg, ddNg, xs, ws, Ns, NgT, dNgT, ddNgT, NsT = _geometry(R, n, int(s.strips), s.gauss_points)
    c, mu, Dm, Db = sections(w, xg)
    sec = np.empty((SEC_ROWS, xg.size))
    sec[SEC_C], sec[SEC_DM], sec[SEC_DB] = c, Dm, Db
    sec[SEC_M0], sec[SEC_M1], sec[SEC_M2] = mu * c, -mu * c * c / 2.0, mu * c**3 / 3.0
    sec[SEC_S1:SEC_KT + 1] = chord_moments(c, Dm, Db, float(w.poisson_ratio))
    return ModelArrays(
        n=n, nz=1 if m.rigid else n + 2, span=R, sec=sec, chord_s=sections(w, xs).chord,
        nu=float(w.poisson_ratio),
        k_eta=float(w.root_stiffness), rho_f=float(case.fluid.density), K=force_coefficient_slope(w.aspect_ratio),
        xg=xg, wg=wg, Ng=Ng, dNg=dNg, ddNg=ddNg, xs=xs, ws=ws, Ns=Ns, NgT=NgT, dNgT=dNgT, ddNgT=ddNgT, NsT=NsT)


@functools.lru_cache(maxsize=64)
def _geometry(R: float, n: int, strips: int, gauss_points):
    """Spanwise Gauss rule, strips (rom.span) and twist shape functions of a span R [m] and twist order n (0:
    rigid)."""
    ng = gauss_points or 2 * n + 4
    xg, wg = gauss_rule(R, ng)
    xs, ws = strip_rule(R, strips)
    if n:
        Ng, dNg, ddNg = shape_functions(xg, n, R)
        Ns = shape_functions(xs, n, R)[0]
    else:
        Ng = dNg = ddNg = np.zeros((ng, 0))
        Ns = np.zeros((strips, 0))

    def frozen(a):
        a = np.ascontiguousarray(a, dtype=float)
        a.setflags(write=False)
        return a

    return tuple(frozen(a) for a in (xg, wg, Ng, dNg, ddNg, xs, ws, Ns, Ng.T, dNg.T, ddNg.T, Ns.T))


# indices into the ``out`` vector of :func:`assemble`
OUT_LIFT, OUT_DRAG, OUT_EK, OUT_EP, OUT_QPHI_I, OUT_QTH_I, OUT_QPHI_A, OUT_QTH_A, OUT_SIZE = range(9)

TWO_PI = 2.0 * math.pi
REC_BLOCK = 8  # strips per restart of the sin/cos recurrence of assemble_frame


@njit
def frame_state(phi, theta, phid, thetad, phidd, thetadd):
    """What every evaluation of one instant shares: :func:`rom.kinematics.frame_rates` (Eq. 1, 8-9) and the
    inflow of the strips, |Omega_yz| and beta = atan2(Omega_z, Omega_y) (see :func:`assemble_frame`)."""
    R_A, Om, Omd, dTh = frame_rates(phi, theta, phid, thetad, phidd, thetadd)
    W = math.sqrt(Om[1] * Om[1] + Om[2] * Om[2])
    beta = math.atan2(Om[2], Om[1])
    return R_A, Om, Omd, dTh, W, beta


@njit
def assemble(M, phi, theta, phid, thetad, phidd, thetadd, z, zd, zdd, cv, cq, want_jac, G, Kf, A, J, out, work):
    """Generalised forces of one instant (Eq. 30-32) and their Newmark-effective Jacobian.

    M: ModelArrays; phi, theta and rates: prescribed frame [rad, rad/s, rad/s^2]; z, zd, zdd: body coordinates.
    Writes G (inertial, M q'' + Q_v, Eq. 15), Kf (elastic, Q_ela incl. the root spring, Eq. 18-22) and A
    (aerodynamic, Q_aero, Eq. 27-29) on z; J = d(G + Kf - A)/dz'' (cv = gamma h, cq = beta h^2) if want_jac;
    and out[:] = lift, drag [N] (Eq. A.8), E_p [J] (Eq. 17), and the inertial and aerodynamic generalised forces
    on phi and theta [N m]. E_k (Eq. 12) is not computed here (see :func:`kinetic_energy`). ``work`` is scratch
    space from :func:`workspace`.
    """
    fr = frame_state(phi, theta, phid, thetad, phidd, thetadd)
    assemble_frame(M, fr, z, zd, zdd, cv, cq, want_jac, G, Kf, A, J, out, work)


@njit
def kinetic_energy(M, Om, z, zd):
    """E_k of the wing [J] (Eq. 12): the chords' kinetic energies over the spanwise Gauss points."""
    n, nz, R = M.n, M.nz, M.span
    u, ud = (z[nz - 1], zd[nz - 1]) if nz > 1 else (0.0, 0.0)
    Ek = 0.0
    xg, wg, Ng = M.xg, M.wg, M.Ng
    sec = M.sec
    for k in range(xg.shape[0]):
        x = xg[k]
        psi, psid = z[0], zd[0]
        for j in range(n):
            psi += Ng[k, j] * z[1 + j]
            psid += Ng[k, j] * zd[1 + j]
        Ek += wg[k] * station_kinetic_energy(Om, psi, psid, x * (1.0 + u / R), x * ud / R,
                                            sec[SEC_M0, k], sec[SEC_M1, k], sec[SEC_M2, k])
    return Ek


class Scratch(NamedTuple):
    """Per-point scratch arrays of :func:`assemble_frame` (allocated once per time loop by :func:`workspace`)."""

    g: np.ndarray  # (G_ROWS, ng): per Gauss point, see the G_* row indices
    s: np.ndarray  # (S_ROWS, ns): per strip, see the S_* row indices


# rows of Scratch.g: twist e = eta_ela, e', e'', its rates; trig; chord inertial forces; strain gradient/Hessian
(G_E, G_E1, G_E2, G_ED, G_EDD, G_CE, G_SE, G_GPSI, G_GS, G_D0, G_D1, G_D2, G_D3, G_F0, G_F1, G_F2,
 G_H00, G_H01, G_H02, G_H11, G_H12, G_H22, G_H13, G_ROWS) = range(24)
# rows of Scratch.s: total pitch psi and rates, its cos and sin, the strip's w M_x and Newmark-effective dM/dpsi
S_PSI, S_PSID, S_PSIDD, S_CP, S_SP, S_MX, S_DE, S_ROWS = range(8)


@njit
def workspace(M):
    """Scratch space for :func:`assemble_frame` (once per time loop, so that assembling allocates nothing)."""
    return Scratch(np.zeros((G_ROWS, M.xg.shape[0])), np.zeros((S_ROWS, M.xs.shape[0])))


@njit
def assemble_frame(M, fr, z, zd, zdd, cv, cq, want_jac, G, Kf, A, J, out, work):
    """:func:`assemble` with the frame quantities fr = :func:`frame_state` (computed once per time step).

    Body coordinates: index 0 is eta, 1..n the twist angles, iu = n + 1 the tip shortening (absent if rigid).
    Every chord-level force enters through the rows B_psi = [1, N(x), 0] and B_s = [0, 0, x/R] (module
    docstring). Each integral is done in two passes: the chord-level quantities at every point (a loop without
    calls or scattered writes, which the compiler vectorises), then their projections on the coordinates as dot
    products over the points.
    """
    nz, n = M.nz, M.n
    R = M.span
    has_u = nz > 1
    iu = nz - 1
    R_A, Om, Omd, dTh_phi, W, beta = fr
    gw, sw = work.g, work.s
    # the arrays bound once to locals (an attribute access in a loop costs a reference count each time)
    xg, wg, NgT, dNgT, ddNgT = M.xg, M.wg, M.NgT, M.dNgT, M.ddNgT
    xs_, ws_, NsT = M.xs, M.ws, M.NsT
    sec, cs = M.sec, M.chord_s  # the sections at the points and the strips (build_model)
    for i in range(nz):
        G[i] = 0.0
        Kf[i] = 0.0
        A[i] = 0.0
        for j in range(nz):
            J[i, j] = 0.0
    u, ud, udd = (z[iu], zd[iu], zdd[iu]) if has_u else (0.0, 0.0, 0.0)
    ce0, se0 = math.cos(z[0]), math.sin(z[0])  # pitch eta, shared by all chords
    eps0 = u / R

    # ---- spanwise Gauss points: inertia (Eq. 13-16) and plate strain energy (Eq. 19-22) ----
    ng = xg.shape[0]
    for k in range(ng):
        for r in (G_E, G_E1, G_E2, G_ED, G_EDD):
            gw[r, k] = 0.0
    for j in range(n):  # eta_ela = N q (Eq. 4) and its x- and t-derivatives at the points
        qj, qdj, qddj = z[1 + j], zd[1 + j], zdd[1 + j]
        for k in range(ng):
            gw[G_E, k] += NgT[j, k] * qj
            gw[G_E1, k] += dNgT[j, k] * qj
            gw[G_E2, k] += ddNgT[j, k] * qj
            gw[G_ED, k] += NgT[j, k] * qdj
            gw[G_EDD, k] += NgT[j, k] * qddj
    for k in range(ng):
        gw[G_CE, k], gw[G_SE, k] = math.cos(gw[G_E, k]), math.sin(gw[G_E, k])
    G_Th0 = G_Th1 = G_Th2 = 0.0
    G_eta = G_u = 0.0
    J_pp = J_pu = J_up = J_uu = 0.0  # the eta / u_tip entries of the inertial Jacobian
    Ep = 0.5 * M.k_eta * z[0] * z[0]  # root spring (Eq. 17)
    K_u = H_uu = 0.0
    for k in range(ng):
        x, w = xg[k], wg[k]
        ce, se = gw[G_CE, k], gw[G_SE, k]
        cpsi, spsi = ce0 * ce - se0 * se, se0 * ce + ce0 * se  # psi = eta + eta_ela: angle addition
        xs = x / R  # d s / d u_tip
        g_psi, g_s, gT, D = station_inertia(Om, Omd, cpsi, spsi, zd[0] + gw[G_ED, k], zdd[0] + gw[G_EDD, k],
                                            x * (1.0 + eps0), xs * ud, xs * udd, sec[SEC_M0, k], sec[SEC_M1, k],
                                            sec[SEC_M2, k], cv, cq)
        G_Th0 += w * gT[0]
        G_Th1 += w * gT[1]
        G_Th2 += w * gT[2]
        G_eta += w * g_psi
        G_u += w * xs * g_s
        gw[G_GPSI, k] = w * g_psi
        gw[G_D0, k] = w * D[0]
        gw[G_D1, k] = w * xs * D[1]
        gw[G_D2, k] = w * xs * D[2]
        J_pp += w * D[0]
        J_pu += w * xs * D[1]
        J_up += w * xs * D[2]
        J_uu += w * xs * xs * D[3]
        if has_u:
            f, g0, g1, g2, g3, H00, H01, H02, H11, H12, H22, H13, H33 = strain_point(
                gw[G_E, k], gw[G_E1, k], gw[G_E2, k], ce, se, eps0, sec[SEC_S1, k], sec[SEC_S3, k],
                sec[SEC_S5, k], sec[SEC_KK, k], sec[SEC_KT, k])
            Ep += w * f
            K_u += w * g3
            H_uu += w * H33
            gw[G_F0, k] = w * g0
            gw[G_F1, k] = w * g1
            gw[G_F2, k] = w * g2
            gw[G_H00, k] = w * H00
            gw[G_H01, k] = w * H01
            gw[G_H02, k] = w * H02
            gw[G_H11, k] = w * H11
            gw[G_H12, k] = w * H12
            gw[G_H22, k] = w * H22
            gw[G_H13, k] = w * H13
    # projections: G = int (B_psi^T g_psi + B_s^T g_s), Q_ela = int B^T grad f (Eq. 22), and the Jacobians
    G[0] = G_eta
    Kf[0] = M.k_eta * z[0]  # root spring (Eq. 18)
    J[0, 0] = cq * M.k_eta
    if has_u:
        G[iu] = G_u
        Kf[iu] = K_u / R
    for j in range(n):
        gj = 0.0
        kj = 0.0
        for k in range(ng):
            gj += NgT[j, k] * gw[G_GPSI, k]
            kj += NgT[j, k] * gw[G_F0, k] + dNgT[j, k] * gw[G_F1, k] + ddNgT[j, k] * gw[G_F2, k]
        G[1 + j] = gj
        Kf[1 + j] = kj
    if want_jac:
        J[0, 0] += J_pp
        if has_u:
            J[0, iu] += J_pu
            J[iu, 0] += J_up
            J[iu, iu] += J_uu + cq * H_uu / (R * R)
        Nt, dNt, ddNt = NgT, dNgT, ddNgT
        for i in range(n):
            a_i0 = a_iu = a_ui = h_iu = 0.0
            for k in range(ng):
                a_i0 += Nt[i, k] * gw[G_D0, k]
                a_iu += Nt[i, k] * gw[G_D1, k]
                a_ui += Nt[i, k] * gw[G_D2, k]
                h_iu += dNt[i, k] * gw[G_H13, k]
            J[1 + i, 0] += a_i0
            J[0, 1 + i] += a_i0
            J[1 + i, iu] += a_iu + cq * h_iu / R
            J[iu, 1 + i] += a_ui + cq * h_iu / R
            for j in range(n):
                a = h = 0.0
                for k in range(ng):
                    a += Nt[i, k] * Nt[j, k] * gw[G_D0, k]
                    # (B^T H B)_ij with B = [N; N'; N''] (H_03 = H_23 = 0; H_13, H_33 above)
                    bj0, bj1, bj2 = Nt[j, k], dNt[j, k], ddNt[j, k]
                    h += (Nt[i, k] * (gw[G_H00, k] * bj0 + gw[G_H01, k] * bj1 + gw[G_H02, k] * bj2)
                          + dNt[i, k] * (gw[G_H01, k] * bj0 + gw[G_H11, k] * bj1 + gw[G_H12, k] * bj2)
                          + ddNt[i, k] * (gw[G_H02, k] * bj0 + gw[G_H12, k] * bj1 + gw[G_H22, k] * bj2))
                J[1 + i, 1 + j] += a + cq * h

    # ---- quasi-steady aerodynamics on the strips (Eq. 25-29, Appendix A) ----
    lift = drag = 0.0
    A_Th0 = A_Th1 = A_Th2 = 0.0
    if M.rho_f > 0.0:
        ns = xs_.shape[0]
        for k in range(ns):
            sw[S_PSI, k], sw[S_PSID, k], sw[S_PSIDD, k] = z[0], zd[0], zdd[0]
        for j in range(n):  # total pitch psi = eta + N q at the strips, and its rates
            qj, qdj, qddj = z[1 + j], zd[1 + j], zdd[1 + j]
            for k in range(ns):
                sw[S_PSI, k] += NsT[j, k] * qj
                sw[S_PSID, k] += NsT[j, k] * qdj
                sw[S_PSIDD, k] += NsT[j, k] * qddj
        if n <= 2 and ns >= 3:
            # uniform strips: psi is a polynomial of degree <= 2 in the strip index, so its second difference is
            # constant and cos/sin follow by angle addition from strip to strip; restarted from sin/cos every
            # REC_BLOCK strips, the round-off stays below REC_BLOCK^2 eps / 2 (4e-15)
            d2 = sw[S_PSI, 2] - 2.0 * sw[S_PSI, 1] + sw[S_PSI, 0]
            c2, s2 = math.cos(d2), math.sin(d2)
            c0 = s0 = cd = sd = 0.0
            for k in range(ns):
                if k % REC_BLOCK == 0:
                    d1 = sw[S_PSI, k + 1] - sw[S_PSI, k] if k + 1 < ns else 0.0
                    c0, s0 = math.cos(sw[S_PSI, k]), math.sin(sw[S_PSI, k])
                    cd, sd = math.cos(d1), math.sin(d1)
                sw[S_CP, k], sw[S_SP, k] = c0, s0
                c0, s0 = c0 * cd - s0 * sd, s0 * cd + c0 * sd
                cd, sd = cd * c2 - sd * s2, sd * c2 + cd * s2
        else:
            for k in range(ns):
                sw[S_CP, k], sw[S_SP, k] = math.cos(sw[S_PSI, k]), math.sin(sw[S_PSI, k])
        # A chord's LE velocity is Omega_e x (x e_x) (Eq. 6), so v_ye = -x W sin(psi - beta) and
        # v_ze = -x W cos(psi - beta) with W = |Om_yz|: every strip's inflow speed is x W, and its angle of
        # attack arccos(v_ze / v_bar) (Eq. A.3) is pi - |psi - beta|, psi - beta wrapped to [-pi, pi].
        Sc = Ss = 0.0  # sums of w F cos(psi), w F sin(psi): the strip forces in A components
        for k in range(ns):
            x, w = xs_[k], ws_[k]
            ck, sk = sw[S_CP, k], sw[S_SP, k]
            # chord rates in the elastic frame (Eq. 6-9, as rom.kinematics.chord_load_rates)
            wy = ck * Om[1] + sk * Om[2]
            wz = -sk * Om[1] + ck * Om[2]
            vy, vz = x * wz, -x * wy
            ay = x * (-sk * Omd[1] + ck * Omd[2] + Om[0] * wy)
            delta = sw[S_PSI, k] - beta
            delta -= TWO_PI * math.floor((delta + math.pi) / TWO_PI)
            d0 = 1.0 - abs(delta) / math.pi  # alpha / pi
            F, Mx, dM_psi, dM_wx, dM_ay, dM_alx = qs_strip(vy, vz, x * W, d0, Om[0] + sw[S_PSID, k], ay,
                                                           Omd[0] + sw[S_PSIDD, k], cs[k], M.K, M.rho_f)
            wF = w * F
            Sc += wF * ck
            Ss += wF * sk
            # strip moment [Mx, 0, x F]_e in A components is R_x(psi) [Mx, 0, x F] (Eq. 27-28)
            A_Th0 += w * Mx
            A_Th1 -= x * wF * sk
            A_Th2 += x * wF * ck
            sw[S_MX, k] = w * Mx
            day = x * (-ck * Omd[1] - sk * Omd[2] + Om[0] * wz)  # d a_ye / d psi
            sw[S_DE, k] = w * (dM_alx + cv * dM_wx + cq * (dM_psi + dM_ay * day))
        # forces along y_e = [0, cos psi, sin psi]_A, rotated to inertial z (lift) and y (drag) (Eq. A.8)
        lift = R_A[2][1] * Sc + R_A[2][2] * Ss
        drag = R_A[1][1] * Sc + R_A[1][2] * Ss
        # Q_aero = int B_psi^T M_x (Eq. 29) and its Jacobian - int B_psi^T dM B_psi
        A[0] = A_Th0
        de_sum = 0.0
        for k in range(ns):
            de_sum += sw[S_DE, k]
        if want_jac:
            J[0, 0] -= de_sum
        Nt = NsT
        for i in range(n):
            a = d = 0.0
            for k in range(ns):
                a += Nt[i, k] * sw[S_MX, k]
                d += Nt[i, k] * sw[S_DE, k]
            A[1 + i] = a
            if want_jac:
                J[1 + i, 0] -= d
                J[0, 1 + i] -= d
                for j in range(n):
                    d = 0.0
                    for k in range(ns):
                        d += Nt[i, k] * Nt[j, k] * sw[S_DE, k]
                    J[1 + i, 1 + j] -= d
    out[OUT_LIFT] = lift
    out[OUT_DRAG] = drag
    out[OUT_EP] = Ep
    out[OUT_QPHI_I] = dTh_phi[0] * G_Th0 + dTh_phi[1] * G_Th1 + dTh_phi[2] * G_Th2
    out[OUT_QTH_I] = G_Th1
    out[OUT_QPHI_A] = dTh_phi[0] * A_Th0 + dTh_phi[1] * A_Th1 + dTh_phi[2] * A_Th2
    out[OUT_QTH_A] = A_Th1


class Forces(NamedTuple):
    """Generalised forces of one instant, on the body coordinates z and the prescribed phi, theta."""

    G: np.ndarray  # inertial, M q'' + Q_v (Eq. 15)
    K: np.ndarray  # elastic, Q_ela (Eq. 22)
    A: np.ndarray  # aerodynamic, Q_aero (Eq. 29)
    J: np.ndarray  # d(G + K - A)/dz'' + cv d/dz' + cq d/dz
    lift: float
    drag: float
    E_k: float
    E_p: float
    Q_phi_inertial: float
    Q_theta_inertial: float
    Q_phi_aero: float
    Q_theta_aero: float


def evaluate(M: ModelArrays, frame, z, zd, zdd, cv: float = 0.0, cq: float = 0.0) -> Forces:
    """Python-level call of :func:`assemble`; frame = (phi, theta, phid, thetad, phidd, thetadd)."""
    nz = M.nz
    z, zd, zdd = (np.ascontiguousarray(np.asarray(v, dtype=float).reshape(nz)) for v in (z, zd, zdd))
    G, Kf, A = np.empty(nz), np.empty(nz), np.empty(nz)
    J = np.empty((nz, nz))
    out = np.empty(OUT_SIZE)
    fr = frame_state(*map(float, frame))
    assemble_frame(M, fr, z, zd, zdd, float(cv), float(cq), True, G, Kf, A, J, out, workspace(M))
    out[OUT_EK] = kinetic_energy(M, fr[1], z, zd)
    return Forces(G, Kf, A, J, *out[:8])


def mass_matrix(M: ModelArrays, frame, z, added_mass: bool = True) -> np.ndarray:
    """Effective mass matrix on the body coordinates, M^w (+ M^am if ``added_mass``) (Eq. 13, 29-30).

    frame = (phi, theta, phid, thetad, phidd, thetadd); z the body coordinates. The mass matrix is d G/d z''
    (and -d A/d z'' for the added mass), which is what :func:`assemble` returns as J with cv = cq = 0.
    """
    if not added_mass and M.rho_f > 0.0:
        M = M._replace(rho_f=0.0)
    nz = M.nz
    return evaluate(M, frame, z, np.zeros(nz), np.zeros(nz)).J


def velocity_forces(M: ModelArrays, frame, z, zd) -> np.ndarray:
    """Q_v on the body coordinates (Eq. 16): the inertial forces at zero accelerations of all coordinates."""
    phi, theta, phid, thetad = (float(v) for v in frame[:4])
    nz = M.nz
    return evaluate(M._replace(rho_f=0.0), (phi, theta, phid, thetad, 0.0, 0.0), z, zd, np.zeros(nz)).G
