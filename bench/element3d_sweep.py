#!/usr/bin/env python3
"""Exploratory sweep of the provisional 3D fill (issue 24 item 2, before the fit): triaxial tests
at sigma3 = 20, 50, 100 kPa per parameter set, with phi, c (Mohr–Coulomb of the peaks), E50 at
50 kPa, porosity and unit weight; one JSON line per set appended to --out as it finishes.

    NUMBA_NUM_THREADS=1 python bench/element3d_sweep.py --out bench/results/2026-12-22_element3d_sweep.jsonl \\
        --set kn_N_m=8e6,kt_N_m=4e6,bond_kn_N_m=4e5 --set kn_N_m=1.6e7,kt_N_m=8e6,bond_kn_N_m=4e5
"""

import argparse
import dataclasses
import json
import time

import numpy as np

from embank_design.calibration.element3d_triaxial import mohr_coulomb, triaxial
from embank_design.embankment.materials3d import Fill3D, preset3d


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--set", action="append", default=[], help="FIELD=VALUE,... of Fill3D")
    ap.add_argument("--resolution", default="tiny")
    ap.add_argument("--width", type=float, default=1.0)
    ap.add_argument("--strain", type=float, default=0.06)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    for spec in a.set or [""]:
        over = {k: float(v) for k, v in (kv.split("=") for kv in spec.split(",") if kv)}
        fill = dataclasses.replace(Fill3D(), **over)
        t0 = time.perf_counter()
        tests = [triaxial(fill, preset3d(a.resolution), s3, a.width, 2 * a.width,
                          np.random.default_rng(a.seed), max_axial_strain=a.strain) for s3 in (20.0, 50.0, 100.0)]
        s3m = [float(t.curve.sigma3_kPa[t.curve.q_kPa.idxmax()]) for t in tests]
        phi, c = mohr_coulomb(s3m, [t.peak_sigma1_kPa for t in tests])
        row = {"set": over, "resolution": a.resolution, "width_m": a.width, "seed": a.seed,
               "phi_deg": phi, "c_kPa": c, "E50_50kPa_MPa": tests[1].E50_MPa,
               "porosity": [t.porosity for t in tests], "unit_weight_kN_m3": [t.unit_weight_kN_m3 for t in tests],
               "tests": [t.summary() for t in tests], "wall_time_s": time.perf_counter() - t0}
        with open(a.out, "a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"{over}: phi {phi:.1f} deg, c {c:.1f} kPa, E50(50) {tests[1].E50_MPa:.1f} MPa, "
              f"n {tests[1].porosity:.3f}, {row['wall_time_s']:.0f} s", flush=True)


if __name__ == "__main__":
    main()
