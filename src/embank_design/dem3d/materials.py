"""Named contact materials of the 3D solver and the pair tables the kernels read.

As in 2D (dem/materials.py): the pair stiffness is the two spheres' in series (PFC convention,
k = k1·k2/(k1 + k2)), friction and rolling resistance the smaller of the two, damping the larger,
adhesion the smaller; any pair can be overridden (the fill–geogrid interface friction
0.46 × 0.65 of the seed; the benchmark's pair values, set directly as LAMMPS does). The
registry is the 2D solver's (dem.materials.MaterialTable), given the 3D tables.
"""

from __future__ import annotations

from dataclasses import dataclass

from embank_design.config import check_range
from embank_design.dem.materials import MaterialTable
from embank_design.dem3d.state import Materials

_SERIES = ("kn", "kt")
_SMALLER = ("mu", "mu_r", "coh_f", "coh_gap")


@dataclass(frozen=True)
class Material:
    """Contact properties of one kind of sphere, body or wall.

    kn_N_m, kt_N_m : normal and tangential stiffness of the sphere [N/m], > 0
    mu : friction coefficient [-], [0, 10]
    beta_n, beta_t : viscous damping ratios (fraction of critical) [-], [0, 1)
    gamma_n, gamma_t : damping rates, force = m_eff·gamma·v (LAMMPS form) [1/s], >= 0
    mu_r : rolling resistance coefficient (kernels/rolling.py) [-], [0, 1]
    beta_r : rolling damping ratio [-], [0, 1)
    coh_f_N : re-forming adhesion, pull-off force of a pair [N], >= 0 (kernels/contacts.py)
    coh_gap_m : re-forming adhesion, range beyond touching [m], >= 0 (> 0 when coh_f_N > 0)
    """

    name: str
    kn_N_m: float
    kt_N_m: float
    mu: float = 0.5
    beta_n: float = 0.0
    beta_t: float = 0.0
    gamma_n: float = 0.0
    gamma_t: float = 0.0
    mu_r: float = 0.0
    beta_r: float = 0.0
    coh_f_N: float = 0.0
    coh_gap_m: float = 0.0

    def __post_init__(self) -> None:
        check_range(f"{self.name}.kn_N_m", self.kn_N_m, 0.0, 1e14, "N/m", low_open=True)
        check_range(f"{self.name}.kt_N_m", self.kt_N_m, 0.0, 1e14, "N/m", low_open=True)
        check_range(f"{self.name}.mu", self.mu, 0.0, 10.0)
        check_range(f"{self.name}.beta_n", self.beta_n, 0.0, 1.0, high_open=True)
        check_range(f"{self.name}.beta_t", self.beta_t, 0.0, 1.0, high_open=True)
        check_range(f"{self.name}.gamma_n", self.gamma_n, 0.0, 1e9, "1/s")
        check_range(f"{self.name}.gamma_t", self.gamma_t, 0.0, 1e9, "1/s")
        check_range(f"{self.name}.mu_r", self.mu_r, 0.0, 1.0)
        check_range(f"{self.name}.beta_r", self.beta_r, 0.0, 1.0, high_open=True)
        check_range(f"{self.name}.coh_f_N", self.coh_f_N, 0.0, 1e9, "N")
        check_range(f"{self.name}.coh_gap_m", self.coh_gap_m, 0.0, 1.0, "m")
        if self.coh_f_N > 0.0 and self.coh_gap_m <= 0.0:
            raise ValueError(f"{self.name}.coh_gap_m={self.coh_gap_m}: must be > 0 m when "
                             f"coh_f_N > 0 (the adhesion acts within this gap)")

    def pair_values(self) -> dict[str, float]:
        return {"kn": self.kn_N_m, "kt": self.kt_N_m, "mu": self.mu, "beta_n": self.beta_n,
                "beta_t": self.beta_t, "gamma_n": self.gamma_n, "gamma_t": self.gamma_t,
                "mu_r": self.mu_r, "beta_r": self.beta_r, "coh_f": self.coh_f_N,
                "coh_gap": self.coh_gap_m}


def material_table() -> MaterialTable:
    """The 2D solver's registry (dimension-free) with the 3D pair tables and their rules."""
    return MaterialTable(Materials, series=_SERIES, smaller=_SMALLER)
