"""What makes a shared VM's slow periods: the Meano step alternated with microbenchmarks (not a test).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/vm_noise.py [--seconds 90]

Round after round, on one core: 300 steps of the Meano seed-0 state 0.5 s into the impact (fresh
copies, so every round does the same work), then a STREAM-like triad over arrays that fit in L2
(192 KB), in L3 (6 MB) and in main memory only (96 MB), and a compute loop of four independent
multiply-add chains (no memory). Prints each one's spread (min, median, p90, max) and its
correlation with the step's time over the rounds: the resource whose slow rounds coincide with
the step's is the one another tenant of the host is taking. On the session-7 VM the step's
slow rounds went with the L2 triad (+0.68) and the compute loop (+0.43), not with L3 (+0.21) or
main memory (-0.02): a tenant on the sibling hyperthread of our core, which no change in memory
layout avoids; see bench/README.md.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from embank_design.dem.kernels import step
from step_ab import meano_state  # bench/ is the script's folder, so on the path


@numba.njit(cache=True)
def triad(a, b, c, reps):
    for _ in range(reps):
        for i in range(a.shape[0]):
            a[i] = b[i] + 1.0001 * c[i]


@numba.njit(cache=True)
def chains(n):
    a0 = a1 = a2 = a3 = 1.0
    for _ in range(n):
        a0 = a0 * 1.0000001 + 1e-9
        a1 = a1 * 1.0000002 + 1e-9
        a2 = a2 * 0.9999999 + 1e-9
        a3 = a3 * 1.0000003 + 1e-9
    return a0 + a1 + a2 + a3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=90.0)
    a = ap.parse_args()
    _, fresh = meano_state(0.5)
    l2 = [np.ones(8_000) for _ in range(3)]
    l3 = [np.ones(250_000) for _ in range(3)]
    mem = [np.ones(4_000_000) for _ in range(3)]
    step.run_chunk(*fresh(), 10)
    triad(*l2, 1)
    chains(10)
    rows = []
    t_end = time.time() + a.seconds
    while time.time() < t_end:
        s = fresh()
        row = []
        for fn in (lambda: step.run_chunk(*s, 300), lambda: triad(*l2, 2000), lambda: triad(*l3, 60),
                   lambda: triad(*mem, 3), lambda: chains(3_000_000)):
            t0 = time.perf_counter()
            fn()
            row.append(time.perf_counter() - t0)
        rows.append(row)
    r = np.array(rows)
    r[:, 0] *= 1e6 / 300
    print(f"{len(r)} rounds over {a.seconds:.0f} s")
    for k, name in enumerate(("step [us]", "L2 triad [s]", "L3 triad [s]", "memory triad [s]", "compute [s]")):
        x = r[:, k]
        print(f"  {name:17s} min {x.min():.4g}  median {np.median(x):.4g}  p90 {np.percentile(x, 90):.4g}  "
              f"max {x.max():.4g}  correlation with the step {np.corrcoef(x, r[:, 0])[0, 1]:+.2f}")


if __name__ == "__main__":
    main()
