"""Energies of the state: kinetic, gravity potential and the elastic energy stored in contacts.

Notes
-----
Kinetic ½m v² + ½I ω² (I = 2/5 m r²); gravity potential −m g·x (zero at the origin); stored in
a sphere–sphere or sphere–wall contact ½kn δ² + ½kt |s|² (δ overlap, s shear displacement) and
in its rolling spring ½|M|²/k_r; the re-forming adhesion's potential U(g) (g the gap):
−f0·(g0/2 − g) while overlapping, −f0·(g0 − g)²/(2 g0) for 0 < g < g0, 0 beyond, so that
F = −dU/dg is the adhesion force of kernels/contacts.py.
"""

import math

import numba

from embank_design.dem3d.kernels.rolling import rolling_constants


@numba.njit(cache=True)
def sphere_energies(s, gx, gy, gz):
    """(kinetic translation, kinetic rotation, gravity potential) of the free spheres [J]."""
    et = 0.0
    er = 0.0
    ep = 0.0
    for i in range(s.x.shape[0]):
        if s.inv_m[i] == 0.0:
            continue
        mi = s.m[i]
        et += 0.5 * mi * (s.vx[i] ** 2 + s.vy[i] ** 2 + s.vz[i] ** 2)
        er += 0.5 * 0.4 * mi * s.r[i] ** 2 * (s.wx[i] ** 2 + s.wy[i] ** 2 + s.wz[i] ** 2)
        ep -= mi * (gx * s.x[i] + gy * s.y[i] + gz * s.z[i])
    return et, er, ep


@numba.njit(cache=True, inline="always")
def adhesion_potential(gap, f0, g0):
    if gap >= g0:
        return 0.0
    if gap > 0.0:
        return -f0 * (g0 - gap) ** 2 / (2.0 * g0)
    return -f0 * (0.5 * g0 - gap)


@numba.njit(cache=True)
def contact_elastic_energy(s, walls, nb, mats):
    """Energy stored in sphere–sphere and sphere–wall contacts and adhesion [J]."""
    e = 0.0
    x, y, z, r, mat = s.x, s.y, s.z, s.r, s.mat
    for i in range(x.shape[0]):
        ai = mat[i]
        for k in range(nb.start[i], nb.start[i + 1]):
            j = nb.pj[k]
            aj = mat[j]
            dist = math.sqrt((x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2 + (z[i] - z[j]) ** 2)
            radsum = r[i] + r[j]
            if mats.coh_f[ai, aj] > 0.0:
                e += adhesion_potential(dist - radsum, mats.coh_f[ai, aj], mats.coh_gap[ai, aj])
            if dist >= radsum:
                continue
            kt = mats.kt[ai, aj]
            e += 0.5 * mats.kn[ai, aj] * (radsum - dist) ** 2
            e += 0.5 * kt * (nb.sx[k] ** 2 + nb.sy[k] ** 2 + nb.sz[k] ** 2)
            msq = nb.mx[k] ** 2 + nb.my[k] ** 2 + nb.mz[k] ** 2
            if msq > 0.0:
                kr, rstar, cr = rolling_constants(kt, r[i], r[j], 0.0, 0.0, 0.0, 0.0, 0.0)
                e += 0.5 * msq / kr
    for w in range(walls.px.shape[0]):
        if walls.active[w] == 0:
            continue
        aw = walls.mat[w]
        for q in range(nb.wall_start[w], nb.wall_start[w + 1]):
            i = nb.wall_i[q]
            dist = abs((x[i] - walls.px[w]) * walls.nx[w] + (y[i] - walls.py[w]) * walls.ny[w]
                       + (z[i] - walls.pz[w]) * walls.nz[w])
            if dist > r[i]:
                continue
            ai = mat[i]
            kt = mats.kt[ai, aw]
            e += 0.5 * mats.kn[ai, aw] * (r[i] - dist) ** 2
            e += 0.5 * kt * (nb.ws[i, w, 0] ** 2 + nb.ws[i, w, 1] ** 2 + nb.ws[i, w, 2] ** 2)
            msq = nb.ws[i, w, 3] ** 2 + nb.ws[i, w, 4] ** 2 + nb.ws[i, w, 5] ** 2
            if msq > 0.0:
                e += 0.5 * msq / (kt * r[i] * r[i])
    return e


@numba.njit(cache=True)
def max_unbalanced_force(s):
    """(largest |F| of a free sphere, mean |F|) [N], for the unbalanced-force ratio."""
    big = 0.0
    tot = 0.0
    n = 0
    for i in range(s.x.shape[0]):
        if s.inv_m[i] == 0.0:
            continue
        f = math.sqrt(s.fx[i] ** 2 + s.fy[i] ** 2 + s.fz[i] ** 2)
        big = max(big, f)
        tot += f
        n += 1
    return big, tot / max(n, 1)
