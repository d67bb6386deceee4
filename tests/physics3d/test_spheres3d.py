"""Spheres of the 3D solver (dem3d/kernels/contacts.py, rolling.py, neighbours.py, energy.py,
integrate.py) against closed forms: free fall, normal collisions (duration, restitution), a
sphere rolling and sliding on an incline, rolling resistance, the shear history's rotation, the
cell list against brute force, the energy ledger, re-forming adhesion, local damping and bad
input."""

import math

import numpy as np
import pytest

from embank_design.dem3d import state as st
from embank_design.dem3d.kernels.neighbours import OK, build_pairs
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model

G = 9.81
R = 0.05                     # sphere radius [m]
RHO = 2650.0                 # [kg/m³]
MASS = RHO * 4.0 / 3.0 * math.pi * R ** 3   # 1.388 kg
KN = 1e6                     # pair normal stiffness [N/m] (two 2e6 springs in series)


def _model(gravity=(0.0, -G, 0.0), kn=KN, kt=KN, skin_m=0.01, **kw):
    """One material "m" whose pair values (sphere–sphere and sphere–wall) are kn, kt [N/m] (the
    material's springs are 2kn, 2kt in series) and the rest as given."""
    m = Model(gravity=gravity, skin_m=skin_m)
    m.add_material(Material("m", 2.0 * kn, 2.0 * kt, **kw))
    return m


def _steps(m, n, record):
    """Run n single steps, returning record(m) after each (record(m) of the start first)."""
    out = [record(m)]
    for _ in range(n):
        m.run(steps=1)
        out.append(record(m))
    return np.array(out)


# ------------------------------------------------------------------ 1. free fall

def test_free_fall_with_horizontal_velocity_is_exact():
    """Velocity Verlet integrates a constant acceleration exactly: x = x0 + v0·t + ½g·t²."""
    m = _model()
    v0 = np.array([1.5, 2.0, -0.7])
    m.add_spheres(0.1, 3.0, -0.2, R, RHO, "m", v=tuple(v0), w=(0.0, 0.0, 4.0))
    n = 5000
    m.run(steps=n)
    t = n * m.dt
    g = np.array([0.0, -G, 0.0])
    x = np.array([0.1, 3.0, -0.2]) + v0 * t + 0.5 * g * t * t
    v = v0 + g * t
    s = m.s
    pos = np.array([s.x[0], s.y[0], s.z[0]])
    vel = np.array([s.vx[0], s.vy[0], s.vz[0]])
    err_x = np.abs(pos - x).max() / np.abs(x).max()
    err_v = np.abs(vel - v).max() / np.abs(v).max()
    # round-off only: n additions of O(eps) relative each, at worst n·eps = 1.1e-12;
    # 5000 steps: measured 1.6e-13 (x), 1.2e-13 (v)
    assert err_x < 1e-12
    assert err_v < 1e-12
    assert s.wz[0] == 4.0                                  # no torque: the spin is untouched


# ------------------------------------------------------------------ 2. normal collisions

def _contact_times(dist, touch, dt):
    """Times [s] at which the centre distance crosses `touch` inward, then outward (linear
    interpolation between steps)."""
    inside = dist < touch
    k0 = int(np.argmax(inside))
    k1 = k0 + int(np.argmax(~inside[k0:]))
    t0 = (k0 - 1 + (dist[k0 - 1] - touch) / (dist[k0 - 1] - dist[k0])) * dt
    t1 = (k1 - 1 + (touch - dist[k1 - 1]) / (dist[k1] - dist[k1 - 1])) * dt
    return t0, t1


def _collide_pair(beta_n, safety):
    m = _model(gravity=(0.0, 0.0, 0.0), beta_n=beta_n, mu=0.0)
    v = 0.5
    m.add_spheres([-R - 5e-4, R + 5e-4], 0.0, 0.0, R, RHO, "m")
    m.s.vx[:] = [v, -v]
    m.set_phase(dt_safety=safety)
    dt = m.dt
    steps = int(2.0 * math.pi * math.sqrt(MASS / 2.0 / KN) / dt)
    rec = _steps(m, steps, lambda mm: (mm.s.x[1] - mm.s.x[0], mm.s.vx[1] - mm.s.vx[0]))
    t0, t1 = _contact_times(rec[:, 0], 2 * R, dt)
    return t1 - t0, rec[-1, 1] / (2 * v), math.sqrt(0.5 * MASS / KN), dt, m


def _collide_wall(beta_n, safety):
    m = _model(gravity=(0.0, 0.0, 0.0), beta_n=beta_n, mu=0.0)
    m.add_wall((0, 0, 0), (0, 1, 0), "m")
    v = 0.5
    m.add_spheres(0.0, R + 5e-4, 0.0, R, RHO, "m", v=(0.0, -v, 0.0))
    m.set_phase(dt_safety=safety)
    dt = m.dt
    steps = int(2.0 * math.pi * math.sqrt(MASS / KN) / dt)
    rec = _steps(m, steps, lambda mm: (mm.s.y[0], mm.s.vy[0]))
    t0, t1 = _contact_times(rec[:, 0], R, dt)
    return t1 - t0, rec[-1, 1] / v, math.sqrt(MASS / KN), dt, m


@pytest.mark.parametrize("collide", [_collide_pair, _collide_wall], ids=["pair", "wall"])
def test_undamped_collision_lasts_half_a_period_and_restitutes_fully(collide):
    """Contact time π·sqrt(m*/kn) (m* = m/2 for two equal spheres, m against a wall), e = 1."""
    duration, e, tau, dt, m = collide(0.0, 0.01)
    wdt = dt / tau                                 # ω·dt: 0.014 (pair), 0.010 (wall)
    # Verlet's frequency error: sin(ω'dt/2) = ω·dt/2, so the half period is short by
    # (ω·dt)²/24 (8.3e-6 pair, 4.2e-6 wall): measured −8.32e-6 and −4.16e-6 (the other 0.2 % of it: the crossings' interpolation)
    assert duration / (math.pi * tau) - 1.0 == pytest.approx(-wdt ** 2 / 24, rel=0.02)
    # the spring switches on and off between steps (a kink at δ = 0): an energy error of order
    # (ω·dt)² that depends on where in a step the crossing falls; measured 6.0e-6 (pair,
    # 0.03·(ω·dt)²), 2.3e-6 (wall, 0.023·(ω·dt)²)
    assert e == pytest.approx(1.0, abs=0.04 * wdt ** 2)
    assert m.ledger[st.E_VISCOUS] == 0.0


@pytest.mark.parametrize("collide", [_collide_pair, _collide_wall], ids=["pair", "wall"])
@pytest.mark.parametrize("beta", [0.05, 0.2, 0.5])
def test_damped_collision_restitution_from_damping_ratio(collide, beta):
    """e = exp(−βπ/sqrt(1 − β²)) and duration π·sqrt(m*/kn)/sqrt(1 − β²): the dashpot has no
    tension clamp, so the spring-dashpot's free oscillation ends the contact at δ = 0."""
    duration, e, tau, dt, m = collide(beta, 0.01)
    wdt = dt / tau
    e_exact = math.exp(-beta * math.pi / math.sqrt(1.0 - beta * beta))
    err_e = abs(e / e_exact - 1.0)
    err_t = duration / (math.pi * tau / math.sqrt(1.0 - beta * beta)) - 1.0
    # the dashpot force jumps to c·v at δ = 0, mid-step, at the contact's start and end: the
    # impulse is off by a fraction of c·v·dt there, c·dt/m* = 2β·ω·dt, set by where in a step
    # the crossings fall (not monotone in dt); measured 1.4–2.9 β·ω·dt over β = 0.05–0.5, pair
    # and wall, dt_safety 0.01 and 0.005 (worst 1.45e-2: wall, β = 0.5)
    assert err_e < 3.0 * beta * wdt
    # the dashpot sees the half-kicked velocity, half a step late (LAMMPS's order): a first-order
    # lag that shortens the contact; measured −(0.48–0.51)·β·ω·dt at β ≤ 0.2, −0.34 at β = 0.5,
    # halving with dt
    assert -0.55 * beta * wdt < err_t < 0.0
    assert m.ledger[st.E_VISCOUS] > 0.0


# ------------------------------------------------------------------ 3. incline, rolling

def _sphere_on_incline(theta_deg, mu, mu_r=0.0, beta_r=0.0, w0=0.0, v0=0.0):
    """A sphere on the plane y = 0 with gravity tilted by theta (x downslope), resting on its
    static overlap; dashpots on the normal and tangential springs kill the start's transient."""
    th = math.radians(theta_deg)
    m = _model(gravity=(G * math.sin(th), -G * math.cos(th), 0.0), mu=mu, beta_n=0.3, beta_t=0.3,
               mu_r=mu_r, beta_r=beta_r)
    m.add_wall((0, 0, 0), (0, 1, 0), "m")
    delta = MASS * G * math.cos(th) / KN
    m.add_spheres(0.0, R - delta, 0.0, R, RHO, "m", v=(v0, 0.0, 0.0), w=(0.0, 0.0, w0))
    return m, th


def _acceleration(m, t_settle, t_measure):
    m.run(time_s=t_settle)
    t1, v1, w1 = m.time_s, m.s.vx[0], m.s.wz[0]
    m.run(time_s=t_measure)
    dt = m.time_s - t1
    return (m.s.vx[0] - v1) / dt, (m.s.wz[0] - w1) / dt


def test_sphere_rolls_without_slip_on_incline_below_three_and_a_half_mu():
    """tan θ = 0.18 < 3.5·μ = 0.7: rolling without slip, a = (5/7)·g·sin θ, ω·r = −v."""
    m, th = _sphere_on_incline(10.0, 0.2)
    a, alpha = _acceleration(m, 0.1, 0.3)
    a_exact = 5.0 / 7.0 * G * math.sin(th)
    # the dashpots have killed the start's oscillation (β = 0.3, ω·t ≈ 50): what is left is
    # constant forces integrated exactly, round-off (measured 3e-14)
    assert a == pytest.approx(a_exact, rel=1e-12)
    assert alpha * R == pytest.approx(-a, rel=1e-12)
    assert m.ledger[st.E_FRICTION] == 0.0                 # never slid


def test_sphere_slides_on_incline_above_three_and_a_half_mu():
    """tan θ = 1 > 3.5·μ = 0.7: sliding, a = g(sin θ − μ cos θ), r·dω/dt = −(5/2)·μ·g·cos θ."""
    m, th = _sphere_on_incline(45.0, 0.2)
    a, alpha = _acceleration(m, 0.05, 0.2)
    a_exact = G * (math.sin(th) - 0.2 * math.cos(th))
    alpha_exact = -2.5 * 0.2 * G * math.cos(th) / R
    # constant forces once sliding, integrated exactly: round-off (measured 5e-15, 3e-14)
    assert a == pytest.approx(a_exact, rel=1e-12)
    assert alpha == pytest.approx(alpha_exact, rel=1e-12)
    assert m.ledger[st.E_FRICTION] > 0.0


def test_rolling_resistance_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g():
    """A sphere rolling at v0 on a flat plane under the full rolling moment μ_r·r·F_n:
    a = −(5/7)·μ_r·g (Ai et al. 2011, R* = r)."""
    mu_r = 0.1
    m, _ = _sphere_on_incline(0.0, 0.5, mu_r=mu_r, v0=1.0, w0=-1.0 / R)
    a, alpha = _acceleration(m, 0.1, 0.8)
    a_exact = -5.0 / 7.0 * mu_r * G
    # a constant rolling moment once mobilised: round-off (measured 3e-14)
    assert m.s.vx[0] > 0.0                               # still rolling
    assert a == pytest.approx(a_exact, rel=1e-12)
    assert alpha * R == pytest.approx(-a, rel=1e-12)


@pytest.mark.parametrize("tan_ratio", [0.8, 1.2])
def test_rolling_resistance_holds_a_sphere_on_incline_below_tan_mu_r(tan_ratio):
    """At rest on an incline the friction force m·g·sin θ at the contact has the moment
    m·g·sin θ·r about the centre, which the rolling moment must carry: M ≤ μ_r·R*·F_n with
    R* = r and F_n = m·g·cos θ, so a sphere stays when tan θ ≤ μ_r; above, it rolls at
    a = (5/7)·g·(sin θ − μ_r·cos θ)."""
    mu_r = 0.1
    m, th = _sphere_on_incline(math.degrees(math.atan(tan_ratio * mu_r)), 0.5, mu_r=mu_r,
                               beta_r=0.3)
    if tan_ratio < 1.0:
        m.run(time_s=0.5)
        moment = np.linalg.norm(m.nb.ws[0, 0, 3:6])
        shear = KN * np.linalg.norm(m.nb.ws[0, 0, 0:3])
        assert abs(m.s.vx[0]) < 1e-12                     # settled (dashpots, 0.5 s)
        assert abs(m.s.x[0]) < 1e-5                      # elastic creep only: measured 3.3e-6 m
        # statics at rest: the springs carry the load exactly (measured 2e-16, 0)
        assert moment == pytest.approx(MASS * G * math.sin(th) * R, rel=1e-12)
        assert shear == pytest.approx(MASS * G * math.sin(th), rel=1e-12)
    else:
        a, alpha = _acceleration(m, 0.1, 0.4)
        a_exact = 5.0 / 7.0 * G * (math.sin(th) - mu_r * math.cos(th))
        # constant forces and moment: round-off (measured 4e-14)
        assert a == pytest.approx(a_exact, rel=1e-12)


# ------------------------------------------------------------------ 4. history rotation

@pytest.mark.parametrize("rot_mode", ["rescale", "project"])
def test_shear_history_turns_with_a_rigidly_rotating_pair(rot_mode):
    """Two touching spheres held together by adhesion spin as one body at Ω about z. The
    contact law takes the contact point at r_i, r_j from the centres (LAMMPS), so the
    relative tangential velocity there is zero for spins ω = Ω·d/(r_i + r_j), d the centre
    distance (with ω = Ω it would be −(δ/d)·Ω×d: a slip of δ·Ω). The shear history, set up by
    extra spin for a few steps, then only turns with the axis: its magnitude is kept (rescale)
    or shrinks by cos(Ω·dt) per step (LAMMPS 2021 projection)."""
    omega = 10.0
    kn = KN
    f0 = 200.0                                      # adhesion [N], > kn·δ + centripetal
    m = Model(gravity=(0.0, 0.0, 0.0), skin_m=0.01, rot_mode=rot_mode)
    m.add_material(Material("m", 2 * kn, 2 * kn, mu=0.5, coh_f_N=f0, coh_gap_m=1e-3))
    # kt = 0: the shear spring carries no force, so the pair stays a rigid rotor and the history
    # is the kinematic quantity under test (a shear force would itself set the pair oscillating)
    m.set_pair("m", "m", kt=0.0)
    # circular orbit: attraction f0 − kn·δ is the centripetal force m·Ω²·d/2, d = 2R − δ
    delta = (f0 - MASS * omega ** 2 * R) / (kn - 0.5 * MASS * omega ** 2)
    d = 2 * R - delta
    m.add_spheres([-0.5 * d, 0.5 * d], 0.0, 0.0, R, RHO, "m")
    m.s.vy[:] = [-omega * 0.5 * d, omega * 0.5 * d]
    spin = omega * d / (2 * R)
    m.set_phase(dt_safety=0.01)
    dt = m.dt
    m.s.wz[:] = spin + 0.05                          # extra spin: slip 2R·0.05 m/s at the contact
    m.run(steps=20)
    m.s.wz[:] = spin
    s0 = math.sqrt(m.nb.sx[0] ** 2 + m.nb.sy[0] ** 2 + m.nb.sz[0] ** 2)
    # 20 steps of the slip; the sum of increments along a chord turned by 20·Ω·dt = 2.4e-3 rad
    assert s0 == pytest.approx(2 * R * 0.05 * 20 * dt, rel=1e-3)
    n = int(round(0.5 * math.pi / (omega * dt)))

    def record(mm):
        a = np.array([mm.s.x[1] - mm.s.x[0], mm.s.y[1] - mm.s.y[0], mm.s.z[1] - mm.s.z[0]])
        return a

    axes = _steps(m, n, record)
    turns = np.arctan2(axes[1:, 1] * axes[:-1, 0] - axes[1:, 0] * axes[:-1, 1],
                       np.einsum("ij,ij->i", axes[1:], axes[:-1]))
    axis = axes[-1] / np.linalg.norm(axes[-1])
    sv = np.array([m.nb.sx[0], m.nb.sy[0], m.nb.sz[0]])
    assert abs(sv @ axis) < 1e-12 * s0                       # in the contact plane
    assert np.sum(turns) == pytest.approx(0.5 * math.pi, abs=2 * omega * dt)
    # left: the slip of Verlet's discrete orbit (the law sees the half-kicked velocity, the
    # chord's, not the tangent's), measured 3.2e-8·s0 in both modes; the projection's shrinkage
    # cos(Ω·dt)^n − 1 = −9.25e-5 is 3000 times larger
    if rot_mode == "rescale":
        assert np.linalg.norm(sv) == pytest.approx(s0, rel=1e-7)
    else:
        assert np.linalg.norm(sv) == pytest.approx(s0 * np.prod(np.cos(turns)), rel=1e-7)


# ------------------------------------------------------------------ 5. cell list

def _listed(m):
    P = int(m.nb.start[len(m.s.x)])
    return set(zip(m.nb.pi[:P].tolist(), m.nb.pj[:P].tolist()))


def _brute(m, extra):
    p = np.stack([m.s.x, m.s.y, m.s.z], axis=1)
    dist = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    i, j = np.nonzero(np.triu(dist < m.s.r[:, None] + m.s.r[None, :] + extra, 1))
    return set(zip(i.tolist(), j.tolist()))


def test_cell_list_equals_brute_force_and_keeps_history_through_rebuilds():
    rng = np.random.default_rng(11)
    n = 2000
    m = Model(gravity=(0.0, -G, 0.0))
    m.add_material(Material("m", 2e4, 2e4, mu=0.5))
    for k in range(3):                               # a box: floor and four sides
        for sgn, at in ((1.0, 0.0), (-1.0, 1.2)):
            nrm = [0.0, 0.0, 0.0]
            nrm[k] = sgn
            pt = [0.0, 0.0, 0.0]
            pt[k] = at
            if not (k == 1 and sgn < 0):
                m.add_wall(pt, nrm, "m")
    r = rng.uniform(0.02, 0.1, n)
    m.add_spheres(rng.uniform(0.1, 1.1, n), rng.uniform(0.1, 1.1, n), rng.uniform(0.1, 1.1, n),
                  r, 2650.0, "m")
    m.s.vx[:], m.s.vy[:], m.s.vz[:] = rng.normal(0.0, 0.5, (3, n))
    m.run(steps=0)
    assert _listed(m) == _brute(m, m.reach_m)
    m.run(steps=300)                                  # jostle (random overlaps push apart)
    assert m.n_rebuilds > 1
    assert _brute(m, 0.0) <= _listed(m)              # every touching pair is listed
    P = int(m.nb.start[n])
    hist = {(int(m.nb.pi[p]), int(m.nb.pj[p])): (m.nb.sx[p], m.nb.sy[p], m.nb.sz[p])
            for p in range(P) if m.nb.sx[p] != 0.0}
    assert len(hist) > 100
    assert build_pairs(m.s, m.nb, m.reach_m) == OK    # a forced rebuild
    assert _listed(m) == _brute(m, m.reach_m)
    P = int(m.nb.start[n])
    after = {(int(m.nb.pi[p]), int(m.nb.pj[p])): (m.nb.sx[p], m.nb.sy[p], m.nb.sz[p])
             for p in range(P) if m.nb.sx[p] != 0.0}
    assert after == hist                              # copied bit for bit


# ------------------------------------------------------------------ 6. ledger

def _bouncing(mu, safety):
    m = _model(kn=2e5, kt=2e5, mu=mu)
    m.add_wall((0, 0, 0), (0, 1, 0), "m")
    rng = np.random.default_rng(3)
    x = np.array([0.0, 0.08, 0.2, 0.03, 0.15, 0.1])
    y = np.array([0.2, 0.35, 0.25, 0.5, 0.6, 0.8])
    z = rng.uniform(-0.03, 0.03, 6)
    m.add_spheres(x, y, z, R, RHO, "m")
    m.s.vx[:] = rng.normal(0, 0.3, 6)
    m.s.wz[:] = rng.normal(0, 10.0, 6)
    m.set_phase(dt_safety=safety)
    m.energy()
    m.run(time_s=1.0)
    return m.energy()


@pytest.mark.parametrize("mu", [0.0, 0.5])
def test_ledger_closes_on_undamped_bouncing_spheres(mu):
    """Six spheres bouncing on a wall and on each other under gravity, undamped, for 1 s: the
    ledger (kinetic, gravity, contact springs, friction) closes, to an error that falls with
    dt (dt_safety 0.1, then 0.05)."""
    errs = [_bouncing(mu, sf)["closure_error"] for sf in (0.1, 0.05)]
    if mu == 0.0:
        # Verlet's bounded O((ω·dt)²) energy error, plus each contact's switching on and off
        # mid-step, whose error depends on where in a step it falls: measured 1.29e-4, then
        # 8.9e-5 (a drop of 1.46, not the 4 of a smooth second-order error)
        assert errs[0] < 1.5e-4
        assert errs[0] / errs[1] > 1.3
    else:
        # sliding friction booked from the half-kicked velocities: first order; measured
        # 1.59e-2, then 7.6e-3 (a drop of 2.10)
        assert errs[0] < 1.7e-2
        assert 1.8 < errs[0] / errs[1] < 2.4


# ------------------------------------------------------------------ 7. adhesion

F0, G0 = 5.0, 2e-4                                    # pull-off force [N], range [m]


def _adhesive_pair(beta_n, delta):
    m = _model(gravity=(0.0, 0.0, 0.0), beta_n=beta_n, coh_f_N=F0, coh_gap_m=G0)
    m.add_spheres(0.0, 0.0, 0.0, R, RHO, "m", fixed=True)
    m.add_spheres(0.0, 2 * R - delta, 0.0, R, RHO, "m")
    return m


def test_adhesion_holds_a_sphere_at_overlap_f0_over_kn():
    m = _adhesive_pair(0.5, 0.0)                      # released touching, the dashpot settles it
    m.run(time_s=0.2)
    delta = 2 * R - m.s.y[1]
    # settled; 2R − y loses digits (eps·0.1 m over δ = 5e-6 m: 4e-12): measured 3.8e-12
    assert delta == pytest.approx(F0 / KN, rel=1e-11, abs=0.0)


@pytest.mark.parametrize("load", [0.9, 1.1])
def test_adhesion_lets_go_above_f0(load):
    m = _adhesive_pair(0.5, F0 / KN)
    m.s.ey[1] = load * F0
    m.run(time_s=0.2)
    gap = m.s.y[1] - 2 * R
    if load < 1:
        # held at δ = (f0 − F)/kn; 2R − y's cancellation as above
        assert gap == pytest.approx(-(1 - load) * F0 / KN, rel=1e-10, abs=0.0)
    else:
        assert gap > 10 * G0


def test_work_to_pull_apart_is_f0_g0_over_two_plus_the_spring():
    """Pulled by F = 1.5 f0 from rest at the equilibrium overlap δ0 = f0/kn, undamped: beyond
    the range, ½mv² = F·Δy − f0·g0/2 − ½·kn·δ0² (the work against the adhesion, f0·(δ0 + g0/2),
    less the spring's ½kn·δ0²)."""
    d0 = F0 / KN
    m = _adhesive_pair(0.0, d0)
    m.energy()
    load = 1.5 * F0
    m.s.ey[1] = load
    y0 = m.s.y[1]
    m.run(time_s=0.05)
    gap = m.s.y[1] - 2 * R
    assert gap > 2 * G0
    ke = 0.5 * MASS * m.s.vy[1] ** 2
    exact = load * (m.s.y[1] - y0) - F0 * G0 / 2 - 0.5 * KN * d0 ** 2
    e = m.energy()
    # Verlet's O((ω·dt)²) energy error through the spring's release and the adhesion's kinks
    # at δ = 0 and gap = g0, crossed mid-step: measured 2.9e-6 (kinetic), 2.8e-6 (closure)
    assert ke == pytest.approx(exact, rel=1e-5)
    assert e["closure_error"] < 1e-5


# ------------------------------------------------------------------ 8. local damping

@pytest.mark.parametrize("alpha", [0.1, 0.7])
def test_local_damping_scales_free_fall_by_one_minus_alpha(alpha):
    """Cundall damping of a constant force m·g opposing the motion: a = g·(1 − α) (the first
    half kick, from rest, is undamped: measured after it)."""
    m = _model()
    m.add_spheres(0.0, 2.0, 0.0, R, RHO, "m")
    m.set_phase(local_damping=alpha)
    m.run(steps=10)
    t1, v1 = m.time_s, m.s.vy[0]
    m.run(steps=1000)
    a = (m.s.vy[0] - v1) / (m.time_s - t1)
    # a constant damped force, integrated exactly: round-off (measured 3e-14, 4e-14)
    assert a == pytest.approx(-G * (1.0 - alpha), rel=1e-12)
    assert m.s.vx[0] == 0.0


# ------------------------------------------------------------------ 9. bad input

def test_bad_input_names_the_parameter():
    m = _model()
    with pytest.raises(ValueError, match=r"^r: radii must be finite and > 0"):
        m.add_spheres(0.0, 0.0, 0.0, -0.01, RHO, "m")
    with pytest.raises(ValueError, match="normal non-zero"):
        m.add_wall((0, 0, 0), (0, 0, 0), "m")
    m.add_spheres(0.0, 0.0, 0.0, R, RHO, "m")
    crit = m.critical_dt()
    m.set_phase(dt_s=2 * crit)
    with pytest.raises(ValueError, match=r"^dt_s=.* is above the critical step"):
        m.run(steps=1)
    with pytest.raises(ValueError, match="beta_n"):
        Material("m", 1e6, 1e6, beta_n=1.0)
    with pytest.raises(ValueError, match="coh_gap_m"):
        Material("m", 1e6, 1e6, coh_f_N=1.0)
