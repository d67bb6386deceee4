"""The effect library (DESIGN §10): unmodelled effects as real, switchable model extensions.

Each effect has one strength parameter (0 = off), a valid strength range, a prior range from the
literature, a reference, and a physical mapping onto the DEM model. The impact runner calls the
two hooks below whenever `case.effects` is non-empty:

- `apply_to_case(case, mats) -> (case, mats)` before the build: changes of the block (its mapping
  onto the slice), the slice parameter and the fill's contact stiffness (strain_rate,
  particle_scale: built in, a new construction per stiffness and seed);
- `apply_to_model(case, mats, built)` after the preparation, before the block is placed: changes of
  the built model (the fill's impact-time bond strength, `fill_at_impact`;
  interface friction, facing bond stiffness, pre-broken bonds).

Every effect also gives its "dose" `dose(strength, x)`: the physical size of the change at the
conditions x (e.g. log of the stiffness multiplier). The surrogate (gap/surrogate.py) is linear and
quadratic in the dose, so the known physics (a strain-rate factor growing with the impact speed, the
activated length scaling with the block size) is carried into the signature, not refitted.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from embank_design.config import BlockSpec, CaseSpec, SpecError, check_range
from embank_design.embankment.materials import MaterialSet

V_REF_M_S = 1.0          # reference speed of the strain-rate law [m/s]
R_REAL_FILL_M = 0.005    # grain radius of the real fill (sandy gravel, d50 ≈ 10 mm) [m]
DAMAGE_RADIUS_BLOCKS = 1.5  # prior damage: bonds within this many block sizes of the impact point
DAMAGE_SETTLE_S = 0.05   # re-equilibration after pre-breaking bonds [s]


@dataclass(frozen=True)
class Effect:
    """One unmodelled effect.

    name : registry name (DESIGN §10)
    strength_range : valid strength [low, high] [-] (0 = off lies inside)
    prior_range : plausible strength from the literature [low, high] [-]
    unit : meaning of one unit of strength
    mapping : the physical change, one line
    reference : where the prior comes from
    """

    name: str
    strength_range: tuple[float, float]
    prior_range: tuple[float, float]
    unit: str
    mapping: str
    reference: str

    def check(self, strength: float) -> float:
        lo, hi = self.strength_range
        return check_range(f"effect {self.name} strength", strength, lo, hi)


EFFECTS: dict[str, Effect] = {e.name: e for e in (
    Effect("three_d_spreading", (-0.8, 3.0), (-0.5, 0.5), "relative change of the activated length",
           "spreading other than the calibrated slice model's (DESIGN §2, §10): under slice model B "
           "the calibrated activated length L = kappa x block size becomes L x (1 + strength), so the "
           "slice block's mass per metre m/L falls (its section shrinks at the block's density); "
           "under C and D the slice carries 1/(1 + strength) of its mass per metre (density scaled, "
           "size and speed kept)",
           "Hofmann, Vollmert & Molk (2013) Proc. 18th ICSMGE Paris: activated width 5-6 block "
           "diameters in model tests (shared/data/literature_ranges.csv), against kappa = 20 fitted "
           "on Meano (data/calibration/calibration.json); the prior of +-50 % for end effects and "
           "thickness-dependent spreading is an assumption, not a measured range"),
    Effect("strain_rate", (0.0, 2.0), (0.1, 0.5), "-",
           "fill contact stiffness kn, ks x (1 + strength*log10(1 + v/v_ref)), v = block speed, "
           "v_ref = 1 m/s",
           "Omidvar, Iskander & Bless (2012) Stress-strain behavior of sand at high strain rates, "
           "Int. J. Impact Eng. 49:192-213, doi:10.1016/j.ijimpeng.2012.03.004"),
    Effect("interface_friction", (-0.8, 1.5), (-0.23, 0.38), "relative change",
           "soil-geogrid friction mu_sg x (1 + strength), clipped to [0.05, 1.0] (default 0.46 x "
           "0.65; prior: reduction factor 0.5-0.9 instead of 0.65)",
           "seed §3.2 (0.46 x 0.65); Moraci & Recalcati (2006) Factors affecting the pullout "
           "behaviour of extruded geogrids, Geotext. Geomembr. 24:220-242, "
           "doi:10.1016/j.geotexmem.2006.03.001"),
    Effect("soil_cohesion", (-0.9, 3.0), (-0.2, 1.0), "relative change",
           "strength of the fill's cohesion bonds x (1 + strength) via bond_strength_scale (seed: "
           "c = 8-12 kPa; fines and moisture can double it)",
           "seed §2.2 (c = 8-12 kPa) and §3.2 (contact bonds for the fines)"),
    Effect("particle_scale", (-1.0, 1.0), (0.0, 0.5), "exponent",
           "fill contact stiffness x (r_model/r_real)^strength: a size-dependent contact stiffness "
           "(0 = PFC2D's size-independent kn); r_real = 5 mm",
           "Potyondy & Cundall (2004) A bonded-particle model for rock, Int. J. Rock Mech. Min. Sci. "
           "41:1329-1364, doi:10.1016/j.ijrmms.2004.09.011 (macro-properties vs resolution); "
           "Coetzee (2017) Review: calibration of the DEM, Powder Technol. 310:104-142"),
    Effect("facing_stiffness", (-0.8, 4.0), (-0.5, 1.0), "relative change",
           "normal and shear stiffness of the wire-mesh facing bonds x (1 + strength), strength "
           "unchanged (so the rupture strain changes by 1/(1 + strength))",
           "seed Table 1 (facing bonds); Thoeni et al. (2013) Discrete modelling of hexagonal wire "
           "meshes, Comput. Geotech. 49:158-169"),
    Effect("prior_damage", (0.0, 1.0), (0.0, 0.6), "fraction of bonds",
           "a fraction `strength` of the intact fill, geogrid and facing bonds within 1.5 block "
           "sizes of the impact point is broken before the impact (an earlier impact at the same "
           "spot), then the embankment is re-settled",
           "seed §2.2: the Meano embankments absorbed 2-3 impacts before collapsing"),
)}


def effect(name: str) -> Effect:
    if name not in EFFECTS:
        raise SpecError(f"effect={name!r} is not one of {', '.join(EFFECTS)}")
    return EFFECTS[name]


# ---- doses: the physical size of each change at the conditions of a case ------------------------
def rate_factor(strength: float, velocity_m_s) -> np.ndarray:
    """Stiffness multiplier 1 + strength·log10(1 + v/v_ref) [-]."""
    return 1.0 + strength * np.log10(1.0 + np.asarray(velocity_m_s, dtype=float) / V_REF_M_S)


def particle_factor(strength: float, r_model_m: float) -> float:
    """Stiffness multiplier (r_model/r_real)^strength [-]."""
    return (r_model_m / R_REAL_FILL_M) ** strength


def mean_radius_m(resolution: str) -> float:
    from embank_design.embankment.resolution import preset

    r = preset(resolution)
    return 0.5 * (r.soil_r_min_m + r.soil_r_max_m)


def dose(name: str, strength, x: dict) -> np.ndarray:
    """Dose of effect `name` at strength(s) and conditions x (arrays 'velocity_m_s',
    'block_size_m', 'resolution'): the log of the multiplier the effect puts on the model, or the
    damaged fraction. Zero when the effect is off."""
    s = np.asarray(strength, dtype=float)
    if name == "three_d_spreading":
        return np.log1p(s) + 0.0 * np.asarray(x["velocity_m_s"], float)
    if name == "strain_rate":
        return np.log(1.0 + s * np.log10(1.0 + np.asarray(x["velocity_m_s"], float) / V_REF_M_S))
    if name == "interface_friction":
        mu0 = MaterialSet().soil_geogrid_mu
        return np.log(np.clip(mu0 * (1.0 + s), 0.05, 1.0) / mu0)
    if name == "particle_scale":
        return s * np.log(mean_radius_m(x.get("resolution", "campaign")) / R_REAL_FILL_M)
    if name in ("soil_cohesion", "facing_stiffness"):
        return np.log1p(s)
    if name == "prior_damage":
        return s + 0.0 * np.asarray(x["velocity_m_s"], float)
    raise SpecError(f"effect={name!r} is not one of {', '.join(EFFECTS)}")


# ---- the two runner hooks -------------------------------------------------------------------------
@dataclass(frozen=True)
class SliceBlockSpec(BlockSpec):
    """The block as carried by the slice of slice models C and D under three_d_spreading: mass and
    density divided by 1 + strength (size and speed kept). Its density is a mapped model quantity, not rock,
    so it may be below the BlockSpec floor of 1000 kg/m³ (range [10, 8000] kg/m³, mass >= 1 kg)."""

    def __post_init__(self) -> None:
        check_range("slice mass_kg", self.mass_kg, 1.0, 1.0e5, "kg")
        check_range("velocity_m_s", self.velocity_m_s, 0.0, 80.0, "m/s", low_open=True)
        check_range("slice density_kg_m3", self.density_kg_m3, 10.0, 8000.0, "kg/m³")


def _strengths(case: CaseSpec) -> dict[str, float]:
    out = {}
    for name, s in case.effects:
        out[name] = effect(name).check(s)
    return out


def apply_to_case(case: CaseSpec, mats: MaterialSet) -> tuple[CaseSpec, MaterialSet]:
    """Block mapping and impact-time material changes of the case's effects (before the build).

    Raises SpecError for an unknown effect or a strength outside its range.
    """
    from embank_design.impact.provenance import effective_slice_parameter

    s = _strengths(case)
    blk = case.block
    spread = s.get("three_d_spreading", 0.0)
    if spread != 0.0 and case.slice_model == "B":
        # the calibrated activated length, lengthened or shortened (no range check: the effect
        # may take kappa past the calibration's [2, 20])
        mats = mats.with_(slice_kappa=effective_slice_parameter(case, mats) * (1.0 + spread))
        case = replace(case, slice_parameter=None)
    elif spread != 0.0:
        f = 1.0 + spread
        blk = SliceBlockSpec(mass_kg=blk.mass_kg / f, velocity_m_s=blk.velocity_m_s, shape=blk.shape,
                             density_kg_m3=blk.density_kg_m3 / f, incidence_deg=blk.incidence_deg,
                             spin_rad_s=blk.spin_rad_s)
        case = replace(case, block=blk)
    k = 1.0
    if s.get("strain_rate", 0.0) != 0.0:
        k *= float(rate_factor(s["strain_rate"], blk.velocity_m_s))
    if s.get("particle_scale", 0.0) != 0.0:
        k *= particle_factor(s["particle_scale"], mean_radius_m(case.embankment.resolution))
    if k != 1.0:   # built in: see fill_at_impact for why the stiffness is not changed at impact
        mats = mats.with_(soil_kn_N_m=mats.soil_kn_N_m * k, soil_ks_N_m=mats.soil_ks_N_m * k)
    return case, mats


def fill_at_impact(case: CaseSpec, mats: MaterialSet) -> MaterialSet | None:
    """The fill's impact-time bond strength under soil_cohesion: x (1 + strength) (None when off).
    Put on the prepared section by `apply_to_model`, not built in: bond strength keys the
    embankment cache, so changing it before the build cost a new construction (~100 s at campaign
    resolution) per strength and seed, and the paired design compared different packings of the
    same seed (issue 26). The contact stiffness (strain_rate, particle_scale) stays built in:
    raised at impact it multiplies the at-rest contact forces of the packing (measured, Meano
    8700 kg at 21.4 m/s, seed 0, strain_rate 1.0: the section collapsed, against no collapse
    when built at that stiffness)."""
    c = _strengths(case).get("soil_cohesion", 0.0)
    if c == 0.0:
        return None
    return mats.with_(bond_strength_scale=mats.bond_strength_scale * (1.0 + c))


def apply_to_model(case: CaseSpec, mats: MaterialSet, built) -> None:
    """Changes of the prepared model (after `impact.setup.prepare`, before the block is placed)."""
    from embank_design.embankment.builder import ROLE_FACING, ROLE_GEOGRID, ROLE_SOIL

    s = _strengths(case)
    model = built.model
    fill = fill_at_impact(case, mats)
    if fill is not None:   # the fill's bond strength at impact, as `prepare` sets it
        from embank_design.embankment.builder import settle
        from embank_design.impact.setup import PREP_SETTLE_S, set_fill_stiffness

        set_fill_stiffness(built, fill)
        model.set_phase(local_damping=0.7, dt_safety=0.25)
        settle(model, PREP_SETTLE_S, ratio=1e-3)
    if s.get("interface_friction", 0.0) != 0.0:
        mu = float(np.clip(mats.soil_geogrid_mu * (1.0 + s["interface_friction"]), 0.05, 1.0))
        model.set_pair("soil", "geogrid", mu=mu)
        model._forces_valid = False
    if s.get("facing_stiffness", 0.0) != 0.0:
        b = model.bonds
        face = built.bond_role == ROLE_FACING
        b.kn[face] *= 1.0 + s["facing_stiffness"]
        b.ks[face] *= 1.0 + s["facing_stiffness"]
        model._forces_valid = False
    if s.get("prior_damage", 0.0) > 0.0:
        _pre_break(case, model, built, s["prior_damage"], (ROLE_SOIL, ROLE_GEOGRID, ROLE_FACING))


def _pre_break(case: CaseSpec, model, built, fraction: float, roles) -> int:
    """Break `fraction` of the intact bonds of `roles` within DAMAGE_RADIUS_BLOCKS block sizes of
    the impact point on the uphill face, chosen with a generator seeded from the case; re-settle."""
    from embank_design.embankment.builder import settle

    g = case.embankment.geometry
    h = case.impact_height_m
    x0 = g.uphill_face_x(h)
    d, b = model.disks, model.bonds
    mx = 0.5 * (d.x[b.i] + d.x[b.j])
    my = 0.5 * (d.y[b.i] + d.y[b.j])
    near = np.hypot(mx - x0, my - h) < DAMAGE_RADIUS_BLOCKS * case.block.size_m
    cand = np.nonzero(near & (b.broken == 0) & np.isin(built.bond_role, roles))[0]
    rng = np.random.default_rng([case.seed, 7919])
    pick = cand[rng.random(len(cand)) < fraction]
    b.broken[pick] = 1
    model._forces_valid = False
    model.set_phase(local_damping=0.7, dt_safety=0.25)
    settle(model, DAMAGE_SETTLE_S, ratio=1e-3)
    built.info["prior_damage_broken_bonds"] = int(len(pick))
    return int(len(pick))


def describe() -> list[dict]:
    """The library as plain dicts (for JSON and the report)."""
    return [{"name": e.name, "strength_range": list(e.strength_range), "prior_range": list(e.prior_range),
             "unit": e.unit, "mapping": e.mapping, "reference": e.reference} for e in EFFECTS.values()]
