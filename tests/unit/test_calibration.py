"""Structure calibration search and validation report logic (fast: the DEM is replaced by a
known law)."""

import math

import pytest

from embank_design.calibration.calibrate import calibrate, checks, misfit
from embank_design.calibration.validate import TABLE2, choose_default, evaluate, plan
from embank_design.embankment.materials import SEED_TABLE1


def _law(case, mats):
    """A stand-in response: footprint and bulging fall as kappa^-1 through the target at
    kappa = 6 (B); model C never stops the block. Seeds add ±2 %."""
    f = 1.0 + 0.02 * (case.seed - 1)
    if case.slice_model == "B":
        s = 6.0 / case.slice_parameter * f
        return {"uphill_penetration_m": 0.6 * s, "uphill_penetration_peak_m": 0.5 * s,
                "downhill_displacement_m": 0.17 * s, "collapsed": False, "block_stopped": True, "settled": True,
                "model_hash": "x"}
    return {"uphill_penetration_m": 3.0, "uphill_penetration_peak_m": 3.0, "downhill_displacement_m": 2.0,
            "collapsed": True, "block_stopped": False, "settled": False, "model_hash": "y"}


def test_calibration_finds_the_parameter_of_a_known_law_and_says_when_a_model_fails():
    rec = calibrate(seeds=(0, 1, 2), base=SEED_TABLE1, max_evals=14, run_case=_law, log=lambda m: None)
    b, c = rec["slice_models"]["B"], rec["slice_models"]["C"]
    # Brent's xatol 0.03 in log kappa bounds the search's error at 3 % (measured 0.33 %)
    assert b["parameter"] == pytest.approx(6.0, rel=0.03)
    assert b["reached"] and b["status"] == "target reached"
    assert b["seed_spread"]["uphill_penetration_m"]["sd"] > 0
    assert not c["reached"] and "NOT reached" in c["status"] and "stopped" in c["status"]
    assert rec["default_slice_model"] == "B"
    assert "1.2 m" in rec["inconsistency"]
    assert rec["seeds"] == [0, 1, 2] and rec["material_hash"]


def test_acceptance_checks_and_misfit_penalise_failed_runs():
    ok = {"uphill_penetration_m": 0.6, "uphill_penetration_peak_m": 0.5, "downhill_displacement_m": 0.17,
          "block_stopped": True, "settled": True, "collapsed": False}
    assert all(checks(ok).values())
    assert not checks(dict(ok, uphill_penetration_peak_m=0.2))["crater"]   # a footprint made by falling back
    assert misfit([ok]) == pytest.approx(0.0)
    assert misfit([dict(ok, settled=False)]) >= 4.0


def _fake_results(slice_model, sph=1.2, strong=True):
    res = {}
    for key, case in plan("tiny", 0, slice_model).items():
        e = case.block.energy_J / 1e6
        m = case.block.mass_kg / 1e4
        pen = 0.2 * e * (1 + m) * (sph if case.block.shape == "spherical" else 1.0)
        coll = case.impact_number == 2 or not case.embankment.reinforced or not strong
        res[key] = {"uphill_penetration_m": pen, "downhill_displacement_m": 0.5 * pen, "uphill_penetration_peak_m": pen,
                    "collapsed": coll, "block_stopped": strong, "settled": True, "ruptured_layers": 0,
                    "impact_duration_s": 0.05, "energy_balance_error": 0.005, "wall_time_s": 1.0,
                    "model_hash": slice_model, "slice_parameter": 6.0}
    res["calibration-fine"]["uphill_penetration_m"] = 0.1
    res["MEANO-1-field"].update(uphill_penetration_m=0.6, downhill_displacement_m=0.2)
    return res


def test_validation_report_rows_and_findings():
    rep = evaluate(_fake_results("B"), "campaign", "B")
    assert len(rep["table2"]) == len(TABLE2)
    assert {r["output"] for r in rep["rows"]} == {"uphill_penetration_m", "downhill_displacement_m", "outcome"}
    for r in rep["rows"]:
        assert set(r) >= {"test_id", "output", "simulated", "reference", "relative_error", "passed"}
    assert "inconsistent" in rep["table2"][3]["note"]
    assert all(f["passed"] for f in rep["findings"] + rep["outcomes"]), \
        [f for f in rep["findings"] + rep["outcomes"] if not f["passed"]]
    assert all(set(f) >= {"name", "passed", "value"} for f in rep["findings"])
    assert rep["model_hash"] == "B"


def test_validation_reports_a_failed_finding_and_picks_the_better_model():
    res = _fake_results("B", sph=0.5)   # a sphere shallower than the cube must show as FAIL
    rep = evaluate(res, "campaign", "B")
    sph = [f for f in rep["findings"] if f["name"].startswith("(c)")][0]
    assert not sph["passed"]
    weak = evaluate(_fake_results("C", strong=False), "campaign", "C")
    assert not weak["outcomes"][0]["passed"]
    best, why = choose_default({"B": rep, "C": weak})
    assert best == "B" and "C:" in why
    # a model that collapses everywhere passes 'the second impact fails' only trivially
    assert [f for f in weak["outcomes"] if "second" in f["name"]][0]["trivial"]


def test_validation_case_plan_states_the_meano2_block():
    cases = plan("campaign", 0, "C")
    b = cases["MEANO-2-impact-1"].block
    assert 0.5 * b.mass_kg * b.velocity_m_s**2 == pytest.approx(4.2e6, rel=1e-6)
    assert 28.0 <= b.velocity_m_s <= 30.0
    assert cases["MEANO-2-impact-2"].impact_number == 2 and not cases["MEANO-U1"].embankment.reinforced
    assert all(c.slice_model == "C" for c in cases.values())
    assert math.isclose(cases["calibration-fine"].block.size_m, 1.17, rel_tol=1e-6)


def test_table2_runs_that_collapsed_do_not_count_as_matches():
    # PFC2D held all six Table 2 cases: a collapsed run of ours misses, whatever its displacement
    res = _fake_results("B", strong=True)
    held = [r for r in evaluate(res, "campaign", "B")["rows"] if r["test_id"] == "PFC-T2-1"]
    assert held and all(r["passed"] for r in held)          # the same run, held: it matches
    res["PFC-T2-1"] = dict(res["PFC-T2-1"], collapsed=True)
    rep = evaluate(res, "campaign", "B")
    rows = [r for r in rep["rows"] if r["test_id"] == "PFC-T2-1"]
    assert rows and not any(r["passed"] for r in rows)
    assert rep["score"]["table2_held"] == 5
    # of two models with equal checks, the one holding more Table 2 cases is the default, even
    # with the larger displacement error
    other = dict(rep, score=dict(rep["score"], table2_held=6, table2_median=rep["score"]["table2_median"] + 1.0))
    assert choose_default({"B": rep, "C": other})[0] == "C"


def test_default_tie_without_a_held_table2_case_goes_to_design_order():
    rep = evaluate(_fake_results("C", strong=False), "campaign", "C")
    none_held = dict(rep, score=dict(rep["score"], table2_held=0))
    smaller_error = dict(none_held, score=dict(none_held["score"], table2_median=0.01))
    assert choose_default({"B": none_held, "D": smaller_error})[0] == "B"


def test_a_best_fit_that_holds_is_used_with_its_errors_and_one_that_fails_is_not():
    """Out of tolerance but standing on every seed (B here: the law's footprint is 2x the
    target everywhere in kappa's range shifted up): used, its status says so; C never holds."""
    from embank_design.embankment.materials import structure_changes

    def off(case, mats):
        out = _law(case, mats)
        if case.slice_model == "B":
            out = dict(out, uphill_penetration_m=2.0 * out["uphill_penetration_m"] * case.slice_parameter / 6.0)
        return out

    rec = calibrate(seeds=(0, 1), base=SEED_TABLE1, max_evals=6, run_case=off, log=lambda m: None)
    b, c = rec["slice_models"]["B"], rec["slice_models"]["C"]
    assert not b["reached"] and b["usable"] and "used as the best fit" in b["status"]
    assert not c["usable"]
    assert set(structure_changes(rec)) == {"slice_kappa"}
    assert rec["default_slice_model"] == "B" and "best fit of B used" in rec["status"]
