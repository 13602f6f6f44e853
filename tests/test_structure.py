"""Strain energy of the twist model (Eq. 17-22): closed-form limits and consistent derivatives."""

import numpy as np
import pytest
import sympy as sp

from rom.model import build_model
from rom.params import Case, ModelParams, WingParams
from rom.structure import assemble_strain_energy, strain_energy_density
from rom.twist import shape_functions


def energy(case, q, u):
    M = build_model(case)
    n = M.n
    g, H = np.empty(n + 1), np.empty((n + 1, n + 1))
    U = assemble_strain_energy(np.asarray(q, float), float(u), M.span, M.chord, M.Dm, M.Db, M.nu, M.wg, M.Ng,
                               M.dNg, M.ddNg, g, H)
    return U, g, H


@pytest.mark.parametrize("order", [1, 2, 3, 5])
def test_small_twist_stiffness_matches_closed_form(order):
    """Linearised twist stiffness at q = 0 equals the closed form, derived here with sympy from Eq. 3, 19-21.

    For u_y = -z sin(e), u_z = z (cos e - 1), the small-twist strains are gamma_xz = 2 y e' (Saint-Venant) and
    eps_x = -y z e'' (the LE's warping restraint), so U = int (G J/2 e'^2 + D c^3/6 e''^2) dx with
    G J = E c h^3 / (6 (1 + nu)) and D = E h^3 / (12 (1 - nu^2)); u_tip alone: U = E h c / (2 (1 - nu^2) R) u^2.
    The shape functions are rebuilt here by sympy from their interpolation conditions (Eq. 5).
    """
    w = WingParams(young_modulus=3e6)
    R, c, h, E, nu = w.span, w.chord, w.thickness, w.young_modulus, w.poisson_ratio
    x = sp.symbols("x")
    a = sp.symbols(f"a1:{order + 1}")
    poly = sum(a[i] * x ** (i + 1) for i in range(order))
    N = []
    for j in range(order):
        conds = [sp.Eq(poly.subs(x, sp.Rational(k + 1, order) * R), 1 if k == j else 0) for k in range(order)]
        N.append(poly.subs(sp.solve(conds, a)))
    GJ = E * c * h**3 / (6 * (1 + nu))
    D = E * h**3 / (12 * (1 - nu**2))
    K = np.array([[float(sp.integrate(GJ * sp.diff(N[i], x) * sp.diff(N[j], x)
                                      + D * c**3 / 3 * sp.diff(N[i], x, 2) * sp.diff(N[j], x, 2), (x, 0, R)))
                   for j in range(order)] for i in range(order)])
    case = Case(wing=w, model=ModelParams(order=order))
    U, g, H = energy(case, np.zeros(order), 0.0)
    assert U == 0.0 and np.all(g == 0.0)
    np.testing.assert_allclose(H[:order, :order], K, rtol=1e-10, atol=1e-12 * np.abs(K).max())
    assert H[order, order] == pytest.approx(E * h * c / ((1 - nu**2) * R), rel=1e-12)
    np.testing.assert_allclose(H[:order, order], 0.0, atol=1e-15)


def test_uniform_twist_shortening_is_wagner():
    """Uniform twist rate k (order 1): minimising the energy over u_tip gives the Wagner shortening.

    eps_x = a + z^2 k^2/2 with a = u/R + (u/R)^2/2; dU/du = 0  <=>  int (a + z^2 k^2/2) dz = 0  <=>
    a = -k^2 c^2 / 6, independent of E and nu.
    """
    case = Case(model=ModelParams(order=1))
    R, c = case.wing.span, case.wing.chord
    q = 0.6  # tip twist [rad], k = q / R
    u = 0.0
    for _ in range(20):  # Newton on dU/du
        _, g, H = energy(case, [q], u)
        u -= g[1] / H[1, 1]
    a = u / R + 0.5 * (u / R) ** 2
    assert a == pytest.approx(-(q / R) ** 2 * c**2 / 6, rel=1e-10)


def test_density_gradient_and_hessian_match_finite_differences():
    rng = np.random.default_rng(1)
    args = (0.02, 3e3, 1e5, 0.3)  # chord, Dm, Db, nu (arbitrary positive values)
    for _ in range(5):
        y = rng.normal(size=4) * np.array([0.8, 20.0, 400.0, 1e-3])
        g, H = np.empty(4), np.empty((4, 4))
        strain_energy_density(*y, *args, g, H)
        gp, Hp, gm, Hm = np.empty(4), np.empty((4, 4)), np.empty(4), np.empty((4, 4))
        for i in range(4):
            hstep = 1e-6 * max(1.0, abs(y[i]))
            yp, ym = y.copy(), y.copy()
            yp[i] += hstep
            ym[i] -= hstep
            fp = strain_energy_density(*yp, *args, gp, Hp)
            fm = strain_energy_density(*ym, *args, gm, Hm)
            assert g[i] == pytest.approx((fp - fm) / (2 * hstep), rel=1e-6, abs=1e-9 * np.abs(g).max())
            np.testing.assert_allclose(H[:, i], (gp - gm) / (2 * hstep), rtol=1e-5, atol=1e-7 * np.abs(H).max())


def test_energy_is_even_in_twist():
    """Mirror symmetry: twisting the other way stores the same energy."""
    case = Case(model=ModelParams(order=3))
    q = np.array([0.2, -0.4, 0.7])
    assert energy(case, q, -1e-4)[0] == pytest.approx(energy(case, -q, -1e-4)[0], rel=1e-13)


def test_shape_functions_interpolate():
    for n in range(1, 6):
        x = np.arange(1, n + 1) * 0.05 / n
        N, _, _ = shape_functions(np.concatenate([[0.0], x]), n, 0.05)
        np.testing.assert_allclose(N[0], 0.0, atol=1e-14)
        np.testing.assert_allclose(N[1:], np.eye(n), atol=1e-10)
