"""Time integration of the enriched model (Eq. 30-35 on the enriched field; beyond the paper: docs/theory.md
Sec. 11): :func:`simulate_enriched`, the same outputs as rom.simulate.

Coordinates z = [eta, field coordinates of :class:`rom.enriched.field.EnrichedField`] (rom.enriched.basis). By
default (``ModelParams.inplane_inertia``) every coordinate is dynamic; the alternative treats u, v as massless,
solved with the others in each Newton iteration (rom.enriched.inertia). The pieces, from the bottom:
``arrays`` (the precomputed arrays of a case), ``basis``, ``inertia``, ``loads`` (the strip loads on the
deformed chords), ``assembly`` (the residual and its matrices at one instant), ``integrator`` (generalised-alpha
with Newton; the compiled loop), ``substeps`` (a failed step redone in sub-steps), ``result`` (the result, the
energy check), ``instant`` (the equations at a given state).

Here: the compiled loop (rom.enriched.integrator.integrate) run to the end, a step it cannot take redone in
sub-steps and the kernel resumed after it; the same iteration in Python (:func:`_simulate_python`, recording at
the converged state) kept to check it (``compiled=False``).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..kinematics import frame_rates
from ..motion import prescribed_motion, time_grid
from ..params import Case, ParameterError
from .arrays import EnrichedModel
from .assembly import _forces, newton_jacobian
from .basis import K_ETA
from .instant import _record_python
from .integrator import (BROYDEN_CAPACITY, DEFAULT_ITERATION, SPECTRAL_RADIUS, ST_NONFINITE, ST_OK, ST_SINGULAR,
                         IterationSettings, _newmark_update, generalized_alpha, integrate)
from .result import EnrichedSimulationResult, _result
from .substeps import substep_recovery


def simulate_enriched(case: Case, zd0=None, modified_newton: bool = True, compiled: bool = True,
                      iteration: IterationSettings = DEFAULT_ITERATION) -> EnrichedSimulationResult:
    """Time integration of the enriched model (rom.enriched.integrator's docstring); same outputs as rom.simulate.

    zd0: initial body rates (default: at rest, the sweep at its prescribed velocity). The start is undeformed,
    or (``solver.start == 'relaxed'``) with the elastic coordinates in equilibrium with the loads at t = 0.
    modified_newton: after the start, keep the factored Jacobian across iterations and steps while the updates
    contract by iteration.refresh_contraction per iteration or better (the converged state is the same to the
    Newton tolerance; residual-only evaluations skip most of the kernels' work). False: the Jacobian at every
    iteration (for benchmarks).
    iteration: the modified iteration's predictor, Broyden corrections and refresh rules
    (rom.enriched.integrator.IterationSettings).
    compiled: the loop in one compiled kernel (rom.enriched.integrator.integrate; a step it cannot take is redone
    in sub-steps here, rom.enriched.substeps.substep_recovery, and the kernel resumes after it); False: the same
    iteration in Python (:func:`_simulate_python`, kept to check the compiled one). A run that fails with
    ``iteration`` is run again with :data:`PLAIN_ITERATION`; raises NewtonError if that fails too: a step that
    fails also in sub-steps, or a step that created energy as a numerical blow-up does
    (rom.enriched.result.check_energy_balance).
    """
    from ..newmark import NewtonError

    if not isinstance(iteration, IterationSettings):
        raise ParameterError(f"simulate_enriched: iteration must be an IterationSettings, got {iteration!r}")
    run = _simulate_compiled if compiled else _simulate_python
    try:
        return run(case, zd0, modified_newton, iteration)
    except NewtonError:
        # a run the accelerated iteration cannot finish (its degree-5 predictor at coarse steps, e.g. 100 per
        # cycle at E = 1e5 Pa, lands where the energy check fails) is run again with the plain iteration, which
        # stops on the same tolerance: a run that either iteration finishes has the same states to it
        if iteration == PLAIN_ITERATION:
            raise
        return run(case, zd0, modified_newton, PLAIN_ITERATION)


#: the plain modified Newton iteration: the previous step's accelerations extrapolated linearly, the factor kept
#: without corrections, the stop on the update alone (the fallback of :func:`simulate_enriched`)
PLAIN_ITERATION = IterationSettings(predictor_order=1, broyden=False, refresh_excess=0, error_fraction=1.0)


def _simulate_compiled(case: Case, zd0, modified_newton: bool, iteration: IterationSettings):
    """:func:`simulate_enriched`'s compiled loop with one iteration's settings (raises NewtonError)."""
    from ..newmark import NewtonError

    t_wall = time.perf_counter()
    EM, zd0 = _model_and_rates(case, zd0)
    s = case.solver
    t = time_grid(case)
    pres = prescribed_motion(case, t)
    nt, nz = t.size, EM.nz
    h = float(t[1] - t[0])
    ga = generalized_alpha(SPECTRAL_RADIUS if s.spectral_radius is None else s.spectral_radius)
    acc = np.zeros((nt, nz))  # pseudo-accelerations a (generalized_alpha)
    free0 = 1 if case.model.prescribed_pitch is not None else 0
    z, zd, zdd = np.zeros((nt, nz)), np.zeros((nt, nz)), np.zeros((nt, nz))
    if zd0 is not None:
        zd[0] = zd0
    dyn = EM.dynamic
    hist = np.zeros((nt, 12))
    iters = np.zeros(nt, dtype=np.int64)
    substeps = np.zeros(nt, dtype=int)  # sub-steps of a step redone by substep_recovery (0: not redone)
    EA = EM.arrays()
    k0 = n_jac = 0
    while k0 < nt:
        status, kf, res, nj = integrate(EA, pres, k0, free0, s.start == "relaxed", h, ga, s.newton_tol,
                                        s.newton_max_iter, modified_newton, z, zd, zdd, acc, hist, iters,
                                        iteration.predictor_order, iteration.broyden,
                                        float(iteration.refresh_contraction), iteration.refresh_excess,
                                        float(iteration.error_fraction))
        n_jac += nj
        if status == ST_OK:
            break
        rec = substep_recovery(EM, case, t[kf - 1], h, ga, free0, z[kf - 1], zd[kf - 1], zdd[kf - 1],
                               acc[kf - 1]) if kf > 0 else None
        if rec is None:
            if status == ST_NONFINITE:
                raise NewtonError(f"enriched model: non-finite residual at t = {t[kf]:.6g} s (step {kf})")
            if status == ST_SINGULAR:
                raise NewtonError(f"enriched model: singular Jacobian at t = {t[kf]:.6g} s (step {kf})")
            raise NewtonError(f"enriched model: Newton did not converge at t = {t[kf]:.6g} s (step {kf} of "
                              f"{nt - 1}); residual norm {res:.3e}")
        z[kf], zd[kf], zdd[kf], acc[kf], substeps[kf], iters[kf] = rec  # the step redone in sub-steps
        zd[kf, ~dyn] = (z[kf, ~dyn] - z[kf - 1, ~dyn]) / h  # massless: for the power record only
        fr = frame_rates(pres[kf, 0], pres[kf, 1], pres[kf, 3], pres[kf, 4], pres[kf, 6], pres[kf, 7])
        hist[kf] = _record_python(EM, fr, pres[kf], free0, z[kf], zd[kf], zdd[kf], iters[kf])
        k0 = kf + 1  # the compiled loop resumes after it (with a fresh Jacobian)
    return _result(EM, case, t, pres, z, zd, zdd, hist, iters, substeps, n_jac, t_wall)


def _model_and_rates(case: Case, zd0):
    """The EnrichedModel of ``case`` and the checked initial rates (None or an (nz,) array)."""
    EM = EnrichedModel(case)
    if zd0 is not None:
        zd0 = np.asarray(zd0, float)
        if zd0.shape != (EM.nz,) or not np.all(np.isfinite(zd0)):
            raise ParameterError(f"simulate_enriched: zd0 must be {EM.nz} finite rates [eta, field coordinates], "
                                 f"got shape {zd0.shape}")
    return EM, zd0



def _simulate_python(case: Case, zd0, modified_newton: bool,
                     iteration: IterationSettings = DEFAULT_ITERATION) -> EnrichedSimulationResult:
    """:func:`simulate_enriched`'s loop in Python on :func:`rom.enriched.assembly._forces` (kept to check the
    compiled one); records each step at its converged state."""
    from ..newmark import NewtonError

    t_wall = time.perf_counter()
    EM, zd0 = _model_and_rates(case, zd0)
    s = case.solver
    t = time_grid(case)
    pres = prescribed_motion(case, t)
    nt, nz = t.size, EM.nz
    h = float(t[1] - t[0])
    ga = generalized_alpha(SPECTRAL_RADIUS if s.spectral_radius is None else s.spectral_radius)
    gam, beta = ga[2], ga[3]
    ga_r = (1.0 - ga[1]) / (1.0 - ga[0])  # d a_{n+1} / d z''_{n+1}
    acc = np.zeros((nt, nz))  # pseudo-accelerations a (generalized_alpha)
    free0 = 1 if case.model.prescribed_pitch is not None else 0
    z, zd, zdd = np.zeros((nt, nz)), np.zeros((nt, nz)), np.zeros((nt, nz))
    if zd0 is not None:
        zd[0] = np.asarray(zd0, float).reshape(nz)
    dyn = EM.dynamic.copy()
    free = np.arange(free0, nz)
    hist = np.zeros((nt, 12))
    iters = np.zeros(nt, dtype=int)
    substeps = np.zeros(nt, dtype=int)  # sub-steps of a step redone by substep_recovery (0: not redone)
    # the kept Jacobian's inverse (modified Newton; nz x nz, 63 on the default field: a product is cheaper than a
    # solve call)
    Jinv = None
    nb = 0  # Broyden corrections of Jinv since it was computed
    excess = 0  # evaluations beyond three per step since (IterationSettings.refresh_excess)
    n_jac = 0  # Jacobian evaluations
    for k in range(nt):
        if free0:
            z[k, 0], zd[k, 0], zdd[k, 0] = pres[k, 2], pres[k, 5], pres[k, 8]
        fr = frame_rates(pres[k, 0], pres[k, 1], pres[k, 3], pres[k, 4], pres[k, 6], pres[k, 7])
        if k == 0:
            cv = cq = 0.0
            # unknown: accelerations of dynamic coordinates, positions of massless ones (and of the elastic
            # dynamic ones for the relaxed start, with their accelerations 0)
            pos = ~dyn.copy()
            if s.start == "relaxed":
                pos |= np.array([kk != K_ETA for kk in EM.kind])
        else:
            cv, cq = gam * h * ga_r, beta * h * h * ga_r
            pos = ~dyn
            order = min(iteration.predictor_order, k - 1)  # the predictor (IterationSettings)
            coef = [(-1) ** (j + 1) * math.comb(order + 1, j) for j in range(1, order + 2)]
            for i in free:
                X = zdd if dyn[i] else z
                X[k, i] = sum(cj * X[k - j, i] for j, cj in enumerate(coef, 1))
        it = 0
        s_prev = None  # this step's previous update, made with the current inverse (Broyden)
        prev_step = math.inf
        full_step = False  # set when the modified iteration runs out of iterations: the step again, full Newton
        z_pred, zdd_pred = z[k].copy(), zdd[k].copy()
        while True:
            if k > 0:
                _newmark_update(z, zd, zdd, acc, k, dyn & (np.arange(nz) >= free0), h, ga)
            new_J = k == 0 or not modified_newton or Jinv is None or full_step
            with np.errstate(over="ignore", invalid="ignore"):  # non-finite: handled below (the step redone)
                Rv, G, Kf, A, Mm, AJ, H, out = _forces(EM, fr, z[k], zd[k], zdd[k], cv, cq, jac=new_J)
                n_jac += new_J
                Rf = Rv[free]
                # relative residual: the coordinate update alone can stall on ill-conditioned directions
                rel = np.linalg.norm(Rf) / max(np.linalg.norm(G[free]) + np.linalg.norm(Kf[free])
                                               + np.linalg.norm(A[free]), 1e-300)
            if it > 0 and rel < 1e-12:
                break
            finite = np.all(np.isfinite(Rf))
            if not finite or it >= (s.newton_max_iter if k > 0 else 10 * s.newton_max_iter):
                if k > 0 and modified_newton and not full_step:
                    full_step, it, prev_step, s_prev = True, 0, math.inf, None
                    z[k], zdd[k] = z_pred, zdd_pred
                    z_pred, zdd_pred = z_pred.copy(), zdd_pred.copy()
                    continue
                rec = substep_recovery(EM, case, t[k - 1], h, ga, free0, z[k - 1], zd[k - 1], zdd[k - 1],
                                       acc[k - 1]) if k > 0 else None
                if rec is not None:  # the step redone in sub-steps (substep_recovery)
                    z[k], zd[k], zdd[k], acc[k], substeps[k], it = rec
                    Jinv = None
                    break
                if not finite:
                    raise NewtonError(f"enriched model: non-finite residual at t = {t[k]:.6g} s (step {k})")
                raise NewtonError(f"enriched model: Newton did not converge at t = {t[k]:.6g} s (step {k} of "
                                  f"{nt - 1}); residual norm {np.linalg.norm(Rf):.3e}")
            if not new_J:
                if iteration.broyden and s_prev is not None and nb < BROYDEN_CAPACITY:
                    # Broyden's good update of the inverse (rom.enriched.integrator.integrate): it maps the
                    # residual change y to the last update s, the correction smallest in the scaled norm
                    ws = s_prev / EM.scale[free] ** 2
                    Hy = Jinv @ (Rf - R_prev)
                    den = ws @ Hy
                    if np.isfinite(den) and abs(den) > 1e-12 * (ws @ s_prev):
                        Jinv = Jinv + np.outer(s_prev - Hy, ws @ Jinv) / den
                        nb += 1
                dx = -(Jinv @ Rf)
            else:
                nb, excess, s_prev = 0, 0, None
                J = newton_jacobian(Mm, AJ, H, out, cv, cq, pos)
                if k == 0 and np.any(pos & dyn):  # relaxed start: position unknowns of dynamic coordinates
                    AJ1 = _forces(EM, fr, z[k], zd[k], zdd[k], 0.0, 1.0)[5] - AJ  # their load stiffness
                    sel = pos & dyn
                    J[:, sel] += out["Kd"][:, sel] - AJ1[:, sel]
                Jf = J[np.ix_(free, free)]
                if k > 0 and modified_newton:
                    Jinv = np.linalg.inv(Jf)
                    dx = -(Jinv @ Rf)
                else:
                    dx = -np.linalg.solve(Jf, Rf)
            if k > 0 and modified_newton:
                s_prev, R_prev = dx.copy(), Rf.copy()
            if k == 0:  # the start's quasi-static solve may begin far from its solution: limit the step
                big = np.max(np.abs(dx) / EM.scale[free] * pos[free])
                if big > 0.05:
                    dx *= 0.05 / big
            it += 1
            pf = pos[free]
            ip, ia = free[pf], free[~pf]
            z[k, ip] += dx[pf]
            zdd[k, ia] += dx[~pf]
            step = max(np.max(np.abs(dx[pf]) / EM.scale[ip], initial=0.0),
                       np.max(np.abs(dx[~pf]) * (cq if k > 0 else h * h) / EM.scale[ia], initial=0.0))
            # after the start also the next update the contraction predicts below error_fraction of the tolerance
            if step < s.newton_tol and (k == 0 or iteration.error_fraction >= 1.0 or (
                    it > 1 and step * step < iteration.error_fraction * s.newton_tol * prev_step)):
                break
            if modified_newton and not new_J and step > iteration.refresh_contraction * prev_step:
                Jinv = None  # slow contraction: a fresh Jacobian at the next iteration
            prev_step = step
        if k > 0 and modified_newton and Jinv is not None and not substeps[k]:
            excess += max(it - 3, 0)
            if 0 < iteration.refresh_excess <= excess:
                Jinv = None  # the kept inverse has cost about a Jacobian in extra evaluations: a fresh one
        if not substeps[k]:  # (sub-steps: their own updates)
            acc[k] = zdd[k]  # a_0 = z''_0; the prescribed and massless coordinates' a is not used
            if k > 0:
                y = dyn & (np.arange(nz) >= free0)
                acc[k, y] = _newmark_update(z, zd, zdd, acc, k, y, h, ga)
        if k > 0:
            zd[k, ~dyn] = (z[k, ~dyn] - z[k - 1, ~dyn]) / h  # massless: for the power record only
        iters[k] = it
        hist[k] = _record_python(EM, fr, pres[k], free0, z[k], zd[k], zdd[k], it)
    return _result(EM, case, t, pres, z, zd, zdd, hist, iters, substeps, n_jac, t_wall)
