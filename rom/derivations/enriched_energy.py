"""Derivation of the enriched model's strain-energy density (beyond the paper; Eq. 19-21 on a richer field).

Run ``python -m rom.derivations.enriched_energy`` to (re)write ``rom/enriched/_energy_kernel.py``;
``--check`` only compares (exit 1 if the committed kernel differs from what this script generates).

Kinematic field (rom.enriched.field): in the co-rotating frame a mid-surface point (x, z), z in [-c, 0], is at

    r = (x + u) e_x + (z + v) n(psi) + d m(psi),   n = (0, -sin psi, cos psi),  m = (0, cos psi, sin psi),

psi = psi(x) the twist (Eq. 4), u the spanwise and v the chordwise in-plane displacement, d the camber along the
chord normal. With dn/dx = -psi' m and dm/dx = psi' n, in the orthonormal basis (e_x, n, m):

    r_x = (1 + u_x) e_x + (v_x + d psi') n + (d_x - (z + v) psi') m,   r_z = u_z e_x + (1 + v_z) n + d_z m.

Membrane strains, exact Green-Lagrange (Eq. 20's membrane terms are exactly these):
    eps_x = (|r_x|^2 - 1)/2,  eps_z = (|r_z|^2 - 1)/2,  gamma = r_x . r_z.
Bending, two measures (``ModelParams.curvature``):

* "paper": in the chord frame, the paper's terms of the straight twisted chord (Eq. 20 with u_y = -z sin psi) plus
  the camber's curvatures measured from the chord:
      k_x = -z (cos psi psi'' - sin psi psi'^2) + d_xx,  k_z = d_zz,  k_xz = -cos psi psi' + d_xz.
  With u = u_tip x/R, v = d = 0 this is the paper's energy exactly (rom.structure's docstring). It is not
  invariant under a rigid rotation of the chord: its twist terms fade as the elastic twist psi nears 90 deg.
* "plate" (default): the geometrically exact measure of the Kirchhoff plate that the reference's ANCF thin-plate
  element uses (its curvatures are a = r_x x r_z dotted with the second derivatives, over |a|^3):
      k_x = a . r_xx / |a|^3,  k_z = a . r_zz / |a|^3,  k_xz = a . r_xz / |a|^3,
  with, from the r_x, r_z above (dn/dx = -psi' m, dm/dx = psi' n),
      r_xx = u_xx e_x + (v_xx + 2 d_x psi' + d psi'' - (z + v) psi'^2) n + (d_xx - (z + v) psi'' - 2 v_x psi' - d psi'^2) m,
      r_xz = u_xz e_x + (v_xz + d_z psi') n + (d_xz - (1 + v_z) psi') m,   r_zz = u_zz e_x + v_zz n + d_zz m.
  psi itself drops out (the measure is invariant), and for small strains it is the paper's at small twist
  (k_x -> -z psi'' + d_xx, k_xz -> -psi' + d_xz, up to the sign of a).

Energy per unit area (Eq. 19, 21 integrated over the thickness, Dm = E h/(1-nu^2), Db = E h^3/(12 (1-nu^2))):
    w = Dm/2 (eps_x^2 + eps_z^2 + 2 nu eps_x eps_z + (1-nu)/2 gamma^2)
      + Db/2 (k_x^2 + k_z^2 + 2 nu k_x k_z + 2 (1-nu) k_xz^2).

The generated kernel evaluates w, its gradient and Hessian with respect to the 14 pointwise quantities P
(``POINT_VARIABLES``); every P is linear in the generalised coordinates, so the assembly is B^T g, B^T H B.
"""
from __future__ import annotations

import argparse
import pathlib
import sys

import sympy as sp

#: the pointwise quantities the energy density depends on, in kernel order
POINT_VARIABLES = ("psi", "psi_x", "psi_xx", "u_x", "u_z", "v", "v_x", "v_z",
                   "d", "d_x", "d_z", "d_xx", "d_xz", "d_zz",
                   "u_xx", "u_xz", "u_zz", "v_xx", "v_xz", "v_zz")

#: the bending measures (module docstring), in the order of the kernels' ``measure`` index
CURVATURES = ("paper", "plate")

KERNEL = pathlib.Path(__file__).resolve().parent.parent / "enriched" / "_energy_kernel.py"


def symbols():
    P = sp.symbols(" ".join(POINT_VARIABLES), real=True)
    z, Dm, Db, nu = sp.symbols("z Dm Db nu", real=True)
    return P, z, Dm, Db, nu


def strains(P, z, curvature="paper"):
    """(eps_x, eps_z, gamma, k_x, k_z, k_xz) of the field, as sympy expressions (module docstring)."""
    psi, p1, p2, ux, uz, v, vx, vz, d, dx, dz, dxx, dxz, dzz, uxx, uxz, uzz, vxx, vxz, vzz = P
    # components in the chord basis (e_x, n, m)
    X = (1 + ux, vx + d * p1, dx - (z + v) * p1)
    Z = (uz, 1 + vz, dz)
    ex = (sum(a * a for a in X) - 1) / 2
    ez = (sum(a * a for a in Z) - 1) / 2
    g = sum(a * b for a, b in zip(X, Z))
    if curvature == "paper":
        kx = -z * (sp.cos(psi) * p2 - sp.sin(psi) * p1**2) + dxx
        kz = dzz
        kxz = -sp.cos(psi) * p1 + dxz
        return ex, ez, g, kx, kz, kxz
    if curvature != "plate":
        raise ValueError(f"curvature must be one of {CURVATURES}, got {curvature!r}")
    XX = (uxx, vxx + 2 * dx * p1 + d * p2 - (z + v) * p1**2, dxx - (z + v) * p2 - 2 * vx * p1 - d * p1**2)
    XZ = (uxz, vxz + dz * p1, dxz - (1 + vz) * p1)
    ZZ = (uzz, vzz, dzz)
    # a = r_x x r_z up to its sign ((e_x, n, m) is left-handed: e_x x n = -m); the energy is even in a
    a = (X[1] * Z[2] - X[2] * Z[1], X[2] * Z[0] - X[0] * Z[2], X[0] * Z[1] - X[1] * Z[0])
    inv3 = (a[0]**2 + a[1]**2 + a[2]**2) ** sp.Rational(-3, 2)
    kx = sum(ai * bi for ai, bi in zip(a, XX)) * inv3
    kz = sum(ai * bi for ai, bi in zip(a, ZZ)) * inv3
    kxz = sum(ai * bi for ai, bi in zip(a, XZ)) * inv3
    return ex, ez, g, kx, kz, kxz


def energy_density(curvature="paper"):
    """w(P; z, Dm, Db, nu) [J/m^2] (module docstring) and its symbols."""
    P, z, Dm, Db, nu = symbols()
    ex, ez, g, kx, kz, kxz = strains(P, z, curvature)
    w = (Dm / 2 * (ex**2 + ez**2 + 2 * nu * ex * ez + (1 - nu) / 2 * g**2)
         + Db / 2 * (kx**2 + kz**2 + 2 * nu * kx * kz + 2 * (1 - nu) * kxz**2))
    return w, P, z, Dm, Db, nu


def _kernel_lines(curvature: str) -> list[str]:
    """Source lines of ``energy_density_<curvature>`` (w, gradient and Hessian in place, common subexpressions
    shared) and ``energy_gradient_<curvature>`` (w with its gradient alone, its own common subexpressions)."""
    from sympy.printing.pycode import pycode

    def code(e):
        return pycode(e, fully_qualified_modules=True)

    w, P, z, Dm, Db, nu = energy_density(curvature)
    n = len(P)
    grad = [sp.diff(w, p) for p in P]
    pairs = [(i, j) for i in range(n) for j in range(i, n)]
    hess = [sp.diff(grad[i], P[j]) for i, j in pairs]
    repl, red = sp.cse([w] + grad + hess, symbols=sp.numbered_symbols("t"), optimizations="basic")
    used = set().union(*(e.free_symbols for e in [w] + grad))
    unpack = [f"    {p} = P[{k}]" for k, p in enumerate(P) if p in used]
    out = [
        "",
        "",
        "@njit",
        f"def energy_density_{curvature}(z, P, Dm, Db, nu, g, H):",
        f'    """w [J/m^2] with the "{curvature}" curvature at chord coordinate z [m] for the pointwise quantities P',
        '    (POINT_VARIABLES); g, H in place."""',
    ] + unpack
    out += [f"    {s_} = {code(e)}" for s_, e in repl]
    out.append(f"    w = {code(red[0])}")
    out += [f"    g[{k}] = {code(red[1 + k])}" for k in range(n)]
    for (i, j), e in zip(pairs, red[1 + n:]):
        out.append(f"    H[{i}, {j}] = {code(e)}")
        if i != j:
            out.append(f"    H[{j}, {i}] = H[{i}, {j}]")
    out.append("    return w")
    repl_g, red_g = sp.cse([w] + grad, symbols=sp.numbered_symbols("t"), optimizations="basic")
    out += [
        "",
        "",
        "@njit",
        f"def energy_gradient_{curvature}(z, P, Dm, Db, nu, g):",
        f'    """w [J/m^2] and its gradient g (in place) as :func:`energy_density_{curvature}`, without the Hessian."""',
    ] + unpack
    out += [f"    {s_} = {code(e)}" for s_, e in repl_g]
    out.append(f"    w = {code(red_g[0])}")
    out += [f"    g[{k}] = {code(red_g[1 + k])}" for k in range(n)]
    out.append("    return w")
    return out


def generate() -> str:
    """Source text of the kernel module: for each curvature measure (CURVATURES) the density with gradient and
    Hessian and the density with its gradient alone, and two dispatchers that take the measure's index."""
    out = [
        '"""Enriched strain-energy density, its gradient and Hessian (GENERATED, do not edit).',
        "",
        "Generated by ``python -m rom.derivations.enriched_energy`` from the derivation there (beyond the paper:",
        "Eq. 19-21 with exact Green-Lagrange membrane strains on the enriched field, and two bending measures); the",
        'tests check it against the script and against finite differences."""',
        "import math",
        "",
        "from ..jit import njit",
        "",
        f"POINT_VARIABLES = {POINT_VARIABLES!r}",
        f"N_POINT = {len(POINT_VARIABLES)}",
        f"CURVATURES = {CURVATURES!r}",
    ]
    for c in CURVATURES:
        out += _kernel_lines(c)
    branches = [("energy_density", "z, P, Dm, Db, nu, g, H"), ("energy_gradient", "z, P, Dm, Db, nu, g")]
    for fn, args in branches:
        out += ["", "", "@njit", f"def {fn}(z, P, Dm, Db, nu, {args.split('nu, ')[1]}, measure):",
                f'    """:func:`{fn}_<curvature>` of the curvature CURVATURES[measure]."""']
        for k, c in enumerate(CURVATURES[:-1]):
            out += [f"    if measure == {k}:", f"        return {fn}_{c}({args})"]
        out.append(f"    return {fn}_{CURVATURES[-1]}({args})")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare with the committed kernel")
    a = ap.parse_args(argv)
    text = generate()
    if a.check:
        same = KERNEL.exists() and KERNEL.read_text() == text
        print(f"{KERNEL}: {'up to date' if same else 'DIFFERS from the derivation'}")
        return 0 if same else 1
    KERNEL.write_text(text)
    # numba's disk cache of the kernels that call energy_density does not see a change of this file: drop it
    for f in KERNEL.parent.glob("__pycache__/*.nb[ic]"):
        f.unlink()
    print(f"wrote {KERNEL} ({len(text.splitlines())} lines); numba cache of rom/enriched cleared")
    return 0


if __name__ == "__main__":
    sys.exit(main())
