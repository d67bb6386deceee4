"""The README's figures recomputed from the files that ship: the validation table
(data/validation/latest.json), the structure calibration (basis/calibration.json), the design
basis (data/campaigns/default.csv, basis/laws.json) and the sizing of a 3000 kJ block from it.

Each figure is read from the README's own sentence (so an edit of either side shows) and
recomputed from the rows, not from the summary the same code wrote beside them."""

import csv
import json
import re
from pathlib import Path
from statistics import median

import pytest

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text()
BASIS = REPO / "src" / "embank_design" / "basis"


def _readme(pattern: str) -> tuple[str, ...]:
    m = re.search(pattern, " ".join(README.split()))
    assert m, f"README no longer says {pattern!r}"
    return m.groups()


def test_validation_table_as_the_readme_states():
    held, pfc, pen, down = map(int, _readme(r"(\d) of the 6 PFC2D Table 2 cases hold \(PFC2D: (\d)\), with median "
                                            r"errors of (\d+) % \(penetration.*?and (\d+) % \(downhill\)"))
    val = json.loads((REPO / "data" / "validation" / "latest.json").read_text())
    rows = val["table2"]
    assert len(rows) == 6 and pfc == 6
    assert sum(not r["collapsed"] for r in rows) == held
    # the median of |relative error| over the six rows, rounded as printed
    assert round(100 * median(abs(r["uphill_penetration_m_rel_error"]) for r in rows)) == pen
    assert round(100 * median(abs(r["downhill_displacement_m_rel_error"]) for r in rows)) == down
    # MEANO-2 reproduced (the first 4200 kJ impact holds, the second fails); MEANO-U1 not stopped
    out = {o["name"]: o["passed"] for o in val["outcomes"]}
    assert out["MEANO-2: reinforced holds the first 4200 kJ impact"]
    assert out["MEANO-2: reinforced fails by the second 4200 kJ impact"]
    assert not out["MEANO-U1: unreinforced, block stopped"]
    assert val["slice_model"] == "B"


def test_structure_calibration_as_the_readme_states():
    kappa, foot, foot_t, foot_tol, bulge, bulge_t, bulge_tol = _readme(
        r"kappa = (\d+), the end of its range.*?footprint of ([\d.]+) m against ([\d.]+) ± ([\d.]+) m and a "
        r"bulging of ([\d.]+) m against ([\d.]+) ± ([\d.]+) m")
    cal = json.loads((BASIS / "calibration.json").read_text())
    b = cal["slice_models"]["B"]
    assert b["parameter"] == pytest.approx(float(kappa), abs=1e-9) == b["range"][1]
    assert not b["reached"] and b["usable"] and cal["default_slice_model"] == "B"
    # the achieved values are the mean over the packing seeds of the per-seed runs
    for key, said in (("uphill_penetration_m", foot), ("downhill_displacement_m", bulge)):
        per_seed = [s[key] for s in b["per_seed"]]
        assert len(per_seed) == 3
        assert f"{sum(per_seed) / 3:.2f}" == said, key
    assert f"{cal['target']['uphill_penetration_m']:.2f}" == foot_t
    assert f"{cal['target']['downhill_displacement_m']:.2f}" == bulge_t
    # the tolerances are relative in the record (0.25 and 0.5 of the targets)
    for key, said in (("uphill_penetration_m", foot_tol), ("downhill_displacement_m", bulge_tol)):
        assert cal["tolerance"][key] * cal["target"][key] == pytest.approx(float(said), rel=1e-9), key


def test_design_basis_as_the_readme_states():
    cases, bisect, n_brackets, tol = map(int, _readme(r"(\d+) cases \+ (\d+) bisection runs of the current model.*?"
                                                      r"All (\d+) critical-energy brackets are within (\d+) %"))
    with open(REPO / "data" / "campaigns" / "default.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    from embank_design.campaign.grid import load_campaign

    planned = {p.spec_hash for p in load_campaign(REPO / "data" / "campaigns" / "default.toml").cases}
    assert len(planned) == cases
    assert sum(r["spec_hash"] in planned for r in rows) == cases
    assert len(rows) - cases == bisect
    laws = json.loads((BASIS / "laws.json").read_text())
    assert laws == json.loads((REPO / "data" / "laws.json").read_text())        # the package's copy
    brackets = [b for b in laws["critical"]["brackets"] if b["status"] == "bracketed"]
    assert len(brackets) == n_brackets
    # width (hi − lo)/hi of each bracket from its ends, within the stated tolerance
    for b in brackets:
        assert (b["hi_kJ"] - b["lo_kJ"]) / b["hi_kJ"] <= tol / 100 + 1e-12, b


@pytest.fixture(scope="module")
def sized_3000():
    from typer.testing import CliRunner

    from embank_design.cli import app

    res = CliRunner().invoke(app, ["size", "--energy", "3000", "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_sizing_as_the_readme_states(sized_3000):
    height, crest, base, face, sph, h_imp, e_d, e_lo = _readme(
        r"`embank-design size --energy 3000` checks .*? gives a ([\d.]+) m section with a ([\d.]+) m crest on a "
        r"([\d.]+) m base \((\d+)° faces, sp/h ([\d.]+) at a ([\d.]+) m impact height\).*?E_d \((\d+) kJ\) exceeds the "
        r"lower 95 % bound of E_crit \((\d+) kJ\)")
    g = sized_3000["geometry"]
    assert f"{g['height_m']:.1f}" == height and f"{g['crest_width_m']:.1f}" == crest
    assert f"{g['base_width_m']:.2f}" == base and f"{g['sp_over_h']:.2f}" == sph
    assert f"{g['uphill_face_deg']:.0f}" == face == f"{g['downhill_face_deg']:.0f}"
    assert g["impact_height_m"] == pytest.approx(float(h_imp))
    assert f"{sized_3000['design_energy_kJ']:.0f}" == e_d
    assert f"{sized_3000['critical_energy_lower_kJ']:.0f}" == e_lo
    assert sized_3000["design_energy_kJ"] > sized_3000["critical_energy_lower_kJ"]


def test_gap_blind_check_as_the_readme_states():
    """The README's gap paragraph: the targets met, top-1 and its count, the shrink and its two
    ceilings, as data/gap/blind_check.json holds them."""
    met, = _readme(r"blind check on the paired design at campaign resolution meets \*\*(\d) of DESIGN §10's 5 targets")
    top1, n_det = _readme(r"top-1 (\d\.\d\d) on the (\d+) detectable trials")
    shrink, oracle, noise = _readme(r"median shrink (\d\.\d\d) \(target 0\.5\)\. Its ceilings are printed beside it: "
                                    r"(\d\.\d\d) for the truth.*?, (\d\.\d\d) with that shift exact")
    chk = json.loads((REPO / "data" / "gap" / "blind_check.json").read_text())
    assert sum(chk["design_targets_met"].values()) == int(met) and len(chk["design_targets_met"]) == 5
    assert f"{chk['top1_detectable']:.2f}" == top1 and chk["n_detectable"] == int(n_det)
    assert f"{chk['median_shrink']:.2f}" == shrink
    assert f"{chk['median_shrink_oracle']:.2f}" == oracle and f"{chk['median_shrink_noise_ceiling']:.2f}" == noise
