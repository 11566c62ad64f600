"""Progress of a sweep: runs done, falls, errors, retries and the time left."""

from __future__ import annotations

import sys
import time
from typing import TextIO


def _clock(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class SweepProgress:
    """One line per finished run on ``stream``: ``[done/total] falls errors | elapsed ETA``.

    The ETA assumes the runs left take as long as those this invocation has done.
    """

    def __init__(
        self, total: int, skipped: int, stream: TextIO | None = None, enabled: bool = True
    ) -> None:
        self.total = total
        self.done = skipped
        self.skipped = skipped
        self.falls = 0
        self.errors = 0
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.start = time.monotonic()

    def update(self, label: str, fell: bool | None, error: str | None) -> None:
        """Count one finished run and print its line."""
        self.done += 1
        self.falls += bool(fell)
        self.errors += error is not None
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.start
        fresh = self.done - self.skipped
        eta = elapsed / fresh * (self.total - self.done) if fresh else 0.0
        state = "ERROR" if error is not None else ("fell" if fell else "up")
        self.stream.write(
            f"[{self.done:>{len(str(self.total))}}/{self.total}] falls {self.falls} "
            f"errors {self.errors} | {_clock(elapsed)} elapsed, ETA {_clock(eta)} | "
            f"{label}: {state}\n"
        )
        self.stream.flush()
