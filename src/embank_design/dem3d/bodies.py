"""Rigid bodies of the 3D solver (the block): a box or a sphere at its real size and mass.

`box` and `rigid_sphere` build one row of `state.Bodies` (join rows with `state.concat`);
`critical_dt` gives the bodies' share of the time-step rule, `bounding_radius` the radius the
neighbour lists search within, `rotation_matrices` and `world_inertia` read the orientation.
The kernels are in kernels/rigid.py (contacts, NO_SQUISH rotation).

Notes
-----
Principal moments of a solid box with edges a, b, c along its body axes x, y, z:
I1 = m(b² + c²)/12, I2 = m(a² + c²)/12, I3 = m(a² + b²)/12; of a solid sphere I = 2/5·m·R².
The angular momentum stored is L = R·diag(I)·Rᵀ·ω (world frame).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from embank_design.config import check_range
from embank_design.dem3d.state import (BODY_BOX, BODY_SPHERE, LOCK_XY_ROTATION,
                                       LOCK_Z_TRANSLATION, Bodies, empty_bodies)

_MAX_CONTACTS = 8  # corner contacts a box can have on planes at once (critical_dt)


def rotation_matrix(q: Sequence[float]) -> np.ndarray:
    """R (3×3, body → world) of a unit quaternion q = (q0, q1, q2, q3), scalar first."""
    q0, q1, q2, q3 = (float(c) for c in q)
    return np.array([
        [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)]])


def rotation_matrices(bodies: Bodies) -> np.ndarray:
    """R of every body, shape (n, 3, 3) (body → world)."""
    return np.array([rotation_matrix(q) for q in
                     zip(bodies.q0, bodies.q1, bodies.q2, bodies.q3)]).reshape(-1, 3, 3)


def world_inertia(bodies: Bodies) -> np.ndarray:
    """The inertia tensors R·diag(I)·Rᵀ in the world frame, shape (n, 3, 3) [kg·m²]."""
    R = rotation_matrices(bodies)
    d = np.stack([bodies.I1, bodies.I2, bodies.I3], axis=-1)
    return np.einsum("nij,nj,nkj->nik", R, d, R)


def quat_from_axis_angle(axis: Sequence[float], angle_rad: float) -> tuple[float, ...]:
    """Unit quaternion of a turn by angle_rad [rad] about axis (world) [-]."""
    a = np.asarray(axis, dtype=float)
    n = float(np.linalg.norm(a))
    if a.shape != (3,) or not n > 0.0:
        raise ValueError(f"axis={tuple(a.ravel())} must be a non-zero 3-vector")
    s = math.sin(0.5 * angle_rad) / n
    return (math.cos(0.5 * angle_rad), a[0] * s, a[1] * s, a[2] * s)


def quat_mul(a: Sequence[float], b: Sequence[float]) -> tuple[float, ...]:
    """Hamilton product a ⊗ b: the turn b, then a (R(a ⊗ b) = R(a)·R(b))."""
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


def bounding_radius(bodies: Bodies) -> np.ndarray:
    """Radius of the sphere about each body's centre that holds it [m]."""
    box = bodies.shape == BODY_BOX
    return np.where(box, np.sqrt(bodies.hx**2 + bodies.hy**2 + bodies.hz**2), bodies.hx)


def critical_dt(bodies: Bodies, kn_max: float) -> float:
    """A lower bound of the bodies' critical time step [s]: the smallest over moving bodies of
    sqrt(m/(8·k)) (translation) and sqrt(I_min/(8·k·ρ²)) (rotation, ρ the bounding radius),
    k = kn_max [N/m] (8 corner contacts at once, each at the largest lever); inf without
    moving bodies."""
    check_range("kn_max", kn_max, 0.0, 1e14, "N/m", low_open=True)
    moving = bodies.inv_m > 0.0
    if not np.any(moving):
        return math.inf
    k = _MAX_CONTACTS * float(kn_max)
    m = bodies.m[moving]
    i_min = np.minimum(np.minimum(bodies.I1, bodies.I2), bodies.I3)[moving]
    rho = bounding_radius(bodies)[moving]
    return float(min(np.sqrt(m / k).min(), np.sqrt(i_min / (k * rho**2)).min()))


def _vec3(name: str, value: Sequence[float]) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}={value!r} must be three finite numbers")
    return a


def _mass(volume: float, mass_kg: float | None, density_kg_m3: float | None) -> float:
    if (mass_kg is None) == (density_kg_m3 is None):
        raise ValueError(f"give exactly one of mass_kg={mass_kg!r} and "
                         f"density_kg_m3={density_kg_m3!r}")
    if mass_kg is not None:
        return check_range("mass_kg", mass_kg, 0.0, 1e9, "kg", low_open=True)
    return volume * check_range("density_kg_m3", density_kg_m3, 0.0, 1e5, "kg/m3",
                                low_open=True)


def _one_body(shape: int, center, half, inertia, m, q, v, w, material, lock,
              fixed) -> Bodies:
    c = _vec3("center", center)
    vel = _vec3("v", v)
    om = _vec3("w", w)
    qa = np.asarray(q, dtype=float)
    qn = float(np.linalg.norm(qa)) if qa.shape == (4,) else 0.0
    if not (qn > 0.0 and math.isfinite(qn)):
        raise ValueError(f"q={q!r} must be four finite numbers, not all zero")
    qa = qa / qn
    lock = int(lock)
    if lock < 0 or lock > (LOCK_Z_TRANSLATION | LOCK_XY_ROTATION):
        raise ValueError(f"lock={lock} must be a combination of LOCK_Z_TRANSLATION (1) and "
                         f"LOCK_XY_ROTATION (2), valid range [0, 3]")
    if lock & LOCK_Z_TRANSLATION and vel[2] != 0.0:
        raise ValueError(f"v={tuple(vel)}: vz must be 0 m/s with LOCK_Z_TRANSLATION")
    if lock & LOCK_XY_ROTATION and (om[0] != 0.0 or om[1] != 0.0):
        raise ValueError(f"w={tuple(om)}: wx, wy must be 0 rad/s with LOCK_XY_ROTATION")
    material = int(material)
    if material < 0:
        raise ValueError(f"material={material} must be a material id >= 0")
    R = rotation_matrix(qa)
    L = R @ (np.asarray(inertia) * (R.T @ om))
    if lock & LOCK_XY_ROTATION:
        L = np.array([0.0, 0.0, L[2]])
    b = empty_bodies(1)
    values = dict(x=c[0], y=c[1], z=c[2], vx=vel[0], vy=vel[1], vz=vel[2], q0=qa[0],
                  q1=qa[1], q2=qa[2], q3=qa[3], Lx=L[0], Ly=L[1], Lz=L[2], wx=om[0],
                  wy=om[1], wz=om[2], m=m, inv_m=0.0 if fixed else 1.0 / m, I1=inertia[0],
                  I2=inertia[1], I3=inertia[2], hx=half[0], hy=half[1], hz=half[2],
                  shape=shape, mat=material, lock=lock)
    for name, val in values.items():
        getattr(b, name)[0] = val
    return b


def box(center: Sequence[float], size: Sequence[float], *, mass_kg: float | None = None,
        density_kg_m3: float | None = None, q: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
        v: Sequence[float] = (0.0, 0.0, 0.0), w: Sequence[float] = (0.0, 0.0, 0.0),
        material: int = 0, lock: int = 0, fixed: bool = False) -> Bodies:
    """One rigid box.

    center : centre of mass [m]
    size : full edge lengths (a, b, c) along the body axes x, y, z [m], each in (0, 100]
    mass_kg : mass [kg], (0, 1e9]; or density_kg_m3 : density [kg/m³], (0, 1e5]: one of them
    q : orientation, unit quaternion body → world, scalar first (normalised here) [-]
    v : velocity [m/s]; w : angular velocity, world frame [rad/s]
    material : material id (Model.add_material's index) [-]
    lock : LOCK_* bit flags of dem3d.state [-]
    fixed : moves only with its prescribed v and w
    """
    sz = _vec3("size", size)
    for k, e in zip("abc", sz):
        check_range(f"size.{k}", e, 0.0, 100.0, "m", low_open=True)
    m = _mass(float(np.prod(sz)), mass_kg, density_kg_m3)
    a2, b2, c2 = sz**2
    inertia = (m * (b2 + c2) / 12.0, m * (a2 + c2) / 12.0, m * (a2 + b2) / 12.0)
    return _one_body(BODY_BOX, center, 0.5 * sz, inertia, m, q, v, w, material, lock, fixed)


def rigid_sphere(center: Sequence[float], radius: float, *, mass_kg: float | None = None,
                 density_kg_m3: float | None = None,
                 q: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
                 v: Sequence[float] = (0.0, 0.0, 0.0), w: Sequence[float] = (0.0, 0.0, 0.0),
                 material: int = 0, lock: int = 0, fixed: bool = False) -> Bodies:
    """One rigid sphere (a spherical block). radius [m], (0, 50]; the other arguments as
    `box`."""
    r = check_range("radius", radius, 0.0, 50.0, "m", low_open=True)
    m = _mass(4.0 / 3.0 * math.pi * r**3, mass_kg, density_kg_m3)
    i = 0.4 * m * r * r
    return _one_body(BODY_SPHERE, center, (r, r, r), (i, i, i), m, q, v, w, material, lock,
                     fixed)
