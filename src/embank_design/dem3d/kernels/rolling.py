"""Rolling resistance: elastic–plastic spring-dashpot on the relative rolling rotation.

Notes
-----
Ai, Chen, Rotter & Ooi (2011), model type C. With n the contact normal and ω_r = (ω_i − ω_j)
less its component along n (twisting is free), each step

    M_k ← M_k (rotated into the plane ⟂ n, magnitude kept) − k_r·ω_r·dt,   k_r = kt·R*²
    |M_k| ≤ M_max = μ_r·R*·F_n                                          (full mobilisation)
    M_d = −C_r·ω_r while |M_k| < M_max, else 0;   C_r = 2·β_r·sqrt(I_r·k_r)

R* = r_i·r_j/(r_i + r_j) (r_i for a wall), I_r = 1/(1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²)).
Sphere i gets M_k + M_d, sphere j the opposite. k_r = kt·R*² as the 2D solver (Iwashita & Oda
1998). A sphere rolling on a plane under a full rolling moment decelerates at (5/7)·μ_r·g.
Ledger: rolling = M_max·|slip rotation| (booked under E_ROLLING); the dashpot under viscous.

References
----------
Ai, J., Chen, J.-F., Rotter, J. M., Ooi, J. Y. (2011). Assessment of rolling resistance models
in discrete element simulations. Powder Technol. 206(3), 269–282.
doi:10.1016/j.powtec.2010.09.030
"""

import math

import numba


@numba.njit(cache=True, inline="always")
def rolling_moment(nx, ny, nz, wx, wy, wz, m1, m2, m3, kr, mmax, cr, dt):
    """One contact's rolling moment. n unit normal; w = ω_i − ω_j [rad/s]; m = the spring
    moment history on i [N·m]; kr [N·m/rad]; mmax = μ_r·R*·F_n [N·m]; cr [N·m·s].

    Returns (moment on i (3) [N·m], new history (3), plastic work [J], viscous work [J])."""
    wn = wx * nx + wy * ny + wz * nz
    wx -= wn * nx
    wy -= wn * ny
    wz -= wn * nz
    mag = math.sqrt(m1 * m1 + m2 * m2 + m3 * m3)
    if mag != 0.0:
        mn = m1 * nx + m2 * ny + m3 * nz
        m1 -= mn * nx
        m2 -= mn * ny
        m3 -= mn * nz
        new = math.sqrt(m1 * m1 + m2 * m2 + m3 * m3)
        if new != 0.0:
            sc = mag / new
            m1 *= sc
            m2 *= sc
            m3 *= sc
    m1 -= kr * wx * dt
    m2 -= kr * wy * dt
    m3 -= kr * wz * dt
    mag = math.sqrt(m1 * m1 + m2 * m2 + m3 * m3)
    if mag > mmax:
        sc = mmax / mag
        e_plastic = mmax * (mag - mmax) / kr
        return m1 * sc, m2 * sc, m3 * sc, m1 * sc, m2 * sc, m3 * sc, e_plastic, 0.0
    d1 = -cr * wx
    d2 = -cr * wy
    d3 = -cr * wz
    e_visc = cr * (wx * wx + wy * wy + wz * wz) * dt
    return m1 + d1, m2 + d2, m3 + d3, m1, m2, m3, 0.0, e_visc


@numba.njit(cache=True, inline="always")
def rolling_constants(kt, ri, rj, Ii, Ij, mi, mj, beta_r):
    """(k_r [N·m/rad], R* [m], C_r [N·m·s]) of a pair; rj = inf, Ij = inf for a wall."""
    if math.isinf(rj):
        rstar = ri
    else:
        rstar = ri * rj / (ri + rj)
    kr = kt * rstar * rstar
    cr = 0.0
    if beta_r > 0.0:
        inv = 1.0 / (Ii + mi * ri * ri)
        if not math.isinf(rj):
            inv += 1.0 / (Ij + mj * rj * rj)
        cr = 2.0 * beta_r * math.sqrt(kr / inv)
    return kr, rstar, cr
