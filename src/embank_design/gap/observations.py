"""Observation tables (shared/data/README.md schema) read into the conditions the gap model uses.

One row per impact. Blank = unknown. Any two of energy, mass, velocity fix the third; a missing
impact height is taken as the DESIGN §6 default (3.0 m, the seed's layers 5-6) and noted; sp is the
geometry's thickness at the impact height (the case the DEM simulates); a reported
`thickness_at_impact_m` that disagrees by more than 10 % is kept as `thickness_reported_m` and noted
(Meano: 1.2 m reported, while the reported geometry has a 1.43 m crest; DESIGN §4).

Optional columns beyond the schema: `n_layers` (default height/0.6 m, the seed's 0.6 m layers) and
`measurement_scatter` — relative 1-sigma scatter of the measured
displacements [-]. Default by kind: 0.20 for full-scale tests (footprints measured by tape on a
deformed face), 0.10 for another code's result (`simulated_peer`, read from a paper's table).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from embank_design.config import BlockSpec, GeometrySpec, SpecError

OUTPUTS = ("uphill_penetration_m", "downhill_displacement_m")  # what full-scale tests measure
DEFAULT_IMPACT_HEIGHT_M = 3.0
DEFAULT_SCATTER = {"measured": 0.20, "simulated_peer": 0.10}
SCHEMA = ("test_id", "source", "kind", "energy_kJ", "mass_kg", "velocity_m_s", "shape", "block_size_m",
          "height_m", "crest_width_m", "base_width_m", "uphill_face_deg", "downhill_face_deg",
          "impact_height_m", "thickness_at_impact_m", "reinforced", "impact_number",
          "uphill_penetration_m", "downhill_displacement_m", "crack_opening_mm", "outcome", "notes")
# optional signatures beyond the two displacements (DESIGN §10; shared/data/README.md)
SIGNATURES = ("impact_force_kN", "impact_duration_s", "crest_settlement_m")
EXTRA_COLUMNS = ("n_layers", "measurement_scatter") + SIGNATURES
KINDS = ("measured", "simulated_peer")
OUTCOMES = ("stopped", "collapsed", "passed")
# valid values of the numeric columns: (low, high, low open?) — blank is always allowed
LIMITS = {
    "energy_kJ": (0.0, 1e6, True), "mass_kg": (0.0, 1e6, True), "velocity_m_s": (0.0, 100.0, True),
    "block_size_m": (0.0, 20.0, True), "height_m": (0.0, 50.0, True), "crest_width_m": (0.0, 50.0, True),
    "base_width_m": (0.0, 200.0, True), "uphill_face_deg": (0.0, 90.0, True),
    "downhill_face_deg": (0.0, 90.0, True), "impact_height_m": (0.0, 50.0, True),
    "thickness_at_impact_m": (0.0, 200.0, True), "impact_number": (1.0, 100.0, False),
    "uphill_penetration_m": (0.0, 50.0, False), "downhill_displacement_m": (0.0, 100.0, False),
    "crack_opening_mm": (0.0, 1e4, False), "n_layers": (1.0, 200.0, False),
    "measurement_scatter": (0.0, 2.0, True), "impact_force_kN": (0.0, 1e6, False),
    "impact_duration_s": (0.0, 10.0, True), "crest_settlement_m": (0.0, 50.0, False),
}


def _num(v) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return math.nan
    return f


def _bool(v, default: bool = True) -> bool:
    if isinstance(v, bool):
        return v
    t = str(v).strip().lower()
    if t in ("true", "1", "yes", "1.0"):
        return True
    if t in ("false", "0", "no", "0.0"):
        return False
    return default


def read_observations(path: str | Path) -> pd.DataFrame:
    """Read an observation CSV; raises FileNotFoundError / SpecError (bad columns) with one line."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"observed={str(path)!r}: no such file")
    table = pd.read_csv(path, dtype=str, keep_default_na=False)
    missing = [c for c in ("test_id", "energy_kJ", "mass_kg", "velocity_m_s") if c not in table.columns]
    if missing:
        raise SpecError(f"observed={str(path)!r} lacks column(s) {', '.join(missing)}; "
                        f"valid columns: {', '.join(SCHEMA)}")
    if len(table) == 0:
        raise SpecError(f"observed={str(path)!r} has a header but no data rows; give at least one impact "
                        "(one row a test)")
    check_rows(table, str(path))
    obs = normalise(table)
    unknown = [c for c in table.columns if c not in SCHEMA + EXTRA_COLUMNS]
    obs.attrs["notes"] = [f"unknown column(s) ignored: {', '.join(unknown)}"] if unknown else []
    return obs


def check_rows(table: pd.DataFrame, where: str = "observed") -> None:
    """Refuse what no test can have produced, naming the row and the column (SpecError): a value
    that is not a number, out of LIMITS, an unknown shape, kind or outcome, a row whose block is
    without a block energy (neither energy nor mass and velocity; energy alone is kept, as an
    incomplete row), an impact above the embankment."""
    for k, r in table.reset_index(drop=True).iterrows():
        at = f"{where} row {k + 1} (test_id {str(r.get('test_id', '')).strip() or '?'})"
        val = {}
        for col, (lo, hi, low_open) in LIMITS.items():
            text = str(r.get(col, "")).strip()
            if not text:
                continue
            v = _num(text)
            if math.isnan(v):
                raise SpecError(f"{at}: {col}={text!r} is not a number")
            if v < lo or v > hi or (low_open and v == lo):
                raise SpecError(f"{at}: {col}={text} is outside the valid range {'(' if low_open else '['}{lo:g}, {hi:g}]")
            val[col] = v
        for col, choices in (("shape", ("cubic", "spherical")), ("kind", KINDS), ("outcome", OUTCOMES),
                             ("reinforced", ("true", "false", "1", "0", "yes", "no", "1.0", "0.0"))):
            text = str(r.get(col, "")).strip()
            if text and text.lower() not in choices:
                raise SpecError(f"{at}: {col}={text!r} is not one of {', '.join(choices)}")
        if "energy_kJ" not in val and not ("mass_kg" in val and "velocity_m_s" in val):
            raise SpecError(f"{at}: no block energy: give energy_kJ, or mass_kg and velocity_m_s")
        if "impact_height_m" in val and "height_m" in val and val["impact_height_m"] > val["height_m"]:
            raise SpecError(f"{at}: impact_height_m={val['impact_height_m']:g} is above height_m={val['height_m']:g}")


def normalise(table: pd.DataFrame) -> pd.DataFrame:
    """Conditions in SI plus the observed outputs, one row per impact, with notes on derivations."""
    rows = []
    for _, r in table.iterrows():
        note = []
        e = _num(r.get("energy_kJ")) * 1e3
        m, v = _num(r.get("mass_kg")), _num(r.get("velocity_m_s"))
        if math.isnan(m) and not math.isnan(e) and not math.isnan(v):
            m = 2.0 * e / v**2
        if math.isnan(v) and not math.isnan(e) and not math.isnan(m):
            v = math.sqrt(2.0 * e / m)
        if not math.isnan(m) and not math.isnan(v):
            e_mv = 0.5 * m * v * v
            if not math.isnan(e) and abs(e_mv - e) > 0.05 * e:
                note.append(f"energy {e / 1e3:g} kJ disagrees with mass and velocity ({e_mv / 1e3:.0f} kJ): "
                            "mass and velocity used")
            e = e_mv
        shape = (r.get("shape") or "cubic").strip() or "cubic"
        g = _geometry(r)
        h = _num(r.get("impact_height_m"))
        if math.isnan(h):
            h = DEFAULT_IMPACT_HEIGHT_M
            note.append(f"impact height unknown: {h:g} m assumed (DESIGN §6)")
        sp_reported = _num(r.get("thickness_at_impact_m"))
        sp = g.thickness_at(min(h, g.height_m))   # what the DEM simulates at this point
        if not math.isnan(sp_reported) and abs(sp_reported - sp) > 0.1 * sp:
            note.append(f"reported thickness at impact {sp_reported:g} m differs from the geometry's "
                        f"{sp:.2f} m at {h:g} m: the geometry's value is used (the simulated case)")
        kind = (r.get("kind") or "measured").strip() or "measured"
        scatter = _num(r.get("measurement_scatter"))
        if math.isnan(scatter):
            scatter = DEFAULT_SCATTER.get(kind, 0.2)
        size = _num(r.get("block_size_m"))
        if math.isnan(size) and not math.isnan(m):
            size = BlockSpec(mass_kg=min(max(m, 50.0), 1e5), velocity_m_s=max(v, 1.0), shape=shape).size_m
        outcome = (r.get("outcome") or "").strip()
        row = {
            "test_id": r.get("test_id", ""), "source": (r.get("source") or "unknown").strip() or "unknown",
            "kind": kind, "energy_J": e, "mass_kg": m, "velocity_m_s": v, "shape": shape,
            "block_size_m": size, "impact_height_m": h, "sp_m": sp, "sp_over_h": sp / h,
            "thickness_reported_m": sp_reported,
            "reinforced": _bool(r.get("reinforced", "true")),
            "impact_number": int(_num(r.get("impact_number")) if not math.isnan(_num(r.get("impact_number"))) else 1),
            "measurement_scatter": scatter, "outcome": outcome,
            "collapsed": {"collapsed": True, "passed": True, "stopped": False}.get(outcome),
            "notes": "; ".join(note),
            "height_m": g.height_m, "base_width_m": g.base_width_m, "uphill_face_deg": g.uphill_face_deg,
            "downhill_face_deg": g.downhill_face_deg, "n_layers": g.n_layers,
        }
        for k in OUTPUTS + SIGNATURES:
            row[k] = _num(r.get(k))
        row["complete"] = bool(not math.isnan(e) and not math.isnan(m) and not math.isnan(v))
        rows.append(row)
    return pd.DataFrame(rows)


def _geometry(r) -> GeometrySpec:
    h = _num(r.get("height_m"))
    h = 4.2 if math.isnan(h) else h
    up = _num(r.get("uphill_face_deg"))
    dn = _num(r.get("downhill_face_deg"))
    up = 67.0 if math.isnan(up) else up
    dn = up if math.isnan(dn) else dn
    nl = _num(r.get("n_layers"))
    nl = max(1, round(h / 0.6)) if math.isnan(nl) else int(nl)
    base, crest = _num(r.get("base_width_m")), _num(r.get("crest_width_m"))
    if not math.isnan(base):
        return GeometrySpec(height_m=h, base_width_m=base, uphill_face_deg=up, downhill_face_deg=dn, n_layers=nl)
    if not math.isnan(crest):
        return GeometrySpec.from_crest(h, crest, up, dn, nl)
    return GeometrySpec(height_m=h, uphill_face_deg=up, downhill_face_deg=dn, n_layers=nl)


def usable(obs: pd.DataFrame) -> pd.DataFrame:
    """Rows the diagnosis can use: known block, reinforced, at least one observed output."""
    has_out = np.zeros(len(obs), bool)
    for k in OUTPUTS:
        has_out |= np.isfinite(obs[k].to_numpy(float)) & (obs[k].to_numpy(float) > 0)
    return obs[obs["complete"].to_numpy(bool) & obs["reinforced"].to_numpy(bool) & has_out].reset_index(drop=True)


def to_csv_rows(obs: pd.DataFrame) -> pd.DataFrame:
    """Back to the observation schema (for pseudo-observations handed to `diagnose`)."""
    out = pd.DataFrame({
        "test_id": obs["test_id"], "source": obs["source"], "kind": obs.get("kind", "measured"),
        "energy_kJ": obs["energy_J"] / 1e3, "mass_kg": obs["mass_kg"], "velocity_m_s": obs["velocity_m_s"],
        "shape": obs["shape"], "block_size_m": obs["block_size_m"], "height_m": obs["height_m"], "crest_width_m": "",
        "base_width_m": obs["base_width_m"], "uphill_face_deg": obs["uphill_face_deg"],
        "downhill_face_deg": obs["downhill_face_deg"], "n_layers": obs["n_layers"],
        "impact_height_m": obs["impact_height_m"], "thickness_at_impact_m": obs["sp_m"],
        "reinforced": "true", "impact_number": obs.get("impact_number", 1),
        "uphill_penetration_m": obs["uphill_penetration_m"], "downhill_displacement_m": obs["downhill_displacement_m"],
        "crack_opening_mm": "", "outcome": "", "notes": "",
        "measurement_scatter": obs["measurement_scatter"],
    })
    return out
