"""The effect library: every DESIGN §10 effect registered with ranges and a reference; the case
hooks map strengths onto the model as documented, and never change the construction's cache key."""

import math

import pytest

from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, SpecError
from embank_design.embankment.cache import build_key
from embank_design.embankment.materials import MaterialSet
from embank_design.gap import effects as fx

NAMES = ("three_d_spreading", "strain_rate", "interface_friction", "soil_cohesion", "particle_scale",
         "facing_stiffness", "prior_damage")


def case(*effects):
    return CaseSpec(embankment=EmbankmentSpec(resolution="tiny"), block=BlockSpec(5000.0, 30.0), effects=effects)


def test_registry_is_complete():
    assert set(fx.EFFECTS) == set(NAMES)
    for e in fx.EFFECTS.values():
        lo, hi = e.strength_range
        assert lo <= 0.0 <= hi and lo <= e.prior_range[0] <= e.prior_range[1] <= hi
        assert e.reference and e.mapping


def test_three_d_spreading_changes_the_calibrated_activated_length_of_model_b():
    from embank_design.impact.provenance import effective_slice_parameter
    from embank_design.impact.slice import slice_block

    m0 = MaterialSet().with_(slice_kappa=20.0)
    c0 = case()
    c, m = fx.apply_to_case(case(("three_d_spreading", 1.0)), m0)
    assert effective_slice_parameter(c, m) == pytest.approx(40.0)       # beyond B's [2, 20]: allowed
    assert c.block == c0.block
    assert slice_block(c, m).mass_per_m_kg == pytest.approx(0.5 * slice_block(c0, m0).mass_per_m_kg)
    c, m = fx.apply_to_case(case(("three_d_spreading", -0.5)), m0)
    assert effective_slice_parameter(c, m) == pytest.approx(10.0)
    given = CaseSpec(embankment=EmbankmentSpec(resolution="tiny"), block=BlockSpec(5000.0, 30.0),
                     slice_parameter=8.0, effects=(("three_d_spreading", 0.5),))
    c, m = fx.apply_to_case(given, m0)                                 # the case's own kappa
    assert effective_slice_parameter(c, m) == pytest.approx(12.0)


def test_three_d_spreading_divides_the_mass_per_metre_of_models_c_and_d():
    c = CaseSpec(embankment=EmbankmentSpec(resolution="tiny"), block=BlockSpec(5000.0, 30.0), slice_model="C",
                 effects=(("three_d_spreading", 1.5),))
    out, _ = fx.apply_to_case(c, MaterialSet())
    assert out.block.mass_kg == pytest.approx(5000.0 / 2.5)
    assert out.block.size_m == pytest.approx(BlockSpec(5000.0, 30.0).size_m)
    assert out.block.velocity_m_s == 30.0


def test_stiffness_and_strength_effects():
    m0 = MaterialSet()
    _, m = fx.apply_to_case(case(("strain_rate", 1.0)), m0)
    assert m.soil_kn_N_m == pytest.approx(m0.soil_kn_N_m * (1 + math.log10(31.0)))
    # cohesion acts at impact (fill_at_impact, put on the prepared section by apply_to_model)
    c, m = fx.apply_to_case(case(("soil_cohesion", 1.0)), m0)
    assert m.bond_strength_scale == m0.bond_strength_scale
    assert fx.fill_at_impact(c, m).bond_strength_scale == pytest.approx(2.0 * m0.bond_strength_scale)
    assert fx.fill_at_impact(case(("strain_rate", 1.0)), m0) is None
    _, m = fx.apply_to_case(case(("particle_scale", 1.0)), m0)
    assert m.soil_kn_N_m == pytest.approx(m0.soil_kn_N_m * fx.mean_radius_m("tiny") / fx.R_REAL_FILL_M)


# Effects on the fill's stiffness change fields the construction reads (the fill is built at its
# own stiffness): since impact.runner builds with the effect's material set, they need their own
# construction. Cohesion does not (issue 26): its bond strength is set on the prepared section.
REBUILDS = {"strain_rate", "particle_scale"}


def test_no_other_effect_forces_a_new_construction():
    m0 = MaterialSet()
    c0 = case()
    for n in NAMES:
        s = 0.5 * fx.EFFECTS[n].strength_range[1]
        c, m = fx.apply_to_case(case((n, s)), m0)
        same = build_key(c.embankment, c.seed, m) == build_key(c0.embankment, c0.seed, m0)
        assert same == (n not in REBUILDS), n


def test_bad_effects_are_refused():
    with pytest.raises(SpecError, match="not one of"):
        fx.apply_to_case(case(("moon_phase", 1.0)), MaterialSet())
    with pytest.raises(SpecError, match="outside the valid range"):
        fx.apply_to_case(case(("prior_damage", 2.0)), MaterialSet())


def test_doses_are_zero_when_off():
    x = {"velocity_m_s": [10.0], "block_size_m": [1.2], "energy_J": [1e6], "resolution": "tiny"}
    for n in NAMES:
        assert fx.dose(n, 0.0, x) == pytest.approx(0.0), n
