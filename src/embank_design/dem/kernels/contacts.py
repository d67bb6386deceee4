"""Linear contact law with Coulomb friction and viscous damping, disk–disk and disk–wall.

Notes
-----
Cundall & Strack (1979): normal force Fn = kn·δ (δ overlap, no tension), incremental shear
force Fs ← Fs − ks·v_t·dt capped at |Fs| ≤ mu·Fn. Viscous dashpots act in parallel:
c = 2·beta·sqrt(m_eff·k) (damping ratio form, PFC) + gamma·m_eff (rate form, LAMMPS
`gran/hooke/history`); one of the two is normally zero. In 2D the tangent t = (−n_y, n_x)
turns with the normal, so the shear history is a scalar along t.

Sign convention: n points from i to j; `fn` pushes j along +n; `ft` acts on j along +t; i gets
the opposite force; both torques are −r·ft.

References
----------
Cundall, P. A., Strack, O. D. L. (1979). A discrete numerical model for granular assemblies.
Géotechnique 29(1), 47–65. doi:10.1680/geot.1979.29.1.47
"""

import math

import numba

from embank_design.dem.state import E_CONTACT_LOSS, E_FRICTION, E_VISCOUS


@numba.njit(cache=True, inline="always")
def _damping(beta, gamma, m_eff, k):
    if beta == 0.0:  # rate form only: skip the square root (2·0·sqrt(·) + x is exactly x)
        return gamma * m_eff
    return 2.0 * beta * math.sqrt(m_eff * k) + gamma * m_eff


@numba.njit(cache=True, error_model="numpy")
def pair_constants(d, nb, mats):
    """Fill the constants of every listed pair: dashpot coefficients cn, ct [kg/s per m]
    (nb.cn, nb.ct) and the rolling spring's R* = ri·rj/(ri + rj) [m] and k_r = ks·R*² [N·m/m]
    (nb.rstar, nb.kr; kernels/rolling.py).

    They depend on the pair's radii, masses and materials only, which no kernel changes, so
    `disk_contacts` and `rolling_resistance` read them instead of taking two square roots and
    two divisions per pair and step; the same expressions on the same values, so the same
    numbers. Call after every neighbour rebuild and whenever masses or materials may have
    changed: `run_chunk` calls it at the start of every chunk and after each rebuild,
    `compute_forces` before the forces."""
    inv_m, mat, r = d.inv_m, d.mat, d.r
    nb_j, nb_n, nb_cn, nb_ct, nb_rstar, nb_kr = nb.j, nb.n, nb.cn, nb.ct, nb.rstar, nb.kr
    t_kn, t_ks = mats.kn, mats.ks
    t_bn, t_bt, t_gn, t_gt = mats.beta_n, mats.beta_t, mats.gamma_n, mats.gamma_t
    for i in range(inv_m.shape[0]):
        ai = numba.uint32(mat[i])
        inv_mi = inv_m[i]
        ri = r[i]
        for k in range(nb_n[i]):
            j = numba.uint32(nb_j[i, k])
            aj = numba.uint32(mat[j])
            m_eff = 1.0 / (inv_mi + inv_m[j])
            nb_cn[i, k] = _damping(t_bn[ai, aj], t_gn[ai, aj], m_eff, t_kn[ai, aj])
            nb_ct[i, k] = _damping(t_bt[ai, aj], t_gt[ai, aj], m_eff, t_ks[ai, aj])
            rstar = ri * r[j] / (ri + r[j])
            nb_rstar[i, k] = rstar
            nb_kr[i, k] = t_ks[ai, aj] * rstar * rstar


# Speed notes (all results bitwise as the plain form): arrays are taken out of the NamedTuples
# once (an attribute read inside the loop costs a reference-count call in some branches);
# indices read from arrays are cast to unsigned so numba drops the negative-index wraparound;
# error_model="numpy" drops the ZeroDivisionError checks (no divisor here is zero in a valid
# state); values of disk i and the ledger sums live in locals (numba cannot prove that arrays
# do not alias, so it would reload them after every store). The force on i is accumulated in
# the same order as before: in this loop only pairs (i, j > i) touch it.
@numba.njit(cache=True, error_model="numpy")
def disk_contacts(d, nb, mats, bonds, dt, ledger):
    """Add disk–disk contact forces for every listed pair not held by an intact contact bond."""
    x, y, r, mat, vx, vy, w = d.x, d.y, d.r, d.mat, d.vx, d.vy, d.w
    fx_, fy_, tq_ = d.fx, d.fy, d.tq
    nb_j, nb_n, nb_bond, nb_fs, nb_cn, nb_ct = nb.j, nb.n, nb.bond, nb.fs, nb.cn, nb.ct
    broken = bonds.broken
    has_bonds = broken.shape[0] > 0
    t_kn, t_ks, t_mu = mats.kn, mats.ks, mats.mu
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
            cn = nb_cn[i, k]
            ct = nb_ct[i, k]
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


@numba.njit(cache=True, inline="always")
def _closest_on_segment(px, py, x0, y0, x1, y1):
    ex = x1 - x0
    ey = y1 - y0
    L2 = ex * ex + ey * ey
    s = 0.0
    if L2 > 0.0:
        s = ((px - x0) * ex + (py - y0) * ey) / L2
        s = min(1.0, max(0.0, s))
    return x0 + s * ex, y0 + s * ey


@numba.njit(cache=True, error_model="numpy")
def wall_contacts(d, walls, nb, mats, dt, ledger):
    """Add disk–wall contact forces (walls are fixed, infinitely massive line segments) for the
    disks listed near each wall at the last rebuild (kernels/neighbours.py, `build_wall_list`)."""
    x, y, r, mat, vx, vy, w_, m, inv_m = d.x, d.y, d.r, d.mat, d.vx, d.vy, d.w, d.m, d.inv_m
    fx_, fy_, tq_ = d.fx, d.fy, d.tq
    wall_fs, wall_i, wall_start = nb.wall_fs, nb.wall_i, nb.wall_start
    wx0, wy0, wx1, wy1, wmat, wactive, wfx, wfy = (walls.x0, walls.y0, walls.x1, walls.y1, walls.mat,
                                                   walls.active, walls.fx, walls.fy)
    t_kn, t_ks, t_mu = mats.kn, mats.ks, mats.mu
    t_bn, t_bt, t_gn, t_gt = mats.beta_n, mats.beta_t, mats.gamma_n, mats.gamma_t
    nw = wx0.shape[0]
    for w in range(nw):
        wfx[w] = 0.0
        wfy[w] = 0.0
    e_friction = ledger[E_FRICTION]
    e_viscous = ledger[E_VISCOUS]
    e_loss = ledger[E_CONTACT_LOSS]
    # Walls outside, their listed disks (ascending) inside: the wall's line is set up once, a
    # disk receives its wall forces in wall order and the ledger sums run in the same order as
    # over all disks (an unlisted disk has no contact and no shear history), so the numbers are
    # those of a loop over every disk.
    for w in range(nw):
        if wactive[w] == 0:
            continue
        x0 = wx0[w]
        y0 = wy0[w]
        ex = wx1[w] - x0
        ey = wy1[w] - y0
        # Quick rejection: the segment is no nearer than its line, whose distance is
        # |cross|/L. The 1e-6 margin leaves near-touching cases to the exact test below.
        reject = 1.000001 * (ex * ex + ey * ey)
        aw = numba.uint32(wmat[w])
        for s in range(wall_start[w], wall_start[w + 1]):
            i = numba.uint32(wall_i[s])
            if inv_m[i] == 0.0:
                continue
            ri = r[i]
            xi = x[i]
            yi = y[i]
            cross = (xi - x0) * ey - (yi - y0) * ex
            if cross * cross > reject * ri * ri:
                ai = numba.uint32(mat[i])
                fs_old = wall_fs[i, w]
                if fs_old != 0.0:
                    e_loss += 0.5 * fs_old * fs_old / t_ks[aw, ai]
                    wall_fs[i, w] = 0.0
                continue
            ai = numba.uint32(mat[i])
            cx, cy = _closest_on_segment(xi, yi, x0, y0, wx1[w], wy1[w])
            dx = xi - cx
            dy = yi - cy
            dist2 = dx * dx + dy * dy
            if dist2 >= ri * ri or dist2 == 0.0:
                fs_old = wall_fs[i, w]
                if fs_old != 0.0:
                    e_loss += 0.5 * fs_old * fs_old / t_ks[aw, ai]
                    wall_fs[i, w] = 0.0
                continue
            dist = math.sqrt(dist2)
            nx = dx / dist
            ny = dy / dist
            overlap = ri - dist
            kn = t_kn[aw, ai]
            ks = t_ks[aw, ai]
            vn = vx[i] * nx + vy[i] * ny
            vt = -vx[i] * ny + vy[i] * nx - ri * w_[i]
            m_eff = m[i]
            cn = _damping(t_bn[aw, ai], t_gn[aw, ai], m_eff, kn)
            ct = _damping(t_bt[aw, ai], t_gt[aw, ai], m_eff, ks)
            fn_el = kn * overlap
            fs = wall_fs[i, w] - ks * vt * dt
            cap = t_mu[aw, ai] * fn_el
            afs = abs(fs)
            if afs > cap:
                e_friction += cap * (afs - cap) / ks
                fs = cap if fs > 0.0 else -cap
            wall_fs[i, w] = fs
            fn = fn_el - cn * vn
            ft = fs - ct * vt
            e_viscous += (cn * vn * vn + ct * vt * vt) * dt
            fx = fn * nx - ft * ny
            fy = fn * ny + ft * nx
            fx_[i] += fx
            fy_[i] += fy
            tq_[i] -= ri * ft
            wfx[w] -= fx
            wfy[w] -= fy
    ledger[E_FRICTION] = e_friction
    ledger[E_VISCOUS] = e_viscous
    ledger[E_CONTACT_LOSS] = e_loss
