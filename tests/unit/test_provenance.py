"""`model_hash` changes with every ingredient of the model and with nothing else: the material
set's physical fields (not its name or source), the slice model and its effective parameter, the
case's resolution preset, the solver and builder versions, the kernel sources."""

import dataclasses
import shutil

import pytest

from embank_design import config
from embank_design.dem import kernel_cache
from embank_design.embankment import resolution
from embank_design.embankment.materials import SEED_TABLE1, MaterialSet
from embank_design.impact import provenance
from embank_design.impact.provenance import effective_slice_parameter, model_hash

CASE = config.CaseSpec()


def test_stable_and_short():
    h = model_hash(CASE, SEED_TABLE1)
    assert h == model_hash(config.CaseSpec(), MaterialSet()) and len(h) == 12
    # block, impact point, seed, effects are the case (spec_hash), not the model
    other = dataclasses.replace(CASE, seed=3, impact_height_m=2.0,
                                block=config.BlockSpec(mass_kg=8700.0))
    assert model_hash(other, SEED_TABLE1) == h


def test_labels_do_not_count():
    assert model_hash(CASE, SEED_TABLE1.with_(name="x", source="y")) == model_hash(CASE, SEED_TABLE1)


@pytest.mark.parametrize("field", [f.name for f in dataclasses.fields(MaterialSet)
                                   if f.name not in provenance.LABEL_FIELDS and not f.name.startswith("slice_")])
def test_every_physical_field_counts(field):
    v = getattr(SEED_TABLE1, field)
    changed = SEED_TABLE1.with_(**{field: (v * 1.1 if v else 0.5)})
    assert model_hash(CASE, changed) != model_hash(CASE, SEED_TABLE1)


def test_the_sets_slice_parameter_counts_only_for_its_own_slice_model():
    """The set's slice fields are hashed as the case's effective parameter: a B case sees
    slice_kappa, not slice_psi; a case naming the set's value is the same model."""
    base = model_hash(CASE, SEED_TABLE1)
    assert model_hash(CASE, SEED_TABLE1.with_(slice_kappa=20.0)) != base
    assert model_hash(CASE, SEED_TABLE1.with_(slice_psi=2.0)) == base
    assert model_hash(CASE, SEED_TABLE1.with_(slice_kappa=20.0)) == \
        model_hash(dataclasses.replace(CASE, slice_parameter=20.0), SEED_TABLE1)
    c = dataclasses.replace(CASE, slice_model="C")
    assert model_hash(c, SEED_TABLE1.with_(slice_psi=2.0)) != model_hash(c, SEED_TABLE1)


def test_slice_model_and_parameter_count():
    base = model_hash(CASE, SEED_TABLE1)
    assert model_hash(dataclasses.replace(CASE, slice_model="C"), SEED_TABLE1) != base
    assert model_hash(dataclasses.replace(CASE, slice_parameter=8.0), SEED_TABLE1) != base
    # None means the calibrated value (the prior when none): the same model as giving it
    prior = config.SLICE_MODELS["B"][2]
    assert model_hash(dataclasses.replace(CASE, slice_parameter=prior), SEED_TABLE1) == base


def test_effective_slice_parameter_prefers_case_then_calibration_then_prior():
    assert effective_slice_parameter(CASE, SEED_TABLE1) == config.SLICE_MODELS["B"][2]
    c = dataclasses.replace(CASE, slice_model="C")
    assert effective_slice_parameter(c, SEED_TABLE1) == config.SLICE_MODELS["C"][2]

    @dataclasses.dataclass(frozen=True)
    class Calibrated(MaterialSet):   # the set as it is with calibrated slice fields
        slice_kappa: float | None = 7.0
        slice_psi: float | None = None

    cal = Calibrated()
    assert effective_slice_parameter(CASE, cal) == 7.0
    assert effective_slice_parameter(c, cal) == config.SLICE_MODELS["C"][2]
    assert effective_slice_parameter(dataclasses.replace(CASE, slice_parameter=3.0), cal) == 3.0
    assert model_hash(CASE, cal) != model_hash(CASE, Calibrated(slice_kappa=None))


def test_resolution_preset_values_count(monkeypatch):
    base = model_hash(CASE, SEED_TABLE1)
    tiny = dataclasses.replace(CASE, embankment=config.EmbankmentSpec(resolution="tiny"))
    assert model_hash(tiny, SEED_TABLE1) != base
    p = resolution.PRESETS["campaign"]
    monkeypatch.setitem(resolution.PRESETS, "campaign", dataclasses.replace(p, settle_time_s=1.0))
    assert model_hash(CASE, SEED_TABLE1) != base


@pytest.mark.parametrize("name", ["SOLVER_VERSION", "BUILDER_VERSION"])
def test_versions_count(monkeypatch, name):
    base = model_hash(CASE, SEED_TABLE1)
    monkeypatch.setattr(provenance, name, "changed")
    assert model_hash(CASE, SEED_TABLE1) != base


def test_kernel_sources_count(monkeypatch, tmp_path):
    base = model_hash(CASE, SEED_TABLE1)
    copy = tmp_path / "kernels"
    shutil.copytree(kernel_cache.KERNELS_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert kernel_cache.kernel_source_hash(copy) == kernel_cache.current_kernel_hash()
    with open(copy / "step.py", "a") as f:
        f.write("\n# a comment is a change too\n")
    edited = kernel_cache.kernel_source_hash(copy)
    assert edited != kernel_cache.current_kernel_hash()
    monkeypatch.setattr(provenance, "numbers_hash", lambda: edited)
    assert model_hash(CASE, SEED_TABLE1) != base
