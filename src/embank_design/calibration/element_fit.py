"""Fit of the fill micro-parameters on the element tests (DESIGN §4.1): a few bounded 1D searches.

Order (each search holds the others): contact friction soil_mu → friction angle phi; bond
strength scale → cohesion c; soil_mu again (c and phi interact), never below MIN_SOIL_MU.
Rolling resistance is held at the start set's: on the lift-compacted 2 × 4 m samples phi stayed
at 43–47° for soil_mu 0.5–0.7 and rolling resistance 0–0.24 (scan_mu_rolling.csv), so neither
can bring phi to 35°. First of all contact stiffness kn (E50 ∝ kn) → E50
at 50 kPa, only if outside 35–90 MPa; interface contact friction → residual apparent
fill–geogrid friction. Each evaluation averages the envelopes of SEEDS packings (one packing's
phi scatters by ~±1.5°, its c by ~±3 kPa). The values reported are the ones measured with the
final set, never interpolated.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from embank_design.calibration.element_biaxial import Biaxial, biaxial, mohr_coulomb
from embank_design.calibration.element_interface import direct_shear, shear_summary
from embank_design.embankment.materials import MaterialSet
from embank_design.embankment.resolution import Resolution

CONFINEMENTS_KPA = (20.0, 50.0, 100.0)
INTERFACE_STRESSES_KPA = (20.0, 50.0, 100.0)
SEEDS = 2                  # packings averaged per fit evaluation (the final tests use 3)
MIN_SOIL_MU = 0.4          # lowest contact friction searched: soil_mu is also the fill–facing friction,
                           # a lower one would be unphysical there (only ~0.05 gave 35° on dense samples)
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


def mean_envelope(mats: MaterialSet, res: Resolution, width_m: float, height_m: float, seeds) -> tuple[float, float]:
    """Mean (phi [deg], c [kPa]) of the envelopes of packings `seeds`."""
    env = [envelope(run_biaxials(mats, res, width_m, height_m, s, stop_after_peak=True)) for s in seeds]
    return float(np.mean([e[0] for e in env])), float(np.mean([e[1] for e in env]))


def fit_fill(mats: MaterialSet, res: Resolution, width_m: float, height_m: float, seed: int, log,
             evals: int = 3, n_seeds: int = SEEDS) -> MaterialSet:
    """The set with fitted soil_mu, bond_strength_scale (and soil_kn_N_m if E50 is out of band;
    ks/kn and soil_rolling_mu held)."""
    ks_ratio = mats.soil_ks_N_m / mats.soil_kn_N_m
    seeds = [seed + k for k in range(n_seeds)]

    def mc(m: MaterialSet) -> tuple[float, float]:
        phi, c = mean_envelope(m, res, width_m, height_m, seeds)
        log(f"  phi={phi:.2f}° c={c:.2f} kPa  (scale={m.bond_strength_scale:.3g}, mu_r={m.soil_rolling_mu:.3g}, "
            f"kn={m.soil_kn_N_m:.3g})")
        return phi, c

    def fit_phi(m: MaterialSet, x1: float, n: int) -> MaterialSet:
        log(f"contact friction for phi = {TARGET_PHI_DEG}°")
        mu = m.soil_mu
        return m.with_(soil_mu=_secant(lambda x: mc(m.with_(soil_mu=x))[0], mu, max(x1, MIN_SOIL_MU), MIN_SOIL_MU, 1.5,
                                       TARGET_PHI_DEG, n, log))

    # stiffness first, so that phi and c are fitted at the final kn (a run that halved kn after
    # them ended 5° and 7 kPa away from its fitted values)
    e50 = biaxial(mats, res, 50.0, width_m, height_m, np.random.default_rng(seed), stop_after_peak=True).E50_MPa
    if not 35.0 <= e50 <= 90.0:
        kn = float(np.clip(mats.soil_kn_N_m * TARGET_E50_MPA / e50, 1e7, 1e10))
        log(f"  E50={e50:.1f} MPa at kn={mats.soil_kn_N_m:.3g} -> kn={kn:.3g}")
        mats = mats.with_(soil_kn_N_m=kn, soil_ks_N_m=ks_ratio * kn)
    mats = fit_phi(mats, 0.6 * mats.soil_mu, evals)
    log(f"bond strength scale for c = {TARGET_C_KPA} kPa")
    s = mats.bond_strength_scale
    mats = mats.with_(bond_strength_scale=_secant(lambda x: mc(mats.with_(bond_strength_scale=x))[1], s, 1.3 * s,
                                                  0.1, 10.0, TARGET_C_KPA, max(evals - 1, 2), log))
    mats = fit_phi(mats, 0.9 * mats.soil_mu, max(evals - 1, 2))
    return mats


def fit_interface(mats: MaterialSet, res: Resolution, length_m: float, height_m: float, seed: int, log,
                  evals: int = 3) -> MaterialSet:
    """The set with soil_geogrid_mu giving the residual apparent interface friction (envelope
    slope of the residual shear stress at 20 and 100 kPa) 0.46 × 0.65."""

    def mu_app(x: float) -> float:
        m = mats.with_(soil_geogrid_mu=x)
        v = shear_summary({s: direct_shear(m, res, s, length_m, height_m, np.random.default_rng(seed))
                           for s in INTERFACE_STRESSES_KPA[::2]})["residual_friction"]
        log(f"  interface mu={x:.3g}: residual friction {v:.3f}")
        return v

    x = mats.soil_geogrid_mu
    best = _secant(mu_app, x, 1.5 * x, 0.01, 1.0, TARGET_MU_INTERFACE, evals, log)
    return mats.with_(soil_geogrid_mu=best)
