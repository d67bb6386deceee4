"""Run one impact case: build (or load) the embankment, prepare it, throw the block, measure.

`run_case(case) -> dict` gives the DESIGN §6 outputs (keys in impact.schema.OUTPUT_KEYS plus a
few extra diagnostics); `run_impact` also returns the snapshots and histories for pictures.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from embank_design.config import CaseSpec, spec_hash
from embank_design.dem import state as st
from embank_design.dem.model import SOLVER_VERSION
from embank_design.embankment.builder import ROLE_ANCHOR, ROLE_FACING, ROLE_GEOGRID, ROLE_SOIL, Built, settle
from embank_design.embankment.cache import get_built
from embank_design.embankment.materials import load as load_materials
from embank_design.embankment.resolution import preset
from embank_design.impact import metrics
from embank_design.impact.provenance import model_hash
from embank_design.impact.setup import place_block, prepare
from embank_design.impact.slice import side_shear_arrays, slice_block

REST_FRACTION = 5e-3   # settled when kinetic energy < this fraction of the input (DESIGN §6)
MIN_TIME_S = 0.25      # never stop before this much impact time [s]
# Why a run ended (output `ended_by`). A run stops as soon as its verdict cannot change: at
# rest; the block escaped (over the crest or through the section: not stopped, so collapsed);
# geogrids ruptured in COLLAPSE_RUPTURED_LAYERS layers (broken bonds never heal: collapsed).
# A run that stopped on a verdict reports the displacements of that moment, not residual
# ones; those rows are limit-state rows, which the design laws leave out (design/laws.py).
# A departure from DESIGN §6, which ends a run at rest or at its maximum time only: a collapse
# that is certain is not simulated to its end (3 s cost 40 s; the verdict is known at 0.25 s).
# "clear" (a second departure, #14): the embankment is at rest and the block, thrown back on the
# uphill side, has too little energy to reach the footprint again (block_clear). What is left is
# a block rolling on the uphill ground: it cannot change the verdict or any measured output,
# and following it cost half of a holding run (Meano: 3.36 s simulated, at rest from 1.7 s).
# Such a run counts as settled (the embankment is at rest; the block is stopped on the uphill
# side, DESIGN §6 `block_stopped`).
ENDED_BY = ("rest", "clear", "escape", "rupture", "max_time")
# History records (block velocity → impact force and duration, metrics.impact_force): every
# RECORD_FINE_S during the first RECORD_FINE_UNTIL_S of the impact, so that the force's 5 ms
# moving average sees 20 samples whatever the time step (40 steps, as before, were 1.2–1.7 ms
# and moved the peak force of one impact by up to 2× between two time steps); then every
# RECORD_COARSE_S (rest detection, time histories).
RECORD_FINE_S = 2.5e-4
RECORD_FINE_UNTIL_S = 0.3
RECORD_COARSE_S = 2.0e-3
# The impact phase's time step: 0.35 × the critical step counting every listed contact
# (Model.critical_dt rule "contacts"; dt = 1.48× the former 0.2 × rule "bonds" on the Meano
# section). Measured (bench/profile_impact.py; /tmp studies in the #14 note): Meano, κ = 20,
# seed 0, 1.5 s: penetration 0.451 → 0.409 m, bulging 0.295 → 0.312 m (within the seed-to-seed
# spread), ledger closure 0.30 % → 0.56 %; tiny test impact, seeds 0–3: closure 0.6–0.7 % →
# 0.8–1.0 %. At 0.5 (2.1× the step) the tiny closure reached 1.4–2.0 %, at the 2 % bar of
# DESIGN's energy check (Meano: 0.82 %): the closure grows about as dt^1.5 here.
# Eight Meano seeds at 0.25 / 0.35 / 0.5 (bench/dt_study.py, bench/README.md session 8): the
# downhill displacement moves by -0.012 ± 0.009 m from 0.35 to 0.25 and by -0.031 ± 0.010 m
# (-9 %, paired by seed) to 0.5, the closure averages 0.43 / 0.68 / 1.08 %: 0.5 is not
# converged, so the step stays at 0.35 although 0.5 would take 31 % of an impact's steps off.
IMPACT_DT_SAFETY = 0.35
IMPACT_DT_RULE = "contacts"


@dataclass
class ImpactRun:
    case: CaseSpec
    built: Built
    outputs: dict
    before: dict
    after: dict
    history: dict = field(default_factory=dict)
    broken_bonds_xy: np.ndarray | None = None
    broken_bonds_role: np.ndarray | None = None   # builder ROLE_* of each of broken_bonds_xy


def _material_state(model, index) -> dict:
    d = model.disks
    return {"xy": np.c_[d.x[index], d.y[index]].copy(), "r": d.r[index].copy()}


def _earlier_impact(built: Built, case: CaseSpec, sblock, member_r: float) -> None:
    """Throw the same block at the same spot, let it come to rest, take it away, re-settle."""
    model = built.model
    clump = place_block(built, case, sblock, member_r)
    model.set_phase(local_damping=0.0, dt_safety=IMPACT_DT_SAFETY, dt_rule=IMPACT_DT_RULE)
    e_in = sblock.energy_J
    t_end = model.time_s + case.max_time_s
    t_min = model.time_s + MIN_TIME_S

    def done(m) -> bool:
        if m.time_s <= t_min:
            return False
        ke = m.kinetic_energy()
        return ke < REST_FRACTION * e_in or m.time_s > t_end or block_clear(m, case, clump, sblock.size_m, e_in, ke)

    model.run(time_s=case.max_time_s, chunk=400, until=done)
    model.remove_clump(clump)
    model.set_phase(local_damping=0.7, dt_safety=0.25)
    settle(model, 0.1, ratio=1e-3)


def run_impact(case: CaseSpec, progress=None, materials=None, region_ledger: bool = False,
               snapshot_times: tuple[float, ...] = (), pictures: bool = False) -> ImpactRun:
    """Simulate `case`. `progress(fraction, text)` is called as the run goes; `region_ledger`
    samples where the energy goes (impact/ledger_regions.py) into `outputs['region_ledger']`;
    `snapshot_times` [s] keeps the material's positions and intact-bond flags at those impact
    times in `history['snapshots']` (a list of (t, xy, broken)).

    The energy split is sampled from the first record on, every 10th record (every record with
    `pictures`, so that a 10 ms impact has its 40 samples); `pictures` also keeps, at every
    record, the footprint depth measured as `uphill_penetration_m` is (metrics.FootprintDepth)
    in `history['footprint']`. Neither changes the run: both only read the state. The history
    also holds `first_contact_s` and `penetration_end_s` (metrics.impact_force)."""
    t0 = time.perf_counter()
    mats = materials or load_materials(case.embankment.materials)
    # the model is the case's material set before its effects: the effects are in the case's spec
    # hash, so a row keyed (spec hash, model hash) agrees with campaign/rows.py
    m_hash = model_hash(case, mats)
    if case.effects:
        from embank_design.gap.effects import apply_to_case  # noqa: PLC0415 (optional path)
        case, mats = apply_to_case(case, mats)
    res = preset(case.embankment.resolution)
    sblock = slice_block(case, mats)
    built = get_built(case.embankment, case.seed, mats,
                      progress=(lambda k, n: progress(0.3 * k / n, f"building layer {k}/{n}")) if progress else None)
    prepare(built, mats)
    if case.effects:
        from embank_design.gap.effects import apply_to_model  # noqa: PLC0415
        apply_to_model(case, mats, built)
    model = built.model
    if case.slice_model == "D":
        _spread(built, case, sblock)
    d = model.disks
    n_material = model.n_disks
    mat_idx = np.arange(n_material)
    before = _material_state(model, mat_idx)
    before["group"] = d.group.copy()
    bonds_before = model.bonds.broken.copy()
    face_dn = np.nonzero(built.side == 1)[0]
    y_top = float(np.max(d.y[d.group == st.GROUP_SOIL] + d.r[d.group == st.GROUP_SOIL]))
    crest = np.nonzero((d.y > y_top - 2.0 * res.soil_r_max_m) & np.isin(d.group, metrics.MATERIAL_GROUPS))[0]
    crest_y0 = d.y[crest].copy()
    face_xy0 = np.c_[d.x[face_dn], d.y[face_dn]].copy()

    member_r = res.soil_r_max_m
    for n in range(case.impact_number - 1):  # earlier impacts on the same spot (cumulative damage)
        if progress is not None:
            progress(0.3, f"earlier impact {n + 1}/{case.impact_number - 1}")
        _earlier_impact(built, case, sblock, member_r)
    clump = place_block(built, case, sblock, member_r)
    members = np.nonzero(model.disks.clump == clump)[0]
    if case.slice_model == "C":
        surface = _fill_surface(model)
        model.set_side_shear(*side_shear_arrays(model, case, mats, sblock.width_m, sblock.slice_parameter, surface))
    model.set_phase(local_damping=0.0, dt_safety=IMPACT_DT_SAFETY, dt_rule=IMPACT_DT_RULE)
    model.reset_ledger()
    steps0 = model.n_steps
    e_in = sblock.energy_J + 0.5 * model.clumps.I[clump] * sblock.spin_rad_s**2
    a_up = math.radians(case.embankment.geometry.uphill_face_deg)
    n_in = np.array([math.sin(a_up), -math.cos(a_up)])

    g = case.embankment.geometry
    hist = {k: [] for k in ("t", "bx", "by", "bvx", "bvy", "depth", "face_disp", "footprint", "kinetic",
                            "friction", "damping", "bond_breakage", "elastic", "gravity", "side_shear")}
    footprint = metrics.FootprintDepth(case, before, 2.0 * res.soil_r_max_m) if pictures else None
    a_dn = math.radians(g.downhill_face_deg)
    n_out = np.array([math.sin(a_dn), math.cos(a_dn)])
    escaped = [False]
    t_start = model.time_s

    def record(m) -> None:
        c = m.clumps
        hist["t"].append(m.time_s - t_start)
        hist["bx"].append(c.x[clump])
        hist["by"].append(c.y[clump])
        hist["bvx"].append(c.vx[clump])
        hist["bvy"].append(c.vy[clump])
        mxy = np.c_[m.disks.x[members], m.disks.y[members]]
        hist["depth"].append(metrics.block_depth(case, mxy, member_r))
        u = (np.c_[m.disks.x[face_dn], m.disks.y[face_dn]] - face_xy0) @ n_out if len(face_dn) else np.zeros(1)
        hist["face_disp"].append(float(u.max()))
        if footprint is not None:
            hist["footprint"].append(footprint(np.c_[m.disks.x[:n_material], m.disks.y[:n_material]],
                                               m.disks.r[:n_material]))
        if c.x[clump] > g.downhill_face_x(min(max(c.y[clump], 0.0), g.height_m)) or \
                (c.y[clump] > y_top and c.x[clump] > 0.5 * (g.uphill_face_x(g.height_m) + g.downhill_face_x(g.height_m))):
            escaped[0] = True

    ended_by = ["max_time"]   # one of ENDED_BY; "rest" is what `settled` means
    broken_at_start = model.bonds.broken.copy()   # this impact's rupture, not earlier impacts'

    # diagnostic runs (regional ledger, snapshot sequences) want the whole story, not the verdict
    stop_on_verdict = not (region_ledger or snapshot_times)

    def verdict_fixed(m) -> str | None:
        if not stop_on_verdict:
            return None
        if escaped[0]:
            return "escape"
        if _ruptured_layers(built, m.bonds.broken, broken_at_start) >= metrics.COLLAPSE_RUPTURED_LAYERS:
            return "rupture"
        return None

    def at_rest(m) -> bool:
        t = m.time_s - t_start
        if progress is not None:
            progress(0.3 + 0.7 * min(t / case.max_time_s, 1.0), f"impact t = {t:.3f} s")
        tenth = len(hist["t"]) % 10 == 0
        if tenth or pictures:   # the energy split from the first record (it read only the state)
            e = m.energy()
            for k, v in (("kinetic", e["kinetic"]), ("friction", e["friction"] + e["contact_release"]),
                         ("damping", e["viscous_damping"] + e["local_damping"]),
                         ("bond_breakage", e["bond_breakage"]), ("elastic", e["elastic"] - m._ref["elastic"]),
                         ("gravity", e["gravity_potential"] - m._ref["gravity_potential"]),
                         ("side_shear", e["side_shear"])):
                hist[k].append((hist["t"][-1], v / e_in))
        if t < MIN_TIME_S:
            return False
        if t >= case.max_time_s:
            return True
        if not tenth:
            return False
        if e["kinetic"] < REST_FRACTION * e_in and _block_in_contact(m, members, member_r):
            ended_by[0] = "rest"
            return True
        if stop_on_verdict and not escaped[0] and block_clear(m, case, clump, sblock.size_m, e_in, e["kinetic"]):
            ended_by[0] = "clear"
            return True
        fixed = verdict_fixed(m)
        if fixed is not None:
            ended_by[0] = fixed
            return True
        return False

    snaps, snap_times = [], sorted(snapshot_times)
    if snap_times:
        keep_record = record

        def record(m) -> None:  # noqa: F811 (the recorder with snapshots)
            keep_record(m)
            t = m.time_s - t_start
            while snap_times and t >= snap_times[0]:
                snap_times.pop(0)
                snaps.append((t, np.c_[m.disks.x[:n_material], m.disks.y[:n_material]].copy(),
                              m.bonds.broken.copy()))

    regional = None
    if region_ledger:
        from embank_design.impact import ledger_regions as lr  # noqa: PLC0415 (diagnostic path)

        bxy = np.c_[0.5 * (d.x[model.bonds.i] + d.x[model.bonds.j]), 0.5 * (d.y[model.bonds.i] + d.y[model.bonds.j])]
        reg_disk = lr.region_of(d.x[:n_material], d.y[:n_material], g, case.impact_height_m, sblock.size_m)
        reg_bond = lr.region_of(bxy[:, 0], bxy[:, 1], g, case.impact_height_m, sblock.size_m)
        regional = lr.RegionLedger(model, reg_disk, np.nonzero(built.bond_role == ROLE_GEOGRID)[0])
        phase_marked = [False]
        plain_record = record

        def record(m) -> None:  # noqa: F811 (the recorder with the regional sampling)
            plain_record(m)
            t = m.time_s - t_start
            regional.sample(m, t)
            c = m.clumps
            v_n = c.vx[clump] * n_in[0] + c.vy[clump] * n_in[1]
            if not phase_marked[0] and t > 0.002 and v_n <= 0.05 * sblock.velocity_m_s:
                regional.mark_phase("penetration")
                phase_marked[0] = True

    record(model)
    fine = max(1, round(RECORD_FINE_S / model.dt))
    t_fine = min(RECORD_FINE_UNTIL_S, case.max_time_s)
    model.run(time_s=t_fine, chunk=fine, on_chunk=record, until=at_rest)
    if ended_by[0] == "max_time" and model.time_s - t_start < case.max_time_s:
        coarse = max(1, round(RECORD_COARSE_S / model.dt))
        model.run(time_s=case.max_time_s - (model.time_s - t_start), chunk=coarse, on_chunk=record, until=at_rest)

    e = model.energy()
    d = model.disks
    after = _material_state(model, mat_idx)
    strip = 2.0 * res.soil_r_max_m
    pen = metrics.uphill_penetration(case, before, after, strip)
    down, down_h = metrics.downhill_displacement(case, face_xy0, np.c_[d.x[face_dn], d.y[face_dn]], face_xy0[:, 1])
    settle = metrics.crest_settlement(crest_y0, d.y[crest])
    newly = (model.bonds.broken == 1) & (bonds_before == 0)
    role = built.bond_role
    n_grid = int(np.sum(newly & (role == ROLE_GEOGRID)))
    n_face = int(np.sum(newly & np.isin(role, (ROLE_FACING, ROLE_ANCHOR))))
    n_ruptured = _ruptured_layers(built, model.bonds.broken, bonds_before)
    t = np.asarray(hist["t"])
    v_in = np.asarray(hist["bvx"]) * n_in[0] + np.asarray(hist["bvy"]) * n_in[1]
    f_peak, duration, t_end_pen = metrics.impact_force(t, np.asarray(hist["bvx"]), np.asarray(hist["bvy"]), v_in,
                                                       sblock.mass_per_m_kg, model.g)
    sp = g.thickness_at(case.impact_height_m)
    settled = ended_by[0] in ("rest", "clear")
    stopped = (not escaped[0]) and settled
    elastic0 = model._ref["elastic"]
    out = {
        "uphill_penetration_m": pen,
        "uphill_penetration_peak_m": _peak_depth(hist, t_end_pen),
        "downhill_displacement_m": down,
        "downhill_displacement_height_m": down_h,
        "crest_settlement_m": settle,
        "broken_bonds_geogrid": n_grid,
        "broken_bonds_facing": n_face,
        "broken_bonds_soil": int(np.sum(newly & (role == ROLE_SOIL))),
        "ruptured_layers": n_ruptured,
        "block_stopped": bool(stopped),
        "settled": settled,
        "ended_by": ended_by[0],
        "collapsed": bool(metrics.is_collapsed(stopped, sp, pen, down, n_ruptured)),
        "max_impact_force_N_per_m": f_peak,
        "impact_force_kN": f_peak * sblock.width_m / 1e3,
        "impact_duration_s": duration,
        "energy_friction": (e["friction"] + e["contact_release"]) / e_in,
        "energy_damping": (e["viscous_damping"] + e["local_damping"]) / e_in,
        "energy_bond_breakage": e["bond_breakage"] / e_in,
        "energy_elastic": (e["elastic"] - elastic0) / e_in,
        "energy_kinetic": e["kinetic"] / e_in,
        "energy_gravity": (e["gravity_potential"] - model._ref["gravity_potential"]) / e_in,
        "energy_side_shear": e["side_shear"] / e_in,
        "energy_balance_error": abs(e["total"] - model._ref["total"]) / e_in,
        "impact_time_s": float(t[-1]) if len(t) else 0.0,
        "porosity": built.info.get("porosity"),
        "unit_weight_kN_m3": built.info.get("unit_weight_kN_m3"),
        "drift_median_m": built.info.get("drift_median_m"),
        "drift_p99_m": built.info.get("drift_p99_m"),
        "prep_broken_bonds": built.info.get("prep_broken_bonds"),
        "slice_model": case.slice_model,
        "slice_parameter": sblock.slice_parameter,
        "slice_width_m": sblock.width_m,
        "slice_block_size_m": sblock.size_m,
        "slice_block_mass_kg_m": sblock.mass_per_m_kg,
        "materials": mats.name,
        "model_hash": m_hash,
        "n_disks": model.n_disks,
        "n_steps": model.n_steps - steps0,
        "wall_time_s": time.perf_counter() - t0,
        "solver_version": SOLVER_VERSION,
        "spec_hash": spec_hash(case),
    }
    if regional is not None:
        from embank_design.embankment.builder import ROLE_NAMES  # noqa: PLC0415

        out["region_ledger"] = regional.summary(e_in, built.bond_role, reg_bond, ROLE_NAMES)
        out["region_ledger"]["global_viscous"] = e["viscous_damping"] / e_in
        out["region_ledger"]["global_friction"] = (e["friction"]) / e_in
    bb = np.nonzero(newly)[0]
    broken_xy = np.c_[0.5 * (d.x[model.bonds.i[bb]] + d.x[model.bonds.j[bb]]),
                      0.5 * (d.y[model.bonds.i[bb]] + d.y[model.bonds.j[bb]])]
    after["group"] = d.group[mat_idx].copy()
    after["block_xy"] = np.c_[d.x[members], d.y[members]].copy()
    after["block_r"] = member_r
    after["block_centre"] = np.array([model.clumps.x[clump], model.clumps.y[clump]])
    after["t_s"] = model.time_s - t_start
    history = {k: np.asarray(v) for k, v in hist.items()}
    history["snapshots"] = snaps
    history["first_contact_s"] = t_end_pen - duration
    history["penetration_end_s"] = t_end_pen
    return ImpactRun(case, built, out, before, after, history, broken_xy, role[bb].copy())


def block_clear(model, case: CaseSpec, clump: int, size_m: float, e_in_J: float,
                kinetic_J: float | None = None) -> bool:
    """The block can no longer touch the footprint and the embankment is at rest: the block's
    centre is on the uphill side of the uphill face, its energy height (centre height plus all
    its kinetic energy, spin included, turned into height: an upper bound, since nothing but
    friction and damping acts on it) is more than one block size below the impact point, and the
    kinetic energy of everything but the block is under REST_FRACTION of the input."""
    c = model.clumps
    g = case.embankment.geometry
    y = float(c.y[clump])
    if c.x[clump] > g.uphill_face_x(min(max(y, 0.0), g.height_m)):
        return False
    ke_block = 0.5 * c.m[clump] * (c.vx[clump] ** 2 + c.vy[clump] ** 2) + 0.5 * c.I[clump] * c.w[clump] ** 2
    if y + ke_block / (c.m[clump] * model.g) >= case.impact_height_m - size_m:
        return False
    kinetic = model.kinetic_energy() if kinetic_J is None else kinetic_J
    return kinetic - ke_block < REST_FRACTION * e_in_J


def _ruptured_layers(built: Built, broken: np.ndarray, broken_before: np.ndarray) -> int:
    """Layers whose geogrid has a bond broken that was intact in `broken_before`."""
    newly = (broken != 0) & (broken_before == 0) & (built.bond_role == ROLE_GEOGRID)
    return int(len(np.unique(built.bond_layer[newly])))


def _spread(built: Built, case: CaseSpec, sblock) -> None:
    """Slice model D: widen the slice away from the impact patch (impact/spreading.py), then
    re-equilibrate; bonds that break here are counted with the preparation's."""
    from embank_design.impact.spreading import SETTLE_S, apply_spreading, spreading_scale  # noqa: PLC0415

    model = built.model
    d = model.disks
    s = spreading_scale(d.x, d.y, case.embankment.geometry, case.impact_height_m, sblock.size_m,
                        sblock.slice_parameter)
    broken0 = int(np.sum(model.bonds.broken))
    factor = apply_spreading(model, s, d.clump < 0)
    model.set_phase(local_damping=0.7, dt_safety=0.25)
    built.info["spread_unbalanced_force_ratio"] = settle(model, SETTLE_S, ratio=1e-3)
    built.info["spread_factor_max"] = float(factor.max())
    built.info["prep_broken_bonds"] = built.info.get("prep_broken_bonds", 0) + int(np.sum(model.bonds.broken)) - broken0


def _peak_depth(hist: dict, t_end_s: float) -> float:
    """Deepest block point below the original face up to the end of the penetration phase (the
    block's speed into the face down to 5 % of its impact value, metrics.impact_force): later the
    block may ride up, fly over the crest or fall along the face, which is not penetration."""
    t = np.asarray(hist["t"])
    depth = np.asarray(hist["depth"])
    sel = t <= t_end_s + 1e-12
    return float(max(depth[sel].max(), 0.0)) if sel.any() else 0.0


def _fill_surface(model):
    """y of the fill surface as a function of x (upper envelope of the material, 0.1 m bins)."""
    d = model.disks
    mat = np.isin(d.group, metrics.MATERIAL_GROUPS)
    x, top = d.x[mat], d.y[mat] + d.r[mat]
    edges = np.arange(x.min() - 0.1, x.max() + 0.2, 0.1)
    k = np.digitize(x, edges) - 1
    ymax = np.full(len(edges) - 1, -np.inf)
    np.maximum.at(ymax, k, top)
    centres = 0.5 * (edges[1:] + edges[:-1])
    ok = np.isfinite(ymax)
    return lambda xq: np.interp(xq, centres[ok], ymax[ok])


def _block_in_contact(model, members, member_r: float) -> bool:
    """Any block member within 1 % of a radius of touching a material disk or the foundation."""
    from scipy.spatial import cKDTree  # noqa: PLC0415

    d = model.disks
    others = np.nonzero(~np.isin(np.arange(model.n_disks), members) & (d.clump < 0))[0]
    tree = cKDTree(np.c_[d.x[others], d.y[others]])
    reach = member_r + float(d.r[others].max()) * 1.01
    for i in members:
        for j in tree.query_ball_point((d.x[i], d.y[i]), reach):
            o = others[j]
            if np.hypot(d.x[o] - d.x[i], d.y[o] - d.y[i]) <= 1.01 * (d.r[o] + member_r):
                return True
    return False


def run_case(case: CaseSpec) -> dict:
    """The DESIGN §6 outputs of one impact case."""
    return run_impact(case).outputs
