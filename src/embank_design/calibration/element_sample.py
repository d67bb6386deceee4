"""A fill sample in a box of four frictionless walls, with servo-controlled wall stresses.

The sample is made as the embankment's lifts are (builder.py's lift loop, embankment/compaction.py):
between fixed side walls (the formwork), lifts of the builder's height (builder.LIFT layer
thicknesses of the default section) of the builder's disk sizes are deposited on a loose lattice,
settled under gravity (builder.settle, its lift settings) and compacted by a rigid plate pressed
down at 100 kPa (compaction.plate_compact), all with frictionless grains and the compaction
damping; then trimmed to the sample height, as a layer is to its top. Gravity is then switched off
(an element test has uniform stress), the top wall placed on the sample, friction restored, and
the sample brought to sigma3 by the servo walls; at the final stiffness and stress it gets its
cohesion bonds (builder.add_cohesion_bonds; reference distance d0 = max(distance, ri + rj) so
that no bond starts in tension).

Servo (PFC's wall servo, applied between chunks): a wall moves by
Δx = relax·(σ_measured − σ_target)·L / k, with k the wall's contacts (n_c·k_n, n_c the disks
touching it, k_n the disk–wall pair stiffness) in series with the sample (SAMPLE_MODULUS·k_n·L/B,
B the sample's span normal to the wall), L the wall's loaded length; capped at `max_step` per
chunk.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from embank_design.config import check_range
from embank_design.dem import state as st
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.embankment import compaction
from embank_design.config import GeometrySpec
from embank_design.embankment import builder
from embank_design.embankment.builder import add_cohesion_bonds
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

BOTTOM, TOP, LEFT, RIGHT = 0, 1, 2, 3
CHUNK = 50                 # steps between servo updates
SERVO_RELAX = 0.05         # fraction of the stress error corrected per update [-]: small, as a
                           # wall move needs ~10 updates to cross the sample (wave transit + damping)
COMPACTION_STRESS_PA = compaction.PLATE_STRESS_PA   # the lifts' plate stress, before unloading to sigma3 [Pa]
LIFT_M = builder.LIFT * GeometrySpec().layer_thickness_m   # deposited lift height, the builder's [m]
MAX_LIFTS = 60
G = 9.81
SAMPLE_MODULUS = 0.3       # guess of the packing's modulus in units of kn per metre (servo gain only) [-]
FINE_STEP = 0.02          # largest servo step once grains have friction, in r_min [-]
SHEAR_DAMPING = 0.7        # local damping while loading (quasi-static, PFC's default) [-]


def fill_materials(model: Model, mats: MaterialSet, wall_mu: float = 0.0) -> None:
    """Fill disks at the set's stiffness, friction, rolling resistance; no viscous damping (local
    damping does the quasi-static work); walls ('platen') frictionless, as stiff as the fill."""
    model.add_material(Material("soil", mats.soil_kn_N_m, mats.soil_ks_N_m, mats.soil_mu,
                                mu_r=mats.soil_rolling_mu))
    model.add_material(Material("platen", mats.soil_kn_N_m, mats.soil_ks_N_m, wall_mu))
    model.set_pair("soil", "platen", mu=wall_mu)


@dataclass
class Box:
    """Four walls around a sample; wall 0 bottom, 1 top, 2 left, 3 right."""

    model: Model
    walls: tuple[int, int, int, int]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        w = self.model.walls
        return (float(w.x0[self.walls[LEFT]]), float(w.x0[self.walls[RIGHT]]),
                float(w.y0[self.walls[BOTTOM]]), float(w.y0[self.walls[TOP]]))

    @property
    def size(self) -> tuple[float, float]:
        xl, xr, yb, yt = self.bounds
        return xr - xl, yt - yb

    def stresses(self) -> dict:
        """Wall stresses [Pa] (compression positive, per metre of thickness)."""
        w = self.model.walls
        wid, hgt = self.size
        return {LEFT: -w.fx[self.walls[LEFT]] / hgt, RIGHT: w.fx[self.walls[RIGHT]] / hgt,
                BOTTOM: -w.fy[self.walls[BOTTOM]] / wid, TOP: w.fy[self.walls[TOP]] / wid}

    def run(self, steps: int = CHUNK, samples: int = 5) -> dict:
        """Run `steps` steps; the wall stresses averaged over `samples` instants [Pa]."""
        acc = {k: 0.0 for k in (BOTTOM, TOP, LEFT, RIGHT)}
        for _ in range(samples):
            self.model.run(steps=steps // samples, chunk=steps // samples)
            for k, v in self.stresses().items():
                acc[k] += v / samples
        return acc

    def n_touching(self, side: int) -> int:
        d = self.model.disks
        xl, xr, yb, yt = self.bounds
        gap = {LEFT: d.x - d.r - xl, RIGHT: xr - d.x - d.r, BOTTOM: d.y - d.r - yb, TOP: yt - d.y - d.r}[side]
        return int(np.sum(gap < 0.0))

    def move(self, side: int, delta_m: float) -> None:
        """Move a wall by delta along its inward normal [m]."""
        w = self.model.walls
        k = self.walls[side]
        sign = {LEFT: 1.0, RIGHT: -1.0, BOTTOM: 1.0, TOP: -1.0}[side]
        if side in (LEFT, RIGHT):
            w.x0[k] += sign * delta_m
            w.x1[k] += sign * delta_m
        else:
            w.y0[k] += sign * delta_m
            w.y1[k] += sign * delta_m

    def servo(self, side: int, target_Pa: float, max_step_m: float, sig: float,
              relax: float = SERVO_RELAX, integral_m: float = 0.0, integral_gain: float = 0.0) -> float:
        """One servo update of a wall towards its target stress, from its measured stress sig [Pa]:
        the proportional step plus `integral_m`, the accumulated `integral_gain` × past
        proportional steps (PI control: holds a wall moving steadily without a standing error).
        Returns the updated integral [m]."""
        wid, hgt = self.size
        length = hgt if side in (LEFT, RIGHT) else wid
        k_wall = self.model.mats.kn[self.model.materials.id("soil"), self.model.materials.id("platen")]
        nc = self.n_touching(side)
        if nc == 0 and sig <= 0.0:
            # out of touch: approach, and leave the integral alone (the wall may be free only at
            # this instant, and an integral fed with approach steps pushes the stress above target)
            self.move(side, max_step_m)
            return integral_m
        span = wid if side in (LEFT, RIGHT) else hgt
        k = 1.0 / (1.0 / (max(nc, 1) * k_wall) + span / (SAMPLE_MODULUS * 2.0 * k_wall * length))
        step = relax * (target_Pa - sig) * length / k
        integral_m = float(np.clip(integral_m + integral_gain * step, -max_step_m, max_step_m))
        self.move(side, float(np.clip(step + integral_m, -max_step_m, max_step_m)))
        return integral_m


def make_box(model: Model, width_m: float, height_m: float) -> Box:
    big = 10.0 * max(width_m, height_m)
    ids = (model.add_wall((-big, 0.0), (big, 0.0), "platen"),
           model.add_wall((-big, height_m), (big, height_m), "platen"),
           model.add_wall((0.0, -big), (0.0, big), "platen"),
           model.add_wall((width_m, -big), (width_m, big), "platen"))
    return Box(model, ids)


def consolidate(box: Box, targets: dict, max_time_s: float, tol: float = 0.01, max_step_m: float = 1e-3,
                ratio: float = 1e-2, sides: tuple[int, ...] | None = None, relax: float = SERVO_RELAX) -> float:
    """Servo the walls `sides` (default: the top and right ones; bottom and left stay put, two
    opposite servos would chase each other) to their `targets` [Pa] until every stress is within tol (relative)
    and the unbalanced-force ratio is below `ratio`, or max_time_s has passed. Returns the worst
    relative stress error at the end."""
    m = box.model
    sides = tuple(k for k in targets if k in (TOP, RIGHT)) if sides is None else sides
    t_end = m.time_s + max_time_s
    err = np.inf
    while m.time_s < t_end:
        s = box.run()
        err = max(abs(s[k] - targets[k]) / targets[k] for k in targets)
        if err < tol and m.unbalanced_force_ratio() < ratio:
            break
        for k in sides:
            box.servo(k, targets[k], max_step_m, s[k], relax)
    return float(err)


def porosity(box: Box) -> float:
    """Porosity in the box, a window one largest diameter inside each wall (centres inside count
    whole) [-]."""
    d = box.model.disks
    xl, xr, yb, yt = box.bounds
    inset = 2.0 * float(d.r.max())
    inside = (d.x > xl + inset) & (d.x < xr - inset) & (d.y > yb + inset) & (d.y < yt - inset)
    area = (xr - xl - 2 * inset) * (yt - yb - 2 * inset)
    return float(1.0 - np.sum(np.pi * d.r[inside] ** 2) / area)


def bond_sample(model: Model, mats: MaterialSet) -> np.ndarray:
    """Cohesion bonds between touching fill disks (builder rule), no bond starting in tension."""
    if mats.soil_cohesion_Pa * mats.bond_strength_scale <= 0.0:
        return np.zeros(0, int)
    # add_contact_bond sets each bond's reference distance d0 = max(distance, ri + rj)
    return add_cohesion_bonds(model, mats)


@dataclass
class Sample:
    box: Box
    porosity: float
    n_bonds: int
    consolidation_error: float


def compact_in_lifts(model: Model, box: Box, mats: MaterialSet, res: Resolution, height_m: float,
                     rng: np.random.Generator) -> dict:
    """Fill the box up to `height_m` as the builder fills a layer: lifts of LIFT_M deposited on
    the loose lattice, each settled under gravity and plate-compacted at COMPACTION_STRESS_PA
    between the fixed side walls (frictionless grains, compaction damping); then trimmed to
    height_m. The box's top wall must lie above the last lift. The plate is frictionless too
    (the builder's has the fill's friction): the packing then depends on no friction, and
    `packing` reuses it for every friction tried on a seed. Returns the number of lifts and the
    plates' mean reached stress [Pa]."""
    xl, xr, yb, _ = box.bounds
    g0 = model.g
    model.g = G
    fill_top, plates = yb, []
    with compaction.frictionless(model, mats.soil_mu, mats.soil_rolling_mu, partners=("wall",)):
        for _lift in range(MAX_LIFTS):
            x, y = compaction.lattice_points(lambda _y: (xl, xr), fill_top + 0.002, fill_top + LIFT_M,
                                             res.soil_r_max_m, rng)
            r = compaction.radii(len(x), res.soil_r_min_m, res.soil_r_max_m, rng)
            model.add_disks(x, y, r, mats.soil_density_kg_m3, "soil", st.GROUP_SOIL)
            builder.settle(model, builder.LIFT_SETTLE_S, ratio=2e-2, v_rest_m_s=0.05)
            d = model.disks
            plates.append(compaction.plate_compact(model, lambda _y: (xl, xr), float(np.max(d.y + d.r)),
                                                   res.soil_r_min_m)["stress_Pa"])
            d = model.disks
            fill_top = float(np.percentile(d.y + d.r, 90))
            if fill_top > yb + height_m:
                break
        d = model.disks
        model.remove_disks(d.y + d.r > yb + height_m)
    model.g = g0
    return {"lifts": len(plates), "plate_stress_Pa": float(np.mean(plates))}


_PACKINGS: dict = {}


def _new_model(mats: MaterialSet, res: Resolution, width_m: float, height_m: float) -> tuple[Model, Box]:
    model = Model(gravity_m_s2=0.0, skin_m=0.5 * res.soil_r_min_m)
    fill_materials(model, mats)
    # the lifts' compaction plate, as in the builder (its "wall" material)
    model.add_material(Material("wall", mats.wall_kn_N_m, mats.wall_kn_N_m, mats.soil_mu))
    return model, make_box(model, width_m, height_m + 2.0 * LIFT_M)


def packing(mats: MaterialSet, res: Resolution, width_m: float, height_m: float,
            rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Disk centres and radii of a compact_in_lifts packing [m]. It depends only on the
    geometry, stiffness, density and the rng's state (frictionless grains), so it is computed
    once per such key in a process and the rng is left as the compaction leaves it."""
    state = json.dumps(rng.bit_generator.state, sort_keys=True, default=str)
    key = (res, width_m, height_m, mats.soil_kn_N_m, mats.soil_ks_N_m, mats.wall_kn_N_m,
           mats.soil_density_kg_m3, state)
    if key not in _PACKINGS:
        model, box = _new_model(mats, res, width_m, height_m)
        compact_in_lifts(model, box, mats, res, height_m, rng)
        d = model.disks
        _PACKINGS[key] = (d.x.copy(), d.y.copy(), d.r.copy(), rng.bit_generator.state)
    x, y, r, after = _PACKINGS[key]
    rng.bit_generator.state = after
    return x, y, r


def make_sample(mats: MaterialSet, res: Resolution, width_m: float, height_m: float, sigma3_Pa: float,
                rng: np.random.Generator, max_time_s: float | None = None) -> Sample:
    """A compacted (compact_in_lifts), bonded fill sample under isotropic stress sigma3 (gravity
    off). max_time_s (default 1.5 s per metre of width + height) bounds the servo consolidation
    to sigma3 (0.3 of it) and the re-consolidation after bonding (0.2) [s]."""
    check_range("sample width_m", width_m, 6.0 * res.soil_r_max_m, 20.0, "m")
    check_range("sample height_m", height_m, 6.0 * res.soil_r_max_m, 40.0, "m")
    check_range("confinement sigma3_Pa", sigma3_Pa, 0.0, 2.0e6, "Pa", low_open=True)
    x, y, r = packing(mats, res, width_m, height_m, rng)
    model, box = _new_model(mats, res, width_m, height_m)
    model.add_disks(x, y, r, mats.soil_density_kg_m3, "soil", st.GROUP_SOIL)
    w = model.walls
    w.y0[box.walls[TOP]] = w.y1[box.walls[TOP]] = height_m      # the top wall onto the trimmed sample
    model.set_phase(local_damping=SHEAR_DAMPING, dt_safety=compaction.COMPACTION_DT_SAFETY)
    iso = {k: sigma3_Pa for k in (BOTTOM, TOP, LEFT, RIGHT)}
    if max_time_s is None:
        max_time_s = 1.5 * (width_m + height_m)
    step = FINE_STEP * res.soil_r_min_m    # the frictional packing is stiff: small servo steps
    consolidate(box, iso, 0.3 * max_time_s, tol=0.01, max_step_m=step, ratio=1e-2)
    n = porosity(box)
    bonds = bond_sample(model, mats)
    err = consolidate(box, iso, 0.2 * max_time_s, tol=0.01, max_step_m=step, ratio=1e-2)
    return Sample(box, n, len(bonds), err)
