"""Free fall, two-disk collision and friction on an incline against their closed forms."""

import math

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model


def test_free_fall_matches_closed_form():
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("a", 1e6, 1e6))
    m.add_disks(0.0, 10.0, 0.05, 2000.0, "a", vx=1.5)
    m.set_phase(0.0, 0.2)
    m.run(time_s=1.0)
    t = m.time_s
    # velocity Verlet is exact for constant acceleration: only round-off remains
    assert m.disks.y[0] == pytest.approx(10.0 - 0.5 * 9.81 * t**2, rel=1e-10)
    assert m.disks.vy[0] == pytest.approx(-9.81 * t, rel=1e-10)
    assert m.disks.x[0] == pytest.approx(1.5 * t, rel=1e-10)


def _collide(beta_n: float, dt_safety: float = 0.02):
    """Two equal disks head-on, no gravity; returns (contact duration, restitution, m*, k)."""
    m = Model(gravity_m_s2=0.0)
    k_disk = 2e6
    m.add_material(Material("a", k_disk, k_disk, mu=0.0, beta_n=beta_n))
    m.add_disks([0.0, 0.25], [0.0, 0.0], [0.1, 0.1], 1000.0, "a", vx=[1.0, -1.0])
    m.set_phase(0.0, dt_safety)
    touching, t_in, t_out = False, None, None
    def watch(model):
        nonlocal touching, t_in, t_out
        gap = model.disks.x[1] - model.disks.x[0] - 0.2
        if gap < 0 and not touching:
            touching, t_in = True, model.time_s
        elif gap >= 0 and touching and t_out is None:
            t_out = model.time_s
    m.run(time_s=0.2, chunk=1, on_chunk=watch)
    mass = 1000.0 * math.pi * 0.01
    return t_out - t_in, (m.disks.vx[1] - m.disks.vx[0]) / 2.0, mass / 2.0, k_disk / 2.0


def test_two_disk_collision_duration_and_elastic_rebound():
    duration, e, m_star, k = _collide(beta_n=0.0)
    # the contact is resolved to one step (~1/150 of its duration), but its start and end are
    # both seen at the first step past them, so the two lags cancel but for the step's phase:
    # measured 5.1e-4; 2e-3 bounds it
    assert duration == pytest.approx(math.pi * math.sqrt(m_star / k), rel=2e-3)
    assert e == pytest.approx(1.0, abs=1e-3)  # undamped: energy conserving to O(dt²)


@pytest.mark.parametrize("beta", [0.05, 0.2, 0.5])
def test_two_disk_restitution_and_duration_from_damping_ratio(beta):
    duration, e, m_star, k = _collide(beta_n=beta)
    expected = math.exp(-beta * math.pi / math.sqrt(1.0 - beta**2))
    # linear dashpot, no tension clamp: the closed form holds to the time-step error (~1%);
    # the contact ends where the spring force returns to zero, not the total force, hence 3%
    assert e == pytest.approx(expected, rel=0.03)
    # a linear spring-dashpot with no tension clamp leaves where the overlap returns to zero,
    # half a damped period later: pi/omega_d, omega_d = sqrt(k/m*)·sqrt(1 − beta²). Measured
    # −1.8e-3, −2.0e-3, −2.1e-3 (beta 0.05, 0.2, 0.5): the dashpot reads the velocity of the
    # previous half step (first order in dt, as the ledger's dashpot term, test_energy.py); 3e-3
    assert duration == pytest.approx(math.pi / (math.sqrt(k / m_star) * math.sqrt(1.0 - beta**2)), rel=3e-3)
    if beta >= 0.2:   # far from the undamped pi·sqrt(m*/k): the test sees the damping's effect
        assert abs(duration / (math.pi * math.sqrt(m_star / k)) - 1.0) > 5 * 3e-3

def _slide(theta_deg: float, mu: float, t_end: float = 0.6):
    """A rigid row of 5 disks (a clump) released on an incline wall; returns (time, distance)."""
    th = math.radians(theta_deg)
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("soil", 1e8, 1e8, mu=mu, beta_n=0.3))
    m.add_material(Material("wall", 1e8, 1e8, mu=mu, beta_n=0.3))
    ux, uy = math.cos(th), -math.sin(th)        # down-slope unit vector
    nx, ny = -uy, ux                            # outward normal of the incline surface
    m.add_wall((-5 * ux, -5 * uy), (5 * ux, 5 * uy), "wall")
    r = 0.05
    s = np.arange(5) * 2 * r - 4 * r
    x = s * ux + (r - 1e-5) * nx
    y = s * uy + (r - 1e-5) * ny
    idx = m.add_disks(x, y, np.full(5, r), 2000.0, "soil")
    m.add_clump(idx)
    m.set_phase(0.0, 0.2)
    m.run(time_s=0.05)                          # let the 10 µm seating overlap settle
    c0 = np.array([m.clumps.x[0], m.clumps.y[0]])
    t0 = m.time_s
    ts, ds = [], []
    def rec(model):
        ts.append(model.time_s - t0)
        ds.append(float(np.dot([model.clumps.x[0] - c0[0], model.clumps.y[0] - c0[1]], [ux, uy])))
    m.run(time_s=t_end, chunk=200, on_chunk=rec)
    return np.array(ts), np.array(ds), m


def test_block_sticks_below_friction_angle():
    mu = 0.5
    theta = math.degrees(math.atan(mu)) - 5.0
    ts, ds, m = _slide(theta, mu)
    assert abs(ds[-1]) < 1e-4  # elastic creep of a 1e8 N/m spring only (weight/k ~ 1e-6 m)
    assert abs(m.clumps.vx[0]) < 1e-3


@pytest.mark.parametrize("theta_deg", [35.0, 45.0])
def test_block_slides_with_closed_form_acceleration(theta_deg):
    mu = 0.5
    th = math.radians(theta_deg)
    ts, ds, m = _slide(theta_deg, mu)
    a = 2.0 * np.polyfit(ts, ds, 2)[0]
    expected = 9.81 * (math.sin(th) - mu * math.cos(th))
    # rigid sliding, the Coulomb cap reached at every contact from the first record on: the
    # distance is exactly quadratic (measured 8e-12 and 2.5e-12 off); 1e-9 is round-off room
    assert a == pytest.approx(expected, rel=1e-9)
