"""Wall time of `embank-design size --energy 3000 --json` as a fresh process (DESIGN §8: under a
second, no numpy/numba on this path). Moved here from tests/integration/test_cli_size.py
(issue 27 item 7): a time bound on a shared machine is a benchmark, not a test.

    python bench/size_wall_time.py [--runs 5] [--laws FILE]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--laws", default=None, help="design basis (default: the packaged one)")
    args = ap.parse_args()
    cmd = [sys.executable, "-m", "embank_design.cli", "size", "--energy", "3000", "--json"]
    if args.laws:
        cmd += ["--laws", args.laws]
    walls = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd="/", timeout=60)
        walls.append(time.perf_counter() - t0)
        if proc.returncode not in (0, 1):
            sys.exit(proc.stderr)
    print(f"size --energy 3000: wall median {statistics.median(walls):.3f} s, best {min(walls):.3f} s "
          f"over {args.runs} runs (target < 1 s)")


if __name__ == "__main__":
    main()
