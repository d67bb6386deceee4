"""Direct shear of the 3D fill on a geogrid net (DESIGN §4a: apparent interface friction
0.30 ± 0.03, the seed's 0.46 × 0.65).

A geogrid net as the segment lays it (embankment/segment3d: spacing a = 2·r_min, node radius
0.35·a, fill–node friction FILL_GEOGRID_MU) lies on a frictionless floor; fill is deposited in
a box of frictionless walls above it, settled and plate-compacted at 100 kPa with frictionless
grains (element3d_sample's procedure), unloaded to sigma_n, given its friction and its cohesive
bonds (fill–fill only, as in the segment: the interface keeps its friction). The net's nodes
(fixed spheres) then move along x at SHEAR_SPEED_M_S under the fill, the top wall servo-held at
sigma_n, the side walls fixed; tau is the fill's force on the net along x over the box's floor
area. The apparent interface friction is mean tau / mean sigma_n over the residual window (the
last three spacings of the travel: tau undulates with the node pitch as grains ride over the
nodes), and the interface's friction is the slope of mean tau against mean sigma_n over the
three stresses (its intercept the adhesion the fill's own bonds give where the shear passes
through the fill just above the nodes): the 20 kPa ratio alone carries that intercept. Both
include the interlock of grains nested between the nodes, which the contact friction alone
does not.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from embank_design.calibration.element3d_sample import (CHUNK, COMPACTION_RELAX,
                                                        COMPACTION_STRESS_PA, LATTICE_GAP, SHEAR_DAMPING,
                                                        TOP, Box, _run_servo, fill_materials)
from embank_design.config import check_range
from embank_design.dem3d import nets
from embank_design.dem3d import state as st
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model
from embank_design.embankment.materials3d import Fill3D, Resolution3D
from embank_design.embankment.segment3d import (BOND_GAP, FILL_GEOGRID_MU, NET_CONTACT_KN_N_M,
                                                net_geometry)

SHEAR_SPEED_M_S = 0.05     # net speed [m/s]: shear-zone inertial number (v/(5·d))·sqrt(rho/sigma_n)
                           # ≈ 4e-3 at 20 kPa, quasi-static below 1e-2 (GDR MiDi 2004)
TRAVEL_SPACINGS = 6        # net travel in node spacings [-]
RESIDUAL_SPACINGS = 3      # residual window: the last three spacings of the travel (one was
                           # too short: tau undulates with the node pitch) [-]
BOX_M = (0.8, 0.4, 0.6)    # box length (x, the shear direction), fill height, width (z) [m]
SHEAR_SERVO_RELAX = 0.2    # the top wall's servo gain while shearing [-]: 0.5 (the compaction's)
                           # swung sigma_n between 19 and 64 kPa around 50; 0.05 without an
                           # integral term let the dilating fill unload it to 9 of 20 kPa
SHEAR_SERVO_INTEGRAL = 0.02
SETTLE_MAX_S = 3.0
V_REST_M_S = 0.01
LOOSE_HEIGHT = 2.4


def direct_shear3d(fill: Fill3D, res: Resolution3D, sigma_n_Pa: float, rng: np.random.Generator,
                   box_m=BOX_M, contact_mu: float = FILL_GEOGRID_MU) -> pd.DataFrame:
    """Shear curve (displacement_m, tau_kPa, sigma_n_kPa) of the fill on a geogrid net whose
    nodes have the contact friction `contact_mu` with the fill."""
    check_range("sigma_n_Pa", sigma_n_Pa, 1e3, 1e6, "Pa")
    lx, h, lz = box_m
    a, rn = net_geometry(res)
    m = Model(gravity=(0.0, -9.81, 0.0), skin_m=0.2 * res.r_min_m)
    fill_materials(m, fill, compaction=True)
    m.add_material(Material("geogrid", NET_CONTACT_KN_N_M, 0.5 * NET_CONTACT_KN_N_M, 0.0))
    travel = TRAVEL_SPACINGS * a
    # the net: fixed nodes on the floor, long enough to cover the floor over the whole travel
    xs = np.arange(-travel - a, lx + a, a)
    zs = np.arange(0.5 * a, lz, a)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    net = m.add_spheres(X.ravel(), rn, Z.ravel(), rn, 1000.0, "geogrid", st.GROUP_GEOGRID, fixed=True)
    y0 = 2.0 * rn
    h_loose = LOOSE_HEIGHT * h
    walls = (m.add_wall((0, 0, 0), (0, 1, 0), "platen"), m.add_wall((0, y0 + h_loose, 0), (0, -1, 0), "platen"),
             m.add_wall((0, 0, 0), (1, 0, 0), "platen"), m.add_wall((lx, 0, 0), (-1, 0, 0), "platen"),
             m.add_wall((0, 0, 0), (0, 0, 1), "platen"), m.add_wall((0, 0, lz), (0, 0, -1), "platen"))
    box = Box(m, walls)
    step = 2.0 * LATTICE_GAP * res.r_max_m
    g = np.arange(res.r_max_m * 1.01, lx - res.r_max_m, step)
    gy = np.arange(y0 + res.r_max_m * 1.01, y0 + h_loose - res.r_max_m, step)
    gz = np.arange(res.r_max_m * 1.01, lz - res.r_max_m, step)
    Xf, Yf, Zf = np.meshgrid(g, gy, gz, indexing="ij")
    n = Xf.size
    jit = 0.02 * res.r_max_m
    m.add_spheres(Xf.ravel() + rng.uniform(-jit, jit, n), Yf.ravel(), Zf.ravel() + rng.uniform(-jit, jit, n),
                  rng.uniform(res.r_min_m, res.r_max_m, n), fill.density_kg_m3, "fill")
    soil = np.flatnonzero(m.s.group == st.GROUP_SOIL)
    m.set_pair("fill", "geogrid", mu=0.0, mu_r=0.0)
    m.set_phase(local_damping=0.5, dt_safety=0.25)
    mass = float(np.sum(m.s.m[soil]))
    m.run(time_s=SETTLE_MAX_S, chunk=500,
          on_chunk=lambda mm: mm.time_s > 0.3 and mm.kinetic_energy() < 0.5 * mass * V_REST_M_S ** 2)
    kn = fill.kn_N_m / 2.0
    m.walls.py[walls[TOP]] = float(np.max(m.s.y[soil] + m.s.r[soil]))
    m.set_wall(walls[TOP])
    _run_servo(box, (TOP,), COMPACTION_STRESS_PA, kn, 0.05 * res.r_min_m, 5.0, tol=0.05,
               relax=COMPACTION_RELAX)
    _run_servo(box, (TOP,), sigma_n_Pa, kn, 0.02 * res.r_min_m, 3.0, tol=0.05, relax=COMPACTION_RELAX)
    # friction and the fill's cohesion, as in the built segment
    m.set_pair("fill", "fill", mu=fill.mu, mu_r=fill.mu_r)
    m.set_pair("fill", "geogrid", mu=contact_mu, mu_r=0.0)
    if fill.bond_kind == "cohesive":
        s = m.s
        i, j, d = nets.touching_pairs(s.x, s.y, s.z, s.r, BOND_GAP * res.r_min_m)
        both = (s.group[i] == st.GROUP_SOIL) & (s.group[j] == st.GROUP_SOIL)
        i, j, d = i[both], j[both], d[both]
        if len(i):
            m.add_bonds(nets.cohesive_bonds(i, j, d, fill.bond_kn_N_m,
                                            fill.bond_kn_N_m * fill.kt_N_m / fill.kn_N_m,
                                            fill.bond_eps_n, fill.bond_eps_t, 0.0))
    else:
        m.set_pair("fill", "fill", coh_f=fill.coh_f_N, coh_gap=fill.coh_gap_m)
    m.set_phase(local_damping=SHEAR_DAMPING, dt_safety=0.25)
    _run_servo(box, (TOP,), sigma_n_Pa, kn, 0.02 * res.r_min_m, 1.0, tol=0.03, relax=COMPACTION_RELAX)
    # shear: the net moves along x
    m.s.vx[net] = SHEAR_SPEED_M_S
    m._invalidate()
    rows = []
    x0 = float(m.s.x[net[0]])
    area = lx * lz
    while float(m.s.x[net[0]]) - x0 < travel:
        box.servo((TOP,), sigma_n_Pa, kn, 0.01 * res.r_min_m, relax=SHEAR_SERVO_RELAX,
                  integral=SHEAR_SERVO_INTEGRAL)
        m.run(CHUNK, chunk=CHUNK)
        tau = -float(np.sum(m.s.fx[net])) / area      # the fill resists the net's motion
        rows.append((float(m.s.x[net[0]]) - x0, tau / 1e3, box.stress(TOP) / 1e3))
    m.s.vx[net] = 0.0
    return pd.DataFrame(rows, columns=["displacement_m", "tau_kPa", "sigma_n_kPa"])


def _window(curve: pd.DataFrame, spacing_m: float) -> np.ndarray:
    d = curve["displacement_m"].to_numpy()
    return d >= d.max() - RESIDUAL_SPACINGS * spacing_m


def apparent_friction(curve: pd.DataFrame, spacing_m: float) -> float:
    """mean tau / mean sigma_n over the residual window (the last RESIDUAL_SPACINGS spacings)."""
    sel = _window(curve, spacing_m)
    return float(curve["tau_kPa"][sel].mean() / curve["sigma_n_kPa"][sel].mean())


def interface_tests(fill: Fill3D, res: Resolution3D, stresses_kPa=(20.0, 50.0, 100.0), seed: int = 0,
                    contact_mu: float = FILL_GEOGRID_MU) -> dict:
    """Apparent interface friction at each normal stress and its mean, with the curves."""
    a, _ = net_geometry(res)
    rng = np.random.default_rng(seed)
    curves, mus = {}, {}
    for s_kPa in stresses_kPa:
        c = direct_shear3d(fill, res, s_kPa * 1e3, rng, contact_mu=contact_mu)
        curves[s_kPa] = c
        mus[s_kPa] = apparent_friction(c, a)
    sig = np.array([curves[k]["sigma_n_kPa"][_window(curves[k], a)].mean() for k in stresses_kPa])
    tau = np.array([curves[k]["tau_kPa"][_window(curves[k], a)].mean() for k in stresses_kPa])
    slope, intercept = np.polyfit(sig, tau, 1)
    return {"apparent_friction": mus, "mean": float(np.mean(list(mus.values()))),
            "friction_slope": float(slope), "adhesion_kPa": float(intercept),
            "residual_sigma_n_kPa": sig.tolist(), "residual_tau_kPa": tau.tolist(), "curves": curves,
            "target": 0.46 * 0.65, "tolerance": 0.03, "contact_friction": contact_mu,
            "spacing_m": a, "seed": seed, "box_m": BOX_M,
            "shear_speed_m_s": SHEAR_SPEED_M_S, "sign": "tau: minus the fill's force on the net along its motion"}



def write_interface(results: list[dict], out_dir) -> list:
    """interface3d.json (per seed: the ratios, the slope and intercept; their means) and one
    curve CSV per seed and stress in out_dir (data/calibration/element3d/); files written whole
    (temporary file, then renamed)."""
    import json  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    from embank_design.files import write_text_atomic  # noqa: PLC0415

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for r in results:
        for s_kPa, c in r["curves"].items():
            p = out / f"interface3d_seed{r['seed']}_{s_kPa:g}kPa.csv"
            c.to_csv(p, index=False, float_format="%.6g")
            paths.append(p)
    slopes = [r["friction_slope"] for r in results]
    doc = {"test": "direct shear of the 3D fill on a geogrid net (calibration/element3d_interface.py)",
           "target": results[0]["target"], "tolerance": results[0]["tolerance"],
           "contact_friction": results[0]["contact_friction"], "box_m": list(BOX_M),
           "shear_speed_m_s": SHEAR_SPEED_M_S, "net_spacing_m": results[0]["spacing_m"],
           "friction_slope_mean": float(np.mean(slopes)),
           "friction_slope_seeds": slopes,
           "ratio_mean": float(np.mean([r["mean"] for r in results])),
           "met": bool(abs(np.mean(slopes) - results[0]["target"]) <= results[0]["tolerance"]),
           "seeds": [{k: r[k] for k in ("seed", "apparent_friction", "mean", "friction_slope",
                                         "adhesion_kPa", "residual_sigma_n_kPa", "residual_tau_kPa")}
                     for r in results]}
    return paths + [write_text_atomic(out / "interface3d.json", json.dumps(doc, indent=1, default=float) + "\n")]
