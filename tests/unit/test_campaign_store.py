"""Campaign rows and the results store: inputs filled from the spec, typed values round-trip
through the CSV exactly, writes are atomic and merge concurrent writers without losing rows."""

import csv
import math
import threading

import numpy as np
import pandas as pd
import pytest

from embank_design import config
from embank_design.campaign.rows import RowError, case_row, parse_effects, format_effects
from embank_design.campaign.store import ResultStore
from embank_design.impact.schema import CAMPAIGN_COLUMNS, OUTPUT_KEYS


def _case(energy_kJ=1000.0, mass_kg=8700.0, seed=0, **kw):
    v = math.sqrt(2e3 * energy_kJ / mass_kg)
    return config.CaseSpec(block=config.BlockSpec(mass_kg=mass_kg, velocity_m_s=v), seed=seed, **kw)


def _result(case, **over):
    r = {k: 0.0 for k in OUTPUT_KEYS}
    r.update(uphill_penetration_m=np.float64(0.42), broken_bonds_geogrid=np.int64(3),
             block_stopped=np.bool_(True), collapsed=False, solver_version="t",
             spec_hash="whatever", n_disks=10, n_steps=20, ruptured_layers=0,
             broken_bonds_facing=1)
    r.update(over)
    return r


def test_case_row_fills_inputs_from_the_spec():
    case = _case(effects=(("strain_rate", 0.5), ("soil_cohesion", 2.0)), impact_height_m=2.0)
    row = case_row(case, _result(case), "my-id")
    assert tuple(row) == CAMPAIGN_COLUMNS
    assert row["case_id"] == "my-id"
    assert row["spec_hash"] == config.spec_hash(case)  # the campaign's key, not the runner's
    assert row["energy_kJ"] == 1000.0
    g = config.GeometrySpec()
    assert math.isclose(row["thickness_at_impact_m"], g.thickness_at(2.0))
    assert math.isclose(row["sp_over_h"], g.thickness_at(2.0) / 2.0)
    assert math.isclose(row["crest_width_m"], g.crest_width_m)
    assert row["effects"] == "soil_cohesion=2;strain_rate=0.5"
    assert parse_effects(row["effects"]) == case.effects
    assert type(row["uphill_penetration_m"]) is float and type(row["block_stopped"]) is bool
    assert type(row["broken_bonds_geogrid"]) is int
    assert row["reinforced"] is True and row["resolution"] == "campaign"


def test_effects_with_zero_strength_are_off():
    assert format_effects((("a", 0.0), ("b", 1.5))) == "b=1.5"


def test_case_row_refuses_incomplete_results():
    case = _case()
    r = _result(case)
    del r["collapsed"]
    with pytest.raises(RowError, match="collapsed"):
        case_row(case, r)


def test_rows_round_trip_exactly_and_pandas_reads_them(tmp_path):
    store = ResultStore(tmp_path / "c" / "x.csv")
    cases = [_case(e) for e in (500.0, 1234.5678, 3000.0)]
    rows = [case_row(c, _result(c, downhill_displacement_m=0.1 + 0.2, energy_kinetic=float("nan")))
            for c in cases]
    store.add(rows[:2])
    store.add(rows[2:])
    back = store.rows()
    assert list(back) == [r["spec_hash"] for r in rows]
    for r in rows:
        b = back[r["spec_hash"]]
        assert math.isnan(b.pop("energy_kinetic")) and math.isnan(dict(r).pop("energy_kinetic"))
        assert b == {k: v for k, v in r.items() if k != "energy_kinetic"}
    df = pd.read_csv(store.path)
    assert list(df.columns) == list(CAMPAIGN_COLUMNS) and len(df) == 3
    assert df["reinforced"].dtype == bool
    assert not list(store.path.parent.glob(".*.tmp"))


def test_same_hash_replaces_and_clashing_ids_get_a_suffix(tmp_path):
    store = ResultStore(tmp_path / "x.csv")
    a, b = _case(seed=0), _case(seed=1)
    store.add([case_row(a, _result(a), "same")])
    store.add([case_row(a, _result(a, uphill_penetration_m=0.9), "same")])
    store.add([case_row(b, _result(b), "same")])
    rows = store.rows()
    assert len(rows) == 2
    assert rows[config.spec_hash(a)]["uphill_penetration_m"] == 0.9
    assert rows[config.spec_hash(b)]["case_id"] == "same-" + config.spec_hash(b)[:6]


def test_stale_temp_file_from_a_killed_writer_is_ignored_and_removed(tmp_path):
    store = ResultStore(tmp_path / "x.csv")
    a = _case()
    store.add([case_row(a, _result(a))])
    stale = tmp_path / ".x.csv.abc123.tmp"
    stale.write_text("case_id,spec_hash\nhalf-a-row")  # what a kill mid-write leaves behind
    assert len(store.rows()) == 1
    b = _case(seed=5)
    store.add([case_row(b, _result(b))])
    assert not stale.exists() and len(store.rows()) == 2


def test_concurrent_writers_lose_no_rows(tmp_path):
    path = tmp_path / "x.csv"
    cases = [_case(seed=s) for s in range(40)]

    def writer(chunk):
        store = ResultStore(path)  # separate store objects, separate lock file handles
        for c in chunk:
            store.add([case_row(c, _result(c))])

    threads = [threading.Thread(target=writer, args=(cases[i::4],)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert set(ResultStore(path).rows()) == {config.spec_hash(c) for c in cases}
    with open(path, newline="") as f:
        assert len(list(csv.DictReader(f))) == 40


def test_failures_are_journaled_outside_the_csv(tmp_path):
    store = ResultStore(tmp_path / "x.csv")
    store.record_failure("id1", "h1", "boom")
    store.record_failure("id1", "h1", "boom again")
    assert store.errors()["h1"]["error"] == "boom again"
    assert not store.path.exists() and store.errors_path.suffix == ".jsonl"


def test_a_crash_during_a_write_leaves_the_previous_file_intact(tmp_path, monkeypatch):
    store = ResultStore(tmp_path / "x.csv")
    a, b = _case(seed=0), _case(seed=1)
    store.add([case_row(a, _result(a))])
    before = store.path.read_bytes()

    def crash(fd):  # the process dies after writing the new rows, before they are in place
        raise KeyboardInterrupt

    monkeypatch.setattr("embank_design.campaign.store.os.fsync", crash)
    with pytest.raises(KeyboardInterrupt):
        store.add([case_row(b, _result(b))])
    assert store.path.read_bytes() == before
    assert not list(tmp_path.glob(".*.tmp"))


def test_prune_deletes_stale_rows_and_gives_back_plain_ids(tmp_path):
    store = ResultStore(tmp_path / "x.csv")
    old, new, other = _case(seed=0), _case(seed=1), _case(seed=2)
    store.add([case_row(old, _result(old), "same")])
    store.add([case_row(new, _result(new), "same")])     # clashes: gets a suffix
    store.add([case_row(other, _result(other), "other")])
    assert store.prune(["same"]) == 1
    ids = {r["case_id"] for r in store.rows().values()}
    assert ids == {"same", "other"}
    assert store.rows()[config.spec_hash(new)]["case_id"] == "same"
    assert store.prune([]) == 0 and len(store.rows()) == 2
