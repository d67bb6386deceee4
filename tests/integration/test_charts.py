"""`embank-design charts` writes PNG + SVG + numbers for every chart whose inputs exist, skips the
others naming the missing input, and the numbers beside each chart are the data it was given.

The campaign here is a small hand-made fixture table in tmp_path (linear responses, collapse above
an energy that grows with sp/h), not DEM results: the tests check plumbing and numbers, not physics.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from embank_design.cli import app
from embank_design.config import GeometrySpec
from embank_design.impact.schema import CAMPAIGN_COLUMNS
from embank_design.plots import charts, inputs

IMPACT_HEIGHTS_M = (2.5, 3.0, 3.5)
ENERGIES_KJ = (500.0, 1000.0, 2000.0, 3000.0, 4000.0)


def fixture_campaign(data_dir: Path, name: str = "default") -> pd.DataFrame:
    """Write data_dir/campaigns/<name>.csv: 2 shapes x 2 masses x 3 impact heights x 5 energies."""
    g = GeometrySpec()
    rows = []
    for shape in ("cubic", "spherical"):
        for mass in (8700.0, 20000.0):
            for h in IMPACT_HEIGHTS_M:
                sph = g.sp_over_h(h)
                for e in ENERGIES_KJ:
                    up = 0.05 + (2.0e-4 + mass * 1e-8 + (shape == "spherical") * 5e-5) * e / sph
                    r = dict.fromkeys(CAMPAIGN_COLUMNS, "")
                    r.update(case_id=f"{shape}-{mass:g}-{h:g}-{e:g}", spec_hash=f"{shape}{mass}{h}{e}",
                             energy_kJ=e, mass_kg=mass, velocity_m_s=(2e3 * e / mass) ** 0.5,
                             shape=shape, block_size_m=1.4, impact_height_m=h,
                             thickness_at_impact_m=g.thickness_at(h), sp_over_h=round(sph, 3),
                             height_m=g.height_m, base_width_m=g.base_width_m,
                             crest_width_m=g.crest_width_m, uphill_face_deg=g.uphill_face_deg,
                             downhill_face_deg=g.downhill_face_deg, n_layers=g.n_layers,
                             reinforced=True, resolution="tiny", seed=0, effects="", impact_number=1,
                             uphill_penetration_m=up, downhill_displacement_m=0.5 * up,
                             block_stopped=True, collapsed=e >= 2500.0 * sph)
                    rows.append(r)
    table = pd.DataFrame(rows, columns=CAMPAIGN_COLUMNS)
    (data_dir / "campaigns").mkdir(parents=True, exist_ok=True)
    table.to_csv(data_dir / "campaigns" / f"{name}.csv", index=False)
    return table


def fixture_basis(data_dir: Path) -> dict:
    """Campaign + laws.json fitted by the design library + a validation file."""
    from embank_design.design.fit import build_laws

    fixture_campaign(data_dir)
    laws = build_laws(data_dir / "campaigns" / "default.csv", "default")
    (data_dir / "laws.json").write_text(json.dumps(laws))
    (data_dir / "validation").mkdir(exist_ok=True)
    (data_dir / "validation" / "latest.json").write_text(json.dumps({"rows": [
        {"test_id": "MEANO-1", "quantity": "uphill_penetration_m", "kind": "measured",
         "simulated": 0.55, "reference": 0.6},
        {"test_id": "PFC-CAL", "quantity": "downhill_displacement_m", "kind": "simulated_peer",
         "simulated": 0.21, "reference": 0.17}]}))
    return laws


@pytest.mark.filterwarnings("error::DeprecationWarning", "error::FutureWarning")
def test_charts_write_png_svg_and_numbers(tmp_path):
    # pandas' deprecation warnings (groupby keys of one column, fillna with a str on floats) are
    # errors here: plots/inputs.py and plots/energy.py raised them (issue 25 item 14)
    data = tmp_path / "data"
    fixture_basis(data)
    out = tmp_path / "charts"
    res = CliRunner().invoke(app, ["charts", "--data-dir", str(data), "--out", str(out)])
    assert res.exit_code == 0, res.output
    for name in ("displacement_vs_energy", "response_vs_energy_by_sph", "critical_energy_vs_sph",
                 "validation_parity", "section_meano"):
        png, svg = out / f"{name}.png", out / f"{name}.svg"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert b"<svg" in svg.read_bytes()[:2000], name
        assert (out / f"{name}.csv").is_file() or (out / f"{name}.json").is_file(), name
    # the snapshot does not exist: the section is drawn without the overlay and says so
    assert "deformed overlay skipped" in res.output and "meano.npz" in res.output


@pytest.fixture
def no_shipped_basis(monkeypatch, tmp_path):
    """Charts from the test's data dir only (no fallback to the basis shipped in the package)."""
    from embank_design.plots import inputs

    monkeypatch.setattr(inputs, "shipped_laws_path", lambda: tmp_path / "no-shipped-laws.json")


def test_chart_numbers_are_the_input_data(tmp_path, no_shipped_basis):
    data = tmp_path / "data"
    table = fixture_campaign(data)
    outcomes = charts.make_charts(data, tmp_path / "c", only=("displacement_vs_energy",))
    nums = pd.read_csv(tmp_path / "c" / "displacement_vs_energy.csv")
    pts = nums[nums["kind"] == "campaign run"]
    sph = nums["sp_over_h_chart"].iloc[0]
    sel = table[np.isclose(table["sp_over_h"], sph)]
    # every run at that sp/h appears once per output, with its own value
    assert len(pts) == 2 * len(sel)
    up = pts[pts["output"] == "uphill_penetration_m"].sort_values(["mass_kg", "shape", "energy_kJ"])
    ref = sel.sort_values(["mass_kg", "shape", "energy_kJ"])["uphill_penetration_m"].to_numpy()
    np.testing.assert_allclose(up["value_m"].to_numpy(), ref, rtol=1e-5)  # CSV keeps 6 significant digits
    assert any("fitted lines not drawn" in n for n in outcomes[0].notes)  # no laws.json here


def test_missing_inputs_are_skipped_with_a_line_naming_them(tmp_path, no_shipped_basis):
    (tmp_path / "empty" / "campaigns").mkdir(parents=True)   # a design-basis folder not filled yet
    res = CliRunner().invoke(app, ["charts", "--data-dir", str(tmp_path / "empty"),
                                   "--out", str(tmp_path / "c")])
    assert res.exit_code == 0, res.output
    assert "skipped displacement_vs_energy" in res.output and "campaigns" in res.output
    assert "skipped validation_parity" in res.output and "latest.json" in res.output
    # nothing was drawn from no data, except the geometry drawing of the section
    assert sorted(p.stem for p in (tmp_path / "c").glob("*.png")) == ["section_meano"]


def test_section_with_snapshot_overlay(tmp_path):
    g = GeometrySpec()
    rng = np.random.default_rng(1)
    y = rng.uniform(0.0, g.height_m, 400)
    x = np.array([rng.uniform(g.uphill_face_x(v), g.downhill_face_x(v)) for v in y])
    snap = tmp_path / "snap.npz"
    np.savez(snap, x0=x, y0=y, x1=x + 0.1, y1=y, r=np.full(400, 0.03), group=np.zeros(400, int))
    fig, numbers = charts.section(charts.ChartData.load(tmp_path), [], snapshot_path=snap)
    assert numbers["n_disks"] == 400 and numbers["max_displacement_m"] == pytest.approx(0.1)


def test_law_lines_read_the_design_basis(tmp_path):
    laws = fixture_basis(tmp_path / "data")
    lines = inputs.law_lines(laws)
    assert lines and {ln.output for ln in lines} == set(inputs.OUTPUTS)
    crit = inputs.critical_energies(laws)
    assert (crit["status"] == "bracketed").any()


@pytest.mark.parametrize("where", ["nonexistent", "no_basis"])
def test_asking_for_a_data_dir_that_is_not_there_exits_2_with_one_line(tmp_path, where):
    d = tmp_path / where
    if where == "no_basis":
        d.mkdir()
    res = CliRunner().invoke(app, ["charts", "--data-dir", str(d), "--out", str(tmp_path / "c")])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "data_dir=" in lines[0] and str(d) in lines[0], lines


@pytest.mark.parametrize("out", ["/proc/x", "FILE"])
def test_an_output_folder_that_cannot_be_written_exits_2_before_the_work(tmp_path, out):
    if out == "FILE":
        out = str(tmp_path / "a_file")
        (tmp_path / "a_file").write_text("x")
    res = CliRunner().invoke(app, ["charts", "--out", out])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and f"out={out!r}" in lines[0], lines
