"""Time integration of the enriched model: generalised-alpha with Newton, and its compiled loop (beyond the paper:
docs/theory.md Sec. 11).

The generalised-alpha method (:func:`generalized_alpha`, Arnold & Bruels' form, spectral radius
SolverSettings.spectral_radius, default SPECTRAL_RADIUS), implicit in all loads. Newton: unknowns are the
accelerations of the dynamic coordinates (and the positions of massless ones); the Jacobian
(rom.enriched.assembly.newton_jacobian) has the mass matrix (inertia and the added mass of am_II), gamma' h times
the inertial forces' and loads' velocity derivatives, beta' h^2 times the strain-energy Hessian, the root spring
and the inertial forces' and loads' position derivatives (gamma', beta': generalised-alpha's, times
(1 - alpha_f) / (1 - alpha_m)): the strip loads' through the chord-line angles and rates, the LE position, the
load points, the force directions turning with their lines and the translational part's moving centre of
pressure (rom.enriched.loads._load_stiffness); only the loads' switches with the flow direction are left out, so
Newton converges quadratically (a finite-difference Jacobian agrees to ~1e-7). It stops on the coordinate update
as rom's, or when the residual is below 1e-12 of the forces (the soft wing's near-singular directions can keep the
update above the tolerance at a residual of round-off size). After the start the iteration is a modified Newton
one (:class:`IterationSettings`): the step starts from the extrapolation of the previous steps' accelerations
(degree 5); the factored Jacobian is kept across iterations and steps, corrected by Broyden's rank-one updates
from each iteration's residual change, and refreshed when an update contracts by less than refresh_contraction or
when the slow steps since it have cost about one Jacobian in extra evaluations; the kernels are called without
their derivative work (``jac=False``) in between. It stops on the same criteria as Newton's, the update also
with the next update it predicts below error_fraction of the tolerance, so the states are the same to the Newton
tolerance. A step whose Newton iteration fails (also with a fresh Jacobian) is redone in 2, 4,
.. MAX_SUBSTEPS sub-steps (by the caller); the outputs stay on the step grid.

Loop (speed, beyond the paper): compiled in one kernel (:func:`integrate`: steps, Newton iterations, the residual
assembly rom.enriched.assembly.forces with the T transforms, LU factors (rom.dense), history). It returns a status
code instead of raising; its caller redoes a failed step in sub-steps and resumes the
kernel after it, or raises. It records the forces of each step's last evaluation, at a state within the Newton
tolerance of the converged one (as rom.newmark.integrate). The same iteration in Python
(recording at the converged state) is kept beside it to check it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dense import lu_factor, lu_solve
from ..jit import njit
from ..kinematics import frame_rates
from ..params import ParameterError
from .assembly import O_ATH, O_DRAG, O_EK, O_EP, O_GTH, O_LIFT, _to_coordinates, forces, work
from .basis import K_ETA

#: status codes of :func:`integrate` (the caller acts on a failure: sub-steps, then NewtonError)
ST_OK, ST_NONFINITE, ST_NOT_CONVERGED, ST_SINGULAR = range(4)

#: highest order of the predictor (IterationSettings.predictor_order)
MAX_PREDICTOR_ORDER = 8
#: most Broyden corrections kept on one factored Jacobian (IterationSettings.broyden); more leave it as it is
BROYDEN_CAPACITY = 64


@dataclass(frozen=True)
class IterationSettings:
    """How the time loop's modified Newton iteration runs (beyond the paper; speed only: every choice stops on the
    same tolerance, SolverSettings.newton_tol, so the states agree to it).

    predictor_order: the step's first guess of the accelerations (and of the massless coordinates' positions),
    the polynomial through the previous 1 + predictor_order steps' values, extrapolated: 0 the previous value,
    1 linear, .. MAX_PREDICTOR_ORDER [-]. The accelerations are smooth to high order at 500 steps per cycle: on
    the standard 3-cycle case (E = 1e7 Pa) degree 1, 2, 3, 4, 5, 6, 8 take 6472 (the plain iteration), 5903,
    5613, 5297, 5067, 5008 and 5084 evaluations (with the other defaults, error_fraction 1); a step's predictor
    does not change the converged state.
    broyden: Broyden's (good) rank-one corrections of the kept inverse Jacobian, one per iteration from the
    residual change of the step (scaled by the coordinates' scales: the correction is the smallest in the
    norm of the Newton tolerance); they keep a factor contracting for longer. False: the factor unchanged.
    refresh_contraction: a fresh Jacobian at the next iteration when an update is not below this fraction of
    the previous one [-], in (0, 1).
    refresh_excess: a fresh Jacobian at the next step once the steps since the last one have taken this many
    evaluations beyond three per step (the fewest the stop on the update takes from a fresh factor) [-], 0:
    never for that reason. A Jacobian costs about 13 residual evaluations (bench/bench_enriched.py's breakdown):
    a factor that keeps the iteration slow is refreshed when it has cost about that much.
    error_fraction: after the start a step stops on the update below the tolerance (SolverSettings.newton_tol)
    when also the distance left that the contraction predicts, theta |dx| with theta = |dx| / |dx_prev| (the next
    update of a contracting iteration), is below this fraction of the tolerance [-], in (0, 1]; 1: on the update
    alone. Why: the update's stop leaves the state about theta |dx| from the solution, and a predictor that
    starts closer ends on an update nearer the tolerance: with degree 5 and the update alone the residuals along
    the E = 1e7 Pa run are 2.5x larger (median 1.2e-9 of the forces against 4.7e-10 with the linear predictor;
    largest 1.4e-7 against 3.1e-8); 0.01 brings them to 2.7e-10 and 2.0e-8 (the states as converged as the plain
    iteration's) for 8 % more evaluations.
    """

    predictor_order: int = 5  # [-] 0 .. MAX_PREDICTOR_ORDER
    broyden: bool = True
    refresh_contraction: float = 0.25  # [-]
    refresh_excess: int = 15  # [-] >= 0
    error_fraction: float = 0.01  # [-] in (0, 1]

    def __post_init__(self):
        if isinstance(self.predictor_order, bool) or self.predictor_order not in range(MAX_PREDICTOR_ORDER + 1):
            raise ParameterError(f"IterationSettings.predictor_order must be an integer in [0, "
                                 f"{MAX_PREDICTOR_ORDER}], got {self.predictor_order!r}")
        if not isinstance(self.broyden, bool):
            raise ParameterError(f"IterationSettings.broyden must be True or False, got {self.broyden!r}")
        r = self.refresh_contraction
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not 0.0 < r < 1.0:
            raise ParameterError(f"IterationSettings.refresh_contraction must be in (0, 1), got {r!r}")
        f = self.error_fraction
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not 0.0 < f <= 1.0:
            raise ParameterError(f"IterationSettings.error_fraction must be in (0, 1], got {f!r}")
        e = self.refresh_excess
        if isinstance(e, bool) or not isinstance(e, int) or not 0 <= e <= 1_000_000:
            raise ParameterError(f"IterationSettings.refresh_excess must be an integer in [0, 1000000], got {e!r}")


DEFAULT_ITERATION = IterationSettings()
#: default generalised-alpha spectral radius at infinity (SolverSettings.spectral_radius None; see
#: generalized_alpha): the largest value that runs the four validation wings (E = 1e5 and 1e6 Pa, in air and in
#: vacuo from the undeformed start). The plate reference's 0.8 leaves the enriched field's camber-twist modes at
#: omega h ~ 1 (2-3 kHz, 500 steps per cycle) ringing until a step fails (E = 1e6 Pa in vacuo, cycle 2, with
#: sub-steps too); 0.5 fails at E = 1e5 in vacuo; with u chordwise order 5 (the default field) 0.3 fails at
#: E = 1e6 in vacuo too (the energy jumps 20-fold at the end of cycle 2, Newton at step 1105), 0.2 runs all four
#: and moves no metric of the Fig. 4 wings in air at E = 1e6..1e8 by more than 0.1 % against 0.3
#: (docs/validation/enriched_dynamic.md)
SPECTRAL_RADIUS = 0.2


def generalized_alpha(rho_inf: float):
    """(alpha_m, alpha_f, gamma, beta) of the generalised-alpha method for spectral radius rho_inf at infinity
    (Chung & Hulbert 1993; beyond the paper, whose Newmark trapezoidal rule is rho_inf = 1: (1/2, 1/2, 1/2, 1/4)).

    Arnold & Bruels' form (2007): the equations of motion hold at t_{n+1} with the true accelerations z'';
    Newmark's updates advance with pseudo-accelerations a, (1 - alpha_m) a_{n+1} + alpha_m a_n =
    (1 - alpha_f) z''_{n+1} + alpha_f z''_n, a_0 = z''_0; second order, and rho_inf < 1 damps the modes the step
    does not resolve (omega h >> 1). Why: without that damping the soft wings' unresolved camber and twist modes
    ring step to step (the trapezoidal rule keeps their energy) until the nonlinear coupling blows up (E = 1e6 Pa
    in vacuo at cycle 2), as the plate reference does with rho_inf = 1 (docs/validation/enriched_dynamic.md).
    """
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gam = 0.5 + af - am
    return am, af, gam, 0.25 * (gam + 0.5) ** 2


def _newmark_update(z, zd, zdd, acc, k, y, h, ga):
    """Positions and rates of the coordinates y at step k from the accelerations zdd[k] (generalised-alpha,
    :func:`generalized_alpha`); returns the pseudo-accelerations a_k of those coordinates."""
    am, af, gam, beta = ga
    a_k = ((1.0 - af) * zdd[k, y] + af * zdd[k - 1, y] - am * acc[k - 1, y]) / (1.0 - am)
    z[k, y] = z[k - 1, y] + h * zd[k - 1, y] + h * h * ((0.5 - beta) * acc[k - 1, y] + beta * a_k)
    zd[k, y] = zd[k - 1, y] + h * ((1 - gam) * acc[k - 1, y] + gam * a_k)
    return a_k


@njit
def _ga_update(z, zd, zdd, acc, k, free0, dyn, h, am, af, gam, beta, a_k):
    """:func:`_newmark_update` for the dynamic coordinates from free0 on (a_k: their pseudo-accelerations)."""
    for i in range(free0, z.shape[1]):
        if dyn[i]:
            a = ((1.0 - af) * zdd[k, i] + af * zdd[k - 1, i] - am * acc[k - 1, i]) / (1.0 - am)
            z[k, i] = z[k - 1, i] + h * zd[k - 1, i] + h * h * ((0.5 - beta) * acc[k - 1, i] + beta * a)
            zd[k, i] = zd[k - 1, i] + h * ((1 - gam) * acc[k - 1, i] + gam * a)
            a_k[i] = a


@njit
def integrate(EA, pres, k0, free0, relaxed, h, ga, tol, maxit, modified, z, zd, zdd, acc, hist, iters,
              pred_order=5, broyden=True, refresh=0.25, refresh_excess=15, error_fraction=0.01):
    """The time loop (the Python one's iteration) from step k0 on, compiled (in place): generalised-alpha (ga =
    (alpha_m, alpha_f, gamma, beta)), Newton with the modified iteration (``modified``: the LU factors kept across
    iterations and steps while the updates contract by ``refresh`` or better, with Broyden's corrections if
    ``broyden``, or after ``refresh_excess`` evaluations beyond three per step; a full-Newton retry of a step that
    fails so), the predictor of order ``pred_order`` (IterationSettings), the forces recorded from each step's
    last evaluation (within the Newton tolerance of the converged state, as rom.newmark.integrate). Returns (status, step, residual norm, Jacobian evaluations): ST_OK,
    or the reason Newton stopped at ``step`` (ST_NONFINITE, ST_NOT_CONVERGED, ST_SINGULAR; nothing is raised: the
    caller redoes the step in sub-steps and resumes at step + 1, or raises)."""
    nt, nz = z.shape
    am, af, gam, beta = ga
    ga_r = (1.0 - af) / (1.0 - am)  # d a_{n+1} / d z''_{n+1}
    W = work(nz)
    W1 = work(nz)  # the relaxed start's second evaluation (its load stiffness)
    dyn = EA.dynamic
    nf = nz - free0
    pos = np.empty(nz, dtype=np.bool_)
    J = np.empty((nz, nz))
    Jm = np.empty((nz, nz))  # the Newton matrix's inertia and load part on the monomials
    LU = np.empty((nf, nf))
    piv = np.empty(nf, dtype=np.int64)
    dx = np.empty(nf)
    p = np.empty(nf)
    a_k = np.empty(nz)
    z_pred = np.empty(nz)
    zdd_pred = np.empty(nz)
    # Broyden's corrections of the factored Jacobian's inverse: J^-1 <- (I + U[b] S[b]^T) J^-1, b < nb
    U = np.empty((BROYDEN_CAPACITY, nf))
    S = np.empty((BROYDEN_CAPACITY, nf))
    wgt = np.empty(nf)  # the weights of the scaled inner product (1 / scale^2)
    for i in range(nf):
        wgt[i] = 1.0 / EA.scale[free0 + i] ** 2
    nb = 0
    have_s = False  # dx holds this step's previous update, made with the current inverse (Broyden)
    excess = 0  # evaluations beyond three per step since the last Jacobian (IterationSettings.refresh_excess)
    have_lu = False  # LU holds the kept Jacobian (modified Newton)
    n_jac = 0
    for k in range(k0, nt):
        if free0 == 1:
            z[k, 0], zd[k, 0], zdd[k, 0] = pres[k, 2], pres[k, 5], pres[k, 8]
        R_A, Om, Omd, dTh = frame_rates(pres[k, 0], pres[k, 1], pres[k, 3], pres[k, 4], pres[k, 6], pres[k, 7])
        if k == 0:
            cv = cq = 0.0
            for i in range(nz):
                pos[i] = not dyn[i] or (relaxed and EA.kind[i] != K_ETA)
        else:
            cv, cq = gam * h * ga_r, beta * h * h * ga_r
            for i in range(nz):
                pos[i] = not dyn[i]
            # the predictor (IterationSettings.predictor_order): the polynomial of degree n through the last
            # n + 1 values, at step k: sum_j (-1)^(j+1) C(n+1, j) X[k - j], j = 1..n+1
            order = min(pred_order, k - 1)
            for i in range(free0, nz):
                X = zdd if dyn[i] else z
                x = 0.0
                c = 1.0
                for j in range(1, order + 2):
                    c = c * (order + 2 - j) / j  # C(n+1, j)
                    x += (c if j % 2 == 1 else -c) * X[k - j, i]
                X[k, i] = x
        it = 0
        prev_step = math.inf
        full_step = False  # set when the modified iteration runs out of iterations: the step again, full Newton
        z_pred[:] = z[k]
        zdd_pred[:] = zdd[k]
        have_s = False
        while True:
            if k > 0:
                _ga_update(z, zd, zdd, acc, k, free0, dyn, h, am, af, gam, beta, a_k)
            new_J = k == 0 or not modified or not have_lu or full_step
            # no position unknowns (every coordinate dynamic, after the start): the Newton matrix's inertia and
            # load part is mapped from the monomials as one matrix (T^T (Mm - AJ + cv C + cq Kd) T, the same
            # terms as the four mapped apart; the inertia's three summed in its kernel, forces' ``transform``)
            combined = k > 0 and EA.inplane and not np.any(pos)
            forces(EA, R_A, Om, Omd, z[k], zd[k], zdd[k], cv, cq, new_J, W, not combined)
            n_jac += new_J
            # relative residual: the coordinate update alone can stall on ill-conditioned directions
            rn = gn = kn = an = 0.0
            finite = True
            for i in range(free0, nz):
                rn += W.Rv[i] ** 2
                gn += W.G[i] ** 2
                kn += W.Kf[i] ** 2
                an += W.A[i] ** 2
                finite = finite and math.isfinite(W.Rv[i])
            rel = math.sqrt(rn) / max(math.sqrt(gn) + math.sqrt(kn) + math.sqrt(an), 1e-300)
            if it > 0 and rel < 1e-12:
                break
            singular = False
            if finite and it < (maxit if k > 0 else 10 * maxit) and new_J:
                if combined:
                    Xm = W.Xm
                    for i in range(nz):
                        for l in range(nz):
                            Jm[i, l] = Xm[0, i, l] - Xm[4, i, l]
                    _to_coordinates(EA.T, EA.tlo, EA.thi, Jm, J, W.TX)
                    for i in range(nz):
                        for l in range(nz):
                            J[i, l] += cq * W.H[i, l]
                else:
                    for i in range(nz):
                        for l in range(nz):
                            if pos[l]:  # newton_jacobian
                                J[i, l] = W.H[i, l] + W.Kg[i, l] - W.AW[i, l]
                            else:
                                J[i, l] = (W.Mm[i, l] - W.AJ[i, l] + cv * W.C[i, l]
                                           + cq * (W.H[i, l] + W.Kd[i, l]))
                if k == 0:  # relaxed start: position unknowns of dynamic coordinates, and their load stiffness
                    sel = False
                    for l in range(nz):
                        sel = sel or (pos[l] and dyn[l])
                    if sel:
                        # new_J (True here) rather than the literal True, for jac and transform: numba would
                        # compile forces a second time (~40 s) for the literal argument types
                        forces(EA, R_A, Om, Omd, z[k], zd[k], zdd[k], 0.0, 1.0, new_J, W1, new_J)
                        for i in range(nz):
                            for l in range(nz):
                                if pos[l] and dyn[l]:
                                    J[i, l] += W.Kd[i, l] - (W1.AJ[i, l] - W.AJ[i, l])
                for i in range(nf):
                    for l in range(nf):
                        LU[i, l] = J[free0 + i, free0 + l]
                singular = not lu_factor(LU, piv)
                have_lu = k > 0 and modified and not singular
                nb = excess = 0
                have_s = False
            if not finite or singular or it >= (maxit if k > 0 else 10 * maxit):
                if k > 0 and modified and not full_step:
                    full_step, it, prev_step, have_s = True, 0, math.inf, False
                    z[k] = z_pred
                    zdd[k] = zdd_pred
                    continue
                if not finite:
                    return ST_NONFINITE, k, math.sqrt(rn), n_jac
                return (ST_SINGULAR if singular else ST_NOT_CONVERGED), k, math.sqrt(rn), n_jac
            # p = J^-1 R with the kept factor and its corrections
            for i in range(nf):
                p[i] = W.Rv[free0 + i]
            lu_solve(LU, piv, p)
            for b in range(nb):
                sp = 0.0
                for i in range(nf):
                    sp += S[b, i] * p[i]
                for i in range(nf):
                    p[i] += U[b, i] * sp
            fac = -1.0
            if broyden and have_s and nb < BROYDEN_CAPACITY:
                # Broyden's good update from this step's last update s = dx and the residual change y: the
                # corrected inverse maps y to s (secant) and differs from the kept one by a rank-one term, the
                # smallest in the scaled norm; since s = -J^-1 R_old, J^-1 y = p + s, and the update is
                # U = -p / <s, p + s>, S = W s, whose new step is -p <s, s> / <s, p + s> (exact algebra)
                ss = sps = 0.0
                for i in range(nf):
                    ws = wgt[i] * dx[i]
                    ss += ws * dx[i]
                    sps += ws * p[i]
                den = sps + ss
                if math.isfinite(den) and abs(den) > 1e-12 * ss:
                    for i in range(nf):
                        U[nb, i] = -p[i] / den
                        S[nb, i] = wgt[i] * dx[i]
                    nb += 1
                    fac = -ss / den
            for i in range(nf):
                dx[i] = fac * p[i]
            have_s = k > 0 and modified
            if k == 0:  # the start's quasi-static solve may begin far from its solution: limit the step
                big = 0.0
                for i in range(nf):
                    if pos[free0 + i]:
                        big = max(big, abs(dx[i]) / EA.scale[free0 + i])
                if big > 0.05:
                    for i in range(nf):
                        dx[i] *= 0.05 / big
            it += 1
            step = 0.0
            for i in range(nf):
                g = free0 + i
                if pos[g]:
                    z[k, g] += dx[i]
                    s = abs(dx[i]) / EA.scale[g]
                else:
                    zdd[k, g] += dx[i]
                    s = abs(dx[i]) * (cq if k > 0 else h * h) / EA.scale[g]
                step = max(step, s) if math.isfinite(s) else math.inf
            # the update below the tolerance, and (after the start) the distance left that the contraction
            # predicts, theta |dx| (theta = |dx| / |dx_prev|), below ``error_fraction`` of it
            if step < tol and (k == 0 or error_fraction >= 1.0
                               or (it > 1 and step * step < error_fraction * tol * prev_step)):
                break
            if modified and not new_J and step > refresh * prev_step:
                have_lu = False  # slow contraction: a fresh Jacobian at the next iteration
            prev_step = step
        if k > 0 and modified and have_lu:
            excess += max(it - 3, 0)
            if refresh_excess > 0 and excess >= refresh_excess:
                have_lu = False  # the kept factor has cost about a Jacobian in extra evaluations: a fresh one
        acc[k] = zdd[k]  # a_0 = z''_0; the prescribed and massless coordinates' a is not used
        if k > 0:
            _ga_update(z, zd, zdd, acc, k, free0, dyn, h, am, af, gam, beta, a_k)
            for i in range(free0, nz):
                if dyn[i]:
                    acc[k, i] = a_k[i]
            for i in range(nz):
                if not dyn[i]:
                    zd[k, i] = (z[k, i] - z[k - 1, i]) / h  # massless: for the power record only
        # recorded: the forces of the last evaluation, at a state within the Newton tolerance of the converged
        # one (as rom.newmark.integrate records; an evaluation at the converged state would cost 1 in 5)
        iters[k] = it
        _record(k, free0, pres, zd, W, dTh, it, hist)
    return ST_OK, nt - 1, 0.0, n_jac


@njit
def _record(k, free0, pres, zd, W, dTh, it, hist):
    """Drive torques (Eq. 32) and the power split P_total = P_iner + P_ela + P_aero (Eq. 35) of step k."""
    o = W.out
    Qphi_I = dTh[0] * o[O_GTH] + dTh[1] * o[O_GTH + 1] + dTh[2] * o[O_GTH + 2]
    Qphi_A = dTh[0] * o[O_ATH] + dTh[1] * o[O_ATH + 1] + dTh[2] * o[O_ATH + 2]
    Q_phi = Qphi_I - Qphi_A
    Q_th = o[O_GTH + 1] - o[O_ATH + 1]
    Q_eta = W.G[0] + W.Kf[0] - W.A[0] if free0 == 1 else 0.0
    phid, thd = pres[k, 3], pres[k, 4]
    p_iner = phid * Qphi_I + thd * o[O_GTH + 1]
    p_aero = -(phid * Qphi_A + thd * o[O_ATH + 1])
    p_ela = 0.0
    for i in range(zd.shape[1]):
        p_iner += W.G[i] * zd[k, i]
        p_aero -= W.A[i] * zd[k, i]
        p_ela += W.Kf[i] * zd[k, i]
    hist[k, 0], hist[k, 1], hist[k, 2], hist[k, 3], hist[k, 4] = o[O_LIFT], o[O_DRAG], Q_phi, Q_th, Q_eta
    hist[k, 5] = phid * Q_phi + thd * Q_th + zd[k, 0] * Q_eta
    hist[k, 6], hist[k, 7], hist[k, 8], hist[k, 9], hist[k, 10], hist[k, 11] = (p_aero, p_iner, p_ela, o[O_EK],
                                                                                 o[O_EP], it)
