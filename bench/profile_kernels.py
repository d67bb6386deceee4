"""Time the step's kernels one by one on the benchmark bed (not a test; for finding hot spots).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/profile_kernels.py --from-dump bed.dump

Each kernel is called `--reps` times in a numba loop (process CPU time) on the state after `--warm` real steps,
best of `--trials`, so the numbers are per call; they add up to about one step (the rebuild happens only every
~100-200 steps on this bed; "build" is the disk list and the wall list).
"""

import argparse
import time

import numba
import numpy as np

from embank_design.dem import bench
from embank_design.dem.kernels.bonds import bond_forces
from embank_design.dem.kernels.contacts import disk_contacts, wall_contacts
from embank_design.dem.kernels.integrate import drift, drift_reset, kick, kick_drift_reset, zero_forces_add_gravity
from embank_design.dem.kernels.neighbours import build, build_wall_list, needs_rebuild


# one numba loop per kernel (a single loop with a switch lets LLVM merge them and skews times)
@numba.njit
def _t_needs_rebuild(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    acc = 0
    for _ in range(reps):
        acc += needs_rebuild(d, 0.9 * skin)
    return acc


@numba.njit
def _t_build(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    acc = 0
    for _ in range(reps):
        acc += build(d, nb, bonds, skin) + build_wall_list(d, walls, nb, skin)
    return acc


@numba.njit
def _t_drift(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    for _ in range(reps):
        drift(d, cl, 0.0)
    return 0


@numba.njit
def _t_zero_forces(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    for _ in range(reps):
        zero_forces_add_gravity(d, cl, 9.81)
    return 0


@numba.njit
def _t_drift_reset(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    acc = 0
    for _ in range(reps):
        acc += drift_reset(d, cl, 0.0, 9.81, 0.9 * skin)
    return acc


@numba.njit
def _t_disk_contacts(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    for _ in range(reps):
        disk_contacts(d, nb, mats, bonds, dt, ledger)
    return 0


@numba.njit
def _t_wall_contacts(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    for _ in range(reps):
        wall_contacts(d, walls, nb, mats, dt, ledger)
    return 0


@numba.njit
def _t_bond_forces(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    acc = 0
    for _ in range(reps):
        acc += bond_forces(d, bonds, mats, dt, ledger)
    return acc


@numba.njit
def _t_kick(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    for _ in range(reps):
        kick(d, cl, 0.0, 0.0, ledger)
    return 0


@numba.njit
def _t_kick_drift_reset(reps, d, cl, walls, mats, bonds, nb, dt, skin, ledger):
    acc = 0
    for _ in range(reps):
        acc += kick_drift_reset(d, cl, 0.0, 0.0, 9.81, 0.9 * skin, ledger)
    return acc


NAMES = ("needs_rebuild", "build", "drift", "zero_forces", "drift_reset", "kick", "kick_drift_reset",
         "disk_contacts", "wall_contacts", "bond_forces")
# what run_chunk runs per step: kick_drift_reset (drift_reset and kick only at a chunk's ends)
IN_STEP = ("kick_drift_reset", "disk_contacts", "wall_contacts", "bond_forces")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--from-dump")
    ap.add_argument("--disks", default="4k")
    ap.add_argument("--rebuild-every", type=float, default=150.0,
                    help="steps between rebuilds, to spread the rebuild cost per step (this bed: ~150)")
    ap.add_argument("--warm", type=int, default=200)
    ap.add_argument("--reps", type=int, default=200)
    ap.add_argument("--trials", type=int, default=5)
    a = ap.parse_args()
    if a.from_dump:
        bed = bench.read_lammps_dump(a.from_dump)
    else:
        nx, ny = bench.bed_size(a.disks)
        bed = bench.settle(bench.lattice_bed(nx, ny, np.random.default_rng(4242)), 3000, 1000)
    m = bench.bench_model(bed)
    m.run(a.warm)
    args = (m.disks, m.clumps, m.walls, m.mats, m.bonds, m.nb, m.dt, m.skin_m, m.ledger)
    n = bed.n
    total = 0.0
    for name in NAMES:
        loop = globals()["_t_" + name]
        loop(1, *args)  # compile
        per = np.inf
        for _ in range(a.trials):  # best of trials: the machine is shared
            t0 = time.process_time()
            loop(a.reps, *args)
            per = min(per, (time.process_time() - t0) / a.reps)
        if name in IN_STEP:
            total += per
        if name == "build":
            build_per = per
        print(f"{name:15s} {per * 1e6:10.1f} us/call {per / n * 1e9:8.2f} ns/disk")
    total += build_per / a.rebuild_every
    print(f"{'step (+build/' + str(int(a.rebuild_every)) + ')':15s} {total * 1e6:10.1f} us      {total / n * 1e9:8.2f} ns/disk"
          f"  -> {n / total:.3g} particle-steps/s")
    d = m.nb
    print(f"pairs listed {int(d.n.sum())} ({d.n.sum() / n:.2f}/disk)")


if __name__ == "__main__":
    main()
