"""Bitwise fingerprint of a fixed case: the digest of the final state after build and impact.

A kernel change that keeps the arithmetic (the same operations in the same order, only the
memory access or the loop structure changed) must leave these digests unchanged: the build
(gravity compaction, bonding, facing) and the impact both run on the kernels, so the digest
covers every one of them. `bench/fingerprint.py` prints them; `tests/check/test_kernel_fingerprint.py`
checks the tiny case against its stored digest. The digest is the same whether the build is made
or loaded (embankment/cache.py goes on from the saved file either way); to have the kernels under
test make the build too, point `EMBANK_CACHE_DIR` at an empty directory (the bench script does):
a build cached under the same numbers hash (kernel_cache.SAME_NUMBERS_AS) would be loaded.
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np

from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec
from embank_design.impact.runner import run_impact

# tiny: the section and block of tests/check/test_tiny_impact.py (B's prior kappa 5.5), 0.5 s of
# impact; meano: the campaign-resolution Meano section at kappa 20.0, seed 0, 0.3 s (not the shipped
# model: its calibrated kappa is 19.999999999999996, another model hash and another run)
CASES = {
    "tiny": (CaseSpec(embankment=EmbankmentSpec(geometry=GeometrySpec(height_m=2.4, base_width_m=3.5, n_layers=4),
                                                resolution="tiny"),
                      block=BlockSpec(mass_kg=500.0, velocity_m_s=6.0), impact_height_m=1.5, seed=0,
                      slice_parameter=5.5), 0.5),
    "meano": (CaseSpec(seed=0, slice_parameter=20.0), 0.3),
}


def _digest(arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def fingerprint(name: str, time_s: float | None = None) -> dict[str, str]:
    """{'disks', 'bonds', 'ledger', 'steps'} digests of case `name` after `time_s` [s] of impact."""
    case, default_time = CASES[name]
    run = run_impact(dataclasses.replace(case, max_time_s=time_s or default_time))
    m = run.built.model
    d, b = m.disks, m.bonds
    return {"disks": _digest([d.x, d.y, d.th, d.vx, d.vy, d.w, d.fx, d.fy, d.tq]),
            "bonds": _digest([b.broken, b.fn, b.fs, b.mom]),
            "ledger": _digest([m.ledger]),
            "steps": str(run.outputs["n_steps"])}
