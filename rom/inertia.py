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
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import njit


@njit
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit
def station_inertia(Om, Omd, psi, psid, psidd, s, sd, sdd, m0, m1, m2, cv, cq, g_Theta, D):
    """Inertial forces of one chord per unit span (Eq. 13-16 in the chord's local variables psi and s).

    Om, Omd: angular velocity and acceleration of frame A in its components [rad/s, rad/s^2]; psi [rad] and
    s [m] with their rates; m0, m1, m2: chordwise mass moments [kg/m, kg, kg m].
    Returns (g_psi [N m/m], g_s [N/m]); writes g_Theta (3,), the moment of the inertial forces about the origin in
    A components [N m/m], and D (2, 2), the Newmark-effective derivatives
    D[a, b] = d g_a/d b'' + cv d g_a/d b' + cq d g_a/d b for a, b in (psi, s).
    """
    c, sn = math.cos(psi), math.sin(psi)
    ex = np.array([1.0, 0.0, 0.0])
    n = np.array([0.0, -sn, c])
    t = np.array([0.0, -c, -sn])
    Om_ex = _cross(Om, ex)
    Om_n = _cross(Om, n)
    Om_t = _cross(Om, t)
    b0 = _cross(Omd, ex) + _cross(Om, Om_ex)  # d a0 / d s
    a0 = s * b0 + 2.0 * sd * Om_ex + sdd * ex
    a1 = _cross(Omd, n) + _cross(Om, Om_n) + 2.0 * psid * Om_t + psidd * t - psid * psid * n
    g_psi = m1 * np.dot(t, a0) + m2 * np.dot(t, a1)
    g_s = m0 * a0[0] + m1 * a1[0]
    f0 = m0 * a0 + m1 * a1  # chord's inertial force resultant
    f1 = m1 * a0 + m2 * a1  # its first chordwise moment
    r = s * ex
    g_Theta[:] = _cross(r, f0) + _cross(n, f1)
    # local derivatives (t . e_x = 0 decouples the psi and s accelerations; t . (Om x t) = 0)
    da1_dpsi = _cross(Omd, t) + _cross(Om, Om_t) - 2.0 * psid * Om_n - psidd * n - psid * psid * t
    dgpsi_dpsi = -m1 * np.dot(n, a0) - m2 * np.dot(n, a1) + m2 * np.dot(t, da1_dpsi)
    dgpsi_ds = m1 * np.dot(t, b0)
    dgpsi_dsd = 2.0 * m1 * np.dot(t, Om_ex)
    dgs_dpsi = m1 * da1_dpsi[0]
    dgs_dpsid = 2.0 * m1 * Om_t[0]
    dgs_ds = m0 * b0[0]
    D[0, 0] = m2 + cq * dgpsi_dpsi
    D[0, 1] = cv * dgpsi_dsd + cq * dgpsi_ds
    D[1, 0] = cv * dgs_dpsid + cq * dgs_dpsi
    D[1, 1] = m0 + cq * dgs_ds
    return g_psi, g_s


@njit
def station_kinetic_energy(Om, psi, psid, s, sd, m0, m1, m2):
    """Kinetic energy of one chord per unit span [J/m] (Eq. 12): v(z) = v0 + z v1 integrated over the chord."""
    c, sn = math.cos(psi), math.sin(psi)
    ex = np.array([1.0, 0.0, 0.0])
    n = np.array([0.0, -sn, c])
    t = np.array([0.0, -c, -sn])
    v0 = s * _cross(Om, ex) + sd * ex
    v1 = _cross(Om, n) + psid * t
    return 0.5 * (m0 * np.dot(v0, v0) + 2.0 * m1 * np.dot(v0, v1) + m2 * np.dot(v1, v1))
