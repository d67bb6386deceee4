"""Issue 25 item 10: the pictures of one impact, checked on their numbers (the tiny impact of
test_tiny_impact.py): the block drawn where the state has it, both panels on one extent, the
time histories from first contact with the impact in them, broken bonds as a light layer with
their count, and the two penetration measures told apart."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from embank_design.cli import app
from embank_design.impact.pictures import history_figure, section_figure, write_pictures
from embank_design.impact.runner import MIN_TIME_S, RECORD_FINE_S, run_impact
from embank_design.plots.impact_snapshots import BROKEN_STYLE, drawn_block_centre
from tests.check.test_tiny_impact import _case

# the tiny case of test_tiny_impact.py through the command line (same build: 2.4 m, 4 layers)
CLI_ARGS = ["simulate", "--mass", "500", "--velocity", "6", "--height", "2.4", "--base-width", "3.5",
            "--impact-height", "1.5", "--resolution", "tiny", "--slice-parameter", "5.5", "--max-time", "3"]
ENERGY = ("kinetic", "friction", "damping", "bond_breakage", "elastic", "gravity", "side_shear")


@pytest.fixture(scope="module")
def run():
    return run_impact(_case(), pictures=True)


@pytest.fixture(scope="module")
def plain():
    return run_impact(_case())


def test_pictures_do_not_change_the_run(run, plain):
    # the footprint history and the energy sampled at every record only read the state
    diff = {k for k in plain.outputs if plain.outputs[k] != run.outputs[k]}
    assert diff == {"wall_time_s"}
    # without pictures the energy split also starts at the first records (every 10th record)
    t = np.asarray(plain.history["kinetic"])[:, 0]
    assert t[0] < 10 * RECORD_FINE_S and np.sum(t < MIN_TIME_S) > 0.9 * MIN_TIME_S / (10 * RECORD_FINE_S)
    assert len(plain.history["footprint"]) == 0


def test_block_is_drawn_where_the_state_has_it(run):
    fig, numbers = section_figure(run)
    centre = run.after["block_centre"]
    np.testing.assert_allclose(numbers["block_centre_m"], centre, rtol=0, atol=1e-12)
    np.testing.assert_allclose(drawn_block_centre(fig.axes[1]), centre, rtol=0, atol=1e-9)
    # the clump's centre is the last point of the drawn path, and the members' mean
    np.testing.assert_allclose(run.after["block_xy"].mean(axis=0), centre, atol=1e-9)
    np.testing.assert_allclose([run.history["bx"][-1], run.history["by"][-1]], centre, atol=1e-12)
    # the tiny block ends on the uphill ground (at rest, 'clear'): no gap to say
    assert numbers["block_clearance_m"] == pytest.approx(0.0, abs=5e-3)
    assert "in flight" not in fig.axes[1].get_title()


def test_both_panels_share_one_extent_that_holds_the_block(run):
    fig, numbers = section_figure(run)
    before, after = fig.axes[0], fig.axes[1]
    assert before.get_xlim() == after.get_xlim() == tuple(numbers["xlim_m"])
    assert before.get_ylim() == after.get_ylim() == tuple(numbers["ylim_m"])
    bb = before.get_position().bounds, after.get_position().bounds
    assert bb[0][2] == pytest.approx(bb[1][2], rel=1e-6)   # same width (one colour bar for both)
    xy, r = run.after["block_xy"], run.after["block_r"]
    assert numbers["xlim_m"][0] <= (xy[:, 0] - r).min() and (xy[:, 0] + r).max() <= numbers["xlim_m"][1]
    assert numbers["ylim_m"][0] <= (xy[:, 1] - r).min() and (xy[:, 1] + r).max() <= numbers["ylim_m"][1]


def test_broken_bonds_are_a_light_layer_with_their_count(run):
    fig, numbers = section_figure(run)
    out = run.outputs
    light = [ln for ln in fig.axes[1].lines if ln.get_label().startswith("broken bonds, fill")]
    assert len(light) == 1
    ln = light[0]
    assert len(ln.get_xdata()) == out["broken_bonds_soil"] > 100
    assert f"({out['broken_bonds_soil']})" in ln.get_label()
    assert ln.get_alpha() <= 0.5 and ln.get_markersize() <= 1.5 and ln.get_linestyle() == "None"
    assert numbers["broken_bonds"] == out["broken_bonds_soil"] + out["broken_bonds_geogrid"] + out["broken_bonds_facing"]
    # at most 2 % of the tiny section hidden (337 marks); the README case's 2400: unit test
    assert numbers["broken_bond_cover_fraction"] < 0.02
    assert numbers["broken_bond_style"] == BROKEN_STYLE
    # the geogrids stay in their own colour over the shaded fill
    colls = fig.axes[1].collections
    assert len(colls) == 2 and colls[0].get_array() is not None and colls[1].get_array() is None


def test_time_histories_start_at_first_contact_and_hold_the_impact(run):
    fig, table = history_figure(run)
    out, hist = run.outputs, run.history
    t0 = hist["first_contact_s"]
    duration = out["impact_duration_s"]
    assert t0 == pytest.approx(hist["penetration_end_s"] - duration, abs=1e-15)
    # the table starts at the record at (or just before) first contact
    assert table.t_since_contact_s.iloc[0] <= 0.0 < table.t_since_contact_s.iloc[1]
    assert -table.t_since_contact_s.iloc[0] < 3e-4
    # the impact has its energy samples (every record: 0.24 ms here), not one per 2.4 ms
    during = table[(table.t_since_contact_s >= 0) & (table.t_since_contact_s <= duration)]
    assert during.energy_kinetic.notna().sum() >= 0.9 * len(during) > 50
    assert table.energy_kinetic.iloc[1] == pytest.approx(1.0, abs=1e-4)
    # the peak penetration is in the plotted series (the zoom) and the elastic energy's peak too
    zoom = fig.axes[2]   # axes are row-major: (velocity, velocity), (penetration, ...), (energy, ...)
    depth = next(ln for ln in zoom.lines if ln.get_label().startswith("block's deepest"))
    x, y = np.asarray(depth.get_xdata()), np.asarray(depth.get_ydata())
    assert x[0] <= 0.0 and y[x <= duration * 1e3 + 1e-9].max() == out["uphill_penetration_peak_m"]
    assert zoom.get_xlim()[1] >= 3 * duration * 1e3 * 0.95
    # the impact's peak power (the largest drop of kinetic energy between two samples) is in it,
    # within the first MIN_TIME_S that the split used to leave out (the block lands on the uphill
    # ground at 1.2 s, a later drop); the impact takes three quarters of the kinetic energy
    ke = table.dropna(subset=["energy_kinetic"])
    ke = ke[ke.t_since_contact_s <= MIN_TIME_S]
    k = int(np.argmax(-np.diff(ke.energy_kinetic.to_numpy())))
    assert 0.0 < ke.t_since_contact_s.iloc[k + 1] <= duration
    assert ke.energy_kinetic[ke.t_since_contact_s <= duration].min() < 0.3
    # the last samples are the outputs' energy split (sampled at the run's last record)
    last = table.iloc[-1]
    for key in ENERGY:
        assert last[f"energy_{key}"] == pytest.approx(out[f"energy_{key}"], abs=1e-12)
    # the footprint series is uphill_penetration_m's own measure: it ends at the residual
    assert table.footprint_depth_m.iloc[-1] == out["uphill_penetration_m"]


def test_the_two_penetrations_are_told_apart(run):
    from embank_design.impact.pictures import penetration_note

    out, hist = run.outputs, run.history
    note = penetration_note(out, hist)
    assert f"{out['uphill_penetration_peak_m']:.3f}" in note and f"{out['uphill_penetration_m']:.3f}" in note
    fp, t = hist["footprint"], hist["t"]
    sel = t <= hist["penetration_end_s"]
    assert f"reached {fp[sel].max():.3f} m by the end of the penetration phase" in note
    assert f"{fp.max():.3f} m at its largest" in note
    # the residual's measure at its deepest moment is not below the residual (the final state is
    # one of the records); the shipped peak measures something else and can be below it
    assert fp.max() >= out["uphill_penetration_m"] == fp[-1]


def test_simulate_out_writes_each_picture_beside_its_numbers(tmp_path, run):
    res = CliRunner().invoke(app, CLI_ARGS + ["--json", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    for name in ("section_before_after.png", "section_before_after.json", "time_histories.png",
                 "time_histories.csv", "snapshot.npz", "outputs.json"):
        assert (tmp_path / name).is_file(), name
    numbers = json.loads((tmp_path / "section_before_after.json").read_text())
    outputs = json.loads((tmp_path / "outputs.json").read_text())
    assert outputs["uphill_penetration_m"] == run.outputs["uphill_penetration_m"]
    assert numbers["block_centre_m"] == pytest.approx(list(run.after["block_centre"]), abs=1e-12)
    table = pd.read_csv(tmp_path / "time_histories.csv")
    assert table.t_since_contact_s.iloc[0] <= 0.0 < table.t_since_contact_s.iloc[1]
    assert "is the block's deepest point below the original face line" in " ".join(res.output.split())
    # write_pictures returns what it wrote, in that order
    again = write_pictures(run, tmp_path / "again")
    assert [p.name for p in again][:4] == ["section_before_after.png", "section_before_after.json",
                                           "time_histories.png", "time_histories.csv"]
