"""Compaction of the fill: the one procedure shared by the embankment's lifts and the element
tests' samples, so that both reach the same packing (DESIGN §4.1, §5).

Procedure: disks are placed without overlap on a jittered hexagonal lattice (a loose state),
then compacted with *frictionless* grains (no sliding or rolling resistance) under local
damping until at rest — by gravity in the embankment's lifts, by servo-controlled walls in a
test sample. Frictionless grains slide into the densest random packing the size mix allows
(2D porosity ≈ 0.15–0.17 for radii in a 1:2 range), the state a compacted fill reaches in the
field; friction and rolling resistance are restored afterwards (`frictionless` context).

References
----------
Potyondy, D. O., Cundall, P. A. (2004): low-friction compaction of a bonded-particle sample
(§3.1 of doi:10.1016/j.ijrmms.2004.09.011, their "isotropic stress installation").
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from typing import Callable

import numpy as np

from embank_design.dem.model import Model

COMPACTION_DAMPING = 0.5   # local damping while compacting [-]
COMPACTION_DT_SAFETY = 0.25
LATTICE_GAP = 1.01         # lattice spacing in maximum disk diameters [-]
JITTER = 0.02              # lattice jitter in maximum radii [-]


def lattice_points(x_range: Callable[[float], tuple[float, float]], y_lo: float, y_hi: float,
                   r_max_m: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Centres of a jittered hexagonal lattice of spacing 2.02·r_max between y_lo and y_hi [m];
    `x_range(y)` gives the (left, right) limits of a row at height y, disks kept inside."""
    step = 2.0 * LATTICE_GAP * r_max_m     # no initial overlaps
    ys = np.arange(y_lo + r_max_m, y_hi - r_max_m, step * math.sqrt(3.0) / 2.0)
    xs_all, ys_all = [], []
    for row, y in enumerate(ys):
        left, right = x_range(float(y))
        x0 = left + r_max_m + (0.5 * step if row % 2 else 0.0)
        x1 = right - r_max_m
        if x1 <= x0:
            continue
        xs = np.arange(x0, x1, step)
        xs_all.append(xs)
        ys_all.append(np.full(len(xs), y))
    if not xs_all:
        return np.zeros(0), np.zeros(0)
    x = np.concatenate(xs_all)
    y = np.concatenate(ys_all)
    jitter = JITTER * r_max_m
    return x + rng.uniform(-jitter, jitter, len(x)), y + rng.uniform(-jitter, jitter, len(y))


def radii(n: int, r_min_m: float, r_max_m: float, rng: np.random.Generator) -> np.ndarray:
    """Fill disk radii, uniform in [r_min, r_max] [m]."""
    return rng.uniform(r_min_m, r_max_m, n)


@contextmanager
def frictionless(model: Model, mu: float, mu_r: float, partners: tuple[str, ...] = ("facing",)):
    """Inside: fill–fill (and fill–`partners`) contacts without friction or rolling resistance,
    compaction damping; on exit the fill's `mu`, `mu_r` are restored (the phase is left to the
    caller)."""
    model.set_pair("soil", "soil", mu=0.0, mu_r=0.0)
    for p in partners:
        model.set_pair("soil", p, mu=0.0)
    model.set_phase(local_damping=COMPACTION_DAMPING, dt_safety=COMPACTION_DT_SAFETY)
    try:
        yield model
    finally:
        model.set_pair("soil", "soil", mu=mu, mu_r=mu_r)
        for p in partners:
            model.set_pair("soil", p, mu=mu)


def grain_density(unit_weight_N_m3: float, porosity: float, g_m_s2: float = 9.81) -> float:
    """Disk (grain) density giving a bulk unit weight at a porosity: rho_s = gamma/(g·(1 − n))
    [kg/m³]."""
    return unit_weight_N_m3 / (g_m_s2 * (1.0 - porosity))


PLATE_STRESS_PA = 100e3    # compaction stress of a lift, the element samples' (element_sample.py) [Pa]
PLATE_TOL = 0.05           # relative stress tolerance of the plate servo [-]
PLATE_RELAX = 0.3          # fraction of the stress error corrected per servo update [-]
PLATE_CHUNK = 50           # steps between servo updates


def plate_compact(model: Model, x_range: Callable[[float], tuple[float, float]], y_surface_m: float,
                  r_min_m: float, stress_Pa: float = PLATE_STRESS_PA, max_time_s: float = 0.6) -> dict:
    """Compact the top lift with a rigid plate servo-pressed down to `stress_Pa` (a roller's
    contact stress), then lift it off: the same stress and frictionless grains as the element
    samples are compacted with, so the embankment's fill reaches the samples' porosity.

    The plate is a wall spanning `x_range(y)` at its height y; it starts just above the fill
    surface `y_surface_m` and moves by Δy = relax·(σ − σ_target)·L/k between chunks (k: the
    touching disks' stiffness, step capped at 2 % of r_min). Call inside `frictionless`.
    Returns the reached stress [Pa] and the plate's travel [m]."""
    y = y_surface_m + 1e-3
    left, right = x_range(y)
    wall = model.add_wall((left, y), (right, y), "wall")
    kn = float(model.mats.kn[model.materials.id("soil"), model.materials.id("wall")])
    w, d = model.walls, model.disks
    max_step = 0.02 * r_min_m
    t_end = model.time_s + max_time_s
    sig = 0.0
    y0 = y
    while model.time_s < t_end:
        model.run(steps=PLATE_CHUNK, chunk=PLATE_CHUNK)
        length = max(right - left, 1e-6)
        sig = float(w.fy[wall]) / length
        touching = int(np.sum((d.y + d.r > y) & (d.x > left) & (d.x < right) & (d.y < y)))
        if abs(sig - stress_Pa) < PLATE_TOL * stress_Pa and model.unbalanced_force_ratio() < 2e-2:
            break
        k = max(touching, 1) * kn
        step = float(np.clip(PLATE_RELAX * (stress_Pa - sig) * length / k, -max_step, max_step))
        y -= step
        left, right = x_range(y)
        w.x0[wall], w.y0[wall], w.x1[wall], w.y1[wall] = left, y, right, y
    model.set_wall_active(wall, False)
    model.run(steps=20 * PLATE_CHUNK, chunk=PLATE_CHUNK)   # unload: elastic, the density stays
    return {"stress_Pa": sig, "travel_m": y0 - y}
