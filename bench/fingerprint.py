"""Bitwise fingerprint of a fixed case: build from scratch, impact, hash the final state.

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/fingerprint.py [--case tiny|meano] [--time 0.3]

A kernel edit meant to leave the numbers alone (hoisting array reads, fusing passes over the
same memory in the same order of arithmetic) must print the same digests before and after it:
the build (gravity compaction, bonding, facing) and the impact both run on the edited kernels,
so one digest covers every kernel. The build cache is bypassed (a temporary directory).
`tests/check/test_kernel_fingerprint.py` checks the tiny case against its stored digest.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from embank_design.impact.fingerprint import CASES, fingerprint


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=sorted(CASES), default="tiny")
    ap.add_argument("--time", type=float, default=None, help="impact time simulated [s]")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["EMBANK_CACHE_DIR"] = tmp
        t0 = time.perf_counter()
        fp = fingerprint(a.case, a.time)
        wall = time.perf_counter() - t0
    for k, v in fp.items():
        print(f"{k:12s} {v}")
    print(f"{'wall_s':12s} {wall:.1f}")


if __name__ == "__main__":
    main()
