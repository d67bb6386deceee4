"""On-disk cache of built 3D segments, keyed by what their construction depends on.

The 2D scheme (embankment/cache.py): the key hashes the spec, the seed, the fill's parameters,
the sphere sizes, the half length, the reinforcement, the builder and solver versions and the
3D kernel sources (dem3d.kernel_cache.numbers_hash: an edit checked to give the same
trajectories keeps the key); a rebuild with the same key is a
load. Files (npz: the state's arrays, the materials and the tags) are written to a temporary
file and renamed, so a killed process leaves the old file or none. Location:
$EMBANK_CACHE_DIR, else ~/.cache/embank-design/embankments, beside the 2D builds.

A fresh build is returned as loaded from its file, not from memory (a load starts with no
contact history and a new neighbour list): a run from a fresh build and one from the cached
file then start from the same state (the 2D lesson, embankment/cache.py).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from embank_design.config import EmbankmentSpec, spec_hash, to_dict
from embank_design.dem3d import state as st
from embank_design.dem3d.kernel_cache import numbers_hash
from embank_design.dem3d.materials import Material
from embank_design.dem3d.model import SOLVER_VERSION, Model
from embank_design.embankment.materials3d import Fill3D, Resolution3D
from embank_design.embankment.segment3d import SEGMENT_VERSION, Segment, build_segment

_CONTAINERS = (("s", "s"), ("w", "walls"), ("b", "bonds"))
_TAGS = ("layer", "side", "net", "bond_role", "bond_layer")


def cache_dir() -> Path:
    env = os.environ.get("EMBANK_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "embank-design" / "embankments"


def segment_key(spec: EmbankmentSpec, seed: int, fill: Fill3D, res: Resolution3D,
                half_length_m: float, reinforced: bool = True) -> str:
    """Hash of what a segment's construction depends on."""
    return spec_hash({"spec": to_dict(spec), "seed": int(seed), "fill": asdict(fill),
                      "resolution": asdict(res), "half_length_m": float(half_length_m),
                      "reinforced": bool(reinforced), "segment": SEGMENT_VERSION,
                      "solver": SOLVER_VERSION, "kernels": numbers_hash()})


def save_segment(path: Path, seg: Segment) -> None:
    """Write `seg` to `path` (npz) atomically."""
    m = seg.model
    arrays = {f"{p}_{f}": getattr(getattr(m, attr), f)
              for p, attr in _CONTAINERS for f in getattr(m, attr)._fields}
    arrays.update({f"tag_{t}": getattr(seg, t) for t in _TAGS})
    arrays["ledger"] = m.ledger
    meta = {
        "gravity": m.gravity.tolist(), "skin_m": m.skin_m, "k_slots": m._k,
        "rot_mode": m.rot_mode, "time_s": m.time_s, "n_steps": m.n_steps,
        "n_broken": m.n_broken,
        "materials": [asdict(x) for x in m.materials.materials],
        "overrides": [[a, b, v] for (a, b), v in m.materials.overrides.items()],
        "spec": to_dict(seg.spec), "seed": seg.seed, "half_length_m": seg.half_length_m,
        "nets": seg.nets, "info": seg.info,
    }
    arrays["meta"] = np.frombuffer(json.dumps(meta, default=float).encode(), dtype=np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_segment(path: Path, spec: EmbankmentSpec) -> Segment:
    """Read a segment written by `save_segment` (no contact history: a new neighbour list)."""
    with np.load(path) as z:
        data = {k: z[k] for k in z.files}
    meta = json.loads(bytes(data["meta"]).decode())
    m = Model(gravity=meta["gravity"], skin_m=meta["skin_m"], k_slots=meta["k_slots"],
              rot_mode=meta["rot_mode"])
    for mat in meta["materials"]:
        m.add_material(Material(**mat))
    for a, b, values in meta["overrides"]:
        m.materials.overrides[(a, b)] = dict(values)
    m.s = st.Spheres(*(data[f"s_{f}"] for f in st.Spheres._fields))
    m.walls = st.Walls(*(data[f"w_{f}"] for f in st.Walls._fields))
    m.bonds = st.Bonds(*(data[f"b_{f}"] for f in st.Bonds._fields))
    m.ledger[:] = data["ledger"]
    m.time_s, m.n_steps, m.n_broken = meta["time_s"], meta["n_steps"], meta["n_broken"]
    m._invalidate()
    m._mats = None
    tags = {t: data[f"tag_{t}"] for t in _TAGS}
    return Segment(m, spec, meta["seed"], meta["half_length_m"], nets=meta["nets"],
                   info=meta["info"], **tags)


def get_segment(spec: EmbankmentSpec, seed: int, fill: Fill3D, res: Resolution3D,
                half_length_m: float, reinforced: bool = True, progress=None) -> Segment:
    """The built segment: loaded if cached (info["cached"] True), else built, saved and loaded
    back from its file."""
    path = cache_dir() / f"seg3d-{segment_key(spec, seed, fill, res, half_length_m, reinforced)}.npz"
    if path.is_file():
        try:
            seg = load_segment(path, spec)
            seg.info["cached"] = True
            return seg
        except (OSError, KeyError, ValueError, TypeError):
            path.unlink(missing_ok=True)     # unreadable (an older format): rebuild
    built = build_segment(spec, seed, fill, res, half_length_m, reinforced, progress)
    save_segment(path, built)
    seg = load_segment(path, spec)
    seg.info["cached"] = False
    return seg
