"""Bonds between spheres: net strands (tension only) and the fill's cohesive bonds.

Notes
-----
With e = (x_j − x_i)/d the bond axis (d the centre distance, d0 its value at creation), the
bond point c lies on the axis at l_i = r_i·d/(r_i + r_j) from i and l_j = r_j·d/(r_i + r_j)
from j (l_i + l_j = d, so both spheres' forces act at one point and the pair's angular
momentum is conserved; for touching spheres c is the contact point). The relative velocity of
j with respect to i at c is

    u = v_j − v_i − (l_i·ω_i + l_j·ω_j) × e,   u_n = u·e,   u_t = u − u_n·e.

Net bond (BOND_NET: geogrid and wire-mesh strands between net nodes): an axial spring that
carries tension only,

    F_n = max(kn·(d − d0) + m_eff·γ·u_n, 0)   when d > d0,   else 0   (a strand buckles),

pulling i towards j. It breaks, brittle, when (d − d0)/d0 ≥ eps_n. Calibrated to a product of
tensile strength T [N/m] at failure strain ε_f with strands at spacing a (nets.py): each strand
carries a strip of width a, F_f = T·a, kn = F_f/(ε_f·d0).

Cohesive bond (BOND_COHESIVE: the fill's cohesion with a finite failure strain, DESIGN §5a),
acting in parallel with the frictional contact (which the pair kernel applies while the
spheres overlap):

    normal:  F_n = kn·(d − d0) + m_eff·γ·u_n            (tension and compression)
    shear:   s ← rot(s) + u_t·dt;   F_t = kt·s + m_eff·γ·u_t   (force on i; j gets −F)

with s the shear displacement of j relative to i at c (world frame, ⟂ e) and rot() its
rotation into the current plane ⟂ e: projection (ROTATE_PROJECT) or projection and rescaling
to the former magnitude (ROTATE_RESCALE). Torques: τ_i = l_i·e × F_t, τ_j = l_j·e × F_t.
It breaks when (d − d0)/d0 ≥ eps_n or |s|/d0 ≥ eps_t; a broken bond carries nothing.

Dashpot rate γ in the LAMMPS form (force = m_eff·γ·v), m_eff = 1/(1/m_i + 1/m_j); a bond
between two fixed spheres (inv_m = 0) is skipped. Ledger: the dashpots' work m_eff·γ·|u|²·dt
goes to E_VISCOUS, the energy a bond stores when it breaks (½kn(d − d0)² for a taut strand,
½kn(d − d0)² + ½kt|s|² for a cohesive bond) to E_BOND_BREAK. The check comes after the update:
the bond breaks on the step its strain first reaches the limit and applies no force on it.

References
----------
Potyondy, D. O., Cundall, P. A. (2004). A bonded-particle model for rock. Int. J. Rock Mech.
Min. Sci. 41(8), 1329–1364. doi:10.1016/j.ijrmms.2004.09.011 (incremental shear spring).
Effeindzourou, A., Chareyre, B., Thoeni, K., Giacomini, A., Kneib, F. (2016). Modelling of
deformable structures in the general framework of the discrete element method. Geotext.
Geomembr. 44(2), 143–156. doi:10.1016/j.geotexmem.2015.07.015 (tension-only net strands).
"""

import math

import numba

from embank_design.dem3d.state import BOND_NET, E_BOND_BREAK, E_VISCOUS, ROTATE_RESCALE


@numba.njit(cache=True)
def bond_forces(s, bonds, dt, rot_mode, ledger):
    """Add the forces and torques of intact bonds to s.f*, s.t*; break those past their
    failure strain. Returns the number of bonds broken in this call."""
    x, y, z, r, inv_m = s.x, s.y, s.z, s.r, s.inv_m
    vx, vy, vz, wx, wy, wz = s.vx, s.vy, s.vz, s.wx, s.wy, s.wz
    fx_, fy_, fz_, tx_, ty_, tz_ = s.fx, s.fy, s.fz, s.tx, s.ty, s.tz
    b_i, b_j, b_kind, b_kn, b_kt, b_d0 = bonds.i, bonds.j, bonds.kind, bonds.kn, bonds.kt, bonds.d0
    b_en, b_et, b_fn, b_gamma, b_broken = bonds.eps_n, bonds.eps_t, bonds.fn, bonds.gamma, bonds.broken
    b_sx, b_sy, b_sz = bonds.sx, bonds.sy, bonds.sz
    e_break = 0.0
    e_visc = 0.0
    nbroken = 0
    for b in range(b_i.shape[0]):
        if b_broken[b] != 0:
            continue
        i = b_i[b]
        j = b_j[b]
        inv = inv_m[i] + inv_m[j]
        if inv == 0.0:
            continue
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        dz = z[j] - z[i]
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if d == 0.0:
            continue
        ex = dx / d
        ey = dy / d
        ez = dz / d
        m_eff = 1.0 / inv
        d0 = b_d0[b]
        stretch = d - d0
        cg = m_eff * b_gamma[b]
        ux = vx[j] - vx[i]
        uy = vy[j] - vy[i]
        uz = vz[j] - vz[i]
        un = ux * ex + uy * ey + uz * ez
        if b_kind[b] == BOND_NET:
            if stretch <= 0.0:
                b_fn[b] = 0.0
                continue
            kn = b_kn[b]
            if stretch >= b_en[b] * d0:
                b_broken[b] = 1
                b_fn[b] = 0.0
                e_break += 0.5 * kn * stretch * stretch
                nbroken += 1
                continue
            fn = kn * stretch
            b_fn[b] = fn
            ft = fn + cg * un
            if ft < 0.0:        # a strand shortening fast: the dashpot cannot push
                ft = 0.0
            e_visc += (ft - fn) * un * dt
            fx_[i] += ft * ex
            fy_[i] += ft * ey
            fz_[i] += ft * ez
            fx_[j] -= ft * ex
            fy_[j] -= ft * ey
            fz_[j] -= ft * ez
            continue
        # cohesive bond: relative velocity at the bond point c, spins included
        rs = d / (r[i] + r[j])
        li = r[i] * rs
        lj = r[j] * rs
        ox = li * wx[i] + lj * wx[j]
        oy = li * wy[i] + lj * wy[j]
        oz = li * wz[i] + lj * wz[j]
        ux -= oy * ez - oz * ey
        uy -= oz * ex - ox * ez
        uz -= ox * ey - oy * ex
        utx = ux - un * ex
        uty = uy - un * ey
        utz = uz - un * ez
        # shear history rotated into the plane ⟂ e, then incremented
        s1 = b_sx[b]
        s2 = b_sy[b]
        s3 = b_sz[b]
        smag = math.sqrt(s1 * s1 + s2 * s2 + s3 * s3)
        sn = s1 * ex + s2 * ey + s3 * ez
        s1 -= sn * ex
        s2 -= sn * ey
        s3 -= sn * ez
        if rot_mode == ROTATE_RESCALE and smag != 0.0:
            snew = math.sqrt(s1 * s1 + s2 * s2 + s3 * s3)
            if snew != 0.0:
                sc = smag / snew
                s1 *= sc
                s2 *= sc
                s3 *= sc
        s1 += utx * dt
        s2 += uty * dt
        s3 += utz * dt
        kn = b_kn[b]
        kt = b_kt[b]
        ssq = s1 * s1 + s2 * s2 + s3 * s3
        if stretch >= b_en[b] * d0 or ssq >= (b_et[b] * d0) ** 2:
            b_broken[b] = 1
            b_fn[b] = 0.0
            b_sx[b] = 0.0
            b_sy[b] = 0.0
            b_sz[b] = 0.0
            e_break += 0.5 * kn * stretch * stretch + 0.5 * kt * ssq
            nbroken += 1
            continue
        b_sx[b] = s1
        b_sy[b] = s2
        b_sz[b] = s3
        fn = kn * stretch
        b_fn[b] = fn
        fnt = fn + cg * un
        f1 = kt * s1 + cg * utx
        f2 = kt * s2 + cg * uty
        f3 = kt * s3 + cg * utz
        e_visc += cg * (un * un + utx * utx + uty * uty + utz * utz) * dt
        # τ = l·e × F_t (the normal part of the force has no arm about the centres)
        c1 = ey * f3 - ez * f2
        c2 = ez * f1 - ex * f3
        c3 = ex * f2 - ey * f1
        fx_[i] += fnt * ex + f1
        fy_[i] += fnt * ey + f2
        fz_[i] += fnt * ez + f3
        fx_[j] -= fnt * ex + f1
        fy_[j] -= fnt * ey + f2
        fz_[j] -= fnt * ez + f3
        tx_[i] += li * c1
        ty_[i] += li * c2
        tz_[i] += li * c3
        tx_[j] += lj * c1
        ty_[j] += lj * c2
        tz_[j] += lj * c3
    ledger[E_BOND_BREAK] += e_break
    ledger[E_VISCOUS] += e_visc
    return nbroken


@numba.njit(cache=True)
def bond_elastic_energy(s, bonds):
    """Elastic energy stored in intact bonds at the current positions and shear histories [J]."""
    x, y, z = s.x, s.y, s.z
    e = 0.0
    for b in range(bonds.i.shape[0]):
        if bonds.broken[b] != 0:
            continue
        i = bonds.i[b]
        j = bonds.j[b]
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        dz = z[j] - z[i]
        stretch = math.sqrt(dx * dx + dy * dy + dz * dz) - bonds.d0[b]
        if bonds.kind[b] == BOND_NET:
            if stretch > 0.0:
                e += 0.5 * bonds.kn[b] * stretch * stretch
        else:
            ssq = bonds.sx[b] ** 2 + bonds.sy[b] ** 2 + bonds.sz[b] ** 2
            e += 0.5 * bonds.kn[b] * stretch * stretch + 0.5 * bonds.kt[b] * ssq
    return e
