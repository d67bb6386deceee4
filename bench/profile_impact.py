"""Where one impact case spends its time (not a test; DESIGN §11 asks for <= 15 s on one core).

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python bench/profile_impact.py [--slice-parameter 20] [--max-time 3]
        [--set geogrid_density_kg_m3=3000]

Part 1 times the phases of `run_impact` on the Meano case at campaign resolution: getting the
built section (cache), preparation (materials + re-equilibration), the impact's numba chunks,
and the Python around them (recorders, end-of-run tests). Part 2 times each kernel of a step on
the state 20 ms into the impact, per call and per disk (process CPU time, best of trials).
`--set KEY=VALUE` overrides a field of the case's material set (a lever experiment: another
model, so another model hash); the impact's time step and outputs are printed with the phases.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numba
import numpy as np

from embank_design.config import CaseSpec
from embank_design.dem import model as dem_model
from embank_design.dem.kernels.bonds import bond_forces
from embank_design.dem.kernels.contacts import disk_contacts, wall_contacts
from embank_design.dem.kernels.integrate import drift_reset, kick
from embank_design.dem.kernels.neighbours import build
from embank_design.dem.kernels.rolling import rolling_resistance
from embank_design.embankment.materials import load as load_materials
from embank_design.impact import runner


def _timed(table: dict, name: str, fn):
    def wrapper(*a, **kw):
        t0 = time.perf_counter()
        try:
            return fn(*a, **kw)
        finally:
            table[name] += time.perf_counter() - t0
    return wrapper


def phases(case: CaseSpec, materials=None) -> dict:
    """Wall time per phase of one run_impact call [s] (and the run's time step and outputs)."""
    t = defaultdict(float)
    patches = [(runner, "get_built"), (runner, "prepare"), (runner, "place_block"), (runner, "_block_in_contact"),
               (dem_model, "run_chunk"), (dem_model.Model, "energy")]
    saved = [(obj, name, getattr(obj, name)) for obj, name in patches]
    try:
        for obj, name, fn in saved:
            setattr(obj, name, _timed(t, name, fn))
        t0 = time.perf_counter()
        run = runner.run_impact(case, materials=materials)
        t["total"] = time.perf_counter() - t0
    finally:
        for obj, name, fn in saved:
            setattr(obj, name, fn)
    t["n_steps"] = run.outputs["n_steps"]
    t["impact_time_s"] = run.outputs["impact_time_s"]
    t["settled"] = run.outputs["settled"]
    t["dt_s"] = run.built.model.dt
    t["outputs"] = {k: run.outputs[k] for k in ("ended_by", "uphill_penetration_m", "downhill_displacement_m",
                                                 "crest_settlement_m", "energy_balance_error", "model_hash")}
    return dict(t)


def _loop(kernel):
    @numba.njit
    def loop(reps, m_args):
        d, cl, walls, mats, bonds, nb, roll, dt, ledger = m_args
        for _ in range(reps):
            kernel(d, cl, walls, mats, bonds, nb, roll, dt, ledger)
    return loop


@numba.njit
def _k_disk(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    disk_contacts(d, nb, mats, bonds, dt, ledger)


@numba.njit
def _k_roll(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    if roll.mr.shape[0] > 0:
        rolling_resistance(d, nb, mats, bonds, roll, dt, ledger)


@numba.njit
def _k_wall(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    wall_contacts(d, walls, nb, mats, dt, ledger)


@numba.njit
def _k_bond(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    # on a copy of the broken flags' state: a bond that breaks here would change the next call
    bond_forces(d, bonds, mats, dt, ledger)


@numba.njit
def _k_drift_reset(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    drift_reset(d, cl, 0.0, 9.81, 1e9)


@numba.njit
def _k_kick(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    kick(d, cl, 0.0, 0.0, ledger)


@numba.njit
def _k_build(d, cl, walls, mats, bonds, nb, roll, dt, ledger):
    build(d, nb, bonds, 0.5 * d.r.min())


KERNELS = {"disk_contacts": _k_disk, "rolling": _k_roll, "wall_contacts": _k_wall, "bond_forces": _k_bond,
           "drift_reset": _k_drift_reset, "kick": _k_kick, "build": _k_build}


def kernels(case: CaseSpec, at_s: float = 0.02, reps: int = 100, trials: int = 5) -> dict:
    """Per-call CPU time of each kernel [s] on the state `at_s` into the impact."""
    import dataclasses  # noqa: PLC0415

    short = dataclasses.replace(case, max_time_s=max(at_s, 0.05))
    m = runner.run_impact(short).built.model
    m._prepare()
    args = (m.disks, m.clumps, m.walls, m.mats, m.bonds, m.nb, m.roll, m.params[0], m.ledger)
    out = {"n_disks": m.n_disks, "n_bonds_intact": int(np.sum(m.bonds.broken == 0)),
           "pairs_listed": int(m.nb.n.sum()), "n_walls": len(m.walls.x0)}
    for name, k in KERNELS.items():
        loop = _loop(k)
        loop(1, args)
        best = np.inf
        for _ in range(trials):
            t0 = time.process_time()
            loop(reps, args)
            best = min(best, (time.process_time() - t0) / reps)
        out[name] = best
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--slice-parameter", type=float, default=None)
    ap.add_argument("--max-time", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a material-set field (float), e.g. geogrid_density_kg_m3=3000")
    a = ap.parse_args()
    case = CaseSpec(seed=a.seed, max_time_s=a.max_time, slice_parameter=a.slice_parameter)
    mats = None
    if a.set:
        mats = load_materials(case.embankment.materials)
        mats = dataclasses_replace(mats, **{k: float(v) for k, v in (kv.split("=", 1) for kv in a.set)})
    runner.run_impact(dataclasses_replace(case, max_time_s=0.05), materials=mats)  # build + compile, untimed
    p = phases(case, mats)
    print(f"# phases of one Meano impact (campaign resolution, seed {a.seed}, max {a.max_time} s)")
    inside = p["run_chunk"]
    for name in ("get_built", "prepare", "place_block", "run_chunk", "energy", "_block_in_contact"):
        print(f"  {name:18s} {p.get(name, 0.0):8.2f} s")
    print(f"  {'python around':18s} {p['total'] - p['get_built'] - p['prepare'] - p['place_block'] - inside:8.2f} s"
          "  (recorders, end-of-run tests, measuring; includes the energy and contact tests above)")
    print(f"  {'total':18s} {p['total']:8.2f} s   {p['n_steps']} impact steps, {p['impact_time_s']:.3f} s simulated,"
          f" settled {p['settled']}")
    print(f"  dt {p['dt_s']:.4g} s; {p['outputs']}")
    k = kernels(case)
    n = k["n_disks"]
    print(f"# kernels per call at 20 ms ({n} disks, {k['n_bonds_intact']} intact bonds, {k['pairs_listed']} pairs"
          f" listed, {k['n_walls']} walls)")
    step = 0.0
    for name in KERNELS:
        print(f"  {name:15s} {k[name] * 1e6:8.1f} us  {k[name] / n * 1e9:7.1f} ns/disk")
        if name != "build":
            step += k[name]
    print(f"  {'step (no build)':15s} {step * 1e6:8.1f} us  {step / n * 1e9:7.1f} ns/disk")


def dataclasses_replace(case, **kw):
    import dataclasses  # noqa: PLC0415
    return dataclasses.replace(case, **kw)


if __name__ == "__main__":
    main()
