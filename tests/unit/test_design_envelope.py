"""Issue 25 items 1, 2 and 4 on the SHIPPED design basis (the numbers the issue reproduced):
the default design block is the governing one, E_crit's lower bound is flagged, the height is
explained and sections that cannot be built are flagged."""

import pytest

from embank_design.design.basis import load_laws
from embank_design.design.sizing import MIN_BUILDABLE_CREST_M, SizingInput, layered_section, size_embankment

BASIS_MASSES_KG = (5000.0, 8700.0, 20000.0)   # the cubic blocks that reach 3000 kJ at a speed the basis ran


@pytest.fixture(scope="module")
def laws():
    return load_laws()


def test_without_a_mass_the_section_holds_every_basis_block(laws):
    r = size_embankment(SizingInput(3000e3), laws)
    section = layered_section(r["geometry"]["height_m"], r["geometry"]["base_width_m"],
                              r["geometry"]["uphill_face_deg"], r["geometry"]["downhill_face_deg"])
    for m in BASIS_MASSES_KG:   # before issue 25 the 20 t default gave a section that fails the 5 t block
        one = size_embankment(SizingInput(3000e3, mass_kg=m / 1.02, shape="cubic", section=section), laws)
        assert one["passed"], (m, [(c["name"], round(c["utilisation"], 2)) for c in one["checks"]])
    alone = size_embankment(SizingInput(3000e3, mass_kg=5000.0, shape="cubic"), laws)
    assert r["area_m2"] >= alone["area_m2"] - 1e-9
    assert r["governing_block"].startswith("4.9 t cubic")
    assert {round(e["design_mass_kg"]) for e in r["envelope"]} == {round(m) for m in BASIS_MASSES_KG}


def test_the_2t_block_beyond_the_basis_speeds_and_single_section_shapes_are_said_not_hidden(laws):
    r = size_embankment(SizingInput(3000e3), laws)
    text = " ".join(r["assumptions"])
    assert "2 t cubic block would arrive at" in text and "--mass 1961" in text
    assert "spherical blocks are left out of the envelope" in text


def test_the_critical_energy_lower_bound_below_E_d_is_flagged(laws):
    r = size_embankment(SizingInput(3000e3, mass_kg=20000.0 / 1.02, shape="cubic"), laws)
    crit = next(c for c in r["checks"] if c["name"] == "critical_energy")
    assert crit["lower_95_kJ"] == pytest.approx(r["critical_energy_lower_kJ"])
    assert r["design_energy_kJ"] > crit["lower_95_kJ"]   # 3852 kJ against 2253 kJ
    assert crit["passed"] and crit["attention"] is True
    assert r["attention"] and "lower 95% bound" in r["attention"][0]
    low = size_embankment(SizingInput(500e3, mass_kg=20000.0 / 1.02, shape="cubic"), laws)
    low_crit = next(c for c in low["checks"] if c["name"] == "critical_energy")
    assert low_crit["attention"] is (low["design_energy_kJ"] > low_crit["lower_95_kJ"])


def test_the_height_is_explained(laws):
    r = size_embankment(SizingInput(3000e3), laws)
    reason = r["height_reason"]
    assert "impact height 2 m" in reason and "freeboard" in reason and "layers of 0.6 m" in reason
    assert f"{r['height_required_m']:.2f} m" in reason


def test_a_section_with_a_crest_too_narrow_to_build_is_flagged(laws):
    # the spherical family's laws pass nothing, and its least-utilised section has a 0.5 m crest
    r = size_embankment(SizingInput(3000e3, mass_kg=8700.0, shape="spherical"), laws)
    assert r["geometry"]["crest_width_m"] < MIN_BUILDABLE_CREST_M
    assert r["buildable"] is False and any("cannot be built" in w for w in r["warnings"])
    for a in r["alternatives"]:
        assert a["buildable"] is (a["crest_width_m"] >= MIN_BUILDABLE_CREST_M - 1e-9)
        assert (a["not_buildable_reason"] is None) is a["buildable"]
