"""Renumbering the disks along a Z-order curve (Model.sort_spatially) leaves the physics alone."""

import numpy as np

from embank_design.dem.bench import lattice_bed
from embank_design.dem.materials import Material
from embank_design.dem.model import Model


def _model(sort: bool) -> tuple[Model, np.ndarray]:
    bed = lattice_bed(30, 8, np.random.default_rng(3))
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("disk", 8e4, 8e4, mu=0.5, beta_n=0.1, mu_r=0.1))
    m.add_disks(bed.x, bed.y, bed.r, 2000.0, "disk")
    m.add_wall((-1.0, 0.0), (bed.width_m + 1.0, 0.0), "disk")
    # a few bonds in the lattice's order, and a side-shear spring set, to be carried along
    m.add_contact_bond(np.arange(0, 20, 2), np.arange(1, 21, 2), 8e4, 8e4, 1e3, 1e3)
    m.set_side_shear(np.full(len(bed.x), 50.0), np.full(len(bed.x), 5.0))
    m.set_phase(0.0, dt_safety=0.2)
    order = m.sort_spatially() if sort else np.arange(len(bed.x))
    return m, order


def test_sorting_renumbers_the_disks_and_keeps_the_motion():
    plain, _ = _model(False)
    moved, order = _model(True)
    assert not np.array_equal(order, np.arange(len(order)))   # the lattice order is not Z-order
    assert np.array_equal(np.sort(order), np.arange(len(order)))
    # bonds follow their disks
    assert np.array_equal(order[moved.bonds.i], plain.bonds.i) and np.array_equal(order[moved.bonds.j], plain.bonds.j)
    for m in (plain, moved):
        m.run(steps=100)
    # the same motion up to the order of summation: positions agree to 1e-9 m (radii 1-2 cm) and
    # the energies to 1e-9 relative over the first 100 steps of the bed's fall; later the
    # collapse of the unsettled lattice is chaotic and rounding differences grow (2e-5 m after
    # 300 steps were seen)
    assert np.max(np.abs(moved.disks.x - plain.disks.x[order])) < 1e-9
    assert np.max(np.abs(moved.disks.y - plain.disks.y[order])) < 1e-9
    e0, e1 = plain.energy(), moved.energy()
    for k in ("kinetic", "elastic", "friction"):
        assert abs(e1[k] - e0[k]) <= 1e-9 * max(abs(e0[k]), 1e-12), k
    assert plain.n_broken == moved.n_broken


def test_sorted_neighbours_are_near_in_memory():
    plain, _ = _model(False)
    moved, _ = _model(True)
    for m in (plain, moved):
        m.run(steps=1)

    def spread(m):  # median |i - j| over listed pairs
        nb = m.nb
        gaps = [abs(int(nb.j[i, k]) - i) for i in range(len(nb.n)) for k in range(nb.n[i])]
        return float(np.median(gaps))

    assert spread(moved) < spread(plain)
