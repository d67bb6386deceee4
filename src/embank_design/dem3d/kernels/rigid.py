"""Rigid bodies (the block): exact boxes and spheres, their contacts and their motion.

Notes
-----
Orientation. A body's unit quaternion q = (q0, q1, q2, q3), scalar first, maps body to world:
x_world = c + R(q)·x_body. The integrated rotational state is the angular momentum L about the
centre of mass in the world frame; the angular velocity is derived, ω = R·diag(1/I)·Rᵀ·L.

Free rotation (`body_drift`): NO_SQUISH (Miller et al. 2002), the quaternion form of the
symmetric splitting of Dullweber, Leimkuhler & McLachlan (1997). The kinetic energy
H = Σ π_k²/(2 I_k) (π = Rᵀ L, body frame) is split into its three terms; each is a rotation about
one body axis at the rate π_k/I_k, solved exactly; the composition over dt is

    R3(dt/2) R2(dt/2) R1(dt) R2(dt/2) R3(dt/2)

(body axis k by θ = τ·π_k/I_k: q ← q ⊗ (cos θ/2, sin θ/2·e_k), π ← Rot_k(θ)ᵀ π). It is
symplectic, time-reversible and second order; each sub-step keeps |q| and the world L exactly
(|q| is renormalised against rounding), and the energy error stays bounded (no drift) over long
runs. A body locked to rotation about world z (LOCK_XY_ROTATION) turns by ω_z·dt about z with
ω_z = L_z / I_zz, I_zz = Σ_k I_k·R_zk² (constant under such a rotation); L_x = L_y = 0. A fixed
body (inv_m = 0) moves at its prescribed v and ω: x += v·dt, q ← (cos θ/2, sin θ/2·ω̂) ⊗ q with
θ = |ω|·dt.

Sphere–body contacts. Box: the contact point cp is the point of the box closest to the sphere
centre (body frame, clamp to ±h: faces, edges, corners exactly); a centre inside the box is
pushed out of the nearest face (normal of that face, overlap r + depth). With n the unit normal
(from the box to the sphere) and sd the signed distance of the centre from the surface (< 0
inside), the law of kernels/contacts.py gets d = n·(ρ + sd) and radsum = r + ρ with the notional
length ρ = 2·min(hx, hy, hz): the overlap radsum − |d| = r − sd is the true one and |d| ≥ min h
> 0 even for a centre deep inside (hooke_history uses |d| only through the overlap; its normal,
relative velocity and torque use the direction of d alone). Rigid sphere body: centre to centre,
d = x_i − c_b, radsum = r_i + R_b, as two spheres. Relative velocity at contact
v_i − (v_b + ω_b × (cp − c_b)), rolling term r_i·ω_i (r_i·ω_i + R_b·ω_b for a rigid sphere);
m_eff = m_i·m_b/(m_i + m_b) (the moving one's mass if the other is fixed). The sphere gets F,
torque −r_i·tor (LAMMPS) and the rolling moment M; the body gets −F at cp, torque
(cp − c_b) × (−F), and −M. Rolling resistance (kernels/rolling.py, Ai et al. 2011) with
R* = r_i for a box (a box face is locally a plane), the pair's R* for a rigid sphere.

Body–wall contacts. A box touches a plane with each of its 8 corners that is behind it
(signed distance sd = (corner − p)·n < 0) while its centre is in front (sd_c > 0): a corner is a
point contact, given to the law as d = n·(ρ + sd), radsum = ρ with ρ = max(hx, hy, hz) (overlap
−sd), no rolling term, m_eff = m_b for every corner (LAMMPS fix wall/gran uses the particle's own
mass; a face landing on 4 corners therefore sees 2× the damping ratio of one corner, and a
damping ratio β gives the face a restitution of a 2β-damped oscillator). The force acts at the
corner: torque (corner − c_b) × F. A rigid sphere touches a plane as a sphere does (centre
closer than R on either side, LAMMPS fix wall/gran; history slot 0) with rolling resistance
(R* = R). Wall velocity counts in the relative velocity; the wall's reaction −F is summed into
walls.fx/fy/fz. A body locked to the plane z = const (LOCK_Z_TRANSLATION) ignores walls whose
normal is along z: such a wall can only be the symmetry plane through the body (DESIGN §2), and
its friction would be spurious.

History: nb.bs[i, b, 0:3] shear, 3:6 rolling moment; nb.bw[b, w, corner, 0:6]. A history that
stops touching is zeroed and its stored springs (0.5·kt·|s|² + 0.5·|M|²/k_r) are booked as
released energy. Ledger: friction → E_FRICTION, contact dashpots → E_VISCOUS_BODY, rolling
plastic work → E_ROLLING, rolling dashpot → E_VISCOUS, released springs → E_CONTACT_LOSS.

References
----------
Miller, T. F., Eleftheriou, M., Pattnaik, P., Ndirango, A., Newns, D., Martyna, G. J. (2002).
Symplectic quaternion scheme for biophysical molecular dynamics. J. Chem. Phys. 116(20),
8649–8659. doi:10.1063/1.1473654
Dullweber, A., Leimkuhler, B., McLachlan, R. (1997). Symplectic splitting methods for rigid
body molecular dynamics. J. Chem. Phys. 107(15), 5840–5851. doi:10.1063/1.474310
Cundall, P. A., Strack, O. D. L. (1979). Géotechnique 29(1), 47–65. doi:10.1680/geot.1979.29.1.47
Ai, J., Chen, J.-F., Rotter, J. M., Ooi, J. Y. (2011). Powder Technol. 206(3), 269–282.
doi:10.1016/j.powtec.2010.09.030
LAMMPS fix_wall_gran.cpp, pair_gran_hooke_history.cpp (29 Sep 2021 release).
"""

import math

import numba

from embank_design.dem3d.kernels.contacts import damping_rate, hooke_history
from embank_design.dem3d.kernels.rolling import rolling_constants, rolling_moment
from embank_design.dem3d.state import (BODY_BOX, E_CONTACT_LOSS, E_FRICTION, E_ROLLING,
                                       E_VISCOUS, E_VISCOUS_BODY, LOCK_XY_ROTATION,
                                       LOCK_Z_TRANSLATION)

_INF = math.inf


# ---------------------------------------------------------------- quaternion arithmetic

@numba.njit(cache=True, inline="always")
def quat_mul(a0, a1, a2, a3, b0, b1, b2, b3):
    """Hamilton product a ⊗ b (R(a ⊗ b) = R(a)·R(b))."""
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


@numba.njit(cache=True, inline="always")
def quat_rotate(q0, q1, q2, q3, vx, vy, vz):
    """R(q)·v (body → world)."""
    return ((1.0 - 2.0 * (q2 * q2 + q3 * q3)) * vx + 2.0 * (q1 * q2 - q0 * q3) * vy
            + 2.0 * (q1 * q3 + q0 * q2) * vz,
            2.0 * (q1 * q2 + q0 * q3) * vx + (1.0 - 2.0 * (q1 * q1 + q3 * q3)) * vy
            + 2.0 * (q2 * q3 - q0 * q1) * vz,
            2.0 * (q1 * q3 - q0 * q2) * vx + 2.0 * (q2 * q3 + q0 * q1) * vy
            + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * vz)


@numba.njit(cache=True, inline="always")
def quat_rotate_t(q0, q1, q2, q3, vx, vy, vz):
    """R(q)ᵀ·v (world → body)."""
    return quat_rotate(q0, -q1, -q2, -q3, vx, vy, vz)


@numba.njit(cache=True, inline="always")
def _omega_from_L(q0, q1, q2, q3, Lx, Ly, Lz, I1, I2, I3, lock):
    """World angular velocity of a body from its world angular momentum [rad/s]."""
    if lock & LOCK_XY_ROTATION:
        # third row of R: the world z axis in body coordinates
        r1 = 2.0 * (q1 * q3 - q0 * q2)
        r2 = 2.0 * (q2 * q3 + q0 * q1)
        r3 = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        izz = I1 * r1 * r1 + I2 * r2 * r2 + I3 * r3 * r3
        return 0.0, 0.0, Lz / izz
    p1, p2, p3 = quat_rotate_t(q0, q1, q2, q3, Lx, Ly, Lz)
    return quat_rotate(q0, q1, q2, q3, p1 / I1, p2 / I2, p3 / I3)


@numba.njit(cache=True, inline="always")
def _free_rotor_substep(q0, q1, q2, q3, p1, p2, p3, axis, theta):
    """Exact flow of H_k = π_k²/(2 I_k): turn by theta about body axis `axis` (0, 1, 2)."""
    c = math.cos(theta)
    s = math.sin(theta)
    ch = math.cos(0.5 * theta)
    sh = math.sin(0.5 * theta)
    if axis == 0:
        q0, q1, q2, q3 = quat_mul(q0, q1, q2, q3, ch, sh, 0.0, 0.0)
        p2, p3 = c * p2 + s * p3, -s * p2 + c * p3
    elif axis == 1:
        q0, q1, q2, q3 = quat_mul(q0, q1, q2, q3, ch, 0.0, sh, 0.0)
        p3, p1 = c * p3 + s * p1, -s * p3 + c * p1
    else:
        q0, q1, q2, q3 = quat_mul(q0, q1, q2, q3, ch, 0.0, 0.0, sh)
        p1, p2 = c * p1 + s * p2, -s * p1 + c * p2
    return q0, q1, q2, q3, p1, p2, p3


# ---------------------------------------------------------------- motion

@numba.njit(cache=True)
def body_zero_forces(bd, gx, gy, gz):
    """f = m·g (0 for a fixed body) [N], t = 0."""
    for b in range(bd.x.shape[0]):
        if bd.inv_m[b] > 0.0:
            bd.fx[b] = bd.m[b] * gx
            bd.fy[b] = bd.m[b] * gy
            bd.fz[b] = bd.m[b] * gz
        else:
            bd.fx[b] = 0.0
            bd.fy[b] = 0.0
            bd.fz[b] = 0.0
        bd.tx[b] = 0.0
        bd.ty[b] = 0.0
        bd.tz[b] = 0.0


@numba.njit(cache=True)
def body_kick(bd, h):
    """v += h·f/m, L += h·t (locks respected, fixed bodies untouched), then ω from L and q.
    h [s]."""
    for b in range(bd.x.shape[0]):
        if bd.inv_m[b] == 0.0:
            continue
        lock = bd.lock[b]
        bd.vx[b] += h * bd.fx[b] * bd.inv_m[b]
        bd.vy[b] += h * bd.fy[b] * bd.inv_m[b]
        if lock & LOCK_Z_TRANSLATION:
            bd.vz[b] = 0.0
        else:
            bd.vz[b] += h * bd.fz[b] * bd.inv_m[b]
        if lock & LOCK_XY_ROTATION:
            bd.Lx[b] = 0.0
            bd.Ly[b] = 0.0
        else:
            bd.Lx[b] += h * bd.tx[b]
            bd.Ly[b] += h * bd.ty[b]
        bd.Lz[b] += h * bd.tz[b]
        bd.wx[b], bd.wy[b], bd.wz[b] = _omega_from_L(
            bd.q0[b], bd.q1[b], bd.q2[b], bd.q3[b], bd.Lx[b], bd.Ly[b], bd.Lz[b],
            bd.I1[b], bd.I2[b], bd.I3[b], lock)


@numba.njit(cache=True)
def body_drift(bd, dt):
    """x += v·dt; q over dt with L held fixed (NO_SQUISH, see the module notes); ω from L and
    the new q. dt [s]."""
    for b in range(bd.x.shape[0]):
        bd.x[b] += bd.vx[b] * dt
        bd.y[b] += bd.vy[b] * dt
        bd.z[b] += bd.vz[b] * dt
        q0, q1, q2, q3 = bd.q0[b], bd.q1[b], bd.q2[b], bd.q3[b]
        lock = bd.lock[b]
        if bd.inv_m[b] == 0.0:
            wm = math.sqrt(bd.wx[b] ** 2 + bd.wy[b] ** 2 + bd.wz[b] ** 2)
            if wm > 0.0:
                sh = math.sin(0.5 * wm * dt) / wm
                q0, q1, q2, q3 = quat_mul(math.cos(0.5 * wm * dt), sh * bd.wx[b],
                                          sh * bd.wy[b], sh * bd.wz[b], q0, q1, q2, q3)
        elif lock & LOCK_XY_ROTATION:
            wz = _omega_from_L(q0, q1, q2, q3, 0.0, 0.0, bd.Lz[b], bd.I1[b], bd.I2[b],
                               bd.I3[b], lock)[2]
            th = 0.5 * wz * dt
            q0, q1, q2, q3 = quat_mul(math.cos(th), 0.0, 0.0, math.sin(th), q0, q1, q2, q3)
        else:
            I1, I2, I3 = bd.I1[b], bd.I2[b], bd.I3[b]
            p1, p2, p3 = quat_rotate_t(q0, q1, q2, q3, bd.Lx[b], bd.Ly[b], bd.Lz[b])
            hdt = 0.5 * dt
            q0, q1, q2, q3, p1, p2, p3 = _free_rotor_substep(q0, q1, q2, q3, p1, p2, p3,
                                                             2, hdt * p3 / I3)
            q0, q1, q2, q3, p1, p2, p3 = _free_rotor_substep(q0, q1, q2, q3, p1, p2, p3,
                                                             1, hdt * p2 / I2)
            q0, q1, q2, q3, p1, p2, p3 = _free_rotor_substep(q0, q1, q2, q3, p1, p2, p3,
                                                             0, dt * p1 / I1)
            q0, q1, q2, q3, p1, p2, p3 = _free_rotor_substep(q0, q1, q2, q3, p1, p2, p3,
                                                             1, hdt * p2 / I2)
            q0, q1, q2, q3, p1, p2, p3 = _free_rotor_substep(q0, q1, q2, q3, p1, p2, p3,
                                                             2, hdt * p3 / I3)
        qn = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        bd.q0[b] = q0 * qn
        bd.q1[b] = q1 * qn
        bd.q2[b] = q2 * qn
        bd.q3[b] = q3 * qn
        if bd.inv_m[b] > 0.0:
            bd.wx[b], bd.wy[b], bd.wz[b] = _omega_from_L(
                bd.q0[b], bd.q1[b], bd.q2[b], bd.q3[b], bd.Lx[b], bd.Ly[b], bd.Lz[b],
                bd.I1[b], bd.I2[b], bd.I3[b], lock)


# ---------------------------------------------------------------- geometry

@numba.njit(cache=True, inline="always")
def box_closest_point(px, py, pz, cx, cy, cz, q0, q1, q2, q3, hx, hy, hz):
    """The point of a box closest to the point p, the unit normal out of the box there, and the
    signed distance of p from the box's surface (< 0 inside: the nearest face's point, normal
    and depth) [m]. Returns (cp (3), n (3), sd)."""
    lx, ly, lz = quat_rotate_t(q0, q1, q2, q3, px - cx, py - cy, pz - cz)
    kx = min(max(lx, -hx), hx)
    ky = min(max(ly, -hy), hy)
    kz = min(max(lz, -hz), hz)
    ex = lx - kx
    ey = ly - ky
    ez = lz - kz
    dist2 = ex * ex + ey * ey + ez * ez
    if dist2 > 0.0:
        dist = math.sqrt(dist2)
        nlx, nly, nlz = ex / dist, ey / dist, ez / dist
        sd = dist
    else:
        # inside (or on the surface): out of the nearest face
        fx = hx - abs(lx)
        fy = hy - abs(ly)
        fz = hz - abs(lz)
        nlx = 0.0
        nly = 0.0
        nlz = 0.0
        if fx <= fy and fx <= fz:
            nlx = 1.0 if lx >= 0.0 else -1.0
            kx = nlx * hx
            sd = -fx
        elif fy <= fz:
            nly = 1.0 if ly >= 0.0 else -1.0
            ky = nly * hy
            sd = -fy
        else:
            nlz = 1.0 if lz >= 0.0 else -1.0
            kz = nlz * hz
            sd = -fz
    ax, ay, az = quat_rotate(q0, q1, q2, q3, kx, ky, kz)
    nx, ny, nz = quat_rotate(q0, q1, q2, q3, nlx, nly, nlz)
    return cx + ax, cy + ay, cz + az, nx, ny, nz, sd


@numba.njit(cache=True, inline="always")
def _sphere_body_geometry(s, bd, i, b):
    """(d (3), rsq, radsum, arm = cp − c_b (3), touching) of sphere i and body b, as the module
    notes give them to hooke_history."""
    ri = s.r[i]
    if bd.shape[b] == BODY_BOX:
        cpx, cpy, cpz, nx, ny, nz, sd = box_closest_point(
            s.x[i], s.y[i], s.z[i], bd.x[b], bd.y[b], bd.z[b], bd.q0[b], bd.q1[b],
            bd.q2[b], bd.q3[b], bd.hx[b], bd.hy[b], bd.hz[b])
        rho = 2.0 * min(bd.hx[b], min(bd.hy[b], bd.hz[b]))
        lev = rho + sd
        dx, dy, dz = nx * lev, ny * lev, nz * lev
        return (dx, dy, dz, lev * lev, ri + rho, cpx - bd.x[b], cpy - bd.y[b],
                cpz - bd.z[b], sd < ri)
    dx = s.x[i] - bd.x[b]
    dy = s.y[i] - bd.y[b]
    dz = s.z[i] - bd.z[b]
    rsq = dx * dx + dy * dy + dz * dz
    radsum = ri + bd.hx[b]
    touching = rsq < radsum * radsum and rsq > 0.0
    k = bd.hx[b] / math.sqrt(rsq) if rsq > 0.0 else 0.0
    return dx, dy, dz, rsq, radsum, dx * k, dy * k, dz * k, touching


@numba.njit(cache=True, inline="always")
def _rolling_pair(s, bd, i, b, kt, beta_r):
    """(k_r, R*, C_r) of sphere i on body b (a box face is a plane to the sphere)."""
    ri = s.r[i]
    mi = s.m[i]
    Ii = 0.4 * mi * ri * ri
    if bd.shape[b] == BODY_BOX or bd.inv_m[b] == 0.0:
        rj = bd.hx[b] if bd.shape[b] != BODY_BOX else _INF
        return rolling_constants(kt, ri, rj, Ii, _INF, mi, _INF, beta_r)
    return rolling_constants(kt, ri, bd.hx[b], Ii, bd.I1[b], mi, bd.m[b], beta_r)


@numba.njit(cache=True, inline="always")
def _release(h, kt, kr, ledger):
    """Zero a 6-slot history, booking its stored springs as released energy."""
    e = 0.5 * kt * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
    if kr > 0.0:
        e += 0.5 * (h[3] * h[3] + h[4] * h[4] + h[5] * h[5]) / kr
    if e != 0.0:
        ledger[E_CONTACT_LOSS] += e
    for k in range(6):
        h[k] = 0.0


# ---------------------------------------------------------------- contacts

@numba.njit(cache=True)
def body_contacts(s, bd, walls, nb, mats, dt, rot_mode, ledger, upd=1):
    """Sphere–body and body–wall contacts (module notes): forces and torques added to s, bd
    and the walls' reactions, histories in nb.bs and nb.bw, dissipation into the ledger.
    dt [s]; rot_mode ROTATE_* of kernels/contacts.py; upd = 0: a setup evaluation that leaves
    the histories' increments and the ledger alone (as hooke_history's upd)."""
    n_body = bd.x.shape[0]
    n_wall = walls.px.shape[0]
    for b in range(n_body):
        ab = bd.mat[b]
        fixed_b = bd.inv_m[b] == 0.0
        for k in range(nb.body_start[b], nb.body_start[b + 1]):
            i = nb.body_i[k]
            ai = s.mat[i]
            h = nb.bs[i, b]
            kt = mats.kt[ai, ab]
            mu_r = mats.mu_r[ai, ab]
            fixed_i = s.inv_m[i] == 0.0
            dx, dy, dz, rsq, radsum, ax, ay, az, touching = _sphere_body_geometry(s, bd, i, b)
            if not touching or (fixed_i and fixed_b):
                if upd and (h[0] != 0.0 or h[1] != 0.0 or h[2] != 0.0 or h[3] != 0.0
                            or h[4] != 0.0 or h[5] != 0.0):
                    kr = _rolling_pair(s, bd, i, b, kt, 0.0)[0] if mu_r > 0.0 else 0.0
                    _release(h, kt, kr, ledger)
                continue
            if fixed_b:
                m_eff = s.m[i]
            elif fixed_i:
                m_eff = bd.m[b]
            else:
                m_eff = s.m[i] * bd.m[b] / (s.m[i] + bd.m[b])
            kn = mats.kn[ai, ab]
            gn = damping_rate(mats.beta_n[ai, ab], mats.gamma_n[ai, ab], kn, m_eff)
            gt = damping_rate(mats.beta_t[ai, ab], mats.gamma_t[ai, ab], kt, m_eff)
            ri = s.r[i]
            vbx = bd.vx[b] + bd.wy[b] * az - bd.wz[b] * ay
            vby = bd.vy[b] + bd.wz[b] * ax - bd.wx[b] * az
            vbz = bd.vz[b] + bd.wx[b] * ay - bd.wy[b] * ax
            wrx = ri * s.wx[i]
            wry = ri * s.wy[i]
            wrz = ri * s.wz[i]
            if bd.shape[b] != BODY_BOX:
                vbx, vby, vbz = bd.vx[b], bd.vy[b], bd.vz[b]
                wrx += bd.hx[b] * bd.wx[b]
                wry += bd.hx[b] * bd.wy[b]
                wrz += bd.hx[b] * bd.wz[b]
            fx, fy, fz, t1, t2, t3, s1, s2, s3, e_fric, e_visc, fn = hooke_history(
                dx, dy, dz, rsq, radsum, s.vx[i] - vbx, s.vy[i] - vby, s.vz[i] - vbz,
                wrx, wry, wrz, m_eff, kn, kt, gn, gt, mats.mu[ai, ab], h[0], h[1], h[2],
                rot_mode, upd, dt)
            h[0] = s1
            h[1] = s2
            h[2] = s3
            if upd:
                ledger[E_FRICTION] += e_fric
                ledger[E_VISCOUS_BODY] += e_visc
            mx = 0.0
            my = 0.0
            mz = 0.0
            if mu_r > 0.0:
                kr, rstar, cr = _rolling_pair(s, bd, i, b, kt, mats.beta_r[ai, ab])
                rinv = 1.0 / math.sqrt(rsq)
                mx, my, mz, m1, m2, m3, e_pl, e_rv = rolling_moment(
                    dx * rinv, dy * rinv, dz * rinv, s.wx[i] - bd.wx[b], s.wy[i] - bd.wy[b],
                    s.wz[i] - bd.wz[b], h[3], h[4], h[5], kr, mu_r * rstar * fn, cr, dt)
                if upd:
                    h[3] = m1
                    h[4] = m2
                    h[5] = m3
                    ledger[E_ROLLING] += e_pl
                    ledger[E_VISCOUS] += e_rv
            s.fx[i] += fx
            s.fy[i] += fy
            s.fz[i] += fz
            s.tx[i] += mx - ri * t1
            s.ty[i] += my - ri * t2
            s.tz[i] += mz - ri * t3
            bd.fx[b] -= fx
            bd.fy[b] -= fy
            bd.fz[b] -= fz
            bd.tx[b] -= ay * fz - az * fy + mx
            bd.ty[b] -= az * fx - ax * fz + my
            bd.tz[b] -= ax * fy - ay * fx + mz
        for w in range(n_wall):
            _body_wall(bd, walls, nb, mats, dt, rot_mode, ledger, b, w, upd)


@numba.njit(cache=True, inline="always")
def _wall_skipped(bd, walls, b, w):
    """True when body b cannot touch wall w (inactive, fixed body, symmetry plane of a body
    locked to z = const)."""
    if walls.active[w] == 0 or bd.inv_m[b] == 0.0:
        return True
    return (bd.lock[b] & LOCK_Z_TRANSLATION) != 0 and abs(walls.nz[w]) > 1.0 - 1e-9


@numba.njit(cache=True, inline="always")
def _body_wall(bd, walls, nb, mats, dt, rot_mode, ledger, b, w, upd):
    ab = bd.mat[b]
    aw = walls.mat[w]
    kn = mats.kn[ab, aw]
    kt = mats.kt[ab, aw]
    mu = mats.mu[ab, aw]
    nx, ny, nz = walls.nx[w], walls.ny[w], walls.nz[w]
    sdc = (bd.x[b] - walls.px[w]) * nx + (bd.y[b] - walls.py[w]) * ny \
        + (bd.z[b] - walls.pz[w]) * nz
    skip = _wall_skipped(bd, walls, b, w)
    m_b = bd.m[b]
    gn = damping_rate(mats.beta_n[ab, aw], mats.gamma_n[ab, aw], kn, m_b)
    gt = damping_rate(mats.beta_t[ab, aw], mats.gamma_t[ab, aw], kt, m_b)
    if bd.shape[b] == BODY_BOX:
        rho = max(bd.hx[b], max(bd.hy[b], bd.hz[b]))
        for c in range(8):
            h = nb.bw[b, w, c]
            ax, ay, az = quat_rotate(bd.q0[b], bd.q1[b], bd.q2[b], bd.q3[b],
                                     bd.hx[b] if c & 1 else -bd.hx[b],
                                     bd.hy[b] if c & 2 else -bd.hy[b],
                                     bd.hz[b] if c & 4 else -bd.hz[b])
            sd = sdc + ax * nx + ay * ny + az * nz
            if skip or sdc <= 0.0 or sd >= 0.0:
                if upd and (h[0] != 0.0 or h[1] != 0.0 or h[2] != 0.0):
                    _release(h, kt, 0.0, ledger)
                continue
            lev = max(rho + sd, 0.01 * rho)
            vx = bd.vx[b] + bd.wy[b] * az - bd.wz[b] * ay - walls.vx[w]
            vy = bd.vy[b] + bd.wz[b] * ax - bd.wx[b] * az - walls.vy[w]
            vz = bd.vz[b] + bd.wx[b] * ay - bd.wy[b] * ax - walls.vz[w]
            fx, fy, fz, t1, t2, t3, h[0], h[1], h[2], e_fric, e_visc, fn = hooke_history(
                nx * lev, ny * lev, nz * lev, lev * lev, rho, vx, vy, vz, 0.0, 0.0, 0.0,
                m_b, kn, kt, gn, gt, mu, h[0], h[1], h[2], rot_mode, upd, dt)
            if upd:
                ledger[E_FRICTION] += e_fric
                ledger[E_VISCOUS_BODY] += e_visc
            bd.fx[b] += fx
            bd.fy[b] += fy
            bd.fz[b] += fz
            bd.tx[b] += ay * fz - az * fy
            bd.ty[b] += az * fx - ax * fz
            bd.tz[b] += ax * fy - ay * fx
            walls.fx[w] -= fx
            walls.fy[w] -= fy
            walls.fz[w] -= fz
        return
    R = bd.hx[b]
    h = nb.bw[b, w, 0]
    mu_r = mats.mu_r[ab, aw]
    kr, rstar, cr = rolling_constants(kt, R, _INF, bd.I1[b], _INF, m_b, _INF,
                                      mats.beta_r[ab, aw])
    if skip or abs(sdc) >= R or sdc == 0.0:
        if upd and (h[0] != 0.0 or h[1] != 0.0 or h[2] != 0.0 or h[3] != 0.0
                    or h[4] != 0.0 or h[5] != 0.0):
            _release(h, kt, kr if mu_r > 0.0 else 0.0, ledger)
        return
    fx, fy, fz, t1, t2, t3, h[0], h[1], h[2], e_fric, e_visc, fn = hooke_history(
        nx * sdc, ny * sdc, nz * sdc, sdc * sdc, R, bd.vx[b] - walls.vx[w],
        bd.vy[b] - walls.vy[w], bd.vz[b] - walls.vz[w], R * bd.wx[b], R * bd.wy[b],
        R * bd.wz[b], m_b, kn, kt, gn, gt, mu, h[0], h[1], h[2], rot_mode, upd, dt)
    if upd:
        ledger[E_FRICTION] += e_fric
        ledger[E_VISCOUS_BODY] += e_visc
    mx = 0.0
    my = 0.0
    mz = 0.0
    if mu_r > 0.0:
        sg = 1.0 if sdc > 0.0 else -1.0
        mx, my, mz, m1, m2, m3, e_pl, e_rv = rolling_moment(
            sg * nx, sg * ny, sg * nz, bd.wx[b], bd.wy[b], bd.wz[b], h[3], h[4], h[5], kr,
            mu_r * rstar * fn, cr, dt)
        if upd:
            h[3] = m1
            h[4] = m2
            h[5] = m3
            ledger[E_ROLLING] += e_pl
            ledger[E_VISCOUS] += e_rv
    bd.fx[b] += fx
    bd.fy[b] += fy
    bd.fz[b] += fz
    bd.tx[b] += mx - R * t1
    bd.ty[b] += my - R * t2
    bd.tz[b] += mz - R * t3
    walls.fx[w] -= fx
    walls.fy[w] -= fy
    walls.fz[w] -= fz


# ---------------------------------------------------------------- energies

@numba.njit(cache=True)
def body_energies(bd, gx, gy, gz):
    """(translational kinetic ½·m·v², rotational kinetic ½·L·ω, gravity potential −m·g·x) of
    the moving bodies (fixed ones move by prescription and are left out) [J]."""
    ke_t = 0.0
    ke_r = 0.0
    pot = 0.0
    for b in range(bd.x.shape[0]):
        if bd.inv_m[b] == 0.0:
            continue
        ke_t += 0.5 * bd.m[b] * (bd.vx[b] ** 2 + bd.vy[b] ** 2 + bd.vz[b] ** 2)
        ke_r += 0.5 * (bd.Lx[b] * bd.wx[b] + bd.Ly[b] * bd.wy[b] + bd.Lz[b] * bd.wz[b])
        pot -= bd.m[b] * (gx * bd.x[b] + gy * bd.y[b] + gz * bd.z[b])
    return ke_t, ke_r, pot


@numba.njit(cache=True)
def body_contact_elastic_energy(s, bd, walls, nb, mats):
    """Energy stored in the springs of all body contacts: ½·kn·δ² + ½·kt·|s|² + ½·|M|²/k_r [J]."""
    e = 0.0
    for b in range(bd.x.shape[0]):
        ab = bd.mat[b]
        for k in range(nb.body_start[b], nb.body_start[b + 1]):
            i = nb.body_i[k]
            ai = s.mat[i]
            if s.inv_m[i] == 0.0 and bd.inv_m[b] == 0.0:
                continue
            dx, dy, dz, rsq, radsum, ax, ay, az, touching = _sphere_body_geometry(s, bd, i, b)
            if not touching:
                continue
            h = nb.bs[i, b]
            kt = mats.kt[ai, ab]
            dl = radsum - math.sqrt(rsq)
            e += 0.5 * mats.kn[ai, ab] * dl * dl
            e += 0.5 * kt * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
            if mats.mu_r[ai, ab] > 0.0:
                kr = _rolling_pair(s, bd, i, b, kt, 0.0)[0]
                e += 0.5 * (h[3] * h[3] + h[4] * h[4] + h[5] * h[5]) / kr
        for w in range(walls.px.shape[0]):
            if _wall_skipped(bd, walls, b, w):
                continue
            aw = walls.mat[w]
            kn = mats.kn[ab, aw]
            kt = mats.kt[ab, aw]
            nx, ny, nz = walls.nx[w], walls.ny[w], walls.nz[w]
            sdc = (bd.x[b] - walls.px[w]) * nx + (bd.y[b] - walls.py[w]) * ny \
                + (bd.z[b] - walls.pz[w]) * nz
            if bd.shape[b] == BODY_BOX:
                if sdc <= 0.0:
                    continue
                rho = max(bd.hx[b], max(bd.hy[b], bd.hz[b]))
                for c in range(8):
                    ax, ay, az = quat_rotate(bd.q0[b], bd.q1[b], bd.q2[b], bd.q3[b],
                                             bd.hx[b] if c & 1 else -bd.hx[b],
                                             bd.hy[b] if c & 2 else -bd.hy[b],
                                             bd.hz[b] if c & 4 else -bd.hz[b])
                    sd = sdc + ax * nx + ay * ny + az * nz
                    if sd >= 0.0:
                        continue
                    dl = rho - max(rho + sd, 0.01 * rho)
                    h = nb.bw[b, w, c]
                    e += 0.5 * kn * dl * dl + 0.5 * kt * (h[0] * h[0] + h[1] * h[1]
                                                          + h[2] * h[2])
            else:
                R = bd.hx[b]
                if abs(sdc) >= R or sdc == 0.0:
                    continue
                h = nb.bw[b, w, 0]
                dl = R - abs(sdc)
                e += 0.5 * kn * dl * dl + 0.5 * kt * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
                if mats.mu_r[ab, aw] > 0.0:
                    e += 0.5 * (h[3] * h[3] + h[4] * h[4] + h[5] * h[5]) / (kt * R * R)
    return e
