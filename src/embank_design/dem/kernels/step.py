"""The step driver: runs a chunk of steps entirely inside numba (no Python per step)."""

import numba

from embank_design.dem.kernels.bonds import bond_damping, bond_forces
from embank_design.dem.kernels.contacts import disk_contacts, pair_constants, wall_contacts
from embank_design.dem.kernels.integrate import drift_reset, kick, kick_drift_reset, zero_forces_add_gravity
from embank_design.dem.kernels.neighbours import build, build_wall_list, needs_rebuild, walls_moved
from embank_design.dem.kernels.rolling import rolling_resistance
from embank_design.dem.kernels.side_shear import side_shear_forces

# layout of the `params` array handed to run_chunk
P_DT, P_G, P_ALPHA, P_SKIN = 0, 1, 2, 3


@numba.njit(cache=True)
def _interactions(d, walls, mats, bonds, nb, roll, side, dt, ledger):
    """Add contact, wall, side-shear and bond forces. Returns bonds broken."""
    disk_contacts(d, nb, mats, bonds, dt, ledger)
    if roll.mr.shape[0] > 0:
        rolling_resistance(d, nb, mats, bonds, roll, dt, ledger)
    wall_contacts(d, walls, nb, mats, dt, ledger)
    if side.k.shape[0] > 0:
        side_shear_forces(d, side, ledger)
    return bond_forces(d, bonds, mats, dt, ledger)


@numba.njit(cache=True)
def compute_forces(d, cl, walls, mats, bonds, nb, roll, side, params, ledger):
    """Forces at the current positions and (half-step) velocities. Returns bonds broken."""
    zero_forces_add_gravity(d, cl, params[P_G])
    pair_constants(d, nb, mats)
    bond_damping(d, bonds, mats)
    return _interactions(d, walls, mats, bonds, nb, roll, side, params[P_DT], ledger)


@numba.njit(cache=True)
def run_chunk(d, cl, walls, mats, bonds, nb, roll, side, params, ledger, nsteps):
    """Advance `nsteps` steps. Returns (steps done, bonds broken); fewer steps than asked means
    the neighbour list (or the wall list) overflowed its slots and must be grown before going on."""
    dt = params[P_DT]
    alpha = params[P_ALPHA]
    skin = params[P_SKIN]
    g = params[P_G]
    nbroken = 0
    # rebuild at 0.45·skin of travel: one step's drift stays far inside the remaining margin
    far = needs_rebuild(d, 0.9 * skin)
    if not far and walls_moved(walls, nb, 0.25 * skin):
        # a wall was moved or switched between chunks: list the walls anew (from the positions
        # of the last rebuild), without rebuilding the disk list
        if build_wall_list(d, walls, nb, skin) > nb.wall_i.shape[0]:
            return 0, nbroken
    if nsteps == 0:
        return 0, nbroken
    if far:
        if build(d, nb, bonds, skin) != 0 or build_wall_list(d, walls, nb, skin) > nb.wall_i.shape[0]:
            return 0, nbroken
    # masses or materials may have been changed between chunks
    pair_constants(d, nb, mats)
    bond_damping(d, bonds, mats)
    # drift, reset forces to loads + gravity, and the rebuild test for the next step
    far = drift_reset(d, cl, dt, g, 0.9 * skin)
    for s in range(nsteps):
        nbroken += _interactions(d, walls, mats, bonds, nb, roll, side, dt, ledger)
        if s == nsteps - 1:
            kick(d, cl, dt, alpha, ledger)  # the chunk ends on full-step velocities
            break
        if far:
            # the list of step s + 1 from its positions (the kick of step s moves nothing)
            if build(d, nb, bonds, skin) != 0 or build_wall_list(d, walls, nb, skin) > nb.wall_i.shape[0]:
                kick(d, cl, dt, alpha, ledger)
                return s + 1, nbroken
            pair_constants(d, nb, mats)
        # kick of step s and drift of step s + 1 in one pass
        far = kick_drift_reset(d, cl, dt, alpha, g, 0.9 * skin, ledger)
    return nsteps, nbroken
