"""The 3D triaxial element test (calibration/element3d_*.py) on a small sample: the servo holds
sigma3, the readings follow from the curve, the Mohr–Coulomb fit recovers a known envelope.

The fill's micro-parameters are not fitted yet (embankment/materials3d.Fill3D.calibrated is
False): these tests check the test machine, not the fill."""

import math

import numpy as np
import pytest

from embank_design.calibration.element3d_triaxial import mohr_coulomb, triaxial
from embank_design.embankment.materials3d import Fill3D, preset3d


# a soft fill (4e6 N/m contacts in series: a long time step) keeps the test short; the machine is
# the same for any set
SOFT = Fill3D(kn_N_m=2e6, kt_N_m=1e6, bond_kn_N_m=1e6)


@pytest.fixture(scope="module")
def test50():
    return triaxial(SOFT, preset3d("tiny"), 50.0, 1.0, 2.0, np.random.default_rng(0),
                    max_axial_strain=0.02)


def test_servo_holds_sigma3_and_the_sample_is_consolidated(test50):
    # measured: 1.7 % rms over a 6 % strain run at 50 kPa; the integral term removes the
    # standing error a dilating sample leaves a proportional servo (it was 10-35 % without it)
    assert test50.sigma3_rms_error < 0.04
    assert test50.info["consolidation_error"] < 0.05   # the consolidation's STRESS_TOL plus margin
    c = test50.curve
    assert c.axial_strain.iloc[-1] >= 0.02
    assert np.all(np.diff(c.axial_strain.values) > 0)  # the top platen only moves down


def test_readings_follow_from_the_curve(test50):
    c = test50.curve
    k = int(c.q_kPa.idxmax())
    assert test50.peak_q_kPa == pytest.approx(c.sigma1_kPa[k] - c.sigma3_kPa[k], rel=1e-12)
    # E50 is the secant at half the peak: q there / strain there
    half = 0.5 * test50.peak_q_kPa
    i = int(np.argmax(c.q_kPa.values >= half))
    e = np.interp(half, c.q_kPa.values[:i + 1], c.axial_strain.values[:i + 1])
    assert test50.E50_MPa == pytest.approx(half / e / 1e3, rel=1e-9)
    # the unit weight reported is the spheres' density times the solid fraction
    assert test50.unit_weight_kN_m3 == pytest.approx(
        SOFT.density_kg_m3 * (1 - test50.porosity) * 9.81e-3, rel=1e-12)
    assert 0.33 < test50.porosity < 0.45    # a compacted polydisperse packing in a small box


def test_mohr_coulomb_recovers_a_known_envelope():
    phi, c = math.radians(35.0), 10.0
    s3 = np.array([20.0, 50.0, 100.0])
    # sigma1 of the envelope: (s1 - s3)/2 = (s1 + s3)/2·sin phi + c·cos phi
    s1 = (s3 * (1 + math.sin(phi)) + 2 * c * math.cos(phi)) / (1 - math.sin(phi))
    phi_fit, c_fit = mohr_coulomb(s3, s1)
    assert phi_fit == pytest.approx(35.0, abs=1e-9) and c_fit == pytest.approx(10.0, abs=1e-9)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="sigma3_kPa"):
        triaxial(Fill3D(), preset3d("tiny"), -5.0, 1.0, 2.0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="bond_eps_n"):
        Fill3D(bond_eps_n=0.001)   # DESIGN §5a: a finite failure strain >= 1 %


def test_fit_update_moves_each_parameter_toward_its_target():
    from embank_design.calibration.element3d_fit import TARGETS, update

    got = {"phi_deg": 40.0, "c_kPa": 20.0, "E50_MPa": 15.0, "porosity": 0.41}
    new = update(SOFT, got)
    assert new.kn_N_m > SOFT.kn_N_m
    assert new.kt_N_m / new.kn_N_m == pytest.approx(SOFT.kt_N_m / SOFT.kn_N_m, rel=1e-12)
    assert new.bond_kn_N_m == pytest.approx(SOFT.bond_kn_N_m * TARGETS["c_kPa"][2] / 20.0)
    assert new.mu < SOFT.mu and new.porosity == 0.41
    # at its targets the update is a fixed point
    at = {"phi_deg": TARGETS["phi_deg"][2], "c_kPa": TARGETS["c_kPa"][2],
          "E50_MPa": TARGETS["E50_MPa"][2], "porosity": SOFT.porosity}
    same = update(SOFT, at)
    assert same.kn_N_m == pytest.approx(SOFT.kn_N_m) and same.mu == pytest.approx(SOFT.mu)
