"""The one stateful object of the solver: owns the state, steps it in chunks, keeps the ledger.

Python builds the system (disks, walls, clumps, bonds), picks the phase settings (local damping,
time-step safety) and calls the numba step driver for chunks of steps; nothing in Python runs
per step. Bodies may be added or removed between chunks (construction is staged).

Notes
-----
Time step (YADE `PWaveTimeStep` in spirit): dt = safety · min_i sqrt(m_i / k_i), with k_i the
stiffest spring disk i can feel (largest pair stiffness of its material plus its bonds), also for
rotation (I/(ks·r²) = m/(2·ks)). Safety 0.1–0.3 covers the several contacts a disk carries at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from embank_design.dem import state as st
from embank_design.dem.kernels import neighbours as knb
from embank_design.dem.kernels.bonds import bond_elastic_energy
from embank_design.dem.kernels.rolling import rolling_elastic_energy
from embank_design.dem.kernels.side_shear import side_shear_elastic_energy
from embank_design.dem.kernels.energy import max_unbalanced_force, state_energies
from embank_design.dem.kernels.step import P_ALPHA, P_DT, P_G, P_SKIN, compute_forces, run_chunk
from embank_design.dem.materials import Material, MaterialTable

SOLVER_VERSION = "0.1.0"
DT_RULES = ("bonds", "contacts")
_KB = 8  # contact bonds a disk can carry


@dataclass
class Phase:
    """Settings of a stage of a run.

    local_damping : Cundall local damping coefficient alpha [-], [0, 1) (0 for dynamics)
    dt_safety : fraction of the critical time step [-], (0, 1]
    dt_s : fixed time step [s], only for comparisons with other codes (a benchmark must use
        their literal dt); still refused above the critical step. None: dt from dt_safety.
    dt_rule : how the critical step counts a disk's springs (Model.critical_dt): "bonds" (one
        contact at its stiffest pair plus its bonds) or "contacts" (also every listed pair)
    """

    local_damping: float = 0.0
    dt_safety: float = 0.2
    dt_s: float | None = None
    dt_rule: str = "bonds"


class Model:
    """A 2D DEM system of disks, clumps, walls and bonds (unit out-of-plane thickness)."""

    def __init__(self, gravity_m_s2: float = 9.81, skin_m: float | None = None, k_slots: int = 12):
        self.materials = MaterialTable()
        self.g = float(gravity_m_s2)
        self.disks = st.empty_disks()
        self.clumps = st.empty_clumps()
        self.walls = st.empty_walls()
        self.bonds = st.empty_bonds()
        self.nb: st.Neighbours | None = None
        self._skin = skin_m
        self._k = k_slots
        self.phase = Phase()
        self.params = np.zeros(4)
        self.ledger = np.zeros(len(st.LEDGER_NAMES))
        self.time_s = 0.0
        self.n_steps = 0
        self.n_broken = 0
        self._mats = None
        self._forces_valid = False
        self._ref = None
        self.roll = self._empty_roll(0, k_slots)
        self.side = st.empty_side()

    # ---- building ----------------------------------------------------------------------------
    def add_material(self, material: Material) -> int:
        self._mats = None
        return self.materials.add(material)

    def set_pair(self, a, b, **values: float) -> None:
        self._mats = None
        self.materials.set_pair(a, b, **values)

    def add_disks(self, x, y, r, density_kg_m3, material: str | int, group: int = st.GROUP_SOIL,
                  vx=0.0, vy=0.0, fixed: bool = False) -> np.ndarray:
        """Add disks (unit thickness: m = rho·pi·r²). Returns their indices."""
        x, y, r = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (x, y, r))
        n = len(x)
        if len(y) != n or len(r) != n:
            raise ValueError(f"x, y, r must have equal lengths, got {len(x)}, {len(y)}, {len(r)}")
        if n and (r.min() <= 0.0):
            raise ValueError(f"disk radius must be > 0 m, got min {r.min():g} m")
        mat = material if isinstance(material, int) else self.materials.id(material)
        new = st.empty_disks(n)
        new.x[:] = x
        new.y[:] = y
        new.vx[:] = vx
        new.vy[:] = vy
        new.r[:] = r
        m = density_kg_m3 * math.pi * r**2
        new.m[:] = m
        if not fixed:
            new.inv_m[:] = 1.0 / m
            new.inv_I[:] = 1.0 / (0.5 * m * r**2)
        new.mat[:] = mat
        new.group[:] = group
        new.x_ref[:] = np.inf  # force a neighbour rebuild
        first = len(self.disks.x)
        self.disks = st.concat(self.disks, new)
        if len(self.side.k):
            pad = st.empty_side(n)
            pad.ax[:], pad.ay[:] = x, y
            self.side = st.concat(self.side, pad)
        self._grow_neighbours()
        return np.arange(first, first + n)

    def set_side_shear(self, k_N_m: np.ndarray, fmax_N: np.ndarray) -> None:
        """Out-of-plane side drag on every disk (kernels/side_shear.py): stiffness k [N/m per m]
        and cap [N/m] per disk, anchored at the present positions; zero arrays switch it off."""
        n = len(self.disks.x)
        k, f = np.asarray(k_N_m, float), np.asarray(fmax_N, float)
        if k.shape != (n,) or f.shape != (n,):
            raise ValueError(f"side shear arrays must have one value per disk ({n}), got {k.shape}, {f.shape}")
        if np.any(k < 0) or np.any(f < 0):
            raise ValueError("side shear stiffness and cap must be >= 0")
        self.side = st.SideShear(self.disks.x.copy(), self.disks.y.copy(), k.copy(), f.copy())
        self._forces_valid = False

    def clear_side_shear(self) -> None:
        self.side = st.empty_side()
        self._forces_valid = False

    def release(self, index: np.ndarray) -> None:
        """Let held (fixed) disks move freely from rest."""
        d = self.disks
        d.inv_m[index] = 1.0 / d.m[index]
        d.inv_I[index] = 1.0 / (0.5 * d.m[index] * d.r[index] ** 2)
        d.vx[index] = 0.0
        d.vy[index] = 0.0
        d.w[index] = 0.0
        self._forces_valid = False

    def add_wall(self, p0, p1, material: str | int) -> int:
        w = st.empty_walls(1)
        w.x0[0], w.y0[0] = p0
        w.x1[0], w.y1[0] = p1
        w.mat[0] = material if isinstance(material, int) else self.materials.id(material)
        self.walls = st.concat(self.walls, w)
        if self.nb is not None:
            self.nb = self.nb._replace(wall_fs=np.hstack([self.nb.wall_fs, np.zeros((len(self.disks.x), 1))]))
        self._forces_valid = False
        return len(self.walls.x0) - 1

    def set_wall_active(self, wall: int, active: bool) -> None:
        self.walls.active[wall] = 1 if active else 0
        if self.nb is not None and not active:
            self.nb.wall_fs[:, wall] = 0.0
        self._forces_valid = False

    def add_clump(self, members: np.ndarray, mass_kg: float | None = None, inertia_kg_m2: float | None = None,
                  centroid: tuple[float, float] | None = None, vx: float = 0.0, vy: float = 0.0,
                  w: float = 0.0) -> int:
        """Make the disks `members` one rigid body. Without mass/inertia/centroid they are the
        members' (parallel-axis theorem over unit-thickness disks, overlaps counted twice);
        a block of known solid shape passes its own (its members are only its boundary)."""
        d = self.disks
        members = np.asarray(members)
        mi = d.m[members]
        if centroid is None:
            centroid = (float(np.sum(mi * d.x[members]) / mi.sum()), float(np.sum(mi * d.y[members]) / mi.sum()))
        cx, cy = centroid
        if mass_kg is None:
            mass_kg = float(mi.sum())
        if inertia_kg_m2 is None:
            inertia_kg_m2 = float(np.sum(0.5 * mi * d.r[members] ** 2
                                         + mi * ((d.x[members] - cx) ** 2 + (d.y[members] - cy) ** 2)))
        c = st.empty_clumps(1)
        c.x[0], c.y[0], c.vx[0], c.vy[0], c.w[0] = cx, cy, vx, vy, w
        c.m[0], c.I[0] = mass_kg, inertia_kg_m2
        cid = len(self.clumps.x)
        self.clumps = st.concat(self.clumps, c)
        d.clump[members] = cid
        d.bx[members] = d.x[members] - cx
        d.by[members] = d.y[members] - cy
        d.m[members] = mass_kg
        d.inv_m[members] = 1.0 / mass_kg
        d.inv_I[members] = 1.0 / inertia_kg_m2
        d.vx[members] = vx - w * d.by[members]
        d.vy[members] = vy + w * d.bx[members]
        d.x_ref[:] = np.inf
        self._forces_valid = False
        return cid

    def add_contact_bond(self, i, j, kn_N_m: float, ks_N_m: float, normal_strength_N: float,
                         shear_strength_N: float) -> np.ndarray:
        """Contact bonds between disks i[k] and j[k] (PFC contact bond; strengths in N/m).

        Reference distance d0 = max(distance now, ri + rj): a bond at a touching contact takes
        over the contact's compression, one across a gap starts force-free (never in tension)."""
        i, j = np.atleast_1d(i), np.atleast_1d(j)
        d = self.disks
        b = st.empty_bonds(len(i))
        b.i[:], b.j[:] = i, j
        b.kind[:] = st.BOND_CONTACT
        b.kn[:], b.ks[:], b.sn[:], b.ss[:] = kn_N_m, ks_N_m, normal_strength_N, shear_strength_N
        b.d0[:] = np.maximum(np.hypot(d.x[j] - d.x[i], d.y[j] - d.y[i]), d.r[i] + d.r[j])
        return self._add_bonds(b)

    def add_parallel_bond(self, i, j, kn_Pa_m: float, ks_Pa_m: float, radius_multiplier: float,
                          tensile_strength_Pa: float, shear_strength_Pa: float,
                          bending: float = 1.0) -> np.ndarray:
        """Parallel bonds (Potyondy & Cundall 2004) between disks i[k] and j[k]; `bending` scales
        the bond's moment stiffness (0 = flexible pin-jointed chain)."""
        i, j = np.atleast_1d(i), np.atleast_1d(j)
        d = self.disks
        b = st.empty_bonds(len(i))
        b.i[:], b.j[:] = i, j
        b.kind[:] = st.BOND_PARALLEL
        b.kn[:], b.ks[:] = kn_Pa_m, ks_Pa_m
        b.rad[:] = radius_multiplier * np.minimum(d.r[i], d.r[j])
        b.sn[:], b.ss[:] = tensile_strength_Pa, shear_strength_Pa
        b.d0[:] = np.hypot(d.x[j] - d.x[i], d.y[j] - d.y[i])
        b.mscale[:] = bending
        return self._add_bonds(b)

    def _add_bonds(self, b: st.Bonds) -> np.ndarray:
        if len(b.i) and (np.any(b.i == b.j) or max(b.i.max(), b.j.max()) >= len(self.disks.x)):
            raise ValueError("bond ends must be two different existing disks")
        first = len(self.bonds.i)
        self.bonds = st.concat(self.bonds, b)
        self._index_contact_bonds()
        self.disks.x_ref[:] = np.inf
        self._forces_valid = False
        return np.arange(first, first + len(b.i))

    def remove_clump(self, clump: int) -> None:
        """Delete a clump and its member disks (e.g. a block before the next impact)."""
        members = self.disks.clump == clump
        self.disks.clump[members] = -1
        self.remove_disks(members)
        keep = np.arange(len(self.clumps.x)) != clump
        self.clumps = st.select(self.clumps, np.nonzero(keep)[0])
        later = self.disks.clump > clump
        self.disks.clump[later] -= 1

    def sort_spatially(self) -> np.ndarray:
        """Renumber the disks along a Z-order (Morton) curve of cells 2·r_max + skin wide, so
        that disks near in space are near in memory; returns `order` (new disk k was old
        order[k]).

        For large models, whose arrays outgrow a core's L2 cache (beyond ~10k disks): the contact
        loop then finds a disk's partners in cache (DESIGN §11, the 64k bench bed). The physics is
        the same, but the forces on a disk are summed in another order, so the numbers differ in
        their last bits, and a chaotic run diverges from the unsorted one as a new seed would.
        The embankment builder does not call it (2–6k disks fit in L2, and the shipped results
        are those of the builder's order). Contact history is reset, as in `remove_disks`: call
        it before running; disk indices held outside the model must be mapped through `order`."""
        d = self.disks
        n = len(d.x)
        if n == 0:
            return np.arange(0)
        cell = 2.0 * float(d.r.max()) + self.skin_m
        cx = np.floor((d.x - d.x.min()) / cell).astype(np.uint64)
        cy = np.floor((d.y - d.y.min()) / cell).astype(np.uint64)

        def spread(v):  # bits b of v to bits 2b (v < 2^32)
            v = (v | (v << np.uint64(16))) & np.uint64(0x0000FFFF0000FFFF)
            v = (v | (v << np.uint64(8))) & np.uint64(0x00FF00FF00FF00FF)
            v = (v | (v << np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
            v = (v | (v << np.uint64(2))) & np.uint64(0x3333333333333333)
            return (v | (v << np.uint64(1))) & np.uint64(0x5555555555555555)

        order = np.argsort(spread(cx) | (spread(cy) << np.uint64(1)), kind="stable")
        new_index = np.empty(n, np.int64)
        new_index[order] = np.arange(n)
        self._take_disks(order, new_index, np.arange(len(self.bonds.i)))
        return order

    def remove_disks(self, mask: np.ndarray) -> None:
        """Delete the disks where mask is True, with their bonds (contact history is reset)."""
        keep = ~np.asarray(mask, dtype=bool)
        if np.any(self.disks.clump[~keep] >= 0):
            raise ValueError("cannot remove clump members")
        bk = keep[self.bonds.i] & keep[self.bonds.j]
        self._take_disks(np.nonzero(keep)[0], np.cumsum(keep) - 1, np.nonzero(bk)[0])

    def _take_disks(self, rows: np.ndarray, new_index: np.ndarray, bonds_kept: np.ndarray) -> None:
        """Keep disks `rows` in that order (old disk k becomes new_index[k]) and bonds `bonds_kept`
        (both ends among the rows); contact history is reset."""
        self.disks = st.select(self.disks, rows)
        if len(self.side.k):
            self.side = st.select(self.side, rows)
        self.bonds = st.select(self.bonds, bonds_kept)
        self.bonds.i[:] = new_index[self.bonds.i]
        self.bonds.j[:] = new_index[self.bonds.j]
        self.nb = None
        self._grow_neighbours()
        self._index_contact_bonds()
        self.disks.x_ref[:] = np.inf

    # ---- neighbour arrays --------------------------------------------------------------------
    def _grow_neighbours(self, k_slots: int | None = None) -> None:
        """(Re)allocate neighbour arrays for the current disk count, keeping existing history."""
        n = len(self.disks.x)
        k = k_slots or self._k
        self._k = k
        nw = len(self.walls.x0)
        ncell = 4 * n + 64
        old = self.nb
        nb = st.Neighbours(
            j=np.zeros((n, k), np.int32), n=np.zeros(n, np.int32), fs=np.zeros((n, k)),
            bond=np.full((n, k), -1, np.int32), j_old=np.zeros((n, k), np.int32),
            n_old=np.zeros(n, np.int32), fs_old=np.zeros((n, k)), cell_of=np.zeros(n, np.int64),
            order=np.zeros(n, np.int32), cell_start=np.zeros(ncell + 1, np.int64),
            cell_fill=np.zeros(ncell, np.int64), wall_fs=np.zeros((n, nw)),
            disk_bonds=np.full((n, _KB), -1, np.int32), info=np.zeros(4, np.int64),
            wall_i=np.zeros(n + 64 if old is None else max(n + 64, len(old.wall_i)), np.int32),
            wall_start=np.zeros(nw + 1, np.int64), wall_ref=np.full((nw, 5), -1.0),  # unlisted
            cn=np.zeros((n, k)), ct=np.zeros((n, k)), rstar=np.zeros((n, k)),
            kr=np.zeros((n, k)))  # the last four filled by pair_constants before any force
        if old is not None:
            m = min(len(old.n), n)
            kk = min(old.j.shape[1], k)
            nb.j[:m, :kk] = old.j[:m, :kk]
            nb.fs[:m, :kk] = old.fs[:m, :kk]
            nb.bond[:m, :kk] = old.bond[:m, :kk]
            nb.n[:m] = np.minimum(old.n[:m], kk)
            nb.wall_fs[:m, :old.wall_fs.shape[1]] = old.wall_fs[:m]
            nb.disk_bonds[:m] = old.disk_bonds[:m]
            nb.info[0] = old.info[0]
        self.nb = nb
        self.roll = self._empty_roll(0, k)
        self._forces_valid = False

    @staticmethod
    def _empty_roll(n: int, k: int) -> st.Rolling:
        return st.Rolling(np.zeros((n, k)), np.zeros((n, k)), np.zeros((n, k), np.int32), np.zeros(n, np.int32),
                          np.full(1, -1, np.int64))

    @staticmethod
    def _widened_roll(roll: st.Rolling, k: int) -> st.Rolling:
        """The rolling history `roll` in rows of k slots (k ≥ its own), slots and counts kept."""
        n, k_old = roll.mr.shape
        if n == 0:
            return Model._empty_roll(0, k)
        wide = Model._empty_roll(n, k)
        wide.mr[:, :k_old] = roll.mr
        wide.mr_old[:, :k_old] = roll.mr_old
        wide.j_seen[:, :k_old] = roll.j_seen
        wide.n_seen[:] = roll.n_seen
        wide.seen[:] = roll.seen
        return wide

    def _ensure_roll(self) -> None:
        """Rolling history slots, only when some material resists rolling (else zero-size)."""
        n, k = self.nb.j.shape
        want = n if np.any(self.mats.mu_r > 0.0) else 0
        if self.roll.mr.shape != (want, k):
            self.roll = self._empty_roll(want, k)

    def _index_contact_bonds(self) -> None:
        self.nb.disk_bonds[:] = -1
        fill = np.zeros(len(self.disks.x), np.int64)
        # broken contact bonds are ordinary contacts: only intact ones are looked up
        for b in np.nonzero((self.bonds.kind == st.BOND_CONTACT) & (self.bonds.broken == 0))[0]:
            for e in (self.bonds.i[b], self.bonds.j[b]):
                if fill[e] >= _KB:
                    raise ValueError(f"disk {e} has more than {_KB} contact bonds")
                self.nb.disk_bonds[e, fill[e]] = b
                fill[e] += 1

    # ---- running -----------------------------------------------------------------------------
    @property
    def skin_m(self) -> float:
        if self._skin is not None:
            return self._skin
        return 0.5 * float(self.disks.r.min()) if len(self.disks.r) else 0.01

    def set_phase(self, local_damping: float = 0.0, dt_safety: float = 0.2, dt_s: float | None = None,
                  dt_rule: str = "bonds") -> None:
        """Phase settings; `dt_s` fixes the time step [s] for comparisons with other codes only
        (design runs take dt from dt_safety × critical step, counted by `dt_rule`)."""
        if dt_rule not in DT_RULES:
            raise ValueError(f"dt_rule={dt_rule!r} is not one of {', '.join(DT_RULES)}")
        if not 0.0 <= local_damping < 1.0:
            raise ValueError(f"local_damping={local_damping:g} is outside the valid range [0, 1)")
        if not 0.0 < dt_safety <= 1.0:
            raise ValueError(f"dt_safety={dt_safety:g} is outside the valid range (0, 1]")
        if dt_s is not None and not dt_s > 0.0:
            raise ValueError(f"dt_s={dt_s:g} s must be > 0 s")
        self.phase = Phase(local_damping, dt_safety, dt_s, dt_rule)

    @property
    def mats(self):
        if self._mats is None:
            self._mats = self.materials.arrays()
        return self._mats

    def critical_dt(self) -> float:
        """Smallest sqrt(m/(2k)) over disks and clumps [s], k the springs a disk feels.

        With k the sum over all of a disk's springs this is the Gershgorin bound of its rotation
        row (a tangential spring ks couples r·θ of both disks and both translations: ω² ≤
        8·Σks/m, so dt = 2/ω ≥ sqrt(m/(2·Σks))); translation (ω² ≤ 4·Σk/m) is less strict.
        Rule "bonds" takes one contact at the disk's stiffest pair plus its intact bonds (the
        phases then run at safety 0.2–0.25, which covers the unbonded contacts a disk carries);
        rule "contacts" adds every listed neighbour pair not held by a bond, so dt follows the
        disk's actual coordination and a larger safety is safe (the extra contact at the
        stiffest pair covers a wall or a contact that forms later)."""
        d = self.disks
        mats = self.mats
        present = np.unique(np.concatenate([d.mat, self.walls.mat])) if len(d.mat) else np.array([0])
        kpair = np.maximum(mats.kn, mats.ks)
        kmax = np.max(kpair[:, present], axis=1)
        k = kmax[d.mat].copy()
        nb = self.nb
        if self.phase.dt_rule == "contacts" and nb is not None and len(nb.n) == len(k):
            listed = np.arange(nb.j.shape[1]) < nb.n[:, None]
            ii = np.nonzero(listed)[0]
            jj = nb.j[listed]
            bid = nb.bond[listed]
            free = (bid < 0) | (self.bonds.broken[np.maximum(bid, 0)] != 0) if len(self.bonds.i) else bid < 0
            kp = kpair[d.mat[ii[free]], d.mat[jj[free]]]
            np.add.at(k, ii[free], kp)
            np.add.at(k, jj[free], kp)
        b = self.bonds
        if len(b.i):
            intact = b.broken == 0
            kb = np.where(b.kind == st.BOND_PARALLEL, np.maximum(b.kn, b.ks) * 2.0 * b.rad, np.maximum(b.kn, b.ks))
            np.add.at(k, b.i[intact], kb[intact])
            np.add.at(k, b.j[intact], kb[intact])
        if len(self.side.k) == len(k):
            k = k + self.side.k      # the side springs of slice model C stiffen each disk
        loose = d.clump < 0  # fixed disks too: a prescribed disk still sets the bond's pace
        dts = [np.inf]
        if loose.any():
            dts.append(np.min(np.sqrt(0.5 * d.m[loose] / k[loose])))
        for c in range(len(self.clumps.x)):
            mem = d.clump == c
            dts.append(math.sqrt(0.5 * self.clumps.m[c] / (k[mem].sum())))
        return float(min(dts))

    @property
    def dt(self) -> float:
        """Time step [s]: dt_safety × critical step, or the fixed phase.dt_s if it is not above
        the critical step."""
        if self.phase.dt_s is None:
            return self.phase.dt_safety * self.critical_dt()
        crit = self.critical_dt()
        if self.phase.dt_s > crit:
            raise ValueError(f"dt_s={self.phase.dt_s:g} s is above the critical time step {crit:g} s")
        return float(self.phase.dt_s)

    def _prepare(self) -> None:
        if self.nb is None or len(self.nb.n) != len(self.disks.x):
            self._grow_neighbours()
        nw = len(self.walls.x0)
        if len(self.nb.wall_ref) != nw:  # a wall was added: list the walls anew (walls_moved says so)
            self.nb = self.nb._replace(wall_start=np.zeros(nw + 1, np.int64), wall_ref=np.full((nw, 5), -1.0))
        p = self.params
        p[P_DT] = self.dt
        p[P_G] = self.g
        p[P_ALPHA] = self.phase.local_damping
        p[P_SKIN] = self.skin_m
        self._ensure_roll()
        if not self._forces_valid:
            self._rebuild()
            self.n_broken += compute_forces(self.disks, self.clumps, self.walls, self.mats, self.bonds,
                                            self.nb, self.roll, self.side, p, self.ledger)
            self._forces_valid = True

    def _rebuild(self) -> None:
        while knb.build(self.disks, self.nb, self.bonds, self.skin_m) != 0:
            # a row overflowed: the build gave back the list it started from; grow the rows
            # keeping that list, its shear histories and the rolling moments, so the run goes
            # on exactly as with rows long enough from the start
            # (the forces stand: the disks did not change, only the list's storage did)
            roll, valid = self.roll, self._forces_valid
            self._grow_neighbours(self._k + 8)
            self._index_contact_bonds()
            self.roll, self._forces_valid = self._widened_roll(roll, self._k), valid
        while (need := knb.build_wall_list(self.disks, self.walls, self.nb, self.skin_m)) > len(self.nb.wall_i):
            self.nb = self.nb._replace(wall_i=np.zeros(2 * need, np.int32))
        self._ensure_roll()

    def run(self, steps: int | None = None, time_s: float | None = None, chunk: int = 1000,
            until: Callable[["Model"], bool] | None = None,
            on_chunk: Callable[["Model"], None] | None = None) -> int:
        """Advance by `steps` steps or `time_s` seconds (whichever is given), in chunks.

        `until(model)` is checked after each chunk and stops the run when True;
        `on_chunk(model)` is called after each chunk (recorders, progress bars).
        Returns the number of steps taken."""
        self._prepare()
        dt = self.params[P_DT]
        if steps is None:
            if time_s is None:
                raise ValueError("give steps or time_s")
            steps = int(math.ceil(time_s / dt))
        done = 0
        while done < steps:
            n = min(chunk, steps - done)
            k, nbroken = run_chunk(self.disks, self.clumps, self.walls, self.mats, self.bonds, self.nb, self.roll,
                                   self.side,
                                   self.params, self.ledger, n)
            self.n_broken += nbroken
            done += k
            self.n_steps += k
            self.time_s += k * dt
            if k < n:  # neighbour slots overflowed: grow and go on
                self._rebuild()
                continue
            if on_chunk is not None:
                on_chunk(self)
            if until is not None and until(self):
                break
        return done

    # ---- measuring ---------------------------------------------------------------------------
    def energy(self) -> dict:
        """Energy ledger [J/m]: state terms, dissipated terms, total and closure error.

        The closure error is |total − total at the reference| divided by the energy in play
        (kinetic + elastic at the reference, or what was dissipated or exchanged since, if larger)."""
        if self.nb is None:
            self._prepare()
        e = state_energies(self.disks, self.clumps, self.walls, self.nb, self.mats, self.bonds, self.g)
        out = {
            "kinetic_translation": e[0], "kinetic_rotation": e[1], "gravity_potential": e[2],
            "elastic_contacts": e[3] + (rolling_elastic_energy(self.disks, self.nb, self.mats, self.roll)
                                        if len(self.roll.mr) else 0.0),
            "elastic_bonds": bond_elastic_energy(self.disks, self.bonds),
            "elastic_side": side_shear_elastic_energy(self.disks, self.side) if len(self.side.k) else 0.0,
        }
        for k, name in enumerate(st.LEDGER_NAMES):
            out[name] = float(self.ledger[k])
        out["kinetic"] = out["kinetic_translation"] + out["kinetic_rotation"]
        out["elastic"] = out["elastic_contacts"] + out["elastic_bonds"] + out["elastic_side"]
        out["dissipated"] = sum(out[n] for n in st.LEDGER_NAMES if n != "external_work")
        out["total"] = out["kinetic"] + out["elastic"] + out["gravity_potential"] + out["dissipated"] \
            - out["external_work"]
        if self._ref is None:
            self._ref = dict(out)
        ref = self._ref
        in_play = max(ref["kinetic"] + ref["elastic"], abs(out["gravity_potential"] - ref["gravity_potential"]),
                      out["dissipated"] - ref["dissipated"], 1e-300)
        out["closure_error"] = abs(out["total"] - ref["total"]) / in_play
        out["mean_contact_force"] = e[4] / max(e[5], 1.0)
        out["n_contacts"] = int(e[5])
        return out

    def reset_ledger(self) -> None:
        """Zero the dissipated terms and take the present state as the closure reference."""
        self.ledger[:] = 0.0
        self._ref = None
        self.energy()

    def unbalanced_force_ratio(self) -> float:
        """Mean unbalanced force over mean contact force (PFC's ratio; small = equilibrium)."""
        self._prepare()
        e = state_energies(self.disks, self.clumps, self.walls, self.nb, self.mats, self.bonds, self.g)
        mean_contact = e[4] / max(e[5], 1.0)
        return float(max_unbalanced_force(self.disks, self.clumps) / max(mean_contact, 1e-300))

    def kinetic_energy(self) -> float:
        self._prepare()
        e = state_energies(self.disks, self.clumps, self.walls, self.nb, self.mats, self.bonds, self.g)
        return float(e[0] + e[1])

    @property
    def n_disks(self) -> int:
        return len(self.disks.x)
