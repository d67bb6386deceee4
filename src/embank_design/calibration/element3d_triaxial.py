"""Triaxial compression of a 3D fill sample, and what is read off it (DESIGN §4a).

The top wall moves down at a constant axial strain rate; the four lateral walls are servo-driven
to hold sigma3 (element3d_sample.py). The rate keeps the inertial number
I = eps_dot·d·sqrt(rho/p) (GDR MiDi 2004; d mean diameter, rho sphere density, p = sigma3) at
`inertial_number` ≤ 1e-3: quasi-static.

Read off each test: peak deviator q = sigma1 − sigma3; volumetric strain
eps_v = eps_a + 2·eps_l (compression positive, eps_l the mean lateral strain); secant modulus
E50 = (q_peak/2)/eps_a at half the peak (Young's modulus of a triaxial test: Δσ1/Δε1 at
constant σ3). Mohr–Coulomb from the peaks of three confinements (element_biaxial.mohr_coulomb:
least squares of t = (σ1 − σ3)/2 on s = (σ1 + σ3)/2, t = s·sin phi + c·cos phi).

References
----------
GDR MiDi (2004). On dense granular flows. Eur. Phys. J. E 14, 341–365. doi:10.1140/epje/i2003-10153-0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from embank_design.calibration.element3d_sample import (CHUNK, LATERAL, SHEAR_DAMPING, TOP,
                                                        make_sample)
from embank_design.calibration.element_biaxial import mohr_coulomb  # noqa: F401  (re-exported)
from embank_design.calibration.element_curve import CompressionReadings
from embank_design.config import check_range
from embank_design.embankment.materials3d import Fill3D, Resolution3D

INERTIAL_NUMBER = 5e-4     # target inertial number of the loading [-]
MAX_AXIAL_STRAIN = 0.08
RECORD_EVERY = 4           # chunks per recorded point (their mean)
LOADING_RELAX = 0.1        # lateral servo gain while loading [-]
LOADING_INTEGRAL = 0.1     # lateral servo integral gain [-] (element3d_sample.Box.servo)


@dataclass
class Triaxial(CompressionReadings):
    sigma3_kPa: float
    curve: pd.DataFrame        # axial_strain, lateral_strain, volumetric_strain, sigma1_kPa, sigma3_kPa, q_kPa
    porosity: float
    unit_weight_kN_m3: float
    n_bonds: int
    inertial_number: float
    strain_rate_1_s: float
    info: dict = field(default_factory=dict)

    def summary(self) -> dict:
        return {"sigma3_kPa": self.sigma3_kPa, "peak_q_kPa": self.peak_q_kPa,
                "peak_sigma1_kPa": self.peak_sigma1_kPa,
                "axial_strain_at_peak": float(self.curve.axial_strain[self.curve.q_kPa.idxmax()]),
                "E50_MPa": self.E50_MPa, "porosity": self.porosity,
                "unit_weight_kN_m3": self.unit_weight_kN_m3, "n_bonds": self.n_bonds,
                "inertial_number": self.inertial_number, "strain_rate_1_s": self.strain_rate_1_s,
                "sigma3_rms_error": self.sigma3_rms_error, **self.info}


def triaxial(fill: Fill3D, res: Resolution3D, sigma3_kPa: float, width_m: float, height_m: float,
             rng: np.random.Generator, max_axial_strain: float = MAX_AXIAL_STRAIN,
             inertial_number: float = INERTIAL_NUMBER) -> Triaxial:
    """One triaxial test at confinement sigma3 [kPa] on a fresh sample."""
    check_range("sigma3_kPa", sigma3_kPa, 0.0, 2000.0, "kPa", low_open=True)
    check_range("max_axial_strain", max_axial_strain, 0.0, 0.5, low_open=True)
    check_range("inertial_number", inertial_number, 0.0, 1e-3, low_open=True)
    s3 = sigma3_kPa * 1e3
    smp = make_sample(fill, res, width_m, height_m, s3, rng)
    box, m = smp.box, smp.box.model
    m.set_phase(local_damping=SHEAR_DAMPING, dt_safety=0.25)
    d_mean = res.r_min_m + res.r_max_m
    rate = inertial_number / (d_mean * math.sqrt(fill.density_kg_m3 / s3))
    lx0, ly0, lz0 = box.size
    kn = fill.kn_N_m / 2.0
    rows, acc, n_acc, k = [], np.zeros(2), 0, 0
    broken0 = m.n_broken
    while True:
        box.set_velocity(TOP, rate * ly0)
        box.servo(LATERAL, s3, kn, 0.01 * res.r_min_m, LOADING_RELAX, LOADING_INTEGRAL)
        m.run(CHUNK, chunk=CHUNK)
        acc += (box.stress(TOP), np.mean([box.stress(w) for w in LATERAL]))
        n_acc += 1
        k += 1
        if k % RECORD_EVERY:
            continue
        s1, s3m = acc / n_acc
        acc[:] = 0.0
        n_acc = 0
        lx, ly, lz = box.size
        ea = 1.0 - ly / ly0
        el = 0.5 * ((1.0 - lx / lx0) + (1.0 - lz / lz0))
        rows.append((ea, el, ea + 2.0 * el, s1 / 1e3, s3m / 1e3, (s1 - s3m) / 1e3))
        if ea >= max_axial_strain:
            break
    box.hold()
    curve = pd.DataFrame(rows, columns=["axial_strain", "lateral_strain", "volumetric_strain",
                                        "sigma1_kPa", "sigma3_kPa", "q_kPa"])
    return Triaxial(sigma3_kPa, curve, smp.porosity, smp.unit_weight_kN_m3, smp.n_bonds,
                    inertial_number, rate,
                    {"bonds_broken": int(m.n_broken - broken0),
                     "consolidation_error": smp.consolidation_error,
                     "compaction_stress_kPa": smp.compaction_stress_Pa / 1e3,
                     "n_spheres": m.n_spheres, "steps": m.n_steps})
