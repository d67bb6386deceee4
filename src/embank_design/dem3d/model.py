"""The one stateful object of the 3D solver: owns the state, steps it in chunks, keeps the ledger.

Python builds the system (spheres, walls, rigid bodies, bonds), picks the phase settings (local
damping, time-step safety) and calls the numba step driver for chunks of steps; nothing in
Python runs per step. Bodies may be added between chunks.

Notes
-----
Time step (YADE `PWaveTimeStep` in spirit): dt = safety · min_i sqrt(m_i/k_i), k_i the stiffest
spring sphere i can feel: its stiffest pair (sphere, wall or body, normal or tangential) plus its
bonds; rotation needs no more (I/(kt·r²) = 0.4 m/kt). Rigid bodies add their own bound
(bodies.critical_dt). Safety 0.1–0.3 covers the several contacts a sphere carries at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from embank_design.config import check_range
from embank_design.dem3d import state as st
from embank_design.dem3d.kernels import neighbours as knb
from embank_design.dem3d.kernels.bonds import bond_elastic_energy
from embank_design.dem3d.kernels.contacts import pair_constants
from embank_design.dem3d.kernels.energy import (contact_elastic_energy, max_unbalanced_force,
                                                sphere_energies)
from embank_design.dem3d.kernels.rigid import body_contact_elastic_energy, body_energies
from embank_design.dem3d.kernels.step import (MIDSTEP, N_PARAMS, P_ALPHA, P_DT, P_GX, P_GY,
                                              P_GZ, P_REACH, P_ROT, P_SKIN, finish_step, forces,
                                              run_chunk)
from embank_design.dem3d.materials import Material, material_table

SOLVER_VERSION = "3d-0.1.0"
ROT_MODES = {"project": st.ROTATE_PROJECT, "rescale": st.ROTATE_RESCALE}


@dataclass
class Phase:
    """Settings of a stage of a run.

    local_damping : Cundall local damping coefficient alpha [-], [0, 1) (0 for dynamics)
    dt_safety : fraction of the critical time step [-], (0, 1]
    dt_s : fixed time step [s], only to compare with another code that uses a literal dt;
        still refused above the critical step. None: dt from dt_safety.
    """

    local_damping: float = 0.0
    dt_safety: float = 0.2
    dt_s: float | None = None


def _column(v, n: int, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or {n} values, got shape {a.shape}")
    return a.copy()


class Model:
    """A 3D DEM system of spheres, rigid bodies, planar walls and bonds.

    gravity : acceleration vector [m/s²] (default −y: y is up in the embankment's frame)
    skin_m : Verlet skin [m]; None: 0.2 × the mean sphere radius at the first run
    k_slots : listed pairs per sphere to size the pair list with (grown when it overflows)
    rot_mode : shear-history rotation, "rescale" (rigid rotation) or "project" (LAMMPS 2021)
    """

    def __init__(self, gravity=(0.0, -9.81, 0.0), skin_m: float | None = None,
                 k_slots: int = 16, rot_mode: str = "rescale"):
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity={gravity!r}: give three finite components [m/s²]")
        if rot_mode not in ROT_MODES:
            raise ValueError(f"rot_mode={rot_mode!r}: valid {sorted(ROT_MODES)}")
        if skin_m is not None:
            check_range("skin_m", skin_m, 0.0, 10.0, "m", low_open=True)
        check_range("k_slots", k_slots, 1, 4096)
        self.gravity = g
        self.rot_mode = rot_mode
        self.materials = material_table()
        self.s = st.empty_spheres()
        self.bodies = st.empty_bodies()
        self.walls = st.empty_walls()
        self.bonds = st.empty_bonds()
        self.nb: st.Neighbours | None = None
        self._skin = skin_m
        self._k = int(k_slots)
        self.phase = Phase()
        self.params = np.zeros(N_PARAMS)
        self.ledger = np.zeros(len(st.LEDGER_NAMES))
        self.time_s = 0.0
        self.n_steps = 0
        self.n_broken = 0
        self._mats = None
        self._forces_valid = False
        self._ref: dict | None = None

    # ---- building ----------------------------------------------------------------------------
    def add_material(self, material: Material) -> int:
        self._mats = None
        self._forces_valid = False
        return self.materials.add(material)

    def set_pair(self, a, b, **values: float) -> None:
        self._mats = None
        self._forces_valid = False
        self.materials.set_pair(a, b, **values)

    def add_spheres(self, x, y, z, r, density_kg_m3, material: str | int,
                    group: int = st.GROUP_SOIL, v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0),
                    fixed: bool = False, mass_kg=None) -> np.ndarray:
        """Add spheres (scalars or arrays); returns their indices. Mass ρ·4/3·π·r³ written as
        LAMMPS computes it from a data file (or `mass_kg` given), I = 2/5 m r². Fixed spheres
        keep the velocity given and feel nothing."""
        n = max(np.size(x), np.size(y), np.size(z), np.size(r))
        xs, ys, zs, rs = (_column(a, n, k) for a, k in ((x, "x"), (y, "y"), (z, "z"), (r, "r")))
        if np.any(~(rs > 0)) or np.any(~np.isfinite(rs)):
            raise ValueError(f"r: radii must be finite and > 0 m (min {rs.min():g})")
        for a, k in ((xs, "x"), (ys, "y"), (zs, "z")):
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{k}: positions must be finite")
        mid = self.materials.id(material)
        if mass_kg is None:
            rho = _column(density_kg_m3, n, "density_kg_m3")
            if np.any(~(rho > 0)):
                raise ValueError(f"density_kg_m3: must be > 0 kg/m³ (min {rho.min():g})")
            mass = rho * (4.0 * math.pi / 3.0 * rs * rs * rs)
        else:
            mass = _column(mass_kg, n, "mass_kg")
            if np.any(~(mass > 0)):
                raise ValueError(f"mass_kg: must be > 0 kg (min {mass.min():g})")
        add = st.empty_spheres(n)
        add.x[:], add.y[:], add.z[:], add.r[:], add.m[:] = xs, ys, zs, rs, mass
        for k, comp in enumerate(("vx", "vy", "vz")):
            getattr(add, comp)[:] = _column(v[k], n, comp)
        for k, comp in enumerate(("wx", "wy", "wz")):
            getattr(add, comp)[:] = _column(w[k], n, comp)
        if not fixed:
            add.inv_m[:] = 1.0 / mass
            add.inv_I[:] = 1.0 / (0.4 * mass * rs * rs)
        add.mat[:] = mid
        add.group[:] = group
        first = len(self.s.x)
        self.s = st.concat(self.s, add)
        self._invalidate()
        return np.arange(first, first + n)

    def add_wall(self, point, normal, material: str | int, velocity=(0.0, 0.0, 0.0)) -> int:
        """A plane through `point` [m] with `normal` (normalised here) pointing into the domain;
        it may translate at `velocity` [m/s]. Returns its index."""
        p = np.asarray(point, dtype=float)
        nrm = np.asarray(normal, dtype=float)
        vel = np.asarray(velocity, dtype=float)
        length = float(np.linalg.norm(nrm)) if nrm.shape == (3,) else 0.0
        if p.shape != (3,) or vel.shape != (3,) or not length > 0:
            raise ValueError(f"wall: point, normal, velocity must be 3-vectors, normal non-zero "
                             f"(got {point!r}, {normal!r}, {velocity!r})")
        nrm = nrm / length
        add = st.empty_walls(1)
        for k, f in enumerate(("px", "py", "pz")):
            getattr(add, f)[0] = p[k]
        for k, f in enumerate(("nx", "ny", "nz")):
            getattr(add, f)[0] = nrm[k]
        for k, f in enumerate(("vx", "vy", "vz")):
            getattr(add, f)[0] = vel[k]
        add.mat[0] = self.materials.id(material)
        self.walls = st.concat(self.walls, add)
        self._invalidate()
        return len(self.walls.px) - 1

    def set_wall(self, wall: int, active: bool | None = None, velocity=None) -> None:
        """Switch a wall on or off (formwork) or change its velocity [m/s] between chunks."""
        if not 0 <= wall < len(self.walls.px):
            raise ValueError(f"wall={wall}: valid 0..{len(self.walls.px) - 1}")
        if active is not None:
            self.walls.active[wall] = 1 if active else 0
        if velocity is not None:
            self.walls.vx[wall], self.walls.vy[wall], self.walls.vz[wall] = map(float, velocity)
        self._forces_valid = False

    def add_bodies(self, bodies: st.Bodies) -> np.ndarray:
        """Add rigid bodies (rows made by dem3d/bodies.py); returns their indices."""
        first = len(self.bodies.x)
        self.bodies = st.concat(self.bodies, bodies)
        self._invalidate()
        return np.arange(first, first + len(bodies.x))

    def add_bonds(self, bonds: st.Bonds) -> np.ndarray:
        """Add bonds (rows made by dem3d/nets.py); returns their indices."""
        n = len(self.s.x)
        if len(bonds.i) and (bonds.i.min() < 0 or bonds.j.min() < 0
                             or max(bonds.i.max(), bonds.j.max()) >= n):
            raise ValueError(f"bonds: sphere indices must lie in 0..{n - 1}")
        first = len(self.bonds.i)
        self.bonds = st.concat(self.bonds, bonds)
        self._forces_valid = False
        return np.arange(first, first + len(bonds.i))

    def _invalidate(self) -> None:
        self.nb = None
        self._forces_valid = False

    # ---- settings ----------------------------------------------------------------------------
    def set_gravity(self, gravity) -> None:
        """Change the gravity vector [m/s²] between chunks (an element test switches it off)."""
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity={gravity!r}: give three finite components [m/s²]")
        self.gravity = g
        self._forces_valid = False

    def set_phase(self, local_damping: float = 0.0, dt_safety: float = 0.2,
                  dt_s: float | None = None) -> None:
        check_range("local_damping", local_damping, 0.0, 1.0, high_open=True)
        check_range("dt_safety", dt_safety, 0.0, 1.0, low_open=True)
        if dt_s is not None:
            check_range("dt_s", dt_s, 0.0, 1.0, "s", low_open=True)
        self.phase = Phase(local_damping, dt_safety, dt_s)

    @property
    def mats(self) -> st.Materials:
        if self._mats is None:
            if not self.materials.materials:
                raise ValueError("no material: add_material before running")
            self._mats = self.materials.arrays()
        return self._mats

    @property
    def skin_m(self) -> float:
        if self._skin is None:
            self._skin = 0.2 * float(np.mean(self.s.r)) if len(self.s.r) else 0.01
        return self._skin

    @property
    def reach_m(self) -> float:
        """How far beyond touching a pair is listed: skin + the largest adhesion gap [m]."""
        return self.skin_m + float(self.mats.coh_gap.max(initial=0.0))

    def critical_dt(self) -> float:
        """min over spheres and bodies of sqrt(m/k) [s] (see module Notes)."""
        mats = self.mats
        best = math.inf
        if len(self.s.x):
            kmax_mat = np.maximum(mats.kn, mats.kt).max(axis=1)
            k = kmax_mat[self.s.mat].copy()
            if len(self.bonds.i):
                intact = self.bonds.broken == 0
                kb = np.maximum(self.bonds.kn, self.bonds.kt)[intact]
                np.add.at(k, self.bonds.i[intact], kb)
                np.add.at(k, self.bonds.j[intact], kb)
            free = self.s.inv_m > 0
            if free.any():
                best = float(np.sqrt(self.s.m[free] / k[free]).min())
        if len(self.bodies.x):
            from embank_design.dem3d.bodies import critical_dt as body_dt
            best = min(best, body_dt(self.bodies, float(np.maximum(mats.kn, mats.kt).max())))
        if not math.isfinite(best):
            raise ValueError("no free sphere or body: nothing sets the time step")
        return best

    @property
    def dt(self) -> float:
        crit = self.critical_dt()
        if self.phase.dt_s is not None:
            if self.phase.dt_s > crit:
                raise ValueError(f"dt_s={self.phase.dt_s:g} s is above the critical step "
                                 f"{crit:g} s: valid (0, {crit:g}]")
            return self.phase.dt_s
        return self.phase.dt_safety * crit

    # ---- running -----------------------------------------------------------------------------
    def _new_neighbours(self, k: int, wall_cap: int, body_cap: int) -> st.Neighbours:
        n = len(self.s.x)
        nw, nbd = len(self.walls.px), len(self.bodies.x)
        cap = max(64, k * n)  # pair capacity
        f = lambda: np.zeros(cap)  # noqa: E731
        i32 = lambda: np.zeros(cap, dtype=np.int32)  # noqa: E731
        n_cell = max(8, 4 * n)
        return st.Neighbours(
            pi=i32(), pj=i32(), start=np.zeros(n + 1, dtype=np.int64),
            sx=f(), sy=f(), sz=f(), mx=f(), my=f(), mz=f(), cn=f(), ct=f(),
            pj_old=i32(), start_old=np.zeros(n + 1, dtype=np.int64),
            sx_old=f(), sy_old=f(), sz_old=f(), mx_old=f(), my_old=f(), mz_old=f(),
            cell_of=np.zeros(n, dtype=np.int64), order=np.zeros(n, dtype=np.int32),
            cell_start=np.zeros(n_cell + 1, dtype=np.int64), info=np.zeros(8, dtype=np.int64),
            wall_i=np.zeros(wall_cap, dtype=np.int32), wall_start=np.zeros(nw + 1, dtype=np.int64),
            wall_ref=np.full((nw, 4), -1.0), ws=np.zeros((n, nw, 6)),
            body_i=np.zeros(body_cap, dtype=np.int32), body_start=np.zeros(nbd + 1, dtype=np.int64),
            body_ref=np.zeros((nbd, 3)), bs=np.zeros((n, nbd, 6)),
            bw=np.zeros((nbd, nw, 8, 6)), lo=np.zeros(3), cell=np.zeros(1))

    def _grow(self, result: int) -> None:
        """Grow the list that overflowed, keeping every history."""
        old = self.nb
        if result == knb.PAIR_OVERFLOW:
            n = max(len(self.s.x), 1)
            self._k = max(2 * self._k, int(math.ceil(1.5 * old.info[1] / n)))
            new = self._new_neighbours(self._k, len(old.wall_i), len(old.body_i))
            p = len(old.pj)
            for f in ("pi", "pj", "sx", "sy", "sz", "mx", "my", "mz", "cn", "ct"):
                getattr(new, f)[:p] = getattr(old, f)
            for f in ("start", "ws", "bs", "bw", "wall_i", "wall_start", "wall_ref", "body_i",
                      "body_start", "body_ref", "info"):
                getattr(new, f)[...] = getattr(old, f)
        elif result == knb.WALL_OVERFLOW:
            new = old._replace(wall_i=np.zeros(2 * int(old.info[5]) + 16, dtype=np.int32))
        else:
            new = old._replace(body_i=np.zeros(2 * int(old.info[6]) + 16, dtype=np.int32))
        new.info[1] = 0
        self.nb = new

    def _rebuild_all(self) -> None:
        while True:
            res = knb.rebuild(self.s, self.bodies, self.walls, self.nb,
                              knb.REBUILD_SPHERES | knb.REBUILD_WALLS | knb.REBUILD_BODIES,
                              self.skin_m, self.reach_m)
            if res == knb.OK:
                pair_constants(self.s, self.nb, self.mats)
                return
            self._grow(res)

    def _prepare(self) -> None:
        if self.nb is None:
            n = len(self.s.x)
            self.nb = self._new_neighbours(self._k, max(64, n), max(64, n // 4 + 16))
            self._rebuild_all()

    def _set_params(self) -> None:
        p = self.params
        p[P_DT] = self.dt
        p[P_GX], p[P_GY], p[P_GZ] = self.gravity
        p[P_ALPHA] = self.phase.local_damping
        p[P_SKIN] = self.skin_m
        p[P_REACH] = self.reach_m
        p[P_ROT] = ROT_MODES[self.rot_mode]

    def compute_forces(self) -> None:
        """Forces at the current state without touching the histories (a setup evaluation)."""
        self._prepare()
        self._set_params()
        pair_constants(self.s, self.nb, self.mats)
        forces(self.s, self.bodies, self.walls, self.mats, self.bonds, self.nb, self.params, 0,
               self.ledger)
        self._forces_valid = True

    def run(self, steps: int | None = None, time_s: float | None = None, chunk: int = 1000,
            on_chunk: Callable[["Model"], bool | None] | None = None) -> int:
        """Advance `steps` steps or `time_s` seconds in chunks; `on_chunk(model)` after each
        chunk may return True to stop. Returns the steps run."""
        if (steps is None) == (time_s is None):
            raise ValueError("run: give exactly one of steps or time_s")
        if len(self.s.x) == 0 and len(self.bodies.x) == 0:
            raise ValueError("run: the model is empty")
        check_range("chunk", chunk, 1, 10**9)
        self._prepare()
        self._set_params()
        dt = self.params[P_DT]
        if steps is None:
            check_range("time_s", time_s, 0.0, 1e6, "s")
            steps = int(math.ceil(time_s / dt - 1e-9))
        check_range("steps", steps, 0, 10**12)
        if not self._forces_valid:
            self.compute_forces()
        done = 0
        while done < steps:
            todo = min(chunk, steps - done)
            while todo > 0:
                n, status, nbroken, res = run_chunk(self.s, self.bodies, self.walls, self.mats,
                                                    self.bonds, self.nb, self.params,
                                                    self.ledger, todo)
                self.n_broken += nbroken
                if status == MIDSTEP:
                    while res != knb.OK:
                        self._grow(res)
                        # everything anew at the drifted positions: the overflowing rebuild
                        # may have listed the pairs but not the walls, and skipped the pair
                        # constants
                        self._rebuild_all()
                        res, nbroken = finish_step(self.s, self.bodies, self.walls, self.mats,
                                                   self.bonds, self.nb, self.params, self.ledger)
                        self.n_broken += nbroken
                    n += 1
                done += n
                todo -= n
                self.n_steps += n
                self.time_s += n * dt
            if on_chunk is not None and on_chunk(self):
                break
        return done

    # ---- reading -----------------------------------------------------------------------------
    def energy(self) -> dict:
        """Energy ledger [J]: state terms, dissipated terms, total and closure error.

        The closure error is |total − total at the reference (the first call)| over the energy
        in play (kinetic + elastic at the reference, the change of gravity potential, or what
        was dissipated or exchanged since, whichever is largest)."""
        self._prepare()
        g = self.gravity
        et, er, ep = sphere_energies(self.s, g[0], g[1], g[2])
        if len(self.bodies.x):
            bt, br, bp = body_energies(self.bodies, g[0], g[1], g[2])
            eb = body_contact_elastic_energy(self.s, self.bodies, self.walls, self.nb, self.mats)
        else:
            bt = br = bp = eb = 0.0
        out = {
            "kinetic_translation": et + bt, "kinetic_rotation": er + br,
            "gravity_potential": ep + bp,
            "elastic_contacts": contact_elastic_energy(self.s, self.walls, self.nb, self.mats) + eb,
            "elastic_bonds": bond_elastic_energy(self.s, self.bonds) if len(self.bonds.i) else 0.0,
        }
        for k, name in enumerate(st.LEDGER_NAMES):
            out[name] = float(self.ledger[k])
        out["kinetic"] = out["kinetic_translation"] + out["kinetic_rotation"]
        out["elastic"] = out["elastic_contacts"] + out["elastic_bonds"]
        out["dissipated"] = sum(out[n] for n in st.LEDGER_NAMES if n != "external_work")
        out["total"] = (out["kinetic"] + out["elastic"] + out["gravity_potential"]
                        + out["dissipated"] - out["external_work"])
        if self._ref is None:
            self._ref = dict(out)
        ref = self._ref
        in_play = max(ref["kinetic"] + ref["elastic"],
                      abs(out["gravity_potential"] - ref["gravity_potential"]),
                      out["dissipated"] - ref["dissipated"],
                      abs(out["external_work"] - ref["external_work"]), 1e-300)
        out["closure_error"] = abs(out["total"] - ref["total"]) / in_play
        return out

    def reset_energy_reference(self) -> None:
        """The next `energy()` call becomes the closure's reference."""
        self._ref = None

    def kinetic_energy(self) -> float:
        """Translational kinetic energy of the free spheres [J] (LAMMPS thermo `ke`)."""
        return float(sphere_energies(self.s, 0.0, 0.0, 0.0)[0])

    def unbalanced_force_ratio(self) -> float:
        """Largest over mean resultant force of the free spheres [-]."""
        big, mean = max_unbalanced_force(self.s)
        return float(big / mean) if mean > 0 else 0.0

    @property
    def n_spheres(self) -> int:
        return len(self.s.x)

    @property
    def n_rebuilds(self) -> int:
        return int(self.nb.info[0]) if self.nb is not None else 0
