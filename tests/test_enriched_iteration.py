"""The enriched time loop's modified Newton iteration (rom.enriched.integrator.IterationSettings) and the exact
speed-ups of its kernels' Newton matrices: the same states as the plain modified Newton iteration, in fewer
evaluations."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rom.cases import fig4_case
from rom.enriched import DEFAULT_ENRICHED
from rom.enriched.integrator import IterationSettings
from rom.params import ParameterError

#: the plain modified Newton iteration: the linear predictor, the factor unchanged between refreshes on slow
#: contraction only, the stop on the update alone
PLAIN = IterationSettings(predictor_order=1, broyden=False, refresh_excess=0, error_fraction=1.0)
METRICS = ("lift_mean_N", "power_kers_W", "power_nonkers_W", "pitch_amplitude", "twist_amplitude",
           "tip_pitch_amplitude")


def _case(E, **solver):
    case = dataclasses.replace(fig4_case(E), model=DEFAULT_ENRICHED)
    return dataclasses.replace(case, solver=dataclasses.replace(case.solver, **solver))


@pytest.mark.parametrize("kw, match", [
    (dict(predictor_order=9), r"IterationSettings.predictor_order must be an integer in \[0, 8\], got 9"),
    (dict(predictor_order=True), "IterationSettings.predictor_order"),
    (dict(predictor_order=-1), "IterationSettings.predictor_order"),
    (dict(broyden="yes"), "IterationSettings.broyden must be True or False"),
    (dict(refresh_contraction=1.0), r"IterationSettings.refresh_contraction must be in \(0, 1\), got 1.0"),
    (dict(refresh_contraction=0.0), "IterationSettings.refresh_contraction"),
    (dict(error_fraction=0.0), r"IterationSettings.error_fraction must be in \(0, 1\], got 0.0"),
    (dict(error_fraction=1.5), "IterationSettings.error_fraction"),
    (dict(refresh_excess=-1), r"IterationSettings.refresh_excess must be an integer in \[0, 1000000\], got -1"),
    (dict(refresh_excess=2.5), "IterationSettings.refresh_excess"),
])
def test_bad_iteration_settings_are_refused_by_name(kw, match):
    with pytest.raises(ParameterError, match=match):
        IterationSettings(**kw)


def test_simulate_enriched_refuses_a_non_settings_iteration():
    from rom.enriched.dynamics import simulate_enriched

    with pytest.raises(ParameterError, match="iteration must be an IterationSettings"):
        simulate_enriched(_case(1e7, cycles=1), iteration={"broyden": False})


@pytest.mark.parametrize("E", [1e5, 1e6, 1e7])
def test_faster_iteration_reaches_the_plain_iterations_metrics(E):
    """On the standard 3-cycle case (500 steps per cycle, 50 strips) the default iteration (predictor of degree
    5, Broyden's corrections, the refresh on extra evaluations) and the plain one (the code before them) both stop
    on an update below newton_tol = 1e-10 (scaled), so the states agree to ~1e-9 and the cycle metrics far within
    1e-4 (measured at most ~1e-5, the KERS power of E = 1e5 Pa: a small mean of a large oscillating power); a
    wrong Broyden update or predictor that still converged to a looser state would show in q. The default must
    also cost less, in evaluations plus 13 per Jacobian (its cost in evaluations, docs/speed.md): measured 0.81,
    0.89 and 0.76 of the plain iteration's at E = 1e5, 1e6, 1e7 Pa (E = 1e7: 5466 evaluations and 145 Jacobians
    against 6472 and 248; the soft wings need about a Jacobian per step either way)."""
    from rom.enriched.dynamics import simulate_enriched

    case = _case(E)
    new = simulate_enriched(case)
    old = simulate_enriched(case, iteration=PLAIN)
    mn, mo = new.metrics(), old.metrics()
    for k in METRICS:
        assert getattr(mn, k) == pytest.approx(getattr(mo, k), rel=1e-4), k
    np.testing.assert_allclose(new.q, old.q, rtol=0, atol=1e-7 * np.abs(old.q).max())
    cost = lambda r: r.newton_iterations.sum() + 13 * r.jacobian_evaluations  # noqa: E731
    assert cost(new) < (0.85 if E == 1e7 else 0.95) * cost(old)


def test_each_setting_alone_keeps_the_states():
    """Each change alone (the others as the plain iteration) reaches the plain iteration's states to the Newton
    tolerance (scaled 1e-10 per step; 1e-8 of the largest coordinate allows for the steps' accumulation), on a
    short run: a predictor, Broyden update or refresh that changed the converged state would show here."""
    from rom.enriched.dynamics import simulate_enriched

    case = _case(1e7, strips=10, steps_per_cycle=200, cycles=1)
    old = simulate_enriched(case, iteration=PLAIN)
    for kw in (dict(predictor_order=5), dict(predictor_order=0), dict(broyden=True), dict(refresh_excess=15),
               dict(error_fraction=0.01)):
        new = simulate_enriched(case, iteration=dataclasses.replace(PLAIN, **kw))
        np.testing.assert_allclose(new.q, old.q, rtol=0, atol=1e-8 * np.abs(old.q).max(), err_msg=str(kw))
        np.testing.assert_allclose(new.lift, old.lift, rtol=0, atol=1e-6 * np.abs(old.lift).max(),
                                   err_msg=str(kw))


def test_predictor_and_broyden_each_save_work():
    """The predictor of degree 5 starts closer (fewer evaluations) and Broyden's corrections keep the factor
    contracting (fewer Jacobians), each against the plain iteration on the standard E = 1e7 Pa case, one cycle
    (measured on 3 cycles: 6472 -> 5004 evaluations with the predictor; 234 -> 127 Jacobians with Broyden after
    it)."""
    from rom.enriched.dynamics import simulate_enriched

    case = _case(1e7, cycles=1)
    old = simulate_enriched(case, iteration=PLAIN)
    pred = simulate_enriched(case, iteration=dataclasses.replace(PLAIN, predictor_order=5))
    broy = simulate_enriched(case, iteration=dataclasses.replace(PLAIN, predictor_order=5, broyden=True))
    assert pred.newton_iterations.sum() < 0.9 * old.newton_iterations.sum()
    assert broy.jacobian_evaluations < 0.75 * pred.jacobian_evaluations


def _state(case, k=400):
    """The model, its arrays and the frame rates and state of step k of a short run of ``case``."""
    from rom.enriched.arrays import EnrichedModel
    from rom.enriched.dynamics import simulate_enriched
    from rom.kinematics import frame_rates
    from rom.simulation import prescribed_motion, time_grid

    res = simulate_enriched(case)
    EM = EnrichedModel(case)
    z, zd, zdd = (np.ascontiguousarray(a[k, 2:]) for a in (res.q, res.qd, res.qdd))
    p = prescribed_motion(case, time_grid(case))[k]
    return EM, EM.arrays(), frame_rates(p[0], p[1], p[3], p[4], p[6], p[7]), z, zd, zdd


def test_combined_newton_matrices_equal_the_separate_ones():
    """inertia_full's ``combine`` (Mm + cv C + cq Kd summed in one pass) and aero's ``fold`` (AJ + cq AW, AW
    zero) give the separate matrices' combination to round-off (1e-12 of the largest entry; the same terms, added
    in another order), and the time loop's assembled Newton matrix (forces without ``transform``) equals
    newton_jacobian's from the separate matrices mapped with T; a dropped or doubled term differs at O(1)."""
    from rom.enriched.assembly import _to_coordinates, forces, work
    from rom.enriched.inertia import inertia_full
    from rom.enriched.loads import aero

    case = _case(1e6, strips=12, steps_per_cycle=500, cycles=1)
    EM, EA, (R_A, Om, Omd, _), z, zd, zdd = _state(case)
    nz = EM.nz
    zm, zdm, zddm = EM.T @ z, EM.T @ zd, EM.T @ zdd
    h = 1.0 / (case.kinematics.frequency * case.solver.steps_per_cycle)
    cv, cq = 0.6 * h, 0.3 * h * h
    G1, G2 = np.empty(nz), np.empty(nz)
    M1, C1, K1, M2, C2, K2 = (np.empty((nz, nz)) for _ in range(6))
    args = (EA.kind, EA.pi, EA.pj, EA.R, EA.c, EA.xi_in, EA.zeta_in, EA.w_in, EA.PHI_in)
    inertia_full(Om, Omd, zm, zdm, zddm, *args, G1, M1, C1, K1, True, False, cv, cq)
    inertia_full(Om, Omd, zm, zdm, zddm, *args, G2, M2, C2, K2, True, True, cv, cq)
    want = M1 + cv * C1 + cq * K1
    np.testing.assert_allclose(M2, want, rtol=0, atol=1e-12 * np.abs(want).max())
    np.testing.assert_array_equal(G2, G1)
    A1, A2 = np.empty(nz), np.empty(nz)
    J1, W1, J2, W2 = (np.empty((nz, nz)) for _ in range(4))
    la = (EA.kind, EA.pi, EA.pj, EA.R, EA.c, EA.xs, EA.ws, EA.N_s, EA.PHI_s, EA.K, EA.rho, cv, cq)
    aero(Om, Omd, R_A, zm, zdm, zddm, *la, A1, J1, W1, True, False)
    aero(Om, Omd, R_A, zm, zdm, zddm, *la, A2, J2, W2, True, True)
    want = J1 + cq * W1
    np.testing.assert_allclose(J2, want, rtol=0, atol=1e-12 * np.abs(want).max())
    assert not np.any(W2)
    np.testing.assert_array_equal(A2, A1)
    # the loop's matrix: T^T (Xm[0] - Xm[4]) T + cq H against the separate matrices mapped back one by one; T's
    # coefficients (up to ~1e6) amplify the monomial sums' round-off: the loop's matrix from the four separate
    # monomial matrices differs from the mapped ones by 3e-7 of the largest entry, the combined one by 6e-7
    # (measured), so 3e-6 (a dropped term is caught on the monomials above, to 1e-12)
    Wt, Wf = work(nz), work(nz)
    forces(EA, R_A, Om, Omd, z, zd, zdd, cv, cq, True, Wt, True)
    forces(EA, R_A, Om, Omd, z, zd, zdd, cv, cq, True, Wf, False)
    J = np.empty((nz, nz))
    _to_coordinates(EA.T, EA.tlo, EA.thi, Wf.Xm[0] - Wf.Xm[4], J, Wf.TX)
    J += cq * Wf.H
    want = Wt.Mm - Wt.AJ + cv * Wt.C + cq * (Wt.H + Wt.Kd)
    np.testing.assert_allclose(J, want, rtol=0, atol=3e-6 * np.abs(want).max())


def test_a_run_the_accelerated_iteration_cannot_finish_is_the_plain_iterations_run():
    """At 100 steps per cycle and E = 1e5 Pa the degree-5 predictor's run fails the energy check (a numerical
    blow-up), where the plain iteration finishes: simulate_enriched falls back to it, and returns its run exactly
    (the same function on the same case)."""
    from rom.enriched.dynamics import PLAIN_ITERATION, _simulate_compiled, simulate_enriched
    from rom.newmark import NewtonError
    from rom.params import Case, SolverSettings

    base = Case()
    case = dataclasses.replace(
        base, wing=dataclasses.replace(base.wing, root_stiffness=1e-4, young_modulus=1e5),
        kinematics=dataclasses.replace(base.kinematics, frequency=25.0), model=DEFAULT_ENRICHED,
        solver=SolverSettings(steps_per_cycle=100, strips=10))
    with pytest.raises(NewtonError, match="created"):
        _simulate_compiled(case, None, True, IterationSettings())
    plain = _simulate_compiled(case, None, True, PLAIN_ITERATION)
    res = simulate_enriched(case)
    np.testing.assert_array_equal(res.q, plain.q)
    assert np.isfinite(res.metrics().lift_mean_N)
