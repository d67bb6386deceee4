"""Micro-parameters of the 3D fill and its sphere sizes (DESIGN §4a, §5a).

The defaults are the result of `embank-design calibrate fill --model 3d --resolution campaign
--width 1.5` (data/calibration/element3d/fill3d.json, 2026-12-22, packing seed 0, 1.5 × 3 × 1.5 m
samples of 1568 spheres): phi 35.7° (target 34–36), c 8.9 kPa (8–12), E50 at 50 kPa 38 MPa
(30–100), unit weight 19.7 kN/m³ (19–20.5), from the exploratory sweep's start
(bench/results/2026-12-22_element3d_sweep.jsonl) in two rounds. `calibrated` stays False: the
fill–geogrid direct shear (0.30 ± 0.03), the cohesion law's choice by the at-rest test of the
built sections, and the seed scatter are still to do (issue 24); and in these samples the
plate reached 74 kPa of its 100 kPa and sigma3 was held within 7–9 % rms while loading. The sphere density is raised above the grain
density so that the packing's porosity (0.35–0.40, higher than a graded gravel's) gives the
fill's real unit weight: rho_s = gamma/(g·(1 − n)).
"""

from __future__ import annotations

from dataclasses import dataclass

from embank_design.config import check_range

G_M_S2 = 9.81


@dataclass(frozen=True)
class Fill3D:
    """kn_N_m, kt_N_m : sphere contact stiffness [N/m] (in series per pair); mu, mu_r : friction
    and rolling resistance [-]; unit_weight_kN_m3 : target unit weight of the built fill;
    porosity : the packing's porosity the density is raised for [-]; bond_kind : fill cohesion
    law, "cohesive" (a bond with a finite failure strain, kernels/bonds.py) or "adhesion"
    (re-forming, kernels/contacts.py); bond_kn_N_m, bond_eps_n, bond_eps_t : the cohesive bond;
    coh_f_N, coh_gap_m : the adhesion."""

    kn_N_m: float = 2.93e7
    kt_N_m: float = 1.465e7
    mu: float = 0.511
    mu_r: float = 0.1
    unit_weight_kN_m3: float = 19.5
    porosity: float = 0.407
    bond_kind: str = "cohesive"
    bond_kn_N_m: float = 2.87e5
    bond_eps_n: float = 0.01
    bond_eps_t: float = 0.02
    coh_f_N: float = 0.0
    coh_gap_m: float = 0.0
    calibrated: bool = False

    def __post_init__(self) -> None:
        check_range("kn_N_m", self.kn_N_m, 0.0, 1e12, "N/m", low_open=True)
        check_range("kt_N_m", self.kt_N_m, 0.0, 1e12, "N/m", low_open=True)
        check_range("mu", self.mu, 0.0, 10.0)
        check_range("mu_r", self.mu_r, 0.0, 1.0)
        check_range("unit_weight_kN_m3", self.unit_weight_kN_m3, 10.0, 30.0, "kN/m³")
        check_range("porosity", self.porosity, 0.2, 0.5)
        if self.bond_kind not in ("cohesive", "adhesion"):
            raise ValueError(f"bond_kind={self.bond_kind!r}: valid 'cohesive', 'adhesion'")
        check_range("bond_kn_N_m", self.bond_kn_N_m, 0.0, 1e12, "N/m")
        check_range("bond_eps_n", self.bond_eps_n, 0.01, 1.0)
        check_range("bond_eps_t", self.bond_eps_t, 0.01, 1.0)

    @property
    def density_kg_m3(self) -> float:
        """Sphere density giving the unit weight at the porosity [kg/m³]."""
        return self.unit_weight_kN_m3 * 1e3 / (G_M_S2 * (1.0 - self.porosity))


@dataclass(frozen=True)
class Resolution3D:
    """r_min_m, r_max_m : fill sphere radius range [m]."""

    name: str
    r_min_m: float
    r_max_m: float


# campaign: DESIGN §5a's 0.05–0.1 m; fine: half of it, for the convergence study; tiny: tests
PRESETS_3D = {
    "campaign": Resolution3D("campaign", 0.05, 0.10),
    "fine": Resolution3D("fine", 0.025, 0.05),
    "tiny": Resolution3D("tiny", 0.05, 0.08),
}


def preset3d(name: str) -> Resolution3D:
    if name not in PRESETS_3D:
        raise ValueError(f"resolution={name!r}: valid {sorted(PRESETS_3D)}")
    return PRESETS_3D[name]
