"""The results of a sweep as they arrive: one JSON line per finished run, keyed by run.

The file is appended to and flushed after every run, so an interrupted sweep
loses at most the runs in flight; a truncated last line is ignored. Runs that
ended in an error are kept (with the error) but not counted as done: a
resumed sweep tries them again.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any


class ResultStore:
    """``results.jsonl`` of a sweep directory, and the MCAP logs under ``logs/``."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.path = self.directory / "results.jsonl"
        self.records: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            for line in self.path.read_text().splitlines():
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue  # the line being written when the sweep stopped
                self.records[rec["key"]] = rec

    def done(self) -> set[str]:
        """Keys of the runs finished without error."""
        return {k for k, r in self.records.items() if r["status"] == "ok"}

    def add(
        self,
        key: str,
        *,
        row: dict[str, Any] | None,
        error: str | None,
        attempts: int | None,
        log: bytes | None = None,
    ) -> dict[str, Any]:
        """Record one finished run (and write its log); returns the record."""
        if log is not None and row is not None:
            logs = self.directory / "logs"
            logs.mkdir(exist_ok=True)
            path = logs / f"{row['run']:05d}-{key}.mcap"
            path.write_bytes(log)
            row = {**row, "log": str(path.relative_to(self.directory))}
        elif row is not None:
            row = {**row, "log": None}
        rec = {
            "key": key,
            "status": "ok" if error is None else "error",
            "attempts": attempts,
            "error": error,
            "row": row,
        }
        with self.path.open("a") as f:
            f.write(json.dumps(rec) + "\n")
            f.flush()
            os.fsync(f.fileno())
        self.records[key] = rec
        return rec
