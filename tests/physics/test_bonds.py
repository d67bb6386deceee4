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
    # the discrete form agrees with Euler–Bernoulli P·L³/(3·EI), EI = kn̄·I·a, to O(1/n²)
    expected = _cantilever_tip_discrete(n - 1, load)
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
    # the energy released is the stored 0.5·F²/k at the step of rupture: measured 7.8e-6 off
    # (the force passes the strength by < one step's increment); 5e-5 bounds it
    assert m.energy()["bond_breakage"] == pytest.approx(0.5 * f_break**2 / (KN_BAR * AREA), rel=5e-5)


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


def _drive(m, i, j, vx=0.0, vy=0.0, w=0.0, time_s=1.0):
    """Disk i pinned, disk j moved kinematically (pinned too, given vx, vy, w); returns the bond
    forces (fn, fs, mom) at every step until the bond breaks, and the model."""
    for k in (i, j):
        _pin(m, k)
    m.disks.vx[j], m.disks.vy[j], m.disks.w[j] = vx, vy, w
    m.set_phase(0.0, 0.3)
    rows = []
    def rec(model):
        if model.bonds.broken[0] == 0:
            rows.append((float(model.bonds.fn[0]), float(model.bonds.fs[0]), float(model.bonds.mom[0])))
    m.run(time_s=time_s, chunk=1, on_chunk=rec)
    return np.array(rows), m


def test_parallel_bond_breaks_in_shear_at_its_shear_strength():
    # j slides across the bond: |Fs|/A reaches tau_c while the tension stays far below sigma_c
    tau_c = 2e7                       # [Pa] → |Fs| = tau_c·A = 8e5 N/m, at a slip of 2 mm
    m, idx = _chain(2, strength_pa=1e15, shear_pa=tau_c)
    rows, m = _drive(m, idx[0], idx[1], vy=1e-2, time_s=0.4)
    assert m.bonds.broken[0] == 1
    step = KS_BAR * AREA * 1e-2 * m.dt          # the shear force's growth per step
    last = abs(rows[-1, 1])
    # the last intact step is below the strength, the next one's (last + step) past it
    assert last < tau_c * AREA <= last + 1.01 * step
    assert step / (tau_c * AREA) < 1e-2           # resolved to better than 1 %


def test_parallel_bond_breaks_on_tension_plus_bending():
    """sigma = F/A + |M|·R/I: stretched and bent together, the bond breaks when the sum reaches
    sigma_c, though each term alone is about half of it."""
    sigma_c = 5e7
    m, idx = _chain(2, strength_pa=sigma_c)
    w = 1e-2 / R                                # bending rate [rad/s]: kn̄·w·R = kn̄·v, equal halves
    rows, m = _drive(m, idx[0], idx[1], vx=1e-2, w=w, time_s=0.5)
    assert m.bonds.broken[0] == 1
    fn, _, mom = rows[-1]
    sigma = fn / AREA + abs(mom) * (LAM * R) / INERTIA
    per_step = (KN_BAR * 1e-2 + KN_BAR * INERTIA * w * (LAM * R) / INERTIA) * m.dt
    assert sigma < sigma_c <= sigma + 1.01 * per_step
    assert 0.3 < fn / AREA / sigma_c < 0.7 and 0.3 < abs(mom) * LAM * R / INERTIA / sigma_c < 0.7
    assert per_step / sigma_c < 1e-2                          # resolved to better than 1 %


def test_contact_bond_shear_strength_grows_by_friction_under_compression():
    """A contact bond held in compression Fc breaks in shear at |Fs| = ss + mu·Fc (its Coulomb
    term), not at ss alone."""
    mu, ss, kn, ks = 0.5, 200.0, 5e6, 5e6
    ov = 1e-4                                    # compression kn·ov = 500 N → strength 450 N
    m = Model(gravity_m_s2=0.0)
    m.add_material(Material("soil", 1e7, 1e7, mu=mu, beta_n=0.0))
    idx = m.add_disks([0.0, 2 * R - ov], [0.0, 0.0], [R, R], 2000.0, "soil")
    m.add_contact_bond(idx[0], idx[1], kn, ks, normal_strength_N=1e5, shear_strength_N=ss)
    rows, m = _drive(m, idx[0], idx[1], vy=1e-3, time_s=0.2)
    assert m.bonds.broken[0] == 1
    fn, fs, _ = rows[-1]
    # compression held: the slip of 9e-5 m lengthens the pair by 1e-7 m, 0.1 % of the overlap
    assert fn == pytest.approx(-kn * ov, rel=2e-3)
    step = ks * 1e-3 * m.dt
    strength = ss + mu * (-fn)
    assert abs(fs) < strength <= abs(fs) + 1.01 * step
    assert abs(fs) > 2.0 * ss                                 # far past the strength without it
