"""Struct-of-arrays containers of the solver state.

Each container is a NamedTuple of numpy arrays, so numba kernels take it as one argument and
read fields by name. Python code grows a container between chunks (never inside a step) with
`grow`, which returns a new container with the old values copied.

Disks are cylinders of out-of-plane thickness 1 m (2D plane strain as in PFC2D): mass
rho·pi·r²·1 m, moment of inertia ½ m r².
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# Disk groups (what a disk represents; used by metrics and plots, not by the physics).
GROUP_SOIL, GROUP_GEOGRID, GROUP_FACING, GROUP_BLOCK, GROUP_OTHER = 0, 1, 2, 3, 4
GROUP_NAMES = ("soil", "geogrid", "facing", "block", "other")

# Bond kinds (law chosen by name, run by integer switch).
BOND_CONTACT, BOND_PARALLEL = 0, 1
BOND_KINDS = {"contact_bond": BOND_CONTACT, "parallel_bond": BOND_PARALLEL}

# Energy ledger accumulators (dissipated or exchanged energy, J per metre of thickness).
E_FRICTION, E_VISCOUS, E_LOCAL, E_BOND_BREAK, E_CONTACT_LOSS, E_EXTERNAL, E_SIDE_SHEAR = range(7)
LEDGER_NAMES = ("friction", "viscous_damping", "local_damping", "bond_breakage",
                "contact_release", "external_work", "side_shear")


class Disks(NamedTuple):
    """All disks. Clump members carry the clump's mass in `m` (for contact damping) but are
    moved by their clump; `clump` is -1 for free disks. Fixed disks (inv_m = 0) move with
    their prescribed velocity (vx, vy, w) and feel nothing."""

    x: np.ndarray        # centre x [m]
    y: np.ndarray        # centre y [m]
    vx: np.ndarray       # velocity [m/s]
    vy: np.ndarray
    th: np.ndarray       # rotation [rad]
    w: np.ndarray        # angular velocity [rad/s]
    fx: np.ndarray       # resultant force [N/m]
    fy: np.ndarray
    tq: np.ndarray       # resultant torque [N·m/m]
    r: np.ndarray        # radius [m]
    m: np.ndarray        # mass [kg/m]
    inv_m: np.ndarray    # 1/m, 0 for fixed disks [1/kg]
    inv_I: np.ndarray    # 1/I, 0 for fixed disks
    mat: np.ndarray      # material id (int32)
    group: np.ndarray    # GROUP_* (int32)
    clump: np.ndarray    # clump id or -1 (int32)
    bx: np.ndarray       # member offset from clump centroid in the body frame [m]
    by: np.ndarray
    x_ref: np.ndarray    # positions at the last neighbour rebuild [m]
    y_ref: np.ndarray
    ex: np.ndarray       # constant external force [N/m] (loads in tests, pull-out tests)
    ey: np.ndarray


class Clumps(NamedTuple):
    """Rigid bodies made of member disks (the block)."""

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    th: np.ndarray
    w: np.ndarray
    m: np.ndarray        # mass [kg/m]
    I: np.ndarray        # moment of inertia about the centroid [kg·m²/m]
    fx: np.ndarray
    fy: np.ndarray
    tq: np.ndarray


class Walls(NamedTuple):
    """Line segments (x0,y0)-(x1,y1); disks touch them on either side."""

    x0: np.ndarray
    y0: np.ndarray
    x1: np.ndarray
    y1: np.ndarray
    mat: np.ndarray      # material id (int32)
    active: np.ndarray   # 1 = present (uint8)
    fx: np.ndarray       # reaction force accumulated on the wall [N/m]
    fy: np.ndarray


class Materials(NamedTuple):
    """Pair tables [n_mat, n_mat], filled from per-material values (disks in series, PFC)."""

    kn: np.ndarray       # normal stiffness [N/m per m]
    ks: np.ndarray       # shear stiffness [N/m per m]
    mu: np.ndarray       # friction coefficient [-]
    beta_n: np.ndarray   # normal viscous damping ratio (critical fraction) [-]
    beta_t: np.ndarray   # shear viscous damping ratio [-]
    gamma_n: np.ndarray  # normal damping rate, force = m_eff·gamma·v (LAMMPS form) [1/s]
    gamma_t: np.ndarray  # shear damping rate [1/s]
    mu_r: np.ndarray     # rolling resistance coefficient [-] (0 = free rolling)


class Bonds(NamedTuple):
    """Contact bonds and parallel bonds (Potyondy & Cundall 2004)."""

    i: np.ndarray        # int32
    j: np.ndarray        # int32
    kind: np.ndarray     # BOND_* (int32)
    kn: np.ndarray       # contact bond: [N/m]; parallel bond: [Pa/m] (stress per displacement)
    ks: np.ndarray
    rad: np.ndarray      # parallel bond half-width R̄ = lambda·min(ri, rj) [m]
    sn: np.ndarray       # contact bond: normal strength [N]; parallel: tensile strength [Pa]
    ss: np.ndarray       # contact bond: shear strength [N]; parallel: shear strength [Pa]
    fn: np.ndarray       # normal force, tension positive [N/m]
    fs: np.ndarray       # shear force on j along the tangent [N/m]
    mom: np.ndarray      # bending moment on j [N·m/m]
    d0: np.ndarray       # distance at creation (parallel) [m]
    mscale: np.ndarray   # bending stiffness factor (1 = cement beam, 0 = flexible sheet) [-]
    broken: np.ndarray   # uint8
    cn: np.ndarray       # normal dashpot coefficient [kg/s per m] (derived: bonds.bond_damping fills it)
    ct: np.ndarray       # shear dashpot coefficient (derived)

# fields filled from the others before any force (not saved: io.load_model leaves them zero)
DERIVED_BOND_FIELDS = ("cn", "ct")


class SideShear(NamedTuple):
    """Out-of-plane side drag per disk (slice model C; kernels/side_shear.py). Empty = none."""

    ax: np.ndarray       # anchor (the disk's position less its elastic side displacement) [m]
    ay: np.ndarray
    k: np.ndarray        # side stiffness [N/m per m of slice], 0 = no drag
    fmax: np.ndarray     # side force cap [N/m]


def empty_side(n: int = 0) -> SideShear:
    return SideShear(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))


class Rolling(NamedTuple):
    """Rolling-resistance history in slots parallel to the neighbour list (kernels/rolling.py)."""

    mr: np.ndarray       # [N, K] rolling moment on i [N·m/m]
    mr_old: np.ndarray
    j_seen: np.ndarray   # [N, K] partner of each slot when mr was last written (int32)
    n_seen: np.ndarray   # [N] (int32)
    seen: np.ndarray     # [1] neighbour rebuild count the slots refer to (int64)


class Neighbours(NamedTuple):
    """Verlet half list (j > i) with contact history, fixed slots per disk, plus cell-list work
    arrays, and per wall the disks that may touch it before the next rebuild; everything
    preallocated so that a step allocates nothing."""

    j: np.ndarray        # [N, K] partner index (int32)
    n: np.ndarray        # [N] slots used (int32)
    fs: np.ndarray       # [N, K] shear force history [N/m]
    bond: np.ndarray     # [N, K] contact-bond id of the pair or -1 (int32)
    j_old: np.ndarray    # copies used to carry history through a rebuild
    n_old: np.ndarray
    fs_old: np.ndarray
    cell_of: np.ndarray  # [N] cell index (int64)
    order: np.ndarray    # [N] disk indices sorted by cell (int32)
    cell_start: np.ndarray  # [n_cell_max + 1] (int64)
    cell_fill: np.ndarray   # [n_cell_max] (int64)
    wall_fs: np.ndarray  # [N, n_wall] disk–wall shear history [N/m]
    disk_bonds: np.ndarray  # [N, KB] contact-bond ids touching each disk (int32), -1 padded
    info: np.ndarray     # [4] int64: rebuild count, overflow flag, nx, ny
    wall_i: np.ndarray   # [M] disks within skin of a wall at the last rebuild, wall by wall (int32)
    wall_start: np.ndarray  # [n_wall + 1] wall w's disks are wall_i[wall_start[w]:wall_start[w + 1]] (int64)
    wall_ref: np.ndarray  # [n_wall, 5] x0, y0, x1, y1, active of each wall when listed (active -1: not listed)
    cn: np.ndarray       # [N, K] normal dashpot coefficient of each listed pair [kg/s per m] (contacts.pair_constants)
    ct: np.ndarray       # [N, K] shear dashpot coefficient
    rstar: np.ndarray    # [N, K] R* = ri·rj/(ri + rj) of each listed pair [m] (rolling)
    kr: np.ndarray       # [N, K] rolling stiffness ks·R*² [N·m/m]


def empty_disks(n: int = 0) -> Disks:
    f = lambda: np.zeros(n)  # noqa: E731
    i = lambda: np.zeros(n, dtype=np.int32)  # noqa: E731
    return Disks(f(), f(), f(), f(), f(), f(), f(), f(), f(), f(), f(), f(), f(),
                 i(), i(), np.full(n, -1, dtype=np.int32), f(), f(), f(), f(), f(), f())


def empty_clumps(n: int = 0) -> Clumps:
    return Clumps(*(np.zeros(n) for _ in Clumps._fields))


def empty_walls(n: int = 0) -> Walls:
    return Walls(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n),
                 np.zeros(n, dtype=np.int32), np.ones(n, dtype=np.uint8), np.zeros(n), np.zeros(n))


def empty_bonds(n: int = 0) -> Bonds:
    z = lambda: np.zeros(n)  # noqa: E731
    return Bonds(np.zeros(n, dtype=np.int32), np.zeros(n, dtype=np.int32), np.zeros(n, dtype=np.int32),
                 z(), z(), z(), z(), z(), z(), z(), z(), z(), np.ones(n), np.zeros(n, dtype=np.uint8), z(), z())


def concat(a: NamedTuple, b: NamedTuple) -> NamedTuple:
    """Container with the rows of `a` followed by those of `b` (same type)."""
    return type(a)(*(np.concatenate([x, y]) for x, y in zip(a, b)))


def select(a: NamedTuple, index: np.ndarray) -> NamedTuple:
    """Container with the rows `index` of `a` (a copy)."""
    return type(a)(*(x[index].copy() for x in a))
