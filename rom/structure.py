"""Nonlinear plate strain energy of the twist model (Eq. 17-22).

With the displacement of Eq. 3 the strains of Eq. 20 reduce, exactly, to (e = eta_ela, e' = d e/dx, y = thickness
coordinate, z = chord coordinate in [-c, 0], eps0 = u_tip / R):

    eps_x  = eps0 + eps0^2/2 + z^2 e'^2/2 + y z (cos e e'' - sin e e'^2)
    eps_z  = 0                        (chords stay straight and unstretched)
    gam_xz = 2 y cos(e) e'            (the membrane shear terms cancel)

so the energy density per unit span, integrated in closed form over thickness and chord, is

    f = Dm/2 (c a^2 + 2/3 c^3 a b + c^5/5 b^2) + Db/2 (c^3/3 kappa^2 + 2 (1 - nu) c tau^2)

with a = eps0 + eps0^2/2, b = e'^2/2, kappa = cos e e'' - sin e e'^2, tau = cos e e', Dm = E h/(1-nu^2) and
Db = E h^3/(12 (1-nu^2)). At small twist this is Saint-Venant torsion, G J e'^2 / 2 with J = c h^3/3, plus the
leading edge's warping restraint, D c^3/6 e''^2.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit


@njit
def strain_energy_density(e, e1, e2, eps0, chord, Dm, Db, nu, grad, hess):
    """Energy per unit span f(e, e', e'', eps0) [J/m] of Eq. 19-21, with its gradient and Hessian in place.

    grad (4,) and hess (4, 4) are with respect to (e, e', e'', eps0); units follow (rad, 1/m, 1/m^2, -).
    """
    c = chord
    ce, se = math.cos(e), math.sin(e)
    a = eps0 + 0.5 * eps0 * eps0
    b = 0.5 * e1 * e1
    kap = ce * e2 - se * e1 * e1
    tau = ce * e1
    # membrane part fm(a, b)
    fm = 0.5 * Dm * (c * a * a + 2.0 / 3.0 * c**3 * a * b + c**5 / 5.0 * b * b)
    fm_a = Dm * (c * a + c**3 / 3.0 * b)
    fm_b = Dm * (c**3 / 3.0 * a + c**5 / 5.0 * b)
    fm_aa = Dm * c
    fm_ab = Dm * c**3 / 3.0
    fm_bb = Dm * c**5 / 5.0
    # bending-torsion part fb(kappa, tau)
    kk = Db * c**3 / 3.0
    kt = 2.0 * Db * (1.0 - nu) * c
    fb = 0.5 * kk * kap * kap + 0.5 * kt * tau * tau
    # derivatives of kappa and tau with respect to (e, e1, e2)
    dk = (-se * e2 - ce * e1 * e1, -2.0 * se * e1, ce)
    dt = (-se * e1, ce, 0.0)
    ddk = ((-ce * e2 + se * e1 * e1, -2.0 * ce * e1, -se),
           (-2.0 * ce * e1, -2.0 * se, 0.0),
           (-se, 0.0, 0.0))
    ddt = ((-ce * e1, -se, 0.0), (-se, 0.0, 0.0), (0.0, 0.0, 0.0))
    for i in range(4):
        grad[i] = 0.0
        for j in range(4):
            hess[i, j] = 0.0
    for i in range(3):
        grad[i] = kk * kap * dk[i] + kt * tau * dt[i]
        for j in range(3):
            hess[i, j] = kk * (dk[i] * dk[j] + kap * ddk[i][j]) + kt * (dt[i] * dt[j] + tau * ddt[i][j])
    da = 1.0 + eps0  # da/deps0
    grad[1] += fm_b * e1
    grad[3] += fm_a * da
    hess[1, 1] += fm_bb * e1 * e1 + fm_b
    hess[3, 3] += fm_aa * da * da + fm_a
    hess[1, 3] += fm_ab * e1 * da
    hess[3, 1] += fm_ab * e1 * da
    return fm + fb


@njit
def assemble_strain_energy(q_twist, u_tip, span, chord, Dm, Db, nu, wg, Ng, dNg, ddNg, grad, hess):
    """E_p^ela of the wing (Eq. 19), its gradient Q^ela (Eq. 22) and Hessian over (q_1..q_n, u_tip), in place.

    Spanwise Gauss-Legendre quadrature with weights wg [m] and shape functions Ng, dNg, ddNg at its points.
    """
    n = q_twist.shape[0]
    m = n + 1
    for i in range(m):
        grad[i] = 0.0
        for j in range(m):
            hess[i, j] = 0.0
    g = np.empty(4)
    H = np.empty((4, 4))
    B = np.zeros((4, m))
    U = 0.0
    for k in range(wg.shape[0]):
        e = 0.0
        e1 = 0.0
        e2 = 0.0
        for j in range(n):
            e += Ng[k, j] * q_twist[j]
            e1 += dNg[k, j] * q_twist[j]
            e2 += ddNg[k, j] * q_twist[j]
            B[0, j] = Ng[k, j]
            B[1, j] = dNg[k, j]
            B[2, j] = ddNg[k, j]
        B[3, n] = 1.0 / span
        U += wg[k] * strain_energy_density(e, e1, e2, u_tip / span, chord, Dm, Db, nu, g, H)
        for i in range(m):
            for r in range(4):
                grad[i] += wg[k] * B[r, i] * g[r]
        for i in range(m):
            for j in range(m):
                s = 0.0
                for r in range(4):
                    for p in range(4):
                        s += B[r, i] * H[r, p] * B[p, j]
                hess[i, j] += wg[k] * s
    return U
