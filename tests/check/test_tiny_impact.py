"""A tiny embankment: stable at rest, a sane impact, reinforced vs unreinforced, determinism."""

import numpy as np
import pytest

from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec
from embank_design.dem import state as st
from embank_design.embankment.builder import settle
from embank_design.embankment.cache import get_built
from embank_design.embankment.materials import load
from embank_design.impact.runner import run_impact
from embank_design.impact.schema import OUTPUT_KEYS
from embank_design.impact.setup import prepare

GEOMETRY = GeometrySpec(height_m=2.4, base_width_m=3.5, n_layers=4)   # a small section for tests
TINY = EmbankmentSpec(geometry=GEOMETRY, resolution="tiny")
BLOCK = BlockSpec(mass_kg=500.0, velocity_m_s=6.0)     # 9 kJ: any sane section stops it


# The slice parameter is pinned at B's prior (kappa 5.5: 160 kg/m of block) rather than the shipped
# best fit (kappa 20: 44 kg/m), so that these checks keep testing the same impact whatever the
# structure calibration ships. At kappa 20 the same run closes its ledger to 2.2 % of its 0.8 kJ/m
# input (the section's elastic and gravity terms carry an O(dt^2) error that does not shrink with
# the input); campaign-resolution runs at kappa 20 close to 1.1 % or better (validation).
TINY_KAPPA = 5.5


def _case(reinforced=True, seed=0):
    return CaseSpec(embankment=EmbankmentSpec(geometry=GEOMETRY, resolution="tiny", reinforced=reinforced),
                    block=BLOCK, impact_height_m=1.5, seed=seed, max_time_s=3.0, slice_parameter=TINY_KAPPA)


@pytest.fixture(scope="module")
def runs():
    return {"reinforced": run_impact(_case()), "unreinforced": run_impact(_case(reinforced=False)),
            "repeat": run_impact(_case())}


def test_tiny_embankment_is_stable_at_rest():
    mats = load()
    built = get_built(TINY, 0, mats)
    prepare(built, mats)
    m = built.model
    d = m.disks
    xy0 = np.c_[d.x, d.y].copy()
    m.set_phase(local_damping=0.0, dt_safety=0.2)
    m.run(time_s=0.3)
    drift = np.hypot(d.x - xy0[:, 0], d.y - xy0[:, 1])
    # 0.3 s of undamped dynamics at rest. The bulk does not move (median under 2 mm, 1/15 of the
    # smallest tiny disk radius); 90 % of the disks move less than 1 cm: at this coarse resolution
    # a few facing panels are still seating (p99 ≈ 2 cm was seen). At campaign resolution the
    # same check gives p90 ≈ 1.3 mm, p99 ≈ 3.5 mm.
    assert np.median(drift) < 2e-3
    assert np.percentile(drift, 90) < 1e-2
    assert built.info["n_disks"] > 300
    assert built.info["porosity"] < 0.35


def test_tiny_impact_outputs_are_sane(runs):
    out = runs["reinforced"].outputs
    for k in OUTPUT_KEYS:
        assert k in out
    assert out["block_stopped"] and out["settled"]   # settled: at rest with the block in contact
    assert out["n_steps"] < 3.0 / 1e-6               # the impact phase alone (not construction)
    assert 0.0 < out["uphill_penetration_m"] <= out["uphill_penetration_peak_m"] + 0.1
    assert out["uphill_penetration_peak_m"] < BLOCK.size_m + 1.0
    assert out["max_impact_force_N_per_m"] > 0.0
    assert 0.0 < out["impact_duration_s"] < 0.5
    # the ledger closes: what went in is kinetic, dissipated, stored or lifted. 2 % of the input:
    # the input is small (9 kJ) against the whole section's elastic and gravity terms, whose
    # time-discretisation error (O(dt²) per contact) the closure also carries (1.3 % was seen)
    assert out["energy_balance_error"] < 0.02
    split = sum(out[k] for k in ("energy_friction", "energy_damping", "energy_bond_breakage",
                                 "energy_elastic", "energy_kinetic", "energy_side_shear")) + out["energy_gravity"]
    # the terms account for the input but for the closure error, signed: |split − 1| is it, but
    # for what the split leaves out (the section's own kinetic energy at the start and any
    # external work: 8.8e-7 of the input measured); 1e-5
    assert abs(split - 1.0) == pytest.approx(out["energy_balance_error"], abs=1e-5)


def test_unreinforced_deforms_more(runs):
    r, u = runs["reinforced"].outputs, runs["unreinforced"].outputs
    assert u["downhill_displacement_m"] + u["uphill_penetration_m"] > r["downhill_displacement_m"] + r["uphill_penetration_m"]


def test_same_seed_same_result(runs):
    a, b = runs["reinforced"].outputs, runs["repeat"].outputs
    for k in ("uphill_penetration_m", "downhill_displacement_m", "max_impact_force_N_per_m", "n_steps"):
        assert a[k] == b[k]
