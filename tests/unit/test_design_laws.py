"""Design laws: per-group lines and pooled models recover a known synthetic truth (issue 5).

The tables are SYNTHETIC fixtures (design.synthetic): displacement = a + b·E + N(0, σ²).
"""

import math
import random

import pytest

from embank_design.design.fit import build_laws
from embank_design.design.laws import fit_line
from embank_design.design.pooled import predict, variables
from embank_design.design.synthetic import Truth, synthetic_campaign


def test_fit_line_recovers_intercept_and_slope_within_standard_errors():
    rng = random.Random(1)
    a, b, sigma = 0.05, 2.5e-4, 0.02
    e = [250.0 * i for i in range(1, 41)]
    d = [a + b * x + rng.gauss(0, sigma) for x in e]
    fit = fit_line(e, d, "uphill_penetration_m")
    # 4 standard errors: a false failure has probability ~6e-5
    assert abs(fit.a_m - a) < 4 * fit.se_a_m
    assert abs(fit.b_m_per_kJ - b) < 4 * fit.se_b_m_per_kJ
    assert fit.r2 > 0.95
    assert fit.s_m == pytest.approx(sigma, rel=0.35)


def test_prediction_interval_covers_about_95_percent_of_new_observations():
    rng = random.Random(7)
    a, b, sigma = 0.0, 1.0e-4, 0.03
    e = [500.0, 1000.0, 2000.0, 3000.0, 4000.0, 6000.0]
    hits = n = 0
    for _ in range(400):
        fit = fit_line(e, [a + b * x + rng.gauss(0, sigma) for x in e], "downhill_displacement_m")
        x_new = rng.uniform(500.0, 6000.0)
        y_new = a + b * x_new + rng.gauss(0, sigma)
        _, lo, hi = fit.predict(x_new)
        hits += lo <= y_new <= hi
        n += 1
    # binomial sd at p=0.95, n=400 is 0.011: ±0.035 is > 3 sd
    assert abs(hits / n - 0.95) < 0.035


def test_fit_line_needs_two_distinct_energies():
    assert fit_line([1000.0, 1000.0], [0.1, 0.2], "x") is None
    two = fit_line([1000.0, 2000.0], [0.1, 0.2], "x")
    assert two.s_m is None and two.predict(1500.0)[1] is None
    assert two.b_m_per_kJ == pytest.approx(1e-4)


@pytest.fixture(scope="module")
def laws():
    return build_laws(synthetic_campaign(seed=3, repeats=3, impact_heights=(1.2, 1.8, 2.4, 3.0)),
                      "synthetic", "test")


def test_pooled_model_recovers_the_true_slope_law(laws):
    truth = Truth()
    for out, (a, b) in {"uphill_penetration_m": (truth.pen_a, truth.pen_b),
                        "downhill_displacement_m": (truth.down_a, truth.down_b)}.items():
        m = laws["pooled"]["cubic/reinforced"]["models"][out]
        assert m["terms"] == ["1", "E_kJ", "E_kJ*ln_m_t", "E_kJ*sp_h"]
        se = [math.sqrt(m["cov"][i][i]) for i in range(4)]
        for coef, true, s in zip(m["coef"], (a,) + tuple(b), se):
            assert abs(coef - true) < 4 * s, (out, coef, true, s)


def test_pooled_prediction_and_logo_cv_are_reported(laws):
    m = laws["pooled"]["cubic/reinforced"]["models"]["uphill_penetration_m"]
    cv = m["cv"]
    assert cv["method"] == "leave-one-group-out" and cv["n_folds"] >= 10
    # noise is 0.03 m and the model form is the true one: held-out error close to the noise
    assert cv["rmse_m"] < 0.05
    assert 0.85 <= cv["upper_bound_coverage"] <= 1.0
    p = predict(m, variables(2000.0, 8700.0, 1.2))
    true = Truth().mean("pen", 2000.0, 8700.0, 1.2)
    assert p.lower < true < p.upper and abs(p.mean - true) < 0.03


def test_per_group_lines_and_provenance(laws):
    assert laws["campaign"] == {"name": "synthetic", "sha256": "test", "n_rows": laws["campaign"]["n_rows"],
                                "n_rows_used": laws["campaign"]["n_rows_used"]}
    assert laws["package_version"]
    g = laws["groups"][0]
    assert set(g) >= {"mass_kg", "shape", "sp_over_h", "reinforced", "lines"}
    line = g["lines"]["uphill_penetration_m"]
    assert {"a_m", "b_m_per_kJ", "se_a_m", "se_b_m_per_kJ", "r2", "s_m", "t975"} <= set(line)
    true_b = Truth().slope("pen", g["mass_kg"], g["sp_over_h"])
    assert abs(line["b_m_per_kJ"] - true_b) < 4 * line["se_b_m_per_kJ"]


def test_collapsed_runs_are_left_out_of_the_lines(laws):
    for g in laws["groups"]:
        assert g["n_used"] <= g["n_runs"]
    assert any(g["n_used"] < g["n_runs"] for g in laws["groups"])


def test_fit_uses_only_rows_of_the_current_model(tmp_path):
    """Rows of another model (an older calibration, builder or kernel) stay in the CSV but are
    left out of the laws; without a grid spec beside the CSV every row is used."""
    import shutil
    from pathlib import Path

    import pandas as pd

    from embank_design.campaign.grid import load_campaign
    from embank_design.campaign.rows import current_model_hash
    from embank_design.design.fit import current_rows

    toml = tmp_path / "tiny.toml"
    shutil.copy(Path(__file__).resolve().parents[2] / "data" / "campaigns" / "tiny.toml", toml)
    now = current_model_hash(load_campaign(toml).cases[0].case)
    csv = tmp_path / "tiny.csv"
    pd.DataFrame({"case_id": ["a", "b", "c"], "model_hash": [now, "0123456789ab", now],
                  "energy_kJ": [500.0, 1000.0, 2000.0]}).to_csv(csv, index=False)
    table, current, n_stale = current_rows(csv, toml)
    assert list(table["case_id"]) == ["a", "c"] and current == [now] and n_stale == 1
    table, current, n_stale = current_rows(csv, tmp_path / "absent.toml")
    assert len(table) == 3 and n_stale == 0


def test_seed_findings_are_read_off_the_laws():
    """(a) linear, (b) heavier worse, (c) sphere deeper / critical earlier: each with whether it
    holds and its numbers; the synthetic campaign is built linear, heavier-worse."""
    from embank_design.design.fit import build_laws, seed_findings
    from embank_design.design.synthetic import synthetic_campaign

    laws = build_laws(synthetic_campaign(seed=5, repeats=2, impact_heights=(1.2, 1.8, 2.4, 3.0)), "syn", "t")
    found = {f["name"].split(" (")[0].split(" ")[0]: f for f in seed_findings(laws)}
    assert {"(a)", "(b)"} <= set(found)
    a = [f for f in seed_findings(laws) if f["name"].startswith("(a)")]
    assert all(f["holds"] and f["value"] > 0.8 for f in a)
    b = [f for f in seed_findings(laws) if f["name"].startswith("(b)")]
    assert b and all(isinstance(f["holds"], bool) and "E·ln(m)" in f["text"] for f in b)
