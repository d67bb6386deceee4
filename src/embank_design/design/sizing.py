"""Preliminary sizing from the design basis (DESIGN §8, issue 6): smallest passing section.

Pure Python on purpose (config, json, math only): `embank-design size` answers in well under
a second. The pooled laws of laws.json are evaluated at the design block for every candidate
geometry (height on whole layers, crest width, face angle); the smallest cross-section that
passes every check of `checks.py` is recommended, with alternatives. Sections thinner (in sp/h)
than the thinnest simulated one are only recommended when no thicker section passes, and any
input or section outside the basis is flagged as extrapolation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from embank_design.config import GeometrySpec, SpecError, check_choice, check_range
from embank_design.design import checks as ck
from embank_design.design.basis import BasisInsufficient
from embank_design.design.blocks import SHAPES, DesignBlock, design_blocks
from embank_design.design.factors import PartialFactors
from embank_design.design.independent import braking_estimate, kar_penetration_m
from embank_design.design.pooled import predict, variables
from embank_design.design.table import family_key

DEFAULT_IMPACT_HEIGHT_M = 2.0   # passing height when no trajectory study: Japanese handbook value
LAYER_THICKNESS_M = 0.6         # compacted layer thickness of the seed's embankment [m]
MAX_HEIGHT_M = 15.0             # tallest buildable section (config.GeometrySpec range) [m]
MIN_FREEBOARD_M = 0.5           # UNI 11211-4 f_min >= 0.5 m [m]
CREST_RANGE_M = (0.5, 12.0, 0.1)  # crest-width search: from, to, step [m]
ENERGY_RANGE_KJ = (0.0, 1.0e5)    # (open, closed] accepted design energies [kJ]
# Narrowest crest that can be built: the lifts are compacted inside the formwork with a plate
# or a small roller, which needs about a metre between the facings; narrower crests are flagged.
MIN_BUILDABLE_CREST_M = 1.0


@dataclass(frozen=True)
class SizingInput:
    """What the designer gives. Energies in J (SI inside); None = use the stated default.

    energy_J : characteristic block energy E_k [J], (0, 1e8]
    mass_kg, velocity_m_s : block mass [kg] / speed [m/s]; any one, both (consistent with the
        energy) or none (→ every block of the design basis at this energy: the envelope)
    shape : 'cubic' | 'spherical' | None (every shape the basis can size); reinforced : geogrid-reinforced section
    impact_height_m : passing height of the block above the base [m] (default 2.0 m)
    freeboard_m : height above the impact point [m] (default max(0.5 m, block radius))
    face_angle_deg : both face angles [deg] (default: the campaign's face angles)
    section : an existing or proposed section to check at the design block (no search)
    """

    energy_J: float
    mass_kg: float | None = None
    velocity_m_s: float | None = None
    shape: str | None = None
    reinforced: bool = True
    impact_height_m: float | None = None
    freeboard_m: float | None = None
    face_angle_deg: float | None = None
    factors: PartialFactors = field(default_factory=PartialFactors)
    penetration_fraction: float = ck.PENETRATION_FRACTION
    limit_downhill_sls_m: float = ck.LIMIT_DOWNHILL_SLS_M
    limit_downhill_uls_m: float = ck.LIMIT_DOWNHILL_ULS_M
    block_density_kg_m3: float = 2650.0
    section: GeometrySpec | None = None   # check this section instead of searching for one

    def __post_init__(self) -> None:
        check_range("energy_kJ", self.energy_J * 1e-3, *ENERGY_RANGE_KJ, "kJ", low_open=True)
        if self.shape is not None:
            check_choice("shape", self.shape, SHAPES)
        if self.mass_kg is not None:
            check_range("mass_kg", self.mass_kg, 50.0, 1.0e5, "kg")
        if self.velocity_m_s is not None:
            check_range("velocity_m_s", self.velocity_m_s, 0.0, 80.0, "m/s", low_open=True)
        if self.impact_height_m is not None:
            check_range("impact_height_m", self.impact_height_m, 0.0, MAX_HEIGHT_M - MIN_FREEBOARD_M,
                        "m", low_open=True)
        if self.freeboard_m is not None:
            check_range("freeboard_m", self.freeboard_m, 0.0, 5.0, "m")
        if self.face_angle_deg is not None:
            check_range("face_angle_deg", self.face_angle_deg, 30.0, 90.0, "deg", high_open=True)
        check_range("penetration_fraction", self.penetration_fraction, 0.05, 1.0, low_open=False)
        check_range("limit_downhill_m", self.limit_downhill_sls_m, 0.0, 5.0, "m", low_open=True)
        check_range("limit_ultimate_m", self.limit_downhill_uls_m, self.limit_downhill_sls_m, 10.0, "m")


def _family(laws: dict, shape: str, reinforced: bool) -> tuple[str, dict, dict]:
    fam = family_key({"shape": shape, "reinforced": reinforced})
    brackets = [b for b in laws.get("critical", {}).get("brackets", []) if family_key(b) == fam]
    pooled = laws.get("pooled", {})
    entry = pooled.get(fam)
    if not entry or not all(entry["models"].get(k) for k in ("uphill_penetration_m", "downhill_displacement_m")):
        have = ", ".join(k for k, v in pooled.items() if v and all(v["models"].values())) or "none"
        if have == "none":
            raise BasisInsufficient(_no_holding_runs(brackets, fam))
        if brackets:   # the campaign ran this family, and no run of it held: say so, not "not in the basis"
            lowest = min((b["hi_kJ"] for b in brackets if b.get("hi_kJ")), default=None)
            raise BasisInsufficient(
                f"no {fam} section can be sized: every {fam} run of the design basis reached the limit "
                f"state ({len(brackets)} group(s){f', down to {lowest:g} kJ' if lowest else ''}), so no "
                f"displacement law could be fitted (available: {have})" +
                ("; the model's unreinforced section slumps under its own weight once its formwork is "
                 "released (README, status)" if fam.endswith("/unreinforced") else ""))
        raise SpecError(f"shape={shape!r} ({fam}) is not in the design basis (available: {have})")
    crit = dict(laws.get("critical", {}).get("models", {}).get(fam, {}))
    crit["brackets"] = brackets
    return fam, entry, crit


def _no_holding_runs(worst: list[dict], fam: str) -> str:
    """Why a basis without any displacement law cannot size anything, with the critical energies
    of the family's brackets `worst`."""
    hi = max((b["hi_kJ"] for b in worst if b.get("hi_kJ")), default=None)
    held = [b["lo_kJ"] for b in worst if b.get("lo_kJ")]
    crit = (f"; the highest energy any {fam} section held is {max(held):g} kJ" if held else "")
    return (f"the design basis cannot size a section: the campaign has too few runs in which the embankment "
            f"held (no displacement law could be fitted for {fam}{crit}"
            f"{f', every run at or above {hi:g} kJ in some group reached the limit state' if hi else ''}). "
            f"The DEM model is not calibrated (data/calibration/calibration.json: status); see the closing "
            f"notes of the calibration issue")


def layered_section(height_m: float, base_width_m: float, uphill_face_deg: float,
                    downhill_face_deg: float) -> GeometrySpec:
    """A section of the given size built in LAYER_THICKNESS_M layers (at least one)."""
    return GeometrySpec(height_m, base_width_m, uphill_face_deg, downhill_face_deg,
                        n_layers=max(1, round(height_m / LAYER_THICKNESS_M)))


SAME_GROUP_SP_H = 0.02   # sp/h within this of a campaign group counts as that group's section [-]
SAME_GROUP_MASS = 0.02   # ... and a mass within this fraction as that group's block [-]


def _critical_energy(crit: dict, fam_entry: dict, mass_kg: float, sp_h: float) -> tuple[float, float, str]:
    """(central, lower 95%) critical energy [kJ] and how it was obtained."""
    model = crit.get("model") if crit else None
    if model:
        p = predict(model, variables(None, mass_kg, sp_h))
        e, lo, how = math.exp(p.mean), math.exp(p.lower), "pooled model of bracketed groups"
        own = [b for b in crit.get("brackets", []) if abs(b["mass_kg"] - mass_kg) <= SAME_GROUP_MASS * mass_kg
               and abs(b["sp_over_h"] - sp_h) <= SAME_GROUP_SP_H]
        if own:
            # the campaign ran this very block on this section: its own runs bound E_crit, and
            # the pooled model (fitted across masses and geometries) may not contradict them
            b = own[0]
            if b["status"] == "bracketed":
                e, lo, how = b["estimate_kJ"], b["lo_kJ"], "bracket of the campaign's own runs (mid, lower end)"
            elif b["status"] == "no_collapse" and b.get("lo_kJ"):
                e, lo = max(e, b["lo_kJ"]), max(lo, b["lo_kJ"])
                how += f"; at least {b['lo_kJ']:g} kJ (no collapse in the campaign's own runs)"
            elif b["status"] == "all_collapsed" and b.get("hi_kJ"):
                e, lo = min(e, b["hi_kJ"]), min(lo, b["hi_kJ"])
                how += f"; below {b['hi_kJ']:g} kJ (every run of the campaign's own collapsed)"
        return e, lo, how
    bounds = [b["lo_kJ"] for b in (crit or {}).get("lower_bounds_kJ", [])]
    if bounds:
        e = min(bounds)
        return e, e, "lower bound: no collapse seen in the campaign up to this energy"
    e = fam_entry["ranges"]["energy_kJ"][1]
    return e, e, "lower bound: highest campaign energy (no collapse information)"


def evaluate(geom: GeometrySpec, impact_height_m: float, height_required_m: float,
             blocks: list[DesignBlock], inp: SizingInput) -> dict:
    """Predictions and checks of one candidate section for every design block: the block with a
    failing check, else the highest utilisation, governs; the section passes if it holds them all."""
    each = [_evaluate_one(geom, impact_height_m, height_required_m, b.design_energy_kJ, b.design_mass_kg,
                          b.fam_entry, b.crit, inp) for b in blocks]
    worst = max(range(len(each)), key=lambda i: (not each[i]["passed"], each[i]["max_utilisation"]))
    out = dict(each[worst])
    out["passed"] = all(e["passed"] for e in each)
    out["governing_block"] = worst
    out["envelope"] = [{**b.as_dict(), "passed": e["passed"], "governing_check": e["governing_check"],
                        "max_utilisation": e["max_utilisation"]} for b, e in zip(blocks, each)]
    return out


def _evaluate_one(geom: GeometrySpec, impact_height_m: float, height_required_m: float,
                  energy_kJ: float, mass_kg: float, fam_entry: dict, crit: dict, inp: SizingInput) -> dict:
    """Predictions and checks of one candidate section at one design block."""
    sp = geom.thickness_at(impact_height_m)
    sp_h = sp / impact_height_m
    vars_ = variables(energy_kJ, mass_kg, sp_h)
    pen = predict(fam_entry["models"]["uphill_penetration_m"], vars_)
    down = predict(fam_entry["models"]["downhill_displacement_m"], vars_)
    e_crit, e_crit_low, e_crit_how = _critical_energy(crit, fam_entry, mass_kg, sp_h)
    pen_mean, down_mean = max(pen.mean, 0.0), max(down.mean, 0.0)
    pen_up, down_up = max(pen.upper, pen_mean), max(down.upper, down_mean)
    checks = ck.run_checks(
        height_required_m=height_required_m, height_m=geom.height_m, penetration_upper_m=pen_up,
        thickness_m=sp, downhill_mean_m=down_mean, downhill_upper_m=down_up,
        design_energy_kJ=energy_kJ, critical_energy_kJ=e_crit, critical_energy_lower_kJ=e_crit_low,
        gamma_R=inp.factors.gamma_R,
        penetration_fraction=inp.penetration_fraction, limit_sls_m=inp.limit_downhill_sls_m,
        limit_uls_m=inp.limit_downhill_uls_m)
    # the height is met by construction (whole layers above impact height + freeboard), so it
    # governs only if it fails; otherwise the governing check is the most utilised structural one
    structural = [c for c in checks if c.name != "height" or not c.passed]
    governing = max(structural, key=lambda c: c.utilisation)
    return {
        "geometry": {
            "height_m": geom.height_m, "crest_width_m": geom.crest_width_m,
            "base_width_m": geom.base_width_m, "uphill_face_deg": geom.uphill_face_deg,
            "downhill_face_deg": geom.downhill_face_deg, "impact_height_m": impact_height_m,
            "thickness_at_impact_m": sp, "sp_over_h": sp_h, "n_layers": geom.n_layers,
            "area_m2": geom.area_m2,
        },
        "predicted": {"uphill_penetration_m": pen_mean, "uphill_penetration_upper_m": pen_up,
                      "downhill_displacement_m": down_mean, "downhill_displacement_upper_m": down_up},
        "critical_energy_kJ": e_crit, "critical_energy_lower_kJ": e_crit_low,
        "critical_energy_basis": e_crit_how,
        "checks": [c.as_dict() for c in checks],
        "passed": all(c.passed for c in checks),
        "governing_check": governing.name, "max_utilisation": governing.utilisation,
    }


def _angles(inp: SizingInput, fam_entry: dict) -> list[float]:
    if inp.face_angle_deg is not None:
        return [inp.face_angle_deg]
    lo, hi = fam_entry["ranges"]["uphill_face_deg"]
    if lo is None:
        return [67.0]
    return sorted({round(lo, 1), round(0.5 * (lo + hi), 1), round(hi, 1)})


def candidates(inp: SizingInput, fam_entry: dict, impact_height_m: float, height_required_m: float,
               blocks: list[DesignBlock]) -> list[dict]:
    """Buildable candidates: heights on whole layers (3 of them) × face angles × crest widths.

    For one height and angle the area grows with the crest, so the crest scan (ascending) stops
    at the first section that passes with sp/h inside the simulated range: no wider crest at
    that height and angle can be the smallest passing section.
    """
    n0 = math.ceil(height_required_m / LAYER_THICKNESS_M - 1e-9)
    sp_h_min = fam_entry["ranges"]["sp_over_h"][0] or 0.0
    out = []
    c0, c1, dc = CREST_RANGE_M
    n_crest = int(round((c1 - c0) / dc)) + 1
    for n_layers in (n0, n0 + 1, n0 + 2):
        height = n_layers * LAYER_THICKNESS_M
        if height > MAX_HEIGHT_M + 1e-9:
            continue
        for angle in _angles(inp, fam_entry):
            for i in range(n_crest):
                c = _candidate(height, round(c0 + i * dc, 3), angle, n_layers, impact_height_m,
                               height_required_m, blocks, inp)
                if c is None:
                    continue
                out.append(c)
                if c["passed"] and c["geometry"]["sp_over_h"] >= sp_h_min * (1 - 1e-9):
                    break
    return out


def _candidate(height: float, crest: float, angle: float, n_layers: int, *args) -> dict | None:
    try:
        geom = GeometrySpec.from_crest(height, crest, angle, angle, n_layers)
    except SpecError:
        return None
    return evaluate(geom, *args)


def _extrapolation(fam_entry: dict, energy_kJ: float, mass_kg: float, velocity_m_s: float,
                   geometry: dict) -> list[str]:
    r = fam_entry["ranges"]
    notes = []
    for label, key, value, unit in (
            ("design energy", "energy_kJ", energy_kJ, "kJ"), ("design mass", "mass_kg", mass_kg, "kg"),
            ("design velocity", "velocity_m_s", velocity_m_s, "m/s"),
            ("sp/h", "sp_over_h", geometry["sp_over_h"], ""),
            ("impact height", "impact_height_m", geometry["impact_height_m"], "m"),
            ("face angle", "uphill_face_deg", geometry["uphill_face_deg"], "deg")):
        lo, hi = r.get(key, [None, None])
        if lo is None:
            continue
        tol = 1e-6 * max(1.0, abs(hi))
        if value < lo - tol or value > hi + tol:
            notes.append(f"{label} {value:.4g} {unit} outside the design basis [{lo:.4g}, {hi:.4g}] {unit}".replace("  ", " "))
    return notes


def _families(laws: dict, inp: SizingInput) -> dict:
    """shape -> (family, pooled entry, critical entry) for the shapes the basis can use."""
    if inp.shape is not None:
        return {inp.shape: _family(laws, inp.shape, inp.reinforced)}
    fams, first_error = {}, None
    for shape in SHAPES:
        try:
            fams[shape] = _family(laws, shape, inp.reinforced)
        except (SpecError, BasisInsufficient) as exc:
            first_error = first_error or exc
    if not fams:
        raise first_error
    return fams


def height_reason(h_imp: float, fb: float, h_req: float, height_m: float, impact_given: bool,
                  fb_given: bool) -> str:
    """Why the section is as tall as it is, in one sentence."""
    n = round(height_m / LAYER_THICKNESS_M)
    return (f"height {height_m:.1f} m = {n} compacted layers of {LAYER_THICKNESS_M:g} m, the fewest whole "
            f"layers reaching impact height {h_imp:g} m ({'given' if impact_given else 'assumed'}) + freeboard "
            f"{fb:.2f} m ({'given' if fb_given else 'max(0.5 m, block radius)'}) = {h_req:.2f} m")


def _buildable(g: dict) -> str | None:
    """Why a section cannot be built, or None."""
    if g["crest_width_m"] < MIN_BUILDABLE_CREST_M - 1e-9:
        return (f"crest {g['crest_width_m']:.1f} m is narrower than {MIN_BUILDABLE_CREST_M:g} m: "
                "the fill cannot be compacted between the facings")
    return None


def size_embankment(inp: SizingInput, laws: dict) -> dict:
    """Recommended section, checks, alternatives and independent estimates (JSON of DESIGN §12)."""
    families = _families(laws, inp)
    f = inp.factors
    blocks, assumptions = design_blocks(inp, families)
    e_d = blocks[0].design_energy_kJ
    for b in blocks:
        e_hi = (b.fam_entry.get("ranges", {}).get("energy_kJ") or [None, None])[1]
        if e_hi is not None and e_d > e_hi * (1.0 + 1e-6):
            # beyond the energies the campaign ran the laws say nothing about collapse: refuse, and
            # say what is covered (other departures from the basis are flagged, see _extrapolation)
            ratio = e_d / (inp.energy_J * 1e-3)
            raise SpecError(f"energy_kJ={inp.energy_J * 1e-3:g} is beyond the design basis: its design energy "
                            f"E_d = {e_d:.0f} kJ exceeds the largest energy the campaign covers for {b.family} "
                            f"({e_hi:g} kJ); the largest characteristic energy covered with these partial "
                            f"factors is {e_hi / ratio:.0f} kJ")
    h_imp = inp.impact_height_m
    if h_imp is None:
        h_imp = DEFAULT_IMPACT_HEIGHT_M
        assumptions.append("impact height not given: 2.0 m above the base (Japanese Rockfall "
                           "Countermeasure Handbook value); give the passing height of a trajectory "
                           "study with --impact-height")
    radius = 0.5 * max(b.size_m for b in blocks)
    fb = inp.freeboard_m
    if fb is None:
        fb = max(MIN_FREEBOARD_M, radius)
        assumptions.append(f"freeboard max(0.5 m, block radius {radius:.2f} m) = {fb:.2f} m")
    h_req = h_imp + fb
    if h_req > MAX_HEIGHT_M:
        raise SpecError(f"impact_height_m={h_imp:g} m is outside the valid range (0, "
                        f"{MAX_HEIGHT_M - fb:g}] m: with freeboard {fb:.2f} m the section would exceed "
                        f"the buildable height {MAX_HEIGHT_M:g} m")
    fam_entry = blocks[0].fam_entry   # the search's ranges (face angles, sp/h) come from the first family
    if inp.section is not None:
        cands = [evaluate(inp.section, h_imp, h_req, blocks, inp)]
    else:
        cands = candidates(inp, fam_entry, h_imp, h_req, blocks)
    if not cands:
        raise SpecError(f"impact_height_m={h_imp:g} m: no buildable section (height <= {MAX_HEIGHT_M:g} m, "
                        f"base <= 40 m) at face angles {_angles(inp, fam_entry)} deg")
    passing = sorted((c for c in cands if c["passed"]),
                     key=lambda c: (_buildable(c["geometry"]) is not None, c["geometry"]["area_m2"],
                                    c["geometry"]["height_m"]))
    # Never recommend a section thinner (in sp/h) than the thinnest the campaign simulated when a
    # thicker one passes: below that the laws extrapolate in the unsafe direction.
    sp_h_min = fam_entry["ranges"]["sp_over_h"][0]
    if sp_h_min is not None:
        inside = [c for c in passing if c["geometry"]["sp_over_h"] >= sp_h_min * (1 - 1e-9)]
        passing = inside or passing
    warnings = []
    model = laws.get("model") or {}
    if model and not model.get("calibrated"):
        fp, bu = model.get("footprint_m"), model.get("bulging_m")
        warnings.append(
            f"MODEL NOT CALIBRATED within its targets: slice model {model.get('slice_model')} at its best fit "
            f"{model.get('parameter_name', 'parameter')} = {model.get('parameter', float('nan')):.3g} on the "
            f"Meano test"
            + (f" (footprint {fp:.2f} m against {model['target_footprint_m']:.2f} m, bulging {bu:.2f} m "
               f"against {model['target_bulging_m']:.2f} m)" if fp is not None and bu is not None else "")
            + ": a preliminary estimate with that error, see the report's model section")
    if passing:
        rec = passing[0]
    else:
        rec = min(cands, key=lambda c: (c["max_utilisation"], c["geometry"]["area_m2"]))
        warnings.append("the checked section FAILS at least one check (see Checks)" if inp.section is not None
                        else "NO candidate section passes every check (heights up to 3 layers above the "
                        "minimum, crest up to 12 m): the least-utilised one is shown; consider a "
                        "different structure or a lower design energy")
    gov = blocks[rec["governing_block"]]
    g = rec["geometry"]
    unbuildable = _buildable(g)
    if unbuildable:
        warnings.append(f"the {'checked' if inp.section is not None else 'recommended'} section cannot be "
                        f"built as drawn: {unbuildable}")
    wider = _candidate(g["height_m"], round(g["crest_width_m"] + 1.0, 3), g["uphill_face_deg"],
                       g["n_layers"], h_imp, h_req, blocks, inp)
    alternatives = _alternatives(rec, passing, cands, wider)
    extrap = _extrapolation(gov.fam_entry, e_d, gov.design_mass_kg, gov.design_velocity_m_s, rec["geometry"])
    if extrap:
        warnings.insert(0, "EXTRAPOLATION beyond the DEM design basis: " + "; ".join(extrap))
    m_d, v_d = gov.design_mass_kg, gov.design_velocity_m_s
    kar = kar_penetration_m(m_d, v_d, gov.size_m * (f.mass_factor ** (1 / 3)), gov.shape)
    brk = braking_estimate(m_d, v_d)
    dem_up = rec["predicted"]["uphill_penetration_upper_m"]
    estimates = {"DEM laws (upper bound)": dem_up, "Kar (1978)": kar, "braking distance": brk.braking_distance_m}
    independent = {
        "kar_penetration_m": kar,
        "braking_distance_m": brk.braking_distance_m,
        "impact_force_kN": brk.peak_force_N * 1e-3,
        "impact_duration_s": brk.duration_s,
        "more_conservative_independent": "Kar (1978)" if kar >= brk.braking_distance_m else "braking distance",
        "most_conservative_overall": max(estimates, key=estimates.get),
        "note": _independent_note(dem_up, kar, brk.braking_distance_m),
    }
    crit_check = next(c for c in rec["checks"] if c["name"] == "critical_energy")
    attention = []
    if crit_check.get("attention"):
        attention.append(f"the design energy E_d = {e_d:.0f} kJ exceeds the lower 95% bound of the critical "
                         f"energy ({rec['critical_energy_lower_kJ']:.0f} kJ, central {rec['critical_energy_kJ']:.0f} kJ): "
                         "the section may reach its limit state below E_d; more DEM runs near this energy "
                         "would narrow the bound")
    basis = laws.get("campaign", {})
    return {
        "energy_kJ": inp.energy_J * 1e-3,
        "design_energy_kJ": e_d,
        "mass_kg": gov.mass_kg, "velocity_m_s": gov.velocity_m_s, "shape": gov.shape, "reinforced": inp.reinforced,
        "design_mass_kg": m_d, "design_velocity_m_s": v_d,
        "block_size_m": gov.size_m, "block_density_kg_m3": inp.block_density_kg_m3,
        "governing_block": gov.label(),
        "envelope": rec["envelope"],
        "partial_factors": f.as_dict(),
        "freeboard_m": fb, "height_required_m": h_req,
        "height_reason": height_reason(h_imp, fb, h_req, g["height_m"], inp.impact_height_m is not None,
                                       inp.freeboard_m is not None),
        "buildable": unbuildable is None,
        "limits": {"penetration_fraction_of_sp": inp.penetration_fraction,
                   "downhill_serviceability_m": inp.limit_downhill_sls_m,
                   "downhill_ultimate_m": inp.limit_downhill_uls_m},
        "geometry": _geometry_keys(rec["geometry"]),
        "area_m2": rec["geometry"]["area_m2"],
        "predicted": rec["predicted"],
        "critical_energy_kJ": rec["critical_energy_kJ"],
        "critical_energy_lower_kJ": rec["critical_energy_lower_kJ"],
        "critical_energy_basis": rec["critical_energy_basis"],
        "checks": rec["checks"],
        "governing_check": rec["governing_check"],
        "passed": rec["passed"],
        "feasible": bool(passing),
        "attention": attention,
        "mode": "check" if inp.section is not None else "size",
        "extrapolation": bool(extrap),
        "extrapolation_reasons": extrap,
        "warnings": warnings,
        "model": model,
        "assumptions": assumptions,
        "alternatives": alternatives,
        "independent": independent,
        "basis": {"family": gov.family, "campaign": basis.get("name"), "campaign_sha256": basis.get("sha256"),
                  "package_version": laws.get("package_version")},
    }


def _independent_note(dem_m: float, kar_m: float, braking_m: float) -> str:
    """How the DEM laws compare with the independent estimates, as they actually do."""
    why = ("the independent estimates are 3D (the real block on the real embankment); the DEM laws load "
           "a 1 m slice with the full block, so they would be expected to be larger")
    if dem_m >= max(kar_m, braking_m):
        return f"the DEM laws give the largest penetration, as expected: {why}"
    return (f"the DEM laws give a SMALLER penetration than an independent estimate ({dem_m:.2f} m against "
            f"Kar {kar_m:.2f} m, braking {braking_m:.2f} m), although {why}: take the larger value for "
            "the penetration check")


def _geometry_keys(g: dict) -> dict:
    return {k: g[k] for k in ("height_m", "crest_width_m", "base_width_m", "uphill_face_deg",
                              "downhill_face_deg", "impact_height_m", "thickness_at_impact_m", "sp_over_h")}


def _alt(label: str, c: dict) -> dict:
    d = _geometry_keys(c["geometry"])
    why = _buildable(c["geometry"])
    d.update({"label": label, "area_m2": c["geometry"]["area_m2"], "passed": c["passed"],
              "governing_check": c["governing_check"], "max_utilisation": c["max_utilisation"],
              "buildable": why is None, "not_buildable_reason": why})
    return d


def _alternatives(rec: dict, passing: list[dict], cands: list[dict], wider: dict | None) -> list[dict]:
    """Taller-and-narrower, wider crest (more margin), and the best section at another face angle."""
    g = rec["geometry"]
    pool = passing or cands
    alts = []
    taller = [c for c in pool if c["geometry"]["height_m"] > g["height_m"] + 1e-9]
    if taller:
        alts.append(_alt("taller, narrower", min(taller, key=lambda c: c["geometry"]["area_m2"])))
    if wider is not None:
        alts.append(_alt("wider crest +1 m", wider))
    other = [c for c in pool if c["geometry"]["uphill_face_deg"] != g["uphill_face_deg"]]
    if other:
        best = min(other, key=lambda c: c["geometry"]["area_m2"])
        alts.append(_alt(f"faces {best['geometry']['uphill_face_deg']:g} deg", best))
    return alts[:3]
