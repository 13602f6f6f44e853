"""Wing inertia: kinetic energy and generalised inertial forces M q'' + Q_v (Eq. 12-16).

A chord at span x0 is a straight line (Eq. 3): in the sweep-heave frame A its points are
p(z) = s e_x + z n(psi), with n = [0, -sin psi, cos psi], s = x0 (1 + u_tip/R) and z in [-c, 0]. The absolute
acceleration, in A components, is linear in z: a(z) = a0 + z a1 with

    a0 = s (Omd x e_x + Om x (Om x e_x)) + 2 s' Om x e_x + s'' e_x
    a1 = Omd x n + Om x (Om x n) + 2 psi' Om x t + psi'' t - psi'^2 n,      t = dn/dpsi = [0, -cos psi, -sin psi]

so the chordwise integrals of the d'Alembert forces are closed-form moments of the areal density mu = rho_w h:
m0 = mu c, m1 = -mu c^2/2, m2 = mu c^3/3 (per unit span). The virtual work of the inertial forces of a chord,
per unit span, is  g_psi dpsi + g_s ds + g_Theta . dTheta  (dTheta a virtual rotation of frame A), which is the
Lagrange left-hand side M q'' + Q_v of Eq. 15-16 projected on the chord's local variables (psi, s).

3-vectors are tuples here (no heap allocation in the compiled time loop).
"""
from __future__ import annotations

import math

from .jit import njit, njit_inline


@njit_inline
def cross(a, b):
    """a x b of two 3-tuples."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit_inline
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit_inline
def lin(ca, a, cb, b):
    """ca a + cb b of two 3-tuples."""
    return (ca * a[0] + cb * b[0], ca * a[1] + cb * b[1], ca * a[2] + cb * b[2])


@njit_inline
def station_inertia(Om, Omd, cos_psi, sin_psi, psid, psidd, s, sd, sdd, m0, m1, m2, cv, cq):
    """Inertial forces of one chord per unit span (Eq. 13-16 in the chord's local variables psi and s).

    Om, Omd: angular velocity and acceleration of frame A in its components [rad/s, rad/s^2] (3-tuples); psi
    [rad] (given by its cosine and sine, which the caller shares with other terms) and s [m] with their rates;
    m0, m1, m2: chordwise mass moments [kg/m, kg, kg m].
    Returns (g_psi [N m/m], g_s [N/m], g_Theta, D): g_Theta is the moment of the inertial forces about the
    origin in A components [N m/m]; D = (D_pp, D_ps, D_sp, D_ss) the Newmark-effective derivatives
    D_ab = d g_a/d b'' + cv d g_a/d b' + cq d g_a/d b for a, b in (psi, s).
    """
    c, sn = cos_psi, sin_psi
    ex = (1.0, 0.0, 0.0)
    n = (0.0, -sn, c)
    t = (0.0, -c, -sn)
    Om_ex = cross(Om, ex)
    Om_n = cross(Om, n)
    Om_t = cross(Om, t)
    b0 = lin(1.0, cross(Omd, ex), 1.0, cross(Om, Om_ex))  # d a0 / d s
    a0 = lin(s, b0, 2.0 * sd, Om_ex)
    a0 = (a0[0] + sdd, a0[1], a0[2])
    a1 = lin(1.0, cross(Omd, n), 1.0, cross(Om, Om_n))
    a1 = lin(1.0, a1, 2.0 * psid, Om_t)
    a1 = lin(1.0, a1, 1.0, lin(psidd, t, -psid * psid, n))
    g_psi = m1 * dot(t, a0) + m2 * dot(t, a1)
    g_s = m0 * a0[0] + m1 * a1[0]
    f0 = lin(m0, a0, m1, a1)  # chord's inertial force resultant
    f1 = lin(m1, a0, m2, a1)  # its first chordwise moment
    r0 = cross((s, 0.0, 0.0), f0)
    r1 = cross(n, f1)
    g_Theta = (r0[0] + r1[0], r0[1] + r1[1], r0[2] + r1[2])
    # local derivatives (t . e_x = 0 decouples the psi and s accelerations; t . (Om x t) = 0)
    da1 = lin(1.0, cross(Omd, t), 1.0, cross(Om, Om_t))
    da1 = lin(1.0, da1, -2.0 * psid, Om_n)
    da1 = lin(1.0, da1, 1.0, lin(-psidd, n, -psid * psid, t))
    dgpsi_dpsi = -m1 * dot(n, a0) - m2 * dot(n, a1) + m2 * dot(t, da1)
    dgpsi_ds = m1 * dot(t, b0)
    dgpsi_dsd = 2.0 * m1 * dot(t, Om_ex)
    dgs_dpsi = m1 * da1[0]
    dgs_dpsid = 2.0 * m1 * Om_t[0]
    dgs_ds = m0 * b0[0]
    D = (m2 + cq * dgpsi_dpsi, cv * dgpsi_dsd + cq * dgpsi_ds, cv * dgs_dpsid + cq * dgs_dpsi, m0 + cq * dgs_ds)
    return g_psi, g_s, g_Theta, D


@njit_inline
def station_kinetic_energy(Om, psi, psid, s, sd, m0, m1, m2):
    """Kinetic energy of one chord per unit span [J/m] (Eq. 12): v(z) = v0 + z v1 integrated over the chord."""
    c, sn = math.cos(psi), math.sin(psi)
    n = (0.0, -sn, c)
    t = (0.0, -c, -sn)
    v0 = lin(s, cross(Om, (1.0, 0.0, 0.0)), 1.0, (sd, 0.0, 0.0))
    v1 = lin(1.0, cross(Om, n), psid, t)
    return 0.5 * (m0 * dot(v0, v0) + 2.0 * m1 * dot(v0, v1) + m2 * dot(v1, v1))
