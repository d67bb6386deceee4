"""`embank-design calibrate fill --model 3d`: its input checks (the fit itself is a long run,
bench/ and data/calibration/element3d/ hold its record)."""

from typer.testing import CliRunner

from embank_design.cli import app

runner = CliRunner()


def test_bad_model_resolution_and_width_exit_2(tmp_path):
    res = runner.invoke(app, ["calibrate", "fill", "--model", "4d", "--data-dir", str(tmp_path)])
    assert res.exit_code == 2 and "model='4d'" in res.output
    res = runner.invoke(app, ["calibrate", "fill", "--model", "3d", "--resolution", "paper",
                              "--data-dir", str(tmp_path)])
    assert res.exit_code == 2 and "resolution='paper'" in res.output
    res = runner.invoke(app, ["calibrate", "fill", "--model", "3d", "--resolution", "campaign",
                              "--width", "0.5", "--data-dir", str(tmp_path)])
    assert res.exit_code == 2 and "width=0.5" in res.output
    assert not (tmp_path / "calibration").exists()   # refused before any work
