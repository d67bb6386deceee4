"""`embank-design campaign run/status` end to end with cheap fake case functions, including a
campaign SIGKILLed mid-run and resumed: the CSV stays valid, nothing is lost or duplicated."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from embank_design import config
from embank_design.campaign.grid import load_campaign
from embank_design.campaign.store import ResultStore
from embank_design.cli import app
from embank_design.impact.schema import CAMPAIGN_COLUMNS, OUTPUT_KEYS

HERE = Path(__file__).resolve().parent
TINY = HERE.parents[1] / "data" / "campaigns" / "tiny.toml"
MODULE = __name__  # 'test_cli_campaign' or 'tests.integration.test_cli_campaign'
IMPORT_ROOT = Path(__file__).resolve().parents[MODULE.count(".")]  # put on PYTHONPATH for workers

EIGHT = """
[defaults]
resolution = "tiny"
[grid]
energy_kJ = [500, 1000, 1500, 2000]
mass_kg = [5000, 8700]
"""


def _outputs(case: config.CaseSpec, version: str) -> dict:
    e_kJ = case.block.energy_J / 1e3
    out = {k: 0.0 for k in OUTPUT_KEYS}
    out.update(uphill_penetration_m=1e-4 * e_kJ, downhill_displacement_m=5e-5 * e_kJ,
               broken_bonds_geogrid=0, broken_bonds_facing=0, ruptured_layers=0,
               block_stopped=True, collapsed=False, n_disks=1, n_steps=1,
               solver_version=version, spec_hash="x")
    return out


def fast_fake(case: config.CaseSpec) -> dict:
    return _outputs(case, "fast")


def slow_fake(case: config.CaseSpec) -> dict:
    time.sleep(0.6)
    return _outputs(case, "slow")


def sleepy_fake(case: config.CaseSpec) -> dict:
    """Marks its worker as busy (a file named by its pid), then sleeps far past any test."""
    (Path(os.environ["EMBANK_TEST_BUSY_DIR"]) / str(os.getpid())).touch()
    time.sleep(120)
    return _outputs(case, "sleepy")


runner = CliRunner()


def test_run_then_status_on_tiny(tmp_path, monkeypatch):
    monkeypatch.setenv("EMBANK_DATA_DIR", str(tmp_path))
    res = runner.invoke(app, ["campaign", "run", str(TINY), "--workers", "0",
                              "--case-function", f"{MODULE}:fast_fake"])
    assert res.exit_code == 0, res.output
    assert "4 cases, 1 skipped" in res.output and "ran 4, failed 0, already done 0" in res.output
    assert "wall time per case (4 cases run, one core each)" in res.output  # DESIGN §11's figure
    df = pd.read_csv(tmp_path / "campaigns" / "tiny.csv")
    assert list(df.columns) == list(CAMPAIGN_COLUMNS) and len(df) == 4
    assert df["spec_hash"].is_unique and (df["resolution"] == "tiny").all()

    res = runner.invoke(app, ["campaign", "status", str(TINY), "--json"])
    assert res.exit_code == 0, res.output
    st = json.loads(res.output)
    assert st["complete"] and st["n_done"] == 4 and not st["missing"]
    assert st["skipped"][0]["case_id"] == "cub-m2000-E9000-h3-default-R-s0-tiny"
    assert st["case_wall_time_s"]["n"] == 4

    res = runner.invoke(app, ["campaign", "run", str(TINY), "--workers", "0",
                              "--case-function", f"{MODULE}:fast_fake"])
    assert "ran 0, failed 0, already done 4" in res.output


def test_status_counts_stale_rows_and_run_replaces_them(tmp_path, monkeypatch):
    monkeypatch.setenv("EMBANK_DATA_DIR", str(tmp_path))
    args = ["campaign", "run", str(TINY), "--workers", "0", "--case-function", f"{MODULE}:fast_fake"]
    assert runner.invoke(app, args).exit_code == 0
    csv_path = tmp_path / "campaigns" / "tiny.csv"
    df = pd.read_csv(csv_path, dtype={"model_hash": str})
    current = df.loc[0, "model_hash"]
    df.loc[:1, "model_hash"] = "0ld"     # two rows of another model
    df.loc[2, "model_hash"] = None       # and one from before rows had a model hash
    df.to_csv(csv_path, index=False)

    res = runner.invoke(app, ["campaign", "status", str(TINY)])
    assert res.exit_code == 0, res.output
    assert "1/4 cases done, 3 missing" in res.output
    assert f"3 stale rows: computed with another model than the current one (model_hash {current})" \
        in res.output
    st = json.loads(runner.invoke(app, ["campaign", "status", str(TINY), "--json"]).output)
    assert st["n_stale"] == 3 and st["model_hashes"] == [current] and not st["complete"]

    res = runner.invoke(app, args)
    assert "ran 3, failed 0, already done 1; 3 of the cases run replaced stale rows" in res.output
    df = pd.read_csv(csv_path, dtype={"model_hash": str})
    assert len(df) == 4 and (df["model_hash"] == current).all()


def test_status_lists_missing_and_skipped(tmp_path):
    res = runner.invoke(app, ["campaign", "status", str(TINY), "--data-dir", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "0/4 cases done, 4 missing, 1 skipped" in res.output
    assert "velocity 94.9 m/s outside [5, 45] m/s" in res.output


@pytest.mark.parametrize("args, words", [
    (["run", "tiny", "--workers", "-1"], "workers=-1 is outside the valid range"),
    (["run", "tiny", "--limit", "-3"], "limit=-3 is outside the valid range"),
    (["run", "tiny", "--scheduler", "localhost"], "scheduler='localhost'"),
    (["run", "no-such-campaign"], "campaign='no-such-campaign'"),
    (["status", "no-such-campaign"], "campaign='no-such-campaign'"),
    (["run", "tiny", "--case-function", "nomodule"], "case_function='nomodule'"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, words):
    res = runner.invoke(app, ["campaign", *args, "--data-dir", str(tmp_path)])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], res.output


def test_bad_spec_file_exits_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid]\nmass_kg = [5000]\n")
    res = runner.invoke(app, ["campaign", "run", str(bad), "--data-dir", str(tmp_path)])
    assert res.exit_code == 2 and "exactly two of" in res.output


def _rows_now(path: Path) -> int:
    try:
        return len(ResultStore(path).rows())
    except FileNotFoundError:
        return 0


def test_killed_campaign_resumes_without_loss_or_duplicates(tmp_path):
    spec = tmp_path / "eight.toml"
    spec.write_text(EIGHT)
    csv_path = tmp_path / "campaigns" / "eight.csv"
    env = {**os.environ, "EMBANK_DATA_DIR": str(tmp_path),
           "PYTHONPATH": os.pathsep.join([str(IMPORT_ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "embank_design.cli", "campaign", "run", str(spec), "--workers", "2",
         "--case-function", f"{MODULE}:slow_fake"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while _rows_now(csv_path) < 2:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "campaign wrote no rows in 60 s"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its workers, mid-campaign
        proc.wait()

    before = pd.read_csv(csv_path)  # still a valid CSV with complete rows only
    assert 2 <= len(before) < 8, "the kill should land mid-campaign"
    assert before["spec_hash"].is_unique and before["case_id"].is_unique
    assert (before["solver_version"] == "slow").all()
    assert before[list(OUTPUT_KEYS)].notna().all().all()

    res = runner.invoke(app, ["campaign", "run", str(spec), "--data-dir", str(tmp_path),
                              "--workers", "0", "--case-function", f"{MODULE}:fast_fake"])
    assert res.exit_code == 0, res.output
    assert f"ran {8 - len(before)}, failed 0, already done {len(before)}" in res.output

    after = pd.read_csv(csv_path)
    grid = {p.spec_hash for p in load_campaign(spec).cases}
    assert len(after) == 8 and set(after["spec_hash"]) == grid and after["case_id"].is_unique
    kept = after.set_index("spec_hash").loc[before["spec_hash"], "solver_version"]
    assert (kept == "slow").all(), "rows finished before the kill must not be rerun"


def _alive(pid: int) -> bool:
    try:
        return not Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_stopping_a_campaign_stops_its_workers(tmp_path, sig):
    """SIGKILL, SIGTERM or Ctrl-C of `campaign run` (the parent only, not its process group)
    while both workers are in a case: no worker survives it for more than a few seconds."""
    spec = tmp_path / "two.toml"
    spec.write_text(EIGHT)
    busy = tmp_path / "busy"
    busy.mkdir()
    env = {**os.environ, "EMBANK_DATA_DIR": str(tmp_path), "EMBANK_TEST_BUSY_DIR": str(busy),
           "PYTHONPATH": os.pathsep.join([str(IMPORT_ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "embank_design.cli", "campaign", "run", str(spec), "--workers", "2",
         "--case-function", f"{MODULE}:sleepy_fake"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(workers) < 2:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the workers did not start a case in 60 s"
            time.sleep(0.05)
            workers = [int(p.name) for p in busy.iterdir()]
        assert all(_alive(w) for w in workers)
        os.kill(proc.pid, sig)
        proc.wait(timeout=20)
        deadline = time.monotonic() + 5
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        survivors = [w for w in workers if _alive(w)]
        assert not survivors, f"workers {survivors} outlived the campaign ({sig.name})"
    finally:
        for pid in [proc.pid, *workers]:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        proc.wait()


def ends_by_energy(case: config.CaseSpec) -> dict:
    """Runs above 1000 kJ 'reach their maximum time'."""
    out = _outputs(case, "fast")
    out["ended_by"] = "max_time" if case.block.energy_J > 1.0e6 else "rest"
    return out


def test_prune_by_how_runs_ended_then_run_them_again(tmp_path, monkeypatch):
    """After a change of how runs end, the rows whose verdict it can change are deleted and run
    again; the others stay."""
    monkeypatch.setenv("EMBANK_DATA_DIR", str(tmp_path))
    res = runner.invoke(app, ["campaign", "run", str(TINY), "--workers", "0", "--case-function", f"{MODULE}:ends_by_energy"])
    assert res.exit_code == 0, res.output
    df = pd.read_csv(tmp_path / "campaigns" / "tiny.csv")
    n_max = int((df["ended_by"] == "max_time").sum())
    assert 0 < n_max < len(df)
    res = runner.invoke(app, ["campaign", "prune", str(TINY), "--ended-by", "max_time"])
    assert res.exit_code == 0, res.output
    assert f"{n_max} that ended by max_time" in res.output
    left = pd.read_csv(tmp_path / "campaigns" / "tiny.csv")
    assert len(left) == len(df) - n_max and (left["ended_by"] == "rest").all()
    res = runner.invoke(app, ["campaign", "run", str(TINY), "--workers", "0", "--case-function", f"{MODULE}:fast_fake"])
    assert f"ran {n_max}, failed 0, already done {len(left)}" in res.output, res.output
    res = runner.invoke(app, ["campaign", "prune", str(TINY), "--ended-by", "sideways"])
    assert res.exit_code == 2 and "ended_by='sideways' is not one of rest, clear" in res.output
