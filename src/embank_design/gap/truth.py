"""The blind check's hidden truth: draws what reality is, and produces pseudo-observations.

The diagnosis (gap/diagnose.py) never imports this module (a test asserts it). Each trial's truth
is one of: no effect; one library effect at a random strength; two library effects; or an effect
outside the library, implemented here only:

    foundation_compliance (strength s in [0, 2]): a compliant, smoother subgrade. The base wall's
    normal and shear stiffness are divided by 10^s and the fill–base friction by (1 + s), so the
    embankment can sink into and slide on its foundation (the library assumes a rigid, rough base).

Pseudo-observations come from fresh simulator runs at off-grid, realistic test conditions (10–30
impacts in 2–4 test series on the effect campaign's geometry, each series its own block, shape,
impact height and embankment seed),
with measurement scatter 10–30 % and a few outliers. Simulator: the DEM itself (`dem`, through the
campaign runner with `run_truth_case`) or, for the short form, a bootstrap replicate of the
surrogate (`surrogate`: refitted on resampled campaign rows, plus its seed scatter), so the truth is
not the diagnosis's own surrogate.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from embank_design import config
from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec
from embank_design.gap import effects as fx

OUTSIDE = "foundation_compliance"
OUTSIDE_RANGE = (0.5, 2.0)
KINDS = ("one", "none", "one", "outside", "one", "two")  # trial k draws KINDS[k % 6]
# strengths the truth draws (magnitudes inside the effect campaign's coverage, signs both ways
# where the library allows)
TRUTH_RANGES = {
    "three_d_spreading": [(-0.5, -0.3), (0.5, 2.0)],
    "strain_rate": [(0.3, 1.2)],
    "interface_friction": [(-0.7, -0.4), (0.4, 1.0)],
    "soil_cohesion": [(-0.6, -0.4), (1.0, 2.5)],
    "particle_scale": [(0.2, 0.6)],
    "facing_stiffness": [(-0.7, -0.4), (1.0, 2.5)],
    "prior_damage": [(0.3, 0.8)],
}
NOMINAL_SCATTER = 0.2                # what the analyst states; the true scatter is drawn


# ---- the out-of-library effect in the DEM (for `dem` trials) -------------------------------------
def _soften_foundation(built, mats, s: float) -> None:
    from embank_design.dem.materials import Material

    model = built.model
    k = mats.wall_kn_N_m / 10.0**s
    model.add_material(Material("wall", k, k, mats.soil_mu / (1.0 + s), mats.beta_n, mats.beta_n))
    model._forces_valid = False


def run_truth_case(case: CaseSpec) -> dict:
    """Campaign case function: `case.effects` may hold OUTSIDE; the library effects go to the
    runner's hooks as usual. Top-level so it pickles to campaign workers."""
    import embank_design.gap.effects as lib
    from embank_design.impact.runner import run_case

    strengths = dict(case.effects)
    s_out = strengths.pop(OUTSIDE, 0.0)
    lib_fx = tuple(strengths.items()) or (("prior_damage", 0.0),)  # non-empty: the hooks run
    inner = replace(case, effects=lib_fx)
    if s_out <= 0.0:
        return run_case(inner)
    original = lib.apply_to_model

    def patched(c, mats, built):
        original(c, mats, built)
        _soften_foundation(built, mats, s_out)

    lib.apply_to_model = patched
    try:
        return run_case(inner)
    finally:
        lib.apply_to_model = original


# ---- drawing the truth and the test conditions ---------------------------------------------------
def _strength(rng: np.random.Generator, name: str) -> float:
    lo, hi = TRUTH_RANGES[name][rng.integers(len(TRUTH_RANGES[name]))]
    return float(rng.uniform(lo, hi))


def draw_truth(rng: np.random.Generator, kind: str, available: tuple[str, ...]) -> dict:
    """{'kind', 'effects': {name: strength}} (OUTSIDE among the names for kind 'outside')."""
    names = [n for n in fx.EFFECTS if n in available]
    if kind == "none":
        return {"kind": kind, "effects": {}}
    if kind == "one":
        n = names[rng.integers(len(names))]
        return {"kind": kind, "effects": {n: _strength(rng, n)}}
    if kind == "two":
        a, b = rng.choice(len(names), 2, replace=False)
        return {"kind": kind, "effects": {names[a]: _strength(rng, names[a]), names[b]: _strength(rng, names[b])}}
    if kind == "outside":
        return {"kind": kind, "effects": {OUTSIDE: float(rng.uniform(*OUTSIDE_RANGE))}}
    raise ValueError(f"kind={kind!r} is not one of none, one, two, outside")


IMPACTS = (10, 30)       # impacts per trial, inclusive range


def draw_conditions(rng: np.random.Generator, ranges: dict, resolution: str,
                    impacts: tuple[int, int] = IMPACTS) -> tuple[list[CaseSpec], np.ndarray]:
    """`impacts` (inclusive range; 10–30) impacts in 2–4 series at off-grid conditions inside the
    campaign's ranges (its geometry; energy, mass and impact height drawn uniformly,
    log-uniformly for energy and mass)."""
    n = int(rng.integers(impacts[0], impacts[1] + 1))
    n_series = min(int(rng.integers(2, 5)), n)
    series = np.sort(rng.integers(0, n_series, n))
    series[:n_series] = np.arange(n_series)  # every series has a test
    geom = GeometrySpec(**ranges["geometry"])
    h_lo, h_hi = ranges["impact_height_m"]
    le, lm = ranges["ln_energy"], ranges["ln_mass"]
    spec = {}
    for k in range(n_series):
        spec[k] = {"mass": float(math.exp(rng.uniform(*lm))),
                   "shape": "spherical" if ranges["spherical"] and rng.random() < 0.3 else "cubic",
                   "h": float(rng.uniform(h_lo, h_hi)), "seed": int(rng.integers(0, 2))}
    cases = []
    for i in range(n):
        p = spec[int(series[i])]
        for _ in range(50):
            e = float(math.exp(rng.uniform(*le)))
            v = math.sqrt(2.0 * e / p["mass"])
            if 5.0 <= v <= 45.0:
                break
        else:
            v = float(np.clip(v, 5.0, 45.0))
        cases.append(CaseSpec(embankment=EmbankmentSpec(geometry=geom, resolution=resolution),
                              block=BlockSpec(mass_kg=p["mass"], velocity_m_s=v, shape=p["shape"]),
                              impact_height_m=p["h"], seed=p["seed"], max_time_s=ranges.get("max_time_s", config.DEFAULT_MAX_TIME_S)))
    return cases, series


def observation_frame(cases: list[CaseSpec], series: np.ndarray, up: np.ndarray, down: np.ndarray,
                      trial: int) -> pd.DataFrame:
    """Pseudo-observations in the observation schema (what the diagnosis sees, nothing more)."""
    rows = []
    for i, c in enumerate(cases):
        g = c.embankment.geometry
        rows.append({"test_id": f"T{trial}-{i:02d}", "source": f"series-{trial}-{int(series[i])}",
                     "kind": "measured", "energy_kJ": c.block.energy_J / 1e3, "mass_kg": c.block.mass_kg,
                     "velocity_m_s": c.block.velocity_m_s, "shape": c.block.shape, "block_size_m": c.block.size_m,
                     "height_m": g.height_m, "base_width_m": g.base_width_m, "uphill_face_deg": g.uphill_face_deg,
                     "downhill_face_deg": g.downhill_face_deg, "n_layers": g.n_layers, "impact_height_m": c.impact_height_m,
                     "thickness_at_impact_m": g.thickness_at(c.impact_height_m), "reinforced": "true",
                     "impact_number": 1, "uphill_penetration_m": float(up[i]),
                     "downhill_displacement_m": float(down[i]), "outcome": "",
                     "measurement_scatter": NOMINAL_SCATTER})
    return pd.DataFrame(rows).astype(str)


def add_scatter(rng: np.random.Generator, values: np.ndarray, scatter: float, n_outliers: int) -> np.ndarray:
    """Multiplicative measurement scatter (lognormal, 1-sigma `scatter`) and gross outliers."""
    v = values * np.exp(rng.normal(0.0, math.log1p(scatter), len(values)))
    if n_outliers:
        idx = rng.choice(len(v), min(n_outliers, len(v)), replace=False)
        v[idx] *= np.exp(rng.choice([-1.0, 1.0], len(idx)) * rng.uniform(0.7, 1.2, len(idx)))
    return v


# ---- simulators of reality ---------------------------------------------------------------------
def outside_dose(strength, x) -> np.ndarray:
    return np.log1p(np.asarray(strength, float)) + 0.0 * np.asarray(x["energy_J"], float)


def truth_surrogate(tables: list[pd.DataFrame], rng: np.random.Generator, campaign: str):
    """A bootstrap replicate of the surrogate, fitted with the out-of-library rows as well."""
    from embank_design.gap.surrogate import fit_surrogate

    table = pd.concat(tables, ignore_index=True)
    return fit_surrogate(table, campaign + "+truth", rng=rng, extra_doses={OUTSIDE: outside_dose})


def simulate_surrogate(sur, cases: list[CaseSpec], effects: dict, rng: np.random.Generator) -> tuple:
    from embank_design.gap.observations import normalise
    from embank_design.gap.surrogate import conditions, inverse

    frame = observation_frame(cases, np.zeros(len(cases), int), np.ones(len(cases)), np.ones(len(cases)), 0)
    x = conditions(normalise(frame))
    present = {n: s for n, s in effects.items() if n in sur.effects}
    out = []
    for k in ("uphill_penetration_m", "downhill_displacement_m"):
        sd = sur.seed_sigma.get(k) or sur.sigma[k]
        out.append(inverse(k, sur.predict(k, x, present) + rng.normal(0.0, sd, len(cases))))
    return out[0], out[1], {n: s for n, s in effects.items() if n not in sur.effects}


def simulate_dem(cases: list[CaseSpec], effects: dict, workers: int, campaign: str, data_dir=None) -> tuple:
    from embank_design.campaign.runners import make_case_runner

    run = make_case_runner(campaign, workers=workers, data_dir=data_dir, case_fn=run_truth_case)
    with_fx = [replace(c, effects=tuple(effects.items())) for c in cases]
    rows = run(with_fx)
    return (np.array([r["uphill_penetration_m"] for r in rows], float),
            np.array([r["downhill_displacement_m"] for r in rows], float), {})


# ---- pseudo-observations on the paired design's pool (issue 26) -----------------------------------
OBSERVED_COLUMNS = ("uphill_penetration_m", "downhill_displacement_m", "impact_force_kN", "impact_duration_s",
                    "crest_settlement_m")
OUTLIER_COLUMNS = ("uphill_penetration_m", "downhill_displacement_m")


def pool_truth_cases(pool_obs: pd.DataFrame, rows, seeds, effects: dict, resolution: str) -> list[CaseSpec]:
    """The truth's fresh runs: pool rows `rows` on packing seeds `seeds` (none of the design's),
    with the truth's effects (OUTSIDE among them for kind 'outside', run by run_truth_case)."""
    from embank_design.gap.resim import case_of

    return [replace(case_of(pool_obs.iloc[int(i)], resolution, tuple(sorted(effects.items()))), seed=int(s))
            for i, s in zip(rows, seeds)]


def pool_observation_frame(pool_obs: pd.DataFrame, rows, runs: list[dict], trial: int, scatter: float,
                           n_outliers: int, rng: np.random.Generator) -> pd.DataFrame:
    """What the diagnosis sees of a trial on the pool: the rows' conditions, the outputs of the
    fresh runs with measurement scatter (and `n_outliers` gross errors in the displacements), the
    outcome; a collapsed run's displacements are reported as measured after the collapse."""
    from embank_design.gap.paired import outcome_of

    vals = {k: np.array([float(r[k]) if r.get(k) is not None else np.nan for r in runs]) for k in OBSERVED_COLUMNS}
    for k in OBSERVED_COLUMNS:
        vals[k] = add_scatter(rng, vals[k], scatter, n_outliers if k in OUTLIER_COLUMNS else 0)
    out = []
    for j, (i, r) in enumerate(zip(rows, runs)):
        p = pool_obs.iloc[int(i)]
        o = outcome_of(r)
        row = {"test_id": f"T{trial}-{j:02d}", "source": str(p["source"]), "kind": "measured",
               "energy_kJ": float(p["energy_J"]) / 1e3, "mass_kg": float(p["mass_kg"]),
               "velocity_m_s": float(p["velocity_m_s"]), "shape": str(p["shape"]),
               "block_size_m": float(p["block_size_m"]), "height_m": float(p["height_m"]),
               "base_width_m": float(p["base_width_m"]), "uphill_face_deg": float(p["uphill_face_deg"]),
               "downhill_face_deg": float(p["downhill_face_deg"]), "n_layers": int(p["n_layers"]),
               "impact_height_m": float(p["impact_height_m"]), "thickness_at_impact_m": float(p["sp_m"]),
               "reinforced": "true", "impact_number": 1, "outcome": o,
               "notes": "displacements measured after the collapse" if o == "collapsed" else "",
               "measurement_scatter": NOMINAL_SCATTER}
        for k in OBSERVED_COLUMNS:
            v = vals[k][j]
            row[k] = repr(float(v)) if np.isfinite(v) and v > 0 else ""
        out.append(row)
    return pd.DataFrame(out).astype(str)
