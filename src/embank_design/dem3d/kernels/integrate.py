"""Velocity Verlet for spheres (LAMMPS `fix nve/sphere`), gravity, loads and local damping.

Notes
-----
Each step: v ← v + ½dt·F/m, ω ← ω + ½dt·T/I, x ← x + dt·v (initial half), forces at the new
positions, then v ← v + ½dt·F/m, ω ← ω + ½dt·T/I (final half). The half kicks are written as
LAMMPS writes them (dtf/m and dtf/0.4/(r²m)) so that the benchmark's trajectories agree to
round-off. Fixed spheres (inv_m = 0) move at their prescribed velocity.

Local damping (Cundall 1987, PFC): each force and torque component is reduced by
alpha·|F|·sign(v), for quasi-static phases; its work is booked under E_LOCAL.
"""

import numba

from embank_design.dem3d.state import E_EXTERNAL, E_LOCAL


@numba.njit(cache=True)
def _half_kick(s, dt):
    dtf = 0.5 * dt
    dtfrot = dtf / 0.4
    for i in range(s.x.shape[0]):
        if s.inv_m[i] == 0.0:
            continue
        mi = s.m[i]
        dtfm = dtf / mi
        s.vx[i] += dtfm * s.fx[i]
        s.vy[i] += dtfm * s.fy[i]
        s.vz[i] += dtfm * s.fz[i]
        ri = s.r[i]
        dtirot = dtfrot / (ri * ri * mi)
        s.wx[i] += dtirot * s.tx[i]
        s.wy[i] += dtirot * s.ty[i]
        s.wz[i] += dtirot * s.tz[i]


@numba.njit(cache=True)
def initial_integrate(s, walls, dt):
    """First half kick and drift of the spheres; walls move at their velocity."""
    _half_kick(s, dt)
    for i in range(s.x.shape[0]):
        s.x[i] += dt * s.vx[i]
        s.y[i] += dt * s.vy[i]
        s.z[i] += dt * s.vz[i]
    for w in range(walls.px.shape[0]):
        walls.px[w] += dt * walls.vx[w]
        walls.py[w] += dt * walls.vy[w]
        walls.pz[w] += dt * walls.vz[w]


@numba.njit(cache=True)
def kick_kick_drift_zero(s, walls, dt, half_skin):
    """The final half kick of one step, the initial half kick and drift of the next, the forces
    zeroed and the rebuild test, in one pass over the spheres (the same operations, in the same
    order, as final_integrate, initial_integrate, zero_forces and the travel test of
    neighbours.rebuild_flags); walls move. Returns 1 if a sphere has moved more than half_skin
    since the last rebuild."""
    dtf = 0.5 * dt
    dtfrot = dtf / 0.4
    h2 = half_skin * half_skin
    far = 0
    x, y, z, vx, vy, vz = s.x, s.y, s.z, s.vx, s.vy, s.vz
    wx, wy, wz, fx, fy, fz, tx, ty, tz = s.wx, s.wy, s.wz, s.fx, s.fy, s.fz, s.tx, s.ty, s.tz
    for i in range(x.shape[0]):
        if s.inv_m[i] != 0.0:
            mi = s.m[i]
            dtfm = dtf / mi
            ri = s.r[i]
            dtirot = dtfrot / (ri * ri * mi)
            fxi, fyi, fzi, txi, tyi, tzi = fx[i], fy[i], fz[i], tx[i], ty[i], tz[i]
            vx[i] = (vx[i] + dtfm * fxi) + dtfm * fxi
            vy[i] = (vy[i] + dtfm * fyi) + dtfm * fyi
            vz[i] = (vz[i] + dtfm * fzi) + dtfm * fzi
            wx[i] = (wx[i] + dtirot * txi) + dtirot * txi
            wy[i] = (wy[i] + dtirot * tyi) + dtirot * tyi
            wz[i] = (wz[i] + dtirot * tzi) + dtirot * tzi
        xi = x[i] + dt * vx[i]
        yi = y[i] + dt * vy[i]
        zi = z[i] + dt * vz[i]
        x[i] = xi
        y[i] = yi
        z[i] = zi
        fx[i] = 0.0
        fy[i] = 0.0
        fz[i] = 0.0
        tx[i] = 0.0
        ty[i] = 0.0
        tz[i] = 0.0
        dx = xi - s.x_ref[i]
        dy = yi - s.y_ref[i]
        dz = zi - s.z_ref[i]
        if dx * dx + dy * dy + dz * dz > h2:
            far = 1
    for w in range(walls.px.shape[0]):
        walls.px[w] += dt * walls.vx[w]
        walls.py[w] += dt * walls.vy[w]
        walls.pz[w] += dt * walls.vz[w]
    return far


@numba.njit(cache=True)
def final_integrate(s, dt):
    """Second half kick of the spheres."""
    _half_kick(s, dt)


@numba.njit(cache=True)
def zero_wall_forces(walls):
    for w in range(walls.px.shape[0]):
        walls.fx[w] = 0.0
        walls.fy[w] = 0.0
        walls.fz[w] = 0.0


@numba.njit(cache=True)
def zero_forces(s, walls):
    for i in range(s.x.shape[0]):
        s.fx[i] = 0.0
        s.fy[i] = 0.0
        s.fz[i] = 0.0
        s.tx[i] = 0.0
        s.ty[i] = 0.0
        s.tz[i] = 0.0
    zero_wall_forces(walls)


@numba.njit(cache=True)
def gravity_loads_damping(s, walls, gx, gy, gz, alpha, dt, upd, ledger):
    """Add gravity (m·g) and the constant loads (ex, ey, ez), then local damping; book the
    loads' and the moving walls' work (E_EXTERNAL) and the damping's (E_LOCAL) at the current
    half-step velocities."""
    e_ext = 0.0
    e_loc = 0.0
    for i in range(s.x.shape[0]):
        if s.inv_m[i] == 0.0:
            continue
        mi = s.m[i]
        s.fx[i] += mi * gx
        s.fy[i] += mi * gy
        s.fz[i] += mi * gz
        ex, ey, ez = s.ex[i], s.ey[i], s.ez[i]
        if ex != 0.0 or ey != 0.0 or ez != 0.0:
            s.fx[i] += ex
            s.fy[i] += ey
            s.fz[i] += ez
            e_ext += (ex * s.vx[i] + ey * s.vy[i] + ez * s.vz[i]) * dt
        if alpha > 0.0:
            e_loc += _damp(s.fx, s.vx, i, alpha, dt) + _damp(s.fy, s.vy, i, alpha, dt) \
                + _damp(s.fz, s.vz, i, alpha, dt) + _damp(s.tx, s.wx, i, alpha, dt) \
                + _damp(s.ty, s.wy, i, alpha, dt) + _damp(s.tz, s.wz, i, alpha, dt)
    for w in range(walls.px.shape[0]):
        # the wall pushes the spheres with −(reaction): its work on them
        e_ext -= (walls.fx[w] * walls.vx[w] + walls.fy[w] * walls.vy[w]
                  + walls.fz[w] * walls.vz[w]) * dt
    if upd:
        ledger[E_EXTERNAL] += e_ext
        ledger[E_LOCAL] += e_loc


@numba.njit(cache=True, inline="always")
def _damp(f, v, i, alpha, dt):
    fi = f[i]
    vi = v[i]
    if vi == 0.0:
        return 0.0
    d = alpha * abs(fi)
    f[i] = fi - d if vi > 0.0 else fi + d
    return d * abs(vi) * dt
