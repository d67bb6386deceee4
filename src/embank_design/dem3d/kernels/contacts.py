"""Linear spring-dashpot contact with shear history, sphere–sphere and sphere–wall.

Notes
-----
Cundall & Strack (1979), in the form of LAMMPS `pair gran/hooke/history` (the reference
implementation named by DESIGN §3a): with d = x_i − x_j (or sphere centre − contact point for a
wall or a body), r = |d|, overlap δ = R − r,

    normal:      F_n = (kn·δ − m_eff·γn·v_n) d/r        (no tension clamp, as LAMMPS)
    shear disp.: s ← s + v_t,rel·dt, then rotated into the plane ⟂ d
    tangential:  F_t = −(kt·s + m_eff·γt·v_t,rel),  |F_t| ≤ μ·|F_n|

When |F_t| would exceed μ|F_n| the shear displacement is scaled back so that it does
(s ← ratio·(s + m_eff·γt·v/kt) − m_eff·γt·v/kt). The damping rate is either given (γ, LAMMPS form)
or from a damping ratio β: γ = 2β·sqrt(k/m_eff). The history's rotation into the current contact
plane is, by `rot_mode`, the projection of LAMMPS's 2021 version (drops the normal component:
the magnitude shrinks by cos θ for a turn θ of the normal in one step) or projection and
rescaling to the former magnitude (a rigid rotation; the default for embankments).

Ledger: viscous = the dashpots' power × dt while sticking; while sliding, the capped tangential
force's work on the relative motion less the change of the shear spring's energy ½kt|s|² is
friction (the dashpot then belongs to the capped force); a contact that opens with a stored
shear spring releases 0.5·kt·|s|².

References
----------
Cundall, P. A., Strack, O. D. L. (1979). A discrete numerical model for granular assemblies.
Géotechnique 29(1), 47–65. doi:10.1680/geot.1979.29.1.47
LAMMPS pair_gran_hooke_history.cpp, fix_wall_gran.cpp (29 Sep 2021 release).
"""

import math

import numba

from embank_design.dem3d.kernels.rolling import rolling_constants, rolling_moment
from embank_design.dem3d.state import (E_CONTACT_LOSS, E_FRICTION, E_ROLLING, E_VISCOUS,
                                       ROTATE_RESCALE)


@numba.njit(cache=True, inline="always")
def damping_rate(beta, gamma, k, m_eff):
    """The dashpot rate [1/s]: gamma (LAMMPS form) plus the damping-ratio form 2β·sqrt(k/m)."""
    if beta == 0.0:
        return gamma
    return gamma + 2.0 * beta * math.sqrt(k / m_eff)


@numba.njit(cache=True, inline="always")
def hooke_history(dx, dy, dz, rsq, radsum, vrx, vry, vrz, wrx, wry, wrz, m_eff, kn, kt,
                  gn, gt, mu, s1, s2, s3, rot_mode, upd, dt):
    """One contact of the law above (LAMMPS's operations in LAMMPS's order).

    d = (dx, dy, dz) from the contact partner to sphere i [m], rsq = |d|² [m²], radsum the
    touching distance [m]; vr = v_i − v_partner at the contact [m/s]; wr = r_i·ω_i + r_j·ω_j
    (r_i·ω_i for a wall or body) [m/s]; s = the shear displacement history [m]; upd = 0 leaves
    the history as it is (a force evaluation that is not a step: LAMMPS's setup).

    Returns (force on i (3) [N], tor (3) [N] with torque_i −= r_i·tor and torque_j −= r_j·tor,
    new history (3), friction work [J], viscous work [J], F_n magnitude [N])."""
    r = math.sqrt(rsq)
    rinv = 1.0 / r
    rsqinv = 1.0 / rsq
    vnnr = vrx * dx + vry * dy + vrz * dz
    vn1 = dx * vnnr * rsqinv
    vn2 = dy * vnnr * rsqinv
    vn3 = dz * vnnr * rsqinv
    vt1 = vrx - vn1
    vt2 = vry - vn2
    vt3 = vrz - vn3
    wr1 = wrx * rinv
    wr2 = wry * rinv
    wr3 = wrz * rinv
    damp = m_eff * gn * vnnr * rsqinv
    ccel = kn * (radsum - r) * rinv - damp
    vtr1 = vt1 - (dz * wr2 - dy * wr3)
    vtr2 = vt2 - (dx * wr3 - dz * wr1)
    vtr3 = vt3 - (dy * wr1 - dx * wr2)
    h1 = s1
    h2 = s2
    h3 = s3
    if upd:
        s1 += vtr1 * dt
        s2 += vtr2 * dt
        s3 += vtr3 * dt
    shr2 = s1 * s1 + s2 * s2 + s3 * s3  # LAMMPS's shrmag, squared: only its != 0 is used
    rsht = (s1 * dx + s2 * dy + s3 * dz) * rsqinv
    if upd:
        s1 -= rsht * dx
        s2 -= rsht * dy
        s3 -= rsht * dz
    if upd and rot_mode == ROTATE_RESCALE and shr2 != 0.0:
        snew = math.sqrt(s1 * s1 + s2 * s2 + s3 * s3)
        if snew != 0.0:
            sc = math.sqrt(shr2) / snew
            s1 *= sc
            s2 *= sc
            s3 *= sc
    mg = m_eff * gt
    fs1 = -(kt * s1 + mg * vtr1)
    fs2 = -(kt * s2 + mg * vtr2)
    fs3 = -(kt * s3 + mg * vtr3)
    fsq = fs1 * fs1 + fs2 * fs2 + fs3 * fs3
    fn = mu * abs(ccel * r)
    vtrsq = vtr1 * vtr1 + vtr2 * vtr2 + vtr3 * vtr3
    e_fric = 0.0
    e_visc = (damp * vnnr + mg * vtrsq) * dt
    # |F_t| > mu·|F_n| tested on the squares: the square roots only for a sliding contact
    if fsq > fn * fn:
        if shr2 != 0.0:
            ratio = fn / math.sqrt(fsq)
            a = mg / kt
            s1 = ratio * (s1 + a * vtr1) - a * vtr1
            s2 = ratio * (s2 + a * vtr2) - a * vtr2
            s3 = ratio * (s3 + a * vtr3) - a * vtr3
            fs1 *= ratio
            fs2 *= ratio
            fs3 *= ratio
            # sliding: the capped force's work on the sliding less what its spring stored
            # is dissipated by friction (the dashpot is part of the capped force)
            e_fric = -(fs1 * vtr1 + fs2 * vtr2 + fs3 * vtr3) * dt \
                - 0.5 * kt * ((s1 * s1 + s2 * s2 + s3 * s3) - (h1 * h1 + h2 * h2 + h3 * h3))
            e_visc = damp * vnnr * dt
        else:
            fs1 = 0.0
            fs2 = 0.0
            fs3 = 0.0
            e_visc = damp * vnnr * dt
    fx = dx * ccel + fs1
    fy = dy * ccel + fs2
    fz = dz * ccel + fs3
    tor1 = rinv * (dy * fs3 - dz * fs2)
    tor2 = rinv * (dz * fs1 - dx * fs3)
    tor3 = rinv * (dx * fs2 - dy * fs1)
    return fx, fy, fz, tor1, tor2, tor3, s1, s2, s3, e_fric, e_visc, abs(ccel * r)


@numba.njit(cache=True, inline="always")
def adhesion_force(gap, f0, g0):
    """Re-forming adhesion (a linear cohesion force within a small gap, in the spirit of
    LIGGGHTS `cohesion sjkr`): an attraction f0 [N] while the spheres overlap, falling linearly
    to zero at a separation gap g0 [m]; gap = r − R [m] (negative when overlapping). Returns the
    attraction's magnitude [N] (pulls the pair together). Work to separate a touching pair:
    f0·g0/2."""
    if gap <= 0.0:
        return f0
    if gap >= g0:
        return 0.0
    return f0 * (1.0 - gap / g0)


@numba.njit(cache=True, inline="always")
def _meff(mi, mj, inv_mi, inv_mj):
    if inv_mi == 0.0:
        return mj
    if inv_mj == 0.0:
        return mi
    return mi * mj / (mi + mj)


@numba.njit(cache=True, error_model="numpy")
def pair_constants(s, nb, mats):
    """Fill each listed pair's dashpots: cn = m_eff·gamma_n, ct = m_eff·gamma_t [kg/s], gamma
    from the pair table (rate form, or 2β·sqrt(k/m_eff)); m_eff = m_i m_j/(m_i + m_j), or the
    free sphere's mass against a fixed one (LAMMPS's freeze rule). They depend on masses and
    materials only, which no kernel changes: call after each rebuild and at each chunk's start."""
    m, inv_m, mat = s.m, s.inv_m, s.mat
    for i in range(m.shape[0]):
        ai = mat[i]
        for p in range(nb.start[i], nb.start[i + 1]):
            j = nb.pj[p]
            aj = mat[j]
            meff = _meff(m[i], m[j], inv_m[i], inv_m[j])
            gn = damping_rate(mats.beta_n[ai, aj], mats.gamma_n[ai, aj], mats.kn[ai, aj], meff)
            gt = damping_rate(mats.beta_t[ai, aj], mats.gamma_t[ai, aj], mats.kt[ai, aj], meff)
            nb.cn[p] = meff * gn
            nb.ct[p] = meff * gt


# The pair kernel: sphere by sphere over the flat pair list, the law with rolling resistance and
# adhesion. (A flat, branch-free variant of it, compiled as a prange loop so that LLVM vectorises
# it, ran 1.35 ms a call against this one's 1.0 ms on the 8k bench bed: not kept; bench/README.)
# Speed notes: arrays are taken out of the NamedTuples once; sphere i's values and the ledger
# sums live in locals (numba cannot prove the arrays do not alias, so it would reload them after
# each store); indices read from arrays are cast to unsigned (no negative-index wraparound).
@numba.njit(cache=True, error_model="numpy")
def sphere_contacts(s, nb, mats, dt, rot_mode, upd, ledger):
    """Add the sphere–sphere contact forces and torques of every listed pair (law above),
    rolling resistance where mu_r > 0 and re-forming adhesion where coh_f > 0; the dashpots
    are the pair constants nb.cn, nb.ct (pair_constants)."""
    x, y, z, r, m, mat = s.x, s.y, s.z, s.r, s.m, s.mat
    vx, vy, vz, wx, wy, wz = s.vx, s.vy, s.vz, s.wx, s.wy, s.wz
    fx_, fy_, fz_, tx_, ty_, tz_ = s.fx, s.fy, s.fz, s.tx, s.ty, s.tz
    pj_, start, hsx, hsy, hsz = nb.pj, nb.start, nb.sx, nb.sy, nb.sz
    ncn, nct = nb.cn, nb.ct
    hmx, hmy, hmz = nb.mx, nb.my, nb.mz
    t_kn, t_kt, t_mu, t_mur, t_br = mats.kn, mats.kt, mats.mu, mats.mu_r, mats.beta_r
    t_cf, t_cg = mats.coh_f, mats.coh_gap
    e_fric = ledger[E_FRICTION]
    e_visc = ledger[E_VISCOUS]
    e_loss = ledger[E_CONTACT_LOSS]
    e_roll = ledger[E_ROLLING]
    # the rolling and adhesion branches only where a pair has them (their table reads and tests
    # cost 15 % of the kernel on the bench bed, which has neither)
    has_roll = t_mur.max() > 0.0
    has_coh = t_cf.max() > 0.0
    for i in range(x.shape[0]):
        p0 = start[i]
        p1 = start[i + 1]
        if p0 == p1:
            continue
        xi, yi, zi, ri, mi = x[i], y[i], z[i], r[i], m[i]
        vxi, vyi, vzi = vx[i], vy[i], vz[i]
        wxi, wyi, wzi = wx[i], wy[i], wz[i]
        ai = numba.uint32(mat[i])
        fxi, fyi, fzi = fx_[i], fy_[i], fz_[i]
        txi, tyi, tzi = tx_[i], ty_[i], tz_[i]
        for k in range(p0, p1):
            j = numba.uint32(pj_[k])
            aj = numba.uint32(mat[j])
            dx = xi - x[j]
            dy = yi - y[j]
            dz = zi - z[j]
            rsq = dx * dx + dy * dy + dz * dz
            rj = r[j]
            radsum = ri + rj
            cf = t_cf[ai, aj] if has_coh else 0.0
            if rsq >= radsum * radsum:
                s1, s2, s3 = hsx[k], hsy[k], hsz[k]
                if s1 != 0.0 or s2 != 0.0 or s3 != 0.0:
                    e_loss += 0.5 * t_kt[ai, aj] * (s1 * s1 + s2 * s2 + s3 * s3)
                    hsx[k] = 0.0
                    hsy[k] = 0.0
                    hsz[k] = 0.0
                if has_roll:
                    m1, m2, m3 = hmx[k], hmy[k], hmz[k]
                    if m1 != 0.0 or m2 != 0.0 or m3 != 0.0:
                        kr, rstar, cr = rolling_constants(t_kt[ai, aj], ri, rj, 0.0, 0.0, 0.0,
                                                          0.0, 0.0)
                        e_loss += 0.5 * (m1 * m1 + m2 * m2 + m3 * m3) / kr
                        hmx[k] = 0.0
                        hmy[k] = 0.0
                        hmz[k] = 0.0
                if cf > 0.0:
                    dist = math.sqrt(rsq)
                    fa = adhesion_force(dist - radsum, cf, t_cg[ai, aj]) / dist
                    if fa != 0.0:
                        fxi -= fa * dx
                        fyi -= fa * dy
                        fzi -= fa * dz
                        fx_[j] += fa * dx
                        fy_[j] += fa * dy
                        fz_[j] += fa * dz
                continue
            mj = m[j]
            kn = t_kn[ai, aj]
            kt = t_kt[ai, aj]
            fx, fy, fz, to1, to2, to3, s1, s2, s3, ef, ev, fnm = hooke_history(
                dx, dy, dz, rsq, radsum, vxi - vx[j], vyi - vy[j], vzi - vz[j],
                ri * wxi + rj * wx[j], ri * wyi + rj * wy[j], ri * wzi + rj * wz[j],
                1.0, kn, kt, ncn[k], nct[k], t_mu[ai, aj], hsx[k], hsy[k], hsz[k],
                rot_mode, upd, dt)
            hsx[k] = s1
            hsy[k] = s2
            hsz[k] = s3
            e_fric += ef
            e_visc += ev
            if cf > 0.0:
                fa = cf / math.sqrt(rsq)  # overlapping: the full pull-off force
                fx -= fa * dx
                fy -= fa * dy
                fz -= fa * dz
            fxi += fx
            fyi += fy
            fzi += fz
            fx_[j] -= fx
            fy_[j] -= fy
            fz_[j] -= fz
            txi -= ri * to1
            tyi -= ri * to2
            tzi -= ri * to3
            tx_[j] -= rj * to1
            ty_[j] -= rj * to2
            tz_[j] -= rj * to3
            mur = t_mur[ai, aj] if has_roll else 0.0
            if mur > 0.0:
                kr, rstar, cr = rolling_constants(kt, ri, rj, 0.4 * mi * ri * ri,
                                                  0.4 * mj * rj * rj, mi, mj, t_br[ai, aj])
                rinv = 1.0 / math.sqrt(rsq)
                mo1, mo2, mo3, m1, m2, m3, ep, evr = rolling_moment(
                    dx * rinv, dy * rinv, dz * rinv, wxi - wx[j], wyi - wy[j], wzi - wz[j],
                    hmx[k], hmy[k], hmz[k], kr, mur * rstar * fnm, cr, dt)
                if upd:
                    hmx[k] = m1
                    hmy[k] = m2
                    hmz[k] = m3
                    e_roll += ep
                    e_visc += evr
                txi += mo1
                tyi += mo2
                tzi += mo3
                tx_[j] -= mo1
                ty_[j] -= mo2
                tz_[j] -= mo3
        fx_[i] = fxi
        fy_[i] = fyi
        fz_[i] = fzi
        tx_[i] = txi
        ty_[i] = tyi
        tz_[i] = tzi
    if upd:
        ledger[E_FRICTION] = e_fric
        ledger[E_VISCOUS] = e_visc
        ledger[E_CONTACT_LOSS] = e_loss
        ledger[E_ROLLING] = e_roll


@numba.njit(cache=True, error_model="numpy")
def wall_contacts(s, walls, nb, mats, dt, rot_mode, upd, ledger):
    """Add sphere–wall forces (LAMMPS `fix wall/gran hooke/history`: the sphere's own mass as
    m_eff, the wall's velocity in the relative velocity) for the spheres listed near each wall;
    the reaction is accumulated on the wall (walls.fx, fy, fz)."""
    x, y, z, r, m, mat = s.x, s.y, s.z, s.r, s.m, s.mat
    t_kn, t_kt, t_mu, t_bn, t_bt = mats.kn, mats.kt, mats.mu, mats.beta_n, mats.beta_t
    t_gn, t_gt, t_mur, t_br = mats.gamma_n, mats.gamma_t, mats.mu_r, mats.beta_r
    ws = nb.ws
    e_fric = 0.0
    e_visc = 0.0
    e_loss = 0.0
    e_roll = 0.0
    for w in range(walls.px.shape[0]):
        if walls.active[w] == 0:
            continue
        px, py, pz = walls.px[w], walls.py[w], walls.pz[w]
        nx, ny, nz = walls.nx[w], walls.ny[w], walls.nz[w]
        uvx, uvy, uvz = walls.vx[w], walls.vy[w], walls.vz[w]
        aw = numba.uint32(walls.mat[w])
        wfx = 0.0
        wfy = 0.0
        wfz = 0.0
        for q in range(nb.wall_start[w], nb.wall_start[w + 1]):
            i = numba.uint32(nb.wall_i[q])
            ri = r[i]
            dist = (x[i] - px) * nx + (y[i] - py) * ny + (z[i] - pz) * nz
            dx = dist * nx
            dy = dist * ny
            dz = dist * nz
            rsq = dx * dx + dy * dy + dz * dz
            ai = numba.uint32(mat[i])
            if rsq > ri * ri:
                s1, s2, s3 = ws[i, w, 0], ws[i, w, 1], ws[i, w, 2]
                if s1 != 0.0 or s2 != 0.0 or s3 != 0.0:
                    e_loss += 0.5 * t_kt[ai, aw] * (s1 * s1 + s2 * s2 + s3 * s3)
                m1, m2, m3 = ws[i, w, 3], ws[i, w, 4], ws[i, w, 5]
                if m1 != 0.0 or m2 != 0.0 or m3 != 0.0:
                    e_loss += 0.5 * (m1 * m1 + m2 * m2 + m3 * m3) / (t_kt[ai, aw] * ri * ri)
                for c in range(6):
                    ws[i, w, c] = 0.0
                continue
            mi = m[i]
            kn = t_kn[ai, aw]
            kt = t_kt[ai, aw]
            gn = damping_rate(t_bn[ai, aw], t_gn[ai, aw], kn, mi)
            gt = damping_rate(t_bt[ai, aw], t_gt[ai, aw], kt, mi)
            fx, fy, fz, to1, to2, to3, s1, s2, s3, ef, ev, fnm = hooke_history(
                dx, dy, dz, rsq, ri, s.vx[i] - uvx, s.vy[i] - uvy, s.vz[i] - uvz,
                ri * s.wx[i], ri * s.wy[i], ri * s.wz[i], mi, kn, kt, gn, gt, t_mu[ai, aw],
                ws[i, w, 0], ws[i, w, 1], ws[i, w, 2], rot_mode, upd, dt)
            ws[i, w, 0] = s1
            ws[i, w, 1] = s2
            ws[i, w, 2] = s3
            e_fric += ef
            e_visc += ev
            s.fx[i] += fx
            s.fy[i] += fy
            s.fz[i] += fz
            s.tx[i] -= ri * to1
            s.ty[i] -= ri * to2
            s.tz[i] -= ri * to3
            wfx -= fx
            wfy -= fy
            wfz -= fz
            mur = t_mur[ai, aw]
            if mur > 0.0:
                kr, rstar, cr = rolling_constants(kt, ri, math.inf, 0.4 * mi * ri * ri,
                                                  math.inf, mi, 0.0, t_br[ai, aw])
                rinv = 1.0 / math.sqrt(rsq)
                mo1, mo2, mo3, m1, m2, m3, ep, evr = rolling_moment(
                    dx * rinv, dy * rinv, dz * rinv, s.wx[i], s.wy[i], s.wz[i],
                    ws[i, w, 3], ws[i, w, 4], ws[i, w, 5], kr, mur * rstar * fnm, cr, dt)
                if upd:
                    ws[i, w, 3] = m1
                    ws[i, w, 4] = m2
                    ws[i, w, 5] = m3
                    e_roll += ep
                    e_visc += evr
                s.tx[i] += mo1
                s.ty[i] += mo2
                s.tz[i] += mo3
        walls.fx[w] += wfx
        walls.fy[w] += wfy
        walls.fz[w] += wfz
    if upd:
        ledger[E_FRICTION] += e_fric
        ledger[E_VISCOUS] += e_visc
        ledger[E_CONTACT_LOSS] += e_loss
        ledger[E_ROLLING] += e_roll
