"""The report context builder: rounding, check statuses, verdict and checklist rules.

Sizing results are hand-written dicts with the keys of DESIGN §12 (plus the extra keys
design.sizing returns), so these tests need no design basis.
"""

from __future__ import annotations

import copy

import pytest

from embank_design.report import fmt
from embank_design.report.checklist import ITEMS, checklist
from embank_design.report.context import build_context
from embank_design.report.site import Site


def sizing_fixture(**over) -> dict:
    d = {
        "energy_kJ": 3000.0, "design_energy_kJ": 3852.456, "mass_kg": 8700.0, "velocity_m_s": 26.26,
        "shape": "cubic", "design_mass_kg": 8874.0, "design_velocity_m_s": 29.47, "block_size_m": 1.4867,
        "freeboard_m": 0.7433, "height_required_m": 3.2433,
        "partial_factors": {"survey": "high", "gamma_Dp": 1.02, "block_precision": "high", "gamma_vol": 1.02,
                            "gamma_unit_weight": 1.0, "trajectory": "literature", "gamma_Tr": 1.1,
                            "mass_factor": 1.02, "velocity_factor": 1.122, "energy_factor": 1.28409,
                            "gamma_R": 1.2},
        "limits": {"penetration_fraction_of_sp": 0.5, "downhill_serviceability_m": 0.3, "downhill_ultimate_m": 0.5},
        "geometry": {"height_m": 3.6, "crest_width_m": 3.1, "base_width_m": 6.156, "uphill_face_deg": 67.0,
                     "downhill_face_deg": 67.0, "impact_height_m": 2.5, "thickness_at_impact_m": 4.0336,
                     "sp_over_h": 1.6134},
        "area_m2": 16.66,
        "predicted": {"uphill_penetration_m": 0.4149, "uphill_penetration_upper_m": 0.6251,
                      "downhill_displacement_m": 0.1234, "downhill_displacement_upper_m": 0.2349},
        "critical_energy_kJ": 9000.0,
        "checks": [
            {"name": "height", "value": 3.2433, "limit": 3.6, "unit": "m", "utilisation": 0.9009, "passed": True},
            {"name": "uphill_penetration", "value": 0.6251, "limit": 2.0168, "unit": "m", "utilisation": 0.31, "passed": True},
            {"name": "downhill_displacement_serviceability", "value": 0.1234, "limit": 0.3, "unit": "m",
             "utilisation": 0.4113, "passed": True},
            {"name": "downhill_displacement_ultimate", "value": 0.2349, "limit": 0.5, "unit": "m",
             "utilisation": 0.4698, "passed": True},
            {"name": "critical_energy", "value": 3852.456, "limit": 7500.0, "unit": "kJ", "utilisation": 0.5137,
             "passed": True},
        ],
        "governing_check": "critical_energy", "feasible": True,
        "extrapolation": False, "extrapolation_reasons": [], "warnings": [], "assumptions": [],
        "alternatives": [{"label": "taller", "height_m": 4.2, "crest_width_m": 2.5, "base_width_m": 6.06,
                          "uphill_face_deg": 67.0, "area_m2": 18.0, "passed": True}],
        "independent": {"kar_penetration_m": 0.38, "braking_distance_m": 0.78, "impact_force_kN": 9896.0,
                        "impact_duration_s": 0.0528, "note": "3D estimates"},
    }
    d.update(over)
    return d


SITE = Site(project={"name": "Test road", "document": "D-1", "revision": "B"},
            design_block={"return_period_years": 100, "source": "trajectory study", "passing_height_m": 2.5},
            embankment={"length_m": 300, "corridor_width_m": 200})


def status(items, i):
    return items[i]["status"]


def test_rounding():
    assert fmt.m(0.41494) == "0.41 m"
    assert fmt.kJ(3852.456) == "3\u2009852 kJ"
    assert fmt.pct(0.5137) == "51 %"
    assert fmt.deg(66.6) == "67°"
    assert fmt.kg(8700) == "8\u2009700 kg (8.7 t)"
    assert fmt.m(None) == fmt.DASH and fmt.m(float("nan")) == fmt.DASH


def test_context_numbers_are_rounded_strings():
    ctx = build_context(sizing_fixture(), SITE, date="2024-01-01")
    geo = dict(ctx["geometry"])
    assert geo["Height H"] == "3.60 m" and geo["Base width"] == "6.16 m" and geo["sp/h"] == "1.61"
    assert ctx["predicted"][0] == ["Uphill penetration (footprint)", "0.41 m", "0.63 m"]
    crit = ctx["checks"][-1]
    assert crit["value"] == "3\u2009852 kJ" and crit["limit"] == "7\u2009500 kJ" and crit["utilisation"] == "51 %"
    assert ctx["checks"][0]["status"] == "pass, little margin"  # 90.1 % > 90 %
    assert ctx["project"]["name"] == "Test road"


def test_verdict_pass_attention_fail():
    assert build_context(sizing_fixture(), SITE)["verdict"]["status"] == "pass"
    ex = sizing_fixture(extrapolation=True, extrapolation_reasons=["design energy outside"])
    assert build_context(ex, SITE)["verdict"]["status"] == "attention"
    bad = sizing_fixture()
    bad["checks"][1] = dict(bad["checks"][1], passed=False, utilisation=1.2)
    v = build_context(bad, SITE)["verdict"]
    assert v["status"] == "fail" and "penetration" in v["text"].lower()


def test_checklist_has_every_item_with_a_valid_status_and_reason():
    items = checklist(sizing_fixture(), SITE.design_block, SITE.embankment)
    assert [i["item"] for i in items] == list(ITEMS)
    assert all(i["status"] in ("ok", "attention", "not checked") and i["reason"] for i in items)
    # foundation/global stability and construction QC are never computed here
    assert status(items, 7) == "not checked" and "not computed here" in items[7]["reason"]
    assert status(items, 8) == "not checked"
    # with a trajectory-study passing height, a return period, margin and no extrapolation: ok
    assert [status(items, i) for i in (0, 1, 2, 3, 4, 5, 9)] == ["ok"] * 7


def test_extrapolation_turns_response_items_to_attention():
    items = checklist(sizing_fixture(extrapolation=True), SITE.design_block, SITE.embankment)
    for i in (3, 4, 9):
        assert status(items, i) == "attention", items[i]
    assert "extrapolated" in items[3]["reason"]


def test_missing_site_data_turns_items_to_attention():
    items = checklist(sizing_fixture(), {}, {})
    assert status(items, 0) == "attention" and "return period" in items[0]["reason"]
    assert status(items, 1) == "attention" and "2.0 m default" in items[1]["reason"]


@pytest.mark.parametrize("face, fb, expected", [(67.0, 0.75, "ok"), (55.0, 0.75, "attention"), (67.0, 0.5, "attention")])
def test_roll_over_rule(face, fb, expected):
    s = sizing_fixture(freeboard_m=fb)
    s["geometry"] = dict(s["geometry"], uphill_face_deg=face)
    assert status(checklist(s, SITE.design_block, SITE.embankment), 2) == expected


def test_short_embankment_and_overload():
    short = checklist(sizing_fixture(), SITE.design_block, {"length_m": 150, "corridor_width_m": 200})
    assert status(short, 6) == "attention"
    s = sizing_fixture()
    s["checks"][-1] = dict(s["checks"][-1], utilisation=0.85)
    assert status(checklist(s, SITE.design_block, SITE.embankment), 9) == "attention"
    assert status(checklist(sizing_fixture(), SITE.design_block, {"impacts_between_repairs": 3}), 5) == "attention"


def test_context_does_not_mutate_the_sizing_result():
    s = sizing_fixture()
    before = copy.deepcopy(s)
    build_context(s, SITE)
    assert s == before


def test_validation_and_gap_not_available():
    ctx = build_context(sizing_fixture(), SITE)
    assert ctx["validation"]["text"].startswith("not available") and not ctx["validation"]["rows"]
    assert ctx["gap"]["text"].startswith("not available")
    doc = {"rows": [{"test_id": "MEANO-1", "quantity": "uphill_penetration_m", "kind": "measured",
                     "simulated": 0.8, "reference": 0.6}]}
    v = build_context(sizing_fixture(), SITE, validation=doc)["validation"]
    assert v["rows"][0][5] == "+33 %" and v["rows"][0][6] == "outside ±25 %"


def test_the_blind_check_is_summarised_in_the_gap_section_and_is_not_a_diagnosis(tmp_path):
    from embank_design.plots.inputs import gap_files
    from embank_design.report.context import gap_block

    (tmp_path / "gap").mkdir()
    (tmp_path / "gap" / "blind_check.json").write_text("{}")
    (tmp_path / "gap" / "reference_tests_measured.json").write_text("{}")
    assert [p.name for p in gap_files(tmp_path)] == ["reference_tests_measured.json"]
    blind = {"n_trials": 120, "n_dem_trials": 0, "top1_detectable": 0.82, "n_detectable": 17,
             "wrong_commit_rate": 0.1, "false_positive_rate": 0.05, "out_of_library_flagged": 1.0,
             "median_shrink": 0.61}
    text = gap_block([("reference_tests_measured", {"best_effect": None, "shrink": {}})], blind)["text"]
    assert "on 120 surrogate trials with a hidden effect: it named the right effect in 82% of the 17" in text
    assert "fresh DEM" not in text and not text.endswith(".")
    dem = dict(blind, n_trials=20, n_dem_trials=20, top1_detectable=0.5, n_detectable=4)
    text = gap_block([("reference_tests_measured", {"best_effect": None, "shrink": {}})],
                     dict(blind, n_dem_trials=20, dem=dem))["text"]
    assert "on 120 surrogate trials" in text
    assert "On 20 trials whose observations are fresh DEM runs: it named the right effect in 50% of the 4" in text
    # the paired-design layout (issue 26): the DEM check at the top, the surrogate's below
    paired = dict(dem, simulator="dem", resolution="tiny", noise_source="paired seed scatter",
                  design_targets_met={"a": True, "b": False, "c": True}, surrogate=blind)
    text = gap_block([("reference_tests_measured", {"best_effect": None, "shrink": {}})], paired)["text"]
    assert ("on 20 trials whose observations are fresh DEM runs (tiny resolution, noise: the model's own "
            "scatter over packing seeds) with a hidden effect: it named the right effect in 50% of the 4") in text
    assert "it met 2 of the 3 targets of its design" in text
    assert "On 120 surrogate trials: it named the right effect in 82% of the 17" in text


def test_the_gap_section_says_what_was_checked_found_and_means_for_the_design():
    from embank_design.report.context import gap_block

    doc = {"kind": "simulated_peer", "best_effect": None, "verdict": "none", "shrink": {},
           "where": [{"output": "uphill_penetration_m", "regime": "all", "n": 7,
                      "mean_relative_residual": -0.44, "inside_noise": False}]}
    text = gap_block([("reference_tests_simulated_peer", doc)])["text"]
    for part in ("What was checked", "What it found", "What it means for this design",
                 "under-predicts the penetration by 44%", "beyond the model's scatter",
                 "none of the library's unmodelled effects explains it"):
        assert part in text, part


def test_the_report_speaks_to_stakeholders_no_internal_references_nor_python_literals():
    from embank_design.report.fmt import plain_all

    ctx = plain_all({"rows": [["Slice model (DESIGN §2)", "MEANO-2 (stopped True, collapsed False)"]],
                     "t": "PFC2D (seed Table 2), the seed paper, seed §4", "img": "data:image/png;base64,True"})
    flat = str(ctx)
    assert "§" not in flat.replace("base64,True", "") and "seed" not in flat
    assert "stopped: yes" in flat and "collapsed: no" in flat and "Oggeri, Vinai & Ronco (2021), Table" in flat
    assert ctx["img"] == "data:image/png;base64,True"
