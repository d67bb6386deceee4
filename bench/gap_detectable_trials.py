"""What carried each detectable trial of a paired blind check, and whether the fresh runs saw it.

A trial is detectable (DESIGN §10) when its effect moves an observed output by more than twice
the noise. That shift is the paired design's, interpolated at the truth's strength, and it is
itself a k-seed mean (the check's design seeds) with its own error. For each detectable single-effect trial this prints
the (row, output) whose shift carried the label, with:
- the shift over the noise;
- the designed cell's shift ± its paired standard error (gap.detectability.paired_se), at the
  designed strength on the truth's side;
- the fresh observation's deviation from the baseline over the same noise;
- the verdict.
Nothing is run: the design's rows and the trials' observation files are read.

    python bench/gap_detectable_trials.py data/gap/check/check_dem_paired_campaign.json [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design.gap import check
from embank_design.gap.detectability import paired_se, seed_logs
from embank_design.gap.observations import normalise
from embank_design.gap.surrogate import transform
from embank_design.gap.truth import OBSERVED_COLUMNS


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("check")
    p.add_argument("--data-dir", default="data")
    p.add_argument("--json", default=None)
    a = p.parse_args()
    chk = json.loads(Path(a.check).read_text())
    try:   # the check's own design seeds
        pool, plan, runs, design = check.design_of_check(chk, a.data_dir)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    logs = seed_logs(plan, runs)
    obs_dir = Path(a.data_dir) / chk["observations_dir"]
    out = []
    for t in chk["trials_detail"]:
        if not t.get("detectable") or t["kind"] != "one":
            continue
        (name, s), = t["truth"].items()
        rows = np.asarray(t["rows"])
        obs = normalise(pd.read_csv(obs_dir / f"trial_{t['trial']:03d}.csv"))
        meas = math.log1p(t["scatter"])
        designed = [v for v in design.strengths[name] if np.sign(v) == np.sign(s)] or list(design.strengths[name])
        s_cell = max(designed, key=abs)
        best = None
        for k in OBSERVED_COLUMNS:
            if k not in design.base:
                continue
            noise = np.sqrt(design.noise(k)[rows] ** 2 + meas**2)
            z = design.delta(k, name, [s])[0][rows] / noise
            if not np.isfinite(z).any():
                continue
            j = int(np.nanargmax(np.abs(z)))
            if best is None or abs(z[j]) > abs(best["z"]):
                i = int(rows[j])
                se, n_pairs = paired_se(logs, i, f"{name}={s_cell:g}", k, design.seeds)
                y = float(transform(k, obs[k].iloc[j])) if np.isfinite(obs[k].iloc[j]) else math.nan
                best = {"output": k, "pool_row": i, "energy_kJ": float(pool["energy_J"].iloc[i]) / 1e3, "z": float(z[j]),
                        "designed_strength": s_cell,
                        "designed_shift": float(design.delta(k, name, [s_cell])[0][i]),
                        "designed_shift_se": se, "n_seed_pairs": n_pairs,
                        "observed_z": (y - float(design.base[k][i])) / float(noise[j])}
        rec = {"trial": t["trial"], "effect": name, "strength": s, "outcome_flip": t.get("outcome_flip"),
               "verdict": t["verdict"], "named": t["best_effect"], "carried_by": best}
        out.append(rec)
        b = best
        se = "–" if b["designed_shift_se"] is None else f"{b['designed_shift_se']:.2f}"
        print(f"trial {t['trial']:2d} {name}={s:+.2f}: {b['output']} at {b['energy_kJ']:.0f} kJ, shift/noise "
              f"{b['z']:+.1f}; designed {b['designed_strength']:g}: {b['designed_shift']:+.2f} ± {se} "
              f"({b['n_seed_pairs']} seed pairs); observed {b['observed_z']:+.1f} noise; "
              f"flip {t.get('outcome_flip')}; -> {t['verdict']} {t['best_effect'] or ''}")
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
