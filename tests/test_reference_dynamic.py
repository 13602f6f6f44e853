"""Tests of the reference's dynamic flapping model (reference.dynamic) and its CLI.

CI runs coarse meshes and short runs; longer checks are marked slow.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from reference.dynamic import LOAD_COUPLINGS, DynamicModel, DynamicSettings, parse_mesh, simulate_reference
from reference.plate import MeshParams
from rom.aero import strip_loads
from rom.cases import fig4_case
from rom.kinematics import chord_kinematics, rot_x, sweep_heave_frame
from rom.params import Case, FluidParams, ModelParams, ParameterError, SolverSettings, WingParams
from rom.simulation import simulate


def _model(mesh="4x2", strips=12, **wing):
    case = Case(wing=WingParams(**wing), solver=SolverSettings(strips=strips, steps_per_cycle=50, cycles=1))
    return DynamicModel(case, DynamicSettings.with_mesh(mesh))


def _rigid_state(model, phi, theta, eta, rates, accels):
    """Nodal coordinates, velocities, accelerations of the undeformed plate turned rigidly by R_A R_x(eta)."""
    phid, thetad, etad = rates
    phidd, thetadd, etadd = accels
    R_A, Om_A, Omd_A, _ = sweep_heave_frame(phi, theta, phid, thetad, phidd, thetadd)
    R = R_A @ rot_x(eta)
    om = R_A @ (Om_A + np.array([etad, 0.0, 0.0]))
    om_A = R_A @ Om_A
    al = R_A @ (Omd_A + np.array([etadd, 0.0, 0.0])) + etad * np.cross(om_A, R_A[:, 0])
    Q0 = model.q_ref.reshape(-1, 3)
    Q = Q0 @ R.T
    Qd = np.cross(om, Q)
    Qdd = np.cross(al, Q) + np.cross(om, np.cross(om, Q))
    return Q, Qd, Qdd, (R_A, Om_A, Omd_A)


def test_plate_map_reproduces_exudyn_positions_on_a_deformed_plate():
    """The vectorised shape functions give Exudyn's own mid-surface positions (Plate.position), to roundoff."""
    import exudyn as exu

    m = _model("3x2")
    rng = np.random.default_rng(3)
    for n in m.plate_nodes:
        m.mbs.SetNodeParameter(n, "initialCoordinates", (1e-3 * rng.standard_normal(9)).tolist())
    m.mbs.Assemble()
    Q = (np.array([m.mbs.GetNodeParameter(n, "initialCoordinates") for n in m.plate_nodes]) + m.q_ref).reshape(-1, 3)
    pts = [(0.0, 0.0), (0.013, -0.0031), (0.05, -0.02), (0.0333, -0.01), (0.049, 0.0)]
    W = m.pmap.dense([p[0] for p in pts], [p[1] for p in pts])
    for k, (x, z0) in enumerate(pts):
        ref = m.plate.position(x, z0, configuration=exu.ConfigurationType.Initial)
        assert np.allclose(W[k] @ Q, ref, rtol=0, atol=1e-14), (x, z0)


@pytest.mark.parametrize("motion", [
    # phi, theta, eta, (rates), (accelerations): a general instant, and one with the flow from the TE (v_z < 0)
    (0.3, 0.2, 0.5, (120.0, -30.0, 40.0), (-2e4, 5e3, 3e4)),
    (-0.7, 0.0, 2.4, (-150.0, 0.0, -80.0), (1e4, 0.0, -5e4)),
])
def test_strip_loads_on_the_plate_integrate_to_roms_force_and_moment(motion):
    """Same rigid motion in, same loads out (tests the kinematics mapping and the load application).

    For the plate turned rigidly by R_A R_x(eta), the work-consistent generalised forces must sum (over the
    position coordinates) to rom's total strip force, and their virtual work in a rigid rotation about the LE
    axis must equal rom's moment about the LE, c sum_k F_k d_k per unit span (Eq. 27-28). Both use the same
    strip centres and widths; the only approximation is the directional difference of the angular acceleration
    (relative error ~ (omega 1e-6 T)^2 ~ 1e-12), so the tolerance is 1e-9 relative.
    """
    phi, theta, eta, rates, accels = motion
    m = _model(strips=12)
    Q, Qd, Qdd, (R_A, Om_A, Omd_A) = _rigid_state(m, phi, theta, eta, rates, accels)
    Qg, Ftot, st = m.strips.generalised(Q, Qd, Qdd)
    # rom: chord kinematics of each strip (Eq. 6-9) and strip_loads
    w, s = m.case.wing, m.case.solver
    xs = (np.arange(s.strips) + 0.5) * w.span / s.strips
    kin = [chord_kinematics(Om_A, Omd_A, eta, rates[2], accels[2], x) for x in xs]
    F, d = strip_loads(*[np.array([k[i] for k in kin]) for i in range(4)], w.chord, w.aspect_ratio,
                       m.case.fluid.density)
    R = R_A @ rot_x(eta)
    F_rom = (F.sum(axis=1) * w.span / s.strips).sum() * R[:, 1]
    M_rom = (w.chord * (F * d).sum(axis=1) * w.span / s.strips).sum()
    # the plate's strip kinematics equal rom's
    for i, name in enumerate(("v_e", "omega_e", "a_e", "alpha_e")):
        ref = np.array([k[i] for k in kin])
        assert np.allclose(getattr(st, name), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max()), name
    Qn = Qg.reshape(-1, 3, 3)  # node, (r, r_x, r_s), xyz
    F_plate = Qn[:, 0, :].sum(axis=0)
    assert np.allclose(F_plate, Ftot, rtol=1e-12, atol=1e-15)
    assert np.allclose(F_plate, F_rom, rtol=1e-9, atol=1e-9 * np.abs(F_rom).max())
    Qpos = Q.reshape(-1, 3, 3)
    moment = sum(np.cross(Qpos[:, a, :], Qn[:, a, :]).sum(axis=0) for a in range(3))
    M_plate = moment @ R_A[:, 0]
    assert M_plate == pytest.approx(M_rom, rel=1e-9)


def test_added_mass_split_reproduces_the_full_loads():
    """split() = (loads at zero acceleration) and the added-mass matrix: their sum must be the full loads.

    Q_rest - M_a q'' must equal generalised(q, q', q'') for any accelerations q'' (the acceleration parts of
    the loads are linear in q''); checked for a rigid state with random extra nodal accelerations. Tolerance:
    roundoff of sums of ~1e3 terms and the alpha difference, 1e-9 relative.
    """
    m = _model(strips=10)
    Q, Qd, Qdd, _ = _rigid_state(m, 0.4, 0.1, 0.3, (100.0, 10.0, 50.0), (1e4, 1e3, 2e4))
    Qdd = Qdd + 1e3 * np.random.default_rng(5).standard_normal(Qdd.shape)
    Q_rest, rows, cols, Mb = m.strips.split(Q, Qd)
    fr = (3 * rows[:, None] + np.arange(3)).ravel()
    fc = (3 * cols[:, None] + np.arange(3)).ravel()
    full = Q_rest.ravel().copy()
    full[fr] -= Mb @ Qdd.ravel()[fc]
    ref = m.strips.generalised(Q, Qd, Qdd)[0].ravel()
    assert np.allclose(full, ref, rtol=0, atol=1e-9 * np.abs(ref).max())



def _deformed_moving_state(model, seed):
    """A rigidly turned state (as _rigid_state) with random nodal perturbations of coordinates, velocities and
    accelerations: a deformed, moving plate whose strip frames have no zero components."""
    Q, Qd, Qdd, _ = _rigid_state(model, 0.4, 0.1, 0.3, (100.0, 10.0, 50.0), (1e4, 1e3, 2e4))
    rng = np.random.default_rng(seed)
    return (Q + 1e-3 * rng.standard_normal(Q.shape), Qd + 0.1 * rng.standard_normal(Q.shape),
            Qdd + 1e3 * rng.standard_normal(Q.shape))


def test_sparse_added_mass_is_the_dense_block():
    """split_sparse (the compiled kernel the pre-step uses) gives the entries of split's dense added-mass
    block at added_mass_triplets, and the block is exactly zero outside that pattern (the pattern is structural).
    Same products summed in another order: 1e-13 of the largest entry."""
    m = _model(mesh="8x4", strips=20)
    Q, Qd, _ = _deformed_moving_state(m, 3)
    Q_rest, rows, cols, Mb = m.strips.split(Q, Qd)
    fr = (3 * rows[:, None] + np.arange(3)).ravel()
    fc = (3 * cols[:, None] + np.arange(3)).ravel()
    dense = np.zeros((m.nq, m.nq))
    dense[np.ix_(fr, fc)] = Mb
    tr, tc = m.strips.added_mass_triplets()
    values = np.full(tr.size, np.nan)
    Q_rest_sparse = m.strips.split_sparse(Q, Qd, values)
    assert np.array_equal(Q_rest_sparse, Q_rest)
    assert len(set(zip(tr.tolist(), tc.tolist()))) == tr.size  # no entry twice
    sparse = np.zeros((m.nq, m.nq))
    sparse[tr.astype(int), tc.astype(int)] = values
    outside = np.ones_like(dense, bool)
    outside[tr.astype(int), tc.astype(int)] = False
    assert np.all(dense[outside] == 0.0)
    assert np.allclose(sparse, dense, rtol=0, atol=1e-13 * np.abs(dense).max())


@pytest.mark.parametrize("seed", [3, 4])
def test_compiled_rest_forces_are_the_split_force_vector(seed):
    """rest_forces (the compiled kernel Exudyn's force function calls at every Newton residual) is split's Q_rest
    (the numpy path over all chord lines) on a deformed, moving plate, both coupling-part lines visited (a state
    with positive and negative v_ze over the strips). Same arithmetic in another order, but alpha_xe is a
    directional difference (step 1e-6 T) that amplifies round-off by ~1/(omega 1e-6 T): 1e-10 of the largest."""
    m = _model(mesh="8x4", strips=20)
    Q, Qd, _ = _deformed_moving_state(m, seed)
    Qd = Qd + 3.0 * np.random.default_rng(seed).standard_normal(Qd.shape)  # flow from the LE and from the TE
    ref = m.strips.split(Q, Qd)[0]
    vz = m.strips.loads(Q, Qd, None)[3].v_e[:, 2]
    assert (vz > 0).any() and (vz < 0).any()
    got = m.strips.rest_forces(Q, Qd)
    assert np.abs(ref).max() > 0
    assert np.allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_added_mass_alone_is_split_sparse():
    """added_mass_values (the implicit coupling's pre-step: frames and unit-rate columns by a compiled kernel, no
    force vector) gives split_sparse's added-mass entries on a deformed, moving plate. The same products, the
    frames from the same kernel: 1e-13 of the largest entry (round-off of the sums)."""
    m = _model(mesh="8x4", strips=20)
    Q, Qd, _ = _deformed_moving_state(m, 5)
    n = m.strips.added_mass_triplets()[0].size
    ref, got = np.zeros(n), np.full(n, np.nan)
    m.strips.split_sparse(Q, Qd, ref)
    m.strips.added_mass_values(Q, got)
    assert np.abs(ref).max() > 0
    assert np.allclose(got, ref, rtol=0, atol=1e-13 * np.abs(ref).max())


def test_compiled_recorded_loads_are_forces_many():
    """forces_many_compiled (the recorded lift, drag and aerodynamic power of every step) is forces_many (the
    vectorised numpy path) on deformed, moving, accelerating states, both coupling-part lines visited. Same
    arithmetic in another order; alpha_xe's directional difference (step 1e-6 T) amplifies round-off by
    ~1/(omega 1e-6 T): 1e-10 of the largest."""
    m = _model(mesh="8x4", strips=20)
    states = [_deformed_moving_state(m, seed) for seed in (3, 4, 6)]
    Q, Qd, Qdd = (np.array(x) for x in zip(*states))
    Qd = Qd + 3.0 * np.random.default_rng(7).standard_normal(Qd.shape)  # flow from the LE and from the TE
    F_ref, P_ref = m.strips.forces_many(Q, Qd, Qdd)
    F, P = m.strips.forces_many_compiled(Q, Qd, Qdd)
    assert np.abs(F_ref).max() > 0 and np.abs(P_ref).max() > 0
    assert np.allclose(F, F_ref, rtol=0, atol=1e-10 * np.abs(F_ref).max())
    assert np.allclose(P, P_ref, rtol=0, atol=1e-10 * np.abs(P_ref).max())


def test_plate_attachment_is_the_node_constraints():
    """The attachment's single constraint (PlateAttachment, the one Exudyn calls) is the root and LE node
    constraints one after the other: each node's equations and Jacobian in its own rows, its own 9 columns and the
    root angles' 3, zeros elsewhere, and the velocity-level form J q'. The same kernel per node: equal to the last
    bit. Its marker's carrier object holds exactly the constrained nodes, in the constraints' order."""
    m = _model(mesh="4x2")
    att = m.attachment
    nodes = [int(n) for (i, j), n in np.ndenumerate(m.plate.nodes) if i == 0 or j == 0]
    assert [int(n) for n in m.mbs.GetObject(m.oCarrier)["nodeNumbers"]] == nodes
    rng = np.random.default_rng(11)
    q, q_t = rng.standard_normal(att.n_q), rng.standard_normal(att.n_q)
    g = np.array(att.constraint(None, 0.0, 0, list(q), list(q_t), False))
    J = np.array(att.jacobian(None, 0.0, 0, list(q), list(q_t), False))
    assert J.shape == (att.n, 3 + 9 * len(nodes))
    J_ref, g_ref = np.zeros_like(J), []
    row = 0
    for k, con in m._constraints:
        qn = np.concatenate([q[:3], q[3 + 9 * k:12 + 9 * k]])
        g_ref.append(con.constraint(None, 0.0, 0, list(qn), list(qn), False))
        Jn = con.jacobian(None, 0.0, 0, list(qn), list(qn), False)
        J_ref[row:row + con.n, :3] = Jn[:, :3]
        J_ref[row:row + con.n, 3 + 9 * k:12 + 9 * k] = Jn[:, 3:]
        row += con.n
    assert row == att.n
    assert np.array_equal(g, np.concatenate(g_ref))
    assert np.array_equal(J, J_ref)
    assert np.array_equal(att.constraint(None, 0.0, 0, list(q), list(q_t), True), J_ref @ q_t)


def test_recorded_power_is_the_generalised_forces_power():
    """forces_many (the loads recorded after the run, with the compiled point-power kernel) against generalised()
    state by state: total force and -Q_aero . q' of each state. Roundoff of sums over ~300 load points: 1e-11."""
    m = _model(mesh="8x4", strips=20)
    states = [_deformed_moving_state(m, k) for k in range(4)]
    Q, Qd, Qdd = (np.array([s[i] for s in states]) for i in range(3))
    F, P = m.strips.forces_many(Q, Qd, Qdd)
    for k in range(len(states)):
        Qg, Fk, _ = m.strips.generalised(Q[k], Qd[k], Qdd[k])
        assert np.allclose(F[k], Fk, rtol=0, atol=1e-11 * np.abs(Fk).max())
        p = -(Qg * Qd[k]).sum()
        assert abs(P[k] - p) <= 1e-11 * abs(p)

def _rigid_limit_cases(spc, cycles, mesh):
    case = dataclasses.replace(fig4_case(1e10), solver=SolverSettings(steps_per_cycle=spc, cycles=cycles))
    ref = simulate_reference(case, mesh)
    rom = simulate(dataclasses.replace(case, model=ModelParams(rigid=True)))
    return ref, rom


def test_stiff_plate_matches_rom_rigid_wing_coarse():
    """A very stiff plate (E = 1e10 Pa, tip twist < 0.1 deg) under the same loads flaps like rom's rigid wing.

    4x2 mesh, 100 steps per cycle, 2 cycles (cheap). Root pitch amplitude and mean lift of the last cycle
    within 3 %: the reference applies the loads of the state at the start of each step (one step lag, h = T/100:
    a 3.6 deg phase lag of the loads) and integrates with generalised-alpha (rho = 0.8, numerically damped)
    where rom uses the trapezoidal rule; at 500 steps per cycle on 8x4 the two agree to 0.15 % (slow test).
    """
    ref, rom = _rigid_limit_cases(100, 2, "4x2")
    mr, mo = ref.metrics(), rom.metrics()
    assert math.degrees(mr.twist_amplitude) < 0.1
    assert mr.pitch_amplitude == pytest.approx(mo.pitch_amplitude, rel=0.03)
    assert mr.lift_mean_N == pytest.approx(mo.lift_mean_N, rel=0.03)
    # same sign conventions: positive mean lift, drive power positive on average
    assert mr.lift_mean_N > 0 and mr.power_kers_W > 0


@pytest.mark.slow
def test_stiff_plate_matches_rom_rigid_wing_fine():
    """8x4, 500 steps per cycle, 3 cycles: pitch, lift and KERS / non-KERS power within 0.5 % of rom's rigid wing.

    Residual differences: the plate's discretisation and generalised-alpha's damping (and, with the lagged loads
    of --lagged-loads, their one-step lag: measured 0.13 % (pitch), 0.05 % (lift), 0.1-0.15 % (powers); with the
    implicit loads twistwing validate's rigid row is within 0.05 %).
    """
    ref, rom = _rigid_limit_cases(500, 3, "8x4")
    mr, mo = ref.metrics(), rom.metrics()
    for name in ("pitch_amplitude", "lift_mean_N", "power_kers_W", "power_nonkers_W"):
        assert getattr(mr, name) == pytest.approx(getattr(mo, name), rel=5e-3), name


def test_stiff_plate_with_heave_matches_rom_rigid_wing():
    """Sweep and heave (15 deg at twice the flapping frequency): mean lift, KERS power and the heave torque of a
    stiff plate agree with rom's rigid wing.

    2x1 mesh, 200 steps per cycle, 2 cycles. Mean lift within 1 % and KERS power and the heave drive torque (rms)
    within 4 % (measured 0.03 %, 1.8 % and 1.8 % with the lagged loads): generalised-alpha's damping at
    h = T/200; the heave enters both through the prescribed frame only, so a sign or axis error would show as a
    factor. (At 100 steps per cycle this case does not converge: the lagged loads are too coarse.)
    """
    case = fig4_case(1e10)
    case = dataclasses.replace(
        case, kinematics=dataclasses.replace(case.kinematics, heave_amplitude=math.radians(15.0), heave_phase=0.7),
        solver=SolverSettings(steps_per_cycle=200, cycles=2))
    ref = simulate_reference(case, "2x1")
    rom = simulate(dataclasses.replace(case, model=ModelParams(rigid=True)))
    mr, mo = ref.metrics(), rom.metrics()
    assert mr.lift_mean_N == pytest.approx(mo.lift_mean_N, rel=0.01)
    assert mr.power_kers_W == pytest.approx(mo.power_kers_W, rel=0.04)
    sl = ref.analysed
    rms = lambda x: float(np.sqrt(np.mean(x[sl] ** 2)))  # noqa: E731
    assert rms(ref.torque_heave) == pytest.approx(rms(rom.torque_heave), rel=0.04)


def test_vacuum_stiff_plate_pitch_follows_roms_rigid_wing():
    """In vacuum only inertia and the root spring act: the pitch history matches rom's rigid wing.

    2x1 mesh, 100 steps, one cycle: pitch within 1.5 deg of rom at every sample (measured 0.5 deg; the
    difference is generalised-alpha's damping against the trapezoidal rule at h = T/100), and the drive power
    at each sample within 10 % of the largest (the start kicks the plate's membrane modes).
    """
    case = dataclasses.replace(fig4_case(1e10), fluid=FluidParams(0.0),
                               solver=SolverSettings(steps_per_cycle=100, cycles=1))
    ref = simulate_reference(case, "2x1")
    rom = simulate(dataclasses.replace(case, model=ModelParams(rigid=True)))
    assert np.max(np.abs(ref.pitch - rom.pitch)) < math.radians(1.5)
    scale = np.abs(rom.power_total).max()
    assert np.max(np.abs(ref.power_total - rom.power_total)[10:]) < 0.1 * scale
    assert np.all(ref.lift == 0.0)


# --------------------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", ["8x", "x4", "8*4", "0x4", "8x0", "eight", "", 8, None, (8,), (8, 4, 2), (8.5, 4)])
def test_bad_mesh_refused(bad):
    with pytest.raises(ParameterError, match="mesh|MeshParams"):
        DynamicSettings.with_mesh(bad) if not isinstance(bad, tuple) else parse_mesh(bad)


def test_parse_mesh_accepts_forms():
    assert parse_mesh("8x4") == MeshParams(8, 4)
    assert parse_mesh(" 16X8 ") == MeshParams(16, 8)
    assert parse_mesh((3, 2)) == MeshParams(3, 2)


@pytest.mark.parametrize("kw, name", [
    (dict(spectral_radius=1.5), "spectral_radius"),
    (dict(spectral_radius=float("nan")), "spectral_radius"),
    (dict(load_coupling="explicit"), "load_coupling"),
    (dict(frame_inertia_ratio=0.0), "frame_inertia_ratio"),
    (dict(newton_max_iterations=0), "newton_max_iterations"),
    (dict(mesh="8x4"), "mesh"),
])
def test_bad_settings_refused(kw, name):
    with pytest.raises(ParameterError, match=name):
        DynamicSettings(**kw)


def test_bad_case_refused():
    with pytest.raises(ParameterError, match="case"):
        simulate_reference("paper", "2x1")
    case = Case(model=ModelParams(prescribed_pitch=lambda t: (np.zeros_like(t),) * 3))
    with pytest.raises(ParameterError, match="prescribed"):
        simulate_reference(case, "2x1")
    periodic = Case(solver=SolverSettings(steady="periodic"))
    with pytest.raises(ParameterError, match="steady must be 'transient'"):
        simulate_reference(periodic, "2x1")


def test_cli_refuses_bad_mesh_and_rigid(capsys):
    from rom.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["reference", "simulate", "--mesh", "8by4", "--cycles", "1"])
    assert exc.value.code == 2
    assert "mesh" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["reference", "simulate", "--rigid", "--cycles", "1"])
    assert exc.value.code == 2
    assert "rigid" in capsys.readouterr().err


def test_cli_writes_roms_json_keys(tmp_path):
    """`twistwing reference simulate` writes the same JSON keys as `twistwing simulate` (plus its settings)."""
    import json

    from rom.cli import main

    out_ref, out_rom = tmp_path / "ref.json", tmp_path / "rom.json"
    common = ["--cycles", "1", "--steps-per-cycle", "40", "--strips", "8", "--young-modulus", "1e9"]
    assert main(["reference", "simulate", "--mesh", "2x1", "--json", str(out_ref), *common]) == 0
    assert main(["simulate", "--json", str(out_rom), *common]) == 0
    ref, rom = json.loads(out_ref.read_text()), json.loads(out_rom.read_text())
    assert set(rom) <= set(ref)
    assert ref["model"] == "reference-2x1"
    assert ref["lift_mean_N"] > 0
    assert ref["reference_settings"]["load_coupling"] == "implicit"
    out_lag = tmp_path / "lag.json"
    assert main(["reference", "simulate", "--mesh", "2x1", "--lagged-loads", "--json", str(out_lag), *common]) == 0
    lag = json.loads(out_lag.read_text())
    assert lag["reference_settings"]["load_coupling"] == "lagged"
    assert lag["lift_mean_N"] != ref["lift_mean_N"]  # the flag reaches the model (one step of lag moves the lift)


@pytest.mark.slow
def test_default_newton_tolerance_moves_no_metric_by_1e4():
    """The default Newton relative tolerance (E <= 3e8 Pa: 3e-5 with the implicit loads, whose load part Newton
    converges linearly; 1e-4 with the lagged ones) against 1e-6: a soft wing (E = 1e6 Pa, 200 steps per cycle,
    2 cycles), implicit loads. Every cycle metric within 1e-4
    (amplitudes, lift and the KERS, non-KERS and aerodynamic powers relative to themselves; the means that nearly
    vanish over a cycle, drag and inertial / elastic power, against the lift or the KERS power). Measured on 8x4:
    at 3e-5 1.3e-5 (at 1e-4 1.2e-4, in the twist amplitude); on the 4x2 mesh run here (8x4 takes 50 s of
    the suite) 1.1e-5 at 3e-5 and 7.4e-5 at 1e-4. bench/bench_reference_tolerance.py gives the table at the
    paper's resolution for the Fig. 4 wings."""
    case = dataclasses.replace(fig4_case(1e6), solver=SolverSettings(steps_per_cycle=200, cycles=2))
    assert DynamicSettings().tolerance_for(case) == 3e-5
    assert DynamicSettings(load_coupling="lagged").tolerance_for(case) == 1e-4
    old, new = (simulate_reference(case, settings=DynamicSettings.with_mesh("4x2", newton_relative_tolerance=tol))
                .metrics() for tol in (1e-6, None))
    relative = ("lift_mean_N", "power_kers_W", "power_nonkers_W", "power_aero_W", "pitch_amplitude",
                "twist_amplitude", "tip_pitch_amplitude", "lift_first_half_N", "lift_second_half_N")
    for f in dataclasses.fields(old):
        o, n = getattr(old, f.name), getattr(new, f.name)
        if o is None:  # periodicity_residual: periodic rom runs only
            assert n is None
            continue
        scale = abs(o) if f.name in relative else abs(old.lift_mean_N if f.name == "drag_mean_N" else old.power_kers_W)
        assert abs(n - o) <= 1e-4 * scale, f.name


# recorded from commit 74a368d on 8x4, 200 steps per cycle, 2 cycles, lagged loads, with the lagged loads' default
# settings (Newton tolerance 1e-4 at E = 1e6, 1e-6 and a Jacobian every step at E = 1e10)
_PINNED_74a368d = {
    1e6: dict(lift_mean_N=0.013807107955021687, power_kers_W=0.06654632781630888, power_nonkers_W=0.06741654330162705,
              pitch_amplitude=0.9890234063442797, twist_amplitude=0.6835703909311297,
              tip_pitch_amplitude=1.4597943700511622),
    1e10: dict(lift_mean_N=0.016303733704545006, power_kers_W=0.09920716382196176,
               power_nonkers_W=0.10413394064500307, pitch_amplitude=1.1696540338708197,
               twist_amplitude=0.0006279389129248969, tip_pitch_amplitude=1.1702708472217858),
}


@pytest.mark.slow
@pytest.mark.parametrize("E", sorted(_PINNED_74a368d))
def test_speed_work_keeps_the_metrics(E):
    """Metrics of a soft and the rigid-limit plate (lagged loads) against values pinned from commit 74a368d, a
    reference without the mass matrix once per step, the sparse added-mass kernel, Eigen's reused pattern, the
    constraint kernel once per q and the compiled recorded power: these compute the same model. Only the order
    of floating-point sums differs (measured 2e-13 at the paper's resolution, bench/bench_reference_speed.py), so
    1e-8 relative: far above round-off, far below the 1e-4 metric tolerance and below what a Newton iteration more
    or less would move at tolerance 1e-4 (~1e-5)."""
    case = dataclasses.replace(fig4_case(E), solver=SolverSettings(steps_per_cycle=200, cycles=2))
    m = simulate_reference(case, settings=DynamicSettings.with_mesh("8x4", load_coupling="lagged")).metrics()
    for name, pinned in _PINNED_74a368d[E].items():
        assert getattr(m, name) == pytest.approx(pinned, rel=1e-8), name


# recorded from commit f3b19db (its code extracted with git archive) on 8x4, 200 steps per cycle, 2 cycles, implicit
# loads, the default settings (Newton tolerance 3e-5 at E = 1e6; 1e-6 and a Jacobian every step at E = 1e10)
_PINNED_f3b19db = {
    1e6: dict(lift_mean_N=0.013524997061562209, power_kers_W=0.0660105590471772, power_nonkers_W=0.06684941418555757,
              pitch_amplitude=0.9843452116470396, twist_amplitude=0.6746089705505742,
              tip_pitch_amplitude=1.4609987174586467),
    1e10: dict(lift_mean_N=0.016374481942423687, power_kers_W=0.09945015075249806,
               power_nonkers_W=0.10449936363699056, pitch_amplitude=1.174133834997211,
               twist_amplitude=0.0006347460504203539, tip_pitch_amplitude=1.1747565406489888),
}


@pytest.mark.slow
@pytest.mark.parametrize("E", sorted(_PINNED_f3b19db))
def test_implicit_loads_speed_work_keeps_the_metrics(E):
    """Metrics of a soft and the rigid-limit plate (implicit loads, the default) against values pinned from commit
    f3b19db, a reference with one user-function constraint per attachment node, the added mass computed with the
    force vector in the pre-step, every chord line's alpha in the force function and the numpy recorded loads:
    these compute the same model, Newton iteration for Newton iteration. Only the order of floating-point sums
    differs (measured 1e-13 here, 1.6e-13 at the paper's resolution, bench/bench_reference_dynamic.py --ref), so
    1e-9 relative: far above round-off, below what one Newton iteration more or less moves at the tolerance 3e-5
    (~1e-6: the metrics of f3b19db at 3e-5 and at 1e-7 differ by 2e-6 on the E = 1e7 wing)."""
    case = dataclasses.replace(fig4_case(E), solver=SolverSettings(steps_per_cycle=200, cycles=2))
    m = simulate_reference(case, settings=DynamicSettings.with_mesh("8x4")).metrics()
    for name, pinned in _PINNED_f3b19db[E].items():
        assert getattr(m, name) == pytest.approx(pinned, rel=1e-9), name


@pytest.mark.slow
def test_implicit_load_coupling_is_second_order_in_the_step():
    """The implicit load coupling (the default) keeps the integrator's second order; the lagged one is first order
    (reference.dynamic's docstring). The soft wing (E = 1e6 Pa, 4x2, 2 cycles) at 250 and 500 steps per cycle.
    Lagged, halving the step moves the mean lift by 0.77 % (and 0.41 % at the next halving: first order); implicit
    by 0.008 % (then 0.0025 %). Asserted: the lag is visible (> 0.2 %), and the implicit change is at most a tenth
    of it. The tip-twist amplitude has step errors of the integrator's own beside the lag's (implicit: 0.15 %, then
    0.054 %; lagged 0.56 %, 0.27 %): at most half. And the couplings agree at 500 steps within 1.5 times the lagged
    one's change (a first-order error at h/2 is about the change from h to h/2)."""
    runs = {}
    for coupling in LOAD_COUPLINGS:
        for spc in (250, 500):
            case = dataclasses.replace(fig4_case(1e6), solver=SolverSettings(steps_per_cycle=spc, cycles=2))
            runs[coupling, spc] = simulate_reference(
                case, settings=DynamicSettings.with_mesh("4x2", load_coupling=coupling)).metrics()
    for name, factor in (("lift_mean_N", 0.1), ("twist_amplitude", 0.5)):
        change = {c: abs(getattr(runs[c, 250], name) - getattr(runs[c, 500], name)) for c in LOAD_COUPLINGS}
        assert change["lagged"] > 2e-3 * abs(getattr(runs["lagged", 500], name)), name
        assert change["implicit"] <= factor * change["lagged"], name
        gap = abs(getattr(runs["implicit", 500], name) - getattr(runs["lagged", 500], name))
        assert gap <= 1.5 * change["lagged"], name
