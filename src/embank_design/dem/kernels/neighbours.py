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


@numba.njit(cache=True)
def build(d, nb, bonds, skin):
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
