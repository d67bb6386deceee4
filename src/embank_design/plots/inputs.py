"""Readers of the design basis in `data/` for charts and reports (no DEM, no numba).

Every reader returns the data or raises `MissingInput` naming the file that is absent, so a chart
whose inputs do not exist yet is skipped with one clear line instead of being drawn from nothing.

Formats read here (written by other parts of the tool):

- `data/campaigns/<name>.csv`: one row per impact case, columns `impact.schema.CAMPAIGN_COLUMNS`.
- `data/laws.json` (or the shipped `embank_design/basis/laws.json`): fitted laws. Read through
  `law_lines`, which accepts a list of groups under "groups" (or "laws"), each with `mass_kg`,
  `shape`, `sp_over_h` and, per output key (under "lines"), an object with intercept `a` [m] and slope `b`
  [m/kJ] (also spelt `intercept`/`slope`, or `b_m_per_J` [m/J]); critical-energy brackets
  under "critical" → "brackets" (mass_kg, shape, sp_over_h, status, lo_kJ, hi_kJ, estimate_kJ).
- `data/validation/latest.json`: "rows" (or "comparisons"), each with a reference id, the
  quantity, the `simulated` and `reference` values [m].
- `data/snapshots/<name>.npz`: arrays x0, y0, x1, y1, r [m] and group (int or str) of every disk
  before and after an impact.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

OUTPUTS = ("uphill_penetration_m", "downhill_displacement_m")
OUTPUT_LABELS = {
    "uphill_penetration_m": "Uphill penetration [m]",
    "downhill_displacement_m": "Downhill displacement [m]",
}


class MissingInput(LookupError):
    """An input file that a chart or a report section needs does not exist (yet)."""


def packaged_data_dir() -> Path:
    """The design basis the report and the charts need, shipped inside the package
    (`embank_design/basis/data/`, the same files as the repository's data/)."""
    return Path(str(resources.files("embank_design") / "basis" / "data"))


REPORT_INPUTS = ("laws.json", "campaigns", "validation/latest.json", "gap", "calibration/calibration.json")


def resolve_data_dir(explicit: str | Path | None = None) -> Path:
    """The design-basis directory: `explicit` (which must hold the design basis, else
    MissingInput), else $EMBANK_DATA_DIR, else the repository's data/ when running from a
    checkout, else the copy shipped in the package. Never the current directory: the report
    must read the same data wherever it is run from."""
    if explicit is None:
        from embank_design.campaign.paths import DATA_DIR_ENV, _REPO_DATA

        env = os.environ.get(DATA_DIR_ENV)
        if env:
            explicit = env
        elif (_REPO_DATA.parent / "pyproject.toml").is_file() and (_REPO_DATA / "laws.json").is_file():
            return _REPO_DATA
        else:
            return packaged_data_dir()
    p = Path(explicit)
    if not p.is_dir():
        raise MissingInput(f"data_dir={str(p)!r} is not a directory; valid: a design-basis directory "
                           f"holding {', '.join(REPORT_INPUTS)} (default: the one shipped in the package)")
    if not (p / "laws.json").is_file() and not (p / "campaigns").is_dir():
        raise MissingInput(f"data_dir={str(p)!r} holds no design basis (neither laws.json nor campaigns/); "
                           f"valid: a directory holding {', '.join(REPORT_INPUTS)}")
    return p


def campaign_files(data_dir: Path) -> list[Path]:
    return sorted((Path(data_dir) / "campaigns").glob("*.csv"))


def campaign_table(data_dir: Path, name: str | None = None) -> pd.DataFrame:
    """Campaign rows, one per spec hash: `<name>.csv` if named, else `default.csv` if present,
    else every `data_dir/campaigns/*.csv`."""
    camp = Path(data_dir) / "campaigns"
    if name:
        files = [camp / f"{name}.csv"]
        if not files[0].is_file():
            raise MissingInput(f"no campaign results: {files[0]}")
    elif (camp / "default.csv").is_file():
        files = [camp / "default.csv"]
    else:
        files = campaign_files(data_dir)
    if not files:
        raise MissingInput(f"no campaign results: {camp}/*.csv (run `embank-design campaign run`)")
    frames = [pd.read_csv(f).assign(campaign=f.stem) for f in files]
    table = pd.concat(frames, ignore_index=True)
    if "spec_hash" in table:
        table = table.drop_duplicates("spec_hash", keep="last")
    return table.reset_index(drop=True)


def truthy(col: pd.Series) -> pd.Series:
    """A CSV column of flags (true/1/yes, any case) as booleans."""
    return col.astype(str).str.strip().str.lower().isin(("true", "1", "1.0", "yes"))


def design_rows(table: pd.DataFrame) -> pd.DataFrame:
    """Rows of the design basis proper: reinforced, first impact, no unmodelled effect switched on."""
    keep = np.ones(len(table), dtype=bool)
    if "reinforced" in table:
        keep &= truthy(table["reinforced"]).to_numpy()
    if "impact_number" in table:
        keep &= (pd.to_numeric(table["impact_number"], errors="coerce").fillna(1) == 1).to_numpy()
    if "effects" in table:
        keep &= table["effects"].astype(object).fillna("").astype(str).str.strip().isin(("", "nan")).to_numpy()
    rows = table[keep].copy()
    for col in ("collapsed", "block_stopped"):
        if col in rows:
            rows[col] = truthy(rows[col])
    return rows


def shipped_laws_path() -> Path:
    """The design basis shipped inside the package."""
    return Path(str(resources.files("embank_design") / "basis" / "laws.json"))


def laws_path(data_dir: Path) -> Path:
    """`data_dir/laws.json`, else the copy shipped inside the package."""
    p = Path(data_dir) / "laws.json"
    if p.is_file():
        return p
    shipped = shipped_laws_path()
    if shipped.is_file():
        return shipped
    raise MissingInput(f"no fitted laws: {p} (run `embank-design fit`)")


def load_laws(data_dir: Path) -> dict:
    return json.loads(laws_path(data_dir).read_text())


@dataclass(frozen=True)
class LawLine:
    """One fitted line displacement = a + b·E of one (mass, shape, sp/h) group."""

    output: str
    mass_kg: float
    shape: str
    sp_over_h: float
    a_m: float
    b_m_per_kJ: float
    energy_min_kJ: float | None = None
    energy_max_kJ: float | None = None

    def at(self, energy_kJ) -> np.ndarray:
        return self.a_m + self.b_m_per_kJ * np.asarray(energy_kJ, dtype=float)


def _groups(laws: dict) -> list[dict]:
    for key in ("groups", "laws", "group_fits"):
        g = laws.get(key)
        if isinstance(g, list):
            return g
        if isinstance(g, dict):
            return list(g.values())
    return []


def _slope_per_kJ(fit: dict) -> float | None:
    for key, scale in (("b_m_per_kJ", 1.0), ("slope_m_per_kJ", 1.0), ("b", 1.0), ("slope", 1.0),
                       ("b_m_per_J", 1.0e3), ("slope_m_per_J", 1.0e3)):
        if key in fit and fit[key] is not None:
            return float(fit[key]) * scale
    return None


def law_lines(laws: dict) -> list[LawLine]:
    """The per-group linear laws found in a laws document (see the module docstring)."""
    lines = []
    for g in _groups(laws):
        try:
            mass, shape, sph = float(g["mass_kg"]), str(g["shape"]), float(g["sp_over_h"])
        except (KeyError, TypeError, ValueError):
            continue
        if g.get("reinforced") is False:
            continue
        fits = g.get("lines") or g.get("fits") or g
        for out in OUTPUTS:
            fit = fits.get(out) or fits.get(out.removesuffix("_m"))
            if not isinstance(fit, dict):
                continue
            a = fit.get("a_m", fit.get("a", fit.get("intercept_m", fit.get("intercept"))))
            b = _slope_per_kJ(fit)
            if a is None or b is None:
                continue
            lo = fit.get("energy_min_kJ", g.get("energy_min_kJ"))
            hi = fit.get("energy_max_kJ", g.get("energy_max_kJ"))
            lines.append(LawLine(out, mass, shape, sph, float(a), b,
                                 None if lo is None else float(lo), None if hi is None else float(hi)))
    return lines


def critical_energies(laws: dict) -> pd.DataFrame:
    """Critical-energy brackets per reinforced group from laws["critical"]["brackets"]:
    mass_kg, shape, sp_over_h, status, stable_max_kJ, collapse_min_kJ, critical_energy_kJ
    (the bracket's estimate; a lower bound only when no run collapsed)."""
    cols = ["mass_kg", "shape", "sp_over_h", "status", "stable_max_kJ", "collapse_min_kJ",
            "critical_energy_kJ"]
    rows = []
    for b in (laws.get("critical") or {}).get("brackets", []):
        if b.get("reinforced") is False:
            continue
        try:
            rows.append({"mass_kg": float(b["mass_kg"]), "shape": str(b["shape"]),
                         "sp_over_h": float(b["sp_over_h"]), "status": b.get("status", ""),
                         "stable_max_kJ": _num(b.get("lo_kJ")), "collapse_min_kJ": _num(b.get("hi_kJ")),
                         "critical_energy_kJ": _num(b.get("estimate_kJ"))})
        except (KeyError, TypeError, ValueError):
            continue
    return pd.DataFrame(rows, columns=cols)


def _num(x) -> float:
    return np.nan if x is None else float(x)


def collapse_brackets(rows: pd.DataFrame) -> pd.DataFrame:
    """Per (mass, shape, sp/h): highest energy without collapse and lowest energy with collapse [kJ].

    A bracket straight from the campaign flags, shown beside the fitted critical energy.
    """
    need = {"mass_kg", "shape", "sp_over_h", "energy_kJ", "collapsed"}
    if not need <= set(rows.columns):
        return pd.DataFrame(columns=["mass_kg", "shape", "sp_over_h", "stable_max_kJ", "collapse_min_kJ"])
    out = []
    for (m, s, k), g in rows.groupby(["mass_kg", "shape", "sp_over_h"]):
        stable = g.loc[~g["collapsed"], "energy_kJ"]
        coll = g.loc[g["collapsed"], "energy_kJ"]
        out.append({"mass_kg": m, "shape": s, "sp_over_h": k,
                    "stable_max_kJ": float(stable.max()) if len(stable) else np.nan,
                    "collapse_min_kJ": float(coll.min()) if len(coll) else np.nan})
    return pd.DataFrame(out)


def validation_path(data_dir: Path) -> Path:
    return Path(data_dir) / "validation" / "latest.json"


def load_validation(data_dir: Path) -> dict:
    p = validation_path(data_dir)
    if not p.is_file():
        raise MissingInput(f"no validation results: {p} (written by `embank-design validate`)")
    return json.loads(p.read_text())


def validation_pairs(doc: dict) -> pd.DataFrame:
    """Simulated vs reference pairs: columns reference_id, quantity, kind, simulated, reference."""
    rows = doc.get("rows") or doc.get("comparisons") or doc.get("pairs") or []
    out = []
    for r in rows:
        sim = r.get("simulated", r.get("simulated_m"))
        ref = r.get("reference", r.get("reference_m", r.get("observed", r.get("observed_m"))))
        if sim is None or ref is None or isinstance(sim, str) or isinstance(ref, str):
            continue   # outcome rows (holds / collapsed) are not pairs of numbers
        out.append({"reference_id": str(r.get("test_id", r.get("reference_id", r.get("id", "")))),
                    "quantity": str(r.get("quantity", r.get("output", ""))),
                    "kind": str(r.get("kind", "")),
                    "simulated": float(sim), "reference": float(ref)})
    return pd.DataFrame(out, columns=["reference_id", "quantity", "kind", "simulated", "reference"])


BLIND_CHECK = "blind_check.json"   # the blind check's scores (gap check), not a diagnosis


def gap_files(data_dir: Path) -> list[Path]:
    """The gap diagnoses in data/gap/ (the blind check's scores file is not one)."""
    return sorted(p for p in (Path(data_dir) / "gap").glob("*.json") if p.name != BLIND_CHECK)


SNAPSHOT_KEYS = ("x0", "y0", "x1", "y1", "r", "group")


def load_snapshot(path: Path) -> dict[str, np.ndarray]:
    """Disk positions before/after an impact from an npz with SNAPSHOT_KEYS (extra keys kept)."""
    path = Path(path)
    if not path.is_file():
        raise MissingInput(f"no impact snapshot: {path} (written by `embank-design simulate --out`)")
    with np.load(path, allow_pickle=False) as z:
        snap = {k: z[k] for k in z.files}
    absent = [k for k in SNAPSHOT_KEYS if k not in snap]
    if absent:
        raise MissingInput(f"snapshot {path} lacks arrays {', '.join(absent)}")
    return snap
