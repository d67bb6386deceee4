"""The diagnosis uses every signature column present and says which carried the decision (#13 item 2)."""

from embank_design.gap.diagnose import diagnose
from embank_design.gap.observations import normalise
from embank_design.gap.surrogate import fit_surrogate
from tests.unit import gap_synthetic as syn


def _run(obs_force: bool, planted: dict):
    sur = fit_surrogate(syn.campaign_table(force=True), "synthetic")
    obs = normalise(syn.observations(planted, n=24, force=obs_force))
    return sur, diagnose(obs, sur)


def test_force_column_is_used_only_when_observed():
    sur, with_force = _run(True, {"strain_rate": 0.8})
    assert "impact_force_kN" in sur.coef
    assert with_force["columns_used"] == ["uphill_penetration_m", "downhill_displacement_m", "impact_force_kN"]
    _, without = _run(False, {"strain_rate": 0.8})
    assert without["columns_used"] == ["uphill_penetration_m", "downhill_displacement_m"]


def test_force_carries_a_rate_effect():
    # strain rate raises the force (+1 per dose) and moves the displacements too: with the force
    # observed it is identified, and the force column carries a real share of the held-out gain
    _, r = _run(True, {"strain_rate": 0.8})
    assert r["best_effect"] == "strain_rate"
    assert "impact_force_kN" in r["decisive_columns"]
    shares = {k: g["share"] for k, g in r["column_gains"].items()}
    # the force carries the largest share of the held-out gain (measured 0.58, penetration 0.38,
    # downhill 0.03): a rate effect is seen in the force first
    assert max(shares, key=shares.get) == "impact_force_kN"
    assert shares["impact_force_kN"] > 0.5


def test_the_surrogates_own_cross_validated_error_is_reported_beside_its_noise():
    from embank_design.gap.surrogate import cross_validated_error

    cv = cross_validated_error(syn.campaign_table(), "synthetic", k=5)
    for o in ("uphill_penetration_m", "downhill_displacement_m"):
        assert cv[o]["n"] > 10 and cv[o]["cv_rms_log"] is not None
        # the synthetic campaign is the surrogate's own form plus noise: held-out error near it
        assert 0.5 * cv[o]["noise_log"] < cv[o]["cv_rms_log"] < 3.0 * cv[o]["noise_log"]
