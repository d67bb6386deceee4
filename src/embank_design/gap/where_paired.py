"""Where the gap lies, from the set's own paired runs (DESIGN §10 question 1, issue 26).

Every finding is computed from this observation set and its designed runs, nothing is fixed text:

- residuals (simulated − observed, log and relative) per reported output and regime bin, against
  the noise of those rows (seed scatter there ⊕ the observations' scatter);
- outcomes: the reported outcome of each row against the baseline runs' outcomes there;
- the simulated response at the rows (baseline runs): which part of the section and which phase
  carry the gap of each output beyond the noise (peak vs residual footprint, height of the
  largest bulge, geogrid and facing bonds broken, energy split between friction, damping and bond
  breakage), and how the leading effect changes them (which outputs it moves, by how many sigma).
"""

from __future__ import annotations

import math

import numpy as np

from embank_design.gap.paired import OUTCOME_CLASSES
from embank_design.gap.where import Z_NOISE, regimes

PART = {"uphill_penetration_m": "uphill face / fill under the block",
        "downhill_displacement_m": "downhill face",
        "crest_settlement_m": "crest",
        "impact_force_kN": "block-fill contact",
        "impact_duration_s": "block-fill contact"}
PHASE = {"uphill_penetration_m": "loading (penetration) and after it",
         "downhill_displacement_m": "transmission (thrust through the core to the downhill face)",
         "crest_settlement_m": "after the impact (settlement of the crest)",
         "impact_force_kN": "loading (the force peak)",
         "impact_duration_s": "loading (the contact time)"}
ENERGY = ("energy_friction", "energy_damping", "energy_bond_breakage", "energy_side_shear")


def paired_where(d, name: str | None, strength: float | None) -> list[dict]:
    out = residual_findings(d)
    out += outcome_findings(d)
    out += location_findings(d, out)
    if name is not None and strength is not None:
        out += effect_findings(d, name, strength)
    return out


def residual_findings(d) -> list[dict]:
    out = []
    obs = d.obs
    for k in d.outputs:
        ok = np.isfinite(d.y[k]) & np.isfinite(d.base[k])
        if not ok.any():
            continue
        for regime, label, mask in [("all", "all observations", np.ones(d.n, bool))] + regimes(obs):
            m = mask & ok
            if not m.any():
                continue
            r = d.base[k][m] - d.y[k][m]
            se = math.sqrt(float(np.sum(d.sigma[k][m] ** 2))) / m.sum()
            mean = float(np.mean(r))
            inside = abs(mean) <= Z_NOISE * se
            rel = float(math.exp(mean) - 1.0)
            out.append({"output": k, "regime": regime, "bin": label, "n": int(m.sum()), "source": "paired DEM design",
                        "mean_log_residual": mean, "mean_relative_residual": rel, "noise_log": se,
                        "inside_noise": bool(inside),
                        "text": f"{k} {label}: the DEM (mean of {len(d.design.seeds)} seeds) "
                                f"{'over' if mean > 0 else 'under'}-predicts by {abs(rel):.0%} (n={int(m.sum())})"
                                + (" - inside the noise" if inside else f" - beyond the noise (±{Z_NOISE * se:.2f} in log)")})
    return out


def outcome_findings(d) -> list[dict]:
    p = d.design.outcome_p(None, [0.0])[0]
    known = d.outcome >= 0
    out = []
    if not known.any():
        return out
    sim = np.argmax(p, axis=1)
    agree = int(np.sum(sim[known] == d.outcome[known]))
    obs_counts = {c: int(np.sum(d.outcome == i)) for i, c in enumerate(OUTCOME_CLASSES)}
    sim_counts = {c: int(np.sum(d.design.outcome_counts[None][0][:, i])) for i, c in enumerate(OUTCOME_CLASSES)}
    rows = [str(d.obs["test_id"].iloc[i]) for i in np.nonzero(known & (sim != d.outcome))[0]]
    out.append({"output": "outcome", "regime": "all", "bin": "limit state", "n": int(known.sum()),
                "source": "paired DEM design", "inside_noise": agree == int(known.sum()),
                "observed": obs_counts, "simulated_runs": sim_counts, "disagreeing_rows": rows,
                "text": f"outcome: reported {_counts(obs_counts)} on {int(known.sum())} rows; the baseline runs "
                        f"({len(d.design.seeds)} seeds a row) {_counts(sim_counts)}; the most likely simulated "
                        f"outcome agrees on {agree} of {int(known.sum())} rows"
                        + (f" (not on {', '.join(rows)})" if rows else "")})
    if d.after_collapse:
        out.append({"output": "outcome", "regime": "collapse", "bin": "after collapse", "n": len(d.after_collapse),
                    "source": "observations", "inside_noise": None,
                    "text": f"{len(d.after_collapse)} displacement value(s) reported after a collapse "
                            f"({', '.join(sorted({a['test_id'] for a in d.after_collapse}))}): kept out of the fit"})
    return out


def _counts(c: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in c.items() if v) or "none"


def _resp(d, col: str) -> np.ndarray | None:
    v = d.design.base_response.get(col)
    return None if v is None else np.asarray(v, float)


def location_findings(d, residual: list[dict]) -> list[dict]:
    """Part of the section and phase of the impact carrying each output's overall gap."""
    out = []
    overall = {f["output"]: f for f in residual if f["regime"] == "all" and f["output"] in PART}
    for k, f in overall.items():
        if f["inside_noise"]:
            continue
        rows = np.isfinite(d.y[k]) & np.isfinite(d.base[k])
        sign = "too large" if f["mean_log_residual"] > 0 else "too small"
        bits = []
        if k == "uphill_penetration_m":
            peak = _resp(d, "uphill_penetration_peak_m")
            if peak is not None and np.isfinite(peak[rows]).any():
                pk = float(np.nanmedian(peak[rows]))
                res = float(np.nanmedian(np.exp(d.base[k][rows])))
                bits.append(f"simulated peak {pk:.2f} m vs residual {res:.2f} m"
                            + (" (the face keeps moving after the block stops: post-impact slump)" if res > 1.05 * pk
                               else " (elastic rebound after the peak)" if res < 0.8 * pk else ""))
        if k == "downhill_displacement_m":
            zh = _resp(d, "downhill_displacement_height_m")
            if zh is not None and np.isfinite(zh[rows]).any():
                bits.append(f"largest simulated bulge at {float(np.nanmedian(zh[rows])):.2f} m above the base")
        gb, fb = _resp(d, "broken_bonds_geogrid"), _resp(d, "broken_bonds_facing")
        if gb is not None:
            bits.append(f"geogrid bonds broken {float(np.nanmedian(gb[rows])):.0f}, facing "
                        f"{float(np.nanmedian(fb[rows])) if fb is not None else float('nan'):.0f} per run")
        e = {c: _resp(d, c) for c in ENERGY}
        if all(v is not None for v in e.values()):
            tot = sum(np.nan_to_num(v[rows]) for v in e.values())
            share = {c: float(np.median(np.nan_to_num(v[rows]) / np.maximum(tot, 1e-9))) for c, v in e.items()}
            bits.append("dissipation " + ", ".join(f"{c.replace('energy_', '')} {s:.0%}" for c, s in share.items()))
        out.append({"output": k, "regime": "location", "bin": "simulated response (baseline runs)",
                    "part": PART[k], "phase": PHASE[k], "n": int(rows.sum()), "inside_noise": False,
                    "source": "paired DEM design", "mean_log_residual": f["mean_log_residual"],
                    "text": f"{PART[k]}, {PHASE[k]}: the simulated {k} is {sign}; " + "; ".join(bits)})
    return out


def effect_findings(d, name: str, strength: float) -> list[dict]:
    """Which outputs the leading effect moves at these rows, in sigma, and how it changes the
    simulated response (parts and phases)."""
    moved = []
    for k in d.outputs:
        sh = d.design.delta(k, name, [strength])[0]
        z = sh / d.sigma[k]
        if np.isfinite(z).any():
            moved.append((k, float(np.nanmedian(sh)), float(np.nanmax(np.abs(z)))))
    moved.sort(key=lambda m: -m[2])
    changes = []
    for col in ("uphill_penetration_peak_m", "downhill_displacement_height_m", "broken_bonds_geogrid",
                "broken_bonds_facing") + ENERGY:
        if col not in d.design.response:
            continue
        b, a = _resp(d, col), d.design.response_at(col, name, strength)
        if b is None or not (np.isfinite(a).any() and np.isfinite(b).any()):
            continue
        bm, am = float(np.nanmedian(b)), float(np.nanmedian(a))
        if abs(am - bm) > 0.1 * max(abs(bm), 1e-9):
            changes.append(f"{col} {bm:.3g} -> {am:.3g}")
    p0 = d.design.outcome_p(None, [0.0])[0][:, 1]
    p1 = d.design.outcome_p(name, [strength])[0][:, 1]
    text = (f"{name} at {strength:.3g} on these rows moves " +
            ", ".join(f"{k} by {m:+.2f} in log (up to {z:.1f} sigma; {PART.get(k, '')})" for k, m, z in moved[:3])
            + f"; collapse probability {float(np.mean(p0)):.2f} -> {float(np.mean(p1)):.2f}"
            + (f"; simulated response: {', '.join(changes)}" if changes else ""))
    return [{"output": "all", "regime": "effect", "bin": name, "n": d.n, "inside_noise": None,
             "source": "paired DEM design", "moved": [{"output": k, "median_shift_log": m, "max_sigma": z}
                                                      for k, m, z in moved], "text": text}]
