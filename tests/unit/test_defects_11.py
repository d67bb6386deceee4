"""Defects of issue #11, each with its test: impact duration and peak penetration as DESIGN §6
defines them, a failed calibration never used, bonds that start in tension (see also
tests/physics/test_bonds.py) and the preparation breaking none (tests/check/test_prep_bonds.py)."""

import numpy as np
import pytest

from embank_design.embankment.materials import structure_changes
from embank_design.impact.metrics import impact_force
from embank_design.impact.runner import _peak_depth


def test_impact_duration_runs_until_the_speed_into_the_face_is_down_to_5_percent():
    # a block decelerated uniformly from 20 m/s to rest in 50 ms, then at rest: the duration is
    # from first contact to v = 5 % of 20 m/s, i.e. 0.95 × 50 ms (one record of 0.5 ms either way)
    t = np.arange(0.0, 0.3, 5e-4)
    v = np.clip(20.0 * (1.0 - t / 0.05), 0.0, None)
    peak, duration, t_end = impact_force(t, v, np.zeros_like(t), v, 100.0, 0.0)
    assert duration == pytest.approx(0.95 * 0.05, abs=1.5e-3)
    assert peak == pytest.approx(100.0 * 20.0 / 0.05, rel=0.05)   # M·a, smoothed over 5 ms
    assert t_end == pytest.approx(0.0475, abs=1e-3)


def test_duration_is_not_the_first_force_spike():
    # two force pulses: a short spike at 2 ms, then the real braking until 80 ms
    t = np.arange(0.0, 0.2, 5e-4)
    v = np.where(t < 0.003, 20.0 - 2000.0 * np.clip(t - 0.002, 0, None), 18.0 * np.clip(1 - (t - 0.003) / 0.077, 0, 1))
    _, duration, _ = impact_force(t, v, np.zeros_like(t), v, 100.0, 0.0)
    assert duration > 0.06


def test_peak_penetration_stops_at_the_end_of_the_penetration_phase():
    # the block digs 0.4 m, stops, then flies over the crest (its 'depth' below the face grows)
    hist = {"t": [0.0, 0.01, 0.02, 0.03, 0.5, 1.0], "depth": [0.0, 0.3, 0.4, 0.35, 2.5, 3.0]}
    assert _peak_depth(hist, 0.03) == pytest.approx(0.4)


def test_a_failed_structure_calibration_is_recorded_never_used():
    rec = {"slice_models": {"B": {"reached": False, "parameter": 9.0}, "C": {"reached": True, "parameter": 1.4}}}
    assert structure_changes(rec) == {"slice_psi": 1.4}
    assert structure_changes({"slice_models": {"B": {"reached": False, "parameter": 9.0}}}) == {}
