"""Bring a built embankment to an impact case's materials and put the block in front of it."""

from __future__ import annotations

import math

import numpy as np

from embank_design.config import CaseSpec
from embank_design.dem.materials import Material
from embank_design.embankment.builder import ROLE_SOIL, Built, settle
from embank_design.embankment.materials import MaterialSet
from embank_design.impact.block import add_block, outline_points

CLEARANCE_M = 0.01   # gap between block and face at the start [m]
PREP_SETTLE_S = 0.5   # longest re-equilibration after the stiffness change [s]


def set_fill_stiffness(built: Built, mats: MaterialSet) -> None:
    """Fill, geogrid and facing contacts and the fill's bonds at the set's stiffness, strength
    and damping; the block and base materials at the set's values."""
    model = built.model
    kn, ks, beta = mats.soil_kn_N_m, mats.soil_ks_N_m, mats.beta_n
    model.add_material(Material("soil", kn, ks, mats.soil_mu, beta, beta, mu_r=mats.soil_rolling_mu))
    model.add_material(Material("geogrid", kn, ks, mats.soil_geogrid_mu, beta, beta))
    model.add_material(Material("facing", kn, ks, mats.soil_mu, beta, beta))
    model.add_material(Material("block", mats.block_kn_N_m, mats.block_kn_N_m, mats.block_mu, beta, beta))
    model.add_material(Material("wall", mats.wall_kn_N_m, mats.wall_kn_N_m, mats.soil_mu, beta, beta))
    model.set_pair("soil", "geogrid", mu=mats.soil_geogrid_mu)
    model.set_pair("soil", "soil", mu=mats.soil_mu, mu_r=mats.soil_rolling_mu)
    model.set_pair("soil", "facing", mu=mats.soil_mu)
    # a block rolling on the fill or the ground meets the fill's rolling resistance (rockfall
    # codes use a rolling friction of 0.3–0.6 on soil), so a rebounding block comes to rest
    model.set_pair("soil", "block", mu_r=mats.soil_rolling_mu)
    b, d = model.bonds, model.disks
    soil = np.nonzero(built.bond_role == ROLE_SOIL)[0]
    t = model.mats
    kn_new = t.kn[d.mat[b.i[soil]], d.mat[b.j[soil]]]
    # a stiffness change keeps each bond's force: its reference distance moves so that
    # kn_new·(dist − d0_new) = kn_old·(dist − d0_old) (the shear force is stored, so it stays)
    dist = np.hypot(d.x[b.j[soil]] - d.x[b.i[soil]], d.y[b.j[soil]] - d.y[b.i[soil]])
    changed = b.kn[soil] != kn_new
    b.d0[soil] = np.where(changed, dist - b.kn[soil] * (dist - b.d0[soil]) / kn_new, b.d0[soil])
    b.kn[soil] = kn_new
    b.ks[soil] = t.ks[d.mat[b.i[soil]], d.mat[b.j[soil]]]
    strength = mats.soil_cohesion_Pa * mats.bond_strength_scale * (d.r[b.i[soil]] + d.r[b.j[soil]])
    b.sn[soil] = strength
    b.ss[soil] = strength
    model._forces_valid = False


def prepare(built: Built, mats: MaterialSet) -> None:
    """The case's materials, then re-equilibrate under gravity with local damping (DESIGN §5).
    Bonds broken by this preparation are counted (`prep_broken_bonds`); with the fill built at
    the set's stiffness there should be none."""
    broken0 = int(np.sum(built.model.bonds.broken))
    set_fill_stiffness(built, mats)
    built.model.set_phase(local_damping=0.7, dt_safety=0.25)
    built.info["prep_unbalanced_force_ratio"] = settle(built.model, PREP_SETTLE_S, ratio=1e-3)
    built.info["prep_broken_bonds"] = int(np.sum(built.model.bonds.broken)) - broken0


def place_block(built: Built, case: CaseSpec, block, member_r_m: float) -> int:
    """The slice block (impact/slice.py) centred at the impact height, just clear of the
    (actual) uphill surface."""
    g = case.embankment.geometry
    a = math.radians(g.uphill_face_deg)
    n_in = np.array([math.sin(a), -math.cos(a)])
    d = built.model.disks
    h = case.impact_height_m
    pts = outline_points(block, member_r_m) + [0.0, h]
    lead = float(np.max(pts @ n_in + member_r_m))  # deepest block point if its centre were at x = 0
    band = np.abs(d.y - h) < 0.5 * block.size_m + 0.2
    surface = float(np.min(np.c_[d.x, d.y][band] @ n_in - d.r[band])) if band.any() else 0.0
    x = (surface - CLEARANCE_M - lead) / n_in[0]
    return add_block(built.model, block, (x, h), member_r_m)
