"""The pair, wall and body lists grow when they overflow, mid-run, without losing history: a
run that starts with room for one pair per sphere and overflows as the packing closes steps
bitwise as one with room to spare."""

import numpy as np

from embank_design.dem3d import bodies
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model


def _packing(k_slots: int) -> Model:
    rng = np.random.default_rng(7)
    n = 300
    m = Model(gravity=(0.0, -9.81, 0.0), skin_m=0.004, k_slots=k_slots)
    m.add_material(Material("fill", 2e5, 2e5, mu=0.5, beta_n=0.1, mu_r=0.1))
    x = rng.uniform(0.05, 0.55, n)
    y = rng.uniform(0.05, 0.8, n)
    z = rng.uniform(0.05, 0.55, n)
    m.add_spheres(x, y, z, rng.uniform(0.02, 0.03, n), 2000.0, "fill")
    for point, normal in (((0, 0, 0), (0, 1, 0)), ((0, 0, 0), (1, 0, 0)), ((0.6, 0, 0), (-1, 0, 0)),
                          ((0, 0, 0), (0, 0, 1)), ((0, 0, 0.6), (0, 0, -1))):
        m.add_wall(point, normal, "fill")
    m.add_bodies(bodies.box((0.3, 1.2, 0.3), (0.2, 0.2, 0.2), density_kg_m3=2650.0, material=0))
    m.set_phase(0.0, 0.2)
    return m


def test_overflowing_lists_grow_and_keep_the_history():
    small = _packing(1)
    big = _packing(16)
    # the first build already overflows 1 pair a sphere; the wall and body lists start small
    small.nb = small._new_neighbours(1, 8, 8)
    small._rebuild_all()
    for _ in range(8):
        small.run(400, chunk=400)
        big.run(400, chunk=400)
    assert small.nb.pj.shape[0] > 300  # it grew
    for f in ("x", "y", "z", "vx", "wy", "fx", "tz"):
        assert np.array_equal(getattr(small.s, f), getattr(big.s, f)), f
    assert np.array_equal(small.bodies.x, big.bodies.x)
    assert np.array_equal(small.ledger, big.ledger)
    assert small.energy()["closure_error"] < 0.05
