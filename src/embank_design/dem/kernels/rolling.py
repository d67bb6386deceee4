"""Rolling resistance at disk–disk contacts (elastic–plastic rolling spring).

Notes
-----
Round disks roll too easily: an assembly of frictional disks with free rotation shears at a
macroscopic friction angle near 20–25°, far below a compacted angular fill's 35° (the seed's
§2.2 fill: phi = 34–36°). A rolling spring restores the interlocking of angular grains
(Iwashita & Oda 1998; model C of Ai et al. 2011, without its viscous part):
M_r ← M_r − k_r·(ω_i − ω_j)·dt on i (and −M_r on j), |M_r| ≤ mu_r·R*·Fn, k_r = ks·R*²,
R* = ri·rj/(ri + rj). Work done beyond the cap is booked as friction; the spring's energy is
½·M_r²/k_r. History lives in slots parallel to the neighbour list and is carried through
rebuilds here (matched by partner index), so the contact kernels stay untouched.

References
----------
Iwashita, K., Oda, M. (1998). Rolling resistance at contacts in simulation of shear band
development by DEM. J. Eng. Mech. 124(3), 285–292. doi:10.1061/(ASCE)0733-9399(1998)124:3(285)
Ai, J., Chen, J.-F., Rotter, J. M., Ooi, J. Y. (2011). Assessment of rolling resistance models in
discrete element simulations. Powder Technol. 206(3), 269–282. doi:10.1016/j.powtec.2010.09.030
"""

import math

import numba

from embank_design.dem.state import E_CONTACT_LOSS, E_FRICTION


@numba.njit(cache=True)
def _carry_history(nb, roll):
    """After a neighbour rebuild, move rolling moments to the pairs' new slots."""
    n = nb.n.shape[0]
    for i in range(n):
        for k in range(roll.n_seen[i]):
            roll.mr_old[i, k] = roll.mr[i, k]
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            v = 0.0
            for ko in range(roll.n_seen[i]):
                if roll.j_seen[i, ko] == j:
                    v = roll.mr_old[i, ko]
                    break
            roll.mr[i, k] = v
            roll.j_seen[i, k] = j
        roll.n_seen[i] = nb.n[i]
    roll.seen[0] = nb.info[0]


# Speed notes (the numbers are bitwise those of the plain form, bench/fingerprint.py): arrays are
# taken out of the NamedTuples once, indices read from arrays are cast to unsigned (no
# negative-index wraparound), error_model="numpy" drops the ZeroDivisionError checks (rs > 0 and
# kr > 0 for any pair of real disks), and the ledger sums and disk i's torque live in locals
# (numba cannot prove the arrays do not alias, so it would reload them after every store). The
# order of every addition is that of the plain loop: while disk i is visited only its own pairs
# (i, j > i) touch tq[i]. R* and k_r of each listed pair are read from the slots
# contacts.pair_constants fills (the same expressions, once per chunk and rebuild).
@numba.njit(cache=True, error_model="numpy")
def rolling_resistance(d, nb, mats, bonds, roll, dt, ledger):
    """Add rolling-resistance torques for touching, unbonded pairs with mu_r > 0."""
    if roll.seen[0] != nb.info[0]:
        _carry_history(nb, roll)
    x, y, r, w, mat, tq_ = d.x, d.y, d.r, d.w, d.mat, d.tq
    nb_j, nb_n, nb_bond, nb_rstar, nb_kr = nb.j, nb.n, nb.bond, nb.rstar, nb.kr
    mr_ = roll.mr
    broken = bonds.broken
    t_mur, t_kn = mats.mu_r, mats.kn
    e_loss = ledger[E_CONTACT_LOSS]
    e_friction = ledger[E_FRICTION]
    for i in range(x.shape[0]):
        ni = nb_n[i]
        if ni == 0:
            continue
        ai = numba.uint32(mat[i])
        xi = x[i]
        yi = y[i]
        ri = r[i]
        wi = w[i]
        tqi = tq_[i]
        for k in range(ni):
            j = numba.uint32(nb_j[i, k])
            aj = numba.uint32(mat[j])
            mur = t_mur[ai, aj]
            if mur == 0.0:
                continue
            b = nb_bond[i, k]
            if b >= 0 and broken[numba.uint32(b)] == 0:
                continue  # an intact contact bond already locks the pair
            dx = x[j] - xi
            dy = y[j] - yi
            rs = ri + r[j]
            dist2 = dx * dx + dy * dy
            rstar = nb_rstar[i, k]
            kr = nb_kr[i, k]
            if dist2 >= rs * rs:
                mo = mr_[i, k]
                if mo != 0.0:
                    e_loss += 0.5 * mo * mo / kr
                    mr_[i, k] = 0.0
                continue
            fn = t_kn[ai, aj] * (rs - math.sqrt(dist2))
            m = mr_[i, k] - kr * (wi - w[j]) * dt
            cap = mur * rstar * fn
            am = abs(m)
            if am > cap:
                e_friction += cap * (am - cap) / kr
                m = cap if m > 0.0 else -cap
            mr_[i, k] = m
            tqi += m
            tq_[j] -= m
        tq_[i] = tqi
    ledger[E_CONTACT_LOSS] = e_loss
    ledger[E_FRICTION] = e_friction


@numba.njit(cache=True)
def rolling_elastic_energy(d, nb, mats, roll):
    e = 0.0
    for i in range(d.x.shape[0]):
        for k in range(min(nb.n[i], roll.n_seen[i])):
            m = roll.mr[i, k]
            if m != 0.0:
                j = nb.j[i, k]
                rstar = d.r[i] * d.r[j] / (d.r[i] + d.r[j])
                e += 0.5 * m * m / (mats.ks[d.mat[i], d.mat[j]] * rstar * rstar)
    return e
