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

    ROW: tuple[tuple[str, tuple[int, ...]], ...] = (
        ("t", ()),
        ("com_desired", (3,)),
        ("com", (3,)),
        ("left_foot", (3,)),
        ("left_foot_desired", (3,)),
        ("zmp", (2,)),
        ("zmp_measured", (2, 2)),
        ("normal_force", (2,)),
        ("in_contact", (2,)),
        ("mx", ()),
        ("my", ()),
        ("support_margin", ()),
        ("com_correction", (3,)),
    )
    """The telemetry's fields (name, shape per step) in the order of a row of
    ``Controller.trace_row``, which :meth:`append_from` uses."""

    ROW_LEN = 29
    """Entries of a row of ``Controller.trace_row``."""

    CHUNK = 4096
    """Rows of each array :meth:`append_from` fills."""

    def __init__(self) -> None:
        self._data: dict[str, list[Any]] = {k: [] for k in self.KEYS}
        # The telemetry's fields, each with the append of its list.
        self._telemetry = [(k, self._data[k].append) for k in self.KEYS if k not in self.PLANT_KEYS]
        # A plant with right_foot_sample (the MuJoCo plant) gives one array a step,
        # turned into the two views once, in arrays(); any other its views.
        self._samples: list[np.ndarray] = []
        self._sample: Callable[[], np.ndarray] | None = None
        self._views: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None
        # The rows of append_from: full chunks, then the one being filled up to
        # its row self._row.
        self._chunks: list[np.ndarray] = []
        self._row = self.CHUNK
        # Filled by extend_rows: the chunks and samples are its blocks.
        self._blocks = False

    def _plant(self, plant: PlantProtocol) -> None:
        """Keep the plant's fields of one step (see :meth:`append`)."""
        if self._sample is not None:
            self._samples.append(self._sample())
        else:
            com, left = plant.right_foot_view()
            self._data["com_plant"].append(com)
            self._data["left_foot_plant"].append(left)

    def _first(self, plant: PlantProtocol) -> None:
        """The first step: the plant of the whole trace."""
        self._sample = getattr(plant, "right_foot_sample", None)
        self._views = getattr(plant, "right_foot_views", None)
        if self._sample is None or self._views is None:
            self._sample = self._views = None

    def append(self, telemetry: Mapping[str, Any], plant: PlantProtocol) -> None:
        """Keep the plotted fields of one step.

        Besides the controller's telemetry, the plant's own whole-body CoM and
        left-foot position in its right-foot frame (``com_plant``,
        ``left_foot_plant``, :meth:`~wbc.plants.PlantProtocol.right_foot_view`):
        the controller's ``com`` and ``left_foot`` come from the joint positions
        it was given.
        """
        if self._chunks:
            raise ValueError("this trace is filled by append_from")
        if not self._data["t"]:
            self._first(plant)
        self._plant(plant)
        # Kept as given; stacked once, in arrays().
        for k, add in self._telemetry:
            add(telemetry[k])

    def append_from(self, ctrl: Any, plant: PlantProtocol) -> None:
        """:meth:`append` of the controller's last step, without its telemetry dict.

        ``ctrl.trace_row`` (:meth:`wbc.Controller.trace_row`) writes the fields
        into the trace's own array; :meth:`arrays` gives the same arrays as
        :meth:`append` of ``ctrl.telemetry()`` would. A trace is filled by one
        of the two methods only.
        """
        if self._data["t"] or self._blocks:
            raise ValueError("this trace is filled by append or extend_rows")
        row = self._row
        if row == self.CHUNK:
            if not self._chunks:
                self._first(plant)
            self._chunks.append(np.empty((self.CHUNK, self.ROW_LEN)))
            row = 0
        ctrl.trace_row(self._chunks[-1], row)
        self._row = row + 1
        self._plant(plant)

    def extend_rows(self, rows: np.ndarray, samples: np.ndarray, plant: PlantProtocol) -> None:
        """Many steps of :meth:`append_from` at once: ``rows`` (n, 29) as
        ``Controller.trace_row`` writes them, ``samples`` (n, 18) as the plant's
        ``right_foot_sample`` gives them (``wbc._wbc.MujocoLoop``). A trace is
        filled by this method or by one of the others."""
        if self._data["t"] or (self._chunks and not self._blocks):
            raise ValueError("this trace is filled by append or append_from")
        rows = np.ascontiguousarray(rows, dtype=float).reshape(-1, self.ROW_LEN)
        samples = np.ascontiguousarray(samples, dtype=float).reshape(-1, 18)
        if len(rows) != len(samples):
            raise ValueError(f"{len(rows)} rows but {len(samples)} samples")
        if not self._blocks:
            self._first(plant)
            if self._views is None:
                raise ValueError("the plant has no right_foot_sample and right_foot_views")
            self._blocks = True
        self._chunks.append(rows)
        self._samples.append(samples)
        self._row = len(rows)

    def __len__(self) -> int:
        if self._chunks:
            return sum(len(c) for c in self._chunks[:-1]) + self._row
        return len(self._data["t"])

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field stacked along time (axis 0)."""
        out = {k: np.array(v, dtype=float) for k, v in self._data.items()}
        if self._chunks:
            n = len(self)
            rows = np.concatenate(self._chunks)[:n]
            col = 0
            for k, shape in self.ROW:
                size = int(np.prod(shape, dtype=int))
                field = rows[:, col] if not shape else rows[:, col : col + size]
                out[k] = np.ascontiguousarray(field).reshape((n, *shape))
                col += size
        if self._views is not None:
            if self._blocks:
                samples = np.concatenate(self._samples or [np.empty((0, 18))])
            else:
                samples = np.array(self._samples, dtype=float).reshape(-1, 18)
            out["com_plant"], out["left_foot_plant"] = self._views(samples)
        return out
