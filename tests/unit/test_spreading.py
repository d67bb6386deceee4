"""Slice model D: the spreading factor and its application to a built state (impact/spreading.py)."""

import math

import numpy as np
import pytest

from embank_design.config import GeometrySpec
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.impact.spreading import apply_spreading, spreading_scale

G = GeometrySpec()   # the Meano section: 4.2 m, 5 m base, 67° faces


def test_factor_is_one_on_the_patch_and_grows_with_distance():
    h, b = 3.0, 1.17
    x_face = G.uphill_face_x(h)
    s = spreading_scale(np.array([x_face, x_face + 2.0]), np.array([h, h]), G, h, b, 45.0)
    assert s[0] == pytest.approx(1.0)
    # 2 m straight into the section from the patch centre: the nearest patch point is not the
    # centre (the face leans), so the distance is below 2 m but above 2·sin(67°)
    d = (s[1] - 1.0) * b / (2.0 * math.tan(math.radians(45.0)))
    assert 2.0 * math.sin(math.radians(67.0)) - 1e-9 <= d <= 2.0


def _stack():
    """A bonded column of disks resting on a fixed disk, at rest under gravity."""
    m = Model(gravity_m_s2=9.81)
    m.add_material(Material("soil", 1e6, 1e6, mu=0.6, beta_n=0.1, beta_t=0.1))
    m.add_material(Material("grid", 1e6, 1e6, mu=0.3))
    m.set_pair("soil", "grid", mu=0.25)
    r = 0.05
    m.add_disks([0.0], [0.0], [r], 2000.0, "soil", fixed=True)
    m.add_disks(np.zeros(6), 2 * r * np.arange(1, 7), np.full(6, r), 2000.0, "soil")
    m.add_contact_bond(np.arange(0, 6), np.arange(1, 7), 1e6, 1e6, 1e4, 1e4)
    m.set_phase(local_damping=0.7, dt_safety=0.2)
    m.run(time_s=1.0)
    return m


def test_uniform_factor_keeps_the_state_static():
    m = _stack()
    fn0 = m.bonds.fn.copy()
    mass0 = m.disks.m.copy()
    y0 = m.disks.y.copy()
    factor = apply_spreading(m, np.full(m.n_disks, 3.0), np.ones(m.n_disks, bool))
    assert np.allclose(factor, 3.0)
    assert np.allclose(m.disks.m, 3.0 * mass0)
    m.set_phase(local_damping=0.0, dt_safety=0.2)
    m.run(time_s=0.2)
    # weight ×3 and stiffness ×3: the same overlaps carry it, nothing moves (1 µm: rounding)
    assert np.max(np.abs(m.disks.y - y0)) < 1e-6
    assert np.allclose(m.bonds.fn, 3.0 * fn0, rtol=1e-3)


def test_pair_overrides_follow_the_bins():
    m = _stack()
    m.add_disks([1.0], [0.05], [0.05], 1000.0, "grid", fixed=True)
    s = np.linspace(1.0, 4.0, m.n_disks)
    apply_spreading(m, s, np.ones(m.n_disks, bool))
    t = m.mats
    soil_like = [k for k, mat in enumerate(m.materials.materials) if mat.name.startswith("soil@")]
    grid_like = [k for k, mat in enumerate(m.materials.materials) if mat.name.startswith("grid@")]
    assert soil_like and grid_like
    # the soil–grid friction override holds between every variant of the two
    assert all(t.mu[a, b] == pytest.approx(0.25) for a in soil_like for b in grid_like)


def test_factor_below_one_is_refused():
    m = _stack()
    with pytest.raises(ValueError, match=">= 1"):
        apply_spreading(m, np.full(m.n_disks, 0.5), np.ones(m.n_disks, bool))
