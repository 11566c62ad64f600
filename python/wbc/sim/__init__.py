"""Closed-loop simulation of the paper's experiments: the ``wbc-sim`` command.

The MuJoCo plant (:mod:`wbc.plant`) and the controller run together at
1 kHz. :func:`run_experiment` runs one experiment with the stabilizer on or
off; off; :data:`EXPERIMENTS` holds HOAP-3's experiments, read from the scenario
files of ``scenarios/experiments/hoap3`` (:func:`experiment_from` makes any
scenario file a run); :func:`write_comparison` tabulates several runs.

The names are loaded on first use, so that ``wbc.sim.cli`` starts (and tells
what is missing) without the ``[sim]`` extra installed.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

# Offscreen rendering for the videos, chosen before MuJoCo is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

_EXPORTS = {
    "EXPERIMENTS": "experiments",
    "Experiment": "experiments",
    "experiment_from": "experiments",
    "RunResult": "runner",
    "StepInfo": "closed_loop",
    "run_experiment": "runner",
    "write_comparison": "table",
}

__all__ = [
    "EXPERIMENTS",
    "Experiment",
    "RunResult",
    "StepInfo",
    "experiment_from",
    "run_experiment",
    "write_comparison",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)
