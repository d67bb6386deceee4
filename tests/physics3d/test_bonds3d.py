"""3D bonds against closed forms: net strands (tension only, stiffness in series, rupture at the
product's strength), cohesive bonds (normal stiffness, rupture in tension and in shear, energy
booked on rupture), shear history carried by a rigidly rotating pair, energy conservation, and a
net that holds a sphere (with contacts, through the Model).

Kernel tests drive `bond_forces` with a small velocity-Verlet loop of their own (`_run`), so that
nothing but the bond law is under test; spin can be locked there (inv_I = 0), which the Model's
integrator does not offer."""

import math

import numba
import numpy as np
import pytest

from embank_design.dem3d import nets
from embank_design.dem3d import state as st
from embank_design.dem3d.kernels.bonds import bond_elastic_energy, bond_forces

# record columns of _run
C_PROBE, C_KE, C_EBOND, C_VISC, C_BREAK, C_FN0, C_S0, C_NBROKEN, C_LX, C_LY, C_LZ = range(11)
N_REC = 11


@numba.njit(cache=True)
def _forces(s, bonds, dt, rot_mode, ledger):
    for i in range(s.x.shape[0]):
        s.fx[i] = 0.0
        s.fy[i] = 0.0
        s.fz[i] = 0.0
        s.tx[i] = 0.0
        s.ty[i] = 0.0
        s.tz[i] = 0.0
    nb = bond_forces(s, bonds, dt, rot_mode, ledger)
    for i in range(s.x.shape[0]):
        if s.inv_m[i] != 0.0:
            s.fx[i] += s.ex[i]
            s.fy[i] += s.ey[i]
            s.fz[i] += s.ez[i]
    return nb


@numba.njit(cache=True)
def _kick(s, h):
    for i in range(s.x.shape[0]):
        s.vx[i] += h * s.fx[i] * s.inv_m[i]
        s.vy[i] += h * s.fy[i] * s.inv_m[i]
        s.vz[i] += h * s.fz[i] * s.inv_m[i]
        s.wx[i] += h * s.tx[i] * s.inv_I[i]
        s.wy[i] += h * s.ty[i] * s.inv_I[i]
        s.wz[i] += h * s.tz[i] * s.inv_I[i]


@numba.njit(cache=True)
def _run(s, bonds, dt, n_steps, rot_mode, ledger, dex, dey, dez, probe, pdir, rec):
    """Velocity Verlet (kick, drift, forces, kick) from valid forces; loads (ex, ey, ez) grow by
    (dex, dey, dez)·dt per step. rec[k] after step k: force on the `probe` spheres along pdir,
    kinetic energy, bond energy, ledger (viscous, break), bond 0's fn and |s|, bonds broken,
    angular momentum about the origin."""
    for k in range(n_steps):
        _kick(s, 0.5 * dt)
        for i in range(s.x.shape[0]):
            s.x[i] += dt * s.vx[i]
            s.y[i] += dt * s.vy[i]
            s.z[i] += dt * s.vz[i]
            s.ex[i] += dex[i] * dt
            s.ey[i] += dey[i] * dt
            s.ez[i] += dez[i] * dt
        nb = _forces(s, bonds, dt, rot_mode, ledger)
        _kick(s, 0.5 * dt)
        fp = 0.0
        for p in probe:
            fp += s.fx[p] * pdir[0] + s.fy[p] * pdir[1] + s.fz[p] * pdir[2]
        ke = 0.0
        lx = 0.0
        ly = 0.0
        lz = 0.0
        for i in range(s.x.shape[0]):
            if s.inv_m[i] == 0.0:
                continue
            m = s.m[i]
            ke += 0.5 * m * (s.vx[i] ** 2 + s.vy[i] ** 2 + s.vz[i] ** 2)
            lx += m * (s.y[i] * s.vz[i] - s.z[i] * s.vy[i])
            ly += m * (s.z[i] * s.vx[i] - s.x[i] * s.vz[i])
            lz += m * (s.x[i] * s.vy[i] - s.y[i] * s.vx[i])
            if s.inv_I[i] != 0.0:
                inertia = 1.0 / s.inv_I[i]
                ke += 0.5 * inertia * (s.wx[i] ** 2 + s.wy[i] ** 2 + s.wz[i] ** 2)
                lx += inertia * s.wx[i]
                ly += inertia * s.wy[i]
                lz += inertia * s.wz[i]
        rec[k, C_PROBE] = fp
        rec[k, C_KE] = ke
        rec[k, C_EBOND] = bond_elastic_energy(s, bonds)
        rec[k, C_VISC] = ledger[st.E_VISCOUS]
        rec[k, C_BREAK] = ledger[st.E_BOND_BREAK]
        rec[k, C_FN0] = bonds.fn[0]
        rec[k, C_S0] = math.sqrt(bonds.sx[0] ** 2 + bonds.sy[0] ** 2 + bonds.sz[0] ** 2)
        rec[k, C_NBROKEN] = nb
        rec[k, C_LX] = lx
        rec[k, C_LY] = ly
        rec[k, C_LZ] = lz


def _spheres(x, y, z, r, density, fixed=()):
    n = len(x)
    s = st.empty_spheres(n)
    s.x[:], s.y[:], s.z[:], s.r[:] = x, y, z, r
    s.m[:] = density * 4.0 / 3.0 * math.pi * s.r ** 3
    s.inv_m[:] = 1.0 / s.m
    s.inv_I[:] = 1.0 / (0.4 * s.m * s.r ** 2)
    for i in fixed:
        s.inv_m[i] = 0.0
        s.inv_I[i] = 0.0
    return s


def run(s, bonds, dt, n_steps, rot_mode=st.ROTATE_RESCALE, ledger=None, ramp=None, probe=(),
        pdir=(1.0, 0.0, 0.0)):
    """Run n_steps from the current state (forces evaluated first, at dt = 0: no history
    increment, no work booked). Returns (record [n_steps, N_REC], ledger)."""
    ledger = np.zeros(len(st.LEDGER_NAMES)) if ledger is None else ledger
    n = len(s.x)
    ramp = np.zeros((3, n)) if ramp is None else np.asarray(ramp, dtype=float)
    rec = np.zeros((n_steps, N_REC))
    _forces(s, bonds, 0.0, rot_mode, ledger)
    _run(s, bonds, dt, n_steps, rot_mode, ledger, ramp[0].copy(), ramp[1].copy(), ramp[2].copy(),
         np.asarray(probe, dtype=np.int64), np.asarray(pdir, dtype=float), rec)
    return rec, ledger


# ---- net strands ----------------------------------------------------------------------------
T_GEOGRID = 50e3      # product tensile strength [N/m] (DESIGN §5)
EPS_GEOGRID = 0.11    # its failure strain [-]
A_NET = 0.04          # node spacing = strand length [m]
R_NODE = 0.02         # node radius [m]


def _strip(n_u=6, n_v=4, gamma=None):
    """A calibrated net strip of n_v strands of n_u nodes along x; nodes at iu = 0 fixed at rest,
    at iu = n_u − 1 fixed and moved by the test. Returns (spheres, bonds, anchored, pulled)."""
    m_node = 1000.0 * 4.0 / 3.0 * math.pi * R_NODE ** 3
    kn = nets.strand_stiffness(T_GEOGRID, EPS_GEOGRID, A_NET)
    # strand dashpot at half of critical for a node pair, so that the start of the pull does not ring
    g = 2.0 * 0.5 * math.sqrt(kn / (0.5 * m_node)) if gamma is None else gamma
    net = nets.net_grid((0, 0, 0), (1, 0, 0), (0, 0, 1), n_u, n_v, A_NET, R_NODE,
                        T_GEOGRID, EPS_GEOGRID, gamma_1_s=g)
    iu = np.arange(n_u * n_v) % n_u
    anchored = np.flatnonzero(iu == 0)
    pulled = np.flatnonzero(iu == n_u - 1)
    s = _spheres(net.x, net.y, net.z, np.full(n_u * n_v, R_NODE), 1000.0,
                 fixed=np.concatenate([anchored, pulled]))
    return s, net.bonds, anchored, pulled


def test_strand_calibration_is_product_strength_over_strain():
    kn = nets.strand_stiffness(T_GEOGRID, EPS_GEOGRID, A_NET)
    assert kn == pytest.approx(T_GEOGRID * A_NET / (EPS_GEOGRID * A_NET), rel=1e-15)
    assert nets.strand_rupture_force(T_GEOGRID, A_NET) == pytest.approx(2000.0, rel=1e-15)
    net = nets.net_grid((0, 0, 0), (1, 0, 0), (0, 1, 0), 3, 2, A_NET, R_NODE)
    assert len(net.bonds.i) == 2 * 2 + 3            # (n_u − 1)·n_v + n_u·(n_v − 1)
    assert np.allclose(net.bonds.d0, A_NET, rtol=1e-14)
    assert np.all(net.bonds.kind == st.BOND_NET)
    assert net.edge.all()                            # a 3 × 2 net has no interior node


def test_net_strip_stiffness_in_series_and_rupture_at_product_strength():
    n_u, n_v = 6, 4
    s, bonds, anchored, pulled = _strip(n_u, n_v)
    v_pull = 0.05                                     # [m/s]
    s.vx[pulled] = v_pull
    dt = 2e-5
    n_b = n_u - 1
    L, W = n_b * A_NET, n_v * A_NET                   # strip length and width [m]
    # to 300 steps past rupture: the recoiling nodes then fly through the anchors (this driver
    # has no contacts) and stretch the strands the other way
    n_steps = int(EPS_GEOGRID * L / v_pull / dt) + 300
    rec, ledger = run(s, bonds, dt, n_steps, probe=anchored)
    t = dt * np.arange(1, n_steps + 1)
    stretch = v_pull * t
    force = rec[:, C_PROBE]                           # the anchors' reaction = the strip's tension
    k_expected = n_v * bonds.kn[0] / n_b
    # secant between 30 % and 70 % of the rupture stretch: the dashpots' constant share cancels
    a, b = np.searchsorted(stretch, [0.3 * EPS_GEOGRID * L, 0.7 * EPS_GEOGRID * L])
    k_measured = (force[b] - force[a]) / (stretch[b] - stretch[a])
    # what is left is the ringing of the sudden start, damped at half of critical long before
    # (exp(−ζ·ω·t) ≈ exp(−100)): round-off, measured 1e-12
    assert k_measured == pytest.approx(k_expected, rel=1e-8)
    per_width = k_measured * L / W                    # [N/m per unit strain]
    assert per_width == pytest.approx(T_GEOGRID / EPS_GEOGRID, rel=1e-8)
    # rupture: all strands alike, the strip fails at T·W; within one step's stretch increment
    # (kn·v·dt per strand, 2e-4 of T·a) plus the dashpot's share (m_eff·γ·v/n_b, 5e-4 of T·a)
    peak = force.max()
    assert peak == pytest.approx(T_GEOGRID * W, rel=1e-3)
    assert peak <= T_GEOGRID * W * (1 + 1e-3)
    k_break = np.argmax(rec[:, C_NBROKEN] > 0)
    # in series at equal force the bonds of a strand reach eps_n together (here its 3 inner
    # ones; the end bonds lag by the dashpots' share): every strand is cut in that one step
    cut = bonds.broken[: n_b * n_v].reshape(n_v, n_b).any(axis=1)
    assert rec[k_break, C_NBROKEN] >= n_v and cut.all()
    assert stretch[k_break] == pytest.approx(EPS_GEOGRID * L, rel=1e-3)
    # once cut, the anchored pieces recoil (~1 ms = 50 steps) and go slack
    assert np.all(force[k_break + 50:] == 0.0)
    assert ledger[st.E_BOND_BREAK] > 0.0


def test_net_strand_carries_no_compression():
    s, bonds, anchored, pulled = _strip(6, 3)
    s.vx[pulled] = -0.05                              # push the far end towards the anchors
    rec, _ = run(s, bonds, 2e-5, 2000, probe=anchored)
    assert np.all(rec[:, C_PROBE] == 0.0)
    assert np.all(bonds.fn == 0.0)
    assert bond_elastic_energy(s, bonds) == 0.0


# ---- cohesive bonds -------------------------------------------------------------------------
R_FILL = 0.05         # [m]
RHO_FILL = 2650.0     # [kg/m³]
KN_COH = 1e6          # [N/m]
KT_COH = 5e5          # [N/m]
D0 = 2 * R_FILL


def _pair(eps_n=0.02, eps_t=0.02, gamma=0.0, fixed=(0,), lock_spin=False):
    s = _spheres([0.0, D0], [0.0, 0.0], [0.0, 0.0], [R_FILL, R_FILL], RHO_FILL, fixed=fixed)
    if lock_spin:
        s.inv_I[:] = 0.0
    b = nets.cohesive_bonds([0], [1], D0, KN_COH, KT_COH, eps_n, eps_t, gamma)
    return s, b


@pytest.mark.parametrize("load", [100.0, -100.0])
def test_cohesive_normal_stiffness_in_tension_and_compression(load):
    s, b = _pair(eps_n=math.inf, eps_t=math.inf)
    m = s.m[1]
    b.gamma[:] = 2.0 * math.sqrt(KN_COH / m)          # critically damped (m_eff = m: i is fixed)
    s.ex[1] = load
    rec, _ = run(s, b, 1e-5, 10000)                   # 0.1 s: 85 natural periods
    # settled to exp(−ω·t) = exp(−85) of the load; what is left is round-off
    assert (s.x[1] - D0) == pytest.approx(load / KN_COH, rel=1e-9)
    assert b.fn[0] == pytest.approx(load, rel=1e-9)


def test_cohesive_rupture_in_tension_at_failure_strain():
    eps_n = 0.02
    s, b = _pair(eps_n=eps_n, eps_t=math.inf)
    b.gamma[:] = 2.0 * math.sqrt(KN_COH / s.m[1])
    f_break = KN_COH * eps_n * D0                     # 2000 N
    ramp = np.zeros((3, 2))
    ramp[0, 1] = 2e4                                  # load rate [N/s]: breaks after ~0.1 s
    rec, ledger = run(s, b, 1e-5, 15000, ramp=ramp)
    k = int(np.argmax(rec[:, C_NBROKEN] > 0))
    assert k > 0 and b.broken[0] == 1
    fn_last, fn_prev = rec[k - 1, C_FN0], rec[k - 2, C_FN0]
    step = fn_last - fn_prev                          # the spring's force increment per step
    # the last intact force lies within one step's increment below kn·eps_n·d0
    assert f_break - step <= fn_last < f_break
    # energy booked on rupture = what the bond stored at its final stretch, which is at most one
    # step past the stretch of the last intact step: within 2·step/f_break relative
    e_stored = 0.5 * f_break ** 2 / KN_COH
    assert ledger[st.E_BOND_BREAK] == pytest.approx(e_stored, rel=2.5 * step / f_break)
    assert ledger[st.E_BOND_BREAK] == pytest.approx(rec[k - 1, C_EBOND], rel=2.5 * step / f_break)
    # a broken bond carries nothing
    assert np.all(rec[k:, C_EBOND] == 0.0)
    assert s.fx[0] == 0.0 and s.fx[1] == pytest.approx(s.ex[1], rel=1e-15)


def test_cohesive_rupture_in_shear_at_failure_strain():
    eps_t = 0.02
    s, b = _pair(eps_n=0.5, eps_t=eps_t, lock_spin=True)    # spin locked: no free rolling mode
    b.gamma[:] = 2.0 * math.sqrt(KT_COH / s.m[1])
    f_break = KT_COH * eps_t * D0                     # 1000 N
    ramp = np.zeros((3, 2))
    ramp[1, 1] = 1e4                                  # tangential load rate [N/s]
    rec, ledger = run(s, b, 1e-5, 15000, ramp=ramp)
    k = int(np.argmax(rec[:, C_NBROKEN] > 0))
    assert k > 0 and b.broken[0] == 1
    fs = KT_COH * rec[:, C_S0]
    step = fs[k - 1] - fs[k - 2]
    assert f_break - step <= fs[k - 1] < f_break
    # quasi-static: the shear spring carries the tangential load less the dashpot's share at the
    # ramp's steady speed (c·rate/kt = 2·sqrt(m/kt)·rate, 3 % of the load); left: the axis's turn
    # by ≈ eps_t (cos: 2e-4) and the start's transient (exp(−ω·t), ω·t ≈ 60)
    load = ramp[1, 1] * 1e-5 * k
    dashpot = 2.0 * math.sqrt(s.m[1] / KT_COH) * ramp[1, 1]
    assert fs[k - 1] == pytest.approx(load - dashpot, rel=1e-3)
    # energy booked = the stored energy (shear and the small normal stretch) at rupture, within
    # the last step's increment; the normal stretch (axis turned by eps_t) adds < 1 % to ½kt·s²
    assert ledger[st.E_BOND_BREAK] == pytest.approx(rec[k - 1, C_EBOND], rel=2.5 * step / f_break)
    assert ledger[st.E_BOND_BREAK] == pytest.approx(0.5 * f_break ** 2 / KT_COH, rel=0.01)


@pytest.mark.parametrize("rot_mode", [st.ROTATE_RESCALE, st.ROTATE_PROJECT])
def test_shear_history_turns_with_a_rigidly_rotating_pair(rot_mode):
    """A pair spinning as one rigid body (orbit rate = spin rate) has no relative velocity at the
    bond point (spins included), so its shear displacement only turns with the axis: kept in
    magnitude (rescale) or shrunk by cos(Ω·dt) per step (projection)."""
    omega, dt, n = 10.0, 1e-5, 15708                  # a quarter turn about z [rad/s], [s]
    s, b = _pair(eps_n=math.inf, eps_t=math.inf, fixed=())
    b.kt[:] = 0.0                                     # the history alone (no shear force)
    # on its circular orbit: the normal spring gives the centripetal force, kn·(d − d0) = m·Ω²·d/2
    d = D0 / (1.0 - s.m[0] * omega ** 2 / (2.0 * KN_COH))
    s.x[:] = [-0.5 * d, 0.5 * d]
    s.vy[:] = [-omega * 0.5 * d, omega * 0.5 * d]
    s.wz[:] = omega
    s0 = 1e-3
    b.sy[0] = s0
    run(s, b, dt, n, rot_mode=rot_mode)
    axis = np.array([s.x[1] - s.x[0], s.y[1] - s.y[0], s.z[1] - s.z[0]])
    axis /= np.linalg.norm(axis)
    sv = np.array([b.sx[0], b.sy[0], b.sz[0]])
    assert abs(sv @ axis) < 1e-12 * s0               # in the plane ⟂ the axis
    assert axis[1] == pytest.approx(1.0, abs=1e-4)    # a quarter turn done
    assert sv[0] / np.linalg.norm(sv) == pytest.approx(-1.0, abs=1e-4)
    if rot_mode == st.ROTATE_RESCALE:
        # increments from Verlet's O(dt²) error on the circular orbit only: measured 5e-11
        assert np.linalg.norm(sv) == pytest.approx(s0, rel=1e-8)
    else:
        turn = omega * dt
        assert np.linalg.norm(sv) == pytest.approx(s0 * math.cos(turn) ** n, rel=1e-8)


# ---- energy ---------------------------------------------------------------------------------
def _free_pair(kind, gamma):
    s = _spheres([0.0, D0], [0.0, 0.0], [0.0, 0.0], [R_FILL, 0.8 * R_FILL], RHO_FILL)
    if kind == st.BOND_COHESIVE:
        b = nets.cohesive_bonds([0], [1], 0.9 * R_FILL * 2, KN_COH, KT_COH, math.inf, math.inf, gamma)
    else:
        b = nets.net_bonds([0], [1], 0.9 * R_FILL * 2, KN_COH, math.inf, gamma)
    s.vx[:] = [-0.1, 0.2]
    s.vy[:] = [0.05, -0.07]
    s.vz[:] = [0.02, 0.03]
    s.wx[:] = [3.0, -1.0]
    s.wy[:] = [-2.0, 4.0]
    s.wz[:] = [1.0, 2.0]
    return s, b


@pytest.mark.parametrize("kind", [st.BOND_COHESIVE, st.BOND_NET])
def test_undamped_bonded_pair_conserves_energy_and_momentum(kind):
    s, b = _free_pair(kind, 0.0)
    e0 = 0.5 * np.sum(s.m * (s.vx ** 2 + s.vy ** 2 + s.vz ** 2)) \
        + 0.5 * np.sum((s.wx ** 2 + s.wy ** 2 + s.wz ** 2) / s.inv_I) + bond_elastic_energy(s, b)
    dt = 1e-5
    omega = math.sqrt(KN_COH * (s.inv_m[0] + s.inv_m[1]))    # the normal spring's [rad/s]
    rec, ledger = run(s, b, dt, 20000)                 # 0.2 s: ~45 periods of the normal spring
    total = rec[:, C_KE] + rec[:, C_EBOND]
    # velocity Verlet: the energy error is O((ω·dt)²) (2e-4 here; measured 5e-5 cohesive, 1.4e-4
    # net, whose taut/slack switch is a kink) and bounded: halving dt divides it by 4 to 10
    assert np.abs(total / e0 - 1.0).max() < (omega * dt) ** 2
    assert ledger[st.E_VISCOUS] == 0.0
    assert rec[:, C_EBOND].max() > 0.1 * e0            # the bond did take part
    # forces equal and opposite at one point: angular momentum conserved to round-off
    L = rec[:, C_LX:C_LZ + 1]
    assert np.abs(L - L[0]).max() < 1e-10 * np.abs(L[0]).max()


@pytest.mark.parametrize("kind", [st.BOND_COHESIVE, st.BOND_NET])
def test_dashpot_work_closes_the_ledger(kind):
    s, b = _free_pair(kind, 200.0)
    e0 = 0.5 * np.sum(s.m * (s.vx ** 2 + s.vy ** 2 + s.vz ** 2)) \
        + 0.5 * np.sum((s.wx ** 2 + s.wy ** 2 + s.wz ** 2) / s.inv_I) + bond_elastic_energy(s, b)
    rec, ledger = run(s, b, 1e-5, 20000)
    total = rec[:, C_KE] + rec[:, C_EBOND] + rec[:, C_VISC]
    assert rec[-1, C_VISC] > 0.1 * e0                   # the dashpots did dissipate
    # the dashpots see the half-kicked velocities (LAMMPS's order): an O(ω·dt/2) ≈ 0.7 % error
    # in a cycle's work that mostly cancels over the cycle; measured 7.7e-4 (cohesive), 8.5e-4
    # (net)
    assert np.abs(total / e0 - 1.0).max() < 2e-3


# ---- builders ---------------------------------------------------------------------------------
def test_builders_refuse_values_out_of_range():
    with pytest.raises(ValueError, match=r"eps_n\[1\]=0.005 is outside"):
        nets.cohesive_bonds([0, 1], [1, 2], 0.1, 1e5, 1e5, [0.02, 0.005], 0.02, 0.0)
    with pytest.raises(ValueError, match=r"kn=-1 N/m is outside"):
        nets.net_bonds([0], [1], 0.1, -1.0, 0.1, 0.0)
    with pytest.raises(ValueError, match="itself"):
        nets.net_bonds([3], [3], 0.1, 1.0, 0.1, 0.0)
    with pytest.raises(ValueError, match="failure_strain"):
        nets.strand_stiffness(50e3, 0.0, 0.04)
    with pytest.raises(ValueError, match="parallel"):
        nets.net_grid((0, 0, 0), (1, 0, 0), (2, 0, 0), 3, 3, 0.04, 0.02)


def test_touching_pairs_match_brute_force():
    rng = np.random.default_rng(7)
    n = 1500
    x, y, z = rng.random((3, n)) * [[1.0], [0.5], [0.3]]
    r = rng.uniform(0.01, 0.03, n)
    gap = 0.004
    i, j, d = nets.touching_pairs(x, y, z, r, gap)
    p = np.stack([x, y, z], axis=1)
    dist = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    bi, bj = np.nonzero(np.triu(dist <= r[:, None] + r[None, :] + gap, 1))
    assert set(zip(i.tolist(), j.tolist())) == set(zip(bi.tolist(), bj.tolist()))
    assert np.all(i < j)
    assert np.allclose(d, dist[i, j], rtol=1e-14)


# ---- a net holds a sphere (Model: contacts, gravity, local damping) ---------------------------
def _sphere_on_net(spacing, node_radius, radius, push=0.0, n=4):
    """A 4 × 4 net in the plane y = 0 anchored at its edge nodes (fixed spheres) and a fill sphere
    released 1 cm above the centre of its middle opening (and pushed down by `push` [N])."""
    from embank_design.dem3d.materials import Material
    from embank_design.dem3d.model import Model

    m = Model(gravity=(0.0, -9.81, 0.0))
    for name in ("node", "fill"):
        m.add_material(Material(name, 2e5, 1e5, mu=0.5, beta_n=0.3, beta_t=0.3))
    net = nets.net_grid((0, 0, 0), (1, 0, 0), (0, 0, 1), n, n, spacing, node_radius,
                        T_GEOGRID, EPS_GEOGRID)
    for k in range(len(net.x)):
        m.add_spheres(net.x[k], net.y[k], net.z[k], node_radius, 1000.0, "node",
                      group=st.GROUP_GEOGRID, fixed=bool(net.edge[k]))
    m.add_bonds(net.bonds)
    c = 0.5 * (n - 1) * spacing
    sid = int(m.add_spheres(c, radius + node_radius + 0.01, c, radius, 2650.0, "fill")[0])
    m.s.ey[sid] = -push
    return m, sid, np.flatnonzero(~net.edge)


@pytest.mark.parametrize("push", [0.0, 20.0])
def test_net_at_spacing_of_the_fill_diameter_holds_a_sphere(push):
    a, rn, R = A_NET, R_NODE, 0.02                    # spacing = the sphere's diameter
    assert nets.largest_passing_radius(a, rn) < R
    m, sid, inner = _sphere_on_net(a, rn, R, push)
    m.set_phase(local_damping=0.3, dt_safety=0.2)
    m.run(time_s=1.0)
    s = m.s
    assert abs(s.vy[sid]) < 1e-5 and m.bonds.broken.sum() == 0      # held, at rest
    # the sphere sits in the opening, on the four (sagged) nodes: its centre is, above theirs,
    # h = sqrt((R + rn)² − ρ²) (ρ its horizontal distance to them) less the contact's give,
    # overlap·(R + rn)/h, each contact carrying F_c = (W + push)/(4·sin α), sin α = h/(R + rn)
    node_y = s.y[inner]
    rho = np.hypot(s.x[inner] - s.x[sid], s.z[inner] - s.z[sid])
    h = np.sqrt((R + rn) ** 2 - rho ** 2)
    load = s.m[sid] * 9.81 + push
    f_c = load / (4.0 * h / (R + rn))
    overlap = f_c / 1e5                                # pair stiffness: 2e5 and 2e5 in series
    expected = node_y + h - overlap * (R + rn) / h
    # 1 % of the overlap (measured 0.02 % and 0.4 % with the push): what the closed form leaves
    # out, the nodes' slight tilt (≈ sag/a ≈ 0.04–0.08 rad) under the contact
    assert np.allclose(s.y[sid], expected, rtol=0, atol=0.01 * overlap.max())
    low = s.y[sid] - R                                 # the sphere's lowest point
    print(f"lowest point {low * 1e3:.3f} mm above the net plane (nodes sag "
          f"{-node_y.mean() * 1e3:.3f} mm; rigid seat {(math.sqrt((R + rn)**2 - a*a/2) - R)*1e3:.3f} mm)")
    assert low > 0.0                                   # above the plane of the anchors' centres


def test_thin_nodes_let_a_sphere_as_large_as_the_spacing_through():
    """Spacing ≤ the diameter is not enough: the square opening's centre lies a/√2 from each
    node, so a sphere with R + rn ≤ a/√2 falls through (here R = a/2, rn = a/8)."""
    a, rn, R = 0.08, 0.01, 0.04
    assert nets.largest_passing_radius(a, rn) > R
    m, sid, inner = _sphere_on_net(a, rn, R)
    m.set_phase(local_damping=0.0, dt_safety=0.2)
    m.run(time_s=0.3)
    assert m.s.y[sid] + R < -0.3                       # fell clean through, in free fall
