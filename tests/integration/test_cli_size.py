"""`embank-design size` and `fit` through typer's CliRunner, and once as a real subprocess."""

import csv
import json
import os
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from embank_design.cli import app
from embank_design.design.basis import package_basis_path
from embank_design.design.synthetic import synthetic_campaign

runner = CliRunner()


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    """A data dir with a SYNTHETIC campaign, fitted through the CLI (package copy disabled)."""
    d = tmp_path_factory.mktemp("data")
    (d / "campaigns").mkdir()
    rows = synthetic_campaign(seed=11, repeats=2, impact_heights=(1.2, 1.8, 2.4, 3.0))
    with (d / "campaigns" / "synthetic.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    before = package_basis_path().stat().st_mtime if package_basis_path().exists() else None
    res = runner.invoke(app, ["fit", "synthetic", "--data-dir", str(d), "--no-package-copy"])
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output and (d / "laws.json").is_file()
    after = package_basis_path().stat().st_mtime if package_basis_path().exists() else None
    assert before == after  # the test never touches the shipped design basis
    return d


def test_fit_records_provenance(data_dir):
    laws = json.loads((data_dir / "laws.json").read_text())
    assert laws["campaign"]["name"] == "synthetic" and len(laws["campaign"]["sha256"]) == 16
    assert "calibration" in laws and laws["package_version"]


def test_fit_unknown_campaign_exits_2(tmp_path):
    res = runner.invoke(app, ["fit", "nope", "--data-dir", str(tmp_path), "--no-package-copy"])
    assert res.exit_code == 2 and "nope" in res.output


def test_size_json_has_the_section12_keys(data_dir):
    res = runner.invoke(app, ["size", "--energy", "3000", "--json", "--laws", str(data_dir / "laws.json")])
    assert res.exit_code == 0, res.output
    r = json.loads(res.stdout)
    assert {"energy_kJ", "design_energy_kJ", "mass_kg", "velocity_m_s", "shape", "geometry", "predicted",
            "critical_energy_kJ", "checks", "extrapolation", "alternatives"} <= set(r)
    assert r["energy_kJ"] == 3000.0 and r["design_energy_kJ"] > 3000.0
    assert {c["name"] for c in r["checks"]} == {"height", "uphill_penetration",
                                                "downhill_displacement_serviceability",
                                                "downhill_displacement_ultimate", "critical_energy"}


def test_size_table_shows_factors_assumptions_checks_and_estimates(data_dir):
    res = runner.invoke(app, ["size", "--energy", "3000", "--laws", str(data_dir / "laws.json")])
    assert res.exit_code == 0, res.output
    out = res.output
    for needle in ("gamma_Dp", "gamma_vol", "gamma_Tr", "design energy", "heaviest block", "2.0 m",
                   "Checks", "governing", "Kar (1978)", "braking distance", "Alternatives"):
        assert needle in out, needle


def test_size_beyond_the_basis_energies_exits_2_with_the_largest_covered(data_dir):
    laws = str(data_dir / "laws.json")
    res = runner.invoke(app, ["size", "--energy", "20000", "--mass", "20000", "--laws", laws])
    assert res.exit_code == 2 and "beyond the design basis" in res.output
    assert "largest characteristic energy covered" in res.output


def test_size_outside_the_basis_in_mass_warns_loudly(data_dir):
    laws = str(data_dir / "laws.json")
    res = runner.invoke(app, ["size", "--energy", "1000", "--mass", "1000", "--laws", laws])
    assert res.exit_code == 0 and "EXTRAPOLATION" in res.output
    res = runner.invoke(app, ["size", "--energy", "1000", "--mass", "1000", "--json", "--laws", laws])
    assert json.loads(res.stdout)["extrapolation"] is True


@pytest.mark.parametrize("args, name", [
    (["--energy", "0"], "energy_kJ"),
    (["--energy", "-10"], "energy_kJ"),
    (["--energy", "3000", "--mass", "5000", "--velocity", "20"], "velocity_m_s"),
    (["--energy", "3000", "--impact-height", "20"], "impact_height_m"),
    (["--energy", "3000", "--shape", "pyramid"], "shape"),
    (["--energy", "3000", "--survey", "medium"], "survey"),
])
def test_bad_inputs_exit_2_with_one_line(data_dir, args, name):
    res = runner.invoke(app, ["size", *args, "--laws", str(data_dir / "laws.json")])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and name in lines[0]
    assert "range" in lines[0] or "one of" in lines[0]


def test_missing_basis_exits_2(tmp_path):
    res = runner.invoke(app, ["size", "--energy", "3000", "--laws", str(tmp_path / "none.json")])
    assert res.exit_code == 2 and "embank-design fit" in res.output


def test_size_as_a_real_subprocess(data_dir):
    cmd = [sys.executable, "-m", "embank_design.cli", "size", "--energy", "3000", "--json",
           "--laws", str(data_dir / "laws.json")]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd="/", env={**os.environ}, timeout=60)
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    r = json.loads(proc.stdout)
    assert r["geometry"]["height_m"] >= r["height_required_m"]
    # target is < 1 s (measured with /usr/bin/time); 3 s leaves room for a loaded CI machine
    assert wall < 3.0, wall
    heavy = subprocess.run([sys.executable, "-c",
                            "import sys, runpy; sys.argv=['embank-design','size','--energy','3000','--json',"
                            f"'--laws',{str(data_dir / 'laws.json')!r}];\n"
                            "from embank_design.cli import app\n"
                            "try:\n    app()\nexcept SystemExit:\n    pass\n"
                            "bad=[m for m in ('numpy','numba','pandas','scipy','matplotlib') if m in sys.modules]\n"
                            "print('HEAVY', bad, file=sys.stderr)"],
                           capture_output=True, text=True, timeout=60)
    assert "HEAVY []" in heavy.stderr, heavy.stderr
