"""Step-level A/B in one process: an older commit's kernels against the installed ones.

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/step_ab.py --old fcd5d30~1 [--at 0.05] [--reps 9]

The old `dem/kernels/` is taken out of git into a temporary package (its imports renamed, numba
caching off) and both `run_chunk`s advance copies of the same Meano seed-0 state (`--at` seconds
into the impact) by 2000 steps, alternated, so that slow drifts of a shared VM hit both alike.
Prints CPU time per step (best and median) and checks both end on the same state (a speed-only
edit must). The old kernels must take the state's containers as they are now (extra fields are
ignored by name).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
KERNELS = "src/embank_design/dem/kernels"


def old_package(commit: str, into: Path) -> None:
    pkg = into / "oldkernels"
    pkg.mkdir()
    names = subprocess.run(["git", "ls-tree", "--name-only", commit, KERNELS + "/"], cwd=ROOT, check=True,
                           capture_output=True, text=True).stdout.split()
    for name in names:
        src = subprocess.run(["git", "show", f"{commit}:{name}"], cwd=ROOT, check=True, capture_output=True,
                             text=True).stdout
        src = src.replace("embank_design.dem.kernels.", "oldkernels.").replace("cache=True", "cache=False")
        (pkg / Path(name).name).write_text(src)


def run_args(m) -> tuple:
    """`run_chunk`'s arguments of model `m` but the step count."""
    return (m.disks, m.clumps, m.walls, m.mats, m.bonds, m.nb, m.roll, m.side, m.params, m.ledger)


def fresh_copies(base: tuple):
    """A function returning fresh copies of the `run_args` tuple `base` (the material tables,
    which no kernel writes, are shared), so that every call starts from the same state."""
    def fresh():
        cp = lambda t: type(t)(*(x.copy() for x in t))  # noqa: E731
        d, cl, w, mats, b, nb, roll, side, p, led = base
        return cp(d), cp(cl), cp(w), mats, cp(b), cp(nb), cp(roll), cp(side), p.copy(), led.copy()
    return fresh


def meano_state(at_s: float):
    """The Meano seed-0 impact's model `at_s` seconds in, prepared, and a function that returns
    fresh copies of `run_chunk`'s arguments but the step count (the same state every call)."""
    from embank_design.config import CaseSpec  # noqa: PLC0415 (after the old package is on the path)
    from embank_design.impact import runner  # noqa: PLC0415

    m = runner.run_impact(CaseSpec(seed=0, max_time_s=at_s)).built.model
    m._prepare()
    return m, fresh_copies(run_args(m))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--old", required=True, help="git commit whose kernels are the 'old' side")
    ap.add_argument("--at", type=float, default=0.05, help="impact time of the state [s], >= 0.05")
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--steps", type=int, default=2000)
    a = ap.parse_args()
    tmp = tempfile.TemporaryDirectory()
    old_package(a.old, Path(tmp.name))
    sys.path.insert(0, tmp.name)
    from oldkernels import step as old_step  # noqa: PLC0415

    from embank_design.dem.kernels import step as new_step  # noqa: PLC0415

    m, fresh = meano_state(a.at)

    sides = {"old": old_step.run_chunk, "new": new_step.run_chunk}
    for f in sides.values():
        f(*fresh(), 10)  # compile
    times = {k: [] for k in sides}
    ends = {}
    for _ in range(a.reps):
        for name, f in sides.items():
            s = fresh()
            t0 = time.process_time()
            f(*s, a.steps)
            times[name].append((time.process_time() - t0) / a.steps)
            ends[name] = (s[0].x.tobytes(), s[0].vx.tobytes(), s[4].broken.tobytes(), s[9].tobytes())
    for name, t in times.items():
        print(f"{name}: {1e6 * min(t):.1f} us/step best, {1e6 * float(np.median(t)):.1f} median "
              f"({len(m.disks.x)} disks, {a.steps} steps from {a.at} s)")
    print(f"new/old: best {min(times['new']) / min(times['old']):.3f}, "
          f"median {np.median(times['new']) / np.median(times['old']):.3f}; "
          f"same end state: {ends['old'] == ends['new']}")


if __name__ == "__main__":
    main()
