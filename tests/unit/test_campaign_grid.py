"""Campaign TOML expansion: the shipped default grid covers the design space, including the Meano
case and the six Table 2 cases; implausible velocities are skipped and listed; the grid syntax
(axes, subgrids, extras, defaults, geometries) expands as documented."""

import csv
import math
from pathlib import Path

import pytest

from embank_design import config
from embank_design.campaign.grid import GridError, expand, load_campaign

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO / "data" / "campaigns" / "default.toml"
TINY = REPO / "data" / "campaigns" / "tiny.toml"
REFERENCE = REPO / "data" / "reference" / "reference_tests.csv"   # the shipped copy


@pytest.fixture(scope="module")
def default():
    return load_campaign(DEFAULT)


def _find(campaign, mass_kg, energy_kJ=None, velocity_m_s=None, shape="cubic", h=3.0):
    """Planned cases matching a reference test on the default geometry, reinforced, 1st impact."""
    out = []
    for p in campaign.cases:
        c, b = p.case, p.case.block
        if (math.isclose(b.mass_kg, mass_kg) and b.shape == shape
                and math.isclose(c.impact_height_m, h)
                and c.embankment.geometry == config.GeometrySpec()
                and c.embankment.reinforced and c.impact_number == 1 and not c.effects
                and (energy_kJ is None or math.isclose(b.energy_J, energy_kJ * 1e3, rel_tol=1e-9))
                and (velocity_m_s is None or math.isclose(b.velocity_m_s, velocity_m_s))):
            out.append(p)
    return out


def test_default_contains_the_meano_case(default):
    assert _find(default, 5000, velocity_m_s=31.0), "Meano 5000 kg at 31 m/s missing"


# the six cases of the seed's Table 2 (energy and mass as printed)
TABLE2_PRINTED = [("PFC-T2-1", 8700.0, 1000.0, "cubic"), ("PFC-T2-2", 8700.0, 4000.0, "cubic"),
                  ("PFC-T2-3", 20000.0, 1000.0, "cubic"), ("PFC-T2-4", 20000.0, 3000.0, "cubic"),
                  ("PFC-T2-5", 20000.0, 9000.0, "cubic"), ("PFC-T2-6", 8700.0, 8000.0, "spherical")]


def _table2_rows():
    with open(REFERENCE, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["test_id"].startswith("PFC-T2-")]
    return [(r["test_id"], float(r["mass_kg"]), float(r["energy_kJ"]), r["shape"]) for r in rows]


def test_shipped_reference_rows_are_the_printed_table2():
    assert _table2_rows() == TABLE2_PRINTED


def test_default_contains_all_six_table2_cases(default):
    rows = _table2_rows()
    assert len(rows) == 6
    for test_id, mass, energy, shape in rows:
        assert _find(default, mass, energy_kJ=energy, shape=shape), f"{test_id} missing"


def test_default_covers_the_design_space_within_budget(default):
    cases = [p.case for p in default.cases]
    assert 40 <= len(cases) <= 120  # budget: well under an hour on 2 cores at 30-60 s a case
    energies = [c.block.energy_J / 1e3 for c in cases]
    masses = [c.block.mass_kg for c in cases]
    assert min(energies) <= 500 and max(energies) >= 9000
    assert min(masses) <= 2000 and max(masses) >= 20000
    assert {c.block.shape for c in cases} == {"cubic", "spherical"}
    assert len({round(c.sp_over_h, 3) for c in cases}) >= 4
    assert len({c.embankment.geometry for c in cases}) >= 2
    assert {c.embankment.reinforced for c in cases} == {True, False}
    assert len({c.seed for c in cases}) >= 2
    assert all(c.embankment.resolution == "campaign" for c in cases)
    ids = [p.case_id for p in default.cases]
    assert len(set(ids)) == len(ids)
    assert len({p.spec_hash for p in default.cases}) == len(ids)


def test_default_skips_exactly_the_implausible_velocities(default):
    assert all(5.0 <= p.case.block.velocity_m_s <= 45.0 for p in default.cases)
    assert default.skipped, "a 2000 kg block at 9000 kJ (95 m/s) must be listed as skipped"
    for s in default.skipped:
        assert "velocity" in s.reason and "outside [5, 45] m/s" in s.reason
    ids = {s.case_id for s in default.skipped}
    assert "cub-m2000-E9000-h3-meano-R-s0" in ids
    assert "cub-m20000-E9000-h3-meano-R-s0" not in ids  # 30 m/s: plausible, planned


def test_tiny_has_four_tiny_cases_and_one_skipped():
    c = load_campaign(TINY)
    assert len(c.cases) == 4 and len(c.skipped) == 1
    assert {p.case.embankment.resolution for p in c.cases} == {"tiny"}


def test_axes_multiply_blocks_add_and_duplicates_merge():
    spec = {
        "defaults": {"resolution": "tiny"},
        "grid": {"energy_kJ": [500, 1000, 2000], "mass_kg": [5000, 8700],
                 "shape": ["cubic", "spherical"]},
        "subgrid": [{"label": "low", "energy_kJ": [500, 1000], "mass_kg": 5000,
                     "impact_height_m": [2.0, 2.5]}],
        "extra": [{"mass_kg": 5000, "energy_kJ": 500},              # duplicate of a grid case
                  {"mass_kg": 5000, "velocity_m_s": 20.0, "seed": 3}],
    }
    c = expand(spec, "t")
    assert len(c.cases) == 3 * 2 * 2 + 2 * 2 + 1
    assert c.cases[0].source == "grid" and c.cases[-1].source.startswith("extra[1]")
    last = c.cases[-1].case
    assert last.seed == 3 and math.isclose(last.block.energy_J, 0.5 * 5000 * 20.0**2)
    assert c.cases[12].source == "subgrid[0] low"


def test_velocity_from_energy_and_mass_from_energy_and_velocity():
    c = expand({"extra": [{"mass_kg": 8700, "energy_kJ": 1000},
                          {"energy_kJ": 1000, "velocity_m_s": 10.0}]})
    assert math.isclose(c.cases[0].case.block.velocity_m_s, math.sqrt(2e6 / 8700))
    assert math.isclose(c.cases[1].case.block.mass_kg, 20000.0)


def test_named_and_crest_geometries_and_sp_over_h():
    spec = {"geometries": {"wide": {"height_m": 4.2, "crest_width_m": 3.0}},
            "grid": {"geometry": ["default", "wide"], "mass_kg": 5000, "energy_kJ": 1000}}
    c = expand(spec)
    g = c.cases[1].case.embankment.geometry
    assert math.isclose(g.crest_width_m, 3.0)
    assert c.cases[1].case_id == "cub-m5000-E1000-h3-wide-R-s0"
    assert c.cases[1].case.sp_over_h > c.cases[0].case.sp_over_h


def test_block_that_would_cut_the_base_is_skipped():
    c = expand({"extra": [{"mass_kg": 20000, "energy_kJ": 1000, "impact_height_m": 0.8}]})
    assert not c.cases and "cut the base" in c.skipped[0].reason


def test_effects_and_limits():
    spec = {"limits": {"velocity_m_s": [5.0, 60.0]},
            "grid": {"mass_kg": 5000, "energy_kJ": 6000,
                     "effects": [{}, {"strain_rate": 0.5}]}}
    c = expand(spec)
    assert [p.case.effects for p in c.cases] == [(), (("strain_rate", 0.5),)]
    assert c.cases[1].case_id.endswith("+strain_rate=0.5")


@pytest.mark.parametrize("spec, words", [
    ({"grid": {"mass_kg": 5000}}, "exactly two of"),
    ({"grid": {"mass_kg": 5000, "energy_kJ": 100, "velocity_m_s": 6.3}}, "exactly two of"),
    ({"grid": {"mass_kg": 5000, "energy_kJ": 1000, "colour": "red"}}, "unknown key"),
    ({"grids": {}}, "unknown top-level"),
    ({"grid": {"mass_kg": 5000, "energy_kJ": 1000, "geometry": "nope"}}, "geometry='nope'"),
    ({"grid": {"mass_kg": 5000, "energy_kJ": 1000, "impact_height_m": 9.0}}, "impact_height_m=9"),
    ({"grid": {"mass_kg": 5000, "energy_kJ": 1000, "shape": "conical"}}, "shape='conical'"),
    ({"limits": {"velocity_m_s": [45, 5]}}, "limits.velocity_m_s"),
])
def test_bad_specs_name_the_problem(spec, words):
    with pytest.raises(GridError, match=words.replace("(", r"\(")):
        expand(spec)


def test_default_grid_spans_the_design_basis(default):
    # #12 item 1: heights about 3, 4.2 and 5.5 m, three impact heights on each, the four
    # masses, both shapes, the unreinforced Meano section, two seeds at Meano and Table 2
    cases = [p.case for p in default.cases]
    heights = sorted({c.embankment.geometry.height_m for c in cases})
    assert heights == [3.0, 4.2, 5.5]
    for h in heights:
        assert len({c.impact_height_m for c in cases if c.embankment.geometry.height_m == h}) >= 3
    assert {c.block.mass_kg for c in cases} >= {2000.0, 5000.0, 8700.0, 20000.0}
    assert {c.block.shape for c in cases} == {"cubic", "spherical"}
    assert any(not c.embankment.reinforced and c.embankment.geometry == config.GeometrySpec() for c in cases)
    for mass, energy, shape in ((8700, 1000, "cubic"), (8700, 4000, "cubic"), (20000, 1000, "cubic"),
                                (20000, 3000, "cubic"), (20000, 9000, "cubic"), (8700, 8000, "spherical")):
        seeds = {p.case.seed for p in _find(default, mass, energy, shape=shape)}
        assert seeds == {0, 1}, (mass, energy, shape)
    assert {p.case.seed for p in _find(default, 5000, velocity_m_s=31.0)} == {0, 1}
    energies = sorted({round(c.block.energy_J / 1e3) for c in cases})
    assert energies[0] <= 300 and energies[-1] >= 9000
