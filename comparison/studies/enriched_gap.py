"""Where the enriched model's E = 1e5 Pa gap comes from, measured on the plate's own motion (issue 12).

At E = 1e5 Pa (Fig. 4 wing: f = 25 Hz, k_eta = 5e-4 N m/rad) the enriched model (rom.enriched.DEFAULT_ENRICHED)
gives 16.6 % less mean lift than the 8x4 ANCF plate and 10-22 % more power, at the same tip twist; its chords
camber more. Is that the structure (the enriched field, energy and inertia move differently under the same
loads) or the loads (its strip loads on a given shape differ from the plate's on the same shape)? Measured here,
along the plate's own trajectory (``python -m comparison.studies.enriched_gap --out DIR``; about 1-2 min, the
plate run cached in DIR):

1. shape projection: the plate (the committed cross-check's run: 8x4, 500 steps per cycle, 3 cycles, cycle 3
   analysed; ``reference.dynamic.DynamicModel``, its recorded states) is projected at every step of cycle 3 on
   the enriched field in frame A (psi = eta + e(x), eta the plate's root pitch): the field coordinates q by
   least squares of the positions (Gauss-Newton, mass-weighted L2 over the mid-surface: Gauss points of every
   plate element), q' and q'' by the same least squares of the relative velocities and accelerations (linear in
   q', q'' at the fitted q). The misfit (plate - field) is reported at span stations, max over the chord and
   the cycle, in % of c;
2. loads on the same shape: the enriched model's own strip loads (``rom.enriched.dynamics.instant_forces``, the
   time loop's evaluation) at (q, q', q'') against the plate's recorded lift, drag and aerodynamic power at the
   same instants (cycle means and tenths of the period);
3. structure along the plate's trajectory: the enriched equations of motion's residual G + K - A (inertial,
   elastic with root spring, strip loads; the same evaluation) at the projected states, by coordinate group
   (root pitch, twist, u, v, camber), against the size of its parts; and the same with the in-plane
   coordinates u, v re-solved from their own rows (their membrane stiffness makes their rows a measure of the
   projection's in-plane error, not of the structure), the shape's bending part held at the plate's.
   The enriched model's own trajectory is evaluated the same way (its residual is the integrator's tolerance).

No physics here: the field is rom.enriched.field's (positions re-stated below for their derivatives, checked
against ``EnrichedField.position_c`` in tests/test_enriched_gap.py), the forces rom.enriched.dynamics', the
plate reference.dynamic's.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from pathlib import Path

import numpy as np

from rom.cases import fig4_case
from rom.enriched import DEFAULT_ENRICHED
from rom.enriched.dynamics import K_D, K_ETA, K_TWIST, K_U, K_V, EnrichedModel, instant_forces
from rom.io import atomic_write_bytes, save_figure, write_csv, write_json
from rom.kinematics import sweep_heave_frame
from rom.params import ModelParams, SolverSettings
from rom.simulation import prescribed_motion, simulate

from ..common import Timer, outdir_path, plt, progress, rel_diff

#: the wing of the gap (docs/validation/enriched_dynamic.md) [Pa]
YOUNG_MODULUS = 1e5
MESH = "8x4"
STEPS_PER_CYCLE, CYCLES = 500, 3  # the committed cross-check's run (docs/validation/dynamic_crosscheck.json)
#: Gauss points per plate element and direction of the projection's L2 product (the plate's positions are
#: bicubic per element: 4 x 4 points integrate the squared misfit of two cubics' difference to 1e-3, enough)
GAUSS_PER_ELEMENT = 4
#: span stations (x / R) and chord fractions where the misfit is reported
CHECK_STATIONS = np.linspace(0.0, 1.0, 9)
CHECK_CHORD = np.linspace(0.0, 1.0, 21)
GROUPS = {"eta": K_ETA, "twist": K_TWIST, "u": K_U, "v": K_V, "camber": K_D}
TENTHS = 10


def plate_case(E=YOUNG_MODULUS):
    """The plate's case: the Fig. 4 wing, 500 steps per cycle, 3 cycles (the cross-check's run)."""
    return dataclasses.replace(fig4_case(E), solver=SolverSettings(steps_per_cycle=STEPS_PER_CYCLE, cycles=CYCLES))


def enriched_case(E=YOUNG_MODULUS, model: ModelParams = DEFAULT_ENRICHED):
    """The same wing and run on the enriched model (as comparison.enriched_dynamic runs it)."""
    return dataclasses.replace(plate_case(E), model=model)


# --------------------------------------------------------------------------------------------------
# the plate's states (run once, cached)
# --------------------------------------------------------------------------------------------------
def _plate_key(case, mesh) -> str:
    import reference.dynamic as rd
    import reference.plate_strips as rps

    src = "".join(Path(m.__file__).read_text() for m in (rd, rps))
    return hashlib.sha256((repr(case) + repr(mesh) + src).encode()).hexdigest()[:16]


def plate_run(case, mesh=MESH, cache: Path | None = None, quiet=False):
    """(DynamicModel, dict of the analysed cycle's states and recorded loads): t, frame (n, 3), frame_t, frame_tt,
    Q, Q_t, Q_tt (n, 3 n_nodes, 3), lift, drag, power_aero, power_total, tip_twist; cached in ``cache`` (npz, keyed
    by the case, the mesh and the reference's sources)."""
    from reference.dynamic import DynamicModel, DynamicSettings

    model = DynamicModel(case, DynamicSettings.with_mesh(mesh))
    key = _plate_key(case, mesh)
    if cache is not None and cache.exists():
        with np.load(cache) as f:
            if str(f["key"]) == key:
                progress(f"[enriched-gap] plate states from {cache}", quiet)
                return model, {k: f[k] for k in f.files if k != "key"}
    progress(f"[enriched-gap] plate {mesh}, E = {case.wing.young_modulus:.3g} Pa, {case.solver.cycles} cycles x "
             f"{case.solver.steps_per_cycle} steps (about 15-30 s)", quiet)
    with Timer() as tm:
        res = model.run(progress=None if quiet else (lambda s: progress(s)))
    progress(f"  plate run: {tm.s:.1f} s", quiet)
    rs, sl = model.recorded, res.analysed
    st = {"t": rs.t[sl], "frame": rs.frame[sl], "frame_t": rs.frame_t[sl], "frame_tt": rs.frame_tt[sl],
          "Q": rs.Q[sl], "Q_t": rs.Q_t[sl], "Q_tt": rs.Q_tt[sl], "lift": res.lift[sl], "drag": res.drag[sl],
          "power_aero": res.power_aero[sl], "power_total": res.power_total[sl], "tip_twist": res.tip_twist[sl],
          "wall_time_s": np.array(tm.s)}
    if cache is not None:
        import io

        buf = io.BytesIO()
        np.savez(buf, key=np.array(key), **st)
        atomic_write_bytes(cache, buf.getvalue())
    return model, st


# --------------------------------------------------------------------------------------------------
# the enriched field at given material points, and the projection of a plate's motion on it
# --------------------------------------------------------------------------------------------------
class FieldPoints:
    """The enriched field (rom.enriched.field) at fixed material points (x [m], zeta = z/c [-]) in frame A, with
    psi = eta + e(x): positions, their derivatives by the coordinates and the rates' quadratic terms.

    r = (x + u) e_x + (z + v) n(psi) + d m(psi) (EnrichedField's docstring), n = (0, -sin, cos), m = (0, cos, sin);
    dr/dq_k = N_k e_psi (twist), phi_k e_x (u), phi_k n (v), phi_k m (camber), e_psi = d n - (z + v) m = dr/deta;
    r''_rel = J z'' + psi'^2 (-(z + v) n - d m) + 2 psi' (d' n - v' m) (rom.enriched.dynamics' docstring)."""

    def __init__(self, field, x, zeta):
        self.field = field
        self.x = np.asarray(x, float).ravel()
        self.zeta = np.asarray(zeta, float).ravel()
        self.z = self.zeta * field.chord
        # psi (twist part), u, v, d are linear in the coordinates: their maps from the unit vectors
        self.L = np.stack([np.stack(field.displacement(e, self.x, self.zeta)) for e in np.eye(field.nq)], axis=-1)

    def _parts(self, eta, q):
        psi, u, v, d = self.L @ q
        psi = psi + eta
        s, c = np.sin(psi), np.cos(psi)
        n = np.stack([np.zeros_like(s), -s, c], axis=-1)
        m = np.stack([np.zeros_like(s), c, s], axis=-1)
        Zc = self.z + v
        return u, v, d, n, m, Zc

    def positions(self, eta, q) -> np.ndarray:
        """(p, 3) [m], frame A components."""
        u, v, d, n, m, Zc = self._parts(eta, q)
        r = Zc[:, None] * n + d[:, None] * m
        r[:, 0] += self.x + u
        return r

    def jacobian(self, eta, q):
        """(dr/dq (p, 3, nq), dr/deta = e_psi (p, 3))."""
        u, v, d, n, m, Zc = self._parts(eta, q)
        e_psi = d[:, None] * n - Zc[:, None] * m
        Lpsi, Lu, Lv, Ld = self.L
        J = (Lpsi[:, None, :] * e_psi[:, :, None] + Lv[:, None, :] * n[:, :, None] + Ld[:, None, :] * m[:, :, None])
        J[:, 0, :] += Lu
        return J, e_psi

    def quadratic(self, eta, q, etad, qd) -> np.ndarray:
        """The relative acceleration's part quadratic in the rates (p, 3)."""
        u, v, d, n, m, Zc = self._parts(eta, q)
        psid, _, vd, dd = self.L @ qd
        psid = psid + etad
        return ((psid**2)[:, None] * (-Zc[:, None] * n - d[:, None] * m)
                + (2.0 * psid)[:, None] * (dd[:, None] * n - vd[:, None] * m))

    def velocities(self, eta, q, etad, qd) -> np.ndarray:
        J, e_psi = self.jacobian(eta, q)
        return J @ qd + etad * e_psi

    def accelerations(self, eta, q, etad, qd, etadd, qdd) -> np.ndarray:
        J, e_psi = self.jacobian(eta, q)
        return J @ qdd + etadd * e_psi + self.quadratic(eta, q, etad, qd)


def plate_fit_points(pmap, gauss=GAUSS_PER_ELEMENT):
    """Material points (x [m], zeta) and area weights [m^2] of the projection: Gauss points of every plate element."""
    a, wa = np.polynomial.legendre.leggauss(gauss)
    xs = ((np.arange(pmap.nx)[:, None] + 0.5 * (a[None, :] + 1.0)) * pmap.dx).ravel()
    wx = np.tile(0.5 * wa * pmap.dx, pmap.nx)
    ss = ((np.arange(pmap.ny)[:, None] + 0.5 * (a[None, :] + 1.0)) * pmap.ds).ravel()
    wsz = np.tile(0.5 * wa * pmap.ds, pmap.ny)
    X, S = np.meshgrid(xs, ss, indexing="ij")
    return X.ravel(), -S.ravel() / pmap.c, (wx[:, None] * wsz[None, :]).ravel()


def frame_a_motion(P_i, V_i, A_i, pres_row):
    """Inertial positions, velocities, accelerations (p, 3) -> frame A components of the position and the
    velocity and acceleration relative to frame A (rom.kinematics.sweep_heave_frame: R_A, Omega, Omega')."""
    R, Om, Omd, _ = sweep_heave_frame(*(float(pres_row[i]) for i in (0, 1, 3, 4, 6, 7)))
    P, V, A = P_i @ R, V_i @ R, A_i @ R  # R_A^T v for row vectors
    Vr = V - np.cross(Om, P)
    Ar = A - np.cross(Omd, P) - np.cross(Om, np.cross(Om, P)) - 2.0 * np.cross(Om, Vr)
    return P, Vr, Ar


class Projection:
    """Least-squares projection (area-weighted L2 over the mid-surface) of positions, relative velocities and
    accelerations given at the points of ``pts`` (FieldPoints) on the field's coordinates, eta and its rates
    given: q by Gauss-Newton, q' and q'' linear at the fitted q."""

    def __init__(self, pts: FieldPoints, weights):
        self.pts = pts
        self.sw = np.sqrt(np.repeat(np.asarray(weights, float), 3))

    def _solve(self, J, rhs):
        A = J.reshape(-1, J.shape[-1]) * self.sw[:, None]
        return np.linalg.lstsq(A, rhs.reshape(-1) * self.sw, rcond=None)[0]

    def fit(self, P, V, A, eta, etad, etadd, q0=None):
        """(q, q', q'', function evaluations) of the frame-A motion (P, V, A) (p, 3) each; q0: the start (e.g. the
        previous step's q). Positions by Levenberg-Marquardt (scipy; Gauss-Newton alone crawls at the large
        misfits of the flip), to round-off of the misfit."""
        from scipy.optimize import least_squares

        pts = self.pts
        nq = pts.field.nq
        q0 = np.zeros(nq) if q0 is None else np.asarray(q0, float)
        sol = least_squares(lambda q: self.sw * (pts.positions(eta, q) - P).ravel(), q0, method="lm",
                            jac=lambda q: self.sw[:, None] * pts.jacobian(eta, q)[0].reshape(-1, nq),
                            xtol=1e-12, ftol=1e-15, gtol=1e-15)
        if sol.status <= 0:
            raise RuntimeError(f"projection: the position fit failed ({sol.message})")
        q, it = sol.x, sol.nfev
        J, e_psi = pts.jacobian(eta, q)
        qd = self._solve(J, V - etad * e_psi)
        qdd = self._solve(J, A - etadd * e_psi - pts.quadratic(eta, q, etad, qd))
        return q, qd, qdd, it


def group_index(EM: EnrichedModel) -> dict:
    """{group name: indices into z} of the coordinate groups (GROUPS)."""
    return {g: np.flatnonzero(EM.kind == k) for g, k in GROUPS.items()}


def relax_inplane(EM, pres_row, z, zd, zdd, tol=1e-9, max_iter=30):
    """z with the in-plane coordinates (u, v) re-solved from their own rows of the residual (the rest of the
    state held): Newton with a finite-difference Jacobian of those rows (refreshed when the updates contract by
    less than 4x). Returns (z, InstantForces there, iterations)."""
    ip = np.flatnonzero((EM.kind == K_U) | (EM.kind == K_V))
    z = np.array(z, float)
    sc = EM.scale[ip]
    f = instant_forces(EM, pres_row, z, zd, zdd)

    def jacobian():
        J = np.empty((ip.size, ip.size))
        for j, i in enumerate(ip):
            e = 1e-6 * sc[j] * 1e-2
            zp, zm = z.copy(), z.copy()
            zp[i] += e
            zm[i] -= e
            J[:, j] = (instant_forces(EM, pres_row, zp, zd, zdd).residual[ip]
                       - instant_forces(EM, pres_row, zm, zd, zdd).residual[ip]) / (2.0 * e)
        return J

    J = jacobian()
    prev = math.inf
    for it in range(1, max_iter + 1):
        dz = -np.linalg.solve(J, f.residual[ip])
        z[ip] += dz
        f = instant_forces(EM, pres_row, z, zd, zdd)
        step = np.max(np.abs(dz) / sc)
        if step < tol:
            return z, f, it
        if step > 0.25 * prev:
            J = jacobian()
        prev = step
    raise RuntimeError(f"relax_inplane: no convergence in {max_iter} iterations (last update {step:.3e})")


def plate_generalised(model, pts_fn, Q, Qd, Qdd, R_A, z):
    """The plate's strip loads as generalised forces on the enriched coordinates at the fitted state z: the
    virtual work of each load part's point force (reference.plate_strips.StripLoads, the plate's own) on the
    field's virtual displacements (dr/deta, dr/dq) at its material point. Also the total force (A components)."""
    F, d, ey, _ = model.strips.loads(Q, Qd, Qdd)
    forces, xs, zs = model.strips.point_forces(F, d, ey)
    f_A = forces @ R_A
    pts = pts_fn(xs, zs / model.case.wing.chord)
    J, e_psi = pts.jacobian(z[0], z[1:])
    return np.concatenate([[np.sum(f_A * e_psi)], np.einsum("pi,pik->k", f_A, J)]), f_A.sum(axis=0)


def analyse_plate(model, st, EM, steps=None, quiet=False) -> dict:
    """Projection, loads and residuals at every recorded step of the plate's analysed cycle (module docstring).
    Returns per-step arrays."""
    case = EM.case
    pm, fld = model.pmap, EM.field
    mu = case.wing.areal_density
    x, zeta, w = plate_fit_points(pm)
    W = pm.matrix(x, zeta * pm.c)
    pts = FieldPoints(fld, x, zeta)
    proj = Projection(pts, w)
    xc, zc = np.meshgrid(CHECK_STATIONS * pm.R, -CHECK_CHORD, indexing="ij")
    chk = FieldPoints(fld, xc.ravel(), zc.ravel())
    Wc = pm.matrix(xc.ravel(), zc.ravel() * pm.c)
    cache = {}

    def pts_fn(xs, zs):  # FieldPoints at the load points (they move with the centres of pressure)
        key = (xs.tobytes(), zs.tobytes())
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = FieldPoints(fld, xs, zs)
        return cache[key]

    t = st["t"]
    pres = prescribed_motion(case, t)
    n, nz = t.size, EM.nz
    steps = range(n) if steps is None else steps
    out = {k: np.zeros((n, nz)) for k in ("z", "zd", "zdd", "R", "G", "K", "A", "Ap", "Gp", "R_relaxed",
                                          "K_relaxed", "A_relaxed", "G_relaxed", "z_relaxed")}
    for k in ("lift", "drag", "power_aero", "lift_relaxed", "power_aero_relaxed", "plate_lift_check",
              "fit_evals", "relax_iter"):
        out[k] = np.zeros(n)
    nst = CHECK_STATIONS.size
    out["misfit"] = np.zeros((n, nst))  # max over the chord, / c
    out["misfit_relaxed"] = np.zeros((n, nst))
    out["secant_fit"], out["secant_plate"] = np.zeros((n, nst)), np.zeros((n, nst))
    out["camber_fit"], out["camber_plate"] = np.zeros((n, nst)), np.zeros((n, nst))
    out["vel_misfit_rms"], out["acc_misfit_rms"] = np.zeros(n), np.zeros(n)
    q = None
    t0 = time.perf_counter()
    if True:
        for k in steps:
            Q, Qd, Qdd = st["Q"][k], st["Q_t"][k], st["Q_tt"][k]
            P, V, A = frame_a_motion(W @ Q, W @ Qd, W @ Qdd, pres[k])
            eta, etad, etadd = st["frame"][k, 2], st["frame_t"][k, 2], st["frame_tt"][k, 2]
            q, qd, qdd, nfev = proj.fit(P, V, A, eta, etad, etadd, q)
            z, zd, zdd = (np.concatenate([[a], b]) for a, b in ((eta, q), (etad, qd), (etadd, qdd)))
            out["z"][k], out["zd"][k], out["zdd"][k], out["fit_evals"][k] = z, zd, zdd, nfev
            rms = lambda e, X: math.sqrt(np.sum(w * np.sum(e**2, axis=1)) / np.sum(w * np.sum(X**2, axis=1)))  # noqa
            out["vel_misfit_rms"][k] = rms(pts.velocities(eta, q, etad, qd) - V, V)
            out["acc_misfit_rms"][k] = rms(pts.accelerations(eta, q, etad, qd, etadd, qdd) - A, A)
            # misfit, secant angle and camber at the check grid
            R_A = sweep_heave_frame(*(float(pres[k, i]) for i in (0, 1, 3, 4, 6, 7)))[0]
            Pc = ((Wc @ Q) @ R_A).reshape(nst, -1, 3)
            Fc = chk.positions(eta, q).reshape(nst, -1, 3)
            out["misfit"][k] = np.max(np.linalg.norm(Fc - Pc, axis=2), axis=1) / pm.c
            for lbl, Y in (("fit", Fc), ("plate", Pc)):
                sec, cam = chord_geometry(Y, pm.c)
                out[f"secant_{lbl}"][k], out[f"camber_{lbl}"][k] = (sec - eta + math.pi) % (2 * math.pi) - math.pi, cam
            # the enriched model's equations at the projected state, and the plate's loads and inertia on the
            # same virtual displacements
            f = instant_forces(EM, pres[k], z, zd, zdd)
            out["R"][k], out["G"][k], out["K"][k], out["A"][k] = f.residual, f.inertial, f.elastic, f.aero
            out["lift"][k], out["drag"][k], out["power_aero"][k] = f.lift, f.drag, f.power_aero
            Ap, Ftot = plate_generalised(model, pts_fn, Q, Qd, Qdd, R_A, z)
            out["Ap"][k] = Ap
            out["plate_lift_check"][k] = (R_A @ Ftot)[2]
            J, e_psi = pts.jacobian(eta, q)
            a_abs = (W @ Qdd) @ R_A  # absolute accelerations, A components
            aw = a_abs * (mu * w)[:, None]
            out["Gp"][k] = np.concatenate([[np.sum(aw * e_psi)], np.einsum("pi,pik->k", aw, J)])
            # the in-plane coordinates re-solved from their rows
            zr, fr_, it = relax_inplane(EM, pres[k], z, zd, zdd)
            out["z_relaxed"][k], out["relax_iter"][k] = zr, it
            out["R_relaxed"][k], out["G_relaxed"][k] = fr_.residual, fr_.inertial
            out["K_relaxed"][k], out["A_relaxed"][k] = fr_.elastic, fr_.aero
            out["lift_relaxed"][k], out["power_aero_relaxed"][k] = fr_.lift, fr_.power_aero
            Fr = chk.positions(zr[0], zr[1:]).reshape(nst, -1, 3)
            out["misfit_relaxed"][k] = np.max(np.linalg.norm(Fr - Pc, axis=2), axis=1) / pm.c
            if not quiet and (k % 50 == 0 or k == n - 1):
                progress(f"  step {k}/{n - 1}: misfit max {100 * out['misfit'][k].max():.2f} % c, lift plate "
                         f"{1e3 * st['lift'][k]:+.3f} / enriched on its shape {1e3 * f.lift:+.3f} mN "
                         f"({time.perf_counter() - t0:.0f} s)", quiet)
    return out


def chord_geometry(Y, c):
    """Chord-line angle of the LE-TE secant [rad] (about the LE, frame A; as reference.dynamic measures the tip
    twist) and the camber (largest distance of the chord from the secant / c) at each station of the points Y
    (stations, chord points from LE to TE, 3)."""
    d = Y[:, 0] - Y[:, -1]  # TE -> LE
    sec = np.arctan2(-d[:, 1], d[:, 2])
    s = d[:, 1:] / np.linalg.norm(d[:, 1:], axis=1)[:, None]
    rel = Y[:, :, 1:] - Y[:, -1:, 1:]
    cam = np.max(np.abs(s[:, None, 0] * rel[:, :, 1] - s[:, None, 1] * rel[:, :, 0]), axis=1) / c
    return sec, cam
