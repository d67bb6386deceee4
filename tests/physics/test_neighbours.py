"""The cell list finds exactly the brute-force pairs."""

import numpy as np
import pytest

from embank_design.dem.kernels.neighbours import build
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from tests.naive import pairs_within_gap


@pytest.mark.parametrize("seed,n,rmin,rmax", [(0, 400, 0.01, 0.02), (1, 1500, 0.005, 0.03), (2, 50, 0.1, 0.1)])
def test_cell_list_equals_brute_force(seed, n, rmin, rmax):
    rng = np.random.default_rng(seed)
    m = Model(skin_m=0.004)
    m.add_material(Material("a", 1e5, 1e5))
    side = np.sqrt(n) * 1.6 * rmax
    m.add_disks(rng.uniform(0, side, n), rng.uniform(0, side, n), rng.uniform(rmin, rmax, n), 2000.0, "a")
    m._prepare()
    got = {(i, int(m.nb.j[i, k])) for i in range(n) for k in range(m.nb.n[i])}
    d = m.disks
    assert got == pairs_within_gap(d.x, d.y, d.r, 0.004)
    # a rebuild after random moves still agrees
    d.x[:] += rng.normal(0, 0.01, n)
    build(d, m.nb, m.bonds, 0.004)
    got = {(i, int(m.nb.j[i, k])) for i in range(n) for k in range(m.nb.n[i])}
    assert got == pairs_within_gap(d.x, d.y, d.r, 0.004)


def _listed(m):
    return {(i, int(m.nb.j[i, k])) for i in range(len(m.disks.x)) for k in range(m.nb.n[i])}


def test_fixed_and_clump_pairs_are_left_out_as_brute_force_says():
    """Two fixed disks never interact and the members of one clump never touch each other: the
    list is the brute-force pairs less exactly those (a fixed disk next to a free one, or next
    to another clump's member, stays listed)."""
    rng = np.random.default_rng(4)
    n = 300
    m = Model(skin_m=0.004)
    m.add_material(Material("a", 1e5, 1e5))
    side = np.sqrt(n) * 1.6 * 0.02
    m.add_disks(rng.uniform(0, side, n), rng.uniform(0, side, n), rng.uniform(0.01, 0.02, n), 2000.0, "a")
    d = m.disks
    near_origin = np.argsort(np.hypot(d.x - side / 2, d.y - side / 2))
    clump_a, clump_b = near_origin[:12], near_origin[12:20]
    m.add_clump(clump_a)
    m.add_clump(clump_b)
    fixed = np.setdiff1d(np.nonzero(d.x < side / 3)[0], near_origin[:20])
    d.inv_m[fixed] = 0.0
    d.inv_I[fixed] = 0.0
    m._prepare()
    fixed_set, ca, cb = set(fixed.tolist()), set(clump_a.tolist()), set(clump_b.tolist())
    want = {(i, j) for i, j in pairs_within_gap(d.x, d.y, d.r, 0.004)
            if not (i in fixed_set and j in fixed_set) and not ({i, j} <= ca or {i, j} <= cb)}
    got = _listed(m)
    assert got == want
    # the exclusions did something: fixed–fixed and same-clump pairs exist in the brute force
    allp = pairs_within_gap(d.x, d.y, d.r, 0.004)
    assert sum(i in fixed_set and j in fixed_set for i, j in allp) > 20
    assert sum({i, j} <= ca for i, j in allp) > 5
    assert any((i in fixed_set) != (j in fixed_set) for i, j in got)      # fixed–free kept
    assert any((i in ca) != (j in ca) and ({i, j} & ca) for i, j in got)  # clump–other kept


def test_wall_list_equals_brute_force():
    """Per active wall, the disks within r + skin of its segment (end caps included), from the
    positions of the last rebuild; an inactive wall lists none."""
    from tests.naive import disks_near_segment

    rng = np.random.default_rng(5)
    n, skin = 600, 0.004
    m = Model(skin_m=skin)
    m.add_material(Material("a", 1e5, 1e5))
    side = 1.0
    m.add_disks(rng.uniform(0, side, n), rng.uniform(0, side, n), rng.uniform(0.005, 0.02, n), 2000.0, "a")
    walls = [((0.0, 0.3), (1.0, 0.3)), ((0.2, 0.0), (0.6, 0.8)), ((0.5, 0.5), (0.55, 0.52)), ((0.9, 0.1), (0.9, 0.1))]
    for p0, p1 in walls:
        m.add_wall(p0, p1, "a")
    off = m.add_wall((0.0, 0.7), (1.0, 0.7), "a")
    m.walls.active[off] = 0
    m._prepare()
    d, nb = m.disks, m.nb
    for w, (p0, p1) in enumerate(walls):
        got = set(nb.wall_i[nb.wall_start[w]:nb.wall_start[w + 1]].tolist())
        want = disks_near_segment(d.x_ref, d.y_ref, d.r, p0, p1, skin)
        assert got == want, w
    assert nb.wall_start[2] - nb.wall_start[0] > 30          # the long walls list many disks
    assert nb.wall_start[off + 1] == nb.wall_start[off]
    assert len(disks_near_segment(d.x, d.y, d.r, (0.0, 0.7), (1.0, 0.7), skin)) > 10
