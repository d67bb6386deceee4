#!/usr/bin/env python3
"""Our 3D solver against LAMMPS on the same settled sphere bed, side by side (DESIGN §11).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/compare_lammps3d.py --sizes 8k,32k --reps 3

Protocol (../shared/bench/lammps/README.md, "The 3D bed"): one thread each, the two codes
alternated, `--reps` runs each, median and range. The bed is LAMMPS's (run_bench3d.py settles
it with in.settle3d, cached in its work directory); LAMMPS runs its zero-history `.data` twin
(`--usedata`), ours starts from the same file (`embank-design bench --dim 3`, which also checks
the KE at steps 1, 10, 100, 1000 against LAMMPS once per size). Only the step loop is timed
(LAMMPS "Loop time"; our loop), setup apart. Without `lmp` it says so and exits 1.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_LAMMPS_DIR = ROOT.parent / "shared" / "bench" / "lammps"
ENV = dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1", MKL_NUM_THREADS="1",
           OPENBLAS_NUM_THREADS="1")


def sh(cmd):
    p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p.stdout


def lammps_run(lammps_dir, size, steps):
    out = sh([sys.executable, str(lammps_dir / "run_bench3d.py"), "--n", size, "--steps", str(steps),
              "--reps", "1", "--usedata"])
    m = re.search(r"particle_steps_per_s=([0-9.eE+-]+)", out)
    cpu = re.findall(r"rep 0: .*", out)
    return float(m.group(1)), cpu[-1] if cpu else ""


def ours_run(size, steps, check):
    cmd = ["embank-design", "bench", "--dim", "3", "--spheres", size, "--steps", str(steps), "--json",
           "--check-steps", "1,10,100,1000" if check else ""]
    return json.loads(sh(cmd))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="8k,32k")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--lammps-dir", default=str(DEFAULT_LAMMPS_DIR))
    ap.add_argument("--out", help="also write the figures as JSON here")
    a = ap.parse_args()
    if not shutil.which("lmp"):
        sys.exit("no `lmp` on PATH: apt-get install -y lammps (Debian's package, single thread)")
    lammps_dir = Path(a.lammps_dir)
    result = {}
    for size in a.sizes.split(","):
        ours, theirs, ke = [], [], None
        for rep in range(a.reps):
            # alternate which code goes first, so that a slow period of the VM hits both
            order = ("ours", "lammps") if rep % 2 == 0 else ("lammps", "ours")
            for who in order:
                if who == "ours":
                    r = ours_run(size, a.steps, check=ke is None)
                    ke = ke or r["ke_check"]
                    ours.append(r["particle_steps_per_s"])
                    print(f"{size} rep {rep} ours   {r['particle_steps_per_s']:.4g} particle-steps/s "
                          f"({r['n_spheres']} spheres, {r['neighbour_rebuilds']} rebuilds)", flush=True)
                else:
                    pss, line = lammps_run(lammps_dir, size, a.steps)
                    theirs.append(pss)
                    print(f"{size} rep {rep} LAMMPS {pss:.4g} particle-steps/s  {line}", flush=True)
        ratios = [o / t for o, t in zip(ours, theirs)]
        result[size] = {"ours": ours, "lammps": theirs, "ratio_median": statistics.median(ours) / statistics.median(theirs),
                        "ratio_per_pair": ratios, "ke_check": ke}
        print(f"{size}: ours median {statistics.median(ours):.4g} ({min(ours):.4g}-{max(ours):.4g}), "
              f"LAMMPS median {statistics.median(theirs):.4g} ({min(theirs):.4g}-{max(theirs):.4g}), "
              f"ratio of medians {result[size]['ratio_median']:.2f} (pairs {min(ratios):.2f}-{max(ratios):.2f})",
              flush=True)
        for row in ke or []:
            if "lammps_J" in row:
                print(f"  KE step {row['step']}: relative difference {row['relative_difference']:.2g} "
                      f"(bound {row['tolerance']:g})", flush=True)
    if a.out:
        Path(a.out).write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
