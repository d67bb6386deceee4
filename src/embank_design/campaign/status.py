"""What a campaign has done: cases in the CSV, missing (with their last error), stale, skipped,
extra.

A row is stale when its model hash differs from the current model of its case, or it has none
(written before rows carried one): it does not count as done and `campaign run` reruns it. An
extra row (not in the grid, e.g. from bisection) is stale when its model hash is none of the
grid's current model hashes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from embank_design import config
from embank_design.campaign.grid import Campaign, PlannedCase, SkippedCase
from embank_design.campaign.rows import current_model_hash
from embank_design.campaign.store import ResultStore
from embank_design.campaign.timing import case_wall_times, timing_line


@dataclass(frozen=True)
class CampaignStatus:
    name: str
    csv_path: str
    done: tuple[PlannedCase, ...]
    missing: tuple[PlannedCase, ...]   # no row for the current model (stale ones included)
    skipped: tuple[SkippedCase, ...]
    extra_rows: tuple[str, ...]    # case ids in the CSV that are not in the grid (e.g. bisection)
    last_errors: dict              # case id -> last recorded error, for missing cases
    stale: tuple[str, ...] = ()    # case ids of rows of another model (or of none)
    model_hashes: tuple[str, ...] = ()  # the grid's current model hash(es)
    wall_times: dict | None = None  # campaign.timing.case_wall_times of the done cases' rows

    @property
    def complete(self) -> bool:
        return not self.missing


def campaign_status(campaign: Campaign, store: ResultStore,
                    model_hash: Callable[[config.CaseSpec], str] | None = None
                    ) -> CampaignStatus:
    """Status of `campaign` in `store`; `model_hash(case)` is the current model of a case
    (default `rows.current_model_hash`)."""
    model_hash = model_hash or current_model_hash
    rows = store.rows()
    model_of = {p.spec_hash: model_hash(p.case) for p in campaign.cases}
    current = set(model_of.values())

    def fresh(h: str) -> bool:
        return h in rows and rows[h]["model_hash"] == model_of[h]

    done = tuple(p for p in campaign.cases if fresh(p.spec_hash))
    missing = tuple(p for p in campaign.cases if not fresh(p.spec_hash))
    extra = {h: r for h, r in rows.items() if h not in model_of}
    stale = tuple([p.case_id for p in missing if p.spec_hash in rows]
                  + [r["case_id"] for r in extra.values() if r["model_hash"] not in current])
    errors = store.errors()
    return CampaignStatus(
        name=campaign.name, csv_path=str(store.path),
        done=done, missing=missing,
        skipped=campaign.skipped,
        extra_rows=tuple(r["case_id"] for r in extra.values()),
        last_errors={p.case_id: errors[p.spec_hash]["error"] for p in missing
                     if p.spec_hash in errors},
        stale=stale, model_hashes=tuple(sorted(current)),
        wall_times=case_wall_times(rows[p.spec_hash] for p in done))


def status_lines(st: CampaignStatus, show_all: bool = True) -> list[str]:
    """Human-readable summary: one headline, then the missing, skipped and extra cases."""
    n = len(st.done) + len(st.missing)
    lines = [f"campaign {st.name}: {len(st.done)}/{n} cases done, {len(st.missing)} missing, "
             f"{len(st.skipped)} skipped, {len(st.extra_rows)} extra rows ({st.csv_path})"]
    if st.done:
        lines.append(timing_line(st.wall_times, "cases done"))
    if st.stale:
        lines.append(f"{len(st.stale)} stale rows: computed with another model than the current "
                     f"one (model_hash {', '.join(st.model_hashes)}) or with none; not reused, "
                     f"`campaign run` reruns the grid's")
    limit = None if show_all else 20
    for title, items in (
            ("missing", [f"{p.case_id}" + (f"  last error: {st.last_errors[p.case_id]}"
                                           if p.case_id in st.last_errors else "")
                         for p in st.missing]),
            ("stale rows (another model)", list(st.stale)),
            ("skipped", [f"{s.case_id}  {s.reason}" for s in st.skipped]),
            ("extra rows (not in the grid)", list(st.extra_rows))):
        if items:
            lines.append(f"{title}:")
            lines += [f"  {x}" for x in items[:limit]]
            if limit is not None and len(items) > limit:
                lines.append(f"  ... and {len(items) - limit} more")
    return lines


def status_dict(st: CampaignStatus) -> dict:
    """JSON-ready status."""
    return {
        "name": st.name, "csv": st.csv_path, "complete": st.complete,
        "n_cases": len(st.done) + len(st.missing), "n_done": len(st.done),
        "missing": [p.case_id for p in st.missing],
        "skipped": [{"case_id": s.case_id, "reason": s.reason} for s in st.skipped],
        "extra_rows": list(st.extra_rows), "last_errors": st.last_errors,
        "n_stale": len(st.stale), "stale": list(st.stale), "model_hashes": list(st.model_hashes),
        "case_wall_time_s": st.wall_times,
    }
