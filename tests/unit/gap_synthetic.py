"""A synthetic effect campaign (analytic signatures + small noise) for fast gap tests."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from embank_design.gap import effects as fx

# per effect: (uphill, downhill) change of log output per unit dose, and its energy interaction
SIGNATURES = {
    "three_d_spreading": ((-0.8, -0.7), (0.0, 0.1)),
    "strain_rate": ((-0.9, -0.2), (0.3, 0.0)),
    "interface_friction": ((0.0, -0.9), (0.0, 0.2)),
    "soil_cohesion": ((-0.3, -0.3), (-0.3, -0.2)),
    "particle_scale": ((-0.2, -0.5), (0.0, 0.0)),
    "facing_stiffness": ((0.1, -0.6), (0.0, -0.3)),
    "prior_damage": ((1.2, 0.6), (0.0, 0.0)),
}
# change of log impact force per unit dose (a stiffer, rate-dependent fill raises the force; DESIGN §10)
FORCE_SIGNATURES = {"strain_rate": 1.0}
STRENGTHS = {"three_d_spreading": (1.0, 2.5), "strain_rate": (0.3, 1.0), "interface_friction": (-0.5, 0.8),
             "soil_cohesion": (-0.5, 2.0), "particle_scale": (0.2, 0.5), "facing_stiffness": (-0.6, 2.0),
             "prior_damage": (0.3, 0.7)}


def truth_log(energy_J, mass_kg, spherical, sp_over_h, velocity, size, effects: dict) -> tuple:
    le = np.log(energy_J / 1e6)
    lm = np.log(mass_kg / 5000.0)
    up = -0.5 + 0.5 * le + 0.1 * lm + 0.2 * spherical - 0.3 * (sp_over_h - 1.0)
    dn = -1.0 + 0.6 * le + 0.15 * lm - 0.1 * spherical - 0.4 * (sp_over_h - 1.0)
    x = {"velocity_m_s": velocity, "block_size_m": size, "energy_J": energy_J, "resolution": "campaign"}
    for n, s in effects.items():
        d = fx.dose(n, s, x)
        (a_up, a_dn), (b_up, b_dn) = SIGNATURES[n]
        up = up + d * (a_up + b_up * le)
        dn = dn + d * (a_dn + b_dn * le)
    return up, dn


def truth_force_log(energy_J, mass_kg, velocity, size, effects: dict):
    """log of the nominal block's peak force [kN]: ~ momentum over a duration, plus the effects."""
    lf = np.log(mass_kg * velocity / 0.05 / 1e3)
    x = {"velocity_m_s": velocity, "block_size_m": size, "energy_J": energy_J, "resolution": "campaign"}
    for n, s in effects.items():
        lf = lf + fx.dose(n, s, x) * FORCE_SIGNATURES.get(n, 0.0)
    return lf


def campaign_table(noise: float = 0.05, seed: int = 0, force: bool = False) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    conds = [(e, m, "cubic", 3.0) for e in (500, 1500, 4000) for m in (5000, 20000)]
    conds += [(2000, 8700, "spherical", 3.0), (2000, 8700, "cubic", 2.0)]
    rows = []

    def add(e, m, shape, h, effects, s):
        v = math.sqrt(2 * e * 1e3 / m)
        size = (m / 2650) ** (1 / 3) if shape == "cubic" else (6 * m / (math.pi * 2650)) ** (1 / 3)
        sp_h = {3.0: 0.818, 2.0: 1.65}[h]
        up, dn = truth_log(np.array([e * 1e3]), np.array([m]), np.array([shape == "spherical"], float),
                           np.array([sp_h]), np.array([v]), np.array([size]), effects)
        rows.append({"energy_kJ": e, "mass_kg": m, "velocity_m_s": v, "shape": shape, "block_size_m": size,
                     "impact_height_m": h, "sp_over_h": sp_h, "reinforced": True, "resolution": "campaign",
                     "seed": s, "effects": ";".join(f"{k}={x:g}" for k, x in effects.items()),
                     "uphill_penetration_m": float(np.exp(up[0] + rng.normal(0, noise))),
                     "downhill_displacement_m": float(np.exp(dn[0] + rng.normal(0, noise)))})
        if force:
            lf = truth_force_log(np.array([e * 1e3]), np.array([m]), np.array([v]), np.array([size]), effects)
            rows[-1]["impact_force_kN"] = float(np.exp(lf[0] + rng.normal(0, noise)))

    for c in conds:
        add(*c, {}, 0)
    for c in conds[:3]:
        add(*c, {}, 1)
    for n, ss in STRENGTHS.items():
        for s in ss:
            for c in conds:
                add(*c, {n: s}, 0)
    return pd.DataFrame(rows)


def observations(effects: dict, n: int = 20, scatter: float = 0.1, seed: int = 1, force: bool = False) -> pd.DataFrame:
    """Observation-schema rows at off-grid conditions in 3 series, planted `effects`."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        series = i % 3
        m = [6000.0, 12000.0, 18000.0][series]
        e = float(np.exp(rng.uniform(np.log(600), np.log(3800))))
        v = math.sqrt(2 * e * 1e3 / m)
        size = (m / 2650) ** (1 / 3)
        up, dn = truth_log(np.array([e * 1e3]), np.array([m]), np.zeros(1), np.array([0.818]), np.array([v]),
                           np.array([size]), effects)
        rows.append({"test_id": f"S{series}-{i}", "source": f"series {series}", "kind": "measured",
                     "energy_kJ": e, "mass_kg": m, "velocity_m_s": v, "shape": "cubic", "block_size_m": size,
                     "height_m": 4.2, "base_width_m": 5.0, "uphill_face_deg": 67, "downhill_face_deg": 67,
                     "impact_height_m": 3.0, "thickness_at_impact_m": "", "reinforced": "true", "impact_number": 1,
                     "uphill_penetration_m": float(np.exp(up[0] + rng.normal(0, scatter))),
                     "downhill_displacement_m": float(np.exp(dn[0] + rng.normal(0, scatter))),
                     "outcome": "stopped", "measurement_scatter": scatter})
        if force:
            lf = truth_force_log(np.array([e * 1e3]), np.array([m]), np.array([v]), np.array([size]), effects)
            rows[-1]["impact_force_kN"] = float(np.exp(lf[0] + rng.normal(0, scatter)))
    return pd.DataFrame(rows).astype(str)


def recount(summary: dict) -> dict:
    """A blind check's scores counted again from its per-trial records (`trials_detail`), by
    their DESIGN §10 definitions: top-1 over the single-effect trials (and over those the noise
    lets one detect, shift > DETECTABLE_SHIFT noise), false positives over the no-effect trials,
    wrong commits (an effect named that is not in the truth) over all trials."""
    from embank_design.gap.check import DETECTABLE_SHIFT

    trials = summary["trials_detail"]
    single = [r for r in trials if r["kind"] == "one"]
    none = [r for r in trials if r["kind"] == "none"]
    det = [r for r in single if r["max_shift_over_noise"] > DETECTABLE_SHIFT]

    def hit(r):
        return r["best_effect"] == next(iter(r["truth"]))

    def mean(flags):
        return sum(flags) / len(flags) if flags else None

    confusion = {}
    for r in single:
        row = confusion.setdefault(next(iter(r["truth"])), {})
        row[r["best_effect"] or "none"] = row.get(r["best_effect"] or "none", 0) + 1
    return {"top1_single": mean([hit(r) for r in single]), "top1_detectable": mean([hit(r) for r in det]),
            "n_detectable": len(det),
            "false_positive_rate": mean([r["best_effect"] is not None for r in none]),
            "wrong_commit_rate": mean([r["best_effect"] is not None and (r["kind"] in ("none", "outside")
                                                                         or r["best_effect"] not in r["truth"])
                                       for r in trials]),
            "confusion": confusion}


def nonzero(confusion: dict) -> dict:
    """A confusion matrix without its zero cells."""
    return {t: {p: n for p, n in row.items() if n} for t, row in confusion.items() if any(row.values())}


# ---- a synthetic DEM for the paired design (issue 26): a case function for the campaign runner ----
SEED_SD = 0.1            # seed scatter of log y of the synthetic model
COLLAPSE_DAMAGE = 0.6    # prior damage above this collapses the synthetic section


def paired_case(case) -> dict:
    """The §6 outputs of `case` from the analytic signatures, with a seed scatter drawn from the
    case's seed and conditions (so the same case gives the same numbers), and a collapse (with
    metres of 'penetration' after it) when prior damage exceeds COLLAPSE_DAMAGE."""
    from embank_design.impact.schema import OUTPUT_KEYS

    blk = case.block
    eff = dict(case.effects)
    outside = eff.pop("foundation_compliance", 0.0)   # the blind check's out-of-library truth
    e, m, v = blk.energy_J, blk.mass_kg, blk.velocity_m_s
    up, dn = truth_log(np.array([e]), np.array([m]), np.array([blk.shape == "spherical"], float),
                       np.array([case.sp_over_h]), np.array([v]), np.array([blk.size_m]), eff)
    lf = truth_force_log(np.array([e]), np.array([m]), np.array([v]), np.array([blk.size_m]), eff)
    # out of library: the downhill face moves more and the footprint less, the force unchanged (no
    # library signature has that sign pattern at the force)
    up, dn = up - 0.6 * outside, dn + 0.9 * outside
    tag = sum(ord(ch) * (i + 1) for i, ch in enumerate(repr(sorted(case.effects)))) % 100003
    rng = np.random.default_rng([case.seed, int(e) % 100003, int(m) % 1009, tag])
    noise = rng.normal(0.0, SEED_SD, 4)
    collapsed = eff.get("prior_damage", 0.0) > COLLAPSE_DAMAGE
    out = {k: 0.0 for k in OUTPUT_KEYS}
    out.update({"uphill_penetration_m": float(np.exp(up[0] + noise[0])) * (8.0 if collapsed else 1.0),
                "uphill_penetration_peak_m": float(np.exp(up[0] + noise[0])) * 0.8,
                "downhill_displacement_m": float(np.exp(dn[0] + noise[1])) * (8.0 if collapsed else 1.0),
                "downhill_displacement_height_m": 1.5, "crest_settlement_m": 0.05 * (60.0 if collapsed else 1.0),
                "broken_bonds_geogrid": 3, "broken_bonds_facing": 1, "ruptured_layers": 3 if collapsed else 0,
                "block_stopped": not collapsed, "settled": True, "ended_by": "rupture" if collapsed else "rest",
                "collapsed": collapsed, "impact_force_kN": float(np.exp(lf[0] + noise[2])),
                "impact_duration_s": float(0.05 * np.exp(-0.5 * (lf[0] - np.log(m * v / 0.05 / 1e3)) + noise[3])),
                "max_impact_force_N_per_m": 1e6, "model": "synthetic"})
    for k in ("energy_friction", "energy_damping", "energy_bond_breakage", "energy_side_shear", "energy_elastic"):
        out[k] = 0.25 * e
    return out


CALL_LOG_ENV = "EMBANK_TEST_CALL_LOG"      # a file each call of slow_paired_case appends its spec hash to
SLEEP_ENV = "EMBANK_TEST_CASE_SLEEP"       # seconds each call of slow_paired_case waits


def slow_paired_case(case) -> dict:
    """paired_case, taking $EMBANK_TEST_CASE_SLEEP seconds and logging each call's spec hash to
    $EMBANK_TEST_CALL_LOG: a stand-in for a DEM run slow enough to be killed in the middle of a
    design, that tells which cases a resumed run ran again."""
    import os
    import time

    from embank_design.config import spec_hash

    time.sleep(float(os.environ.get(SLEEP_ENV, "0.02")))
    log = os.environ.get(CALL_LOG_ENV)
    if log:
        with open(log, "a") as f:
            f.write(spec_hash(case) + "\n")
    return paired_case(case)
