"""One impact on the 3D segment (DESIGN §5a, §6 "In 3D"): the real block at its size, mass and
density against the built segment; the §6 outputs measured on the segment (impact/metrics3d.py).

The half model (default): the segment z ∈ [0, L_half] with the frictionless symmetry plane at
z = 0 through the block's centre; the block is the half of the real block on z ≥ 0 — its full
size, half its mass (and so half its inertia about z), moving in the plane (no z translation,
no rotation about x or y: dem3d.state.LOCK_*) — and the input energy is half the real block's.
Forces on the whole block (`impact_force_kN`) are twice the half block's. The full model
(`full=True`, for the half-vs-full test): a segment of length 2·L_half, both ends frictionless
walls, the whole block free at its middle.

Contacts: the block is a concrete-like material ten times as stiff as the fill (the 2D set's
block_kn 10× the fill's), block–fill friction 0.5 (the 2D set's block_mu); every contact keeps
the viscous damping ratio of the build, segment3d.CONTACT_DAMPING = 0.2 (a normal restitution of
exp(−πβ/√(1−β²)) = 0.53 for a binary contact); no local damping in the impact.

Ending rules as in 2D (impact/runner.py ENDED_BY): at rest (kinetic energy below REST_FRACTION
of the input, block in contact), "clear" (the embankment at rest, the block thrown back with too
little energy to reach the footprint), the block escaped, geogrids torn in
COLLAPSE_RUPTURED_LAYERS layers, or the maximum time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from embank_design.config import CaseSpec, spec_hash
from embank_design.dem3d import bodies as bd
from embank_design.dem3d import state as st
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import SOLVER_VERSION
from embank_design.embankment.cache3d import get_segment
from embank_design.embankment.materials3d import Fill3D, preset3d
from embank_design.embankment.segment3d import (CONTACT_DAMPING, DOWNHILL, ROLE_ANCHOR,
                                                ROLE_FACING, ROLE_GEOGRID, ROLE_SOIL, Segment,
                                                _Section)
from embank_design.impact import budget3d
from embank_design.impact import metrics3d as m3
from embank_design.impact.metrics import COLLAPSE_RUPTURED_LAYERS, impact_force, is_collapsed
from embank_design.impact.provenance import model_hash_3d
from embank_design.impact.runner import (MIN_TIME_S, RECORD_COARSE_S, RECORD_FINE_S,
                                         RECORD_FINE_UNTIL_S, REST_FRACTION)

DEFAULT_HALF_LENGTH_M = 3.0   # L_half [m] until the convergence study settles it (DESIGN §5a)
IMPACT_DT_SAFETY = 0.25       # dt = this × the critical step (the build's)
BLOCK_STIFFNESS_FACTOR = 10.0  # block contact stiffness over the fill's [-]
BLOCK_MU = 0.5                # block–fill friction [-]
START_GAP_M = 0.02            # the block starts this far clear of the uphill face [m]
EARLIER_SETTLE_S = 1.0        # re-settle after an earlier impact's block is taken away [s]


@dataclass
class Impact3D:
    case: CaseSpec
    segment: Segment
    outputs: dict
    before: dict
    after: dict
    history: dict = field(default_factory=dict)
    maps: dict = field(default_factory=dict)
    broken_bonds_xyz: np.ndarray | None = None
    broken_bonds_role: np.ndarray | None = None


def _state(model, idx) -> dict:
    s = model.s
    return {"x": s.x[idx].copy(), "y": s.y[idx].copy(), "z": s.z[idx].copy(),
            "r": s.r[idx].copy(), "group": s.group[idx].copy()}


def _block_geometry(case: CaseSpec) -> tuple[str, float]:
    """('box' or 'sphere', edge or diameter [m]) of the real block."""
    return ("box" if case.block.shape == "cubic" else "sphere"), case.block.size_m


def _place_block(model, case: CaseSpec, sec: _Section, z_c: float, full: bool) -> int:
    """The block just clear of the uphill face at the impact height, moving at the case's
    velocity and incidence; returns its body index."""
    kind, size = _block_geometry(case)
    h = case.impact_height_m
    n_up = sec.n_up
    # the centre's distance to the face plane (inward normal n_up) is −(reach + gap): reach is
    # the radius, or for a box the (lowest, front) corner's offset along −n_up
    reach = 0.5 * size if kind == "sphere" else 0.5 * size * (abs(n_up[0]) + abs(n_up[1]))
    x_c = (-(reach + START_GAP_M) - h * n_up[1]) / n_up[0]
    inc = math.radians(case.block.incidence_deg)
    v = (case.block.velocity_m_s * math.cos(inc), -case.block.velocity_m_s * math.sin(inc), 0.0)
    w = (0.0, 0.0, case.block.spin_rad_s)
    mass = case.block.mass_kg * (1.0 if full else 0.5)
    lock = 0 if full else (st.LOCK_Z_TRANSLATION | st.LOCK_XY_ROTATION)
    mat = model.materials.id("block")
    if kind == "box":
        body = bd.box((x_c, h, z_c), (size, size, size), mass_kg=mass, v=v, w=w, material=mat,
                      lock=lock)
    else:
        body = bd.rigid_sphere((x_c, h, z_c), 0.5 * size, mass_kg=mass, v=v, w=w, material=mat,
                               lock=lock)
    return int(model.add_bodies(body)[0])


def _corners(model, b: int) -> np.ndarray:
    """World coordinates of a box's 8 corners (a sphere: its centre), shape (k, 3)."""
    B = model.bodies
    c = np.array([B.x[b], B.y[b], B.z[b]])
    if B.shape[b] == st.BODY_SPHERE:
        return c[None, :]
    R = bd.rotation_matrix((B.q0[b], B.q1[b], B.q2[b], B.q3[b]))
    h = np.array([B.hx[b], B.hy[b], B.hz[b]])
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    return c + (signs * h) @ R.T


def _block_gap(model, b: int) -> np.ndarray:
    """Gap between every sphere and the block's surface [m] (negative: overlap)."""
    B, s = model.bodies, model.s
    d = np.c_[s.x - B.x[b], s.y - B.y[b], s.z - B.z[b]]
    if B.shape[b] == st.BODY_SPHERE:
        return np.linalg.norm(d, axis=1) - B.hx[b] - s.r
    R = bd.rotation_matrix((B.q0[b], B.q1[b], B.q2[b], B.q3[b]))
    local = d @ R                                    # body frame
    h = np.array([B.hx[b], B.hy[b], B.hz[b]])
    outside = np.maximum(np.abs(local) - h, 0.0)
    inside = np.minimum(np.max(np.abs(local) - h, axis=1), 0.0)
    return np.linalg.norm(outside, axis=1) + inside - s.r


def _in_contact(model, b: int) -> bool:
    """The block within 1 % of a radius of touching a sphere (the fill, the nets or the
    foundation's spheres, which cover the floor plane)."""
    return bool(np.any(_block_gap(model, b) <= 0.01 * model.s.r))


def _material(model, fill: Fill3D) -> None:
    if "block" not in [m.name for m in model.materials.materials]:
        k = BLOCK_STIFFNESS_FACTOR
        model.add_material(Material("block", k * fill.kn_N_m, k * fill.kt_N_m, BLOCK_MU,
                                    CONTACT_DAMPING, CONTACT_DAMPING))
        model.set_pair("block", "geogrid", mu=BLOCK_MU)


# Levers of the "if a target will not come" list that act on a built segment without
# rebuilding it (a study, not the model: defaults are none): each raises a resistance or the
# dissipation, so the built state stays in equilibrium.
LEVERS = {
    "interface_mu": "fill–geogrid contact friction [-] (built with 0.46 × 0.65)",
    "fill_mu_r": "fill rolling resistance [-] (the element fit's 0.1)",
    "cohesion_factor": "fill bonds' stiffness and so strength × this [-] (c ∝ it)",
    "contact_damping": "viscous damping ratio of every contact [-] (the build's 0.2)",
    "geogrid_strength_factor": "geogrid strands' and anchors' failure strain and so strength × this "
                               "[-] (the product's 50 kN/m at 11 %; stiffness unchanged)",
}


def apply_levers(model, seg: Segment, levers: dict) -> None:
    """Set the LEVERS named in `levers` on the built segment (before the block is placed)."""
    for name, v in levers.items():
        if name not in LEVERS:
            raise ValueError(f"lever {name!r}: valid {sorted(LEVERS)}")
        v = float(v)
        if name == "interface_mu":
            model.set_pair("fill", "geogrid", mu=v)
        elif name == "fill_mu_r":
            model.set_pair("fill", "fill", mu_r=v)
        elif name == "cohesion_factor":
            soil = (seg.bond_role == ROLE_SOIL)
            model.bonds.kn[soil] *= v
            model.bonds.kt[soil] *= v
            model._forces_valid = False
        elif name == "geogrid_strength_factor":
            grid = np.isin(seg.bond_role, (ROLE_GEOGRID, ROLE_ANCHOR))
            model.bonds.eps_n[grid] *= v
            model._forces_valid = False
        elif name == "contact_damping":
            names = [m.name for m in model.materials.materials]
            for a in names:
                for b in names:
                    model.set_pair(a, b, beta_n=v, beta_t=v)


def _energy_split(e: dict, e0: dict) -> dict:
    """The impact's energy split [J] from the ledger `e` against its state `e0` at release:
    kinetic (as is), friction (sliding, contact release, rolling), damping (viscous, local,
    the block's), bond breakage, elastic and gravity (changes)."""
    def change(*names):          # in the order the sums were written before: the same numbers
        v = sum(e[n] for n in names)
        for n in names:
            v -= e0[n]
        return v
    return {"kinetic": e["kinetic"],
            "friction": change("friction", "contact_release", "rolling"),
            "damping": change("viscous_damping", "local_damping", "viscous_damping_body"),
            "bond_breakage": change("bond_breakage"), "elastic": change("elastic"),
            "gravity": change("gravity_potential")}


def _remove_bodies(model) -> None:
    model.bodies = st.empty_bodies()
    model._invalidate()


def _energy_in(model, b: int) -> float:
    B = model.bodies
    e = 0.5 * B.m[b] * (B.vx[b] ** 2 + B.vy[b] ** 2 + B.vz[b] ** 2)
    return float(e + 0.5 * B.I3[b] * B.wz[b] ** 2)


def _earlier_impact(model, case: CaseSpec, sec: _Section, z_c: float, full: bool) -> dict:
    """Throw the block at the same spot, let it come to rest (or the maximum time), take it away,
    re-settle with local damping; returns what happened."""
    b = _place_block(model, case, sec, z_c, full)
    e_in = _energy_in(model, b)
    model.set_phase(local_damping=0.0, dt_safety=IMPACT_DT_SAFETY)
    t0 = model.time_s

    def done(m) -> bool:
        t = m.time_s - t0
        return t > MIN_TIME_S and m.energy()["kinetic"] < REST_FRACTION * e_in
    model.run(time_s=case.max_time_s, chunk=2000, on_chunk=done)
    t_run = model.time_s - t0
    _remove_bodies(model)
    model.set_phase(local_damping=0.5, dt_safety=IMPACT_DT_SAFETY)
    model.run(time_s=EARLIER_SETTLE_S, chunk=2000)
    return {"earlier_impact_time_s": t_run}


def _interface_under_block(seg: Segment, case: CaseSpec) -> float:
    """Height of the plane under the block for the momentum budget [m]: the built geogrid net
    highest under the block's lower edge (its nodes' mean height: the lifts compact to a little
    under their nominal 0.6 m), else the nominal layer interface (unreinforced)."""
    g = case.embankment.geometry
    lower = case.impact_height_m - 0.5 * case.block.size_m
    y = seg.model.s.y
    heights = [float(y[seg.net == k].mean()) for k, net in enumerate(seg.nets)
               if net["kind"] == "geogrid" and np.any(seg.net == k)]
    under = [h for h in heights if h <= lower]
    if under:
        return max(under)
    return budget3d.interface_below(case.impact_height_m, case.block.size_m, g.height_m / g.n_layers)


def _torn_layers(seg: Segment, newly: np.ndarray, full: bool, block_size_m: float) -> int:
    """Geogrid layers torn over a width of one block size (metrics3d: ruptured layer)."""
    b = seg.model.bonds
    n = 0
    for k, net in enumerate(seg.nets):
        if net["kind"] != "geogrid":
            continue
        ids = np.flatnonzero(seg.net == k)
        if len(ids) != net["n_u"] * net["n_v"]:
            continue            # the net lost nodes (a build never does)
        mine = newly & (seg.bond_role == ROLE_GEOGRID) & (seg.bond_layer == net["layer"])
        if not mine.any():
            continue
        width = m3.torn_width(ids.reshape(net["n_v"], net["n_u"]), b.i, b.j, mine,
                              net["spacing_z_m"])
        if width * (1.0 if full else 2.0) >= block_size_m:
            n += 1
    return n


def run_impact3d(case: CaseSpec, half_length_m: float = DEFAULT_HALF_LENGTH_M,
                 fill: Fill3D | None = None, full: bool = False, progress=None,
                 pictures: bool = False, segment: Segment | None = None,
                 levers: dict | None = None, budget: bool = False) -> Impact3D:
    """Simulate `case` on the 3D segment. `progress(fraction, text)` is called as the run goes;
    `pictures` keeps the footprint depth at every record and the energy split at every record.
    `segment` : a built segment to use (else the cached one for the case)
    levers : {name: value} of LEVERS, a lever study on the built segment (in the model hash)
    budget : sample the regional momentum and energy budget (impact/budget3d.py) into
        `outputs['momentum_budget']` and `history['budget']`"""
    t_wall = time.perf_counter()
    if case.effects:
        raise ValueError(f"effects={case.effects!r}: the effect library (DESIGN §10) is not "
                         "built for the 3D model yet; valid: none")
    if case.slice_model != "B" or case.slice_parameter is not None:
        raise ValueError(f"slice_model={case.slice_model!r}, slice_parameter="
                         f"{case.slice_parameter!r}: the 3D model has no slice; valid: none")
    fill = fill or Fill3D()
    res = preset3d(case.embankment.resolution)
    spec = case.embankment
    length = 2.0 * half_length_m if full else half_length_m
    levers = dict(levers or {})
    m_hash = model_hash_3d(case, fill, res, half_length_m, full, levers=levers)
    if segment is None:
        segment = get_segment(spec, case.seed, fill, res, length, spec.reinforced,
                              progress=(lambda k, n: progress(0.3 * k / n, f"building layer {k}/{n}"))
                              if progress else None)
    seg = segment
    model = seg.model
    build_info = dict(seg.info)
    _material(model, fill)
    apply_levers(model, seg, levers)
    z_c = half_length_m if full else 0.0
    sec = _Section(spec)
    g = spec.geometry
    s = model.s
    material = np.flatnonzero(np.isin(s.group, m3.MATERIAL_GROUPS))
    soil = s.group == st.GROUP_SOIL
    y_top = float(np.max(s.y[soil] + s.r[soil]))
    crest = np.flatnonzero((s.y > y_top - 2.0 * res.r_max_m) & np.isin(s.group, m3.MATERIAL_GROUPS))
    crest_y0 = s.y[crest].copy()
    face_dn = np.flatnonzero((seg.side == DOWNHILL) & (s.group == st.GROUP_FACING))
    face0 = np.c_[s.x[face_dn], s.y[face_dn], s.z[face_dn]].copy()
    before = _state(model, material)
    earlier = {}
    for n in range(case.impact_number - 1):
        if progress is not None:
            progress(0.3, f"earlier impact {n + 1}/{case.impact_number - 1}")
        earlier = _earlier_impact(model, case, sec, z_c, full)
    bonds_before = model.bonds.broken.copy()
    t_impact = time.perf_counter()
    b = _place_block(model, case, sec, z_c, full)
    model.set_phase(local_damping=0.0, dt_safety=IMPACT_DT_SAFETY)
    model.ledger[:] = 0.0        # the impact's own dissipation (the build's is in seg.info)
    model.reset_energy_reference()
    e0 = model.energy()
    steps0 = model.n_steps
    e_in = _energy_in(model, b)
    n_in, _, n_out = m3.face_frames(case)
    B = model.bodies
    radius = float(B.hx[b]) if B.shape[b] == st.BODY_SPHERE else 0.0
    footprint = m3.SectionFootprint(case, before, z_c, res.r_max_m) if pictures else None
    ledger = None
    if budget:
        y_i = _interface_under_block(seg, case)
        ledger = budget3d.MomentumBudget(model, b, material, y_i, seg.bond_role, half_length_m, z_c, full)
    hist = {k: [] for k in ("t", "bx", "by", "bz", "bvx", "bvy", "bvz", "depth", "face_disp",
                            "footprint", "kinetic", "friction", "damping", "bond_breakage",
                            "elastic", "gravity")}
    escaped = [False]
    t_start = model.time_s
    ended_by = ["max_time"]

    def record(m) -> None:
        B = m.bodies
        hist["t"].append(m.time_s - t_start)
        if ledger is not None:
            ledger.sample(m, m.time_s - t_start)
        for k, a in (("bx", B.x), ("by", B.y), ("bz", B.z), ("bvx", B.vx), ("bvy", B.vy),
                     ("bvz", B.vz)):
            hist[k].append(float(a[b]))
        hist["depth"].append(m3.block_depth(_corners(m, b)[:, :2], n_in, radius))
        s = m.s
        if len(face_dn):
            u = (np.c_[s.x[face_dn], s.y[face_dn]] - face0[:, :2]) @ n_out
            hist["face_disp"].append(float(u.max()))
        else:
            hist["face_disp"].append(0.0)
        if footprint is not None:
            hist["footprint"].append(footprint(s.x[material], s.y[material], s.z[material],
                                               s.r[material]))
        x, y = float(B.x[b]), float(B.y[b])
        if x > g.downhill_face_x(min(max(y, 0.0), g.height_m)) or \
                (y > y_top and x > 0.5 * (g.uphill_face_x(g.height_m) + g.downhill_face_x(g.height_m))):
            escaped[0] = True

    def energy_split(m) -> dict:
        e = m.energy()
        for k, v in _energy_split(e, e0).items():
            hist[k].append((hist["t"][-1], v / e_in))
        return e

    def done(m) -> bool:
        t = m.time_s - t_start
        if progress is not None:
            progress(0.3 + 0.7 * min(t / case.max_time_s, 1.0), f"impact t = {t:.3f} s")
        tenth = len(hist["t"]) % 10 == 0
        e = energy_split(m) if (tenth or pictures) else None
        if t < MIN_TIME_S or not tenth:
            return t >= case.max_time_s
        if t >= case.max_time_s:
            return True
        if e["kinetic"] < REST_FRACTION * e_in and _in_contact(m, b):
            ended_by[0] = "rest"
            return True
        if escaped[0]:
            ended_by[0] = "escape"
            return True
        newly = (m.bonds.broken != 0) & (bonds_before == 0)
        if _torn_layers(seg, newly, full, case.block.size_m) >= COLLAPSE_RUPTURED_LAYERS:
            ended_by[0] = "rupture"
            return True
        if _clear(m, case, b, e_in, e["kinetic"]):
            ended_by[0] = "clear"
            return True
        return False

    def on_chunk(m) -> bool:
        record(m)
        return done(m)

    record(model)
    energy_split(model)
    fine = max(1, round(RECORD_FINE_S / model.dt))
    model.run(time_s=min(RECORD_FINE_UNTIL_S, case.max_time_s), chunk=fine, on_chunk=on_chunk)
    if ended_by[0] == "max_time" and model.time_s - t_start < case.max_time_s - 1e-9:
        coarse = max(1, round(RECORD_COARSE_S / model.dt))
        model.run(time_s=case.max_time_s - (model.time_s - t_start), chunk=coarse,
                  on_chunk=on_chunk)

    e = model.energy()
    s = model.s
    after = _state(model, material)
    pen = m3.SectionFootprint(case, before, z_c, res.r_max_m)(after["x"], after["y"], after["z"],
                                                              after["r"])
    face1 = np.c_[s.x[face_dn], s.y[face_dn], s.z[face_dn]]
    z_range = (z_c - half_length_m, z_c + half_length_m) if full else (0.0, half_length_m)
    dmap = m3.downhill_map(case, face0, face1, z_range) if len(face_dn) else None
    down = m3.downhill_displacement(dmap, full) if dmap is not None else \
        m3.downhill_displacement({"displacement_m": np.full((1, 1), np.nan)}, full)
    cmap = m3.crater_map(case, before, after, z_c, half_length_m, full)
    newly = (model.bonds.broken != 0) & (bonds_before == 0)
    role = seg.bond_role
    n_torn = _torn_layers(seg, newly, full, case.block.size_m)
    t = np.asarray(hist["t"])
    v_in = np.asarray(hist["bvx"]) * n_in[0] + np.asarray(hist["bvy"]) * n_in[1]
    f_peak, duration, t_end_pen = impact_force(t, np.asarray(hist["bvx"]), np.asarray(hist["bvy"]),
                                               v_in, float(model.bodies.m[b]), -float(model.gravity[1]))
    scale = 1.0 if full else 2.0         # the whole block's force from the half's
    sp = g.thickness_at(case.impact_height_m)
    settled = ended_by[0] in ("rest", "clear")
    stopped = (not escaped[0]) and settled
    depth = np.asarray(hist["depth"])
    sel = t <= t_end_pen + 1e-12
    peak_depth = float(max(depth[sel].max(), 0.0)) if sel.any() else 0.0
    split = _energy_split(e, e0)
    out = {
        "model": "3d",
        "uphill_penetration_m": pen,
        "uphill_penetration_peak_m": peak_depth,
        **down,
        "crest_settlement_m": m3.crest_settlement(crest_y0, s.y[crest]),
        "broken_bonds_geogrid": int(np.sum(newly & (role == ROLE_GEOGRID))),
        "broken_bonds_facing": int(np.sum(newly & np.isin(role, (ROLE_FACING, ROLE_ANCHOR)))),
        "broken_bonds_soil": int(np.sum(newly & (role == ROLE_SOIL))),
        "ruptured_layers": n_torn,
        "block_stopped": bool(stopped),
        "settled": bool(settled),
        "ended_by": ended_by[0],
        "collapsed": bool(is_collapsed(stopped, sp, pen, down["downhill_displacement_m"], n_torn)),
        "max_impact_force_N_per_m": None,
        "impact_force_kN": scale * f_peak / 1e3,
        "impact_duration_s": duration,
        **{f"energy_{k}": v / e_in for k, v in split.items()},
        "energy_side_shear": 0.0,
        "energy_balance_error": abs(e["total"] - e0["total"]) / e_in,
        "impact_time_s": float(t[-1]) if len(t) else 0.0,
        "porosity": build_info.get("porosity"),
        "unit_weight_kN_m3": build_info.get("unit_weight_kN_m3"),
        "drift_p99_m": build_info.get("drift_p99_m"),
        "prep_broken_bonds": build_info.get("bonds_broken_after_bonding"),
        "slice_model": None, "slice_parameter": None, "slice_width_m": None,
        "segment_half_length_m": half_length_m,
        "full_model": bool(full),
        "levers": levers,
        "block_size_m": case.block.size_m,
        "model_hash": m_hash,
        "n_particles": int(model.n_spheres),
        "n_disks": int(model.n_spheres),
        "n_steps": int(model.n_steps - steps0),
        "dt_s": float(model.dt),
        "wall_time_s": time.perf_counter() - t_wall,
        "impact_wall_time_s": time.perf_counter() - t_impact,
        "build_wall_time_s": build_info.get("build_wall_time_s"),
        "build_cached": bool(build_info.get("cached", False)),
        "solver_version": SOLVER_VERSION,
        "spec_hash": spec_hash(case),
        **earlier,
    }
    bb = np.flatnonzero(newly)
    bi, bj = model.bonds.i[bb], model.bonds.j[bb]
    broken_xyz = 0.5 * np.c_[s.x[bi] + s.x[bj], s.y[bi] + s.y[bj], s.z[bi] + s.z[bj]]
    after["block_corners"] = _corners(model, b)
    after["block_centre"] = np.array([model.bodies.x[b], model.bodies.y[b], model.bodies.z[b]])
    after["t_s"] = model.time_s - t_start
    history = {k: np.asarray(v) for k, v in hist.items()}
    history["first_contact_s"] = t_end_pen - duration
    history["penetration_end_s"] = t_end_pen
    history["force_scale"] = scale
    if ledger is not None:
        out["momentum_budget"] = ledger.summary(e_in)
        history["budget"] = ledger.histories()
    return Impact3D(case, seg, out, before, after, history,
                    {"crater": cmap, "downhill": dmap, "z_c": z_c, "full": full},
                    broken_xyz, role[bb].copy())


def _clear(model, case: CaseSpec, b: int, e_in_J: float, kinetic_J: float) -> bool:
    """As runner.block_clear: the block on the uphill side, its energy height more than one block
    size below the impact point, everything else at rest."""
    B = model.bodies
    g = case.embankment.geometry
    y = float(B.y[b])
    if B.x[b] > g.uphill_face_x(min(max(y, 0.0), g.height_m)):
        return False
    ke_b = _energy_in(model, b)
    if y + ke_b / (B.m[b] * 9.81) >= case.impact_height_m - case.block.size_m:
        return False
    return kinetic_J - ke_b < REST_FRACTION * e_in_J


def run_case3d(case: CaseSpec, **kwargs) -> dict:
    """The DESIGN §6 outputs of one 3D impact case."""
    return run_impact3d(case, **kwargs).outputs
