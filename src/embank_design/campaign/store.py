"""The results store of one campaign: `<name>.csv`, one row per case, keyed by spec hash and
model hash.

A row counts as done only for the model it was computed with (`done_hashes(model_of)`): after a
recalibration or a kernel change the old rows are stale, not reused; the rerun's row replaces the
stale row of the same spec, so the file keeps one row per case (DESIGN §7).

Every write re-reads the file, merges the new rows and replaces the file atomically (temp file in
the same directory, fsync, `os.replace`), under an advisory lock so that two writers (a campaign
run and a bisection refinement, say) never lose each other's rows. A kill at any instant leaves
either the old or the new file, both valid CSVs with complete rows only; a killed run loses at
most its cases in flight. Failed cases are journaled in `<name>.errors.jsonl` (not a CSV, so
readers of `campaigns/*.csv` never see it).
"""

from __future__ import annotations

import contextlib
import csv
import fcntl
import json
import os
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path

from embank_design.campaign.rows import format_value, parse_value
from embank_design.impact.schema import CAMPAIGN_COLUMNS


class StoreError(ValueError):
    """A results file that cannot be read as a campaign CSV."""


class ResultStore:
    """Rows of one campaign in `path` (created on first write, with its directory)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._lock_path = self.path.with_name(f".{self.path.name}.lock")
        self.errors_path = self.path.with_suffix(".errors.jsonl")

    # -- reading ---------------------------------------------------------------------------------
    def rows(self) -> dict[str, dict]:
        """All rows as {spec_hash: typed row}, in file order; {} if the file does not exist."""
        if not self.path.is_file():
            return {}
        out: dict[str, dict] = {}
        with open(self.path, newline="") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames is None:
                return {}
            if "spec_hash" not in reader.fieldnames:
                raise StoreError(f"{self.path}: no spec_hash column")
            for line, raw in enumerate(reader, start=2):
                try:
                    row = {c: parse_value(c, raw.get(c) or "") for c in CAMPAIGN_COLUMNS}
                except ValueError as exc:
                    raise StoreError(f"{self.path}, line {line}: {exc}") from None
                out[row["spec_hash"]] = row
        return out

    def done_hashes(self, model_of: Mapping[str, str] | None = None) -> set[str]:
        """Spec hashes with a row; with `model_of` ({spec_hash: current model hash}), only those
        whose row carries that model hash (the others are stale)."""
        rows = self.rows()
        if model_of is None:
            return set(rows)
        return {h for h, r in rows.items() if h in model_of and r["model_hash"] == model_of[h]}

    def errors(self) -> dict[str, dict]:
        """Last recorded failure per spec hash ({spec_hash: {case_id, error, time}})."""
        out: dict[str, dict] = {}
        if self.errors_path.is_file():
            for line in self.errors_path.read_text().splitlines():
                with contextlib.suppress(json.JSONDecodeError):
                    rec = json.loads(line)
                    out[rec["spec_hash"]] = rec
        return out

    # -- writing ---------------------------------------------------------------------------------
    @contextlib.contextmanager
    def _locked(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self._lock_path, "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)

    def add(self, new_rows: list[dict]) -> None:
        """Merge `new_rows` (typed rows, CAMPAIGN_COLUMNS) into the file, atomically.

        A row replaces the row of the same spec hash (of whatever model); a case id already used by another spec
        gets the hash's first 6 characters appended, so ids stay unique in the file.
        """
        if not new_rows:
            return
        with self._locked():
            self._remove_stale_temps()
            rows = self.rows()
            for r in new_rows:
                h = r["spec_hash"]
                clash = any(o["case_id"] == r["case_id"] and k != h for k, o in rows.items())
                rows[h] = {**r, "case_id": f"{r['case_id']}-{h[:6]}"} if clash else r
            self._write(list(rows.values()))

    def prune(self, stale_case_ids) -> int:
        """Delete the rows of `stale_case_ids`, atomically; a case id that `add` had suffixed
        with its hash (a clash with a row now deleted) gets its plain id back. Returns the number
        of rows deleted."""
        stale = set(stale_case_ids)
        with self._locked():
            self._remove_stale_temps()
            every = list(self.rows().values())
            rows = [r for r in every if r["case_id"] not in stale]
            n = len(every) - len(rows)
            taken = {r["case_id"] for r in rows}
            for r in rows:
                cid, h = r["case_id"], r["spec_hash"]
                plain = cid[:-7]
                if cid.endswith(f"-{h[:6]}") and plain not in taken:
                    taken.discard(cid)
                    taken.add(plain)
                    r["case_id"] = plain
            self._write(rows)
        return n

    def _write(self, rows: list[dict]) -> None:
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp")
        try:
            os.fchmod(fd, 0o644)  # mkstemp makes 0600; the results are for everyone to read
            with os.fdopen(fd, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(CAMPAIGN_COLUMNS)
                for r in rows:
                    w.writerow([format_value(r.get(c)) for c in CAMPAIGN_COLUMNS])
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise
        dir_fd = os.open(self.path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)

    def _remove_stale_temps(self) -> None:
        # Only called under the lock: no other writer is between mkstemp and replace right now.
        for p in self.path.parent.glob(f".{self.path.name}.*.tmp"):
            with contextlib.suppress(FileNotFoundError):
                p.unlink()

    def record_failure(self, case_id: str, spec_hash: str, error: str) -> None:
        """Append one failure to the errors journal (one JSON object a line)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        rec = {"case_id": case_id, "spec_hash": spec_hash, "error": error,
               "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
        with self._locked(), open(self.errors_path, "a") as f:
            f.write(json.dumps(rec) + "\n")
            f.flush()
            os.fsync(f.fileno())
