"""Measured outputs of a 3D impact on a segment (DESIGN §6, "In 3D"), from the states before and
after and the block's history. The 2D definitions (impact/metrics.py) carried to the segment.

Definitions
-----------
uphill_penetration_m : the footprint on the section z = 0 (the block's centre plane): the
    material in the strip z < SECTION_STRIP (in fill radii r_max) from the centre plane is
    profiled in strips along the original uphill face, as in 2D (metrics.FootprintDepth); the
    footprint is the largest increase of the outermost material's depth, orthogonal to the
    face, within one block size of the impact point. In the full model (block at z = z_c) the
    strip is |z − z_c| < SECTION_STRIP·r_max.
crater map : the same depth increase over (distance up the face, z), bins of MAP_BIN_M.
downhill_displacement_m : the downhill facing's outward displacement orthogonal to the
    original face, averaged per bin of MAP_BIN_M × MAP_BIN_M over (height, z) (a bin holds
    about two nodes each way: one node knocked loose is not the face moving, as the 2D
    three-disk average); the largest bin, its height (`_height_m`) and z (`_z_m`).
downhill_displacement_width_m : the width along z over which the face moved more than a third
    of that largest value (the largest over height at each z); in the half model the width of
    the whole embankment, twice the half segment's (the face's motion is symmetric about the
    block's plane).
crest_settlement_m : 90th percentile of the settlement of the spheres that formed the crest
    (within two r_max of the fill's top), over the whole segment.
ruptured layer : a geogrid is ruptured where its strands across the section (along x, the ones
    that carry the block's push to the facing) are broken over a width along z at least one
    block size, in one column of strands (a tear through the net, not a few strands here and
    there); in the half model the width is twice the half net's.
collapsed : metrics.is_collapsed (the 2D rule), with these measures.
"""

from __future__ import annotations

import math

import numpy as np

from embank_design.config import CaseSpec
from embank_design.dem3d import state as st
from embank_design.impact.metrics import FootprintDepth, surface_profile

SECTION_STRIP = 2.0      # the section z = 0 is the strip z < this × r_max [-]
MAP_BIN_M = 0.2          # bins of the crater and downhill maps [m]
MATERIAL_GROUPS = (st.GROUP_SOIL, st.GROUP_GEOGRID, st.GROUP_FACING)


def face_frames(case: CaseSpec):
    """(n_in uphill, t_up uphill, n_out downhill) unit vectors in (x, y)."""
    g = case.embankment.geometry
    a = math.radians(g.uphill_face_deg)
    d = math.radians(g.downhill_face_deg)
    return (np.array([math.sin(a), -math.cos(a)]), np.array([math.cos(a), math.sin(a)]),
            np.array([math.sin(d), math.cos(d)]))


def in_section(z: np.ndarray, z_c: float, r_max_m: float) -> np.ndarray:
    """Spheres of the section through the block's plane z_c (the strip of SECTION_STRIP·r_max)."""
    return np.abs(z - z_c) < SECTION_STRIP * r_max_m


class SectionFootprint:
    """The footprint depth (uphill_penetration_m) on the section z = z_c for any later state,
    against the state `before` (arrays x, y, z, r of the material spheres)."""

    def __init__(self, case: CaseSpec, before: dict, z_c: float, r_max_m: float):
        self.z_c, self.r_max = z_c, r_max_m
        sel = in_section(before["z"], z_c, r_max_m)
        self.inner = FootprintDepth(case, {"xy": np.c_[before["x"], before["y"]][sel],
                                           "r": before["r"][sel]}, 2.0 * r_max_m)

    def __call__(self, x, y, z, r) -> float:
        sel = in_section(z, self.z_c, self.r_max)
        return self.inner(np.c_[x, y][sel], r[sel])


def crater_map(case: CaseSpec, before: dict, after: dict, z_c: float, half_length_m: float,
               full: bool) -> dict:
    """Depth increase of the uphill surface over (distance up the face s, z) [m]: bins of
    MAP_BIN_M, within 1.5 block sizes of the impact point along the face. Returns s and z bin
    centres and the map (NaN where a bin holds no material)."""
    n_in, t_up, _ = face_frames(case)
    g = case.embankment.geometry
    h = case.impact_height_m
    s_imp = float(np.array([h / math.tan(math.radians(g.uphill_face_deg)), h]) @ t_up)
    half = 1.5 * case.block.size_m
    s_bins = np.arange(s_imp - half, s_imp + half + MAP_BIN_M, MAP_BIN_M)
    z_lo = z_c - half_length_m if full else 0.0
    z_hi = z_c + half_length_m if full else half_length_m
    z_bins = np.arange(z_lo, z_hi + 1e-9, MAP_BIN_M)
    out = np.full((len(z_bins) - 1, len(s_bins) - 1), np.nan)
    for k in range(len(z_bins) - 1):
        p = []
        for st_ in (before, after):
            sel = (st_["z"] >= z_bins[k]) & (st_["z"] < z_bins[k + 1])
            p.append(surface_profile(np.c_[st_["x"], st_["y"]][sel], st_["r"][sel], n_in, t_up,
                                     s_bins))
        out[k] = p[1] - p[0]
    return {"s_m": 0.5 * (s_bins[1:] + s_bins[:-1]), "z_m": 0.5 * (z_bins[1:] + z_bins[:-1]),
            "depth_m": out}


def downhill_map(case: CaseSpec, xyz0: np.ndarray, xyz1: np.ndarray, z_range: tuple) -> dict:
    """Outward displacement of the downhill facing nodes (rows of xyz0 → xyz1), orthogonal to
    the original face, averaged per bin of about MAP_BIN_M over (height, z); the z bins divide
    z_range (the segment's length: the nets' end rows just outside it fall in the end bins).
    Returns the height and z bin centres and the map [m] (NaN where a bin holds no node)."""
    _, _, n_out = face_frames(case)
    u = (xyz1[:, :2] - xyz0[:, :2]) @ n_out
    y_bins = np.arange(0.0, xyz0[:, 1].max() + MAP_BIN_M, MAP_BIN_M)
    z_lo, z_hi = z_range
    z_bins = np.linspace(z_lo, z_hi, max(int(math.ceil((z_hi - z_lo) / MAP_BIN_M - 1e-9)), 1) + 1)
    ky = np.clip(np.digitize(xyz0[:, 1], y_bins) - 1, 0, len(y_bins) - 2)
    kz = np.clip(np.digitize(xyz0[:, 2], z_bins) - 1, 0, len(z_bins) - 2)
    total = np.zeros((len(y_bins) - 1, len(z_bins) - 1))
    count = np.zeros_like(total)
    np.add.at(total, (ky, kz), u)
    np.add.at(count, (ky, kz), 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1.0), np.nan)
    return {"height_m": 0.5 * (y_bins[1:] + y_bins[:-1]), "z_m": 0.5 * (z_bins[1:] + z_bins[:-1]),
            "displacement_m": mean}


def downhill_displacement(dmap: dict, full: bool) -> dict:
    """The largest bin of `downhill_map`, where it is, and the width along z over which the face
    moved more than a third of it (twice the half segment's in the half model) [m]."""
    u = dmap["displacement_m"]
    if not np.isfinite(u).any():
        return {"downhill_displacement_m": 0.0, "downhill_displacement_height_m": 0.0,
                "downhill_displacement_z_m": 0.0, "downhill_displacement_width_m": 0.0}
    k = np.nanargmax(u)
    iy, iz = np.unravel_index(k, u.shape)
    peak = float(max(u[iy, iz], 0.0))
    by_z = np.nanmax(np.where(np.isfinite(u), u, -np.inf), axis=0)
    dz = float(np.median(np.diff(dmap["z_m"]))) if len(dmap["z_m"]) > 1 else MAP_BIN_M
    width = float(np.sum(by_z > peak / 3.0)) * dz if peak > 0 else 0.0
    return {"downhill_displacement_m": peak,
            "downhill_displacement_height_m": float(dmap["height_m"][iy]),
            "downhill_displacement_z_m": float(dmap["z_m"][iz]),
            "downhill_displacement_width_m": width * (1.0 if full else 2.0)}


def crest_settlement(y0: np.ndarray, y1: np.ndarray) -> float:
    return float(max(np.percentile(y0 - y1, 90), 0.0)) if len(y0) else 0.0


def torn_width(net_ids: np.ndarray, bonds_i: np.ndarray, bonds_j: np.ndarray,
               newly_broken: np.ndarray, spacing_z_m: float) -> float:
    """Largest width along z [m] over which one column of a net's strands along x (u) is broken.

    net_ids : node ids of the net, shape (n_v rows along z, n_u columns along x)
    bonds_i, bonds_j, newly_broken : the bonds and which broke in this impact
    """
    n_v, n_u = net_ids.shape
    pos = {int(n): (iv, iu) for (iv, iu), n in np.ndenumerate(net_ids)}
    cols = np.zeros(max(n_u - 1, 1))
    for b in np.flatnonzero(newly_broken):
        pi, pj = pos.get(int(bonds_i[b])), pos.get(int(bonds_j[b]))
        if pi is None or pj is None or pi[0] != pj[0]:
            continue            # not this net's, or a strand along z
        cols[min(pi[1], pj[1])] += 1.0
    return float(cols.max()) * spacing_z_m


def block_depth(corners_xy: np.ndarray, n_in: np.ndarray, radius_m: float = 0.0) -> float:
    """Deepest point of the block below the original uphill face line [m]: corners of a box
    (radius 0) or the centre of a sphere with its radius."""
    return float(np.max(corners_xy @ n_in) + radius_m)
