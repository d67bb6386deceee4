"""Struct-of-arrays containers of the 3D solver state.

Each container is a NamedTuple of numpy arrays (numba kernels take it as one argument and read
fields by name). Python grows a container between chunks, never inside a step.

Spheres: mass m = rho·4/3·pi·r³, moment of inertia I = 2/5 m r². Rigid bodies (the block) are
exact primitives, a box or a sphere, with a quaternion orientation and their principal moments
of inertia in the body frame (the full tensor in the world frame is R·diag(I)·Rᵀ). Walls are
planes. Coordinates: x downhill, y up, z along the embankment's axis (DESIGN §2); the bench bed
of LAMMPS has gravity along −z, which is why gravity is a vector.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# Sphere groups (what a sphere represents: metrics and plots, not physics); same names as 2D.
GROUP_SOIL, GROUP_GEOGRID, GROUP_FACING, GROUP_BLOCK, GROUP_OTHER = 0, 1, 2, 3, 4
GROUP_NAMES = ("soil", "geogrid", "facing", "block", "other")

# Rigid body shapes (chosen by name, run by integer switch).
BODY_BOX, BODY_SPHERE = 0, 1
BODY_SHAPES = {"box": BODY_BOX, "sphere": BODY_SPHERE}

# Rigid body motion locks (bit flags): a body on a symmetry plane z = 0 moves in that plane.
LOCK_Z_TRANSLATION, LOCK_XY_ROTATION = 1, 2

# Bond laws (chosen by name, run by integer switch; kernels/bonds.py).
BOND_NET, BOND_COHESIVE = 0, 1
BOND_KINDS = {"net": BOND_NET, "cohesive": BOND_COHESIVE}

# Shear-history rotation into the current contact plane (kernels/contacts.py).
# ROTATE_PROJECT: drop the normal component (LAMMPS gran/hooke/history, 29 Sep 2021 version);
# ROTATE_RESCALE: drop it and keep the magnitude (a rigid rotation of the history).
ROTATE_PROJECT, ROTATE_RESCALE = 0, 1

# Energy ledger accumulators (energy dissipated or exchanged [J]).
(E_FRICTION, E_VISCOUS, E_LOCAL, E_BOND_BREAK, E_CONTACT_LOSS, E_EXTERNAL, E_ROLLING,
 E_VISCOUS_BODY) = range(8)
LEDGER_NAMES = ("friction", "viscous_damping", "local_damping", "bond_breakage",
                "contact_release", "external_work", "rolling", "viscous_damping_body")


class Spheres(NamedTuple):
    """All spheres. Fixed spheres (inv_m = 0) move at their prescribed velocity and feel
    nothing."""

    x: np.ndarray        # centre [m]
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray       # velocity [m/s]
    vy: np.ndarray
    vz: np.ndarray
    wx: np.ndarray       # angular velocity [rad/s]
    wy: np.ndarray
    wz: np.ndarray
    fx: np.ndarray       # resultant force [N]
    fy: np.ndarray
    fz: np.ndarray
    tx: np.ndarray       # resultant torque [N·m]
    ty: np.ndarray
    tz: np.ndarray
    r: np.ndarray        # radius [m]
    m: np.ndarray        # mass [kg]
    inv_m: np.ndarray    # 1/m, 0 for fixed spheres [1/kg]
    inv_I: np.ndarray    # 1/I, 0 for fixed spheres [1/(kg·m²)]
    mat: np.ndarray      # material id (int32)
    group: np.ndarray    # GROUP_* (int32)
    x_ref: np.ndarray    # positions at the last neighbour rebuild [m]
    y_ref: np.ndarray
    z_ref: np.ndarray
    ex: np.ndarray       # constant external force [N] (loads in tests, pull tests)
    ey: np.ndarray
    ez: np.ndarray


class Bodies(NamedTuple):
    """Rigid bodies: a box (half extents hx, hy, hz along its body axes) or a sphere (radius
    hx). Orientation q = (q0, q1, q2, q3) maps body to world; I1, I2, I3 are the principal
    moments about the body axes. Angular momentum (Lx, Ly, Lz) is the integrated state, the
    angular velocity (wx, wy, wz, world frame) is derived from it each step."""

    x: np.ndarray        # centre of mass [m]
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray       # [m/s]
    vy: np.ndarray
    vz: np.ndarray
    q0: np.ndarray       # unit quaternion, scalar first [-]
    q1: np.ndarray
    q2: np.ndarray
    q3: np.ndarray
    Lx: np.ndarray       # angular momentum about the centre of mass, world frame [kg·m²/s]
    Ly: np.ndarray
    Lz: np.ndarray
    wx: np.ndarray       # angular velocity, world frame [rad/s]
    wy: np.ndarray
    wz: np.ndarray
    fx: np.ndarray       # resultant force [N]
    fy: np.ndarray
    fz: np.ndarray
    tx: np.ndarray       # resultant torque about the centre of mass [N·m]
    ty: np.ndarray
    tz: np.ndarray
    m: np.ndarray        # mass [kg]
    inv_m: np.ndarray    # 1/m, 0 = fixed [1/kg]
    I1: np.ndarray       # principal moments of inertia, body axes [kg·m²]
    I2: np.ndarray
    I3: np.ndarray
    hx: np.ndarray       # box half extents / sphere radius [m]
    hy: np.ndarray
    hz: np.ndarray
    shape: np.ndarray    # BODY_* (int32)
    mat: np.ndarray      # material id (int32)
    lock: np.ndarray     # LOCK_* bit flags (int32)


class Walls(NamedTuple):
    """Planes through (px, py, pz) with unit normal (nx, ny, nz) pointing into the domain; a
    sphere touches a wall when its centre is closer than its radius to the plane (on either
    side, as LAMMPS `fix wall/gran`). Walls may translate at (vx, vy, vz)."""

    px: np.ndarray       # a point of the plane [m]
    py: np.ndarray
    pz: np.ndarray
    nx: np.ndarray       # unit normal [-]
    ny: np.ndarray
    nz: np.ndarray
    vx: np.ndarray       # translation velocity [m/s]
    vy: np.ndarray
    vz: np.ndarray
    mat: np.ndarray      # material id (int32)
    active: np.ndarray   # 1 = present (uint8)
    fx: np.ndarray       # reaction accumulated on the wall over the last step [N]
    fy: np.ndarray
    fz: np.ndarray


class Materials(NamedTuple):
    """Pair tables [n_mat, n_mat] (dem3d/materials.py fills them)."""

    kn: np.ndarray       # normal stiffness [N/m]
    kt: np.ndarray       # tangential stiffness [N/m]
    mu: np.ndarray       # friction coefficient [-]
    beta_n: np.ndarray   # normal viscous damping ratio (fraction of critical) [-]
    beta_t: np.ndarray   # tangential viscous damping ratio [-]
    gamma_n: np.ndarray  # normal damping rate, force = m_eff·gamma·v (LAMMPS form) [1/s]
    gamma_t: np.ndarray  # tangential damping rate [1/s]
    mu_r: np.ndarray     # rolling resistance coefficient [-] (0 = free rolling)
    beta_r: np.ndarray   # rolling damping ratio [-]
    coh_f: np.ndarray    # re-forming adhesion: pull-off force [N] (0 = none)
    coh_gap: np.ndarray  # re-forming adhesion: range beyond touching [m]


class Bonds(NamedTuple):
    """Bonds between spheres (kernels/bonds.py): net bonds (geogrid, wire mesh: an axial
    spring carrying tension only) and cohesive bonds of the fill (normal and shear springs with
    a finite failure strain)."""

    i: np.ndarray        # int32
    j: np.ndarray        # int32
    kind: np.ndarray     # BOND_* (int32)
    kn: np.ndarray       # normal (axial) stiffness [N/m]
    kt: np.ndarray       # shear stiffness [N/m] (cohesive bonds)
    d0: np.ndarray       # centre distance at creation [m]
    eps_n: np.ndarray    # failure strain in tension, (d − d0)/d0 [-]
    eps_t: np.ndarray    # failure strain in shear, |shear displacement|/d0 [-]
    fn: np.ndarray       # normal force, tension positive [N]
    sx: np.ndarray       # shear displacement history (world frame, ⟂ to the bond axis) [m]
    sy: np.ndarray
    sz: np.ndarray
    gamma: np.ndarray    # dashpot rate, force = m_eff·gamma·v_rel [1/s]
    broken: np.ndarray   # uint8


class Neighbours(NamedTuple):
    """Verlet half list (j > i) as one flat list of pairs in rows by sphere (CSR: sphere i's
    pairs are start[i]:start[i + 1]) with the contact history and constants per pair, cell-list work arrays, and the spheres that may touch each wall and each body
    before the next rebuild; preallocated, so that a step allocates nothing."""

    pi: np.ndarray       # [P] first sphere of each pair (int32)
    pj: np.ndarray       # [P] partner, pj > pi (int32)
    start: np.ndarray    # [N + 1] row starts (int64); start[N] = pairs listed
    sx: np.ndarray       # [P] shear displacement history [m]
    sy: np.ndarray
    sz: np.ndarray
    mx: np.ndarray       # [P] rolling moment on pi [N·m]
    my: np.ndarray
    mz: np.ndarray
    cn: np.ndarray       # [P] normal dashpot m_eff·gamma_n [kg/s] (contacts.pair_constants)
    ct: np.ndarray       # [P] tangential dashpot m_eff·gamma_t [kg/s]
    pj_old: np.ndarray   # copies that carry the history through a rebuild
    start_old: np.ndarray
    sx_old: np.ndarray
    sy_old: np.ndarray
    sz_old: np.ndarray
    mx_old: np.ndarray
    my_old: np.ndarray
    mz_old: np.ndarray
    cell_of: np.ndarray  # [N] (int64)
    order: np.ndarray    # [N] spheres sorted by cell (int32)
    cell_start: np.ndarray  # [n_cell_max + 1] (int64)
    info: np.ndarray     # [8] int64: rebuilds, overflow, ncx, ncy, ncz, wall-list overflow, -, -
    wall_i: np.ndarray   # [M] spheres near each wall, wall by wall (int32)
    wall_start: np.ndarray  # [n_wall + 1] (int64)
    wall_ref: np.ndarray  # [n_wall, 4] wall point and active flag when listed (active -1: never listed)
    ws: np.ndarray       # [N, n_wall, 6] sphere–wall history: shear (3) and rolling moment (3)
    body_i: np.ndarray   # [M] spheres near each body, body by body (int32)
    body_start: np.ndarray  # [n_body + 1] (int64)
    bs: np.ndarray       # [N, n_body, 6] sphere–body history: shear (3) and rolling moment (3)
    body_ref: np.ndarray  # [n_body, 3] body centres at the last rebuild [m]
    bw: np.ndarray       # [n_body, n_wall, 8, 6] body–wall history per box corner (a rigid sphere uses slot 0)
    lo: np.ndarray       # [3] grid origin of the cell list [m]
    cell: np.ndarray     # [1] cell edge [m]


def _zeros(n: int, dtype=np.float64) -> np.ndarray:
    return np.zeros(n, dtype=dtype)


def empty_spheres(n: int = 0) -> Spheres:
    ints = {"mat", "group"}
    return Spheres(*(_zeros(n, np.int32) if f in ints else _zeros(n) for f in Spheres._fields))


def empty_bodies(n: int = 0) -> Bodies:
    ints = {"shape", "mat", "lock"}
    b = Bodies(*(_zeros(n, np.int32) if f in ints else _zeros(n) for f in Bodies._fields))
    b.q0[:] = 1.0
    return b


def empty_walls(n: int = 0) -> Walls:
    w = Walls(*(_zeros(n) for _ in Walls._fields))
    return w._replace(mat=_zeros(n, np.int32), active=np.ones(n, dtype=np.uint8))


def empty_bonds(n: int = 0) -> Bonds:
    b = Bonds(*(_zeros(n) for _ in Bonds._fields))
    return b._replace(i=_zeros(n, np.int32), j=_zeros(n, np.int32), kind=_zeros(n, np.int32),
                      broken=_zeros(n, np.uint8))


def concat(a: NamedTuple, b: NamedTuple) -> NamedTuple:
    """Container with the rows of `a` followed by those of `b` (same type)."""
    return type(a)(*(np.concatenate([x, y]) for x, y in zip(a, b)))
