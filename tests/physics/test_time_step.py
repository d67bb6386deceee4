"""The critical time step: rule "contacts" (every listed pair counted) is a stability bound."""

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model


def _packed_bed(seed: int = 3) -> Model:
    """A dense, polydisperse bed settled under gravity (4–5 contacts per disk)."""
    rng = np.random.default_rng(seed)
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("soil", 2e6, 2e6, mu=0.5))
    m.add_material(Material("wall", 2e7, 2e7, mu=0.5))
    for p0, p1 in (((0, 0), (1.0, 0)), ((0, 0), (0, 3.0)), ((1.0, 0), (1.0, 3.0))):
        m.add_wall(p0, p1, "wall")
    nx, ny = 24, 30
    gx, gy = np.meshgrid(np.arange(nx) * 0.041 + 0.025, np.arange(ny) * 0.041 + 0.03)
    m.add_disks(gx.ravel(), gy.ravel(), rng.uniform(0.012, 0.02, nx * ny), 2000.0, "soil")
    m.set_phase(local_damping=0.7, dt_safety=0.2)
    m.run(time_s=1.5)
    return m


def test_contact_rule_counts_more_springs():
    m = _packed_bed()
    m.set_phase(0.0, 1.0, dt_rule="bonds")
    dt_bonds = m.dt
    m.set_phase(0.0, 1.0, dt_rule="contacts")
    # a settled bed: each disk carries several contacts, so the step is shorter than one contact's
    assert m.dt < 0.75 * dt_bonds


def test_contact_rule_at_full_safety_is_stable():
    # undamped, frictional: at 1.0 × the bound the energy stays bounded (velocity Verlet at a
    # stable step: a shadow energy oscillation of O(dt²)); an unstable step grows it
    # exponentially, past any bound, within a few hundred steps
    m = _packed_bed()
    m.set_phase(local_damping=0.0, dt_safety=1.0, dt_rule="contacts")
    m.reset_ledger()
    m.disks.vx[:] += np.random.default_rng(0).normal(0.0, 0.05, m.n_disks)   # shake it
    m.reset_ledger()
    m.run(steps=20000)
    e = m.energy()
    assert np.isfinite(e["total"])
    # 5 % of the energy in play (kinetic + elastic at the start). Measured on this bed: 3.1 % at
    # 1.0 × the bound, 8.6 % at 1.5 ×, 97 % at 2 × (blown up): the bound sits 1.5–2 × below
    # the true limit, and the bar fails as soon as the step passes it by half
    assert e["closure_error"] < 0.05


def test_unknown_rule_is_refused():
    m = Model()
    with pytest.raises(ValueError, match="dt_rule"):
        m.set_phase(0.0, 0.5, dt_rule="fast")
