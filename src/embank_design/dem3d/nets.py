"""Builders for bonds: nets of nodes joined by tension-only strands, cohesive bonds of a packing.

Notes
-----
A net (geogrid, wire mesh) is a grid of node spheres at spacing a joined along its two
directions by net bonds (kernels/bonds.py). Calibration to a product of tensile strength T
[N/m] at failure strain ε_f: a strand carries a strip of width a, so it ruptures at F_f = T·a,
and with d0 = a its stiffness is kn = F_f/(ε_f·d0) (= T/ε_f, whatever the spacing); a net of
width W pulled along one direction then has the product's stiffness T/ε_f per metre of width.

Retention (DESIGN §3a): a sphere of radius R can pass a square opening between four nodes of
radius r_n at spacing a when R + r_n ≤ a/√2 (the opening's centre is a/√2 from each node), so
`largest_passing_radius` = a/√2 − r_n. Spacing ≤ the fill diameter alone does not retain it
when the nodes are thin (r_n < (√2 − 1)·a/2 ≈ 0.21·a).

References
----------
Effeindzourou, A., Chareyre, B., Thoeni, K., Giacomini, A., Kneib, F. (2016). Modelling of
deformable structures in the general framework of the discrete element method. Geotext.
Geomembr. 44(2), 143–156. doi:10.1016/j.geotexmem.2015.07.015
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from embank_design.config import check_range
from embank_design.dem3d.state import BOND_COHESIVE, BOND_NET, Bonds, empty_bonds

# The fill's cohesive bonds take a finite failure strain (DESIGN §5a: the 2D brittle bonds broke
# at 0.013 % strain and the unreinforced section slumped at the formwork's release).
COHESIVE_MIN_FAILURE_STRAIN = 0.01


class NetGrid(NamedTuple):
    """Nodes of a net (node k = iv·n_u + iu at origin + iu·a·u + iv·a·v) and its strands."""

    x: np.ndarray        # node centres [m]
    y: np.ndarray
    z: np.ndarray
    bonds: Bonds         # net bonds, indices offset by first_id
    edge: np.ndarray     # bool, node on the net's boundary (where nets are anchored)


def strand_stiffness(tensile_strength_N_m: float, failure_strain: float, spacing_m: float) -> float:
    """Axial stiffness of one strand of a net calibrated to its product [N/m].

    tensile_strength_N_m : product tensile strength per metre of width [N/m], (0, 1e7]
    failure_strain : strain at rupture [-], (0, 1]
    spacing_m : strand spacing = node spacing = strand length d0 [m], (0, 10]

    kn = T·a/(ε_f·a); the strand ruptures at T·a (`strand_rupture_force`)."""
    t = check_range("tensile_strength_N_m", tensile_strength_N_m, 0.0, 1e7, "N/m", low_open=True)
    ef = check_range("failure_strain", failure_strain, 0.0, 1.0, low_open=True)
    a = check_range("spacing_m", spacing_m, 0.0, 10.0, "m", low_open=True)
    return t * a / (ef * a)


def strand_rupture_force(tensile_strength_N_m: float, spacing_m: float) -> float:
    """Force at which one strand of a net at spacing a ruptures, T·a [N]."""
    t = check_range("tensile_strength_N_m", tensile_strength_N_m, 0.0, 1e7, "N/m", low_open=True)
    a = check_range("spacing_m", spacing_m, 0.0, 10.0, "m", low_open=True)
    return t * a


def largest_passing_radius(spacing_m: float, node_radius_m: float) -> float:
    """Radius of the largest sphere that passes a square opening of the net, a/√2 − r_n [m]
    (negative: nothing passes)."""
    a = check_range("spacing_m", spacing_m, 0.0, 10.0, "m", low_open=True)
    rn = check_range("node_radius_m", node_radius_m, 0.0, 10.0, "m", low_open=True)
    return a / math.sqrt(2.0) - rn


def _unit(name: str, v) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}={v!r} must be a finite 3-vector")
    n = float(np.linalg.norm(a))
    if n == 0.0:
        raise ValueError(f"{name}={v!r} must not be zero")
    return a / n


def net_grid(origin, u_dir, v_dir, n_u: int, n_v: int, spacing_m: float, node_radius_m: float,
             tensile_strength_N_m: float = 50e3, failure_strain: float = 0.11,
             gamma_1_s: float = 0.0, first_id: int = 0) -> NetGrid:
    """A net of n_u × n_v nodes in the plane through `origin` spanned by u_dir and v_dir.

    origin : first node's centre [m]
    u_dir, v_dir : directions of the two strand families (normalised here; not parallel) [-]
    n_u, n_v : nodes along u and v, each in [1, 100000], n_u·n_v ≥ 2
    spacing_m : node spacing = strand length [m], (0, 10]
    node_radius_m : node sphere radius [m], (0, spacing_m] (nodes may touch, not overlap)
    tensile_strength_N_m, failure_strain : the product's strength per width and its strain at
        rupture [N/m], [-] (default: the geogrid of DESIGN §5, 50 kN/m at 11 %)
    gamma_1_s : strand dashpot rate [1/s], [0, 1e9]
    first_id : sphere id of node 0 (the ids `add_spheres` returned for the nodes start here)

    Strands along u and along v all get `strand_stiffness` and break at `failure_strain`."""
    o = np.asarray(origin, dtype=np.float64)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise ValueError(f"origin={origin!r} must be a finite 3-vector [m]")
    u = _unit("u_dir", u_dir)
    v = _unit("v_dir", v_dir)
    if abs(float(u @ v)) > 1.0 - 1e-9:
        raise ValueError(f"u_dir={u_dir!r} and v_dir={v_dir!r} must not be parallel")
    nu = int(check_range("n_u", n_u, 1, 100000))
    nv = int(check_range("n_v", n_v, 1, 100000))
    if nu * nv < 2:
        raise ValueError(f"n_u·n_v={nu * nv} must be at least 2 (a net needs a strand)")
    a = check_range("spacing_m", spacing_m, 0.0, 10.0, "m", low_open=True)
    check_range("node_radius_m", node_radius_m, 0.0, a, "m", low_open=True)
    kn = strand_stiffness(tensile_strength_N_m, failure_strain, a)
    check_range("first_id", first_id, 0, 2**31 - 1)
    iu, iv = np.meshgrid(np.arange(nu), np.arange(nv))        # [n_v, n_u]: node k = iv·n_u + iu
    iu = iu.ravel()
    iv = iv.ravel()
    p = o + a * (iu[:, None] * u + iv[:, None] * v)
    k = np.arange(nu * nv).reshape(nv, nu)
    i_bond = np.concatenate([k[:, :-1].ravel(), k[:-1, :].ravel()])
    j_bond = np.concatenate([k[:, 1:].ravel(), k[1:, :].ravel()])
    d0 = np.linalg.norm(p[j_bond] - p[i_bond], axis=1)
    bonds = net_bonds(i_bond + first_id, j_bond + first_id, d0, kn, failure_strain, gamma_1_s)
    edge = (iu == 0) | (iu == nu - 1) | (iv == 0) | (iv == nv - 1)
    return NetGrid(p[:, 0].copy(), p[:, 1].copy(), p[:, 2].copy(), bonds, edge)


def _indices(i, j) -> tuple[np.ndarray, np.ndarray]:
    ia = np.atleast_1d(np.asarray(i))
    ja = np.atleast_1d(np.asarray(j))
    for name, arr in (("i", ia), ("j", ja)):
        if arr.ndim != 1 or (arr.size and not np.issubdtype(arr.dtype, np.integer)):
            raise ValueError(f"{name} must be a 1-D array of sphere ids (integers), got {arr.dtype} "
                             f"of shape {arr.shape}")
    if ia.shape != ja.shape:
        raise ValueError(f"i and j must have the same length, got {ia.size} and {ja.size}")
    if ia.size and (ia.min() < 0 or ja.min() < 0 or max(ia.max(), ja.max()) > 2**31 - 1):
        raise ValueError("sphere ids i, j must be in [0, 2147483647]")
    same = np.flatnonzero(ia == ja)
    if same.size:
        raise ValueError(f"bond {same[0]} joins sphere {ia[same[0]]} to itself (i == j)")
    return ia.astype(np.int32), ja.astype(np.int32)


def _per_bond(name: str, value, n: int, low: float, high: float, unit: str = "",
              low_open: bool = False) -> np.ndarray:
    """`value` (a scalar or one per bond) as a float array of length n, each in its range."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        check_range(name, float(a), low, high, unit, low_open=low_open)
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or one value per bond ({n}), got shape {a.shape}")
    bad = np.flatnonzero(np.isnan(a) | ((a <= low) if low_open else (a < low)) | (a > high))
    if bad.size:
        check_range(f"{name}[{bad[0]}]", float(a[bad[0]]), low, high, unit, low_open=low_open)
    return a.copy()


def net_bonds(i, j, d0, kn, eps_n, gamma) -> Bonds:
    """Net bonds (tension-only strands) between spheres i[k] and j[k].

    d0 : rest length [m], (0, 100]
    kn : axial stiffness [N/m], (0, 1e14]
    eps_n : strain at rupture (d − d0)/d0 [-], (0, inf] (inf: never breaks)
    gamma : dashpot rate, force = m_eff·gamma·v [1/s], [0, 1e9]
    Each of d0, kn, eps_n, gamma is a scalar or one value per bond."""
    ia, ja = _indices(i, j)
    n = ia.size
    b = empty_bonds(n)
    b.i[:] = ia
    b.j[:] = ja
    b.kind[:] = BOND_NET
    b.d0[:] = _per_bond("d0", d0, n, 0.0, 100.0, "m", low_open=True)
    b.kn[:] = _per_bond("kn", kn, n, 0.0, 1e14, "N/m", low_open=True)
    b.eps_n[:] = _per_bond("eps_n", eps_n, n, 0.0, math.inf, low_open=True)
    b.eps_t[:] = math.inf
    b.gamma[:] = _per_bond("gamma", gamma, n, 0.0, 1e9, "1/s")
    return b


def cohesive_bonds(i, j, d0, kn, kt, eps_n, eps_t, gamma) -> Bonds:
    """Cohesive bonds of the fill between spheres i[k] and j[k] (kernels/bonds.py).

    d0 : reference centre distance, the distance at formation [m], (0, 100]
    kn, kt : normal and shear stiffness [N/m], (0, 1e14] and [0, 1e14]
    eps_n : tensile failure strain (d − d0)/d0 [-], [0.01, inf] (DESIGN §5a: ≥ 1 %)
    eps_t : shear failure strain |s|/d0 [-], (0, inf]
    gamma : dashpot rate of both springs [1/s], [0, 1e9]
    Each is a scalar or one value per bond."""
    ia, ja = _indices(i, j)
    n = ia.size
    b = empty_bonds(n)
    b.i[:] = ia
    b.j[:] = ja
    b.kind[:] = BOND_COHESIVE
    b.d0[:] = _per_bond("d0", d0, n, 0.0, 100.0, "m", low_open=True)
    b.kn[:] = _per_bond("kn", kn, n, 0.0, 1e14, "N/m", low_open=True)
    b.kt[:] = _per_bond("kt", kt, n, 0.0, 1e14, "N/m")
    b.eps_n[:] = _per_bond("eps_n", eps_n, n, COHESIVE_MIN_FAILURE_STRAIN, math.inf)
    b.eps_t[:] = _per_bond("eps_t", eps_t, n, 0.0, math.inf, low_open=True)
    b.gamma[:] = _per_bond("gamma", gamma, n, 0.0, 1e9, "1/s")
    return b


@numba.njit(cache=True)
def _pairs_in_cells(x, y, z, r, gap, lo, cell, nc, count_only, out_i, out_j, out_d):
    n = x.shape[0]
    ncx, ncy, ncz = nc[0], nc[1], nc[2]
    cid = np.empty(n, dtype=np.int64)
    for k in range(n):
        cx = min(int((x[k] - lo[0]) / cell), ncx - 1)
        cy = min(int((y[k] - lo[1]) / cell), ncy - 1)
        cz = min(int((z[k] - lo[2]) / cell), ncz - 1)
        cid[k] = (cz * ncy + cy) * ncx + cx
    order = np.argsort(cid, kind="mergesort")
    start = np.zeros(ncx * ncy * ncz + 1, dtype=np.int64)
    for k in range(n):
        start[cid[k] + 1] += 1
    for c in range(ncx * ncy * ncz):
        start[c + 1] += start[c]
    m = 0
    for a in range(n):
        ca = cid[a]
        ax = ca % ncx
        ay = (ca // ncx) % ncy
        az = ca // (ncx * ncy)
        for oz in range(max(az - 1, 0), min(az + 2, ncz)):
            for oy in range(max(ay - 1, 0), min(ay + 2, ncy)):
                for ox in range(max(ax - 1, 0), min(ax + 2, ncx)):
                    c = (oz * ncy + oy) * ncx + ox
                    for q in range(start[c], start[c + 1]):
                        b = order[q]
                        if b <= a:
                            continue
                        dx = x[b] - x[a]
                        dy = y[b] - y[a]
                        dz = z[b] - z[a]
                        dsq = dx * dx + dy * dy + dz * dz
                        lim = r[a] + r[b] + gap
                        if dsq <= lim * lim:
                            if not count_only:
                                out_i[m] = a
                                out_j[m] = b
                                out_d[m] = math.sqrt(dsq)
                            m += 1
    return m


def touching_pairs(x, y, z, r, gap_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All pairs (i < j) of spheres whose surfaces are at most gap_m apart (overlapping
    included), by a cell list: O(N) for a packing.

    x, y, z : centres [m]; r : radii [m], > 0; gap_m : largest surface gap [m], [0, 100]
    Returns (i, j, centre distance d [m]), ordered by i then by j's cell; d serves as the
    bonds' d0 (`cohesive_bonds(i, j, d, ...)` bonds a packing force-free)."""
    xa, ya, za, ra = (np.ascontiguousarray(a, dtype=np.float64) for a in (x, y, z, r))
    n = xa.size
    if not (ya.size == za.size == ra.size == n) or xa.ndim != 1:
        raise ValueError(f"x, y, z, r must be 1-D of one length, got {xa.shape}, {ya.shape}, "
                         f"{za.shape}, {ra.shape}")
    gap = check_range("gap_m", gap_m, 0.0, 100.0, "m")
    if n == 0:
        return np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0)
    if not np.all(np.isfinite(xa) & np.isfinite(ya) & np.isfinite(za)):
        raise ValueError("sphere centres x, y, z must be finite")
    bad = np.flatnonzero(~(ra > 0.0) | ~np.isfinite(ra))
    if bad.size:
        check_range(f"r[{bad[0]}]", float(ra[bad[0]]), 0.0, 100.0, "m", low_open=True)
    lo = np.array([xa.min(), ya.min(), za.min()])
    ext = np.array([xa.max(), ya.max(), za.max()]) - lo
    cell = 2.0 * ra.max() + gap
    # a sparse cloud: coarser cells, so that the grid has no more cells than ~8 per sphere
    while np.prod(np.floor(ext / cell) + 1.0) > 8.0 * n + 64:
        cell *= 1.5
    nc = (np.floor(ext / cell) + 1).astype(np.int64)
    empty_i = np.zeros(0, np.int32)
    empty_d = np.zeros(0)
    m = _pairs_in_cells(xa, ya, za, ra, gap, lo, cell, nc, True, empty_i, empty_i, empty_d)
    out_i = np.empty(m, np.int32)
    out_j = np.empty(m, np.int32)
    out_d = np.empty(m)
    _pairs_in_cells(xa, ya, za, ra, gap, lo, cell, nc, False, out_i, out_j, out_d)
    return out_i, out_j, out_d
