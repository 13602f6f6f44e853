"""The quick validation set (`twistwing validate --quick`) and its agreement figures (issue 4's targets).

One module-scoped run of the quick set (static: cases a, b, c at E = 1e4, 1e6, 1e8 on the 8x4 plate; twist order
at the four Fig. 4 wings; dynamic: the quick wing(s) on the coarse plate), then assertions on its summary.json.
Each tolerance has its reason beside it. Measured values quoted are those of the quick set (8x4 static mesh).
"""
from __future__ import annotations

import json
import math

import pytest

from comparison import report
from comparison.dynamic_crosscheck import reference_available as dynamic_reference_available
from comparison.static_validation import reference_available as static_reference_available

needs_static_ref = pytest.mark.skipif(not static_reference_available(), reason="reference.static not available")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("validate_quick")
    summ = report.run(out, quick=True, quiet=True)
    return out, summ


def _static_entries(summ):
    for case, by_e in summ["static"].items():
        for label, d in by_e.items():
            yield case, label, d


def test_outputs_and_stable_keys(quick):
    out, summ = quick
    for name in ("report.md", "summary.json", "static_validation.png", "static_validation.csv",
                 "twist_order.png", "twist_order.csv", "dynamic_crosscheck.json", "timing.json"):
        assert (out / name).is_file(), name
    on_disk = json.loads((out / "summary.json").read_text())
    assert set(on_disk["static"]) == {"a", "b", "c"}
    for case, by_e in on_disk["static"].items():
        assert set(by_e) == {"1e4", "1e6", "1e8"}
        for d in by_e.values():
            for key in ("rom_u_A_m", "ref_u_A_m", "err_u_A", "rom_u_B_m", "ref_u_B_m", "err_u_B"):
                assert key in d
    for d in on_disk["dynamic"].values():
        for key in ("rel_twist_amplitude", "rel_pitch_amplitude", "rel_lift_mean", "rel_power_kers"):
            assert key in d
    text = (out / "report.md").read_text()
    assert "static_validation.png" in text and "| a | 1e4 |" in text


@needs_static_ref
def test_static_errors_within_paper_range(quick):
    """|err u_A|, |err u_B| <= 12 % for every case and E. Issue 4's target is 15 % (the paper's 5-15 % against
    COMSOL); the quick set reaches at most 10.8 % (cases a and b at E = 1e4, where the twist is 37-48 deg), so
    12 % is the tightest bound that leaves room for the coarse mesh (8x4 vs 16x8 moves u_A by 0.3 %)."""
    _, summ = quick
    for case, label, d in _static_entries(summ):
        for pt in ("A", "B"):
            err = d[f"err_u_{pt}"]
            assert math.isfinite(err), (case, label, pt)
            assert abs(err) <= 0.12, f"case {case}, E={label}: err u_{pt} = {err:+.3f}"


@needs_static_ref
def test_static_linear_regime_tight(quick):
    """At E = 1e8 (tip twist 0.07 deg) both models are linear: u_A within 0.5 % (measured 0.0 %: the tip twist is
    exact for any polynomial order in the linear limit, see tests/test_statics.py) and u_B within 2.5 % (measured
    0.7-1.6 %: the quadratic twist's mid-span error against the ODE is 1.1-1.6 %, test_statics)."""
    _, summ = quick
    for case in "abc":
        d = summ["static"][case]["1e8"]
        assert abs(d["err_u_A"]) <= 0.005, (case, d["err_u_A"])
        assert abs(d["err_u_B"]) <= 0.025, (case, d["err_u_B"])


@needs_static_ref
def test_static_error_causes(quick):
    """The report's findings, kept under test: at E = 1e4 the line load alone (case a) cambers the plate's tip
    chord (measured 8.5 % of c; rom's chords are straight) and rom over-predicts u_A; the area load alone (case b)
    barely cambers it (1.0 %) but its TE shortens about twice as much as its LE (measured 2.2x; rom's shortening is
    chord-uniform) and rom under-predicts u_A. Bounds at about half/double the measured values."""
    _, summ = quick
    a, b = summ["static"]["a"]["1e4"], summ["static"]["b"]["1e4"]
    assert a["ref_tip_camber"] > 0.04 and a["err_u_A"] > 0.0
    assert b["ref_tip_camber"] < 0.03 and b["err_u_A"] < 0.0
    assert b["ref_u_tip_TE_m"] / b["ref_u_tip_LE_m"] > 1.5
    assert abs(a["ref_u_tip_TE_m"] / a["ref_u_tip_LE_m"] - 1.0) < 0.3
    # and the twist order is not the cause: the quintic's error is within 1 point of the quadratic's
    for d in (a, b):
        assert abs(d["err_n5_u_A"] - d["err_u_A"]) < 0.01


def test_twist_order_quadratic_is_enough(quick):
    """Paper Sec. 3 / Fig. 4: the quadratic twist is close to order 5. Tip-twist amplitude within 1 % of order 5
    (measured at most 0.4 % over the four wings) and mean lift within 0.5 % (measured at most 0.45 %, at E = 1e5);
    order 1 is visibly worse at the soft wings (amplitude > 3 % off at E <= 1e7)."""
    _, summ = quick
    rows = summ["twist_order"]
    for r in rows:
        if r["order"] == 2:
            assert abs(r["twist_amplitude_rel"]) <= 0.01, r
            assert abs(r["lift_mean_rel"]) <= 0.005, r
        if r["order"] == 1 and r["E_Pa"] <= 1e7:
            assert abs(r["twist_amplitude_rel"]) > 0.03, r


@pytest.mark.skipif(not dynamic_reference_available(), reason="reference.dynamic not available")
def test_dynamic_agreement(quick):
    """rom (order 2) vs the reference plate under the same strip loads, on the quick set: the targets of issue 4,
    tip-twist amplitude within 5 %, mean lift within 3 %, KERS power within 5 %."""
    _, summ = quick
    assert summ["dynamic"], "no dynamic case in the quick set"
    for label, d in summ["dynamic"].items():
        assert not d["ref_error"], f"{label}: reference failed: {d['ref_error']}"
        if label != "rigid":
            assert abs(d["rel_twist_amplitude"]) <= 0.05, (label, d["rel_twist_amplitude"])
        assert abs(d["rel_lift_mean"]) <= 0.03, (label, d["rel_lift_mean"])
        assert abs(d["rel_power_kers"]) <= 0.05, (label, d["rel_power_kers"])


def test_quick_set_is_quick(quick):
    """`--quick` must finish in 3 minutes (issue 4)."""
    _, summ = quick
    assert summ["wall_time_s"] <= 180.0
