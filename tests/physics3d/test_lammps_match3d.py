"""The 3D solver's trajectory against LAMMPS on a small twin of the shared 3D bench bed.

The reference (tests/data/lammps3d/) is LAMMPS's own run, stored with its provenance: an 8×8×6
bed settled by `in.settle3d` (15 000 steps under gravity, velocities zeroed, 2000 more), written
as its zero-history `.data` twin, then run for 1000 steps by `in.ke3d` (in.bench3d with the KE
printed every step at 17 digits). Our solver starts from the same file with the same law
(`gran/hooke/history` as that LAMMPS version: history projected, no tension clamp, walls with
the sphere's own mass), box, gravity and dt (`embank_design.dem3d.bench`).
"""

import json
from pathlib import Path

import pytest

from embank_design.dem3d import bench

DATA = Path(__file__).resolve().parents[1] / "data" / "lammps3d"


def test_kinetic_energy_follows_lammps_within_rounding_growth():
    ref = json.loads((DATA / "ke_8x8x6_s4242.json").read_text())["kinetic_energy_J"]
    bed = bench.read_lammps_data(str(DATA / "bed3d_8x8x6_s4242.data"))
    assert bed.n == 384
    ours = bench.kinetic_energy_track(bed, tuple(int(s) for s in ref))
    for step, lammps in ref.items():
        rel = abs(ours[int(step)] - lammps) / lammps
        # KE_TOLERANCE: both codes do the same operations per contact but sum each sphere's
        # forces in another order, so they part by round-off that the contacts amplify (on the
        # 8k bed 0, 0, 6e-16, 2.9e-9 at 1, 10, 100, 1000 steps); a wrong law or a lost history
        # departs by > 1e-3 within 10 steps
        assert rel <= bench.KE_TOLERANCE[int(step)], (step, ours[int(step)], lammps, rel)


def test_kinetic_energy_differs_when_the_history_is_lost():
    """The check can fail: the same run with the wall friction halved is 0.90 away (relative)
    at step 100."""
    ref = json.loads((DATA / "ke_8x8x6_s4242.json").read_text())["kinetic_energy_J"]
    bed = bench.read_lammps_data(str(DATA / "bed3d_8x8x6_s4242.data"))
    m = bench.bench_model(bed)
    m.set_pair("sphere", "wall", mu=0.25)
    m.run(100, chunk=100)
    rel = abs(m.kinetic_energy() - ref["100"]) / ref["100"]
    assert rel > 0.5


def test_bench_reports_throughput_and_rebuilds():
    bed = bench.read_lammps_data(str(DATA / "bed3d_8x8x6_s4242.data"))
    res = bench.run_bench(bed, 200)
    assert res["n_spheres"] == 384 and res["steps"] == 200 and res["dt_s"] == pytest.approx(1e-4)
    assert res["particle_steps_per_s"] == pytest.approx(384 * 200 / res["loop_time_s"])
    # the settled twin: LAMMPS's compute contact/atom gave 3.96 contacts a sphere at step 1
    assert 3.5 < res["contacts_per_sphere"] < 4.5
