"""Solver throughput benchmark on the LAMMPS 3D anchor bed (`../shared/bench/lammps/`).

The bed mirrors `in.settle3d` there: nx × ny × nz spheres on a cubic lattice of spacing
0.105 m (`lattice sc 0.105 origin 0.5 0.5 0.5`), jittered by up to 4 mm, radius uniform in
[0.04, 0.05] m, density 2650 kg/m³, in a box of a floor (z = 0) and four side walls (x = 0, Lx;
y = 0, Ly), gravity 9.81 m/s² along −z. Contact `gran/hooke/history`: kn = kt = 1e6 N/m,
mu = 0.5, gamma_n = 40, gamma_t = 20 1/s (pair values set directly, not in series); walls 10×
stiffer with the same friction and damping. dt = 1e-4 s (literal, as LAMMPS), skin 0.01 m,
rebuild on half-skin travel; the shear history rotated as LAMMPS 2021 does (projection).

Either the bed is read from LAMMPS's `.data` twin of the settled bed (zero contact history,
file order), so that both codes start from the identical state, or it is built and settled here
(same recipe, our solver). Only the step loop is timed; setup (numba cache load, lists, the
first forces) is reported apart.

    particle_steps_per_s = n_spheres · steps / loop_time_s
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model

SPACING_M = 0.105
SIZES = {"8k": (20, 20, 20), "16k": (40, 20, 20), "32k": (40, 40, 20), "64k": (80, 40, 20),
         "128k": (80, 80, 20)}
R_MIN_M, R_MAX_M = 0.04, 0.05
DENSITY_KG_M3 = 2650.0
JITTER_M = 0.004
KN_N_M = KT_N_M = 1.0e6
MU = 0.5
GAMMA_N_S, GAMMA_T_S = 40.0, 20.0
WALL_STIFFNESS_FACTOR = 10.0
DT_S = 1.0e-4
SKIN_M = 0.01
GRAVITY = (0.0, 0.0, -9.81)
SETTLE_STEPS, QUIET_STEPS = 15000, 2000
KE_CHECK_STEPS = (1, 10, 100, 1000)
# a settled bed lists 3.6–3.7 partners a sphere (half list): the pair list's first size
BENCH_K_SLOTS = 6


@dataclass(frozen=True)
class Bed:
    """A start state: sphere arrays [m, m/s, rad/s, kg/m³] and the box (walls at x = 0, Lx,
    y = 0, Ly and the floor z = 0)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    r: np.ndarray
    density: np.ndarray
    v: np.ndarray        # [N, 3]
    w: np.ndarray        # [N, 3]
    lx_m: float
    ly_m: float

    @property
    def n(self) -> int:
        return len(self.x)


def bed_size(spheres: str) -> tuple[int, int, int]:
    """(nx, ny, nz) of "8k" | "16k" | "32k" | "64k" | "128k" | "NXxNYxNZ" | a count (8000 is
    8k, ...; another count N: 20 layers of ceil(sqrt(N/20))² spheres)."""
    key = str(spheres).strip().lower()
    if key in SIZES:
        return SIZES[key]
    try:
        if "x" not in key:
            n = int(key)
            if n % 1000 == 0 and f"{n // 1000}k" in SIZES:
                return SIZES[f"{n // 1000}k"]
            side = max(1, math.ceil(math.sqrt(n / 20)))
            return side, side, 20
        nx, ny, nz = (int(v) for v in key.split("x"))
    except ValueError:
        raise ValueError(f"spheres={spheres!r}: give 8k, 16k, 32k, 64k, 128k or NXxNYxNZ") from None
    if min(nx, ny, nz) < 1:
        raise ValueError(f"spheres={spheres!r}: nx, ny and nz must be >= 1")
    return nx, ny, nz


def lattice_bed(nx: int, ny: int, nz: int, rng: np.random.Generator) -> Bed:
    """The unsettled bed of `in.settle3d`: cubic lattice, jitter, random radii, at rest."""
    gx, gy, gz = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    # LAMMPS creates atoms x fastest, then y, then z
    pos = np.stack([gx, gy, gz], axis=-1).transpose(2, 1, 0, 3).reshape(-1, 3)
    pos = (pos + 0.5) * SPACING_M + rng.uniform(-JITTER_M, JITTER_M, pos.shape)
    n = len(pos)
    r = 0.5 * rng.uniform(2 * R_MIN_M, 2 * R_MAX_M, n)
    zero = np.zeros((n, 3))
    return Bed(pos[:, 0].copy(), pos[:, 1].copy(), pos[:, 2].copy(), r,
               np.full(n, DENSITY_KG_M3), zero, zero.copy(), nx * SPACING_M, ny * SPACING_M)


def read_lammps_data(path: str) -> Bed:
    """A bed from a LAMMPS `write_data` file of atom style sphere (Atoms: id type diameter
    density x y z [ix iy iz]; Velocities: id vx vy vz wx wy wz), in file order."""
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        n = int(next(s for s in lines if s.strip().endswith("atoms")).split()[0])
        box = {}
        for s in lines[:40]:
            p = s.split()
            if len(p) >= 4 and p[2].endswith("lo") and p[3].endswith("hi"):
                box[p[2][0]] = (float(p[0]), float(p[1]))
        ia = next(k for k, s in enumerate(lines) if s.startswith("Atoms"))
        iv = next(k for k, s in enumerate(lines) if s.startswith("Velocities"))
    except (StopIteration, ValueError, IndexError):
        raise ValueError(f"{path}: not a LAMMPS data file of atom style sphere") from None
    if "sphere" not in lines[ia]:
        raise ValueError(f"{path}: atoms are {lines[ia]!r}, expected 'Atoms # sphere'")
    a = np.array([s.split()[:7] for s in lines[ia + 1:] if s.strip()][:n], dtype=float)
    v = np.array([s.split()[:7] for s in lines[iv + 1:] if s.strip()][:n], dtype=float)
    if a.shape != (n, 7) or v.shape != (n, 7):
        raise ValueError(f"{path}: {a.shape[0]} atoms / {v.shape[0]} velocities, header says {n}")
    order = {int(i): k for k, i in enumerate(v[:, 0])}
    v = v[[order[int(i)] for i in a[:, 0]]]
    return Bed(a[:, 4].copy(), a[:, 5].copy(), a[:, 6].copy(), 0.5 * a[:, 2], a[:, 3].copy(),
               v[:, 1:4].copy(), v[:, 4:7].copy(), box["x"][1], box["y"][1])


def bench_model(bed: Bed, skin_m: float = SKIN_M) -> Model:
    """A Model of `bed` with the benchmark contact model and box, zero contact history."""
    m = Model(gravity=GRAVITY, skin_m=skin_m, k_slots=BENCH_K_SLOTS, rot_mode="project")
    m.add_material(Material("sphere", 2 * KN_N_M, 2 * KT_N_M, MU))  # pair values set below
    m.add_material(Material("wall", 2 * KN_N_M, 2 * KT_N_M, MU))
    m.set_pair("sphere", "sphere", kn=KN_N_M, kt=KT_N_M, mu=MU, gamma_n=GAMMA_N_S,
               gamma_t=GAMMA_T_S)
    f = WALL_STIFFNESS_FACTOR
    m.set_pair("sphere", "wall", kn=f * KN_N_M, kt=f * KT_N_M, mu=MU, gamma_n=GAMMA_N_S,
               gamma_t=GAMMA_T_S)
    m.add_spheres(bed.x, bed.y, bed.z, bed.r, bed.density, "sphere",
                  v=tuple(bed.v.T), w=tuple(bed.w.T))
    for point, normal in (((0, 0, 0), (1, 0, 0)), ((bed.lx_m, 0, 0), (-1, 0, 0)),
                          ((0, 0, 0), (0, 1, 0)), ((0, bed.ly_m, 0), (0, -1, 0)),
                          ((0, 0, 0), (0, 0, 1))):
        m.add_wall(point, normal, "wall")
    m.set_phase(0.0, dt_s=DT_S)
    return m


def settle(bed: Bed, steps: int = SETTLE_STEPS, quiet: int = QUIET_STEPS) -> Bed:
    """`in.settle3d` with our solver: `steps` under gravity, velocities zeroed, `quiet` more."""
    m = bench_model(bed)
    m.run(steps, chunk=max(1, steps))
    for f in ("vx", "vy", "vz", "wx", "wy", "wz"):
        getattr(m.s, f)[:] = 0.0
    m.run(quiet, chunk=max(1, quiet))
    s = m.s
    return Bed(s.x.copy(), s.y.copy(), s.z.copy(), s.r.copy(), bed.density.copy(),
               np.stack([s.vx, s.vy, s.vz], 1), np.stack([s.wx, s.wy, s.wz], 1),
               bed.lx_m, bed.ly_m)


def kinetic_energy_track(bed: Bed, at_steps=KE_CHECK_STEPS) -> dict[int, float]:
    """Translational kinetic energy [J] (LAMMPS thermo `ke`) after each step of `at_steps`."""
    m = bench_model(bed)
    out = {}
    done = 0
    for s in sorted(at_steps):
        m.run(s - done, chunk=s - done)
        done = s
        out[s] = m.kinetic_energy()
    return out


def read_lammps_ke(log_path: str) -> dict[int, float]:
    """Step → KinEng of the last run in a LAMMPS log (thermo columns Step ... KinEng)."""
    with open(log_path) as f:
        lines = f.read().splitlines()
    heads = [k for k, s in enumerate(lines) if s.split()[:1] == ["Step"] and "KinEng" in s]
    if not heads:
        raise ValueError(f"{log_path}: no thermo table with Step and KinEng")
    cols = lines[heads[-1]].split()
    out = {}
    for s in lines[heads[-1] + 1:]:
        p = s.split()
        if len(p) != len(cols) or not p[0].isdigit():
            break
        out[int(p[0])] = float(p[cols.index("KinEng")])
    return out


def ke_match(ours: dict[int, float], lammps: dict[int, float]) -> list[dict]:
    """Rows {step, ours_J, lammps_J, relative_difference} at the steps both have."""
    rows = []
    for s in sorted(set(ours) & set(lammps)):
        a, b = ours[s], lammps[s]
        rows.append({"step": s, "ours_J": a, "lammps_J": b,
                     "relative_difference": abs(a - b) / max(abs(b), 1e-300)})
    return rows


def run_bench(bed: Bed, steps: int) -> dict:
    """Time `steps` steps of the bed (setup apart); returns the figures of the JSON."""
    t0 = time.perf_counter()
    m = bench_model(bed)
    m.run(0)          # lists, first forces, kernels loaded from numba's cache
    setup_s = time.perf_counter() - t0
    rebuilds0 = m.n_rebuilds
    t0 = time.perf_counter()
    m.run(steps, chunk=max(1, steps))
    loop_s = time.perf_counter() - t0
    return {
        "n_spheres": m.n_spheres, "steps": steps, "dt_s": m.dt, "loop_time_s": loop_s,
        "setup_time_s": setup_s, "particle_steps_per_s": m.n_spheres * steps / loop_s,
        "neighbour_rebuilds": m.n_rebuilds - rebuilds0,
        "neighbours_per_sphere": float(m.nb.start[m.n_spheres]) / m.n_spheres,
        "kinetic_energy_J": m.kinetic_energy(),
        "contacts_per_sphere": contacts_per_sphere(m),
    }


def contacts_per_sphere(m: Model) -> float:
    """Mean number of touching partners (sphere–sphere, counted at both ends, plus walls), as
    LAMMPS's `compute contact/atom` averaged over the spheres."""
    s, nb = m.s, m.nb
    npairs = int(nb.start[len(s.x)])
    i, j = nb.pi[:npairs], nb.pj[:npairs]
    d = np.sqrt((s.x[i] - s.x[j]) ** 2 + (s.y[i] - s.y[j]) ** 2 + (s.z[i] - s.z[j]) ** 2)
    pairs = int(np.count_nonzero(d < s.r[i] + s.r[j]))
    walls = 0
    w = m.walls
    for k in range(len(w.px)):
        dist = np.abs((s.x - w.px[k]) * w.nx[k] + (s.y - w.py[k]) * w.ny[k] + (s.z - w.pz[k]) * w.nz[k])
        walls += int(np.count_nonzero(dist <= s.r))
    return (2 * pairs + walls) / max(len(s.x), 1)


# ---- the side-by-side with LAMMPS ------------------------------------------------------------
# KE agreement with LAMMPS's --usedata run, relative, by step: the two codes sum each sphere's
# forces in a different order (neighbour order; LAMMPS also re-sorts its atoms every 1000 steps),
# so they differ by round-off (1e-16) from the first step, and the contact dynamics of the bed
# amplify it: measured on the 8k bed 0, 0, 6e-16 and 2.9e-9 at steps 1, 10, 100, 1000. The
# bounds allow about 30× that growth; a wrong law or a lost history differs by > 1e-3 at step 10.
KE_TOLERANCE = {1: 1e-13, 10: 1e-13, 100: 1e-11, 1000: 1e-7}
LAMMPS_KE_INPUT = Path(__file__).resolve().parent / "lammps" / "in.ke3d"
DEFAULT_WORKDIR = os.environ.get("DEM_BENCH_WORKDIR", "/tmp/dem_bench_lammps")


def lammps_bed_base(nx: int, ny: int, nz: int, seed: int, workdir: str = DEFAULT_WORKDIR) -> str:
    """Path stem of the settled bed `run_bench3d.py` writes (`<stem>.data`, `<stem>.static`)."""
    return os.path.join(workdir, "bed3d_%dx%dx%d_s%d" % (nx, ny, nz, seed))


def lammps_ke(base: str, steps: int, lmp: str | None = None) -> dict[int, float] | None:
    """KE of every step of LAMMPS's --usedata run of `<base>.data` (in.ke3d), cached beside it
    as `<base>.ke<steps>.log`; None when there is neither a cached log nor a `lmp` binary."""
    log = f"{base}.ke{steps}.log"
    if not os.path.exists(log):
        lmp = lmp or shutil.which("lmp")
        if lmp is None or not os.path.exists(base + ".data"):
            return None
        subprocess.run([lmp, "-in", str(LAMMPS_KE_INPUT), "-log", log, "-var", "restart", base,
                        "-var", "nsteps", str(steps), "-var", "usedata", "1"], check=True,
                       stdout=subprocess.DEVNULL, env={**os.environ, "OMP_NUM_THREADS": "1"})
    return read_lammps_ke(log)


def bench3d(spheres: str, steps: int, seed: int = 4242, data: str | None = None,
            check_steps=KE_CHECK_STEPS, lmp: str | None = None) -> dict:
    """`embank-design bench --dim 3`: the bed from LAMMPS's `.data` twin when there is one
    (`data`, else the file run_bench3d.py leaves in its work directory), else built and
    settled here; the timed run; the KE match against LAMMPS where a reference can be had."""
    nx, ny, nz = bed_size(spheres)
    base = data[:-5] if data and data.endswith(".data") else lammps_bed_base(nx, ny, nz, seed)
    path = data or base + ".data"
    if os.path.exists(path):
        bed, source = read_lammps_data(path), path
    elif data is not None:
        raise ValueError(f"data={data!r}: no such file")
    else:
        bed = settle(lattice_bed(nx, ny, nz, np.random.default_rng(seed)))
        source = f"lattice {nx}x{ny}x{nz}, seed {seed}, settled by this solver"
    out = run_bench(bed, steps)
    out["bed"] = source
    out["ke_check"] = None
    if check_steps:
        ours = kinetic_energy_track(bed, check_steps)
        ref = lammps_ke(base, max(check_steps), lmp) if source == path else None
        rows = ke_match(ours, ref) if ref else [{"step": s, "ours_J": v} for s, v in ours.items()]
        for row in rows:
            tol = KE_TOLERANCE.get(row["step"])
            row["tolerance"] = tol
            if "lammps_J" in row:
                row["passed"] = tol is None or row["relative_difference"] <= tol
        out["ke_check"] = rows
        out["ke_match_passed"] = all(r.get("passed", False) for r in rows) if ref else None
    return out
