"""Build a 3D segment of the embankment as in the field: 0.6 m lifts inside formwork (DESIGN §5a).

The segment is the half z ≥ 0 of a length of embankment, between a frictionless symmetry plane
at z = 0 and a frictionless fixed wall at z = half_length_m (the embankment continues). It
stands on a rough foundation (a layer of fixed fill-size spheres whose tops are at y = 0, a
floor plane under them).

Per layer, as the 2D builder (embankment/builder.py) does it and as the 3D element samples are
made (calibration/element3d_sample.py): the wire-mesh facing panels of both faces are placed
and held (the formwork; the two inclined face planes are frictionless walls while the layers
are built); the fill is deposited above the layer on a loose lattice, settled under gravity
with frictionless grains and local damping, and plate-compacted at 100 kPa (a horizontal wall
servo-pressed onto it, then lifted off), lift after lift until it is over the layer top; it is
trimmed to the layer top and re-settled; a geogrid net is laid on it, its edge nodes at both
faces bonded to the top row of this layer's facing panels (the seed's anchor) and, above, to
the foot row of the next layer's panels (every layer wrapped, as in 2D; a geogrid lies on the
foundation too). Unreinforced: no geogrids, each facing panel's foot tied to the panel below.
Then the nets get their real mass back, the formwork is released, the section re-settles, the
fill's cohesive bonds are formed at that final state (touching pairs at their present
distance: none starts loaded), it settles again and is left for AT_REST_S with no local damping
(contact and bond dashpots only): the drift and the bonds broken are reported.

Net retention (dem3d/nets.py): a sphere of radius R passes a square opening of spacing a
between nodes of radius r_n when R + r_n ≤ a/√2; the nets here have a = 2·r_min and
r_n = 0.35·a = 0.7·r_min (`net_geometry`; openings a_u × a_z, both ≤ a), so the largest sphere
that passes has R = a/√2 − r_n = 0.71·r_min: nothing of the fill passes.

Simplifications, stated: the nets' end rows lie just outside the symmetry plane and the far
wall, touching them (`_z_rows`: the symmetry condition of a tension-only net), so net nodes
are the only free spheres at z < 0 or z > half_length_m; the nets' nodes are 16× heavier
during construction (CONSTRUCTION_NET_MASS_SCALE: a longer time step) and get their mass back
before the release; the contacts and bonds carry a viscous damping ratio of CONTACT_DAMPING
(the 2D build's 0.2), which the impact will set for itself.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from embank_design.config import EmbankmentSpec, check_range
from embank_design.dem3d import nets
from embank_design.dem3d import state as st
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model
from embank_design.embankment.materials3d import Fill3D, Resolution3D

SEGMENT_VERSION = "3"

# nets: spacing and node radius in terms of the fill's smallest radius (retention, module Notes)
NET_SPACING = 2.0            # a = 2·r_min [-]
NET_NODE_RADIUS = 0.35       # r_n = 0.35·a [-]
GEOGRID = {"strength_N_m": 50e3, "failure_strain": 0.11, "density_kg_m3": 1000.0}  # DESIGN §5
# wire-mesh facing: stronger, stiffer and heavier than the geogrid (steel double-twist mesh,
# DESIGN §5: heavier chain disks in 2D); 100 kN/m at 5 %: 2 MN/m per metre against 0.45
FACING = {"strength_N_m": 100e3, "failure_strain": 0.05, "density_kg_m3": 3000.0}
FILL_GEOGRID_MU = 0.46 * 0.65    # seed §3.2: interface friction × reduction factor
# contact stiffness of a net node (in series with the fill's): a net is soft across its plane,
# and a node as stiff as the fill's spheres (5e7 N/m) would set a time step 3× shorter; at
# 100 kPa a node carries ~1 kN, an overlap of 0.5 mm
NET_CONTACT_KN_N_M = 2.0e6

CONTACT_DAMPING = 0.2        # viscous damping ratio of every contact and bond [-] (2D build)
# Construction's cheaper setting (DESIGN §5: quasi-static, re-equilibrated before any bond is
# made): the layers FROZEN_BELOW or more under the one being built are held fixed (compacted and
# at rest already; fixed spheres are not integrated and fixed pairs are not listed, so a layer's
# cost no longer grows with the section under it); all are free again before the release, where
# the section re-settles. Softer contacts while building (CONSTRUCTION_STIFFNESS_SCALE < 1, for a
# longer step) were tried and left off: 0.25 took a third of the tiny section's steps off, but
# the unreinforced section, stiffened back inside its formwork, drifted p99 1.8 mm at rest
# against 0.64 mm (DESIGN §5a: below 1 mm).
CONSTRUCTION_STIFFNESS_SCALE = 1.0
FROZEN_BELOW = 2
CONSTRUCTION_NET_MASS_SCALE = 16.0   # net nodes' mass × this while the layers are built [-]
LAYER_M = 0.6                # lift thickness the geometry must have (DESIGN §5a) [m]
FOUNDATION_SPACING = 1.5     # foundation sphere spacing in radii [-]
BASE_MARGIN_M = 1.0          # the foundation extends this far beyond both toes [m]
COMPACTION_STRESS_PA = 100e3
COMPACTION_DAMPING = 0.5     # local damping while settling and compacting [-]
PLATE_SPEED_M_S = 0.2        # the plate's speed far from 100 kPa, proportional to the error
                             # near it [m/s]: inertial number ~0.01 in a lift (quasi-static); a
                             # servo on the wall contacts' stiffness alone (element3d_sample)
                             # crawls on a packing far softer than they are
COMPACTION_TOL = 0.05        # the plate is done within this fraction of 100 kPa [-]
COMPACTION_MAX_S = 2.0       # longest plate compaction of one lift [s]
SETTLE_MAX_S = 2.0           # longest settling of one lift before its plate [s]
FINAL_SETTLE_S = 3.0         # longest settling after the release and after bonding [s]
V_REST_M_S = 0.01            # at rest below this rms speed [m/s]
V_REST_FINAL_M_S = 2e-3
LATTICE_GAP = 1.02           # deposit lattice spacing in maximum diameters [-]
LOOSE_FACTOR = 2.6           # loose deposit height over the height it compacts to [-]
MAX_LIFTS = 6
BOND_GAP = 1e-3              # fill bonds between spheres closer than this gap, in r_min [-]
AT_REST_S = 1.0              # DESIGN §5a at-rest test [s]
CHUNK = 50

# bond roles
ROLE_SOIL, ROLE_GEOGRID, ROLE_FACING, ROLE_ANCHOR = 0, 1, 2, 3
ROLE_NAMES = ("soil", "geogrid", "facing", "anchor")
UPHILL, DOWNHILL = 0, 1


@dataclass
class Segment:
    """A built 3D segment: the model and what each sphere and bond is.

    layer : layer of each sphere (a geogrid: the layer it lies on; foundation and its geogrid −1)
    side : facing nodes 0 uphill, 1 downhill; −1 otherwise
    net : index of the net a node belongs to (−1 for fill and foundation); `nets` describes them
    """

    model: Model
    spec: EmbankmentSpec
    seed: int
    half_length_m: float
    layer: np.ndarray
    side: np.ndarray
    net: np.ndarray
    bond_role: np.ndarray
    bond_layer: np.ndarray
    nets: list = field(default_factory=list)     # dicts: kind, layer, side, n_u, n_v, spacing_m
    info: dict = field(default_factory=dict)


def net_geometry(res: Resolution3D) -> tuple[float, float]:
    """(spacing a, node radius r_n) of the nets [m], chosen so that no fill sphere passes:
    r_min + r_n > a/√2 (dem3d/nets.largest_passing_radius)."""
    a = NET_SPACING * res.r_min_m
    rn = NET_NODE_RADIUS * a
    assert nets.largest_passing_radius(a, rn) < res.r_min_m
    return a, rn


class _Tags:
    """Per-sphere and per-bond tags kept in step with the model (spheres are removed)."""

    def __init__(self) -> None:
        self.layer, self.side, self.net = [], [], []
        self.role, self.blayer = [], []

    def spheres(self, idx, layer, side=-1, net=-1) -> None:
        n = len(idx)
        self.layer.append(np.full(n, layer))
        self.side.append(np.full(n, side))
        self.net.append(np.full(n, net))

    def bonds(self, bidx, role, layer) -> None:
        self.role.append(np.full(len(bidx), role))
        self.blayer.append(np.full(len(bidx), layer))

    @staticmethod
    def _cat(parts, dtype=int):
        return np.concatenate(parts).astype(dtype) if parts else np.zeros(0, dtype)

    def flat(self):
        return (self._cat(self.layer), self._cat(self.side), self._cat(self.net),
                self._cat(self.role), self._cat(self.blayer))


def _drop_spheres(model: Model, tags: _Tags, mask: np.ndarray) -> np.ndarray:
    """Remove the spheres of `mask` (and their bonds); returns the new index of each old sphere
    (−1 if removed)."""
    keep = ~mask
    new_id = np.cumsum(keep) - 1
    new_id[mask] = -1
    s = model.s
    model.s = type(s)(*(getattr(s, f)[keep] for f in s._fields))
    b = model.bonds
    kb = keep[b.i] & keep[b.j]
    nb = type(b)(*(getattr(b, f)[kb] for f in b._fields))
    nb.i[:] = new_id[nb.i]
    nb.j[:] = new_id[nb.j]
    model.bonds = nb
    lay, side, net, role, blay = tags.flat()
    tags.layer, tags.side, tags.net = [lay[keep]], [side[keep]], [net[keep]]
    tags.role, tags.blayer = [role[kb]], [blay[kb]]
    model._invalidate()
    return new_id


def _scale_mass(model: Model, idx: np.ndarray, factor: float) -> None:
    s = model.s
    s.m[idx] *= factor
    free = s.inv_m[idx] > 0
    s.inv_m[idx[free]] /= factor
    s.inv_I[idx[free]] /= factor
    model._forces_valid = False


def _release(model: Model, idx: np.ndarray) -> None:
    """Fixed spheres become free (the facing when the formwork goes)."""
    s = model.s
    s.inv_m[idx] = 1.0 / s.m[idx]
    s.inv_I[idx] = 1.0 / (0.4 * s.m[idx] * s.r[idx] ** 2)
    s.vx[idx] = s.vy[idx] = s.vz[idx] = 0.0
    model._invalidate()


def _settle(model: Model, max_time_s: float, v_rest_m_s: float, min_time_s: float = 0.1) -> float:
    """Run with the model's phase until the free spheres' rms speed is below v_rest; returns the
    unbalanced-force ratio at the end."""
    free = model.s.inv_m > 0
    mass = float(model.s.m[free].sum()) or 1.0
    t0 = model.time_s
    model.run(time_s=max_time_s, chunk=500,
              on_chunk=lambda m: m.time_s - t0 > min_time_s
              and m.kinetic_energy() < 0.5 * mass * v_rest_m_s ** 2)
    return model.unbalanced_force_ratio()


def _materials(model: Model, fill: Fill3D, stiffness_scale: float = 1.0) -> None:
    """The segment's materials (fill, geogrid, facing, wall, in that order: their ids), the
    fill's and the walls' contact stiffness × stiffness_scale; called again with a fresh table
    to set the stiffness back (the ids are the same)."""
    from embank_design.dem3d.materials import material_table  # noqa: PLC0415

    model.materials = material_table()
    model._mats = None
    model._forces_valid = False
    b = CONTACT_DAMPING
    kf, ktf = stiffness_scale * fill.kn_N_m, stiffness_scale * fill.kt_N_m
    model.add_material(Material("fill", kf, ktf, fill.mu, b, b, mu_r=fill.mu_r))
    kn, kt = NET_CONTACT_KN_N_M, 0.5 * NET_CONTACT_KN_N_M
    model.add_material(Material("geogrid", kn, kt, FILL_GEOGRID_MU, b, b))
    model.add_material(Material("facing", kn, kt, fill.mu, b, b))
    model.add_material(Material("wall", kf, ktf, 0.0, b, b))
    model.set_pair("fill", "geogrid", mu=FILL_GEOGRID_MU, mu_r=0.0)


def _frictionless(model: Model, fill: Fill3D, on: bool) -> None:
    """Frictionless fill while it is compacted (the dense state; element3d_sample), restored
    after."""
    mu, mu_r = (0.0, 0.0) if on else (fill.mu, fill.mu_r)
    model.set_pair("fill", "fill", mu=mu, mu_r=mu_r)
    model.set_pair("fill", "facing", mu=mu, mu_r=mu_r)
    model.set_pair("fill", "geogrid", mu=0.0 if on else FILL_GEOGRID_MU, mu_r=0.0)


class _Section:
    """The trapezoid's faces as planes: inward unit normals and distances [m]."""

    def __init__(self, spec: EmbankmentSpec):
        g = spec.geometry
        self.g = g
        ua, da = math.radians(g.uphill_face_deg), math.radians(g.downhill_face_deg)
        self.n_up = np.array([math.sin(ua), -math.cos(ua), 0.0])
        self.n_dn = np.array([-math.sin(da), -math.cos(da), 0.0])
        self.p_up = np.array([0.0, 0.0, 0.0])
        self.p_dn = np.array([g.base_width_m, 0.0, 0.0])
        # up the face, in the face plane (x, y)
        self.s_up = np.array([math.cos(ua), math.sin(ua), 0.0])
        self.s_dn = np.array([-math.cos(da), math.sin(da), 0.0])

    def dist(self, x, y, side: int):
        p, n = (self.p_up, self.n_up) if side == UPHILL else (self.p_dn, self.n_dn)
        return (np.asarray(x) - p[0]) * n[0] + (np.asarray(y) - p[1]) * n[1]

    def x_at(self, y: float, side: int, inset_m: float) -> float:
        """x of the point at height y whose normal distance inside face `side` is inset_m."""
        g = self.g
        if side == UPHILL:
            return g.uphill_face_x(y) + inset_m / self.n_up[0]
        return g.downhill_face_x(y) - inset_m / -self.n_dn[0]


def _foundation(model: Model, sec: _Section, half_length_m: float, r_m: float) -> np.ndarray:
    """A rough base: fixed spheres of radius r_m at y = −r_m on a square grid of spacing
    FOUNDATION_SPACING·r_m over the foundation and the whole length (fixed spheres may overlap:
    they feel nothing; the grid's openings let nothing of the fill or the nets through), and a
    floor plane under them. A flat wall would let the bottom spheres roll on it like bearings."""
    g = sec.g
    step = FOUNDATION_SPACING * r_m
    x = np.arange(-BASE_MARGIN_M, g.base_width_m + BASE_MARGIN_M + 0.5 * step, step)
    nz = int(math.ceil(half_length_m / step))
    z = np.linspace(0.0, half_length_m, nz + 1)
    X, Z = np.meshgrid(x, z, indexing="ij")
    idx = model.add_spheres(X.ravel(), -r_m, Z.ravel(), r_m, 2000.0, "fill", st.GROUP_OTHER,
                            fixed=True)
    model.add_wall((0.0, -2.0 * r_m, 0.0), (0.0, 1.0, 0.0), "wall")
    return idx


def _z_rows(half_length_m: float, a: float, rn: float) -> tuple[int, float]:
    """Rows of a net along z: n rows at spacing a_z ≤ a from z = −r_n to L + r_n, the end rows
    just outside the symmetry plane and the far wall, touching them from outside.

    That is the symmetry condition of a tension-only net: in the full model the mirrored strand
    across the plane pulls the row back when the net contracts in z and goes slack when it is
    pushed; here the wall pushes the outside row back when the net's tension pulls it in, and
    lets it go outward freely, and it slides along the frictionless plane as the node on the
    plane would. Rows inside the walls instead (half a spacing off, or touching from inside)
    were pulled off them: the facing contracted 15–20 % along z at the release, and the fill
    went out through the facing and down through the geogrid at the end walls."""
    span = half_length_m + 2.0 * rn
    n = max(int(math.ceil(span / a - 1e-9)), 1) + 1
    return n, span / (n - 1)


def _add_net(model: Model, origin, u_dir, n_u: int, a_u: float, n_v: int, a_v: float, rn: float,
             props: dict, material: str, group: int, fixed: bool):
    """A net of n_u × n_v nodes (u along u_dir at spacing a_u, v along z at a_v) with strands
    calibrated to the product (dem3d/nets.py Notes, per direction: a strand along u carries a
    strip of width a_v, F_f = T·a_v, kn = T·a_v/(ε_f·a_u)). Returns node ids [n_v, n_u] and
    the bond ids."""
    o = np.asarray(origin, dtype=float)
    u = np.asarray(u_dir, dtype=float)
    iu, iv = np.meshgrid(np.arange(n_u), np.arange(n_v))
    p = o + a_u * iu.ravel()[:, None] * u + a_v * iv.ravel()[:, None] * np.array([0.0, 0.0, 1.0])
    idx = model.add_spheres(p[:, 0], p[:, 1], p[:, 2], rn, props["density_kg_m3"], material, group,
                            fixed=fixed)
    ids = idx.reshape(n_v, n_u)
    t, ef = props["strength_N_m"], props["failure_strain"]
    i = np.concatenate([ids[:, :-1].ravel(), ids[:-1, :].ravel()])
    j = np.concatenate([ids[:, 1:].ravel(), ids[1:, :].ravel()])
    n_along_u = ids[:, :-1].size
    d0 = np.where(np.arange(len(i)) < n_along_u, a_u, a_v)
    width = np.where(np.arange(len(i)) < n_along_u, a_v, a_u)
    edge_row = np.zeros(len(i), bool)          # the rows on the end walls carry half a strip
    edge_row[:n_along_u] = np.isin(i[:n_along_u], np.concatenate([ids[0], ids[-1]]))
    width[edge_row] *= 0.5
    kn = t * width / (ef * d0)
    m_node = float(model.s.m[idx[0]])
    b = nets.net_bonds(i, j, d0, kn, ef, 2.0 * CONTACT_DAMPING * np.sqrt(kn / (0.5 * m_node)))
    return ids, model.add_bonds(b)


def _tie(model: Model, a_idx: np.ndarray, b_idx: np.ndarray, props: dict, a: float) -> np.ndarray:
    """Net bonds from each sphere of a_idx to the nearest (in z) of b_idx, at the present
    distance, each as strong as a strand carrying a strip of width a [m] (the rows' spacing):
    it ruptures at T·a."""
    s = model.s
    j = b_idx[np.argmin(np.abs(s.z[a_idx][:, None] - s.z[b_idx][None, :]), axis=1)]
    d = np.sqrt((s.x[j] - s.x[a_idx]) ** 2 + (s.y[j] - s.y[a_idx]) ** 2 + (s.z[j] - s.z[a_idx]) ** 2)
    kn = props["strength_N_m"] * a / (props["failure_strain"] * d)
    m_eff = 0.5 * np.minimum(s.m[a_idx], s.m[j])
    b = nets.net_bonds(a_idx, j, d, kn, props["failure_strain"],
                       2.0 * CONTACT_DAMPING * np.sqrt(kn / m_eff))
    return model.add_bonds(b)


def _deposit(model: Model, sec: _Section, y_lo: float, y_hi: float, clear_m: float,
             half_length_m: float, res: Resolution3D, fill: Fill3D, rng) -> np.ndarray:
    """Fill spheres on a loose cubic lattice between the face planes (clear_m inside each),
    y_lo..y_hi, z inside the end walls (element3d_sample's deposit)."""
    step = 2.0 * LATTICE_GAP * res.r_max_m
    g = sec.g
    ys = np.arange(y_lo + res.r_max_m, y_hi, step)
    zs = np.arange(res.r_max_m * 1.01, half_length_m - res.r_max_m, step)
    xs = np.arange(-g.height_m, g.base_width_m + g.height_m, step)
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    X, Y, Z = X.ravel(), Y.ravel(), Z.ravel()
    ok = (sec.dist(X, Y, UPHILL) > clear_m) & (sec.dist(X, Y, DOWNHILL) > clear_m)
    X, Y, Z = X[ok], Y[ok], Z[ok]
    if len(X) == 0:
        return np.zeros(0, int)
    jit = 0.02 * res.r_max_m
    n = len(X)
    r = rng.uniform(res.r_min_m, res.r_max_m, n)
    return model.add_spheres(X + rng.uniform(-jit, jit, n), Y, Z + rng.uniform(-jit, jit, n), r,
                             fill.density_kg_m3, "fill", st.GROUP_SOIL)


def _plate_compact(model: Model, plate: int, sec: _Section, half_length_m: float,
                   fill_mask) -> float:
    """Press the horizontal plate (a wall, normal −y) onto the fill to 100 kPa and lift it
    off; returns the stress reached [Pa]. The stress is read from the fill spheres' overlaps with the plate (kn·δ), not from the
    wall's reaction, which also holds the held facing nodes the plate passes. The plate moves
    at PLATE_SPEED_M_S × the relative stress error (capped at ±1)."""
    s = model.s
    soil = fill_mask()
    top = float(np.max(s.y[soil] + s.r[soil]))
    w = model.walls
    w.py[plate] = top
    model.set_wall(plate, active=True, velocity=(0.0, 0.0, 0.0))
    kn = model.mats.kn[model.materials.id("fill"), model.materials.id("wall")]
    t_end = model.time_s + COMPACTION_MAX_S
    sigma = 0.0
    while model.time_s < t_end:
        s = model.s
        soil = fill_mask()
        yp = float(model.walls.py[plate])
        over = s.r[soil] - (yp - s.y[soil])
        touch = over > 0
        area = max(sec.g.downhill_face_x(yp) - sec.g.uphill_face_x(yp), 1e-3) * half_length_m
        sigma = float(kn * over[touch].sum()) / area
        if abs(sigma - COMPACTION_STRESS_PA) < COMPACTION_TOL * COMPACTION_STRESS_PA \
                and model.unbalanced_force_ratio() < 20.0:
            break
        v = PLATE_SPEED_M_S * float(np.clip((COMPACTION_STRESS_PA - sigma) / COMPACTION_STRESS_PA,
                                            -1.0, 1.0))
        model.set_wall(plate, velocity=(0.0, -v, 0.0))
        model.run(CHUNK, chunk=CHUNK)
    model.set_wall(plate, active=False, velocity=(0.0, 0.0, 0.0))
    return sigma


def _check_inputs(spec: EmbankmentSpec, seed: int, res: Resolution3D, half_length_m: float) -> None:
    g = spec.geometry
    check_range("seed", seed, 0, 2**32 - 1)
    check_range("layer thickness (height_m/n_layers)", g.layer_thickness_m, LAYER_M - 1e-6,
                LAYER_M + 1e-6, "m")
    check_range("half_length_m", half_length_m, 6.0 * res.r_max_m, 20.0, "m")
    check_range("r_min_m", res.r_min_m, 0.005, 0.5, "m")
    check_range("r_max_m", res.r_max_m, res.r_min_m, 2.0 * res.r_min_m, "m")
    check_range("crest_width_m", g.crest_width_m, 8.0 * res.r_max_m, 50.0, "m")


def build_segment(spec: EmbankmentSpec, seed: int, fill: Fill3D, res: Resolution3D,
                  half_length_m: float, reinforced: bool = True, progress=None,
                  bonds_before_release: bool | None = None) -> Segment:
    """Construct the half segment z ∈ [0, half_length_m] of the section of `spec`.

    spec : the section (its geometry's layers must be LAYER_M = 0.6 m thick)
    seed : packing seed [-], [0, 2³²)
    fill : the 3D fill's micro-parameters (materials3d.Fill3D)
    res : sphere sizes (materials3d.preset3d)
    half_length_m : length of the half segment along z [m], [6·r_max, 20]
    reinforced : geogrid nets on every layer interface and on the foundation
    progress : called as progress(layer_done, n_layers) after each layer
    bonds_before_release : also bond the fill inside the formwork, before the release (the 2D
        builder's order; the fines' cohesion is there while the layers are built); the pairs
        touching after the release are bonded then, as always. None: for the unreinforced
        section only. Measured on the tiny section (seed 0): unreinforced without it, the faces
        fold out 0.2–0.3 m at the release, 10 spheres are lost and the at-rest drift is p99
        3.8 mm; with it, 1 bond breaks in the release and the drift is p99 0.64 mm; the
        reinforced one, held by its nets, drifted more with it (p99 1.45 against 0.08 mm)
    """
    _check_inputs(spec, seed, res, half_length_m)
    if bonds_before_release is None:
        bonds_before_release = not reinforced
    t0 = time.perf_counter()
    g = spec.geometry
    sec = _Section(spec)
    rng = np.random.default_rng(seed)
    model = Model(gravity=(0.0, -9.81, 0.0), skin_m=0.2 * res.r_min_m)
    _materials(model, fill, CONSTRUCTION_STIFFNESS_SCALE)
    tags = _Tags()
    a, rn = net_geometry(res)
    net_list: list[dict] = []
    grids: dict[int, np.ndarray] = {}          # layer → geogrid node ids [n_v, n_u] (live)
    panels: dict[tuple[int, int], np.ndarray] = {}   # (layer, side) → facing ids [n_v, n_u]

    tags.spheres(_foundation(model, sec, half_length_m, res.r_max_m), -1)
    model.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), "wall")                 # symmetry plane
    model.add_wall((0.0, 0.0, half_length_m), (0.0, 0.0, -1.0), "wall")      # far end
    forms = [model.add_wall(tuple(sec.p_up), tuple(sec.n_up), "wall"),
             model.add_wall(tuple(sec.p_dn), tuple(sec.n_dn), "wall")]
    plate = model.add_wall((0.0, g.height_m + 1.0, 0.0), (0.0, -1.0, 0.0), "wall")
    model.set_wall(plate, active=False)
    n_v, a_z = _z_rows(half_length_m, a, rn)     # every net's rows along z, aligned

    def remap(new_id):
        for d in (grids, panels):
            for k in d:
                d[k] = new_id[d[k]]

    def lay_geogrid(y_surface: float, layer: int) -> None:
        yg = y_surface + rn + 1e-3
        x0 = sec.x_at(yg, UPHILL, 3.0 * rn)
        x1 = sec.x_at(yg, DOWNHILL, 3.0 * rn)
        n_u = int(math.ceil((x1 - x0) / a)) + 1
        a_g = (x1 - x0) / (n_u - 1)
        ids, bidx = _add_net(model, (x0, yg, -rn), (1.0, 0.0, 0.0), n_u, a_g, n_v, a_z, rn,
                             GEOGRID, "geogrid", st.GROUP_GEOGRID, fixed=False)
        net_list.append({"kind": "geogrid", "layer": layer, "side": -1, "n_u": n_u, "n_v": n_v,
                         "spacing_u_m": a_g, "spacing_z_m": a_z})
        tags.spheres(ids.ravel(), layer, net=len(net_list) - 1)
        tags.bonds(bidx, ROLE_GEOGRID, layer)
        grids[layer] = ids

    def facing_panel(layer: int, side: int) -> None:
        y0 = layer * LAYER_M
        s_dir = sec.s_up if side == UPHILL else sec.s_dn
        nrm = sec.n_up if side == UPHILL else sec.n_dn
        length = LAYER_M / s_dir[1]
        n_u = int(math.ceil(length / a))
        a_f = length / n_u
        foot = np.array([sec.g.uphill_face_x(y0) if side == UPHILL else sec.g.downhill_face_x(y0),
                         y0, 0.0]) + 0.5 * a_f * s_dir + rn * nrm
        if layer == 0:      # the foot row clear of the foundation's spheres (tops at y = 0)
            foot += max(rn + 2e-3 - foot[1], 0.0) / s_dir[1] * s_dir
        ids, bidx = _add_net(model, foot + np.array([0.0, 0.0, -rn]), s_dir, n_u, a_f, n_v, a_z,
                             rn, FACING, "facing", st.GROUP_FACING, fixed=True)
        net_list.append({"kind": "facing", "layer": layer, "side": side, "n_u": n_u, "n_v": n_v,
                         "spacing_u_m": a_f, "spacing_z_m": a_z})
        tags.spheres(ids.ravel(), layer, side, net=len(net_list) - 1)
        tags.bonds(bidx, ROLE_FACING, layer)
        panels[(layer, side)] = ids

    def fill_mask():
        return model.s.group == st.GROUP_SOIL

    if reinforced:
        lay_geogrid(0.0, -1)
    plate_stresses = []
    n_lost = 0
    for k in range(g.n_layers):
        if k >= FROZEN_BELOW:       # hold the layers FROZEN_BELOW under this one (module notes)
            s = model.s
            lay = tags.flat()[0]
            hold = np.flatnonzero((lay >= 0) & (lay <= k - FROZEN_BELOW) & (s.inv_m > 0))
            s.inv_m[hold] = 0.0
            s.inv_I[hold] = 0.0
            for v in (s.vx, s.vy, s.vz, s.wx, s.wy, s.wz):
                v[hold] = 0.0
            model._invalidate()
        y0, y1 = k * LAYER_M, (k + 1) * LAYER_M
        for side in (UPHILL, DOWNHILL):
            facing_panel(k, side)
            foot = panels[(k, side)][:, 0]
            if reinforced:      # the panel's foot tied to the geogrid it stands on
                end = grids[k - 1][:, 0 if side == UPHILL else -1]
                tags.bonds(_tie(model, foot, end, GEOGRID, a_z), ROLE_ANCHOR, k)
            elif k > 0:          # unreinforced: the mesh panels tied to each other
                tags.bonds(_tie(model, foot, panels[(k - 1, side)][:, -1], FACING, a_z),
                           ROLE_FACING, k)
        net_nodes = np.flatnonzero(np.isin(model.s.group, (st.GROUP_GEOGRID, st.GROUP_FACING)))
        _scale_mass(model, net_nodes, CONSTRUCTION_NET_MASS_SCALE)
        model.set_phase(local_damping=COMPACTION_DAMPING, dt_safety=0.25)
        _frictionless(model, fill, True)
        clear = 2.0 * rn + 1.01 * res.r_max_m
        for _lift in range(MAX_LIFTS):
            s = model.s
            below = (s.group == st.GROUP_SOIL) | (s.group == st.GROUP_GEOGRID)
            layer_now = below & (s.y > y0 - 2 * res.r_max_m)
            base = float(np.max(s.y[layer_now] + s.r[layer_now])) if layer_now.any() else 0.0
            h_loose = LOOSE_FACTOR * max(y1 - base, 0.0) + 2.0 * res.r_max_m
            new = _deposit(model, sec, base + 0.002, base + h_loose, clear, half_length_m, res,
                           fill, rng)
            tags.spheres(new, k)
            _settle(model, SETTLE_MAX_S, V_REST_M_S)
            plate_stresses.append(_plate_compact(model, plate, sec, half_length_m,
                                                 lambda: fill_mask() & (model.s.y > y0 - res.r_max_m)))
            s = model.s
            mine = fill_mask() & (s.y > y0)
            if np.percentile(s.y[mine] + s.r[mine], 90) > y1:
                break
        # trim to the layer top and drop the grains lost so far, re-settle
        s = model.s
        cut = fill_mask() & (s.y + s.r > y1)
        lost = _stray(model, sec, half_length_m, res) & ~cut
        n_lost += int(lost.sum())
        remap(_drop_spheres(model, tags, cut | lost))
        _settle(model, SETTLE_MAX_S, V_REST_M_S)
        _frictionless(model, fill, False)
        _scale_mass(model, np.flatnonzero(np.isin(model.s.group, (st.GROUP_GEOGRID, st.GROUP_FACING))),
                    1.0 / CONSTRUCTION_NET_MASS_SCALE)
        if reinforced:
            lay_geogrid(y1, k)
            for side in (UPHILL, DOWNHILL):
                end = grids[k][:, 0 if side == UPHILL else -1]
                tags.bonds(_tie(model, end, panels[(k, side)][:, -1], GEOGRID, a_z), ROLE_ANCHOR, k)
        if progress is not None:
            progress(k + 1, g.n_layers)
    # the construction's settings undone (module notes): every layer free, the calibrated
    # stiffness back, the section re-settled inside its formwork
    s = model.s
    _release(model, np.flatnonzero(np.isin(s.group, (st.GROUP_SOIL, st.GROUP_GEOGRID))
                                   & (s.inv_m == 0)))
    if CONSTRUCTION_STIFFNESS_SCALE != 1.0:
        _materials(model, fill)
        model.set_phase(local_damping=COMPACTION_DAMPING, dt_safety=0.25)
        _settle(model, SETTLE_MAX_S, V_REST_M_S)
    n_bonds_pre = (_fill_bonds(model, fill, res, tags)
                   if bonds_before_release and fill.bond_kind == "cohesive" else 0)
    # release the formwork: the facing free, the face walls off, the section re-settles
    facing = np.flatnonzero(model.s.group == st.GROUP_FACING)
    _release(model, facing)
    for w in forms:
        model.set_wall(w, active=False)
    model.set_phase(local_damping=COMPACTION_DAMPING, dt_safety=0.25)
    _settle(model, FINAL_SETTLE_S, V_REST_FINAL_M_S)
    broken_in_construction = int(model.bonds.broken.sum())     # the release included
    lost = _stray(model, sec, half_length_m, res)
    n_lost += int(lost.sum())
    if lost.any():
        remap(_drop_spheres(model, tags, lost))
    # the fill's cohesion at the final state, then a re-settle
    n_bonds = _fill_bonds(model, fill, res, tags) if fill.bond_kind == "cohesive" else 0
    if fill.bond_kind == "adhesion":
        model.set_pair("fill", "fill", coh_f=fill.coh_f_N, coh_gap=fill.coh_gap_m)
    ratio = _settle(model, FINAL_SETTLE_S, V_REST_FINAL_M_S)
    broken_after_bonding = int(model.bonds.broken.sum()) - broken_in_construction
    drift = at_rest_drift(model, AT_REST_S)
    layer, side, net, role, blayer = tags.flat()
    seg = Segment(model, spec, seed, half_length_m, layer, side, net, role, blayer, net_list)
    n_fill = porosity(seg)
    groups = model.s.group
    seg.info = {
        "model": "3d", "segment_version": SEGMENT_VERSION, "reinforced": reinforced,
        "bonds_before_release": bool(bonds_before_release),
        "half_length_m": half_length_m, "resolution": res.name,
        "porosity": n_fill,
        "porosity_core": porosity(seg, z_margin_m=2.0 * res.r_max_m),
        "unit_weight_kN_m3": fill.density_kg_m3 * (1.0 - n_fill) * 9.81e-3,
        "n_particles": int(model.n_spheres),
        "n_particles_by_group": {name: int(np.sum(groups == gi)) for gi, name in
                                 enumerate(st.GROUP_NAMES) if np.any(groups == gi)},
        "n_fill_bonds": n_bonds + n_bonds_pre, "n_fill_bonds_before_release": n_bonds_pre,
        "n_bonds": int(len(model.bonds.i)),
        "bonds_broken_in_construction": broken_in_construction,
        "bonds_broken_after_bonding": broken_after_bonding,
        "broken_by_role": {ROLE_NAMES[r]: int(np.sum(model.bonds.broken[role == r]))
                           for r in range(len(ROLE_NAMES))},
        "plate_stress_kPa": [round(p / 1e3, 1) for p in plate_stresses],
        "plate_stress_min_kPa": min(plate_stresses) / 1e3 if plate_stresses else 0.0,
        "plate_stress_max_kPa": max(plate_stresses) / 1e3 if plate_stresses else 0.0,
        "n_lifts": len(plate_stresses),
        "unbalanced_force_ratio": ratio,
        "lost_spheres": n_lost,
        "dt_s": model.dt, "steps": int(model.n_steps), "time_s": model.time_s,
        "build_wall_time_s": time.perf_counter() - t0,
        "net_spacing_m": a, "net_node_radius_m": rn,
        **drift,
    }
    return seg


def _stray(model: Model, sec: _Section, half_length_m: float, res: Resolution3D) -> np.ndarray:
    """Fill spheres lost: beyond the foundation, under its top, out of the segment, far above,
    or out through the facing (centre more than r_max outside a face plane)."""
    s, g = model.s, sec.g
    out = ((s.x < -BASE_MARGIN_M) | (s.x > g.base_width_m + BASE_MARGIN_M) | (s.y < -res.r_max_m)
           | (s.y > g.height_m + 2.0) | (s.z < 0.0) | (s.z > half_length_m)
           | (sec.dist(s.x, s.y, UPHILL) < -res.r_max_m) | (sec.dist(s.x, s.y, DOWNHILL) < -res.r_max_m))
    return out & (s.group == st.GROUP_SOIL)


def _fill_bonds(model: Model, fill: Fill3D, res: Resolution3D, tags: _Tags) -> int:
    """Cohesive bonds between touching pairs of fill–fill, fill–facing and fill–foundation at
    their present distance (none starts loaded); the fill–geogrid interface keeps its friction
    (a 3D net has apertures: the interlock is the packing's, not a bond's). Pairs that have
    an intact cohesive bond already are skipped. Returns the number of bonds made."""
    s = model.s
    i, j, d = nets.touching_pairs(s.x, s.y, s.z, s.r, BOND_GAP * res.r_min_m)
    b = model.bonds
    have = (b.kind == st.BOND_COHESIVE) & (b.broken == 0)
    if have.any():
        n = np.int64(model.n_spheres)
        old = (np.minimum(b.i[have], b.j[have]).astype(np.int64) * n
               + np.maximum(b.i[have], b.j[have]))
        keep = ~np.isin(i.astype(np.int64) * n + j, old)
        i, j, d = i[keep], j[keep], d[keep]
    gi, gj = s.group[i], s.group[j]
    partner = (st.GROUP_SOIL, st.GROUP_FACING, st.GROUP_OTHER)
    ok = ((gi == st.GROUP_SOIL) & np.isin(gj, partner)) | ((gj == st.GROUP_SOIL) & np.isin(gi, partner))
    ok &= ~((s.inv_m[i] == 0) & (s.inv_m[j] == 0))
    i, j, d = i[ok], j[ok], d[ok]
    if len(i) == 0:
        return 0
    kn = fill.bond_kn_N_m
    kt = kn * fill.kt_N_m / fill.kn_N_m
    mi = np.where(s.inv_m[i] > 0, s.m[i], np.inf)
    mj = np.where(s.inv_m[j] > 0, s.m[j], np.inf)
    m_eff = 1.0 / (1.0 / mi + 1.0 / mj)
    b = nets.cohesive_bonds(i, j, d, kn, kt, fill.bond_eps_n, fill.bond_eps_t,
                            2.0 * CONTACT_DAMPING * np.sqrt(kn / m_eff))
    tags.bonds(model.add_bonds(b), ROLE_SOIL, -1)
    return len(i)


def at_rest_drift(model: Model, time_s: float) -> dict:
    """Leave the model for `time_s` [s] with no local damping (contact and bond dashpots only);
    report how far the free spheres moved (median, 99th percentile, largest [m]), the fill's
    and the nets' apart, and the bonds broken meanwhile (DESIGN §5a: none, drift below 1 mm)."""
    s = model.s
    free = s.inv_m > 0
    p0 = np.stack([s.x, s.y, s.z]).copy()
    broken0 = int(model.bonds.broken.sum())
    model.set_phase(local_damping=0.0, dt_safety=0.25)
    model.run(time_s=time_s, chunk=1000)
    s = model.s
    u = np.linalg.norm(np.stack([s.x, s.y, s.z]) - p0, axis=0)
    out = {"at_rest_time_s": time_s,
           "at_rest_bonds_broken": int(model.bonds.broken.sum()) - broken0}
    for name, sel in (("", free), ("_fill", free & (s.group == st.GROUP_SOIL)),
                      ("_nets", free & np.isin(s.group, (st.GROUP_GEOGRID, st.GROUP_FACING)))):
        v = u[sel] if sel.any() else np.zeros(1)
        out[f"drift{name}_median_m"] = float(np.median(v))
        out[f"drift{name}_p99_m"] = float(np.percentile(v, 99))
        out[f"drift{name}_max_m"] = float(v.max())
    return out


def porosity(seg: Segment, inset_m: float = 0.15, z_margin_m: float = 0.0) -> float:
    """Porosity of the fill in a window inside the section: inset_m [m] inside both faces,
    0.1–0.9 of its height, the segment's length but z_margin_m [m] off each end wall (the walls
    loosen the packing next to them: in a short segment that is a good part of its volume).
    Sphere centres inside count whole; geogrid nodes count as solid, as in 2D."""
    g = seg.spec.geometry
    sec = _Section(seg.spec)
    s = seg.model.s
    y_lo, y_hi = 0.1 * g.height_m, 0.9 * g.height_m
    sel = np.isin(s.group, (st.GROUP_SOIL, st.GROUP_GEOGRID)) & (s.y > y_lo) & (s.y < y_hi)
    sel &= (sec.dist(s.x, s.y, UPHILL) > inset_m) & (sec.dist(s.x, s.y, DOWNHILL) > inset_m)
    sel &= (s.z > z_margin_m) & (s.z < seg.half_length_m - z_margin_m)
    vol_s = float(np.sum(4.0 / 3.0 * math.pi * s.r[sel] ** 3))
    ys = np.linspace(y_lo, y_hi, 200)
    widths = np.array([max(sec.x_at(v, DOWNHILL, inset_m) - sec.x_at(v, UPHILL, inset_m), 0.0)
                       for v in ys])
    vol = float(np.trapezoid(widths, ys)) * (seg.half_length_m - 2.0 * z_margin_m)
    return 1.0 - vol_s / vol
