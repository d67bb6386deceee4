"""The impact phase's time step against the Meano results (not a test; issue 14, DESIGN §11).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/dt_study.py --safety 0.25,0.35,0.5 --seeds 0-6 \
        [--out results/dt_study.jsonl]
    python bench/dt_study.py --summary results/dt_study.jsonl

Runs the shipped Meano case (`CaseSpec(seed=s)`, campaign resolution, the calibrated model) with
`runner.IMPACT_DT_SAFETY` set to each safety in turn (the time step is that fraction of the
critical step, Model.critical_dt rule "contacts"), one JSON line per run, appended as it goes (a
killed study resumes: runs already in the file are skipped). `--summary` prints the outputs seed
by seed, their means with standard errors, the paired differences from the shipped 0.35 and the
steps per simulated second. A safety other than the shipped 0.35 is another model, so these rows
are not campaign rows.
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

import numpy as np

KEYS = ("uphill_penetration_m", "downhill_displacement_m", "broken_bonds_geogrid", "broken_bonds_soil", "ended_by",
        "impact_time_s", "n_steps", "energy_friction", "energy_damping", "energy_bond_breakage", "energy_elastic",
        "energy_kinetic", "energy_gravity", "energy_balance_error")
SHIPPED = 0.35


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def run(safeties: list[float], seeds: list[int], out: Path) -> None:
    from embank_design.config import CaseSpec  # noqa: PLC0415 (heavy imports only for runs)
    from embank_design.impact import runner  # noqa: PLC0415

    done = {(r["safety"], r["seed"]) for r in _rows(out)} if out.exists() else set()
    for seed in seeds:
        for s in safeties:
            if (s, seed) in done:
                continue
            runner.IMPACT_DT_SAFETY = s
            t0 = time.perf_counter()
            o = runner.run_impact(CaseSpec(seed=seed)).outputs
            row = {"safety": s, "seed": seed, "wall_s": round(time.perf_counter() - t0, 1),
                   **{k: (round(o[k], 5) if isinstance(o[k], float) else o[k]) for k in KEYS}}
            with out.open("a") as f:
                f.write(json.dumps(row) + "\n")
            print(json.dumps(row), flush=True)


def _rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def summary(path: Path) -> None:
    by = collections.defaultdict(dict)
    for r in _rows(path):
        by[r["safety"]][r["seed"]] = r
    safeties = sorted(by)
    seeds = sorted(set.intersection(*(set(by[s]) for s in safeties)))
    print(f"{len(seeds)} seeds run at every safety: {seeds}")
    print("seed | " + " | ".join(f"safety {s}: pen m, down m, end, t s, closure" for s in safeties))
    for sd in seeds:
        cells = [f"{by[s][sd]['uphill_penetration_m']:.3f}, {by[s][sd]['downhill_displacement_m']:.3f}, "
                 f"{by[s][sd]['ended_by']}, {by[s][sd]['impact_time_s']:.2f}, "
                 f"{100 * by[s][sd]['energy_balance_error']:.2f} %" for s in safeties]
        print(f"{sd} | " + " | ".join(cells))
    for key in ("uphill_penetration_m", "downhill_displacement_m", "energy_balance_error", "broken_bonds_soil"):
        cells = []
        for s in safeties:
            v = np.array([by[s][sd][key] for sd in seeds], float)
            cells.append(f"{s}: {v.mean():.4g} ± {v.std(ddof=1) / np.sqrt(len(v)):.2g} (sd {v.std(ddof=1):.3g})")
        print(f"mean ± s.e. {key}: " + " | ".join(cells))
    if SHIPPED in by:
        for key in ("uphill_penetration_m", "downhill_displacement_m"):
            for s in safeties:
                if s == SHIPPED:
                    continue
                d = np.array([by[s][sd][key] - by[SHIPPED][sd][key] for sd in seeds])
                print(f"paired {key}, {s} - {SHIPPED}: {d.mean():+.4f} ± {d.std(ddof=1) / np.sqrt(len(d)):.4f} m")
    for s in safeties:
        rate = np.mean([by[s][sd]["n_steps"] / by[s][sd]["impact_time_s"] for sd in seeds])
        print(f"safety {s}: {rate:.0f} steps per simulated second")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--safety", default="0.25,0.35,0.5")
    ap.add_argument("--seeds", default="0-6", help="a seed or a range lo-hi")
    ap.add_argument("--out", default="results/dt_study.jsonl")
    ap.add_argument("--summary", help="print the summary of this file and stop")
    a = ap.parse_args()
    if a.summary:
        summary(Path(a.summary))
        return
    run([float(s) for s in a.safety.split(",")], _seeds(a.seeds), Path(a.out))
    summary(Path(a.out))


if __name__ == "__main__":
    main()
