"""Fit of the 3D fill's micro-parameters on triaxial tests (DESIGN §4a; issue 24 item 2).

Targets (seed §2.2 fill): peak friction angle 35° (34–36) and cohesion 10 kPa (8–12) from the
Mohr–Coulomb envelope of the peaks at sigma3 = 20, 50, 100 kPa; E50 at 50 kPa within 30–100 MPa
(compacted sandy gravel: an assumption); unit weight of the built fill 19–20.5 kN/m³.

The search is a fixed-point iteration on the measured trends of the tests (bench/results/
2026-12-22_element3d_sweep.jsonl): E50 grows as kn^0.6–0.8 (8.3 → 18 → 27 MPa for kn 2e6 → 8e6
→ 1.6e7 N/m; the update takes 0.7),
the cohesion in proportion to the cohesive bond's stiffness at a fixed failure strain (30.9 →
13.4 kPa for 1e6 → 4e5 N/m), the friction angle with the contact friction (tan phi ∝ mu, to
first order), and the unit weight follows the sample's measured porosity (the sphere density is
raised for it: materials3d.Fill3D.density_kg_m3). Each round runs the three tests on fresh
samples of one packing seed and updates all four at once; it stops when every target is met or
after `rounds`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design.calibration.element3d_triaxial import mohr_coulomb, triaxial
from embank_design.embankment.materials3d import Fill3D, Resolution3D
from embank_design.files import write_text_atomic
from embank_design.plots.element3d import plot_triaxial3d
from embank_design.plots.save import save_chart

SIGMA3_KPA = (20.0, 50.0, 100.0)
TARGETS = {"phi_deg": (34.0, 36.0, 35.0), "c_kPa": (8.0, 12.0, 10.0),
           "E50_MPa": (30.0, 100.0, 45.0), "unit_weight_kN_m3": (19.0, 20.5, 19.75)}
E50_EXPONENT = 0.7    # E50 ∝ kn^0.57 to kn^0.79, measured (module docstring)


def evaluate(fill: Fill3D, res: Resolution3D, width_m: float, seed: int,
             max_axial_strain: float = 0.06) -> dict:
    """The three triaxial tests of `fill` and what they give against the targets."""
    t0 = time.perf_counter()
    tests = [triaxial(fill, res, s3, width_m, 2.0 * width_m, np.random.default_rng(seed),
                      max_axial_strain=max_axial_strain) for s3 in SIGMA3_KPA]
    s3m = [float(t.curve.sigma3_kPa[t.curve.q_kPa.idxmax()]) for t in tests]
    phi, c = mohr_coulomb(s3m, [t.peak_sigma1_kPa for t in tests])
    got = {"phi_deg": phi, "c_kPa": c, "E50_MPa": tests[1].E50_MPa,
           "unit_weight_kN_m3": float(np.mean([t.unit_weight_kN_m3 for t in tests])),
           "porosity": float(np.mean([t.porosity for t in tests]))}
    passed = {k: TARGETS[k][0] <= got[k] <= TARGETS[k][1] for k in TARGETS}
    return {"fill": dataclasses.asdict(fill), "measured": got, "passed": passed,
            "tests": tests, "wall_time_s": time.perf_counter() - t0}


def update(fill: Fill3D, got: dict) -> Fill3D:
    """The next round's parameters from this round's measurements (module docstring)."""
    kn = fill.kn_N_m * (TARGETS["E50_MPa"][2] / max(got["E50_MPa"], 1e-3)) ** (1.0 / E50_EXPONENT)
    bond = fill.bond_kn_N_m * TARGETS["c_kPa"][2] / max(got["c_kPa"], 0.1)
    mu = fill.mu * math.tan(math.radians(TARGETS["phi_deg"][2])) / math.tan(math.radians(got["phi_deg"]))
    return dataclasses.replace(fill, kn_N_m=kn, kt_N_m=kn * fill.kt_N_m / fill.kn_N_m,
                               bond_kn_N_m=bond, mu=min(max(mu, 0.05), 2.0),
                               porosity=min(max(got["porosity"], 0.2), 0.5))


def fit_fill3d(res: Resolution3D, width_m: float, seed: int, rounds: int = 4,
               start: Fill3D | None = None, log=print) -> tuple[Fill3D, list[dict]]:
    fill = start or Fill3D()
    history = []
    for k in range(rounds):
        ev = evaluate(fill, res, width_m, seed)
        history.append(ev)
        g = ev["measured"]
        log(f"round {k}: kn {fill.kn_N_m:.3g} N/m, bond kn {fill.bond_kn_N_m:.3g} N/m, mu {fill.mu:.3f}: "
            f"phi {g['phi_deg']:.1f} deg, c {g['c_kPa']:.1f} kPa, E50 {g['E50_MPa']:.1f} MPa, "
            f"unit weight {g['unit_weight_kN_m3']:.2f} kN/m3 ({ev['wall_time_s']:.0f} s)")
        if all(ev["passed"].values()):
            break
        fill = update(fill, g)
    return history[-1]["fill"], history


def write_record(history: list[dict], res: Resolution3D, width_m: float, seed: int, out: Path) -> list[Path]:
    """`fill3d.json` (parameters, measured, targets, pass flags, every round) and the last
    round's curves (`triaxial3d_<sigma3>kPa.csv`) in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    last = history[-1]
    rec = {"what": "3D fill micro-parameters fitted on triaxial tests (DESIGN §4a)",
           "resolution": dataclasses.asdict(res), "sample_m": [width_m, 2 * width_m, width_m],
           "seed": seed, "targets": {k: {"low": v[0], "high": v[1], "aim": v[2]} for k, v in TARGETS.items()},
           "fill": last["fill"], "measured": last["measured"], "passed": last["passed"],
           "all_passed": all(last["passed"].values()),
           "tests": [t.summary() for t in last["tests"]],
           "rounds": [{"fill": h["fill"], "measured": h["measured"], "passed": h["passed"],
                       "wall_time_s": h["wall_time_s"]} for h in history]}
    paths = [write_text_atomic(out / "fill3d.json", json.dumps(rec, indent=1, default=float))]
    curves = pd.concat([t.curve.assign(sigma3_target_kPa=t.sigma3_kPa) for t in last["tests"]])
    paths.append(write_text_atomic(out / "triaxial3d_curves.csv", curves.to_csv(index=False)))
    peaks = pd.DataFrame({"sigma3_kPa": [float(t.curve.sigma3_kPa[t.curve.q_kPa.idxmax()]) for t in last["tests"]],
                          "peak_sigma1_kPa": [t.peak_sigma1_kPa for t in last["tests"]]})
    fig = plot_triaxial3d(curves, peaks, last["measured"]["phi_deg"], last["measured"]["c_kPa"])
    paths += save_chart(fig, peaks, out, "element3d_tests")
    return paths
