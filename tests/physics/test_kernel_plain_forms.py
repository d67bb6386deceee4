"""The fast kernels give bitwise the numbers of their plain forms (tests/plain_kernels.py).

kernel_cache.SAME_NUMBERS_AS names the hoisted sources by the source they reproduce, so that the
campaign rows made before the edit stay current: that claim must hold on any machine, which a
stored digest could not show (numpy's and libm's last bits differ between CPU models). Here both
forms run on copies of the same state, on the machine at hand, and must agree to the last bit.
"""

import numpy as np
import pytest

from embank_design.dem.kernels.bonds import bond_damping, bond_elastic_energy, bond_forces
from embank_design.dem.kernels.contacts import disk_contacts, pair_constants, wall_contacts
from embank_design.dem.kernels.energy import state_energies
from embank_design.dem.kernels.integrate import kick_drift_reset
from embank_design.dem.kernels.neighbours import build
from embank_design.dem.kernels.rolling import rolling_elastic_energy, rolling_resistance
from embank_design.dem.kernels.side_shear import side_shear_elastic_energy, side_shear_forces
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.dem.state import BOND_CONTACT, DERIVED_BOND_FIELDS, E_CONTACT_LOSS, E_FRICTION, E_SIDE_SHEAR
from tests.plain_kernels import (bond_elastic_energy_plain, bond_forces_plain, build_plain, disk_contacts_plain,
                                 kick_drift_reset_plain, rolling_elastic_energy_plain, rolling_resistance_plain,
                                 side_shear_elastic_energy_plain, side_shear_plain, state_energies_plain,
                                 wall_contacts_plain)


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


# the walls of _walled_model, by role
FLOOR, LEFT, RIGHT, MIDDLE, SLOPE, POINT, INACTIVE = range(7)
MIDDLE_X = 7.5 * 0.098
BOX = (FLOOR, LEFT, RIGHT)


def _walled_model(seed: int) -> Model:
    """The jostling packing in a box (floor, left and right walls touching the outer disks, some
    of them), with a wall standing inside it between two columns (disks touch it from both
    sides, and one at its top end), a sloping wall over the top right, a zero-length wall (a
    point) between two disks, and a wall across the packing switched off. The wall material
    damps by ratio and by rate (both dashpot branches). Four disks of the grid row (the bottom
    one) at the left are held (fixed, at rest, on the floor and the left wall), four soil disks by the left wall
    are one clump; every disk but each fifth has a side spring, with caps from 20 to 600 N/m so
    that some slide and some hold."""
    rng = np.random.default_rng(100 + seed)
    m = _model(seed)
    m.add_material(Material("wall", 3e7, 1.5e7, mu=0.3, beta_n=0.15, gamma_t=5.0))
    right = 15 * 0.098 + 0.047
    m.add_wall((-0.2, -0.047), (1.7, -0.047), "wall")
    m.add_wall((-0.047, -0.1), (-0.047, 0.9), "wall")
    m.add_wall((right, 0.9), (right, -0.1), "wall")          # drawn downwards: the other sense
    m.add_wall((MIDDLE_X, 0.25), (MIDDLE_X, 0.5), "wall")
    m.add_wall((1.0, 0.78), (1.6, 0.6), "wall")
    m.add_wall((12 * 0.098, 3.5 * 0.098), (12 * 0.098, 3.5 * 0.098), "wall")
    m.set_wall_active(m.add_wall((0.1, 3.5 * 0.098), (0.6, 3.5 * 0.098), "wall"), False)
    d = m.disks
    held = np.arange(112, 116)                               # the grid row's first four
    d.inv_m[held] = d.inv_I[held] = d.vx[held] = d.vy[held] = d.w[held] = 0.0
    m.add_clump(np.array([32, 33, 48, 49]))
    n = len(d.x)
    k = np.where(np.arange(n) % 5 == 0, 0.0, 2e5)
    m.set_side_shear(k, rng.uniform(20.0, 600.0, n))
    return m


def _touching(d, walls, w):
    """Disks whose centre is nearer to wall w's segment than their radius (whatever the kernels
    decide): the geometry, in numpy."""
    p0 = np.array([walls.x0[w], walls.y0[w]])
    e = np.array([walls.x1[w], walls.y1[w]]) - p0
    q = np.stack([d.x, d.y], axis=1) - p0
    s = np.clip(q @ e / (e @ e), 0.0, 1.0) if e @ e > 0 else np.zeros(len(d.x))
    return np.hypot(*(q - s[:, None] * e).T) < d.r


@pytest.mark.parametrize("seed", [0, 1])
def test_wall_contacts_match_their_plain_form_bitwise(seed):
    """`wall_contacts` (walls outer, only the disks the wall list names, a quick rejection by
    the line's distance) gives bitwise the disks, wall reactions, shear histories and ledger of
    the plain loop over every disk and wall: on the walled packing as it runs, and on every other
    state with the box walls drawn back by skin/5 (less than the skin/4 a list allows), which
    opens contacts that store shear (the contact release); on every third the middle wall is
    switched off with its disks still listed. The same operations in the same order, so any
    difference is a defect (a disk the list missed, a touching disk the rejection sent away, a
    wrong index)."""
    m = _walled_model(seed)
    m._prepare()
    mem = m.disks.clump >= 0
    held = m.disks.inv_m == 0.0
    seen = {"contacts sliding": 0, "contacts released": 0, "left of the middle wall": 0,
            "right of the middle wall": 0, "on the slope": 0, "on the point": 0, "clump members": 0,
            "held disks on a wall": 0, "across the inactive wall": 0, "switched off, still listed": 0}
    for it in range(30):
        dt = m.params[0]
        d0, walls0, nb0, ledger0 = _copy(m.disks), _copy(m.walls), _copy(m.nb), m.ledger.copy()
        off = [INACTIVE]
        if it % 3 == 2:
            # the middle wall switched off as Model.set_wall_active does, its disks still listed
            # (the list is relisted only at the next chunk): the kernel must skip it itself
            walls0.active[MIDDLE] = 0
            nb0.wall_fs[:, MIDDLE] = 0.0
            off.append(MIDDLE)
            seen["switched off, still listed"] += int(_touching(d0, walls0, MIDDLE).sum())
        if it % 2:
            shift = 0.2 * m.skin_m
            walls0.y0[FLOOR] -= shift
            walls0.y1[FLOOR] -= shift
            walls0.x0[LEFT] -= shift
            walls0.x1[LEFT] -= shift
            walls0.x0[RIGHT] += shift
            walls0.x1[RIGHT] += shift
        runs = []
        for kernel in (wall_contacts, wall_contacts_plain):
            d, walls, nb, ledger = _copy(d0), _copy(walls0), _copy(nb0), ledger0.copy()
            kernel(d, walls, nb, m.mats, dt, ledger)
            runs.append((d, walls, nb, ledger))
        (da, wa, na, la), (db, wb, nb_, lb) = runs
        assert all(_same(a, b) for a, b in zip(da, db))
        assert all(_same(a, b) for a, b in zip(wa, wb))
        assert _same(na.wall_fs, nb_.wall_fs) and _same(la, lb)
        # a switched-off wall: no reaction, no history, though disks overlap it
        assert not wa.fx[off].any() and not wa.fy[off].any() and not na.wall_fs[:, off].any()
        seen["across the inactive wall"] += int(_touching(d0, walls0, INACTIVE).sum())
        seen["contacts sliding"] += int(la[E_FRICTION] != ledger0[E_FRICTION])
        seen["contacts released"] += int(la[E_CONTACT_LOSS] != ledger0[E_CONTACT_LOSS])
        on_mid = na.wall_fs[:, MIDDLE] != 0.0
        seen["left of the middle wall"] += int(np.sum(on_mid & (d0.x < MIDDLE_X)))
        seen["right of the middle wall"] += int(np.sum(on_mid & (d0.x > MIDDLE_X)))
        seen["on the slope"] += int(np.count_nonzero(na.wall_fs[:, SLOPE]))
        seen["on the point"] += int(np.count_nonzero(na.wall_fs[:, POINT]))
        seen["clump members"] += int(np.count_nonzero(na.wall_fs[mem][:, list(BOX)]))
        seen["held disks on a wall"] += int(sum(np.sum(_touching(d0, walls0, w) & held) for w in BOX))
        assert not na.wall_fs[held].any()
        m.run(steps=25, chunk=25)
    assert all(v > 0 for v in seen.values()), seen


EPS = np.finfo(float).eps


@pytest.mark.parametrize("seed", [0, 1])
def test_side_shear_matches_its_plain_form(seed):
    """`side_shear_forces` against the law written out (side_shear_plain), on the walled
    packing as it runs, every other state four steps' drift on (held disks and clump members
    carry springs too; each fifth disk none): springs below their cap, sliding past it, and left
    at it by the last step to round-off. Not bit for bit: past the cap the kernel scales the
    force by s = F_max/|F| and books F_max·(1 − s)·|F|/k, the plain form moves the anchor to the
    stretch F_max/k and books F_max·(|u| − F_max/k); the two are equal in exact arithmetic. The
    anchors then differ by the rounding of x − s·u (an ulp or so of x), the forces by k times
    that, the slip energy by an eps or so of F_max·|u| per disk. Below the cap, and for the
    elastic energy, the operations are the same: bitwise."""
    m = _walled_model(seed)
    m._prepare()
    seen = {"capped": 0, "sliding": 0, "at the cap to round-off": 0, "held": 0, "no spring": 0}
    for it in range(30):
        d0, side0, ledger0 = _copy(m.disks), _copy(m.side), m.ledger.copy()
        d0.fx[:] = 0.0                  # the forces and the slip energy of this call alone
        d0.fy[:] = 0.0
        ledger0[E_SIDE_SHEAR] = 0.0
        if it % 2:
            # four steps' drift: the run left every capped spring at its cap at these positions
            # (to round-off: nothing slides), so on every other state move the disks on
            d0.x[:] += 4.0 * m.params[0] * d0.vx
            d0.y[:] += 4.0 * m.params[0] * d0.vy
        assert side_shear_elastic_energy(d0, side0) == side_shear_elastic_energy_plain(d0, side0)
        runs = []
        for kernel in (side_shear_forces, side_shear_plain):
            d, side, ledger = _copy(d0), _copy(side0), ledger0.copy()
            kernel(d, side, ledger)
            runs.append((d, side, ledger))
        (da, sa, la), (db, sb, lb) = runs
        # past the cap by either form's test: a spring capped at the run's last step holds F_max
        # to round-off, where the two tests may disagree and the anchor may move by less than
        # an ulp while the force is scaled
        ux, uy = d0.x - side0.ax, d0.y - side0.ay
        u = np.sqrt(ux * ux + uy * uy)
        f = np.sqrt((-side0.k * ux) ** 2 + (-side0.k * uy) ** 2)
        spring = side0.k > 0.0
        capped = spring & ((f > side0.fmax) | (side0.k * u > side0.fmax))
        held = spring & ~capped
        # below the cap: the same arithmetic, the same bits
        assert _same(da.fx[~capped], db.fx[~capped]) and _same(da.fy[~capped], db.fy[~capped])
        assert _same(sa.ax[~capped], sb.ax[~capped]) and _same(sa.ay[~capped], sb.ay[~capped])
        assert not da.fx[~spring].any() and not da.fy[~spring].any()
        # at the cap: round-off (see the docstring). Anchors within 2 ulp of the coordinates
        # (measured: 0.63), forces within k times that (measured: 0.47·k·ulp)
        ulp = EPS * np.maximum(np.abs(d0.x), np.abs(d0.y))
        assert np.all(np.abs(sa.ax - sb.ax) <= 2.0 * ulp) and np.all(np.abs(sa.ay - sb.ay) <= 2.0 * ulp)
        assert np.all(np.abs(da.fx - db.fx) <= 2.0 * side0.k * ulp)
        assert np.all(np.abs(da.fy - db.fy) <= 2.0 * side0.k * ulp)
        # the capped force is F_max along −u (the law itself, to round-off)
        f_after = np.hypot(da.fx, da.fy)
        assert np.allclose(f_after[capped], side0.fmax[capped], rtol=4 * EPS, atol=0.0)
        # slip energy: each disk's slip |u| − F_max/k is a difference of near-equal lengths,
        # good to an ulp or so of |u|; so 2 eps of sum(F_max·|u|) (measured: 0.27 eps of it)
        slip_scale = np.sum(side0.fmax[capped] * u[capped])
        assert abs(la[E_SIDE_SHEAR] - lb[E_SIDE_SHEAR]) <= 2.0 * EPS * slip_scale
        assert _same(np.delete(la, E_SIDE_SHEAR), np.delete(lb, E_SIDE_SHEAR))
        if capped.any():
            assert la[E_SIDE_SHEAR] > ledger0[E_SIDE_SHEAR]
        assert side_shear_elastic_energy(da, sa) == side_shear_elastic_energy_plain(da, sa)
        seen["capped"] += int(capped.sum())
        seen["sliding"] += int(np.sum(capped & (f > (1.0 + 1e-9) * side0.fmax)))
        seen["at the cap to round-off"] += int(np.sum(spring & (np.abs(f - side0.fmax) <= 1e-12 * side0.fmax)))
        seen["held"] += int(np.sum(held & (u > 0.0)))
        seen["no spring"] += int(np.sum(~spring))
        m.run(steps=25, chunk=25)
    assert all(v > 0 for v in seen.values()), seen


@pytest.mark.parametrize("seed", [0, 1])
def test_energy_kernels_match_their_plain_forms(seed):
    """`state_energies`, `rolling_elastic_energy` and `bond_elastic_energy` (what Model.energy
    adds up) against plain forms, on the walled packing as it runs: free disks, held disks on the
    floor and the left wall (no kinetic, no gravity, no wall energy), a clump (counted once, as a
    body), rolling moments, contact bonds intact (their pairs' overlap is the bond's) and broken,
    parallel bonds that bend and that do not. Kinetic, gravity, the disk pairs, the rolling
    springs and the bonds are the same operations in the same order: bitwise. The wall overlaps
    are measured as the force kernel does (nearest point x0 + s·e, then x − it) where the kernel
    takes x − x0 − s·e: the distance differs by a few ulp of the coordinates (~1e-16 m on a
    ~1e-3 m overlap), so with the walls the elastic energy and the normal-force sum agree to
    round-off (without them, bitwise); the count agrees exactly."""
    m = _walled_model(seed)
    m._prepare()
    held = m.disks.inv_m == 0.0
    seen = {"clump": len(m.clumps.x), "rolling moments": 0, "bonded overlaps": 0, "broken bonds' overlaps": 0,
            "bent beams": 0, "flexible beams": 0, "held disks on a wall": 0, "wall contacts": 0}
    for it in range(30):
        d, cl, walls, nb, roll, bonds = m.disks, m.clumps, m.walls, m.nb, m.roll, m.bonds
        assert roll.seen[0] == nb.info[0]          # the moments sit in the list's slots
        # without the walls: the same operations, the same bits
        no_walls = walls._replace(active=np.zeros_like(walls.active))
        assert _same(state_energies(d, cl, no_walls, nb, m.mats, bonds, m.g),
                     state_energies_plain(d, cl, no_walls, nb, m.mats, bonds, m.g))
        a = state_energies(d, cl, walls, nb, m.mats, bonds, m.g)
        b = state_energies_plain(d, cl, walls, nb, m.mats, bonds, m.g)
        assert _same(a[[0, 1, 2, 5]], b[[0, 1, 2, 5]])
        # with them: an ulp of a coordinate in a wall distance is a relative 2·eps·r/overlap of
        # the overlap (~50 eps here) in that contact's term, and the sums over ~140 contacts round
        # differently after it; measured up to 14 eps of the elastic energy and 8 eps of the
        # normal-force sum, so 64 eps (the wall contacts' shear energy off by 2 % moves the
        # elastic energy by 4e7 times that)
        assert abs(a[3] - b[3]) <= 64 * EPS * abs(a[3]) and abs(a[4] - b[4]) <= 64 * EPS * abs(a[4])
        n_wall = sum(int(np.sum(_touching(d, walls, w) & ~held)) for w in range(len(walls.x0))
                     if walls.active[w])
        assert _same(np.float64(rolling_elastic_energy(d, nb, m.mats, roll)),
                     np.float64(rolling_elastic_energy_plain(d, nb, m.mats, roll)))
        assert _same(np.float64(bond_elastic_energy(d, bonds)), np.float64(bond_elastic_energy_plain(d, bonds)))
        seen["rolling moments"] += int(np.count_nonzero(roll.mr))
        # listed pairs that overlap with an intact contact bond (the bond's energy) and with a
        # broken one (a contact again)
        ii, kk = np.nonzero((nb.bond >= 0) & (np.arange(nb.j.shape[1]) < nb.n[:, None]))
        jj = nb.j[ii, kk]
        touch = np.hypot(d.x[jj] - d.x[ii], d.y[jj] - d.y[ii]) < d.r[ii] + d.r[jj]
        broken = bonds.broken[nb.bond[ii, kk]] != 0
        seen["bonded overlaps"] += int(np.sum(touch & ~broken))
        seen["broken bonds' overlaps"] += int(np.sum(touch & broken))
        beams = (bonds.kind != BOND_CONTACT) & (bonds.broken == 0)
        seen["bent beams"] += int(np.count_nonzero(bonds.mom[beams & (bonds.mscale > 0)]))
        seen["flexible beams"] += int(np.sum(beams & (bonds.mscale == 0)))
        seen["held disks on a wall"] += int(sum(np.sum(_touching(d, walls, w) & held) for w in BOX))
        seen["wall contacts"] += n_wall
        m.run(steps=25, chunk=25)
    assert all(v > 0 for v in seen.values()), seen
