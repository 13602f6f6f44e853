"""The enriched model's equations at one instant: the residual R = G + K - A and its matrices (Eq. 30-34 on the
enriched field; beyond the paper: docs/theory.md Sec. 11).

G the inertial forces (rom.enriched.inertia), K the root spring (Eq. 18) and the strain-energy gradient
(rom.enriched.structure), A the strip loads (rom.enriched.loads). The kernels work on the monomial coefficients
z_m = T z; their forces and matrices are mapped back with T. :func:`_forces` in Python (on an
:class:`rom.enriched.arrays.EnrichedModel`), :func:`forces` compiled (on its EnrichedArrays, into a :class:`Work`;
the time loop's), :func:`newton_jacobian` the step's Newton Jacobian from :func:`_forces`' matrices.

Exact speed-ups (the same sums, reordered or with their zero terms skipped): the T transforms skipping T's zero
blocks; the strain energy with its nonzero rows compacted and a gradient-only density kernel
(rom.enriched.structure).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..jit import njit
from .arrays import EnrichedModel
from .inertia import inertia, inertia_full
from .loads import aero, aero_loads
from .structure import assemble_energy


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
    if not EM.inplane_inertia:  # massless in-plane field: its rates do not enter the motion (rom.enriched.inertia)
        zd, zdd = np.where(EM.dynamic, zd, 0.0), np.where(EM.dynamic, zdd, 0.0)
    z, zd, zdd = T @ z, T @ zd, T @ zdd
    shape = (nz, nz) if jac else (1, 1)
    G, Mm, C, Kd, Kg = (np.empty(nz),) + tuple(np.empty(shape) for _ in range(4))
    if EM.inplane_inertia:  # every coordinate dynamic (ModelParams.inplane_inertia)
        Kg[...] = 0.0
        GTh, Ek = inertia_full(Om, Omd, z, zd, zdd, EM.kind, EM.pi, EM.pj, EM.R, EM.c, EM.xi_in, EM.zeta_in,
                               EM.w_in, EM.PHI_in, G, Mm, C, Kd, jac)
    else:
        GTh, Ek = inertia(Om, Omd, z, zd, zdd, EM.kind, EM.pi, EM.pj, EM.dynamic, EM.R, EM.c, EM.xi_in,
                          EM.zeta_in, EM.w_in, EM.PHI_in, G, Mm, C, Kd, Kg, jac)
    A, AJ, AW = np.zeros(nz), np.zeros(shape), np.zeros(shape)
    ATh, lift, drag = np.zeros(3), 0.0, 0.0
    if EM.rho > 0.0:
        ATh, lift, drag = aero(Om, Omd, R_A, z, zd, zdd, EM.kind, EM.pi, EM.pj, EM.R, EM.c, EM.xs, EM.ws, EM.N_s,
                               EM.PHI_s, EM.K, EM.rho, cv, cq, A, AJ, AW, jac)
        if jac and EM.inplane_inertia:  # u, v dynamic: their load derivatives (positions) times beta h^2
            AJ += cq * AW
            AW[...] = 0.0
    G, A = T.T @ G, T.T @ A
    if jac:
        Mm, AJ, AW, C, Kd, Kg = (T.T @ X @ T for X in (Mm, AJ, AW, C, Kd, Kg))
    else:
        Mm = AJ = AW = C = Kd = Kg = None
    Ep, Kf, H = EM.elastic(z_c, jac)
    out = dict(GTh=GTh, ATh=ATh, lift=lift, drag=drag, Ek=Ek, Ep=Ep, dTh=dTh, C=C, Kd=Kd, Kg=Kg, AW=AW)
    return G + Kf - A, G, Kf, A, Mm, AJ, H, out


def newton_jacobian(Mm, AJ, H, out, cv, cq, pos):
    """The Newton Jacobian of the step residual (generalised-alpha's, with Newton) from :func:`_forces`'
    matrices: by the accelerations of the dynamic coordinates (z = z_pred + cq z'', z' = z'_pred + cv z''), by the
    positions of the massless ones (``pos``)."""
    J = Mm - AJ + cv * out["C"] + cq * (H + out["Kd"])
    J[:, pos] = H[:, pos] + out["Kg"][:, pos] - out["AW"][:, pos]
    return J


#: entries of Work.out: moments of the inertial and aerodynamic forces about the origin (A components), lift,
#: drag, E_k, E_p
O_GTH, O_ATH, O_LIFT, O_DRAG, O_EK, O_EP, O_SIZE = 0, 3, 6, 7, 8, 9, 10


class Work(NamedTuple):
    """Preallocated vectors and matrices of :func:`forces` (allocated once per simulation)."""

    Rv: np.ndarray  # residual G + Kf - A (coordinates)
    G: np.ndarray  # inertial forces
    Kf: np.ndarray  # elastic forces
    A: np.ndarray  # strip loads
    Mm: np.ndarray  # (nz, nz) the matrices of _forces (coordinates)
    C: np.ndarray
    Kd: np.ndarray
    Kg: np.ndarray
    AJ: np.ndarray
    AW: np.ndarray
    H: np.ndarray
    out: np.ndarray  # (O_SIZE,)
    zm: np.ndarray  # (3, nz) monomial z, z', z''
    Gm: np.ndarray  # (2, nz) monomial G, A
    Xm: np.ndarray  # (6, nz, nz) monomial Mm, C, Kd, Kg, AJ, AW
    TX: np.ndarray  # (nz, nz) T^T X


@njit
def work(nz):
    """A :class:`Work` for nz coordinates."""
    return Work(np.empty(nz), np.empty(nz), np.empty(nz), np.empty(nz), np.empty((nz, nz)), np.empty((nz, nz)),
                np.empty((nz, nz)), np.empty((nz, nz)), np.empty((nz, nz)), np.empty((nz, nz)), np.empty((nz, nz)),
                np.empty(O_SIZE), np.empty((3, nz)), np.empty((2, nz)), np.empty((6, nz, nz)), np.empty((nz, nz)))


@njit
def _to_coordinates(T, tlo, thi, Xm, X, TX):
    """X = T^T Xm T (a matrix over the monomials to the coordinates); T[a, i] is zero outside tlo[i] <= a <
    thi[i] (each field's block), so the sums skip those zeros (exact). Both products run along rows (contiguous
    memory): TX[i, :] = sum_a T[a, i] Xm[a, :], X[i, :] = sum_b TX[i, b] T[b, :] over row b's nonzero columns (the
    same terms as the column-wise sums, added in another order)."""
    nz = T.shape[0]
    clo = np.full(nz, nz, dtype=np.int64)  # row b of T is nonzero in columns clo[b] <= j < chi[b] only
    chi = np.zeros(nz, dtype=np.int64)
    for j in range(nz):
        for b in range(tlo[j], thi[j]):
            clo[b] = min(clo[b], j)
            chi[b] = max(chi[b], j + 1)
    for i in range(nz):
        for j in range(nz):
            TX[i, j] = 0.0
        for a in range(tlo[i], thi[i]):
            t = T[a, i]
            for j in range(nz):
                TX[i, j] += t * Xm[a, j]
    for i in range(nz):
        for j in range(nz):
            X[i, j] = 0.0
        for b in range(nz):
            s = TX[i, b]
            for j in range(clo[b], chi[b]):
                X[i, j] += s * T[b, j]


@njit
def forces(EA, R_A, Om, Omd, z, zd, zdd, cv, cq, jac, W, transform=True):
    """:func:`_forces` compiled, into W: the residual R = G + K - A and, with ``jac``, the matrices (W.out: the
    moments, lift, drag and energies). The same kernels on the monomial coefficients, mapped back with T; without
    ``transform`` (every coordinate dynamic: EA.inplane) the inertia and load matrices stay on the monomials, the
    inertia's as its Newton combination W.Xm[0] = Mm + cv C + cq Kd (rom.enriched.inertia.inertia_full's
    ``combine``; W.Xm[1], W.Xm[2] are not set), the loads' AJ in W.Xm[4] (the time loop maps W.Xm[0] - W.Xm[4]
    back at once) and W.Mm, W.C, W.Kd, W.Kg, W.AJ, W.AW are not set."""
    nz = z.shape[0]
    T = EA.T
    zm, zdm, zddm = W.zm[0], W.zm[1], W.zm[2]
    for i in range(nz):
        zm[i] = zdm[i] = zddm[i] = 0.0
    for j in range(nz):  # z_m = T z: column j of T is nonzero on tlo[j]..thi[j] only
        rates = EA.inplane or EA.dynamic[j]  # massless in-plane field: its rates do not enter the motion
        for i in range(EA.tlo[j], EA.thi[j]):
            zm[i] += T[i, j] * z[j]
            if rates:
                zdm[i] += T[i, j] * zd[j]
                zddm[i] += T[i, j] * zdd[j]
    Gm, Am = W.Gm[0], W.Gm[1]
    Mm, C, Kd, Kg, AJ, AW = W.Xm[0], W.Xm[1], W.Xm[2], W.Xm[3], W.Xm[4], W.Xm[5]
    if EA.inplane:  # every coordinate dynamic (ModelParams.inplane_inertia)
        if jac:
            Kg[:, :] = 0.0
        GTh, Ek = inertia_full(Om, Omd, zm, zdm, zddm, EA.kind, EA.pi, EA.pj, EA.R, EA.c, EA.xi_in, EA.zeta_in,
                               EA.w_in, EA.PHI_in, Gm, Mm, C, Kd, jac, not transform, cv, cq)
    else:
        GTh, Ek = inertia(Om, Omd, zm, zdm, zddm, EA.kind, EA.pi, EA.pj, EA.dynamic, EA.R, EA.c, EA.xi_in,
                          EA.zeta_in, EA.w_in, EA.PHI_in, Gm, Mm, C, Kd, Kg, jac)
    Am[:] = 0.0
    if jac:
        AJ[:, :] = 0.0
        AW[:, :] = 0.0
    ATh, lift, drag = np.zeros(3), 0.0, 0.0
    if EA.rho > 0.0 and not jac:  # the loads alone (the same numbers as aero's)
        ATh, lift, drag = aero_loads(Om, Omd, R_A, zm, zdm, zddm, EA.first, EA.pj, EA.c, EA.xs, EA.ws, EA.PZT_s,
                                     EA.K, EA.rho, Am)
    elif EA.rho > 0.0:
        # u, v dynamic (EA.inplane): their load derivatives (positions) times beta h^2 go into AJ (aero's fold)
        ATh, lift, drag = aero(Om, Omd, R_A, zm, zdm, zddm, EA.kind, EA.pi, EA.pj, EA.R, EA.c, EA.xs, EA.ws,
                               EA.N_s, EA.PHI_s, EA.K, EA.rho, cv, cq, Am, AJ, AW, jac, EA.inplane)
    for i in range(nz):
        g = a = 0.0
        for j in range(EA.tlo[i], EA.thi[i]):
            g += T[j, i] * Gm[j]
            a += T[j, i] * Am[j]
        W.G[i], W.A[i] = g, a
    if jac and transform:
        lo, hi = EA.tlo, EA.thi
        _to_coordinates(T, lo, hi, Mm, W.Mm, W.TX)
        _to_coordinates(T, lo, hi, C, W.C, W.TX)
        _to_coordinates(T, lo, hi, Kd, W.Kd, W.TX)
        _to_coordinates(T, lo, hi, AJ, W.AJ, W.TX)
        if EA.inplane:  # no massless coordinates: Kg and AW are zero (exact)
            W.Kg[:, :] = 0.0
            W.AW[:, :] = 0.0
        else:
            _to_coordinates(T, lo, hi, Kg, W.Kg, W.TX)
            _to_coordinates(T, lo, hi, AW, W.AW, W.TX)
    U = assemble_energy(z[1:], EA.Bc, EA.qw, EA.qz, EA.Dm, EA.Db, EA.nu, EA.rows, EA.nrows, W.Kf[1:],
                        W.H[1:, 1:], jac, EA.measure, EA.blocks)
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
