"""The Meano impacts on the 3D segment, with the 2D impact run beside them on the same core.

    python bench/meano3d.py --seed 0 --half-length 3.0 [--unreinforced] [--impact-number 2]
        [--energy-kJ 2400] [--with-2d] [--out-dir DIR] [--results FILE.jsonl]

MEANO-1 by default: the seed's 1.17 m, 5000 kg cube (density 5000/1.17³ ≈ 3120 kg/m³) at
31 m/s (2400 kJ) on layers 5–6 (impact height 3.0 m) of the 4.2 m Meano section; `--energy-kJ
4200 --mass 9990` gives the MEANO-2 / MEANO-U1 impacts as the 2D validation runs them
(calibration/validate.py: 9990 kg at 29 m/s, the Meano rock; the speed from the energy).
Each run appends one JSON row (the outputs, the command's options, the 2D twin's outputs and the
wall-time ratio when `--with-2d`) to --results, and writes its pictures to --out-dir.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

from embank_design.calibration.calibrate import CAL_BLOCK
from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec
from embank_design.impact.pictures3d import write_pictures3d
from embank_design.impact.runner3d import run_impact3d


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--half-length", type=float, default=3.0)
    p.add_argument("--unreinforced", action="store_true")
    p.add_argument("--impact-number", type=int, default=1)
    p.add_argument("--energy-kJ", type=float, default=None)
    p.add_argument("--mass", type=float, default=None, help="block mass [kg] (default the Meano block's 5000)")
    p.add_argument("--max-time", type=float, default=3.0)
    p.add_argument("--impact-height", type=float, default=3.0, help="block centre height [m]")
    p.add_argument("--incidence", type=float, default=0.0,
                   help="block path below the horizontal [deg] (DESIGN §6 default 0: horizontal)")
    p.add_argument("--full", action="store_true")
    p.add_argument("--with-2d", action="store_true")
    p.add_argument("--out-dir", default=None)
    p.add_argument("--results", default="bench/results/meano3d.jsonl")
    p.add_argument("--lever", action="append", default=[],
                   help="NAME=VALUE of runner3d.LEVERS (repeatable): a lever study")
    p.add_argument("--budget", action="store_true",
                   help="sample the momentum and energy budget by region (impact/budget3d.py)")
    a = p.parse_args()
    mass = CAL_BLOCK.mass_kg if a.mass is None else a.mass
    v = CAL_BLOCK.velocity_m_s if a.energy_kJ is None else math.sqrt(2e3 * a.energy_kJ / mass)
    block = BlockSpec(mass, v, "cubic", CAL_BLOCK.density_kg_m3, incidence_deg=a.incidence)
    spec = EmbankmentSpec(GeometrySpec(4.2, 5.0, 67.0, 67.0, 7), reinforced=not a.unreinforced,
                          resolution="campaign")
    case = CaseSpec(spec, block, impact_height_m=a.impact_height, seed=a.seed, impact_number=a.impact_number,
                    max_time_s=a.max_time)
    t0 = time.perf_counter()
    levers = {kv.split("=")[0]: float(kv.split("=")[1]) for kv in a.lever}
    run = run_impact3d(case, half_length_m=a.half_length, full=a.full, pictures=bool(a.out_dir), levers=levers, budget=a.budget,
                       progress=lambda f, text: print(f"{time.perf_counter() - t0:7.1f} s  {text}",
                                                      flush=True) if int(f * 1000) % 50 == 0 else None)
    row = {"options": vars(a), "energy_kJ": block.energy_J / 1e3, "outputs": run.outputs}
    o = run.outputs
    print(f"3D: {o['n_particles']} particles, dt {o['dt_s']:.3g} s, {o['n_steps']} steps, impact "
          f"{o['impact_wall_time_s']:.1f} s wall", flush=True)
    if a.with_2d:
        from embank_design.impact.runner import run_impact  # noqa: PLC0415

        run_impact(case)                               # the 2D build (cached) and kernels warm
        t2 = time.perf_counter()
        o2 = run_impact(case).outputs
        row["outputs_2d"] = o2
        row["wall_2d_s"] = time.perf_counter() - t2
        row["ratio_3d_over_2d"] = o["impact_wall_time_s"] / row["wall_2d_s"]
        print(f"2D: {o2['n_disks']} disks, {o2['n_steps']} steps, {row['wall_2d_s']:.1f} s wall; ratio "
              f"{row['ratio_3d_over_2d']:.2f}", flush=True)
    if a.out_dir:
        for path in write_pictures3d(run, a.out_dir):
            print("wrote", path)
        if a.budget:
            from embank_design.impact.budget3d import budget_picture  # noqa: PLC0415

            print("wrote", budget_picture(run.history["budget"], o["momentum_budget"],
                                          os.path.join(a.out_dir, "momentum_budget.png")))
    os.makedirs(os.path.dirname(os.path.abspath(a.results)), exist_ok=True)
    with open(a.results, "a") as f:
        f.write(json.dumps(row, default=float) + "\n")
    print(json.dumps({k: o[k] for k in ("uphill_penetration_m", "uphill_penetration_peak_m",
                                        "downhill_displacement_m", "downhill_displacement_width_m",
                                        "block_stopped", "settled", "ended_by", "collapsed",
                                        "impact_duration_s", "impact_force_kN",
                                        "energy_balance_error", "energy_damping",
                                        "energy_friction")}, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
