"""Clump mass, centroid and inertia from its members, and rigid-body kinematics."""

import math

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model


def _model():
    m = Model(gravity_m_s2=0.0)
    m.add_material(Material("block", 1e7, 1e7))
    return m


def test_clump_properties_from_members():
    m = _model()
    r = np.array([0.1, 0.1, 0.2])
    x = np.array([0.0, 0.5, 1.0])
    y = np.array([0.0, 0.0, 0.3])
    idx = m.add_disks(x, y, r, 2500.0, "block")
    c = m.add_clump(idx)
    mi = 2500.0 * math.pi * r**2
    M = mi.sum()
    cx, cy = (mi * x).sum() / M, (mi * y).sum() / M
    inertia = (0.5 * mi * r**2 + mi * ((x - cx) ** 2 + (y - cy) ** 2)).sum()  # parallel axis
    assert m.clumps.m[c] == pytest.approx(M, rel=1e-12)
    assert (m.clumps.x[c], m.clumps.y[c]) == pytest.approx((cx, cy), rel=1e-12)
    assert m.clumps.I[c] == pytest.approx(inertia, rel=1e-12)


def test_clump_rigid_body_motion():
    m = _model()
    ang = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    idx = m.add_disks(np.cos(ang), np.sin(ang), np.full(12, 0.1), 2500.0, "block")
    c = m.add_clump(idx, mass_kg=1000.0, inertia_kg_m2=500.0, centroid=(0.0, 0.0), vx=2.0, vy=-1.0, w=3.0)
    offsets = np.c_[m.disks.x[idx], m.disks.y[idx]]
    m.set_phase(0.0, 0.2)
    m.run(time_s=0.5)
    t = m.time_s
    assert (m.clumps.x[c], m.clumps.y[c]) == pytest.approx((2.0 * t, -1.0 * t), abs=1e-12)
    assert m.clumps.th[c] == pytest.approx(3.0 * t, rel=1e-12)
    rot = np.array([[math.cos(3 * t), -math.sin(3 * t)], [math.sin(3 * t), math.cos(3 * t)]])
    expected = offsets @ rot.T + [2.0 * t, -1.0 * t]
    assert np.allclose(np.c_[m.disks.x[idx], m.disks.y[idx]], expected, atol=1e-12)
    # member velocity = V + ω × (x − X)
    vx = 2.0 - 3.0 * (m.disks.y[idx] - m.clumps.y[c])
    assert np.allclose(m.disks.vx[idx], vx, atol=1e-12)


def test_clump_bounces_off_wall_conserving_momentum_direction():
    """A square clump dropped flat onto a wall stops falling and does not spin (symmetry)."""
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("block", 1e8, 1e8, mu=0.5, beta_n=0.5))
    m.add_wall((-2.0, 0.0), (2.0, 0.0), "block")
    s = np.linspace(-0.45, 0.45, 10)
    xs = np.r_[s, s, np.full(10, -0.45), np.full(10, 0.45)]
    ys = np.r_[np.full(10, 0.05), np.full(10, 0.95), s + 0.5, s + 0.5]
    idx = m.add_disks(xs, ys, np.full(40, 0.05), 2500.0, "block")
    c = m.add_clump(idx, mass_kg=2500.0, inertia_kg_m2=2500.0 / 6.0, centroid=(0.0, 0.5))
    m.set_phase(0.0, 0.2)
    m.run(time_s=1.0)
    assert abs(m.clumps.vy[c]) < 1e-3
    assert abs(m.clumps.w[c]) < 1e-6
    # resting on the wall: centroid 0.5 m up minus the static overlap m·g/(k·n), k the disk–wall
    # pair stiffness (1e8 and 1e8 in series), n the disks on the wall: the 10 of the bottom row and
    # the side columns' lowest disks, which sit at the same two corners (12 in all)
    n_on_wall = int(np.count_nonzero(np.isclose(ys, 0.05)))
    assert n_on_wall == 12
    overlap = 2500 * 9.81 / (0.5e8 * n_on_wall)             # 4.1e-5 m
    # at rest after 1 s of damped bouncing: measured 2.6e-11 off (10 contacts would be 20 %)
    assert 0.5 - m.clumps.y[c] == pytest.approx(overlap, rel=1e-6)


def _couple(f=20.0, a=0.5, inertia=40.0):
    """A clump of 8 members on a 0.5 m ring (no gravity) under the couple F·ey at (+a, 0) and
    −F·ey at (−a, 0): torque 2·F·a, no net force."""
    m = _model()
    ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    idx = m.add_disks(0.5 * np.cos(ang), 0.5 * np.sin(ang), np.full(8, 0.05), 2500.0, "block")
    c = m.add_clump(idx, mass_kg=100.0, inertia_kg_m2=inertia, centroid=(0.0, 0.0))
    m.disks.ey[idx[0]] = f
    m.disks.ey[idx[4]] = -f
    m.set_phase(0.0, 0.2)
    return m, c, 2 * f * a / inertia


def test_clump_torque_gives_the_closed_form_angular_acceleration():
    """The clump spins up at alpha = 2·F·a/I and does not translate. The forces keep their
    direction while the lever arm turns, so the torque is 2·F·a·cos(theta): theta stays below
    1e-2 rad here, a 5e-5 effect; velocity Verlet integrates a constant torque exactly."""
    m, c, alpha = _couple()
    m.run(time_s=0.1)
    t1, w1, th1 = m.time_s, float(m.clumps.w[c]), float(m.clumps.th[c])
    m.run(time_s=0.1)
    t2, w2, th2 = m.time_s, float(m.clumps.w[c]), float(m.clumps.th[c])
    assert (w2 - w1) / (t2 - t1) == pytest.approx(alpha, rel=1e-4)       # measured 2e-6
    # theta advances as w·dt with w growing linearly: th2 − th1 = (w1 + w2)/2·(t2 − t1)
    assert th2 - th1 == pytest.approx(0.5 * (w1 + w2) * (t2 - t1), rel=1e-4)
    assert abs(m.clumps.vx[c]) < 1e-9 and abs(m.clumps.vy[c]) < 1e-9


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="solver start-up defect: a clump loaded by its members from rest starts half a "
                   "step late, as if their forces were missing from the first half kick (w = alpha·(t − dt/2): −1.12e-3 "
                   "at t = 0.1 s, dt = 2.24e-4 s; the same for a member's external force in translation), once "
                   "per model; gravity on a clump and ex on a free disk are exact (5e-15). Harmless for an "
                   "impact (the block flies free before it touches) but not for a clump loaded at t = 0")
def test_clump_under_a_torque_from_rest_follows_the_closed_form():
    m, c, alpha = _couple()
    m.run(time_s=0.1)
    t = m.time_s
    assert m.clumps.w[c] == pytest.approx(alpha * t, rel=1e-4)
    assert m.clumps.th[c] == pytest.approx(0.5 * alpha * t * t, rel=1e-4)
