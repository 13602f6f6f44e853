"""Rotations, frames and chord kinematics (paper Sec. 2.1, Eq. 1-9).

Frames: inertial ``i``; the sweep-heave frame ``A`` = R_phi R_theta (called x_theta y_theta z_theta rotated by
phi in the paper); the co-rotating frame ``c`` = A R_eta; the elastic frame ``e`` of a chord = c R_x(eta_ela).
Because pitch and twist both turn about the leading edge (x axis), R_eta R_e = R_x(psi) with the chord's total
pitch psi = eta + eta_ela(x). A chord is therefore fully described by psi and its spanwise position s along the
leading edge; everything below is written in those two "local" variables.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit


@njit
def rot_x(a):
    """R_eta (Eq. 1): rotation about x by a [rad]; also the twist rotation R_e."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@njit
def rot_y(a):
    """R_theta (Eq. 1): heave rotation about y by a [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@njit
def rot_z(a):
    """R_phi (Eq. 1): sweep rotation about z by a [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@njit
def frame_rates(phi, theta, phid, thetad, phidd, thetadd):
    """Frame A = R_phi R_theta (Eq. 1): its rotation to inertial (rows), angular velocity and acceleration in A
    components (Eq. 8-9), and the virtual rotation per unit virtual sweep, R_theta^T e_z; all as tuples.

    The virtual rotation of a virtual heave is e_y.
    """
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(phi), math.cos(phi)
    R_A = ((cp * ct, -sp, cp * st), (sp * ct, cp, sp * st), (-st, 0.0, ct))
    Om_A = (-st * phid, thetad, ct * phid)
    Omd_A = (-ct * thetad * phid - st * phidd, thetadd, -st * thetad * phid + ct * phidd)
    dTheta_phi = (-st, 0.0, ct)
    return R_A, Om_A, Omd_A, dTheta_phi


@njit
def sweep_heave_frame(phi, theta, phid, thetad, phidd, thetadd):
    """:func:`frame_rates` as numpy arrays: (R_A_to_i (3, 3), Om_A, Omd_A, dTheta_phi) (Eq. 1, 8-9)."""
    R_A, Om, Omd, dTh = frame_rates(phi, theta, phid, thetad, phidd, thetadd)
    R = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R[i, j] = R_A[i][j]
    return R, np.array(Om), np.array(Omd), np.array(dTh)


@njit
def chord_rates(Om_A, Omd_A, psi, psid, psidd, x):
    """Chord kinematics in its elastic frame (Eq. 6-9), as 3-tuples (v_e, omega_e, a_e, alpha_e).

    The chord at span position x [m] (its point on the pitching axis, [x, 0, 0]_e) has total pitch psi [rad].
    omega_e = R_x(psi)^T Om_A + [psid, 0, 0] (Eq. 8); v_e = omega_e x (x e_x) (Eq. 6); a_e = R^T R'' [x,0,0]
    (Eq. 7); alpha_e is the exact time derivative of omega_e (it equals Eq. 9's alpha_xe when the heave rate is 0).
    """
    c, s = math.cos(psi), math.sin(psi)
    wx = Om_A[0] + psid
    wy = c * Om_A[1] + s * Om_A[2]
    wz = -s * Om_A[1] + c * Om_A[2]
    ax = Omd_A[0] + psidd
    ay = c * Omd_A[1] + s * Omd_A[2] + psid * wz
    az = -s * Omd_A[1] + c * Omd_A[2] - psid * wy
    v_e = (0.0, x * wz, -x * wy)
    w_e = (wx, wy, wz)
    a_e = (-x * (wy * wy + wz * wz), x * (az + wx * wy), x * (-ay + wx * wz))
    return v_e, w_e, a_e, (ax, ay, az)


@njit
def chord_kinematics(Om_A, Omd_A, psi, psid, psidd, x):
    """:func:`chord_rates` as four numpy 3-vectors (v_e, omega_e, a_e, alpha_e) (Eq. 6-9)."""
    Om = (Om_A[0], Om_A[1], Om_A[2])
    Omd = (Omd_A[0], Omd_A[1], Omd_A[2])
    v, w, a, al = chord_rates(Om, Omd, psi, psid, psidd, x)
    return np.array(v), np.array(w), np.array(a), np.array(al)


@njit
def chord_load_rates(Om_A, Omd_A, cos_psi, sin_psi, psid, psidd, x):
    """The five chord rates the strip loads use (Eq. 6-9) and their derivatives with respect to psi.

    Returns (v_ye, v_ze, omega_xe, a_ye, alpha_xe, dv_ye/dpsi, dv_ze/dpsi, da_ye/dpsi) for the chord at span x [m]
    with total pitch psi (given by its cosine and sine), at fixed psid, psidd: the same values as
    :func:`chord_rates`, with d v_ye/d psi = v_ze, d v_ze/d psi = -v_ye; omega_xe and alpha_xe depend only on psid
    and psidd (with unit derivative), and a_ye = x (-sin psi Omd_y + cos psi Omd_z + Om_x omega_ye) not on psid.
    """
    c, s = cos_psi, sin_psi
    wx = Om_A[0] + psid
    wy = c * Om_A[1] + s * Om_A[2]
    wz = -s * Om_A[1] + c * Om_A[2]
    ay = x * (-s * Omd_A[1] + c * Omd_A[2] + Om_A[0] * wy)
    day = x * (-c * Omd_A[1] - s * Omd_A[2] + Om_A[0] * wz)
    return x * wz, -x * wy, wx, ay, Omd_A[0] + psidd, -x * wy, -x * wz, day


def strip_frames(phi, theta, psi):
    """R_{e->i} = R_phi R_theta R_eta R_e (Eq. 6) for arrays of chords: shape (..., 3, 3). Vectorised numpy."""
    phi, theta, psi = np.broadcast_arrays(np.asarray(phi, float), np.asarray(theta, float), np.asarray(psi, float))
    out = np.empty(phi.shape + (3, 3))
    for idx in np.ndindex(phi.shape):
        out[idx] = rot_z(phi[idx]) @ rot_y(theta[idx]) @ rot_x(psi[idx])
    return out
