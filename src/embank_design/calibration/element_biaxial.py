"""Plane-strain biaxial compression of a fill sample, and what is read off it.

The top wall moves down at a constant axial strain rate; the side walls are servo-driven to
hold sigma3 (element_sample.py). The rate keeps the inertial number
I = eps_dot·d·sqrt(rho/p) (GDR MiDi 2004; d mean diameter, rho grain density, p = sigma3, the
smallest mean stress of the test) at `inertial_number` ≤ 1e-3: quasi-static.

Read off each test: peak deviator q = sigma1 − sigma3, volumetric (area) strain
eps_v = eps_a + eps_l (compression positive), secant modulus E50 = (q_peak/2)/eps_a at half
the peak (plane strain, as measured: the 2D sample's Δσ1/Δε1 at constant σ3), Poisson ratio
from the initial strain ratio (plane strain: nu = r/(1 + r), r = −Δeps_l/Δeps_a).
Mohr–Coulomb from the peaks: least squares of t = (σ1 − σ3)/2 on s = (σ1 + σ3)/2,
t = s·sin phi + c·cos phi.

References
----------
GDR MiDi (2004). On dense granular flows. Eur. Phys. J. E 14, 341–365. doi:10.1140/epje/i2003-10153-0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from embank_design.calibration.element_curve import CompressionReadings
from embank_design.config import check_range
from embank_design.calibration.element_sample import (CHUNK, FINE_STEP, LEFT, RIGHT, SHEAR_DAMPING, TOP, make_sample)
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

INERTIAL_NUMBER = 5e-4     # target inertial number of the loading [-]
MAX_AXIAL_STRAIN = 0.08
RECORD_EVERY = 10          # chunks per recorded point
LOADING_RELAX = 0.15       # servo gain while loading [-]: 0.3 and above oscillate (walls lose and
                           # regain contact, and the rectified stress reads ~10–30 % high)
LOADING_INTEGRAL = 0.1     # integral gain (fraction of the proportional step accumulated per update): a
                           # dilating sample needs the side walls to move steadily, which a proportional
                           # servo only does with a standing error (it was ~15 % at 20 kPa) [-]
STOP_STRAIN = 0.03         # stop_after_peak: axial strain past the peak before stopping [-]
STOP_DROP = 0.7            # stop_after_peak: and q below this fraction of the peak [-]
SERVO_TOL = 0.05           # sigma3 held within this fraction (rms over the test) [-]


@dataclass
class Biaxial(CompressionReadings):
    sigma3_kPa: float
    curve: pd.DataFrame            # axial_strain, lateral_strain, volumetric_strain, sigma1_kPa, sigma3_kPa, q_kPa
    porosity: float
    n_bonds: int
    inertial_number: float
    strain_rate_1_s: float
    info: dict = field(default_factory=dict)

    @property
    def poisson(self) -> float:
        c = self.curve
        half = 0.5 * self.peak_q_kPa
        k = max(int(np.argmax(c.q_kPa.values >= half)), 2)
        ea, el = c.axial_strain.values[:k + 1], c.lateral_strain.values[:k + 1]
        r = -np.polyfit(ea, el, 1)[0]
        return float(r / (1.0 + r))

    def summary(self) -> dict:
        return {"sigma3_kPa": self.sigma3_kPa, "peak_q_kPa": self.peak_q_kPa,
                "peak_sigma1_kPa": self.peak_sigma1_kPa,
                "axial_strain_at_peak": float(self.curve.axial_strain[self.curve.q_kPa.idxmax()]),
                "E50_MPa": self.E50_MPa, "poisson": self.poisson, "porosity": self.porosity,
                "n_bonds": self.n_bonds, "inertial_number": self.inertial_number,
                "strain_rate_1_s": self.strain_rate_1_s, "sigma3_rms_error": self.sigma3_rms_error,
                **self.info}


def biaxial(mats: MaterialSet, res: Resolution, sigma3_kPa: float, width_m: float, height_m: float,
            rng: np.random.Generator, max_axial_strain: float = MAX_AXIAL_STRAIN,
            inertial_number: float = INERTIAL_NUMBER, stop_after_peak: bool = False) -> Biaxial:
    """One biaxial test at confinement sigma3 [kPa] on a fresh sample."""
    check_range("sigma3_kPa", sigma3_kPa, 0.0, 2000.0, "kPa", low_open=True)
    check_range("max_axial_strain", max_axial_strain, 0.0, 0.5, low_open=True)
    check_range("inertial_number", inertial_number, 0.0, 1e-3, low_open=True)
    s3 = sigma3_kPa * 1e3
    smp = make_sample(mats, res, width_m, height_m, s3, rng)
    box, m = smp.box, smp.box.model
    m.set_phase(local_damping=SHEAR_DAMPING, dt_safety=0.25)
    d_mean = res.soil_r_min_m + res.soil_r_max_m
    rate = inertial_number / (d_mean * math.sqrt(mats.soil_density_kg_m3 / s3))
    w0, h0 = box.size
    rows = []
    acc = np.zeros(2)
    n_acc = 0
    q_peak, ea_peak = 0.0, 0.0
    k = 0
    step = FINE_STEP * res.soil_r_min_m
    integral = 0.0
    while True:
        dt = m.dt
        box.move(TOP, rate * h0 * CHUNK * dt)
        s = box.run()
        acc += (s[TOP], 0.5 * (s[LEFT] + s[RIGHT]))
        n_acc += 1
        # both side walls move by the same step, from their mean stress: two independent servos
        # chase the sample sideways (one retreats, the other pushes; local damping then reads
        # the drift as stress), the mean servo leaves its translation alone
        s_side = 0.5 * (s[LEFT] + s[RIGHT])
        i_next = integral
        for side in (LEFT, RIGHT):
            i_next = box.servo(side, s3, step, s_side, LOADING_RELAX, integral, LOADING_INTEGRAL)
        integral = i_next
        k += 1
        if k % RECORD_EVERY:
            continue
        s1, s3m = acc / n_acc
        acc[:] = 0.0
        n_acc = 0
        w, h = box.size
        ea, el = 1.0 - h / h0, 1.0 - w / w0
        q = (s1 - s3m) / 1e3
        rows.append((ea, el, ea + el, s1 / 1e3, s3m / 1e3, q))
        if q > q_peak:
            q_peak, ea_peak = q, ea
        if ea >= max_axial_strain:
            break
        # stop only on clear softening: q of these samples saws by ~15–20 % (force-chain
        # collapses) while still hardening, and a stop at the first drop read phi ~10° low
        if stop_after_peak and ea > ea_peak + STOP_STRAIN and q < STOP_DROP * q_peak:
            break
    curve = pd.DataFrame(rows, columns=["axial_strain", "lateral_strain", "volumetric_strain", "sigma1_kPa",
                                        "sigma3_kPa", "q_kPa"])
    return Biaxial(sigma3_kPa, curve, smp.porosity, smp.n_bonds, inertial_number, rate,
                   {"bonds_broken": int(m.n_broken), "consolidation_error": smp.consolidation_error,
                    "n_disks": m.n_disks, "steps": m.n_steps})


def mohr_coulomb(sigma3_kPa, sigma1_kPa) -> tuple[float, float]:
    """(phi [deg], c [kPa]) of the least-squares envelope t = s·sin phi + c·cos phi of the peaks."""
    s3, s1 = np.asarray(sigma3_kPa, float), np.asarray(sigma1_kPa, float)
    s, t = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
    slope, intercept = np.polyfit(s, t, 1)
    slope = float(np.clip(slope, -0.999, 0.999))
    phi = math.asin(slope)
    return math.degrees(phi), float(intercept / math.cos(phi))
