"""A run's progress bar over simulated time."""

from __future__ import annotations

import sys
import time
from typing import Any


class Progress:
    """A progress bar over simulated time: tqdm if installed, else a plain line.

    It reads ``label |####      | 3.20/10.00 sim s [wall time]`` and, when the
    run stops early (a fall), it ends full at the time the run ended
    (``4.00/4.00``) rather than stranded short of the planned total.
    """

    FORMAT = "{desc} |{bar}| {n:.2f}/{total:.2f} sim s [{elapsed}<{remaining}]"
    """The tqdm bar format: simulated seconds with two decimals."""

    def __init__(self, total: float, label: str, enabled: bool = True) -> None:
        self.total = total
        self.label = label
        self.enabled = enabled
        self._t = 0.0
        self._bar: Any = None
        self._last_print = 0.0
        if enabled:
            try:
                from tqdm import tqdm

                self._bar = tqdm(
                    total=total, desc=label, bar_format=self.FORMAT, leave=True, dynamic_ncols=True
                )
            except ImportError:
                self._bar = None

    def update(self, t: float) -> None:
        """Move the bar to simulated time ``t``."""
        if not self.enabled:
            return
        self._t = min(t, self.total)
        if self._bar is not None:
            self._bar.update(self._t - self._bar.n)
            return
        now = time.monotonic()
        if now - self._last_print > 0.5:
            self._last_print = now
            self._print_line()

    def _print_line(self) -> None:
        frac = min(self._t / self.total, 1.0) if self.total > 0 else 1.0
        n = int(30 * frac)
        sys.stderr.write(
            f"\r{self.label} |{'#' * n}{' ' * (30 - n)}| {self._t:.2f}/{self.total:.2f} sim s"
        )
        sys.stderr.flush()

    def close(self) -> None:
        """Finish the bar at the last time given to :meth:`update`."""
        if not self.enabled:
            return
        if self._bar is not None:
            # A run that stopped early (a fall) ends the bar at its own end time.
            self._bar.total = self._t
            self._bar.n = self._t
            self._bar.refresh()
            self._bar.close()
        else:
            self.total = self._t
            self._print_line()
            sys.stderr.write("\n")
