"""`embank-design gap diagnose/check` from the command line (synthetic campaign, no DEM), and one
tiny DEM run showing an effect moves the outputs in its documented direction (slow)."""

import json

import pytest
from typer.testing import CliRunner

from embank_design.cli import app
from tests.unit import gap_synthetic as syn

runner = CliRunner()


@pytest.fixture()
def data_dir(tmp_path):
    (tmp_path / "campaigns").mkdir()
    syn.campaign_table().to_csv(tmp_path / "campaigns" / "synthetic.csv", index=False)
    syn.observations({"three_d_spreading": 2.0}).to_csv(tmp_path / "obs.csv", index=False)
    return tmp_path


def test_diagnose_json(data_dir):
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(data_dir / "obs.csv"), "--surrogate", "synthetic",
                              "--fast", "--data-dir", str(data_dir), "--json", "--out", str(data_dir / "out")])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert {"where", "effects", "best_effect", "ambiguous", "shrink"} <= set(out)
    assert out["best_effect"] == "three_d_spreading"
    assert (data_dir / "gap" / "obs.json").is_file()               # for the report
    for name in ("gap_residuals", "gap_effect_scores", "gap_parity"):
        assert (data_dir / "out" / f"{name}.png").is_file() and (data_dir / "out" / f"{name}.json").is_file()


def test_diagnose_table(data_dir):
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(data_dir / "obs.csv"), "--surrogate", "synthetic",
                              "--fast", "--data-dir", str(data_dir)])
    assert res.exit_code == 0, res.output
    assert "Which: effects ranked" in res.output and "How far" in res.output


def test_bad_input_exits_2(data_dir):
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(data_dir / "nope.csv"), "--data-dir", str(data_dir)])
    assert res.exit_code == 2 and "observed=" in res.output
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(data_dir / "obs.csv"), "--kind", "dreamt"])
    assert res.exit_code == 2 and "kind=" in res.output
    res = runner.invoke(app, ["gap", "check", "--trials", "0"])
    assert res.exit_code == 2 and "trials=0" in res.output


def test_check_short_form(data_dir):
    res = runner.invoke(app, ["gap", "check", "--trials", "4", "--seed", "2", "--surrogate", "synthetic",
                              "--data-dir", str(data_dir), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["trials"] == 4 and "top1_single" in out and "false_positive_rate" in out
    assert (data_dir / "gap" / "check" / "check_surrogate_synthetic.json").is_file()
    # DESIGN §12: the scores, keyed as named, in data/gap/blind_check.json: the numbers of the
    # trials run (the detail file's records, counted again), not just their keys
    from embank_design.gap.api import BLIND_CHECK_KEYS

    short = json.loads((data_dir / "gap" / "blind_check.json").read_text())
    detail = json.loads((data_dir / "gap" / "check" / "check_surrogate_synthetic.json").read_text())
    assert len(detail["trials_detail"]) == 4
    for k in BLIND_CHECK_KEYS:
        if k != "n_dem_trials":
            assert short[k] == detail[k], k
    again = syn.recount(detail)
    for k in ("top1_detectable", "n_detectable", "wrong_commit_rate", "false_positive_rate"):
        assert short[k] == pytest.approx(again[k], abs=1e-12), k
    assert syn.nonzero(short["confusion"]) == again["confusion"]
    assert short["n_trials"] == 4 and short["n_dem_trials"] == 0 and short["seed"] == 2
    assert out["top1_single"] == pytest.approx(again["top1_single"], abs=1e-12)
    # detectability: one row per library effect, each the dose the noise lets one see at 500 kJ
    assert set(short["detectability"]) == set(detail["detectability"]) and short["detectability"]
    assert all("500 kJ" in row for row in short["detectability"].values())
    # the surrogate's own cross-validated error, as cross_validated_error gives it on the campaign
    from embank_design.gap.surrogate import cross_validated_error
    cv = cross_validated_error(syn.campaign_table(), "synthetic")
    for o in ("uphill_penetration_m", "downhill_displacement_m"):
        assert short["surrogate_cv"][o]["cv_rms_log"] == pytest.approx(cv[o]["cv_rms_log"], rel=1e-9)
    res = runner.invoke(app, ["gap", "check", "--trials", "4", "--seed", "2", "--surrogate", "synthetic",
                              "--data-dir", str(data_dir)])
    assert "DESIGN §10 scores" in res.output and "wrong committed answers" in res.output


@pytest.mark.slow
def test_three_d_spreading_reduces_the_footprint_in_the_dem():
    """One tiny impact with and without 3D spreading (the activated length tripled): the slice
    carries a third of the mass per metre, so the footprint and the bulge must both be smaller."""
    from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec
    from embank_design.impact.runner import run_case

    small = GeometrySpec(height_m=2.4, base_width_m=3.5, n_layers=4)   # effects_tiny.toml's section
    # B's prior kappa, as the tiny impact checks (tests/check/test_tiny_impact.py): at the shipped
    # kappa 20 this 50 kJ block carries 69 kg/m and its bulge (2 cm) is at the at-rest noise
    base = CaseSpec(embankment=EmbankmentSpec(geometry=small, resolution="tiny"), block=BlockSpec(1000.0, 10.0),
                    impact_height_m=1.5, max_time_s=1.0, slice_parameter=5.5)
    spread = CaseSpec(embankment=base.embankment, block=base.block, impact_height_m=1.5, max_time_s=1.0,
                      slice_parameter=5.5, effects=(("three_d_spreading", 2.0),))
    a, b = run_case(base), run_case(spread)
    assert b["uphill_penetration_peak_m"] < a["uphill_penetration_peak_m"]
    assert b["downhill_displacement_m"] < a["downhill_displacement_m"]


# ---- the paired design (issue 26): the synthetic simulator stands in for the DEM -------------------
@pytest.fixture()
def paired_dir(tmp_path, monkeypatch):
    """A data dir with the synthetic surrogate campaign as 'effects' and the synthetic simulator
    named for the paired design's runs (and the blind check's truths)."""
    from embank_design.gap.paired import CASE_FUNCTION_ENV

    monkeypatch.setenv(CASE_FUNCTION_ENV, "tests.unit.gap_synthetic:paired_case")
    (tmp_path / "campaigns").mkdir()
    syn.campaign_table(force=True).to_csv(tmp_path / "campaigns" / "effects.csv", index=False)
    return tmp_path


def test_diagnose_runs_the_paired_design_by_default(paired_dir):
    from embank_design.gap.observations import normalise
    from embank_design.gap.pool import pool_frame
    from tests.unit.test_gap_paired import GEOMETRY, observations

    observations(normalise(pool_frame(GEOMETRY)), {"strain_rate": 1.0}).iloc[:4].to_csv(paired_dir / "o.csv", index=False)
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(paired_dir / "o.csv"), "--data-dir", str(paired_dir),
                              "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert {"where", "effects", "best_effect", "ambiguous", "shrink"} <= set(out)       # DESIGN §12
    assert out["noise_source"] == "paired seed scatter"
    assert out["design"]["n_runs"] == out["design"]["n_runs_needed"] == 4 * 3 * 15
    assert out["design"]["n_runs_run_now"] == 4 * 3 * 15
    rows = {(e["test_id"], e["output"]) for e in out["noise_per_row"]}
    assert len({t for t, _ in rows}) == 4 and all(e["total_sd"] > e["seed_sd"] > 0 for e in out["noise_per_row"])
    assert "paired DEM design (2d, resolution campaign, seeds 0,1,2): 180 runs, 0 already in" in res.stderr
    assert out["best_effect"] == "strain_rate"
    # kept as rows: a second diagnosis runs nothing
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(paired_dir / "o.csv"), "--data-dir", str(paired_dir),
                              "--json"])
    assert json.loads(res.stdout.strip().splitlines()[-1])["design"]["n_runs_run_now"] == 0
    assert "180 already in gap_paired_campaign, 0 to run" in res.stderr


def test_header_only_csv_and_3d_are_one_line_errors(paired_dir):
    syn.observations({}).to_csv(paired_dir / "obs.csv", index=False)
    head = paired_dir / "head.csv"
    head.write_text((paired_dir / "obs.csv").read_text().splitlines()[0] + "\n")
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(head), "--data-dir", str(paired_dir)])
    assert res.exit_code == 2 and "no data rows" in res.stderr and len(res.stderr.strip().splitlines()) == 2
    assert "Traceback" not in res.output
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(paired_dir / "obs.csv"), "--model", "3d",
                              "--data-dir", str(paired_dir)])
    assert res.exit_code == 2 and "error: model=3d" in res.stderr
    res = runner.invoke(app, ["gap", "diagnose", "--observed", str(paired_dir / "obs.csv"), "--seeds", "0,1"])
    assert res.exit_code == 2 and "seeds='0,1'" in res.stderr
    res = runner.invoke(app, ["gap", "check", "--simulator", "dem", "--rows", "9"])
    assert res.exit_code == 2 and "rows=9 is outside the valid range [3, 6]" in res.stderr
    res = runner.invoke(app, ["gap", "check", "--simulator", "dem", "--design-seeds", "0,1,4"])
    assert res.exit_code == 2 and "design_seeds='0,1,4'" in res.stderr and "none of the trials' 3, 4" in res.stderr


def test_check_dem_on_the_paired_design(paired_dir):
    res = runner.invoke(app, ["gap", "check", "--simulator", "dem", "--trials", "4", "--data-dir", str(paired_dir)])
    assert res.exit_code == 0, res.output
    short = json.loads((paired_dir / "gap" / "blind_check.json").read_text())
    from embank_design.gap.api import BLIND_CHECK_KEYS

    assert set(BLIND_CHECK_KEYS) <= set(short) and short["noise_source"] == "paired seed scatter"
    assert short["n_trials"] == short["n_dem_trials"] == 4
    assert short["design_runs"] == 6 * 3 * 15 and short["observation_runs"] == 4 * 5
    # the trials' observations are fresh runs on seeds the design does not use
    import pandas as pd

    obs_runs = pd.read_csv(paired_dir / "gap" / "runs" / "campaigns" / "gap_check_paired_campaign.csv")
    assert set(obs_runs["seed"]) <= {3, 4}
    design = pd.read_csv(paired_dir / "gap" / "runs" / "campaigns" / "gap_paired_campaign.csv")
    assert set(design["seed"]) == {0, 1, 2} and len(design) == 270
    # both noises side by side in the detectability table
    row = short["detectability"]["strain_rate"]
    cell = next(iter(next(iter(row.values())).values()))
    assert cell["paired_noise_log"] > 0 and cell["surrogate_noise_log"] > 0
    assert "paired seed scatter vs surrogate noise" in res.output and "DESIGN §10 scores" in res.output
    # the shrink's two ceilings, per single-effect trial and as medians over the detectable ones
    assert {"median_shrink_oracle", "median_shrink_noise_ceiling"} <= set(short)
    detail = json.loads((paired_dir / short["detail"]).read_text())
    for t in detail["trials_detail"]:
        single = t["kind"] == "one" and next(iter(t["truth"])) != "foundation_compliance"
        assert (t["oracle_shrink_ratio"] is not None) == single
        assert (t["noise_shrink_ceiling_ratio"] is not None) == single
    assert "its ceilings" in res.output


def test_check_with_more_design_seeds_reuses_the_first_seeds_rows(paired_dir):
    """--design-seeds 0,1,2,5 after the default design: only seed 5's runs are new, the file is
    named for k = 4, and the noise of a 4-seed mean is used."""
    res = runner.invoke(app, ["gap", "check", "--simulator", "dem", "--trials", "2", "--data-dir", str(paired_dir)])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["gap", "check", "--simulator", "dem", "--trials", "2", "--design-seeds", "0,1,2,5",
                              "--data-dir", str(paired_dir)])
    assert res.exit_code == 0, res.output
    assert "360 runs, 270 already in gap_paired_campaign, 90 to run" in res.stderr
    out = json.loads((paired_dir / "gap" / "check" / "check_dem_paired_campaign_k4.json").read_text())
    assert out["design"]["seeds"] == [0, 1, 2, 5] and out["design_runs"] == 360


def test_a_killed_campaign_resolution_check_resumes_from_its_rows(tmp_path):
    """`gap check --simulator dem --resolution campaign` killed (SIGKILL) in the middle of the paired
    design, then run again: the rerun says how many runs it found, runs only the others, and the
    design ends with one row per case (the rows kept as they finish, keyed by spec and model hash)."""
    import os
    import subprocess
    import sys
    import time
    from pathlib import Path

    import pandas as pd

    from embank_design.gap.paired import CASE_FUNCTION_ENV

    root = Path(__file__).resolve().parents[2]
    (tmp_path / "campaigns").mkdir()
    syn.campaign_table(force=True).to_csv(tmp_path / "campaigns" / "effects.csv", index=False)
    log = tmp_path / "calls.log"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]),
               **{CASE_FUNCTION_ENV: "tests.unit.gap_synthetic:slow_paired_case", syn.CALL_LOG_ENV: str(log),
                  syn.SLEEP_ENV: "0.02"})
    cmd = [sys.executable, "-m", "embank_design.cli", "gap", "check", "--simulator", "dem", "--trials", "2",
           "--resolution", "campaign", "--workers", "1", "--data-dir", str(tmp_path),
           "--out", str(tmp_path / "check.json")]
    design_csv = tmp_path / "gap" / "runs" / "campaigns" / "gap_paired_campaign.csv"

    def stored() -> int:
        try:
            return len(pd.read_csv(design_csv)) if design_csv.is_file() else 0
        except pd.errors.EmptyDataError:
            return 0

    first = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while stored() < 30 and first.poll() is None and time.monotonic() - t0 < 300:
        time.sleep(0.05)
    first.kill()
    first.wait()
    time.sleep(1.5)                     # the worker dies with its parent (executors._exit_with_parent)
    kept = pd.read_csv(design_csv)
    n_kept = len(kept)
    assert 30 <= n_kept < 270, f"the first run was not killed in the design ({n_kept} rows)"
    assert kept["spec_hash"].is_unique
    calls_before = len(log.read_text().splitlines())
    assert not (tmp_path / "check.json").exists()

    second = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr
    assert (f"paired DEM design (2d, resolution campaign, seeds 0,1,2): 270 runs, {n_kept} already in "
            f"gap_paired_campaign, {270 - n_kept} to run") in second.stderr
    design = pd.read_csv(design_csv)
    assert len(design) == 270 and design["spec_hash"].is_unique
    rerun = log.read_text().splitlines()[calls_before:]
    rerun_design = [h for h in rerun if h in set(design["spec_hash"])]
    assert len(rerun_design) == 270 - n_kept                     # each missing case once ...
    assert not set(rerun_design) & set(kept["spec_hash"])        # ... and no kept one again
    assert json.loads((tmp_path / "check.json").read_text())["design_runs_run_now"] == 270 - n_kept


def test_the_detectability_table_reads_the_designs_rows(paired_dir):
    """`python -m embank_design.gap.detectability`: the paired design's rows at pool conditions
    (run with --run, or refused without it while missing) give the seed scatter and the shift /
    noise per effect at the top of its prior, the surrogate's noise beside it."""
    import pandas as pd

    from embank_design.gap import detectability as det
    from embank_design.gap.paired import DESIGN_STRENGTHS

    out = paired_dir / "det.json"
    args = ["--resolution", "campaign", "--compare", "", "--rows", "0", "--data-dir", str(paired_dir), "--out", str(out)]
    assert det.main(args) == 2 and not out.exists()          # the runs are not stored yet
    assert det.main(args + ["--run"]) == 0
    assert len(pd.read_csv(paired_dir / "gap" / "runs" / "campaigns" / "gap_paired_campaign.csv")) == 45
    t = json.loads(out.read_text())
    assert t["pool_rows"] == [0] and t["conditions"][0]["test_id"] == "P0-0"
    sc = t["conditions"][0]["seed_scatter_log"]["campaign"]
    assert sc["pooled_sd"]["uphill_penetration_m"] > 0 and len(sc["baseline_outcomes"]) == 3
    assert {r["effect"] for r in t["table"]} == set(DESIGN_STRENGTHS)
    for r in t["table"]:
        c = r["campaign"]
        if c["output"] is not None:
            assert c["shift_over_paired_noise"] == pytest.approx(abs(c["shift_log"]) / c["paired_noise_log"])
            if c["surrogate_noise_log"] is not None:      # the synthetic surrogate fits two outputs
                assert c["shift_over_surrogate_noise"] == pytest.approx(abs(c["shift_log"]) / c["surrogate_noise_log"])
    assert det.main(args) == 0                               # stored now: nothing to run
