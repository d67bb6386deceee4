"""Validate the 3D segment with nothing fitted on the full-scale tests (DESIGN §4a, issue #24).

1. MEANO-1 on several packing seeds: the seed's 1.17 m, 5000 kg cube at 31 m/s on layers 5–6
   (3.0 m) of the 4.2 m section: footprint 0.45–0.75 m and bulging 0.085–0.26 m (the field's
   0.6 m and 0.17 m), as the mean over seeds with a coefficient of variation ≤ 0.15 each; the
   block stopped (not a fall-back: `settled`, ended at rest or clear), the structure standing
   (not collapsed), an impact of 20–200 ms, energy closure ≤ 2 %.
2. The rest of the 2D validation (calibration/validate.py), on the 3D segment: MEANO-2 (the
   first 4200 kJ impact holds, the second on the damaged state fails), MEANO-U1 (unreinforced:
   block stopped, collapse), the six PFC2D cases of Table 2 (a peer: errors printed, not
   fitted), the seed's findings (a)–(c); (d) becomes MEANO-1 above; (e) (finer discretisation
   stiffer) needs the `fine` preset, eight times the spheres, and is reported as not run unless
   it was.
3. 2D beside 3D: the 2D validation file's rows (data/validation/latest.json) next to these.

Runs are kept as rows in data/validation/3d/runs.jsonl keyed by case key, spec hash and model
hash, appended as each finishes, so a killed validation resumes and a subset (`only`) can be
run on its own; the report (data/validation/3d/latest.json, written atomically) needs every
case.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from embank_design.calibration.calibrate import CAL_BLOCK
from embank_design.calibration.validate import (CLOSURE_LIMIT, DURATION_RANGE_S, evaluate,
                                                plan as plan_2d)
from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, spec_hash
from embank_design.files import write_text_atomic

MEANO1_FOOTPRINT_M = (0.45, 0.75)     # issue #24 item 5: the field's 0.6 m
MEANO1_BULGING_M = (0.085, 0.26)      # the field's 0.17 m
MEANO1_CV_MAX = 0.15
DEFAULT_SEEDS = (0, 1, 2)


def meano1_case(seed: int, resolution: str = "campaign") -> CaseSpec:
    block = BlockSpec(CAL_BLOCK.mass_kg, CAL_BLOCK.velocity_m_s, "cubic", CAL_BLOCK.density_kg_m3)
    return CaseSpec(EmbankmentSpec(resolution=resolution), block, impact_height_m=3.0, seed=seed,
                    max_time_s=3.0)


def plan3d(resolution: str = "campaign", seeds=DEFAULT_SEEDS, with_fine: bool = False) -> dict:
    """Named cases (key → CaseSpec): MEANO-1 per seed, then the 2D plan's cases on seed 0
    (their slice settings dropped: the 3D model has none)."""
    cases = {f"MEANO-1-seed-{s}": meano1_case(s, resolution) for s in seeds}
    for key, case in plan_2d(resolution, seeds[0], "B").items():
        if key.startswith("calibration-") or key == "MEANO-1-field":   # (d), (e): module notes
            continue
        cases[key] = CaseSpec(case.embankment, case.block, case.impact_height_m, case.seed,
                              case.effects, case.impact_number, min(case.max_time_s, 3.0))
    if with_fine:
        cases["calibration-fine"] = meano1_case(seeds[0], "fine")
    return cases


def _cv(values) -> float:
    v = np.asarray(values, float)
    return float(np.std(v, ddof=1) / np.mean(v)) if len(v) > 1 and np.mean(v) > 0 else float("nan")


def meano1_report(results: dict) -> dict:
    """MEANO-1's checks over the seeds run (item 1 of the module notes)."""
    runs = {k: v for k, v in results.items() if k.startswith("MEANO-1-seed-")}
    if not runs:
        raise ValueError("no MEANO-1 run: nothing to validate")
    pen = [r["uphill_penetration_m"] for r in runs.values()]
    bul = [r["downhill_displacement_m"] for r in runs.values()]
    lo, hi = DURATION_RANGE_S
    checks = [
        ("footprint (mean over seeds) within 0.45-0.75 m", MEANO1_FOOTPRINT_M[0] <= np.mean(pen) <= MEANO1_FOOTPRINT_M[1], float(np.mean(pen))),
        ("bulging (mean over seeds) within 0.085-0.26 m", MEANO1_BULGING_M[0] <= np.mean(bul) <= MEANO1_BULGING_M[1], float(np.mean(bul))),
        ("footprint CV over seeds <= 0.15", len(pen) >= 3 and _cv(pen) <= MEANO1_CV_MAX, _cv(pen)),
        ("bulging CV over seeds <= 0.15", len(bul) >= 3 and _cv(bul) <= MEANO1_CV_MAX, _cv(bul)),
        ("block stopped and settled on every seed", all(r["block_stopped"] and r["settled"] for r in runs.values()),
         float(sum(r["block_stopped"] and r["settled"] for r in runs.values()))),
        ("structure standing on every seed", not any(r["collapsed"] for r in runs.values()),
         float(sum(not r["collapsed"] for r in runs.values()))),
        (f"impact duration {lo * 1e3:.0f}-{hi * 1e3:.0f} ms on every seed",
         all(lo <= r["impact_duration_s"] <= hi for r in runs.values()),
         float(np.median([r["impact_duration_s"] for r in runs.values()]))),
        (f"energy closure <= {CLOSURE_LIMIT:.0%} on every seed",
         all(r["energy_balance_error"] <= CLOSURE_LIMIT for r in runs.values()),
         float(max(r["energy_balance_error"] for r in runs.values()))),
    ]
    rows = [{"test_id": "MEANO-1", "output": q, "simulated": float(np.mean(v)), "reference": ref,
             "relative_error": (float(np.mean(v)) - ref) / ref, "passed": bool(rng[0] <= np.mean(v) <= rng[1]),
             "seeds": {k: float(x) for k, x in zip(runs, v)}, "cv": _cv(v)}
            for q, v, ref, rng in (("uphill_penetration_m", pen, 0.6, MEANO1_FOOTPRINT_M),
                                   ("downhill_displacement_m", bul, 0.17, MEANO1_BULGING_M))]
    return {"rows": rows, "checks": [{"name": n, "passed": bool(p), "value": v} for n, p, v in checks],
            "passed": all(p for _, p, _ in checks), "n_seeds": len(runs),
            "runs": {k: {q: r.get(q) for q in ("uphill_penetration_m", "downhill_displacement_m",
                                               "downhill_displacement_width_m", "impact_duration_s",
                                               "impact_force_kN", "block_stopped", "settled", "ended_by",
                                               "collapsed", "energy_balance_error", "energy_damping",
                                               "energy_friction", "n_particles", "impact_wall_time_s",
                                               "model_hash")}
                     for k, r in runs.items()}}


def evaluate3d(results: dict, resolution: str, side_2d: dict | None = None) -> dict:
    """The 3D validation report from {case key: outputs} (every case of plan3d)."""
    seed0 = next(k for k in results if k.startswith("MEANO-1-seed-"))
    fine_run = "calibration-fine" in results
    full = dict(results)
    full["calibration-coarse"] = results[seed0]          # (e): campaign against fine, if run
    full.setdefault("calibration-fine", results[seed0])
    full["MEANO-1-field"] = results[seed0]               # (d) is dropped below
    rep = evaluate(full, resolution, "3d")
    rep["slice_model"] = None
    rep["slice_parameter"] = None
    rep["model"] = "3d"
    m1 = meano1_report(results)
    rep["meano1"] = m1
    rep["rows"] = m1["rows"] + rep["rows"]
    # (d) is the 2D slice's "safe side" check: in 3D MEANO-1 is a validation, above
    rep["findings"] = [f for f in rep["findings"] if not f["name"].startswith("(d)")]
    if not fine_run:
        rep["findings"] = [f for f in rep["findings"] if not f["name"].startswith("(e)")]
        rep["findings"].append({"name": "(e) finer discretisation stiffer", "passed": False, "value": None,
                                "numbers": "not run: the 'fine' preset (8x the spheres) is beyond this validation's budget",
                                "trivial": True})
    for alias in ("MEANO-1-field", "calibration-coarse", "calibration-fine"):
        if alias not in results:
            rep["runs"].pop(alias, None)
    hashes = sorted({str(v.get("model_hash")) for v in results.values()})
    rep["model_hash"] = results[next(iter(results))].get("model_hash")
    rep["model_hashes"] = hashes
    if side_2d is not None:
        rep["side_by_side_2d"] = {"model_hash": side_2d.get("model_hash"),
                                  "slice_model": side_2d.get("slice_model"), "rows": side_2d.get("rows", [])}
    return rep


class RunStore:
    """Rows of finished runs (runs.jsonl): appended one JSON line each, keyed by case key, spec
    hash and model hash; a half-written last line (a kill mid-write) is ignored."""

    def __init__(self, path: Path):
        self.path = Path(path)

    def load(self) -> dict:
        out = {}
        if self.path.is_file():
            for line in self.path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if not isinstance(row, dict) or "model_hash" not in row:
                    continue
                out[(row["key"], row["spec_hash"], row["model_hash"])] = row["outputs"]
        return out

    def add(self, key: str, case: CaseSpec, model_hash: str, outputs: dict) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        line = json.dumps({"key": key, "spec_hash": spec_hash(case), "model_hash": model_hash,
                           "outputs": outputs}, default=float)
        with open(self.path, "a") as f:
            f.write(line + "\n")
            f.flush()
            os.fsync(f.fileno())


def validate3d(data_dir: Path, resolution: str = "campaign", seeds=DEFAULT_SEEDS,
               half_length_m: float | None = None, only: tuple[str, ...] = (), progress=None,
               run_case=None) -> dict:
    """Run (or take from runs.jsonl) every case of plan3d, or those whose key starts with one of
    `only`; returns {"results": {key: outputs}, "missing": [keys], "report": report or None}."""
    from embank_design.embankment.materials3d import Fill3D, preset3d
    from embank_design.impact.provenance import model_hash_3d
    from embank_design.impact.runner3d import DEFAULT_HALF_LENGTH_M, run_case3d

    half = DEFAULT_HALF_LENGTH_M if half_length_m is None else half_length_m
    cases = plan3d(resolution, tuple(seeds))
    store = RunStore(Path(data_dir) / "validation" / "3d" / "runs.jsonl")
    done = store.load()
    results, missing = {}, []
    todo = [k for k in cases if not only or any(k.startswith(o) for o in only)]
    for n, key in enumerate(cases):
        case = cases[key]
        m_hash = model_hash_3d(case, Fill3D(), preset3d(case.embankment.resolution), half, False)
        hit = done.get((key, spec_hash(case), m_hash))
        if hit is not None:
            results[key] = hit
            continue
        if key not in todo:
            missing.append(key)
            continue
        if progress is not None:
            progress(n, len(cases), key)
        out = (run_case or run_case3d)(case, half_length_m=half)
        store.add(key, case, m_hash, out)
        results[key] = out
    report = None
    if not missing:
        side = Path(data_dir) / "validation" / "latest.json"
        report = evaluate3d(results, resolution, json.loads(side.read_text()) if side.is_file() else None)
        report["segment_half_length_m"] = half
        report["seeds"] = list(seeds)
    return {"results": results, "missing": missing, "report": report}


def write_report(report: dict, data_dir: Path) -> Path:
    """data/validation/3d/latest.json, atomically."""
    return write_text_atomic(Path(data_dir) / "validation" / "3d" / "latest.json",
                             json.dumps(report, indent=1, default=float) + "\n")

