"""The per-step fields of a run kept for its plots and summary."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..plants import PlantProtocol


class Trace:
    """Per-step telemetry kept for the plots (as arrays once :meth:`arrays` is called).

    A trace follows one plant, that of its first :meth:`append`.
    """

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

    PLANT_KEYS = ("com_plant", "left_foot_plant")
    """The fields of :meth:`~wbc.plants.PlantProtocol.right_foot_view`; the others
    are the controller's telemetry."""

    def __init__(self) -> None:
        self._data: dict[str, list[Any]] = {k: [] for k in self.KEYS}
        # The telemetry's fields, each with the append of its list.
        self._telemetry = [(k, self._data[k].append) for k in self.KEYS if k not in self.PLANT_KEYS]
        # A plant with right_foot_sample (the MuJoCo plant) gives one array a step,
        # turned into the two views once, in arrays(); any other its views.
        self._samples: list[np.ndarray] = []
        self._sample: Callable[[], np.ndarray] | None = None
        self._views: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None

    def append(self, telemetry: Mapping[str, Any], plant: PlantProtocol) -> None:
        """Keep the plotted fields of one step.

        Besides the controller's telemetry, the plant's own whole-body CoM and
        left-foot position in its right-foot frame (``com_plant``,
        ``left_foot_plant``, :meth:`~wbc.plants.PlantProtocol.right_foot_view`):
        the controller's ``com`` and ``left_foot`` come from the joint positions
        it was given.
        """
        if not self._data["t"]:
            # The first step: the plant of the whole trace.
            self._sample = getattr(plant, "right_foot_sample", None)
            self._views = getattr(plant, "right_foot_views", None)
            if self._sample is None or self._views is None:
                self._sample = self._views = None
        if self._sample is not None:
            self._samples.append(self._sample())
        else:
            com, left = plant.right_foot_view()
            self._data["com_plant"].append(com)
            self._data["left_foot_plant"].append(left)
        # Kept as given; stacked once, in arrays().
        for k, add in self._telemetry:
            add(telemetry[k])

    def __len__(self) -> int:
        return len(self._data["t"])

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field stacked along time (axis 0)."""
        out = {k: np.array(v, dtype=float) for k, v in self._data.items()}
        if self._views is not None:
            samples = np.array(self._samples, dtype=float).reshape(-1, 18)
            out["com_plant"], out["left_foot_plant"] = self._views(samples)
        return out
