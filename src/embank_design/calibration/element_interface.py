"""Interface element tests: direct shear of fill on a geogrid chain, and chain tension.

Direct shear: a geogrid chain (embankment/chains.py, the builder's chain disks) lies under a box
of fill held by fixed side walls and a servo-controlled top wall (normal stress sigma_n). The
chain is moved sideways at constant speed (prescribed motion, so the contact law sees the
relative sliding); the shear stress on the interface is the fill's force on the chain over the
box length. Apparent interface friction = peak tau / sigma_n, the 2D counterpart of the seed's
0.46 × 0.65 (seed §3.2). No cohesion bonds here: the target is a friction.

Tension: a straight chain held at one end and pulled at the other at a constant slow speed;
the force in the chain and its strain at the first bond rupture (target: 50 kN/m at ~11 %).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from embank_design.calibration.element_sample import (BOTTOM, CHUNK, FINE_STEP, LEFT, RIGHT, SHEAR_DAMPING, TOP,
                                                      Box, consolidate, fill_materials)
from embank_design.config import check_range
from embank_design.dem import state as st
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.embankment import compaction
from embank_design.embankment.chains import add_chain, chain_bond_parameters, points_along
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

SHEAR_SPEED_M_S = 0.005    # chain speed in direct shear [m/s]
SHEAR_TRAVEL = 0.08        # chain travel, in box lengths [-]


def direct_shear(mats: MaterialSet, res: Resolution, sigma_n_kPa: float, length_m: float, height_m: float,
                 rng: np.random.Generator) -> pd.DataFrame:
    """Shear curve (displacement_m, tau_kPa, sigma_n_kPa) of fill on a geogrid chain."""
    check_range("sigma_n_kPa", sigma_n_kPa, 0.0, 2000.0, "kPa", low_open=True)
    check_range("box length_m", length_m, 6.0 * res.soil_r_max_m, 20.0, "m")
    check_range("box height_m", height_m, 4.0 * res.soil_r_max_m, 20.0, "m")
    rc = res.chain_r_m
    model = Model(gravity_m_s2=0.0, skin_m=0.5 * res.soil_r_min_m)
    fill_materials(model, mats)
    model.add_material(Material("geogrid", mats.soil_kn_N_m, mats.soil_ks_N_m, mats.soil_geogrid_mu))
    model.set_pair("soil", "geogrid", mu=mats.soil_geogrid_mu)
    travel = SHEAR_TRAVEL * length_m
    pts = points_along((-2.0 * travel - 4 * rc, 0.0), (length_m + 4 * rc, 0.0), rc)
    chain, _ = add_chain(model, pts, rc, mats.geogrid_density_kg_m3, "geogrid", st.GROUP_GEOGRID,
                         chain_bond_parameters(rc, mats.geogrid_strength_N_m, mats.geogrid_rupture_strain),
                         fixed=True)
    y0 = rc + 0.3 * res.soil_r_min_m       # side walls end just above the chain: no disk passes
    big = 10.0 * length_m
    ids = (model.add_wall((-big, -big), (big, -big), "platen"),   # unused bottom (the chain is the floor)
           model.add_wall((-big, y0 + height_m), (big, y0 + height_m), "platen"),
           model.add_wall((0.0, y0), (0.0, big), "platen"),
           model.add_wall((length_m, y0), (length_m, big), "platen"))
    box = Box(model, ids)
    x, y = compaction.lattice_points(lambda _y: (0.0, length_m), rc, y0 + height_m, res.soil_r_max_m, rng)
    r = compaction.radii(len(x), res.soil_r_min_m, res.soil_r_max_m, rng)
    model.add_disks(x, y, r, mats.soil_density_kg_m3, "soil", st.GROUP_SOIL)
    target = {TOP: sigma_n_kPa * 1e3}
    with compaction.frictionless(model, mats.soil_mu, mats.soil_rolling_mu, partners=("geogrid",)):
        consolidate(box, target, 2.0, tol=0.02, max_step_m=0.02 * res.soil_r_min_m, relax=0.4)
    model.set_pair("soil", "geogrid", mu=mats.soil_geogrid_mu)
    model.set_phase(local_damping=SHEAR_DAMPING, dt_safety=0.25)
    step = FINE_STEP * res.soil_r_min_m
    consolidate(box, target, 0.5, tol=0.02, max_step_m=step)
    d = model.disks
    d.vx[chain] = SHEAR_SPEED_M_S
    rows = []
    x_start = float(d.x[chain[0]])
    while d.x[chain[0]] - x_start < travel:
        fx = 0.0
        s_top = 0.0
        for _ in range(5):
            model.run(steps=CHUNK // 5, chunk=CHUNK // 5)
            fx += float(np.sum(d.fx[chain])) / 5
            s_top += box.stresses()[TOP] / 5
        box.servo(TOP, target[TOP], 2 * step, s_top, 0.3)
        rows.append((float(d.x[chain[0]] - x_start), -fx / length_m / 1e3, s_top / 1e3))
    curve = pd.DataFrame(rows, columns=["displacement_m", "tau_kPa", "sigma_n_kPa"])
    k = 10
    curve["tau_kPa"] = curve.tau_kPa.rolling(k, min_periods=1, center=True).mean()
    curve["sigma_n_kPa"] = curve.sigma_n_kPa.rolling(k, min_periods=1, center=True).mean()
    return curve


def apparent_friction(curve: pd.DataFrame) -> float:
    """Peak of shear stress over the measured normal stress (smoothed) [-]."""
    return float((curve.tau_kPa / curve.sigma_n_kPa.clip(lower=1e-9)).max())


def chain_tension(mats: MaterialSet, res: Resolution, n_disks: int = 21, strain_rate_1_s: float = 0.2) -> dict:
    """Pull a geogrid chain to rupture: strength [N/m], strain at rupture [-] and the curve."""
    check_range("n_disks", n_disks, 3, 1000)
    rc = res.chain_r_m
    model = Model(gravity_m_s2=0.0)
    model.add_material(Material("geogrid", mats.soil_kn_N_m, mats.soil_ks_N_m, 0.0, mats.beta_n, mats.beta_n))
    pts = points_along((0.0, 0.0), (2.0 * rc * (n_disks - 1), 0.0), rc)
    idx, bonds = add_chain(model, pts, rc, mats.geogrid_density_kg_m3, "geogrid", st.GROUP_GEOGRID,
                           chain_bond_parameters(rc, mats.geogrid_strength_N_m, mats.geogrid_rupture_strain))
    model.disks.inv_m[idx[[0, -1]]] = 0.0
    model.disks.inv_I[idx[[0, -1]]] = 0.0
    length0 = float(pts[-1, 0] - pts[0, 0])
    model.disks.vx[idx[-1]] = strain_rate_1_s * length0
    model.set_phase(local_damping=SHEAR_DAMPING, dt_safety=0.2)
    rows = []
    while model.bonds.broken.sum() == 0:
        model.run(steps=20, chunk=20)
        strain = (model.disks.x[idx[-1]] - pts[-1, 0]) / length0
        rows.append((float(strain), float(np.mean(model.bonds.fn[bonds])) / 1e3))
        if strain > 1.0:
            break
    curve = pd.DataFrame(rows[:-1] if len(rows) > 1 else rows, columns=["strain", "force_kN_m"])
    return {"strength_kN_m": float(curve.force_kN_m.max()),
            "strain_at_rupture": float(curve.strain.iloc[-1]), "curve": curve}
