"""The per-step fields of a run kept for its plots and summary."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..plants import PlantProtocol


class Trace:
    """Per-step telemetry kept for the plots (as arrays once :meth:`arrays` is called)."""

    KEYS = (
        "t",
        "com_desired",
        "com",
        "left_foot",
        "left_foot_desired",
        "zmp",
        "zmp_measured",
        "normal_force",
        "in_contact",
        "mx",
        "my",
        "support_margin",
        "com_correction",
        "com_plant",
        "left_foot_plant",
    )

    def __init__(self) -> None:
        self._data: dict[str, list[Any]] = {k: [] for k in self.KEYS}

    def append(self, telemetry: Mapping[str, Any], plant: PlantProtocol) -> None:
        """Keep the plotted fields of one step.

        Besides the controller's telemetry, the plant's own whole-body CoM and
        left-foot position in its right-foot frame (``com_plant``,
        ``left_foot_plant``, :meth:`~wbc.plants.PlantProtocol.right_foot_view`):
        the controller's ``com`` and ``left_foot`` come from the joint positions
        it was given.
        """
        com, left = plant.right_foot_view()
        plant_values = {"com_plant": com, "left_foot_plant": left}
        # Kept as given; stacked once, in arrays().
        for k in self.KEYS:
            self._data[k].append(plant_values[k] if k in plant_values else telemetry[k])

    def __len__(self) -> int:
        return len(self._data["t"])

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field stacked along time (axis 0)."""
        return {k: np.array(v, dtype=float) for k, v in self._data.items()}
