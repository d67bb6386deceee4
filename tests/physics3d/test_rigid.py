"""Rigid bodies of the 3D solver (dem3d/kernels/rigid.py, dem3d/bodies.py) against closed forms:
torque-free rotation, a box on an incline, a box falling on an edge, sphere–box geometry and
impact, a rigid sphere rolling, motion locks, and the energy ledger."""

import math

import numpy as np
import pytest

from embank_design.dem3d import state as st
from embank_design.dem3d.bodies import (bounding_radius, box, critical_dt, quat_from_axis_angle,
                                        quat_mul, rigid_sphere, rotation_matrix, world_inertia)
from embank_design.dem3d.kernels.rigid import body_drift, body_kick, box_closest_point
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model

G = 9.81


def _model(kn=2e7, mu=0.5, beta_n=0.0, beta_t=0.0, gravity=(0.0, -G, 0.0), **kw):
    """A model with one material "rock" (pair values: kn/2 and kt/2 in series, the rest as
    given) and a Verlet skin suited to metre-sized bodies."""
    m = Model(gravity=gravity, skin_m=0.01)
    m.add_material(Material("rock", kn, kn, mu=mu, beta_n=beta_n, beta_t=beta_t, **kw))
    return m


def _body_omega(bd):
    """Body-frame angular velocity of body 0 [rad/s]."""
    R = rotation_matrix((bd.q0[0], bd.q1[0], bd.q2[0], bd.q3[0]))
    return R.T @ np.array([bd.wx[0], bd.wy[0], bd.wz[0]])


# ------------------------------------------------------------------ 1. torque-free rotation

def test_anisotropic_box_spin_conserves_energy_and_momentum():
    """A 1×2×3 m box spun near its axis of least inertia for 50 turns: NO_SQUISH keeps the
    rotational kinetic energy (bounded error, no drift) and the angular momentum."""
    q = quat_from_axis_angle((1.0, 2.0, -0.5), 0.7)
    R = rotation_matrix(q)
    w_body = np.array([0.2, 0.3, 5.0])
    bd = box((0, 0, 0), (1.0, 2.0, 3.0), mass_kg=6.0, q=q, w=R @ w_body)
    I = np.array([bd.I1[0], bd.I2[0], bd.I3[0]])
    L0 = np.array([bd.Lx[0], bd.Ly[0], bd.Lz[0]])
    e0 = 0.5 * np.dot(I, w_body**2)
    dt = 2e-3  # |ω|·dt = 0.01 rad
    n = int(50 * 2 * math.pi / (5.0 * dt))
    worst = 0.0
    for _ in range(n):
        body_drift(bd, dt)
        wb = _body_omega(bd)
        worst = max(worst, abs(0.5 * np.dot(I, wb**2) - e0) / e0)
    # second-order symplectic splitting: the energy error is O((|ω|·dt)²) and bounded (no
    # drift); measured 2.3e-8 at |ω|dt = 0.01 over 50 turns
    assert worst < 1e-6
    w = np.array([bd.wx[0], bd.wy[0], bd.wz[0]])
    L = world_inertia(bd)[0] @ w
    # L is held exactly in the drift and ω derived from it: agreement to rounding
    np.testing.assert_allclose(L, L0, rtol=1e-12, atol=1e-12 * np.linalg.norm(L0))
    assert math.sqrt(bd.q0[0]**2 + bd.q1[0]**2 + bd.q2[0]**2 + bd.q3[0]**2) == \
        pytest.approx(1.0, abs=1e-14)


def test_axisymmetric_box_precesses_at_closed_form_rates():
    """hx = hy ≠ hz: the body-frame ω turns about the body axis 3 at Ω = (I3 − I1)/I1·ω3, and the
    symmetry axis turns about L at |L|/I1 (Euler's free symmetric top), over > 50 turns."""
    q = quat_from_axis_angle((0.3, -1.0, 0.4), 1.1)
    R = rotation_matrix(q)
    w_body = np.array([0.5, 0.0, 6.0])
    bd = box((0, 0, 0), (1.0, 1.0, 3.0), mass_kg=10.0, q=q, w=R @ w_body)
    I1, I3 = bd.I1[0], bd.I3[0]
    L = np.array([bd.Lx[0], bd.Ly[0], bd.Lz[0]])
    Lhat = L / np.linalg.norm(L)
    u = np.cross(Lhat, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(Lhat, u)
    omega_body = (I3 - I1) / I1 * w_body[2]
    omega_space = np.linalg.norm(L) / I1
    dt = 2.5e-3
    n = 28000  # 70 s: |Ω|·t = 336 rad (53 turns), the space precession 63 turns
    ph_b = [math.atan2(w_body[1], w_body[0])]
    e3 = R[:, 2]
    ph_s = [math.atan2(e3 @ v, e3 @ u)]
    cone = e3 @ Lhat
    for _ in range(n):
        body_drift(bd, dt)
        wb = _body_omega(bd)
        ph_b.append(math.atan2(wb[1], wb[0]))
        e3 = rotation_matrix((bd.q0[0], bd.q1[0], bd.q2[0], bd.q3[0]))[:, 2]
        ph_s.append(math.atan2(e3 @ v, e3 @ u))
    t = n * dt
    turned_b = np.unwrap(ph_b)[-1] - ph_b[0]
    turned_s = np.unwrap(ph_s)[-1] - ph_s[0]
    # O(dt²) phase-rate error of the splitting; measured relative errors 4e-8 (body) and 3e-7
    # (space) at |ω|dt = 0.015: the tolerance 1e-5 is 3e-3 rad after 336 rad
    assert turned_b == pytest.approx(omega_body * t, rel=1e-5)
    assert turned_s == pytest.approx(omega_space * t, rel=1e-5)
    assert e3 @ Lhat == pytest.approx(cone, abs=1e-6)  # nutation angle constant


# ------------------------------------------------------------------ 2. incline

def _box_on_incline(theta_deg, mu, beta_t):
    """A 1 × 0.4 × 1 m box of 100 kg flat on the plane y = 0 with gravity tilted by theta
    (the plane stays horizontal: x is downslope), normal springs preloaded."""
    th = math.radians(theta_deg)
    m = _model(kn=2e7, mu=mu, beta_n=0.3, beta_t=beta_t,
               gravity=(G * math.sin(th), -G * math.cos(th), 0.0))
    m.add_wall((0, 0, 0), (0, 1, 0), "rock")
    kn = 1e7  # pair value: two 2e7 springs in series
    delta = 100.0 * G * math.cos(th) / (4 * kn)
    m.add_bodies(box((0.0, 0.2 - delta, 0.0), (1.0, 0.4, 1.0), mass_kg=100.0))
    m.set_phase(dt_safety=0.2)
    return m, th


def test_box_sticks_on_incline_below_friction_angle():
    m, th = _box_on_incline(20.0, 0.5, 0.3)  # tan 20° = 0.36 < 0.5
    m.run(time_s=0.5)
    elastic = 100.0 * G * math.sin(th) / (4 * 1e7)  # static shear-spring deflection, 4 corners
    # sticking: the box moves only by its shear springs' deflection (the tipping moment adds
    # a little: measured 1.28×); sliding for 0.5 s would move it ~0.04 m, 2000× more
    assert abs(m.bodies.x[0]) < 2.0 * elastic
    assert abs(m.bodies.vx[0]) < 1e-4


def test_box_slides_on_incline_above_friction_angle():
    # no tangential dashpot: hooke_history's ledger books a slipping dashpot on top of the
    # Coulomb work (see the report), the closure would not hold with one
    m, th = _box_on_incline(35.0, 0.5, 0.0)  # tan 35° = 0.70 > 0.5
    m.energy()
    m.run(time_s=0.2)
    t1, v1, x1, f1 = m.time_s, m.bodies.vx[0], m.bodies.x[0], m.energy()["friction"]
    m.run(time_s=0.4)
    t2, v2, x2, f2 = m.time_s, m.bodies.vx[0], m.bodies.x[0], m.energy()["friction"]
    a = (v2 - v1) / (t2 - t1)
    a_exact = G * (math.sin(th) - 0.5 * math.cos(th))
    # from 0.2 s the corners' normal ringing (β_n = 0.3) has died out and each corner slides
    # at exactly μ·N: measured 1e-13 on a and on Coulomb's work μ·N·Δx, closure 4e-8
    assert a == pytest.approx(a_exact, rel=1e-6)
    assert f2 - f1 == pytest.approx(0.5 * 100.0 * G * math.cos(th) * (x2 - x1), rel=1e-6)
    assert m.energy()["closure_error"] < 1e-6


# ------------------------------------------------------------------ 3. box falling on an edge

def test_box_falling_on_edge_takes_rigid_body_impulse_and_spin():
    """A 1×1×0.5 m box turned 30° about z falls at 1 m/s onto its lowest edge (two corners),
    no gravity, friction high enough to stick, critically damped normal contact: a plastic
    impact about the edge conserves the angular momentum about the edge."""
    m = _model(kn=2e8, mu=2.0, beta_n=0.7, beta_t=0.7, gravity=(0.0, 0.0, 0.0))
    m.add_wall((0, 0, 0), (0, 1, 0), "rock")
    q = quat_from_axis_angle((0, 0, 1), math.radians(30.0))
    R = rotation_matrix(q)
    edge = R @ np.array([-0.5, -0.5, 0.0])  # lowest edge, relative to the centre
    r = -edge[:2]  # centre relative to the edge (x, y)
    mass, v0 = 100.0, 1.0
    m.add_bodies(box((0.0, r[1] + 1e-4, 0.0), (1.0, 1.0, 0.5), mass_kg=mass, q=q,
                     v=(0.0, -v0, 0.0)))
    m.set_phase(dt_safety=0.1)
    m.run(time_s=0.03)
    assert m.walls.fy[0] == 0.0  # the edge has left the wall
    Iz = m.bodies.I3[0]
    w = -mass * r[0] * v0 / (Iz + mass * (r @ r))
    v_after = w * np.array([-r[1], r[0]])
    impulse = mass * (v_after - np.array([0.0, -v0]))
    got = mass * (np.array([m.bodies.vx[0], m.bodies.vy[0]]) - np.array([0.0, -v0]))
    # finite contact (~3 ms, the box turns ~1e-3 rad meanwhile) and a dashpot that is not a
    # perfectly plastic impact (no tension cut-off: the dashpot holds the edge as it lifts):
    # measured 7e-6 on the spin, 4.5e-4 of |impulse| on the impulse
    assert m.bodies.wz[0] == pytest.approx(w, rel=1e-3)
    np.testing.assert_allclose(got, impulse, atol=5e-3 * np.linalg.norm(impulse))
    assert abs(m.bodies.wx[0]) < 1e-9 and abs(m.bodies.wy[0]) < 1e-9  # symmetric in z
    assert abs(m.bodies.vz[0]) < 1e-9


# ------------------------------------------------------------------ 4. sphere–box contact

def _brute_force_distance(p, c, R, h, n=81):
    """Signed distance of p from the box surface by dense sampling of its six faces."""
    g = np.linspace(-1.0, 1.0, n)
    u, v = np.meshgrid(g, g)
    u, v = u.ravel(), v.ravel()
    faces = []
    for k in range(3):
        a, b = [j for j in range(3) if j != k]
        for sgn in (-1.0, 1.0):
            f = np.zeros((u.size, 3))
            f[:, k] = sgn * h[k]
            f[:, a] = u * h[a]
            f[:, b] = v * h[b]
            faces.append(f)
    pts = c + np.vstack(faces) @ R.T
    d = np.sqrt(((pts - p) ** 2).sum(axis=1)).min()
    local = R.T @ (p - c)
    inside = np.all(np.abs(local) <= h)
    return -d if inside else d, 2.0 * h.max() / (n - 1)


def test_closest_point_on_box_equals_brute_force():
    rng = np.random.default_rng(7)
    regions = set()
    for _ in range(4):
        h = rng.uniform(0.2, 1.0, 3)
        c = rng.normal(size=3)
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = rotation_matrix(q)
        for _ in range(40):
            local = rng.uniform(-1.6, 1.6, 3) * h
            regions.add(int((np.abs(local) > h).sum()))  # 0 inside, 1 face, 2 edge, 3 corner
            p = c + R @ local
            cpx, cpy, cpz, nx, ny, nz, sd = box_closest_point(*p, *c, *q, *h)
            cp = np.array([cpx, cpy, cpz])
            ref, spacing = _brute_force_distance(p, c, R, h)
            # the kernel's point is on the surface and exact: the sampled minimum is no closer,
            # and no farther than half a sample diagonal
            assert np.all(np.abs(R.T @ (cp - c)) <= h * (1 + 1e-12))
            assert abs(np.linalg.norm(p - cp)) == pytest.approx(abs(sd), abs=1e-12)
            assert abs(sd) <= abs(ref) + 1e-12
            assert abs(sd) >= abs(ref) - spacing
            assert math.copysign(1.0, sd) == math.copysign(1.0, ref)
            # the normal points from the surface towards an outside point
            if sd > 0:
                np.testing.assert_allclose([nx, ny, nz], (p - cp) / sd, atol=1e-12)
    assert regions == {0, 1, 2, 3}


@pytest.mark.parametrize("turned", [False, True])
def test_sphere_bounces_on_box_face_as_damped_oscillator(turned):
    """A sphere hits a free box's face head-on (no gravity): contact time π/(ω0·sqrt(1 − β²)),
    restitution exp(−βπ/sqrt(1 − β²)), ω0 = sqrt(k/m*), m* of the pair (hooke_history's
    dashpot m*·γ·v with γ = 2β·sqrt(k/m*) is a damping ratio β)."""
    beta, v0, rs, ms, mb = 0.3, 1.0, 0.1, 8.0, 50.0
    m = _model(kn=2e6, beta_n=beta, gravity=(0.0, 0.0, 0.0))
    q = quat_from_axis_angle((1.0, 0.4, -0.3), 0.9) if turned else (1.0, 0.0, 0.0, 0.0)
    n = rotation_matrix(q) @ np.array([0.0, 1.0, 0.0])  # the face's normal
    c = np.array([0.3, 0.2, -0.1])
    m.add_bodies(box(c, (1.0, 1.0, 1.0), mass_kg=mb, q=q))
    x0 = c + n * (0.5 + rs + 2e-3)
    m.add_spheres(*x0, rs, 1.0, "rock", v=tuple(-v0 * n), mass_kg=ms)
    k = 1e6
    mstar = ms * mb / (ms + mb)
    w0 = math.sqrt(k / mstar)
    tc = math.pi / (w0 * math.sqrt(1 - beta**2))
    m.set_phase(dt_s=tc / 400)

    def gap():
        return (np.array([m.s.x[0], m.s.y[0], m.s.z[0]])
                - np.array([m.bodies.x[0], m.bodies.y[0], m.bodies.z[0]])) @ n - 0.5 - rs

    def vrel():
        return (np.array([m.s.vx[0], m.s.vy[0], m.s.vz[0]])
                - np.array([m.bodies.vx[0], m.bodies.vy[0], m.bodies.vz[0]])) @ n

    t_prev, g_prev, t_in = 0.0, gap(), None
    while True:
        m.run(steps=1)
        g = gap()
        if t_in is None and g < 0.0:
            t_in = t_prev + (m.time_s - t_prev) * g_prev / (g_prev - g)
        if t_in is not None and g >= 0.0:
            t_out = t_prev + (m.time_s - t_prev) * g_prev / (g_prev - g)
            break
        t_prev, g_prev = m.time_s, g
    m.run(steps=5)
    # 400 steps per contact: the crossings are interpolated, the dashpot sees the half-step
    # velocity of velocity Verlet (an O(dt) lag): measured 0.11 % on the time, 0.36 % on e
    assert t_out - t_in == pytest.approx(tc, rel=3e-3)
    assert vrel() / v0 == pytest.approx(math.exp(-beta * math.pi / math.sqrt(1 - beta**2)),
                                         rel=1e-2)
    p = ms * np.array([m.s.vx[0], m.s.vy[0], m.s.vz[0]]) + mb * np.array(
        [m.bodies.vx[0], m.bodies.vy[0], m.bodies.vz[0]])
    np.testing.assert_allclose(p, -ms * v0 * n, atol=1e-9)  # action = reaction
    assert np.linalg.norm([m.bodies.wx[0], m.bodies.wy[0], m.bodies.wz[0]]) < 1e-9  # central


# ------------------------------------------------------------------ 5. rigid sphere, locks

def _rigid_sphere_on_plane(v, w, **mat):
    m = _model(kn=2e8, beta_n=0.3, beta_t=0.3, **mat)
    m.add_wall((0, 0, 0), (0, 1, 0), "rock")
    mass, R = 100.0, 0.5
    m.add_bodies(rigid_sphere((0.0, R - mass * G / 1e8, 0.0), R, mass_kg=mass, v=v, w=w))
    m.set_phase(dt_safety=0.2)
    return m, mass, R


def test_rigid_sphere_slides_then_rolls():
    """Thrown sliding at v0 without spin: friction μ·m·g brings it to rolling at 5/7·v0 after
    2·v0/(7·μ·g), dissipating m·v0²/7 (solid sphere, I = 2/5·m·R²)."""
    v0 = 2.0
    m, mass, R = _rigid_sphere_on_plane((v0, 0.0, 0.0), (0.0, 0.0, 0.0), mu=0.3)
    m.run(time_s=0.5)  # rolling from 0.194 s
    # the shear spring's ring at the end of slip is damped out (β_t = 0.3) by 0.5 s: measured
    # 4e-13 on v and ω·R; the friction ledger (Coulomb cap's book-keeping, first order in dt)
    # measured 2.3e-4
    assert m.bodies.vx[0] == pytest.approx(5.0 / 7.0 * v0, rel=1e-6)
    assert -m.bodies.wz[0] * R == pytest.approx(m.bodies.vx[0], rel=1e-6)
    assert m.energy()["friction"] == pytest.approx(mass * v0**2 / 7.0, rel=3e-3)


def test_rigid_sphere_rolling_resistance_decelerates_at_five_sevenths_mu_r_g():
    v0, R = 2.0, 0.5
    m, mass, R = _rigid_sphere_on_plane((v0, 0.0, 0.0), (0.0, 0.0, -v0 / R), mu=0.5,
                                        mu_r=0.05)
    m.run(time_s=0.2)
    t1, v1 = m.time_s, m.bodies.vx[0]
    m.run(time_s=0.4)
    a = (m.bodies.vx[0] - v1) / (m.time_s - t1)
    # full rolling moment μ_r·R·F_n: a = M·R/(I + m·R²) = 5/7·μ_r·g once F_n's ring (β = 0.3)
    # has died out by 0.2 s: measured 3e-12
    assert -a == pytest.approx(5.0 / 7.0 * 0.05 * G, rel=1e-6)


def test_locked_body_hit_off_plane_keeps_z_and_spins_about_z_only():
    """A box locked to its plane (LOCK_Z_TRANSLATION | LOCK_XY_ROTATION) hit off-centre by a
    sphere moving partly along z: z, vz and the x, y rotations stay zero; the system's
    momentum in x, y and angular momentum about z (the constraint forces are along z, its
    moments about x and y) are conserved."""
    m = _model(kn=2e6, mu=0.5, beta_n=0.2, gravity=(0.0, 0.0, 0.0))
    lock = st.LOCK_Z_TRANSLATION | st.LOCK_XY_ROTATION
    mb, ms, rs = 50.0, 5.0, 0.1
    m.add_bodies(box((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), mass_kg=mb, lock=lock))
    m.add_spheres(0.5 + rs + 1e-3, 0.3, 0.2, rs, 1.0, "rock", v=(-2.0, 0.0, 0.5), mass_kg=ms)

    def totals():
        s, b = m.s, m.bodies
        p = ms * np.array([s.vx[0], s.vy[0]]) + mb * np.array([b.vx[0], b.vy[0]])
        lz = (ms * (s.x[0] * s.vy[0] - s.y[0] * s.vx[0]) + 0.4 * ms * rs**2 * s.wz[0]
              + mb * (b.x[0] * b.vy[0] - b.y[0] * b.vx[0]) + b.Lz[0])
        return p, lz

    p0, lz0 = totals()
    m.set_phase(dt_safety=0.2)
    m.run(time_s=0.05)
    b = m.bodies
    assert b.z[0] == 0.0 and b.vz[0] == 0.0
    assert b.Lx[0] == 0.0 and b.Ly[0] == 0.0 and b.wx[0] == 0.0 and b.wy[0] == 0.0
    assert b.q1[0] == 0.0 and b.q2[0] == 0.0
    assert abs(b.wz[0]) > 0.1  # it was hit off-centre: it spins
    p, lz = totals()
    np.testing.assert_allclose(p, p0, atol=1e-9)
    # the sphere's friction acts at r_i from its centre (LAMMPS), its reaction at the box's
    # closest point: the levers differ by the overlap δ, so L_z is kept to within
    # μ·|Δp_sphere|·δ_max (δ_max = v·sqrt(m*/k)); measured 1.2e-3 against a bound of 0.04
    dp = ms * np.linalg.norm([m.s.vx[0] + 2.0, m.s.vy[0], m.s.vz[0] - 0.5])
    bound = 0.5 * dp * 2.0 * math.sqrt(ms * mb / (ms + mb) / 1e6)
    assert abs(lz - lz0) < bound


# ------------------------------------------------------------------ energy, bodies.py

@pytest.mark.parametrize("mu, tol", [(0.0, 2e-3), (0.3, 2e-2)])
def test_energy_ledger_closes_for_tumbling_box_and_sphere(mu, tol):
    """An undamped box dropped turned on a plane, a sphere falling on it: kinetic + gravity +
    stored springs (body_contact_elastic_energy) + friction + released springs stays constant
    through corner impacts and the sphere–box contact."""
    m = _model(kn=2e7, mu=mu)
    m.add_wall((0, 0, 0), (0, 1, 0), "rock")
    q = quat_mul(quat_from_axis_angle((0, 0, 1), 0.4), quat_from_axis_angle((1, 0, 0), 0.3))
    m.add_bodies(box((0.0, 0.9, 0.0), (1.0, 0.6, 0.8), mass_kg=100.0, q=q, v=(0.5, 0.0, 0.0),
                     w=(0.0, 1.0, 0.0)))
    m.add_spheres(0.1, 1.8, 0.05, 0.1, 2500.0, "rock")
    m.set_phase(dt_safety=0.2)
    m.energy()
    worst = 0.0
    for _ in range(30):
        m.run(time_s=0.02)
        worst = max(worst, m.energy()["closure_error"])
    # frictionless: velocity Verlet's O(dt²) energy error in stiff contacts, measured 5e-4 to
    # 1e-3; with friction the Coulomb cap's ledger (kernels/contacts.py) is first order in dt:
    # measured 1.0 % at safety 0.2 (0.26 % at 0.05; a sphere alone on a wall: 3 %)
    assert worst < tol


def test_bodies_inertia_bounds_and_validation():
    b = box((0, 0, 0), (1.0, 2.0, 3.0), density_kg_m3=1000.0)
    assert b.m[0] == pytest.approx(6000.0)
    assert (b.I1[0], b.I2[0], b.I3[0]) == pytest.approx((6500.0, 5000.0, 2500.0))
    s = rigid_sphere((0, 0, 0), 0.5, mass_kg=10.0)
    assert s.I1[0] == pytest.approx(0.4 * 10.0 * 0.25)
    both = st.concat(b, s)
    np.testing.assert_allclose(bounding_radius(both), [math.sqrt(0.25 + 1 + 2.25), 0.5])
    k = 1e7
    expect = min(math.sqrt(6000 / (8 * k)), math.sqrt(2500 / (8 * k * 3.5)),
                 math.sqrt(10 / (8 * k)), math.sqrt(1.0 / (8 * k * 0.25)))
    assert critical_dt(both, k) == pytest.approx(expect)
    with pytest.raises(ValueError, match="size.b"):
        box((0, 0, 0), (1.0, -2.0, 3.0), mass_kg=1.0)
    with pytest.raises(ValueError, match="exactly one"):
        box((0, 0, 0), (1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="radius"):
        rigid_sphere((0, 0, 0), 0.0, mass_kg=1.0)
    with pytest.raises(ValueError, match="LOCK_XY_ROTATION"):
        box((0, 0, 0), (1, 1, 1), mass_kg=1.0, lock=st.LOCK_XY_ROTATION, w=(1.0, 0.0, 0.0))


def test_kick_respects_locks_and_fixed_bodies():
    bd = st.concat(box((0, 0, 0), (1, 1, 1), mass_kg=2.0, lock=3),
                   box((0, 0, 0), (1, 1, 1), mass_kg=2.0, fixed=True, v=(1.0, 0, 0)))
    for f in ("fx", "fy", "fz", "tx", "ty", "tz"):
        getattr(bd, f)[:] = 4.0
    body_kick(bd, 0.5)
    assert (bd.vx[0], bd.vy[0], bd.vz[0]) == (1.0, 1.0, 0.0)
    assert (bd.Lx[0], bd.Ly[0], bd.Lz[0]) == (0.0, 0.0, 2.0)
    assert bd.wz[0] == pytest.approx(2.0 / bd.I3[0])
    assert (bd.vx[1], bd.vy[1], bd.Lz[1]) == (1.0, 0.0, 0.0)
