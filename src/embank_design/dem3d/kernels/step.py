"""The step driver: runs a chunk of steps entirely inside numba (no Python per step).

One step (velocity Verlet, LAMMPS `run` order): initial half kick and drift of spheres and
bodies, walls moved; neighbour lists rebuilt where something moved more than skin/2; forces
zeroed, then sphere–sphere, sphere–wall, body and bond forces, gravity and loads, local damping;
final half kick. Inside a chunk the final half kick of one step, the initial half kick and drift
of the next, the zeroing of the forces and the travel test are one pass over the spheres
(integrate.kick_kick_drift_zero: the same operations in the same order). A rebuild that
overflows the preallocated lists ends the chunk in the middle of a step (status MIDSTEP): the
Model grows the arrays and calls `finish_step`.
"""

import numba

from embank_design.dem3d.kernels.bonds import bond_forces
from embank_design.dem3d.kernels.contacts import pair_constants, sphere_contacts, wall_contacts
from embank_design.dem3d.kernels.integrate import (final_integrate, gravity_loads_damping,
                                                   initial_integrate, kick_kick_drift_zero,
                                                   zero_forces, zero_wall_forces)
from embank_design.dem3d.kernels.neighbours import OK, REBUILD_SPHERES, rebuild, rebuild_flags
from embank_design.dem3d.kernels.rigid import (body_contacts, body_drift, body_kick,
                                               body_zero_forces)

# layout of the `params` array handed to the kernels
P_DT, P_GX, P_GY, P_GZ, P_ALPHA, P_SKIN, P_REACH, P_ROT = range(8)
N_PARAMS = 8
DONE, MIDSTEP = 0, 1


@numba.njit(cache=True)
def forces(s, bd, walls, mats, bonds, nb, params, upd, ledger, zeroed=False):
    """All forces at the current positions and velocities. upd = 0: a setup evaluation that
    leaves the contact histories and the ledger as they are (LAMMPS's setup); zeroed: the
    spheres' forces are zero already. Returns bonds broken."""
    dt = params[P_DT]
    rot = int(params[P_ROT])
    if zeroed:
        zero_wall_forces(walls)
    else:
        zero_forces(s, walls)
    body_zero_forces(bd, params[P_GX], params[P_GY], params[P_GZ])
    sphere_contacts(s, nb, mats, dt, rot, upd, ledger)
    wall_contacts(s, walls, nb, mats, dt, rot, upd, ledger)
    if bd.x.shape[0] > 0:
        body_contacts(s, bd, walls, nb, mats, dt, rot, ledger, upd)
    nbroken = 0
    if bonds.i.shape[0] > 0:
        nbroken = bond_forces(s, bonds, dt if upd else 0.0, rot, ledger)
    gravity_loads_damping(s, walls, params[P_GX], params[P_GY], params[P_GZ], params[P_ALPHA],
                          dt, upd, ledger)
    return nbroken


@numba.njit(cache=True)
def _rebuild_and_forces(s, bd, walls, mats, bonds, nb, params, ledger, sphere_flag, zeroed):
    """Rebuild what moved, then the forces of a step. Returns (neighbours.OK or the overflow,
    bonds broken)."""
    flags = rebuild_flags(s, bd, walls, nb, 0.5 * params[P_SKIN], sphere_flag)
    if flags != 0:
        res = rebuild(s, bd, walls, nb, flags, params[P_SKIN], params[P_REACH])
        if res != OK:
            return res, 0
        if flags & REBUILD_SPHERES:
            pair_constants(s, nb, mats)
    return OK, forces(s, bd, walls, mats, bonds, nb, params, 1, ledger, zeroed)


@numba.njit(cache=True)
def finish_step(s, bd, walls, mats, bonds, nb, params, ledger):
    """Second half of a step: rebuild what moved, forces, final kick. Returns (status of the
    rebuild (neighbours.OK or an overflow), bonds broken)."""
    res, nbroken = _rebuild_and_forces(s, bd, walls, mats, bonds, nb, params, ledger, -1, False)
    if res != OK:
        return res, 0
    final_integrate(s, params[P_DT])
    if bd.x.shape[0] > 0:
        body_kick(bd, 0.5 * params[P_DT])
    return OK, nbroken


@numba.njit(cache=True)
def run_chunk(s, bd, walls, mats, bonds, nb, params, ledger, nsteps):
    """Advance up to `nsteps` steps from valid forces. Returns (steps completed, status, bonds
    broken, rebuild result): status MIDSTEP means step `steps completed` has drifted but its
    lists overflowed; grow them and call `finish_step`."""
    dt = params[P_DT]
    half_skin = 0.5 * params[P_SKIN]
    has_bodies = bd.x.shape[0] > 0
    nbroken = 0
    pair_constants(s, nb, mats)  # masses or materials may have changed between chunks
    for step in range(nsteps):
        if step == 0:
            initial_integrate(s, walls, dt)
            far = -1
        else:  # the previous step's final kick with this one's first half
            far = kick_kick_drift_zero(s, walls, dt, half_skin)
        if has_bodies:
            if step > 0:
                body_kick(bd, 0.5 * dt)
            body_kick(bd, 0.5 * dt)
            body_drift(bd, dt)
        res, nb_step = _rebuild_and_forces(s, bd, walls, mats, bonds, nb, params, ledger, far,
                                           step > 0)
        if res != OK:
            return step, MIDSTEP, nbroken, res
        nbroken += nb_step
    if nsteps > 0:
        final_integrate(s, dt)
        if has_bodies:
            body_kick(bd, 0.5 * dt)
    return nsteps, DONE, nbroken, OK
