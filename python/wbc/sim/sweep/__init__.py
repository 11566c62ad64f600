"""Parameter sweeps of simulated runs: robustness maps of the controller.

A sweep file (:mod:`.spec`) names base experiments, the parameters to vary
(:mod:`.parameters`) and the stabilizers to compare; :func:`run_sweep` runs
every combination (:mod:`.runs`) on worker processes or Ray tasks
(:mod:`.executors`), records each result as it arrives (:mod:`.store`) and
writes the table, the summary (:mod:`.results`) and the plots (:mod:`.plots`).
"""

from __future__ import annotations

from .command import SweepReport, run_sweep
from .parameters import PARAMETERS
from .spec import SweepFileError, SweepSpec, parse_sweep

__all__ = ["PARAMETERS", "SweepFileError", "SweepReport", "SweepSpec", "parse_sweep", "run_sweep"]
