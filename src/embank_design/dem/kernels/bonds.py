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


@numba.njit(cache=True, error_model="numpy")
def bond_damping(d, bonds, mats):
    """Fill the dashpot coefficients of every bond (bonds.cn, bonds.ct [kg/s per m]).

    They depend on the two disks' masses, the bond's stiffness and the pair's damping ratios,
    which no kernel changes, so `bond_forces` reads them instead of taking two square roots and a
    division per bond and step; the same expressions on the same values, so the same numbers.
    `run_chunk` calls it at the start of every chunk, `compute_forces` before the forces."""
    inv_m, mat = d.inv_m, d.mat
    b_i, b_j, b_kind, b_kn, b_ks, b_rad, b_cn, b_ct = (bonds.i, bonds.j, bonds.kind, bonds.kn, bonds.ks,
                                                       bonds.rad, bonds.cn, bonds.ct)
    t_bn, t_bt = mats.beta_n, mats.beta_t
    for b in range(b_i.shape[0]):
        i = numba.uint32(b_i[b])
        j = numba.uint32(b_j[b])
        inv = inv_m[i] + inv_m[j]
        m_eff = 1.0 / inv if inv > 0.0 else 0.0
        if b_kind[b] == BOND_CONTACT:
            kn = b_kn[b]
            ks = b_ks[b]
        else:
            area = 2.0 * b_rad[b]
            kn = b_kn[b] * area
            ks = b_ks[b] * area
        ai = numba.uint32(mat[i])
        aj = numba.uint32(mat[j])
        b_cn[b] = 2.0 * t_bn[ai, aj] * math.sqrt(m_eff * kn)
        b_ct[b] = 2.0 * t_bt[ai, aj] * math.sqrt(m_eff * ks)


# Speed notes (the numbers are bitwise those of the plain form, bench/fingerprint.py): arrays are
# taken out of the NamedTuples once, indices read from arrays are cast to unsigned (no
# negative-index wraparound), error_model="numpy" drops the ZeroDivisionError checks (every
# divisor is tested or positive), and the ledger sums live in locals, added in the same order.
# A bond's stored energy (two or three divisions) is taken only when it breaks, the one step
# where the ledger books it.
@numba.njit(cache=True, error_model="numpy")
def bond_forces(d, bonds, mats, dt, ledger):
    """Add the forces of intact bonds; break those past their strength. Returns bonds broken."""
    x, y, r, vx, vy, w, mat = d.x, d.y, d.r, d.vx, d.vy, d.w, d.mat
    fx_, fy_, tq_ = d.fx, d.fy, d.tq
    b_i, b_j, b_kind, b_kn, b_ks, b_rad, b_sn, b_ss = (bonds.i, bonds.j, bonds.kind, bonds.kn, bonds.ks,
                                                       bonds.rad, bonds.sn, bonds.ss)
    b_fn, b_fs, b_mom, b_d0, b_mscale, b_broken = (bonds.fn, bonds.fs, bonds.mom, bonds.d0, bonds.mscale,
                                                   bonds.broken)
    b_cn, b_ct = bonds.cn, bonds.ct
    t_mu, t_kn = mats.mu, mats.kn
    e_break = ledger[E_BOND_BREAK]
    e_viscous = ledger[E_VISCOUS]
    nbroken = 0
    for b in range(b_i.shape[0]):
        if b_broken[b] != 0:
            continue
        i = numba.uint32(b_i[b])
        j = numba.uint32(b_j[b])
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        dist = math.sqrt(dx * dx + dy * dy)
        if dist == 0.0:
            continue
        nx = dx / dist
        ny = dy / dist
        rvx = vx[j] - vx[i]
        rvy = vy[j] - vy[i]
        vn = rvx * nx + rvy * ny
        vt = -rvx * ny + rvy * nx - r[i] * w[i] - r[j] * w[j]
        ai = numba.uint32(mat[i])
        aj = numba.uint32(mat[j])
        e_el = 0.0
        if b_kind[b] == BOND_CONTACT:
            kn = b_kn[b]
            ks = b_ks[b]
            fn = kn * (dist - b_d0[b])
            fs = b_fs[b] - ks * vt * dt
            mom = 0.0
            compression = -fn if fn < 0.0 else 0.0
            broken = fn >= b_sn[b] or abs(fs) >= b_ss[b] + t_mu[ai, aj] * compression
            if broken:
                e_el = 0.5 * fn * fn / kn + 0.5 * fs * fs / ks
                # what an overlapping contact goes on storing is not released by the rupture
                ov = r[i] + r[j] - dist
                if ov > 0.0:
                    e_el -= min(0.5 * t_kn[ai, aj] * ov * ov, 0.5 * fn * fn / kn)
        else:
            rad = b_rad[b]
            area = 2.0 * rad
            inertia = 2.0 * rad * rad * rad / 3.0
            kn = b_kn[b] * area
            ks = b_ks[b] * area
            fn = kn * (dist - b_d0[b])
            fs = b_fs[b] - ks * vt * dt
            km = b_kn[b] * inertia * b_mscale[b]
            mom = b_mom[b] - km * (w[j] - w[i]) * dt
            sigma = fn / area + abs(mom) * rad / inertia
            tau = abs(fs) / area
            broken = sigma >= b_sn[b] or tau >= b_ss[b]
            if broken:
                e_el = 0.5 * fn * fn / kn + 0.5 * fs * fs / ks + (0.5 * mom * mom / km if km > 0.0 else 0.0)
        if broken:
            b_broken[b] = 1
            b_fn[b] = 0.0
            b_fs[b] = 0.0
            b_mom[b] = 0.0
            e_break += e_el
            nbroken += 1
            continue
        b_fn[b] = fn
        b_fs[b] = fs
        b_mom[b] = mom
        cn = b_cn[b]
        ct = b_ct[b]
        e_viscous += (cn * vn * vn + ct * vt * vt) * dt
        fnt = -fn - cn * vn      # force on j along n (tension pulls j back)
        ftt = fs - ct * vt
        fx = fnt * nx - ftt * ny
        fy = fnt * ny + ftt * nx
        fx_[j] += fx
        fy_[j] += fy
        fx_[i] -= fx
        fy_[i] -= fy
        tq_[i] += -r[i] * ftt - mom
        tq_[j] += -r[j] * ftt + mom
    ledger[E_BOND_BREAK] = e_break
    ledger[E_VISCOUS] = e_viscous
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
