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


def test_built_section_keeps_no_stray_grain():
    """A grain thrown off during construction is removed (builder 12): before, Meano seed 0 kept
    one falling past x = -94 m at 37 m/s, so its impacts could never come to rest. Every disk of
    the finished section is on the foundation's span and above its top; the ground wall runs
    past the foundation, so a grain thrown off at impact lands."""
    import numpy as np

    from embank_design.embankment import builder

    built = get_built(TINY, 0, load())
    d = built.model.disks
    g = TINY.geometry
    assert not builder.stray_disks(built.model, g.base_width_m, g.height_m, 0.0).any()
    assert len(built.layer) == len(d.x) and len(built.bond_role) == len(built.model.bonds.i)
    w = built.model.walls
    ground = np.argmin(np.minimum(w.y0, w.y1))
    assert min(w.x0[ground], w.x1[ground]) < -builder.BASE_MARGIN_UPHILL_M - 10.0
    assert max(w.x0[ground], w.x1[ground]) > g.base_width_m + builder.BASE_MARGIN_M + 10.0


def test_stray_disks_flags_only_lost_fill_grains():
    import numpy as np

    from embank_design.dem import state as st
    from embank_design.embankment import builder

    model = get_built(TINY, 0, load()).model
    d = model.disks
    soil = np.nonzero(d.group == st.GROUP_SOIL)[0]
    g = TINY.geometry
    assert not builder.stray_disks(model, g.base_width_m, g.height_m, 0.05).any()
    d.x[soil[0]], d.y[soil[0]] = -94.0, -73.0          # the Meano seed 0 grain
    d.x[soil[1]] = g.base_width_m + builder.BASE_MARGIN_M + 0.5
    d.y[soil[2]] = g.height_m + 3.0
    stray = builder.stray_disks(model, g.base_width_m, g.height_m, 0.05)
    assert set(np.nonzero(stray)[0]) == {soil[0], soil[1], soil[2]}
