"""Bonded chains: axial stiffness, cantilever tip deflection, rupture at the set strength."""

import math

import numpy as np
import pytest

from embank_design.dem.materials import Material
from embank_design.dem.model import Model

R = 0.02          # disk radius [m]
KN_BAR = 1e10     # parallel-bond normal stiffness per area [Pa/m]
KS_BAR = 1e10
LAM = 1.0         # bond radius multiplier
AREA = 2 * LAM * R                    # bond area per metre of thickness [m²/m]
INERTIA = 2 * (LAM * R) ** 3 / 3      # bond second moment [m⁴/m]


def _chain(n: int, strength_pa: float = 1e15, shear_pa: float = 1e15, gravity: float = 0.0):
    m = Model(gravity_m_s2=gravity)
    m.add_material(Material("grid", 1e5, 1e5, mu=0.0, beta_n=0.5, beta_t=0.5))
    x = np.arange(n) * 2 * R
    idx = m.add_disks(x, np.zeros(n), np.full(n, R), 1000.0, "grid")
    m.add_parallel_bond(idx[:-1], idx[1:], KN_BAR, KS_BAR, LAM, strength_pa, shear_pa)
    return m, idx


def _pin(m, i):
    m.disks.inv_m[i] = 0.0
    m.disks.inv_I[i] = 0.0


def test_chain_axial_stiffness_is_bonds_in_series():
    n = 11
    m, idx = _chain(n)
    _pin(m, idx[0])
    force = 200.0  # [N/m], a small strain (1e-4)
    m.disks.ex[idx[-1]] = force
    m.set_phase(local_damping=0.7, dt_safety=0.3)
    m.run(steps=20000)
    stretch = m.disks.x[idx[-1]] - (n - 1) * 2 * R
    k_chain = KN_BAR * AREA / (n - 1)
    # static equilibrium reached under local damping (residual < 1e-4 of the load): 0.5%
    assert force / stretch == pytest.approx(k_chain, rel=5e-3)
    assert np.allclose(m.bonds.fn, force, rtol=5e-3)


def _cantilever_tip_discrete(n_bonds: int, load: float) -> float:
    """Tip deflection of a rigid-disk chain with bending springs kn̄·I and shear springs ks̄·A:
    bond k carries M_k = P·(L − x_k) and shear P; θ_{k+1} = θ_k + M_k/(kn̄ I);
    y_{k+1} = y_k + R·(θ_k + θ_{k+1}) + P/(ks̄ A) (small rotations)."""
    a = 2 * R
    L = n_bonds * a
    th, y = 0.0, 0.0
    for k in range(n_bonds):
        mk = load * (L - (k + 0.5) * a)
        th_next = th + mk / (KN_BAR * INERTIA)
        y += R * (th + th_next) + load / (KS_BAR * AREA)
        th = th_next
    return y


def test_cantilever_tip_deflection():
    n = 21
    m, idx = _chain(n)
    _pin(m, idx[0])
    m.disks.w[idx[0]] = 0.0
    load = 0.5  # [N/m] keeps the tip rotation small (~1e-3 rad) so the linear theory applies
    m.disks.ey[idx[-1]] = load
    m.set_phase(local_damping=0.7, dt_safety=0.3)
    m.run(steps=60000)
    tip = m.disks.y[idx[-1]]
    expected = _cantilever_tip_discrete(n - 1, load)
    # continuum check: Euler–Bernoulli P·L³/(3·EI) with EI = kn̄·I·a is the same to O(1/n²)
    ei = KN_BAR * INERTIA * 2 * R
    eb = load * ((n - 1) * 2 * R) ** 3 / (3 * ei)
    assert expected == pytest.approx(eb, rel=0.01)
    # quasi-static relaxation and small-rotation geometry: 1%
    assert tip == pytest.approx(expected, rel=0.01)


def _pull_to_break(strength_pa: float, pull_m_s: float, time_s: float):
    """Two bonded disks, the left one pinned, the right one pulled at constant speed."""
    m, idx = _chain(2, strength_pa=strength_pa)
    _pin(m, idx[0])
    _pin(m, idx[1])
    m.disks.vx[idx[1]] = pull_m_s
    m.set_phase(0.0, 0.3)
    peak = 0.0
    def rec(model):
        nonlocal peak
        peak = max(peak, float(model.bonds.fn[0]))
    m.run(time_s=time_s, chunk=10, on_chunk=rec)
    return m, peak


def test_parallel_bond_breaks_at_its_tensile_strength():
    sigma_c = 5e7  # [Pa] → rupture force sigma_c·A = 2e6 N/m, reached at a stretch of 5 mm
    f_break = sigma_c * AREA
    m, peak = _pull_to_break(sigma_c, pull_m_s=1e-2, time_s=0.7)
    assert m.bonds.broken[0] == 1
    # the force grows by kn̄·A·v·dt per step; the last recorded value lags by < 10 steps: 1%
    assert peak == pytest.approx(f_break, rel=0.01)
    assert m.energy()["bond_breakage"] == pytest.approx(0.5 * f_break**2 / (KN_BAR * AREA), rel=0.03)


def test_parallel_bond_holds_below_its_strength():
    m, idx = _chain(2, strength_pa=5e7)
    _pin(m, idx[0])
    m.disks.ex[idx[1]] = 0.9 * 5e7 * AREA  # 90% of the rupture load, applied statically
    m.set_phase(local_damping=0.8, dt_safety=0.3)
    m.run(steps=20000)
    assert m.bonds.broken[0] == 0
    assert m.bonds.fn[0] == pytest.approx(0.9 * 5e7 * AREA, rel=1e-3)


def test_contact_bond_tension_and_rupture():
    m = Model(gravity_m_s2=0.0)
    m.add_material(Material("soil", 1e7, 1e7, mu=0.5, beta_n=0.3))
    idx = m.add_disks([0.0, 2 * R], [0.0, 0.0], [R, R], 2000.0, "soil")
    m.add_contact_bond(idx[0], idx[1], 5e6, 5e6, normal_strength_N=1000.0, shear_strength_N=1000.0)
    _pin(m, idx[0])
    m.disks.ex[idx[1]] = 900.0   # below the normal strength: holds in tension
    m.set_phase(local_damping=0.8, dt_safety=0.3)
    m.run(steps=20000)
    assert m.bonds.broken[0] == 0
    assert m.bonds.fn[0] == pytest.approx(900.0, rel=1e-3)
    assert m.disks.x[idx[1]] - 2 * R == pytest.approx(900.0 / 5e6, rel=1e-3)
    m.disks.ex[idx[1]] = 1100.0  # above: breaks, and the unbonded contact carries no tension
    m.run(steps=5000)
    assert m.bonds.broken[0] == 1
    assert m.disks.x[idx[1]] - 2 * R > 1e-3


def test_contact_bond_across_a_gap_starts_force_free():
    # a bond formed between disks 1 mm apart takes that distance as its reference: no force at
    # formation (a bond may never start in tension, which used to break bonds before any load)
    m = Model(gravity_m_s2=0.0)
    m.add_material(Material("soil", 1e7, 1e7, mu=0.5))
    gap = 1e-3
    idx = m.add_disks([0.0, 2 * R + gap], [0.0, 0.0], [R, R], 2000.0, "soil")
    b = m.add_contact_bond(idx[0], idx[1], 5e6, 5e6, normal_strength_N=1000.0, shear_strength_N=1000.0)
    assert m.bonds.d0[b[0]] == pytest.approx(2 * R + gap, rel=1e-12)
    m.set_phase(dt_safety=0.3)
    m.run(steps=100)
    assert m.bonds.broken[0] == 0
    assert abs(m.bonds.fn[0]) < 1e-9          # exact: nothing moves, the spring is at its reference
    # a bond at an overlapping contact keeps the contact's compression (reference ri + rj)
    m2 = Model(gravity_m_s2=0.0)
    m2.add_material(Material("soil", 1e7, 1e7, mu=0.5))
    idx2 = m2.add_disks([0.0, 2 * R - gap], [0.0, 0.0], [R, R], 2000.0, "soil")
    b2 = m2.add_contact_bond(idx2[0], idx2[1], 5e6, 5e6, 1000.0, 1000.0)
    assert m2.bonds.d0[b2[0]] == pytest.approx(2 * R, rel=1e-12)


def test_bond_broken_in_shear_under_compression_books_only_what_is_released():
    # a contact bond pressed together (overlap 1 mm, held by a load) breaks: its normal spring is
    # handed to the contact, which goes on storing it, so nothing is released. The ledger used to
    # book 0.5·kn·overlap² as bond breakage (a 2 % closure error on the tiny impact).
    m = Model(gravity_m_s2=0.0)
    m.add_material(Material("soil", 1e7, 1e7, mu=0.5, beta_n=0.0))
    ov = 1e-3
    idx = m.add_disks([0.0, 2 * R - ov], [0.0, 0.0], [R, R], 2000.0, "soil")
    m.add_contact_bond(idx[0], idx[1], 5e6, 5e6, normal_strength_N=1e5, shear_strength_N=1e5)
    _pin(m, idx[0])
    m.disks.ex[idx[1]] = -5e6 * ov        # the load that holds the compression (bond force)
    m.set_phase(dt_safety=0.2)
    m.run(steps=10)
    m.reset_ledger()
    e0 = m.energy()["elastic"]
    m.bonds.ss[0] = -1e6                  # rupture at the next step, the pair still pressed
    m.run(steps=200)
    assert m.bonds.broken[0] == 1
    e = m.energy()
    assert e0 == pytest.approx(0.5 * 5e6 * ov * ov, rel=1e-3)
    # the contact (pair stiffness 5e6 N/m, the bond's) holds the same compression: no release
    assert e["bond_breakage"] < 1e-6 * e0
    # the pair rings about the same overlap afterwards (kinetic ↔ elastic, load work) with the
    # leapfrog's O(dt²) energy error of an undamped spring at dt = 0.2 of critical (1.0 % seen):
    # 2 %; with the rupture double-counted it was off by ~100 % of e0
    assert e["closure_error"] < 2e-2
