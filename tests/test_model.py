"""The coupled equations (Eq. 30-34): consistent Jacobian, mass matrix, kinetic energy."""

import numpy as np
import pytest

from rom.model import build_model, evaluate
from rom.params import Case, FluidParams, Kinematics, ModelParams

CASES = {
    "twist2_heave": Case(kinematics=Kinematics(heave_amplitude=0.3, heave_phase=0.4)),
    "twist4": Case(model=ModelParams(order=4)),
    "rigid": Case(model=ModelParams(rigid=True)),
}


def state(nz, rng):
    z = rng.normal(size=nz) * 0.4
    zd = rng.normal(size=nz) * 30.0
    zdd = rng.normal(size=nz) * 1e4
    if nz > 1:  # u_tip: a tenth of a millimetre, and its rates
        z[-1], zd[-1], zdd[-1] = -1e-4, 0.01, 30.0
    return z, zd, zdd


@pytest.mark.parametrize("name", sorted(CASES))
def test_jacobian_matches_finite_differences(name):
    """d(G + K - A)/dz'' with Newmark's dz/dz'' = beta h^2, dz'/dz'' = gamma h, against central differences.

    Each column is compared in the norm of the column (the u_tip row is 1e5 times the others), to 1e-6.
    """
    M = build_model(CASES[name])
    rng = np.random.default_rng(7)
    frame = (0.3, 0.2, 20.0, 5.0, 3000.0, 400.0)
    h = 1e-4
    cv, cq = 0.5 * h, 0.25 * h * h
    for _ in range(3):
        z, zd, zdd = state(M.nz, rng)
        J = evaluate(M, frame, z, zd, zdd, cv, cq).J
        for j in range(M.nz):
            e = np.zeros(M.nz)
            e[j] = 1e-2 * max(1.0, abs(zdd[j]))
            rp = evaluate(M, frame, z + cq * e, zd + cv * e, zdd + e)
            rm = evaluate(M, frame, z - cq * e, zd - cv * e, zdd - e)
            fd = ((rp.G + rp.K - rp.A) - (rm.G + rm.K - rm.A)) / (2 * e[j])
            assert np.linalg.norm(J[:, j] - fd) <= 1e-6 * np.linalg.norm(fd)


@pytest.mark.parametrize("name", sorted(CASES))
def test_mass_matrix_symmetric_positive_definite(name):
    """dG/dz'' at cv = cq = 0 is the mass matrix M^w (+ M^am in air, Eq. 29-30): symmetric, positive definite."""
    for rho in (0.0, 1.225):
        case = Case(**{**CASES[name].__dict__, "fluid": FluidParams(density=rho)})
        M = build_model(case)
        z, zd, zdd = state(M.nz, np.random.default_rng(3))
        Mm = evaluate(M, (0.1, 0.0, 10.0, 0.0, 0.0, 0.0), z, zd, zdd).J
        np.testing.assert_allclose(Mm, Mm.T, rtol=1e-12, atol=1e-14 * np.abs(Mm).max())
        assert np.all(np.linalg.eigvalsh(Mm) > 0)


def test_rigid_pitch_inertia_and_kinetic_energy():
    """Rigid plate pitching about its LE in vacuum: I = mu c^3 R / 3 and E_k = I eta'^2 / 2 (no sweep)."""
    case = Case(model=ModelParams(rigid=True), fluid=FluidParams(density=0.0))
    w = case.wing
    I = w.areal_density * w.chord**3 * w.span / 3
    f = evaluate(build_model(case), (0, 0, 0, 0, 0, 0), [0.3], [7.0], [0.0])
    assert f.J[0, 0] == pytest.approx(I, rel=1e-12)
    assert f.E_k == pytest.approx(0.5 * I * 49.0, rel=1e-12)


def test_sweep_kinetic_energy_of_flat_wing():
    """Flat wing at eta = 0 (plane through the sweep axis) swept at rate W: E_k = (1/2) W^2 mu c R^3 / 3."""
    case = Case(model=ModelParams(rigid=True), fluid=FluidParams(density=0.0))
    w = case.wing
    f = evaluate(build_model(case), (0.4, 0, 25.0, 0, 0, 0), [0.0], [0.0], [0.0])
    assert f.E_k == pytest.approx(0.5 * 625.0 * w.areal_density * w.chord * w.span**3 / 3, rel=1e-12)
    # the centrifugal field has no pitching moment on a plate containing the axis (Q_v = 0, Eq. 16)
    assert abs(f.G[0]) < 1e-15


def test_pitch_inertia_torque_in_sweep_acceleration():
    """Sweep acceleration A at eta = 0: the plate's normal acceleration x A, LE moment -(int mu z x dA) A.

    G_eta = int mu (d p/d eta) . a dA with d p/d eta = z t, t = -e_y at eta = 0, a = x A e_y:
    G_eta = -A mu int z dz int x dx = A mu c^2 R^2 / 4.
    """
    case = Case(model=ModelParams(rigid=True), fluid=FluidParams(density=0.0))
    w = case.wing
    A = 3000.0
    f = evaluate(build_model(case), (0.0, 0, 0.0, 0, A, 0), [0.0], [0.0], [0.0])
    assert f.G[0] == pytest.approx(A * w.areal_density * w.chord**2 * w.span**2 / 4, rel=1e-12)


def test_inertial_forces_split_into_mass_matrix_and_velocity_terms():
    """G = M^w z'' + M^w_(z,phi/theta) (phi'', theta'') + Q_v (Eq. 15): G is linear in the accelerations, with
    the mass matrix as its coefficient and Q_v (Eq. 16) as its value at zero accelerations; checked to 1e-12."""
    from rom.model import mass_matrix, velocity_forces

    case = Case(fluid=FluidParams(density=0.0))
    M = build_model(case)
    z, zd, zdd = state(M.nz, np.random.default_rng(11))
    frame = (0.3, 0.1, 20.0, 4.0, 0.0, 0.0)  # no prescribed accelerations
    G = evaluate(M, frame, z, zd, zdd).G
    Mm = mass_matrix(M, frame, z)
    Qv = velocity_forces(M, frame, z, zd)
    np.testing.assert_allclose(G, Mm @ zdd + Qv, rtol=1e-12, atol=1e-12 * np.abs(G).max())
    assert np.abs(Qv).max() > 1e-6 * np.abs(G).max()  # centrifugal/Coriolis terms are there
    # with air, the added mass adds a symmetric positive semi-definite part (Eq. 29)
    Ma = mass_matrix(build_model(Case()), frame, z) - Mm
    np.testing.assert_allclose(Ma, Ma.T, atol=1e-14 * np.abs(Mm).max())
    assert np.all(np.linalg.eigvalsh(Ma) > -1e-15 * np.abs(Mm).max())
