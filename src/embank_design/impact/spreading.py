"""Slice model D: the slice widens away from the impact (out-of-plane load spreading).

A block hitting a long embankment loads a patch as wide as the block; behind and around it the
loaded zone widens, because the fill beside the slice carries the load too. Model D represents
that by a slice whose out-of-plane width grows with the distance from the impact patch:

    w(p) = b + 2·tan(alpha)·dist(p, patch),   s(p) = w(p)/b

with b the block size, the patch the block-high strip of the uphill face centred at the impact
height, and alpha the spreading angle (the structure parameter; prior 30°, between the 2:1
load spread of foundation practice, 26.6°, and 45°). It is the 2D analogue of the truncated-cone
models of foundation dynamics (Wolf 1994): a wider part of the slice is more massive, stiffer
and stronger in proportion, so a stress wave and the pushed mass spread as in 3D while the
block meets the fill's own width at the face.

Applied to the built section as one factor per disk: mass ×s (so weight ×s), contact stiffness
×s through materials binned by s (the series rule of dem/materials.py then gives a pair the
harmonic mean of its two factors), bonds' stiffness and strength and every stored force
(contact, wall, rolling and bond history) × the pair's harmonic mean. The static state stays a
static state up to the gradient of s across a disk; a short re-equilibration takes the rest.
The block keeps s = 1: its section and density are the true ones (as model C), and totals are
per metre × b.

References
----------
Wolf, J. P. (1994). Foundation Vibration Analysis Using Simple Physical Models. Prentice Hall.
"""

from __future__ import annotations

import math

import numpy as np

from embank_design.config import GeometrySpec
from embank_design.dem.materials import Material
from embank_design.dem.model import Model

N_BINS = 32          # material bins of s (geometric): neighbouring bins differ by a few %
SETTLE_S = 0.3       # longest re-equilibration after the scaling [s]


def spreading_scale(x: np.ndarray, y: np.ndarray, g: GeometrySpec, impact_height_m: float,
                    block_size_m: float, alpha_deg: float) -> np.ndarray:
    """s = w/b at points (x, y): 1 on the impact patch, 1 + 2·tan(alpha)·distance/b away from it."""
    h0 = max(impact_height_m - 0.5 * block_size_m, 0.0)
    h1 = min(impact_height_m + 0.5 * block_size_m, g.height_m)
    p0 = np.array([g.uphill_face_x(h0), h0])
    p1 = np.array([g.uphill_face_x(h1), h1])
    e = p1 - p0
    t = np.clip(((x - p0[0]) * e[0] + (y - p0[1]) * e[1]) / float(e @ e), 0.0, 1.0)
    dist = np.hypot(x - (p0[0] + t * e[0]), y - (p0[1] + t * e[1]))
    return 1.0 + 2.0 * math.tan(math.radians(alpha_deg)) * dist / block_size_m


def _harmonic(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return 2.0 * a * b / (a + b)


def apply_spreading(model: Model, s: np.ndarray, scaled: np.ndarray) -> np.ndarray:
    """Scale the disks where `scaled` is True by s (mass, contact material, bonds, stored forces).
    Returns the factor each disk got (1 where not scaled, the bin value where scaled)."""
    d = model.disks
    n = len(d.x)
    if s.shape != (n,) or scaled.shape != (n,):
        raise ValueError(f"one factor and one flag per disk ({n}) needed, got {s.shape}, {scaled.shape}")
    if np.any(s[scaled] < 1.0):
        raise ValueError(f"spreading factors must be >= 1, got min {s[scaled].min():g}")
    table = model.materials
    bins = np.exp(np.linspace(0.0, math.log(max(float(s[scaled].max(initial=1.0)), 1.0 + 1e-9)), N_BINS))
    k_bin = np.abs(np.log(s)[:, None] - np.log(bins)[None, :]).argmin(axis=1)
    factor = np.where(scaled, bins[k_bin], 1.0)

    # contact materials: one per (material, bin) in use; pair overrides repeated for the bins
    base_mats = list(table.materials)
    base_overrides = {k: dict(v) for k, v in table.overrides.items()}
    new_mat = d.mat.copy()
    variants: dict[int, dict[int, int]] = {}     # base id -> {bin: new id}
    for a in np.unique(d.mat[scaled]):
        ma = base_mats[a]
        variants[int(a)] = {}
        for kb in np.unique(k_bin[scaled & (d.mat == a)]):
            f = float(bins[kb])
            vid = table.add(Material(f"{ma.name}@s{f:.4f}", ma.kn_N_m * f, ma.ks_N_m * f, ma.mu, ma.beta_n,
                                     ma.beta_t, ma.gamma_n, ma.gamma_t, ma.mu_r))
            variants[int(a)][int(kb)] = vid
            new_mat[scaled & (d.mat == a) & (k_bin == kb)] = vid
    ids_of = {a: [(a, 1.0)] + [(v, float(bins[kb])) for kb, v in vs.items()] for a, vs in variants.items()}
    for (a, b), vals in base_overrides.items():
        for va, fa in ids_of.get(a, [(a, 1.0)]):
            for vb, fb in ids_of.get(b, [(b, 1.0)]):
                if (va, vb) == (a, b):
                    continue
                h = 2.0 * fa * fb / (fa + fb)
                table.overrides.setdefault((va, vb), {}).update(
                    {k: (v * h if k in ("kn", "ks") else v) for k, v in vals.items()})
    d.mat[:] = new_mat
    model._mats = None

    # mass (weight follows); fixed disks keep inv_m = 0
    free = d.inv_m > 0.0
    d.m[:] *= factor
    d.inv_m[free] /= factor[free]
    d.inv_I[free] /= factor[free]

    # bonds and stored forces: the pair's harmonic mean
    b = model.bonds
    if len(b.i):
        hb = _harmonic(factor[b.i], factor[b.j])
        for arr in (b.kn, b.ks, b.sn, b.ss, b.fn, b.fs, b.mom):
            arr *= hb
    nb = model.nb
    if nb is not None and len(nb.n) == n:
        listed = np.arange(nb.j.shape[1]) < nb.n[:, None]
        ii = np.nonzero(listed)[0]
        hp = _harmonic(factor[ii], factor[nb.j[listed]])
        nb.fs[listed] *= hp
        nb.wall_fs[:] *= factor[:, None]
    roll = model.roll
    if roll.mr.shape[0] == n:   # rolling moments sit in the slots of the pairs last seen
        seen = np.arange(roll.mr.shape[1]) < roll.n_seen[:, None]
        roll.mr[seen] *= _harmonic(factor[np.nonzero(seen)[0]], factor[roll.j_seen[seen]])
    model._forces_valid = False
    return factor
