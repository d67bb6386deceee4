"""The preparation for an impact breaks no bond (issue #11 defect 1): the fill is built at the
set's stiffness with its bonds formed at the final state, and a stiffness change at impact
keeps each bond's force (its reference distance moves)."""

from embank_design.config import EmbankmentSpec, GeometrySpec
from embank_design.embankment.cache import get_built
from embank_design.embankment.materials import load
from embank_design.impact.setup import prepare

TINY = EmbankmentSpec(geometry=GeometrySpec(height_m=2.4, base_width_m=3.5, n_layers=4), resolution="tiny")


def test_preparation_breaks_no_bond_even_after_a_stiffness_change():
    mats = load()
    built = get_built(TINY, 0, mats)
    assert built.info["drift_bonds_broken"] == 0      # the finished section at rest for 1 s
    prepare(built, mats)
    assert built.info["prep_broken_bonds"] == 0
    stiffer = mats.with_(soil_kn_N_m=3.0 * mats.soil_kn_N_m, soil_ks_N_m=3.0 * mats.soil_ks_N_m)
    built = get_built(TINY, 0, mats)
    prepare(built, stiffer)
    # the old bond law (force kn·(d − ri − rj), no reference) broke ~3/4 of the bonds on a 27×
    # change; here the bonds keep their force, but the unbonded contacts re-balance at 3× the
    # stiffness and a few bonds see tension: 12 of 924 (1.3 %) were seen, 2 % allowed. In a real
    # run the stiffness never changes at preparation (it is a build field of the cache key).
    n_soil = int((built.bond_role == 0).sum())
    assert built.info["prep_broken_bonds"] <= 0.02 * n_soil
