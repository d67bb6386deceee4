"""calibration/validate3d.py on synthetic outputs: the MEANO-1 checks over seeds (means, CV,
ranges), the runs kept as rows and resumed, a subset leaving the report unwritten, the 2D
validation's checks on the 3D outputs with (d) and (e) handled as the module says."""

import json

import pytest

from embank_design.calibration import validate3d as v3


def outputs(pen=0.6, bul=0.17, collapsed=False, stopped=True, duration=0.05, closure=0.01):
    return {"uphill_penetration_m": pen, "uphill_penetration_peak_m": pen, "downhill_displacement_m": bul,
            "downhill_displacement_width_m": 2.0, "collapsed": collapsed, "block_stopped": stopped,
            "settled": stopped, "ended_by": "rest", "ruptured_layers": 0, "impact_duration_s": duration,
            "impact_force_kN": 1e4, "energy_balance_error": closure, "energy_damping": 0.3,
            "energy_friction": 0.5, "n_particles": 100, "impact_wall_time_s": 1.0, "wall_time_s": 1.0,
            "model_hash": "abc"}


def fake_runner(calls, by_key=None):
    def run(case, half_length_m):
        calls.append(case)
        if not case.embankment.reinforced:
            return outputs(collapsed=True)
        if case.impact_number == 2:
            return outputs(pen=1.5, bul=0.9, collapsed=True)
        # penetration grows with energy and mass: the findings (a)-(c) hold
        e = case.block.energy_J / 1e6
        pen = 0.2 + 0.15 * e + 0.1 * case.block.mass_kg / 1e4
        if case.block.shape == "spherical":
            pen *= 1.3
        if case.block.mass_kg == 5000.0:          # MEANO-1: seed-to-seed scatter of 5 %
            pen = 0.6 * (1.0 + 0.05 * (case.seed - 1))
            return outputs(pen=pen, bul=0.17 * (1.0 - 0.05 * (case.seed - 1)))
        return outputs(pen=pen, bul=0.5 * pen)
    return run


def test_meano1_report_reads_means_cv_and_ranges():
    res = {f"MEANO-1-seed-{s}": outputs(pen=p, bul=b) for s, p, b in ((0, 0.55, 0.15), (1, 0.6, 0.17), (2, 0.65, 0.19))}
    rep = v3.meano1_report(res)
    assert rep["rows"][0]["simulated"] == pytest.approx(0.6)
    assert rep["rows"][0]["cv"] == pytest.approx(0.05 / 0.6)
    assert rep["passed"]
    # one seed far off: the CV check fails although the mean stays in range
    res["MEANO-1-seed-2"] = outputs(pen=0.9, bul=0.17)
    names = {c["name"]: c["passed"] for c in v3.meano1_report(res)["checks"]}
    assert not names["footprint CV over seeds <= 0.15"]
    assert names["bulging CV over seeds <= 0.15"]
    # two seeds cannot show the CV target met
    two = {k: v for k, v in res.items() if not k.endswith("2")}
    assert not {c["name"]: c["passed"] for c in v3.meano1_report(two)["checks"]}["footprint CV over seeds <= 0.15"]


def test_validation_runs_resume_and_subsets_leave_the_report_unwritten(tmp_path):
    calls = []
    first = v3.validate3d(tmp_path, only=("MEANO-1",), run_case=fake_runner(calls))
    assert len(calls) == 3 and first["report"] is None
    assert "MEANO-U1" in first["missing"] and not any(k.startswith("MEANO-1") for k in first["missing"])
    # a half-written last line (a kill mid-write) is ignored
    with open(tmp_path / "validation" / "3d" / "runs.jsonl", "a") as f:
        f.write('{"key": "PFC-T2-1", "spec')
    second = v3.validate3d(tmp_path, run_case=fake_runner(calls))
    assert len(calls) == 3 + 10          # MEANO-1 from the rows, the ten others run now
    rep = second["report"]
    assert rep is not None and rep["model"] == "3d" and rep["meano1"]["passed"]
    names = {f["name"]: f for f in rep["findings"]}
    assert not any(n.startswith("(d)") for n in names)
    assert names["(e) finer discretisation stiffer"]["value"] is None
    outcome = {r["test_id"]: r["passed"] for r in rep["rows"] if r["output"] == "outcome"}
    assert outcome == {"MEANO-2": True, "MEANO-U1": True}
    assert "MEANO-1-field" not in rep["runs"]
    path = v3.write_report(rep, tmp_path)
    assert json.loads(path.read_text())["meano1"]["n_seeds"] == 3


def test_the_2d_rows_sit_beside_the_3d_ones(tmp_path):
    (tmp_path / "validation").mkdir()
    (tmp_path / "validation" / "latest.json").write_text(json.dumps(
        {"model_hash": "2dhash", "slice_model": "B", "rows": [{"test_id": "MEANO-2", "output": "outcome"}]}))
    rep = v3.validate3d(tmp_path, run_case=fake_runner([]))["report"]
    assert rep["side_by_side_2d"]["model_hash"] == "2dhash"
    assert rep["side_by_side_2d"]["rows"][0]["test_id"] == "MEANO-2"


@pytest.mark.parametrize("args, word", [
    (["--model", "5d"], "model"),
    (["--model", "3d", "--resolution", "paper"], "resolution"),
    (["--model", "3d", "--seeds", "a,b"], "seeds"),
    (["--model", "3d", "--half-length", "50"], "half_length"),
])
def test_validate_3d_bad_input_is_named(args, word):
    from typer.testing import CliRunner

    from embank_design.cli import app

    res = CliRunner().invoke(app, ["validate", *args])
    assert res.exit_code == 2, res.output
    assert word in res.output
