"""Validate the calibrated model on what calibration did not use (nothing is fitted here), for
both slice models side by side; the one that validates better is the default (DESIGN §2, §4.3).

1. Full-scale outcomes of the seed §2.2 (measured, Meano):
   MEANO-2: reinforced, two 4200 kJ impacts on the same spot: the first holds, the second fails.
   MEANO-U1: unreinforced, one 4200 kJ impact: block stopped, structure collapsed.
   The seed gives the blocks as 3000–5000 kg at 28–30 m/s and the energy as "at least 4200 kJ",
   which these speeds only reach with a heavier block: we run 9990 kg at 29 m/s (4200 kJ) of the
   Meano block's rock (3120 kg/m³, a 1.47 m cube) and say so.
2. The six PFC2D cases of the seed's Table 2 (rows PFC-T2-*): ours vs PFC2D (a peer model,
   compared not fitted), relative error per output, `passed` when within ±50 %. PFC-T2-4 is
   printed as 20000 kg, 3000 kJ and 20 m/s, which disagree; we run 3000 kJ (17.3 m/s) and flag it.
3. The seed's findings (a)–(e) of §5, each pass/fail with its number: (a) linear in energy at a
   fixed point (R² ≥ 0.9 over the 20 t series), (b) heavier worse at equal energy (20 t vs
   8.7 t at 1000 kJ), (c) spherical deeper than cubic at equal energy and speed (8.7 t at
   4000 kJ), (d) the 2D slice is on the safe side of the field: at MEANO-1's measured
   conditions (5000 kg at 30 m/s) the footprint and bulging are not below 80 % of the measured
   0.6 m / 0.17 m, (e) finer discretisation stiffer at equal parameters (calibration case,
   campaign vs tiny resolution: `paper` is not run here for time, and the note says so).
4. Plausibility: impact durations within 0.02–0.2 s (tens of ms to 0.2 s, Lambert & Bourrier
   2013); energy closure ≤ 2 % on every run.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
from pathlib import Path

import numpy as np

from embank_design.config import SLICE_MODELS, BlockSpec, CaseSpec, EmbankmentSpec

OUTPUTS = ("uphill_penetration_m", "downhill_displacement_m")
TABLE2 = (  # test_id, shape, mass [kg], energy [kJ], pfc penetration [m], pfc downhill [m]
    ("PFC-T2-1", "cubic", 8700.0, 1000.0, 0.42, 0.22),
    ("PFC-T2-2", "cubic", 8700.0, 4000.0, 1.00, 0.50),
    ("PFC-T2-3", "cubic", 20000.0, 1000.0, 0.80, 0.40),
    ("PFC-T2-4", "cubic", 20000.0, 3000.0, 1.15, 0.90),
    ("PFC-T2-5", "cubic", 20000.0, 9000.0, 2.40, 1.80),
    ("PFC-T2-6", "spherical", 8700.0, 8000.0, 2.40, 1.00),
)
MISPRINT = {"PFC-T2-4": "printed 20000 kg, 3000 kJ, 20 m/s are inconsistent (20 m/s would be 4000 kJ); run at 3000 kJ (17.3 m/s)"}
PEER_TOLERANCE = 0.5          # a Table 2 row passes within ±50 % of PFC2D
MEANO_ROCK_KG_M3 = 5000.0 / 1.17**3
MEANO2_SPEED_M_S = 29.0
MEANO2_MASS_KG = 2 * 4200e3 / MEANO2_SPEED_M_S**2
DURATION_RANGE_S = (0.02, 0.2)
CLOSURE_LIMIT = 0.02
BLOCK_NOTE = (f"MEANO-2/U1 block: {MEANO2_MASS_KG:.0f} kg at {MEANO2_SPEED_M_S:g} m/s (4200 kJ; the seed's speeds "
              f"28–30 m/s), cubic, {MEANO_ROCK_KG_M3:.0f} kg/m³ (the Meano block's rock)")


def _case(shape, mass, energy_kJ, resolution, seed, slice_model, reinforced=True, impact_number=1, h=3.0,
          density=None, parameter=None) -> CaseSpec:
    v = math.sqrt(2 * energy_kJ * 1e3 / mass)
    block = BlockSpec(mass_kg=mass, velocity_m_s=v, shape=shape,
                      **({"density_kg_m3": density} if density else {}))
    return CaseSpec(embankment=EmbankmentSpec(resolution=resolution, reinforced=reinforced), block=block,
                    impact_height_m=h, seed=seed, impact_number=impact_number, slice_model=slice_model,
                    slice_parameter=parameter)


def plan(resolution: str = "campaign", seed: int = 0, slice_model: str = "B", coarse: str = "tiny",
         parameter: float | None = None) -> dict:
    """Named cases of the validation of one slice model (key → CaseSpec); `parameter` None = the
    calibrated value shipped with the material set."""
    from embank_design.calibration.calibrate import calibration_case

    kw = {"parameter": parameter}
    cases = {tid: _case(shape, m, e, resolution, seed, slice_model, **kw) for tid, shape, m, e, *_ in TABLE2}
    cases["sph-8700-4000"] = _case("spherical", 8700.0, 4000.0, resolution, seed, slice_model, **kw)
    for n in (1, 2):
        cases[f"MEANO-2-impact-{n}"] = _case("cubic", MEANO2_MASS_KG, 4200.0, resolution, seed, slice_model,
                                             impact_number=n, density=MEANO_ROCK_KG_M3, **kw)
    cases["MEANO-U1"] = _case("cubic", MEANO2_MASS_KG, 4200.0, resolution, seed, slice_model, reinforced=False,
                              density=MEANO_ROCK_KG_M3, **kw)
    cases["MEANO-1-field"] = _case("cubic", 5000.0, 0.5 * 5000.0 * 30.0**2 / 1e3, resolution, seed, slice_model,
                                   density=MEANO_ROCK_KG_M3, **kw)
    cases["calibration-fine"] = calibration_case(resolution, seed, slice_model, parameter)
    cases["calibration-coarse"] = calibration_case(coarse, seed, slice_model, parameter)
    return cases


def calibrated_parameters(data_dir) -> dict:
    """{slice model: (parameter, reached)} from data/calibration/calibration.json: a model that did
    not reach its target is validated at the best value its calibration found, and says so."""
    from embank_design.campaign.paths import data_dir as resolve

    p = Path(resolve(data_dir)) / "calibration" / "calibration.json"
    if not p.is_file():
        return {}
    doc = json.loads(p.read_text())
    return {m: (float(f["parameter"]), bool(f.get("reached"))) for m, f in doc.get("slice_models", {}).items()}


def _rel(sim, ref):
    return (sim - ref) / ref


def _finding(name, passed, value, numbers, trivial=False):
    """A check with its number. `trivial`: its pass or fail only restates that every run it rests
    on collapsed (in a model that collapses everywhere, 'the second impact fails' or 'linear in
    energy' of collapse displacements say nothing); trivial results do not count for the default."""
    return {"name": name, "passed": bool(passed), "value": value, "numbers": numbers, "trivial": bool(trivial)}


def evaluate(results: dict, resolution: str, slice_model: str = "B", coarse: str = "tiny") -> dict:
    """The validation report of one slice model from {case key: outputs}."""
    rows, table = [], []
    for tid, shape, m, e, pen, down in TABLE2:
        out = results[tid]
        entry = {"test_id": tid, "shape": shape, "mass_kg": m, "energy_kJ": e, "note": MISPRINT.get(tid, "")}
        for q, ref in zip(OUTPUTS, (pen, down)):
            rel = _rel(out[q], ref)
            entry[f"{q}_ours"] = out[q]
            entry[f"{q}_pfc2d"] = ref
            entry[f"{q}_rel_error"] = rel
            # every PFC2D run of Table 2 held: a run of ours that collapsed is a miss whatever its
            # displacement (which, for a run ended at its verdict, is that of the moment it ended)
            rows.append({"test_id": tid, "output": q, "kind": "simulated_peer", "simulated": out[q], "reference": ref,
                         "relative_error": rel,
                         "passed": bool(abs(rel) <= PEER_TOLERANCE and not out["collapsed"])})
        entry["collapsed"] = out["collapsed"]
        entry["ended_by"] = out.get("ended_by")
        table.append(entry)
    med = {q: float(np.median([abs(t[f"{q}_rel_error"]) for t in table])) for q in OUTPUTS}
    m1, m2, u1 = results["MEANO-2-impact-1"], results["MEANO-2-impact-2"], results["MEANO-U1"]
    outcomes = [
        _finding("MEANO-2: reinforced holds the first 4200 kJ impact", not m1["collapsed"] and m1["block_stopped"],
                 float(m1["downhill_displacement_m"]), _state(m1)),
        _finding("MEANO-2: reinforced fails by the second 4200 kJ impact", m2["collapsed"],
                 float(m2["downhill_displacement_m"]), _state(m2), trivial=bool(m1["collapsed"])),
        _finding("MEANO-U1: unreinforced, block stopped", u1["block_stopped"], float(u1["uphill_penetration_m"]),
                 _state(u1)),
        _finding("MEANO-U1: unreinforced, structure collapsed", u1["collapsed"], float(u1["downhill_displacement_m"]),
                 _state(u1), trivial=not bool(u1["block_stopped"])),
    ]

    def all_collapsed(*keys):
        return all(bool(results[k]["collapsed"]) for k in keys)
    rows += [{"test_id": "MEANO-2", "output": "outcome", "simulated": f"{_word(m1)} / {_word(m2)}",
              "reference": "holds / collapsed", "relative_error": None,
              "passed": bool(outcomes[0]["passed"] and outcomes[1]["passed"])},
             {"test_id": "MEANO-U1", "output": "outcome", "simulated": _word(u1), "reference": "stopped, collapsed",
              "relative_error": None, "passed": bool(outcomes[2]["passed"] and outcomes[3]["passed"])}]
    findings = []
    e20 = np.array([1000.0, 3000.0, 9000.0])
    for q in OUTPUTS:
        y = np.array([results[t][q] for t in ("PFC-T2-3", "PFC-T2-4", "PFC-T2-5")])
        fit = np.polyfit(e20, y, 1)
        r2 = 1 - np.sum((y - np.polyval(fit, e20)) ** 2) / max(np.sum((y - y.mean()) ** 2), 1e-300)
        findings.append(_finding(f"(a) linear in energy ({q}, 20 t cubic, 1000–9000 kJ)", r2 >= 0.9 and fit[0] > 0,
                                 float(r2), f"R² = {r2:.3f}, slope {fit[0] * 1e3:.3g} mm/kJ",
                                 trivial=all_collapsed("PFC-T2-3", "PFC-T2-4", "PFC-T2-5")))
    for q in OUTPUTS:
        a, b = results["PFC-T2-1"][q], results["PFC-T2-3"][q]
        findings.append(_finding(f"(b) heavier block worse at equal energy ({q}, 1000 kJ)", b > a, float(b - a),
                                 f"20 t: {b:.3f} m vs 8.7 t: {a:.3f} m", trivial=all_collapsed("PFC-T2-1", "PFC-T2-3")))
    s, c = results["sph-8700-4000"]["uphill_penetration_m"], results["PFC-T2-2"]["uphill_penetration_m"]
    findings.append(_finding("(c) spherical footprint deeper than cubic (8.7 t, 4000 kJ, 30.3 m/s)", s > c,
                             float(s - c), f"spherical {s:.3f} m vs cubic {c:.3f} m",
                             trivial=all_collapsed("sph-8700-4000", "PFC-T2-2")))
    fld = results["MEANO-1-field"]
    ok_d = fld["uphill_penetration_m"] >= 0.8 * 0.6 and fld["downhill_displacement_m"] >= 0.8 * 0.17
    findings.append(_finding("(d) 2D slice on the safe side of the field test (MEANO-1, 5000 kg at 30 m/s)", ok_d,
                             float(fld["uphill_penetration_m"]),
                             f"footprint {fld['uphill_penetration_m']:.3f} m (field 0.6), bulging "
                             f"{fld['downhill_displacement_m']:.3f} m (field 0.17)", trivial=bool(fld["collapsed"])))
    f_, c_ = results["calibration-fine"], results["calibration-coarse"]
    fs = f_["uphill_penetration_m"] + f_["downhill_displacement_m"]
    cs = c_["uphill_penetration_m"] + c_["downhill_displacement_m"]
    findings.append(_finding(f"(e) finer discretisation stiffer at equal parameters ({resolution} vs {coarse})",
                             fs < cs, float(fs - cs), f"penetration + bulging: {resolution} {fs:.3f} m vs {coarse} "
                             f"{cs:.3f} m (paper resolution not run, for time)",
                             trivial=all_collapsed("calibration-fine", "calibration-coarse")))
    plaus = []
    durations = {k: v["impact_duration_s"] for k, v in results.items()}
    lo, hi = DURATION_RANGE_S
    out_of = {k: d for k, d in durations.items() if not lo <= d <= hi}
    plaus.append(_finding(f"impact duration within {lo:g}–{hi:g} s (Lambert & Bourrier 2013)", not out_of,
                          float(np.median(list(durations.values()))),
                          f"median {np.median(list(durations.values())):.3f} s; outside: "
                          + (", ".join(f"{k} {d:.3f} s" for k, d in out_of.items()) or "none")))
    closure = {k: v["energy_balance_error"] for k, v in results.items()}
    worst = max(closure, key=closure.get)
    plaus.append(_finding(f"energy closure ≤ {CLOSURE_LIMIT:.0%} on every run", closure[worst] <= CLOSURE_LIMIT,
                          float(closure[worst]), f"worst {closure[worst]:.2%} ({worst})"))
    n_pass = sum(f["passed"] for f in outcomes + findings + plaus)
    n_real = sum(f["passed"] and not f["trivial"] for f in outcomes + findings + plaus)
    n_all = len(outcomes + findings + plaus)
    summary = (f"slice model {slice_model}: full-scale outcomes {sum(f['passed'] for f in outcomes)}/{len(outcomes)}; "
               f"Table 2 (PFC2D peer) held {sum(not t['collapsed'] for t in table)}/{len(table)} (PFC2D 6/6), "
               f"median |relative error| penetration {med[OUTPUTS[0]]:.0%}, downhill "
               f"{med[OUTPUTS[1]]:.0%}; findings {sum(f['passed'] for f in findings)}/{len(findings)}; "
               f"plausibility {sum(p['passed'] for p in plaus)}/{len(plaus)}")
    hashes = sorted({str(v.get("model_hash")) for v in results.values()})
    return {"date": _dt.date.today().isoformat(), "resolution": resolution, "slice_model": slice_model,
            "slice_parameter": results["PFC-T2-1"].get("slice_parameter"), "rows": rows, "table2": table,
            "median_abs_rel_error": med, "outcomes": outcomes, "findings": findings, "plausibility": plaus,
            "score": {"passed": n_pass, "passed_not_trivial": n_real, "of": n_all,
                      "table2_held": int(sum(not t["collapsed"] for t in table)),
                      "table2_median": float(np.mean(list(med.values())))},
            "summary": summary, "block_note": BLOCK_NOTE, "model_hash": results["PFC-T2-1"].get("model_hash"),
            "model_hashes": hashes,
            "runs": {k: {kk: v.get(kk) for kk in (*OUTPUTS, "uphill_penetration_peak_m", "collapsed", "block_stopped",
                                                   "settled", "ruptured_layers", "impact_duration_s",
                                                   "energy_balance_error", "wall_time_s", "model_hash")}
                     for k, v in results.items()}}


def _word(out: dict) -> str:
    return ("collapsed" if out["collapsed"] else "holds") + ("" if out["block_stopped"] else ", block not stopped")


def _state(out: dict) -> str:
    return (f"penetration {out['uphill_penetration_m']:.2f} m, downhill {out['downhill_displacement_m']:.2f} m, "
            f"ruptured layers {out['ruptured_layers']}, stopped {out['block_stopped']}, settled "
            f"{out.get('settled')}, collapsed {out['collapsed']}")


def choose_default(reports: dict) -> tuple[str, str]:
    """The slice model that validates better: more checks passed that do not merely restate a
    collapse, then more Table 2 cases held (all six held in PFC2D), then the smaller Table 2
    error (the one quantitative comparison left when no model holds the full-scale outcomes) —
    but only where some Table 2 case held: the displacements of runs that all collapsed rank
    nothing, and the tie goes to the order of config.SLICE_MODELS (DESIGN's B, C, then D)."""
    order = list(SLICE_MODELS)

    def key(m):
        sc = reports[m]["score"]
        held = sc.get("table2_held", 0)
        return sc["passed_not_trivial"], held, -sc["table2_median"] if held else 0.0, -order.index(m)

    best = max(reports, key=key)
    why = "; ".join(f"{m}: {r['score']['passed_not_trivial']} non-trivial of {r['score']['passed']}/{r['score']['of']} "
                    f"checks passed, Table 2 held {r['score'].get('table2_held', 0)}/6, mean median error "
                    f"{r['score']['table2_median']:.0%}"
                    for m, r in reports.items())
    return best, f"{best} validates better ({why})"


def validate(resolution: str = "campaign", seed: int = 0, slice_models=("B", "C"), coarse: str = "tiny",
             run_case=None, progress=None, workers: int = 1, data_dir=None) -> dict:
    """Run every validation case for each slice model with the default (calibrated) material set.
    With workers > 1 the cases go through the campaign runner (process pool) into
    campaigns/validation.csv (rows keyed by case and model hash), so a killed validation resumes."""
    reports = {}
    fitted = calibrated_parameters(data_dir) if run_case is None else {}
    for sm in slice_models:
        if sm not in SLICE_MODELS:
            raise ValueError(f"slice_model={sm!r} is not one of {', '.join(SLICE_MODELS)}")
        param, reached = fitted.get(sm, (None, None))
        cases = plan(resolution, seed, sm, coarse, None if reached else param)
        if run_case is None and workers > 1:
            from embank_design.campaign.runners import make_case_runner

            rows = make_case_runner("validation", workers=workers, data_dir=data_dir)(list(cases.values()))
            results = dict(zip(cases, rows))
        else:
            if run_case is None:
                from embank_design.impact.runner import run_case as run_case
            results = {}
            for n, (key, case) in enumerate(cases.items()):
                if progress is not None:
                    progress(n, len(cases), f"{sm}: {key}")
                results[key] = run_case(case)
        reports[sm] = evaluate(results, resolution, sm, coarse)
        reports[sm]["calibration"] = ("no structure calibration" if reached is None else
                                      "calibrated (target reached)" if reached else
                                      f"best value of a calibration that did NOT reach its target ({param:g})")
    default, why = choose_default(reports)
    rep = dict(reports[default])
    rep["default_slice_model"] = default
    rep["default_reason"] = why
    rep["slice_models"] = reports
    return rep


def write_validation(report: dict, data_dir: Path) -> list[Path]:
    """data/validation/latest.json and the parity chart beside it (PNG + SVG + numbers)."""
    from embank_design.design.basis import write_laws

    out = Path(data_dir) / "validation"
    paths = write_laws(json.loads(json.dumps(report, default=float)), [out / "latest.json"])
    from embank_design.plots.inputs import validation_pairs
    from embank_design.plots.save import save_chart
    from embank_design.plots.style import FULL_WIDTH_IN, apply_style
    from embank_design.plots.validation import plot_parity

    import matplotlib.pyplot as plt

    apply_style()
    pairs = validation_pairs(report)
    fig, ax = plt.subplots(figsize=(FULL_WIDTH_IN * 0.6, FULL_WIDTH_IN * 0.6))
    plot_parity(ax, pairs)
    paths += save_chart(fig, pairs, out, "parity")
    plt.close(fig)
    return paths
