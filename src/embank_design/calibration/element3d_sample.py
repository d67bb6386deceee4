"""A 3D fill sample in a box of six frictionless walls, with servo-controlled wall stresses.

The sample is made as the 3D segment's lifts will be (DESIGN §5a): spheres of the fill's sizes
deposited on a loose lattice between fixed walls (the formwork), settled under gravity and
compacted by a plate (the top wall) pressed down at 100 kPa, with frictionless grains and
local damping (embankment/compaction.py's procedure, in 3D); then gravity is switched off (an
element test has uniform stress), friction is restored and the five moving walls bring the
sample to sigma3; at that stress it gets its cohesion (cohesive bonds between touching spheres
at their present distance, so none starts loaded; or the adhesion of its material).

Servo (PFC's wall servo, between chunks): a wall moves inward at
v = relax·(σ_target − σ_measured)·A/(k·n_chunk·dt), k = n_c·kn (n_c spheres touching it), its
travel capped at `max_step` per chunk; A the wall's current loaded area.

References
----------
Potyondy, D. O., Cundall, P. A. (2004). A bonded-particle model for rock. Int. J. Rock Mech.
Min. Sci. 41(8), 1329–1364 (§3.1, low-friction compaction, servo-controlled walls).
doi:10.1016/j.ijrmms.2004.09.011
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from embank_design.config import check_range
from embank_design.dem3d import nets
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import Model
from embank_design.embankment.materials3d import Fill3D, Resolution3D

BOTTOM, TOP, XLO, XHI, ZLO, ZHI = range(6)
LATERAL = (XLO, XHI, ZLO, ZHI)
CHUNK = 50                  # steps between servo updates
SERVO_RELAX = 0.1           # fraction of the stress error corrected per update [-]
COMPACTION_STRESS_PA = 100e3  # the lifts' plate stress (DESIGN §5a) [Pa]
COMPACTION_DAMPING = 0.5    # local damping while compacting [-]
SHEAR_DAMPING = 0.7         # local damping while loading (quasi-static, PFC's default) [-]
LATTICE_GAP = 1.02          # deposit lattice spacing in maximum diameters [-]
LOOSE_HEIGHT = 2.2          # deposited height over the sample height: the loose lattice's solid
                            # fraction (~0.28) against a compacted packing's (~0.6) [-]
BOND_GAP = 1e-3             # cohesive bonds between spheres closer than this gap, in r_min [-]
STRESS_TOL = 0.03           # consolidation done when every wall is within this fraction [-]
SETTLE_MAX_S = 4.0          # longest settling of the deposit under gravity [s]
V_REST_M_S = 0.01           # the deposit is at rest below this rms speed [m/s]
COMPACTION_RELAX = 0.5      # the plate's servo gain [-]: the wall contacts' stiffness alone sets
                            # the step, the packing behind them is softer, so a larger gain
COMPACTION_MAX_S = 5.0      # longest plate compaction [s]
CONSOLIDATION_MAX_S = 6.0   # longest consolidation to sigma3 [s]
QUIET_RATIO = 20.0          # and the largest over the mean sphere force below this [-]


@dataclass
class Box:
    """Six walls around a sample: 0 bottom, 1 top (y), 2–3 x, 4–5 z; `integral` holds each
    wall's accumulated servo travel per chunk (the integral term) [m]."""

    model: Model
    walls: tuple[int, ...]
    integral: np.ndarray = field(default_factory=lambda: np.zeros(6))

    def position(self, k: int) -> float:
        w, i = self.model.walls, self.walls[k]
        return float((w.py[i], w.py[i], w.px[i], w.px[i], w.pz[i], w.pz[i])[k])

    @property
    def size(self) -> tuple[float, float, float]:
        """(x, y, z) extents of the box [m]."""
        return (self.position(XHI) - self.position(XLO), self.position(TOP) - self.position(BOTTOM),
                self.position(ZHI) - self.position(ZLO))

    def area(self, k: int) -> float:
        lx, ly, lz = self.size
        return (lx * lz, lx * lz, ly * lz, ly * lz, lx * ly, lx * ly)[k]

    def stress(self, k: int) -> float:
        """Compressive stress on wall k over the last step [Pa]: the reaction along −n."""
        w, i = self.model.walls, self.walls[k]
        f = -(w.fx[i] * w.nx[i] + w.fy[i] * w.ny[i] + w.fz[i] * w.nz[i])
        return float(f / self.area(k))

    def touching(self, k: int) -> int:
        w, i, s = self.model.walls, self.walls[k], self.model.s
        dist = (s.x - w.px[i]) * w.nx[i] + (s.y - w.py[i]) * w.ny[i] + (s.z - w.pz[i]) * w.nz[i]
        return int(np.count_nonzero(np.abs(dist) < s.r))

    def set_velocity(self, k: int, v_inward: float) -> None:
        w, i = self.model.walls, self.walls[k]
        self.model.set_wall(i, velocity=(v_inward * w.nx[i], v_inward * w.ny[i], v_inward * w.nz[i]))

    def servo(self, walls, target_Pa: float, kn: float, max_step_m: float,
              relax: float = SERVO_RELAX, integral: float = 0.0) -> None:
        """Set each wall's velocity for the next chunk from its stress error: the proportional
        step plus `integral` × the steps accumulated so far (a dilating sample needs its walls
        to move steadily, which a proportional servo only does with a standing error)."""
        dt = self.model.dt
        for k in walls:
            kw = max(self.touching(k), 1) * kn
            step = relax * (target_Pa - self.stress(k)) * self.area(k) / kw
            step = float(np.clip(step, -max_step_m, max_step_m))
            self.integral[k] += integral * step
            self.set_velocity(k, (step + self.integral[k]) / (CHUNK * dt))

    def hold(self, walls=range(6)) -> None:
        for k in walls:
            self.set_velocity(k, 0.0)
            self.integral[k] = 0.0


@dataclass
class Sample:
    box: Box
    porosity: float
    n_bonds: int
    consolidation_error: float
    unit_weight_kN_m3: float
    compaction_stress_Pa: float   # the plate's stress when compaction ended (target 100 kPa)


def fill_materials(model: Model, fill: Fill3D, compaction: bool) -> None:
    """The fill (frictionless while compacting) and frictionless platens as stiff as the fill."""
    mu, mu_r = (0.0, 0.0) if compaction else (fill.mu, fill.mu_r)
    model.add_material(Material("fill", fill.kn_N_m, fill.kt_N_m, mu, mu_r=mu_r,
                                coh_f_N=0.0 if compaction else fill.coh_f_N,
                                coh_gap_m=fill.coh_gap_m))
    model.add_material(Material("platen", fill.kn_N_m, fill.kt_N_m, 0.0))
    model.set_pair("fill", "platen", mu=0.0, mu_r=0.0, coh_f=0.0)


def porosity(box: Box) -> float:
    s = box.model.s
    lx, ly, lz = box.size
    return 1.0 - float(np.sum(4.0 / 3.0 * math.pi * s.r ** 3)) / (lx * ly * lz)


def _run_servo(box: Box, walls, target_Pa: float, kn: float, max_step: float, max_time_s: float,
               tol: float = STRESS_TOL, relax: float = SERVO_RELAX, integral: float = 0.0) -> float:
    """Servo `walls` to target until each is within tol (and the packing is quiet); returns the
    largest relative stress error reached."""
    m = box.model
    t_end = m.time_s + max_time_s
    err = 1.0
    while m.time_s < t_end:
        box.servo(walls, target_Pa, kn, max_step, relax, integral)
        m.run(CHUNK, chunk=CHUNK)
        err = max(abs(box.stress(k) - target_Pa) / target_Pa for k in walls)
        if err < tol and m.unbalanced_force_ratio() < QUIET_RATIO:
            break
    box.hold()
    return err


def make_sample(fill: Fill3D, res: Resolution3D, width_m: float, height_m: float,
                sigma3_Pa: float, rng: np.random.Generator) -> Sample:
    """A compacted, consolidated and bonded sample of width × height × width [m] at sigma3."""
    check_range("width_m", width_m, 4.0 * res.r_max_m, 50.0, "m")
    check_range("height_m", height_m, 4.0 * res.r_max_m, 100.0, "m")
    check_range("sigma3_Pa", sigma3_Pa, 0.0, 5e6, "Pa", low_open=True)
    m = Model(gravity=(0.0, -9.81, 0.0), skin_m=0.2 * res.r_min_m)
    fill_materials(m, fill, compaction=True)
    h_loose = LOOSE_HEIGHT * height_m
    walls = (m.add_wall((0, 0, 0), (0, 1, 0), "platen"), m.add_wall((0, h_loose, 0), (0, -1, 0), "platen"),
             m.add_wall((0, 0, 0), (1, 0, 0), "platen"), m.add_wall((width_m, 0, 0), (-1, 0, 0), "platen"),
             m.add_wall((0, 0, 0), (0, 0, 1), "platen"), m.add_wall((0, 0, width_m), (0, 0, -1), "platen"))
    box = Box(m, walls)
    # a loose lattice inside the box, random radii
    step = 2.0 * LATTICE_GAP * res.r_max_m
    g = np.arange(res.r_max_m * 1.01, width_m - res.r_max_m, step)
    gy = np.arange(res.r_max_m * 1.01, h_loose - res.r_max_m, step)
    X, Y, Z = np.meshgrid(g, gy, g, indexing="ij")
    jit = 0.02 * res.r_max_m
    n = X.size
    r = rng.uniform(res.r_min_m, res.r_max_m, n)
    m.add_spheres(X.ravel() + rng.uniform(-jit, jit, n), Y.ravel(), Z.ravel() + rng.uniform(-jit, jit, n),
                  r, fill.density_kg_m3, "fill")
    m.set_phase(local_damping=COMPACTION_DAMPING, dt_safety=0.25)
    kn = fill.kn_N_m / 2.0                     # fill–platen pair in series
    # settle under gravity until at rest, then the plate (top wall), set on the packing, down to
    # 100 kPa, the formwork fixed
    mass = float(np.sum(m.s.m))
    m.run(time_s=SETTLE_MAX_S, chunk=500,
          on_chunk=lambda mm: mm.time_s > 0.5 and mm.kinetic_energy() < 0.5 * mass * V_REST_M_S ** 2)
    m.walls.py[walls[TOP]] = float(np.max(m.s.y + m.s.r))
    m.set_wall(walls[TOP])
    _run_servo(box, (TOP,), COMPACTION_STRESS_PA, kn, 0.05 * res.r_min_m, COMPACTION_MAX_S,
               tol=0.05, relax=COMPACTION_RELAX)
    plate_Pa = box.stress(TOP)
    # element test: no gravity, friction on, all five moving walls to sigma3
    m.set_gravity((0.0, 0.0, 0.0))
    m.set_pair("fill", "fill", mu=fill.mu, mu_r=fill.mu_r)
    err = _run_servo(box, (TOP,) + LATERAL, sigma3_Pa, kn, 0.01 * res.r_min_m, CONSOLIDATION_MAX_S,
                     relax=0.2, integral=0.02)
    n_bonds = 0
    if fill.bond_kind == "cohesive":
        s = m.s
        i, j, d = nets.touching_pairs(s.x, s.y, s.z, s.r, BOND_GAP * res.r_min_m)
        if len(i):
            m.add_bonds(nets.cohesive_bonds(i, j, d, fill.bond_kn_N_m, fill.bond_kn_N_m * fill.kt_N_m / fill.kn_N_m,
                                            fill.bond_eps_n, fill.bond_eps_t, 0.0))
        n_bonds = len(i)
    else:
        m.set_pair("fill", "fill", coh_f=fill.coh_f_N, coh_gap=fill.coh_gap_m)
    n_fill = porosity(box)
    return Sample(box, n_fill, n_bonds, err, fill.density_kg_m3 * (1.0 - n_fill) * 9.81e-3, plate_Pa)
