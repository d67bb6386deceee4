"""The blind check (`embank-design gap check`): does the diagnosis find a hidden truth?

Each trial draws a truth and test conditions (gap/truth.py), produces pseudo-observations, hands
only those (the observation schema, with the analyst's nominal 20 % scatter) to `diagnose`, and
compares. Reported: top-1 and top-2 identification rates on single-effect trials (and on the
two-effect trials: the best effect is one of the two / both in the top two), the confusion matrix,
the false "effect found" rate on no-effect trials, how often out-of-library truths are flagged as
unexplained (verdict 'none', or `unexplained`), recovered vs true strength, held-out shrink.

Targets (issue 8): top-1 >= 0.8 on single-effect trials, false-positive rate <= 0.1, median
held-out shrink >= 40 % when the effect is right.
"""

from __future__ import annotations

import math
import shlex
import sys
import time

import numpy as np
import pandas as pd

from embank_design.gap import truth
from embank_design.gap.diagnose import diagnose
from embank_design.gap.observations import normalise
from embank_design.gap.surrogate import Surrogate, campaign_csv, fit_surrogate

DETECTABLE_SNR = 4.0   # a truth this many noise units from the baseline counts as detectable
DETECTABLE_SHIFT = 2.0  # DESIGN §10: detectable when the effect moves an observed output by > 2 noise
DESIGN_TARGETS = {"top1_detectable": 0.8, "wrong_commit_rate": 0.1, "false_positive_rate": 0.1,
                  "out_of_library_flagged": 0.8, "median_shrink": 0.5}
AT_MOST = ("wrong_commit_rate", "false_positive_rate")   # targets met at or below; the others at or above
DETECTABILITY_ENERGIES_KJ = (500.0, 1500.0, 4000.0, 9000.0)
TARGETS = {"top1_single": 0.8, "false_positive_rate": 0.1, "median_shrink_correct": 0.4}


def run_check(trials: int, seed: int, sur: Surrogate, simulator: str = "surrogate", workers: int = 1,
              data_dir=None, truth_tables: list | None = None, progress=None, save_dir=None,
              impacts: tuple[int, int] = truth.IMPACTS) -> dict:
    """Run `trials` blind trials. simulator: 'surrogate' (short form) or 'dem' (fresh DEM runs at
    the surrogate campaign's resolution, through the campaign runner, campaign
    `gap_check_<resolution>` under data/gap/runs/). save_dir: folder for each trial's observation
    CSV (what the diagnosis saw), so any trial can be re-diagnosed with `gap diagnose`.
    impacts: inclusive range of the number of impacts a trial draws."""
    if not (2 <= impacts[0] <= impacts[1] <= 100):
        raise ValueError(f"impacts={impacts[0]}-{impacts[1]} is outside the valid range 2 <= lo <= hi <= 100")
    if simulator not in ("surrogate", "dem"):
        raise ValueError(f"simulator={simulator!r} is not one of surrogate, dem")
    records = []
    t0 = time.perf_counter()
    tables = truth_tables if truth_tables is not None else load_truth_tables(sur.campaign, data_dir)
    for k in range(trials):
        kind = truth.KINDS[k % len(truth.KINDS)]
        trng = np.random.default_rng([seed, k])
        truth_sur = truth.truth_surrogate(tables, trng, sur.campaign) if simulator == "surrogate" else None
        available = sur.effects
        if kind == "outside" and simulator == "surrogate" and truth.OUTSIDE not in truth_sur.effects:
            kind = "one"  # no out-of-library rows to simulate it from: note below
        t = truth.draw_truth(trng, kind, available)
        cases, series = truth.draw_conditions(trng, sur.ranges, sur.resolution, impacts)
        if simulator == "surrogate":
            up, down, _ = truth.simulate_surrogate(truth_sur, cases, t["effects"], trng)
        else:
            up, down, _ = truth.simulate_dem(cases, t["effects"], workers, f"gap_check_{sur.resolution}",
                                             runs_dir(data_dir))
        scatter = float(trng.uniform(0.1, 0.3))
        n_out = int(trng.integers(0, 3))
        up = truth.add_scatter(trng, up, scatter, n_out)
        down = truth.add_scatter(trng, down, scatter, n_out)
        frame = truth.observation_frame(cases, series, up, down, k)
        if save_dir is not None:
            from pathlib import Path

            Path(save_dir).mkdir(parents=True, exist_ok=True)
            frame.to_csv(Path(save_dir) / f"trial_{k:03d}.csv", index=False)
        obs = normalise(frame)
        res = diagnose(obs, sur, seed=seed + k)
        rec = _record(k, t, scatter, n_out, len(cases), res)
        rec["snr"] = signal_to_noise(sur, obs, t["effects"], scatter)
        rec["max_shift_over_noise"] = max_shift_over_noise(sur, obs, t["effects"], scatter)
        records.append(rec)
        if progress is not None:
            progress(k + 1, trials)
    summary = summarise(records, trials, seed, simulator, sur, time.perf_counter() - t0)
    summary["impacts_per_trial"] = list(impacts)
    from embank_design.gap.surrogate import cross_validated_error

    try:   # load_surrogate has computed it on the same campaign table; a surrogate fitted by hand has not
        summary["surrogate_cv"] = sur.cv or cross_validated_error(tables[0], sur.campaign)
    except (ValueError, np.linalg.LinAlgError) as exc:
        summary["surrogate_cv"] = {"error": str(exc)}
    return summary


def _standardised_shifts(sur: Surrogate, obs: pd.DataFrame, effects: dict, scatter: float) -> list[np.ndarray]:
    """Per observed output: the shift of log y the surrogate predicts at the true strengths, in
    units of its noise (simulator scatter and the trial's measurement scatter), one per test."""
    from embank_design.gap.observations import OUTPUTS
    from embank_design.gap.surrogate import conditions

    lib = {n: v for n, v in effects.items() if n in sur.effects}
    if not lib:
        return []
    x = conditions(obs)
    return [(sur.predict(k, x, lib) - sur.predict(k, x)) / _noise(sur, k, scatter) for k in OUTPUTS]


def _noise(sur: Surrogate, output: str, scatter: float) -> float:
    """Noise of log y of `output`: the simulator's scatter and a measurement scatter, together."""
    return math.sqrt(sur.noise(output) ** 2 + np.log1p(scatter) ** 2)


def signal_to_noise(sur: Surrogate, obs: pd.DataFrame, effects: dict, scatter: float) -> float:
    """How visible the truth is: sqrt(sum over tests and outputs of (shift / noise)^2). Below
    DETECTABLE_SNR no method could name it."""
    return math.sqrt(sum(float(np.sum(z**2)) for z in _standardised_shifts(sur, obs, effects, scatter)))


def max_shift_over_noise(sur: Surrogate, obs: pd.DataFrame, effects: dict, scatter: float) -> float:
    """Largest |shift| / noise of one observed output of one test: DESIGN §10 calls a trial
    detectable when this exceeds DETECTABLE_SHIFT."""
    return max((float(np.max(np.abs(z))) for z in _standardised_shifts(sur, obs, effects, scatter)), default=0.0)


def detectability(sur: Surrogate, scatter: float = 0.2) -> dict:
    """Per effect and energy: the largest shift of an output over its noise at the middle of the
    strengths the truth draws, on the surrogate campaign's reference test (its first baseline
    row's mass, shape and sp/h), and whether that clears DETECTABLE_SHIFT."""
    from embank_design.gap.observations import OUTPUTS

    r = sur.ranges
    m = float(np.exp(np.mean(r["ln_mass"])))
    sph = float(np.mean(r["sp_over_h"]))
    out = {}
    for name in sur.effects:
        if name not in truth.TRUTH_RANGES:
            continue
        lo, hi = truth.TRUTH_RANGES[name][-1]
        s = 0.5 * (lo + hi)
        out[name] = {"strength": s}
        for e_kJ in DETECTABILITY_ENERGIES_KJ:
            v = math.sqrt(2e3 * e_kJ / m)
            x = {"energy_J": np.array([e_kJ * 1e3]), "mass_kg": np.array([m]), "velocity_m_s": np.array([v]),
                 "spherical": np.array([0.0]), "sp_over_h": np.array([sph]),
                 "block_size_m": np.array([(m / 2650.0) ** (1 / 3)]), "height_m": np.array([np.nan])}
            z = max(float(abs(sur.delta(k, name, np.array([s]), x)[0, 0])) / _noise(sur, k, scatter)
                    for k in OUTPUTS if k in sur.coef)
            out[name][f"{e_kJ:g} kJ"] = {"shift_over_noise": z, "detectable": z > DETECTABLE_SHIFT}
    return out


def runs_dir(data_dir=None):
    """Where the gap's own DEM runs are stored: data/gap/runs/campaigns/<name>.csv (resumable)."""
    from embank_design.campaign import paths

    return paths.data_dir(data_dir) / "gap" / "runs"


def load_truth_tables(campaign: str, data_dir=None) -> list[pd.DataFrame]:
    """The surrogate campaign's rows, plus the out-of-library rows of `effects_truth_<res>` if run."""
    tables = [pd.read_csv(campaign_csv(campaign, data_dir))]
    res = str(tables[0]["resolution"].iloc[0])
    # effects_truth_tiny beside effects_tiny; the campaign-resolution one is plain effects_truth
    for name in (f"effects_truth_{res}", "effects_truth") if res == "campaign" else (f"effects_truth_{res}",):
        extra = campaign_csv(name, data_dir)
        if extra.is_file():
            tables.append(pd.read_csv(extra))
            break
    return tables


def _record(k: int, t: dict, scatter: float, n_out: int, n_obs: int, res: dict) -> dict:
    ranking = [e["name"] for e in res["effects"]]
    fitted = {e["name"]: e["strength"] for e in res["effects"]}
    return {"trial": k, "kind": t["kind"], "truth": t["effects"], "scatter": scatter, "n_outliers": n_out,
            "n_observations": n_obs, "verdict": res["verdict"], "best_effect": res["best_effect"],
            "competing": res["competing"], "ranking": ranking[:3], "unexplained": res["unexplained"],
            "fitted_strength": {n: fitted.get(n) for n in t["effects"]},
            "shrink_ratio": res["shrink"]["ratio"], "heldout_before": res["shrink"]["before"],
            "shrink_ratio_robust": (res.get("shrink_robust") or {}).get("ratio"),
            "heldout_after": res["shrink"]["after"]}


def summarise(records: list[dict], trials: int, seed: int, simulator: str, sur: Surrogate, wall: float) -> dict:
    single = [r for r in records if r["kind"] == "one"]
    two = [r for r in records if r["kind"] == "two"]
    none = [r for r in records if r["kind"] == "none"]
    out = [r for r in records if r["kind"] == "outside"]

    def rate(rs, fn):
        return float(np.mean([fn(r) for r in rs])) if rs else None

    def true_name(r):
        return next(iter(r["truth"]))

    top1 = rate(single, lambda r: r["best_effect"] == true_name(r))
    top2 = rate(single, lambda r: true_name(r) in r["ranking"][:2] and r["verdict"] != "none")
    labels = sorted({true_name(r) for r in single} | {r["best_effect"] or "none" for r in single})
    confusion = {t: {p: 0 for p in labels} for t in labels}
    for r in single:
        confusion.setdefault(true_name(r), {p: 0 for p in labels})[r["best_effect"] or "none"] += 1
    correct = [r for r in single if r["best_effect"] == true_name(r)]
    shrink = [1.0 - r["shrink_ratio"] for r in correct if r["shrink_ratio"] is not None
              and math.isfinite(r["shrink_ratio"])]
    strengths = [{"effect": true_name(r), "true": r["truth"][true_name(r)],
                  "recovered": r["fitted_strength"][true_name(r)]} for r in correct]
    summary = {
        "command": "embank-design " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        if len(sys.argv) > 1 and sys.argv[1] == "gap" else None,
        "trials": trials, "seed": seed, "simulator": simulator, "surrogate_campaign": sur.campaign,
        "resolution": sur.resolution, "wall_time_s": wall,
        "n_by_kind": {k: sum(r["kind"] == k for r in records) for k in ("one", "two", "none", "outside")},
        "top1_single": top1, "top2_single": top2,
        "top1_single_detectable": rate([r for r in single if r["snr"] >= DETECTABLE_SNR],
                                       lambda r: r["best_effect"] == true_name(r)),
        "n_single_detectable": sum(r["snr"] >= DETECTABLE_SNR for r in single),
        "detectable_snr": DETECTABLE_SNR,
        "top1_by_effect": {n: rate([r for r in single if true_name(r) == n], lambda r: r["best_effect"] == n)
                           for n in sorted({true_name(r) for r in single})},
        "median_snr_by_effect": {n: float(np.median([r["snr"] for r in single if true_name(r) == n]))
                                 for n in sorted({true_name(r) for r in single})},
        "ambiguous_rate_single": rate(single, lambda r: r["verdict"] == "ambiguous"),
        "top1_two_effects": rate(two, lambda r: r["best_effect"] in r["truth"]),
        "top2_two_effects": rate(two, lambda r: set(r["truth"]) <= set(r["ranking"][:2])),
        "false_positive_rate": rate(none, lambda r: r["best_effect"] is not None),
        "outside_flagged_unexplained": rate(out, lambda r: r["verdict"] == "none" or bool(r["unexplained"])),
        "confusion": confusion,
        "strength_recovery": strengths,
        "strength_recovery_median_abs_error": _median_rel_error(strengths),
        "median_shrink_correct": float(np.median(shrink)) if shrink else None,
        "median_shrink_correct_robust": _median([1.0 - r["shrink_ratio_robust"] for r in correct
                                                 if r.get("shrink_ratio_robust") is not None]),
        "median_shrink_correct_by_effect": {n: _median([1.0 - r["shrink_ratio"] for r in correct if true_name(r) == n])
                                            for n in sorted({true_name(r) for r in correct})},
        "targets": TARGETS,
        "trials_detail": records,
    }
    # DESIGN §10/§12 scoring: detectable trials by the noise, wrong commits over all trials
    det = [r for r in single if r.get("detectable", r.get("max_shift_over_noise", 0.0) > DETECTABLE_SHIFT)]

    def wrong(r):
        b = r["best_effect"]
        return b is not None and (r["kind"] in ("none", "outside") or b not in r["truth"])

    det_shrink = [trial_shrink(r) for r in det]
    hashes = list(sur.ranges.get("model_hashes") or [])
    summary.update({
        "n_trials": trials, "n_dem_trials": trials if simulator == "dem" else 0,
        "n_detectable": len(det),
        "top1_detectable": rate(det, lambda r: r["best_effect"] == true_name(r)),
        "wrong_commit_rate": rate(records, wrong),
        "out_of_library_flagged": summary["outside_flagged_unexplained"],
        "median_shrink": float(np.median(det_shrink)) if det_shrink else None,
        "median_shrink_oracle": _median([1.0 - r["oracle_shrink_ratio"] for r in det
                                         if r.get("oracle_shrink_ratio") is not None]),
        "median_shrink_noise_ceiling": _median([1.0 - r["noise_shrink_ceiling_ratio"] for r in det
                                                if r.get("noise_shrink_ceiling_ratio") is not None]),
        "detectability": detectability(sur),
        "model_hash": hashes[0] if len(hashes) == 1 else (hashes or None),
        "design_targets": DESIGN_TARGETS,
    })
    summary["design_targets_met"] = {
        k: summary[k] is not None and (summary[k] <= t if k in AT_MOST else summary[k] >= t)
        for k, t in DESIGN_TARGETS.items()}
    summary["targets_met"] = {
        "top1_single": top1 is not None and top1 >= TARGETS["top1_single"],
        "false_positive_rate": summary["false_positive_rate"] is not None
        and summary["false_positive_rate"] <= TARGETS["false_positive_rate"],
        "median_shrink_correct": summary["median_shrink_correct"] is not None
        and summary["median_shrink_correct"] >= TARGETS["median_shrink_correct"],
    }
    if simulator == "surrogate" and not out:
        summary["note"] = ("no out-of-library trials: run the effects_truth campaign "
                           "(see data/campaigns/effects_truth_tiny.toml) for them")
    return summary


def _median(v: list) -> float | None:
    v = [x for x in v if x is not None and math.isfinite(x)]
    return float(np.median(v)) if v else None


def _median_rel_error(items: list[dict]) -> float | None:
    from embank_design.gap.effects import EFFECTS

    if not items:
        return None
    errs = [abs(i["recovered"] - i["true"]) / (EFFECTS[i["effect"]].strength_range[1]
                                                 - EFFECTS[i["effect"]].strength_range[0]) for i in items]
    return float(np.median(errs))


def fit_for_check(campaign: str, data_dir=None) -> Surrogate:
    return fit_surrogate(pd.read_csv(campaign_csv(campaign, data_dir)), campaign)


def pool_observations(per_series: int = 3, data_dir=None, campaign: str = "effects") -> pd.DataFrame:
    """The fixed pool of off-grid conditions (gap/pool.py) on the effect campaign's section,
    normalised as the diagnosis reads observations."""
    from embank_design.gap.pool import pool_frame
    from embank_design.gap.surrogate import _geometry_of

    geometry = _geometry_of(pd.read_csv(campaign_csv(campaign, data_dir)))
    return normalise(pool_frame(geometry, per_series))


# ---- the blind check on the paired DEM design (issue 26) -------------------------------------------
ROWS_PER_TRIAL = 5      # of the pool's conditions, drawn without replacement per trial


def run_check_paired(trials: int, seed: int, sur: Surrogate, workers: int = 1, data_dir=None,
                     resolution: str = "campaign", model: str = "2d", per_series: int = 3,
                     rows_per_trial: int = ROWS_PER_TRIAL, scheduler: str | None = None, progress=None,
                     save_dir=None, announce=None, design_seeds=None) -> dict:
    """`trials` blind trials on the fixed pool (gap/pool.py) with the paired design run once for it
    (shared by every trial) and each trial's observations fresh DEM runs on the pool's rows it
    draws, on packing seeds the design does not use (pool.OBSERVATION_SEEDS). `sur`: the surrogate
    whose noise the detectability table shows beside the paired design's."""
    from embank_design.campaign.runners import make_case_runner
    from embank_design.gap.paired import assemble, plan_design, run_design
    from embank_design.gap.paired_diagnose import PairedData, diagnose_paired
    from embank_design.gap.pool import OBSERVATION_SEEDS

    pool = pool_observations(per_series, data_dir, sur.campaign)
    if not 3 <= rows_per_trial <= len(pool):
        raise ValueError(f"rows_per_trial={rows_per_trial} is outside the valid range [3, {len(pool)}]")
    t0 = time.perf_counter()
    from embank_design.gap.paired import DEFAULT_SEEDS, check_design_seeds

    design_seeds = check_design_seeds(design_seeds or DEFAULT_SEEDS)
    plan = plan_design(pool, resolution, seeds=design_seeds, workers=workers, data_dir=data_dir, model=model)
    if announce is not None:
        announce(plan.line())
    design = assemble(pool, plan, run_design(plan, workers, scheduler, data_dir))
    import os

    from embank_design.campaign.runners import load_case_function
    from embank_design.gap.paired import CASE_FUNCTION_ENV

    other = os.environ.get(CASE_FUNCTION_ENV)   # a stand-in simulator (tests) runs the truth too
    run_obs = make_case_runner(f"gap_check_paired_{resolution}", workers=workers, scheduler=scheduler,
                               data_dir=runs_dir(data_dir),
                               case_fn=load_case_function(other) if other else truth.run_truth_case)
    records = []
    for k in range(trials):
        kind = truth.KINDS[k % len(truth.KINDS)]
        trng = np.random.default_rng([seed, k, 26])
        t = truth.draw_truth(trng, kind, design.effects)
        rows = np.sort(trng.choice(len(pool), rows_per_trial, replace=False))
        seeds = trng.choice(OBSERVATION_SEEDS, rows_per_trial)
        runs = run_obs(truth.pool_truth_cases(pool, rows, seeds, t["effects"], resolution))
        scatter = float(trng.uniform(0.1, 0.3))
        n_out = int(trng.integers(0, 2))
        frame = truth.pool_observation_frame(pool, rows, runs, k, scatter, n_out, trng)
        if save_dir is not None:
            from pathlib import Path

            Path(save_dir).mkdir(parents=True, exist_ok=True)
            frame.to_csv(Path(save_dir) / f"trial_{k:03d}.csv", index=False)
        obs = normalise(frame)
        sub = design.subset(rows)
        sub.obs = obs   # the trial's rows: the same conditions as the pool's, with outputs
        res = diagnose_paired(obs, sub, seed=seed + k)
        rec = _record(k, t, scatter, n_out, len(rows), res)
        rec.update(paired_shifts(sub, sur, t["effects"], scatter))
        truth_data = PairedData(obs, sub)   # the design's shifts at this trial's rows, for both ceilings
        rec["oracle_shrink_ratio"] = oracle_shrink_ratio(truth_data, t["effects"])
        rec["noise_shrink_ceiling_ratio"] = noise_shrink_ceiling(truth_data, t["effects"])
        rec["rows"] = rows.tolist()
        rec["seeds"] = seeds.tolist()
        rec["outcomes"] = [str(o) for o in obs["outcome"]]
        rec["fit"] = res.get("fit")
        records.append(rec)
        if progress is not None:
            progress(k + 1, trials)
    summary = summarise(records, trials, seed, "dem", sur, time.perf_counter() - t0)
    summary.update({"noise_source": "paired seed scatter", "design": design.to_dict(),
                    "design_runs": plan.n_runs, "design_runs_run_now": plan.n_todo,
                    "observation_runs": trials * rows_per_trial, "rows_per_trial": rows_per_trial,
                    "pool": [{"test_id": str(r["test_id"]), "source": str(r["source"]), "energy_kJ": float(r["energy_J"]) / 1e3,
                              "mass_kg": float(r["mass_kg"]), "velocity_m_s": float(r["velocity_m_s"]),
                              "impact_height_m": float(r["impact_height_m"])} for _, r in pool.iterrows()],
                    "observation_seeds": list(OBSERVATION_SEEDS), "resolution": resolution, "model": model,
                    "impacts_per_trial": [rows_per_trial, rows_per_trial],
                    "detectability": detectability_paired(design, sur),
                    "detectability_top": detectability_paired(design, sur, at="top"),
                    "model_hash": design.model_hashes[0] if len(design.model_hashes) == 1 else design.model_hashes,
                    "surrogate_noise_log": {k: _noise(sur, k, 0.0) for k in truth.OBSERVED_COLUMNS if k in sur.coef}})
    summary["n_detectable_surrogate_noise"] = sum(
        1 for r in records if r["kind"] == "one" and r.get("max_shift_over_surrogate_noise", 0.0) > DETECTABLE_SHIFT)
    try:
        summary["surrogate_cv"] = sur.cv or {}
    except AttributeError:
        summary["surrogate_cv"] = {}
    return summary


def _single_truth(d, effects: dict) -> tuple[str, float] | None:
    """(name, strength) of a single in-library truth the trial's PairedData `d` can shift, else None."""
    if len(effects) != 1:
        return None
    (name, s), = effects.items()
    return (name, float(s)) if name in d.grids and d.outputs else None


def oracle_shrink_ratio(d, effects: dict) -> float | None:
    """The shrink's ceiling on a single-effect trial (`d`: its PairedData): held-out RMS log
    error (the diagnosis's own measure) after adding the truth at its true strength through the
    design's dose-response, over that of the baseline. It is what a diagnosis that named the truth
    and fitted its strength exactly would score, so a trial whose ceiling is near 1 cannot reach
    the shrink target however good the diagnosis: the design's shifts do not predict the fresh
    runs there (their own seed error), or the gap is mostly noise. None for null, two-effect and
    out-of-library truths."""
    from embank_design.gap.diagnose import rms
    from embank_design.gap.paired_diagnose import _flat

    one = _single_truth(d, effects)
    if one is None:
        return None
    name, s = one
    before = rms(_flat(d.residuals(None, None)))
    after = rms(_flat(d.residuals(name, np.full(d.n, s))))
    return after / before if before > 0 else None


def noise_shrink_ceiling(d, effects: dict, seed_sd: float | None = None) -> float | None:
    """The shrink's ceiling set by the noise alone, as a ratio: sqrt(mean σ² / (mean σ² + mean
    shift²)) over the (row, output) pairs the trial reports (`d`: its PairedData), the shift being
    the truth's through the design. It is the expected RMS ratio if that shift were exact and only
    the noise σ (seed and measurement scatter) were left; the held-out RMS over every output
    counts the noise of the outputs the effect does not move, so this is below 1 − 0.5 only when
    the shift is large against the noise across the rows. `seed_sd` (log) replaces the design's
    seed scatter, the measurement scatter kept. None where oracle_shrink_ratio is None."""
    one = _single_truth(d, effects)
    if one is None:
        return None
    name, s = one
    s2, sh2 = [], []
    for k in d.outputs:
        sh = d._row_delta(k, name, np.full(d.n, s))
        ok = np.isfinite(d.y[k]) & np.isfinite(sh)
        sigma = d.sigma[k] if seed_sd is None else np.sqrt(d.design.noise_of(seed_sd) ** 2 + d.meas**2)
        s2.append(sigma[ok] ** 2)
        sh2.append(sh[ok] ** 2)
    s2, sh2 = np.concatenate(s2), np.concatenate(sh2)
    return math.sqrt(s2.mean() / (s2.mean() + sh2.mean())) if len(s2) else None


def trial_shrink(r: dict) -> float:
    """A trial record's scored shrink (DESIGN §10): 1 − its held-out ratio when an effect is named
    and the ratio is finite, else 0."""
    ratio = r.get("shrink_ratio")
    named = r.get("best_effect") is not None and ratio is not None and math.isfinite(ratio)
    return 1.0 - ratio if named else 0.0


def design_of_check(chk: dict, data_dir="data"):
    """(pool, plan, runs, design) of a stored paired check, on its own design seeds; every run
    is read from the stored rows (ValueError naming the count if some are missing)."""
    from embank_design.gap.api import load_surrogate
    from embank_design.gap.paired import DEFAULT_SEEDS, assemble, plan_design, run_design

    sur = load_surrogate(None, data_dir)
    pool = pool_observations(3, data_dir, sur.campaign)
    seeds = tuple((chk.get("design") or {}).get("seeds") or DEFAULT_SEEDS)
    plan = plan_design(pool, chk["resolution"], seeds=seeds, workers=1, data_dir=data_dir,
                       model=chk.get("model", "2d"))
    if plan.n_todo:
        raise ValueError(f"{plan.n_todo} design runs of seeds {seeds} are missing: run the check first")
    runs = run_design(plan, 1, None, data_dir)
    return pool, plan, runs, assemble(pool, plan, runs)


def _truth_shift(design, effects: dict, output: str) -> np.ndarray:
    lib = {n: s for n, s in effects.items() if n in design.effects}
    tot = np.zeros(design.n)
    for n, s in lib.items():
        tot = tot + design.delta(output, n, [s])[0]
    return tot


def paired_shifts(design, sur: Surrogate, effects: dict, scatter: float) -> dict:
    """The truth's shift of each observed output at the trial's rows (paired design, at the true
    strengths, effects added in the log) over the noise: the paired seed scatter and, beside it,
    the surrogate's; and whether it flips the most likely outcome of a row. Detectable (DESIGN
    §10): a shift beyond DETECTABLE_SHIFT noise, or an outcome flip."""
    lib = {n: s for n, s in effects.items() if n in design.effects}
    if not lib:
        return {"max_shift_over_noise": 0.0, "max_shift_over_surrogate_noise": 0.0, "snr": 0.0,
                "outcome_flip": False, "detectable": False}
    meas = math.log1p(scatter)
    zp, zs, ss = 0.0, 0.0, 0.0
    for k in truth.OBSERVED_COLUMNS:
        if k not in design.base:
            continue
        sh = _truth_shift(design, effects, k)
        z = np.abs(sh) / np.sqrt(design.noise(k) ** 2 + meas**2)
        if np.isfinite(z).any():
            zp = max(zp, float(np.nanmax(z)))
            ss += float(np.nansum(z**2))
        if k in sur.coef:
            zsur = np.abs(sh) / _noise(sur, k, scatter)
            if np.isfinite(zsur).any():
                zs = max(zs, float(np.nanmax(zsur)))
    p0 = design.outcome_p(None, [0.0])[0]
    flip = False
    if len(lib) == 1:
        (n, s), = lib.items()
        p1 = design.outcome_p(n, [s])[0]
        flip = bool(np.any(np.argmax(p1, axis=1) != np.argmax(p0, axis=1)))
    return {"max_shift_over_noise": zp, "max_shift_over_surrogate_noise": zs, "snr": math.sqrt(ss),
            "outcome_flip": flip, "detectable": bool(zp > DETECTABLE_SHIFT or flip)}


def detectability_paired(design, sur: Surrogate, scatter: float = 0.2, at: str = "middle") -> dict:
    """Per effect and pool condition (by energy): the largest shift of an observed output at the
    middle of the truth's strengths (each side of zero where it has two; `at="top"`: at the far
    end of each range, the designed strengths), over the paired seed scatter and over the
    surrogate's noise, each with the nominal 20 % measurement scatter."""
    meas = math.log1p(scatter)
    out = {}
    for name in design.effects:
        if name not in truth.TRUTH_RANGES:
            continue
        out[name] = {}
        for lo, hi in truth.TRUTH_RANGES[name]:
            s = 0.5 * (lo + hi) if at == "middle" else (lo if hi <= 0 else hi)
            p0 = design.outcome_p(None, [0.0])[0][:, 1]
            p1 = design.outcome_p(name, [s])[0][:, 1]
            for i in range(design.n):
                best = None
                for k in truth.OBSERVED_COLUMNS:
                    if k not in design.base:
                        continue
                    sh = float(design.delta(k, name, [s])[0, i])
                    if not math.isfinite(sh):
                        continue
                    zp = abs(sh) / math.hypot(float(design.noise(k)[i]), meas)
                    zs = abs(sh) / _noise(sur, k, scatter) if k in sur.coef else None
                    if best is None or zp > best["shift_over_noise"]:
                        best = {"output": k, "shift_log": sh, "paired_noise_log": math.hypot(float(design.noise(k)[i]), meas),
                                "surrogate_noise_log": _noise(sur, k, scatter) if k in sur.coef else None,
                                "shift_over_noise": zp, "shift_over_surrogate_noise": zs}
                e = f"{float(design.obs['energy_J'].iloc[i]) / 1e3:.0f} kJ"
                key = f"{s:+.2f}"
                best = best or {"output": None, "shift_over_noise": 0.0, "shift_over_surrogate_noise": None}
                best.update({"strength": s, "collapse_p_baseline": float(p0[i]), "collapse_p_effect": float(p1[i]),
                             "detectable": bool(best["shift_over_noise"] > DETECTABLE_SHIFT or
                                                (p0[i] < 0.5) != (p1[i] < 0.5)),
                             "detectable_surrogate_noise": bool((best.get("shift_over_surrogate_noise") or 0.0) > DETECTABLE_SHIFT)})
                out[name].setdefault(key, {})[e] = best
    return out
