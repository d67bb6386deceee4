"""One campaign row per case: inputs from the CaseSpec + outputs from the case function.

Columns are `impact.schema.CAMPAIGN_COLUMNS`. Values are normalised to plain Python types (numpy
scalars from the solver become float/int/bool) so that a row read back from the CSV equals the row
that was written (floats are written with `repr`, which round-trips exactly).
"""

from __future__ import annotations

from embank_design import config, units
from embank_design.impact.schema import CAMPAIGN_COLUMNS, OUTPUT_KEYS

STR_COLUMNS = frozenset({"case_id", "spec_hash", "model_hash", "shape", "resolution", "effects", "slice_model",
                         "ended_by", "solver_version"})
BOOL_COLUMNS = frozenset({"reinforced", "block_stopped", "collapsed", "settled"})
INT_COLUMNS = frozenset({
    "n_layers", "seed", "impact_number", "broken_bonds_geogrid", "broken_bonds_facing",
    "ruptured_layers", "n_disks", "n_steps",
})


class RowError(ValueError):
    """A case function returned a result that cannot become a campaign row."""


def format_effects(effects: tuple[tuple[str, float], ...]) -> str:
    """'name=strength;name=strength' (sorted by name, strength 0 dropped), '' when none."""
    return ";".join(f"{n}={s:g}" for n, s in sorted(effects) if s != 0.0)


def parse_effects(text: str) -> tuple[tuple[str, float], ...]:
    """Inverse of `format_effects`."""
    if not text:
        return ()
    pairs = []
    for item in text.split(";"):
        name, _, strength = item.partition("=")
        pairs.append((name.strip(), float(strength)))
    return tuple(sorted(pairs))


def geometry_label(geometry: config.GeometrySpec) -> str:
    """Short descriptor of a geometry for case ids: 'H4.2-B5-67x67-L7' [m, m, deg, deg, -]."""
    g = geometry
    return (f"H{g.height_m:g}-B{g.base_width_m:.4g}-{g.uphill_face_deg:g}x{g.downhill_face_deg:g}"
            f"-L{g.n_layers}")


def make_case_id(shape: str, mass_kg: float, energy_kJ: float, impact_height_m: float,
                 geometry: str, reinforced: bool, seed: int, resolution: str = "campaign",
                 effects: tuple[tuple[str, float], ...] = (), impact_number: int = 1) -> str:
    """Human-readable id, e.g. 'cub-m8700-E1000-h3-meano-R-s0'.

    mass_kg [kg], energy_kJ [kJ] (rounded to 0.1 kJ), impact_height_m [m]; 'R'/'U' = reinforced or
    not; suffixes only for non-defaults: effects '+name=strength', '-n2' impact number,
    '-tiny'/'-paper' resolution.
    """
    parts = [shape[:3], f"m{mass_kg:g}", f"E{round(energy_kJ, 1):g}", f"h{impact_height_m:g}",
             geometry, "R" if reinforced else "U", f"s{seed}"]
    cid = "-".join(parts)
    fx = format_effects(effects)
    if fx:
        cid += "+" + fx.replace(";", "+")
    if impact_number != 1:
        cid += f"-n{impact_number}"
    if resolution != "campaign":
        cid += f"-{resolution}"
    return cid


def case_id(case: config.CaseSpec, geometry_name: str | None = None) -> str:
    """`make_case_id` of a CaseSpec; the geometry is named `geometry_name` or by its descriptor."""
    emb, blk = case.embankment, case.block
    return make_case_id(blk.shape, blk.mass_kg, units.J_to_kJ(blk.energy_J), case.impact_height_m,
                        geometry_name or geometry_label(emb.geometry), emb.reinforced, case.seed,
                        emb.resolution, case.effects, case.impact_number)


def current_model_hash(case: config.CaseSpec) -> str:
    """`impact.provenance.case_model_hash` (imported here: it pulls in the solver's modules)."""
    from embank_design.impact.provenance import case_model_hash

    return case_model_hash(case)


def input_columns(case: config.CaseSpec, cid: str, model_hash: str | None = None) -> dict:
    """The input columns of a row (engineering units where the column name says so); the model
    hash is computed from the case unless given."""
    g, emb, blk = case.embankment.geometry, case.embankment, case.block
    return {
        "case_id": cid,
        "spec_hash": config.spec_hash(case),
        "model_hash": model_hash or current_model_hash(case),
        "energy_kJ": round(units.J_to_kJ(blk.energy_J), 6),
        "mass_kg": float(blk.mass_kg),
        "velocity_m_s": float(blk.velocity_m_s),
        "shape": blk.shape,
        "block_size_m": blk.size_m,
        "impact_height_m": float(case.impact_height_m),
        "thickness_at_impact_m": g.thickness_at(case.impact_height_m),
        "sp_over_h": case.sp_over_h,
        "height_m": float(g.height_m),
        "base_width_m": float(g.base_width_m),
        "crest_width_m": g.crest_width_m,
        "uphill_face_deg": float(g.uphill_face_deg),
        "downhill_face_deg": float(g.downhill_face_deg),
        "n_layers": g.n_layers,
        "reinforced": bool(emb.reinforced),
        "resolution": emb.resolution,
        "seed": int(case.seed),
        "effects": format_effects(case.effects),
        "impact_number": int(case.impact_number),
        "slice_model": case.slice_model,
        "slice_parameter": None,      # the run's effective value, from its outputs
    }


def _typed(column: str, value):
    if column in STR_COLUMNS:
        return "" if value is None else str(value)
    if value is None:
        return None
    if column in BOOL_COLUMNS:
        return bool(value)
    if column in INT_COLUMNS:
        return int(value)
    return float(value)


def case_row(case: config.CaseSpec, result: dict, cid: str | None = None,
             model_hash: str | None = None) -> dict:
    """Campaign row of `case` and its `result` (keys = impact.schema.OUTPUT_KEYS).

    The row's `spec_hash` is always `config.spec_hash(case)` and its `model_hash` the campaign's
    (`model_hash`, else computed from the case), whatever the case function reported: together
    the key for resuming. Raises RowError if an output key is missing.
    """
    missing = [k for k in OUTPUT_KEYS if k not in result]
    if missing:
        raise RowError(f"case result lacks output keys: {', '.join(missing)}")
    row = input_columns(case, cid or case_id(case), model_hash)
    for k in OUTPUT_KEYS:
        if k not in row:
            row[k] = result[k]
    if result.get("slice_parameter") is not None:
        row["slice_parameter"] = result["slice_parameter"]   # the value the run used
    try:
        return {c: _typed(c, row[c]) for c in CAMPAIGN_COLUMNS}
    except (TypeError, ValueError) as exc:
        raise RowError(f"case {row['case_id']}: result value of wrong type: {exc}") from None


def format_value(value) -> str:
    """CSV text of a typed value: repr for floats (exact round-trip), '' for None."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def parse_value(column: str, text: str):
    """Typed value of a CSV cell (inverse of `format_value`)."""
    if text == "":
        return "" if column in STR_COLUMNS else None
    if column in STR_COLUMNS:
        return text
    if column in BOOL_COLUMNS:
        t = text.strip().lower()
        if t in ("true", "1", "1.0", "yes"):
            return True
        if t in ("false", "0", "0.0", "no"):
            return False
        raise ValueError(f"column {column}: {text!r} is not a boolean")
    if column in INT_COLUMNS:
        return int(float(text))
    return float(text)
