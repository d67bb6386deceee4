"""Element tests of the fill on tiny samples: servo, friction angle, interface, determinism, inputs.

Tiny preset (disks r 0.04–0.08 m), samples of ~40–60 disks: each biaxial takes about a second.
The tolerances are wide because such samples are a few grains across (see each comment); the
campaign-resolution values are in data/calibration/element/fill.json.
"""

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from embank_design.calibration.element_biaxial import biaxial, mohr_coulomb
from embank_design.calibration.element_interface import apparent_friction, chain_tension, direct_shear
from embank_design.calibration.element_sample import make_sample
from embank_design.embankment.materials import SEED_TABLE1
from embank_design.embankment.resolution import preset

TINY = preset("tiny")
W, H = 0.8, 1.6


def fitted_set():
    p = Path(str(resources.files("embank_design") / "basis" / "fill.json"))
    data = json.loads(p.read_text())
    return SEED_TABLE1.with_(**{k: v for k, v in data["materials"].items() if k in SEED_TABLE1.__dataclass_fields__}), data


@pytest.fixture(scope="module")
def tiny_biaxials():
    mats, data = fitted_set()
    return [biaxial(mats, TINY, s3, W, H, np.random.default_rng(0), stop_after_peak=True) for s3 in (20, 50, 100)], data


def test_servo_holds_confinement(tiny_biaxials):
    # rms of sigma3 over the loading within 15 %: the side walls of a ~40-disk sample touch ~8
    # disks each, so single-grain force chains make the wall stress jump by ~10 % while loading
    tests, _ = tiny_biaxials
    for t in tests:
        assert t.sigma3_rms_error < 0.15, (t.sigma3_kPa, t.sigma3_rms_error)
        assert t.inertial_number <= 1e-3


def test_friction_angle_near_fitted_value(tiny_biaxials):
    # within 8° of the campaign fit: the tiny sample is 5 grains wide (the campaign one 11), its
    # peaks scatter by ~±10 % between seeds, which moves a 3-point envelope by several degrees
    tests, data = tiny_biaxials
    phi, _ = mohr_coulomb([t.sigma3_kPa for t in tests], [t.peak_sigma1_kPa for t in tests])
    assert abs(phi - data["macro"]["phi_deg"]) < 8.0


def test_direct_shear_apparent_friction_near_target():
    # within 0.12 of 0.46×0.65: at tiny resolution the fill grains are larger against the same
    # chain, which changes the interlock the interface friction was fitted with
    mats, _ = fitted_set()
    mu = apparent_friction(direct_shear(mats, TINY, 50.0, 0.8, 0.4, np.random.default_rng(0)))
    assert abs(mu - 0.46 * 0.65) < 0.12


def test_chain_tension_strength_and_strain():
    # chain_bond_parameters sets the rupture at 50 kN/m and 11 %; 3 % covers the dashpot force
    t = chain_tension(SEED_TABLE1, TINY)
    assert t["strength_kN_m"] == pytest.approx(50.0, rel=0.03)
    assert t["strain_at_rupture"] == pytest.approx(0.11, rel=0.05)


def test_deterministic_for_a_seed():
    mats, _ = fitted_set()
    a = biaxial(mats, TINY, 50.0, W, H, np.random.default_rng(3), max_axial_strain=0.01)
    b = biaxial(mats, TINY, 50.0, W, H, np.random.default_rng(3), max_axial_strain=0.01)
    assert a.curve.equals(b.curve)
    assert a.porosity == b.porosity


@pytest.mark.parametrize("kwargs, name", [
    (dict(sigma3_kPa=-20.0), "sigma3_kPa"),
    (dict(sigma3_kPa=0.0), "sigma3_kPa"),
    (dict(max_axial_strain=2.0), "max_axial_strain"),
    (dict(inertial_number=0.1), "inertial_number"),
])
def test_bad_biaxial_input_raises(kwargs, name):
    args = dict(sigma3_kPa=50.0, width_m=W, height_m=H)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        biaxial(SEED_TABLE1, TINY, rng=np.random.default_rng(0), **args)


def test_bad_sample_size_raises():
    with pytest.raises(ValueError, match="width_m=0.1.*outside the valid range"):
        make_sample(SEED_TABLE1, TINY, 0.1, 1.0, 50e3, np.random.default_rng(0))
