"""How much of a paired blind check's held-out gap any diagnosis could remove, trial by trial.

DESIGN §10 scores the median held-out shrink on the detectable trials: 1 − RMS(log error after
adding the named effect at its held-out strengths) / RMS(before), over every output a row reports.
For each detectable single-effect trial this prints, beside the shrink the diagnosis scored:
- the design ceiling: the truth at its true strength through the design's dose-response
  (gap.check.oracle_shrink_ratio): what a diagnosis that named the truth and its strength
  exactly would score on these observations;
- the noise ceiling (gap.check.noise_shrink_ceiling): 1 − sqrt(mean σ² / (mean σ² + mean
  shift²)) over the rows and outputs, the expected shrink if the design's shift at the truth were
  exact and only the noise σ (seed and measurement scatter) were left; it is approached only as
  the design's seed count grows;
- the same noise ceiling with the seed scatter cut to DESIGN §10's 3D target (0.15 in log).
Nothing is run: the design's rows and the trials' observation files are read.

    python bench/gap_shrink_ceiling.py data/gap/check/check_dem_paired_campaign_seed1.json [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design.gap import check
from embank_design.gap.observations import normalise
from embank_design.gap.paired_diagnose import PairedData


SEED_SD_3D_TARGET = 0.15   # DESIGN §10: the 3D model must cut the seed scatter to this (log)


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("check")
    p.add_argument("--data-dir", default="data")
    p.add_argument("--json", default=None)
    a = p.parse_args()
    chk = json.loads(Path(a.check).read_text())
    try:
        _, _, _, design = check.design_of_check(chk, a.data_dir)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    obs_dir = Path(a.data_dir) / chk["observations_dir"]
    out = []
    print(f"{a.check}: design seeds {list(design.seeds)}")
    for t in chk["trials_detail"]:
        if not t.get("detectable") or t["kind"] != "one":
            continue
        (name, s), = t["truth"].items()
        rows = np.asarray(t["rows"])
        obs = normalise(pd.read_csv(obs_dir / f"trial_{t['trial']:03d}.csv"))
        sub = design.subset(rows)
        sub.obs = obs
        d = PairedData(obs, sub)
        ratio = check.oracle_shrink_ratio(d, t["truth"])
        rec = {"trial": t["trial"], "effect": name, "strength": s, "named": t["best_effect"],
               "shrink": check.trial_shrink(t), "design_ceiling": None if ratio is None else 1.0 - ratio,
               "noise_ceiling": 1.0 - check.noise_shrink_ceiling(d, t["truth"]),
               "noise_ceiling_seed_sd_0.15": 1.0 - check.noise_shrink_ceiling(d, t["truth"],
                                                                            seed_sd=SEED_SD_3D_TARGET)}
        out.append(rec)
        print(f"trial {t['trial']:2d} {name}={s:+.2f} -> {t['best_effect'] or 'none'}: shrink {rec['shrink']:+.2f}, "
              f"design ceiling {rec['design_ceiling']:+.2f}, noise ceiling {rec['noise_ceiling']:+.2f} "
              f"({rec['noise_ceiling_seed_sd_0.15']:+.2f} at seed scatter {SEED_SD_3D_TARGET})")
    if out:
        med = {k: float(np.median([r[k] for r in out])) for k in ("shrink", "design_ceiling", "noise_ceiling",
                                                              "noise_ceiling_seed_sd_0.15")}
        print("median over the detectable trials: " + ", ".join(f"{k} {v:+.2f}" for k, v in med.items()))
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
