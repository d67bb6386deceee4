"""Verlet half neighbour list built from a cell list by counting sort (O(N), no allocation).

A pair (i, j), i < j, is listed when the gap between the disks is below `skin`. The list is
rebuilt when a disk has moved more than skin/2 since the last build, so no contact can be
missed in between. Shear history is carried from the old list to the new one.

Walls get the same treatment: at each rebuild every active wall lists the disks whose centre is
nearer to its segment than r + skin, so the wall kernel visits those only instead of every disk.
Walls are fixed during a chunk but may be moved, switched or added between chunks; a wall that
moved more than skin/4 since it was listed, or was switched, has the walls listed anew at the
start of the next chunk (`walls_moved`; the disk list is not rebuilt for it, so the pairs'
order and the numbers stay as they were).
"""

import numba


@numba.njit(cache=True)
def needs_rebuild(d, skin):
    """True if any disk moved more than skin/2 since the last rebuild."""
    lim2 = 0.25 * skin * skin
    x, y, x_ref, y_ref = d.x, d.y, d.x_ref, d.y_ref
    for i in range(x.shape[0]):
        dx = x[i] - x_ref[i]
        dy = y[i] - y_ref[i]
        if dx * dx + dy * dy > lim2:
            return True
    return False


# Speed notes (the list is bitwise that of the plain form, tests/plain_kernels.py): arrays are
# taken out of the NamedTuples once, indices read from arrays are cast to unsigned, disk i's
# values live in locals, and a candidate's tests (index, distance, clump, fixed pair) are all
# filters, so taking them in another order lists the same pairs in the same slots.
@numba.njit(cache=True)
def build(d, nb, bonds, skin):
    """Rebuild the half list. Returns 0, or 1 if a disk had more than K partners: then the list
    is left as it was (partners and shear histories) for a rebuild after the rows are grown."""
    x, y, r, clump, inv_m = d.x, d.y, d.r, d.clump, d.inv_m
    nb_j, nb_n, nb_fs, nb_bond = nb.j, nb.n, nb.fs, nb.bond
    j_old, n_old, fs_old = nb.j_old, nb.n_old, nb.fs_old
    cell_of, order, cell_start, cell_fill, disk_bonds = nb.cell_of, nb.order, nb.cell_start, nb.cell_fill, nb.disk_bonds
    b_i, b_j = bonds.i, bonds.j
    n = x.shape[0]
    kmax = nb_j.shape[1]
    kb_max = disk_bonds.shape[1]
    if n == 0:
        return 0
    # keep the old list for history transfer
    for i in range(n):
        ni = nb_n[i]
        n_old[i] = ni
        for k in range(ni):
            j_old[i, k] = nb_j[i, k]
            fs_old[i, k] = nb_fs[i, k]
    # grid over the current bounding box
    rmax = 0.0
    xmin = x[0]
    xmax = x[0]
    ymin = y[0]
    ymax = y[0]
    for i in range(n):
        if r[i] > rmax:
            rmax = r[i]
        xmin = min(xmin, x[i])
        xmax = max(xmax, x[i])
        ymin = min(ymin, y[i])
        ymax = max(ymax, y[i])
    cell = 2.0 * rmax + skin
    ncell_max = cell_fill.shape[0]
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
        cell_start[c] = 0
    for i in range(n):
        cx = int((x[i] - xmin) / cell)
        cy = int((y[i] - ymin) / cell)
        c = cy * nx + cx
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
        cell_fill[c] = cell_start[c]
    for i in range(n):
        c = cell_of[i]
        order[cell_fill[c]] = i
        cell_fill[c] += 1
    # half list over the 3x3 block of cells
    overflow = 0
    for i in range(n):
        nb_n[i] = 0
    for i in range(n):
        c = cell_of[i]
        cx = c % nx
        cy = c // nx
        ci = clump[i]
        xi = x[i]
        yi = y[i]
        ri = r[i]
        fixed_i = inv_m[i] == 0.0 and ci < 0
        ki = 0
        ni_old = n_old[i]
        for oy in range(-1, 2):
            yy = cy + oy
            if yy < 0 or yy >= ny:
                continue
            for ox in range(-1, 2):
                xx = cx + ox
                if xx < 0 or xx >= nx:
                    continue
                cc = yy * nx + xx
                for s in range(cell_start[cc], cell_start[cc + 1]):
                    j = numba.uint32(order[s])
                    # j > i and near, in one test: half the candidates fail the index test at
                    # random, a branch the predictor misses; the distance is cheap to take anyway
                    dx = x[j] - xi
                    dy = y[j] - yi
                    cut = ri + r[j] + skin
                    if (j > i) & (dx * dx + dy * dy < cut * cut):
                        cj = clump[j]
                        if ci >= 0 and cj == ci:
                            continue
                        if fixed_i and inv_m[j] == 0.0 and cj < 0:
                            continue  # two fixed disks never interact
                        k = ki
                        if k >= kmax:
                            overflow = 1
                            continue
                        nb_j[i, k] = j
                        # carry shear history
                        fs = 0.0
                        for ko in range(ni_old):
                            if j_old[i, ko] == j:
                                fs = fs_old[i, ko]
                                break
                        nb_fs[i, k] = fs
                        # contact bond on this pair?
                        bid = -1
                        for kb in range(kb_max):
                            b = disk_bonds[i, kb]
                            if b < 0:
                                break
                            bi = b_i[b]
                            bj = b_j[b]
                            if (bi == i and bj == j) or (bi == j and bj == i):
                                bid = b
                                break
                        nb_bond[i, k] = bid
                        ki = k + 1
                        nb_n[i] = ki
    if overflow:
        # give back the list this build started from, so that the build after the rows are
        # grown carries every pair's shear history from it (the overflowing pairs' included);
        # the bond ids are left as written, the next build sets them
        for i in range(n):
            ni = n_old[i]
            nb_n[i] = ni
            for k in range(ni):
                nb_j[i, k] = j_old[i, k]
                nb_fs[i, k] = fs_old[i, k]
    for i in range(n):
        d.x_ref[i] = x[i]
        d.y_ref[i] = y[i]
    nb.info[0] += 1
    nb.info[1] = overflow
    return overflow


@numba.njit(cache=True)
def build_wall_list(d, walls, nb, skin):
    """List per active wall the disks within r + skin of its segment, and those still carrying
    shear history on it (so that its release is booked as before). Returns the number of
    (wall, disk) entries; more than `nb.wall_i` holds means it must be grown and called again.

    Distances are taken from the disks' positions at the last rebuild (x_ref: the same as now
    right after `build`), from which a disk travels less than skin/2 before the next one; a wall
    moves less than skin/4 before it is listed again, so an unlisted disk cannot reach it. Fixed
    disks are listed too (the kernel skips them), so that freeing one needs no new list."""
    n = d.x.shape[0]
    cap = nb.wall_i.shape[0]
    m = 0
    for w in range(walls.x0.shape[0]):
        nb.wall_start[w] = m
        x0 = walls.x0[w]
        y0 = walls.y0[w]
        ex = walls.x1[w] - x0
        ey = walls.y1[w] - y0
        nb.wall_ref[w, 0] = x0
        nb.wall_ref[w, 1] = y0
        nb.wall_ref[w, 2] = walls.x1[w]
        nb.wall_ref[w, 3] = walls.y1[w]
        nb.wall_ref[w, 4] = walls.active[w]
        if walls.active[w] == 0:
            continue
        L2 = ex * ex + ey * ey
        for i in range(n):
            px = d.x_ref[i] - x0
            py = d.y_ref[i] - y0
            s = 0.0
            if L2 > 0.0:
                s = min(1.0, max(0.0, (px * ex + py * ey) / L2))
            dx = px - s * ex
            dy = py - s * ey
            cut = d.r[i] + skin
            if dx * dx + dy * dy < cut * cut or nb.wall_fs[i, w] != 0.0:
                if m < cap:
                    nb.wall_i[m] = i
                m += 1
    nb.wall_start[walls.x0.shape[0]] = m
    return m


@numba.njit(cache=True)
def walls_moved(walls, nb, lim):
    """True if a wall was switched, or an end of it moved more than `lim`, since it was listed."""
    lim2 = lim * lim
    for w in range(walls.x0.shape[0]):
        if nb.wall_ref[w, 4] != walls.active[w]:
            return True
        d0 = (walls.x0[w] - nb.wall_ref[w, 0]) ** 2 + (walls.y0[w] - nb.wall_ref[w, 1]) ** 2
        d1 = (walls.x1[w] - nb.wall_ref[w, 2]) ** 2 + (walls.y1[w] - nb.wall_ref[w, 3]) ** 2
        if d0 > lim2 or d1 > lim2:
            return True
    return False
