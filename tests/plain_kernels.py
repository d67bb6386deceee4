"""Plain forms of the kernels. Those of the hoisted kernels are the code of dem/kernels before its
speed-only edits, verbatim but for the names (wall_contacts without its wall list):
tests/physics/test_kernel_plain_forms.py checks that the fast kernels give bitwise the same
numbers (kernel_cache.SAME_NUMBERS_AS relies on it). Those of the kernels never hoisted (side
shear, the energies) are written from the law, and agree bit for bit where the arithmetic is the
same, to round-off where it is not (each says which)."""

import math

import numba
import numpy as np

from embank_design.dem.state import (BOND_CONTACT, E_BOND_BREAK, E_CONTACT_LOSS, E_EXTERNAL, E_FRICTION, E_LOCAL,
                                     E_SIDE_SHEAR, E_VISCOUS)


# the helpers the plain forms call, copied here: imported from the code under test, an edit of
# them would change both sides of the comparison at once
@numba.njit
def _damping(beta, gamma, m_eff, k):
    if beta == 0.0:  # rate form only: skip the square root (2·0·sqrt(·) + x is exactly x)
        return gamma * m_eff
    return 2.0 * beta * math.sqrt(m_eff * k) + gamma * m_eff


@numba.njit
def carry_history(nb, roll):
    """After a neighbour rebuild, move rolling moments to the pairs' new slots."""
    n = nb.n.shape[0]
    for i in range(n):
        for k in range(roll.n_seen[i]):
            roll.mr_old[i, k] = roll.mr[i, k]
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            v = 0.0
            for ko in range(roll.n_seen[i]):
                if roll.j_seen[i, ko] == j:
                    v = roll.mr_old[i, ko]
                    break
            roll.mr[i, k] = v
            roll.j_seen[i, k] = j
        roll.n_seen[i] = nb.n[i]
    roll.seen[0] = nb.info[0]


@numba.njit
def rolling_resistance_plain(d, nb, mats, bonds, roll, dt, ledger):
    """Add rolling-resistance torques for touching, unbonded pairs with mu_r > 0."""
    if roll.seen[0] != nb.info[0]:
        carry_history(nb, roll)
    for i in range(d.x.shape[0]):
        ai = d.mat[i]
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            aj = d.mat[j]
            mur = mats.mu_r[ai, aj]
            if mur == 0.0:
                continue
            b = nb.bond[i, k]
            if b >= 0 and bonds.broken[b] == 0:
                continue  # an intact contact bond already locks the pair
            dx = d.x[j] - d.x[i]
            dy = d.y[j] - d.y[i]
            rs = d.r[i] + d.r[j]
            dist2 = dx * dx + dy * dy
            rstar = d.r[i] * d.r[j] / rs
            kr = mats.ks[ai, aj] * rstar * rstar
            if dist2 >= rs * rs:
                mo = roll.mr[i, k]
                if mo != 0.0:
                    ledger[E_CONTACT_LOSS] += 0.5 * mo * mo / kr
                    roll.mr[i, k] = 0.0
                continue
            fn = mats.kn[ai, aj] * (rs - math.sqrt(dist2))
            m = roll.mr[i, k] - kr * (d.w[i] - d.w[j]) * dt
            cap = mur * rstar * fn
            am = abs(m)
            if am > cap:
                ledger[E_FRICTION] += cap * (am - cap) / kr
                m = cap if m > 0.0 else -cap
            roll.mr[i, k] = m
            d.tq[i] += m
            d.tq[j] -= m


@numba.njit
def bond_forces_plain(d, bonds, mats, dt, ledger):
    """Add the forces of intact bonds; break those past their strength. Returns bonds broken."""
    nbroken = 0
    for b in range(bonds.i.shape[0]):
        if bonds.broken[b] != 0:
            continue
        i = bonds.i[b]
        j = bonds.j[b]
        dx = d.x[j] - d.x[i]
        dy = d.y[j] - d.y[i]
        dist = math.sqrt(dx * dx + dy * dy)
        if dist == 0.0:
            continue
        nx = dx / dist
        ny = dy / dist
        rvx = d.vx[j] - d.vx[i]
        rvy = d.vy[j] - d.vy[i]
        vn = rvx * nx + rvy * ny
        vt = -rvx * ny + rvy * nx - d.r[i] * d.w[i] - d.r[j] * d.w[j]
        inv = d.inv_m[i] + d.inv_m[j]
        m_eff = 1.0 / inv if inv > 0.0 else 0.0
        ai = d.mat[i]
        aj = d.mat[j]
        if bonds.kind[b] == BOND_CONTACT:
            kn = bonds.kn[b]
            ks = bonds.ks[b]
            fn = kn * (dist - bonds.d0[b])
            fs = bonds.fs[b] - ks * vt * dt
            mom = 0.0
            area = 1.0
            inertia = 1.0
            compression = -fn if fn < 0.0 else 0.0
            broken = fn >= bonds.sn[b] or abs(fs) >= bonds.ss[b] + mats.mu[ai, aj] * compression
            e_el = 0.5 * fn * fn / kn + 0.5 * fs * fs / ks
            if broken:
                # what an overlapping contact goes on storing is not released by the rupture
                ov = d.r[i] + d.r[j] - dist
                if ov > 0.0:
                    e_el -= min(0.5 * mats.kn[ai, aj] * ov * ov, 0.5 * fn * fn / kn)
        else:
            rad = bonds.rad[b]
            area = 2.0 * rad
            inertia = 2.0 * rad * rad * rad / 3.0
            kn = bonds.kn[b] * area
            ks = bonds.ks[b] * area
            fn = kn * (dist - bonds.d0[b])
            fs = bonds.fs[b] - ks * vt * dt
            km = bonds.kn[b] * inertia * bonds.mscale[b]
            mom = bonds.mom[b] - km * (d.w[j] - d.w[i]) * dt
            sigma = fn / area + abs(mom) * rad / inertia
            tau = abs(fs) / area
            broken = sigma >= bonds.sn[b] or tau >= bonds.ss[b]
            e_el = 0.5 * fn * fn / kn + 0.5 * fs * fs / ks + (0.5 * mom * mom / km if km > 0.0 else 0.0)
        if broken:
            bonds.broken[b] = 1
            bonds.fn[b] = 0.0
            bonds.fs[b] = 0.0
            bonds.mom[b] = 0.0
            ledger[E_BOND_BREAK] += e_el
            nbroken += 1
            continue
        bonds.fn[b] = fn
        bonds.fs[b] = fs
        bonds.mom[b] = mom
        beta = mats.beta_n[ai, aj]
        cn = 2.0 * beta * math.sqrt(m_eff * kn)
        ct = 2.0 * mats.beta_t[ai, aj] * math.sqrt(m_eff * ks)
        ledger[E_VISCOUS] += (cn * vn * vn + ct * vt * vt) * dt
        fnt = -fn - cn * vn      # force on j along n (tension pulls j back)
        ftt = fs - ct * vt
        fx = fnt * nx - ftt * ny
        fy = fnt * ny + ftt * nx
        d.fx[j] += fx
        d.fy[j] += fy
        d.fx[i] -= fx
        d.fy[i] -= fy
        d.tq[i] += -d.r[i] * ftt - mom
        d.tq[j] += -d.r[j] * ftt + mom
    return nbroken


@numba.njit(error_model="numpy")
def disk_contacts_plain(d, nb, mats, bonds, dt, ledger):
    """Add disk–disk contact forces for every listed pair not held by an intact contact bond."""
    x, y, r, mat, vx, vy, w, inv_m = d.x, d.y, d.r, d.mat, d.vx, d.vy, d.w, d.inv_m
    fx_, fy_, tq_ = d.fx, d.fy, d.tq
    nb_j, nb_n, nb_bond, nb_fs = nb.j, nb.n, nb.bond, nb.fs
    broken = bonds.broken
    has_bonds = broken.shape[0] > 0
    t_kn, t_ks, t_mu = mats.kn, mats.ks, mats.mu
    t_bn, t_bt, t_gn, t_gt = mats.beta_n, mats.beta_t, mats.gamma_n, mats.gamma_t
    e_friction = ledger[E_FRICTION]
    e_viscous = ledger[E_VISCOUS]
    e_loss = ledger[E_CONTACT_LOSS]
    for i in range(x.shape[0]):
        ni = nb_n[i]
        if ni == 0:
            continue
        xi = x[i]
        yi = y[i]
        ri = r[i]
        ai = numba.uint32(mat[i])
        vxi = vx[i]
        vyi = vy[i]
        rwi = ri * w[i]
        inv_mi = inv_m[i]
        fxi = fx_[i]
        fyi = fy_[i]
        tqi = tq_[i]
        for k in range(ni):
            j = numba.uint32(nb_j[i, k])
            if has_bonds:
                b = nb_bond[i, k]
                if b >= 0 and broken[numba.uint32(b)] == 0:
                    continue
            dx = x[j] - xi
            dy = y[j] - yi
            dist2 = dx * dx + dy * dy
            rj = r[j]
            rs = ri + rj
            aj = numba.uint32(mat[j])
            if dist2 >= rs * rs:
                fs_old = nb_fs[i, k]
                if fs_old != 0.0:
                    e_loss += 0.5 * fs_old * fs_old / t_ks[ai, aj]
                    nb_fs[i, k] = 0.0
                continue
            dist = math.sqrt(dist2)
            nx = dx / dist
            ny = dy / dist
            overlap = rs - dist
            kn = t_kn[ai, aj]
            ks = t_ks[ai, aj]
            rvx = vx[j] - vxi
            rvy = vy[j] - vyi
            vn = rvx * nx + rvy * ny
            vt = -rvx * ny + rvy * nx - rwi - rj * w[j]
            m_eff = 1.0 / (inv_mi + inv_m[j])
            cn = _damping(t_bn[ai, aj], t_gn[ai, aj], m_eff, kn)
            ct = _damping(t_bt[ai, aj], t_gt[ai, aj], m_eff, ks)
            fn_el = kn * overlap
            fs = nb_fs[i, k] - ks * vt * dt
            cap = t_mu[ai, aj] * fn_el
            afs = abs(fs)
            if afs > cap:
                e_friction += cap * (afs - cap) / ks
                fs = cap if fs > 0.0 else -cap
            nb_fs[i, k] = fs
            fn = fn_el - cn * vn
            ft = fs - ct * vt
            e_viscous += (cn * vn * vn + ct * vt * vt) * dt
            fx = fn * nx - ft * ny
            fy = fn * ny + ft * nx
            fx_[j] += fx
            fy_[j] += fy
            fxi -= fx
            fyi -= fy
            tqi -= ri * ft
            tq_[j] -= rj * ft
        fx_[i] = fxi
        fy_[i] = fyi
        tq_[i] = tqi
    ledger[E_FRICTION] = e_friction
    ledger[E_VISCOUS] = e_viscous
    ledger[E_CONTACT_LOSS] = e_loss


# dem/kernels/neighbours.py build, before session 7's hoisting
@numba.njit
def build_plain(d, nb, bonds, skin):
    """Rebuild the half list. Returns 0, or 1 if a disk had more than K partners (grow K)."""
    n = d.x.shape[0]
    kmax = nb.j.shape[1]
    if n == 0:
        return 0
    # keep the old list for history transfer
    for i in range(n):
        nb.n_old[i] = nb.n[i]
        for k in range(nb.n[i]):
            nb.j_old[i, k] = nb.j[i, k]
            nb.fs_old[i, k] = nb.fs[i, k]
    # grid over the current bounding box
    rmax = 0.0
    xmin = d.x[0]
    xmax = d.x[0]
    ymin = d.y[0]
    ymax = d.y[0]
    for i in range(n):
        if d.r[i] > rmax:
            rmax = d.r[i]
        xmin = min(xmin, d.x[i])
        xmax = max(xmax, d.x[i])
        ymin = min(ymin, d.y[i])
        ymax = max(ymax, d.y[i])
    cell = 2.0 * rmax + skin
    ncell_max = nb.cell_fill.shape[0]
    nx = int((xmax - xmin) / cell) + 1
    ny = int((ymax - ymin) / cell) + 1
    while nx * ny > ncell_max:  # a disk far away: coarsen rather than allocate
        cell *= 1.5
        nx = int((xmax - xmin) / cell) + 1
        ny = int((ymax - ymin) / cell) + 1
    ncell = nx * ny
    nb.info[2] = nx
    nb.info[3] = ny
    # counting sort of disks by cell
    for c in range(ncell + 1):
        nb.cell_start[c] = 0
    for i in range(n):
        cx = int((d.x[i] - xmin) / cell)
        cy = int((d.y[i] - ymin) / cell)
        c = cy * nx + cx
        nb.cell_of[i] = c
        nb.cell_start[c + 1] += 1
    for c in range(ncell):
        nb.cell_start[c + 1] += nb.cell_start[c]
        nb.cell_fill[c] = nb.cell_start[c]
    for i in range(n):
        c = nb.cell_of[i]
        nb.order[nb.cell_fill[c]] = i
        nb.cell_fill[c] += 1
    # half list over the 3x3 block of cells
    overflow = 0
    for i in range(n):
        nb.n[i] = 0
    for i in range(n):
        c = nb.cell_of[i]
        cx = c % nx
        cy = c // nx
        ci = d.clump[i]
        for oy in range(-1, 2):
            yy = cy + oy
            if yy < 0 or yy >= ny:
                continue
            for ox in range(-1, 2):
                xx = cx + ox
                if xx < 0 or xx >= nx:
                    continue
                cc = yy * nx + xx
                for s in range(nb.cell_start[cc], nb.cell_start[cc + 1]):
                    j = nb.order[s]
                    if j <= i:
                        continue
                    if ci >= 0 and d.clump[j] == ci:
                        continue
                    if d.inv_m[i] == 0.0 and d.inv_m[j] == 0.0 and ci < 0 and d.clump[j] < 0:
                        continue  # two fixed disks never interact
                    dx = d.x[j] - d.x[i]
                    dy = d.y[j] - d.y[i]
                    cut = d.r[i] + d.r[j] + skin
                    if dx * dx + dy * dy < cut * cut:
                        k = nb.n[i]
                        if k >= kmax:
                            overflow = 1
                            continue
                        nb.j[i, k] = j
                        # carry shear history
                        fs = 0.0
                        for ko in range(nb.n_old[i]):
                            if nb.j_old[i, ko] == j:
                                fs = nb.fs_old[i, ko]
                                break
                        nb.fs[i, k] = fs
                        # contact bond on this pair?
                        bid = -1
                        for kb in range(nb.disk_bonds.shape[1]):
                            b = nb.disk_bonds[i, kb]
                            if b < 0:
                                break
                            if (bonds.i[b] == i and bonds.j[b] == j) or (bonds.i[b] == j and bonds.j[b] == i):
                                bid = b
                                break
                        nb.bond[i, k] = bid
                        nb.n[i] = k + 1
    for i in range(n):
        d.x_ref[i] = d.x[i]
        d.y_ref[i] = d.y[i]
    nb.info[0] += 1
    nb.info[1] = overflow
    return overflow


# dem/kernels/integrate.py kick_drift_reset and place_members (with _local), before session 7's
# merged passes and the per-clump cos/sin
@numba.njit(inline="always")
def _local_plain(f, v, alpha):
    if v > 0.0:
        return f - alpha * abs(f)
    if v < 0.0:
        return f + alpha * abs(f)
    return f


@numba.njit
def place_members_plain(d, cl):
    """Put clump members where their clump is, with the rigid-body velocity."""
    if cl.x.shape[0] == 0:
        return
    for i in range(d.x.shape[0]):
        c = d.clump[i]
        if c < 0:
            continue
        ct = math.cos(cl.th[c])
        st = math.sin(cl.th[c])
        ox = ct * d.bx[i] - st * d.by[i]
        oy = st * d.bx[i] + ct * d.by[i]
        d.x[i] = cl.x[c] + ox
        d.y[i] = cl.y[c] + oy
        d.vx[i] = cl.vx[c] - cl.w[c] * oy
        d.vy[i] = cl.vy[c] + cl.w[c] * ox
        d.th[i] = cl.th[c]
        d.w[i] = cl.w[c]


@numba.njit
def kick_drift_reset_plain(d, cl, dt, alpha, g, skin, ledger):
    """`kick` of this step followed by `drift_reset` of the next, in one pass over the free disks
    (one sweep of memory instead of two). The arithmetic is that of the two kernels in turn
    (full-step velocity, then the next half kick from it), so the numbers are the same; the
    ledger terms are added in the same order. Returns `drift_reset`'s rebuild flag."""
    h = 0.5 * dt
    lim2 = 0.25 * skin * skin
    far = False
    x, y, th, vx, vy, w = d.x, d.y, d.th, d.vx, d.vy, d.w
    fx_, fy_, tq_, inv_m, inv_I, clump = d.fx, d.fy, d.tq, d.inv_m, d.inv_I, d.clump
    ex, ey, m, x_ref, y_ref = d.ex, d.ey, d.m, d.x_ref, d.y_ref
    ncl = cl.x.shape[0]
    if ncl > 0:
        for i in range(x.shape[0]):
            c = clump[i]
            if c < 0:
                continue
            cl.fx[c] += fx_[i]
            cl.fy[c] += fy_[i]
            cl.tq[c] += tq_[i] + (x[i] - cl.x[c]) * fy_[i] - (y[i] - cl.y[c]) * fx_[i]
    e_external = ledger[E_EXTERNAL]
    e_local = ledger[E_LOCAL]
    for i in range(x.shape[0]):
        if clump[i] >= 0:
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
                fxd = _local_plain(fx, vxi, alpha)
                fyd = _local_plain(fy, vyi, alpha)
                tqd = _local_plain(tq, wi, alpha)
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
                fx = _local_plain(cl.fx[c], cl.vx[c], alpha)
                fy = _local_plain(cl.fy[c], cl.vy[c], alpha)
                tq = _local_plain(cl.tq[c], cl.w[c], alpha)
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
        place_members_plain(d, cl)
        if not far:
            for i in range(x.shape[0]):
                if clump[i] >= 0:
                    dx = x[i] - x_ref[i]
                    dy = y[i] - y_ref[i]
                    if dx * dx + dy * dy > lim2:
                        far = True
                        break
    return far


# dem/kernels/contacts.py wall_contacts as first written (commit 4071b0e), walls outer: every
# disk against every active wall, no wall list and no quick rejection. The walls-outer order is
# the kernel's since 885ad66 (the ledger sums run wall by wall); a disk still gets its wall forces
# in wall order and a wall its reactions in disk order, so every number is the kernel's, bit for
# bit, if the wall list misses no disk that touches or carries history, and the rejection sends
# no touching disk away.
@numba.njit
def wall_contacts_plain(d, walls, nb, mats, dt, ledger):
    """Add disk–wall contact forces (walls are fixed, infinitely massive line segments)."""
    n = d.x.shape[0]
    nw = walls.x0.shape[0]
    for w in range(nw):
        walls.fx[w] = 0.0
        walls.fy[w] = 0.0
    for w in range(nw):
        if walls.active[w] == 0:
            continue
        aw = walls.mat[w]
        x0 = walls.x0[w]
        y0 = walls.y0[w]
        ex = walls.x1[w] - x0
        ey = walls.y1[w] - y0
        L2 = ex * ex + ey * ey
        for i in range(n):
            if d.inv_m[i] == 0.0:
                continue  # a held disk feels no wall
            ri = d.r[i]
            ai = d.mat[i]
            # the point of the segment nearest the disk's centre
            s = 0.0
            if L2 > 0.0:
                s = ((d.x[i] - x0) * ex + (d.y[i] - y0) * ey) / L2
                s = min(1.0, max(0.0, s))
            dx = d.x[i] - (x0 + s * ex)
            dy = d.y[i] - (y0 + s * ey)
            dist2 = dx * dx + dy * dy
            if dist2 >= ri * ri or dist2 == 0.0:
                fs_old = nb.wall_fs[i, w]
                if fs_old != 0.0:   # the contact opened: its shear spring's energy is released
                    ledger[E_CONTACT_LOSS] += 0.5 * fs_old * fs_old / mats.ks[aw, ai]
                    nb.wall_fs[i, w] = 0.0
                continue
            dist = math.sqrt(dist2)
            nx = dx / dist
            ny = dy / dist
            overlap = ri - dist
            kn = mats.kn[aw, ai]
            ks = mats.ks[aw, ai]
            vn = d.vx[i] * nx + d.vy[i] * ny
            vt = -d.vx[i] * ny + d.vy[i] * nx - ri * d.w[i]
            m_eff = d.m[i]
            cn = _damping(mats.beta_n[aw, ai], mats.gamma_n[aw, ai], m_eff, kn)
            ct = _damping(mats.beta_t[aw, ai], mats.gamma_t[aw, ai], m_eff, ks)
            fn_el = kn * overlap
            fs = nb.wall_fs[i, w] - ks * vt * dt
            cap = mats.mu[aw, ai] * fn_el
            afs = abs(fs)
            if afs > cap:
                ledger[E_FRICTION] += cap * (afs - cap) / ks
                fs = cap if fs > 0.0 else -cap
            nb.wall_fs[i, w] = fs
            fn = fn_el - cn * vn
            ft = fs - ct * vt
            ledger[E_VISCOUS] += (cn * vn * vn + ct * vt * vt) * dt
            fx = fn * nx - ft * ny
            fy = fn * ny + ft * nx
            d.fx[i] += fx
            d.fy[i] += fy
            d.tq[i] -= ri * ft
            walls.fx[w] -= fx
            walls.fy[w] -= fy


# Side shear written from the law (kernels/side_shear.py Notes), not copied: the spring holds
# F = −k·u with u = x − a; past the cap the anchor follows the disk until the spring holds F_max,
# and the slip (how far the anchor moved, |u| − F_max/k) dissipates F_max × slip. The kernel
# scales the force instead; the two agree to round-off, not bit for bit.
@numba.njit
def side_shear_plain(d, side, ledger):
    """Add the side-shear drag of every disk with k > 0; book plastic slip in the ledger."""
    for i in range(side.k.shape[0]):
        k = side.k[i]
        if k <= 0.0:
            continue
        ux = d.x[i] - side.ax[i]
        uy = d.y[i] - side.ay[i]
        u = math.sqrt(ux * ux + uy * uy)
        fm = side.fmax[i]
        if k * u > fm:
            u_el = fm / k                       # the spring's stretch at the cap
            ledger[E_SIDE_SHEAR] += fm * (u - u_el)
            side.ax[i] = d.x[i] - ux * (u_el / u)
            side.ay[i] = d.y[i] - uy * (u_el / u)
            ux = d.x[i] - side.ax[i]
            uy = d.y[i] - side.ay[i]
        d.fx[i] += -k * ux
        d.fy[i] += -k * uy


@numba.njit
def side_shear_elastic_energy_plain(d, side):
    """Elastic energy in the side springs, ½·k·|x − a|² over the disks with k > 0 [J/m]."""
    e = 0.0
    for i in range(side.k.shape[0]):
        if side.k[i] > 0.0:
            ux = d.x[i] - side.ax[i]
            uy = d.y[i] - side.ay[i]
            e += 0.5 * side.k[i] * (ux * ux + uy * uy)
    return e


@numba.njit
def rolling_elastic_energy_plain(d, nb, mats, roll):
    """½·M_r²/k_r over every listed pair, k_r = ks·R*², R* = ri·rj/(ri + rj) [J/m]. The moments
    must be those of the list's slots (carried after the last rebuild)."""
    e = 0.0
    for i in range(d.x.shape[0]):
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            rstar = d.r[i] * d.r[j] / (d.r[i] + d.r[j])
            kr = mats.ks[d.mat[i], d.mat[j]] * rstar * rstar
            e += 0.5 * roll.mr[i, k] * roll.mr[i, k] / kr
    return e


@numba.njit
def bond_elastic_energy_plain(d, bonds):
    """Elastic energy of the intact bonds, with the stiffnesses of the bond law
    (bond_forces_plain): ½·Fn²/kn + ½·Fs²/ks (+ ½·M²/km for a parallel bond that bends) [J/m]."""
    e = 0.0
    for b in range(bonds.i.shape[0]):
        if bonds.broken[b] != 0:
            continue
        if bonds.kind[b] == BOND_CONTACT:
            kn = bonds.kn[b]
            ks = bonds.ks[b]
            km = 0.0
        else:
            rad = bonds.rad[b]
            area = 2.0 * rad
            inertia = 2.0 * rad * rad * rad / 3.0
            kn = bonds.kn[b] * area
            ks = bonds.ks[b] * area
            km = bonds.kn[b] * inertia * bonds.mscale[b]
        e += 0.5 * bonds.fn[b] * bonds.fn[b] / kn + 0.5 * bonds.fs[b] * bonds.fs[b] / ks
        if km > 0.0:
            e += 0.5 * bonds.mom[b] * bonds.mom[b] / km
    return e


# The state's energies written from their definitions. Kinetic and gravity terms and the disk
# pairs are the kernel's operations in its order (bit for bit); the wall overlaps are found as
# wall_contacts_plain finds them (nearest point of the segment, a disk centred on the wall has
# no normal and no contact), so that the energy counts exactly the contacts the force kernel
# acts on; the kernel subtracts s·e from x − x0 instead, equal to round-off.
@numba.njit
def state_energies_plain(d, cl, walls, nb, mats, bonds, g):
    """[kinetic translation, kinetic rotation, gravity potential, contact elastic, sum of contact
    normal forces, number of contacts] [J/m, J/m, J/m, J/m, N/m, -]."""
    out = np.zeros(6)
    n = d.x.shape[0]
    for i in range(n):
        if d.clump[i] >= 0 or d.inv_m[i] == 0.0:
            continue  # a member moves with its clump (counted below); a held disk is scenery
        out[0] += 0.5 * d.m[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i])
        out[1] += 0.5 * (1.0 / d.inv_I[i]) * (d.w[i] * d.w[i])
        out[2] += d.m[i] * g * d.y[i]
    for c in range(cl.x.shape[0]):
        out[0] += 0.5 * cl.m[c] * (cl.vx[c] * cl.vx[c] + cl.vy[c] * cl.vy[c])
        out[1] += 0.5 * cl.I[c] * (cl.w[c] * cl.w[c])
        out[2] += cl.m[c] * g * cl.y[c]
    for i in range(n):
        ai = d.mat[i]
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            b = nb.bond[i, k]
            if b >= 0 and bonds.broken[b] == 0:
                continue  # an intact contact bond holds the pair: its energy is the bond's
            dx = d.x[j] - d.x[i]
            dy = d.y[j] - d.y[i]
            rs = d.r[i] + d.r[j]
            dist2 = dx * dx + dy * dy
            if dist2 >= rs * rs:
                continue
            aj = d.mat[j]
            ov = rs - math.sqrt(dist2)
            kn = mats.kn[ai, aj]
            out[3] += 0.5 * kn * ov * ov + 0.5 * nb.fs[i, k] * nb.fs[i, k] / mats.ks[ai, aj]
            out[4] += kn * ov
            out[5] += 1.0
        if d.inv_m[i] == 0.0:
            continue  # a held disk feels no wall
        for w in range(walls.x0.shape[0]):
            if walls.active[w] == 0:
                continue
            x0 = walls.x0[w]
            y0 = walls.y0[w]
            ex = walls.x1[w] - x0
            ey = walls.y1[w] - y0
            L2 = ex * ex + ey * ey
            s = 0.0
            if L2 > 0.0:
                s = min(1.0, max(0.0, ((d.x[i] - x0) * ex + (d.y[i] - y0) * ey) / L2))
            dx = d.x[i] - (x0 + s * ex)
            dy = d.y[i] - (y0 + s * ey)
            dist2 = dx * dx + dy * dy
            if dist2 >= d.r[i] * d.r[i] or dist2 == 0.0:
                continue
            aw = walls.mat[w]
            ov = d.r[i] - math.sqrt(dist2)
            kn = mats.kn[aw, ai]
            out[3] += 0.5 * kn * ov * ov + 0.5 * nb.wall_fs[i, w] * nb.wall_fs[i, w] / mats.ks[aw, ai]
            out[4] += kn * ov
            out[5] += 1.0
    return out
