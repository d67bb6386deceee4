"""The gap diagnosis on the paired DEM design (DESIGN §10, issue 26): the default of `gap diagnose`.

Every observation row is compared with the DEM at its own conditions (gap/paired.py): the
baseline mean over k packing seeds and, per library effect, the local dose-response from the
paired runs. The noise of a row and output is the seed scatter there (for a prediction of one new
run from a k-seed mean) with the observation's own scatter, not a surrogate's error.

Loss of a row at effect strength s (a negative log-likelihood up to constants):

    L_i(s) = sum_k huber((y_ik - base_ik - shift_ik(s)) / sigma_ik) - log p_i(outcome_i | s)

over the continuous outputs the row reports (penetration, downhill displacement, impact force,
duration, crest settlement), plus the categorical term of its reported outcome (stopped /
collapsed / passed; the designed runs' outcome frequencies with a Jeffreys prior). A row whose
test collapsed enters through its outcome only: its displacement columns are after the collapse
and kept out of the fit. Where every run of a cell collapsed, the model has no displacement for
that row: the row's continuous term is that of a MISS_Z-sigma miss, so a collapse is never
rewarded for lack of a number.

Which, none, ambiguous: grouped cross-validation by `source` as gap/diagnose.py; an effect beats
the baseline when its held-out skill is over MIN_SKILL and both its held-out likelihood ratio
2·sum_i(L_i(0) − L_i(s_fold)) and that of its fit on all rows exceed LR_MIN; competing effects
within Z_SIG SE (gap/diagnose.competing_effects).

This departs from gap/diagnose.py's held-out test (the row-paired gain beyond Z_BASELINE standard
errors). That test asks every row to gain alike. A paired diagnosis has few rows, 5 in the blind
check over 2 sources, and an effect moves them unequally. The test then has no power: in session
12's campaign-resolution check (seed 0) a three_d_spreading truth of −0.39 was fitted at −0.38,
with a held-out likelihood ratio of 29, and was answered "none" at 1.1 SE. The held-out
likelihood ratio keeps the guard against fitting noise, since each row is scored at a strength
fitted without its source. It uses the same χ² threshold as the evidence on all rows.

Unexplained (out of library): the held-out standardised residuals of the best effect (or of the
baseline when none is named) spread beyond UNEXPLAINED_SPREAD or are biased beyond one sigma,
or the reported outcomes are improbable under it (p < OUTCOME_MISS on more than a third of the
rows with an outcome); "ambiguous" with such a fit is unexplained: verdict
"unexplained", no best effect named (`closest_effect` says which came first).

This module must not import gap.truth (the blind check's hidden generator).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from embank_design.gap import effects as fx
from embank_design.gap.diagnose import (LR_MIN, MIN_SKILL, N_BOOT, UNEXPLAINED_SPREAD,
                                        _paired, bootstrap_ratio, competing_effects, folds, huber, rms)
from embank_design.gap.paired import CONTINUOUS, OUTCOME_CLASSES, PairedDesign
from embank_design.gap.surrogate import transform

N_GRID_PAIRED = 41
MISS_Z = 3.0          # a missing prediction (all runs collapsed) counts as a miss of this many sigma
OUTCOME_MISS = 0.2    # a reported outcome with a model probability below this is a misfit
DISPLACEMENTS_AFTER_COLLAPSE = ("uphill_penetration_m", "downhill_displacement_m", "crest_settlement_m")


def usable_rows(obs: pd.DataFrame) -> pd.DataFrame:
    """Rows the paired diagnosis can use: known block, reinforced, a measured output or an outcome."""
    has = np.zeros(len(obs), bool)
    for k in CONTINUOUS:
        if k in obs:
            v = obs[k].to_numpy(float)
            has |= np.isfinite(v) & (v > 0)
    has |= obs["outcome"].astype(str).isin(OUTCOME_CLASSES).to_numpy()
    return obs[obs["complete"].to_numpy(bool) & obs["reinforced"].to_numpy(bool) & has].reset_index(drop=True)


class PairedData:
    """Observed values, noise and the design's predictions on a strength grid, per row."""

    def __init__(self, obs: pd.DataFrame, design: PairedDesign):
        self.obs, self.design = obs, design
        self.n = len(obs)
        outcome = obs["outcome"].astype(str).to_numpy()
        self.outcome = np.array([OUTCOME_CLASSES.index(o) if o in OUTCOME_CLASSES else -1 for o in outcome])
        self.meas = np.log1p(obs["measurement_scatter"].to_numpy(float))
        self.after_collapse = []
        self.y, self.sigma, self.seed_sd = {}, {}, {}
        for k in CONTINUOUS:
            if k not in obs or k not in design.base:
                continue
            v = obs[k].to_numpy(float)
            y = np.where(np.isfinite(v) & (v > 0), transform(k, np.where(v > 0, v, 1.0)), np.nan)
            if k in DISPLACEMENTS_AFTER_COLLAPSE:
                gone = (self.outcome == OUTCOME_CLASSES.index("collapsed")) & np.isfinite(y)
                for i in np.nonzero(gone)[0]:
                    self.after_collapse.append({"test_id": str(obs["test_id"].iloc[i]), "output": k,
                                                "value_after_collapse": float(v[i])})
                y = np.where(gone, np.nan, y)
            if not np.isfinite(y).any():
                continue
            sd = design.noise(k)
            sd = np.where(np.isfinite(sd), sd, np.nanmedian(sd) if np.isfinite(sd).any() else 0.3)
            self.y[k], self.seed_sd[k] = y, sd
            self.sigma[k] = np.sqrt(sd**2 + self.meas**2)
        self.outputs = tuple(self.y)
        self.base = {k: design.base[k] for k in self.outputs}
        self.groups = obs["source"].astype(str).to_numpy()
        self.grids, self.loss, self.deltas, self.p_obs = {}, {}, {}, {}
        self.loss0 = self._loss({k: np.zeros((1, self.n)) for k in self.outputs}, design.outcome_p(None, [0.0]))[0]
        for name in design.effects:
            lo, hi = design.fit_bounds(name)
            g = np.unique(np.r_[np.linspace(lo, hi, N_GRID_PAIRED), 0.0])
            dl = {k: design.delta(k, name, g) for k in self.outputs}
            self.grids[name], self.deltas[name] = g, dl
            self.loss[name] = self._loss(dl, design.outcome_p(name, g))

    def _loss(self, deltas: dict, p: np.ndarray) -> np.ndarray:
        """Loss (n_s, n) at each grid strength and row."""
        n_s = p.shape[0]
        tot = np.zeros((n_s, self.n))
        for k in self.outputs:
            u = (self.y[k] - self.base[k] - deltas[k]) / self.sigma[k]
            have = np.isfinite(self.y[k])
            term = np.where(np.isfinite(u), huber(np.nan_to_num(u)), huber(np.array(MISS_Z)))
            tot += np.where(have, term, 0.0)
        known = self.outcome >= 0
        po = np.take_along_axis(p, np.clip(self.outcome, 0, 2)[None, :, None], axis=2)[:, :, 0]
        tot += np.where(known, -np.log(np.maximum(po, 1e-6)), 0.0)
        return tot

    def residuals(self, name: str | None, s_row: np.ndarray | None) -> dict:
        """Per output: observed − predicted log y at the row strengths (NaN where not observed)."""
        out = {}
        for k in self.outputs:
            d = 0.0 if name is None else self._row_delta(k, name, s_row)
            out[k] = self.y[k] - self.base[k] - d
        return out

    def _row_delta(self, k: str, name: str, s_row: np.ndarray) -> np.ndarray:
        g = self.grids[name]
        idx = np.array([int(np.argmin(np.abs(g - s))) for s in s_row])
        return self.deltas[name][k][idx, np.arange(self.n)]

    def row_p(self, name: str | None, s_row: np.ndarray | None) -> np.ndarray:
        if name is None:
            return self.design.outcome_p(None, [0.0])[0]
        g = self.grids[name]
        p = self.design.outcome_p(name, g)
        idx = np.array([int(np.argmin(np.abs(g - s))) for s in s_row])
        return p[idx, np.arange(self.n)]

    def row_loss_at(self, name: str, s_row: np.ndarray) -> np.ndarray:
        g = self.grids[name]
        idx = np.array([int(np.argmin(np.abs(g - s))) for s in s_row])
        return self.loss[name][idx, np.arange(self.n)]


def _fit(pd_: PairedData, name: str, rows: np.ndarray) -> float:
    L = pd_.loss[name][:, rows].sum(axis=1)
    return float(pd_.grids[name][int(np.argmin(L))])


def _row_errors(res: dict, n: int) -> np.ndarray:
    tot, cnt = np.zeros(n), np.zeros(n)
    for e in res.values():
        ok = np.isfinite(e)
        tot += np.where(ok, e * e, 0.0)
        cnt += ok
    return np.where(cnt > 0, np.sqrt(tot / np.maximum(cnt, 1)), np.nan)


def _flat(res: dict) -> np.ndarray:
    v = np.concatenate([e[np.isfinite(e)] for e in res.values()]) if res else np.zeros(0)
    return v


def misfit(pd_: PairedData, name: str | None, s_row: np.ndarray | None) -> dict:
    """How far the fit (held-out strengths) is from the noise: robust spread and bias of the
    standardised residuals, and the share of reported outcomes the model finds improbable."""
    res = pd_.residuals(name, s_row)
    z = np.concatenate([(res[k] / pd_.sigma[k])[np.isfinite(res[k])] for k in pd_.outputs]) if pd_.outputs \
        else np.zeros(0)
    spread = 1.4826 * float(np.median(np.abs(z - np.median(z)))) if len(z) else 0.0
    bias = float(np.median(z)) if len(z) else 0.0
    known = pd_.outcome >= 0
    p = pd_.row_p(name, s_row)
    po = p[np.arange(pd_.n), np.clip(pd_.outcome, 0, 2)]
    miss = float(np.mean(po[known] < OUTCOME_MISS)) if known.any() else 0.0
    return {"z_spread": spread, "z_bias": bias, "n_residuals": int(len(z)), "outcome_miss_share": miss,
            "beyond_noise": bool(spread > UNEXPLAINED_SPREAD or abs(bias) > 1.0 or miss > 1 / 3)}


def diagnose_paired(obs_all: pd.DataFrame, design: PairedDesign, seed: int = 0, notes: list | None = None) -> dict:
    """The gap diagnosis of the usable rows `design.obs` of `obs_all` on their paired design."""
    from embank_design.gap.where_paired import paired_where

    rng = np.random.default_rng(seed)
    notes = list(notes or [])
    obs = design.obs
    d = PairedData(obs, design)
    result = {"n_observations": int(len(obs_all)), "n_used": int(d.n), "noise_source": "paired seed scatter",
              "design": design.to_dict(), "effects": [], "best_effect": None, "ambiguous": False,
              "verdict": "insufficient", "competing": [], "separating_test": None, "unexplained": None,
              "shrink": {"before": None, "after": None, "ratio": None, "interval": None, "source": None},
              "notes": notes, "library": fx.describe(), "columns_used": list(d.outputs),
              "outcomes_used": int(np.sum(d.outcome >= 0)), "after_collapse": d.after_collapse,
              "observation_notes": {str(t): n for t, n in zip(obs_all["test_id"], obs_all["notes"]) if n}}
    result["noise_per_row"] = noise_rows(d)
    if d.after_collapse:
        notes.append(f"{len(d.after_collapse)} displacement value(s) of collapsed tests are after the collapse: "
                     "kept out of the fit (the rows enter through their outcome)")
    if design.n_collapsed:
        notes.append(f"{design.n_collapsed} of {design.n_runs} designed runs collapsed: their displacements are "
                     "after the collapse, kept out of the means and the seed scatter; they count as outcomes")
    if d.n < 3:
        notes.append(f"{d.n} usable observation(s): too few to fit a strength and score it held-out")
        result["where"] = paired_where(d, None, None)
        return result
    fold_list, scheme = folds(d.groups)
    result["cv"] = {"scheme": scheme, "n_folds": len(fold_list)}
    all_rows = np.arange(d.n)
    L0 = d.loss0
    res0 = d.residuals(None, None)
    before = rms(_flat(res0))
    ranked, held = [], {}
    for name in design.effects:
        s_row = np.zeros(d.n)
        fold_s = []
        for test in fold_list:
            train = np.setdiff1d(all_rows, test)
            s = _fit(d, name, train)
            s_row[test] = s
            fold_s.append(s)
        Lh = d.row_loss_at(name, s_row)
        gain, se = _paired(L0, Lh)
        skill = 1.0 - Lh.sum() / max(L0.sum(), 1e-12)
        s_all = _fit(d, name, all_rows)
        lr = 2.0 * float(L0.sum() - d.row_loss_at(name, np.full(d.n, s_all)).sum())
        res = d.residuals(name, s_row)
        held[name] = {"s_row": s_row, "loss": Lh, "res": res}
        held_lr = 2.0 * float(L0.sum() - Lh.sum())
        lo, hi = fx.EFFECTS[name].prior_range
        ranked.append({"name": name, "strength": s_all, "strength_folds": fold_s, "score": float(skill),
                       "heldout_error_before": before, "heldout_error_after": rms(_flat(res)),
                       "gain_vs_baseline": gain, "gain_se": se, "likelihood_ratio": lr,
                       "heldout_likelihood_ratio": held_lr,
                       "beats_baseline": bool(held_lr > LR_MIN and skill > MIN_SKILL and lr > LR_MIN),
                       "in_prior": bool(lo <= s_all <= hi), "designed_strengths": list(design.strengths[name])})
    ranked.sort(key=lambda e: -e["score"])
    result["effects"] = ranked
    top = ranked[0]
    err_before = _row_errors(res0, d.n)
    if not top["beats_baseline"]:
        result["verdict"] = "none"
        fit = misfit(d, None, None)
        result["fit"] = fit
        result["unexplained"] = fit["beyond_noise"]
        result["shrink"] = {"before": before, "after": before, "ratio": 1.0, "interval": [1.0, 1.0],
                            "source": "paired DEM design", "n_cases": d.n}
        result["where"] = paired_where(d, ranked[0]["name"], ranked[0]["strength"])
        if result["unexplained"]:
            notes.append("no library effect explains the gap beyond the noise, and the residuals or the outcomes "
                         "are beyond the noise: an effect outside the library")
        return result
    best = top["name"]
    competing = competing_effects(ranked, {k: v["loss"] for k, v in held.items()})
    result["best_effect"] = best
    result["competing"] = competing
    result["ambiguous"] = len(competing) > 1
    result["verdict"] = "ambiguous" if result["ambiguous"] else "identified"
    fit = misfit(d, best, held[best]["s_row"])
    result["fit"] = fit
    result["unexplained"] = fit["beyond_noise"]
    if result["ambiguous"]:
        second = next(e for e in ranked if e["name"] == competing[1])
        result["separating_test"] = separating_row(d, (best, top["strength"]), (second["name"], second["strength"]))
        if fit["beyond_noise"]:   # DESIGN §10: "ambiguous" with a poor fit is "unexplained"
            notes.append("effects compete and none fits within the noise: unexplained (out of library?); "
                         f"closest: {', '.join(competing)}")
            result.update({"verdict": "unexplained", "best_effect": None, "closest_effect": best})
    err_after = _row_errors(held[best]["res"], d.n)
    ok = np.isfinite(err_before) & np.isfinite(err_after)
    after = top["heldout_error_after"]
    result["shrink"] = {"before": before, "after": after, "ratio": after / before if before > 0 else math.nan,
                        "interval": bootstrap_ratio(err_before[ok], err_after[ok], rng, N_BOOT),
                        "source": "paired DEM design (held-out strengths, between the designed strengths)",
                        "n_cases": int(ok.sum())}
    _outcome_shrink(d, result, misfit(d, None, None), best, held[best]["s_row"])
    result["parity"] = {k: {"test_id": [str(t) for t in obs["test_id"]], "observed": _exp(d.y[k]),
                            "before": _exp(d.base[k]), "after": _exp(d.y[k] - held[best]["res"][k])}
                        for k in d.outputs}
    result["where"] = paired_where(d, best, top["strength"])
    return result


def _outcome_shrink(d: PairedData, result: dict, fit0: dict, best: str, s_row: np.ndarray) -> None:
    """Where the gap is in the outcomes (the baseline's continuous residuals inside the noise, its
    reported outcomes improbable on more than a third of the rows), the shrink is that of the
    outcomes' held-out log-loss, -log p(reported outcome), before and after the effect."""
    known = d.outcome >= 0
    if not known.any():
        return
    o = np.clip(d.outcome, 0, 2)
    nll0 = -np.log(np.maximum(d.row_p(None, None)[np.arange(d.n), o], 1e-6))[known]
    nll1 = -np.log(np.maximum(d.row_p(best, s_row)[np.arange(d.n), o], 1e-6))[known]
    b, a = float(np.mean(nll0)), float(np.mean(nll1))
    result["shrink_outcome"] = {"measure": "mean held-out -log p(reported outcome)", "before": b, "after": a,
                                "ratio": a / b if b > 0 else math.nan}
    continuous_inside = fit0["z_spread"] <= UNEXPLAINED_SPREAD and abs(fit0["z_bias"]) <= 1.0
    if continuous_inside and fit0["outcome_miss_share"] > 1 / 3 and b > 0:
        result["shrink_continuous"] = result["shrink"]
        result["shrink"] = {"before": b, "after": a, "ratio": a / b, "interval": _boot_mean_ratio(nll0, nll1),
                            "source": "paired DEM design, outcome log-loss (the gap is in the outcomes)",
                            "n_cases": int(known.sum())}


def _boot_mean_ratio(before: np.ndarray, after: np.ndarray, n_boot: int = N_BOOT) -> list[float]:
    if len(before) < 2:
        return [math.nan, math.nan]
    idx = np.random.default_rng(0).integers(0, len(before), (n_boot, len(before)))
    r = after[idx].mean(axis=1) / np.maximum(before[idx].mean(axis=1), 1e-12)
    return [float(np.quantile(r, 0.05)), float(np.quantile(r, 0.95))]


def _exp(v) -> list:
    return [float(math.exp(x)) if np.isfinite(x) else None for x in v]


def noise_rows(d: PairedData) -> list[dict]:
    """Per row and output: the noise of the comparison (log): seed scatter and measurement scatter."""
    out = []
    for i in range(d.n):
        for k in d.outputs:
            out.append({"test_id": str(d.obs["test_id"].iloc[i]), "output": k, "observed": bool(np.isfinite(d.y[k][i])),
                        "seed_sd": float(d.seed_sd[k][i]), "measurement_sd": float(d.meas[i]),
                        "total_sd": float(d.sigma[k][i])})
    return out


def separating_row(d: PairedData, a: tuple, b: tuple) -> dict:
    """The observed condition and output where effects a and b differ most, in units of the noise."""
    best = None
    for k in d.outputs:
        da = d.design.delta(k, a[0], [a[1]])[0]
        db = d.design.delta(k, b[0], [b[1]])[0]
        z = np.abs(da - db) / np.sqrt(2.0) / d.sigma[k]
        if not np.isfinite(z).any():
            continue
        i = int(np.nanargmax(z))
        if best is None or z[i] > best["separation_sigma"]:
            r = d.obs.iloc[i]
            best = {"output": k, "test_id": str(r["test_id"]), "energy_kJ": float(r["energy_J"] / 1e3),
                    "mass_kg": float(r["mass_kg"]), "separation_sigma": float(z[i]),
                    "prediction": {a[0]: float(math.exp(d.base[k][i] + da[i])), b[0]: float(math.exp(d.base[k][i] + db[i]))}}
    if best is None:
        return None
    best["text"] = (f"repeat the test at {best['energy_kJ']:.0f} kJ, {best['mass_kg']:.0f} kg (as {best['test_id']}) "
                    f"measuring {best['output']}: {a[0]} predicts {best['prediction'][a[0]]:.3g}, {b[0]} "
                    f"{best['prediction'][b[0]]:.3g} ({best['separation_sigma']:.1f} sigma apart per test)")
    return best
