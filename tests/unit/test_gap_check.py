"""The blind check's short form on a synthetic campaign: truths are drawn, diagnosed blind, scored."""

import pytest

from embank_design.gap import truth
from embank_design.gap.check import run_check
from embank_design.gap.surrogate import fit_surrogate
from tests.unit import gap_synthetic as syn


@pytest.fixture(scope="module")
def table():
    return syn.campaign_table()


def test_short_check_reports_rates(table):
    sur = fit_surrogate(table, "synthetic")
    s = run_check(6, 0, sur, truth_tables=[table])
    assert s["n_by_kind"] == {"one": 4, "two": 1, "none": 1, "outside": 0}
    # no out-of-library rows in this campaign: the 'outside' trial falls back to a library effect
    again = syn.recount(s)
    for k in ("top1_single", "top1_detectable", "n_detectable", "false_positive_rate", "wrong_commit_rate"):
        assert s[k] == pytest.approx(again[k], abs=1e-12), k
    assert syn.nonzero(s["confusion"]) == again["confusion"]
    # deterministic (seed 0): 3 of the 4 single-effect trials named right (the miss is a weak
    # strain_rate dose, 0.38, taken for three_d_spreading), no false positive, 1 wrong commit in 6
    assert s["top1_single"] == 0.75 and s["false_positive_rate"] == 0.0
    assert s["wrong_commit_rate"] == pytest.approx(1 / 6, abs=1e-12)


def test_truth_draws_are_off_grid_and_realistic(table):
    import numpy as np

    sur = fit_surrogate(table, "synthetic")
    rng = np.random.default_rng(5)
    cases, series = truth.draw_conditions(rng, sur.ranges, "tiny")
    assert 10 <= len(cases) <= 30 and len(set(series)) >= 2
    assert all(5.0 <= c.block.velocity_m_s <= 45.0 for c in cases)
    t = truth.draw_truth(rng, "outside", sur.effects)
    assert list(t["effects"]) == [truth.OUTSIDE]


def test_short_form_on_the_committed_tiny_campaign():
    """The CI short form of `gap check` on the shipped tiny effect campaign (surrogate simulator)."""
    from embank_design.gap.check import load_truth_tables
    from embank_design.gap.surrogate import campaign_csv, load_surrogate

    assert campaign_csv("effects_tiny").is_file()      # shipped: a missing file is a failure, not a skip
    sur = load_surrogate("effects_tiny")
    s = run_check(6, 0, sur, truth_tables=load_truth_tables("effects_tiny"))
    assert s["trials"] == 6 and len(s["trials_detail"]) == 6
    again = syn.recount(s)
    for k in ("top1_single", "top1_detectable", "false_positive_rate", "wrong_commit_rate"):
        assert s[k] == pytest.approx(again[k], abs=1e-12), k


def test_truth_draws_take_the_number_of_impacts_asked_for(table):
    """A DEM blind trial draws fewer impacts (a full-scale test series has a handful); every
    series still has a test even when there are fewer impacts than the series drawn."""
    import numpy as np

    sur = fit_surrogate(table, "synthetic")
    for k in range(20):
        cases, series = truth.draw_conditions(np.random.default_rng(k), sur.ranges, "tiny", impacts=(2, 3))
        assert 2 <= len(cases) <= 3
        assert sorted(set(series)) == list(range(len(set(series))))   # series 0..n-1, none empty
    with pytest.raises(ValueError, match="impacts=1-3"):
        run_check(1, 0, sur, truth_tables=[table], impacts=(1, 3))


def test_blind_check_file_keeps_the_other_simulators_scores(tmp_path):
    """The fresh-DEM trials on the paired design go to the top of blind_check.json (issue 26,
    with `noise_source`, n_dem_trials their number), the surrogate short form's scores under
    `surrogate`; a check of one simulator keeps the other's."""
    import json

    from embank_design.gap.api import write_blind_check

    detail = tmp_path / "check" / "x.json"
    sur = {"simulator": "surrogate", "n_trials": 120, "n_dem_trials": 0, "top1_detectable": 0.8,
           "noise_source": "surrogate cross-validated error"}
    dem = {"simulator": "dem", "n_trials": 20, "n_dem_trials": 20, "top1_detectable": 0.5,
           "noise_source": "paired seed scatter"}
    path = write_blind_check(sur, detail, tmp_path)
    assert json.loads(path.read_text())["n_dem_trials"] == 0
    write_blind_check(dem, detail, tmp_path)
    out = json.loads(path.read_text())
    assert out["n_trials"] == out["n_dem_trials"] == 20 and out["top1_detectable"] == 0.5
    assert out["noise_source"] == "paired seed scatter"
    assert out["surrogate"]["n_trials"] == 120 and out["surrogate"]["top1_detectable"] == 0.8
    write_blind_check(dict(sur, top1_detectable=0.9), detail, tmp_path)
    out = json.loads(path.read_text())
    assert out["top1_detectable"] == 0.5 and out["n_dem_trials"] == 20 and out["surrogate"]["top1_detectable"] == 0.9


def test_paths_in_the_check_file_relative_or_absolute(tmp_path, monkeypatch):
    """A check's --out given relative to the working directory, with the data folder absolute (the
    session-12 failure: ValueError from Path.relative_to after 20 trials had run), is written
    relative to the data folder; a path outside it stays absolute."""
    from embank_design.gap.api import _relative

    data = tmp_path / "data"
    (data / "gap" / "check").mkdir(parents=True)
    monkeypatch.chdir(tmp_path)
    assert _relative("data/gap/check/x_observations", data) == "gap/check/x_observations"
    assert _relative(data / "gap" / "check" / "x.json", "data") == "gap/check/x.json"
    assert _relative(tmp_path / "elsewhere.json", data) == str(tmp_path / "elsewhere.json")
