"""Bad observation files and bad effects exit 2 with the row and column named (#13 item 6)."""

import pandas as pd
import pytest
from typer.testing import CliRunner

from embank_design.cli import app
from tests.unit import gap_synthetic as syn

runner = CliRunner()


@pytest.fixture()
def data_dir(tmp_path):
    (tmp_path / "campaigns").mkdir()
    syn.campaign_table().to_csv(tmp_path / "campaigns" / "synthetic.csv", index=False)
    return tmp_path


def _diagnose(data_dir, table: pd.DataFrame):
    path = data_dir / "obs.csv"
    table.to_csv(path, index=False)
    return runner.invoke(app, ["gap", "diagnose", "--observed", str(path), "--surrogate", "synthetic", "--fast",
                               "--data-dir", str(data_dir), "--no-save"])


def _obs():
    return syn.observations({"three_d_spreading": 2.0}).astype(str)


@pytest.mark.parametrize("column, value, says", [
    ("velocity_m_s", "-3", "velocity_m_s=-3 is outside the valid range"),
    ("mass_kg", "heavy", "mass_kg='heavy' is not a number"),
    ("shape", "pyramid", "shape='pyramid' is not one of cubic, spherical"),
    ("uphill_penetration_m", "-0.2", "uphill_penetration_m=-0.2 is outside"),
    ("uphill_face_deg", "95", "uphill_face_deg=95 is outside"),
    ("kind", "dreamt", "kind='dreamt' is not one of"),
])
def test_impossible_value_names_row_and_column(data_dir, column, value, says):
    t = _obs()
    t.loc[1, column] = value
    res = _diagnose(data_dir, t)
    assert res.exit_code == 2, res.output
    assert "row 2" in res.output and says in res.output


def test_row_without_a_block_energy(data_dir):
    t = _obs()
    t.loc[0, ["energy_kJ", "mass_kg"]] = ""
    res = _diagnose(data_dir, t)
    assert res.exit_code == 2 and "row 1" in res.output and "no block energy" in res.output


def test_missing_column(data_dir):
    res = _diagnose(data_dir, _obs().drop(columns=["velocity_m_s"]))
    assert res.exit_code == 2 and "lacks column(s) velocity_m_s" in res.output


def test_unknown_column_is_ignored_with_a_note(data_dir):
    t = _obs()
    t["weather"] = "rain"
    res = _diagnose(data_dir, t)
    assert res.exit_code == 0, res.output
    assert "unknown column(s) ignored: weather" in res.output


@pytest.mark.parametrize("effect, says", [("foo=1", "effect='foo' is not one of three_d_spreading"),
                                          ("strain_rate=99", "strength=99 is outside the valid range")])
def test_simulate_bad_effect_exits_2(effect, says):
    res = runner.invoke(app, ["simulate", "--mass", "500", "--velocity", "6", "--resolution", "tiny",
                              "--effect", effect])
    assert res.exit_code == 2 and says in res.output
