"""The paired DEM design at the observed conditions (DESIGN §10, issue 26).

For every usable observation row: the baseline on k packing seeds (k >= 3) and each library
effect at two strengths on the same seeds, through the campaign runner (campaign
`gap_paired_<resolution>` under data/gap/runs/, one row a run, keyed by spec and model hash, so a
killed design resumes and a repeated diagnosis costs nothing). From the runs, per row and output:

- the baseline: mean of log y over the seeds whose run did not collapse;
- the local dose-response of each effect: the paired mean shift (effect − baseline on the same
  seed) at the two strengths, interpolated piecewise-linearly in the effect's dose
  (gap/effects.py) through zero, and held at the end values outside the designed range;
- the seed scatter there: the within-cell variance of log y over the seeds, pooled over all cells
  (baseline and every effect and strength) of the row by its median (divided by the median of
  chi2(k-1)/(k-1), so that a few cells near a collapse do not set the noise of the row; cells with
  a collapsed seed are left out), so the noise of a row is that scatter (times sqrt(1 + 1/k) for
  a prediction from a k-seed mean) with the observation's own scatter;
- the outcome (stopped / collapsed / passed) probabilities per cell, from the seeds' outcomes
  with a Jeffreys prior (counts + 1/2), interpolated in dose like the shifts.

A run that collapsed has displacements measured after the collapse (16 m of "penetration" on a
5 m base): they are reported as such and kept out of every mean and scatter.

This module must not import gap.truth (the blind check's hidden generator).
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from embank_design import config
from embank_design.config import SpecError
from embank_design.gap import effects as fx
from embank_design.gap.observations import OUTPUTS, SIGNATURES
from embank_design.gap.surrogate import transform

MODELS = ("2d", "3d")
DEFAULT_SEEDS = (0, 1, 2)
MIN_SEEDS = 3
# the two strengths of each effect: the ends of what a test series can plausibly show (the blind
# check's truth ranges, gap/truth.py, lie inside them), one each side of zero where the effect has
# two signs
DESIGN_STRENGTHS = {
    "three_d_spreading": (-0.5, 2.0),
    "strain_rate": (0.6, 1.2),
    "interface_friction": (-0.7, 1.0),
    "soil_cohesion": (-0.6, 2.5),
    "particle_scale": (0.3, 0.6),
    "facing_stiffness": (-0.7, 2.5),
    "prior_damage": (0.4, 0.8),
}
CONTINUOUS = OUTPUTS + SIGNATURES      # what an observation can report and a run measures
OUTCOME_CLASSES = ("stopped", "collapsed", "passed")
AFTER_COLLAPSE = ("uphill_penetration_m", "downhill_displacement_m", "crest_settlement_m",
                  "uphill_penetration_peak_m", "downhill_displacement_height_m")
RESPONSE = ("uphill_penetration_peak_m", "downhill_displacement_height_m", "broken_bonds_geogrid",
            "broken_bonds_facing", "ruptured_layers", "energy_friction", "energy_damping",
            "energy_bond_breakage", "energy_side_shear", "energy_elastic")
DEFAULT_RUN_S = 25.0   # DESIGN §11: one 2D impact at campaign resolution, 17-25 s on one core
MIN_SCATTER = 0.02     # floor of the seed scatter of log y [-]
# median of chi2(dof)/dof: a median of sample variances with dof degrees of freedom, divided by
# it, estimates the variance without letting a few unstable cells (near a collapse) set the noise
CHI2_MEDIAN_RATIO = {1: 0.4549, 2: 0.6931, 3: 0.7887, 4: 0.8392, 5: 0.8703, 7: 0.9065}


def campaign_name(resolution: str, model: str = "2d") -> str:
    return f"gap_paired_{resolution}" + ("" if model == "2d" else f"_{model}")


def check_model(model: str) -> None:
    """`--model`: 2d runs; 3d needs the 3D impact with the effect library (SpecError otherwise)."""
    if model not in MODELS:
        raise SpecError(f"model={model!r} is not one of {', '.join(MODELS)}")
    if model == "3d":
        raise SpecError("model=3d: the 3D impact (impact/runner3d.py) runs no library effect yet "
                        "(DESIGN §10's hooks are 2D only), so no paired design can be run; use --model 2d")


CASE_FUNCTION_ENV = "EMBANK_GAP_CASE_FUNCTION"   # 'package.module:function' instead of the DEM (tests)


def case_function(model: str):
    """The campaign case function of the design's runs: the 2D impact (or, named by
    $EMBANK_GAP_CASE_FUNCTION, another simulator with the same outputs)."""
    import os

    from embank_design.campaign.runners import load_case_function, run_case_default

    check_model(model)
    spec = os.environ.get(CASE_FUNCTION_ENV)
    return load_case_function(spec) if spec else run_case_default


def outcome_of(run: dict) -> str:
    """'collapsed', 'stopped' (the section held the block) or 'passed' (held, block not stopped)."""
    if _true(run.get("collapsed")):
        return "collapsed"
    return "stopped" if _true(run.get("block_stopped")) else "passed"


def _true(v) -> bool:
    return str(v).strip().lower() in ("true", "1", "1.0")


@dataclass(frozen=True)
class Cell:
    row: int
    effect: str | None     # None: the baseline
    strength: float
    seed: int


def design_cells(n_rows: int, seeds=DEFAULT_SEEDS, strengths: dict | None = None,
                 effect_names=None) -> list[Cell]:
    strengths = strengths or DESIGN_STRENGTHS
    names = [n for n in (effect_names or fx.EFFECTS) if n in strengths]
    out = []
    for i in range(n_rows):
        for s in seeds:
            out.append(Cell(i, None, 0.0, int(s)))
            for n in names:
                for v in strengths[n]:
                    out.append(Cell(i, n, float(v), int(s)))
    return out


def cell_case(obs_row, cell: Cell, resolution: str, max_time_s: float = config.DEFAULT_MAX_TIME_S):
    from dataclasses import replace

    from embank_design.gap.resim import case_of

    effects = () if cell.effect is None else ((cell.effect, cell.strength),)
    return replace(case_of(obs_row, resolution, effects, max_time_s), seed=cell.seed)


@dataclass
class Plan:
    cells: list
    cases: list
    n_runs: int
    n_todo: int
    per_run_s: float
    per_run_source: str
    campaign: str
    resolution: str
    model: str
    seeds: tuple
    workers: int

    @property
    def estimate_s(self) -> float:
        return self.n_todo * self.per_run_s / max(self.workers, 1)

    def line(self) -> str:
        return (f"paired DEM design ({self.model}, resolution {self.resolution}, seeds "
                f"{','.join(map(str, self.seeds))}): {self.n_runs} runs, {self.n_runs - self.n_todo} already in "
                f"{self.campaign}, {self.n_todo} to run, about {self.estimate_s / 60:.0f} min on {self.workers} "
                f"worker(s) at {self.per_run_s:.0f} s a run ({self.per_run_source})")


def check_design_seeds(seeds) -> tuple[int, ...]:
    """The blind check's design seeds as a tuple: at least MIN_SEEDS distinct, none of the seeds its
    trials' observations run on (pool.OBSERVATION_SEEDS), so the noise is not underestimated.
    Raises ValueError naming them otherwise."""
    from embank_design.gap.pool import OBSERVATION_SEEDS  # noqa: PLC0415

    seeds = tuple(seeds)
    if len(set(seeds)) < MIN_SEEDS or set(seeds) & set(OBSERVATION_SEEDS):
        raise ValueError(f"design_seeds={','.join(map(str, seeds))!r}: at least {MIN_SEEDS} distinct seeds, "
                         f"none of the trials' {', '.join(map(str, OBSERVATION_SEEDS))}")
    return seeds


def plan_design(obs: pd.DataFrame, resolution: str = "campaign", seeds=DEFAULT_SEEDS, workers: int = 1,
                data_dir=None, model: str = "2d", strengths: dict | None = None,
                max_time_s: float = config.DEFAULT_MAX_TIME_S) -> Plan:
    """The design's cells and cases for the rows of `obs`, and how many are not yet run."""
    from embank_design.campaign.runners import model_hashes
    from embank_design.campaign.grid import PlannedCase
    from embank_design.campaign.rows import case_id
    from embank_design.campaign.store import ResultStore

    check_model(model)
    if len(set(seeds)) < MIN_SEEDS:
        raise SpecError(f"seeds={','.join(map(str, seeds))} gives {len(set(seeds))} packing seeds; "
                        f"the paired design needs at least {MIN_SEEDS}")
    cells = design_cells(len(obs), seeds, strengths)
    cases = [cell_case(obs.iloc[c.row], c, resolution, max_time_s) for c in cells]
    name = campaign_name(resolution, model)
    store = ResultStore(_csv(name, data_dir))
    planned = {}
    for c in cases:
        p = PlannedCase(case_id(c), c, "refine")
        planned.setdefault(p.spec_hash, p)
    done = store.done_hashes(model_hashes(planned.values()))
    todo = sum(h not in done for h in planned)
    times = [r.get("wall_time_s") for r in store.rows().values()]
    times = [float(t) for t in times if t is not None and np.isfinite(float(t))]
    if times:
        # the mean, not the median: the cells with a new construction (strain rate, particle scale)
        # cost 3-6x the others (campaign resolution: 106 and 64 s against 15-23 s), and the median
        # of the stored runs (19 s) put the campaign check's 180 missing runs at 58 min, not ~110
        per, src = statistics.fmean(times), f"mean of the {len(times)} runs in {name}"
    else:
        per, src = DEFAULT_RUN_S, "DESIGN §11's 2D impact time; no runs stored yet"
    return Plan(cells, cases, len(planned), todo, per, src, name, resolution, model, tuple(seeds), workers)


def runs_dir(data_dir=None):
    """data/gap/runs: the gap's own DEM runs (as gap.check.runs_dir, without importing the check)."""
    from embank_design.campaign import paths

    return paths.data_dir(data_dir) / "gap" / "runs"


def _csv(name: str, data_dir=None):
    return runs_dir(data_dir) / "campaigns" / f"{name}.csv"


def run_design(plan: Plan, workers: int = 1, scheduler: str | None = None, data_dir=None) -> list[dict]:
    """Run the plan's cases (those not stored yet) through the campaign runner; rows in order."""
    from embank_design.campaign.runners import make_case_runner

    run = make_case_runner(plan.campaign, workers=workers, scheduler=scheduler, data_dir=runs_dir(data_dir),
                           case_fn=case_function(plan.model))
    return run(plan.cases)


# ---- the design's runs → per-row responses ----------------------------------------------------
@dataclass
class PairedDesign:
    """Per-row responses of a run design (see the module docstring).

    base[k] (n,) : baseline mean log y; cells[name][k] (n_strengths, n) : mean log y per designed
    strength (sorted, 0 first); doses[name] (n_strengths, n); scatter[k] (n,) : pooled seed sd of
    log y; outcome_p[name] (n_strengths, n, 3); n_seeds[name] (n_strengths, n, 3 classes counts)."""

    obs: pd.DataFrame
    seeds: tuple
    resolution: str
    model: str
    campaign: str
    strengths: dict
    base: dict
    cells: dict
    doses: dict
    scatter: dict
    outcome_counts: dict
    response: dict            # RESPONSE column -> {name: (n_strengths, n) means}
    n_runs: int
    n_collapsed: int
    collapsed_displacements: list = field(default_factory=list)
    model_hashes: list = field(default_factory=list)
    base_response: dict = field(default_factory=dict)   # RESPONSE column -> (n,) baseline mean

    @property
    def n(self) -> int:
        return len(self.obs)

    @property
    def effects(self) -> tuple:
        return tuple(n for n in fx.EFFECTS if n in self.strengths)

    def fit_bounds(self, name: str) -> tuple[float, float]:
        s = self.strengths[name]
        return min(0.0, min(s)), max(0.0, max(s))

    def _x(self, rows) -> dict:
        o = self.obs.iloc[rows]
        return {"velocity_m_s": o["velocity_m_s"].to_numpy(float), "block_size_m": o["block_size_m"].to_numpy(float),
                "resolution": self.resolution}

    def delta(self, output: str, name: str, strengths, rows=None) -> np.ndarray:
        """Paired shift of log y by `name` at each strength (rows of the result) and row (columns)."""
        rows = np.arange(self.n) if rows is None else np.asarray(rows)
        st = np.atleast_1d(np.asarray(strengths, float))
        x = self._x(rows)
        d_grid = self.doses[name][:, rows]                  # (m, r), ascending in dose
        shift = self.cells[name][output][:, rows] - self.base[output][rows]
        out = np.empty((len(st), len(rows)))
        for j, s in enumerate(st):
            d = fx.dose(name, np.full(len(rows), s), x) if s != 0.0 else np.zeros(len(rows))
            out[j] = _interp_rows(d, d_grid, shift)
        return out

    def response_at(self, column: str, name: str, strength: float) -> np.ndarray:
        """Mean of a RESPONSE column (raw units) with `name` at `strength`, per row."""
        x = self._x(np.arange(self.n))
        d = fx.dose(name, np.full(self.n, strength), x) if strength != 0.0 else np.zeros(self.n)
        return _interp_rows(d, self.doses[name], self.response[column][name])

    def subset(self, rows) -> PairedDesign:
        """The design restricted to `rows` (a trial's draw from the pool), runs counted for them."""
        rows = np.asarray(rows)
        sl = lambda a: a[..., rows] if a.ndim == 1 else a[:, rows]  # noqa: E731
        return PairedDesign(
            self.obs.iloc[rows].reset_index(drop=True), self.seeds, self.resolution, self.model, self.campaign,
            self.strengths, {k: v[rows] for k, v in self.base.items()},
            {nm: {k: v[:, rows] for k, v in c.items()} for nm, c in self.cells.items()},
            {nm: v[:, rows] for nm, v in self.doses.items()}, {k: v[rows] for k, v in self.scatter.items()},
            {nm: (v[:, rows] if v.ndim == 3 else v) for nm, v in self.outcome_counts.items()},
            {k: {nm: sl(v) for nm, v in c.items()} for k, c in self.response.items()},
            self.n_runs // max(self.n, 1) * len(rows),
            sum(1 for c in self.collapsed_displacements if c["row"] in set(rows.tolist())),
            [dict(c, row=int(np.nonzero(rows == c["row"])[0][0])) for c in self.collapsed_displacements
             if c["row"] in set(rows.tolist())],
            self.model_hashes, {k: v[rows] for k, v in self.base_response.items()})

    def outcome_p(self, name: str | None, strengths, rows=None) -> np.ndarray:
        """P(outcome class) at each strength and row: (n_s, r, 3)."""
        rows = np.arange(self.n) if rows is None else np.asarray(rows)
        st = np.atleast_1d(np.asarray(strengths, float))
        if name is None:
            c = self.outcome_counts[None][0][rows]
            p = (c + 0.5) / (c.sum(axis=1, keepdims=True) + 1.5)
            return np.broadcast_to(p, (len(st),) + p.shape).copy()
        counts = self.outcome_counts[name][:, rows]          # (m, r, 3)
        p_grid = (counts + 0.5) / (counts.sum(axis=2, keepdims=True) + 1.5)
        x = self._x(rows)
        out = np.empty((len(st), len(rows), 3))
        for j, s in enumerate(st):
            d = fx.dose(name, np.full(len(rows), s), x) if s != 0.0 else np.zeros(len(rows))
            for c in range(3):
                out[j, :, c] = _interp_rows(d, self.doses[name][:, rows], p_grid[:, :, c], fill_nan=False)
        return out / out.sum(axis=2, keepdims=True)

    def noise(self, output: str) -> np.ndarray:
        """Seed scatter of a k-seed mean's prediction of one new run: sd * sqrt(1 + 1/k) (log)."""
        return self.noise_of(self.scatter[output])

    def noise_of(self, seed_sd):
        """The same for a given seed scatter `seed_sd` (log) on this design's k seeds."""
        return seed_sd * math.sqrt(1.0 + 1.0 / len(self.seeds))

    def to_dict(self) -> dict:
        return {"source": "paired DEM design", "model": self.model, "resolution": self.resolution,
                "campaign": self.campaign, "seeds": list(self.seeds), "strengths": {k: list(v) for k, v in
                                                                                   self.strengths.items()},
                "n_runs": self.n_runs, "n_collapsed_runs": self.n_collapsed,
                "runs_per_row": self.n_runs // max(self.n, 1),
                "seed_scatter_log": {k: _median(v) for k, v in self.scatter.items()},
                "model_hashes": self.model_hashes,
                "collapsed_displacements": self.collapsed_displacements[:20]}


def _median(v) -> float | None:
    v = np.asarray(v, float)
    v = v[np.isfinite(v)]
    return float(np.median(v)) if len(v) else None


def _interp_rows(d: np.ndarray, d_grid: np.ndarray, vals: np.ndarray, fill_nan: bool = True) -> np.ndarray:
    """Per column r: piecewise-linear interpolation of vals[:, r] over d_grid[:, r] at d[r], held at
    the ends; a NaN value (no run without collapse) propagates when fill_nan."""
    out = np.empty(len(d))
    for r in range(len(d)):
        g, v = d_grid[:, r], vals[:, r]
        if not fill_nan:
            out[r] = np.interp(d[r], g, v)
            continue
        if not np.all(np.isfinite(v)):
            # interpolate between the two bracketing points only; NaN if one of them is missing
            j = int(np.clip(np.searchsorted(g, d[r]), 1, len(g) - 1))
            lo, hi = v[j - 1], v[j]
            if d[r] <= g[0]:
                out[r] = v[0]
            elif d[r] >= g[-1]:
                out[r] = v[-1]
            elif np.isfinite(lo) and np.isfinite(hi):
                w = (d[r] - g[j - 1]) / (g[j] - g[j - 1])
                out[r] = lo + w * (hi - lo)
            else:
                out[r] = np.nan
            continue
        out[r] = np.interp(d[r], g, v)
    return out


def assemble(obs: pd.DataFrame, plan: Plan, rows: list[dict]) -> PairedDesign:
    """The per-row responses of `plan`'s runs (`rows` in the order of plan.cases)."""
    n = len(obs)
    seeds = plan.seeds
    names = sorted({c.effect for c in plan.cells if c.effect is not None}, key=list(fx.EFFECTS).index)
    strengths = {nm: tuple(sorted({c.strength for c in plan.cells if c.effect == nm})) for nm in names}
    by = {}
    for c, r in zip(plan.cells, rows):
        by[(c.row, c.effect, c.strength, c.seed)] = r
    outputs = [k for k in CONTINUOUS + RESPONSE if any(k in r for r in rows)]

    def logv(r, k):
        v = r.get(k)
        try:
            v = float(v)
        except (TypeError, ValueError):
            return np.nan
        if not np.isfinite(v):
            return np.nan
        if outcome_of(r) == "collapsed" and k in AFTER_COLLAPSE:
            return np.nan
        return float(transform(k, v)) if k in CONTINUOUS else v

    keys = [(None, 0.0)] + [(nm, s) for nm in names for s in strengths[nm]]
    mean = {k: {key: np.full(n, np.nan) for key in keys} for k in outputs}
    cell_var = {k: {} for k in outputs}
    counts = {key: np.zeros((n, 3)) for key in keys}
    collapsed = []
    n_coll = 0
    for i in range(n):
        for key in keys:
            runs = [by[(i, key[0], key[1], s)] for s in seeds]
            for r in runs:
                o = outcome_of(r)
                counts[key][i, OUTCOME_CLASSES.index(o)] += 1
                if o == "collapsed":
                    n_coll += 1
                    collapsed.append({"row": i, "test_id": str(obs["test_id"].iloc[i]), "effect": key[0],
                                      "strength": key[1], "seed": int(r.get("seed", -1)),
                                      "after_collapse": {k: _num(r.get(k)) for k in AFTER_COLLAPSE[:3]}})
            for k in outputs:
                v = np.array([logv(r, k) for r in runs])
                v = v[np.isfinite(v)]
                if len(v):
                    mean[k][key][i] = float(v.mean())
                if len(v) == len(seeds) and k in CONTINUOUS:   # cells with every seed standing
                    cell_var[k].setdefault(key, np.full(n, np.nan))[i] = float(np.var(v, ddof=1))
    base = {k: mean[k][(None, 0.0)] for k in outputs}
    x = {"velocity_m_s": obs["velocity_m_s"].to_numpy(float), "block_size_m": obs["block_size_m"].to_numpy(float),
         "resolution": plan.resolution}
    cells, doses, ocounts, response = {}, {}, {None: counts[(None, 0.0)][None]}, {}
    for nm in names:
        st = sorted(set(strengths[nm]) | {0.0})
        d = np.array([fx.dose(nm, np.full(n, s), x) if s != 0.0 else np.zeros(n) for s in st])
        order = np.argsort(d, axis=0)
        d_sorted = np.take_along_axis(d, order, axis=0)
        doses[nm] = d_sorted
        cells[nm] = {}
        for k in outputs:
            m = np.array([mean[k][(nm, s)] if s != 0.0 else mean[k][(None, 0.0)] for s in st])
            cells[nm][k] = np.take_along_axis(m, order, axis=0)
        c = np.array([counts[(nm, s)] if s != 0.0 else counts[(None, 0.0)] for s in st])   # (m, n, 3)
        ocounts[nm] = np.take_along_axis(c, order[:, :, None], axis=0)
    for k in outputs:
        if k not in CONTINUOUS:
            response[k] = {nm: cells[nm][k] for nm in names}
    scatter = {}
    for k in CONTINUOUS:
        if k not in outputs:
            continue
        sd = np.full(n, np.nan)
        for i in range(n):
            var = np.array([c[i] for c in cell_var[k].values() if np.isfinite(c[i])])
            if len(var):
                sd[i] = math.sqrt(float(np.median(var)) / CHI2_MEDIAN_RATIO[len(seeds) - 1]) if len(seeds) - 1 in \
                    CHI2_MEDIAN_RATIO else math.sqrt(float(np.mean(var)))
        scatter[k] = np.maximum(sd, MIN_SCATTER)
    hashes = sorted({str(r.get("model_hash")) for r in rows if r.get("model_hash")})
    return PairedDesign(obs, seeds, plan.resolution, plan.model, plan.campaign, strengths,
                        {k: base[k] for k in CONTINUOUS if k in outputs}, cells, doses, scatter, ocounts,
                        response, len(rows), n_coll, collapsed, hashes,
                        {k: mean[k][(None, 0.0)] for k in RESPONSE if k in outputs})


def _num(v) -> float | None:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None
