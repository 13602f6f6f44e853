"""Static solution of the reduced model (rom.statics) against independent small-load solutions.

Small-twist limit (Eq. 19-21 expanded to second order in e): the strain energy per unit span is
(GJ/2) e'^2 + (B/2) e''^2 with GJ = E c h^3 / (6 (1 + nu)) (Saint-Venant torsion of a thin strip, J = c h^3/3)
and B = D c^3 / 3, D = E h^3 / (12 (1 - nu^2)) (warping restraint of the straight LE). The loads' work is
int m(x) e dx with m(x) = A0 (x/R)^2 f c + B0 (x/R) c^2 / 2. Euler-Lagrange:

    B e'''' - GJ e'' = m,   e(0) = 0, e''(0) = 0 (root hinged: e'(0) free), e''(R) = 0, B e'''(R) = GJ e'(R).

Taking the virtual twist d e = x (admissible in every polynomial space of Eq. 4, and with d e'' = 0) in the weak
form gives GJ e(R) = int_0^R m(x) x dx: the tip twist of the linear problem is exact in closed form, for the ODE
and for every Ritz order.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial as P
from scipy.integrate import solve_bvp

from rom.cases import STATIC_CASES, StaticLoadCase, static_case
from rom.params import ParameterError, WingParams
from rom.statics import (StaticNewtonError, StaticSettings, load_density, potential_energy, solve_static,
                         static_model)

SMALL = 1e-4  # load factor of the linear limit at E = 1e6 (scaled with E): tip twist ~1e-5 rad


def _small(name, E):
    """The case scaled to a tip twist of ~1.2e-5 rad at any E. The largest neglected term, the membrane
    (trapeze) coupling, is ~(c/h)^2 (c e')^2 ~ 1e-8 relative there, so 1e-6 tolerances below are safe."""
    return static_case(name).scaled(SMALL * E / 1e6)


def _stiffness(w: WingParams):
    E, h, c, nu = w.young_modulus, w.thickness, w.chord, w.poisson_ratio
    GJ = E * c * h**3 / (6.0 * (1.0 + nu))
    B = E * h**3 / (12.0 * (1.0 - nu**2)) * c**3 / 3.0
    return GJ, B


def _m_poly(load: StaticLoadCase, w: WingParams) -> P:
    """m(x) as a numpy polynomial in x [m], typed here from the case's definition (not from rom)."""
    R, c = w.span, w.chord
    return P([0.0, load.B0 * c * c / (2.0 * R), load.A0 * load.chord_fraction * c / R**2])


def _ritz(load, w, order):
    """Independent Ritz solution of the linear problem with the monomials (x/R)^i, i = 1..order, exact integrals."""
    GJ, B = _stiffness(w)
    R = w.span
    basis = [P([0.0, 1.0 / R]) ** i for i in range(1, order + 1)]
    m = _m_poly(load, w)
    K = np.empty((order, order))
    F = np.empty(order)

    def integral(p):
        ip = p.integ()
        return ip(R) - ip(0.0)

    for i, bi in enumerate(basis):
        F[i] = integral(m * bi)
        for j, bj in enumerate(basis):
            K[i, j] = integral(GJ * bi.deriv() * bj.deriv() + B * bi.deriv(2) * bj.deriv(2))
    a = np.linalg.solve(K, F)
    return lambda x: sum(ai * bi(x) for ai, bi in zip(a, basis))


def _ode(load, w):
    GJ, B = _stiffness(w)
    R = w.span
    m = _m_poly(load, w)

    def f(x, y):
        return np.vstack([y[1], y[2], y[3], (GJ * y[2] + m(x)) / B])

    def bc(a, b):
        return np.array([a[0], a[2], b[2], B * b[3] - GJ * b[1]])

    x = np.linspace(0.0, R, 401)
    sol = solve_bvp(f, bc, x, np.zeros((4, x.size)), tol=1e-10, max_nodes=200000)
    assert sol.status == 0
    return lambda xx: sol.sol(xx)[0]


@pytest.mark.parametrize("name", sorted(STATIC_CASES))
@pytest.mark.parametrize("order", [1, 2, 3, 4, 5])
def test_linear_limit_tip_twist_closed_form(name, order):
    """Tip twist = int m x dx / GJ exactly in the linear limit (see module docstring), for every order.

    Tolerance 1e-6 relative: the load scaled to ~1e-5 rad twist makes the neglected nonlinear terms ~1e-8 relative.
    """
    w = WingParams(young_modulus=1e6)
    load = static_case(name).scaled(SMALL)
    GJ, _ = _stiffness(w)
    mx = _m_poly(load, w) * P([0.0, 1.0])
    im = mx.integ()
    expected = (im(w.span) - im(0.0)) / GJ
    r = solve_static(load, w, order)
    assert r.tip_twist == pytest.approx(expected, rel=1e-6)
    assert r.u_A_m == pytest.approx(w.chord * math.sin(expected), rel=1e-6)


@pytest.mark.parametrize("name", sorted(STATIC_CASES))
@pytest.mark.parametrize("order", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("E", [1e4, 1e8])
def test_linear_limit_matches_independent_ritz(name, order, E):
    """Mid-span twist (point B) equals an independently assembled Ritz solution of the same polynomial space.

    Tolerance 1e-6 relative: same space, same functional; only the nonlinear terms (~1e-8 at this load) and
    the rounding of the solve differ.
    """
    w = WingParams(young_modulus=E)
    load = _small(name, E)
    e = _ritz(load, w, order)
    r = solve_static(load, w, order)
    assert r.twist(0.5 * w.span)[0] == pytest.approx(e(0.5 * w.span), rel=1e-6)
    assert r.u_B_m == pytest.approx(w.chord * math.sin(e(0.5 * w.span)), rel=1e-6)
    xs = np.linspace(0.0, w.span, 11)
    np.testing.assert_allclose(r.twist(xs), e(xs), rtol=1e-6, atol=1e-6 * abs(e(w.span)))


@pytest.mark.parametrize("name", sorted(STATIC_CASES))
def test_order5_close_to_ode(name):
    """Order 5 against the exact linear ODE solution (scipy solve_bvp) along the span.

    Tolerance 0.5 % of the tip twist: the ODE has a boundary layer of length c / sqrt(6 (1 - nu)) = 3.9 mm at the
    root; a quintic over R = 50 mm resolves it to about 0.1 % at mid-span (measured 0.08-0.13 %), so 0.5 % leaves
    room for the quadrature and still fails if the stiffness or the load arm were off by more than that.
    """
    w = WingParams(young_modulus=1e6)
    load = static_case(name).scaled(SMALL)
    e = _ode(load, w)
    r = solve_static(load, w, 5)
    xs = np.linspace(0.0, w.span, 21)
    np.testing.assert_allclose(r.twist(xs), e(xs), rtol=0, atol=5e-3 * abs(e(w.span)))


def test_gradient_matches_finite_differences():
    """potential_energy's gradient and Hessian (strain energy + the load's work) against central differences.

    Tolerance 1e-6 relative to the largest entry: central differences with a step of 1e-6 are accurate to ~1e-9.
    """
    w = WingParams(young_modulus=1e4)
    load = static_case("c")
    M = static_model(w, 3, 16)
    ml = load_density(load, w, M.xg)
    z = np.array([0.3, 0.55, 0.7, -4e-4])
    _, g, H = potential_energy(M, ml, z)
    hstep = np.array([1e-6, 1e-6, 1e-6, 1e-9])
    gfd = np.empty_like(g)
    Hfd = np.empty_like(H)
    for i in range(z.size):
        dz = np.zeros_like(z)
        dz[i] = hstep[i]
        pp, gp, _ = potential_energy(M, ml, z + dz)
        pm, gm, _ = potential_energy(M, ml, z - dz)
        gfd[i] = (pp - pm) / (2 * hstep[i])
        Hfd[:, i] = (gp - gm) / (2 * hstep[i])
    np.testing.assert_allclose(g, gfd, rtol=0, atol=1e-6 * np.abs(g).max())
    np.testing.assert_allclose(H, Hfd, rtol=0, atol=1e-6 * np.abs(H).max())


@pytest.mark.parametrize("name", sorted(STATIC_CASES))
@pytest.mark.parametrize("E", [1e4, 1e6])
def test_solution_is_energy_minimum(name, E):
    """At the large-twist solution (up to ~42 deg at E = 1e4) the gradient vanishes and the Hessian is positive
    definite; random perturbations raise the energy.

    Gradient tolerance 1e-9 of the load's generalised-force scale (Newton converged to 1e-11 on the update).
    """
    w = WingParams(young_modulus=E)
    load = static_case(name)
    r = solve_static(load, w, 3)
    M = static_model(w, 3, StaticSettings().gauss_points)
    ml = load_density(load, w, M.xg)
    fscale = float(np.sum(M.wg * ml))
    assert np.linalg.norm(r.gradient[:-1]) < 1e-9 * fscale
    assert np.all(np.linalg.eigvalsh(r.hessian) > 0.0)
    rng = np.random.default_rng(0)
    z = np.concatenate([r.q, [r.u_tip]])
    for _ in range(20):
        dz = rng.normal(size=z.size) * np.r_[np.full(r.q.size, 1e-3), 1e-6]
        assert potential_energy(M, ml, z + dz)[0] > r.energy


@pytest.mark.parametrize("name", sorted(STATIC_CASES))
def test_order_convergence_large_twist(name):
    """At E = 1e4 (tip twist ~41-42 deg) the results converge with the twist order: the distance of u_A and u_B to
    order 5 falls from order 1 to order 4, and order 4 is within 0.2 % of order 5 (the polynomial space grows,
    so the energy minimum can only decrease: checked too)."""
    w = WingParams(young_modulus=1e4)
    res = [solve_static(static_case(name), w, n) for n in range(1, 6)]
    energies = [r.energy for r in res]
    assert all(e2 <= e1 + 1e-15 for e1, e2 in zip(energies, energies[1:]))
    for key in ("u_A_m", "u_B_m"):
        v = np.array([getattr(r, key) for r in res])
        d = np.abs(v[:4] - v[4])
        assert d[0] > d[3]
        assert d[3] <= 2e-3 * abs(v[4])
    assert math.degrees(res[-1].tip_twist) > 40.0  # this is the large-twist regime of the paper (40-50 deg)


def test_shortening_is_negative_and_grows_with_twist():
    """The tip moves toward the root when the wing twists (u_tip < 0), about quadratically in the twist at small
    twist (membrane coupling of Eq. 20): ratio of shortenings at loads 1 and 0.5 within 4.0 +- 0.2 for E = 1e7
    (tip twist below 1 deg, so the deviation from exactly quadratic is tiny)."""
    w = WingParams(young_modulus=1e7)
    r1 = solve_static(static_case("a"), w, 2)
    r2 = solve_static(static_case("a").scaled(0.5), w, 2)
    assert r1.u_tip < 0.0 and r2.u_tip < 0.0
    assert r1.u_tip / r2.u_tip == pytest.approx(4.0, abs=0.2)


def test_divergence_error_names_case_and_modulus():
    with pytest.raises(StaticNewtonError, match=r"case 'a'.*E=1e\+04.*load factor"):
        solve_static(static_case("a"), WingParams(young_modulus=1e4), 2,
                     StaticSettings(max_iter=1, max_halvings=1, initial_steps=1))


def test_bad_input_refused():
    with pytest.raises(ParameterError, match="order"):
        solve_static(static_case("a"), WingParams(), 7)
    with pytest.raises(ParameterError, match="StaticLoadCase"):
        solve_static("a", WingParams(), 2)
    with pytest.raises(ParameterError, match="gauss_points"):
        StaticSettings(gauss_points=1)
