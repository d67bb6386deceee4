"""Solver throughput benchmark on the LAMMPS anchor bed (`../shared/bench/lammps/`).

The bed mirrors `in.settle` there: nx × ny disks on a hex lattice of spacing 0.041 m (LAMMPS
`lattice hex 0.041 origin 0.25 0.25`), jittered by up to ±0.4 mm, radius uniform in
[0.01, 0.02] m, density 2000 kg/m³ (unit thickness), in a box of a floor (y = 0) and two side
walls (x = 0, x = nx·0.041 m). Contact: linear spring with history, pair values set directly
(not in series): kn = ks = 8e4 N/m, mu = 0.5, gamma_n = 140 1/s, gamma_t = 70 1/s; walls
10× stiffer with the same friction and damping. dt = 2e-4 s (fixed, as LAMMPS), skin 0.008 m.

Either the bed is built and settled here, or it is read from a LAMMPS dump of the settled bed
(`in.dumpstate`), so that both codes start from the identical state (zero contact history).
Only the step loop is timed; compile (numba cache load) and setup are reported apart.

    particle_steps_per_s = n_disks · steps / loop_time_s
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from embank_design.dem.materials import Material
from embank_design.dem.model import Model

SPACING_M = 0.041
ROWS = 45
SIZES = {"4k": (90, ROWS), "16k": (360, ROWS), "64k": (1440, ROWS)}
R_MIN_M, R_MAX_M = 0.01, 0.02
DENSITY_KG_M3 = 2000.0
JITTER_M = 0.0004
KN_N_M = 8.0e4
KS_N_M = 8.0e4
MU = 0.5
GAMMA_N_S = 140.0
GAMMA_T_S = 70.0
WALL_STIFFNESS_FACTOR = 10.0
DT_S = 2.0e-4
SKIN_M = 0.008
GRAVITY_M_S2 = 9.81
KE_CHECK_STEPS = (1, 10, 100, 1000)
# neighbour slots per disk: a settled bed lists 2.7 partners a disk, at most ~7; 8 slots make a
# disk's row of doubles one 64-byte cache line (12 made 96 B: two lines for half the disks).
# More partners grow the slots (Model.run); the list and the numbers do not depend on it.
BENCH_K_SLOTS = 8


@dataclass(frozen=True)
class Bed:
    """A start state: disk arrays [m, m/s, rad/s, kg/m] and the box width W [m] (walls at
    x = 0, x = W and y = 0)."""

    x: np.ndarray
    y: np.ndarray
    r: np.ndarray
    m: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    w: np.ndarray
    width_m: float

    @property
    def n(self) -> int:
        return len(self.x)


def bed_size(disks: str) -> tuple[int, int]:
    """(nx, ny) of "4k" | "16k" | "64k" | "NXxNY" | "N" (plain N: ny = 45, nx = ceil(N/45))."""
    key = disks.strip().lower()
    if key in SIZES:
        return SIZES[key]
    try:
        if "x" in key:
            nx, ny = (int(v) for v in key.split("x"))
        else:
            nx, ny = max(1, math.ceil(int(key) / ROWS)), ROWS
    except ValueError:
        raise ValueError(f"disks={disks!r}: give 4k, 16k, 64k, NXxNY or a disk count") from None
    if nx < 1 or ny < 1:
        raise ValueError(f"disks={disks!r}: nx and ny must be >= 1")
    return nx, ny


def lattice_bed(nx: int, ny: int, rng: np.random.Generator) -> Bed:
    """The unsettled bed of `in.settle`: hex lattice, jitter, random radii, at rest."""
    h = SPACING_M * math.sqrt(3.0)  # hex cell height: two rows
    k = np.arange(ny)
    ys = (0.25 + 0.5 * k) * h
    x = ((np.arange(nx)[None, :] + 0.25 + 0.5 * (k[:, None] % 2)) * SPACING_M).ravel()
    y = np.repeat(ys, nx)
    n = nx * ny
    x = x + rng.uniform(-JITTER_M, JITTER_M, n)
    y = y + rng.uniform(-JITTER_M, JITTER_M, n)
    r = rng.uniform(R_MIN_M, R_MAX_M, n)
    z = np.zeros(n)
    return Bed(x, y, r, DENSITY_KG_M3 * math.pi * r**2, z, z.copy(), z.copy(), nx * SPACING_M)


def read_lammps_dump(path: str) -> Bed:
    """A bed from a LAMMPS text dump with columns id type x y vx vy omegaz radius mass (as
    written by `in.dumpstate`), in file order; W = xhi − 0.05 m (the `in.settle` box)."""
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        n = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
        ib = next(k for k, s in enumerate(lines) if s.startswith("ITEM: BOX BOUNDS"))
        xhi = float(lines[ib + 1].split()[1])
        ia = next(k for k, s in enumerate(lines) if s.startswith("ITEM: ATOMS"))
    except (ValueError, StopIteration, IndexError):
        raise ValueError(f"{path}: not a LAMMPS text dump") from None
    cols = lines[ia].split()[2:]
    need = ("x", "y", "vx", "vy", "omegaz", "radius", "mass")
    missing = [c for c in need if c not in cols]
    if missing:
        raise ValueError(f"{path}: dump lacks column(s) {missing}; has {cols}")
    a = np.loadtxt(lines[ia + 1: ia + 1 + n], ndmin=2)
    if a.shape[0] != n:
        raise ValueError(f"{path}: {a.shape[0]} atom lines, header says {n}")
    c = {name: a[:, cols.index(name)].copy() for name in need}
    return Bed(c["x"], c["y"], c["radius"], c["mass"], c["vx"], c["vy"], c["omegaz"], xhi - 0.05)


def bench_model(bed: Bed, skin_m: float = SKIN_M) -> Model:
    """A Model of `bed` with the benchmark contact model and box, zero contact history."""
    m = Model(gravity_m_s2=GRAVITY_M_S2, skin_m=skin_m, k_slots=BENCH_K_SLOTS)
    m.add_material(Material("disk", 2 * KN_N_M, 2 * KS_N_M, MU))  # pair values set below
    m.add_material(Material("wall", 2 * KN_N_M, 2 * KS_N_M, MU))
    m.set_pair("disk", "disk", kn=KN_N_M, ks=KS_N_M, mu=MU, gamma_n=GAMMA_N_S, gamma_t=GAMMA_T_S)
    f = WALL_STIFFNESS_FACTOR
    m.set_pair("disk", "wall", kn=f * KN_N_M, ks=f * KS_N_M, mu=MU, gamma_n=GAMMA_N_S, gamma_t=GAMMA_T_S)
    m.add_disks(bed.x, bed.y, bed.r, DENSITY_KG_M3, "disk", vx=bed.vx, vy=bed.vy)
    d = m.disks
    d.w[:] = bed.w
    d.m[:] = bed.m  # the dump's masses exactly (rho·pi·r² up to rounding)
    d.inv_m[:] = 1.0 / bed.m
    d.inv_I[:] = 1.0 / (0.5 * bed.m * bed.r**2)
    # LAMMPS walls are infinite planes: segments well past the box
    far = 100.0
    m.add_wall((-far, 0.0), (bed.width_m + far, 0.0), "wall")
    m.add_wall((0.0, -far), (0.0, far), "wall")
    m.add_wall((bed.width_m, -far), (bed.width_m, far), "wall")
    m.set_phase(0.0, dt_s=DT_S)
    # disks in Z-order of cells, as LAMMPS keeps its atoms (`atom_modify sort`, on by default):
    # the dump's lattice order puts a disk's upper and lower partners a whole row (1440 disks at
    # 64k) away in memory
    m.sort_spatially()
    return m


def settle(bed: Bed, steps_damped: int = 6000, steps_free: int = 4000) -> Bed:
    """Settle a bed under gravity: `steps_damped` steps of 4e-4 s with local damping 0.7 (LAMMPS
    uses `fix viscous` here; only the end state matters), then `steps_free` steps of 2e-4 s
    with the benchmark contact model alone. Returns the settled state (history dropped)."""
    m = bench_model(bed)
    if steps_damped:
        m.set_phase(0.7, dt_s=2.0 * DT_S)
        m.run(steps_damped)
    if steps_free:
        m.set_phase(0.0, dt_s=DT_S)
        m.run(steps_free)
    d = m.disks
    return Bed(d.x.copy(), d.y.copy(), d.r.copy(), d.m.copy(), d.vx.copy(), d.vy.copy(), d.w.copy(),
               bed.width_m)


def _kinetic(m: Model) -> tuple[float, float]:
    e = m.energy()
    return e["kinetic_translation"], e["kinetic_rotation"]


def _compile() -> float:
    """Load (or compile) the numba kernels on a tiny bed; returns the time taken [s]."""
    t0 = time.perf_counter()
    m = bench_model(lattice_bed(3, 2, np.random.default_rng(0)))
    m.run(2)
    m.energy()
    return time.perf_counter() - t0


def ke_check(bed: Bed, at_steps=KE_CHECK_STEPS) -> dict:
    """Kinetic energy [J/m] (translation, as LAMMPS thermo `ke`, and rotation) after each of
    `at_steps` steps from `bed`, with the neighbour rebuilds taken so far."""
    m = bench_model(bed)
    m.run(0)
    rb0 = int(m.nb.info[0])
    out = {}
    done = 0
    for s in sorted(at_steps):
        m.run(s - done, chunk=s - done)
        done = s
        kt, kr = _kinetic(m)
        out[str(s)] = {"ke_translation_J": kt, "ke_rotation_J": kr,
                       "neighbour_rebuilds": int(m.nb.info[0]) - rb0}
    return out


def run_bench(disks: str = "4k", steps: int = 2000, seed: int = 4242, from_dump: str | None = None,
              settle_steps: tuple[int, int] = (6000, 4000), check_steps=KE_CHECK_STEPS,
              skin_m: float = SKIN_M) -> dict:
    """Time `steps` steps of the benchmark bed, single thread.

    disks : bed size, "4k" | "16k" | "64k" | "NXxNY" | N (ignored with `from_dump`)
    steps : timed steps [-], >= 1
    seed : seed of the lattice jitter and radii [-]
    from_dump : LAMMPS dump of a settled bed to start from (then no settling here)
    settle_steps : (damped, free) settling steps for a bed built here
    check_steps : steps after which kinetic energy is reported (a separate, untimed run)

    Returns a dict with particle_steps_per_s [1/s] (wall clock), n_disks, steps, loop_time_s,
    loop_cpu_s (process CPU time of the loop, less sensitive to a busy machine), setup_time_s,
    compile_time_s, neighbour_rebuilds (during the timed loop), ke_check, dt_s, skin_m, source.
    """
    if steps < 1:
        raise ValueError(f"steps={steps} must be >= 1")
    compile_s = _compile()
    t0 = time.perf_counter()
    if from_dump:
        bed = read_lammps_dump(from_dump)
        source = f"LAMMPS dump {from_dump}"
    else:
        nx, ny = bed_size(disks)
        bed = settle(lattice_bed(nx, ny, np.random.default_rng(seed)), *settle_steps)
        source = f"hex lattice {nx}x{ny}, seed {seed}, settled {settle_steps[0]}+{settle_steps[1]} steps"
    m = bench_model(bed, skin_m)
    m.run(0)  # initial neighbour list and forces: setup, as in LAMMPS
    setup_s = time.perf_counter() - t0
    rb0 = int(m.nb.info[0])
    t1 = time.perf_counter()
    c1 = time.process_time()
    done = m.run(steps, chunk=steps)
    loop_s = time.perf_counter() - t1
    loop_cpu_s = time.process_time() - c1
    kt, kr = _kinetic(m)
    out = {
        "particle_steps_per_s": bed.n * done / loop_s,
        "n_disks": bed.n,
        "steps": done,
        "loop_time_s": loop_s,
        "loop_cpu_s": loop_cpu_s,
        "setup_time_s": setup_s,
        "compile_time_s": compile_s,
        "neighbour_rebuilds": int(m.nb.info[0]) - rb0,
        "ke_final_translation_J": kt,
        "ke_final_rotation_J": kr,
        "dt_s": m.dt,
        "skin_m": skin_m,
        "source": source,
    }
    if check_steps:
        out["ke_check"] = ke_check(bed, check_steps)
    return out
