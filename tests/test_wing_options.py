"""The wing-shape options of the commands (--planform, --thickness-file; rom.cli_planform.wing_of_args), the
thickness table merged onto a planform (rom.planform.Planform.with_thickness), ``reference simulate --kinematics``
and the reference tasks keyed by Fourier and sampled laws (comparison.tasks)."""
from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from cli_traps import run_cli, trap_computation
from comparison import tasks
from rom import cli
from rom.cli_simulate import case_from_args
from rom.motion_laws import FourierLaw, SampledLaw
from rom.params import Case, Harmonic, Kinematics, ParameterError, SolverSettings, WingParams
from rom.planform import Planform
from rom.simulation import simulate

R, C0, H0 = 0.05, 0.025, 1e-4  # span, root chord, thickness [m]
FAST = ["--cycles", "1", "--steps-per-cycle", "100"]


def _case(*argv):
    a = cli.build_parser().parse_args(["simulate", *argv])
    return case_from_args(a)


def test_no_shape_option_is_the_rectangle_of_wingparams():
    assert _case().wing == WingParams()  # the parameters themselves, not only their run


def test_the_rectangle_shape_runs_as_the_plain_rectangle():
    """--planform rectangle is WingParams(planform=Planform.rectangle): the paper model reproduces the plain
    rectangle to round-off (its per-station arrays of a constant chord)."""
    base, shaped = _case(*FAST), _case("--planform", "rectangle", *FAST)
    assert shaped.wing.planform is not None and base.wing.planform is None
    a, b = simulate(base).metrics(), simulate(shaped).metrics()
    for name in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "pitch_amplitude", "twist_amplitude"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-12, abs=1e-300), name


def test_taper_shape_has_its_closed_form_area_and_the_given_mass():
    w = _case("--planform", "taper:0.5", "--span", str(R), "--chord", str(C0), "--thickness", str(H0))
    S = R * C0 * (1 + 0.5) / 2  # trapezoid
    assert w.wing.planform.area == pytest.approx(S, rel=1e-14)
    assert w.wing.mass == pytest.approx(WingParams().density * H0 * S, rel=1e-14)
    m = _case("--planform", "taper:0.5", "--span", str(R), "--chord", str(C0), "--mass", "3e-6")
    assert m.wing.mass == pytest.approx(3e-6, rel=1e-14)  # the density follows from the mass, not the reverse


def test_a_thickness_file_is_merged_onto_the_planform_exactly(tmp_path):
    """A taper c = c0 (1 - xi/2) with a kinked thickness table on other stations (h0 at 0, h0/2 from 0.5 to 1):
    int c h dx = R c0 h0 (int_0^0.5 (1 - xi/2)(1 - xi) dxi + 1/2 int_0.5^1 (1 - xi/2) dxi) = R c0 h0 (1/3 + 5/32)."""
    f = tmp_path / "h.csv"
    f.write_text(f"x_over_R,thickness_m\n0,{H0!r}\n0.5,{H0 / 2!r}\n1,{H0 / 2!r}\n")
    c = _case("--planform", "taper:0.5", "--span", str(R), "--chord", str(C0), "--thickness-file", str(f),
              "--density", "1000")
    pf = c.wing.planform
    assert pf.stations == (0.0, 0.5, 1.0)  # the union of (0, 1) and (0, 0.5, 1)
    assert pf.mass(1000.0) == pytest.approx(1000.0 * R * C0 * H0 * (1 / 3 + 5 / 32), rel=1e-14)
    assert c.wing.mass == pytest.approx(pf.mass(1000.0), rel=1e-12)
    # between the tables' stations each interpolant is unchanged
    x = np.linspace(0.0, R, 37)
    np.testing.assert_allclose(pf.chord_at(x), C0 * (1 - x / (2 * R)), rtol=1e-14)
    np.testing.assert_allclose(pf.thickness_at(x), np.interp(x / R, (0, 0.5, 1), (H0, H0 / 2, H0 / 2)), rtol=1e-14)


def test_with_thickness_refuses_a_second_table_and_a_bad_one():
    pf = Planform.taper(R, C0, 0.5)
    with pytest.raises(ParameterError, match="thickness table already"):
        pf.with_thickness((0, 1), (H0, H0)).with_thickness((0, 1), (H0, H0))
    with pytest.raises(ParameterError, match=r"thickness\[1\]: the thickness must be > 0"):
        pf.with_thickness((0, 1), (H0, 0.0))
    with pytest.raises(ParameterError, match=r"stations\[1\]: the last station must be 1"):
        pf.with_thickness((0, 0.9), (H0, H0))


@pytest.mark.parametrize("text, match", [
    ("x_over_R,thickness_m\n0,1e-4\n0.5,-1e-4\n1,1e-4\n", r"line 3, column 2 \(thickness_m\): the thickness must be > 0"),
    ("x_over_R,thickness_m\n0,1e-4\n0.7,1e-4\n0.6,1e-4\n1,1e-4\n", r"line 4, column 1 \(x_over_R\): the stations must "
                                                                     "increase"),
    ("x_over_R,chord_m\n0,1e-4\n1,1e-4\n", r"unknown column 'chord_m'"),
])
def test_a_bad_thickness_file_is_refused_naming_line_and_column(tmp_path, capsys, monkeypatch, text, match):
    f = tmp_path / "h.csv"
    f.write_text(text)
    trap_computation(monkeypatch, "a model ran before the refusal")
    code, out, err = run_cli(["simulate", "--thickness-file", str(f)], capsys)
    assert code == 2
    assert re.search(match, err), err


@pytest.mark.parametrize("argv, match", [
    (["simulate", "--model", "enriched", "--planform", "taper:0.5"], "the enriched model takes rectangular wings"),
    (["static", "--case", "b", "--young-modulus", "1e6", "--model", "enriched", "--planform", "elliptic"],
     "the enriched model takes rectangular wings"),
    (["optimize", "--case", "1", "--planform", "taper:0.5", "--fidelity", "enriched"],
     "--fidelity enriched climbs to the enriched model and the plate"),
    (["optimize", "--case", "3", "--values", "5e-4", "--planform", "taper:0.5", "--model", "enriched"],
     "the enriched model takes rectangular wings"),
    (["reference", "simulate", "--planform", "taper:0.5"], "the plate reference takes rectangular wings"),
    (["simulate", "--planform", "taper:0.5", "--thickness-file", "{h}", "--thickness", "1e-4"],
     "--thickness-file .* gives the thickness; --thickness"),
    (["simulate", "--planform", "{p}", "--chord", "0.03"], "is a planform file, which gives the chords"),
    (["simulate", "--planform", "{p}", "--thickness", "1e-4"], "has a thickness_m column; --thickness"),
    (["simulate", "--planform", "{p}", "--thickness-file", "{h}"], "has a thickness_m column; --thickness-file"),
    (["simulate", "--planform", "taper:-1"], "ratio"),
])
def test_shapes_a_model_cannot_take_are_refused_before_any_run(tmp_path, capsys, monkeypatch, argv, match):
    p, h = tmp_path / "p.csv", tmp_path / "h.csv"
    p.write_text(f"x_over_R,chord_m,thickness_m\n0,{C0!r},{H0!r}\n1,{C0 / 2!r},{H0!r}\n")
    h.write_text(f"x_over_R,thickness_m\n0,{H0!r}\n1,{H0!r}\n")
    argv = [s.format(p=p, h=h) for s in argv]
    trap_computation(monkeypatch, "a model ran before the refusal")
    code, out, err = run_cli(argv, capsys)
    assert code == 2, err
    assert re.search(match, err), err


def test_reference_simulate_kinematics_runs_the_file(tmp_path):
    """One sine harmonic of 60 deg is the default sweep bit for bit (rom.motion_laws), so the plate runs the same
    motion: its metrics agree to round-off (the plate's user functions evaluate either law)."""
    f = tmp_path / "f.csv"
    f.write_text("harmonic,sweep_cos_deg,sweep_sin_deg\n1,0,60\n")
    common = ["reference", "simulate", "--mesh", "4x2", "--cycles", "1", "--steps-per-cycle", "60"]
    assert cli.main([*common, "--json", str(tmp_path / "d.json")]) == 0
    assert cli.main([*common, "--kinematics", str(f), "--json", str(tmp_path / "f.json")]) == 0
    d, k = (json.loads((tmp_path / n).read_text()) for n in ("d.json", "f.json"))
    assert k["parameters"]["kinematics"]["sweep_law"]["sin"] == repr((math.radians(60.0),))
    for key in ("lift_mean_N", "power_kers_W", "power_nonkers_W", "pitch_amplitude_deg"):
        assert k[key] == pytest.approx(d[key], rel=1e-12), key


def _task(law):
    return tasks.ReferenceTask(Case(kinematics=Kinematics(sweep_law=law)), "4x2")


def test_fourier_and_sampled_laws_are_cacheable_and_keyed_by_their_parameters():
    f = Kinematics().frequency
    t = tuple(np.linspace(0.0, 1.0, 17, endpoint=False))
    sampled = SampledLaw(f, t, tuple(1.0 * np.sin(2 * np.pi * np.asarray(t))))
    fourier = FourierLaw(f, sin=(1.0,))
    keys = {_task(law).key for law in (fourier, sampled, Harmonic(1.0, f))}
    assert len(keys) == 3  # the same sine three ways: three laws, three keys
    assert _task(FourierLaw(f, sin=(1.0,))).key == _task(fourier).key  # equal laws, one key
    assert _task(FourierLaw(f, sin=(1.0 + 1e-15,))).key != _task(fourier).key  # floats keyed exactly
    assert _task(SampledLaw(f, t, sampled.angles, name="other.csv")).key != _task(sampled).key
    # a Harmonic is keyed by its fields alone, as the sine cases' cached runs were
    assert tasks._canonical(Harmonic(1.0, f)) == {"amplitude": repr(1.0), "frequency": repr(f), "phase": repr(0.0),
                                                   "offset": repr(0.0)}


def test_an_uncacheable_law_is_refused_by_name():
    class Law:
        def __call__(self, t):
            return 0.0 * t, 0.0 * t, 0.0 * t

    with pytest.raises(ParameterError, match="not cacheable"):
        _task(Law())


def test_at_frequency_keeps_each_law_in_t_over_T():
    f0, f1 = 25.0, 21.3
    sweep = FourierLaw(f0, 0.05, (0.1,), (0.9, 0.0, 0.02))
    heave = Harmonic(0.1, 2 * f0, 0.3)  # a heave at twice the flapping frequency stays at twice it
    kin = Kinematics(frequency=f0, sweep_law=sweep, heave_law=heave)
    assert kin.at_frequency(f0) is kin  # the same frequency: the same object, bit for bit
    new = kin.at_frequency(f1)
    assert new.frequency == f1 and new.sweep_law.frequency == f1  # the law of f itself gets f1 exactly
    assert new.heave_law.frequency == pytest.approx(2 * f1, rel=1e-15)
    s = np.linspace(0.0, 1.0, 23)  # t/T
    a0, r0, c0 = kin.sweep(s / f0)
    a1, r1, c1 = new.sweep(s / f1)
    np.testing.assert_allclose(a1, a0, rtol=1e-13, atol=1e-15)  # the angle in t/T is unchanged
    np.testing.assert_allclose(r1, r0 * f1 / f0, rtol=1e-13, atol=1e-12)  # the rate scales with f
    np.testing.assert_allclose(c1, c0 * (f1 / f0) ** 2, rtol=1e-13, atol=1e-9)  # the acceleration with f^2
    t = tuple(np.linspace(0.0, 1.0, 12, endpoint=False))
    sampled = Kinematics(frequency=f0, sweep_law=SampledLaw(f0, t, tuple(np.cos(2 * np.pi * np.asarray(t)))))
    assert sampled.at_frequency(f1).sweep_law.frequency == f1


def test_at_frequency_refuses_a_law_without_a_frequency():
    class Law:
        def __call__(self, t):
            w = 2 * np.pi * 25.0
            return np.sin(w * t), w * np.cos(w * t), -w * w * np.sin(w * t)

    with pytest.raises(ParameterError, match="has no frequency field"):
        Kinematics(frequency=25.0, sweep_law=Law()).at_frequency(20.0)


def test_map_with_the_fourier_sine_file_is_the_sine_map(tmp_path):
    """The optimiser's designs set the frequency through Kinematics.at_frequency: the Fourier sine of the default
    amplitude gives the default map bit for bit (the two laws agree bit for bit, rom.motion_laws)."""
    f = tmp_path / "f.csv"
    f.write_text("harmonic,sweep_cos_deg,sweep_sin_deg\n1,0,60\n")
    common = ["map", "--grid", "2", "--frequency", "22", "--quiet", "--cycles", "2", "--steps-per-cycle", "100"]
    assert cli.main([*common, "--json", str(tmp_path / "d.json")]) == 0
    assert cli.main([*common, "--kinematics", str(f), "--json", str(tmp_path / "f.json")]) == 0
    d, k = (json.loads((tmp_path / n).read_text()) for n in ("d.json", "f.json"))
    for key in ("lift_mean_g", "power_kers_W_per_kg", "pitch_amplitude_deg"):
        assert k[key] == d[key], key
