"""Run the blind check's paired DEM design on the fixed pool (issue 26), resumable.

    NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 nohup python bench/gap_paired_design.py --resolution tiny \
        > /tmp/gap_paired_design.log 2>&1 &

Rows go to data/gap/runs/campaigns/gap_paired_<resolution>.csv as each run finishes; a killed run
resumes where it stopped. `gap check --simulator dem` then finds them stored.
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", default="tiny")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--per-series", type=int, default=3)
    ap.add_argument("--seeds", default="0,1,2", help="design packing seeds, comma-separated (not 3, 4: the trials')")
    a = ap.parse_args()
    from embank_design.gap.check import pool_observations
    from embank_design.gap.paired import plan_design, run_design

    obs = pool_observations(a.per_series)
    seeds = tuple(int(x) for x in a.seeds.split(","))
    plan = plan_design(obs, a.resolution, seeds=seeds, workers=a.workers)
    print(plan.line(), flush=True)
    t0 = time.perf_counter()
    run_design(plan, workers=a.workers)
    print(f"done in {time.perf_counter() - t0:.0f} s", flush=True)


if __name__ == "__main__":
    main()
