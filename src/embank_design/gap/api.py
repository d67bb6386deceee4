"""What the `gap` commands call: run a diagnosis or the blind check, write JSON, charts, a table."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from embank_design.files import write_text_atomic
from embank_design.gap.observations import read_observations
from embank_design.gap.surrogate import load_surrogate

KINDS = ("all", "measured", "simulated_peer")


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if hasattr(o, "item"):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def gap_dir(data_dir=None) -> Path:
    from embank_design.campaign import paths

    return paths.data_dir(data_dir) / "gap"


def run_diagnose(observed: str, kind: str = "all", surrogate: str | None = None, data_dir=None,
                 resim: int = 0, workers: int = 1, out_dir: str | None = None, name: str | None = None,
                 seed: int = 0, write_data: bool = True, fast: bool = False, model: str = "2d",
                 resolution: str = "campaign", seeds: tuple = (0, 1, 2), scheduler: str | None = None,
                 announce=None) -> tuple[dict, list[Path]]:
    """Diagnose the observations in `observed` (rows of `kind`); returns (result, written files).

    Default: the paired DEM design at the observed conditions (gap/paired.py; `announce(line)`
    is told how many runs it needs and about how long before they start). `fast`: the surrogate
    screen (gap/diagnose.py), whose noise (its cross-validated error) is larger.

    Writes data/gap/<name>.json (name: the file stem, plus the kind) for the report, and under
    `out_dir` the same JSON and the charts.
    """
    if kind not in KINDS:
        raise ValueError(f"kind={kind!r} is not one of {', '.join(KINDS)}")
    obs = read_observations(observed)
    file_notes = list(obs.attrs.get("notes", []))
    if kind != "all":
        obs = obs[obs["kind"] == kind].reset_index(drop=True)
    if fast:
        result = _diagnose_fast(obs, surrogate, data_dir, resim, workers, seed)
    else:
        result = _diagnose_paired(obs, data_dir, workers, seed, model, resolution, seeds, scheduler, announce)
    result["notes"] = file_notes + list(result.get("notes", []))
    name = name or re.sub(r"[^A-Za-z0-9_.-]", "_", Path(observed).stem + ("" if kind == "all" else f"_{kind}"))
    result = {"name": name, "observed": str(observed), "kind": kind, **result}
    result = _jsonable(result)
    written = []
    text = json.dumps(result, indent=1)
    if write_data:
        written.append(write_text_atomic(gap_dir(data_dir) / f"{name}.json", text))
    if out_dir:
        from embank_design.gap.charts import write_charts

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        written.append(write_text_atomic(out / f"{name}.json", text))
        written += write_charts(result, result.get("parity", {}), out)
    return result, written


def _diagnose_fast(obs, surrogate, data_dir, resim, workers, seed) -> dict:
    from embank_design.gap.diagnose import diagnose

    sur = load_surrogate(surrogate, data_dir)
    resimulate = None
    if resim > 0:
        from embank_design.gap.check import runs_dir
        from embank_design.gap.resim import make_resimulator

        resimulate = make_resimulator(resim, sur.resolution, workers, runs_dir(data_dir), sur.ranges["max_time_s"])
    result = diagnose(obs, sur, resimulate=resimulate, seed=seed)
    noise = {k: sur.noise(k) for k in sur.outputs if k in sur.coef}
    result["noise_source"] = "surrogate cross-validated error"
    result["noise_note"] = ("--fast: the surrogate's noise is its cross-validated error ("
                            + ", ".join(f"{k} {v:.2f}" for k, v in noise.items() if k in ("uphill_penetration_m",
                                                                                         "downhill_displacement_m"))
                            + " in log), about twice the DEM's own seed scatter: effects that move an output by "
                              "less than twice that are invisible to it; the default paired design is not")
    result["notes"] = [result["noise_note"]] + list(result.get("notes", []))
    return result


def _diagnose_paired(obs, data_dir, workers, seed, model, resolution, seeds, scheduler, announce) -> dict:
    from embank_design.gap.paired import assemble, plan_design, run_design
    from embank_design.gap.paired_diagnose import diagnose_paired, usable_rows

    used = usable_rows(obs)
    if len(used) == 0:
        return {"n_observations": int(len(obs)), "n_used": 0, "noise_source": "paired seed scatter", "where": [],
                "effects": [], "best_effect": None, "ambiguous": False, "verdict": "insufficient", "competing": [],
                "unexplained": None, "shrink": {"before": None, "after": None, "ratio": None, "interval": None},
                "design": {"n_runs": 0}, "noise_per_row": [],
                "notes": ["no usable observation (known block, reinforced, a measured output or an outcome)"]}
    plan = plan_design(used, resolution, seeds, workers, data_dir, model)
    if announce is not None:
        announce(plan.line())
    rows = run_design(plan, workers, scheduler, data_dir)
    design = assemble(used, plan, rows)
    result = diagnose_paired(obs, design, seed)
    result["design"].update({"n_runs_needed": plan.n_runs, "n_runs_run_now": plan.n_todo,
                             "estimate_s": plan.estimate_s, "per_run_s": plan.per_run_s})
    return result


BLIND_CHECK_KEYS = ("n_trials", "n_dem_trials", "top1_detectable", "wrong_commit_rate", "false_positive_rate",
                    "out_of_library_flagged", "median_shrink", "confusion", "detectability", "model_hash",
                    "n_detectable", "design_targets", "design_targets_met", "surrogate_cv", "simulator",
                    "surrogate_campaign", "seed", "impacts_per_trial")
PAIRED_CHECK_KEYS = ("noise_source", "resolution", "model", "design_runs", "observation_runs", "rows_per_trial",
                     "n_detectable_surrogate_noise", "observation_seeds", "median_shrink_oracle",
                     "median_shrink_noise_ceiling")


def run_blind_check(trials: int, seed: int, surrogate: str | None = None, simulator: str = "surrogate",
                    workers: int = 1, data_dir=None, out: str | None = None, progress=None,
                    impacts: tuple[int, int] | None = None, resolution: str = "campaign", model: str = "2d",
                    scheduler: str | None = None, announce=None, design_seeds=None) -> tuple[dict, Path]:
    """The blind check. simulator 'dem': the paired design on the fixed pool (check.run_check_paired,
    `impacts` (lo, lo): rows a trial draws from the pool; `design_seeds`: its packing seeds, default
    paired.DEFAULT_SEEDS); 'surrogate': the short form."""
    from embank_design.gap.check import ROWS_PER_TRIAL, run_check, run_check_paired
    from embank_design.gap.paired import DEFAULT_SEEDS

    sur = load_surrogate(surrogate, data_dir)
    # under data/gap/check/, apart from the diagnoses in data/gap/*.json that the report reads
    design_seeds = tuple(design_seeds or DEFAULT_SEEDS)
    k_tag = "" if design_seeds == DEFAULT_SEEDS else f"_k{len(design_seeds)}"
    stem = (f"check_{simulator}_paired_{resolution}{k_tag}" if simulator == "dem"
            else f"check_{simulator}_{sur.campaign}")
    path = Path(out) if out else gap_dir(data_dir) / "check" / f"{stem}.json"
    # the DEM trials' pseudo-observations are kept (each can be re-diagnosed); surrogate ones are
    # reproduced in seconds from the seed
    save = path.parent / f"{path.stem}_observations" if simulator == "dem" else None
    from embank_design.gap import truth  # noqa: PLC0415

    if simulator == "dem":
        rows = impacts[0] if impacts else ROWS_PER_TRIAL
        summary = run_check_paired(trials, seed, sur, workers, data_dir, resolution, model, rows_per_trial=rows,
                                   design_seeds=design_seeds,
                                   scheduler=scheduler, progress=progress, save_dir=save, announce=announce)
    else:
        summary = run_check(trials, seed, sur, simulator, workers, data_dir, progress=progress,
                            impacts=impacts or truth.IMPACTS)
        summary["noise_source"] = "surrogate cross-validated error"
    summary = _jsonable(summary)
    summary["observations_dir"] = _relative(save, gap_dir(data_dir).parent) if save else None
    write_text_atomic(path, json.dumps(summary, indent=1))
    if out is None:   # DESIGN §12: the scores under data/gap/blind_check.json, the detail beside
        write_blind_check(summary, path, gap_dir(data_dir))
    return summary, path


def _relative(path: Path, base: Path) -> str:
    """`path` relative to `base` when it lies under it (either may be relative to the working
    directory), else absolute."""
    path, base = Path(path).resolve(), Path(base).resolve()
    return str(path.relative_to(base)) if path.is_relative_to(base) else str(path)


def write_blind_check(summary: dict, detail: Path, folder: Path) -> Path:
    """data/gap/blind_check.json (DESIGN §12 keys plus `noise_source`): the fresh-DEM trials on the
    paired design at the top level (`n_dem_trials` their number); the surrogate short form's
    scores under `surrogate`. A check of one simulator keeps what the file holds of the other."""
    target = folder / "blind_check.json"
    old = json.loads(target.read_text()) if target.is_file() else {}
    short = {k: summary.get(k) for k in BLIND_CHECK_KEYS}
    short.update({k: summary[k] for k in PAIRED_CHECK_KEYS if k in summary})
    short["noise_source"] = summary.get("noise_source")
    short["detail"] = _relative(detail, folder.parent)
    old_is_paired = old.get("noise_source") == "paired seed scatter"
    if summary.get("simulator") == "dem":
        merged = dict(short, n_dem_trials=summary["n_trials"])
        sur_old = old.get("surrogate") if old_is_paired else (
            {k: v for k, v in old.items() if k not in ("dem", "surrogate")} if old else None)
        if sur_old:
            merged["surrogate"] = sur_old
    elif old_is_paired:
        merged = dict(old, surrogate=short)
    else:
        merged = dict(short, n_dem_trials=0)
    write_text_atomic(target, json.dumps(merged, indent=1))
    return target


def diagnosis_lines(r: dict) -> list[str]:
    """Plain-text summary of a diagnosis (the CLI prints it as tables)."""
    if "surrogate" in r:
        src = (f"surrogate {r['surrogate']['campaign']} ({r['surrogate']['resolution']}, {r['surrogate']['n_rows']} "
               f"runs; noise: {r.get('noise_source', 'surrogate cross-validated error')})")
    else:
        dz = r.get("design") or {}
        src = (f"paired DEM design ({dz.get('model', '2d')}, resolution {dz.get('resolution')}, seeds "
               f"{','.join(map(str, dz.get('seeds') or []))}: {dz.get('n_runs')} runs, {dz.get('n_runs_run_now', 0)} "
               f"run now; noise: {r.get('noise_source')})")
    out = [f"gap diagnosis of {r['observed']} ({r['kind']}): {r['n_used']} of {r['n_observations']} rows used; {src}"]
    out += [f"note: {n}" for n in r["notes"]]
    if r.get("noise_per_row"):
        by = {}
        for e in r["noise_per_row"]:
            by.setdefault(e["output"], []).append(e["total_sd"])
        out.append("noise per row (log; seed scatter there + the observation's scatter): " + ", ".join(
            f"{k} {min(v):.2f}-{max(v):.2f}" for k, v in by.items()))
    if r.get("columns_used"):
        out.append(f"columns used: {', '.join(r['columns_used'])}")
    if r.get("decisive_columns"):
        g = r["column_gains"]
        out.append("decision carried by: " + ", ".join(f"{k} ({g[k]['share']:.0%} of the held-out gain, "
                                                       f"{g[k]['n_rows']} rows)" for k in r["decisive_columns"]))
    return out


def print_diagnosis(r: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console()
    for line in diagnosis_lines(r):
        con.print(line)
    t = Table(title="Where: residuals simulated - observed")
    for c in ("output", "regime", "n", "relative", "inside noise"):
        t.add_column(c)
    for f in r["where"]:
        if "mean_relative_residual" in f:
            t.add_row(f["output"], f["bin"], str(f["n"]), f"{f['mean_relative_residual']:+.0%}",
                      "yes" if f["inside_noise"] else "NO")
    con.print(t)
    for f in r["where"]:
        if f.get("regime") in ("location", "collapse", "effect") or f.get("output") == "outcome":
            con.print(f"  {f['text']}")
    sig = (r.get("surrogate") or {}).get("signatures") or {}
    if sig:
        t = Table(title="Effect signatures (surrogate): d ln y per unit dose, and its change with ln E")
        for c in ("effect", "uphill", "uphill x lnE", "downhill", "downhill x lnE"):
            t.add_column(c)
        for n, v in sig.items():
            up, dn = v.get("uphill_penetration_m", {}), v.get("downhill_displacement_m", {})
            t.add_row(n, *(f"{x:+.2f}" if x is not None else "-" for x in
                           (up.get("per_dose"), up.get("x_lnE"), dn.get("per_dose"), dn.get("x_lnE"))))
        con.print(t)
    t = Table(title=f"Which: effects ranked (verdict {r['verdict']})")
    for c in ("effect", "strength", "in prior", "score", "held-out before", "held-out after", "beats baseline"):
        t.add_column(c)
    for e in r["effects"]:
        fmt = lambda v: "-" if v is None else f"{v:.3g}"  # noqa: E731
        t.add_row(e["name"], fmt(e["strength"]), str(e.get("in_prior")), fmt(e["score"]),
                  fmt(e["heldout_error_before"]), fmt(e["heldout_error_after"]), str(e.get("beats_baseline", "-")))
    con.print(t)
    con.print(f"best effect: {r['best_effect']}  ambiguous: {r['ambiguous']}  competing: {', '.join(r['competing']) or '-'}"
              f"  unexplained: {r['unexplained']}")
    if r.get("separating_test"):
        con.print(f"to separate them: {r['separating_test']['text']}")
    s = r["shrink"]
    if s["before"] is not None:
        iv = s["interval"] or [None, None]
        con.print(f"How far ({s['source']}, {s.get('n_cases')} held-out cases): RMS log error {s['before']:.3f} -> "
                  f"{s['after']:.3f}, ratio {s['ratio']:.2f} (90% bootstrap {iv[0]:.2f}-{iv[1]:.2f})"
                  if iv[0] is not None else f"How far: RMS log error {s['before']:.3f} -> {s['after']:.3f}")


def check_lines(s: dict) -> list[str]:
    if s.get("noise_source") == "paired seed scatter":
        return check_lines_paired(s)
    return check_lines_surrogate(s)


def detectability_rows(s: dict) -> list[dict]:
    """The paired check's detectability table flat: effect, strength, energy, the shift over both
    noises side by side."""
    out = []
    for name, by_s in (s.get("detectability") or {}).items():
        for key, by_e in by_s.items():
            for e, v in by_e.items():
                out.append({"effect": name, "strength": v.get("strength"), "energy": e, "output": v.get("output"),
                            "shift_log": v.get("shift_log"), "paired_noise_log": v.get("paired_noise_log"),
                            "surrogate_noise_log": v.get("surrogate_noise_log"),
                            "shift_over_paired_noise": v.get("shift_over_noise"),
                            "shift_over_surrogate_noise": v.get("shift_over_surrogate_noise"),
                            "collapse_p": [v.get("collapse_p_baseline"), v.get("collapse_p_effect")]})
    return out


def check_lines_paired(s: dict) -> list[str]:
    fmt = lambda v, f=".2f": "-" if v is None else format(v, f)  # noqa: E731
    t, met = s.get("design_targets", {}), s.get("design_targets_met", {})
    from embank_design.gap.check import AT_MOST

    def scored(key, label):
        ok = "met" if met.get(key) else "NOT met"
        return f"  {label}: {fmt(s.get(key))} (target {'<=' if key in AT_MOST else '>='} {t.get(key)}: {ok})"

    dz = s.get("design") or {}
    lines = [f"blind check on the paired DEM design: {s['n_trials']} fresh-DEM trials, seed {s['seed']}, model "
             f"{s.get('model')}, resolution {s.get('resolution')}, {s.get('rows_per_trial')} of the pool's "
             f"{len(s.get('pool') or [])} conditions a trial on packing seeds {s.get('observation_seeds')} "
             f"(design seeds {dz.get('seeds')}); {s.get('design_runs')} design runs ({s.get('design_runs_run_now')} "
             f"run now) + {s.get('observation_runs')} observation runs; {s['wall_time_s']:.0f} s",
             f"noise: {s['noise_source']} (median seed scatter of log y: " + ", ".join(
                 f"{k} {v:.2f}" for k, v in (dz.get("seed_scatter_log") or {}).items() if v is not None) + ")",
             f"DESIGN §10 scores ({s.get('n_detectable')} detectable single-effect trials: an output moved by > 2 "
             f"noise or the outcome flipped; {s.get('n_detectable_surrogate_noise')} under the surrogate's noise):",
             scored("top1_detectable", "top-1 on detectable trials"),
             scored("wrong_commit_rate", "wrong committed answers, all trials"),
             scored("false_positive_rate", "false positives, null trials"),
             scored("out_of_library_flagged", "out-of-library flagged"),
             scored("median_shrink", "median held-out shrink, detectable trials"),
             f"    its ceilings (medians over the detectable trials): the truth at its true strength through "
             f"the design {fmt(s.get('median_shrink_oracle'))}; that shift exact, the noise alone left "
             f"{fmt(s.get('median_shrink_noise_ceiling'))}",
             f"  trials by kind: {s['n_by_kind']}",
             "  confusion (true -> predicted):"]
    for tr, row in s["confusion"].items():
        hits = ", ".join(f"{p}: {n}" for p, n in row.items() if n)
        lines.append(f"    {tr}: {hits}")
    lines.append("detectability: |shift| / noise of the most-moved output at the middle of the truth's strengths, "
                 "paired seed scatter vs surrogate noise (each with 20 % measurement scatter)")
    lines.append(f"  {'effect':<19}{'strength':>9}  {'energy':>8}  {'output':<24}{'shift':>7}{'paired':>8}"
                 f"{'surrog.':>8}   collapse p")
    for r in detectability_rows(s):
        lines.append(f"  {r['effect']:<19}{fmt(r['strength'], '+.2f'):>9}  {r['energy']:>8}  {str(r['output']):<24}"
                     f"{fmt(r['shift_log'], '+.2f'):>7}{fmt(r['shift_over_paired_noise'], '.1f'):>8}"
                     f"{fmt(r['shift_over_surrogate_noise'], '.1f'):>8}   {fmt(r['collapse_p'][0])} -> "
                     f"{fmt(r['collapse_p'][1])}")
    lines.append("trials:")
    for r in s.get("trials_detail", []):
        lines.append(f"  {r['trial']:>2} {r['kind']:<8} {', '.join(f'{n}={v:.2f}' for n, v in r['truth'].items()) or '-':<40} "
                     f"-> {r['verdict']:<10} {r['best_effect'] or '-':<19} unexplained {r['unexplained']}, "
                     f"shift/noise {r.get('max_shift_over_noise', 0):.1f} (surrogate noise "
                     f"{r.get('max_shift_over_surrogate_noise', 0):.1f}){', outcome flip' if r.get('outcome_flip') else ''}"
                     + _shrink_text(r))
    return lines


def _shrink_text(r: dict) -> str:
    """A detectable trial's scored shrink beside its two ceilings (gap.check)."""
    from embank_design.gap.check import trial_shrink

    if not r.get("detectable"):
        return ""
    o, c = r.get("oracle_shrink_ratio"), r.get("noise_shrink_ceiling_ratio")
    return (f", shrink {trial_shrink(r):.2f}"
            f" (ceilings {'-' if o is None else format(1.0 - o, '.2f')} design, "
            f"{'-' if c is None else format(1.0 - c, '.2f')} noise)")


def check_lines_surrogate(s: dict) -> list[str]:
    fmt = lambda v: "-" if v is None else f"{v:.2f}"  # noqa: E731
    t, met = s.get("design_targets", {}), s.get("design_targets_met", {})

    from embank_design.gap.check import AT_MOST

    def scored(key, label):
        ok = "met" if met.get(key) else "NOT met"
        return f"  {label}: {fmt(s.get(key))} (target {'<=' if key in AT_MOST else '>='} {t.get(key)}: {ok})"

    lines = [f"blind check: {s['trials']} trials, seed {s['seed']}, simulator {s['simulator']}, surrogate "
             f"{s['surrogate_campaign']} ({s['resolution']}), {s['wall_time_s']:.0f} s",
             f"DESIGN §10 scores ({s.get('n_detectable')} detectable single-effect trials: an output moved by > 2 noise):",
             scored("top1_detectable", "top-1 on detectable trials"),
             scored("wrong_commit_rate", "wrong committed answers, all trials"),
             scored("false_positive_rate", "false positives, null trials"),
             scored("out_of_library_flagged", "out-of-library flagged"),
             scored("median_shrink", "median held-out shrink, detectable trials"),
             "  surrogate's own 5-fold CV error of log y (its residual scatter): " + ", ".join(
                 f"{o.replace('_m', '')} {v['cv_rms_log']:.3f} ({v['noise_log']:.3f})"
                 for o, v in (s.get("surrogate_cv") or {}).items() if v.get("cv_rms_log") is not None),
             "  detectability (shift / noise at the truth's middle strength, by energy): " + "; ".join(
                 f"{n} " + ", ".join(f"{e} {v['shift_over_noise']:.1f}" for e, v in row.items() if e != "strength")
                 for n, row in (s.get("detectability") or {}).items()),
             "details (issue-8 scores):",
             f"  trials by kind: {s['n_by_kind']}",
             f"  top-1 single effect: {fmt(s['top1_single'])} (target >= 0.8), top-2: {fmt(s['top2_single'])}, "
             f"ambiguous: {fmt(s['ambiguous_rate_single'])}",
             f"  top-1 on detectable single effects (SNR >= {s['detectable_snr']:g}, n = {s['n_single_detectable']}): "
             f"{fmt(s['top1_single_detectable'])}",
             "  top-1 by effect (median SNR): " + ", ".join(
                 f"{n} {fmt(v)} ({s['median_snr_by_effect'][n]:.1f})" for n, v in s["top1_by_effect"].items()),
             f"  two effects: best is one of them {fmt(s['top1_two_effects'])}, both in top 2 {fmt(s['top2_two_effects'])}",
             f"  false 'effect found' on no-effect trials: {fmt(s['false_positive_rate'])} (target <= 0.1)",
             f"  out-of-library flagged unexplained: {fmt(s['outside_flagged_unexplained'])}",
             f"  median held-out shrink when right: {fmt(s['median_shrink_correct'])} (target >= 0.4; RMS log error), "
             f"{fmt(s['median_shrink_correct_robust'])} (median absolute log error)",
             "  median shrink by effect: " + ", ".join(f"{n} {fmt(v)}" for n, v in s["median_shrink_correct_by_effect"].items()),
             f"  strength recovery: median |error| / range = {fmt(s['strength_recovery_median_abs_error'])}",
             "  confusion (true -> predicted):"]
    for t, row in s["confusion"].items():
        hits = ", ".join(f"{p}: {n}" for p, n in row.items() if n)
        lines.append(f"    {t}: {hits}")
    return lines
