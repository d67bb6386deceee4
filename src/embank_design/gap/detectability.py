"""The detectability table of the paired design at some of the blind check's pool conditions, at
one resolution beside another (issue 26: does the campaign resolution's lower seed scatter make
strain rate and cohesion detectable at the top of their priors?).

From the paired design's own rows (campaign `gap_paired_<resolution>` under data/gap/runs/, the
blind check's runs: nothing is run twice), for each pool row asked for whose 45 runs are all
stored:

- the seed scatter of log y of each observed output: the baseline's three seeds (sample sd), every
  cell's (`cells`: each effect and strength, with the seeds' outcomes) and the design's pooled scatter (gap/paired.py: median within-cell variance over the row's cells),
  the noise the diagnosis uses (times sqrt(1 + 1/k));
- per library effect at the designed strengths (the top of each side of its prior), the most-moved
  observed output: paired shift of log y, over the paired noise (seed scatter with the nominal 20 %
  measurement scatter, as `check.detectability_paired`) and over the surrogate's noise (its
  cross-validated error with the same 20 %), beside the same numbers at the other resolution; and
  the shift's own standard error (a 3-seed paired mean: `shift_se_log` from the per-seed
  differences, `shift_se_from_pooled_scatter_log` = pooled sd x sqrt(2/k)).

    python -m embank_design.gap.detectability --resolution campaign --compare tiny --rows 0,5 \
        --out data/gap/detectability_campaign.json

`--run` runs the rows' missing design runs first (`--workers`; the blind check then finds them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from embank_design.gap.check import DETECTABLE_SHIFT, _noise, detectability_paired, pool_observations
from embank_design.gap.paired import AFTER_COLLAPSE, assemble, outcome_of, plan_design, run_design
from embank_design.gap.surrogate import load_surrogate, transform
from embank_design.gap.truth import OBSERVED_COLUMNS

MEASUREMENT_SCATTER = 0.2


def design_at(resolution: str, rows: list[int], data_dir=None, run: bool = False, workers: int = 1):
    """(pool, plan, design rows, PairedDesign) of the pool's `rows` at `resolution`; the design's
    runs must be stored unless `run`."""
    pool = pool_observations(3, data_dir).iloc[rows].reset_index(drop=True)
    plan = plan_design(pool, resolution, workers=workers, data_dir=data_dir)
    if plan.n_todo and not run:
        raise FileNotFoundError(f"{plan.n_todo} of the {plan.n_runs} design runs of pool rows "
                                f"{','.join(map(str, rows))} at {resolution} are not in {plan.campaign} yet "
                                f"(--run runs them)")
    runs = run_design(plan, workers, data_dir=data_dir)
    return pool, plan, runs, assemble(pool, plan, runs)


def seed_logs(plan, runs) -> dict:
    """{(row, cell key, seed): {output: log y}}; a collapsed run's displacements left out (measured
    after the collapse), as in gap/paired.assemble."""
    out = {}
    for c, r in zip(plan.cells, runs):
        key = "baseline" if c.effect is None else f"{c.effect}={c.strength:g}"
        out[(c.row, key, c.seed)] = {k: float(transform(k, float(r[k]))) for k in OBSERVED_COLUMNS
                                     if _kept(r, k)}
    return out


def _kept(r: dict, k: str) -> bool:
    v = r.get(k)
    return (v is not None and math.isfinite(float(v))
            and not (outcome_of(r) == "collapsed" and k in AFTER_COLLAPSE))


def paired_se(logs: dict, row: int, key: str, output: str, seeds) -> tuple[float | None, int]:
    """Standard error of the paired shift of `output` at cell `key` of `row` from the per-seed
    differences (effect - baseline on the same seed, both standing), and their number."""
    d = [logs[(row, key, s)][output] - logs[(row, "baseline", s)][output] for s in seeds
         if (row, key, s) in logs and (row, "baseline", s) in logs
         and output in logs[(row, key, s)] and output in logs[(row, "baseline", s)]]
    return (float(np.std(d, ddof=1) / math.sqrt(len(d))) if len(d) >= 2 else None), len(d)


def cell_scatter(plan, runs) -> dict:
    """Per design row: for every cell (baseline, effect at a strength) the outcomes over the seeds
    and, per observed output, the sample sd of log y over the seeds (a collapsed run's displacements
    left out; None with fewer than two values). The pooled scatter of gap/paired.py is a median over these."""
    out = {}
    for c, r in zip(plan.cells, runs):
        key = "baseline" if c.effect is None else f"{c.effect}={c.strength:g}"
        d = out.setdefault(c.row, {}).setdefault(key, {"outcomes": [], "log": {k: [] for k in OBSERVED_COLUMNS}})
        d["outcomes"].append(outcome_of(r))
        for k in OBSERVED_COLUMNS:
            if _kept(r, k):
                d["log"][k].append(float(transform(k, float(r[k]))))
    return {i: {key: {"outcomes": d["outcomes"],
                      "sd_log": {k: (float(np.std(v, ddof=1)) if len(v) >= 2 else None) for k, v in d["log"].items()}}
                for key, d in cells.items()} for i, cells in out.items()}


def table(resolution: str, compare: str | None, rows: list[int], data_dir=None, run: bool = False,
          workers: int = 1) -> dict:
    sur = load_surrogate(None, data_dir)
    res = {}
    for r in [resolution] + ([compare] if compare else []):
        pool, plan, runs, design = design_at(r, rows, data_dir, run and r == resolution, workers)
        walls = [float(x["wall_time_s"]) for x in runs if x.get("wall_time_s") is not None]
        res[r] = {"design": design, "plan": plan, "runs": runs, "pool": pool,
                  "cells": cell_scatter(plan, runs), "logs": seed_logs(plan, runs), "top": detectability_paired(design, sur, MEASUREMENT_SCATTER,
                                                                                   at="top"),
                  "wall": walls}
    meas = math.log1p(MEASUREMENT_SCATTER)
    conditions = []
    main = res[resolution]
    for i in range(len(rows)):
        p = main["pool"].iloc[i]
        cond = {"pool_row": rows[i], "test_id": str(p["test_id"]), "energy_kJ": float(p["energy_J"]) / 1e3,
                "mass_kg": float(p["mass_kg"]), "velocity_m_s": float(p["velocity_m_s"]),
                "impact_height_m": float(p["impact_height_m"]), "seed_scatter_log": {}}
        for r, d in res.items():
            des = d["design"]
            cond["seed_scatter_log"][r] = {
                "baseline_sd": d["cells"][i]["baseline"]["sd_log"],
                "baseline_outcomes": d["cells"][i]["baseline"]["outcomes"],
                "cells": d["cells"][i],
                "pooled_sd": {k: float(des.scatter[k][i]) for k in OBSERVED_COLUMNS if k in des.scatter},
                "paired_noise_with_measurement": {k: math.hypot(float(des.noise(k)[i]), meas)
                                                  for k in OBSERVED_COLUMNS if k in des.scatter},
                "n_collapsed_runs": sum(1 for c in des.collapsed_displacements if c["row"] == i)}
        conditions.append(cond)
    surrogate_noise = {k: _noise(sur, k, MEASUREMENT_SCATTER) for k in OBSERVED_COLUMNS if k in sur.coef}
    rows_out = []
    for name, by_strength in main["top"].items():
        for st, by_e in by_strength.items():
            for i, (e, cell) in enumerate(by_e.items()):
                row = {"effect": name, "strength": cell["strength"], "pool_row": rows[i], "energy": e}
                for r, d in res.items():
                    c = d["top"][name][st][e]
                    des = d["design"]
                    se, n_pairs = (paired_se(d["logs"], i, f"{name}={cell['strength']:g}", c["output"], des.seeds)
                                   if c.get("output") else (None, 0))
                    row[r] = {"output": c.get("output"), "shift_log": c.get("shift_log"),
                              "shift_se_log": se, "n_seed_pairs": n_pairs,
                              "shift_se_from_pooled_scatter_log": (float(des.scatter[c["output"]][i])
                                                                   * math.sqrt(2.0 / len(des.seeds))
                                                                   if c.get("output") else None),
                              "paired_noise_log": c.get("paired_noise_log"),
                              "shift_over_paired_noise": c.get("shift_over_noise"),
                              "surrogate_noise_log": c.get("surrogate_noise_log"),
                              "shift_over_surrogate_noise": c.get("shift_over_surrogate_noise"),
                              "collapse_p": [c.get("collapse_p_baseline"), c.get("collapse_p_effect")],
                              "detectable": c.get("detectable")}
                rows_out.append(row)
    return {
        "what": "paired shift / noise per library effect at the top of its prior (the designed strengths), at "
                "pool conditions of the blind check, at two resolutions; noise = seed scatter (pooled, x sqrt(1+1/k)) "
                "with 20 % measurement scatter, beside the surrogate's noise (cross-validated error with the same "
                "20 %); detectable: shift over noise > 2 or the most likely outcome flips",
        "command": "python -m embank_design.gap.detectability " + " ".join(sys.argv[1:]),
        "resolution": resolution, "compare": compare, "pool_rows": rows, "detectable_shift": DETECTABLE_SHIFT,
        "measurement_scatter": MEASUREMENT_SCATTER, "surrogate_campaign": sur.campaign,
        "surrogate_noise_log": surrogate_noise,
        "design": {r: {"campaign": d["plan"].campaign, "n_runs": d["plan"].n_runs,
                       "median_wall_time_s": float(np.median(d["wall"])) if d["wall"] else None,
                       "model_hashes": d["design"].model_hashes, "n_collapsed_runs": d["design"].n_collapsed}
                   for r, d in res.items()},
        "conditions": conditions,
        "table": rows_out,
    }


def lines(t: dict) -> list[str]:
    r0, r1 = t["resolution"], t["compare"]

    def f(v, fmt=".2f"):
        return "-" if v is None else format(v, fmt)

    out = [f"seed scatter of log y (baseline sd over 3 seeds / pooled over the row's cells), {r0}"
           + (f" vs {r1}" if r1 else "") + "; surrogate noise with 20 % scatter:"]
    for c in t["conditions"]:
        out.append(f"  {c['test_id']} {c['energy_kJ']:.0f} kJ (v {c['velocity_m_s']:.1f} m/s):")
        for k in t["surrogate_noise_log"]:
            s = [f"{r}: {f(c['seed_scatter_log'][r]['baseline_sd'].get(k))} / {f(c['seed_scatter_log'][r]['pooled_sd'].get(k))}"
                 for r in c["seed_scatter_log"]]
            out.append(f"    {k:<25}" + "   ".join(s) + f"   surrogate {t['surrogate_noise_log'][k]:.2f}")
    out.append("shift / noise at the top of each prior (most-moved output):")
    out.append(f"  {'effect':<19}{'strength':>8} {'energy':>8}  " + "  ".join(
        f"{r + ': output':<28}{'shift':>6}{'+-se':>6}{'noise':>6}{'z':>5}" for r in [r0] + ([r1] if r1 else []))
        + f"  {'z surr.':>7}  P(collapse) {r0}")
    for row in t["table"]:
        s = f"  {row['effect']:<19}{row['strength']:>+8.2f} {row['energy']:>8}  "
        for r in [r0] + ([r1] if r1 else []):
            c = row[r]
            s += (f"{(c['output'] or '-'):<28}{f(c['shift_log'], '+.2f'):>6}{f(c['shift_se_log']):>6}"
                  f"{f(c['paired_noise_log']):>6}"
                  f"{f(c['shift_over_paired_noise'], '.1f'):>5}  ")
        p0, p1 = row[r0]["collapse_p"]
        s += f"{f(row[r0]['shift_over_surrogate_noise'], '.1f'):>7}  {f(p0)} -> {f(p1)}"
        out.append(s)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m embank_design.gap.detectability", description=__doc__.split("\n\n")[0])
    ap.add_argument("--resolution", default="campaign")
    ap.add_argument("--compare", default="tiny", help="second resolution ('' for none)")
    ap.add_argument("--rows", default="0,5", help="pool rows (0-5), comma-separated")
    ap.add_argument("--run", action="store_true", help="run the rows' missing design runs first")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--data-dir", default=None)
    ap.add_argument("--out", default=None, help="JSON file")
    a = ap.parse_args(argv)
    rows = [int(x) for x in a.rows.split(",") if x.strip()]
    if not rows or any(not 0 <= r <= 5 for r in rows):
        print(f"error: rows={a.rows!r}: pool rows are 0-5", file=sys.stderr)
        return 2
    try:
        t = table(a.resolution, a.compare or None, rows, a.data_dir, a.run, a.workers)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print("\n".join(lines(t)))
    if a.out:
        from pathlib import Path

        from embank_design.files import write_text_atomic
        from embank_design.gap.api import _jsonable

        write_text_atomic(Path(a.out), json.dumps(_jsonable(t), indent=1))
        print(f"wrote {a.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
