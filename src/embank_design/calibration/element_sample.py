"""A fill sample in a box of four frictionless walls, with servo-controlled wall stresses.

The sample is made as the embankment's lifts are (embankment/compaction.py): a loose lattice of
the builder's disk sizes, compacted with frictionless grains — here by the walls, servo-driven
to the confining stress — then given its friction and, at the final stiffness and stress, its
cohesion bonds (builder.add_cohesion_bonds; reference distance d0 = max(distance, ri + rj) so
that no bond starts in tension). Gravity is off: an element test has uniform stress.

Servo (PFC's wall servo, applied between chunks): a wall moves by
Δx = relax·(σ_measured − σ_target)·L / k, with k the wall's contacts (n_c·k_n, n_c the disks
touching it, k_n the disk–wall pair stiffness) in series with the sample (SAMPLE_MODULUS·k_n·L/B,
B the sample's span normal to the wall), L the wall's loaded length; capped at `max_step` per
chunk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from embank_design.config import check_range
from embank_design.dem import state as st
from embank_design.dem.materials import Material
from embank_design.dem.model import Model
from embank_design.embankment import compaction
from embank_design.embankment.builder import add_cohesion_bonds
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

BOTTOM, TOP, LEFT, RIGHT = 0, 1, 2, 3
CHUNK = 50                 # steps between servo updates
SERVO_RELAX = 0.05         # fraction of the stress error corrected per update [-]: small, as a
                           # wall move needs ~10 updates to cross the sample (wave transit + damping)
COMPACTION_RELAX = 0.4     # the same while compacting frictionless grains (soft, step-capped)
COMPACTION_STRESS_PA = 100e3   # frictionless compaction stress, before unloading to sigma3 [Pa]
COMPACTION_STEP = 0.04     # largest wall step per chunk while compacting frictionless grains, in r_min [-]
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


def make_sample(mats: MaterialSet, res: Resolution, width_m: float, height_m: float, sigma3_Pa: float,
                rng: np.random.Generator, max_time_s: float | None = None) -> Sample:
    """A compacted, bonded fill sample under isotropic stress sigma3 (gravity off). max_time_s
    (default 1.5 s per metre of width + height: a wall closes at most COMPACTION_STEP·r_min per
    chunk) bounds the compaction [s]."""
    check_range("sample width_m", width_m, 6.0 * res.soil_r_max_m, 20.0, "m")
    check_range("sample height_m", height_m, 6.0 * res.soil_r_max_m, 40.0, "m")
    check_range("confinement sigma3_Pa", sigma3_Pa, 0.0, 2.0e6, "Pa", low_open=True)
    model = Model(gravity_m_s2=0.0, skin_m=0.5 * res.soil_r_min_m)
    fill_materials(model, mats)
    box = make_box(model, width_m, height_m)
    x, y = compaction.lattice_points(lambda _y: (0.0, width_m), 0.0, height_m, res.soil_r_max_m, rng)
    r = compaction.radii(len(x), res.soil_r_min_m, res.soil_r_max_m, rng)
    model.add_disks(x, y, r, mats.soil_density_kg_m3, "soil", st.GROUP_SOIL)
    iso = {k: sigma3_Pa for k in (BOTTOM, TOP, LEFT, RIGHT)}
    if max_time_s is None:
        max_time_s = 1.5 * (width_m + height_m)
    step = COMPACTION_STEP * res.soil_r_min_m
    with compaction.frictionless(model, mats.soil_mu, mats.soil_rolling_mu, partners=()):
        consolidate(box, {k: COMPACTION_STRESS_PA for k in iso}, max_time_s, tol=0.02, max_step_m=step,
                    ratio=1e-2, relax=COMPACTION_RELAX)
    model.set_phase(local_damping=SHEAR_DAMPING, dt_safety=compaction.COMPACTION_DT_SAFETY)
    step = FINE_STEP * res.soil_r_min_m    # the frictional packing is stiff: small servo steps
    consolidate(box, iso, 0.3 * max_time_s, tol=0.01, max_step_m=step, ratio=1e-2)
    n = porosity(box)
    bonds = bond_sample(model, mats)
    err = consolidate(box, iso, 0.2 * max_time_s, tol=0.01, max_step_m=step, ratio=1e-2)
    return Sample(box, n, len(bonds), err)
