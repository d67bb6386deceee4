"""The paired DEM design and its diagnosis (issue 26), on the synthetic simulator of gap_synthetic
(analytic signatures, seed scatter SEED_SD, a collapse above COLLAPSE_DAMAGE): the responses come
out of the runs as the module says, outcomes are data, out-of-library sets are flagged, "where"
is the set's own, and the 3D model is refused with a clear error."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from embank_design.campaign.rows import case_row
from embank_design.config import SpecError
from embank_design.gap import truth
from embank_design.gap.observations import normalise
from embank_design.gap.paired import (DESIGN_STRENGTHS, OUTCOME_CLASSES, assemble, check_model, design_cells,
                                      plan_design)
from embank_design.gap.paired_diagnose import PairedData, diagnose_paired
from embank_design.gap.pool import pool_frame
from embank_design.gap.resim import case_of
from tests.unit import gap_synthetic as syn

GEOMETRY = {"height_m": 4.2, "base_width_m": 5.0, "uphill_face_deg": 67.0, "downhill_face_deg": 67.0, "n_layers": 7}


@pytest.fixture(scope="module")
def pool():
    return normalise(pool_frame(GEOMETRY))


@pytest.fixture(scope="module")
def design(pool, tmp_path_factory):
    """The pool's design, its rows made in this process by the synthetic case function."""
    plan = plan_design(pool, "campaign", data_dir=tmp_path_factory.mktemp("data"))
    rows = [case_row(c, syn.paired_case(c)) for c in plan.cases]
    return plan, rows, assemble(pool, plan, rows)


def observations(pool, effects: dict, scatter: float = 0.1, seed0: int = 7, n_out: int = 0) -> pd.DataFrame:
    """Fresh synthetic runs (seeds the design does not use) at the pool's conditions."""
    runs = [syn.paired_case(replace(case_of(pool.iloc[i], "campaign", tuple(effects.items())), seed=seed0 + i))
            for i in range(len(pool))]
    return truth.pool_observation_frame(pool, range(len(pool)), runs, 0, scatter, n_out, np.random.default_rng(1))


def test_the_design_is_baseline_and_two_strengths_per_effect_on_k_seeds(pool, design):
    plan, rows, d = design
    assert plan.n_runs == len(pool) * 3 * (1 + 2 * len(DESIGN_STRENGTHS)) == 270
    cells = design_cells(1, (0, 1, 2))
    assert sum(c.effect is None for c in cells) == 3 and len(cells) == 45
    # every effect cell is paired with the baseline on the same seed and conditions
    for c, case in zip(plan.cells[:45], plan.cases[:45]):
        assert case.seed == c.seed and case.block == plan.cases[0].block
    with pytest.raises(SpecError, match="seeds=0,1"):
        plan_design(pool, "campaign", seeds=(0, 1))


def test_responses_are_the_runs_means_shifts_and_scatter(pool, design):
    plan, rows, d = design
    k = "uphill_penetration_m"
    by = {(c.row, c.effect, c.strength, c.seed): r for c, r in zip(plan.cells, rows)}
    base0 = np.mean([np.log(by[(0, None, 0.0, s)][k]) for s in (0, 1, 2)])
    assert d.base[k][0] == pytest.approx(base0, rel=1e-12)
    # the paired shift at a designed strength is the mean over seeds of (effect - baseline)
    s1 = DESIGN_STRENGTHS["strain_rate"][1]
    shift = np.mean([np.log(by[(0, "strain_rate", s1, s)][k]) for s in (0, 1, 2)]) - base0
    assert d.delta(k, "strain_rate", [s1])[0, 0] == pytest.approx(shift, rel=1e-9)
    assert d.delta(k, "strain_rate", [0.0])[0, 0] == 0.0
    # between the strengths: between the two designed shifts (interpolated in the dose)
    s0 = DESIGN_STRENGTHS["strain_rate"][0]
    mid = d.delta(k, "strain_rate", [0.5 * (s0 + s1)])[0, 0]
    lo, hi = sorted((d.delta(k, "strain_rate", [s0])[0, 0], shift))
    assert lo <= mid <= hi
    # the seed scatter: the pooled within-cell sd, near the synthetic model's
    assert np.median(d.scatter[k]) == pytest.approx(syn.SEED_SD, rel=0.35)


def test_collapsed_runs_are_outcomes_not_displacements(pool, design):
    plan, rows, d = design
    top = DESIGN_STRENGTHS["prior_damage"][1]          # above COLLAPSE_DAMAGE: every seed collapses
    assert top > syn.COLLAPSE_DAMAGE
    i = d.doses["prior_damage"][:, 0].argmax()
    assert np.isnan(d.cells["prior_damage"]["uphill_penetration_m"][i]).all()   # after collapse: not a mean
    assert (d.outcome_counts["prior_damage"][i][:, OUTCOME_CLASSES.index("collapsed")] == 3).all()
    assert d.n_collapsed == len(pool) * 3 and d.collapsed_displacements[0]["after_collapse"]["uphill_penetration_m"] > 1
    p = d.outcome_p("prior_damage", [top])[0]
    assert (p[:, 1] > 0.7).all() and (d.outcome_p(None, [0.0])[0][:, 1] < 0.2).all()


def test_strain_rate_is_named_and_a_null_set_is_none(pool, design):
    _, _, d = design
    obs = normalise(observations(pool, {"strain_rate": 1.0}))
    d.obs = obs
    r = diagnose_paired(obs, d)
    assert r["best_effect"] == "strain_rate" and r["verdict"] == "identified", r["effects"][:3]
    assert 0.7 <= r["effects"][0]["strength"] <= 1.2
    assert r["shrink"]["ratio"] < 0.6
    assert r["noise_source"] == "paired seed scatter" and r["design"]["n_runs"] == 270
    assert {e["output"] for e in r["noise_per_row"]} >= {"uphill_penetration_m", "impact_force_kN"}
    null = normalise(observations(pool, {}))
    d.obs = null
    r0 = diagnose_paired(null, d)
    assert r0["verdict"] == "none" and r0["best_effect"] is None and not r0["unexplained"]


def test_a_collapsed_test_enters_through_its_outcome(pool, design):
    _, _, d = design
    frame = observations(pool, {"prior_damage": 0.7})
    obs = normalise(frame)
    assert (obs["outcome"] == "collapsed").all()
    d.obs = obs
    r = diagnose_paired(obs, d)
    assert r["best_effect"] == "prior_damage"
    assert len(r["after_collapse"]) == 3 * len(obs)   # penetration, downhill, crest settlement
    # the numbers after the collapse do not enter: ten times larger, the same losses
    big = frame.copy()
    for k in ("uphill_penetration_m", "downhill_displacement_m"):
        big[k] = (big[k].astype(float) * 3).map(repr)
    a, b = PairedData(obs, d), PairedData(normalise(big), d)
    assert np.array_equal(a.loss0, b.loss0) and np.array_equal(a.loss["prior_damage"], b.loss["prior_damage"])
    # and the outcome is always used: the same displacements reported as held change the loss
    held = frame.copy()
    held["outcome"] = "stopped"
    assert not np.array_equal(PairedData(normalise(held), d).loss0, a.loss0)


def test_a_gap_no_effect_fits_is_unexplained(pool, design):
    _, _, d = design
    frame = observations(pool, {})
    # out of library: the force three times larger and the contact three times shorter with the
    # displacements unchanged (a stiffer block?); no library effect has that signature
    frame["impact_force_kN"] = (frame["impact_force_kN"].astype(float) * 3.0).map(repr)
    frame["impact_duration_s"] = (frame["impact_duration_s"].astype(float) / 3.0).map(repr)
    obs = normalise(frame)
    d.obs = obs
    r = diagnose_paired(obs, d)
    assert r["unexplained"] is True
    assert r["verdict"] in ("none", "unexplained") or r["fit"]["beyond_noise"]


def test_where_comes_from_the_set_and_its_runs(pool, design):
    _, _, d = design
    texts = []
    for fx in ({"strain_rate": 1.0}, {"facing_stiffness": -0.6}):
        obs = normalise(observations(pool, fx))
        d.obs = obs
        r = diagnose_paired(obs, d)
        loc = [w for w in r["where"] if w["regime"] in ("location", "effect")]
        assert loc and all(w["source"] == "paired DEM design" for w in loc)
        texts.append(" | ".join(w["text"] for w in loc))
    assert texts[0] != texts[1]
    assert "impact_force_kN" in texts[0] and "downhill_displacement_m" in texts[1]


def test_the_3d_model_is_refused_clearly():
    with pytest.raises(SpecError, match="model=3d"):
        check_model("3d")
    with pytest.raises(SpecError, match="model='4d' is not one of 2d, 3d"):
        check_model("4d")


def test_an_effect_beats_the_baseline_on_its_heldout_likelihood_ratio(pool, design):
    """The paired rule (paired_diagnose's docstring). An effect beats the baseline when three things
    hold: its held-out likelihood ratio 2·sum_i(L_i(0) − L_i(s_fold)) is over LR_MIN, its held-out
    skill is over MIN_SKILL, and its evidence on all rows is over LR_MIN. There is no row-paired
    SE test. This is checked on a 5-row draw over the pool's two sources, as in the blind check,
    where an effect moves the rows unequally."""
    from embank_design.gap.diagnose import LR_MIN, MIN_SKILL

    _, _, d = design
    rows = np.array([0, 1, 2, 3, 5])
    obs = normalise(observations(pool, {"strain_rate": 0.4}, scatter=0.3)).iloc[rows].reset_index(drop=True)
    sub = d.subset(rows)
    sub.obs = obs
    r = diagnose_paired(obs, sub)
    for e in r["effects"]:
        # the held-out ratio is 2·n times the mean held-out gain (same losses, summed over rows)
        assert e["heldout_likelihood_ratio"] == pytest.approx(2.0 * len(rows) * e["gain_vs_baseline"], rel=1e-9)
        assert e["beats_baseline"] == (e["heldout_likelihood_ratio"] > LR_MIN and e["score"] > MIN_SKILL
                                       and e["likelihood_ratio"] > LR_MIN)
    assert r["best_effect"] == "strain_rate"


def test_the_shrink_ceiling_is_the_truth_through_the_design(pool, design):
    """gap.check.oracle_shrink_ratio: the truth at its true strength through the design's
    dose-response. On the synthetic simulator the design's shift is the truth's own (up to the
    3-seed mean's error), so a strong strain-rate set shrinks well under it; a null truth or one
    outside the library has no ceiling."""
    from embank_design.gap.check import oracle_shrink_ratio

    _, _, d = design
    obs = normalise(observations(pool, {"strain_rate": 1.0}, scatter=0.05))
    d.obs = obs
    ratio = oracle_shrink_ratio(PairedData(obs, d), {"strain_rate": 1.0})
    # strain rate 1.0 moves the force and duration by several noise widths (the synthetic signature);
    # what is left is the seed and measurement scatter of the other outputs, well under the gap
    assert ratio is not None and ratio < 0.6
    r = diagnose_paired(obs, d)
    assert r["shrink"]["ratio"] >= ratio - 0.1   # a fitted strength does not beat the truth by more than noise
    assert oracle_shrink_ratio(PairedData(obs, d), {}) is None
    assert oracle_shrink_ratio(PairedData(obs, d), {"foundation_compliance": 1.5}) is None
    assert oracle_shrink_ratio(PairedData(obs, d), {"strain_rate": 1.0, "soil_cohesion": 1.0}) is None


def test_the_noise_ceiling_falls_as_the_shift_grows(pool, design):
    """gap.check.noise_shrink_ceiling: sqrt(σ² / (σ² + shift²)) over the trial's (row, output)
    pairs, lower for a stronger truth; the same Nones as the design ceiling."""
    from embank_design.gap.check import noise_shrink_ceiling

    _, _, d = design
    ratios = []
    for s in (0.5, 1.0):
        obs = normalise(observations(pool, {"strain_rate": s}, scatter=0.05))
        d.obs = obs
        ratios.append(noise_shrink_ceiling(PairedData(obs, d), {"strain_rate": s}))
    assert 0.0 < ratios[1] < ratios[0] < 1.0
    # at 1.0 the force and duration move by several sigma (the synthetic signature): the ceiling
    # leaves well under the gap, though the outputs it does not move keep their noise
    assert ratios[1] < 0.6
    # a smaller seed scatter (the measurement scatter kept) lowers the ceiling's ratio
    assert noise_shrink_ceiling(PairedData(obs, d), {"strain_rate": 1.0}, seed_sd=0.5 * syn.SEED_SD) < ratios[1]
    assert noise_shrink_ceiling(PairedData(obs, d), {}) is None
    assert noise_shrink_ceiling(PairedData(obs, d), {"foundation_compliance": 1.5}) is None
