"""The fast kernels give bitwise the numbers of their plain forms (tests/plain_kernels.py).

kernel_cache.SAME_NUMBERS_AS names the hoisted sources by the source they reproduce, so that the
campaign rows made before the edit stay current: that claim must hold on any machine, which a
stored digest could not show (numpy's and libm's last bits differ between CPU models). Here both
forms run on copies of the same state, on the machine at hand, and must agree to the last bit.
"""

import numpy as np
import pytest

from embank_design.dem.kernels.bonds import bond_damping, bond_forces
from embank_design.dem.kernels.contacts import disk_contacts, pair_constants
from embank_design.dem.kernels.integrate import kick_drift_reset
from embank_design.dem.kernels.neighbours import build
from embank_design.dem.kernels.rolling import rolling_resistance
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.dem.state import DERIVED_BOND_FIELDS
from tests.plain_kernels import (bond_forces_plain, build_plain, disk_contacts_plain, kick_drift_reset_plain,
                                 rolling_resistance_plain)


def _copy(t):
    return type(t)(*(a.copy() for a in t))


def _same(a, b) -> bool:
    """Bitwise equal (the sign of a zero included)."""
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def _model(seed: int) -> Model:
    """A jostling bonded packing: 16×8 disks overlapping a little, soil (rolling resistance) and a
    grid row, contact bonds, cement and flexible parallel bonds, random velocities and spins
    large enough that within a few hundred steps pairs close and open, caps are reached and
    bonds of both kinds break."""
    rng = np.random.default_rng(seed)
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("soil", 1e7, 5e6, mu=0.5, beta_n=0.2, beta_t=0.1, mu_r=0.3))
    m.add_material(Material("grid", 2e7, 1e7, mu=0.4, beta_n=0.1))
    nx, ny, s = 16, 8, 0.098
    gx, gy = np.meshgrid(np.arange(nx) * s, np.arange(ny) * s)
    x = gx.ravel() + rng.uniform(-0.002, 0.002, nx * ny)
    y = gy.ravel() + rng.uniform(-0.002, 0.002, nx * ny)
    r = rng.uniform(0.046, 0.051, nx * ny)
    soil = m.add_disks(x[nx:], y[nx:], r[nx:], 2000.0, "soil")
    grid = m.add_disks(x[:nx], y[:nx], r[:nx], 2000.0, "grid")
    d = m.disks
    d.vx[:] = rng.normal(0.0, 1.5, len(d.x))
    d.vy[:] = rng.normal(0.0, 1.5, len(d.x))
    d.w[:] = rng.normal(0.0, 10.0, len(d.x))
    right = soil[(np.arange(len(soil)) % nx) < nx - 1]
    m.add_contact_bond(right[::2], right[::2] + 1, 1e7, 5e6, 300.0, 200.0)
    m.add_parallel_bond(grid[:-1:2], grid[1::2], 1e9, 5e8, 0.5, 1e5, 1e5, bending=1.0)
    m.add_parallel_bond(grid[1:-1:2], grid[2::2], 1e9, 5e8, 0.5, 1e5, 1e5, bending=0.0)
    m.set_phase(local_damping=0.0, dt_safety=0.2)
    return m


@pytest.mark.parametrize("seed", [0, 1])
def test_fast_kernels_match_their_plain_forms_bitwise(seed):
    m = _model(seed)
    m._prepare()
    seen = {"contacts sliding": 0, "contacts released": 0, "rolling capped": 0, "rolling released": 0,
            "bonds broken": 0}
    for it in range(40):
        dt = m.params[0]
        d0, roll0, bonds0, ledger0 = _copy(m.disks), _copy(m.roll), _copy(m.bonds), m.ledger.copy()
        if it % 2:
            # every other state pulled apart by 0.5 %: contacts carrying a rolling moment open
            # (the release branch), bonds stretch
            d0.x[:] *= 1.005
            d0.y[:] *= 1.005
        # disk contacts (the fast one reads the dashpots pair_constants fills)
        runs = []
        for kernel in (disk_contacts, disk_contacts_plain):
            d, nb, ledger = _copy(d0), _copy(m.nb), ledger0.copy()
            if kernel is disk_contacts:
                pair_constants(d, nb, m.mats)
            kernel(d, nb, m.mats, bonds0, dt, ledger)
            runs.append((d, nb, ledger))
        (da, na, la), (db, nb_, lb) = runs
        assert all(_same(a, b) for a, b in zip(da, db))
        assert _same(na.fs, nb_.fs) and _same(la, lb)
        seen["contacts sliding"] += int(la[0] != ledger0[0])
        seen["contacts released"] += int(la[4] != ledger0[4])
        # rolling resistance (the neighbour list is the model's; its histories are not written)
        runs = []
        for kernel in (rolling_resistance, rolling_resistance_plain):
            d, roll, ledger = _copy(d0), _copy(roll0), ledger0.copy()
            if kernel is rolling_resistance:
                pair_constants(d, m.nb, m.mats)  # R* and k_r of the slots (the model's list)
            kernel(d, m.nb, m.mats, bonds0, roll, dt, ledger)
            runs.append((d, roll, ledger))
        (da, ra, la), (db, rb, lb) = runs
        assert _same(da.tq, db.tq) and _same(ra.mr, rb.mr) and _same(la, lb)
        assert all(_same(a, b) for a, b in zip(ra, rb))
        seen["rolling capped"] += int(la[0] != ledger0[0])
        seen["rolling released"] += int(la[4] != ledger0[4])
        # bonds
        runs = []
        for kernel in (bond_forces, bond_forces_plain):
            d, bonds, ledger = _copy(d0), _copy(bonds0), ledger0.copy()
            if kernel is bond_forces:
                bond_damping(d, bonds, m.mats)
            n = kernel(d, bonds, m.mats, dt, ledger)
            runs.append((d, bonds, ledger, n))
        (da, ba, la, na), (db, bb, lb, nb_) = runs
        assert na == nb_
        assert all(_same(a, b) for a, b in zip(da, db))
        assert all(_same(a, b) for a, b, f in zip(ba, bb, ba._fields) if f not in DERIVED_BOND_FIELDS)
        assert _same(la, lb)
        seen["bonds broken"] += na
        m.run(steps=25, chunk=25)
    # the comparison covered the branches that matter: caps reached, histories released on
    # separation, bonds broken (counts over the 40 states)
    assert all(v > 0 for v in seen.values()), seen


def _narrow(nb, k_slots: int):
    """A copy of the list `nb` in rows of k_slots slots (wider or narrower), contents kept."""
    n, k = nb.j.shape

    def resize(a):
        if a.ndim != 2 or a.shape != (n, k):
            return a.copy()
        out = np.full((n, k_slots), -1 if a.dtype.kind == "i" else 0, a.dtype)
        m = min(k, k_slots)
        out[:, :m] = a[:, :m]
        return out

    out = type(nb)(*(resize(a) for a in nb))
    return out._replace(n=np.minimum(nb.n, k_slots))


@pytest.mark.parametrize("seed", [0, 1])
def test_fast_neighbour_build_matches_its_plain_form_bitwise(seed):
    """The hoisted `build` lists the same pairs in the same slots, with the same carried shear
    history and bond ids, as its plain form: on the jostling packing as it runs, with the grid
    row fixed and eight soil disks made one clump (pairs the list must leave out). With rows of
    two slots it overflows, and must then give back the list it was given (partners and shear
    histories), which Model._rebuild grows and builds from again: so no history is lost
    (tests/physics/test_neighbour_overflow.py checks the whole run)."""
    m = _model(seed)
    m._prepare()
    seen = {"history carried": 0, "bonded pairs": 0, "overflow": 0, "history given back": 0}
    for it in range(20):
        d0 = _copy(m.disks)
        if it % 2:
            d0.inv_m[:16] = 0.0           # the grid row fixed: fixed pairs are not listed
            d0.clump[16:24] = 0           # eight soil disks one body: no pairs inside it
        runs = []
        for kernel in (build, build_plain):
            d, nb = _copy(d0), _copy(m.nb)
            flag = kernel(d, nb, m.bonds, m.skin_m)
            runs.append((d, nb, flag))
        (da, na, fa), (db, nb_, fb) = runs
        assert fa == fb == 0
        assert all(_same(a, b) for a, b in zip(na, nb_))
        assert _same(da.x_ref, db.x_ref) and _same(da.y_ref, db.y_ref)
        seen["history carried"] += int(np.count_nonzero(na.fs))
        seen["bonded pairs"] += int(np.count_nonzero(na.bond >= 0))
        # the overflow path: rows of two slots; an overflowing build gives back what it was given
        short = _narrow(m.nb, 2)
        given = _copy(short)
        flag = build(_copy(d0), short, m.bonds, m.skin_m)
        if flag:
            assert _same(short.n, given.n)
            used = np.arange(2) < given.n[:, None]      # the slots in use (past them: scratch)
            assert _same(short.j[used], given.j[used]) and _same(short.fs[used], given.fs[used])
            seen["overflow"] += 1
            seen["history given back"] += int(np.count_nonzero(given.fs))
        m.run(steps=25, chunk=25)
    assert all(v > 0 for v in seen.values()), seen


@pytest.mark.parametrize("alpha", [0.0, 0.7])
def test_fast_kick_drift_matches_its_plain_form_bitwise(alpha):
    """The merged kick-and-drift (member forces summed in the main pass, members placed and
    tested for travel in one pass) gives bitwise the plain form's disks, clumps, ledger and
    rebuild flag: the jostling packing with two clumps of soil disks and the grid row fixed,
    with and without local damping, with a travel limit that some states pass and some do not."""
    m = _model(0)
    m.add_clump(np.arange(20, 26))
    m.add_clump(np.arange(60, 64))
    m.disks.inv_m[:4] = 0.0
    m.disks.inv_I[:4] = 0.0
    m._prepare()
    seen = {"far": 0, "near": 0}
    for it in range(30):
        runs = []
        for kernel in (kick_drift_reset, kick_drift_reset_plain):
            d, cl, ledger = _copy(m.disks), _copy(m.clumps), m.ledger.copy()
            far = kernel(d, cl, m.params[0], alpha, 9.81, 0.004 if it % 2 else 0.1, ledger)
            runs.append((d, cl, ledger, far))
        (da, ca, la, fa), (db, cb, lb, fb) = runs
        assert fa == fb
        assert all(_same(a, b) for a, b in zip(da, db))
        assert all(_same(a, b) for a, b in zip(ca, cb))
        assert _same(la, lb)
        seen["far" if fa else "near"] += 1
        m.run(steps=20, chunk=20)
    assert all(v > 0 for v in seen.values()), seen


def test_plain_forms_import_nothing_from_the_kernels_they_check():
    """tests/plain_kernels.py may read the state's constants, never a kernel or its helpers: an
    edit of an imported helper would change both sides of the comparison at once."""
    import ast
    from pathlib import Path

    tree = ast.parse((Path(__file__).parents[1] / "plain_kernels.py").read_text())
    mods = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    mods += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert not [m for m in mods if m and m.startswith("embank_design.dem.kernels")], mods
