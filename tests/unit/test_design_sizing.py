"""Sizing (DESIGN §8, issue 6) against a SYNTHETIC design basis built by `fit` from known laws."""

import json

import pytest

from embank_design.config import SpecError
from embank_design.design.basis import BasisMissing, load_laws
from embank_design.design.checks import CHECK_NAMES
from embank_design.design.fit import build_laws
from embank_design.design.sizing import SizingInput, size_embankment
from embank_design.design.synthetic import synthetic_campaign

KEYS_12 = {"energy_kJ", "design_energy_kJ", "mass_kg", "velocity_m_s", "shape", "geometry", "predicted",
           "critical_energy_kJ", "checks", "extrapolation", "alternatives"}
GEOMETRY_KEYS = {"height_m", "crest_width_m", "base_width_m", "uphill_face_deg", "downhill_face_deg",
                 "impact_height_m", "thickness_at_impact_m", "sp_over_h"}


@pytest.fixture(scope="module")
def laws():
    return build_laws(synthetic_campaign(seed=5, repeats=2, impact_heights=(1.2, 1.8, 2.4, 3.0)),
                      "synthetic", "test")


def test_result_has_every_section12_key_and_every_check(laws):
    r = size_embankment(SizingInput(3000e3), laws)
    assert KEYS_12 <= set(r)
    assert GEOMETRY_KEYS <= set(r["geometry"])
    assert {"uphill_penetration_m", "uphill_penetration_upper_m", "downhill_displacement_m",
            "downhill_displacement_upper_m"} <= set(r["predicted"])
    assert [c["name"] for c in r["checks"]] == list(CHECK_NAMES)
    for c in r["checks"]:
        assert {"name", "value", "limit", "utilisation", "passed"} <= set(c)
        assert c["utilisation"] == pytest.approx(c["value"] / c["limit"])
    assert r["feasible"] and all(c["passed"] for c in r["checks"])
    assert 2 <= len(r["alternatives"]) <= 3
    for a in r["alternatives"]:
        assert GEOMETRY_KEYS <= set(a)
    json.dumps(r)  # JSON-ready


def test_recommended_section_passes_and_is_the_smallest_passing(laws):
    r = size_embankment(SizingInput(2000e3, mass_kg=8700.0, impact_height_m=2.4), laws)
    g = r["geometry"]
    assert g["height_m"] >= r["height_required_m"]
    pen = next(c for c in r["checks"] if c["name"] == "uphill_penetration")
    assert pen["limit"] == pytest.approx(0.5 * g["thickness_at_impact_m"])
    for a in r["alternatives"]:
        if a["passed"]:
            assert a["area_m2"] >= r["area_m2"] - 1e-9


@pytest.mark.parametrize("options", [{}, {"mass_kg": 8700.0}, {"velocity_m_s": 20.0},
                                     {"impact_height_m": 3.0, "shape": "cubic"}])
def test_higher_energy_never_gives_a_smaller_section(laws, options):
    areas, thick = [], []
    for e_kJ in (300, 600, 1000, 1500, 2000, 2500, 3000, 3500, 4000):
        r = size_embankment(SizingInput(e_kJ * 1e3, **options), laws)
        areas.append(r["area_m2"])
        thick.append(r["geometry"]["thickness_at_impact_m"])
    assert all(b >= a - 1e-9 for a, b in zip(areas, areas[1:])), areas
    assert areas[-1] > areas[0]


def test_inside_the_grid_is_not_flagged_and_beyond_it_is(laws):
    inside = size_embankment(SizingInput(1000e3, mass_kg=8700.0, impact_height_m=2.4), laws)
    assert inside["extrapolation"] is False and inside["extrapolation_reasons"] == []
    with pytest.raises(SpecError, match="largest characteristic energy covered"):
        size_embankment(SizingInput(20000e3, mass_kg=20000.0, impact_height_m=2.4), laws)
    light = size_embankment(SizingInput(1000e3, mass_kg=1000.0, impact_height_m=2.4), laws)
    assert any("design mass" in s for s in light["extrapolation_reasons"])


def test_unknown_mass_sizes_for_every_basis_block_and_names_the_governing_one(laws):
    r = size_embankment(SizingInput(3000e3), laws)
    assert any("every block of the design basis" in a for a in r["assumptions"])
    assert any("2.0 m" in a for a in r["assumptions"])           # default impact height stated
    assert r["geometry"]["impact_height_m"] == 2.0
    assert len(r["envelope"]) >= 2 and r["governing_block"] in {e["label"] for e in r["envelope"]}
    assert all(e["passed"] for e in r["envelope"])


def test_independent_estimates_are_reported_with_the_more_conservative_named(laws):
    r = size_embankment(SizingInput(3000e3, mass_kg=8700.0), laws)
    ind = r["independent"]
    assert ind["kar_penetration_m"] > 0 and ind["braking_distance_m"] > 0
    larger = "Kar (1978)" if ind["kar_penetration_m"] >= ind["braking_distance_m"] else "braking distance"
    assert ind["more_conservative_independent"] == larger


@pytest.mark.parametrize("kwargs, name", [
    ({"energy_J": 0.0}, "energy_kJ"),
    ({"energy_J": -5e5}, "energy_kJ"),
    ({"energy_J": 3e6, "mass_kg": 5000.0, "velocity_m_s": 20.0}, "velocity_m_s"),
    ({"energy_J": 3e6, "impact_height_m": 16.0}, "impact_height_m"),
    ({"energy_J": 3e6, "velocity_m_s": 1.0}, "mass_kg"),
    ({"energy_J": 3e6, "shape": "spherical"}, "shape"),
])
def test_impossible_inputs_raise_spec_error_naming_the_parameter(laws, kwargs, name):
    with pytest.raises(SpecError, match=name):
        size_embankment(SizingInput(**kwargs), laws)


def test_impact_height_above_any_buildable_embankment(laws):
    # 14.4 m + freeboard (block radius 0.97 m for the 20 t block) > 15 m
    with pytest.raises(SpecError, match=r"impact_height_m=14.4 m is outside the valid range"):
        size_embankment(SizingInput(3000e3, impact_height_m=14.4), laws)


def test_missing_basis_is_a_clear_error(tmp_path):
    with pytest.raises(BasisMissing, match="embank-design fit"):
        load_laws(tmp_path / "laws.json")


def test_a_given_section_is_checked_not_searched(laws):
    from embank_design.config import GeometrySpec

    sec = GeometrySpec(height_m=4.2, base_width_m=5.0, uphill_face_deg=67.0, downhill_face_deg=67.0, n_layers=7)
    r = size_embankment(SizingInput(2250e3, mass_kg=5000.0, impact_height_m=3.0, section=sec), laws)
    assert r["mode"] == "check"
    assert r["geometry"]["base_width_m"] == pytest.approx(5.0) and r["geometry"]["height_m"] == pytest.approx(4.2)
    assert r["feasible"] == all(c["passed"] for c in r["checks"])
    thin = GeometrySpec(height_m=4.2, base_width_m=4.2, uphill_face_deg=67.0, downhill_face_deg=67.0, n_layers=7)
    t = size_embankment(SizingInput(2250e3, mass_kg=5000.0, impact_height_m=3.0, section=thin), laws)
    assert t["predicted"]["downhill_displacement_m"] >= r["predicted"]["downhill_displacement_m"]


def test_critical_energy_respects_the_campaigns_own_runs_of_the_same_block_and_section(laws):
    """Where the campaign ran this block on this section, its bracket bounds E_crit: the pooled
    model (fitted across masses and geometries) may not put E_crit below energies that held."""
    from embank_design.design.sizing import _critical_energy, _family

    fam, entry, crit = _family(laws, "cubic", True)
    assert crit["brackets"]
    for b in crit["brackets"]:
        e, lo, how = _critical_energy(crit, entry, b["mass_kg"], b["sp_over_h"])
        if b["status"] == "bracketed":
            assert e == pytest.approx(b["estimate_kJ"]) and lo == pytest.approx(b["lo_kJ"]) and "own runs" in how
        elif b["status"] == "no_collapse":
            assert lo >= b["lo_kJ"] - 1e-9
        elif b["status"] == "all_collapsed":
            assert e <= b["hi_kJ"] + 1e-9
    far = _critical_energy(crit, entry, 12345.0, 1.0)   # no group of this mass: the pooled model
    assert far[2] == "pooled model of bracketed groups"


def test_a_family_whose_every_run_collapsed_is_refused_with_why(laws):
    """The basis ran unreinforced sections and none held: the refusal says that (not "not in
    the design basis"), with the lowest energy that collapsed."""
    import copy

    from embank_design.design.basis import BasisInsufficient
    from embank_design.design.sizing import _family

    broken = copy.deepcopy(laws)
    broken["pooled"].pop("cubic/unreinforced", None)
    broken["critical"]["brackets"].append({"mass_kg": 5000.0, "shape": "cubic", "sp_over_h": 0.82,
                                           "reinforced": False, "status": "all_collapsed", "lo_kJ": None,
                                           "hi_kJ": 62.5})
    with pytest.raises(BasisInsufficient, match=r"every cubic/unreinforced run .* down to 62.5 kJ.*slumps"):
        _family(broken, "cubic", False)
    with pytest.raises(SpecError, match="not in the design basis"):   # never ran: not in the basis
        _family(broken, "spherical", False)
