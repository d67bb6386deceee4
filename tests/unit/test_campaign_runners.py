"""Campaign execution: the local process pool, a Dask LocalCluster and in-process runs give
identical rows; reruns resume; failures are recorded and retried; the bisection hook appends to
the same CSV. The case functions here are cheap, deterministic and module-level (they pickle)."""

import math
import os

import pytest

from embank_design import config
from embank_design.campaign.grid import expand
from embank_design.campaign.runners import CampaignError, make_case_runner, run_campaign
from embank_design.campaign.status import campaign_status
from embank_design.campaign.store import ResultStore
from embank_design.impact.schema import OUTPUT_KEYS

SPEC = {
    "defaults": {"resolution": "tiny"},
    "grid": {"energy_kJ": [500, 2000], "mass_kg": [5000, 8700]},
    "extra": [{"shape": "spherical", "mass_kg": 8700, "energy_kJ": 1000},
              {"mass_kg": 2000, "energy_kJ": 9000}],  # 95 m/s: skipped
}


def fake_case(case: config.CaseSpec) -> dict:
    """Outputs computed from the spec only: penetration ∝ E, worse for spheres, seed-dependent."""
    e_kJ = case.block.energy_J / 1e3
    pen = 1e-4 * e_kJ * (1.3 if case.block.shape == "spherical" else 1.0) * (1 + 0.01 * case.seed)
    out = {k: 0.0 for k in OUTPUT_KEYS}
    out.update(uphill_penetration_m=pen, uphill_penetration_peak_m=1.2 * pen,
               downhill_displacement_m=0.5 * pen, broken_bonds_geogrid=int(e_kJ // 100),
               broken_bonds_facing=0, ruptured_layers=0, block_stopped=True,
               collapsed=e_kJ > 1500, n_disks=100, n_steps=int(e_kJ), solver_version="fake",
               spec_hash="ignored", wall_time_s=0.0,
               worker_pid=os.getpid())  # extra key: not a column, must be dropped
    return out


def failing_on_spheres(case: config.CaseSpec) -> dict:
    if case.block.shape == "spherical":
        raise RuntimeError("solver blew up")
    return fake_case(case)


def must_not_run(case: config.CaseSpec) -> dict:
    raise AssertionError("a case already in the CSV was run again")


@pytest.fixture
def campaign():
    return expand(SPEC, "t")


def _rows(path):
    return ResultStore(path).rows()


def test_pool_dask_and_inline_give_identical_rows(tmp_path, campaign):
    import distributed  # a test dependency (pyproject [test]): no skip that would hide its loss
    inline = run_campaign(campaign, ResultStore(tmp_path / "inline.csv"), fake_case, workers=0)
    pool = run_campaign(campaign, ResultStore(tmp_path / "pool.csv"), fake_case, workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        dask = run_campaign(campaign, ResultStore(tmp_path / "dask.csv"), fake_case,
                            scheduler=cluster.scheduler_address)
    for rep in (inline, pool, dask):
        assert sorted(rep.ran) == sorted(p.case_id for p in campaign.cases) and not rep.failed
    ref = _rows(tmp_path / "inline.csv")
    assert len(ref) == 5
    assert _rows(tmp_path / "pool.csv") == ref
    assert _rows(tmp_path / "dask.csv") == ref
    row = ref[campaign.cases[0].spec_hash]
    assert row["uphill_penetration_m"] == pytest.approx(0.05) and row["collapsed"] is False


def test_rerun_resumes_and_limit_cuts(tmp_path, campaign):
    store = ResultStore(tmp_path / "t.csv")
    first = run_campaign(campaign, store, fake_case, workers=0, limit=2)
    assert len(first.ran) == 2 and first.pending_left == 3
    second = run_campaign(campaign, store, fake_case, workers=0)
    assert second.resumed == 2 and len(second.ran) == 3
    assert set(first.ran).isdisjoint(second.ran)
    third = run_campaign(campaign, store, must_not_run, workers=0)
    assert third.resumed == 5 and not third.ran and not third.failed
    assert campaign_status(campaign, store).complete


def test_failures_are_recorded_and_retried(tmp_path, campaign):
    store = ResultStore(tmp_path / "t.csv")
    rep = run_campaign(campaign, store, failing_on_spheres, workers=1)
    assert [cid for cid, _ in rep.failed] == ["sph-m8700-E1000-h3-default-R-s0-tiny"]
    assert "solver blew up" in rep.failed[0][1]
    st = campaign_status(campaign, store)
    assert [p.case_id for p in st.missing] == ["sph-m8700-E1000-h3-default-R-s0-tiny"]
    assert "solver blew up" in st.last_errors["sph-m8700-E1000-h3-default-R-s0-tiny"]
    assert [s.case_id for s in st.skipped] == ["cub-m2000-E9000-h3-default-R-s0-tiny"]
    rep2 = run_campaign(campaign, store, fake_case, workers=0)
    assert rep2.ran == ["sph-m8700-E1000-h3-default-R-s0-tiny"]
    assert campaign_status(campaign, store).complete


def test_case_runner_for_bisection_appends_and_reuses(tmp_path, campaign):
    store = ResultStore(tmp_path / "campaigns" / "t.csv")
    run_campaign(campaign, store, fake_case, workers=0, limit=1)
    run_cases = make_case_runner("t", workers=0, data_dir=tmp_path, case_fn=fake_case)
    known = campaign.cases[0].case
    v = math.sqrt(2 * 1_500_000 / 8700)
    new = config.CaseSpec(block=config.BlockSpec(mass_kg=8700, velocity_m_s=v),
                          embankment=config.EmbankmentSpec(resolution="tiny"))
    rows = run_cases([new, known])
    assert [r["spec_hash"] for r in rows] == [config.spec_hash(new), config.spec_hash(known)]
    assert rows[0]["energy_kJ"] == pytest.approx(1500.0)
    assert rows[0]["case_id"] == "cub-m8700-E1500-h3-H4.2-B5-67x67-L7-R-s0-tiny"
    assert len(store.rows()) == 2
    again = make_case_runner("t", workers=0, data_dir=tmp_path, case_fn=must_not_run)
    assert again([new]) == rows[:1]
    broken = make_case_runner("t", workers=0, data_dir=tmp_path, case_fn=failing_on_spheres)
    sphere = config.CaseSpec(block=config.BlockSpec(mass_kg=8700, velocity_m_s=v, shape="spherical"))
    with pytest.raises(CampaignError, match="solver blew up"):
        broken([sphere])


def test_one_case_per_embankment_build_is_started_first():
    from embank_design.campaign.runners import builds_first

    c = expand({"grid": {"energy_kJ": [500, 1000], "mass_kg": 5000, "reinforced": [True, False],
                         "seed": [0, 1]}})
    order = builds_first(list(c.cases))
    keys = [(p.case.embankment.reinforced, p.case.seed) for p in order]
    assert len(set(keys[:4])) == 4 and sorted(keys) == sorted(keys[:4] * 2)


def test_rows_carry_the_model_hash_and_other_models_rows_are_stale(tmp_path, campaign,
                                                                   monkeypatch):
    from embank_design.impact import provenance

    store = ResultStore(tmp_path / "campaigns" / "t.csv")
    run_campaign(campaign, store, fake_case, workers=0)
    for p in campaign.cases:
        assert store.rows()[p.spec_hash]["model_hash"] == provenance.case_model_hash(p.case)
    assert not campaign_status(campaign, store).stale

    # a recalibration (or a kernel edit): every row is of another model now
    monkeypatch.setattr(provenance, "case_model_hash", lambda case: "recalibrated")
    st = campaign_status(campaign, store)
    assert sorted(st.stale) == sorted(p.case_id for p in campaign.cases)
    assert not st.done and len(st.missing) == 5 and st.model_hashes == ("recalibrated",)
    rep = run_campaign(campaign, store, fake_case, workers=0, limit=2)
    assert rep.resumed == 0 and rep.stale == 2 and len(rep.ran) == 2
    assert len(store.rows()) == 5, "a rerun replaces the stale row of its case: one row per case"
    assert len(campaign_status(campaign, store).stale) == 3
    rep = run_campaign(campaign, store, fake_case, workers=0)
    assert rep.resumed == 2 and rep.stale == 3
    assert {r["model_hash"] for r in store.rows().values()} == {"recalibrated"}
    assert run_campaign(campaign, store, must_not_run, workers=0).resumed == 5

    # the bisection hook does not reuse a row of another model either
    monkeypatch.setattr(provenance, "case_model_hash", lambda case: "newer")
    known = campaign.cases[0].case
    with pytest.raises(CampaignError, match="run again"):
        make_case_runner("t", workers=0, data_dir=tmp_path, case_fn=must_not_run)([known])
    run_cases = make_case_runner("t", workers=0, data_dir=tmp_path, case_fn=fake_case)
    assert run_cases([known])[0]["model_hash"] == "newer"


def test_rows_without_a_model_hash_are_stale(tmp_path, campaign):
    import pandas as pd

    store = ResultStore(tmp_path / "t.csv")
    run_campaign(campaign, store, fake_case, workers=0)
    old = pd.read_csv(store.path).drop(columns="model_hash")  # a CSV from before model hashes
    old.to_csv(store.path, index=False)
    st = campaign_status(campaign, store)
    assert len(st.stale) == 5 and not st.done
    assert run_campaign(campaign, store, fake_case, workers=0).stale == 5


def test_status_reports_the_wall_time_per_case(tmp_path, campaign):
    from embank_design.campaign.status import status_dict, status_lines

    store = ResultStore(tmp_path / "c.csv")
    run_campaign(campaign, store, fake_case, workers=0)
    st = campaign_status(campaign, store)
    assert st.wall_times["n"] == len(campaign.cases) and st.wall_times["max_s"] == 0.0  # fake_case's 0 s
    assert any(line.startswith("wall time per case (") for line in status_lines(st))
    assert status_dict(st)["case_wall_time_s"]["over_target"] == 0
