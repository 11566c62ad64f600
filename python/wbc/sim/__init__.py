"""Closed-loop simulation of the paper's experiments: the ``wbc-sim`` command.

The MuJoCo plant (:mod:`wbc.plant`) and the controller run together at
1 kHz. :func:`run_experiment` runs one experiment with the stabilizer on or
off; :data:`EXPERIMENTS` holds the four scenarios; :func:`write_comparison`
tabulates several runs.
"""

from __future__ import annotations

import os

# Offscreen rendering for the videos, chosen before MuJoCo is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

from .experiments import EXPERIMENTS, Experiment
from .runner import RunResult, StepInfo, run_experiment
from .table import write_comparison

__all__ = [
    "EXPERIMENTS",
    "Experiment",
    "RunResult",
    "StepInfo",
    "run_experiment",
    "write_comparison",
]
