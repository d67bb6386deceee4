"""Element-scale calibration of the fill (DESIGN §4.1): `embank-design calibrate fill`.

Biaxial tests at 20, 50, 100 kPa (element_biaxial.py) on samples made like the builder's lifts
(element_sample.py, embankment/compaction.py), a direct shear of fill on a geogrid chain and a
chain tension test (element_interface.py); the micro-parameters are fitted by a few bounded 1D
searches (element_fit.py). Writes data/calibration/element/fill.json, the curves as CSV and the
chart charts/element_tests.png (+ .svg, numbers).

E50 target 30–100 MPa for a compacted sandy gravel at 50 kPa: an assumption, from the range of
drained secant moduli of dense sands and gravels (Obrzud & Truty 2012, The Hardening Soil model —
a practical guidebook, Zace report 100701, Table 7.1: E50_ref ≈ 30–100 MPa at 100 kPa for medium
dense to dense sand–gravel; Kulhawy & Mayne 1990, EPRI EL-6800, §5).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import shutil
import time
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design.calibration.element_biaxial import LOADING_INTEGRAL, LOADING_RELAX, MAX_AXIAL_STRAIN, SERVO_TOL
from embank_design.calibration.element_fit import (CONFINEMENTS_KPA, INTERFACE_STRESSES_KPA, TARGET_MU_INTERFACE,
                                                   envelope, fit_fill, fit_interface, run_biaxials)
from embank_design.calibration.element_interface import (BOX_M, SHEAR_SPEED_M_S, chain_tension, direct_shear,
                                                         residual, shear_summary)
from embank_design.calibration.element_sample import CHUNK, COMPACTION_STRESS_PA, LIFT_M, SHEAR_DAMPING
from embank_design.config import check_range
from embank_design.embankment import compaction
from embank_design.embankment.materials import SEED_TABLE1, MaterialSet
from embank_design.embankment.resolution import preset

G = 9.81
TARGET_UNIT_WEIGHT_KN_M3 = 19.75     # middle of the seed's 19–20.5 kN/m³
FINAL_SEEDS = 3                      # packings of the final biaxial tests (scatter reported)
# the embankment's fill porosity (builder.porosity of the campaign Meano section, plate-compacted
# lifts) when no section is built here; the unit weight is set on it, not on the samples'
EMBANKMENT_POROSITY = 0.185
# starting point of the fit: the best point of the soil_mu × rolling-resistance scan on lift-compacted
# 2 × 4 m samples (data/calibration/element/scan_mu_rolling.csv: phi 43–47° everywhere, lowest
# at soil_mu 0.5, no rolling resistance); ks/kn = 0.5 held, no target constrains it; rolling
# resistance held; bond scale and kn from the provisional set
START = dict(soil_mu=0.5, soil_kn_N_m=1.137e8, soil_ks_N_m=0.5685e8, soil_rolling_mu=0.0, bond_strength_scale=1.5,
             soil_geogrid_mu=0.27, soil_density_kg_m3=2350.0)
FITTED_FIELDS = ("soil_density_kg_m3", "soil_kn_N_m", "soil_ks_N_m", "soil_mu", "soil_rolling_mu",
                 "soil_cohesion_Pa", "bond_strength_scale", "soil_geogrid_mu")


def _hash(d: dict) -> str:
    return hashlib.sha256(json.dumps(d, sort_keys=True, default=float).encode()).hexdigest()[:16]


def _band(value: float, lo: float, hi: float) -> dict:
    return {"value": value, "range": [lo, hi], "pass": bool(lo <= value <= hi)}


def _scatter(values) -> dict:
    v = np.asarray(values, float)
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
            "min": float(v.min()), "max": float(v.max()), "per_seed": [float(x) for x in v]}


def embankment_porosity(mats: MaterialSet, resolution: str, seed: int, log) -> float:
    """builder.porosity of a built default (Meano) section at `resolution` [-]."""
    from embank_design.config import EmbankmentSpec
    from embank_design.embankment.builder import build_embankment, porosity

    spec = EmbankmentSpec(resolution=resolution)
    built = build_embankment(spec, seed, mats)
    n = float(porosity(built.model, spec))
    log(f"  built {resolution} Meano section: porosity {n:.3f}")
    return n


def calibrate_fill(resolution: str, seed: int, data_dir: Path, package_copy: bool, log,
                   width_m: float = 2.0, height_m: float = 4.0, fit: bool = True,
                   shear_box_m: tuple[float, float] = BOX_M, charts_dir: Path | None = None,
                   build_section: bool = True) -> list[Path]:
    """Run (and fit) the element tests; write fill.json, curves, chart. Returns the paths written.
    With `build_section` a Meano section is built with the fitted set to measure the
    embankment's porosity, which sets the grain density (else EMBANKMENT_POROSITY)."""
    check_range("sample width_m", width_m, 0.1, 20.0, "m")
    check_range("sample height_m", height_m, 0.1, 40.0, "m")
    t0 = time.perf_counter()
    res = preset(resolution)
    out_dir = Path(data_dir) / "calibration" / "element"
    out_dir.mkdir(parents=True, exist_ok=True)
    charts_dir = Path(charts_dir) if charts_dir is not None else Path(data_dir).parent / "charts"
    mats = SEED_TABLE1.with_(**START)
    log(f"element tests: resolution {resolution} (fill disks r {res.soil_r_min_m}–{res.soil_r_max_m} m), seed {seed}, "
        f"sample {width_m} × {height_m} m, confinements {CONFINEMENTS_KPA} kPa")
    if fit:
        mats = fit_fill(mats, res, width_m, height_m, seed, log)
        mats = fit_interface(mats, res, *shear_box_m, seed, log)
    log(f"final biaxial tests, seeds {seed}..{seed + FINAL_SEEDS - 1}")
    runs = [run_biaxials(mats, res, width_m, height_m, seed + k) for k in range(FINAL_SEEDS)]
    tests = runs[0]
    envs = [envelope(r) for r in runs]
    phi, c = float(np.mean([e[0] for e in envs])), float(np.mean([e[1] for e in envs]))
    n = float(np.mean([t.porosity for r in runs for t in r]))
    n_emb = embankment_porosity(mats, resolution, seed, log) if build_section else EMBANKMENT_POROSITY
    mats = mats.with_(soil_density_kg_m3=compaction.grain_density(TARGET_UNIT_WEIGHT_KN_M3 * 1e3, n_emb, G))
    for r in runs:
        for t in r:
            log(f"  sigma3={t.sigma3_kPa:g} kPa: q_peak={t.peak_q_kPa:.1f} kPa, E50={t.E50_MPa:.1f} MPa, "
                f"n={t.porosity:.3f}, sigma3 rms error {t.sigma3_rms_error:.3f}")
    log(f"  phi={phi:.2f}°, c={c:.2f} kPa (per seed {[(round(a, 2), round(b, 2)) for a, b in envs]})")
    log("direct shear on a geogrid chain")
    shear = {s: direct_shear(mats, res, s, *shear_box_m, np.random.default_rng(seed)) for s in INTERFACE_STRESSES_KPA}
    shear_sum = shear_summary(shear)
    mu_app = {s: v["apparent_friction"] for s, v in shear_sum["per_normal_stress"].items()}
    log(f"  residual friction {shear_sum['residual_friction']:.3f}, adhesion {shear_sum['residual_adhesion_kPa']:.2f} "
        f"kPa; peak friction {shear_sum['peak_friction']:.3f}, adhesion {shear_sum['peak_adhesion_kPa']:.2f} kPa")
    tension = chain_tension(mats, res)
    log(f"  chain: {tension['strength_kN_m']:.1f} kN/m at {100 * tension['strain_at_rupture']:.1f} %")

    i50 = CONFINEMENTS_KPA.index(50.0)
    e50_seeds = {f"{s3:g}": _scatter([r[k].E50_MPa for r in runs]) for k, s3 in enumerate(CONFINEMENTS_KPA)}
    e50 = {k: v["mean"] for k, v in e50_seeds.items()}
    nu = float(np.mean([r[i50].poisson for r in runs]))
    E50_50 = e50["50"]
    unit_weight = mats.soil_density_kg_m3 * G * (1.0 - n_emb) / 1e3
    G_MPa = E50_50 / (2.0 * (1.0 + nu))
    mu_mean = shear_sum["residual_friction"]
    macro = {"phi_deg": phi, "c_kPa": c, "E50_MPa": e50, "nu": nu, "G_MPa": G_MPa,
             "K0": 1.0 - math.sin(math.radians(phi)), "unit_weight_kN_m3": unit_weight,
             "porosity_sample": n, "porosity_embankment": n_emb,
             "sample_unit_weight_kN_m3": mats.soil_density_kg_m3 * G * (1.0 - n) / 1e3,
             "seed_scatter": {"phi_deg": _scatter([e[0] for e in envs]), "c_kPa": _scatter([e[1] for e in envs]),
                              "E50_MPa": e50_seeds, "nu": _scatter([r[i50].poisson for r in runs])},
             "peaks": [t.summary() | {"seed": seed + k} for k, r in enumerate(runs) for t in r]}
    targets = {"phi_deg": _band(phi, 34.0, 36.0), "c_kPa": _band(c, 8.0, 12.0),
               "E50_50kPa_MPa": _band(E50_50, 30.0, 100.0),
               "unit_weight_kN_m3": _band(unit_weight, 19.0, 20.5), "porosity_sample": _band(n, 0.0, 0.18),
               "porosity_embankment": _band(n_emb, 0.0, 0.18),
               "interface_friction": _band(mu_mean, TARGET_MU_INTERFACE - 0.03, TARGET_MU_INTERFACE + 0.03),
               "geogrid_strength_kN_m": _band(tension["strength_kN_m"], 47.5, 52.5),
               "geogrid_rupture_strain": _band(tension["strain_at_rupture"], 0.10, 0.12),
               "sigma3_servo_rms": _band(max(t.sigma3_rms_error for r in runs for t in r), 0.0, SERVO_TOL)}
    failed = [k for k, v in targets.items() if not v["pass"]]
    materials = {k: getattr(mats, k) for k in FITTED_FIELDS}
    materials.update(soil_unit_weight_N_m3=unit_weight * 1e3, fill_phi_deg=phi, fill_cohesion_Pa=c * 1e3,
                     fill_shear_modulus_Pa=G_MPa * 1e6)
    known = set(MaterialSet.__dataclass_fields__)
    materials = {k: v for k, v in materials.items() if k in known}
    date = _dt.date.today().isoformat()
    doc = {
        "status": "all targets met" if not failed else f"targets missed: {', '.join(failed)}",
        "date": date,
        "materials": materials,
        "macro": macro,
        "targets": targets,
        "interface": {"apparent_friction": mu_mean, "apparent_friction_per_normal_stress": mu_app,
                      **shear_sum, "contact_friction_soil_geogrid_mu": mats.soil_geogrid_mu,
                      "box_m": list(shear_box_m), "shear_speed_m_s": SHEAR_SPEED_M_S,
                      "shear_inertial_number": {f"{s:g}": SHEAR_SPEED_M_S / 5.0 * math.sqrt(
                          mats.soil_density_kg_m3 / (s * 1e3)) for s in INTERFACE_STRESSES_KPA},
                      "method": "rigid top platen (clump) under a constant normal force; chain floor moved at "
                                "constant speed; builder's cohesion bonds fill–fill and fill–geogrid; residual = "
                                "mean over the last chain pitch of travel; envelopes tau = a + sigma_n·slope"},
        "geogrid_tension": {"strength_kN_m": tension["strength_kN_m"], "strain_at_rupture": tension["strain_at_rupture"]},
        "provenance": {
            "resolution": resolution, "seed": seed, "seeds": [seed + k for k in range(FINAL_SEEDS)],
            "sample_m": [width_m, height_m],
            "n_disks": tests[0].info["n_disks"],
            "inertial_numbers": {f"{t.sigma3_kPa:g}": t.inertial_number for t in tests},
            "strain_rates_1_s": {f"{t.sigma3_kPa:g}": t.strain_rate_1_s for t in tests},
            "max_axial_strain": MAX_AXIAL_STRAIN,
            "damping": f"local (Cundall) damping {SHEAR_DAMPING} while loading, {compaction.COMPACTION_DAMPING} "
                       "while compacting; no viscous contact damping; gravity off",
            "compaction": "as the builder's lifts (element_sample.compact_in_lifts): lifts of "
                          f"{LIFT_M:g} m settled under gravity and plate-compacted at {COMPACTION_STRESS_PA / 1e3:g} kPa "
                          "between fixed side walls, frictionless grains (and plate), compaction damping; trimmed "
                          "to the sample height, gravity off, friction restored and brought to sigma3 by the "
                          "servo walls; cohesion bonds formed at sigma3 at the final stiffness "
                          "(d0 = max(distance, ri + rj))",
            "unit_weight": "grain density set from the embankment's porosity (builder.porosity of a built "
                           f"{'' if build_section else 'assumed '}campaign Meano section, n = {n_emb:.3f}): "
                           "rho_s = gamma/(g·(1 − n)), gamma = "
                           f"{TARGET_UNIT_WEIGHT_KN_M3} kN/m³; the samples (n = {n:.3f}) are denser",
            "servo": f"side walls moved together from their mean stress, PI control (gain {LOADING_RELAX}, integral "
                     f"{LOADING_INTEGRAL}) every {CHUNK} steps, stresses averaged over 5 instants per update",
            "E50_source": __doc__.split("E50 target")[1].strip().split("\n\n")[0],
            "fitted": fit, "material_hash": _hash(materials),
            "wall_time_s": time.perf_counter() - t0,
        },
    }
    paths = []
    curves = pd.concat([t.curve.assign(sigma3_target_kPa=t.sigma3_kPa) for t in tests], ignore_index=True)
    p = out_dir / "biaxial_curves.csv"
    curves.to_csv(p, index=False, float_format="%.6g")
    paths.append(p)
    sh = pd.concat([cv.assign(sigma_n_target_kPa=s) for s, cv in shear.items()], ignore_index=True)
    p = out_dir / "direct_shear_curves.csv"
    sh.to_csv(p, index=False, float_format="%.6g")
    paths.append(p)
    p = out_dir / "chain_tension_curve.csv"
    tension["curve"].to_csv(p, index=False, float_format="%.6g")
    paths.append(p)
    p = out_dir / "fill.json"
    p.write_text(json.dumps(doc, indent=1, default=float) + "\n")
    paths.append(p)
    if package_copy:
        dst = Path(str(resources.files("embank_design") / "basis" / "fill.json"))
        shutil.copyfile(p, dst)
        paths.append(dst)
    from embank_design.plots.element import plot_element_tests
    from embank_design.plots.save import save_chart

    peaks = pd.DataFrame([{"sigma3_kPa": t.sigma3_kPa, "peak_sigma1_kPa": t.peak_sigma1_kPa} for t in tests])
    fig = plot_element_tests(curves.rename(columns={"sigma3_kPa": "sigma3_meas_kPa"}).rename(
        columns={"sigma3_target_kPa": "sigma3_kPa"}), peaks, phi, c, sh, tension["curve"], shear_sum,
        float(residual(next(iter(shear.values()))).displacement_m.min()))
    numbers = {"macro": {k: v for k, v in macro.items() if k != "peaks"}, "peaks": peaks.to_dict("records"),
               "interface": doc["interface"], "geogrid_tension": doc["geogrid_tension"]}
    paths += save_chart(fig, numbers, charts_dir, "element_tests")
    log(f"done in {time.perf_counter() - t0:.0f} s: {doc['status']}")
    return paths
