"""Energy ledger closure on a bouncing bed of disks."""

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model


def _bed(mu: float, beta: float, seed: int = 1):
    rng = np.random.default_rng(seed)
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("soil", 2e5, 2e5, mu=mu, beta_n=beta))
    m.add_material(Material("wall", 2e6, 2e6, mu=mu, beta_n=beta))
    for p0, p1 in (((0, 0), (1.0, 0)), ((0, 0), (0, 2.0)), ((1.0, 0), (1.0, 2.0))):
        m.add_wall(p0, p1, "wall")
    nx, ny = 20, 15
    gx, gy = np.meshgrid(np.arange(nx) * 0.05 + 0.025, np.arange(ny) * 0.05 + 0.3)
    r = rng.uniform(0.012, 0.02, nx * ny)
    m.add_disks(gx.ravel(), gy.ravel(), r, 2000.0, "soil",
                vx=rng.normal(0, 0.5, nx * ny), vy=rng.normal(0, 0.5, nx * ny))
    m.set_phase(0.0, 0.1)
    m.energy()  # reference state
    return m


def test_ledger_closes_on_undamped_frictionless_bed():
    m = _bed(mu=0.0, beta=0.0)
    m.run(time_s=1.0)
    e = m.energy()
    assert e["dissipated"] == pytest.approx(0.0, abs=1e-12)
    # the 1% bar of the issue; velocity Verlet keeps the shadow energy bounded (O(dt²))
    assert e["closure_error"] < 0.01


def test_ledger_closes_with_friction_and_damping():
    m = _bed(mu=0.5, beta=0.2)
    m.run(time_s=1.0)
    e = m.energy()
    assert e["friction"] > 0 and e["viscous_damping"] > 0
    # measured 9.3e-3 against the 1 % bar: the dashpots' term is booked to first order in dt
    # (c·v²·dt at the velocity the force read; the closure halves with dt, see below): 9.3e-3,
    # 4.5e-3, 2.1e-3 at dt_safety 0.1, 0.05, 0.025; without the dashpots (mu 0.5, beta 0) 3.0e-3
    assert e["closure_error"] < 0.01


def _closure(mu, beta, dt_safety):
    m = _bed(mu, beta)
    m.set_phase(0.0, dt_safety)
    m.energy()
    m.run(time_s=1.0)
    return m.energy()["closure_error"]


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="ledger defect: the viscous dashpots' dissipation is booked to first order "
                   "in dt (closure 1.11e-2, 5.5e-3, 2.7e-3 at dt_safety 0.1, 0.05, 0.025 with beta 0.2, no "
                   "friction: ratio 2.0 per halving, where the undamped integrator's error would give 4); the "
                   "booked dissipation exceeds the energy lost (total grows by 0.7 % at 0.1)")
def test_damped_ledger_closure_is_second_order_in_dt():
    coarse, fine = _closure(0.0, 0.2, 0.1), _closure(0.0, 0.2, 0.05)
    assert coarse / fine > 3.0

