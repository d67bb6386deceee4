"""Save and load a Model's full state (npz, written atomically)."""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from embank_design.dem import state as st
from embank_design.dem.materials import Material
from embank_design.dem.model import Model

_PARTS = {"disks": st.Disks, "clumps": st.Clumps, "walls": st.Walls, "bonds": st.Bonds}


def save_model(path: str | Path, model: Model, extra: dict | None = None,
               extra_arrays: dict | None = None) -> None:
    """Write the model (and extra JSON metadata / arrays) to `path` atomically: a temporary file
    in the same folder, then os.replace, so a killed process never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for part in _PARTS:
        for name, arr in zip(getattr(model, part)._fields, getattr(model, part)):
            if part != "bonds" or name not in st.DERIVED_BOND_FIELDS:
                arrays[f"{part}.{name}"] = arr
    for k, v in (extra_arrays or {}).items():
        arrays[f"extra.{k}"] = np.asarray(v)
    meta = {
        "materials": [asdict(m) for m in model.materials.materials],
        "overrides": [[a, b, v] for (a, b), v in model.materials.overrides.items()],
        "g": model.g, "skin": model._skin, "time_s": model.time_s, "n_steps": model.n_steps,
        "extra": extra or {},
    }
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_model(path: str | Path) -> tuple[Model, dict, dict]:
    """Read a model written by `save_model`: (model, extra metadata, extra arrays)."""
    with np.load(path) as z:
        meta = json.loads(bytes(z["meta"]).decode())
        m = Model(gravity_m_s2=meta["g"], skin_m=meta["skin"])
        for mat in meta["materials"]:
            m.add_material(Material(**mat))
        for a, b, v in meta["overrides"]:
            m.materials.overrides[(a, b)] = v
        for part, cls in _PARTS.items():
            n = len(z[f"{part}.{cls._fields[0]}"])
            setattr(m, part, cls(*(np.zeros(n) if part == "bonds" and f in st.DERIVED_BOND_FIELDS
                                   else z[f"{part}.{f}"].copy() for f in cls._fields)))
        extra_arrays = {k[6:]: z[k].copy() for k in z.files if k.startswith("extra.")}
    m.time_s = meta["time_s"]
    m.n_steps = meta["n_steps"]
    m.disks.x_ref[:] = np.inf
    m._grow_neighbours()
    m._index_contact_bonds()
    return m, meta["extra"], extra_arrays
