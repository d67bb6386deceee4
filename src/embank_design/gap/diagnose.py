"""Sim-to-real gap diagnosis (DESIGN §10): where the gap lies, which effect explains it, how far
adding that effect shrinks it on held-out observations.

Which: for every library effect, its strength is fitted on training folds (grouped by `source`: a
test series is never split) by minimising a robust (Huber) loss of the standardised residuals
(observed − simulated, log, over the noise: measurement scatter ⊕ surrogate scatter), then scored on
the held-out fold. Score = held-out skill 1 − L_effect/L_baseline (0 = no better than the model
without effects). Verdict:

- "none" when no effect beats the baseline beyond noise: it needs a held-out gain (paired loss
  gain > 1.5 SE and skill > MIN_SKILL) and evidence on all data (robust likelihood ratio
  2·ΔL > 9, an information criterion);
- "ambiguous" when the second-best effect is not distinguishable from the best (paired held-out
  loss difference < 2 SE): `competing` lists all such effects and `separating_test` names the test
  condition where their predictions differ most;
- "identified" otherwise. `best_effect` is the top-ranked effect unless the verdict is "none".

How far: held-out error (RMS log error) before and after adding the best effect at its
fold-fitted strength, with a bootstrap interval of the ratio; re-simulated with the DEM on a few
held-out cases when asked (`resimulate`), else from the surrogate.

This module must not import gap.truth (the blind check's hidden generator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from embank_design.gap import effects as fx
from embank_design.gap.observations import OUTPUTS, SIGNATURES, usable
from embank_design.gap.surrogate import Surrogate, conditions, transform
from embank_design.gap.where import location_findings, outcome_findings, residual_findings

HUBER_C = 2.0       # Huber threshold in standard deviations
Z_SIG = 2.0         # paired held-out loss difference between two effects that separates them [SE]
Z_BASELINE = 1.5    # held-out gain over the baseline that counts as beyond noise [SE] ...
LR_MIN = 9.0        # ... together with the evidence: 2·(loss drop) of the fit on all data, a
                    # likelihood ratio (χ²₁ > 9: p ≈ 0.003 per effect, ≈ 2 % over the 7 tried)
MIN_SKILL = 0.05    # smallest held-out skill that counts as explaining the gap [-]
UNEXPLAINED_SPREAD = 1.5  # robust spread of held-out standardised residuals above this: unexplained
N_GRID = 61
DECISIVE_SHARE = 0.2   # a column whose share of the best effect's held-out gain is at least this carried the decision
N_BOOT = 1000


def huber(u: np.ndarray) -> np.ndarray:
    a = np.abs(u)
    return np.where(a <= HUBER_C, 0.5 * u * u, HUBER_C * a - 0.5 * HUBER_C**2)


@dataclass
class GapData:
    obs: pd.DataFrame
    x: dict
    y: dict          # output -> observed log value (nan where unknown)
    sigma: dict      # output -> total noise per row (log)
    base: dict       # output -> baseline surrogate prediction (log)
    groups: np.ndarray
    outputs: tuple = OUTPUTS   # the observed columns the diagnosis uses

    @property
    def n(self) -> int:
        return len(self.obs)


def used_outputs(obs: pd.DataFrame, sur: Surrogate) -> tuple:
    """The two displacements, plus every signature column (impact force, duration, crest
    settlement: DESIGN §10) that some observation reports and the surrogate models."""
    extra = tuple(k for k in SIGNATURES if k in obs and k in sur.coef
                  and np.any(np.isfinite(obs[k].to_numpy(float)) & (obs[k].to_numpy(float) > 0)))
    return OUTPUTS + extra


def gap_data(obs: pd.DataFrame, sur: Surrogate) -> GapData:
    x = conditions(obs)
    y, sig, base = {}, {}, {}
    meas = np.log1p(obs["measurement_scatter"].to_numpy(float))
    outputs = used_outputs(obs, sur)
    for k in outputs:
        v = obs[k].to_numpy(float)
        y[k] = np.where(np.isfinite(v) & (v > 0), transform(k, np.where(v > 0, v, 1.0)), np.nan)
        sig[k] = np.sqrt(meas**2 + sur.noise(k) ** 2)
        base[k] = sur.predict(k, x)
    return GapData(obs, x, y, sig, base, obs["source"].astype(str).to_numpy(), outputs)


def row_loss(d: GapData, rows: np.ndarray, deltas: dict | None) -> np.ndarray:
    """Huber loss per row (summed over observed outputs); deltas: output -> (n_s, n) or (n,)."""
    tot = 0.0
    for k in d.outputs:
        yk = d.y[k][rows]
        pred = d.base[k][rows] + (0.0 if deltas is None else deltas[k][..., rows])
        u = (yk - pred) / d.sigma[k][rows]
        tot = tot + np.where(np.isfinite(u), huber(np.nan_to_num(u)), 0.0)
    return tot


def output_gains(d: GapData, deltas: dict) -> dict:
    """Per observed column: held-out Huber loss of the baseline minus that with the effect, summed
    over rows, and its share of the total gain (which columns carried the decision)."""
    gain = {}
    for k in d.outputs:
        u0 = (d.y[k] - d.base[k]) / d.sigma[k]
        u1 = (d.y[k] - d.base[k] - deltas[k]) / d.sigma[k]
        ok = np.isfinite(u0)
        gain[k] = float(np.sum(huber(u0[ok]) - huber(u1[ok])))
    total = sum(abs(v) for v in gain.values()) or 1.0
    return {k: {"gain": v, "share": v / total, "n_rows": int(np.isfinite(d.y[k]).sum())} for k, v in gain.items()}


def fit_strength(d: GapData, sur: Surrogate, name: str, rows: np.ndarray) -> float:
    """Strength of `name` minimising the robust loss on `rows` (grid, then a finer grid)."""
    lo, hi = sur.fit_bounds(name)
    grid = np.unique(np.r_[np.linspace(lo, hi, N_GRID), 0.0])
    for _ in range(2):
        deltas = {k: sur.delta(k, name, grid, d.x) for k in d.outputs}
        L = row_loss(d, rows, deltas).sum(axis=1)
        i = int(np.argmin(L))
        a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        best = grid[i]
        grid = np.unique(np.r_[np.linspace(a, b, 21), best])
    return float(best)


def folds(groups: np.ndarray) -> tuple[list[np.ndarray], str]:
    """Held-out index sets: leave one source out (>= 2 sources), else leave one test out."""
    g = np.unique(groups)
    if len(g) >= 2:
        return [np.nonzero(groups == v)[0] for v in g], f"leave-one-source-out ({len(g)} sources)"
    n = len(groups)
    return [np.array([i]) for i in range(n)], "leave-one-test-out (a single source: series split)"


def log_errors(d: GapData, rows: np.ndarray, deltas: dict | None) -> np.ndarray:
    """Observed − simulated log errors of all observed outputs of `rows` (flat)."""
    out = []
    for k in d.outputs:
        e = d.y[k][rows] - d.base[k][rows] - (0.0 if deltas is None else deltas[k][rows])
        out.append(e[np.isfinite(e)])
    return np.concatenate(out) if out else np.zeros(0)


def rms(e: np.ndarray) -> float:
    return float(math.sqrt(np.mean(e**2))) if len(e) else math.nan


def cross_validate(d: GapData, sur: Surrogate, name: str, fold_list: list) -> dict:
    """Fold-fitted strengths and held-out per-row losses and log errors of effect `name`."""
    n = d.n
    held_loss = np.zeros(n)
    s_row = np.zeros(n)
    strengths = []
    for test in fold_list:
        train = np.setdiff1d(np.arange(n), test)
        s = fit_strength(d, sur, name, train)
        strengths.append(s)
        s_row[test] = s
    deltas = {k: np.array([sur.delta(k, name, np.array([s_row[i]]), {c: v[i:i + 1] for c, v in d.x.items()})[0, 0]
                           for i in range(n)]) for k in d.outputs}
    held_loss = row_loss(d, np.arange(n), deltas)
    return {"fold_strengths": strengths, "row_strength": s_row, "row_loss": held_loss, "deltas": deltas}


def _paired(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean and standard error of a − b."""
    diff = a - b
    se = float(np.std(diff, ddof=1) / math.sqrt(len(diff))) if len(diff) > 1 else math.inf
    return float(np.mean(diff)), se


def competing_effects(ranked: list[dict], row_loss: dict) -> list[str]:
    """The best effect (ranked[0]) and those that also beat the baseline and cannot be told from
    it: their paired held-out loss against the best's is within Z_SIG standard errors. Writes
    `loss_vs_best` and `loss_vs_best_se` into each such entry. row_loss : name → per-row loss."""
    best = ranked[0]["name"]
    competing = [best]
    for e in ranked[1:]:
        if not e["beats_baseline"]:
            continue
        diff, se = _paired(row_loss[e["name"]], row_loss[best])
        e["loss_vs_best"], e["loss_vs_best_se"] = diff, se
        if diff < Z_SIG * se:
            competing.append(e["name"])
    return competing


def bootstrap_ratio(before: np.ndarray, after: np.ndarray, rng: np.random.Generator,
                    n_boot: int = N_BOOT) -> list[float]:
    """90 % bootstrap interval of rms(after)/rms(before), resampling cases (paired)."""
    n = len(before)
    if n < 2:
        return [math.nan, math.nan]
    idx = rng.integers(0, n, (n_boot, n))
    b2 = np.mean(before[idx] ** 2, axis=1)
    a2 = np.mean(after[idx] ** 2, axis=1)
    r = np.sqrt(a2 / np.maximum(b2, 1e-12))
    return [float(np.quantile(r, 0.05)), float(np.quantile(r, 0.95))]


def _row_errors(d: GapData, deltas: dict | None) -> np.ndarray:
    """Per-row RMS over observed outputs of the log error (for paired bootstraps)."""
    tot, cnt = np.zeros(d.n), np.zeros(d.n)
    for k in d.outputs:
        e = d.y[k] - d.base[k] - (0.0 if deltas is None else deltas[k])
        ok = np.isfinite(e)
        tot += np.where(ok, e * e, 0.0)
        cnt += ok
    return np.sqrt(tot / np.maximum(cnt, 1))


def separating_test(sur: Surrogate, a: tuple[str, float], b: tuple[str, float], meas_scatter: float = 0.2) -> dict:
    """The test condition (within the surrogate's range) and output where effects a and b at their
    strengths differ most in units of the noise."""
    r = sur.ranges
    E = np.exp(np.linspace(*r["ln_energy"], 5))
    M = np.exp(np.linspace(*r["ln_mass"], 3))
    S = [0.0, 1.0] if r["spherical"] else [0.0]
    H = np.unique(r["sp_over_h"])
    grid = np.array([(e, m, s, h) for e in E for m in M for s in S for h in H])
    size = np.where(grid[:, 2] > 0.5, (6 * grid[:, 1] / (math.pi * 2650)) ** (1 / 3), (grid[:, 1] / 2650) ** (1 / 3))
    x = {"energy_J": grid[:, 0], "mass_kg": grid[:, 1], "velocity_m_s": np.sqrt(2 * grid[:, 0] / grid[:, 1]),
         "spherical": grid[:, 2], "sp_over_h": grid[:, 3], "block_size_m": size}
    best = None
    for k in OUTPUTS:
        pa = sur.predict(k, x, {a[0]: a[1]})
        pb = sur.predict(k, x, {b[0]: b[1]})
        z = np.abs(pa - pb) / math.sqrt(2 * sur.noise(k) ** 2 + math.log1p(meas_scatter) ** 2)
        i = int(np.argmax(z))
        if best is None or z[i] > best["separation_sigma"]:
            best = {"output": k, "energy_kJ": float(grid[i, 0] / 1e3), "mass_kg": float(grid[i, 1]),
                    "shape": "spherical" if grid[i, 2] > 0.5 else "cubic", "sp_over_h": float(grid[i, 3]),
                    "prediction": {a[0]: float(np.exp(pa[i])), b[0]: float(np.exp(pb[i]))},
                    "separation_sigma": float(z[i])}
    best["text"] = (f"a test (or DEM run) at {best['energy_kJ']:.0f} kJ, {best['mass_kg']:.0f} kg {best['shape']}, "
                    f"sp/h {best['sp_over_h']:.2f}, measuring {best['output']}: {a[0]} predicts "
                    f"{best['prediction'][a[0]]:.2f} m, {b[0]} {best['prediction'][b[0]]:.2f} m "
                    f"({best['separation_sigma']:.1f} sigma apart)")
    return best


def diagnose(obs_all: pd.DataFrame, sur: Surrogate, resimulate=None, seed: int = 0,
             effect_names: tuple | None = None) -> dict:
    """The gap diagnosis of normalised observations `obs_all` (gap.observations.normalise).

    resimulate : optional callable(rows: DataFrame, effect: str, strengths: ndarray) -> dict with
        'before' and 'after' arrays of per-row RMS log errors from fresh DEM runs (gap.resim).
    """
    rng = np.random.default_rng(seed)
    obs = usable(obs_all)
    notes = []
    result = {"n_observations": int(len(obs_all)), "n_used": int(len(obs)), "surrogate": sur.to_dict(),
              "where": outcome_findings(obs_all), "effects": [], "best_effect": None, "ambiguous": False,
              "verdict": "insufficient", "competing": [], "separating_test": None, "unexplained": None,
              "shrink": {"before": None, "after": None, "ratio": None, "interval": None, "source": None},
              "notes": notes, "library": fx.describe(),
              "observation_notes": {str(t): n for t, n in zip(obs_all["test_id"], obs_all["notes"]) if n}}
    if len(obs) == 0:
        notes.append("no usable observation (known block, reinforced, a measured displacement)")
        return result
    d = gap_data(obs, sur)
    extrap = sur.extrapolation(d.x)
    if extrap.any():
        notes.append(f"{int(extrap.sum())} of {d.n} observations lie outside the surrogate campaign "
                     f"{sur.campaign!r} (energy {math.exp(sur.ranges['ln_energy'][0]) / 1e3:.3g}-"
                     f"{math.exp(sur.ranges['ln_energy'][1]) / 1e3:.3g} kJ, mass "
                     f"{math.exp(sur.ranges['ln_mass'][0]):.0f}-{math.exp(sur.ranges['ln_mass'][1]):.0f} kg): "
                     "their residuals are extrapolations")
    result["extrapolated"] = [str(t) for t in obs["test_id"][extrap]]
    if extrap.all():
        # surrogate residuals would be extrapolations: only direct DEM residuals (if asked) are shown
        result["where"] = [{"output": "all", "regime": "coverage", "bin": "all observations", "n": d.n,
                            "inside_noise": None, "source": "surrogate",
                            "text": f"all {d.n} observations lie outside the effect campaign {sur.campaign!r}: "
                                    "no surrogate residuals"}] + result["where"]
        if resimulate is not None:
            result["where"] = _dem_where(obs, d, sur, resimulate) + result["where"]
        result["verdict"] = "out_of_range"
        notes.append("every observation is outside the surrogate campaign: no effect is fitted or scored "
                     "(run the effect campaign over these conditions, e.g. data/campaigns/effects.toml)")
        return result
    if extrap.any():
        notes.append("extrapolated observations are left out of the residuals and of the effect fits")
        obs = obs[~extrap].reset_index(drop=True)
        d = gap_data(obs, sur)
        result["n_used"] = int(len(obs))
    result["columns_used"] = list(d.outputs)
    res_f = residual_findings(obs, d.x, d.y, d.sigma, d.base)
    result["where"] = res_f + location_findings(obs, d.x, sur, res_f) + result["where"]
    result["cases"] = case_residuals(d, sur)
    names = [n for n in (effect_names or fx.EFFECTS) if n in sur.effects]
    missing = [n for n in fx.EFFECTS if n not in sur.effects]
    if missing:
        notes.append(f"effects without rows in the surrogate campaign (not scored): {', '.join(missing)}")
    if d.n < 3:
        notes.append(f"{d.n} usable observation(s): too few to fit a strength and score it held-out")
        for n in names:
            s = fit_strength(d, sur, n, np.arange(d.n))
            result["effects"].append({"name": n, "strength": s, "score": None, "heldout_error_before": None,
                                      "heldout_error_after": None, "in_prior": _in_prior(n, s)})
        return result
    fold_list, scheme = folds(d.groups)
    result["cv"] = {"scheme": scheme, "n_folds": len(fold_list)}
    all_rows = np.arange(d.n)
    L0 = row_loss(d, all_rows, None)
    err_before = _row_errors(d, None)
    before = rms(log_errors(d, all_rows, None))
    cv = {n: cross_validate(d, sur, n, fold_list) for n in names}
    ranked = []
    for n in names:
        c = cv[n]
        gain, se = _paired(L0, c["row_loss"])
        skill = 1.0 - c["row_loss"].sum() / max(L0.sum(), 1e-12)
        s_all = fit_strength(d, sur, n, all_rows)
        deltas_all = {k: sur.delta(k, n, np.array([s_all]), d.x)[0] for k in d.outputs}
        lr = 2.0 * float(L0.sum() - row_loss(d, all_rows, deltas_all).sum())
        ranked.append({"name": n, "strength": s_all, "strength_folds": c["fold_strengths"], "score": float(skill),
                       "heldout_error_before": before,
                       "heldout_error_after": rms(log_errors(d, all_rows, c["deltas"])),
                       "gain_vs_baseline": gain, "gain_se": se,
                       "likelihood_ratio": lr,
                       "beats_baseline": bool(gain > Z_BASELINE * se and skill > MIN_SKILL and lr > LR_MIN),
                       "in_prior": _in_prior(n, s_all)})
    ranked.sort(key=lambda e: -e["score"])
    result["effects"] = ranked
    top = ranked[0]
    if not top["beats_baseline"]:
        result["verdict"] = "none"
        result["unexplained"] = _unexplained(d, None)
        result["shrink"] = {"before": before, "after": before, "ratio": 1.0, "interval": [1.0, 1.0],
                            "source": "surrogate", "n_cases": d.n}
        result["parity"] = _parity(d, None)
        if result["unexplained"]:
            notes.append("no library effect explains the gap beyond noise, and the residuals exceed the noise: "
                         "an effect outside the library (or a noise model too optimistic)")
        return result
    best = top["name"]
    competing = competing_effects(ranked, {k: v["row_loss"] for k, v in cv.items()})
    result["best_effect"] = best
    gains = output_gains(d, cv[best]["deltas"])
    result["column_gains"] = gains
    result["decisive_columns"] = [k for k, g in sorted(gains.items(), key=lambda kv: -kv[1]["share"])
                                  if g["share"] >= DECISIVE_SHARE]
    result["competing"] = competing
    result["ambiguous"] = len(competing) > 1
    result["verdict"] = "ambiguous" if result["ambiguous"] else "identified"
    if result["ambiguous"]:
        second = next(e for e in ranked if e["name"] == competing[1])
        result["separating_test"] = separating_test(sur, (best, top["strength"]), (second["name"], second["strength"]))
    result["unexplained"] = _unexplained(d, cv[best]["deltas"])
    err_after = _row_errors(d, cv[best]["deltas"])
    after = top["heldout_error_after"]
    result["parity"] = _parity(d, cv[best]["deltas"])
    result["shrink"] = {"before": before, "after": after, "ratio": after / before if before > 0 else math.nan,
                        "interval": bootstrap_ratio(err_before, err_after, rng), "source": "surrogate",
                        "n_cases": d.n}
    mb, ma = _median_abs(d, None), _median_abs(d, cv[best]["deltas"])
    result["shrink_robust"] = {"measure": "median absolute log error (outlier-resistant)", "before": mb,
                               "after": ma, "ratio": ma / mb if mb > 0 else math.nan}
    if resimulate is not None:
        dem = resimulate(obs, best, cv[best]["row_strength"])
        if dem is not None and len(dem["before"]):
            b, a = np.asarray(dem["before"]), np.asarray(dem["after"])
            rb, ra = rms(b), rms(a)
            result["shrink_surrogate"] = result["shrink"]
            result["shrink"] = {"before": rb, "after": ra, "ratio": ra / rb if rb > 0 else math.nan,
                                "interval": bootstrap_ratio(b, a, rng), "source": "dem",
                                "n_cases": int(len(b)), "cases": dem.get("cases", [])}
    return result


def case_residuals(d: GapData, sur: Surrogate) -> list[dict]:
    """Per observation and output: residual (simulated − observed, log) with its validation
    uncertainty split into measurement scatter, seed scatter and surrogate error (log)."""
    out = []
    meas = np.log1p(d.obs["measurement_scatter"].to_numpy(float))
    for i in range(d.n):
        for k in d.outputs:
            if not np.isfinite(d.y[k][i]):
                continue
            seed_sd = sur.seed_sigma.get(k) or 0.0
            sur_sd = math.sqrt(max(sur.noise(k) ** 2 - seed_sd**2, 0.0))
            r = float(d.base[k][i] - d.y[k][i])
            out.append({"test_id": str(d.obs["test_id"][i]), "source": str(d.groups[i]), "output": k,
                        "observed_m": float(math.exp(d.y[k][i])), "simulated_m": float(math.exp(d.base[k][i])),
                        "log_residual": r, "measurement_sd": float(meas[i]), "seed_sd": float(seed_sd),
                        "surrogate_sd": sur_sd, "total_sd": float(d.sigma[k][i]),
                        "inside_noise": bool(abs(r) <= 2.0 * d.sigma[k][i])})
    return out


def _dem_where(obs: pd.DataFrame, d: GapData, sur: Surrogate, resimulate) -> list[dict]:
    """Residual findings from direct DEM runs of the observations (no surrogate): the 'where' of
    observations the surrogate campaign does not cover."""
    dem = resimulate(obs, None, None)
    if dem is None:
        return []
    rows = dem["rows"]
    sub = obs.iloc[rows].reset_index(drop=True)
    meas = np.log1p(sub["measurement_scatter"].to_numpy(float))
    y = {k: d.y[k][rows] for k in OUTPUTS}
    pred = {k: transform(k, dem["outputs"][k]) for k in OUTPUTS}
    sig = {k: np.sqrt(meas**2 + (sur.seed_sigma.get(k) or sur.noise(k)) ** 2) for k in OUTPUTS}
    found = residual_findings(sub, conditions(sub), y, sig, pred)
    for f in found:
        f["source"] = "dem"
        f["text"] = f"[DEM re-run, {dem.get('resolution', '?')}] " + f["text"]
    from embank_design.embankment.materials import load as load_materials

    mats = load_materials(None)
    found.insert(0, {"output": "all", "regime": "provenance", "bin": "DEM re-runs", "n": len(rows), "source": "dem",
                     "inside_noise": None,
                     "text": f"DEM re-runs at resolution {dem.get('resolution', '?')}, material set {mats.name!r} "
                             f"({mats.source})"})
    out = dem["outputs"]
    if "block_stopped" in out:
        n_stop, n_coll = int(np.sum(out["block_stopped"])), int(np.sum(out["collapsed"]))
        obs_stop = int(np.sum(sub["outcome"].astype(str) == "stopped"))
        found.insert(0, {"output": "outcome", "regime": "all", "bin": "limit state", "n": len(rows), "source": "dem",
                         "inside_noise": None, "blocks_stopped": n_stop, "collapsed": n_coll,
                         "text": f"[DEM re-run, {dem.get('resolution', '?')}] block stopped in {n_stop} of {len(rows)} "
                                 f"re-runs, collapse in {n_coll} (observed: {obs_stop} reported stopped)"})
    return found


def _median_abs(d: GapData, deltas: dict | None) -> float:
    e = log_errors(d, np.arange(d.n), deltas)
    return float(np.median(np.abs(e))) if len(e) else math.nan


def _parity(d: GapData, deltas: dict | None) -> dict:
    """Observed vs held-out simulated values [m], before and after the effect."""
    out = {}
    for k in d.outputs:
        ok = np.isfinite(d.y[k])
        after = d.base[k] + (0.0 if deltas is None else deltas[k])
        out[k] = {"test_id": [str(t) for t in d.obs["test_id"][ok]], "observed": np.exp(d.y[k][ok]).tolist(),
                  "before": np.exp(d.base[k][ok]).tolist(), "after": np.exp(after[ok]).tolist()}
    return out


def _unexplained(d: GapData, deltas: dict | None) -> bool:
    """Held-out standardised residuals spread wider than the noise model allows."""
    u = []
    for k in d.outputs:
        e = (d.y[k] - d.base[k] - (0.0 if deltas is None else deltas[k])) / d.sigma[k]
        u.append(e[np.isfinite(e)])
    u = np.concatenate(u)
    spread = 1.4826 * float(np.median(np.abs(u - np.median(u)))) if len(u) else 0.0
    bias = abs(float(np.median(u))) if len(u) else 0.0
    return bool(spread > UNEXPLAINED_SPREAD or bias > 1.0)


def _in_prior(name: str, s: float) -> bool:
    lo, hi = fx.EFFECTS[name].prior_range
    return bool(lo <= s <= hi)
