"""Run a campaign into its results CSV, resuming; and the `run_cases` hook for bisection.

`run_campaign` runs the cases of a Campaign that are not yet in the store for the current model
(spec hash and model hash; rows of another model are stale and rerun), writes each row as its
case finishes, and reports what ran, failed and was resumed. `make_case_runner`
returns a `run_cases(list[CaseSpec]) -> list[dict]` callable for `design.critical`, which goes
through the same executors and appends to the same CSV.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field

from embank_design import config
from embank_design.campaign import paths
from embank_design.campaign.executors import outcomes
from embank_design.campaign.grid import Campaign, PlannedCase, load_campaign
from embank_design.campaign.progress import CampaignProgress
from embank_design.campaign.rows import (RowError, case_id, case_row, current_model_hash,
                                         geometry_label)
from embank_design.campaign.store import ResultStore

CaseFunction = Callable[[config.CaseSpec], dict]


def run_case_default(case: config.CaseSpec) -> dict:
    """The real case function, `impact.runner.run_case`, imported lazily (in the worker)."""
    from embank_design.impact.runner import run_case

    return run_case(case)


class CampaignError(RuntimeError):
    """Cases that failed when their results were needed (bisection)."""


@dataclass
class RunReport:
    ran: list[str] = field(default_factory=list)          # case ids written in this run
    failed: list[tuple[str, str]] = field(default_factory=list)  # (case id, error)
    resumed: int = 0                                       # already in the CSV, not rerun
    stale: int = 0                                         # in the CSV for another model: rerun
    pending_left: int = 0                                  # not run because of --limit


def model_hashes(planned) -> dict[str, str]:
    """{spec hash: current model hash} of planned cases."""
    return {p.spec_hash: current_model_hash(p.case) for p in planned}


def execute(planned: list[PlannedCase], store: ResultStore, case_fn: CaseFunction | None = None,
            workers: int | None = None, scheduler: str | None = None,
            progress: CampaignProgress | None = None,
            model_of: dict[str, str] | None = None) -> RunReport:
    """Run `planned` cases (none skipped here) and add each row to `store` as it finishes.

    model_of : {spec hash: model hash} of the cases (computed when not given)
    """
    case_fn = case_fn or run_case_default
    by_hash = {p.spec_hash: p for p in planned}
    model_of = model_of or model_hashes(planned)
    report = RunReport()
    items = [(h, p.case) for h, p in by_hash.items()]
    for key, result, error in outcomes(items, case_fn, workers, scheduler):
        p = by_hash[key]
        if error is None:
            try:
                store.add([case_row(p.case, result, p.case_id, model_of[key])])
            except RowError as exc:
                error = str(exc)
        if error is None:
            report.ran.append(p.case_id)
        else:
            report.failed.append((p.case_id, error))
            store.record_failure(p.case_id, key, error)
        if progress is not None:
            progress.advance(ok=error is None)
    return report


def builds_first(planned: list[PlannedCase]) -> list[PlannedCase]:
    """Reorder so that one case of each distinct embankment build comes first.

    The embankment cache is keyed by spec and seed (DESIGN §5): started side by side, the first
    cases then build different embankments instead of racing to build the same one twice.
    """
    first, rest, seen = [], [], set()
    for p in planned:
        key = (p.case.embankment, p.case.seed, p.case.effects)
        (rest if key in seen else first).append(p)
        seen.add(key)
    return first + rest


def run_campaign(campaign: Campaign, store: ResultStore, case_fn: CaseFunction | None = None,
                 workers: int | None = None, scheduler: str | None = None,
                 limit: int | None = None, show_progress: bool = False) -> RunReport:
    """Run every case of `campaign` missing from `store` or stale there (a row of another model),
    at most `limit` of them.

    workers : local processes (None = CPU count, 0 = in this process); ignored with `scheduler`,
    a Dask scheduler address such as 'tcp://10.0.0.5:8786'.
    """
    if limit is not None and limit < 0:
        raise ValueError(f"limit={limit} is outside the valid range [0, inf)")
    model_of = model_hashes(campaign.cases)
    done = store.done_hashes(model_of)
    present = store.done_hashes()
    pending = [p for p in campaign.cases if p.spec_hash not in done]
    resumed = len(campaign.cases) - len(pending)
    left = 0
    if limit is not None:
        left = max(0, len(pending) - limit)
        pending = pending[:limit]
    stale = sum(p.spec_hash in present for p in pending)
    pending = builds_first(pending)
    with CampaignProgress(campaign.name, resumed + len(pending), resumed,
                          enabled=show_progress) as bar:
        report = execute(pending, store, case_fn, workers, scheduler, bar, model_of)
    report.resumed, report.pending_left, report.stale = resumed, left, stale
    return report


def make_case_runner(name: str, workers: int | None = None, scheduler: str | None = None,
                     data_dir: str | os.PathLike | None = None,
                     case_fn: CaseFunction | None = None) -> Callable[[list], list[dict]]:
    """A `run_cases(list[CaseSpec]) -> list[dict]` appending to campaign `name`'s CSV.

    Returns one row (CAMPAIGN_COLUMNS, typed) per input case, in input order. Cases already in
    the CSV (same spec hash and model hash) are not rerun. Raises CampaignError if any case fails.
    """
    try:
        _, spec, csv_path = paths.resolve(name, data_dir)
        geometry_name = load_campaign(spec).geometry_name
    except FileNotFoundError:  # no spec: results still go to <data>/campaigns/<name>.csv
        csv_path = paths.data_dir(data_dir) / "campaigns" / f"{name}.csv"
        geometry_name = geometry_label
    store = ResultStore(csv_path)

    def run_cases(cases: list) -> list[dict]:
        planned = {}
        for c in cases:
            p = PlannedCase(case_id(c, geometry_name(c.embankment.geometry)), c, "refine")
            planned.setdefault(p.spec_hash, p)
        model_of = model_hashes(planned.values())
        done = store.done_hashes(model_of)
        todo = [p for h, p in planned.items() if h not in done]
        report = execute(todo, store, case_fn, workers, scheduler, model_of=model_of)
        if report.failed:
            raise CampaignError("; ".join(f"{cid}: {err}" for cid, err in report.failed))
        rows = store.rows()
        return [rows[config.spec_hash(c)] for c in cases]

    return run_cases


def load_case_function(spec: str) -> CaseFunction:
    """Import 'package.module:function' (a top-level callable, so it pickles to workers)."""
    import importlib

    module, _, attr = spec.partition(":")
    if not module or not attr:
        raise ValueError(f"case_function={spec!r} must look like 'package.module:function'")
    try:
        fn = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"case_function={spec!r} cannot be imported: {exc}") from None
    if not callable(fn):
        raise ValueError(f"case_function={spec!r} is not callable")
    return fn
