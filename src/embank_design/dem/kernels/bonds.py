"""Contact bonds and parallel bonds, with rupture.

Notes
-----
Contact bond (PFC): while intact the pair behaves as a linear spring pair that also carries
tension and never slips: Fn = kn·(d − d0) (tension positive), Fs ← Fs − ks·v_t·dt, with d0 the
bond's reference distance: ri + rj for a bond formed at a touching contact (its force continues
the contact's), the distance at formation for a bond formed across a small gap (it starts
force-free instead of in tension).
It breaks when Fn ≥ normal strength or |Fs| ≥ shear strength + mu·(compressive Fn) [N/m]:
a Mohr–Coulomb bond, cohesion plus friction, so that the fill's own weight does not shear
its cohesion off (PFC's plain contact bond omits the friction term: a departure). After
rupture the contact is an ordinary frictional contact (the contact kernel takes it over).

Parallel bond (Potyondy & Cundall 2004): a cement beam of half-width R̄ = λ·min(ri, rj) and
unit thickness, area A = 2R̄, second moment I = 2R̄³/3, with stiffnesses per area kn̄, ks̄
[Pa/m]; it acts in parallel with the contact. Fn̄ = kn̄·A·(d − d0), ΔFs̄ = −ks̄·A·v_t·dt,
ΔM̄ = −s·kn̄·I·(ωj − ωi)·dt (s = 1 for a cement beam; s = 0 makes a flexible chain of
pin joints, a geogrid or wire mesh with no bending stiffness). Maximum stresses σ = Fn̄/A + |M̄|·R̄/I and τ = |Fs̄|/A; it
breaks when σ ≥ σc or τ ≥ τc [Pa]. Bonds carry a viscous dashpot with the pair's damping
ratio so that stretched chains do not ring.

The stored elastic energy of a bond at rupture goes to the ledger's bond-breakage entry, less
the compression an overlapping contact goes on storing (a contact bond broken in shear under
compression hands its normal spring over to the contact; booking it as released double-counted).

References
----------
Potyondy, D. O., Cundall, P. A. (2004). A bonded-particle model for rock. Int. J. Rock Mech.
Min. Sci. 41(8), 1329–1364. doi:10.1016/j.ijrmms.2004.09.011
"""

import math

import numba

from embank_design.dem.state import BOND_CONTACT, E_BOND_BREAK, E_VISCOUS


@numba.njit(cache=True)
def bond_forces(d, bonds, mats, dt, ledger):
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


@numba.njit(cache=True)
def bond_elastic_energy(d, bonds):
    """Elastic energy stored in intact bonds [J/m]."""
    e = 0.0
    for b in range(bonds.i.shape[0]):
        if bonds.broken[b] != 0:
            continue
        if bonds.kind[b] == BOND_CONTACT:
            e += 0.5 * bonds.fn[b] ** 2 / bonds.kn[b] + 0.5 * bonds.fs[b] ** 2 / bonds.ks[b]
        else:
            rad = bonds.rad[b]
            area = 2.0 * rad
            inertia = 2.0 * rad ** 3 / 3.0
            e += 0.5 * bonds.fn[b] ** 2 / (bonds.kn[b] * area) + 0.5 * bonds.fs[b] ** 2 / (bonds.ks[b] * area)
            km = bonds.kn[b] * inertia * bonds.mscale[b]
            if km > 0.0:
                e += 0.5 * bonds.mom[b] ** 2 / km
    return e
