"""Levers that change the numbers, timed at step level on the Meano state (not a test).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/step_levers.py [--at 0.5] [--reps 7]
        [--variants base,skin1.5,skin2,sort]

Each variant advances a fresh copy of the Meano seed-0 impact state (`--at` seconds in) by
`--steps` steps with the installed kernels; variants alternate round by round so that the VM's
slow periods hit all alike. Variants:

- `base`: the state as the impact has it;
- `skinF`: the neighbour skin F times the builder's (0.5 r_min), the list rebuilt at that skin
  first: fewer rebuilds, more listed pairs a step;
- `slotsK`: neighbour rows of K slots instead of the builder's 12 (grown if a row needs more):
  a smaller footprint per disk;
- `sort`: the disks renumbered along a Z-order curve (`Model.sort_spatially`, contact history
  reset), so that a disk's partners are near it in memory.

Prints CPU time per step (best and median), rebuilds and listed pairs per step. None of these
keeps the numbers (another skin lists pairs in other slots, so forces sum in another order;
sorting renumbers the disks): a lever that pays must be bundled with a rerun of the design basis.
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np

from embank_design.dem.kernels.step import run_chunk

from step_ab import fresh_copies, meano_state, run_args


def variant(m, name: str):
    """A function returning fresh run_chunk arguments for variant `name` of model `m`."""
    if name == "base":
        return fresh_copies(run_args(m))
    mv = copy.deepcopy(m)
    if name == "sort":
        mv.sort_spatially()
        mv._prepare()
        return fresh_copies(run_args(mv))
    if name.startswith("skin"):
        f = float(name[4:])
        mv._skin = f * m.skin_m
        mv._rebuild()  # the list at the new skin (rows grown if needed, history kept)
        mv._prepare()
        return fresh_copies(run_args(mv))
    if name.startswith("slots"):
        k = int(name[5:])
        mv._grow_neighbours(k_slots=k)  # rows longer than k are cut here and listed anew below
        mv._rebuild()
        mv._prepare()
        return fresh_copies(run_args(mv))
    raise ValueError(f"variant={name!r} is not one of base, skinF (F a number), sort, slotsK (K an integer)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--at", type=float, default=0.5, help="impact time of the state [s], >= 0.05")
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--variants", default="base,skin1.5,skin2,sort")
    a = ap.parse_args()
    m, _ = meano_state(a.at)
    names = a.variants.split(",")
    fresh = {n: variant(m, n) for n in names}
    run_chunk(*fresh[names[0]](), 10)  # compile
    times = {n: [] for n in names}
    stats = {}
    for _ in range(a.reps):
        for n in names:
            s = fresh[n]()
            b0 = int(s[5].info[0])
            t0 = time.process_time()
            done, _ = run_chunk(*s, a.steps)
            times[n].append((time.process_time() - t0) / a.steps)
            nb = s[5]
            stats[n] = (done, int(nb.info[0]) - b0, float(nb.n.sum()))
    base = names[0]
    for n in names:
        done, builds, listed = stats[n]
        t = times[n]
        print(f"{n:>8}: {1e6 * min(t):6.1f} us/step best, {1e6 * float(np.median(t)):6.1f} median "
              f"(x{min(t) / min(times[base]):.3f} / x{np.median(t) / np.median(times[base]):.3f} of {base}); "
              f"{builds} rebuilds in {done} steps, {listed:.0f} listed pairs at the end")
    print(f"({len(m.disks.x)} disks, {a.steps} steps from {a.at} s)")


if __name__ == "__main__":
    main()
