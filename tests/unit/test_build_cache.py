"""The build cache is keyed on exactly what the construction reads: every MaterialSet field is
classified (build or impact-set), a change of an impact-set field reuses the build, a change of a
build field does not."""

import dataclasses

import pytest

from embank_design.config import EmbankmentSpec
from embank_design.embankment import cache
from embank_design.embankment.cache import (BUILD_FIELDS, IMPACT_FIELDS, LABEL_FIELDS, build_key,
                                            is_build_field)
from embank_design.embankment.materials import SEED_TABLE1, MaterialSet

SPEC = EmbankmentSpec(resolution="tiny")
FIELDS = [f.name for f in dataclasses.fields(MaterialSet)]


def _changed(name):
    v = getattr(SEED_TABLE1, name)
    return SEED_TABLE1.with_(**{name: "other" if isinstance(v, str) else
                                (v * 1.1 + 0.1 if v is not None else 1.0)})


def test_every_field_is_classified_once():
    """A new MaterialSet field must be put in BUILD_FIELDS or IMPACT_FIELDS (embankment/cache.py):
    read embankment/builder.py to see whether the construction uses it."""
    unclassified = [f for f in FIELDS if f not in BUILD_FIELDS | IMPACT_FIELDS | LABEL_FIELDS]
    assert not unclassified, f"classify in embankment/cache.py: {unclassified}"
    assert not BUILD_FIELDS & IMPACT_FIELDS and not (BUILD_FIELDS | IMPACT_FIELDS) & LABEL_FIELDS
    assert not (BUILD_FIELDS | IMPACT_FIELDS | LABEL_FIELDS) - set(FIELDS), "stale names"


@pytest.mark.parametrize("name", sorted(BUILD_FIELDS))
def test_a_build_field_change_rebuilds(name):
    assert build_key(SPEC, 0, _changed(name)) != build_key(SPEC, 0, SEED_TABLE1)


@pytest.mark.parametrize("name", sorted(IMPACT_FIELDS | LABEL_FIELDS))
def test_an_impact_set_field_change_reuses_the_build(name):
    assert build_key(SPEC, 0, _changed(name)) == build_key(SPEC, 0, SEED_TABLE1)


def test_block_friction_reuses_and_fill_stiffness_rebuilds():
    base = build_key(SPEC, 0, SEED_TABLE1)
    assert build_key(SPEC, 0, SEED_TABLE1.with_(block_mu=0.3)) == base
    assert build_key(SPEC, 0, SEED_TABLE1.with_(soil_kn_N_m=2e7)) != base
    assert build_key(SPEC, 1, SEED_TABLE1) != base
    assert build_key(EmbankmentSpec(resolution="tiny", reinforced=False), 0, SEED_TABLE1) != base


def test_unknown_fields_rule():
    assert not is_build_field("slice_lambda") and not is_build_field("side_shear_stiffness_Pa")
    assert is_build_field("soil_something_new")  # unclassified: a rebuild, never a stale build


def test_kernel_and_solver_changes_rebuild(monkeypatch):
    base = build_key(SPEC, 0, SEED_TABLE1)
    monkeypatch.setattr(cache, "numbers_hash", lambda: "edited")
    assert build_key(SPEC, 0, SEED_TABLE1) != base
    monkeypatch.undo()
    monkeypatch.setattr(cache, "SOLVER_VERSION", "x")
    assert build_key(SPEC, 0, SEED_TABLE1) != base
