"""Strip loads of the enriched model on its deformed chords (Eq. 25-29, Appendix A on the enriched field; beyond
the paper: docs/theory.md Sec. 11).

Appendix A through rom.aero.qs_terms, as the plate reference takes its strips: per strip (rom.span), the LE
point at x + u(x, 0); the chord line from the LE to the chord point at fraction f of the chord behind it has the
angle chi_f = psi + atan2(d_f, f c - v_f) (its rates with the camber and v rates, :func:`_line`); the TE secant
(f = 1) gives the angle of attack, the centres of pressure and the translational part; the rotational, coupling
and added-mass parts read the rotation of the line through their own centre of pressure (0.75; 0.25 or 0.75;
0.5; 9/16). Each part's force acts along that line's normal at its material centre-of-pressure point, and its
generalised force is through that point. The LE's spanwise rate u' does not enter the (2-D) strip loads.

:func:`aero` gives the loads with their derivatives for the Newton Jacobian (the load stiffness of
:func:`_load_stiffness` among them, for Newton's quadratic convergence); :func:`aero_loads` the loads alone.
Exact speed-ups (the same sums, reordered or with their zero terms skipped): the residual-only strip loads by
:func:`aero_loads` (fields as zeta polynomials of all strips, generalised forces from the loads' zeta moments, line
angles by the angle sum); the load derivatives and the load stiffness's terms collected as row factors per strip
and (strip, chord line), summed after the strips.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from ..aero import N_TERMS, qs_terms
from ..inertia import cross, dot, lin
from ..kinematics import chord_load_rates
from .basis import K_D, K_ETA, K_TWIST, K_U, K_V, _field_starts, _fields, _sum_fields, _virtual

#: chord lines of the strip loads, fractions of the chord behind the LE: TE secant, then the centres of pressure
LINES = np.array([1.0, 0.75, 0.25, 0.5, 9.0 / 16.0])


@njit
def _part_line(t, cp):
    """The chord line (index into LINES) whose rotation load part t reads: the TE secant for the translational
    part, 0.75 for the rotational one, 0.25 or 0.75 for the coupling parts (their centre of pressure cp, as a
    fraction of the chord, on the TE secant), 0.5 and 9/16 for the added-mass parts."""
    if t == 0:
        return 0
    if t == 1:
        return 1
    if t == 2 or t == 3:
        return 2 if cp < 0.5 else 1
    return 3 if t == 4 else 4


@njit
def _line(kind, f, c, z, zd, zdd, phi, psi, psid, psidd):
    """Angle chi and its rates of the chord line to fraction f (phi: the basis values at its point); dchi/dd
    (= dchi''/dd'') and dchi/dv there. chi = psi + atan2(d, L), L = f c - v: chi' = psi' + N / D^2, chi'' = psi''
    + (L d'' + d v'') / D^2 + 2 N Q / D^4 with D^2 = L^2 + d^2, N = L d' + d v', Q = L v' - d d' (the in-plane
    rates v', v'' are zero for the massless in-plane field: its rates are passed as zero)."""
    _, _, _, _, v, d, dd, ddd = _sum_fields(kind, phi, z, zd, zdd)
    vd = vdd = 0.0
    for k in range(z.shape[0]):
        if kind[k] == K_V:
            vd += phi[k] * zd[k]
            vdd += phi[k] * zdd[k]
    L = f * c - v
    D2 = L * L + d * d
    N = L * dd + d * vd
    Q = L * vd - d * dd
    chi = psi + math.atan2(d, L)
    chid = psid + N / D2
    chidd = psidd + (L * ddd + d * vdd) / D2 + 2.0 * N * Q / (D2 * D2)
    return chi, chid, chidd, L / D2, d / D2


@njit
def aero(Om, Omd, R_A, z, zd, zdd, kind, pi, pj, R, c, xs, ws, N_s, PHI_s, K, rho, cv, cq, A, AJ, AW, jac=True,
         fold=False):
    """Generalised strip loads A (module docstring), their Newmark-effective derivative AJ = dA/dz'' + cv dA/dz'
    + cq dA/dz on the dynamic coordinates through the line angles (each part's force at its fixed point and
    direction), AW = dA/dz on the massless coordinates (line angles, LE position, load points), the moment of the
    loads about the origin (A components), lift and drag [N] (Eq. A.8). Without ``jac`` only A (AJ, AW are left
    untouched). With ``fold`` (every coordinate dynamic, ModelParams.inplane_inertia) AJ holds AJ + cq AW and AW
    stays zero: the u and v columns' sums go into AJ times cq at once (the same terms; round-off only)."""
    nz = z.shape[0]
    for i in range(nz):
        A[i] = 0.0
        if not jac:
            continue
        for j in range(nz):
            AJ[i, j] = 0.0
            AW[i, j] = 0.0
    dchv = np.empty(LINES.shape[0])
    phi = np.empty(nz)
    ATh = np.zeros(3)
    lift = drag = 0.0
    nl = LINES.shape[0]
    Fl = np.empty((nl, N_TERMS))
    dl = np.empty((nl, N_TERMS))
    chis = np.empty(nl)
    dchi = np.empty(nl)
    kin = np.empty((nl, 6))  # per line: v_ye, v_ze, omega_xe, a_ye, alpha_xe, d a_ye / d chi
    pq = math.pi * rho * c * c
    F = np.empty(N_TERMS)
    dcp = np.empty(N_TERMS)
    dph = np.empty(nz)  # _load_stiffness's work array
    # the first derivatives' factors per (strip, line) q = j nl + li (jac only): the rows' basis at the load
    # point, the LE's and the line point's basis (columns), the coefficients per row field (eta/twist, v, camber)
    ns = xs.shape[0]
    Q = ns * nl if jac else 1
    RP, PHL = np.zeros((nz, Q)), np.empty((nz, Q))
    PH0 = np.empty((nz, ns if jac else 1))
    CJ, CU, CW = np.zeros((3, Q)), np.zeros((3, Q)), np.zeros((3, Q))
    FMq, DCH = np.zeros(Q), np.zeros(Q)
    # _load_stiffness's row factors: per strip (LE columns; the moving point's camber columns), per (strip, line)
    SP, SDm = np.zeros((nz, ns if jac else 1)), np.zeros((nz, ns if jac else 1))
    SV, SV2, SD = np.zeros((nz, Q)), np.zeros((nz, Q)), np.zeros((nz, Q))
    iu, iv, id_ = _field_starts(kind)  # the first u, v and camber coordinates
    if jac:
        for jj in range(ns):
            for k in range(nz):
                PH0[k, jj] = PHI_s[jj, 0, k]
            for i in range(nl):
                for k in range(nz):
                    PHL[k, jj * nl + i] = PHI_s[jj, 1 + i, k]
                    RP[k, jj * nl + i] = PHI_s[jj, 1 + i, k]  # the line's point (the moving one overwrites)
    for j in range(xs.shape[0]):
        x = xs[j]
        xi = x / R
        ph0 = PHI_s[j, 0]  # basis values at the strip's LE, then at its chord-line points (PHI_s[j, 1 + i])
        psi, psid, psidd, uLE, _, _, _, _ = _sum_fields(kind, ph0, z, zd, zdd)
        s = x + uLE
        for i in range(nl):
            chi, chid, chidd, gL, gv = _line(kind, LINES[i], c, z, zd, zdd, PHI_s[j, 1 + i], psi, psid, psidd)
            chis[i] = chi
            dchi[i] = gL
            dchv[i] = gv
            vy, vz, wx, ay, alx, _, _, day = chord_load_rates(Om, Omd, math.cos(chi), math.sin(chi), chid, chidd, s)
            kin[i, 0], kin[i, 1], kin[i, 2], kin[i, 3], kin[i, 4], kin[i, 5] = vy, vz, wx, ay, alx, day
            qs_terms(vy, vz, wx, ay, alx, c, K, rho, F, dcp)
            for t in range(N_TERMS):
                Fl[i, t] = F[t]
                dl[i, t] = dcp[t]
        for t in range(N_TERMS):
            li = _part_line(t, dl[0, t])
            Ft = Fl[li, t] * ws[j]
            ey = (0.0, math.cos(chis[li]), math.sin(chis[li]))
            fv = (0.0, Ft * ey[1], Ft * ey[2])
            zc = -min(max(dl[0, t], 0.0), 1.0)
            moving = not (t > 0 and dl[0, t] == LINES[li])
            if not moving:  # a fixed centre of pressure: its line's point, tabulated
                ph = PHI_s[j, 1 + li]
                _, _, _, u, v, d, _, _ = _sum_fields(kind, ph, z, zd, zdd)
            else:
                ph = phi
                _, _, _, u, v, d, _, _ = _fields(kind, pi, pj, N_s[j], xi, zc, z, zd, zdd, phi)
            Z = zc * c + v
            cs, sn = math.cos(psi), math.sin(psi)
            n = (0.0, -sn, cs)
            m = (0.0, cs, sn)
            e_psi = lin(d, n, -Z, m)
            rc = lin(Z, n, d, m)
            rc = (rc[0] + x + u, rc[1], rc[2])
            mo = cross(rc, fv)
            for i in range(3):
                ATh[i] += mo[i]
            lift += R_A[2][1] * fv[1] + R_A[2][2] * fv[2]
            drag += R_A[1][1] * fv[1] + R_A[1][2] * fv[2]
            fm = dot(fv, m)
            for k in range(nz):
                dk = _virtual(kind[k], ph[k], e_psi, m, n)
                A[k] += dot(fv, dk)
            if jac:
                # the first derivatives are sums over (strip, line) of the load point's basis (rows) times the
                # LE's or the line point's basis (columns): their factors are collected here, the sums made after
                # the strips (the same sums, reordered: exact)
                q = j * nl + li
                if moving:  # the moving point's basis (alone on its line: t = 0 on the TE secant)
                    for k in range(nz):
                        RP[k, q] = ph[k]
                FMq[q] += fm  # d e_psi / dv = -m
            if jac and rho > 0.0:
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
                phl = PHI_s[j, 1 + li]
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
                _load_stiffness(kind, pi, pj, xi, c, cv, cq, z, zd, zdd, ph, PHI_s[j, 1 + li], t, zc, li,
                                dchi[li], dchv[li], kin[0, 0], Ft, ws[j] * fw, ws[j] * fal, ey, e_psi, d, Z, m, n,
                                fv, j, q, moving, SP, SV, SV2, SD, SDm, dph)
    if jac:
        # AJ[k, l] += sum_q RP[k, q] CJ[F(k), q] (PH0[l, j(q)] for eta, twist; dchi_q PHL[l, q] for camber);
        # AW[k, l] += sum_q RP[k, q] (CU[F(k), q] PH0[l, j(q)] for u; CW[F(k), q] PHL[l, q] for v)
        #             - sum_q RP[k, q] FM_q RP[l, q] (eta and twist rows, v columns)
        # the v and camber columns' sums over q are matrix products (BLAS), their row factors collected first:
        # XV (AW, v columns), XV2 (AJ, v columns), XD (AJ, camber columns), XF (AW, v columns, eta/twist rows);
        # the u rows stay zero (the same sums, the two of one entry added before the product: round-off only)
        wJ, wU = np.empty(Q), np.empty(Q)
        wJj, wUj = np.empty(ns), np.empty(ns)
        XV, XV2, XD = np.zeros((nz, Q)), np.zeros((nz, Q)), np.zeros((nz, Q))
        XF = np.zeros((max(iu, 1), Q))
        for k in range(nz):
            if iu <= k < iv:
                continue  # u rows: zero
            f = 0 if k < iu else (1 if k < id_ else 2)
            for qq in range(Q):
                r = RP[k, qq]
                wJ[qq] = r * CJ[f, qq]
                wU[qq] = r * CU[f, qq]
                XV[k, qq] = r * CW[f, qq] + SV[k, qq]
                XV2[k, qq] = SV2[k, qq]
                XD[k, qq] = wJ[qq] * DCH[qq] + SD[k, qq]
                if k < iu:
                    XF[k, qq] = r * FMq[qq]
            for jj in range(ns):
                sj = su = 0.0
                for i in range(nl):
                    sj += wJ[jj * nl + i]
                    su += wU[jj * nl + i]
                wJj[jj], wUj[jj] = sj, su
            for l in range(iu):
                sa = 0.0
                for jj in range(ns):
                    sa += (wJj[jj] + SP[k, jj]) * PH0[l, jj]
                AJ[k, l] += sa
            for l in range(iu, iv):
                sa = 0.0
                for jj in range(ns):
                    sa += wUj[jj] * PH0[l, jj]
                if fold:
                    AJ[k, l] += cq * sa
                else:
                    AW[k, l] += sa
            for l in range(id_, nz):
                sa = 0.0
                for jj in range(ns):
                    sa += SDm[k, jj] * RP[l, jj * nl]  # the moving point's basis (t = 0, line 0)
                AJ[k, l] += sa
        if id_ > iv and fold:  # AJ + cq AW in the v columns: one product of the summed row factors
            PV = PHL[iv:id_]
            AJ[:, iv:id_] += np.dot(XV2 + cq * XV, PV.T)
            if iu > 0:
                AJ[:iu, iv:id_] -= cq * np.dot(XF, RP[iv:id_].T)
        elif id_ > iv:
            PV = PHL[iv:id_]
            AW[:, iv:id_] += np.dot(XV, PV.T)
            AJ[:, iv:id_] += np.dot(XV2, PV.T)
            if iu > 0:
                AW[:iu, iv:id_] -= np.dot(XF, RP[iv:id_].T)
        if nz > id_:
            AJ[:, id_:] += np.dot(XD, PHL[id_:].T)
    return ATh, lift, drag


@njit
def aero_loads(Om, Omd, R_A, z, zd, zdd, first, pj, c, xs, ws, PZT_s, K, rho, A):
    """The loads of :func:`aero` without its derivatives: A, the moment of the loads about the origin (A
    components), lift and drag [N], the same numbers (the residual-only evaluations call this).

    first = (iu, iv, id): the first u, v and d coordinates (the coordinates come field by field: eta, twist, u,
    v, d); PZT_s[k, p, j]: coordinate k's basis on strip j as a polynomial in zeta (coefficient of zeta^p), a
    monomial's: zero but at p = pj[k] (its chordwise power; p = 0 for eta and the twist). Speed,
    exact (the same sums, reordered, their zero terms skipped): per strip the fields are summed into their zeta
    polynomials (all strips at once) and evaluated at the five chord lines (all strips at once) and at the moving
    centre of pressure; the generalised forces are assembled at the end from the loads' zeta moments per strip,
    A_k = sum_j sum_p PZ[j, k, p] sum_t zeta_t^p f_t (the field is linear in the coordinates); each line's angle
    enters by its cosine and sine, from the angle sum (no atan2, cos, sin per line)."""
    nz = z.shape[0]
    iu, iv, id_ = first
    ns = xs.shape[0]
    npw = PZT_s.shape[1]
    nl = LINES.shape[0]
    # per strip the fields as polynomials in zeta: psi, psi', psi'' (no zeta), u, v, v', v'', d, d', d''
    Cf = np.zeros((10, npw, ns))
    for k in range(iu):
        for j in range(ns):
            f = PZT_s[k, 0, j]
            Cf[0, 0, j] += f * z[k]
            Cf[1, 0, j] += f * zd[k]
            Cf[2, 0, j] += f * zdd[k]
    # a monomial's zeta polynomial has its one term at p = pj[k] (the others are zeros, skipped: exact)
    for k in range(iu, iv):
        p = pj[k]
        for j in range(ns):
            Cf[3, p, j] += PZT_s[k, p, j] * z[k]
    for k in range(iv, nz):
        row = 4 if k < id_ else 7
        p = pj[k]
        for j in range(ns):
            f = PZT_s[k, p, j]
            Cf[row, p, j] += f * z[k]
            Cf[row + 1, p, j] += f * zd[k]
            Cf[row + 2, p, j] += f * zdd[k]
    Vl = np.zeros((nl, 7, ns))  # u, v, v', v'', d, d', d'' at each chord line's point, every strip
    for i in range(nl):
        zp = 1.0
        for p in range(npw):
            for f in range(7):
                for j in range(ns):
                    Vl[i, f, j] += Cf[3 + f, p, j] * zp
            zp *= -LINES[i]
    Lf = np.zeros((3, npw, ns))  # per strip sum_t zeta_t^p (f_t . e_psi, f_t . n, f_t . m) over the load parts
    ATh = np.zeros(3)
    lift = drag = 0.0
    Fl = np.empty((nl, N_TERMS))
    dl = np.empty((nl, N_TERMS))
    cchi = np.empty(nl)
    schi = np.empty(nl)
    F = np.empty(N_TERMS)
    dcp = np.empty(N_TERMS)
    for j in range(ns):
        x = xs[j]
        psi, psid, psidd = Cf[0, 0, j], Cf[1, 0, j], Cf[2, 0, j]
        s = x + Cf[3, 0, j]  # the LE's spanwise position
        cs, sn = math.cos(psi), math.sin(psi)  # once per strip: every load point of the strip has this psi
        n = (0.0, -sn, cs)
        m = (0.0, cs, sn)
        for i in range(nl):
            v, vd, vdd, d, dd, ddd = Vl[i, 1, j], Vl[i, 2, j], Vl[i, 3, j], Vl[i, 4, j], Vl[i, 5, j], Vl[i, 6, j]
            L = LINES[i] * c - v  # as _line
            D2 = L * L + d * d
            N = L * dd + d * vd
            Q = L * vd - d * dd
            rD = 1.0 / math.sqrt(D2)
            ca, sa = L * rD, d * rD  # cos, sin of atan2(d, L)
            cchi[i], schi[i] = cs * ca - sn * sa, sn * ca + cs * sa
            chid = psid + N / D2
            chidd = psidd + (L * ddd + d * vdd) / D2 + 2.0 * N * Q / (D2 * D2)
            vy, vz, wx, ay, alx, _, _, _ = chord_load_rates(Om, Omd, cchi[i], schi[i], chid, chidd, s)
            qs_terms(vy, vz, wx, ay, alx, c, K, rho, F, dcp)
            for t in range(N_TERMS):
                Fl[i, t] = F[t]
                dl[i, t] = dcp[t]
        for t in range(N_TERMS):
            li = _part_line(t, dl[0, t])
            Ft = Fl[li, t] * ws[j]
            ey = (0.0, cchi[li], schi[li])
            fv = (0.0, Ft * ey[1], Ft * ey[2])
            zc = -min(max(dl[0, t], 0.0), 1.0)
            if t > 0 and dl[0, t] == LINES[li]:  # a fixed centre of pressure: its line's point
                u, v, d = Vl[li, 0, j], Vl[li, 1, j], Vl[li, 4, j]
            else:
                u, v, d = _poly(Cf[3, :, j], zc), _poly(Cf[4, :, j], zc), _poly(Cf[7, :, j], zc)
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
    # the generalised forces: A_k = sum_j sum_p PZ[j, k, p] Lf[field of k, p, j] (u: zero)
    for k in range(nz):
        A[k] = 0.0
    for k in range(iu):
        a = 0.0
        for j in range(ns):
            a += PZT_s[k, 0, j] * Lf[0, 0, j]
        A[k] = a
    for k in range(iv, nz):
        fk = 1 if k < id_ else 2
        p = pj[k]  # the one nonzero power (above)
        a = 0.0
        for j in range(ns):
            a += PZT_s[k, p, j] * Lf[fk, p, j]
        A[k] = a
    return ATh, lift, drag


@njit
def _poly(C, zeta):
    """sum_p C[p] zeta^p (Horner)."""
    f = 0.0
    for p in range(C.shape[0] - 1, -1, -1):
        f = f * zeta + C[p]
    return f


@njit
def _load_stiffness(kind, pi, pj, xi, c, cv, cq, z, zd, zdd, ph, phl, t, zc, li, gL, gv, vy0, Ft, wfw, wfal,
                    ey, e_psi, d, Z, m, n, fv, j, q, moving_pt, SP, SV, SV2, SD, SDm, dph):
    """The derivatives of one load part's generalised forces that :func:`aero`'s first ones leave out (beyond the
    paper; measured: without them Newton contracts at 0.74 per iteration at E = 1e5 Pa, step 119, against
    quadratic convergence with a finite-difference Jacobian): by the positions, the force direction e_y turning
    with its line (d e_y / d chi), the virtual displacements' dependence on psi and camber (d e_psi, d n, d m),
    the translational part's centre of pressure moving with the angle of attack (d_0 = alpha / pi,
    d alpha / d chi = sgn v_ye), and the line rates' nonlinear dependence on v and camber (:func:`_line`); by the
    rates and accelerations of v, those of chi' and chi'' (dynamic v, ModelParams.inplane_inertia), by the camber
    rates, the d' terms of chi''. Added to AJ (times cq for positions, cv for rates) and AW (massless positions). The
    switches (the coupling parts' line and sign with the flow direction) have no derivative. dph: work array (nz,)."""
    nz = z.shape[0]
    en = (0.0, -ey[2], ey[1])  # d e_y / d chi
    # the line's point's fields
    _, _, _, _, vl, dl_, ddl, dddl = _sum_fields(kind, phl, z, zd, zdd)
    vdl = vddl = 0.0
    for l in range(nz):
        if kind[l] == K_V:
            vdl += phl[l] * zd[l]
            vddl += phl[l] * zdd[l]
    D2 = 1.0 / (gL * gL + gv * gv)  # gL = L / D^2, gv = d / D^2
    L = gL * D2
    N = L * ddl + dl_ * vdl
    Q = L * vdl - dl_ * ddl
    R2 = L * dddl + dl_ * vddl
    # chi' and chi'' (_line) by the positions d, v and the rates d', v' of the line's point
    dchid_d = (vdl * D2 - 2.0 * dl_ * N) / D2**2
    dchid_v = (2.0 * L * N - ddl * D2) / D2**2
    dchidd_d = (-8.0 * dl_ * N * Q + vddl * D2**2 + 2.0 * D2 * (-dl_ * R2 - ddl * N + vdl * Q)) / D2**3
    dchidd_v = (8.0 * L * N * Q - dddl * D2**2 + 2.0 * D2 * (L * R2 - ddl * Q - vdl * N)) / D2**3
    dchidd_dd = 2.0 * (L * Q - dl_ * N) / D2**2
    dchidd_vd = 2.0 * (L * N + dl_ * Q) / D2**2
    # moving centre of pressure of the translational part: d zc / d chi_0
    moving = t == 0 and -1.0 < zc < 0.0
    dzc = -(1.0 if vy0 > 0.0 else -1.0) / math.pi if moving else 0.0
    vz_ = dz_ = 0.0
    for l in range(nz):
        dph[l] = 0.0
    if moving:
        for l in range(nz):
            kl = kind[l]
            if (kl == K_U or kl == K_V or kl == K_D) and pj[l] > 0:
                dph[l] = xi ** pi[l] * pj[l] * zc ** (pj[l] - 1)
                if kl == K_V:
                    vz_ += dph[l] * z[l]
                elif kl == K_D:
                    dz_ += dph[l] * z[l]
    e_z = lin(dz_, n, -(c + vz_), m)  # d e_psi / d zeta at the load point
    e_pp = lin(-d, m, -Z, n)  # d e_psi / d psi
    fn, fm_, fpp, fz = dot(fv, n), dot(fv, m), dot(fv, e_pp), dot(fv, e_z)
    # every term is a row factor (per coordinate k) times the LE's basis (eta, twist columns), the line point's
    # (v, camber columns) or the load point's (camber columns): the row factors are collected per strip (SP),
    # per (strip, line) q (SV, SV2, SD) and per strip for the moving point (SDm), and :func:`aero` makes the sums
    # after the strips (the same terms, summed in another order; the u columns get none: no line angle depends on u)
    for k in range(nz):
        kk = kind[k]
        if kk == K_U:
            continue  # u rows: dk = phi e_x, and e_y, its turn and f have no e_x part
        dk = _virtual(kk, ph[k], e_psi, m, n)
        pr = dot(ey, dk)
        turn = Ft * dot(en, dk)
        # d dk / d zeta . f at the moving load point; the psi columns' term of dk by psi
        if kk == K_ETA or kk == K_TWIST:
            gz = ph[k] * fz
            cpsi = fpp
        elif kk == K_V:
            gz = dph[k] * fn
            cpsi = -fm_
        else:
            gz = dph[k] * fm_
            cpsi = fn
        base = turn + gz * dzc
        SP[k, j] += cq * (base + ph[k] * cpsi)
        SV[k, q] += base * gv + pr * (wfw * dchid_v + wfal * dchidd_v)
        # rates and accelerations of v (dynamic with ModelParams.inplane_inertia; else these columns of AJ are not
        # used): chi' by v' and chi'' by v'' are d / D^2
        SV2[k, q] += pr * (wfal * gv + cv * (wfw * gv + wfal * dchidd_vd))
        SD[k, q] += cq * (base * gL + pr * (wfw * dchid_d + wfal * dchidd_d)) + cv * pr * wfal * dchidd_dd
        if kk == K_ETA or kk == K_TWIST:  # d e_psi / d camber at the load point
            if moving_pt:
                SDm[k, j] += cq * ph[k] * fn
            else:  # the load point is the line's point
                SD[k, q] += cq * ph[k] * fn
