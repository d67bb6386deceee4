"""Structure-scale calibration: each slice model's one parameter fitted to MEANO-1 (DESIGN §4.2).

The fill is calibrated before, on element tests (calibration/element.py), and is not touched
here. For slice model B the parameter is kappa (activated length in block sizes, [2, 20]), for C
psi (side-shear strength factor, [0.3, 3]); DESIGN §2.

Target: row MEANO-1 of data/reference/reference_tests.csv, residual footprint 0.6 m (±25 %) and
downhill bulging 0.17 m (±50 %), block stopped and settled, structure standing, the block in a
crater (peak penetration ≥ half the residual footprint), in the seed's own calibration
configuration (row PFC-CAL): a 1.17 m cubic block of 5000 kg (density 5000/1.17³ ≈ 3120 kg/m³)
at 31 m/s, block centre 3.0 m above the base of the default 4.2 m / 5.0 m / 67° section, landing
on layers 5–6.

Search, per slice model: a scan of the parameter range (log-spaced, every packing seed of every
value run in parallel), then a bounded Brent search (scipy `minimize_scalar`) of the
seed-averaged misfit between the scan values that bracket the best one. The misfit is the sum
of the squared errors of the two outputs in units of their tolerances, plus a penalty for each
seed in which the block is not stopped, the run did not settle or the structure collapsed.
Several packing seeds give the calibration's own scatter (seed-to-seed spread at the fitted value).

Recorded inconsistency: the seed reports the block hit "the upper part, where the embankment
had a thickness of about 1.2 m", but the reported geometry is 1.43 m thick at its crest and
about 2.45 m at 3.0 m, where the seed's own PFC2D block landed. We calibrate in the PFC2D
configuration (3.0 m) and record the discrepancy with the calibration.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
from pathlib import Path

import numpy as np

from embank_design.config import DEFAULT_MAX_TIME_S, SLICE_MODELS, BlockSpec, CaseSpec, EmbankmentSpec
from embank_design.embankment.materials import MaterialSet, default_set, fit_is_used

TARGET = {"uphill_penetration_m": 0.6, "downhill_displacement_m": 0.17}
TOLERANCE = {"uphill_penetration_m": 0.25, "downhill_displacement_m": 0.5}   # relative
TARGET_SOURCE = "MEANO-1 (seed §2.2 step 2, measured); configuration of PFC-CAL (seed §3.2)"
CAL_BLOCK = BlockSpec(mass_kg=5000.0, velocity_m_s=31.0, shape="cubic", density_kg_m3=5000.0 / 1.17**3)
CAL_IMPACT_HEIGHT_M = 3.0
FAIL_PENALTY = 4.0        # misfit added per seed not stopped / not settled / collapsed
PRIOR_WARNING_FACTOR = 2.0  # a fitted parameter beyond this factor of its prior is flagged
KEPT = ("uphill_penetration_m", "uphill_penetration_peak_m", "downhill_displacement_m", "crest_settlement_m",
        "collapsed", "block_stopped", "settled", "broken_bonds_soil", "broken_bonds_geogrid", "ruptured_layers",
        "impact_duration_s", "impact_force_kN", "energy_damping", "energy_friction", "energy_side_shear",
        "energy_bond_breakage", "energy_balance_error", "prep_broken_bonds", "porosity", "unit_weight_kN_m3",
        "wall_time_s", "n_steps", "model_hash")
INCONSISTENCY = ("seed §2.2 says the block hit where the embankment was about 1.2 m thick; the "
                 "reported geometry (4.2 m high, 5.0 m base, 67° faces) is 1.43 m thick at the crest "
                 "and 2.45 m at 3.0 m, where the seed's PFC2D calibration block landed (layers 5–6). "
                 "Calibrated at 3.0 m (the PFC2D configuration); the 1.2 m is not reproducible "
                 "with the reported geometry.")


def calibration_case(resolution: str = "campaign", seed: int = 0, slice_model: str = "B",
                     slice_parameter: float | None = None, max_time_s: float = DEFAULT_MAX_TIME_S) -> CaseSpec:
    return CaseSpec(embankment=EmbankmentSpec(resolution=resolution), block=CAL_BLOCK,
                    impact_height_m=CAL_IMPACT_HEIGHT_M, seed=seed, max_time_s=max_time_s,
                    slice_model=slice_model, slice_parameter=slice_parameter)


def checks(out: dict) -> dict:
    """Pass/fail of each acceptance criterion of one run (or of seed means)."""
    pen, down = out["uphill_penetration_m"], out["downhill_displacement_m"]
    return {
        "footprint": abs(pen - TARGET["uphill_penetration_m"]) <= TOLERANCE["uphill_penetration_m"] * 0.6,
        "bulging": abs(down - TARGET["downhill_displacement_m"]) <= TOLERANCE["downhill_displacement_m"] * 0.17,
        "stopped": bool(out["block_stopped"]),
        "settled": bool(out["settled"]),
        "standing": not bool(out["collapsed"]),
        "crater": out["uphill_penetration_peak_m"] >= 0.5 * pen,
    }


def misfit(per_seed: list[dict]) -> float:
    """Squared errors of the seed means in units of their tolerances, plus FAIL_PENALTY per
    seed not stopped, not settled or collapsed [-]."""
    m = 0.0
    for k, v in TARGET.items():
        mean = float(np.mean([o[k] for o in per_seed]))
        m += ((mean - v) / (TOLERANCE[k] * v)) ** 2
    bad = sum((not o["block_stopped"]) or (not o["settled"]) or o["collapsed"] for o in per_seed)
    return m + FAIL_PENALTY * bad


def _run_outputs(case: CaseSpec, mats: MaterialSet) -> dict:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from embank_design.impact.runner import run_impact

    out = run_impact(case, materials=mats).outputs
    return {k: (v if isinstance(v, (bool, str)) or v is None else float(v)) for k, v in out.items() if k in KEPT}


class _Runner:
    """Runs (parameter, seed) cases, in a process pool when there are several, and remembers
    every evaluation."""

    def __init__(self, slice_model, seeds, resolution, mats, workers, run_case, log):
        self.slice_model, self.seeds, self.resolution, self.mats = slice_model, tuple(seeds), resolution, mats
        self.workers, self.run_case, self.log = workers, run_case, log
        self.evaluations: list[dict] = []

    def evaluate(self, params: list[float]) -> list[dict]:
        cases = [calibration_case(self.resolution, s, self.slice_model, p) for p in params for s in self.seeds]
        if self.run_case is not None:
            raw = [self.run_case(c, self.mats) for c in cases]
        elif self.workers > 1 and len(cases) > 1:
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(max_workers=min(self.workers, len(cases))) as pool:
                raw = list(pool.map(_run_outputs, cases, [self.mats] * len(cases)))
        else:
            raw = [_run_outputs(c, self.mats) for c in cases]
        recs = []
        for n, p in enumerate(params):
            per_seed = [dict(o, seed=s) for o, s in zip(raw[n * len(self.seeds):(n + 1) * len(self.seeds)], self.seeds)]
            mean = {k: float(np.mean([o[k] for o in per_seed])) for k in ("uphill_penetration_m",
                                                                           "uphill_penetration_peak_m",
                                                                           "downhill_displacement_m")}
            rec = {"parameter": float(p), "per_seed": per_seed, "mean": mean, "misfit": misfit(per_seed),
                   "n_failed": sum((not o["block_stopped"]) or (not o["settled"]) or o["collapsed"] for o in per_seed)}
            self.evaluations.append(rec)
            self.log(f"{self.slice_model} {SLICE_MODELS[self.slice_model][0]} = {p:.3g}: footprint "
                     f"{mean['uphill_penetration_m']:.3f} m, bulging {mean['downhill_displacement_m']:.3f} m, "
                     f"{rec['n_failed']}/{len(per_seed)} seeds failed, misfit {rec['misfit']:.3g}")
            recs.append(rec)
        return recs


def fit_slice_model(slice_model: str, seeds, resolution: str, mats: MaterialSet, max_evals: int = 8,
                    n_scan: int = 4, workers: int = 2, run_case=None, log=print) -> dict:
    """Fit one slice model's parameter to MEANO-1. Returns its record for the calibration file."""
    from scipy.optimize import minimize_scalar

    name, (lo, hi), prior = SLICE_MODELS[slice_model]
    run = _Runner(slice_model, seeds, resolution, mats, workers, run_case, log)
    n_scan = max(2, min(n_scan, max_evals))
    scan = [float(np.clip(v, lo, hi)) for v in np.exp(np.linspace(math.log(lo), math.log(hi), n_scan))]
    recs = run.evaluate(scan)
    k = int(np.argmin([r["misfit"] for r in recs]))
    a = math.log(scan[max(k - 1, 0)])
    b = math.log(scan[min(k + 1, n_scan - 1)])
    left = max_evals - n_scan
    if left > 0 and b > a:
        minimize_scalar(lambda x: run.evaluate([float(np.clip(math.exp(x), lo, hi))])[0]["misfit"], bounds=(a, b),
                        method="bounded",
                        options={"xatol": 0.03, "maxiter": left})
    best = min(run.evaluations, key=lambda r: r["misfit"])
    per_seed = best["per_seed"]
    mean_out = {k: float(np.mean([o[k] for o in per_seed])) for k in ("uphill_penetration_m", "uphill_penetration_peak_m",
                                                                       "downhill_displacement_m")}
    crit_seeds = [checks(o) for o in per_seed]
    crit = {c: all(s[c] for s in crit_seeds) for c in crit_seeds[0]}
    mean_checks = checks(dict(mean_out, block_stopped=crit["stopped"], settled=crit["settled"],
                              collapsed=not crit["standing"]))
    crit["footprint"], crit["bulging"] = mean_checks["footprint"], mean_checks["bulging"]
    reached = all(crit.values())
    # a best fit out of tolerance is still used when the section holds the calibration block on
    # every seed (stopped, settled, standing): its errors are the model's, and they are stated
    usable = reached or (crit["stopped"] and crit["settled"] and crit["standing"])
    p = best["parameter"]
    warning = None
    if p > PRIOR_WARNING_FACTOR * prior or p < prior / PRIOR_WARNING_FACTOR:
        warning = (f"{name} = {p:.3g} is far from its prior {prior:g}: it lumps resistance the 2D section "
                   f"lacks (DESIGN §2)")
    failed = [c for c, ok in crit.items() if not ok]
    status = ("target reached" if reached else
              f"target NOT reached at the best {name} = {p:.3g}: fails {', '.join(failed)} (footprint "
              f"{mean_out['uphill_penetration_m']:.2f} m vs 0.6, bulging {mean_out['downhill_displacement_m']:.2f} m "
              f"vs 0.17, {best['n_failed']}/{len(per_seed)} seeds not stopped/settled/standing)"
              + ("; used as the best fit, with these errors" if usable and not reached else ""))
    return {
        "slice_model": slice_model, "parameter_name": name, "parameter": p, "range": [lo, hi], "prior": prior,
        "reached": reached, "usable": usable, "status": status, "criteria": crit, "warning": warning,
        "achieved": mean_out, "per_seed": per_seed,
        "seed_spread": {k: _spread([o[k] for o in per_seed]) for k in TARGET},
        "misfit": best["misfit"], "model_hash": per_seed[0].get("model_hash"),
        "evaluations": run.evaluations,
        "search": f"scan of {n_scan} log-spaced values, then bounded Brent (scipy minimize_scalar) on log {name}",
    }


def calibrate(seeds=(0, 1, 2), resolution: str = "campaign", slice_models=("B", "C"), base: MaterialSet | None = None,
              max_evals: int = 8, workers: int = 2, run_case=None, log=print) -> dict:
    """Fit every requested slice model on the element-calibrated fill. Returns the record that
    `write_calibration` stores."""
    from embank_design.impact.provenance import model_payload

    mats, status = default_set() if base is None else (base, {"fill": "given"})
    fits = {m: fit_slice_model(m, seeds, resolution, mats, max_evals, workers=workers, run_case=run_case, log=log)
            for m in slice_models}
    reached = [m for m, f in fits.items() if f["reached"]]
    usable = [m for m, f in fits.items() if f["usable"]]
    overall = (f"target reached by slice model(s) {', '.join(reached)}" if reached
               else "target NOT reached by any slice model" + (
                   f"; best fit of {', '.join(usable)} used (the section holds the block on every seed; "
                   f"footprint and bulging out of tolerance)" if usable else ""))
    payload = model_payload(calibration_case(resolution), mats)
    return {
        "status": overall,
        "slice_models": fits,
        "default_slice_model": (reached or usable or ["B"])[0],
        "default_note": ("validation (embankment-design validate) picks the default among the models that "
                         "reached the target, else among the usable best fits"),
        "fill_status": status.get("fill"),
        "materials": mats.to_dict(),
        "material_hash": _short_hash(payload["materials"]),
        "target": TARGET, "tolerance": TOLERANCE, "target_source": TARGET_SOURCE,
        "configuration": {"block": {"mass_kg": CAL_BLOCK.mass_kg, "velocity_m_s": CAL_BLOCK.velocity_m_s,
                                    "shape": CAL_BLOCK.shape, "size_m": round(CAL_BLOCK.size_m, 3),
                                    "density_kg_m3": round(CAL_BLOCK.density_kg_m3, 1)},
                          "impact_height_m": CAL_IMPACT_HEIGHT_M, "geometry": "default (Meano)"},
        "seeds": list(seeds), "resolution": resolution, "date": _dt.date.today().isoformat(),
        "inconsistency": INCONSISTENCY,
    }


def _short_hash(obj) -> str:
    import hashlib

    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=float).encode()).hexdigest()[:12]


def _spread(values: list) -> dict:
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    return {"mean": mean, "sd": sd, "min": min(values), "max": max(values), "n": n}


def write_calibration(record: dict, data_dir: Path, package_copy: bool = True) -> list[Path]:
    """Write data/calibration/calibration.json and (by default) the packaged copy — the packaged
    copy only when some slice model reached the target or holds the block on every seed (a usable
    best fit, shipped with its errors): a calibration whose section fails is recorded in data/,
    never shipped as the default (an old packaged copy is removed)."""
    from embank_design.design.basis import write_laws  # the same atomic JSON writer

    paths = [Path(data_dir) / "calibration" / "calibration.json"]
    packaged = Path(__file__).resolve().parents[1] / "basis" / "calibration.json"
    if package_copy and any(fit_is_used(f) for f in record.get("slice_models", {}).values()):
        paths.append(packaged)
    elif package_copy:
        packaged.unlink(missing_ok=True)
    text = json.loads(json.dumps(record, default=float))
    return write_laws(text, paths)
