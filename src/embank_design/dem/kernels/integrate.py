"""Velocity-Verlet integration of free disks and rigid clumps, gravity and local damping.

Notes
-----
Step: v ← v + ½·dt·F/m; x ← x + dt·v; forces from (x, v_half); v ← v + ½·dt·F/m — the
same splitting as LAMMPS `fix nve/sphere`, translational and rotational. Clump members take
their position and velocity from the clump (x = X + R(θ)·b, v = V + ω × (x − X)); member forces
are summed onto the clump with their torque about the centroid.

Local (Cundall) damping for quasi-static phases: each force component is reduced by
alpha·|F|·sign(v) (PFC `damp local`); the work it removes is booked in the ledger.
"""

import math

import numba

from embank_design.dem.state import E_EXTERNAL, E_LOCAL


@numba.njit(cache=True)
def drift(d, cl, dt):
    """First half kick with the current forces, then move by a full step."""
    h = 0.5 * dt
    x, y, th, vx, vy, w = d.x, d.y, d.th, d.vx, d.vy, d.w
    fx, fy, tq, inv_m, inv_I, clump = d.fx, d.fy, d.tq, d.inv_m, d.inv_I, d.clump
    for i in range(x.shape[0]):
        if clump[i] >= 0:
            continue
        vxi = vx[i] + h * fx[i] * inv_m[i]
        vyi = vy[i] + h * fy[i] * inv_m[i]
        wi = w[i] + h * tq[i] * inv_I[i]
        vx[i] = vxi
        vy[i] = vyi
        w[i] = wi
        x[i] += dt * vxi
        y[i] += dt * vyi
        th[i] += dt * wi
    for c in range(cl.x.shape[0]):
        cl.vx[c] += h * cl.fx[c] / cl.m[c]
        cl.vy[c] += h * cl.fy[c] / cl.m[c]
        cl.w[c] += h * cl.tq[c] / cl.I[c]
        cl.x[c] += dt * cl.vx[c]
        cl.y[c] += dt * cl.vy[c]
        cl.th[c] += dt * cl.w[c]
    place_members(d, cl)


@numba.njit(cache=True)
def drift_reset(d, cl, dt, g, skin):
    """`drift`, then `zero_forces_add_gravity` and `needs_rebuild(d, skin)` in the same pass over
    the disks (one sweep of memory instead of three; the same arithmetic, so the same numbers).
    Returns True if a disk has now moved more than skin/2 since the last rebuild."""
    h = 0.5 * dt
    lim2 = 0.25 * skin * skin
    far = False
    x, y, th, vx, vy, w = d.x, d.y, d.th, d.vx, d.vy, d.w
    fx, fy, tq, inv_m, inv_I, clump = d.fx, d.fy, d.tq, d.inv_m, d.inv_I, d.clump
    ex, ey, m, x_ref, y_ref = d.ex, d.ey, d.m, d.x_ref, d.y_ref
    for i in range(x.shape[0]):
        if clump[i] >= 0:
            fx[i] = ex[i]
            fy[i] = ey[i]
            tq[i] = 0.0
            continue
        im = inv_m[i]
        vxi = vx[i] + h * fx[i] * im
        vyi = vy[i] + h * fy[i] * im
        wi = w[i] + h * tq[i] * inv_I[i]
        vx[i] = vxi
        vy[i] = vyi
        w[i] = wi
        xi = x[i] + dt * vxi
        yi = y[i] + dt * vyi
        x[i] = xi
        y[i] = yi
        th[i] += dt * wi
        fx[i] = ex[i]
        fy[i] = ey[i] - m[i] * g if im > 0.0 else ey[i]
        tq[i] = 0.0
        dx = xi - x_ref[i]
        dy = yi - y_ref[i]
        if dx * dx + dy * dy > lim2:
            far = True
    for c in range(cl.x.shape[0]):
        cl.vx[c] += h * cl.fx[c] / cl.m[c]
        cl.vy[c] += h * cl.fy[c] / cl.m[c]
        cl.w[c] += h * cl.tq[c] / cl.I[c]
        cl.x[c] += dt * cl.vx[c]
        cl.y[c] += dt * cl.vy[c]
        cl.th[c] += dt * cl.w[c]
        cl.fx[c] = 0.0
        cl.fy[c] = -cl.m[c] * g
        cl.tq[c] = 0.0
    if cl.x.shape[0] > 0 and _place(d, cl, True, lim2):
        far = True
    return far


@numba.njit(cache=True, inline="always")
def _place(d, cl, check, lim2):
    """Put clump members where their clump is, with the rigid-body velocity; if `check`, return
    True when a member is now more than sqrt(lim2) from where it was at the last rebuild."""
    far = False
    # a clump's members are listed together: its cos and sin are taken once per run of members
    # (the same values, so the same numbers)
    c_last = -1
    ct = 1.0
    st = 0.0
    for i in range(d.x.shape[0]):
        c = d.clump[i]
        if c < 0:
            continue
        if c != c_last:
            ct = math.cos(cl.th[c])
            st = math.sin(cl.th[c])
            c_last = c
        ox = ct * d.bx[i] - st * d.by[i]
        oy = st * d.bx[i] + ct * d.by[i]
        xi = cl.x[c] + ox
        yi = cl.y[c] + oy
        d.x[i] = xi
        d.y[i] = yi
        d.vx[i] = cl.vx[c] - cl.w[c] * oy
        d.vy[i] = cl.vy[c] + cl.w[c] * ox
        d.th[i] = cl.th[c]
        d.w[i] = cl.w[c]
        if check:
            dx = xi - d.x_ref[i]
            dy = yi - d.y_ref[i]
            if dx * dx + dy * dy > lim2:
                far = True
    return far


@numba.njit(cache=True)
def place_members(d, cl):
    """Put clump members where their clump is, with the rigid-body velocity."""
    if cl.x.shape[0] == 0:
        return
    _place(d, cl, False, 0.0)


@numba.njit(cache=True)
def zero_forces_add_gravity(d, cl, g):
    """Reset forces to the external loads; gravity g [m/s², positive down] on free disks and
    clumps (not on fixed disks, which move as prescribed)."""
    fx, fy, tq, ex, ey, m, inv_m, clump = d.fx, d.fy, d.tq, d.ex, d.ey, d.m, d.inv_m, d.clump
    for i in range(fx.shape[0]):
        fx[i] = ex[i]
        if clump[i] < 0 and inv_m[i] > 0.0:
            fy[i] = ey[i] - m[i] * g
        else:
            fy[i] = ey[i]
        tq[i] = 0.0
    for c in range(cl.x.shape[0]):
        cl.fx[c] = 0.0
        cl.fy[c] = -cl.m[c] * g
        cl.tq[c] = 0.0


@numba.njit(cache=True, inline="always")
def _local(f, v, alpha):
    if v > 0.0:
        return f - alpha * abs(f)
    if v < 0.0:
        return f + alpha * abs(f)
    return f


@numba.njit(cache=True)
def kick(d, cl, dt, alpha, ledger):
    """Sum member forces onto clumps, apply local damping, second half kick."""
    h = 0.5 * dt
    for i in range(d.x.shape[0]):
        c = d.clump[i]
        if c < 0:
            continue
        cl.fx[c] += d.fx[i]
        cl.fy[c] += d.fy[i]
        cl.tq[c] += d.tq[i] + (d.x[i] - cl.x[c]) * d.fy[i] - (d.y[i] - cl.y[c]) * d.fx[i]
    # ledger sums in locals (same order of addition; avoids a store per disk)
    e_external = ledger[E_EXTERNAL]
    e_local = ledger[E_LOCAL]
    a_vx, a_vy, a_w, a_fx, a_fy, a_tq = d.vx, d.vy, d.w, d.fx, d.fy, d.tq
    a_inv_m, a_inv_I, a_ex, a_ey, a_clump = d.inv_m, d.inv_I, d.ex, d.ey, d.clump
    for i in range(a_vx.shape[0]):
        if a_clump[i] >= 0:
            continue
        vx = a_vx[i]
        vy = a_vy[i]
        w = a_w[i]
        fx = a_fx[i]
        fy = a_fy[i]
        tq = a_tq[i]
        inv_m = a_inv_m[i]
        if inv_m == 0.0:
            # a prescribed-motion disk does work -F·v on the system; external loads do F_ext·v
            e_external -= (fx * vx + fy * vy + tq * w) * dt
            continue
        e_external += (a_ex[i] * vx + a_ey[i] * vy) * dt
        if alpha > 0.0:
            fxd = _local(fx, vx, alpha)
            fyd = _local(fy, vy, alpha)
            tqd = _local(tq, w, alpha)
            e_local += ((fx - fxd) * vx + (fy - fyd) * vy + (tq - tqd) * w) * dt
            fx = fxd
            fy = fyd
            tq = tqd
            a_fx[i] = fx
            a_fy[i] = fy
            a_tq[i] = tq
        a_vx[i] = vx + h * fx * inv_m
        a_vy[i] = vy + h * fy * inv_m
        a_w[i] = w + h * tq * a_inv_I[i]
    ledger[E_EXTERNAL] = e_external
    ledger[E_LOCAL] = e_local
    for c in range(cl.x.shape[0]):
        if alpha > 0.0:
            fx = _local(cl.fx[c], cl.vx[c], alpha)
            fy = _local(cl.fy[c], cl.vy[c], alpha)
            tq = _local(cl.tq[c], cl.w[c], alpha)
            ledger[E_LOCAL] += ((cl.fx[c] - fx) * cl.vx[c] + (cl.fy[c] - fy) * cl.vy[c] + (cl.tq[c] - tq) * cl.w[c]) * dt
            cl.fx[c] = fx
            cl.fy[c] = fy
            cl.tq[c] = tq
        cl.vx[c] += h * cl.fx[c] / cl.m[c]
        cl.vy[c] += h * cl.fy[c] / cl.m[c]
        cl.w[c] += h * cl.tq[c] / cl.I[c]
    place_members(d, cl)


@numba.njit(cache=True)
def kick_drift_reset(d, cl, dt, alpha, g, skin, ledger):
    """`kick` of this step followed by `drift_reset` of the next, in one pass over the free disks
    (one sweep of memory instead of two). The arithmetic is that of the two kernels in turn
    (full-step velocity, then the next half kick from it), so the numbers are the same; the
    ledger terms are added in the same order. Clump members' forces are summed onto their clump
    in the same pass, and the members are placed and tested for travel in one more (instead of
    three passes over every disk). Returns `drift_reset`'s rebuild flag."""
    h = 0.5 * dt
    lim2 = 0.25 * skin * skin
    far = False
    x, y, th, vx, vy, w = d.x, d.y, d.th, d.vx, d.vy, d.w
    fx_, fy_, tq_, inv_m, inv_I, clump = d.fx, d.fy, d.tq, d.inv_m, d.inv_I, d.clump
    ex, ey, m, x_ref, y_ref = d.ex, d.ey, d.m, d.x_ref, d.y_ref
    ncl = cl.x.shape[0]
    cl_x, cl_y, cl_fx, cl_fy, cl_tq = cl.x, cl.y, cl.fx, cl.fy, cl.tq
    e_external = ledger[E_EXTERNAL]
    e_local = ledger[E_LOCAL]
    for i in range(x.shape[0]):
        c = clump[i]
        if c >= 0:
            # a member: its force onto the clump (in index order, as a pass of its own would),
            # about the clump's centre before the clump moves; then reset for the next step
            fxi = fx_[i]
            fyi = fy_[i]
            cl_fx[c] += fxi
            cl_fy[c] += fyi
            cl_tq[c] += tq_[i] + (x[i] - cl_x[c]) * fyi - (y[i] - cl_y[c]) * fxi
            fx_[i] = ex[i]
            fy_[i] = ey[i]
            tq_[i] = 0.0
            continue
        vxi = vx[i]
        vyi = vy[i]
        wi = w[i]
        fx = fx_[i]
        fy = fy_[i]
        tq = tq_[i]
        im = inv_m[i]
        if im == 0.0:
            # kick: a prescribed-motion disk does work -F·v on the system, and keeps its velocity
            e_external -= (fx * vxi + fy * vyi + tq * wi) * dt
        else:
            # kick: external work, local damping, second half kick
            e_external += (ex[i] * vxi + ey[i] * vyi) * dt
            if alpha > 0.0:
                fxd = _local(fx, vxi, alpha)
                fyd = _local(fy, vyi, alpha)
                tqd = _local(tq, wi, alpha)
                e_local += ((fx - fxd) * vxi + (fy - fyd) * vyi + (tq - tqd) * wi) * dt
                fx = fxd
                fy = fyd
                tq = tqd
            vxi = vxi + h * fx * im
            vyi = vyi + h * fy * im
            wi = wi + h * tq * inv_I[i]
        # drift of the next step: first half kick with the same forces, move, reset forces
        vxi = vxi + h * fx * im
        vyi = vyi + h * fy * im
        wi = wi + h * tq * inv_I[i]
        vx[i] = vxi
        vy[i] = vyi
        w[i] = wi
        xi = x[i] + dt * vxi
        yi = y[i] + dt * vyi
        x[i] = xi
        y[i] = yi
        th[i] += dt * wi
        fx_[i] = ex[i]
        fy_[i] = ey[i] - m[i] * g if im > 0.0 else ey[i]
        tq_[i] = 0.0
        dx = xi - x_ref[i]
        dy = yi - y_ref[i]
        if dx * dx + dy * dy > lim2:
            far = True
    ledger[E_EXTERNAL] = e_external
    ledger[E_LOCAL] = e_local
    if ncl > 0:
        for c in range(ncl):
            if alpha > 0.0:
                fx = _local(cl.fx[c], cl.vx[c], alpha)
                fy = _local(cl.fy[c], cl.vy[c], alpha)
                tq = _local(cl.tq[c], cl.w[c], alpha)
                ledger[E_LOCAL] += ((cl.fx[c] - fx) * cl.vx[c] + (cl.fy[c] - fy) * cl.vy[c]
                                    + (cl.tq[c] - tq) * cl.w[c]) * dt
                cl.fx[c] = fx
                cl.fy[c] = fy
                cl.tq[c] = tq
            cl.vx[c] += h * cl.fx[c] / cl.m[c]
            cl.vy[c] += h * cl.fy[c] / cl.m[c]
            cl.w[c] += h * cl.tq[c] / cl.I[c]
            cl.vx[c] += h * cl.fx[c] / cl.m[c]
            cl.vy[c] += h * cl.fy[c] / cl.m[c]
            cl.w[c] += h * cl.tq[c] / cl.I[c]
            cl.x[c] += dt * cl.vx[c]
            cl.y[c] += dt * cl.vy[c]
            cl.th[c] += dt * cl.w[c]
            cl.fx[c] = 0.0
            cl.fy[c] = -cl.m[c] * g
            cl.tq[c] = 0.0
        if _place(d, cl, True, lim2):
            far = True
    return far
