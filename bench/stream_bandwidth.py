"""Single-core memory bandwidth of this machine, for reading the kernel profile (not a test).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/stream_bandwidth.py

A STREAM-like triad a = b + s·c (numba, one thread) over arrays sized like the solver's working
set at 4k, 16k and 64k disks (cache-resident) and far beyond the last-level cache (main memory):
bytes moved per second, counting 3 × 8 bytes per element (two reads and one write; write-allocate
traffic not counted, as STREAM does). Best of several trials.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np


@numba.njit(cache=True)
def triad(a, b, c, s, reps):
    for _ in range(reps):
        for i in range(a.shape[0]):
            a[i] = b[i] + s * c[i]


def bandwidth_GB_s(n: int, trials: int = 7, min_bytes: float = 2e9) -> float:
    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    triad(a, b, c, 0.5, 1)
    reps = max(1, int(min_bytes / (24.0 * n)))
    best = np.inf
    for _ in range(trials):
        t0 = time.perf_counter()
        triad(a, b, c, 0.5, reps)
        best = min(best, time.perf_counter() - t0)
    return 24.0 * n * reps / best / 1e9


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=7)
    a = ap.parse_args()
    # the working sets: ~25 float arrays per disk at 4k/16k/64k, then 512 MB (main memory)
    for label, n in (("4k-like (0.8 MB)", 4050 * 25 // 3), ("16k-like (3.2 MB)", 16200 * 25 // 3),
                     ("64k-like (13 MB)", 64800 * 25 // 3), ("main memory (512 MB)", 512 * 2**20 // 24)):
        print(f"{label:22s} {bandwidth_GB_s(n, a.trials):6.1f} GB/s")


if __name__ == "__main__":
    main()
