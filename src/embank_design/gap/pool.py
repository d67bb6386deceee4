"""The blind check's fixed pool of off-grid test conditions (issue 26).

The paired DEM design (gap/paired.py) costs (1 + 2 x 7) x k runs per observed condition, so the
blind trials draw their conditions from one fixed pool: the design is run once for the pool and
shared by every trial, while each trial's observations are fresh runs on packing seeds the design
does not use (OBSERVATION_SEEDS), so the noise is not underestimated.

The pool: two test series on the effect campaign's section (its geometry), each with its own
block speed and impact height, as a test site's launching system gives, and masses drawn
log-uniformly (off the campaign's grid); a series' one speed also keeps the strain-rate effect's
constructions (its stiffness factor depends on the speed, and the fill is built at it) to one
per series, strength and seed.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from embank_design.config import BlockSpec, GeometrySpec

POOL_SEED = 2026_12_22
OBSERVATION_SEEDS = (3, 4)
SERIES = ({"velocity_m_s": (16.0, 19.0), "mass_kg": (5000.0, 20000.0), "impact_height_m": (2.2, 3.2)},
          {"velocity_m_s": (23.0, 27.0), "mass_kg": (4000.0, 14000.0), "impact_height_m": (2.2, 3.2)})


def pool_frame(geometry: dict, per_series: int = 3, seed: int = POOL_SEED) -> pd.DataFrame:
    """The pool as an observation table without outputs (schema of gap/observations.py)."""
    rng = np.random.default_rng(seed)
    g = GeometrySpec(**geometry)
    rows = []
    for k, s in enumerate(SERIES):
        v = float(rng.uniform(*s["velocity_m_s"]))
        h = float(rng.uniform(*s["impact_height_m"]))
        masses = np.exp(rng.uniform(math.log(s["mass_kg"][0]), math.log(s["mass_kg"][1]), per_series))
        for j, m in enumerate(np.sort(masses)):
            blk = BlockSpec(mass_kg=float(m), velocity_m_s=v, shape="cubic")
            rows.append({"test_id": f"P{k}-{j}", "source": f"pool-series-{k}", "kind": "measured",
                         "energy_kJ": blk.energy_J / 1e3, "mass_kg": float(m), "velocity_m_s": v, "shape": "cubic",
                         "block_size_m": blk.size_m, "height_m": g.height_m, "base_width_m": g.base_width_m,
                         "uphill_face_deg": g.uphill_face_deg, "downhill_face_deg": g.downhill_face_deg,
                         "n_layers": g.n_layers, "impact_height_m": h, "thickness_at_impact_m": g.thickness_at(h),
                         "reinforced": "true", "impact_number": 1, "uphill_penetration_m": "",
                         "downhill_displacement_m": "", "outcome": "", "measurement_scatter": 0.2})
    return pd.DataFrame(rows).astype(str)
