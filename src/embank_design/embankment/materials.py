"""Named material parameter sets of the embankment, each with its source.

The starting set is the seed's Table 1 (Oggeri, Vinai, Ronco 2021) where its values are usable,
with the departures noted field by field. DESIGN §4: the soil contact stiffness of Table 1
(0.8e5 N/m) cannot be a per-contact value for this problem, so it is calibrated
(`embank-design calibrate`); the calibrated set in data/calibration/ becomes the default.

Units: stiffnesses per metre of out-of-plane thickness (2D plane strain, PFC2D convention).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, replace
from importlib import resources
from pathlib import Path

from embank_design.config import SLICE_MODELS


@dataclass(frozen=True)
class MaterialSet:
    """All material parameters of an embankment model.

    soil_density_kg_m3 : fill density, seed Table 1 (unit weight 19–20.5 kN/m³ on site) [kg/m³]
    soil_kn_N_m, soil_ks_N_m : per-disk contact stiffness of the fill [N/m per m] (calibrated)
    soil_mu : fill friction coefficient, tan 35° (seed §2.2: phi = 34–36°) [-]
    soil_rolling_mu : rolling resistance of the fill disks, standing for the interlocking of
        angular grains that round disks lack (Iwashita & Oda 1998; 2D calibrations put it at
        0.1–0.4 for phi ≈ 35°) [-]
    soil_cohesion_Pa : cohesion of the fill carried by contact bonds between fill disks, bond
        strength = c·(ri + rj) per metre (seed §2.2: c = 8–12 kPa; seed §3.2 uses contact bonds
        among soil particles for the fines) [Pa]
    bond_strength_scale : calibration multiplier on the fill's bond strengths [-]
    beta_n : viscous contact damping ratio during the impact [-]
    geogrid_density_kg_m3 : chain disk density [kg/m³]: 2000, not Table 1's 1000, so that the
        light chain does not set the time step; the chain is negligible mass either way (the real
        sheet is 350 g/m², seed §2.2; a 0.04 m disk chain at 1000 kg/m³ is already ~90× that)
    geogrid_radius_m : chain disk radius, seed Table 1 (0.04 m diameter) [m]
    geogrid_strength_N_m : tensile strength of the real geogrid, seed §2.2 (50 kN/m) [N/m]
    geogrid_rupture_strain : strain at rupture of an extruded HDPE geogrid (~11 %); sets the chain
        stiffness J = strength/strain (Table 1's 0.3e6 N/m would put rupture at ~400 % strain) [-]
    geogrid_shear_strength_N_m : seed Table 1 shear bond strength (7.5e3) [N/m]
    soil_geogrid_mu : soil–geogrid interface friction 0.46 × reduction factor 0.65 (seed §3.2) [-]
    facing_density_kg_m3, facing_radius_m : wire mesh, seed Table 1 [kg/m³], [m]
    facing_strength_N_m, facing_shear_strength_N_m : seed Table 1 bond strengths [N/m]
    facing_rupture_strain : strain at rupture of the steel wire mesh (~5 %) [-]
    block_kn_N_m : block contact stiffness (concrete, 10× the fill so the fill governs) [N/m]
    block_mu : block–fill friction [-]
    wall_kn_N_m : base (foundation) stiffness [N/m]
    soil_unit_weight_N_m3 : bulk unit weight of the compacted fill measured in the element tests,
        the overburden of the side shear (slice model C) [N/m³]
    fill_phi_deg, fill_cohesion_Pa, fill_shear_modulus_Pa : macroscopic friction angle [deg],
        cohesion [Pa] and shear modulus at 50 kPa [Pa] of the fill, measured by the element tests
        (calibration/element.py), used by the side shear of slice model C (DESIGN §2)
    slice_kappa : calibrated activated length of slice model B, in block sizes [-] (None: prior)
    slice_psi : calibrated side-shear strength factor of slice model C [-] (None: prior)
    slice_alpha_deg : calibrated spreading angle of slice model D [deg] (None: prior)
    source : where the set comes from
    """

    name: str = "seed-table1"
    soil_density_kg_m3: float = 2000.0
    soil_kn_N_m: float = 5.0e7
    soil_ks_N_m: float = 5.0e7
    soil_mu: float = math.tan(math.radians(35.0))
    soil_rolling_mu: float = 0.3
    soil_cohesion_Pa: float = 10.0e3
    bond_strength_scale: float = 1.0
    beta_n: float = 0.2
    geogrid_density_kg_m3: float = 2000.0
    geogrid_radius_m: float = 0.02
    geogrid_strength_N_m: float = 50.0e3
    geogrid_rupture_strain: float = 0.11
    geogrid_shear_strength_N_m: float = 7.5e3
    soil_geogrid_mu: float = 0.46 * 0.65
    facing_density_kg_m3: float = 3000.0
    facing_radius_m: float = 0.02
    facing_strength_N_m: float = 45.0e3
    facing_shear_strength_N_m: float = 36.0e3
    facing_rupture_strain: float = 0.05
    block_kn_N_m: float = 5.0e8
    block_mu: float = 0.5
    wall_kn_N_m: float = 5.0e8
    soil_unit_weight_N_m3: float = 19.5e3
    fill_phi_deg: float = 35.0
    fill_cohesion_Pa: float = 10.0e3
    fill_shear_modulus_Pa: float = 20.0e6
    slice_kappa: float | None = None
    slice_psi: float | None = None
    slice_alpha_deg: float | None = None
    source: str = ("Oggeri, Vinai, Ronco (2021) GEAM 163-164, Table 1 and §2.2, §3.2; soil stiffness "
                   "uncalibrated (DESIGN §4)")

    def with_(self, **changes) -> "MaterialSet":
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)


SEED_TABLE1 = MaterialSet()


def _basis_file(name: str) -> Path | None:
    p = resources.files("embank_design") / "basis" / name
    return Path(str(p)) if p.is_file() else None


def calibration_file() -> Path | None:
    """The structure calibration shipped with the package (written by `embank-design calibrate`)."""
    return _basis_file("calibration.json")


def fill_file() -> Path | None:
    """The element-test fill calibration shipped with the package (`embank-design calibrate fill`)."""
    return _basis_file("fill.json")


# macro values of fill.json that the set carries
_MACRO_FIELDS = {"phi_deg": ("fill_phi_deg", 1.0), "c_kPa": ("fill_cohesion_Pa", 1e3),
                 "G_MPa": ("fill_shear_modulus_Pa", 1e6), "unit_weight_kN_m3": ("soil_unit_weight_N_m3", 1e3)}


def _fill_changes(data: dict) -> dict:
    known = set(MaterialSet.__dataclass_fields__)
    out = {k: v for k, v in data.get("materials", {}).items() if k in known}
    for key, (field_name, scale) in _MACRO_FIELDS.items():
        v = data.get("macro", {}).get(key)
        if isinstance(v, (int, float)):
            out[field_name] = float(v) * scale
    return out


def fit_is_used(fit: dict) -> bool:
    """A slice model's calibration is used when it reached its target or its best fit holds the
    block on every seed (`usable`)."""
    return bool(fit.get("reached") or fit.get("usable"))


def structure_changes(calibration: dict) -> dict:
    """Slice parameters a calibration record sets: those of slice models that reached the target
    or whose best fit holds the block on every seed (`usable`; its errors are in its status). A
    calibration whose section fails is recorded, never used."""
    changes = {}
    for name, fit in calibration.get("slice_models", {}).items():
        if fit_is_used(fit) and name in SLICE_MODELS:
            changes[f"slice_{SLICE_MODELS[name][0]}"] = float(fit["parameter"])
    return changes


def default_set() -> tuple[MaterialSet, dict]:
    """The default set and its status: seed Table 1, with the element-calibrated fill if
    fill.json ships, with the calibrated slice parameters if calibration.json ships (only the
    slice models whose calibration reached its target)."""
    mats = SEED_TABLE1
    status = {"fill": "not calibrated (seed Table 1 values)", "structure": "not calibrated (slice priors)",
              "default_slice_model": "B"}
    f = fill_file()
    if f is not None:
        data = json.loads(f.read_text())
        mats = mats.with_(**_fill_changes(data))
        status["fill"] = data.get("status", "element-calibrated")
        mats = mats.with_(name="element-calibrated", source=f"fill from element tests ({data.get('date', '?')}); "
                          + SEED_TABLE1.source)
    c = calibration_file()
    if c is not None:
        data = json.loads(c.read_text())
        mats = mats.with_(**structure_changes(data), name="calibrated")
        status["structure"] = data.get("status", "?")
        status["default_slice_model"] = data.get("default_slice_model", "B")
    return mats, status


def load(name: str | None = None) -> MaterialSet:
    """The named set: None, 'default' or 'calibrated' → `default_set()`; 'seed-table1'."""
    if name in (None, "default", "calibrated"):
        return default_set()[0]
    if name == SEED_TABLE1.name:
        return SEED_TABLE1
    raise KeyError(f"materials={name!r} is not a known set; valid: default, calibrated, {SEED_TABLE1.name}")
