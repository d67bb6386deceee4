"""The report context: every number rounded and every verdict decided here, in plain Python, so
the templates only loop and print (StrictUndefined catches a missing key).

`build_context` is pure: it takes the sizing result dict (DESIGN §12 keys), the site, and what
was read from disk (figures as data URIs, validation, gap, provenance) and returns a dict.
"""

from __future__ import annotations

from embank_design.report import fmt
from embank_design.report.checklist import HIGH_UTILISATION, checklist
from embank_design.report.site import Site

CHECK_LABELS = {
    "height": "Height ≥ impact height + freeboard",
    "uphill_penetration": "Uphill penetration (upper bound) ≤ fraction of sp",
    "downhill_displacement_serviceability": "Downhill displacement (mean) ≤ serviceability limit",
    "downhill_displacement_ultimate": "Downhill displacement (upper bound) ≤ ultimate limit",
    "critical_energy": "Design energy ≤ E_crit / γ_R",
}
NOT_AVAILABLE = "not available"


def check_rows(checks: list[dict]) -> list[dict]:
    """Checks as printed: value, limit, utilisation (text and bar width %), status."""
    rows = []
    for c in checks:
        unit = c.get("unit", "")
        f = fmt.kJ if unit == "kJ" else (fmt.m if unit == "m" else (lambda x: fmt.number(x, unit)))
        u = float(c["utilisation"])
        status = "FAIL" if not c["passed"] else ("pass, little margin" if u > HIGH_UTILISATION else "pass")
        rows.append({"name": CHECK_LABELS.get(c["name"], c["name"]), "rule": c.get("rule", ""),
                     "value": f(c["value"]), "limit": f(c["limit"]), "utilisation": fmt.pct(u),
                     "bar_pct": f"{min(max(u, 0.0), 1.0) * 100:.0f}", "status": status,
                     "css": "fail" if not c["passed"] else ("warn" if u > HIGH_UTILISATION else "ok")})
        if c.get("lower_95_kJ") is not None:   # E_crit's lower bound: attention, not a failure
            low = float(c["lower_95_kJ"])
            ul = c["value"] / low if low > 0 else float("inf")
            rows.append({"name": "Design energy ≤ lower 95 % bound of E_crit",
                         "rule": "not a pass/fail check: where E_d exceeds it the section may reach its "
                                 "limit state below E_d",
                         "value": f(c["value"]), "limit": f(low), "utilisation": fmt.pct(ul),
                         "bar_pct": f"{min(max(ul, 0.0), 1.0) * 100:.0f}",
                         "status": "attention" if c.get("attention") else "ok",
                         "css": "warn" if c.get("attention") else "ok"})
    return rows


def verdict(sizing: dict, items: list[dict]) -> dict:
    """Overall verdict: fail (a check fails / no passing section), attention (extrapolation),
    pass. Checklist items needing attention are counted beside it."""
    failed = [CHECK_LABELS.get(c["name"], c["name"]) for c in sizing.get("checks", []) if not c["passed"]]
    n_att = sum(1 for i in items if i["status"] == "attention")
    if failed or sizing.get("feasible") is False:
        status, text = "fail", "DOES NOT PASS: " + ("; ".join(failed) if failed else "no candidate section passes")
    elif sizing.get("extrapolation"):
        status, text = "attention", ("PASSES the computed checks, but the design block or section lies outside "
                                     "the DEM design basis (extrapolation): confirm with DEM runs")
    elif sizing.get("attention"):
        status, text = "attention", ("PASSES the computed checks, but needs attention: "
                                     + "; ".join(str(a) for a in sizing["attention"]))
    else:
        gov = sizing.get("governing_check")
        gov_c = next((c for c in sizing.get("checks", []) if c["name"] == gov), None)
        text = "PASSES all computed checks"
        if gov_c is not None:
            text += f" (governing: {CHECK_LABELS.get(gov, gov).lower()}, utilisation {fmt.pct(gov_c['utilisation'])})"
        status = "pass"
    return {"status": status, "text": text,
            "attention": f"{n_att} checklist item{'s' if n_att != 1 else ''} need{'' if n_att != 1 else 's'} attention"
                         if n_att else "no checklist item needs attention"}


def geometry_rows(geo: dict, area_m2: float | None) -> list[list[str]]:
    return [["Height H", fmt.m(geo["height_m"])],
            ["Crest width", fmt.m(geo["crest_width_m"])],
            ["Base width", fmt.m(geo["base_width_m"])],
            ["Uphill / downhill face angle", f"{fmt.deg(geo['uphill_face_deg'])} / {fmt.deg(geo['downhill_face_deg'])}"],
            ["Impact height h (block centre above base)", fmt.m(geo["impact_height_m"])],
            ["Thickness at impact height sp", fmt.m(geo["thickness_at_impact_m"])],
            ["sp/h", fmt.ratio(geo["sp_over_h"])],
            ["Freeboard provided H − h", fmt.m(geo["height_m"] - geo["impact_height_m"])],
            ["Cross-section area", "–" if area_m2 is None else f"{area_m2:.1f} m²/m"]]


def height_row(sizing: dict) -> list[list[str]]:
    why = sizing.get("height_reason")
    return [["Why this height", str(why)]] if why else []


def predicted_rows(pred: dict) -> list[list[str]]:
    return [["Uphill penetration (footprint)", fmt.m(pred.get("uphill_penetration_m")),
             fmt.m(pred.get("uphill_penetration_upper_m"))],
            ["Downhill displacement (bulging)", fmt.m(pred.get("downhill_displacement_m")),
             fmt.m(pred.get("downhill_displacement_upper_m"))]]


def input_rows(sizing: dict, site: Site) -> list[list[str]]:
    b = site.design_block
    rows = [["Characteristic block energy E_k", fmt.kJ(sizing["energy_kJ"])]]
    env = sizing.get("envelope") or []
    if len(env) > 1:
        rows.append(["Design blocks checked (the section holds each)",
                     "; ".join(f"{e['label']}: {'passes' if e['passed'] else 'FAILS'}, utilisation "
                               f"{fmt.pct(e['max_utilisation'])}" for e in env)])
    if sizing.get("governing_block"):
        rows.append(["Governing design block", str(sizing["governing_block"])])
    rows += [["Block mass m_k", fmt.kg(sizing["mass_kg"])],
            ["Block velocity v_k", fmt.m_s(sizing["velocity_m_s"])],
            ["Block shape", str(sizing["shape"])]]
    if sizing.get("block_size_m") is not None:
        rows.append(["Block size (cube side / sphere diameter)", fmt.m(sizing["block_size_m"])])
    rows.append(["Design energy E_d", fmt.kJ(sizing["design_energy_kJ"])])
    if sizing.get("design_mass_kg") is not None:
        rows.append(["Design mass m_d / velocity v_d",
                     f"{fmt.kg(sizing['design_mass_kg'])} / {fmt.m_s(sizing.get('design_velocity_m_s'))}"])
    rows.append(["Return period of the design event",
                 f"{b['return_period_years']:g} years" if b.get("return_period_years") else "not stated"])
    rows.append(["Source of the design block", str(b.get("source") or "not stated")])
    rows.append(["Freeboard required (above the impact point)", fmt.m(sizing.get("freeboard_m"))])
    lim = sizing.get("limits", {})
    if lim:
        rows.append(["Penetration limit", f"{lim.get('penetration_fraction_of_sp', 0):g} × sp"])
        rows.append(["Downhill displacement limits (serviceability / ultimate)",
                     f"{fmt.m(lim.get('downhill_serviceability_m'))} / {fmt.m(lim.get('downhill_ultimate_m'))}"])
    return rows


FACTOR_LABELS = (
    ("gamma_Dp", "γ_Dp, topographic survey quality", "survey"),
    ("gamma_vol", "γ_vol, design-block volume precision", "block_precision"),
    ("gamma_unit_weight", "γ_γ, rock unit weight", None),
    ("gamma_Tr", "γ_Tr, trajectory-model reliability", "trajectory"),
    ("mass_factor", "m_d / m_k = γ_vol · γ_γ", None),
    ("velocity_factor", "v_d / v_k = γ_Tr · γ_Dp", None),
    ("energy_factor", "E_d / E_k", None),
    ("gamma_R", "γ_R, resistance factor on E_crit", None),
)


def factor_rows(pf: dict) -> list[list[str]]:
    return [[label, fmt.ratio(pf[key], 3 if key == "energy_factor" else 2), str(pf.get(basis, "")) if basis else ""]
            for key, label, basis in FACTOR_LABELS if key in pf]


def estimate_rows(sizing: dict) -> list[list[str]]:
    ind = sizing.get("independent") or {}
    pred = sizing.get("predicted", {})
    rows = [["DEM design laws, 2D slice (upper 95 % bound)", "penetration", fmt.m(pred.get("uphill_penetration_upper_m"))]]
    for key, method, what in (("kar_penetration_m", "Kar (1978) penetration formula", "penetration"),
                              ("braking_distance_m", "Impulse / braking-distance estimate", "penetration"),
                              ("impact_force_kN", "Impulse / braking-distance estimate", "peak impact force"),
                              ("impact_duration_s", "Impulse / braking-distance estimate", "impact duration")):
        if ind.get(key) is not None:
            unit = {"impact_force_kN": "kN", "impact_duration_s": "s"}.get(key)
            rows.append([method, what, fmt.m(ind[key]) if unit is None else fmt.number(ind[key], unit)])
    return rows


def validation_block(doc: dict | None) -> dict:
    if doc is None:
        return {"available": False, "text": NOT_AVAILABLE + ": no data/validation/latest.json (run the calibration "
                                             "and validation first)", "rows": []}
    from embank_design.plots.inputs import validation_pairs

    pairs = validation_pairs(doc)
    rows = []
    for r in pairs.itertuples(index=False):
        rel = (r.simulated - r.reference) / r.reference if r.reference else None
        rows.append([r.reference_id, r.quantity.replace("_m", "").replace("_", " "), r.kind,
                     fmt.m(r.reference), fmt.m(r.simulated), "–" if rel is None else f"{100 * rel:+.0f} %",
                     "within ±25 %" if rel is not None and abs(rel) <= 0.25 else "outside ±25 %"])
    summary = doc.get("summary")
    text = summary if isinstance(summary, str) else (
        f"{sum(1 for r in rows if r[-1] == 'within ±25 %')} of {len(rows)} comparisons within ±25 %" if rows
        else NOT_AVAILABLE + ": the validation file holds no comparisons")
    return {"available": bool(rows), "text": text, "rows": rows}


GAP_SOURCES = {"measured": "the full-scale tests (measured)", "simulated_peer": "the PFC2D peer-code runs",
               "all": "the reference tests"}
GAP_OUTPUTS = {"uphill_penetration_m": "penetration", "downhill_displacement_m": "downhill bulging"}


def _gap_findings(d: dict) -> list[str]:
    """What one diagnosis found, in words: the overall over/under-prediction per output."""
    out = []
    for w in d.get("where") or []:
        if w.get("regime") != "all" or w.get("mean_relative_residual") is None:
            continue
        rel = float(w["mean_relative_residual"])
        what = GAP_OUTPUTS.get(w.get("output"), str(w.get("output", "")).replace("_", " "))
        out.append(f"the model {'under' if rel < 0 else 'over'}-predicts the {what} by {abs(rel):.0%} "
                   f"({w.get('n')} row{'s' if w.get('n') != 1 else ''}, "
                   f"{'within' if w.get('inside_noise') else 'beyond'} the model's scatter)")
    return out


def gap_block(docs: list[tuple[str, dict]], blind: dict | None = None) -> dict:
    """The sim-to-real section in plain words: what was checked, what it found, what it means."""
    check = ""
    if blind:
        pct = lambda v: "–" if v is None else f"{v:.0%}"  # noqa: E731

        def scores(b: dict) -> str:
            return (f"it named the right effect in {pct(b.get('top1_detectable'))} of the {b.get('n_detectable')} "
                    f"trials where the effect is detectable, a wrong one in {pct(b.get('wrong_commit_rate'))} "
                    f"of all trials, and flagged effects outside its library in "
                    f"{pct(b.get('out_of_library_flagged'))}")

        if blind.get("simulator") == "dem":
            # the paired-design check (gap check --simulator dem) at the top, the surrogate's
            # trials under "surrogate"
            met = blind.get("design_targets_met")
            n_met = sum(bool(v) for v in met.values()) if isinstance(met, dict) else None
            noise = ("the model's own scatter over packing seeds"
                     if "seed" in str(blind.get("noise_source", "seed")) else str(blind.get("noise_source")))
            check = (f" The diagnosis method was itself tested blind, on {blind.get('n_trials')} trials whose "
                     f"observations are fresh DEM runs ({blind.get('resolution', '?')} resolution, noise: "
                     f"{noise}) with a hidden effect: {scores(blind)}"
                     + (f"; it met {n_met} of the {len(met)} targets of its design" if n_met is not None else "")
                     + ".")
            if isinstance(blind.get("surrogate"), dict):
                sur = blind["surrogate"]
                check += f" On {sur.get('n_trials')} surrogate trials: {scores(sur)}."
        else:
            check = (f" The diagnosis method was itself tested blind, on {blind.get('n_trials')} surrogate trials "
                     f"with a hidden effect: {scores(blind)}.")
        if blind.get("dem"):
            check += (f" On {blind['dem'].get('n_trials')} trials whose observations are fresh DEM runs: "
                      f"{scores(blind['dem'])}.")
    if not docs:
        return {"available": False, "text": NOT_AVAILABLE + ": no sim-to-real gap diagnosis in data/gap/." + check,
                "rows": []}
    rows, found, named, beyond = [], [], [], []
    for name, d in docs:
        shrink = d.get("shrink") or {}
        best = d.get("best_effect")
        src = GAP_SOURCES.get(str(d.get("kind")), name)
        verdict = d.get("verdict")
        cause = (f"explained by the unmodelled effect '{best}'" if best else
                 "too few rows to name a cause" if verdict == "insufficient" else
                 "none of the library's unmodelled effects explains it")
        found.append(f"against {src}: " + ("; ".join(_gap_findings(d)) or "no comparison") + f"; {cause}")
        if best:
            named.append(best)
        beyond += [f for f in _gap_findings(d) if "beyond" in f]
        before, after = shrink.get("before"), shrink.get("after")
        rows.append([src, (best or "none identified") + (" (ambiguous)" if d.get("ambiguous") else ""),
                     fmt.number(before), fmt.number(after),
                     fmt.pct(shrink.get("ratio")) if shrink.get("ratio") is not None else "–"])
    means = ("No correction is applied to the design laws: the predictions of this design are used as fitted, "
             "and the differences above come on top of the model errors stated in the model section."
             if not named else
             f"The effect(s) {', '.join(named)} are not in the design laws: the predictions of this design may be "
             "off by the differences above until the basis includes them.")
    if beyond:
        means += " Where the difference is beyond the model's scatter, read this design's prediction as possibly off by that much."
    text = ("What was checked: the model's predictions against observed impacts, to find where they differ "
            "and which unmodelled effect (3D spreading, strain rate, prior damage, ...) would explain it. "
            "What it found: " + "; ".join(found) + ". What it means for this design: " + means + check)
    return {"available": True, "text": text.rstrip("."), "rows": rows}


SLICE_WORDS = {
    "B": "equivalent block: the 1 m slice carries the block's mass spread over an activated length "
         "L = kappa × block size (mass m/L per metre, at the block's real density)",
    "C": "side-shear slice: the block's true section on a slice one block wide, each fill disk held "
         "out of plane by the fill beside it",
    "D": "spreading slice: the slice widens away from the impact at a spreading angle",
}


def model_block(calibration: dict | None, validation: dict | None) -> dict:
    """The model behind the laws, in plain words: slice model and parameter (DESIGN §2), the fill's
    element calibration, the structure calibration on MEANO-1 and the validation."""
    from embank_design.embankment.materials import default_set

    mats, status = default_set()
    sm = status.get("default_slice_model", "B")
    rows = []
    fit = ((calibration or {}).get("slice_models") or {}).get(sm)
    if fit:
        name = fit.get("parameter_name", "parameter")
        rows.append(["Slice model (how the 3D block loads the 2D slice)", f"{sm}, {SLICE_WORDS.get(sm, '')}; {name} = "
                     f"{fit['parameter']:.3g} (range {fit['range'][0]:g}–{fit['range'][1]:g}, prior "
                     f"{fit['prior']:g})"])
        ach = fit.get("achieved", {})
        rows.append(["Structure calibration (MEANO-1: footprint 0.60 m, bulging 0.17 m)",
                     f"{'reached' if fit.get('reached') else 'NOT reached'}: footprint "
                     f"{ach.get('uphill_penetration_m', float('nan')):.2f} m, bulging "
                     f"{ach.get('downhill_displacement_m', float('nan')):.2f} m over "
                     f"{len(fit.get('per_seed', []))} packing seeds"
                     + ("; used as the best fit, its errors carry into every prediction"
                        if fit.get("usable") and not fit.get("reached") else "")])
        if fit.get("warning"):
            rows.append(["Warning", str(fit["warning"])])
    else:
        rows.append(["Slice model (how the 3D block loads the 2D slice)", f"{sm} at its prior (no structure calibration recorded)"])
    fill = str(status.get("fill", "?"))
    for key, words in (("phi_deg", "peak friction angle (target 34–36°)"),
                       ("sigma3_servo_rms", "accuracy of the servo-controlled confinement"),
                       ("c_kPa", "cohesion (target 8–12 kPa)"), ("E50_MPa", "E50 at 50 kPa (30–100 MPa)"),
                       ("porosity", "2D porosity (≤ 0.18)"), ("unit_weight_kN_m3", "unit weight (19–20.5 kN/m³)")):
        fill = fill.replace(key, words)
    rows.append(["Fill (element tests)", fill.replace("targets missed:", "element-test targets missed:")])
    if validation:
        for o in validation.get("outcomes", []):
            rows.append([str(o["name"]), ("pass" if o["passed"] else "FAIL") + f" ({o.get('numbers', '')})"])
        t2 = validation.get("table2") or []
        if t2:
            held = sum(not r.get("collapsed") for r in t2)
            med = validation.get("median_abs_rel_error") or {}
            rows.append([f"PFC2D peer runs ({fmt.PAPER}, Table 2)", f"{held} of {len(t2)} held (PFC2D: all); median "
                         f"|error| penetration {100 * med.get('uphill_penetration_m', float('nan')):.0f} %, "
                         f"downhill {100 * med.get('downhill_displacement_m', float('nan')):.0f} %"
                         if med else f"{held} of {len(t2)} held (PFC2D: all)"])
    calibrated = bool(fit and fit.get("reached"))
    text = ("The model is calibrated and validated as below." if calibrated else
            "The model is NOT calibrated within its targets: the structure parameter is the best fit on "
            "the Meano test, and the numbers below say how far it is off. Treat every figure of this "
            "report as a preliminary estimate with that error.")
    return {"text": text, "rows": rows, "calibrated": calibrated}


LIMITATIONS = (
    "Preliminary design only: the answer comes from laws fitted to 2D DEM runs, not from a "
    "site-specific analysis; a definitive design needs site-specific checks and, for high "
    "consequence, site-specific DEM runs.",
    "Plane strain: the 3D block is mapped onto a 1 m slice by the slice model below; "
    "end effects and spreading other than the slice model's are not modelled.",
    "The DEM fill is calibrated on element tests and its one structure parameter on one full-scale "
    "test (Meano, 0.6 m footprint, 0.17 m bulging), and compared with one peer code (PFC2D, "
    "Oggeri, Vinai & Ronco 2021, Table 2); other fills, geogrids and facings are predictions.",
    "Single impact on an intact section; repeated impacts, block rotation and rebound are "
    "not part of the checks.",
    "Foundation, bearing capacity and global stability are not computed.",
    "Unreinforced sections are not sized: the model's unreinforced section slumps under its own "
    "weight once its formwork is released (its fill bonds, calibrated on element tests, break "
    "there; the real unreinforced Meano section stood), so every unreinforced run of the basis "
    "is a collapse.",
    "Results outside the ranges of the DEM campaign are extrapolations and are flagged as such.",
)


def build_context(sizing: dict, site: Site, *, figures: dict[str, str] | None = None,
                  charts: list[dict] | None = None, validation: dict | None = None,
                  calibration: dict | None = None, blind_check: dict | None = None,
                  gap: list[tuple[str, dict]] | None = None, provenance: list[list[str]] | None = None,
                  date: str = "", multi_impact_basis: bool = False, version: str = "") -> dict:
    """Everything the report template prints, as strings and lists of strings."""
    geo = sizing["geometry"]
    items = checklist(sizing, site.design_block, site.embankment, multi_impact_basis)
    p = site.project
    project = {k: str(p.get(k) or "") for k in ("name", "site", "client", "designer", "document", "revision")}
    project["name"] = project["name"] or f"Rockfall protection embankment for {fmt.kJ(sizing['energy_kJ'])}"
    return fmt.plain_all({
        "title": "Rockfall protection embankment: preliminary design report",
        "project": project,
        "date": date,
        "version": version,
        "verdict": verdict(sizing, items),
        "headline": [["Design energy E_d", fmt.kJ(sizing["design_energy_kJ"])],
                     ["Height H", fmt.m(geo["height_m"])],
                     ["Crest / base width", f"{fmt.m(geo['crest_width_m'])} / {fmt.m(geo['base_width_m'])}"],
                     ["Face angles", f"{fmt.deg(geo['uphill_face_deg'])} / {fmt.deg(geo['downhill_face_deg'])}"],
                     ["Critical energy E_crit", fmt.kJ(sizing.get("critical_energy_kJ"))]],
        "geometry": geometry_rows(geo, sizing.get("area_m2")) + height_row(sizing),
        "predicted": predicted_rows(sizing.get("predicted", {})),
        "inputs": input_rows(sizing, site),
        "factors": factor_rows(sizing.get("partial_factors", {})),
        "checks": check_rows(sizing.get("checks", [])),
        "estimates": estimate_rows(sizing),
        "estimates_note": str((sizing.get("independent") or {}).get("note", "")),
        "alternatives": [[str(a.get("label", "")), fmt.m(a.get("height_m")), fmt.m(a.get("crest_width_m")),
                          fmt.m(a.get("base_width_m")), fmt.deg(a.get("uphill_face_deg")),
                          "–" if a.get("area_m2") is None else f"{a['area_m2']:.1f} m²/m",
                          ("yes" if a.get("passed", True) else "no")
                          + ("" if a.get("buildable", True) else f"; NOT BUILDABLE: {a.get('not_buildable_reason')}")]
                         for a in sizing.get("alternatives", [])],
        "extrapolation": [str(x) for x in sizing.get("extrapolation_reasons", [])] if sizing.get("extrapolation") else [],
        "warnings": [str(w) for w in sizing.get("warnings", [])],
        "assumptions": [str(a) for a in sizing.get("assumptions", [])],
        "figures": {"section": None, "parity": None} | (figures or {}),
        "charts": charts or [],
        "validation": validation_block(validation),
        "model": model_block(calibration, validation),
        "gap": gap_block(gap or [], blind_check),
        "checklist": items,
        "limitations": list(LIMITATIONS),
        "provenance": provenance or [],
    })
