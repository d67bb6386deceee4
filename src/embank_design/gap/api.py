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
                 seed: int = 0, write_data: bool = True) -> tuple[dict, list[Path]]:
    """Diagnose the observations in `observed` (rows of `kind`); returns (result, written files).

    Writes data/gap/<name>.json (name: the file stem, plus the kind) for the report, and under
    `out_dir` the same JSON and the three charts.
    """
    from embank_design.gap.diagnose import diagnose

    if kind not in KINDS:
        raise ValueError(f"kind={kind!r} is not one of {', '.join(KINDS)}")
    obs = read_observations(observed)
    file_notes = list(obs.attrs.get("notes", []))
    if kind != "all":
        obs = obs[obs["kind"] == kind].reset_index(drop=True)
    sur = load_surrogate(surrogate, data_dir)
    resimulate = None
    if resim > 0:
        from embank_design.gap.resim import make_resimulator

        from embank_design.gap.check import runs_dir

        resimulate = make_resimulator(resim, sur.resolution, workers, runs_dir(data_dir), sur.ranges["max_time_s"])
    result = diagnose(obs, sur, resimulate=resimulate, seed=seed)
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


BLIND_CHECK_KEYS = ("n_trials", "n_dem_trials", "top1_detectable", "wrong_commit_rate", "false_positive_rate",
                    "out_of_library_flagged", "median_shrink", "confusion", "detectability", "model_hash",
                    "n_detectable", "design_targets", "design_targets_met", "surrogate_cv", "simulator",
                    "surrogate_campaign", "seed", "impacts_per_trial")


def run_blind_check(trials: int, seed: int, surrogate: str | None = None, simulator: str = "surrogate",
                    workers: int = 1, data_dir=None, out: str | None = None, progress=None,
                    impacts: tuple[int, int] | None = None) -> tuple[dict, Path]:
    from embank_design.gap.check import run_check

    sur = load_surrogate(surrogate, data_dir)
    # under data/gap/check/, apart from the diagnoses in data/gap/*.json that the report reads
    path = Path(out) if out else gap_dir(data_dir) / "check" / f"check_{simulator}_{sur.campaign}.json"
    # the DEM trials' pseudo-observations are kept (each can be re-diagnosed); surrogate ones are
    # reproduced in seconds from the seed
    save = path.parent / f"{path.stem}_observations" if simulator == "dem" else None
    from embank_design.gap import truth  # noqa: PLC0415

    summary = _jsonable(run_check(trials, seed, sur, simulator, workers, data_dir, progress=progress,
                                  save_dir=save, impacts=impacts or truth.IMPACTS))
    summary["observations_dir"] = str(save.relative_to(gap_dir(data_dir).parent)) if save else None
    write_text_atomic(path, json.dumps(summary, indent=1))
    if out is None:   # DESIGN §12: the scores under data/gap/blind_check.json, the detail beside
        write_blind_check(summary, path, gap_dir(data_dir))
    return summary, path


def write_blind_check(summary: dict, detail: Path, folder: Path) -> Path:
    """data/gap/blind_check.json: the surrogate trials' scores at the top level, the fresh-DEM
    trials' scores (reported separately, #13) under `dem`, `n_dem_trials` their number. A
    check of one simulator keeps what the file holds of the other."""
    target = folder / "blind_check.json"
    old = json.loads(target.read_text()) if target.is_file() else {}
    short = {k: summary.get(k) for k in BLIND_CHECK_KEYS}
    short["detail"] = str(detail.relative_to(folder.parent))
    if summary.get("simulator") == "dem":
        merged = {k: v for k, v in old.items() if k != "dem"} or {k: None for k in BLIND_CHECK_KEYS}
        merged["n_dem_trials"] = summary["n_trials"]
        merged["dem"] = short
    else:
        merged = dict(short, n_dem_trials=old.get("n_dem_trials", 0))
        if "dem" in old:
            merged["dem"] = old["dem"]
    write_text_atomic(target, json.dumps(merged, indent=1))
    return target


def diagnosis_lines(r: dict) -> list[str]:
    """Plain-text summary of a diagnosis (the CLI prints it as tables)."""
    out = [f"gap diagnosis of {r['observed']} ({r['kind']}): {r['n_used']} of {r['n_observations']} rows used; "
           f"surrogate {r['surrogate']['campaign']} ({r['surrogate']['resolution']}, {r['surrogate']['n_rows']} runs)"]
    out += [f"note: {n}" for n in r["notes"]]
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
        if f.get("regime") in ("location", "collapse"):
            con.print(f"  {f['text']}")
    sig = r["surrogate"].get("signatures") or {}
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
