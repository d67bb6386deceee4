"""`embank-design fit`: campaign table → laws.json (group lines, pooled models, critical energies).

Records the provenance the issue asks for: campaign name and content hash, the calibration set
(files under data/calibration/ and their hashes) and the package version.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

from embank_design.design.basis import LAWS_SCHEMA, package_basis_path, write_laws


def file_hash(path: Path, n: int = 16) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:n]


def calibration_set(data_dir: Path) -> dict:
    """Name and hash of every file of the calibrated parameter set (data/calibration/)."""
    cal = Path(data_dir) / "calibration"
    files = sorted(p for p in cal.glob("*") if p.is_file()) if cal.is_dir() else []
    if not files:
        return {"files": [], "note": f"no calibrated parameter set found under {cal}"}
    return {"files": [{"name": p.name, "sha256": file_hash(p)} for p in files]}


def build_laws(table, campaign: str = "", campaign_hash: str = "", calibration: dict | None = None) -> dict:
    """The laws.json content for a campaign table (path, DataFrame or list of rows)."""
    from embank_design import __version__
    from embank_design.design.critical import (REL_TOL, critical_brackets, critical_curves,
                                               fit_critical_models, next_critical_cases)
    from embank_design.design.laws import fit_group_laws
    from embank_design.design.pooled_fit import fit_displacement_models
    from embank_design.design.table import baseline_rows, load_rows

    all_rows = load_rows(table)
    rows = baseline_rows(all_rows)
    if not rows:
        raise ValueError(f"campaign {campaign or table!r} has no usable rows "
                         "(need energy_kJ, mass_kg, sp_over_h on first-impact, no-effect cases)")
    brackets = critical_brackets(rows)
    pending = next_critical_cases(rows)
    return {
        "schema": LAWS_SCHEMA,
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "package_version": __version__,
        "campaign": {"name": campaign, "sha256": campaign_hash, "n_rows": len(all_rows),
                     "n_rows_used": len(rows)},
        "calibration": calibration or {"files": [], "note": "not recorded"},
        "units": {"energy": "kJ", "mass": "kg", "displacement": "m", "ln_m_t": "ln(mass / 1 t)"},
        "groups": fit_group_laws(rows),
        "pooled": fit_displacement_models(rows),
        "critical": {
            "definition": "lowest energy at which a run reached the limit state (collapsed, or "
                          "block not stopped); bracket = [highest holding, lowest failing] energy",
            "rel_tol": REL_TOL,
            "brackets": [b.as_dict() for b in brackets.values()],
            "curves": critical_curves(brackets),
            "models": fit_critical_models(brackets),
            "pending_refinement": [{"mass_kg": q.group[0], "shape": q.group[1],
                                    "sp_over_h": q.group[2], "reinforced": q.group[3],
                                    "next_energy_kJ": q.energy_kJ, "reason": q.reason}
                                   for q in pending],
        },
    }


def seed_findings(laws: dict) -> list[dict]:
    """The seed's findings (§4, Oggeri et al. 2021) read off the fitted laws: (a) displacement
    linear in energy, (b) heavier blocks worse at equal energy, (c) a sphere penetrates deeper and
    fails earlier than a cube of the same mass. Each says whether it holds, and the numbers."""
    import numpy as np

    out = []
    for o in ("uphill_penetration_m", "downhill_displacement_m"):
        r2 = [g["lines"][o]["r2"] for g in laws["groups"] if g["lines"].get(o) and g["lines"][o]["n"] >= 4]
        med = float(np.median(r2)) if r2 else None
        out.append({"name": f"(a) {o} linear in energy per group", "holds": med is not None and med >= 0.8,
                    "value": med, "text": f"median R² {med:.2f} over {len(r2)} groups with 4+ runs" if r2
                    else "no group with 4+ runs"})
    cub = (laws.get("pooled") or {}).get("cubic/reinforced", {}).get("models", {})
    for o in ("uphill_penetration_m", "downhill_displacement_m"):
        m = cub.get(o)
        if not m or "E_kJ*ln_m_t" not in m["terms"]:
            continue
        k = m["terms"].index("E_kJ*ln_m_t")
        c, se = m["coef"][k], float(np.sqrt(m["cov"][k][k]))
        out.append({"name": f"(b) heavier block worse at equal energy ({o})", "holds": c > 2 * se, "value": c,
                    "text": f"pooled cubic coefficient of E·ln(m) {c:.3g} ± {se:.2g} m/kJ "
                            f"({'positive' if c > 0 else 'negative'}: heavier blocks "
                            f"{'more' if c > 0 else 'less'} at equal energy)"})
    by = {(g["mass_kg"], g["shape"], round(g["sp_over_h"], 3), g["reinforced"]): g for g in laws["groups"]}
    crit = {(b["mass_kg"], b["shape"], round(b["sp_over_h"], 3), b["reinforced"]): b
            for b in laws["critical"]["brackets"]}
    for (m_kg, shape, sph, reinf), g in by.items():
        cubic = by.get((m_kg, "cubic", sph, reinf))
        if shape != "spherical" or cubic is None:
            continue
        ls, lc = g["lines"].get("uphill_penetration_m"), cubic["lines"].get("uphill_penetration_m")
        if ls and lc:
            out.append({"name": f"(c) sphere deeper than cube ({m_kg / 1e3:g} t, sp/h {sph:.2f})",
                        "holds": ls["b_m_per_kJ"] > lc["b_m_per_kJ"], "value": ls["b_m_per_kJ"] / lc["b_m_per_kJ"],
                        "text": f"penetration slope sphere {1e3 * ls['b_m_per_kJ']:.3f}, cube "
                                f"{1e3 * lc['b_m_per_kJ']:.3f} mm/kJ"})
        bs, bc = crit.get((m_kg, "spherical", sph, reinf)), crit.get((m_kg, "cubic", sph, reinf))
        if bs and bc and bs.get("estimate_kJ") and bc.get("estimate_kJ"):
            out.append({"name": f"(c) sphere critical earlier than cube ({m_kg / 1e3:g} t, sp/h {sph:.2f})",
                        "holds": bs["estimate_kJ"] < bc["estimate_kJ"], "value": bs["estimate_kJ"] / bc["estimate_kJ"],
                        "text": f"E_crit sphere ~{bs['estimate_kJ']:.0f} kJ ({bs['status']}), cube "
                                f"~{bc['estimate_kJ']:.0f} kJ ({bc['status']})"})
    return out


def model_status() -> dict:
    """The model the campaign ran (the default material set): slice model, its parameter, and
    whether the structure calibration reached MEANO-1 (with the errors when not)."""
    import json

    from embank_design.calibration.calibrate import TARGET
    from embank_design.embankment.materials import calibration_file, default_set

    mats, status = default_set()
    sm = status.get("default_slice_model", "B")
    out = {"slice_model": sm, "fill": status.get("fill"), "structure": status.get("structure"),
           "calibrated": False}
    c = calibration_file()
    fit = (json.loads(c.read_text()).get("slice_models", {}).get(sm) if c is not None else None) or {}
    if fit:
        ach = fit.get("achieved", {})
        out.update(parameter_name=fit.get("parameter_name"), parameter=fit.get("parameter"),
                   calibrated=bool(fit.get("reached")),
                   footprint_m=ach.get("uphill_penetration_m"), bulging_m=ach.get("downhill_displacement_m"),
                   target_footprint_m=TARGET["uphill_penetration_m"],
                   target_bulging_m=TARGET["downhill_displacement_m"])
    return out


def current_rows(csv_path: Path, toml: Path):
    """The campaign's rows of the current model: (DataFrame, model hashes, rows dropped). Rows of
    another model (stale: an older calibration, builder or kernel) are left out of the laws; with
    no grid spec beside the CSV every row is used."""
    import pandas as pd

    table = pd.read_csv(csv_path)
    if not toml.is_file() or "model_hash" not in table:
        return table, [], 0
    from embank_design.campaign.grid import load_campaign
    from embank_design.campaign.rows import current_model_hash

    current = sorted({current_model_hash(p.case) for p in load_campaign(toml).cases})
    fresh = table["model_hash"].astype(str).isin(current)
    return table[fresh].reset_index(drop=True), current, int((~fresh).sum())


def fit_campaign(name: str = "default", data_dir: str | Path = "data", package_copy: bool = True,
                 refine_budget: int = 0, workers: int | None = None,
                 scheduler: str | None = None) -> tuple[dict, list[Path]]:
    """Fit data/campaigns/<name>.csv; write data/laws.json and the packaged basis copy.

    refine_budget : extra DEM runs allowed for the critical-energy bisection before fitting
        (0 = none); they go through the campaign runner and are appended to the same CSV.
    """
    data_dir = Path(data_dir)
    csv_path = data_dir / "campaigns" / f"{name}.csv"
    if not csv_path.is_file():
        raise FileNotFoundError(f"campaign={name!r}: {csv_path} does not exist "
                                "(run `embank-design campaign run` first)")
    refinement = None
    if refine_budget > 0:
        from embank_design.campaign.runners import make_case_runner
        from embank_design.design.critical import refine_critical_energies

        run_cases = make_case_runner(name, workers=workers, scheduler=scheduler, data_dir=data_dir)
        res = refine_critical_energies(csv_path, run_cases, refine_budget)
        refinement = {"budget": refine_budget, "runs": res.runs, "converged": res.converged, "log": res.log}
    toml = data_dir / "campaigns" / f"{name}.toml"
    table, current, n_stale = current_rows(csv_path, toml)
    laws = build_laws(table, name, file_hash(csv_path), calibration_set(data_dir))
    if refinement:
        laws["critical"]["refinement"] = refinement
    if toml.is_file():
        laws["campaign"]["grid_sha256"] = file_hash(toml)
    laws["campaign"]["model_hashes"] = current
    laws["model"] = model_status()
    laws["findings"] = seed_findings(laws)
    laws["campaign"]["n_rows_stale"] = n_stale
    targets = [data_dir / "laws.json"] + ([package_basis_path()] if package_copy else [])
    return laws, write_laws(laws, targets)
