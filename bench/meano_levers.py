"""One MEANO-1 (PFC-CAL) impact with material-set overrides: the lever experiments of issue #11.

Not a test, not part of the design path: the closing note's lever table was measured with it,
e.g.
    python bench/meano_levers.py --p 12 --set soil_geogrid_mu=0.3
    python bench/meano_levers.py --sm C --p 3
    python bench/meano_levers.py --p 12 --set bond_strength_scale=10   # outside the element fit
Prints the §6 outputs that decide the calibration (one JSON line) and the build's state; with
--out, the pictures of `simulate --out`.
"""

import argparse
import json

from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec
from embank_design.embankment.materials import default_set
from embank_design.impact.runner import run_impact

KEYS = ("uphill_penetration_m", "uphill_penetration_peak_m", "downhill_displacement_m", "crest_settlement_m",
        "block_stopped", "settled", "collapsed", "broken_bonds_soil", "broken_bonds_geogrid", "ruptured_layers",
        "impact_duration_s", "impact_force_kN", "energy_damping", "energy_friction", "energy_side_shear",
        "energy_gravity", "energy_balance_error", "impact_time_s", "wall_time_s", "porosity", "unit_weight_kN_m3")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sm", default="B", help="slice model B or C")
    ap.add_argument("--p", type=float, default=5.5, help="slice parameter (kappa for B, psi for C)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mass", type=float, default=5000.0, help="block mass [kg]")
    ap.add_argument("--v", type=float, default=31.0, help="block speed [m/s]")
    ap.add_argument("--res", default="campaign", help="resolution preset")
    ap.add_argument("--set", action="append", default=[], help="MaterialSet override FIELD=VALUE (repeatable)")
    ap.add_argument("--unreinforced", action="store_true")
    ap.add_argument("--max-time", type=float, default=3.0, help="longest impact time [s]")
    ap.add_argument("--out", help="folder for the pictures")
    a = ap.parse_args()
    mats, _ = default_set()
    changes = {k: float(v) for k, v in (s.split("=") for s in a.set)}
    mats = mats.with_(**changes)
    case = CaseSpec(embankment=EmbankmentSpec(resolution=a.res, reinforced=not a.unreinforced),
                    block=BlockSpec(mass_kg=a.mass, velocity_m_s=a.v, density_kg_m3=5000.0 / 1.17**3),
                    impact_height_m=3.0, slice_model=a.sm, slice_parameter=a.p, seed=a.seed, max_time_s=a.max_time)
    run = run_impact(case, materials=mats)
    out = {k: (round(float(run.outputs[k]), 3) if not isinstance(run.outputs[k], (bool, str)) else run.outputs[k])
           for k in KEYS}
    print(a.sm, a.p, a.seed, changes, json.dumps(out), flush=True)
    print("  build:", json.dumps({k: run.built.info.get(k) for k in ("bonds_broken_in_release", "bonds_reformed",
                                                                       "drift_median_m", "drift_p99_m",
                                                                       "drift_bonds_broken", "prep_broken_bonds")},
                                 default=float))
    if a.out:
        from embank_design.impact.pictures import write_pictures

        write_pictures(run, a.out)


if __name__ == "__main__":
    main()
