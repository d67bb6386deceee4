"""The momentum budget of a 3D impact (impact/budget3d.py) against closed forms: a box sliding
on a bed of fixed spheres gives the ground its momentum at the Coulomb rate μ·m·g and stops at
t = v0/(μ·g); a free sphere set moving above the plane is booked `above`, one under it `below`."""

import math

import numpy as np
import pytest

from embank_design.dem3d.bodies import box
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model
from embank_design.impact import budget3d as b3

G = 9.81
MU = 0.4
MASS_KG = 50.0
V0 = 2.0


def _sliding_box(extra=()):
    """A 0.4 × 0.2 × 0.4 m, 50 kg box resting on a square bed of fixed 0.05 m spheres (16 under
    it), settled for 0.2 s, then set sliding along x at V0; `extra` (x, y, z, vx) adds free
    spheres far from the box."""
    m = Model(gravity=(0.0, -G, 0.0), skin_m=0.01)
    m.add_material(Material("rock", 2e7, 2e7, mu=MU, beta_n=0.3, beta_t=0.0))
    xs, zs = np.meshgrid(np.arange(-0.5, 3.0, 0.1), np.arange(-0.5, 0.51, 0.1))
    floor = m.add_spheres(xs.ravel(), 0.0, zs.ravel(), 0.05, 2000.0, "rock", fixed=True)
    kn_pair = 1e7                                      # two 2e7 springs in series
    delta = MASS_KG * G / (16 * kn_pair)
    b = int(m.add_bodies(box((0.0, 0.15 - delta, 0.0), (0.4, 0.2, 0.4), mass_kg=MASS_KG))[0])
    free = [m.add_spheres(x, y, z, 0.05, 2000.0, "rock", v=(vx, 0.0, 0.0))[0] for x, y, z, vx in extra]
    m.set_phase(dt_safety=0.2)
    m.run(time_s=0.2)
    m.bodies.vx[b] = V0
    return m, b, np.r_[floor, np.asarray(free, int)]


def _run(m, b, material, time_s):
    bud = b3.MomentumBudget(m, b, material, 0.1, np.zeros(0, int), half_length_m=1.0)
    t0 = m.time_s
    bud.sample(m, 0.0)
    m.run(time_s=time_s, chunk=20, on_chunk=lambda mm: bud.sample(mm, mm.time_s - t0) or False)
    return bud


def test_a_sliding_box_gives_the_ground_its_momentum_at_the_coulomb_rate():
    m, b, material = _sliding_box()
    bud = _run(m, b, material, 0.8)
    h = bud.histories()
    t, r = h["t"], h["resistance_N"]
    sliding = (t > 0.05) & (t < 0.4)
    # each of the 16 contacts slides at exactly μ·N once the normal ringing (β_n 0.3) has died;
    # the box's leading edge meeting the next row of spheres adds small bumps: measured 0.8 %
    # on the mean over the slide (std 3 %)
    assert r[sliding].mean() == pytest.approx(MU * MASS_KG * G, rel=0.03)
    t_stop = t[np.argmax(h["block"] < 1e-3)]
    # v0/(μ·g) = 0.510 s, measured 0.506 s (the record interval is 20 steps, ~2 ms)
    assert t_stop == pytest.approx(V0 / (MU * G), rel=0.03)
    # no free material: everything the box had is the ground's at the end, to rounding
    assert h["ground"][-1] == pytest.approx(1.0, abs=1e-9)
    out = bud.summary(0.5 * MASS_KG * V0**2)
    assert out["p0_N_s"] == pytest.approx(MASS_KG * V0, rel=1e-12)
    assert out["resistance_mean_kN"]["20-60ms"] == pytest.approx(MU * MASS_KG * G / 1e3, rel=0.03)


def test_free_material_is_booked_above_or_below_the_plane():
    # two free spheres far from the box, one above the plane y = 0.1 m, one resting in a hollow of the bed under it,
    # both moving along x: their momentum is theirs, not the ground's
    m, b, material = _sliding_box(extra=((2.5, 1.0, 0.0, 3.0), (-0.45, 0.072, 0.45, 0.0)))
    s = m.s
    up, low = material[-2], material[-1]
    bud = b3.MomentumBudget(m, b, material, 0.1, np.zeros(0, int), half_length_m=1.0)
    assert list(bud.above) == [up] and list(bud.below) == [low]
    bud.sample(m, 0.0)
    h = bud.histories()
    p0 = MASS_KG * V0 + s.m[up] * s.vx[up] + s.m[low] * s.vx[low]
    assert bud.p0 == pytest.approx(p0, rel=1e-12)
    assert h["above"][0] == pytest.approx(s.m[up] * s.vx[up] / p0, rel=1e-12)
    assert h["ground"][0] == pytest.approx(0.0, abs=1e-12)


def test_the_interface_is_the_layer_boundary_under_the_blocks_lower_edge():
    # MEANO-1: a 1.17 m cube centred at 3.0 m has its lower edge at 2.415 m: the 2.4 m geogrid
    assert b3.interface_below(3.0, 1.17, 0.6) == pytest.approx(2.4)
    # an edge exactly on an interface is that interface
    assert b3.interface_below(3.0, 1.2, 0.6) == pytest.approx(2.4)
    assert b3.interface_below(3.3, 1.17, 0.6) == pytest.approx(2.4)
    assert math.isclose(b3.interface_below(0.9, 0.484, 0.6), 0.6)
