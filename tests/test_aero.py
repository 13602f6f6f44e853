"""Quasi-steady strip loads (Appendix A) against hand-computed values, signs and derivatives."""
import math

import numpy as np
import pytest

from rom.aero import TERM_NAMES, force_coefficient_slope, qs_pitch_moment, strip_loads
from rom.model import build_model, evaluate
from rom.params import Case, ModelParams

RHO, C, AR = 1.225, 0.02, 2.5
K = 2 * math.pi * AR / (2 + math.sqrt(AR**2 + 4))  # Eq. A.3, typed here independently of rom


def one(v=(0, 0, 0), w=(0, 0, 0), a=(0, 0, 0), al=(0, 0, 0)):
    F, d = strip_loads([v], [w], [a], [al], C, AR, RHO)
    return dict(zip(TERM_NAMES, F[0])), dict(zip(TERM_NAMES, d[0]))


def test_coefficient_slope():
    assert force_coefficient_slope(AR) == pytest.approx(K, rel=1e-14)


def test_pure_translation_at_45_degrees():
    """v_y = v_z = 1 m/s: alpha = pi/4, F = -(1/2) rho v^2 K sin(alpha) c, CP at alpha/pi = 1/4 chord."""
    F, d = one(v=(0, 1.0, 1.0))
    assert F["trans"] == pytest.approx(-0.5 * RHO * 2.0 * K * math.sin(math.pi / 4) * C, rel=1e-12)
    assert d["trans"] == pytest.approx(0.25, rel=1e-12)
    for k in ("rot", "coupl_I", "coupl_II", "am_I", "am_II"):
        assert F[k] == 0.0
    # the force opposes the normal velocity, whatever the flow direction along the chord
    F2, d2 = one(v=(0, -1.0, -1.0))
    assert F2["trans"] == pytest.approx(-F["trans"], rel=1e-12)
    assert d2["trans"] == pytest.approx(0.75, rel=1e-12)  # alpha = 3 pi / 4: flow from the trailing edge


def test_pure_rotation():
    """omega_x = 10 rad/s about the LE: F = -rho omega^2 K c^3/6 (TE moves +y, force -y), CP 3/4."""
    F, d = one(w=(10.0, 0, 0))
    assert F["rot"] == pytest.approx(-RHO * 100.0 * K * C**3 / 6.0, rel=1e-12)
    assert d["rot"] == 0.75
    assert one(w=(-10.0, 0, 0))[0]["rot"] == pytest.approx(-F["rot"], rel=1e-12)


def test_pure_acceleration():
    """Added mass: -pi/4 rho c^2 a_y at mid-chord, -pi/8 rho c^3 alpha_x at 9/16 chord (pitch about the LE)."""
    F, d = one(a=(0, 2.0, 0), al=(50.0, 0, 0))
    assert F["am_I"] == pytest.approx(-math.pi / 4 * RHO * C**2 * 2.0, rel=1e-12)
    assert F["am_II"] == pytest.approx(-math.pi / 8 * RHO * C**3 * 50.0, rel=1e-12)
    assert (d["am_I"], d["am_II"]) == (0.5, 9 / 16)


def test_coupling_both_flow_directions():
    """Eq. A.5-A.6 with d_hat = 0: LE-first flow gives -pi rho c^2 omega v_z; TE-first parts cancel in force only."""
    F, d = one(v=(0, 0, 2.0), w=(5.0, 0, 0))
    q = math.pi * RHO * C**2 * 5.0 * 2.0
    assert F["coupl_I"] + F["coupl_II"] == pytest.approx(-q, rel=1e-12)
    assert (d["coupl_I"], d["coupl_II"]) == (0.25, 0.75)
    F, d = one(v=(0, 0, -2.0), w=(5.0, 0, 0))
    assert F["coupl_I"] + F["coupl_II"] == pytest.approx(0.0, abs=1e-15)
    moment = C * (F["coupl_I"] * d["coupl_I"] + F["coupl_II"] * d["coupl_II"])
    assert moment == pytest.approx(0.25 * (-q) * (0.75 - 0.25) * C, rel=1e-12)


@pytest.mark.parametrize("kin", [(0.7, 0.4, 3.0, 2.0, 40.0), (-0.7, 0.4, -3.0, 2.0, 40.0),
                                 (0.7, -0.4, 3.0, -2.0, -40.0), (-1e-3, -2.0, 0.5, 0.0, 1.0)])
def test_moment_derivatives_match_finite_differences(kin):
    """The analytic Jacobian of the strip moment equals central differences away from the kinks (v_z = 0 etc.)."""
    M0, *dM = qs_pitch_moment(*kin, C, K, RHO)
    for i in range(5):
        h = 1e-6 * max(1.0, abs(kin[i]))
        kp, km = list(kin), list(kin)
        kp[i] += h
        km[i] -= h
        fd = (qs_pitch_moment(*kp, C, K, RHO)[0] - qs_pitch_moment(*km, C, K, RHO)[0]) / (2 * h)
        assert dM[i] == pytest.approx(fd, rel=1e-6, abs=1e-12 * abs(M0) + 1e-16)


def test_wing_in_steady_sweep_at_fixed_pitch():
    """Whole wing, eta = -45 deg, sweep rate W, nothing else moving: only the translational load acts.

    v_ye = x W cos(eta), v_ze = -x W sin(eta): alpha = pi/4 everywhere, F(x) = -(1/2) rho c K sin(alpha) x^2 W^2.
    Lift = -int F sin(eta) dx = rho c K W^2 R^3 / 12 (>0), drag = int F cos(eta) dx = -lift (opposes +y motion).
    The midpoint rule over strips is exact to O(1/strips^2): 50 strips -> 1e-4 relative.
    """
    case = Case(model=ModelParams(rigid=True))
    M = build_model(case)
    W, R = 40.0, case.wing.span
    f = evaluate(M, (0.0, 0.0, W, 0.0, 0.0, 0.0), [-math.pi / 4], [0.0], [0.0])
    L = case.fluid.density * C * K * W**2 * R**3 / 12
    assert f.lift == pytest.approx(L, rel=2e-4)
    assert f.drag == pytest.approx(-L, rel=2e-4)


def test_bad_strip_input_named():
    with pytest.raises(ValueError, match="omega_e"):
        strip_loads([[0, 1, 1]], [[np.nan, 0, 0]], [[0, 0, 0]], [[0, 0, 0]], C, AR, RHO)
    with pytest.raises(ValueError, match="a_e must have shape"):
        strip_loads([[0, 1, 1]], [[0, 0, 0]], [[0, 0]], [[0, 0, 0]], C, AR, RHO)
