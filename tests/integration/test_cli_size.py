"""`embank-design size` and `fit` through typer's CliRunner, and once as a real subprocess."""

import csv
import json
import os
import subprocess
import sys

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
    for needle in ("gamma_Dp", "gamma_vol", "gamma_Tr", "design energy", "every block of the design", "2.0 m",
                   "Checks", "governing", "Kar (1978)", "braking distance", "Alternatives",
                   "why this height", "E_crit lower 95%"):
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
    # its wall time (DESIGN §8: under a second) is measured in bench/size_wall_time.py, not here:
    # a shared CI machine makes a time bound flaky (issue 27 item 7)
    cmd = [sys.executable, "-m", "embank_design.cli", "size", "--energy", "3000", "--json",
           "--laws", str(data_dir / "laws.json")]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd="/", env={**os.environ}, timeout=60)
    assert proc.returncode == 0, proc.stderr
    r = json.loads(proc.stdout)
    assert r["geometry"]["height_m"] >= r["height_required_m"]
    heavy = subprocess.run([sys.executable, "-c",
                            "import sys, runpy; sys.argv=['embank-design','size','--energy','3000','--json',"
                            f"'--laws',{str(data_dir / 'laws.json')!r}];\n"
                            "from embank_design.cli import app\n"
                            "try:\n    app()\nexcept SystemExit:\n    pass\n"
                            "bad=[m for m in ('numpy','numba','pandas','scipy','matplotlib') if m in sys.modules]\n"
                            "print('HEAVY', bad, file=sys.stderr)"],
                           capture_output=True, text=True, timeout=60)
    assert "HEAVY []" in heavy.stderr, heavy.stderr


# --- issue 25 --------------------------------------------------------------------------------------
SHIPPED_FAIL = ["size", "--energy", "3000", "--mass", "5000", "--check-height", "3",
                "--check-base-width", "5.1838", "--face-angle", "70"]


def test_a_failed_check_exits_1_and_a_passing_one_0():
    # the shipped basis: this section fails the 5 t block's downhill ULS and E_crit (issue 25 item 3)
    res = runner.invoke(app, SHIPPED_FAIL)
    assert res.exit_code == 1, res.output
    assert "FAIL" in res.output
    res = runner.invoke(app, [*SHIPPED_FAIL, "--json"])
    assert res.exit_code == 1 and json.loads(res.stdout)["passed"] is False
    ok = runner.invoke(app, ["size", "--energy", "1000", "--mass", "5000", "--check-height", "4.2",
                             "--check-base-width", "8", "--json"])
    assert ok.exit_code == 0 and json.loads(ok.stdout)["passed"] is True, ok.output
    assert "Exit code" in runner.invoke(app, ["size", "--help"]).output


def test_the_default_block_governs_and_is_named():
    res = runner.invoke(app, ["size", "--energy", "3000", "--json"])
    r = json.loads(res.stdout)
    assert r["geometry"]["crest_width_m"] == pytest.approx(4.1)   # the 5 t block's section, not 20 t's 3.0 m
    assert r["governing_block"].startswith("4.9 t cubic")
    crit = next(c for c in r["checks"] if c["name"] == "critical_energy")
    assert "lower_95_kJ" in crit and crit["attention"] is True and r["attention"]


@pytest.mark.parametrize("content", [None, b"", b"{not json", b"[1, 2]"])
def test_an_unreadable_laws_file_exits_2_with_one_line(tmp_path, content):
    path = "/bin/ls" if content is None else str(tmp_path / "laws.json")
    if content is not None:
        (tmp_path / "laws.json").write_bytes(content)
    res = runner.invoke(app, ["size", "--energy", "3000", "--laws", path])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "laws" in lines[0], lines


@pytest.mark.parametrize("command, units", [
    (["size"], ["[kJ]", "[kg]", "[m/s]", "[m]", "[deg]"]),
    (["simulate"], ["[kJ]", "[kg]", "[m/s]", "[m]", "[deg]", "[s]"]),
    (["report"], ["[kJ]", "[kg]", "[m/s]", "[m]"]),
])
def test_help_shows_the_units_and_h_is_help(command, units):
    for flag in ("--help", "-h"):
        res = runner.invoke(app, [*command, flag], terminal_width=200)
        assert res.exit_code == 0, res.output
        text = " ".join(res.output.split())
        for u in units:
            assert u in text, (flag, u)
