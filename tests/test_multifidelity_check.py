"""comparison.multifidelity_check: the plate verdict of each corrected optimum comes from the right source and the
counts over all optima are the ones the files imply (synthetic files whose verdicts are known by construction)."""
from __future__ import annotations

import json

import pytest

from comparison import multifidelity_check as mc
from rom.params import ParameterError


def _metrics(power, lift_g):
    return {"f_Hz": 20.0, "k_eta_Nm_per_rad": 6e-4, "E_Pa": 3e5, "power_W_per_kg": power, "lift_mean_g": lift_g}


def _record(k, fidelity, plate_lift=None):
    levels = {"paper": _metrics(42.0, 1.2), "enriched": _metrics(47.0, 1.0)}
    if plate_lift is not None:
        levels["plate"] = _metrics(48.0, plate_lift)
    return {"wing": "twistable", "drive": "kers", "free": ["young_modulus", "frequency"],
            "fixed": {"root_stiffness": k}, **_metrics(47.0, 1.0), "fidelity": fidelity, "converged": True,
            "n_evaluations": {"paper": 500, "enriched": 20, **({"plate": 9} if plate_lift else {})},
            "levels": levels, "paper_optimum": _metrics(42.0, 1.0), "lift_required_g": 1.0}


def _baseline_entry(case, wing, k, f, lift):
    return {"check": "optima", "model": "paper", "reference": {"lift_mean_g": lift},
            "parameters": {"source": f"{case}_optima.json#0", "wing": wing, "drive": "kers", "k_eta_Nm_per_rad": k,
                           "f_Hz": f, "lift_required_g": 1.0}}


@pytest.fixture()
def files(tmp_path):
    # three corrected Case 3 optima: the plate's lift from optimize (0.998: holds within 0.5 %), from a crosscheck
    # of the file (0.990: fails), none (counts as failing)
    opt = tmp_path / "case3_optima.json"
    opt.write_text(json.dumps({"case": 3, "results": [_record(6e-4, "plate", 0.998), _record(1e-3, "enriched"),
                                                      _record(2e-3, "enriched")]}))
    xc = tmp_path / "xc.json"
    xc.write_text(json.dumps({"designs": [{"check": "optima", "model": "enriched",
                                           "parameters": {"source": str(opt) + "#1"},
                                           "reference": {"lift_mean_g": 0.990, "power_kers_W": 0.05}}]}))
    # the paper optima's cross-check: the three Case 3 ones (0.8 g: fail) and two rigid ones (1.001 g: hold)
    base = tmp_path / "base.json"
    base.write_text(json.dumps({"designs": [_baseline_entry("case3", "twistable", k, 20.0, 0.8)
                                            for k in (6e-4, 1e-3, 2e-3)]
                                + [_baseline_entry("case3", "rigid", k, 20.0, 1.001) for k in (6e-4, 1e-3)]}))
    return opt, xc, base


def test_each_verdict_comes_from_its_source_and_all_optima_are_counted_once(tmp_path, files):
    opt, xc, base = files
    r = mc.run(tmp_path / "out", [opt], [xc], base)
    plate = [row["plate_lift_g"] for row in r.rows]
    assert plate[:2] == [0.998, 0.990] and plate[2] != plate[2]  # NaN: no verdict for the third
    assert [row["plate_from"] for row in r.rows] == ["optimize", "crosscheck", ""]
    assert [row["plate_lift_holds"] for row in r.rows] == [True, False, False]
    assert [row["paper_plate_lift_g"] for row in r.rows] == [0.8, 0.8, 0.8]
    # 0.05 W of KERS power per kg of the required 1 g
    assert r.rows[1]["plate_power_W_per_kg"] == pytest.approx(50.0)
    s = r.summary
    assert (s["plate_lift_holds"], s["with_plate_verdict"], s["paper_plate_lift_holds"]) == (1, 2, 0)
    # 3 corrected + the 2 rigid baseline optima; holding: the first corrected one and both rigid ones
    assert (s["all_optima"], s["all_optima_lift_holds"]) == (5, 3)
    assert s["runs"] == {"paper": 1500, "enriched": 60, "plate": 9}
    assert all((tmp_path / "out" / f"multifidelity.{e}").is_file() for e in ("csv", "json", "md", "png"))


def test_a_file_that_is_not_a_multifidelity_result_is_refused_by_name(tmp_path, files):
    opt, _, _ = files
    bad = tmp_path / "paper.json"
    rec = _record(6e-4, "plate", 1.0)
    del rec["paper_optimum"]
    bad.write_text(json.dumps({"case": 3, "results": [rec]}))
    with pytest.raises(ParameterError, match="paper.json.*paper_optimum"):
        mc.run(tmp_path / "out", [bad])
    with pytest.raises(ParameterError, match="no such file"):
        mc.run(tmp_path / "out", [tmp_path / "missing.json"])
    assert not (tmp_path / "out").exists()


def test_an_optimum_run_at_two_fidelities_counts_once_at_the_higher(tmp_path, files):
    """The 1e-3 optimum of the fixture (enriched: 0.990 g on the plate, fails) run again with --fidelity plate
    (0.999 g, holds), in a second file listed first: one optimum, judged by the plate answer; both rows stay in the
    table."""
    opt, xc, base = files
    again = tmp_path / "case3_k1e-3_plate.json"
    again.write_text(json.dumps({"case": 3, "results": [_record(1e-3, "plate", 0.999)]}))
    r = mc.run(tmp_path / "out", [again, opt], [xc], base)
    s = r.summary
    assert (s["rows"], s["optima"]) == (4, 3)
    assert (s["plate_lift_holds"], s["with_plate_verdict"]) == (2, 2)  # 6e-4 and 1e-3 (plate) hold; 2e-3 none
    assert (s["all_optima"], s["all_optima_lift_holds"]) == (5, 4)
