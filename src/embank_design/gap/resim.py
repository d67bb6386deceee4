"""Re-simulate held-out observations with the DEM, before and after adding the best effect.

Each chosen observation becomes an impact case (its block, shape, impact height and impact number
on the observation's geometry, at the surrogate campaign's resolution, seed 0), run once without effects
and once with the best effect at the strength fitted without that observation's fold. Runs go
through the campaign runner (campaign `gap_resim_<resolution>`, stored under data/gap/runs/,
resumable), so repeated diagnoses cost nothing.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from embank_design import config
from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec, SpecError
from embank_design.gap.observations import OUTPUTS


def case_of(row, resolution: str, effects: tuple = (), max_time_s: float = config.DEFAULT_MAX_TIME_S) -> CaseSpec:
    """The impact case of an observation row: its block, impact height, geometry and impact number."""
    g = GeometrySpec(height_m=float(row["height_m"]), base_width_m=float(row["base_width_m"]),
                     uphill_face_deg=float(row["uphill_face_deg"]), downhill_face_deg=float(row["downhill_face_deg"]),
                     n_layers=int(row["n_layers"]))
    h = float(min(max(row["impact_height_m"], 0.05), g.height_m))
    return CaseSpec(embankment=EmbankmentSpec(geometry=g, resolution=resolution),
                    block=BlockSpec(mass_kg=float(np.clip(row["mass_kg"], 50, 1e5)),
                                    velocity_m_s=float(np.clip(row["velocity_m_s"], 0.1, 80)), shape=row["shape"]),
                    impact_height_m=h, effects=effects, impact_number=int(row.get("impact_number", 1)),
                    max_time_s=max_time_s)


def pick_rows(obs: pd.DataFrame, n: int) -> np.ndarray:
    """Up to n rows spread over the sources and the energy range (deterministic)."""
    order = np.lexsort((obs["energy_J"].to_numpy(float), obs["source"].astype(str).to_numpy()))
    if len(order) <= n:
        return order
    return order[np.linspace(0, len(order) - 1, n).round().astype(int)]


def make_resimulator(n_cases: int, resolution: str, workers: int = 1, data_dir=None, max_time_s: float = config.DEFAULT_MAX_TIME_S):
    """A `resimulate(obs, effect, row_strengths)` for `diagnose`: per-row RMS log errors from the DEM."""
    from embank_design.campaign.runners import make_case_runner

    run = make_case_runner(f"gap_resim_{resolution}", workers=workers, data_dir=data_dir)

    def resimulate(obs: pd.DataFrame, effect: str | None, row_strengths: np.ndarray | None) -> dict | None:
        if effect is None:
            return baseline(obs)
        rows = pick_rows(obs, n_cases)
        cases, ids = [], []
        for i in rows:
            r = obs.iloc[i]
            try:
                cases += [case_of(r, resolution, max_time_s=max_time_s),
                          case_of(r, resolution, ((effect, float(row_strengths[i])),), max_time_s)]
            except SpecError:
                continue
            ids.append(int(i))
        if not ids:
            return None
        out = run(cases)
        before, after, detail = [], [], []
        for n, i in enumerate(ids):
            r = obs.iloc[i]
            b, a = out[2 * n], out[2 * n + 1]
            eb, ea = [], []
            for k in OUTPUTS:
                y = r[k]
                if not (np.isfinite(y) and y > 0):
                    continue
                eb.append(math.log(max(b[k], 0.01) / y))
                ea.append(math.log(max(a[k], 0.01) / y))
            before.append(math.sqrt(np.mean(np.square(eb))))
            after.append(math.sqrt(np.mean(np.square(ea))))
            detail.append({"test_id": str(r["test_id"]), "strength": float(row_strengths[i]),
                           "observed": {k: float(r[k]) for k in OUTPUTS if np.isfinite(r[k])},
                           "dem_before": {k: float(b[k]) for k in OUTPUTS},
                           "dem_after": {k: float(a[k]) for k in OUTPUTS}})
        return {"before": np.array(before), "after": np.array(after), "cases": detail}

    def baseline(obs: pd.DataFrame) -> dict | None:
        """DEM outputs of up to n_cases rows without effects: {'rows', 'outputs'}."""
        rows = pick_rows(obs, n_cases)
        cases, ids = [], []
        for i in rows:
            try:
                cases.append(case_of(obs.iloc[i], resolution, max_time_s=max_time_s))
            except SpecError:
                continue
            ids.append(int(i))
        if not ids:
            return None
        out = run(cases)
        outputs = {k: np.array([o[k] for o in out], float) for k in OUTPUTS}
        outputs["block_stopped"] = np.array([bool(o["block_stopped"]) for o in out])
        outputs["collapsed"] = np.array([bool(o["collapsed"]) for o in out])
        return {"rows": np.array(ids), "outputs": outputs, "resolution": resolution}

    return resimulate
