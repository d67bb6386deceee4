"""The neighbour list's slot count is storage, not physics: a model that starts with too few
slots (so that rows overflow and are grown during the run) must step exactly as one that never
overflows. Before session 7 a grown row lost the shear history of the pairs past its last slot,
and the rolling moments of every pair, so the same case gave other numbers with another K."""

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model


def _packing(k_slots: int, seed: int) -> Model:
    """Mixed sizes (a big disk among small ones has many partners), rolling resistance, contact
    bonds, shaken so that contacts slide, roll and open while the run goes on."""
    rng = np.random.default_rng(seed)
    m = Model(gravity_m_s2=9.81, k_slots=k_slots)
    m.add_material(Material("soil", 1e7, 5e6, mu=0.5, beta_n=0.2, beta_t=0.1, mu_r=0.3))
    nx, ny, s = 14, 7, 0.1
    gx, gy = np.meshgrid(np.arange(nx) * s, np.arange(ny) * s)
    x = gx.ravel() + rng.uniform(-0.003, 0.003, nx * ny)
    y = gy.ravel() + rng.uniform(-0.003, 0.003, nx * ny)
    r = np.where(rng.random(nx * ny) < 0.25, 0.058, 0.047)
    idx = m.add_disks(x, y, r, 2000.0, "soil")
    d = m.disks
    d.vx[:] = rng.normal(0.0, 1.0, len(d.x))
    d.vy[:] = rng.normal(0.0, 1.0, len(d.x))
    d.w[:] = rng.normal(0.0, 8.0, len(d.x))
    right = idx[(np.arange(len(idx)) % nx) < nx - 1]
    m.add_contact_bond(right[::3], right[::3] + 1, 1e7, 5e6, 300.0, 200.0)
    m.set_phase(local_damping=0.0, dt_safety=0.2)
    return m


@pytest.mark.parametrize("seed", [0, 1])
def test_a_run_does_not_depend_on_the_slot_count(seed):
    large = _packing(12, seed)
    large._prepare()
    k0 = int(large.nb.n.max())   # just enough slots for the first list: rows overflow later,
    small = _packing(k0, seed)   # when pairs carry history, as the packing closes under gravity
    small._prepare()
    assert small.nb.j.shape[1] == k0
    for _ in range(12):
        small.run(steps=40, chunk=40)
        large.run(steps=40, chunk=40)
    assert small.nb.j.shape[1] > k0, "the small model's rows never overflowed: the test proves nothing"
    assert int(large.nb.n.max()) <= 12
    for a, b in zip(small.disks, large.disks):
        assert a.tobytes() == b.tobytes()
    assert small.bonds.broken.tobytes() == large.bonds.broken.tobytes()
    assert small.ledger.tobytes() == large.ledger.tobytes()
