"""Quasi-steady strip loads (paper Appendix A, Eq. A.1-A.8) and their generalised forces (Eq. 25-29).

This module is the single source of the aerodynamic model: the reduced model and the Exudyn reference both
call :func:`strip_loads` (or its scalar kernel :func:`qs_terms`) with the kinematics of a strip's chord.

Reading (``docs/theory.md``): the pitching axis is the leading edge, so d_hat = 0; a chord
point sits at z_e in [-c, 0]; v_bar = sqrt(v_ye^2 + v_ze^2); alpha = arccos(v_ze / v_bar) in [0, pi];
C_rot = C_trans(pi/2). The coupling and added-mass terms are kept as their two parts (I and II), each at its own
centre of pressure (Eq. A.6, A.7): with d_hat = 0 the two coupling parts cancel in force beyond alpha = pi/2 but
not in moment. Centres of pressure are distances behind the leading edge, in chords.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit, njit_inline

#: the six load parts, in the order of the arrays returned here
TERM_NAMES = ("trans", "rot", "coupl_I", "coupl_II", "am_I", "am_II")
N_TERMS = 6


def force_coefficient_slope(aspect_ratio: float) -> float:
    """K with C_trans = K sin(alpha) (Eq. A.3): K = 2 pi AR / (2 + sqrt(AR^2 + 4)); C_rot = K (alpha = pi/2)."""
    return 2.0 * math.pi * aspect_ratio / (2.0 + math.sqrt(aspect_ratio**2 + 4.0))


@njit
def qs_terms(vy, vz, wx, ay, alx, chord, K, rho, F, d):
    """Force per unit span [N/m] of each load part along y_e, and its centre of pressure [chords] (Eq. A.2-A.7).

    Inputs are the strip chord's v_ye, v_ze [m/s], omega_xe [rad/s], a_ye [m/s^2], alpha_xe [rad/s^2];
    chord [m]; K of Eq. A.3 [-]; fluid density rho [kg/m^3]. Writes F[0:6] and d[0:6].
    """
    c = chord
    vbar = math.sqrt(vy * vy + vz * vz)
    # translation (Eq. A.2-A.3): -sgn(v_y) rho/2 v_bar^2 K sin(alpha) c, with sin(alpha) = |v_y| / v_bar
    F[0] = -0.5 * rho * c * K * vy * vbar
    d[0] = math.atan2(abs(vy), vz) / math.pi if vbar > 0.0 else 0.5
    # rotation (Eq. A.4) with d_hat = 0: the chord spans z_e in [-c, 0], sgn(z_e) = -1
    F[1] = -rho * K * c**3 / 6.0 * wx * abs(wx)
    d[1] = 0.75
    # translation-rotation coupling (Eq. A.5-A.6), d_hat = 0
    q = math.pi * rho * c * c * wx * vz
    if vz >= 0.0:  # alpha <= pi/2: the flow meets the leading edge first
        F[2] = -0.75 * q
        d[2] = 0.25
        d[3] = 0.75
    else:  # alpha > pi/2: the flow comes from the trailing edge
        F[2] = 0.25 * q
        d[2] = 0.75
        d[3] = 0.25
    F[3] = -0.25 * q
    # added mass (Eq. A.7), d_hat = 0
    F[4] = -0.25 * math.pi * rho * c * c * ay
    d[4] = 0.5
    F[5] = -0.125 * math.pi * rho * c**3 * alx
    d[5] = 9.0 / 16.0


@njit
def qs_moment_derivatives(vy, vz, wx, chord, K, rho, F, d):
    """Derivatives of a strip's moment about the leading edge, M = c sum_k F_k d_k (Eq. 27-28).

    F, d: the parts and centres of pressure :func:`qs_terms` computed for the same kinematics. Returns
    (dM/dv_ye, dM/dv_ze, dM/domega_xe, dM/da_ye, dM/dalpha_xe): the consistent Jacobian of Newton's iterations.
    """
    c = chord
    vbar = math.sqrt(vy * vy + vz * vz)
    a = 0.5 * rho * c * K
    if vbar > 0.0:
        dF0_vy = -a * (vbar + vy * vy / vbar)
        dF0_vz = -a * vy * vz / vbar
        sgn_vy = 1.0 if vy > 0.0 else (-1.0 if vy < 0.0 else 0.0)
        dd0_vy = sgn_vy * vz / (math.pi * vbar * vbar)
        dd0_vz = -abs(vy) / (math.pi * vbar * vbar)
    else:
        dF0_vy = dF0_vz = dd0_vy = dd0_vz = 0.0
    pq = math.pi * rho * c * c
    cI = -0.75 if vz >= 0.0 else 0.25  # F2 = cI q, F3 = -q/4 with q = pi rho c^2 omega_x v_z
    cc = cI * d[2] - 0.25 * d[3]
    dM_vy = c * (dF0_vy * d[0] + F[0] * dd0_vy)
    dM_vz = c * (dF0_vz * d[0] + F[0] * dd0_vz + cc * pq * wx)
    dM_wx = c * (-rho * K * c**3 / 3.0 * abs(wx) * d[1] + cc * pq * vz)
    dM_ay = c * (-0.25 * math.pi * rho * c * c) * d[4]
    dM_alx = c * (-0.125 * math.pi * rho * c**3) * d[5]
    return dM_vy, dM_vz, dM_wx, dM_ay, dM_alx


@njit
def qs_pitch_moment(vy, vz, wx, ay, alx, chord, K, rho):
    """Moment per unit span about the leading edge, M = c sum_k F_k d_k [N m/m] (Eq. 27-28), and its derivatives.

    Returns (M, dM/dv_ye, dM/dv_ze, dM/domega_xe, dM/da_ye, dM/dalpha_xe).
    """
    F = np.empty(N_TERMS)
    d = np.empty(N_TERMS)
    qs_terms(vy, vz, wx, ay, alx, chord, K, rho, F, d)
    M = 0.0
    for k in range(N_TERMS):
        M += chord * F[k] * d[k]
    dvy, dvz, dwx, day, dalx = qs_moment_derivatives(vy, vz, wx, chord, K, rho, F, d)
    return M, dvy, dvz, dwx, day, dalx


@njit
def _strip_loads_loop(v_e, omega_e, a_e, alpha_e, chord, K, rho, F, d):
    for j in range(v_e.shape[0]):
        qs_terms(v_e[j, 1], v_e[j, 2], omega_e[j, 0], a_e[j, 1], alpha_e[j, 0], chord, K, rho, F[j], d[j])


def strip_loads(v_e, omega_e, a_e, alpha_e, chord: float, aspect_ratio: float, rho_f: float):
    """Quasi-steady loads of a set of strips from their chord kinematics in the elastic frame (Appendix A).

    v_e, omega_e, a_e, alpha_e: arrays of shape (n, 3) [m/s, rad/s, m/s^2, rad/s^2] (Eq. 6-9), taken at each
    strip's point on the pitching axis (the leading edge). Returns (F, d): F[j, k] is the force per unit span
    [N/m] of part k (see :data:`TERM_NAMES`) along the strip's y_e axis, d[j, k] its centre of pressure behind
    the leading edge [chords]; the strip's load is F[j].sum() e_ye per unit span (Eq. 25-26), acting at
    [x_e, 0, -c d] in the elastic frame (Eq. 28).
    """
    arrs = [np.ascontiguousarray(np.atleast_2d(np.asarray(a, dtype=float))) for a in (v_e, omega_e, a_e, alpha_e)]
    n = arrs[0].shape[0]
    for name, arr in zip(("v_e", "omega_e", "a_e", "alpha_e"), arrs):
        if arr.shape != (n, 3):
            raise ValueError(f"strip_loads: {name} must have shape ({n}, 3), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"strip_loads: {name} contains NaN or inf")
    F = np.empty((n, N_TERMS))
    d = np.empty((n, N_TERMS))
    _strip_loads_loop(*arrs, float(chord), force_coefficient_slope(float(aspect_ratio)), float(rho_f), F, d)
    return F, d


@njit_inline
def qs_strip(vy, vz, vbar, d0, wx, ay, alx, chord, K, rho):
    """Resultant of the six load parts of one strip and its moment about the leading edge (Eq. A.2-A.7, 27-28),
    with the derivatives Newton's Jacobian needs; the same numbers as :func:`qs_terms` + :func:`qs_moment_derivatives`.

    vy, vz, wx, ay, alx as in :func:`qs_terms`; vbar = sqrt(vy^2 + vz^2) [m/s] and d0 = alpha / pi [-] (the
    translational centre of pressure, Eq. A.3) are given by the caller, which knows them without sqrt or atan2
    (see :func:`rom.model.assemble`). Returns (F [N/m] along y_e, M [N m/m] about the LE, dM/dpsi at fixed
    omega_xe, a_ye, alpha_xe with dv_ye/dpsi = v_ze and dv_ze/dpsi = -v_ye, dM/domega_xe, dM/da_ye, dM/dalpha_xe).
    """
    c = chord
    a = 0.5 * rho * c * K
    b = rho * K * c**3 / 6.0
    pq = math.pi * rho * c * c
    F0 = -a * vy * vbar  # translation (Eq. A.2-A.3), at d0
    F1 = -b * wx * abs(wx)  # rotation (Eq. A.4), at 3/4
    q = pq * wx * vz  # coupling (Eq. A.5-A.6): parts I + II; their force cancels when the flow comes from the TE
    lead = vz >= 0.0
    Fc = -q if lead else 0.0
    cc = -0.375 if lead else 0.125  # (-3/4 * 1/4 - 1/4 * 3/4) or (1/4 * 3/4 - 1/4 * 1/4): moment of I + II / (c q)
    F4 = -0.25 * pq * ay  # added mass I (Eq. A.7), at 1/2
    F5 = -0.125 * pq * c * alx  # added mass II, at 9/16
    F = F0 + F1 + Fc + F4 + F5
    M = c * (F0 * d0 + 0.75 * F1 + cc * q + 0.5 * F4 + 0.5625 * F5)
    # d(F0 d0)/dpsi = -a vbar vz d0 + F0 sgn(vy)/pi = -a vbar (vz d0 + |vy|/pi) (vbar does not depend on psi)
    dM_psi = c * (-a * vbar * (vz * d0 + abs(vy) / math.pi) - cc * pq * wx * vy)
    dM_wx = c * (-1.5 * b * abs(wx) + cc * pq * vz)
    dM_ay = -0.125 * c * pq
    dM_alx = -0.0703125 * c * c * pq  # c * 9/16 * (-1/8) pi rho c^3
    return F, M, dM_psi, dM_wx, dM_ay, dM_alx
