"""Side shear of slice model C (kernels/side_shear.py): a spring-slider per disk.

Closed forms for one disk under a constant load F with no gravity: below the cap it rests at
u = F/k; above the cap it slides with acceleration (F − F_max)/m, and the slip dissipates
F_max × slip (the ledger's side_shear entry)."""

import math

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model

R = 0.05
RHO = 2000.0
MASS = RHO * math.pi * R * R


def _disk(k, fmax):
    m = Model(gravity_m_s2=0.0)
    m.add_material(Material("soil", 1e7, 1e7, mu=0.5))
    idx = m.add_disks([0.0], [0.0], [R], RHO, "soil")
    m.set_side_shear(np.array([k]), np.array([fmax]))
    return m, idx[0]


def test_below_the_cap_the_disk_rests_on_its_side_spring():
    k, fmax = 1e5, 500.0
    m, i = _disk(k, fmax)
    m.disks.ex[i] = 300.0
    m.set_phase(local_damping=0.8, dt_safety=0.3)
    m.run(time_s=2.0)
    # the damped spring converges geometrically: 1e-6 relative after 2 s at these rates
    assert m.disks.x[i] == pytest.approx(300.0 / k, rel=1e-6)
    assert m.energy()["side_shear"] == pytest.approx(0.0, abs=1e-12)


def test_above_the_cap_the_disk_slides_and_the_slip_is_dissipated():
    k, fmax, load = 1e7, 200.0, 500.0
    m, i = _disk(k, fmax)
    m.disks.ex[i] = load
    m.reset_ledger()
    m.set_phase(dt_safety=0.2)
    t = 0.2
    m.run(time_s=t)
    a = (load - fmax) / MASS
    # the cap is reached after ~1 ms (stretch fmax/k = 0.02 mm), before which the spring pulls
    # less than fmax: that start-up adds ~0.25 % to the speed; 0.5 % covers it
    v = m.disks.vx[i]
    assert v == pytest.approx(a * m.time_s, rel=5e-3)
    e = m.energy()
    slip = m.disks.x[i] - fmax / k
    assert e["side_shear"] == pytest.approx(fmax * slip, rel=5e-3)
    # work of the load = kinetic + side spring + slip dissipation (closure of the ledger, 1 %)
    assert e["closure_error"] < 1e-2


def test_side_arrays_follow_added_and_removed_disks():
    m, i = _disk(1e5, 100.0)
    new = m.add_disks([1.0], [0.0], [R], RHO, "soil")
    assert len(m.side.k) == 2 and m.side.k[new[0]] == 0.0
    m.remove_disks(np.array([True, False]))
    assert len(m.side.k) == 1 and m.side.k[0] == 0.0
    with pytest.raises(ValueError, match="one value per disk"):
        m.set_side_shear(np.zeros(3), np.zeros(3))
