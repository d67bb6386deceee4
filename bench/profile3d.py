#!/usr/bin/env python3
"""Where a step of the 3D bench bed goes: each phase's kernel timed on the same state, in one
process (best of several rounds, so a noisy neighbour shows less), as a share of a full step.

    NUMBA_NUM_THREADS=1 python bench/profile3d.py --data /tmp/dem_bench_lammps/bed3d_20x20x20_s4242.data
"""

import argparse
import time

import numpy as np

from embank_design.dem3d import bench as b
from embank_design.dem3d.kernels import contacts, integrate, neighbours


def best_us(f, n=50, rounds=7):
    best = 1e30
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(n):
            f()
        best = min(best, (time.perf_counter() - t) / n)
    return best * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    a = ap.parse_args()
    m = b.bench_model(b.read_lammps_data(a.data))
    m.run(200, chunk=200)
    s, nb, w, mats = m.s, m.nb, m.walls, m.mats
    led = np.zeros(8)
    dt = 1e-4
    phases = {
        "sphere-sphere contacts": lambda: contacts.sphere_contacts(s, nb, mats, dt, 0, 0, led),
        "sphere-wall contacts": lambda: contacts.wall_contacts(s, w, nb, mats, dt, 0, 0, led),
        "integrate (2 half kicks, drift)": lambda: (integrate.final_integrate(s, 0.0),
                                                    integrate.final_integrate(s, 0.0)),
        "zero + gravity": lambda: (integrate.zero_forces(s, w),
                                   integrate.gravity_loads_damping(s, w, 0.0, 0.0, -9.81, 0.0, dt, 0, led)),
        "rebuild test": lambda: neighbours.rebuild_flags(s, m.bodies, w, nb, 0.005),
        "full rebuild (every ~150 steps)": lambda: neighbours.rebuild(s, m.bodies, w, nb, 7, 0.01, 0.01),
    }
    res = {k: best_us(f, n=5 if "full" in k else 50) for k, f in phases.items()}
    t = time.perf_counter()
    m.run(500, chunk=500)
    step = (time.perf_counter() - t) / 500 * 1e6
    pairs = int(nb.start[m.n_spheres])
    print(f"{m.n_spheres} spheres, {pairs} listed pairs; a full step {step:.0f} us (median-ish, 500 steps)")
    for k, v in res.items():
        print(f"  {k:34s} {v:8.1f} us  ({100 * v / step:5.1f} % of a step)")
    print(f"  per listed pair, contacts: {1e3 * res['sphere-sphere contacts'] / pairs:.1f} ns")


if __name__ == "__main__":
    main()
