"""Build an embankment as in the field: layer by layer inside a wire-mesh formwork.

Per layer: the wire-mesh facing of both faces is placed (held in place, as a formwork is);
fill is deposited above the layer inside it and compacted under gravity with local damping and
frictionless grains (the dense state a compacted fill reaches; friction is restored after);
the fill is trimmed to the layer top and re-settled; a geogrid chain is laid on top and bonded
to the upper end of the facing of that layer on both faces (seed §3.2: "the upper end of all the
formworks was anchored to the relevant geogrid"). The foot of each facing panel is tied to the
geogrid it stands on (a geogrid lies on the foundation too), so every layer is wrapped: without
that tie a panel's foot is held by friction alone and the 67° faces spread under self-weight.
Unreinforced: the facing panels are tied to each other, nothing else. At the end the facing is released and the
whole embankment re-equilibrated under gravity.

Construction runs at the fill's element-calibrated contact stiffness (soft enough for a long
time step), so no stiffness change is needed before an impact. The fill's cohesion bonds are
formed after the formwork is released and the section has re-settled, at the final stiffness,
each with its reference distance (dem/model.py add_contact_bond: none starts in tension); the
section is then left for DRIFT_TEST_S with no local damping and its drift reported (DESIGN §5).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from embank_design.config import EmbankmentSpec
from embank_design.dem import state as st
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.embankment import compaction
from embank_design.embankment.chains import add_chain, chain_bond_parameters, points_along
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import preset

BUILDER_VERSION = "12"
DRIFT_TEST_S = 1.0         # at-rest test of the finished section [s]
CHAIN_MASS_SCALE = 4.0     # construction only: heavier chain disks allow a longer time step
OVERFILL = 1.6             # height of the temporary formwork walls, in layer thicknesses
LIFT = 1.0                 # height of one deposited lift, in layer thicknesses
MAX_LIFTS = 8
FINAL_SETTLE_FACTOR = 3.0   # the released embankment settles up to this many stage times
LIFT_SETTLE_S = 0.4         # longest settling of one lift [s]
BASE_MARGIN_M = 4.0        # the foundation extends this far beyond the downhill toe [m]
BASE_MARGIN_UPHILL_M = 12.0  # ... and this far uphill: a rebounding block lands and comes to rest [m]
GROUND_EXTENT_M = 60.0     # the ground wall runs this far beyond the foundation on both sides: a
                           # grain thrown off the foundation lands instead of falling for ever [m]

# bond roles (what a bond represents)
ROLE_SOIL, ROLE_GEOGRID, ROLE_FACING, ROLE_ANCHOR = 0, 1, 2, 3
ROLE_NAMES = ("soil", "geogrid", "facing", "anchor")


@dataclass
class Built:
    """A constructed embankment: the model and what each disk and bond is."""

    model: Model
    spec: EmbankmentSpec
    seed: int
    layer: np.ndarray          # layer index of each disk (geogrid: the layer it lies on) [-]
    side: np.ndarray           # facing disks: 0 uphill, 1 downhill; -1 otherwise
    bond_role: np.ndarray      # ROLE_* per bond
    bond_layer: np.ndarray     # layer of each bond [-]
    info: dict = field(default_factory=dict)


def material_table(model: Model, mats: MaterialSet, soil_kn_N_m: float, beta_n: float) -> None:
    """Register the embankment's contact materials on a model (fill at stiffness soil_kn)."""
    ks_ratio = mats.soil_ks_N_m / mats.soil_kn_N_m
    model.add_material(Material("soil", soil_kn_N_m, soil_kn_N_m * ks_ratio, mats.soil_mu, beta_n, beta_n,
                                mu_r=mats.soil_rolling_mu))
    model.add_material(Material("geogrid", soil_kn_N_m, soil_kn_N_m * ks_ratio, mats.soil_geogrid_mu, beta_n, beta_n))
    model.add_material(Material("facing", soil_kn_N_m, soil_kn_N_m * ks_ratio, mats.soil_mu, beta_n, beta_n))
    model.add_material(Material("block", mats.block_kn_N_m, mats.block_kn_N_m, mats.block_mu, beta_n, beta_n))
    model.add_material(Material("wall", mats.wall_kn_N_m, mats.wall_kn_N_m, mats.soil_mu, beta_n, beta_n))


def settle(model: Model, max_time_s: float, ratio: float = 2e-3, v_rest_m_s: float = 0.01,
           chunk: int = 2000) -> float:
    """Run with the model's phase until the fill is at rest (rms speed below v_rest and the
    unbalanced-force ratio below `ratio`) or the time cap is reached; returns the final ratio."""
    t_end = model.time_s + max_time_s
    d = model.disks
    free = (d.clump < 0) & (d.inv_m > 0)
    mass = float(d.m[free].sum()) or 1.0
    last = [1.0]

    def done(m: Model) -> bool:
        if m.time_s >= t_end:
            last[0] = m.unbalanced_force_ratio()
            return True
        if m.kinetic_energy() > 0.5 * mass * v_rest_m_s**2:
            return False
        last[0] = m.unbalanced_force_ratio()
        return last[0] < ratio

    model.run(time_s=max_time_s, chunk=chunk, until=done)
    return last[0]


def _deposit(model: Model, spec: EmbankmentSpec, y_lo: float, y_hi: float, inset: float, res, rng,
             density: float) -> np.ndarray:
    """Fill disks on a jittered hexagonal lattice inside the section between y_lo and y_hi
    (embankment/compaction.py: the loose state that compaction starts from)."""
    g = spec.geometry

    def row(y: float) -> tuple[float, float]:
        yf = min(y, g.height_m)
        return g.uphill_face_x(yf) + inset, g.downhill_face_x(yf) - inset

    x, y = compaction.lattice_points(row, y_lo, y_hi, res.soil_r_max_m, rng)
    if len(x) == 0:
        return np.zeros(0, int)
    r = compaction.radii(len(x), res.soil_r_min_m, res.soil_r_max_m, rng)
    return model.add_disks(x, y, r, density, "soil", st.GROUP_SOIL)


def porosity(model: Model, spec: EmbankmentSpec, inset_m: float = 0.15) -> float:
    """Porosity of the fill in a window inside the section (centres inside count whole): the
    geogrid chains crossing the window count as solid, else each layer's geogrid band (no fill
    disks, one chain diameter high) would be read as void and bias the porosity up by ~0.1."""
    g = spec.geometry
    d = model.disks
    y_lo, y_hi = 0.1 * g.height_m, 0.9 * g.height_m
    sel = np.isin(d.group, (st.GROUP_SOIL, st.GROUP_GEOGRID)) & (d.y > y_lo) & (d.y < y_hi)
    xu = np.array([g.uphill_face_x(v) for v in d.y[sel]]) + inset_m
    xd = np.array([g.downhill_face_x(v) for v in d.y[sel]]) - inset_m
    inside = (d.x[sel] > xu) & (d.x[sel] < xd)
    area_disks = np.sum(np.pi * d.r[sel][inside] ** 2)
    ys = np.linspace(y_lo, y_hi, 200)
    widths = np.array([max(g.thickness_at(v) - 2 * inset_m, 0.0) for v in ys])
    area = np.trapezoid(widths, ys)
    return float(1.0 - area_disks / area)


def add_foundation(model: Model, base_width_m: float, r_m: float) -> np.ndarray:
    """A rough foundation: a row of held fill-size disks whose tops are at y = 0, with a wall
    under them. A flat frictional wall would let the bottom disks (and the base geogrid) roll on
    it like bearings; the seed's FEM model bonded the base layer rigidly to its support, and the
    fill's cohesion bonds here reach the foundation disks too."""
    x = np.arange(-BASE_MARGIN_UPHILL_M, base_width_m + BASE_MARGIN_M, 2.0 * r_m)
    idx = model.add_disks(x, np.full(len(x), -r_m), np.full(len(x), r_m), 2000.0, "soil", st.GROUP_OTHER,
                          fixed=True)
    model.add_wall((-BASE_MARGIN_UPHILL_M - GROUND_EXTENT_M, -2.0 * r_m),
                   (base_width_m + BASE_MARGIN_M + GROUND_EXTENT_M, -2.0 * r_m), "wall")
    return idx


def stray_disks(model: Model, base_width_m: float, height_m: float, r_m: float) -> np.ndarray:
    """Mask of the fill disks lost during construction: thrown beyond the foundation's ends, under
    its top or far above the section. Such a grain (Meano, seed 0, before builder 12: one disk
    falling past x = -94 m at 37 m/s) carries kinetic energy that never decays, so the impact
    can never come to rest, and it stretches the cell grid over the whole flight."""
    d = model.disks
    out = ((d.x < -BASE_MARGIN_UPHILL_M) | (d.x > base_width_m + BASE_MARGIN_M)
           | (d.y < -r_m) | (d.y > height_m + 2.0))
    return out & (d.group == st.GROUP_SOIL)


def _scale_mass(model: Model, index: np.ndarray, factor: float) -> None:
    d = model.disks
    d.m[index] *= factor
    d.inv_m[index] /= factor
    d.inv_I[index] /= factor
    model._forces_valid = False


def add_cohesion_bonds(model: Model, mats: MaterialSet, gap_m: float = 1e-4) -> np.ndarray:
    """Contact bonds between touching fill disks, and between the fill and the facing, the
    foundation and the geogrid: strength c·(ri + rj) per metre times the set's bond-strength
    scale (seed §3.2: contact bonds for the fines). The fill–geogrid bonds stand for the fill
    interlocking through the geogrid's apertures, which a 2D chain (a closed sheet) cannot
    have; once they break, the interface friction 0.46 × 0.65 of the seed governs."""
    model._prepare()
    d, nb = model.disks, model.nb
    ii, jj, fs = [], [], []
    for i in range(model.n_disks):
        for k in range(nb.n[i]):
            j = nb.j[i, k]
            gi, gj = d.group[i], d.group[j]
            bondable = (st.GROUP_SOIL, st.GROUP_FACING, st.GROUP_OTHER, st.GROUP_GEOGRID)
            if not ((gi == st.GROUP_SOIL and gj in bondable) or (gj == st.GROUP_SOIL and gi in bondable)):
                continue
            b = nb.bond[i, k]
            if b >= 0 and model.bonds.broken[b] == 0:
                continue    # already bonded
            if np.hypot(d.x[j] - d.x[i], d.y[j] - d.y[i]) < d.r[i] + d.r[j] + gap_m:
                ii.append(i)
                jj.append(j)
                fs.append(nb.fs[i, k])   # the bond takes over the contact's shear force
                nb.fs[i, k] = 0.0
    ii, jj = np.array(ii, int), np.array(jj, int)
    strength = mats.soil_cohesion_Pa * mats.bond_strength_scale * (d.r[ii] + d.r[jj])
    kn = model.mats.kn[d.mat[ii], d.mat[jj]]
    ks = model.mats.ks[d.mat[ii], d.mat[jj]]
    first = len(model.bonds.i)
    if len(ii) == 0:
        return np.zeros(0, int)
    model.add_contact_bond(ii, jj, kn, ks, strength, strength)
    model.bonds.fs[first:] = fs
    return np.arange(first, first + len(ii))


def at_rest_drift(model: Model, time_s: float) -> dict:
    """Leave the model for `time_s` with no local damping (contact damping only) and report how
    far its material moved: median and 99th percentile displacement [m], bonds broken."""
    d = model.disks
    moving = (d.inv_m > 0) & (d.clump < 0)
    x0, y0 = d.x[moving].copy(), d.y[moving].copy()
    broken0 = int(np.sum(model.bonds.broken))
    model.set_phase(local_damping=0.0, dt_safety=0.25)
    model.run(time_s=time_s, chunk=2000)
    d = model.disks
    u = np.hypot(d.x[moving] - x0, d.y[moving] - y0)
    return {"drift_time_s": time_s, "drift_median_m": float(np.median(u)) if len(u) else 0.0,
            "drift_p99_m": float(np.percentile(u, 99)) if len(u) else 0.0,
            "drift_bonds_broken": int(np.sum(model.bonds.broken)) - broken0}


def build_embankment(spec: EmbankmentSpec, seed: int, mats: MaterialSet, progress=None) -> Built:
    """Construct the embankment of `spec` with packing seed `seed` (deterministic)."""
    t0 = time.perf_counter()
    g = spec.geometry
    res = preset(spec.resolution)
    rng = np.random.default_rng(seed)
    model = Model(gravity_m_s2=9.81, skin_m=0.5 * res.soil_r_min_m)
    material_table(model, mats, mats.soil_kn_N_m, beta_n=0.2)
    rc = res.chain_r_m
    grid_bond = chain_bond_parameters(rc, mats.geogrid_strength_N_m, mats.geogrid_rupture_strain)
    face_bond = chain_bond_parameters(rc, mats.facing_strength_N_m, mats.facing_rupture_strain)
    layer_of, side_of, roles, bond_layers = [], [], [], []

    def tag(idx, layer, side=-1):
        layer_of.append(np.full(len(idx), layer))
        side_of.append(np.full(len(idx), side))

    def tag_bonds(bidx, role, layer):
        roles.append(np.full(len(bidx), role))
        bond_layers.append(np.full(len(bidx), layer))

    def drop(mask) -> np.ndarray:
        """Remove the disks of `mask` (with their bonds) and keep the tags in step; returns the
        mask of the disks kept, for remapping other disk indices."""
        keep = ~mask
        layer_of[:] = [np.concatenate(layer_of)[keep]]
        side_of[:] = [np.concatenate(side_of)[keep]]
        if roles:
            b = model.bonds
            kept = keep[b.i] & keep[b.j]    # remove_disks keeps these bonds, in order
            roles[:] = [np.concatenate(roles)[kept]]
            bond_layers[:] = [np.concatenate(bond_layers)[kept]]
        model.remove_disks(mask)
        return keep

    tag(add_foundation(model, g.base_width_m, res.soil_r_max_m), -1)

    t_layer = g.layer_thickness_m
    ua = math.radians(g.uphill_face_deg)
    da = math.radians(g.downhill_face_deg)
    n_up = np.array([math.sin(ua), -math.cos(ua)])        # inward normal of the uphill face
    n_dn = np.array([-math.sin(da), -math.cos(da)])       # inward normal of the downhill face
    facing_idx, chain_idx = [], []

    def lay_geogrid(y_surface: float, layer: int) -> np.ndarray:
        yg = y_surface + rc + 0.001
        pa = (g.uphill_face_x(y_surface) + 4.0 * rc, yg)
        pb = (g.downhill_face_x(y_surface) - 4.0 * rc, yg)
        idx, bidx = add_chain(model, points_along(pa, pb, rc), rc, mats.geogrid_density_kg_m3, "geogrid",
                              st.GROUP_GEOGRID, grid_bond)
        _scale_mass(model, idx, CHAIN_MASS_SCALE)
        chain_idx.append(idx)
        tag(idx, layer)
        tag_bonds(bidx, ROLE_GEOGRID, layer)
        return idx

    # a geogrid on the foundation too: each layer is wrapped, its facing tied below and above
    below = lay_geogrid(0.0, -1) if spec.reinforced else None
    grid_top = 2.0 * rc + 0.001 if spec.reinforced else 0.0   # top of the geogrid below this layer
    prev_tops = None
    n_lost = 0
    for k in range(g.n_layers):
        y0, y1 = k * t_layer, (k + 1) * t_layer
        # facing (formwork) of this layer on both faces, held in place while the layer is built
        tops = []
        for side, face_x, nrm in ((0, g.uphill_face_x, n_up), (1, g.downhill_face_x, n_dn)):
            pa = np.array([face_x(y0), y0]) + rc * nrm + np.array([0.0, rc])
            pb = np.array([face_x(y1), y1]) + rc * nrm - np.array([0.0, rc])
            idx, bidx = add_chain(model, points_along(pa, pb, rc), rc, mats.facing_density_kg_m3, "facing",
                                  st.GROUP_FACING, face_bond, fixed=True)
            tag(idx, k, side)
            tag_bonds(bidx, ROLE_FACING, k)
            facing_idx.append(idx)
            tops.append(idx[-1])
            bottom = idx[0]
            if below is not None:        # tie the panel's foot to the geogrid it stands on
                tag_bonds(model.add_parallel_bond([below[0] if side == 0 else below[-1]], [bottom], **grid_bond),
                          ROLE_ANCHOR, k)
            elif prev_tops is not None:  # unreinforced: the mesh panels are tied to each other
                tag_bonds(model.add_parallel_bond([prev_tops[side]], [bottom], **face_bond), ROLE_FACING, k)
        y_over = y0 + OVERFILL * t_layer
        walls = [model.add_wall((face_x(y0), y0), (face_x(y_over), y_over), "wall")
                 for face_x in (g.uphill_face_x, g.downhill_face_x)]
        # deposit in lifts, each dropped a short height and compacted under gravity (frictionless
        # grains pack dense: the compacted state), until the fill is over the layer top
        fill_top = grid_top
        with compaction.frictionless(model, mats.soil_mu, mats.soil_rolling_mu, partners=("facing",)):
            for _lift in range(MAX_LIFTS):
                new = _deposit(model, spec, fill_top + 0.002, fill_top + LIFT * t_layer, 2.0 * rc, res, rng,
                               mats.soil_density_kg_m3)
                tag(new, k)
                settle(model, LIFT_SETTLE_S, ratio=2e-2, v_rest_m_s=0.05)
                d = model.disks
                soil = (d.group == st.GROUP_SOIL) & (d.y > y0 - 0.01)
                top = float(np.max(d.y[soil] + d.r[soil]))
                inset = 2.0 * rc + 0.5 * res.soil_r_min_m
                compaction.plate_compact(model, lambda yy: (g.uphill_face_x(yy) + inset,
                                                            g.downhill_face_x(yy) - inset),
                                         top, res.soil_r_min_m)
                d = model.disks
                soil = (d.group == st.GROUP_SOIL) & (d.y > y0 - 0.01)
                fill_top = float(np.percentile(d.y[soil] + d.r[soil], 90))
                if fill_top > y1:
                    break
        # trim to the layer top (and drop grains lost so far), then re-settle
        d = model.disks
        cut = (d.group == st.GROUP_SOIL) & (d.y + d.r > y1)
        lost = stray_disks(model, g.base_width_m, g.height_m, res.soil_r_max_m) & ~cut
        n_lost += int(np.sum(lost))
        keep = drop(cut | lost)
        facing_idx = [np.cumsum(keep)[f] - 1 for f in facing_idx]
        chain_idx = [np.cumsum(keep)[f] - 1 for f in chain_idx]
        tops = [int(np.cumsum(keep)[t] - 1) for t in tops]
        if below is not None:
            below = np.cumsum(keep)[below] - 1
        settle(model, 0.3 * res.settle_time_s)
        # geogrid on top, anchored to the top of this layer's facing on both faces
        if spec.reinforced:
            idx = lay_geogrid(y1, k)
            anc = model.add_parallel_bond([tops[0], tops[1]], [idx[0], idx[-1]], **grid_bond)
            tag_bonds(anc, ROLE_ANCHOR, k)
            below = idx
            grid_top = y1 + 2.0 * rc + 0.001
            settle(model, 0.2 * res.settle_time_s)
        else:
            grid_top = y1
        prev_tops = tops
        for w in walls:
            model.set_wall_active(w, False)
        if progress is not None:
            progress(k + 1, g.n_layers)
    # release the formwork: the facing now stands on the fill, its anchors and the cohesion of
    # the compacted fill (fines), bonded before the release so that the faces hold
    sb = add_cohesion_bonds(model, mats)
    tag_bonds(sb, ROLE_SOIL, -1)
    if chain_idx:
        _scale_mass(model, np.concatenate(chain_idx), 1.0 / CHAIN_MASS_SCALE)
    release = np.concatenate(facing_idx)
    model.release(release)
    settle(model, FINAL_SETTLE_FACTOR * res.settle_time_s, ratio=1e-3, v_rest_m_s=2e-3)
    broken_in_release = int(np.sum(model.bonds.broken[sb] == 1))
    lost = stray_disks(model, g.base_width_m, g.height_m, res.soil_r_max_m)
    if lost.any():  # thrown off in the release: their bonds go with them, before the final bonds
        n_lost += int(np.sum(lost))
        drop(lost)
    # bonds at the final state: every touching fill pair without an intact bond gets one now,
    # at its present distance (no bond starts in tension), then a short re-settle
    sb2 = add_cohesion_bonds(model, mats)
    tag_bonds(sb2, ROLE_SOIL, -1)
    ratio = settle(model, 0.5 * res.settle_time_s, ratio=1e-3, v_rest_m_s=2e-3)
    drift = at_rest_drift(model, DRIFT_TEST_S)
    built = Built(model, spec, seed, np.concatenate(layer_of), np.concatenate(side_of),
                  np.concatenate(roles) if roles else np.zeros(0, int),
                  np.concatenate(bond_layers) if bond_layers else np.zeros(0, int))
    n_fill = porosity(model, spec)
    built.info = {
        "porosity": n_fill,
        "unit_weight_kN_m3": mats.soil_density_kg_m3 * (1.0 - n_fill) * 9.81 / 1e3,
        "unbalanced_force_ratio": ratio,
        "n_disks": model.n_disks,
        "n_soil": int(np.sum(model.disks.group == st.GROUP_SOIL)),
        "build_wall_time_s": time.perf_counter() - t0,
        "builder_version": BUILDER_VERSION,
        "construction_kn_N_m": mats.soil_kn_N_m,
        "bonds_broken_in_release": broken_in_release,
        "bonds_reformed": int(len(sb2)),
        "lost_disks": n_lost,
        **drift,
    }
    return built
