"""Step-level A/B in one process: the real run_chunk of the old kernels (fcd5d30~1) against the
current ones, on copies of the Meano seed-0 state 20 ms into the impact, alternated, best of N."""
import sys, time
sys.path.insert(0, "/tmp/s6/oldpkg")
import numpy as np
from embank_design.config import CaseSpec
from embank_design.impact import runner
from embank_design.dem.kernels import step as new_step
from oldkernels import step as old_step

at = float(sys.argv[1]) if len(sys.argv) > 1 else 0.05
m = runner.run_impact(CaseSpec(seed=0, max_time_s=at)).built.model
m._prepare()
def cp(t): return type(t)(*(a.copy() for a in t))
base = (m.disks, m.clumps, m.walls, m.mats, m.bonds, m.nb, m.roll, m.side, m.params, m.ledger)
def fresh():
    d, cl, w, mats, b, nb, roll, side, p, led = base
    return (cp(d), cp(cl), cp(w), mats, cp(b), cp(nb), cp(roll), cp(side), p.copy(), led.copy())
N = 2000
res = {"old": [], "new": []}
outs = {}
for name, f in (("old", old_step.run_chunk), ("new", new_step.run_chunk)):
    a = fresh(); f(*a, 10)   # compile
for rep in range(9):
    for name, f in (("old", old_step.run_chunk), ("new", new_step.run_chunk)):
        a = fresh()
        t0 = time.process_time(); k, nbk = f(*a, N); res[name].append((time.process_time() - t0) / N)
        outs[name] = (k, nbk, a[0].x.tobytes() == fresh()[0].x.tobytes(), hash(a[0].x.tobytes()), hash(a[9].tobytes()))
for name in res:
    print(name, "us/step best %.1f median %.1f" % (1e6 * min(res[name]), 1e6 * float(np.median(res[name]))), outs[name])
print("new/old best", min(res["new"]) / min(res["old"]), "median", np.median(res["new"]) / np.median(res["old"]))
