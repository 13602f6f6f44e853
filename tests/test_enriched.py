"""The enriched model (rom.enriched): field, generated strain-energy kernel, statics.

Every check has an independent side: the paper model's kernels (rom.structure, rom.statics), finite differences,
closed-form energies of simple fields typed here, the sympy derivation script, the committed plate results.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rom.cases import static_case
from rom.enriched import DEFAULT_ENRICHED
from rom.enriched.field import EnrichedField
from rom.enriched.statics import StaticLoads, solve_static_enriched
from rom.enriched.structure import chord_points, energy_quadrature, strain_energy
from rom.model import build_model
from rom.params import Case, ModelParams, ParameterError, SolverSettings, WingParams
from rom.statics import solve_static
from rom.structure import assemble_strain_energy
from rom.twist import shape_functions

#: the enriched field reduced to the paper's coordinates (q_1..q_n, u_tip)
PAPER_FIELD = dict(structure="enriched", u_span_order=1, u_chord_order=0, v_span_order=0, camber_span_order=0,
                   curvature="paper")
PLATE = json.loads((Path(__file__).resolve().parent.parent / "docs" / "validation" /
                    "static_validation.json").read_text())


def _setup(wing=WingParams(young_modulus=1e5), model=DEFAULT_ENRICHED, ng=12):
    fld = EnrichedField.build(wing, model)
    return fld, energy_quadrature(fld, ng, model.curvature)


def _random_state(fld, rng, twist=0.6, rel=1e-2):
    """Large twist (about 0.6 rad per coordinate), enrichment coordinates ~1 % of R or c."""
    q = rng.normal(size=fld.nq) * fld.scale
    q[:fld.order] *= twist
    q[fld.order:] *= rel
    return q


# --------------------------------------------------------------------------------------------------
# the paper's model as a special case
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("order", [1, 2, 4])
def test_zero_enrichment_is_the_paper_energy(order):
    """With u = u_tip x/R and v = d = 0 the enriched energy, gradient and Hessian are rom.structure's (Eq. 19-22),
    to round-off, at large twist; and so are they in the paper's block of the full field with the enrichment at 0."""
    wing = WingParams(young_modulus=3e5)
    rng = np.random.default_rng(order)
    M = build_model(Case(wing=wing, model=ModelParams(order=order), solver=SolverSettings(gauss_points=12)))
    for model in (ModelParams(order=order, **PAPER_FIELD),
                  dataclasses.replace(DEFAULT_ENRICHED, order=order, curvature="paper")):
        fld, quad = _setup(wing, model)
        for _ in range(3):
            q = np.zeros(fld.nq)
            q[:order] = rng.normal(size=order) * 0.8
            q[order] = -1e-3 * rng.random()
            U, g, H = strain_energy(fld, quad, wing, q)
            g0, H0 = np.empty(order + 1), np.empty((order + 1, order + 1))
            U0 = assemble_strain_energy(q[:order].copy(), q[order], M.span, M.chord, M.Dm, M.Db, M.nu, M.wg,
                                        M.Ng, M.dNg, M.ddNg, g0, H0)
            assert U == pytest.approx(U0, rel=1e-12)
            np.testing.assert_allclose(g[:order + 1], g0, rtol=1e-10, atol=1e-12 * np.abs(g0).max())
            np.testing.assert_allclose(H[:order + 1, :order + 1], H0, rtol=1e-10, atol=1e-12 * np.abs(H0).max())


@pytest.mark.parametrize("case", ["a", "b", "c"])
def test_paper_field_statics_equal_rom_statics(case):
    """The enriched solver on the paper's field gives rom.statics' solution (same loads, same energy)."""
    wing = WingParams(young_modulus=1e4)
    ref = solve_static(static_case(case), wing, 2)
    s = solve_static_enriched(static_case(case), wing, ModelParams(order=2, **PAPER_FIELD))
    assert s.u_A_m == pytest.approx(ref.u_A_m, rel=1e-8)
    assert s.u_B_m == pytest.approx(ref.u_B_m, rel=1e-8)
    assert s.tip_twist == pytest.approx(ref.tip_twist, rel=1e-8)
    assert -s.tip_shortening_LE_m == pytest.approx(ref.u_tip, rel=1e-7)


# --------------------------------------------------------------------------------------------------
# derivatives, quadrature, generated code
# --------------------------------------------------------------------------------------------------
def test_gradient_and_hessian_against_finite_differences():
    """Central differences of E_p and of its gradient (step 1e-7 of each coordinate's scale: truncation ~1e-14,
    round-off ~1e-9 relative, so 1e-6 leaves a wide margin and still catches any wrong term)."""
    fld, quad = _setup()
    wing = WingParams(young_modulus=1e5)
    q = _random_state(fld, np.random.default_rng(1))
    U, g, H = strain_energy(fld, quad, wing, q)
    gf, Hf = np.empty(fld.nq), np.empty((fld.nq, fld.nq))
    for k in range(fld.nq):
        h = 1e-7 * fld.scale[k]
        e = np.zeros(fld.nq)
        e[k] = h
        Up, gp, _ = strain_energy(fld, quad, wing, q + e)
        Um, gm, _ = strain_energy(fld, quad, wing, q - e)
        gf[k] = (Up - Um) / (2 * h)
        Hf[:, k] = (gp - gm) / (2 * h)
    np.testing.assert_allclose(g, gf, rtol=1e-6, atol=1e-6 * np.abs(g).max())
    np.testing.assert_allclose(H, Hf, rtol=1e-6, atol=1e-6 * np.abs(H).max())
    np.testing.assert_allclose(H, H.T, rtol=0, atol=1e-13 * np.abs(H).max())


def test_load_work_derivatives_against_finite_differences():
    """Work of the fixed-direction loads (case c: line and area load) and its derivatives, by differences."""
    wing = WingParams(young_modulus=1e5)
    fld, quad = _setup(wing)
    loads = StaticLoads(static_case("c"), wing, fld, quad, 12)
    q = _random_state(fld, np.random.default_rng(2))
    W, g, H = loads.work(q)
    for k in range(fld.nq):
        h = 1e-6 * fld.scale[k]
        e = np.zeros(fld.nq)
        e[k] = h
        Wp, gp, _ = loads.work(q + e)
        Wm, gm, _ = loads.work(q - e)
        assert (Wp - Wm) / (2 * h) == pytest.approx(g[k], rel=1e-6, abs=1e-9 * np.abs(g).max())
        np.testing.assert_allclose((gp - gm) / (2 * h), H[:, k], rtol=1e-5, atol=1e-7 * np.abs(H).max())


def _fine_chord_rule(fld, quad, wing, extra=5):
    """``quad`` with the same spanwise points and a chordwise rule of ``extra`` more points."""
    a, wa = np.polynomial.legendre.leggauss(10)
    b, wb = np.polynomial.legendre.leggauss(chord_points(fld) + extra)
    X, Z = np.meshgrid(0.5 * wing.span * (a + 1), 0.5 * (b - 1), indexing="ij")
    W = (0.25 * wing.span * wa[:, None] * wb[None, :] * wing.chord).ravel()
    return quad._replace(B=np.ascontiguousarray(fld.rows(X.ravel(), Z.ravel())), w=W, z=Z.ravel() * wing.chord,
                         x=X.ravel())


def test_chordwise_rule_is_exact():
    """With the paper's bending measure the integrand is a polynomial of degree <= 4p in zeta: 2p+1 Gauss points
    and 2p+6 give the same energy, gradient and Hessian to round-off (a rule that were not exact would differ at
    1e-3..1e-6 here)."""
    wing = WingParams(young_modulus=1e5)
    model = dataclasses.replace(DEFAULT_ENRICHED, curvature="paper")
    fld = EnrichedField.build(wing, model)
    q = _random_state(fld, np.random.default_rng(3), rel=3e-2)
    quad = energy_quadrature(fld, 10, model.curvature)
    U1, g1, H1 = strain_energy(fld, quad, wing, q)
    U2, g2, H2 = strain_energy(fld, _fine_chord_rule(fld, quad, wing), wing, q)
    assert U1 == pytest.approx(U2, rel=1e-12)
    np.testing.assert_allclose(g1, g2, rtol=1e-9, atol=1e-11 * np.abs(g2).max())
    np.testing.assert_allclose(H1, H2, rtol=1e-9, atol=1e-11 * np.abs(H2).max())


def test_chordwise_rule_converges_for_the_plate_measure():
    """The "plate" measure divides by |r_x x r_z|^3, so its integrand is rational in zeta and the 2p+1 rule is not
    exact; at a large twist with the enrichment at 0.3 % of R and c it agrees with 2p+6 points to 1e-6 in the energy
    and 1e-4 of the largest gradient entry (measured 2.5e-8 and 2.2e-6; the dynamic metrics of the Fig. 4 wings at
    E = 1e5 and 1e6 moved by less than 1e-5 with 4 more points, measured)."""
    wing = WingParams(young_modulus=1e5)
    fld = EnrichedField.build(wing, DEFAULT_ENRICHED)
    assert DEFAULT_ENRICHED.curvature == "plate"
    q = _random_state(fld, np.random.default_rng(3), rel=3e-3)
    quad = energy_quadrature(fld, 10, "plate")
    U1, g1, _ = strain_energy(fld, quad, wing, q)
    U2, g2, _ = strain_energy(fld, _fine_chord_rule(fld, quad, wing), wing, q)
    assert U1 == pytest.approx(U2, rel=1e-6)
    np.testing.assert_allclose(g1, g2, rtol=0, atol=1e-4 * np.abs(g2).max())


def test_generated_kernel_matches_the_derivation_script():
    """rom/enriched/_energy_kernel.py is exactly what rom/derivations/enriched_energy.py generates."""
    from rom.derivations import enriched_energy

    assert enriched_energy.KERNEL.read_text() == enriched_energy.generate()


@pytest.mark.parametrize("measure", [0, 1], ids=["paper", "plate"])
def test_gradient_only_kernel_and_assembly_equal_the_full_ones(measure):
    """The residual-only path (energy_gradient, assemble_energy without ``jac``) gives the energy and gradient of
    the full path to round-off: pointwise (random point) and assembled on the default field; a mistyped kernel or
    a skipped row would differ at O(1)."""
    from rom.enriched._energy_kernel import CURVATURES, N_POINT, energy_density, energy_gradient

    rng = np.random.default_rng(5)
    P = rng.normal(size=N_POINT) * 0.3
    g1, g2, H = np.empty(N_POINT), np.empty(N_POINT), np.empty((N_POINT, N_POINT))
    w1 = energy_density(-0.013, P, 7.0, 0.3, 0.3, g1, H, measure)
    w2 = energy_gradient(-0.013, P, 7.0, 0.3, 0.3, g2, measure)
    assert w2 == pytest.approx(w1, rel=1e-13)
    np.testing.assert_allclose(g2, g1, rtol=1e-12, atol=1e-14 * np.abs(g1).max())
    wing = WingParams(young_modulus=1e5)
    fld, quad = _setup(wing, dataclasses.replace(DEFAULT_ENRICHED, curvature=CURVATURES[measure]))
    q = _random_state(fld, rng)
    U1, G1, _ = strain_energy(fld, quad, wing, q)
    U2, G2, H2 = strain_energy(fld, quad, wing, q, jac=False)
    assert H2 is None
    assert U2 == pytest.approx(U1, rel=1e-12)
    np.testing.assert_allclose(G2, G1, rtol=0, atol=1e-12 * np.abs(G1).max())


@pytest.mark.parametrize("curvature", ["paper", "plate"])
def test_kernel_matches_sympy_pointwise(curvature):
    """The compiled density, gradient and Hessian (columns 0, 5, 11, 17 and the diagonal) equal the sympy
    expressions evaluated directly (lambdified without common subexpressions, at a random point)."""
    import sympy as sp

    from rom.derivations.enriched_energy import CURVATURES, energy_density
    from rom.enriched._energy_kernel import energy_density as kernel

    w, P, z, Dm, Db, nu = energy_density(curvature)
    rng = np.random.default_rng(4)
    vals = rng.normal(size=len(P)) * 0.3
    g, H = np.empty(len(P)), np.empty((len(P), len(P)))
    wk = kernel(-0.013, vals, 7.0, 0.3, 0.3, g, H, CURVATURES.index(curvature))
    grads = [sp.diff(w, p) for p in P]
    pairs = [(i, j) for i in range(len(P)) for j in (0, 5, 11, 17, i)]
    exprs = [w] + grads + [sp.diff(grads[i], P[j]) for i, j in pairs]
    ref = sp.lambdify([P, z, Dm, Db, nu], exprs, "math")(list(vals), -0.013, 7.0, 0.3, 0.3)
    assert wk == pytest.approx(ref[0], rel=1e-12)
    for i in range(len(P)):
        assert g[i] == pytest.approx(ref[1 + i], rel=1e-10, abs=1e-12)
    for (i, j), v in zip(pairs, ref[1 + len(P):]):
        assert H[i, j] == pytest.approx(v, rel=1e-10, abs=1e-12)


def test_plate_curvature_is_invariant_and_exact_on_closed_forms():
    """The "plate" bending measure (the reference element's n . r_ab / |n|^3, n = r_x x r_z): independent of the
    chord's rotation psi (the paper's is not: its twist terms carry cos psi); a helicoid psi = k x with u = v =
    d = 0 has |k_xz| = |k| / (1 + z^2 k^2)^(3/2) exactly (a = -m - z k e_x, a . r_xz = k); a camber d = a z^2
    alone has |k_z| = 2 |a| / (1 + 4 a^2 z^2)^(3/2), the curvature of the parabola."""
    import sympy as sp

    from rom.derivations.enriched_energy import POINT_VARIABLES, strains, symbols

    P, z, *_ = symbols()
    S = dict(zip(POINT_VARIABLES, P))
    _, _, _, kx, kz, kxz = strains(P, z, "plate")
    assert all(S["psi"] not in e.free_symbols for e in (kx, kz, kxz))
    _, _, _, _, _, kxz_paper = strains(P, z, "paper")
    assert S["psi"] in kxz_paper.free_symbols
    k, a = sp.symbols("k a", real=True)
    helix = {p: 0 for p in P} | {S["psi_x"]: k}
    assert sp.simplify(abs(kxz.subs(helix)) - abs(k) / (1 + z**2 * k**2) ** sp.Rational(3, 2)) == 0
    assert sp.simplify(kx.subs(helix)) == 0 and sp.simplify(kz.subs(helix)) == 0
    cyl = {p: 0 for p in P} | {S["d"]: a * z**2, S["d_z"]: 2 * a * z, S["d_zz"]: 2 * a}
    assert sp.simplify(abs(kz.subs(cyl)) - 2 * abs(a) / (1 + 4 * a**2 * z**2) ** sp.Rational(3, 2)) == 0


# --------------------------------------------------------------------------------------------------
# closed-form energies
# --------------------------------------------------------------------------------------------------
def test_small_twist_limit_is_saint_venant_plus_warping():
    """At q = 0 the twist block of the Hessian is the Ritz stiffness of GJ e'^2/2 + D c^3/3 e''^2/2 (GJ =
    E c h^3/(6(1+nu)), typed here), and twist does not couple to the in-plane coordinates (u, v) at first order."""
    wing = WingParams(young_modulus=2e6)
    fld, quad = _setup(wing, ng=16)
    _, _, H = strain_energy(fld, quad, wing, np.zeros(fld.nq))
    E, h, c, nu, R = wing.young_modulus, wing.thickness, wing.chord, wing.poisson_ratio, wing.span
    GJ = E * c * h**3 / (6 * (1 + nu))
    B = E * h**3 / (12 * (1 - nu**2)) * c**3 / 3
    x, wx = np.polynomial.legendre.leggauss(16)
    x, wx = 0.5 * R * (x + 1), 0.5 * R * wx
    _, dN, ddN = shape_functions(x, fld.order, R)
    K = GJ * (dN * wx[:, None]).T @ dN + B * (ddN * wx[:, None]).T @ ddN
    n = fld.order
    np.testing.assert_allclose(H[:n, :n], K, rtol=1e-12)
    inplane = [k for k, t in enumerate(fld.terms) if t[0] in ("u", "v")]
    assert np.abs(H[:n][:, inplane]).max() < 1e-12 * np.abs(H).max()


def test_pure_spanwise_stretch():
    """u = eps x: Green-Lagrange eps_x = eps + eps^2/2, the rest zero, so E_p = Dm/2 (eps + eps^2/2)^2 R c exactly
    (finite stretch, 20 %)."""
    wing = WingParams(young_modulus=1e5)
    fld, quad = _setup(wing)
    q = np.zeros(fld.nq)
    eps = 0.2
    q[fld.index("u", 1, 0)] = eps * wing.span
    U, _, _ = strain_energy(fld, quad, wing, q)
    assert U == pytest.approx(0.5 * wing.membrane_stiffness * (eps + eps**2 / 2) ** 2 * wing.span * wing.chord,
                              rel=1e-13)


def test_chordwise_stretch_and_shear():
    """v = a x z/(R c): v_z = a x/(R c), v_x = a z/(R c); eps_z = v_z + v_z^2/2, eps_x = v_x^2/2, gamma = v_x (1 +
    v_z). The energy integral of these, typed here as polynomials in x and z, is integrated exactly."""
    wing = WingParams(young_modulus=1e5)
    fld, quad = _setup(wing)
    R, c, nu, Dm = wing.span, wing.chord, wing.poisson_ratio, wing.membrane_stiffness
    a = 0.3 * c
    q = np.zeros(fld.nq)
    q[fld.index("v", 1, 1)] = a
    U, _, _ = strain_energy(fld, quad, wing, q)
    # 2D polynomials in (x, z): coefficient arrays C[i, j] of x^i z^j
    vz = np.zeros((2, 2))
    vz[1, 0] = a / (R * c)
    vx = np.zeros((2, 2))
    vx[0, 1] = a / (R * c)
    one = np.zeros((1, 1))
    one[0, 0] = 1.0
    ez = _add(vz, 0.5 * _mul(vz, vz))
    ex = 0.5 * _mul(vx, vx)
    g = _mul(vx, _add(one, vz))
    w = 0.5 * Dm * _add(_add(_mul(ex, ex), _mul(ez, ez)), _add(2 * nu * _mul(ex, ez), 0.5 * (1 - nu) * _mul(g, g)))
    exact = sum(w[i, j] * R ** (i + 1) / (i + 1) * (0.0 - (-c) ** (j + 1)) / (j + 1)
                for i in range(w.shape[0]) for j in range(w.shape[1]))
    assert U == pytest.approx(exact, rel=1e-12)


def _pad(A, n):
    out = np.zeros((n, n))
    out[:A.shape[0], :A.shape[1]] = A
    return out


def _add(A, B):
    n = max(A.shape[0], B.shape[0], A.shape[1], B.shape[1])
    return _pad(A, n) + _pad(B, n)


def _mul(A, B):
    out = np.zeros((A.shape[0] + B.shape[0] - 1, A.shape[1] + B.shape[1] - 1))
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            out[i:i + B.shape[0], j:j + B.shape[1]] += A[i, j] * B
    return out


def test_small_cylindrical_bending():
    """d = D (x/R)(z/c)^2, D = 1e-7 c: curvatures k_z = 2 D x/(R c^2), k_xz = 2 D z/(R c^2), k_x = 0, so
    E_p = Db/2 (4 D^2 R/(3 c^3) + 2 (1 - nu) 4 D^2/(3 R c)); the membrane part is O(D^4), 1e-14 relative here."""
    wing = WingParams(young_modulus=1e5)
    fld, quad = _setup(wing)
    R, c, nu, Db = wing.span, wing.chord, wing.poisson_ratio, wing.bending_stiffness
    D = 1e-7 * c
    q = np.zeros(fld.nq)
    q[fld.index("d", 1, 2)] = D
    U, _, _ = strain_energy(fld, quad, wing, q)
    exact = 0.5 * Db * (4 * D**2 * R / (3 * c**3) + 2 * (1 - nu) * 4 * D**2 / (3 * R * c))
    assert U == pytest.approx(exact, rel=1e-9)


def test_field_positions():
    """The LE stays on the x axis and the root chord in place; the paper's field is Eq. 3 (rom.twist)."""
    from rom.twist import displacement_c

    wing = WingParams()
    fld = EnrichedField.build(wing, DEFAULT_ENRICHED)
    q = _random_state(fld, np.random.default_rng(5))
    le = fld.position_c(q, np.linspace(0, wing.span, 7), np.zeros(7))
    assert np.abs(le[:, 1:]).max() < 1e-15
    zeta = np.linspace(-1, 0, 5)
    root = fld.position_c(q, np.zeros(5), zeta)
    np.testing.assert_allclose(root, np.stack([0 * zeta, 0 * zeta, zeta * wing.chord], -1), atol=1e-15)
    pf = EnrichedField.build(wing, ModelParams(order=2, **PAPER_FIELD))
    qp = np.array([0.4, 0.9, -1e-3])
    x, z = np.array([0.01, 0.03, 0.05]), np.array([-0.02, -0.005, -0.013])
    ref = displacement_c(x, z, qp[:2], qp[2], 2, wing.span) + np.stack([x, 0 * x, z], -1)
    np.testing.assert_allclose(pf.position_c(qp, x, z / wing.chord), ref, atol=1e-15)


# --------------------------------------------------------------------------------------------------
# targets against the plate (|err| <= 3 % for a/b/c, E = 1e4..1e8)
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("case", ["a", "b"])
def test_static_targets_against_the_plate(case):
    """Default enriched model vs the committed mesh-converged plate values (16x8 within 0.1 % of 32x16) at all
    nine moduli: |err u_A|, |err u_B| <= 3 % (the target; the paper model misses it by up to 10.8 %)."""
    for r in (r for r in PLATE["rows"] if r["case"] == case):
        s = solve_static_enriched(static_case(case), WingParams(young_modulus=r["E_Pa"]))
        assert abs(s.u_A_m / r["ref_u_A_m"] - 1) <= 0.03, (case, r["E_Pa"], s.u_A_m, r["ref_u_A_m"])
        assert abs(s.u_B_m / r["ref_u_B_m"] - 1) <= 0.03, (case, r["E_Pa"], s.u_B_m, r["ref_u_B_m"])


# --------------------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, match", [
    (dict(structure="plate"), r"ModelParams.structure must be one of \('paper', 'enriched'\), got 'plate'"),
    (dict(structure="enriched", u_chord_order=9), r"ModelParams.u_chord_order must be in 0..5, got 9"),
    (dict(structure="enriched", camber_chord_order=1), r"ModelParams.camber_chord_order must be in 2..6, got 1"),
    (dict(structure="enriched", v_span_order=2.5), r"ModelParams.v_span_order must be an integer, got 2.5"),
    (dict(structure="enriched", rigid=True), r"structure='enriched' needs an elastic wing"),
])
def test_bad_model_parameters_are_refused_by_name(kw, match):
    with pytest.raises(ParameterError, match=match):
        ModelParams(**kw)


def test_enriched_static_refuses_a_paper_model():
    with pytest.raises(ParameterError, match="structure='enriched'"):
        solve_static_enriched(static_case("a"), WingParams(), ModelParams())


# --------------------------------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------------------------------
def test_cli_static_writes_the_documented_keys(tmp_path):
    """`twistwing static` for both models: the documented JSON keys, the enriched u_A within 3 % of the committed
    plate value (case b, E = 1e5: the paper model is 6 % off there), the load factor applied."""
    from rom.cli import main

    plate = next(r for r in PLATE["rows"] if r["case"] == "b" and r["E_Pa"] == 1e5)
    out = {}
    for model in ("paper", "enriched"):
        j = tmp_path / f"{model}.json"
        assert main(["static", "--case", "b", "--young-modulus", "1e5", "--model", model, "--json", str(j)]) == 0
        out[model] = json.loads(j.read_text())
        for key in ("u_A_m", "u_B_m", "tip_twist_deg", "wall_time_s"):
            assert math.isfinite(out[model][key]), (model, key)
    assert abs(out["enriched"]["u_A_m"] / plate["ref_u_A_m"] - 1) <= 0.03
    assert abs(out["paper"]["u_A_m"] / plate["ref_u_A_m"] - 1) > 0.05
    j = tmp_path / "lf.json"
    assert main(["static", "--case", "b", "--young-modulus", "1e5", "--load-factor", "1e-4", "--json", str(j)]) == 0
    # 1e-4 of the load: the linear response, 1e-4 of the full load's or more (the full load is stiffened by the
    # membrane coupling, by well under a factor 10 at 20 deg of twist)
    u_lf = json.loads(j.read_text())["u_A_m"]
    assert 1e-4 * out["paper"]["u_A_m"] < u_lf < 1e-3 * out["paper"]["u_A_m"]


@pytest.mark.parametrize("argv, needle", [
    (["--young-modulus", "-1"], "WingParams.young_modulus must be > 0, got -1.0"),
    (["--load-factor", "0"], "static.load_factor must be > 0, got 0.0"),
    (["--model", "enriched", "--camber-chord-order", "9"], "ModelParams.camber_chord_order must be in 2..6, got 9"),
    (["--u-chord-order", "3"], "--u-chord-order 3 cannot act here: it applies to --model enriched only"),
])
def test_cli_static_refuses_bad_values(argv, needle, capsys):
    from rom.cli import main

    base = ["static", "--case", "a", "--young-modulus", "1e5"]
    with pytest.raises(SystemExit) as e:
        main(base + argv)
    assert e.value.code == 2
    assert needle in capsys.readouterr().err


def test_simulate_refuses_bad_enriched_requests(capsys):
    from rom import simulate
    from rom.cli import main

    with pytest.raises(ParameterError, match="z0 and model apply to structure='paper' only"):
        simulate(Case(model=ModelParams(structure="enriched")), z0=np.zeros(3))
    with pytest.raises(SystemExit) as e:
        main(["simulate", "--model", "enriched", "--rigid"])
    assert e.value.code == 2 and "--model enriched needs an elastic wing" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:  # the enriched loop is generalised-alpha: not silently ignored
        main(["simulate", "--model", "enriched", "--newmark-gamma", "0.6", "--newmark-beta", "0.3025"])
    assert e.value.code == 2 and "applies to --model paper only" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------------
# dynamics (rom.enriched.dynamics and the modules it drives)
# --------------------------------------------------------------------------------------------------
def _dyn_case(E, model, **solver):
    from rom.cases import fig4_case

    return dataclasses.replace(fig4_case(E), model=model, solver=SolverSettings(**solver))


def test_dynamics_on_the_paper_field_follow_rom():
    """On the paper's field (twist + u_tip only), with the in-plane inertia (default) and Newmark's trapezoidal rule
    (spectral_radius 1), the enriched model integrates rom's own equations of motion in vacuo: the same kinetic
    energy (u_tip with its inertia) and strain energy, so the pitch history agrees to round-off and Newton's
    tolerance (measured 5e-10 rad; a wrong inertia term would move it by far more). In air the strips' LE points
    sit at x + u instead of rom's x (the plate's choice): twist, pitch within 0.5 %, lift and KERS within 1 %
    (measured +0.04, +0.02, -0.49, -0.36 %, E = 1e6, one cycle). The massless in-plane treatment differs from rom by
    u_tip's inertia: KERS -0.8 % (measured)."""
    from rom import simulate
    from rom.params import FluidParams

    for rho in (0.0, 1.225):
        base = dataclasses.replace(_dyn_case(1e6, ModelParams(order=2), cycles=1, start="undeformed"),
                                   fluid=FluidParams(rho))
        r0 = simulate(base)
        r1 = simulate(dataclasses.replace(base, model=ModelParams(order=2, **PAPER_FIELD), solver=dataclasses.replace(
            base.solver, spectral_radius=1.0)))
        if rho == 0.0:
            assert np.abs(r1.q[:, 2] - r0.q[:, 2]).max() < 1e-8
            assert np.abs(r1.tip_shortening - r0.q[:, -1]).max() < 1e-8 * np.abs(r0.q[:, -1]).max() + 1e-12
            continue
        ref, m = r0.metrics(), r1.metrics()
        assert m.twist_amplitude == pytest.approx(ref.twist_amplitude, rel=5e-3)
        assert m.pitch_amplitude == pytest.approx(ref.pitch_amplitude, rel=5e-3)
        assert m.lift_mean_N == pytest.approx(ref.lift_mean_N, rel=1e-2)
        assert m.power_kers_W == pytest.approx(ref.power_kers_W, rel=1e-2)


def test_free_vibration_conserves_energy():
    """Vacuum, frame at rest, a pitch and twist kick (10 deg of tip twist), Newmark's trapezoidal rule: with the
    in-plane inertia the equations are Lagrange's, so E_k + E_p deviates only by the integration error, which
    falls at second order with the step (measured on the default field 1.4e-3, 3.7e-4, 7.0e-5, 2.7e-5 at 200, 400,
    800, 1600 steps per period: 400 -> 800 is the clean pair; at 1600 Newton's tolerance begins to show). The
    massless in-plane treatment leaves the in-plane kinetic energy out, so its deviation does not fall with the
    step (measured 6.7e-4 -> 8.3e-4): a model error, which at 35 deg of twist grows the energy 30-fold within three periods
    (docs/validation/enriched_dynamic.md)."""
    from rom.params import FluidParams, Kinematics
    from rom.enriched.dynamics import simulate_enriched

    dev = {}
    for ii in (True, False):
        for spc in (400, 800):
            base = dataclasses.replace(
                _dyn_case(1e6, dataclasses.replace(DEFAULT_ENRICHED, inplane_inertia=ii), steps_per_cycle=spc,
                          cycles=2, start="undeformed", spectral_radius=1.0),
                fluid=FluidParams(0.0), kinematics=Kinematics(frequency=25.0, sweep_amplitude=0.0))
            zd0 = np.zeros(1 + EnrichedField.build(base.wing, base.model).nq)
            zd0[0], zd0[DEFAULT_ENRICHED.order] = 20.0, 30.0  # eta and tip-twist rates [rad/s]
            r = simulate_enriched(base, zd0=zd0)
            E = r.kinetic_energy + r.potential_energy
            assert r.kinetic_energy.min() < 0.05 * E[0]  # the energy really goes back and forth
            dev[ii, spc] = np.abs(E - E[0]).max() / E[0]
    assert dev[True, 400] < 1e-3
    assert dev[True, 400] / dev[True, 800] > 3.0  # second order: 4
    assert dev[False, 400] / dev[False, 800] < 1.5


def test_modified_newton_reaches_the_full_newton_states():
    """The modified Newton iteration (Jacobian kept across iterations and steps) converges to the same states as
    Newton with a fresh Jacobian at every iteration: both stop on an update below newton_tol = 1e-10 (angles in
    rad, lengths per R or c), so states and cycle metrics agree to ~1e-9 (measured 3e-10 on the 3-cycle default
    case); a wrong residual-only evaluation (jac=False) or a stale factor would move them by far more. Coarse
    strips and steps keep it short; the reuse must also save Jacobians (fewer than one per step)."""
    from rom.enriched.dynamics import simulate_enriched

    case = _dyn_case(1e7, DEFAULT_ENRICHED, strips=10, steps_per_cycle=200, cycles=1)
    new = simulate_enriched(case)
    old = simulate_enriched(case, modified_newton=False)
    assert new.jacobian_evaluations < 0.5 * new.t.size
    assert old.jacobian_evaluations >= old.newton_iterations[1:].sum()
    np.testing.assert_allclose(new.q, old.q, rtol=0, atol=1e-8 * np.abs(old.q).max())
    np.testing.assert_allclose(new.lift, old.lift, rtol=0, atol=1e-7 * np.abs(old.lift).max())
    mn, mo = new.metrics(), old.metrics()
    for k in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "twist_amplitude", "pitch_amplitude"):
        assert getattr(mn, k) == pytest.approx(getattr(mo, k), rel=1e-8), k


def test_fast_strip_loads_equal_the_general_kernel():
    """aero_loads (the residual-only strip loads: the fields summed as zeta polynomials, the generalised forces
    from the loads' zeta moments, the line angles by the angle sum) gives aero's loads, moment, lift and drag at
    a random deformed, moving state (rates of every field, the in-plane ones too) to round-off; a wrong
    polynomial row, power or line would differ at O(1)."""
    from rom.enriched.arrays import EnrichedModel
    from rom.enriched.loads import aero, aero_loads

    case = _dyn_case(1e6, DEFAULT_ENRICHED, strips=12)
    EM = EnrichedModel(case)
    rng = np.random.default_rng(7)
    nz = EM.nz
    z = np.concatenate([[0.4], _random_state(EM.field, rng, twist=0.3, rel=2e-2)])
    zd, zdd = rng.normal(size=nz) * 30.0 * EM.scale, rng.normal(size=nz) * 3e3 * EM.scale
    zm, zdm, zddm = EM.T @ z, EM.T @ zd, EM.T @ zdd
    Om, Omd = tuple(rng.normal(size=3) * 50.0), tuple(rng.normal(size=3) * 5e3)
    R_A = tuple(tuple(r) for r in np.linalg.qr(rng.normal(size=(3, 3)))[0])
    A1, A2, X = np.empty(nz), np.empty(nz), np.empty((1, 1))
    out1 = aero(Om, Omd, R_A, zm, zdm, zddm, EM.kind, EM.pi, EM.pj, EM.R, EM.c, EM.xs, EM.ws, EM.N_s, EM.PHI_s,
                EM.K, EM.rho, 0.0, 0.0, A1, X, X, False)
    out2 = aero_loads(Om, Omd, R_A, zm, zdm, zddm, EM.first, EM.pj, EM.c, EM.xs, EM.ws, EM.zeta_polynomials(),
                      EM.K, EM.rho, A2)
    np.testing.assert_allclose(A2, A1, rtol=0, atol=1e-12 * np.abs(A1).max())
    np.testing.assert_allclose(out2[0], out1[0], rtol=0, atol=1e-12 * np.abs(out1[0]).max())
    assert out2[1] == pytest.approx(out1[1], rel=1e-12) and out2[2] == pytest.approx(out1[2], rel=1e-12)


def test_strip_load_derivatives_against_finite_differences():
    """aero's derivatives of the generalised strip loads (beyond the paper's; collected per strip and chord line
    and summed after the strips, rom.enriched.loads) are the loads' derivatives, term by term: by the
    accelerations (AJ at cv = cq = 0), the rates (the cv part of AJ) and the positions (its cq part, and AW),
    against central differences of aero's loads in the coordinates at a soft wing's state in full stroke, away
    from the flow-direction switches (which have no derivative). Each within 1e-5 of its largest entry (the
    differences' own error ~1e-8); Newton's contraction test (test_enriched_soft.py) cannot see the small
    position terms, this one does (a dropped camber term of the psi rows shows at 5e-3)."""
    from rom.enriched.arrays import EnrichedModel
    from rom.enriched.loads import aero
    from rom.kinematics import frame_rates
    from rom.simulation import prescribed_motion

    case = _dyn_case(1e5, DEFAULT_ENRICHED, strips=12)
    EM = EnrichedModel(case)
    rng = np.random.default_rng(3)
    nz = EM.nz
    z = rng.normal(size=nz) * EM.scale * 0.3
    z[:5] = [0.5, 0.4, -0.3, 0.2, 0.1]
    zd = 150.0 * rng.normal(size=nz) * EM.scale * 0.3
    zdd = 2e4 * rng.normal(size=nz) * EM.scale * 0.3
    p = prescribed_motion(case, np.array([0.2 * case.kinematics.period]))[0]
    R_A, Om, Omd, _ = frame_rates(p[0], p[1], p[3], p[4], p[6], p[7])
    T = EM.T

    def run(zc, zdc, zddc, cv, cq):
        A, AJ, AW = np.zeros(nz), np.zeros((nz, nz)), np.zeros((nz, nz))
        aero(Om, Omd, R_A, T @ zc, T @ zdc, T @ zddc, EM.kind, EM.pi, EM.pj, EM.R, EM.c, EM.xs, EM.ws, EM.N_s,
             EM.PHI_s, EM.K, EM.rho, cv, cq, A, AJ, AW, True)
        return A, AJ @ T, AW @ T  # columns in the coordinates (rows stay the monomials' generalised forces)

    _, J0, W0 = run(z, zd, zdd, 0.0, 0.0)
    _, Jv, _ = run(z, zd, zdd, 1.0, 0.0)
    _, Jq, _ = run(z, zd, zdd, 0.0, 1.0)
    want = {"zdd": J0, "zd": Jv - J0, "z": Jq - J0 + W0}
    for name, base in (("zdd", zdd), ("zd", zd), ("z", z)):
        fd = np.empty((nz, nz))
        for l in range(nz):
            # steps of 1e-4 of the draw's size: central differences then err ~1e-8 by truncation and ~1e-12 by
            # round-off (1e-6 steps left round-off of 2e-5 of the largest entry on the default field, measured);
            # the loads are linear in the accelerations, so there a larger step is exact
            size = EM.scale[l] * 0.3 * {"z": 1.0, "zd": 150.0, "zdd": 2e4}[name]
            h = (1e-3 if name == "zdd" else 1e-4) * max(np.abs(base[l]), size)
            e = np.zeros(nz)
            e[l] = h
            args = {"z": z, "zd": zd, "zdd": zdd}
            args[name] = base + e
            Ap = run(args["z"], args["zd"], args["zdd"], 0.0, 0.0)[0]
            args[name] = base - e
            Am = run(args["z"], args["zd"], args["zdd"], 0.0, 0.0)[0]
            fd[:, l] = (Ap - Am) / (2 * h)
        np.testing.assert_allclose(want[name], fd, rtol=0, atol=1e-5 * np.abs(fd).max(),
                                   err_msg=name)


@pytest.mark.parametrize("vacuum", [False, True])
def test_compiled_loop_equals_the_python_loop(vacuum):
    """The compiled time loop (rom.enriched.integrator.integrate: the kernels and the T transforms in one compiled
    function, its own LU) and the Python loop kept beside it (_simulate_python: numpy inverse) run the same
    iteration, so they reach the same states to the Newton tolerance (both stop on an update below 1e-10;
    measured 6e-15 in q). The compiled loop records each
    step's last evaluation, within that tolerance of the converged state the Python loop records (measured
    3e-9 of the range in lift, 2e-11 in the cycle metrics). A wrong fold of T, a missed Jacobian term or a stale
    factor would move them by far more than 1e-8 and 1e-7. In air from the relaxed start, and in vacuum (no
    strip loads) from an undeformed start with a pitch and twist kick."""
    from rom.enriched.dynamics import simulate_enriched
    from rom.params import FluidParams

    case = _dyn_case(1e7, DEFAULT_ENRICHED, strips=10, steps_per_cycle=200, cycles=1,
                     start="undeformed" if vacuum else "relaxed")
    zd0 = None
    if vacuum:
        case = dataclasses.replace(case, fluid=FluidParams(0.0))
        zd0 = np.zeros(1 + EnrichedField.build(case.wing, case.model).nq)
        zd0[0], zd0[DEFAULT_ENRICHED.order] = 5.0, 10.0
    new = simulate_enriched(case, zd0=zd0)
    old = simulate_enriched(case, zd0=zd0, compiled=False)
    np.testing.assert_allclose(new.q, old.q, rtol=0, atol=1e-8 * np.abs(old.q).max())
    for name in ("lift", "power_total", "power_elastic", "kinetic_energy", "potential_energy", "torque_sweep"):
        ref = getattr(old, name)
        np.testing.assert_allclose(getattr(new, name), ref, rtol=0, atol=1e-7 * max(np.abs(ref).max(), 1e-30),
                                   err_msg=name)
    mn, mo = new.metrics(), old.metrics()
    for k in ("lift_mean_N", "power_kers_W", "twist_amplitude", "pitch_amplitude"):
        assert getattr(mn, k) == pytest.approx(getattr(mo, k), rel=1e-8, abs=1e-12), k


@pytest.mark.parametrize("solver, zd0, match", [
    (dict(gauss_points=4), None, "SolverSettings.gauss_points must be >= 8"),
    ({}, np.zeros(3), "zd0 must be 67 finite rates"),  # the default field: 67 coordinates with eta
])
def test_enriched_dynamics_refuse_unsupported_settings(solver, zd0, match):
    """Settings the enriched loop would otherwise ignore or change silently are refused by name."""
    from rom.enriched.dynamics import simulate_enriched

    with pytest.raises(ParameterError, match=match):
        simulate_enriched(_dyn_case(1e7, DEFAULT_ENRICHED, **solver), zd0=zd0)


def test_dynamic_targets_against_the_plate_E1e7():
    """Fig. 4 wing E = 1e7 (f = 25 Hz, k_eta = 5e-4), 3 cycles, against the committed plate cross-check (8x4,
    within 0.05 % of 12x6): the targets, twist 5 %, lift 3 %, KERS 3 %, non-KERS 5 % (measured +0.3,
    -0.2, -0.1, -0.0 %; the paper model: -2.1 % in twist). About 0.5 s (the compiled loop)."""
    from rom import simulate

    cross = json.loads((Path(__file__).resolve().parent.parent / "docs" / "validation" /
                        "dynamic_crosscheck.json").read_text())
    ref = next(r for r in cross["rows"] if r["E_Pa"] == 1e7)
    m = simulate(_dyn_case(1e7, DEFAULT_ENRICHED)).metrics()
    assert abs(m.twist_amplitude / ref["ref_twist_amplitude"] - 1) <= 0.05
    assert abs(m.lift_mean_N / ref["ref_lift_mean_N"] - 1) <= 0.03
    assert abs(m.power_kers_W / ref["ref_power_kers_W"] - 1) <= 0.03
    assert abs(m.power_nonkers_W / ref["ref_power_nonkers_W"] - 1) <= 0.05


# --------------------------------------------------------------------------------------------------
# batched evaluation and the optimisation commands
# --------------------------------------------------------------------------------------------------
def test_threaded_kernel_refuses_enriched_cases():
    """The threaded kernel is the paper model's: an enriched case must not be run by it silently."""
    from rom.threaded import simulate_many

    with pytest.raises(ParameterError, match="item 1 has ModelParams.structure='enriched'"):
        simulate_many([Case(), Case(model=DEFAULT_ENRICHED)])


def test_batch_routes_enriched_cases_through_the_enriched_simulation():
    """A chunk mixing both models gives each case its own model's metrics, in input order: the paper case the
    threaded kernel's, the enriched case rom.simulate's (the same function: equal to round-off), and the two
    differ (they are different structural models: 0.3 % in lift here would already show)."""
    from rom import simulate
    from rom.batch import evaluate_cases
    from rom.threaded import simulate_many

    paper = _dyn_case(1e7, ModelParams(order=2), strips=10, steps_per_cycle=200, cycles=1)
    enr = dataclasses.replace(paper, model=DEFAULT_ENRICHED)
    got = evaluate_cases([enr, paper], executor=None)
    want_e, want_p = simulate(enr).metrics(), simulate_many([paper])[0]
    assert got[0].lift_mean_N == pytest.approx(want_e.lift_mean_N, rel=1e-12)
    assert got[0].twist_amplitude == pytest.approx(want_e.twist_amplitude, rel=1e-12)
    assert got[1].lift_mean_N == pytest.approx(want_p.lift_mean_N, rel=1e-12)
    assert got[0].twist_amplitude != pytest.approx(got[1].twist_amplitude, rel=3e-3)


def test_optimize_cli_refuses_enriched_rigid(capsys):
    from rom.cli import main

    with pytest.raises(SystemExit) as e:
        main(["optimize", "--case", "1", "--wing", "rigid", "--model", "enriched"])
    assert e.value.code == 2 and "--model enriched needs --wing twistable" in capsys.readouterr().err
