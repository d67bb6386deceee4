"""The benchmark bed and timing run end to end (no timing assertions: machines differ)."""

import numpy as np
import pytest

from embank_design.dem import bench


def test_small_bench_runs_and_reports_throughput():
    res = bench.run_bench("5x40", steps=50, settle_steps=(100, 50), check_steps=(1, 10))
    assert res["n_disks"] == 200
    assert res["steps"] == 50
    assert res["particle_steps_per_s"] == pytest.approx(200 * 50 / res["loop_time_s"], rel=1e-12)
    assert res["dt_s"] == bench.DT_S  # the fixed benchmark step, as LAMMPS
    assert set(res["ke_check"]) == {"1", "10"}
    # the kinetic energies reported are 1/2·m·v² of the same bed run here step by step
    bed = bench.settle(bench.lattice_bed(5, 40, np.random.default_rng(4242)), 100, 50)
    m = bench.bench_model(bed)
    m.run(0)
    done = 0
    for s in (1, 10):
        m.run(s - done, chunk=s - done)
        done = s
        d = m.disks
        ke = 0.5 * float(np.sum(d.m * (d.vx**2 + d.vy**2)))
        assert ke > 0.0
        assert res["ke_check"][str(s)]["ke_translation_J"] == pytest.approx(ke, rel=1e-12), s


def test_same_seed_same_bed():
    a = bench.lattice_bed(5, 40, np.random.default_rng(7))
    b = bench.lattice_bed(5, 40, np.random.default_rng(7))
    c = bench.lattice_bed(5, 40, np.random.default_rng(8))
    for f in ("x", "y", "r", "m"):
        assert np.array_equal(getattr(a, f), getattr(b, f))
    assert not np.array_equal(a.r, c.r)
    sa, sb = bench.settle(a, 60, 20), bench.settle(b, 60, 20)
    assert np.array_equal(sa.x, sb.x) and np.array_equal(sa.vy, sb.vy)


def test_lattice_matches_lammps_recipe():
    # hex lattice of spacing 0.041 m, origin 0.25: first row at x = 0.25·s, rows sqrt(3)/2·s apart
    bed = bench.lattice_bed(90, 45, np.random.default_rng(0))
    assert bed.n == 4050
    assert abs(bed.width_m - 90 * 0.041) < 1e-12
    assert np.all((bed.r >= 0.01) & (bed.r <= 0.02))
    assert np.allclose(bed.m, 2000.0 * np.pi * bed.r**2)
    assert bed.x.min() > 0.0 and bed.x.max() < bed.width_m


def test_fixed_dt_is_refused_above_the_critical_step():
    m = bench.bench_model(bench.lattice_bed(3, 3, np.random.default_rng(0)))
    m.set_phase(0.0, dt_s=1.0)
    try:
        m.dt
    except ValueError as exc:
        assert "critical" in str(exc)
    else:
        raise AssertionError("dt_s above the critical step was accepted")


def test_dump_round_trip(tmp_path):
    bed = bench.lattice_bed(4, 3, np.random.default_rng(1))
    f = lambda v: repr(float(v))  # noqa: E731  (full precision, as in.dumpstate's %.17g)
    lines = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(bed.n), "ITEM: BOX BOUNDS ff ff pp",
             f"-0.05 {f(bed.width_m + 0.05)}", "-0.05 3.0", "-0.02 0.02",
             "ITEM: ATOMS id type x y vx vy omegaz radius mass"]
    lines += [f"{k + 1} 1 {f(bed.x[k])} {f(bed.y[k])} 0 0 0 {f(bed.r[k])} {f(bed.m[k])}" for k in range(bed.n)]
    p = tmp_path / "bed.dump"
    p.write_text("\n".join(lines) + "\n")
    got = bench.read_lammps_dump(str(p))
    assert np.array_equal(got.x, bed.x) and np.array_equal(got.m, bed.m)
    assert abs(got.width_m - bed.width_m) < 1e-12
