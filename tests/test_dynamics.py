"""Time integration: conservation, periodic power balance, limits, symmetry and convergence."""
import math

import numpy as np
import pytest

import rom
from rom.cases import FIG4_YOUNG_MODULI, fig4_case
from rom.params import Case, FluidParams, Harmonic, Kinematics, ModelParams, SolverSettings, WingParams


def free_vibration(steps):
    """No air, sweep held at zero, released from an initial pitch and twist."""
    case = Case(kinematics=Kinematics(sweep_amplitude=0.0), fluid=FluidParams(density=0.0),
                solver=SolverSettings(steps_per_cycle=steps, cycles=2))
    r = rom.simulate(case, z0=[0.2, 0.1, 0.3, 0.0])
    E = r.kinetic_energy + r.potential_energy
    return np.max(np.abs(E - E[0])) / E[0], r


def test_free_vibration_conserves_energy_second_order():
    """Newmark (1/2, 1/4) conserves the energy of the nonlinear free vibration up to its O(h^2) error.

    The energy error stays bounded (no drift) and falls by ~4x per halving of h (measured 3.9-4.3).
    4000 steps over 80 ms resolve the shortening mode (about 800 Hz) with ~12 steps per period: 2e-4.
    """
    e1, r = free_vibration(2000)
    e2, _ = free_vibration(4000)
    assert e2 < 2e-4
    assert e1 / e2 > 3.5
    assert np.ptp(r.pitch) > 0.3 and np.ptp(r.tip_twist) > 0.3  # it did vibrate
    assert np.all(r.power_total == 0.0)  # nothing prescribed moves: no drive work


@pytest.fixture(scope="module")
def paper():
    return rom.simulate(Case())


def test_periodic_power_balance(paper):
    """Energy theorem over the analysed cycle: mean P_total - mean P_aero = (Delta E_k + Delta E_p) / T exactly,
    and in the (nearly) periodic third cycle the inertial and elastic means are below 0.2 % of the total.

    The first identity is checked to 1e-3 of P (trapezoidal quadrature of the power vs. the energy change at
    500 steps per cycle); the 0.2 % is what remains of the start-up transient in cycle 3.
    """
    m = paper.metrics()
    sl = paper.analysed
    T = paper.case.kinematics.period
    dE = (paper.kinetic_energy[sl][-1] - paper.kinetic_energy[sl][0]
          + paper.potential_energy[sl][-1] - paper.potential_energy[sl][0])
    assert m.power_kers_W - m.power_aero_W == pytest.approx(dE / T, abs=1e-3 * m.power_kers_W)
    # instantaneous split: exact but for q' . (Newton residual), as forces are recorded at the last residual
    # evaluation (updates below newton_tol = 1e-10): measured 1e-6 of the peak power
    np.testing.assert_allclose(paper.power_total, paper.power_aero + paper.power_inertial + paper.power_elastic,
                               rtol=0, atol=1e-5 * np.max(np.abs(paper.power_total)))
    assert abs(m.power_inertial_W) < 2e-3 * m.power_kers_W
    assert abs(m.power_elastic_W) < 2e-3 * m.power_kers_W
    assert m.power_kers_W == pytest.approx(m.power_aero_W, rel=2e-3)  # KERS: Eq. 36
    assert m.power_nonkers_W >= m.power_kers_W  # Eq. 37 drops the negative part


def test_symmetric_strokes(paper):
    """Down- and upstroke are mirror images in steady state: mean drag ~ 0, equal half-cycle lift (0.1 %)."""
    m = paper.metrics()
    assert abs(m.drag_mean_N) < 1e-3 * np.max(np.abs(paper.drag[paper.analysed]))
    assert m.lift_first_half_N == pytest.approx(m.lift_second_half_N, rel=1e-3)
    # pitch is odd over a half period: eta(t + T/2) = -eta(t)
    sl = paper.analysed
    half = paper.case.solver.steps_per_cycle // 2
    eta = paper.pitch[sl]
    np.testing.assert_allclose(eta[half:], -eta[:-half], atol=0.01 * np.max(np.abs(eta)))


def test_lift_is_positive_and_wing_pitches_back(paper):
    """Sign check: a passive wing pitches against its motion (eta < 0 while phi' > 0) and makes upward lift."""
    m = paper.metrics()
    assert m.lift_mean_N > 0
    sl = paper.analysed
    mid_downstroke = np.argmax(paper.qd[sl, 0])  # largest sweep rate
    assert paper.pitch[sl][mid_downstroke] < 0


def test_stiff_limit_is_the_rigid_wing():
    """E -> infinity: the twistable wing's metrics tend to the rigid wing's as 1/E (measured 1.5e-5 at 1e11)."""
    rig = rom.simulate(Case(model=ModelParams(rigid=True))).metrics()
    stiff = rom.simulate(Case(wing=WingParams(young_modulus=1e11))).metrics()
    for k in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "pitch_amplitude"):
        assert getattr(stiff, k) == pytest.approx(getattr(rig, k), rel=1e-4), k
    assert stiff.twist_amplitude < 1e-3 * rig.pitch_amplitude


def test_time_step_convergence_is_second_order():
    """Pitch and twist histories of the first cycle against a 16000-step solution: error ratio ~4 per halving."""
    def run(n):
        return rom.simulate(Case(solver=SolverSettings(steps_per_cycle=n, cycles=1)))

    ref = run(8000)
    errs = []
    for n in (1000, 2000):
        r = run(n)
        errs.append(max(np.max(np.abs(r.pitch - ref.pitch[::8000 // n])),
                        np.max(np.abs(r.tip_twist - ref.tip_twist[::8000 // n]))))
    # Richardson: with e(h) ~ C h^2 and the reference at h/4 of the finer run, e1/e2 -> 4 * (1 - 1/16)/(1 - 1/4)
    assert errs[0] / errs[1] > 3.0
    assert errs[1] < 1e-3  # rad, at 2000 steps per cycle


def test_strip_convergence_is_second_order():
    """Midpoint blade elements: mean lift converges as 1/strips^2 (ratio ~4 per doubling)."""
    lift = {ns: rom.simulate(Case(solver=SolverSettings(strips=ns, cycles=2))).metrics().lift_mean_N
            for ns in (10, 20, 40, 160)}
    e = [abs(lift[ns] - lift[160]) for ns in (10, 20, 40)]
    assert e[0] / e[1] > 3.0 and e[1] / e[2] > 3.0
    assert e[2] < 1e-4 * lift[160]


@pytest.mark.parametrize("E", FIG4_YOUNG_MODULI)
def test_twist_order_convergence_fig4(E):
    """Paper Fig. 4: the quadratic twist is close to the quintic one; the linear one is worse.

    Max tip-twist difference over the analysed cycle, relative to the order-5 amplitude: measured 0.9 %, 2.6 %,
    4.7 %, 3.7 % for E = 1e8..1e5 (order 2) and 4-19 % (order 1); 6 % bounds the quadratic model's error.
    """
    tw = {}
    for order in (1, 2, 5):
        r = rom.simulate(fig4_case(E, order))
        tw[order] = r.tip_twist[r.analysed]
    amp = np.max(np.abs(tw[5]))
    d1 = np.max(np.abs(tw[1] - tw[5])) / amp
    d2 = np.max(np.abs(tw[2] - tw[5])) / amp
    assert d2 < 0.06
    assert d1 > d2


def test_prescribed_pitch_drive_power_balance():
    """All rotations prescribed (rigid wing): the drive power on sweep and pitch equals aero + dE_k/dt; the
    pitch torque balances spring, inertia and air exactly at every step (no free coordinates)."""
    kin = Kinematics()
    pitch = Harmonic(amplitude=math.radians(45), frequency=kin.frequency, phase=-math.pi / 2)
    r = rom.simulate(Case(model=ModelParams(rigid=True, prescribed_pitch=pitch)))
    np.testing.assert_allclose(r.pitch, pitch(r.t)[0], atol=1e-14)
    m = r.metrics()
    assert abs(m.power_inertial_W) < 1e-6 * m.power_kers_W  # exactly periodic motion: dE_k averages out
    assert m.power_kers_W == pytest.approx(m.power_aero_W, rel=1e-6)
    assert np.max(np.abs(r.torque_pitch)) > 0
    assert m.lift_mean_N > 0  # eta = -45 deg sin(...) turns the wing against the stroke: positive lift


def test_newton_failure_is_reported_clearly():
    """A far too large time step with a very soft wing fails with time, step and residual in the message."""
    case = Case(wing=WingParams(young_modulus=1e2, root_stiffness=1e-6),
                solver=SolverSettings(steps_per_cycle=20, newton_max_iter=3))
    with pytest.raises(rom.newmark.NewtonError, match=r"t = .* s \(step \d+ of \d+\); free-residual norm"):
        rom.simulate(case)


def test_inertial_power_is_rate_of_kinetic_energy():
    """With sweep, heave, pitch and twist all moving, q' . (M q'' + Q_v) = dE_k/dt at every instant (Eq. 15-16):
    the centrifugal and Coriolis forces are consistent with the kinetic energy of Eq. 12 (computed separately).

    Central differences of E_k at 4000 steps per cycle: measured 1.6e-4 of the peak power; a missing or wrong
    velocity term would be an O(1) error. Same for the elastic power and dE_p/dt (measured 2.4e-4).
    """
    c = Case(kinematics=Kinematics(heave_amplitude=0.3, heave_phase=0.5),
             solver=SolverSettings(steps_per_cycle=4000, cycles=1))
    r = rom.simulate(c)
    dt2 = r.t[2] - r.t[0]
    for E, P in ((r.kinetic_energy, r.power_inertial), (r.potential_energy, r.power_elastic)):
        dE = (E[2:] - E[:-2]) / dt2
        assert np.max(np.abs(dE - P[1:-1])) < 5e-4 * np.max(np.abs(P))
