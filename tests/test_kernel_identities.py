"""The identities the fast kernels of rom.model rest on, checked against the plain functions they replace.

- a strip's LE velocity is Omega_e x (x e_x) (Eq. 6), so its inflow speed is x |Omega_yz| and its angle of attack
  arccos(v_ze / v_bar) (Eq. A.3) is pi - |wrap(psi - beta)| with beta = atan2(Omega_z, Omega_y): against
  rom.kinematics.chord_rates and the atan2 of rom.aero.qs_terms;
- rom.aero.qs_strip (resultant, LE moment and its derivatives from given v_bar, alpha) equals
  qs_terms + qs_moment_derivatives (which compute v_bar by sqrt and alpha by atan2);
- the sin/cos recurrence over the strips equals direct sin/cos (through the whole assembled force vector).
All to round-off: 1e-13 relative (the quantities are sums of a few tens of products of O(1) terms).
"""
import math

import numpy as np
import pytest

from rom.aero import force_coefficient_slope, qs_moment_derivatives, qs_strip, qs_terms
from rom.kinematics import chord_rates
from rom.model import build_model, evaluate
from rom.params import Case, Kinematics, ModelParams

C, RHO = 0.02, 1.225
K = force_coefficient_slope(2.5)


def random_frames(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (tuple(rng.normal(size=3) * 30.0), tuple(rng.normal(size=3) * 3e3), rng.uniform(-9.0, 9.0),
               rng.normal() * 20.0, rng.normal() * 1e3, rng.uniform(0.001, 0.05))


def test_inflow_speed_and_angle_of_attack_from_one_beta():
    for Om, Omd, psi, psid, psidd, x in random_frames(200, 1):
        v, _, _, _ = chord_rates(Om, Omd, psi, psid, psidd, x)
        W = math.hypot(Om[1], Om[2])
        beta = math.atan2(Om[2], Om[1])
        delta = psi - beta
        delta -= 2 * math.pi * math.floor((delta + math.pi) / (2 * math.pi))
        assert -math.pi <= delta < math.pi
        assert x * W == pytest.approx(math.hypot(v[1], v[2]), rel=1e-14)
        alpha = math.atan2(abs(v[1]), v[2])  # = arccos(v_ze / v_bar), as qs_terms computes it
        assert math.pi - abs(delta) == pytest.approx(alpha, abs=1e-13)


def test_qs_strip_equals_qs_terms_and_their_derivatives():
    F, d = np.empty(6), np.empty(6)
    for Om, Omd, psi, psid, psidd, x in random_frames(200, 2):
        v, w, a, al = chord_rates(Om, Omd, psi, psid, psidd, x)
        vy, vz, wx, ay, alx = v[1], v[2], w[0], a[1], al[0]
        qs_terms(vy, vz, wx, ay, alx, C, K, RHO, F, d)
        dvy, dvz, dwx, day, dalx = qs_moment_derivatives(vy, vz, wx, C, K, RHO, F, d)
        vbar = math.hypot(vy, vz)
        Ft, Mx, dM_psi, dM_wx, dM_ay, dM_alx = qs_strip(vy, vz, vbar, d[0], wx, ay, alx, C, K, RHO)
        scale = np.abs(F).sum()
        assert Ft == pytest.approx(F.sum(), abs=1e-13 * scale)
        assert Mx == pytest.approx(C * (F * d).sum(), abs=1e-13 * C * scale)
        # dM/dpsi at fixed omega_x, a_y, alpha_x: v_y' = v_z, v_z' = -v_y
        want = dvy * vz - dvz * vy
        assert dM_psi == pytest.approx(want, abs=1e-13 * (abs(dvy * vz) + abs(dvz * vy)))
        assert dM_wx == pytest.approx(dwx, rel=1e-13)
        assert dM_ay == pytest.approx(day, rel=1e-13)
        assert dM_alx == pytest.approx(dalx, rel=1e-13)




@pytest.mark.parametrize("order", [0, 1, 2])
def test_recurrence_against_direct_path(order):
    """A wing of twist order <= 2 (0: rigid) assembled with 50 strips (recurrence) against the sum of the same
    strips assembled one at a time (1 strip each: the direct sin/cos path), at random states: equal to 1e-13."""
    model = ModelParams(rigid=True) if order == 0 else ModelParams(order=order)
    M = build_model(Case(kinematics=Kinematics(heave_amplitude=0.3), model=model))
    ns, nz = M.xs.shape[0], M.nz
    rng = np.random.default_rng(5)
    for _ in range(5):
        z = rng.uniform(-1.5, 1.5, size=nz)
        if nz > 1:
            z[-1] = -1e-4
        zd, zdd = rng.normal(size=nz) * 30.0, rng.normal(size=nz) * 1e4
        frame = (0.3, 0.2, 20.0, 5.0, 3000.0, 400.0)
        full = evaluate(M, frame, z, zd, zdd, 1e-5, 1e-10)
        A = np.zeros(nz)
        J = np.zeros((nz, nz))
        for k in range(ns):
            one = slice(k, k + 1)
            Mk = M._replace(xs=M.xs[one], ws=M.ws[one], Ns=M.Ns[one], NsT=np.ascontiguousarray(M.NsT[:, one]))
            fk = evaluate(Mk, frame, z, zd, zdd, 1e-5, 1e-10)
            fk0 = evaluate(Mk._replace(rho_f=0.0), frame, z, zd, zdd, 1e-5, 1e-10)
            A += fk.A
            J += fk.J - fk0.J
        vac = evaluate(M._replace(rho_f=0.0), frame, z, zd, zdd, 1e-5, 1e-10)
        np.testing.assert_allclose(full.A, A, rtol=0, atol=1e-13 * np.abs(A).max())
        np.testing.assert_allclose(full.J - vac.J, J, rtol=0, atol=1e-13 * np.abs(J).max())
