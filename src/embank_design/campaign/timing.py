"""Wall time per case from campaign rows, against DESIGN §11's target for one impact.

Each row carries `wall_time_s`, the wall time of its `run_impact` on the one core its worker had,
as measured when the row was run (on the kernels and the machine of that day): getting the
section (loaded from the build cache, or built from scratch for the first case of a section the
cache lacks), preparation, the impact and measuring. DESIGN §11 asks for one impact at campaign
resolution in at most 15 s on one core; `campaign run` and `campaign status` print how the rows
compare.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

IMPACT_TARGET_S = 15.0   # DESIGN §11: one impact case at campaign resolution, one core [s]


def case_wall_times(rows: Iterable[dict]) -> dict | None:
    """{n, median_s, p90_s, max_s, over_target, target_s} over the rows' `wall_time_s` (rows
    without one are left out); None when no row has one."""
    t = np.array([r["wall_time_s"] for r in rows if r.get("wall_time_s") is not None], float)
    if len(t) == 0:
        return None
    return {"n": int(len(t)), "median_s": float(np.median(t)), "p90_s": float(np.percentile(t, 90)),
            "max_s": float(t.max()), "over_target": int(np.sum(t > IMPACT_TARGET_S)), "target_s": IMPACT_TARGET_S}


def timing_line(summary: dict | None, what: str = "cases") -> str:
    """One line for a `case_wall_times` summary."""
    if summary is None:
        return f"wall time per case: no {what} with a recorded wall time"
    return (f"wall time per case ({summary['n']} {what}, one core each): median {summary['median_s']:.1f} s, "
            f"90 % under {summary['p90_s']:.1f} s, longest {summary['max_s']:.1f} s; "
            f"{summary['over_target']} over DESIGN's {summary['target_s']:g} s")
