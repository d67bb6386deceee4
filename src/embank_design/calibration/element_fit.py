"""Fit of the fill micro-parameters on the element tests (DESIGN §4.1): a few bounded 1D searches.

Order (each search holds the others): bond strength scale → cohesion c; rolling resistance →
friction angle phi; contact stiffness kn (E50 ∝ kn) → E50 at 50 kPa; interface contact friction →
apparent fill–geogrid friction. Two rounds of the first three, as c and phi interact. The values
reported are the ones measured with the final set, never interpolated.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from embank_design.calibration.element_biaxial import Biaxial, biaxial, mohr_coulomb
from embank_design.calibration.element_interface import apparent_friction, direct_shear
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

CONFINEMENTS_KPA = (20.0, 50.0, 100.0)
INTERFACE_STRESSES_KPA = (20.0, 50.0, 100.0)
TARGET_PHI_DEG, TARGET_C_KPA, TARGET_E50_MPA, TARGET_MU_INTERFACE = 35.0, 10.0, 50.0, 0.46 * 0.65


def run_biaxials(mats: MaterialSet, res: Resolution, width_m: float, height_m: float, seed: int,
                 confinements=CONFINEMENTS_KPA, stop_after_peak: bool = False) -> list[Biaxial]:
    return [biaxial(mats, res, s3, width_m, height_m, np.random.default_rng(seed), stop_after_peak=stop_after_peak)
            for s3 in confinements]


def envelope(tests: list[Biaxial]) -> tuple[float, float]:
    return mohr_coulomb([t.sigma3_kPa for t in tests], [t.peak_sigma1_kPa for t in tests])


def _secant(f: Callable[[float], float], x0: float, x1: float, lo: float, hi: float, target: float,
            n: int, log) -> float:
    """Bounded secant search of f(x) = target from x0, x1 (n evaluations at most)."""
    f0 = f(x0) - target
    best = (abs(f0), x0)
    for _ in range(n - 1):
        f1 = f(x1) - target
        best = min(best, (abs(f1), x1))
        if f1 == f0:
            break
        x2 = float(np.clip(x1 - f1 * (x1 - x0) / (f1 - f0), lo, hi))
        x0, f0, x1 = x1, f1, x2
        log(f"    x={x1:.4g}")
    return best[1]


def fit_fill(mats: MaterialSet, res: Resolution, width_m: float, height_m: float, seed: int, log,
             rounds: int = 2, evals: int = 3) -> MaterialSet:
    """The set with fitted bond_strength_scale, soil_rolling_mu, soil_kn_N_m (ks/kn held)."""
    ks_ratio = mats.soil_ks_N_m / mats.soil_kn_N_m

    def mc(m: MaterialSet) -> tuple[float, float]:
        phi, c = envelope(run_biaxials(m, res, width_m, height_m, seed, stop_after_peak=True))
        log(f"  phi={phi:.2f}° c={c:.2f} kPa  (scale={m.bond_strength_scale:.3g}, mu_r={m.soil_rolling_mu:.3g}, "
            f"kn={m.soil_kn_N_m:.3g})")
        return phi, c

    for rnd in range(rounds):
        log(f"round {rnd + 1}: bond strength scale for c = {TARGET_C_KPA} kPa")
        s = mats.bond_strength_scale
        best = _secant(lambda x: mc(mats.with_(bond_strength_scale=x))[1], s, 1.5 * s, 0.1, 10.0,
                       TARGET_C_KPA, evals, log)
        mats = mats.with_(bond_strength_scale=best)
        log(f"round {rnd + 1}: rolling resistance for phi = {TARGET_PHI_DEG}°")
        r = mats.soil_rolling_mu
        best = _secant(lambda x: mc(mats.with_(soil_rolling_mu=x))[0], r, max(0.8 * r, 0.02), 0.0, 1.0,
                       TARGET_PHI_DEG, evals, log)
        mats = mats.with_(soil_rolling_mu=best)
    log(f"contact stiffness for E50(50 kPa) = {TARGET_E50_MPA} MPa")
    for _ in range(2):
        e50 = biaxial(mats, res, 50.0, width_m, height_m, np.random.default_rng(seed), stop_after_peak=True).E50_MPa
        kn = float(np.clip(mats.soil_kn_N_m * TARGET_E50_MPA / e50, 1e7, 1e10))
        log(f"  E50={e50:.1f} MPa at kn={mats.soil_kn_N_m:.3g} -> kn={kn:.3g}")
        mats = mats.with_(soil_kn_N_m=kn, soil_ks_N_m=ks_ratio * kn)
    return mats


def fit_interface(mats: MaterialSet, res: Resolution, length_m: float, height_m: float, seed: int, log,
                  evals: int = 3) -> MaterialSet:
    """The set with soil_geogrid_mu giving the apparent interface friction 0.46 × 0.65."""

    def mu_app(x: float) -> float:
        m = mats.with_(soil_geogrid_mu=x)
        v = float(np.mean([apparent_friction(direct_shear(m, res, s, length_m, height_m,
                                                           np.random.default_rng(seed)))
                           for s in INTERFACE_STRESSES_KPA[::2]]))
        log(f"  interface mu={x:.3g}: apparent {v:.3f}")
        return v

    x = mats.soil_geogrid_mu
    best = _secant(mu_app, x, 0.6 * x, 0.01, 1.0, TARGET_MU_INTERFACE, evals, log)
    return mats.with_(soil_geogrid_mu=best)
