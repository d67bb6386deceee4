"""Interface element tests: direct shear of fill on a geogrid chain, and chain tension.

Direct shear: a geogrid chain (embankment/chains.py, the builder's chain disks) is the floor of
a box of fill held by fixed side walls and a rigid top platen under a constant normal force
(sigma_n). The chain is moved sideways at constant slow speed (prescribed motion); tau is the
fill's force on the chain over the box length. The fill–geogrid and fill–fill contacts carry
the builder's cohesion bonds (interlock): the peaks give adhesion + friction, the residual
window (last half of the travel, after the bonds broke) the friction alone. Apparent interface
friction = mean tau / mean sigma_n over the residual window, the 2D counterpart of the seed's
0.46 × 0.65 (seed §3.2).

Tension: a straight chain held at one end and pulled at the other at a constant slow speed;
the force in the chain and its strain at the first bond rupture (target: 50 kN/m at ~11 %).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from embank_design.calibration.element_sample import (CHUNK, COMPACTION_STRESS_PA, SHEAR_DAMPING, bond_sample,
                                                      fill_materials)
from embank_design.config import check_range
from embank_design.dem import state as st
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.embankment import compaction
from embank_design.embankment.chains import add_chain, chain_bond_parameters, points_along
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

SHEAR_SPEED_M_S = 0.005    # chain speed in direct shear [m/s]: shear-zone inertial number
                           # I = (v/(5·d))·d·sqrt(rho/sigma_n) ≈ 3e-4 at 20 kPa (quasi-static, GDR MiDi 2004)
SHEAR_TRAVEL_PITCHES = 2   # chain travel, in chain disk pitches 2·r_c [-]
RESIDUAL_PITCHES = 1       # residual window: the last pitch of the travel (tau undulates with the
                           # pitch as fill grains ride over the chain's disks: a whole period) [-]
PLATEN_INERTIA = 1e6       # the top platen's moment of inertia [kg·m²/m]: large, the platen stays level
BOX_M = (1.5, 0.45)        # shear box length × fill height [m]


def _add_platen(model: Model, length_m: float, y_m: float, r_m: float, density: float) -> tuple[int, np.ndarray]:
    """A rigid top platen: a clump of overlapping disks (spacing r) from wall to wall, rough
    against the fill; returns (clump id, member disks)."""
    n = max(int((length_m - 2.2 * r_m) / r_m) + 1, 2)
    x = np.linspace(1.1 * r_m, length_m - 1.1 * r_m, n)
    first = model.n_disks
    model.add_disks(x, np.full(n, y_m), np.full(n, r_m), density, "topplate", st.GROUP_OTHER)
    members = np.arange(first, first + n)
    return model.add_clump(members, inertia_kg_m2=PLATEN_INERTIA), members


def direct_shear(mats: MaterialSet, res: Resolution, sigma_n_kPa: float, length_m: float, height_m: float,
                 rng: np.random.Generator, bonds: bool = True) -> pd.DataFrame:
    """Shear curve (displacement_m, tau_kPa, sigma_n_kPa) of fill on a geogrid chain.

    The chain (fixed disks, the builder's geogrid) is the box's floor and moves sideways at
    SHEAR_SPEED_M_S under fill held by fixed frictionless side walls; the normal stress is a
    constant external force on a rigid top platen (a clump free to rise as the fill dilates).
    The fill is compacted as the element samples are (frictionless grains under the platen at
    COMPACTION_STRESS_PA), unloaded to sigma_n, given its friction and — with `bonds` — its
    cohesion bonds as the builder makes them (fill–fill and fill–geogrid, builder.add_cohesion_bonds).
    tau and sigma_n are the fill's forces on the chain over the box length."""
    check_range("sigma_n_kPa", sigma_n_kPa, 0.0, 2000.0, "kPa", low_open=True)
    check_range("box length_m", length_m, 6.0 * res.soil_r_max_m, 20.0, "m")
    check_range("box height_m", height_m, 4.0 * res.soil_r_max_m, 20.0, "m")
    rc = res.chain_r_m
    model = Model(gravity_m_s2=0.0, skin_m=0.5 * res.soil_r_min_m)
    fill_materials(model, mats)
    model.add_material(Material("geogrid", mats.soil_kn_N_m, mats.soil_ks_N_m, mats.soil_geogrid_mu))
    model.add_material(Material("topplate", mats.soil_kn_N_m, mats.soil_ks_N_m, mats.soil_mu))
    model.set_pair("soil", "geogrid", mu=mats.soil_geogrid_mu)
    model.set_pair("topplate", "platen", mu=0.0)
    travel = SHEAR_TRAVEL_PITCHES * 2.0 * rc
    pts = points_along((-2.0 * travel - 4 * rc, 0.0), (length_m + 4 * rc, 0.0), rc)
    chain, _ = add_chain(model, pts, rc, mats.geogrid_density_kg_m3, "geogrid", st.GROUP_GEOGRID,
                         chain_bond_parameters(rc, mats.geogrid_strength_N_m, mats.geogrid_rupture_strain),
                         fixed=True)
    y0 = rc + 0.3 * res.soil_r_min_m       # side walls end just above the chain: no disk passes
    big = 10.0 * length_m
    model.add_wall((0.0, y0), (0.0, big), "platen")
    model.add_wall((length_m, y0), (length_m, big), "platen")
    x, y = compaction.lattice_points(lambda _y: (0.0, length_m), rc, y0 + 1.3 * height_m, res.soil_r_max_m, rng)
    r = compaction.radii(len(x), res.soil_r_min_m, res.soil_r_max_m, rng)
    model.add_disks(x, y, r, mats.soil_density_kg_m3, "soil", st.GROUP_SOIL)
    rp = res.soil_r_max_m
    _, plate = _add_platen(model, length_m, float(y.max()) + res.soil_r_max_m + rp + 1e-3, rp, mats.soil_density_kg_m3)
    d = model.disks

    def load(stress_Pa: float) -> None:
        d.ey[plate] = -stress_Pa * length_m / len(plate)

    def settle(time_s: float) -> None:
        model.run(time_s=time_s, chunk=CHUNK, until=lambda m: m.unbalanced_force_ratio() < 5e-3)

    load(COMPACTION_STRESS_PA)
    with compaction.frictionless(model, mats.soil_mu, mats.soil_rolling_mu, partners=("geogrid",)):
        settle(2.0)
    model.set_pair("soil", "geogrid", mu=mats.soil_geogrid_mu)
    model.set_phase(local_damping=SHEAR_DAMPING, dt_safety=0.25)
    load(sigma_n_kPa * 1e3)
    settle(0.5)
    if bonds:
        bond_sample(model, mats)
        settle(0.2)
    d.vx[chain] = SHEAR_SPEED_M_S
    rows = []
    x_start = float(d.x[chain[0]])
    while d.x[chain[0]] - x_start < travel:
        fx = fy = 0.0
        for _ in range(5):
            model.run(steps=CHUNK // 5, chunk=CHUNK // 5)
            fx += float(np.sum(d.fx[chain])) / 5
            fy += float(np.sum(d.fy[chain])) / 5
        rows.append((float(d.x[chain[0]] - x_start), -fx / length_m / 1e3, -fy / length_m / 1e3,
                     float(d.y[plate[0]])))
    return pd.DataFrame(rows, columns=["displacement_m", "tau_kPa", "sigma_n_kPa", "platen_y_m"])


def residual(curve: pd.DataFrame, pitches: float = RESIDUAL_PITCHES / SHEAR_TRAVEL_PITCHES) -> pd.DataFrame:
    """The residual window: the last fraction `pitches` of the shear displacement."""
    return curve[curve.displacement_m >= (1.0 - pitches) * curve.displacement_m.max()]


def apparent_friction(curve: pd.DataFrame) -> float:
    """Mean tau over mean sigma_n in the residual window (not the stick–slip spikes) [-]."""
    w = residual(curve)
    return float(w.tau_kPa.mean() / max(w.sigma_n_kPa.mean(), 1e-9))


def shear_summary(curves: dict[float, pd.DataFrame]) -> dict:
    """Per normal stress: peak and residual tau, mean sigma_n, tau/sigma_n statistics; envelopes
    tau = a + sigma_n·tan(delta) of the peaks (adhesion from the bonds + friction) and of the
    residual means (friction after the bonds broke)."""
    rows = {}
    for s, c in curves.items():
        w = residual(c)
        ratio = w.tau_kPa / w.sigma_n_kPa.clip(lower=1e-9)
        smooth = c.tau_kPa.rolling(10, min_periods=1, center=True).mean()
        rows[f"{s:g}"] = {"sigma_n_kPa": float(w.sigma_n_kPa.mean()), "tau_residual_kPa": float(w.tau_kPa.mean()),
                          "tau_peak_kPa": float(smooth.max()), "apparent_friction": apparent_friction(c),
                          "ratio_std": float(ratio.std()), "ratio_min": float(ratio.min()),
                          "ratio_max": float(ratio.max())}
    sn = np.array([v["sigma_n_kPa"] for v in rows.values()])
    out = {"per_normal_stress": rows}
    for key in ("residual", "peak"):
        tau = np.array([v[f"tau_{key}_kPa"] for v in rows.values()])
        slope, icpt = np.polyfit(sn, tau, 1) if len(sn) > 1 else (tau[0] / sn[0], 0.0)
        out[f"{key}_friction"] = float(slope)
        out[f"{key}_adhesion_kPa"] = float(icpt)
    return out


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
