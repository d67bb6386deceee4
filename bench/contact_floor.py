"""How near the contact kernel is to its floor (not a test; DESIGN §11, issue 14).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/contact_floor.py [--disks 4k,16k,64k]

On the LAMMPS-equivalent bench bed (settled; `bench_model` sorts it along a Z-order curve),
`disk_contacts` is timed against two stripped loops over the same neighbour list:

- `scan`: the list walk and the touch test only (partner index, its position and radius, the
  squared distance against (ri + rj)^2), nothing computed for a touching pair;
- `spring`: and, for a touching pair, the distance, the unit normal and a normal spring force
  added to both disks: what any contact law must do;

so `disk_contacts` - `spring` is what the rest of the law costs (shear history, Coulomb cap,
dashpots, torques, energy ledger). Each loop runs `--reps` times in numba (process CPU time), best
of `--trials`, alternated, so the VM's slow periods hit all alike. Prints ns per listed pair.
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np

from embank_design.dem import bench
from embank_design.dem.kernels.contacts import disk_contacts


@numba.njit(cache=True, error_model="numpy")
def _scan(d, nb):
    x, y, r = d.x, d.y, d.r
    nb_j, nb_n = nb.j, nb.n
    touching = 0
    for i in range(x.shape[0]):
        xi = x[i]
        yi = y[i]
        ri = r[i]
        for k in range(nb_n[i]):
            j = numba.uint32(nb_j[i, k])
            dx = x[j] - xi
            dy = y[j] - yi
            rs = ri + r[j]
            if dx * dx + dy * dy < rs * rs:
                touching += 1
    return touching


@numba.njit(cache=True, error_model="numpy")
def _spring(d, nb, kn):
    x, y, r, fx_, fy_ = d.x, d.y, d.r, d.fx, d.fy
    nb_j, nb_n = nb.j, nb.n
    for i in range(x.shape[0]):
        xi = x[i]
        yi = y[i]
        ri = r[i]
        fxi = fx_[i]
        fyi = fy_[i]
        for k in range(nb_n[i]):
            j = numba.uint32(nb_j[i, k])
            dx = x[j] - xi
            dy = y[j] - yi
            dist2 = dx * dx + dy * dy
            rs = ri + r[j]
            if dist2 >= rs * rs:
                continue
            dist = math.sqrt(dist2)
            fn = kn * (rs - dist)
            fx = fn * dx / dist
            fy = fn * dy / dist
            fx_[j] += fx
            fy_[j] += fy
            fxi -= fx
            fyi -= fy
        fx_[i] = fxi
        fy_[i] = fyi
    return 0


@numba.njit(cache=True)
def _t_scan(reps, d, nb, mats, bonds, dt, ledger):
    acc = 0
    for _ in range(reps):
        acc += _scan(d, nb)
    return acc


@numba.njit(cache=True)
def _t_spring(reps, d, nb, mats, bonds, dt, ledger):
    kn = mats.kn[0, 0]
    for _ in range(reps):
        _spring(d, nb, kn)
    return 0


@numba.njit(cache=True)
def _t_law(reps, d, nb, mats, bonds, dt, ledger):
    for _ in range(reps):
        disk_contacts(d, nb, mats, bonds, dt, ledger)
    return 0


LOOPS = {"scan": _t_scan, "spring": _t_spring, "disk_contacts": _t_law}


def floor(disks: str, reps: int, trials: int) -> dict:
    nx, ny = bench.bed_size(disks)
    bed = bench.settle(bench.lattice_bed(nx, ny, np.random.default_rng(4242)), 3000, 1000)
    m = bench.bench_model(bed)  # sorted along a Z-order curve, as run_bench runs it
    m.run(200)
    args = (m.disks, m.nb, m.mats, m.bonds, m.dt, m.ledger.copy())
    listed = int(m.nb.n.sum())
    best = {}
    for name, loop in LOOPS.items():
        loop(1, *args)  # compile
        best[name] = np.inf
    for _ in range(trials):
        for name, loop in LOOPS.items():
            t0 = time.process_time()
            loop(reps, *args)
            best[name] = min(best[name], (time.process_time() - t0) / reps)
    return {"disks": bed.n, "listed": listed, "touching": int(_scan(m.disks, m.nb)),
            **{k: v / listed * 1e9 for k, v in best.items()}}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--disks", default="4k,16k,64k")
    ap.add_argument("--reps", type=int, default=100)
    ap.add_argument("--trials", type=int, default=7)
    a = ap.parse_args()
    print(f"{'bed':>5} {'disks':>6} {'listed':>7} {'touch':>6} {'scan':>7} {'spring':>7} {'law':>7}  ns per listed pair;"
          " law/spring, law/scan")
    for size in a.disks.split(","):
        f = floor(size, a.reps, a.trials)
        print(f"{size:>5} {f['disks']:6d} {f['listed']:7d} {f['touching']:6d} {f['scan']:7.2f} {f['spring']:7.2f} "
              f"{f['disk_contacts']:7.2f}  {f['disk_contacts'] / f['spring']:.2f}, {f['disk_contacts'] / f['scan']:.2f}")


if __name__ == "__main__":
    main()
