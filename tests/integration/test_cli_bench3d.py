"""`embank-design bench --dim 3` through typer's CliRunner, on the stored 384-sphere LAMMPS twin."""

import json
import shutil
from pathlib import Path

from typer.testing import CliRunner

from embank_design.cli import app
from embank_design.dem3d.bench import KE_TOLERANCE

runner = CliRunner()
DATA = Path(__file__).resolve().parents[1] / "data" / "lammps3d"


def test_bench3d_json_gives_throughput_and_the_ke_track(tmp_path):
    # a copy: with `lmp` on PATH the command writes LAMMPS's KE log beside the data file
    data = shutil.copy(DATA / "bed3d_8x8x6_s4242.data", tmp_path)
    res = runner.invoke(app, ["bench", "--dim", "3", "--data", str(data),
                              "--steps", "100", "--check-steps", "1,10,100", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout[res.stdout.index("{"):])
    assert out["n_spheres"] == 384 and out["steps"] == 100
    assert out["particle_steps_per_s"] == 384 * 100 / out["loop_time_s"]
    ref = json.loads((DATA / "ke_8x8x6_s4242.json").read_text())["kinetic_energy_J"]
    for row in out["ke_check"]:
        # our KE is LAMMPS's stored one within the bounds of the trajectory cross-check (and,
        # where `lmp` is installed, the command's own comparison passes)
        assert row.get("passed", True)
        assert abs(row["ours_J"] - ref[str(row["step"])]) / ref[str(row["step"])] <= KE_TOLERANCE[row["step"]]


def test_bench3d_bad_size_and_missing_data_exit_2():
    res = runner.invoke(app, ["bench", "--dim", "3", "--spheres", "lots"])
    assert res.exit_code == 2 and "spheres='lots'" in res.output
    res = runner.invoke(app, ["bench", "--dim", "3", "--data", "/nonexistent/bed.data", "--steps", "10"])
    assert res.exit_code == 2 and "/nonexistent/bed.data" in res.output
