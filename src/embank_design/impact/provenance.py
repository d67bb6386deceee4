"""`model_hash`: a short stable hash of everything that makes the model, apart from the case.

Two runs of the same CaseSpec with the same model hash are the same computation. The hash covers
the material set's physical fields (not its name or source), the slice model and its effective
parameter (DESIGN §2), the values of the case's resolution preset, the solver and builder versions, and the sources
of the numba kernels. A recalibration, a new slice parameter or a kernel edit changes it, and so
makes campaign rows of the old model stale (DESIGN §7); a kernel edit checked to give bitwise the
same numbers is named by the source it reproduces (`kernel_cache.SAME_NUMBERS_AS`).
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import asdict

from embank_design import config
from embank_design.dem.kernel_cache import numbers_hash
from embank_design.dem.model import SOLVER_VERSION
from embank_design.embankment.builder import BUILDER_VERSION
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.materials import load as load_materials
from embank_design.embankment.resolution import preset

LABEL_FIELDS = ("name", "source")   # say where a material set comes from, not what it is


def effective_slice_parameter(case: config.CaseSpec, mats: MaterialSet) -> float:
    """The slice parameter a run of `case` uses: the case's own, else the set's calibrated value
    (`slice_kappa` for model B, `slice_psi` for C), else the prior of config.SLICE_MODELS [-]."""
    if case.slice_parameter is not None:
        return float(case.slice_parameter)
    name, _, prior = config.SLICE_MODELS[case.slice_model]
    calibrated = getattr(mats, f"slice_{name}", None)
    return float(prior if calibrated is None else calibrated)


def model_payload(case: config.CaseSpec, mats: MaterialSet, kernel_hash: str | None = None) -> dict:
    """What `model_hash` hashes (plain JSON-ready dict)."""
    # the slice fields of the set are hashed as the effective parameter below, not as where it
    # came from: a case naming kappa = 20 and the set calibrated at 20 are the same model
    physical = {k: v for k, v in mats.to_dict().items() if k not in LABEL_FIELDS and not k.startswith("slice_")}
    return {
        "materials": physical,
        "slice_model": case.slice_model,
        "slice_parameter": effective_slice_parameter(case, mats),
        "resolution": asdict(preset(case.embankment.resolution)),
        "solver_version": SOLVER_VERSION,
        "builder_version": BUILDER_VERSION,
        "kernels": kernel_hash or numbers_hash(),
    }


def model_hash(case: config.CaseSpec, mats: MaterialSet, n: int = 12) -> str:
    """Short stable hash (n hex digits) of the model a run of `case` with `mats` uses."""
    payload = json.dumps(model_payload(case, mats), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()[:n]


@functools.lru_cache(maxsize=32)
def _materials(name: str | None) -> MaterialSet:
    return load_materials(name)


def case_model_hash(case: config.CaseSpec) -> str:
    """`model_hash` of a case with the material set it names (as `impact.runner` loads it)."""
    return model_hash(case, _materials(case.embankment.materials))


def model_payload_3d(case: config.CaseSpec, fill, res, half_length_m: float, full: bool,
                     levers: dict | None = None) -> dict:
    """What `model_hash_3d` hashes: the 3D fill's micro-parameters, the sphere sizes, the
    segment's half length and half/full form, the segment builder and 3D solver versions and
    the 3D kernel sources (dem3d.kernel_cache)."""
    from embank_design.dem3d.kernel_cache import numbers_hash as numbers_hash_3d  # noqa: PLC0415
    from embank_design.dem3d.model import SOLVER_VERSION as SOLVER3D  # noqa: PLC0415
    from embank_design.embankment.segment3d import SEGMENT_VERSION  # noqa: PLC0415

    return {"model": "3d", "fill": asdict(fill), "resolution": asdict(res),
            "half_length_m": float(half_length_m), "full": bool(full),
            "segment_version": SEGMENT_VERSION, "solver_version": SOLVER3D,
            "kernels": numbers_hash_3d(), **({"levers": dict(sorted(levers.items()))} if levers else {})}


def model_hash_3d(case: config.CaseSpec, fill, res, half_length_m: float, full: bool = False,
                  n: int = 12, levers: dict | None = None) -> str:
    """Short stable hash of the 3D model a run of `case` uses (the 2D `model_hash`'s rule)."""
    payload = json.dumps(model_payload_3d(case, fill, res, half_length_m, full, levers), sort_keys=True,
                         separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()[:n]
