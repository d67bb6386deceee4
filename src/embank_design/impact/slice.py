"""How the 3D block maps onto the 2D slice (DESIGN §2), and the slice's side shear (model C).

Three models keep the block denser than the fill (the density-divided mapping is ruled out by
measurement: a block lighter than the fill glances off the face):

B, equivalent block
    The slice carries the block over an activated length L = kappa·b (b the nominal block size;
    model tests put L at 5–6 block sizes, Hofmann, Vollmert & Molk 2013). Per metre of slice the
    block has mass m/L at its real density: a square of side b' = sqrt(m/(L·rho_b)) (cubic) or a
    disk of diameter D' with pi·D'²/4 = m/(L·rho_b) (spherical). Slice width = L.
C, side-shear slice
    The block's true section at its real density on a slice of width w; the fill beside the
    slice resists every fill disk out of plane (kernels/side_shear.py) with
    tau = psi·min(G·u/l, c + K0·sigma_v·tan phi) on both side planes, l = b/2, G, c, phi from the
    element tests. Cube: section b × b, w = b. Sphere: the disk of diameter D, and w = 2D/3 so
    that the slice's mass times its width is the block's mass (rho·pi·D²/4 · 2D/3 = m).
D, spreading slice
    The block as in C; no side shear, but the slice widens away from the impact patch at the
    spreading angle alpha: mass, stiffness and strength of the fill grow with the width
    (impact/spreading.py). A departure from DESIGN §2, which names B and C only: both missed
    the MEANO-1 target (#11), the diagnosis found the load does not spread in either.

Totals of the nominal block (energy, force) = per metre × slice width.

References
----------
Hofmann, R., Vollmert, L., Mölk, M. (2013). Rockfall-protection embankments: design concept
and construction details. Geotechnik 36(1), 21–31.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from embank_design.config import BlockSpec, CaseSpec
from embank_design.dem import state as st
from embank_design.embankment.materials import MaterialSet
from embank_design.impact.provenance import effective_slice_parameter


@dataclass(frozen=True)
class SliceBlock:
    """The block as the 2D slice carries it.

    mass_per_m_kg : mass per metre of slice [kg/m]; size_m : cube side or disk diameter in the
    slice [m]; width_m : slice width that turns per-metre results into totals [m];
    density_kg_m3 : its density [kg/m³] (the block's real density in both models)."""

    shape: str
    mass_per_m_kg: float
    size_m: float
    velocity_m_s: float
    incidence_deg: float
    spin_rad_s: float
    density_kg_m3: float
    width_m: float
    slice_model: str
    slice_parameter: float

    @property
    def energy_J(self) -> float:
        """Kinetic energy per metre of slice [J/m]."""
        return 0.5 * self.mass_per_m_kg * self.velocity_m_s**2


def slice_block(case: CaseSpec, mats: MaterialSet, block: BlockSpec | None = None) -> SliceBlock:
    """Map the case's nominal block (or `block`) onto the slice of the case's slice model."""
    blk = block or case.block
    p = effective_slice_parameter(case, mats)
    m, rho, b = blk.mass_kg, blk.density_kg_m3, blk.size_m
    if case.slice_model == "B":
        width = p * b
        area = m / (width * rho)
        size = math.sqrt(area) if blk.shape == "cubic" else math.sqrt(4.0 * area / math.pi)
    else:
        width = b if blk.shape == "cubic" else 2.0 * b / 3.0
        size = b
    return SliceBlock(blk.shape, m / width, size, blk.velocity_m_s, blk.incidence_deg, blk.spin_rad_s, rho,
                      width, case.slice_model, p)


def side_shear_arrays(model, case: CaseSpec, mats: MaterialSet, width_m: float, psi: float,
                      surface_y) -> tuple[np.ndarray, np.ndarray]:
    """Per-disk side stiffness k [N/m per m] and cap F_max [N/m] of slice model C.

    sigma_v is the overburden of each fill disk, unit weight × depth below the fill surface
    above it (`surface_y(x)`); K0 = 1 − sin phi (Jaky). Only fill disks are resisted."""
    d = model.disks
    soil = d.group == st.GROUP_SOIL
    area = np.pi * d.r**2
    l_m = 0.5 * width_m
    depth = np.maximum(surface_y(d.x) - d.y, 0.0)
    gamma = mats.soil_unit_weight_N_m3
    phi = math.radians(mats.fill_phi_deg)
    k0 = 1.0 - math.sin(phi)
    tau_max = mats.fill_cohesion_Pa + k0 * gamma * depth * math.tan(phi)
    k = np.where(soil, psi * 2.0 * mats.fill_shear_modulus_Pa * area / (l_m * width_m), 0.0)
    fmax = np.where(soil, psi * 2.0 * tau_max * area / width_m, 0.0)
    return k, fmax
