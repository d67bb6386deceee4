"""Solid fraction of a cached 3D segment's fill in slabs along z: the packing next to the
symmetry plane (z = 0) and the far wall (z = L_half) against the interior (issue #24: the half
model was deeper than the full one, and the footprint is read on z = 0).

    python bench/packing_slabs3d.py --seed 0 --half-length 3.0 [--unreinforced] [--out FILE.json]

The fill core is the box 1.4–3.6 m across the section and 0.3–2.9 m up (clear of both faces, the
foundation and the crest); each sphere whose centre lies in the box counts with its exact volume
between the slab's planes, so the slabs are comparable with each other (the box's own x–y edges
bias every slab alike).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from embank_design.config import EmbankmentSpec, GeometrySpec
from embank_design.dem3d import state as st
from embank_design.embankment.cache3d import get_segment
from embank_design.embankment.materials3d import Fill3D, preset3d
from embank_design.files import write_text_atomic

CORE_X_M = (1.4, 3.6)
CORE_Y_M = (0.3, 2.9)


def slab_volume(z: np.ndarray, r: np.ndarray, z1: float, z2: float) -> np.ndarray:
    """Volume of each sphere (centre z, radius r) between the planes z1 < z2 [m³]."""
    a = np.clip(z1 - z, -r, r)
    b = np.clip(z2 - z, -r, r)
    return np.pi * (r * r * (b - a) - (b**3 - a**3) / 3.0)


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--half-length", type=float, default=3.0)
    p.add_argument("--unreinforced", action="store_true")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    spec = EmbankmentSpec(GeometrySpec(4.2, 5.0, 67.0, 67.0, 7), reinforced=not a.unreinforced,
                          resolution="campaign")
    seg = get_segment(spec, a.seed, Fill3D(), preset3d("campaign"), a.half_length, spec.reinforced)
    s = seg.model.s
    soil = s.group == st.GROUP_SOIL
    x, y, z, r = s.x[soil], s.y[soil], s.z[soil], s.r[soil]
    core = (x > CORE_X_M[0]) & (x < CORE_X_M[1]) & (y > CORE_Y_M[0]) & (y < CORE_Y_M[1])
    area = (CORE_X_M[1] - CORE_X_M[0]) * (CORE_Y_M[1] - CORE_Y_M[0])
    L = a.half_length
    edges = np.r_[0.0, 0.1, 0.2, 0.3, 0.5, 1.0, L / 2, L - 0.5, L - 0.3, L - 0.2, L - 0.1, L]
    rows = []
    for z1, z2 in zip(edges[:-1], edges[1:]):
        frac = float(slab_volume(z[core], r[core], z1, z2).sum() / (area * (z2 - z1)))
        rows.append({"z_from_m": float(z1), "z_to_m": float(z2), "solid_fraction": frac})
        print(f"z {z1:5.2f}–{z2:5.2f} m: solid fraction {frac:.3f}")
    out = {"seed": a.seed, "half_length_m": L, "reinforced": spec.reinforced,
           "r_min_m": float(r.min()), "r_max_m": float(r.max()), "slabs": rows}
    if a.out:
        write_text_atomic(a.out, json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
