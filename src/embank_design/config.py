"""Frozen specs for everything a run is made of, each field with its unit and valid range.

A spec refuses to be built outside its range and names the field, the value and the range
(`SpecError`, a `ValueError`). Specs round-trip through plain dicts (TOML/JSON) and have a stable
hash (`spec_hash`) used as the key of caches and campaign rows.

This module is pure Python (no numpy, no numba) so that the sizing path imports it cheaply.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import Any

SHAPES = ("cubic", "spherical")
RESOLUTIONS = ("tiny", "campaign", "paper")

# How the 3D block maps onto the 2D slice (DESIGN §2): name -> (parameter name, valid range, prior).
#   B: equivalent block at real density, mass m/L per metre, L = kappa·b (Hofmann et al. 2013: 5–6).
#   C: true block section and density on a slice of width b, fill resisted out of plane by the
#      side planes; psi scales the side shear stress (prior 1).
#   D: true block section and density; the slice widens away from the impact patch at the
#      spreading angle alpha (impact/spreading.py; prior 30°, between the 2:1 load spread and
#      45°; from 5°: no spreading is the plain slice, mapping (0), ruled out). A departure from
#      DESIGN §2, which names B and C only: both missed MEANO-1 (#11).
SLICE_MODELS = {"B": ("kappa", (2.0, 20.0), 5.5), "C": ("psi", (0.3, 3.0), 1.0),
                "D": ("alpha_deg", (5.0, 60.0), 30.0)}


class SpecError(ValueError):
    """A parameter outside its valid range. The message is one line: name, value, range."""


def check_range(name: str, value: float, low: float, high: float, unit: str = "",
                low_open: bool = False, high_open: bool = False) -> float:
    """Return `value` if low <= value <= high (open ends if asked), else raise SpecError."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SpecError(f"{name}={value!r} is not a number") from None
    bad_low = v <= low if low_open else v < low
    bad_high = v >= high if high_open else v > high
    if math.isnan(v) or bad_low or bad_high:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        u = f" {unit}" if unit else ""
        raise SpecError(f"{name}={value:g}{u} is outside the valid range {lb}{low:g}, {high:g}{hb}{u}")
    return v


def check_choice(name: str, value: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise SpecError(f"{name}={value!r} is not one of {', '.join(choices)}")
    return value


@dataclass(frozen=True)
class GeometrySpec:
    """Trapezoidal cross-section of the embankment (x downhill, y up, origin at the uphill toe).

    height_m : embankment height [m], (0.5, 15]
    base_width_m : width at the base [m], (0.5, 40]
    uphill_face_deg, downhill_face_deg : face angles from the horizontal [deg], [30, 90)
    n_layers : number of compacted layers [-], 1..40
    """

    height_m: float = 4.2
    base_width_m: float = 5.0
    uphill_face_deg: float = 67.0
    downhill_face_deg: float = 67.0
    n_layers: int = 7

    def __post_init__(self) -> None:
        check_range("height_m", self.height_m, 0.5, 15.0, "m", low_open=True)
        check_range("base_width_m", self.base_width_m, 0.5, 40.0, "m", low_open=True)
        check_range("uphill_face_deg", self.uphill_face_deg, 30.0, 90.0, "deg", high_open=True)
        check_range("downhill_face_deg", self.downhill_face_deg, 30.0, 90.0, "deg", high_open=True)
        check_range("n_layers", self.n_layers, 1, 40)
        object.__setattr__(self, "n_layers", int(self.n_layers))
        if self.crest_width_m <= 0.05:
            raise SpecError(
                f"base_width_m={self.base_width_m:g} m is too narrow for height_m={self.height_m:g} m "
                f"at these face angles: crest width {self.crest_width_m:.2f} m, valid range > 0.05 m"
            )

    @classmethod
    def from_crest(cls, height_m: float, crest_width_m: float, uphill_face_deg: float = 67.0,
                   downhill_face_deg: float = 67.0, n_layers: int = 7) -> "GeometrySpec":
        check_range("crest_width_m", crest_width_m, 0.05, 30.0, "m", low_open=True)
        base = crest_width_m + height_m / math.tan(math.radians(uphill_face_deg)) \
            + height_m / math.tan(math.radians(downhill_face_deg))
        return cls(height_m, base, uphill_face_deg, downhill_face_deg, n_layers)

    @property
    def uphill_run_m(self) -> float:
        """Horizontal run of the uphill face [m]."""
        return self.height_m / math.tan(math.radians(self.uphill_face_deg))

    @property
    def downhill_run_m(self) -> float:
        return self.height_m / math.tan(math.radians(self.downhill_face_deg))

    @property
    def crest_width_m(self) -> float:
        return self.base_width_m - self.uphill_run_m - self.downhill_run_m

    @property
    def layer_thickness_m(self) -> float:
        return self.height_m / self.n_layers

    @property
    def area_m2(self) -> float:
        """Cross-section area [m²] (volume per metre run [m³/m])."""
        return 0.5 * (self.base_width_m + self.crest_width_m) * self.height_m

    def uphill_face_x(self, y_m: float) -> float:
        """x of the uphill face at height y [m]."""
        return y_m / math.tan(math.radians(self.uphill_face_deg))

    def downhill_face_x(self, y_m: float) -> float:
        return self.base_width_m - y_m / math.tan(math.radians(self.downhill_face_deg))

    def thickness_at(self, y_m: float) -> float:
        """Horizontal thickness sp [m] of the section at height y [m]."""
        check_range("height", y_m, 0.0, self.height_m, "m")
        return self.downhill_face_x(y_m) - self.uphill_face_x(y_m)

    def sp_over_h(self, impact_height_m: float) -> float:
        """sp/h: thickness at the impact height over the impact height (seed Fig. 3)."""
        check_range("impact_height_m", impact_height_m, 0.0, self.height_m, "m", low_open=True)
        return self.thickness_at(impact_height_m) / impact_height_m


@dataclass(frozen=True)
class EmbankmentSpec:
    """An embankment to build: geometry, reinforcement, resolution, material set.

    reinforced : geogrid layers present [-]
    resolution : disk-size preset name, one of RESOLUTIONS
    materials : name of a parameter set in embankment.materials (None = calibrated default)
    """

    geometry: GeometrySpec = field(default_factory=GeometrySpec)
    reinforced: bool = True
    resolution: str = "campaign"
    materials: str | None = None

    def __post_init__(self) -> None:
        check_choice("resolution", self.resolution, RESOLUTIONS)


@dataclass(frozen=True)
class BlockSpec:
    """The impacting block, mapped onto the 1 m slice with its full 3D mass (DESIGN §2).

    mass_kg : block mass [kg], [50, 1e5]
    velocity_m_s : speed at impact [m/s], (0, 80]
    shape : 'cubic' (square clump, side (m/rho)^(1/3)) or 'spherical' (disk, d = (6m/(pi rho))^(1/3))
    density_kg_m3 : block density [kg/m³], [1000, 8000]
    incidence_deg : angle of the velocity below the horizontal [deg], [-60, 60]
    spin_rad_s : initial angular velocity, positive counter-clockwise [rad/s], [-50, 50]
    """

    mass_kg: float = 5000.0
    velocity_m_s: float = 31.0
    shape: str = "cubic"
    density_kg_m3: float = 2650.0
    incidence_deg: float = 0.0
    spin_rad_s: float = 0.0

    def __post_init__(self) -> None:
        check_range("mass_kg", self.mass_kg, 50.0, 1.0e5, "kg")
        check_range("velocity_m_s", self.velocity_m_s, 0.0, 80.0, "m/s", low_open=True)
        check_choice("shape", self.shape, SHAPES)
        check_range("density_kg_m3", self.density_kg_m3, 1000.0, 8000.0, "kg/m³")
        check_range("incidence_deg", self.incidence_deg, -60.0, 60.0, "deg")
        check_range("spin_rad_s", self.spin_rad_s, -50.0, 50.0, "rad/s")

    @property
    def energy_J(self) -> float:
        return 0.5 * self.mass_kg * self.velocity_m_s**2

    @property
    def size_m(self) -> float:
        """Cube side or sphere diameter [m]."""
        if self.shape == "cubic":
            return (self.mass_kg / self.density_kg_m3) ** (1.0 / 3.0)
        return (6.0 * self.mass_kg / (math.pi * self.density_kg_m3)) ** (1.0 / 3.0)


# Longest simulated impact [s]. The section can throw the block up: at Meano (B, kappa = 20) it
# rises 1.3 m in 0.5 s, falls back at 1 s, rolls down the uphill face and comes to rest at
# 3.3-3.5 s (seeds 0 and 2); at 3 s it was still rolling, and the run counted as not stopped
# (DESIGN §6: a run that reaches its maximum time with the block moving is not settled). Runs
# end earlier at rest or on their verdict (impact/runner.py), so only slow settlers pay for it.
DEFAULT_MAX_TIME_S = 5.0


@dataclass(frozen=True)
class CaseSpec:
    """One impact case: embankment, block, impact point, seed, effects.

    impact_height_m : elevation of the block centre above the base at impact [m]
    seed : packing / jitter seed [-]
    effects : tuple of (effect name, strength) pairs (DESIGN §10); strength 0 = off
    impact_number : 1 for a fresh embankment, n for the n-th impact on the same spot
    max_time_s : longest simulated impact time [s], [0.05, 10]
    slice_model : how the 3D block maps onto the slice, a key of SLICE_MODELS (DESIGN §2)
    slice_parameter : the slice model's parameter (kappa for B [-], psi for C [-], alpha for D
        [deg]); None = the
        calibrated value shipped with the material set (the prior if none ships)
    """

    embankment: EmbankmentSpec = field(default_factory=EmbankmentSpec)
    block: BlockSpec = field(default_factory=BlockSpec)
    impact_height_m: float = 3.0
    seed: int = 0
    effects: tuple[tuple[str, float], ...] = ()
    impact_number: int = 1
    max_time_s: float = DEFAULT_MAX_TIME_S
    slice_model: str = "B"
    slice_parameter: float | None = None

    def __post_init__(self) -> None:
        check_slice(self.slice_model, self.slice_parameter)
        g = self.embankment.geometry
        check_range("impact_height_m", self.impact_height_m, 0.0, g.height_m, "m", low_open=True)
        check_range("seed", self.seed, 0, 2**31 - 1)
        check_range("impact_number", self.impact_number, 1, 10)
        check_range("max_time_s", self.max_time_s, 0.05, 10.0, "s")
        object.__setattr__(self, "effects", tuple(sorted((str(n), float(s)) for n, s in self.effects)))

    @property
    def sp_over_h(self) -> float:
        return self.embankment.geometry.sp_over_h(self.impact_height_m)


def check_slice(slice_model: str, slice_parameter: float | None) -> None:
    """Refuse an unknown slice model or a parameter outside its range (DESIGN §2)."""
    if slice_model not in SLICE_MODELS:
        raise SpecError(f"slice_model={slice_model!r} is not one of {', '.join(SLICE_MODELS)}")
    if slice_parameter is not None:
        name, (lo, hi), _ = SLICE_MODELS[slice_model]
        check_range(f"slice_parameter ({name} of slice model {slice_model})", slice_parameter, lo, hi)


def to_dict(spec: Any) -> dict:
    """Plain nested dict of a spec (JSON/TOML ready)."""
    d = dataclasses.asdict(spec)
    if isinstance(spec, CaseSpec):
        d["effects"] = [list(e) for e in spec.effects]
    return d


def case_from_dict(d: dict) -> CaseSpec:
    emb = dict(d.get("embankment", {}))
    emb["geometry"] = GeometrySpec(**emb.get("geometry", {}))
    return CaseSpec(
        embankment=EmbankmentSpec(**emb),
        block=BlockSpec(**d.get("block", {})),
        impact_height_m=d.get("impact_height_m", 3.0),
        seed=d.get("seed", 0),
        effects=tuple(tuple(e) for e in d.get("effects", ())),
        impact_number=d.get("impact_number", 1),
        max_time_s=d.get("max_time_s", DEFAULT_MAX_TIME_S),
        slice_model=d.get("slice_model", "B"),
        slice_parameter=d.get("slice_parameter"),
    )


def spec_hash(spec: Any, n: int = 16) -> str:
    """Stable short hash of a spec (canonical JSON, sorted keys, floats via repr)."""
    payload = json.dumps(to_dict(spec) if dataclasses.is_dataclass(spec) else spec,
                         sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()[:n]
