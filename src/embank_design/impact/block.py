"""The block as a rigid clump: a square (cubic block) or a disk (spherical block).

The block is the slice block of impact/slice.py (DESIGN §2: its section and mass per metre of
slice). Its members are a ring of disks along its outline (their envelope is the block's
outline); its mass and inertia per metre are those of the solid prism of that section: square
of side b, I = M·b²/6; disk of diameter D (a cylinder in the slice), I = M·D²/8.
"""

from __future__ import annotations

import math

import numpy as np

from embank_design.dem import state as st
from embank_design.dem.model import Model


def outline_points(block, member_r_m: float) -> np.ndarray:
    """Member-disk centres (relative to the block centre) whose envelope is the block outline."""
    size = block.size_m
    spacing = member_r_m  # members overlap by half: a smooth enough outline
    if block.shape == "cubic":
        h = 0.5 * size - member_r_m
        n = max(2, int(math.ceil(2 * h / spacing)) + 1)
        s = np.linspace(-h, h, n)
        pts = np.r_[np.c_[s, np.full(n, -h)], np.c_[np.full(n - 2, h), s[1:-1]],
                    np.c_[s[::-1], np.full(n, h)], np.c_[np.full(n - 2, -h), s[-2:0:-1]]]
        return pts
    rr = 0.5 * size - member_r_m
    n = max(8, int(math.ceil(2 * math.pi * rr / spacing)))
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.c_[rr * np.cos(a), rr * np.sin(a)]


def inertia_kg_m2(block) -> float:
    """Moment of inertia per metre of the slice block's prism [kg·m²/m]."""
    b = block.size_m
    return block.mass_per_m_kg * b * b / 6.0 if block.shape == "cubic" else block.mass_per_m_kg * b * b / 8.0


def add_block(model: Model, block, centre: tuple[float, float], member_r_m: float) -> int:
    """Add the block at `centre` with its impact velocity (incidence below horizontal, spin)."""
    pts = outline_points(block, member_r_m) + np.asarray(centre)
    idx = model.add_disks(pts[:, 0], pts[:, 1], np.full(len(pts), member_r_m), block.density_kg_m3, "block",
                          st.GROUP_BLOCK)
    a = math.radians(block.incidence_deg)
    return model.add_clump(idx, mass_kg=block.mass_per_m_kg, inertia_kg_m2=inertia_kg_m2(block), centroid=centre,
                           vx=block.velocity_m_s * math.cos(a), vy=-block.velocity_m_s * math.sin(a),
                           w=block.spin_rad_s)
