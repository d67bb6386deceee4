"""Half model against full model on the tiny 3D segment (DESIGN §5a): for each packing seed,
the half segment z ∈ [0, L] with the symmetry plane through the block, and the full segment of
length 2L with the whole block free at its middle; the outputs side by side, the mean paired
difference against the seed-to-seed scatter of each.

    python bench/half_vs_full3d.py --seeds 0,1,2 [--half-length 0.6] [--out FILE.json]

The case: the tiny impact of tests/physics3d/test_impact3d.py (300 kg cube at 8 m/s on the
1.2 m, 2-layer section, impact at 0.9 m).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec
from embank_design.files import write_text_atomic
from embank_design.impact.runner3d import run_impact3d

OUTPUTS = ("uphill_penetration_m", "downhill_displacement_m", "downhill_displacement_width_m",
           "impact_force_kN", "impact_duration_s", "crest_settlement_m", "energy_damping",
           "energy_friction")
SPEC = EmbankmentSpec(GeometrySpec(1.2, 2.0, 67.0, 67.0, 2), resolution="tiny")


def case(seed: int) -> CaseSpec:
    return CaseSpec(SPEC, BlockSpec(300.0, 8.0, "cubic", 2650.0), impact_height_m=0.9, seed=seed,
                    max_time_s=1.0)


def compare(rows: list[dict]) -> dict:
    """Per output: half and full means, seed std of each, mean paired difference and its ratio
    to the larger seed std."""
    out = {}
    for k in OUTPUTS:
        h = np.array([r["half"][k] for r in rows], float)
        f = np.array([r["full"][k] for r in rows], float)
        sd = max(float(np.std(h, ddof=1)) if len(h) > 1 else 0.0,
                 float(np.std(f, ddof=1)) if len(f) > 1 else 0.0)
        diff = float(np.mean(h - f))
        out[k] = {"half_mean": float(h.mean()), "full_mean": float(f.mean()), "seed_std": sd,
                  "mean_paired_difference": diff,
                  "difference_over_scatter": abs(diff) / sd if sd > 0 else None}
    return out


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--half-length", type=float, default=0.6)
    p.add_argument("--out", default="bench/results/half_vs_full3d.json")
    a = p.parse_args()
    rows = []
    for seed in (int(s) for s in a.seeds.split(",")):
        half = run_impact3d(case(seed), half_length_m=a.half_length).outputs
        full = run_impact3d(case(seed), half_length_m=a.half_length, full=True).outputs
        rows.append({"seed": seed, "half": {k: half[k] for k in OUTPUTS + ("block_stopped", "n_particles")},
                     "full": {k: full[k] for k in OUTPUTS + ("block_stopped", "n_particles")}})
        print(json.dumps(rows[-1], default=float), flush=True)
    result = {"half_length_m": a.half_length, "rows": rows, "comparison": compare(rows)}
    text = json.dumps(result, indent=1, default=float)
    print(text)
    write_text_atomic(a.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
