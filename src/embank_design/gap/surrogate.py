"""A smooth surrogate of the DEM simulator with the effect library, fitted from an effect campaign.

Per output k (log scale):

    log y_k(x, s) = f0_k(x) + sum_e [ D_e(s_e, x) * (a_e0 + a_e·z(x)) + b_e * D_e(s_e, x)^2 ]

with z(x) = (ln E/E_ref, ln m/m_ref, spherical, sp/h - ref), f0 linear in z plus (ln E)^2, and D_e the
effect's physical dose (gap/effects.py: log of the stiffness multiplier, log of the activated
length, damaged fraction...). Effects add in the log (an assumption; the campaign runs them one at a
time). Fitted by ridge least squares (standardised columns, intercepts unpenalised) on the
campaign's rows. Its noise: the residual scatter (seed scatter + misfit), and the seed scatter
alone from cases repeated with another packing seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design import config
from embank_design.gap import effects as fx
from embank_design.gap.observations import OUTPUTS

EXTRA_OUTPUTS = ("uphill_penetration_peak_m", "downhill_displacement_height_m", "crest_settlement_m",
                 "broken_bonds_geogrid", "max_impact_force_N_per_m", "impact_force_kN", "impact_duration_s")
FLOOR = {"broken_bonds_geogrid": 1.0, "max_impact_force_N_per_m": 1.0,   # log(y + floor) for counts
         "impact_force_kN": 1.0}
MIN_VALUE_M = 0.01      # displacements below 1 cm are read as 1 cm (log scale)
MIN_VALUE = {"impact_duration_s": 1e-3}   # other floors of the log scale, in the output's unit
MIN_ROWS = 6            # an output is modelled only with at least this many finite values
RIDGE = 0.05            # ridge penalty on standardised columns [-]
N_Z = 4                 # ln E, ln m, spherical, sp/h


def transform(name: str, y) -> np.ndarray:
    y = np.asarray(y, dtype=float)
    if name in FLOOR:
        return np.log(np.maximum(y, 0.0) + FLOOR[name])
    return np.log(np.maximum(y, MIN_VALUE.get(name, MIN_VALUE_M)))


def inverse(name: str, t) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    return np.exp(t) - FLOOR[name] if name in FLOOR else np.exp(t)


def conditions(table: pd.DataFrame) -> dict:
    """Condition arrays (SI) from a campaign table or a normalised observation table."""
    e = table["energy_J"].to_numpy(float) if "energy_J" in table else table["energy_kJ"].to_numpy(float) * 1e3
    return {"energy_J": e, "mass_kg": table["mass_kg"].to_numpy(float),
            "velocity_m_s": table["velocity_m_s"].to_numpy(float),
            "spherical": (table["shape"].astype(str).to_numpy() == "spherical").astype(float),
            "sp_over_h": table["sp_over_h"].to_numpy(float),
            "block_size_m": table["block_size_m"].to_numpy(float),
            "height_m": table["height_m"].to_numpy(float) if "height_m" in table else np.full(len(table), np.nan)}


def parse_effects(text) -> dict[str, float]:
    if not isinstance(text, str) or not text.strip():
        return {}
    out = {}
    for item in text.split(";"):
        n, _, s = item.partition("=")
        out[n.strip()] = float(s)
    return out


@dataclass
class Surrogate:
    """The fitted surrogate (see module docstring). `sigma[k]`: residual scatter of log y_k;
    `seed_sigma[k]`: seed scatter of log y_k (None without repeated seeds); `cv[k]`: its
    cross-validated error of log y_k on rows it was not fitted to (`cross_validated_error`, set
    by load_surrogate; empty when not computed)."""

    campaign: str
    resolution: str
    ref: dict
    outputs: tuple
    coef: dict                      # output -> coefficient vector
    columns: list                   # names of the coefficients
    sigma: dict
    seed_sigma: dict
    ranges: dict                    # condition ranges of the training rows
    strength_seen: dict             # effect -> (min, max) strength in the campaign
    n_rows: int
    effects: tuple = field(default_factory=tuple)
    extra_doses: dict = field(default_factory=dict)   # name -> dose(strength, x) beyond the library
    cv: dict = field(default_factory=dict)

    # ---- design matrix ----------------------------------------------------------------------
    def z(self, x: dict) -> np.ndarray:
        r = self.ref
        return np.c_[np.log(x["energy_J"] / r["energy_J"]), np.log(x["mass_kg"] / r["mass_kg"]),
                     x["spherical"], x["sp_over_h"] - r["sp_over_h"]]

    def base_matrix(self, x: dict) -> np.ndarray:
        z = self.z(x)
        return np.c_[np.ones(len(z)), z, z[:, 0] ** 2]

    def dose(self, name: str, strength, x: dict) -> np.ndarray:
        if name in self.extra_doses:
            return self.extra_doses[name](strength, x)
        return fx.dose(name, strength, dict(x, resolution=self.resolution))

    def effect_block(self, name: str, d: np.ndarray, x: dict) -> np.ndarray:
        """Columns of effect `name` for doses d (n,) at conditions x."""
        z = self.z(x)
        return np.c_[d[:, None] * np.c_[np.ones(len(z)), z], d**2]

    def predict(self, output: str, x: dict, strengths: dict | None = None) -> np.ndarray:
        """log y of `output` at conditions x with effects {name: strength} (transformed scale)."""
        c = self.coef[output]
        nb = 2 + N_Z
        out = self.base_matrix(x) @ c[:nb]
        for name, s in (strengths or {}).items():
            if s == 0.0:
                continue
            out = out + self.delta(output, name, np.array([s]), x)[0]
        return out

    def delta(self, output: str, name: str, strengths: np.ndarray, x: dict) -> np.ndarray:
        """Change of log y by effect `name` at each strength (rows) and condition (columns)."""
        if name not in self.effects:
            raise KeyError(f"effect {name!r} has no rows in campaign {self.campaign}")
        c = self.coef[output]
        k = self.columns.index(f"{name}:d")
        a = c[k:k + 1 + N_Z]
        b = c[k + 1 + N_Z]
        z = np.c_[np.ones(len(x["energy_J"])), self.z(x)]
        slope = z @ a
        out = np.empty((len(strengths), len(slope)))
        for i, s in enumerate(strengths):
            d = self.dose(name, s, x)
            out[i] = d * slope + b * d * d
        return out

    def noise(self, output: str) -> float:
        """Simulator noise of log y: the largest of the fit's residual scatter, the seed scatter
        and the cross-validated error. The last is what a prediction at a new condition misses
        by; on the effects campaign it is 1.2-1.3x the residual scatter (penetration 0.645 vs
        0.521, downhill 0.620 vs 0.511), and the 20 blind trials from fresh DEM runs (session 5,
        seed 0), diagnosed against the residual scatter alone, named a wrong effect in 6 of 20
        and a false one in 1 of 4 null trials: the surrogate's own error read as an effect."""
        return float(max(self.sigma[output], self.seed_sigma.get(output) or 0.0,
                         (self.cv.get(output) or {}).get("cv_rms_log") or 0.0))

    def extrapolation(self, x: dict) -> np.ndarray:
        """True where a condition lies outside the training ranges (0.1 margin in ln E and ln m, 10 %
        in sp/h), or on an embankment more than 20 % higher or lower than the campaign's."""
        r = self.ranges
        le, lm = np.log(x["energy_J"]), np.log(x["mass_kg"])
        out = (le < r["ln_energy"][0] - 0.1) | (le > r["ln_energy"][1] + 0.1)
        out |= (lm < r["ln_mass"][0] - 0.1) | (lm > r["ln_mass"][1] + 0.1)
        out |= (x["sp_over_h"] < r["sp_over_h"][0] * 0.9) | (x["sp_over_h"] > r["sp_over_h"][1] * 1.1)
        if not r["spherical"]:
            out |= x["spherical"] > 0.5
        h = x.get("height_m")
        if h is not None and "geometry" in r:   # the surrogate knows one embankment geometry
            out |= np.abs(np.nan_to_num(h / r["geometry"]["height_m"], nan=1.0) - 1.0) > 0.2
        return out

    def fit_bounds(self, name: str) -> tuple[float, float]:
        """Strengths searched by the diagnosis: the campaign's coverage × 1.5, within the valid range."""
        lo, hi = self.strength_seen[name]
        vlo, vhi = fx.EFFECTS[name].strength_range
        return max(vlo, min(0.0, 1.5 * lo)), min(vhi, max(0.0, 1.5 * hi))

    def signatures(self) -> dict:
        """Each effect's signature: the change of ln y per unit dose at the reference conditions and
        how it varies with ln E, ln m, shape (spherical − cubic) and sp/h; plus the mean change at the
        largest strength the campaign ran, over its conditions."""
        out = {}
        for n in self.effects:
            k = self.columns.index(f"{n}:d")
            out[n] = {}
            for o in OUTPUTS:
                if o not in self.coef:
                    continue
                c = self.coef[o]
                out[n][o] = {"per_dose": float(c[k]), "x_lnE": float(c[k + 1]), "x_lnm": float(c[k + 2]),
                             "x_spherical": float(c[k + 3]), "x_sp_over_h": float(c[k + 4]),
                             "quadratic": float(c[k + 5])}
        return out

    def to_dict(self) -> dict:
        return {"campaign": self.campaign, "resolution": self.resolution, "n_rows": self.n_rows,
                "effects": list(self.effects), "sigma_log": self.sigma, "seed_sigma_log": self.seed_sigma,
                "ranges": self.ranges, "strength_seen": self.strength_seen, "signatures": self.signatures()}


def fit_surrogate(table: pd.DataFrame, campaign: str = "campaign", ridge: float = RIDGE,
                  outputs: tuple = OUTPUTS + EXTRA_OUTPUTS, rng: np.random.Generator | None = None,
                  extra_doses: dict | None = None) -> Surrogate:
    """Fit the surrogate to campaign rows (impact.schema.CAMPAIGN_COLUMNS). With `rng`, the rows are
    resampled with replacement first (a bootstrap replicate). Rows with effects outside the library
    are dropped unless their dose function is given in `extra_doses` (the blind check's truth)."""
    extra_doses = dict(extra_doses or {})
    t, fxs = _library_rows(table, set(fx.EFFECTS) | set(extra_doses))
    if rng is not None:
        idx = rng.integers(0, len(t), len(t))
        t = t.iloc[idx].reset_index(drop=True)
        fxs = [fxs[i] for i in idx]
    if len(t) < 6:
        raise ValueError(f"campaign {campaign}: {len(t)} usable rows, need at least 6 to fit the surrogate")
    x = conditions(t)
    resolution = str(t["resolution"].iloc[0]) if "resolution" in t else "campaign"
    ref = {"energy_J": float(np.exp(np.mean(np.log(x["energy_J"])))),
           "mass_kg": float(np.exp(np.mean(np.log(x["mass_kg"])))),
           "sp_over_h": float(np.mean(x["sp_over_h"]))}
    names = sorted({n for f in fxs for n in f})
    seen = {n: (min(f[n] for f in fxs if n in f), max(f[n] for f in fxs if n in f)) for n in names}
    modelled = tuple(o for o in outputs if o in t and np.isfinite(pd.to_numeric(t[o], errors="coerce")).sum() >= MIN_ROWS)
    sur = Surrogate(campaign, resolution, ref, modelled, {}, [], {}, {},
                    {"ln_energy": [float(np.log(x["energy_J"]).min()), float(np.log(x["energy_J"]).max())],
                     "ln_mass": [float(np.log(x["mass_kg"]).min()), float(np.log(x["mass_kg"]).max())],
                     "sp_over_h": [float(x["sp_over_h"].min()), float(x["sp_over_h"].max())],
                     "spherical": bool(x["spherical"].max() > 0.5),
                     "impact_height_m": [float(t["impact_height_m"].min()), float(t["impact_height_m"].max())]
                     if "impact_height_m" in t else [3.0, 3.0],
                     "geometry": _geometry_of(t), "max_time_s": _max_time(t),
                     "model_hashes": sorted({str(h) for h in t["model_hash"].dropna()}) if "model_hash" in t else []},
                    seen, len(t), tuple(names), extra_doses)
    cols = ["1", "lnE", "lnm", "sph", "sph_h", "lnE2"]
    blocks = [sur.base_matrix(x)]
    for n in names:
        s = np.array([f.get(n, 0.0) for f in fxs])
        d = np.where(s != 0.0, sur.dose(n, s, x), 0.0)
        blocks.append(sur.effect_block(n, d, x))
        cols += [f"{n}:d", f"{n}:d*lnE", f"{n}:d*lnm", f"{n}:d*sph", f"{n}:d*sph_h", f"{n}:d2"]
    A = np.concatenate(blocks, axis=1)
    sur.columns = cols
    scale = A.std(axis=0)
    scale[scale == 0.0] = 1.0
    scale[0] = 1.0
    As = A / scale
    pen = np.full(A.shape[1], ridge * len(t))
    pen[0] = 0.0
    for i, c in enumerate(cols):
        if c.endswith(":d"):
            pen[i] = 1e-3 * len(t)  # the main dose slope: hardly penalised
    for o in sur.outputs:
        y = transform(o, t[o].to_numpy(float))
        ok = np.isfinite(y)
        M = As[ok].T @ As[ok] + np.diag(pen)
        beta = np.linalg.solve(M, As[ok].T @ y[ok]) / scale
        res = y[ok] - A[ok] @ beta
        hat = np.trace(As[ok] @ np.linalg.solve(M, As[ok].T))
        dof = max(ok.sum() - hat, 1.0)
        sur.coef[o] = beta
        sur.sigma[o] = float(max(math.sqrt(np.sum(res**2) / dof), 0.02))
        sur.seed_sigma[o] = _seed_scatter(t, fxs, y)
    return sur


def _library_rows(table: pd.DataFrame, known) -> tuple[pd.DataFrame, list[dict]]:
    """The reinforced rows whose effects are all in `known`, and their effects."""
    t = table[table["reinforced"].astype(str).str.lower().isin(("true", "1", "1.0"))] if "reinforced" in table \
        else table
    fxs = [parse_effects(v) for v in t["effects"].fillna("")] if "effects" in t else [{}] * len(t)
    keep = [all(n in known for n in f) for f in fxs]
    return t[keep].reset_index(drop=True), [f for f, k in zip(fxs, keep) if k]


def _geometry_of(t: pd.DataFrame) -> dict:
    """The (most common) embankment geometry of the campaign rows."""
    cols = ("height_m", "base_width_m", "uphill_face_deg", "downhill_face_deg", "n_layers")
    if not all(c in t for c in cols):
        return {"height_m": 4.2, "base_width_m": 5.0, "uphill_face_deg": 67.0, "downhill_face_deg": 67.0,
                "n_layers": 7}
    g = t[list(cols)].astype(float).round(6).value_counts().idxmax()
    return {c: (int(v) if c == "n_layers" else float(v)) for c, v in zip(cols, g)}


def _max_time(t: pd.DataFrame) -> float:
    """Longest simulated impact time of the campaign, rounded up to 0.5 s [s]; the rows of a
    campaign CSV do not carry it, and then the default maximum time (config.DEFAULT_MAX_TIME_S,
    what every shipped campaign runs to). It was 1.5 s, the old default, until session 5: the DEM
    re-runs of `gap diagnose` then ended before a thrown-up block came to rest."""
    if "impact_time_s" not in t or t["impact_time_s"].isna().all():
        return float(config.DEFAULT_MAX_TIME_S)
    return float(max(0.5, math.ceil(float(t["impact_time_s"].max()) * 2.0 - 0.01) / 2.0))


def _seed_scatter(t: pd.DataFrame, fxs: list, y: np.ndarray) -> float | None:
    """Scatter of log y between cases that differ only in the packing seed (pooled sd)."""
    key = [(round(float(e), 3), round(float(m), 3), s, round(float(h), 3), tuple(sorted(f.items())))
           for e, m, s, h, f in zip(t["energy_kJ"], t["mass_kg"], t["shape"], t["impact_height_m"], fxs)]
    groups: dict = {}
    for k, sd, v in zip(key, t["seed"], y):
        if np.isfinite(v):
            groups.setdefault(k, {})[sd] = v
    ss, dof = 0.0, 0
    for g in groups.values():
        if len(g) > 1:
            v = np.array(list(g.values()))
            ss += float(np.sum((v - v.mean()) ** 2))
            dof += len(v) - 1
    return math.sqrt(ss / dof) if dof else None


def campaign_csv(name: str, data_dir: str | Path | None = None) -> Path:
    from embank_design.campaign import paths

    return paths.data_dir(data_dir) / "campaigns" / f"{name}.csv"


def default_campaign(data_dir: str | Path | None = None) -> str:
    """'effects' (campaign resolution) if its results exist, else 'effects_tiny'."""
    return "effects" if campaign_csv("effects", data_dir).is_file() else "effects_tiny"


def load_surrogate(name: str | None = None, data_dir: str | Path | None = None) -> Surrogate:
    """Fit the surrogate from data/campaigns/<name>.csv (default: see `default_campaign`)."""
    name = name or default_campaign(data_dir)
    path = campaign_csv(name, data_dir)
    if not path.is_file():
        raise FileNotFoundError(f"surrogate campaign={name!r}: {path} does not exist; run "
                                f"`embank-design campaign run {name} --workers 1` first")
    table = pd.read_csv(path)
    sur = fit_surrogate(table, name)
    sur.cv = cross_validated_error(table, name, full=sur)
    return sur


def cross_validated_error(table: pd.DataFrame, campaign: str = "campaign", k: int = 5, seed: int = 0,
                          full: Surrogate | None = None) -> dict:
    """The surrogate's own error: k-fold cross-validation over the campaign's rows (each fold
    refitted without its rows, then predicting them with their effects). Per output: RMS error of
    log y on the held-out rows beside the fit's noise without it (`Surrogate.noise`) [-]. `full`:
    the surrogate already fitted on all of `table` (else fitted here)."""
    full = full if full is not None else fit_surrogate(table, campaign)
    t = table.reset_index(drop=True)
    folds = np.random.default_rng(seed).permutation(len(t)) % k
    err = {o: [] for o in full.outputs}
    for f in range(k):
        train, test = t[folds != f], t[folds == f]
        try:
            sur = fit_surrogate(train, campaign)
        except ValueError:
            continue
        test, eff = _library_rows(test, sur.effects)
        if not len(test):
            continue
        x = conditions(test)
        for o in sur.outputs:
            y = transform(o, test[o].to_numpy(float))
            for i in range(len(test)):
                xi = {kk: v[i:i + 1] for kk, v in x.items()}
                p = float(sur.predict(o, xi, eff[i])[0])
                if np.isfinite(y[i]):
                    err[o].append(y[i] - p)
    return {o: {"cv_rms_log": float(np.sqrt(np.mean(np.square(e)))) if e else None, "n": len(e),
                "noise_log": full.noise(o)} for o, e in err.items()}
