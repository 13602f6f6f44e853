"""The coupling of the pieces: equations of motion of the wing with prescribed rotations (Eq. 30-34).

Coordinates. The full q of Eq. 10 is [phi, theta, eta, q_1..q_n, u_tip]. Sweep and heave are always prescribed
(they move the frame A); the "body" coordinates z = [eta, q_1..q_n, u_tip] (z = [eta] for a rigid wing) are free,
except eta when the pitch is prescribed too. Each chord's local variables are linear in z:
psi(x) = eta + N(x) . q and s(x) = x (1 + u_tip/R), so every generalised force is an integral over the span of a
chord-level force times the rows B_psi(x) = [1, N(x), 0] and B_s(x) = [0, 0, x/R].

Residual. :func:`assemble` evaluates, for one instant, the body residual G + K - A (inertial, elastic and
aerodynamic generalised forces: Eq. 30 as M q'' + Q_v + Q_ela - Q_aero = Q_drive), the moments of the inertial
and aerodynamic forces on the frame A (which give the drive torques of Eq. 32), and the Newmark-effective
Jacobian d(G + K - A)/dz'' = d/dz'' + cv d/dz' + cq d/dz, analytic throughout.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .jit import njit
from .aero import N_TERMS, force_coefficient_slope, qs_moment_derivatives, qs_terms
from .inertia import station_inertia, station_kinetic_energy
from .kinematics import chord_load_rates, frame_rates
from .params import Case
from .structure import assemble_strain_energy
from .twist import shape_functions


class ModelArrays(NamedTuple):
    """Everything the kernels need about one wing, precomputed once per design (SI units)."""

    n: int  # twist DOFs (0 for a rigid wing)
    nz: int  # body coordinates: 1 (rigid) or n + 2
    span: float  # R [m]
    chord: float  # c [m]
    m0: float  # mu c [kg/m]
    m1: float  # -mu c^2/2 [kg]
    m2: float  # mu c^3/3 [kg m]
    Dm: float  # E h/(1-nu^2) [N/m]
    Db: float  # E h^3/(12 (1-nu^2)) [N m]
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


def build_model(case: Case) -> ModelArrays:
    """Precompute quadrature, shape functions and constants of a case."""
    w, m, s = case.wing, case.model, case.solver
    R, c, mu = w.span, w.chord, w.areal_density
    n = 0 if m.rigid else m.order
    ng = s.gauss_points or 2 * n + 4
    xi, wi = np.polynomial.legendre.leggauss(ng)
    xg = 0.5 * R * (xi + 1.0)
    wg = 0.5 * R * wi
    xs = (np.arange(s.strips) + 0.5) * R / s.strips
    ws = np.full(s.strips, R / s.strips)
    if n:
        Ng, dNg, ddNg = shape_functions(xg, n, R)
        Ns = shape_functions(xs, n, R)[0]
    else:
        Ng = dNg = ddNg = np.zeros((ng, 0))
        Ns = np.zeros((s.strips, 0))
    return ModelArrays(
        n=n, nz=1 if m.rigid else n + 2, span=R, chord=c,
        m0=mu * c, m1=-mu * c * c / 2.0, m2=mu * c**3 / 3.0,
        Dm=w.membrane_stiffness, Db=w.bending_stiffness, nu=w.poisson_ratio, k_eta=w.root_stiffness,
        rho_f=case.fluid.density, K=force_coefficient_slope(w.aspect_ratio),
        xg=xg, wg=wg, Ng=np.ascontiguousarray(Ng), dNg=np.ascontiguousarray(dNg),
        ddNg=np.ascontiguousarray(ddNg), xs=xs, ws=ws, Ns=np.ascontiguousarray(Ns))


# indices into the ``out`` vector of :func:`assemble`
OUT_LIFT, OUT_DRAG, OUT_EK, OUT_EP, OUT_QPHI_I, OUT_QTH_I, OUT_QPHI_A, OUT_QTH_A, OUT_SIZE = range(9)


@njit
def assemble(M, phi, theta, phid, thetad, phidd, thetadd, z, zd, zdd, cv, cq, want_jac, G, Kf, A, J, out, work):
    """Generalised forces of one instant (Eq. 30-32) and their Newmark-effective Jacobian.

    M: ModelArrays; phi, theta and rates: prescribed frame [rad, rad/s, rad/s^2]; z, zd, zdd: body coordinates.
    Writes G (inertial, M q'' + Q_v, Eq. 15), Kf (elastic, Q_ela incl. the root spring, Eq. 18-22) and A
    (aerodynamic, Q_aero, Eq. 27-29) on z; J = d(G + Kf - A)/dz'' (cv = gamma h, cq = beta h^2) if want_jac;
    and out[:] = lift, drag [N] (Eq. A.8), E_k, E_p [J] (Eq. 12, 17), and the inertial and aerodynamic
    generalised forces on phi and theta [N m]. ``work`` is scratch space from :func:`workspace`.
    """
    nz, n = M.nz, M.n
    R, c = M.span, M.chord
    has_u = nz > 1
    R_A, Om, Omd, dTh_phi = frame_rates(phi, theta, phid, thetad, phidd, thetadd)
    Bp, Bs, F, dcp, grad, hess = work
    for i in range(nz):
        G[i] = 0.0
        Kf[i] = 0.0
        A[i] = 0.0
        Bs[i] = 0.0
        for j in range(nz):
            J[i, j] = 0.0
    Bp[0] = 1.0
    G_Th0 = G_Th1 = G_Th2 = 0.0
    A_Th0 = A_Th1 = A_Th2 = 0.0
    u, ud, udd = (z[nz - 1], zd[nz - 1], zdd[nz - 1]) if has_u else (0.0, 0.0, 0.0)
    Ek = 0.0
    # inertia, spanwise Gauss quadrature (Eq. 13-16)
    for k in range(M.xg.shape[0]):
        x, w = M.xg[k], M.wg[k]
        psi, psid, psidd = z[0], zd[0], zdd[0]
        for j in range(n):
            psi += M.Ng[k, j] * z[1 + j]
            psid += M.Ng[k, j] * zd[1 + j]
            psidd += M.Ng[k, j] * zdd[1 + j]
            Bp[1 + j] = M.Ng[k, j]
        s, sd, sdd = x * (1.0 + u / R), x * ud / R, x * udd / R
        if has_u:
            Bs[nz - 1] = x / R
        g_psi, g_s, gT, D = station_inertia(Om, Omd, psi, psid, psidd, s, sd, sdd, M.m0, M.m1, M.m2, cv, cq)
        Ek += w * station_kinetic_energy(Om, psi, psid, s, sd, M.m0, M.m1, M.m2)
        for i in range(nz):
            G[i] += w * (Bp[i] * g_psi + Bs[i] * g_s)
        G_Th0 += w * gT[0]
        G_Th1 += w * gT[1]
        G_Th2 += w * gT[2]
        if want_jac:
            for i in range(nz):
                for j in range(nz):
                    J[i, j] += w * (Bp[i] * (D[0] * Bp[j] + D[1] * Bs[j]) + Bs[i] * (D[2] * Bp[j] + D[3] * Bs[j]))
    # elasticity (Eq. 17-22): root spring on eta, plate energy on (q, u_tip)
    Ep = 0.5 * M.k_eta * z[0] * z[0]
    Kf[0] = M.k_eta * z[0]
    J[0, 0] += cq * M.k_eta
    if has_u:
        Ep += assemble_strain_energy(z[1:n + 1], u, R, c, M.Dm, M.Db, M.nu, M.wg, M.Ng, M.dNg, M.ddNg, grad, hess)
        for i in range(n + 1):
            Kf[1 + i] = grad[i]
            for j in range(n + 1):
                J[1 + i, 1 + j] += cq * hess[i, j]
    # quasi-steady aerodynamics on the strips (Eq. 25-29, Appendix A)
    lift = 0.0
    drag = 0.0
    if M.rho_f > 0.0:
        for k in range(M.xs.shape[0]):
            x, w = M.xs[k], M.ws[k]
            psi, psid, psidd = z[0], zd[0], zdd[0]
            for j in range(n):
                psi += M.Ns[k, j] * z[1 + j]
                psid += M.Ns[k, j] * zd[1 + j]
                psidd += M.Ns[k, j] * zdd[1 + j]
                Bp[1 + j] = M.Ns[k, j]
            cp, sp = math.cos(psi), math.sin(psi)
            vy, vz, wx, ay, alx, kvy, kvz, kay = chord_load_rates(Om, Omd, cp, sp, psid, psidd, x)
            qs_terms(vy, vz, wx, ay, alx, c, M.K, M.rho_f, F, dcp)
            Ftot = 0.0
            Mx = 0.0  # moment about the leading edge (the strip's own pitch), Eq. 27-28
            for i in range(N_TERMS):
                Ftot += F[i]
                Mx += c * dcp[i] * F[i]
            Mz = x * Ftot  # moment about z_e of the forces at [x, 0, -c d]
            # strip moment vector [Mx, 0, Mz]_e in A components: R_x(psi) [Mx, 0, Mz]
            A_Th0 += w * Mx
            A_Th1 += w * (-sp * Mz)
            A_Th2 += w * (cp * Mz)
            for i in range(nz):
                A[i] += w * Bp[i] * Mx
            f_A1 = w * Ftot * cp  # force along y_e = [0, cos psi, sin psi]_A
            f_A2 = w * Ftot * sp
            lift += R_A[2][1] * f_A1 + R_A[2][2] * f_A2
            drag += R_A[1][1] * f_A1 + R_A[1][2] * f_A2
            if want_jac:
                dvy, dvz, dwx, day, dalx = qs_moment_derivatives(vy, vz, wx, c, M.K, M.rho_f, F, dcp)
                Deff = w * (dalx + cv * dwx + cq * (dvy * kvy + dvz * kvz + day * kay))
                for i in range(nz):
                    for j in range(nz):
                        J[i, j] -= Deff * Bp[i] * Bp[j]
    out[OUT_LIFT] = lift
    out[OUT_DRAG] = drag
    out[OUT_EK] = Ek
    out[OUT_EP] = Ep
    out[OUT_QPHI_I] = dTh_phi[0] * G_Th0 + dTh_phi[1] * G_Th1 + dTh_phi[2] * G_Th2
    out[OUT_QTH_I] = G_Th1
    out[OUT_QPHI_A] = dTh_phi[0] * A_Th0 + dTh_phi[1] * A_Th1 + dTh_phi[2] * A_Th2
    out[OUT_QTH_A] = A_Th1


@njit
def workspace(M):
    """Scratch arrays for :func:`assemble` (allocated once per time loop, not per call)."""
    return (np.zeros(M.nz), np.zeros(M.nz), np.empty(N_TERMS), np.empty(N_TERMS), np.empty(M.n + 1),
            np.empty((M.n + 1, M.n + 1)))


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
    assemble(M, *map(float, frame), z, zd, zdd, float(cv), float(cq), True, G, Kf, A, J, out, workspace(M))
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
