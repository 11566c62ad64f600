"""Foot-edge events: a foot standing on an edge instead of its whole support.

A foot stands on its four sensor pads; its sole plate, if the robot
description names one, sits ``plate_clearance`` above the pads' plane. Two things can happen
to a loaded foot short of a fall, and both are counted here, not as falls:

* **plate contact**: the sole plate touches the ground (the foot has rolled
  over a pad edge far enough, or landed on an edge of uneven ground);
* **edge rotation**: the foot's centre of pressure reaches the edge of the
  pad rectangle (within :data:`EDGE_TOLERANCE`), which is the ZMP at the
  support boundary: the foot is about to rotate, or rotating, about that edge.

An event is counted at its onset (a foot entering the state), unless the
same foot left the same state less than :data:`DEBOUNCE` before (contact
chatter is one event); its duration is accumulated as well.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ._wbc import FootEdgeCore

EDGE_TOLERANCE = 0.002
"""Distance of the centre of pressure to the pad rectangle's edge that counts as on it [m]."""
DEBOUNCE = 0.1
"""Gap below which leaving and re-entering a state is one event [s]."""


@dataclass
class FootEdgeCounts:
    """Onsets and time spent per kind of event, per foot (index 0 left, 1 right)."""

    plate_contacts: list[int] = field(default_factory=lambda: [0, 0])
    edge_rotations: list[int] = field(default_factory=lambda: [0, 0])
    plate_time: list[float] = field(default_factory=lambda: [0.0, 0.0])
    edge_time: list[float] = field(default_factory=lambda: [0.0, 0.0])

    @property
    def total(self) -> int:
        """All onsets of both kinds on both feet."""
        return sum(self.plate_contacts) + sum(self.edge_rotations)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {
            "total": self.total,
            "plate_contacts": list(self.plate_contacts),
            "edge_rotations": list(self.edge_rotations),
            "plate_time_s": [round(t, 4) for t in self.plate_time],
            "edge_time_s": [round(t, 4) for t in self.edge_time],
        }


def distance_to_rectangle_edge(
    p: Sequence[float], lo: Sequence[float], hi: Sequence[float]
) -> float:
    """Distance from a point inside the rectangle ``[lo, hi]`` to its boundary (0 outside) [m]."""
    return float(max(0.0, min(p[0] - lo[0], hi[0] - p[0], p[1] - lo[1], hi[1] - p[1])))


class FootEdgeMonitor:
    """Counts foot-edge events of a plant, one call per step.

    Args:
        model: the compiled model.
        plate_geoms: the sole plate geom of each foot (left, right), or none.
        fsr_positions: pad positions per foot, shape (2, 4, 2), in each sole frame.
        is_robot_geom: whether a geom belongs to the robot.
        dt: time per call [s].
        min_load: normal force below which a foot is not loaded [N] (the
            robot's ``feet.zmp_min_force``).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        plate_geoms: Sequence[str],
        fsr_positions: np.ndarray,
        is_robot_geom: Callable[[int], bool],
        dt: float,
        min_load: float,
    ) -> None:
        self._plates = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) for name in plate_geoms
        ]
        for name, gid in zip(plate_geoms, self._plates):
            if gid < 0:
                raise ValueError(f"no geom named {name!r}")
        self._robot = [is_robot_geom(g) for g in range(model.ngeom)]
        self._pos = np.asarray(fsr_positions, dtype=float)
        # For the compiled per-step test: the pads' (lo, hi) corners per foot, and
        # each pad's position, None where it is not finite (the pad then counts in
        # the load but not in the centre of pressure, wbc.centre_of_pressure's rule).
        self._bounds = list(zip(self._pos.min(axis=1).tolist(), self._pos.max(axis=1).tolist()))
        self._pads = [
            [(x, y) if math.isfinite(x) and math.isfinite(y) else None for x, y in foot]
            for foot in self._pos.tolist()
        ]
        self._dt = float(dt)
        self._min_load = float(min_load)
        # The per-step test and the accounting, in Rust on MuJoCo's arrays
        # (wbc._wbc.FootEdgeCore: the core's centre of pressure, then the
        # distances to the edge in this order, in float64).
        self._core = FootEdgeCore(
            self._robot,
            self._plates,
            self._pads,
            [(*lo, *hi) for lo, hi in self._bounds],
            self._dt,
            self._min_load,
            EDGE_TOLERANCE,
            DEBOUNCE,
        )
        self.reset()

    def reset(self) -> None:
        """Forget every event (a new run)."""
        self._core.reset()

    @property
    def core(self) -> FootEdgeCore:
        """The compiled per-step test and counts (for :class:`wbc._wbc.MujocoLoop`)."""
        return self._core

    @property
    def counts(self) -> FootEdgeCounts:
        """The events so far (a new :class:`FootEdgeCounts` each read)."""
        plate_contacts, edge_rotations, plate_time, edge_time = self._core.counts()
        return FootEdgeCounts(plate_contacts, edge_rotations, plate_time, edge_time)

    def plates_touching(self, data: mujoco.MjData) -> list[bool]:
        """Whether each sole plate touches a world geom in ``data``."""
        contact = data.contact  # the ncon active contacts
        return list(self._core.plates_touching(contact.geom, contact.dist))

    def on_edge(self, forces: np.ndarray) -> list[bool]:
        """Whether each loaded foot has its centre of pressure on the pad rectangle's edge."""
        return list(self._core.on_edge(np.asarray(forces, dtype=float)))

    def update(self, data: mujoco.MjData, forces: np.ndarray) -> None:
        """Account one step: ``forces`` are the plant's FSR readings, shape (2, 4)."""
        contact = data.contact  # the ncon active contacts
        self._core.update(contact.geom, contact.dist, np.asarray(forces, dtype=float))
