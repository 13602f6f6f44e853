"""Inertia of the enriched model (Eq. 12-16 on the enriched field; beyond the paper: docs/theory.md Sec. 11).

By default (``ModelParams.inplane_inertia``) every coordinate is dynamic: the root pitch, the twist, the camber and
the in-plane coordinates (u, v, u_tip among them) with their inertia (:func:`inertia_full`). The alternative
treats u, v as massless, solved with the others in each Newton iteration (condensed, :func:`inertia`); it is not
energy-consistent (below) and the soft wings blow up with it.

In frame A a material point is at r = (x + u) e_x + (z + v) n(psi) + d m(psi), psi = eta + e(x). With in-plane
inertia (:func:`inertia_full`)

    r'_rel  = psi' (d n - (z + v) m) + d' m + u' e_x + v' n
    r''_rel = (-(z + v) psi'' + d'' - d psi'^2 - 2 v' psi') m + (-(z + v) psi'^2 + 2 d' psi' + d psi'' + v'') n
              + u'' e_x
    a       = Omd x r + Om x (Om x r) + 2 Om x r'_rel + r''_rel

and the generalised inertial force on coordinate k is int mu a . dr/dq_k dA (d'Alembert; dr/dq_k = N_k (d n -
(z + v) m) for eta and the twist, phi_k m for camber, phi_k e_x for u, phi_k n for v): Lagrange's equations of
the kinetic energy, so free vibration conserves E_k + E_p to the integration error (second order in the step).
Massless u, v (:func:`inertia`): their rates dropped from r'_rel, r''_rel, and they are loaded by the centrifugal,
Coriolis and frame-acceleration forces only: a without its psi'' and d'' terms ((-(z + v) psi'' + d'') m +
d psi'' n). (With them, a massless row carries the others' accelerations, and its condensation gives the soft
wing's pitch, twist and camber a non-symmetric mass that is not positive.) That condensation is not Lagrangian:
its free-vibration energy error does not fall with the step, and at 35 deg of twist (trapezoidal rule) the energy
grows 30-fold within three periods at 500 and at 2000 steps per period. Chordwise Gauss rules exact for the
polynomial integrands, spanwise Gauss (rom.span).

Speed (exact: the same sums, reordered): :func:`inertia_full`'s matrices from per-point field-pair factors.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from ..inertia import cross, dot, lin
from .basis import K_D, K_ETA, K_TWIST, K_U, K_V, _field_starts, _sum_fields, _virtual


@njit
def inertia(Om, Omd, z, zd, zdd, kind, pi, pj, dynamic, R, c, xi_in, zeta_in, w_in, PHI_in, G, Mm, C, Kd, Kg,
            jac=True):
    """Generalised inertial forces G (d'Alembert, module docstring) and their derivatives for Newton: the mass
    matrix Mm[k, l] = dG_k/dz''_l, C[k, l] = dG_k/dz'_l and Kd[k, l] = dG_k/dz_l (l dynamic; Coriolis and
    centrifugal forces), Kg[k, l] = dG_k/dz_l (l massless: the inertial forces move with the in-plane displacements). Returns
    the moment of the inertial forces about the origin (A components) and E_k (Eq. 12). Without ``jac`` only G
    (the matrices are left untouched)."""
    nz = z.shape[0]
    for i in range(nz):
        G[i] = 0.0
        if not jac:
            continue
        for j in range(nz):
            Mm[i, j] = 0.0
            C[i, j] = 0.0
            Kd[i, j] = 0.0
            Kg[i, j] = 0.0
    vk = np.empty((nz, 3))
    ak = np.empty((nz, 3))  # dA/dz'_l (dynamic l) or dA/dz_l (massless l), A the acceleration
    bk = np.empty((nz, 3))  # dA/dz_l (dynamic l)
    GTh = np.zeros(3)
    Ek = 0.0
    ex = (1.0, 0.0, 0.0)
    for p in range(w_in.shape[0]):
        x = xi_in[p]
        zeta = zeta_in[p]
        phi = PHI_in[p]  # basis values at the point
        psi, psid, psidd, u, v, d, dd, ddd = _sum_fields(kind, phi, z, zd, zdd)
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
        # the massless in-plane coordinates are loaded without the relative accelerations psi'', d''
        acc = lin(-Z * psidd + ddd, m, d * psidd, n)
        aW = lin(1.0, a, -1.0, acc)
        aW_psi = lin(1.0, a_psi, -1.0, lin(-Z * psidd + ddd, n, -d * psidd, m))
        aW_d = lin(1.0, a_d, -psidd, n)
        aW_v = lin(1.0, a_v, psidd, m)
        wp = w_in[p]
        Ek += 0.5 * wp * dot(V, V)
        mo = cross(r, a)
        for i in range(3):
            GTh[i] += wp * mo[i]
        a_m = dot(a, m)
        for k in range(nz):
            dk = _virtual(kind[k], phi[k], e_psi, m, n)
            vk[k, 0], vk[k, 1], vk[k, 2] = dk
            G[k] += wp * dot(a if dynamic[k] else aW, dk)
            if not jac:
                continue
            kk = kind[k]
            if kk == K_ETA or kk == K_TWIST:
                t = lin(phi[k], a_psid, 0.0, a_psid)
                b = lin(phi[k], a_psi, 0.0, a_psi)
                bk[k, 0], bk[k, 1], bk[k, 2] = b
            elif kk == K_D:
                t = lin(phi[k], a_dd, 0.0, a_dd)
                b = lin(phi[k], a_d, 0.0, a_d)
                bk[k, 0], bk[k, 1], bk[k, 2] = b
            elif kk == K_U:
                t = lin(phi[k], a_u, 0.0, a_u)
            else:
                t = lin(phi[k], a_v, 0.0, a_v)
            ak[k, 0], ak[k, 1], ak[k, 2] = t
        if not jac:
            continue
        for k in range(nz):
            psi_type = kind[k] == K_ETA or kind[k] == K_TWIST
            if not dynamic[k]:  # massless row: no mass; derivatives of aW
                for l in range(nz):
                    fl = phi[l]
                    if kind[l] == K_ETA or kind[l] == K_TWIST:
                        C[k, l] += wp * fl * dot(vk[k], a_psid)
                        Kd[k, l] += wp * fl * dot(vk[k], aW_psi)
                        if kind[k] == K_V:  # d n / d psi = -m
                            Kd[k, l] -= wp * fl * phi[k] * dot(aW, m)
                    elif kind[l] == K_D:
                        C[k, l] += wp * fl * dot(vk[k], a_dd)
                        Kd[k, l] += wp * fl * dot(vk[k], aW_d)
                    elif kind[l] == K_U:
                        Kg[k, l] += wp * fl * dot(vk[k], a_u)
                    else:
                        Kg[k, l] += wp * fl * dot(vk[k], aW_v)
                continue
            for l in range(nz):
                s_ = vk[k, 0] * ak[l, 0] + vk[k, 1] * ak[l, 1] + vk[k, 2] * ak[l, 2]
                if dynamic[l]:
                    Mm[k, l] += wp * (vk[k, 0] * vk[l, 0] + vk[k, 1] * vk[l, 1] + vk[k, 2] * vk[l, 2])
                    C[k, l] += wp * s_
                    # position derivative (a by z_l, and the virtual displacement dr/dq_k by z_l)
                    sp = vk[k, 0] * bk[l, 0] + vk[k, 1] * bk[l, 1] + vk[k, 2] * bk[l, 2]
                    lpsi = kind[l] == K_ETA or kind[l] == K_TWIST
                    if psi_type:
                        sp += phi[k] * phi[l] * (a_epp if lpsi else a_n)
                    elif lpsi and kind[k] == K_D:  # d m / d psi = n
                        sp += phi[k] * phi[l] * a_n
                    elif lpsi and kind[k] == K_V:  # d n / d psi = -m
                        sp -= phi[k] * phi[l] * a_m
                    Kd[k, l] += wp * sp
                else:
                    if psi_type and kind[l] == K_V:  # d e_psi / dv = -m
                        s_ -= phi[k] * phi[l] * a_m
                    Kg[k, l] += wp * s_
    return GTh, Ek


@njit
def inertia_full(Om, Omd, z, zd, zdd, kind, pi, pj, R, c, xi_in, zeta_in, w_in, PHI_in, G, Mm, C, Kd, jac=True,
                 combine=False, cv=0.0, cq=0.0):
    """:func:`inertia` with the in-plane coordinates u, v dynamic as well (ModelParams.inplane_inertia; beyond
    the paper): their rates enter the motion, r'_rel = psi' e_psi + d' m + u' e_x + v' n and

        r''_rel = (-(z + v) psi'' + d'' - d psi'^2 - 2 v' psi') m + (-(z + v) psi'^2 + 2 d' psi' + d psi'' + v'') n
                  + u'' e_x,

    and every coordinate is loaded by the full d'Alembert force int mu a . dr/dq_k dA, so the equations are
    Lagrange's of the kinetic energy int mu |v|^2 / 2 dA and conserve E_k + E_p in free vibration (the
    massless treatment does not: a free twist of 35 deg gained 30x its energy within three periods, docs/
    validation/enriched_dynamic.md). Mm, C, Kd over all coordinates (no Kg); returns as :func:`inertia`.
    With ``combine`` (and ``jac``) Mm holds their Newton combination Mm + cv C + cq Kd (cv, cq: generalised-alpha's
    gamma' h and beta' h^2, rom.enriched.integrator) and C, Kd are left untouched: one sum per entry instead of
    three (the same terms, the three sums' products added per point first: round-off only)."""
    nz = z.shape[0]
    for i in range(nz):
        G[i] = 0.0
        if not jac or combine:
            continue
        for j in range(nz):
            Mm[i, j] = 0.0
            C[i, j] = 0.0
            Kd[i, j] = 0.0
    shape = (4, 4, w_in.shape[0]) if jac else (1, 1, 1)
    TM, TC, TK = np.empty(shape), np.empty(shape), np.empty(shape)  # per point and field pair (below)
    GTh = np.zeros(3)
    Ek = 0.0
    ex = (1.0, 0.0, 0.0)
    # the coordinates come field by field (eta and twist, u, v, camber: rom.enriched.basis): each field's sums
    # over its own range (the same terms as _sum_fields, without its branches)
    iu, iv, id_ = _field_starts(kind)
    for p in range(w_in.shape[0]):
        x = xi_in[p]
        zeta = zeta_in[p]
        phi = PHI_in[p]
        psi = psid = psidd = u = ud = udd = v = vd = vdd = d = dd = ddd = 0.0
        for k in range(iu):
            psi += phi[k] * z[k]
            psid += phi[k] * zd[k]
            psidd += phi[k] * zdd[k]
        for k in range(iu, iv):
            u += phi[k] * z[k]
            ud += phi[k] * zd[k]
            udd += phi[k] * zdd[k]
        for k in range(iv, id_):
            v += phi[k] * z[k]
            vd += phi[k] * zd[k]
            vdd += phi[k] * zdd[k]
        for k in range(id_, nz):
            d += phi[k] * z[k]
            dd += phi[k] * zd[k]
            ddd += phi[k] * zdd[k]
        Z = zeta * c + v
        cs, sn = math.cos(psi), math.sin(psi)
        n = (0.0, -sn, cs)
        m = (0.0, cs, sn)
        r = lin(Z, n, d, m)
        r = (r[0] + x + u, r[1], r[2])
        e_psi = lin(d, n, -Z, m)
        rr = lin(psid, e_psi, dd, m)
        rr = lin(1.0, rr, vd, n)
        rr = (rr[0] + ud, rr[1], rr[2])
        A1 = -Z * psidd + ddd - d * psid * psid - 2.0 * vd * psid
        A2 = -Z * psid * psid + 2.0 * dd * psid + d * psidd + vdd
        rrr = lin(A1, m, A2, n)
        rrr = (rrr[0] + udd, rrr[1], rrr[2])
        a = lin(1.0, cross(Omd, r), 1.0, cross(Om, cross(Om, r)))
        a = lin(1.0, a, 2.0, cross(Om, rr))
        a = lin(1.0, a, 1.0, rrr)
        V = lin(1.0, cross(Om, r), 1.0, rr)
        wp = w_in[p]
        Ek += 0.5 * wp * dot(V, V)
        mo = cross(r, a)
        for i in range(3):
            GTh[i] += wp * mo[i]
        # dr/dq_k = phi_k times its field's direction (_virtual): G_k += phi_k (w a . direction)
        sa, su, sv, sd = wp * dot(a, e_psi), wp * a[0], wp * dot(a, n), wp * dot(a, m)
        for k in range(iu):
            G[k] += phi[k] * sa
        for k in range(iu, iv):
            G[k] += phi[k] * su
        for k in range(iv, id_):
            G[k] += phi[k] * sv
        for k in range(id_, nz):
            G[k] += phi[k] * sd
        if not jac:
            continue
        # derivatives of a per unit basis value: by the rates (ak) and the positions (bk) of each kind
        e_pp = lin(-d, m, -Z, n)  # d e_psi / d psi
        a_psid = lin(1.0, lin(2.0, cross(Om, e_psi), -2.0 * (d * psid + vd), m), 2.0 * (dd - Z * psid), n)
        a_dd = lin(2.0, cross(Om, m), 2.0 * psid, n)
        a_ud = lin(2.0, cross(Om, ex), 0.0, ex)
        a_vd = lin(2.0, cross(Om, n), -2.0 * psid, m)
        a_psi = lin(1.0, cross(Omd, e_psi), 1.0, cross(Om, cross(Om, e_psi)))
        a_psi = lin(1.0, a_psi, 2.0, cross(Om, lin(psid, e_pp, dd, n)))
        a_psi = lin(1.0, a_psi, -2.0 * vd, cross(Om, m))
        a_psi = lin(1.0, a_psi, 1.0, lin(A1, n, -A2, m))
        a_d = lin(1.0, cross(Omd, m), 1.0, cross(Om, cross(Om, m)))
        a_d = lin(1.0, a_d, 2.0 * psid, cross(Om, n))
        a_d = lin(1.0, a_d, 1.0, lin(-psid * psid, m, psidd, n))
        a_u = lin(1.0, cross(Omd, ex), 1.0, cross(Om, cross(Om, ex)))
        a_v = lin(1.0, cross(Omd, n), 1.0, cross(Om, cross(Om, n)))
        a_v = lin(1.0, a_v, -2.0 * psid, cross(Om, m))
        a_v = lin(1.0, a_v, 1.0, lin(-psidd, m, -psid * psid, n))
        a_n, a_m, a_epp = dot(a, n), dot(a, m), dot(a, e_pp)
        # every point term of Mm, C, Kd is w phi_k phi_l times a product of the two coordinates' fields'
        # vectors: tabulated per field pair (F = 0 eta and twist, 1 u, 2 v, 3 camber; dr/dq_k = phi_k dirs[F])
        dirs = (e_psi, ex, n, m)
        rates = (a_psid, a_ud, a_vd, a_dd)
        poss = (a_psi, a_u, a_v, a_d)
        for f in range(4):
            for g in range(4):
                TM[f, g, p] = wp * dot(dirs[f], dirs[g])
                TC[f, g, p] = wp * dot(dirs[f], rates[g])
                # the virtual displacement dr/dq_k by z_l: e_psi by psi (e_pp), d (n), v (-m); n by psi (-m);
                # m by psi (n)
                sp = dot(dirs[f], poss[g])
                if f == 0:
                    if g == 0:
                        sp += a_epp
                    elif g == 3:
                        sp += a_n
                    elif g == 2:
                        sp -= a_m
                elif g == 0 and f == 3:
                    sp += a_n
                elif g == 0 and f == 2:
                    sp -= a_m
                TK[f, g, p] = wp * sp
    if jac:
        # Mm, C, Kd: sum_p phi_k(p) phi_l(p) T[F(k), F(l), p] (the same sums, reordered)
        npt = w_in.shape[0]
        PT = np.empty((nz, npt))
        fk = np.empty(nz, dtype=np.int64)
        for k in range(nz):
            kk = kind[k]
            fk[k] = 0 if (kk == K_ETA or kk == K_TWIST) else (1 if kk == K_U else (2 if kk == K_V else 3))
            for q in range(npt):
                PT[k, q] = PHI_in[q, k]
        if combine:  # Mm + cv C + cq Kd: one table, one sum
            for f in range(4):
                for g in range(4):
                    for q in range(npt):
                        TM[f, g, q] += cv * TC[f, g, q] + cq * TK[f, g, q]
            for k in range(nz):
                f = fk[k]
                for l in range(nz):
                    g = fk[l]
                    sm = 0.0
                    for q in range(npt):
                        sm += PT[k, q] * PT[l, q] * TM[f, g, q]
                    Mm[k, l] = sm
            return GTh, Ek
        for k in range(nz):
            f = fk[k]
            for l in range(nz):
                g = fk[l]
                sm = sc = sk = 0.0
                for q in range(npt):
                    t = PT[k, q] * PT[l, q]
                    sm += t * TM[f, g, q]
                    sc += t * TC[f, g, q]
                    sk += t * TK[f, g, q]
                Mm[k, l] = sm
                C[k, l] = sc
                Kd[k, l] = sk
    return GTh, Ek
