"""The shipped tiny campaign run for real (DEM, resolution "tiny") through a 1-worker pool.

With EMBANK_SLOW_SHORT=1 (CI) only the first case runs.
"""

import dataclasses
import math
import os
from pathlib import Path

import pytest

from embank_design.campaign.grid import load_campaign
from embank_design.campaign.runners import run_campaign
from embank_design.campaign.store import ResultStore

TINY = Path(__file__).resolve().parents[2] / "data" / "campaigns" / "tiny.toml"


@pytest.mark.slow
def test_tiny_campaign_runs_for_real_and_resumes(tmp_path):
    campaign = load_campaign(TINY)
    limit = 1 if os.environ.get("EMBANK_SLOW_SHORT") else None
    store = ResultStore(tmp_path / "campaigns" / "tiny.csv")
    report = run_campaign(campaign, store, workers=1, limit=limit)
    assert not report.failed, report.failed
    expected = campaign.cases[:limit] if limit else campaign.cases
    rows = store.rows()
    assert set(rows) == {p.spec_hash for p in expected}
    for p in expected:
        row = rows[p.spec_hash]
        assert row["case_id"] == p.case_id and row["resolution"] == "tiny"
        assert row["n_disks"] > 0 and row["n_steps"] > 0
        for key in ("uphill_penetration_m", "downhill_displacement_m"):
            assert row[key] is not None and math.isfinite(row[key]) and row[key] >= 0.0
        assert isinstance(row["block_stopped"], bool) and isinstance(row["collapsed"], bool)
    # resume over exactly the cases run above (with `limit`, a rerun of the whole grid would take
    # the next missing case): nothing reruns, nothing is duplicated
    again = run_campaign(dataclasses.replace(campaign, cases=tuple(expected)), store, workers=1)
    assert not again.ran and again.resumed == len(expected)
    assert len(store.rows()) == len(expected)
