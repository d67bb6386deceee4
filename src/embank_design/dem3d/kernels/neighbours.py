"""Neighbour search: a cell list by counting sort into a Verlet half list with a skin, plus the
spheres near each wall and each body; the contact history is carried through a rebuild.

Notes
-----
A pair (i, j > i) is listed when |x_i − x_j| < r_i + r_j + reach, reach = skin + the largest
adhesion gap, unless both spheres are fixed (they feel nothing: the foundation's overlapping
spheres would otherwise be computed every step, and their overlaps counted as stored energy); the list is rebuilt when any sphere has moved more than skin/2 since the last
build (LAMMPS `neigh_modify check yes`), so no pair can come into range unlisted. The cells have
edge 2·r_max + reach, so partners lie in the 27 cells around a sphere's own: O(N) per build.
Walls list the free spheres within r + skin of their plane (a fixed sphere centred on a plane,
as the foundation's on the symmetry plane, had an undefined normal: NaN in the ledger); bodies the spheres within their bounding
radius + r + 2·skin (a body's list is rebuilt on its own when the body moves more than skin/2,
which the impacting block does every few steps: 2·skin covers that travel plus the spheres'
travel since the last full rebuild, each below skin/2 + skin/2).

Nothing here allocates: the arrays of state.Neighbours are sized by the Model, and a build
that overflows them restores the list it was given and reports the overflow, so that the Model
grows them and builds again without losing history. The list is flat (CSR rows by sphere), so
that the pair kernel runs one loop over all pairs (kernels/contacts.py).
"""

import math

import numba

OK, PAIR_OVERFLOW, WALL_OVERFLOW, BODY_OVERFLOW = 0, 1, 2, 3
REBUILD_SPHERES, REBUILD_BODIES, REBUILD_WALLS = 1, 2, 4


@numba.njit(cache=True)
def bounding_radius(bd, b):
    """Radius of the sphere about the centre of body b that contains it [m]."""
    if bd.shape[b] == 0:
        return math.sqrt(bd.hx[b] ** 2 + bd.hy[b] ** 2 + bd.hz[b] ** 2)
    return bd.hx[b]


@numba.njit(cache=True)
def rebuild_flags(s, bd, walls, nb, half_skin, sphere_flag=-1):
    """REBUILD_* bits: spheres (any moved > half_skin since the last build; sphere_flag 0 or 1
    when the caller has tested it already), bodies (any body moved > half_skin since its list
    was built), walls (a wall moved or was switched)."""
    flags = 0
    h2 = half_skin * half_skin
    x, y, z, xr, yr, zr = s.x, s.y, s.z, s.x_ref, s.y_ref, s.z_ref
    if sphere_flag > 0:
        flags |= REBUILD_SPHERES
    for i in range(x.shape[0] if sphere_flag < 0 else 0):
        dx = x[i] - xr[i]
        dy = y[i] - yr[i]
        dz = z[i] - zr[i]
        if dx * dx + dy * dy + dz * dz > h2:
            flags |= REBUILD_SPHERES
            break
    for b in range(bd.x.shape[0]):
        dx = bd.x[b] - nb.body_ref[b, 0]
        dy = bd.y[b] - nb.body_ref[b, 1]
        dz = bd.z[b] - nb.body_ref[b, 2]
        if dx * dx + dy * dy + dz * dz > h2:
            flags |= REBUILD_BODIES
            break
    for w in range(walls.px.shape[0]):
        if nb.wall_ref[w, 3] != walls.active[w]:
            flags |= REBUILD_WALLS
            break
        dx = walls.px[w] - nb.wall_ref[w, 0]
        dy = walls.py[w] - nb.wall_ref[w, 1]
        dz = walls.pz[w] - nb.wall_ref[w, 2]
        if dx * dx + dy * dy + dz * dz > h2:
            flags |= REBUILD_WALLS
            break
    return flags


@numba.njit(cache=True)
def _cell_grid(s, nb, reach):
    """Grid origin, cell edge and counts; the cell edge grows until the grid fits the arrays."""
    x, y, z, r = s.x, s.y, s.z, s.r
    n = x.shape[0]
    lo0 = hi0 = x[0]
    lo1 = hi1 = y[0]
    lo2 = hi2 = z[0]
    rmax = 0.0
    for i in range(n):
        lo0 = min(lo0, x[i])
        hi0 = max(hi0, x[i])
        lo1 = min(lo1, y[i])
        hi1 = max(hi1, y[i])
        lo2 = min(lo2, z[i])
        hi2 = max(hi2, z[i])
        rmax = max(rmax, r[i])
    edge = 2.0 * rmax + reach
    cap = nb.cell_start.shape[0] - 1
    while True:
        ncx = int((hi0 - lo0) / edge) + 1
        ncy = int((hi1 - lo1) / edge) + 1
        ncz = int((hi2 - lo2) / edge) + 1
        if ncx * ncy * ncz <= cap:
            break
        edge *= 1.25
    nb.lo[0] = lo0
    nb.lo[1] = lo1
    nb.lo[2] = lo2
    nb.cell[0] = edge
    nb.info[2] = ncx
    nb.info[3] = ncy
    nb.info[4] = ncz
    return ncx, ncy, ncz, edge


@numba.njit(cache=True)
def _sort_into_cells(s, nb, ncx, ncy, ncz, edge):
    x, y, z = s.x, s.y, s.z
    n = x.shape[0]
    ncell = ncx * ncy * ncz
    cs = nb.cell_start
    for c in range(ncell + 1):
        cs[c] = 0
    lo0, lo1, lo2 = nb.lo[0], nb.lo[1], nb.lo[2]
    inv = 1.0 / edge
    for i in range(n):
        cx = min(int((x[i] - lo0) * inv), ncx - 1)
        cy = min(int((y[i] - lo1) * inv), ncy - 1)
        cz = min(int((z[i] - lo2) * inv), ncz - 1)
        c = (cz * ncy + cy) * ncx + cx
        nb.cell_of[i] = c
        cs[c + 1] += 1
    acc = 0
    for c in range(ncell):
        cnt = cs[c + 1]
        cs[c + 1] = acc
        acc += cnt
    for i in range(n):
        c = nb.cell_of[i]
        p = cs[c + 1]
        nb.order[p] = i
        cs[c + 1] = p + 1


_HISTORY = ("sx", "sy", "sz", "mx", "my", "mz")


@numba.njit(cache=True)
def _save_old(nb, n):
    total = nb.start[n]
    for i in range(n + 1):
        nb.start_old[i] = nb.start[i]
    for p in range(total):
        nb.pj_old[p] = nb.pj[p]
        nb.sx_old[p] = nb.sx[p]
        nb.sy_old[p] = nb.sy[p]
        nb.sz_old[p] = nb.sz[p]
        nb.mx_old[p] = nb.mx[p]
        nb.my_old[p] = nb.my[p]
        nb.mz_old[p] = nb.mz[p]


@numba.njit(cache=True)
def _restore_old(nb, n):
    for i in range(n + 1):
        nb.start[i] = nb.start_old[i]
    for i in range(n):
        for p in range(nb.start[i], nb.start[i + 1]):
            nb.pi[p] = i
    for p in range(nb.start[n]):
        nb.pj[p] = nb.pj_old[p]
        nb.sx[p] = nb.sx_old[p]
        nb.sy[p] = nb.sy_old[p]
        nb.sz[p] = nb.sz_old[p]
        nb.mx[p] = nb.mx_old[p]
        nb.my[p] = nb.my_old[p]
        nb.mz[p] = nb.mz_old[p]


@numba.njit(cache=True)
def build_pairs(s, nb, reach):
    """Rebuild the half list; returns OK or PAIR_OVERFLOW (the old list is then restored and
    info[1] holds the pairs needed)."""
    x, y, z, r = s.x, s.y, s.z, s.r
    n = x.shape[0]
    if n == 0:
        return OK
    _save_old(nb, n)
    ncx, ncy, ncz, edge = _cell_grid(s, nb, reach)
    _sort_into_cells(s, nb, ncx, ncy, ncz, edge)
    cap = nb.pj.shape[0]
    cs, order, cell_of = nb.cell_start, nb.order, nb.cell_of
    pi_, pj_, start = nb.pi, nb.pj, nb.start
    cnt = 0
    for i in range(n):
        start[i] = cnt
        xi, yi, zi, ri = x[i], y[i], z[i], r[i]
        fixed_i = s.inv_m[i] == 0.0
        c = cell_of[i]
        cx = c % ncx
        cy = (c // ncx) % ncy
        cz = c // (ncx * ncy)
        for gz in range(max(cz - 1, 0), min(cz + 2, ncz)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ncy)):
                base = (gz * ncy + gy) * ncx
                for p in range(cs[base + max(cx - 1, 0)], cs[base + min(cx + 2, ncx)]):
                    j = order[p]
                    if j <= i or (fixed_i and s.inv_m[j] == 0.0):
                        continue
                    dx = x[j] - xi
                    dy = y[j] - yi
                    dz = z[j] - zi
                    cut = ri + r[j] + reach
                    if dx * dx + dy * dy + dz * dz < cut * cut:
                        if cnt < cap:
                            pi_[cnt] = i
                            pj_[cnt] = j
                        cnt += 1
    start[n] = cnt
    if cnt > cap:
        nb.info[1] = cnt
        _restore_old(nb, n)
        return PAIR_OVERFLOW
    # carry the history of pairs listed before
    for i in range(n):
        a0 = nb.start_old[i]
        a1 = nb.start_old[i + 1]
        for p in range(start[i], start[i + 1]):
            j = pj_[p]
            sx = sy = sz = mx = my = mz = 0.0
            for q in range(a0, a1):
                if nb.pj_old[q] == j:
                    sx, sy, sz = nb.sx_old[q], nb.sy_old[q], nb.sz_old[q]
                    mx, my, mz = nb.mx_old[q], nb.my_old[q], nb.mz_old[q]
                    break
            nb.sx[p] = sx
            nb.sy[p] = sy
            nb.sz[p] = sz
            nb.mx[p] = mx
            nb.my[p] = my
            nb.mz[p] = mz
    for i in range(n):
        s.x_ref[i] = x[i]
        s.y_ref[i] = y[i]
        s.z_ref[i] = z[i]
    nb.info[0] += 1
    return OK


@numba.njit(cache=True)
def build_walls(s, walls, nb, skin):
    """List, wall by wall, the spheres within r + skin of each active plane."""
    x, y, z, r = s.x, s.y, s.z, s.r
    cap = nb.wall_i.shape[0]
    m = 0
    for w in range(walls.px.shape[0]):
        nb.wall_start[w] = m
        nb.wall_ref[w, 0] = walls.px[w]
        nb.wall_ref[w, 1] = walls.py[w]
        nb.wall_ref[w, 2] = walls.pz[w]
        nb.wall_ref[w, 3] = walls.active[w]
        if walls.active[w] == 0:
            continue
        px, py, pz = walls.px[w], walls.py[w], walls.pz[w]
        nx, ny, nz = walls.nx[w], walls.ny[w], walls.nz[w]
        for i in range(x.shape[0]):
            if s.inv_m[i] == 0.0:
                continue            # a fixed sphere feels nothing (and may sit on a plane)
            dist = (x[i] - px) * nx + (y[i] - py) * ny + (z[i] - pz) * nz
            if abs(dist) < r[i] + skin:
                if m < cap:
                    nb.wall_i[m] = i
                m += 1
    nb.wall_start[walls.px.shape[0]] = m
    if m > cap:
        nb.info[5] = m
        return WALL_OVERFLOW
    return OK


@numba.njit(cache=True)
def build_bodies(s, bd, nb, skin):
    """List, body by body, the spheres within bounding radius + r + 2·skin of each body."""
    x, y, z, r = s.x, s.y, s.z, s.r
    cap = nb.body_i.shape[0]
    m = 0
    for b in range(bd.x.shape[0]):
        nb.body_start[b] = m
        cx, cy, cz = bd.x[b], bd.y[b], bd.z[b]
        nb.body_ref[b, 0] = cx
        nb.body_ref[b, 1] = cy
        nb.body_ref[b, 2] = cz
        rb = bounding_radius(bd, b) + 2.0 * skin
        for i in range(x.shape[0]):
            dx = x[i] - cx
            dy = y[i] - cy
            dz = z[i] - cz
            cut = rb + r[i]
            if dx * dx + dy * dy + dz * dz < cut * cut:
                if m < cap:
                    nb.body_i[m] = i
                m += 1
    nb.body_start[bd.x.shape[0]] = m
    if m > cap:
        nb.info[6] = m
        return BODY_OVERFLOW
    return OK


@numba.njit(cache=True)
def rebuild(s, bd, walls, nb, flags, skin, reach):
    """Rebuild what `flags` asks (a sphere rebuild relists walls and bodies too)."""
    if flags & REBUILD_SPHERES:
        res = build_pairs(s, nb, reach)
        if res != OK:
            return res
        flags |= REBUILD_WALLS | REBUILD_BODIES
    if flags & REBUILD_WALLS:
        res = build_walls(s, walls, nb, skin)
        if res != OK:
            return res
    if flags & REBUILD_BODIES:
        res = build_bodies(s, bd, nb, skin)
        if res != OK:
            return res
    return OK
