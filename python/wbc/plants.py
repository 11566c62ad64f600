"""What a closed loop needs of a plant: the protocol both plants satisfy.

A plant is whatever the controller runs against, one control period at a
time (docs/plants.md). Two satisfy :class:`PlantProtocol`:

* :class:`wbc.plant.Plant`, the MuJoCo plant of ``wbc-sim`` (servos, contacts,
  scenes; needs the ``sim`` extra);
* :class:`wbc.ReducedPlant`, the reduced cart-table plant of ``wbc run``
  (ideal servos, rigid flat feet, the cart-table ZMP; in the compiled core).

:func:`wbc.sim.run_experiment` drives either through the same loop::

    cmd = ctrl.step(plant.q(), plant.fsr_forces(), plant.time)
    plant.set_command(cmd)
    plant.step()
    fall = plant.check_fall()

Beyond the protocol a plant may have optional capabilities, which the loop
checks for: :class:`FootEdgeEvents` (foot-edge events from its contacts) and
:class:`MujocoState` (a MuJoCo model and state: video, the viewer, the 3D
channels of the log). Only the MuJoCo plant has them.

This module imports neither MuJoCo nor the plants.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = ["FallReport", "FootEdgeEvents", "MujocoState", "PlantProtocol"]


class FallReport(Protocol):
    """A plant's fall: :class:`wbc.fall.FallEvent`, :class:`wbc.PlantFall`."""

    @property
    def time(self) -> float:
        """Simulated time of the fall [s]."""
        ...

    @property
    def cause(self) -> str:
        """What happened, in words."""
        ...


@runtime_checkable
class PlantProtocol(Protocol):
    """The operations of a plant, once per control period.

    A period starts with a measurement (:attr:`time`, :meth:`q`,
    :meth:`fsr_forces`), takes a command (:meth:`set_command`) and ends with
    :meth:`step`, after which :meth:`check_fall` tells whether the plant has
    fallen. Joint-space arrays are in the plant's :attr:`joint_names` order.
    """

    @property
    def time(self) -> float:
        """Simulated time of the current period [s]."""
        ...

    @property
    def dt(self) -> float:
        """The control period [s]."""
        ...

    @property
    def joint_names(self) -> list[str]:
        """The joint order of :meth:`q` and :meth:`set_command`."""
        ...

    def q(self) -> np.ndarray:
        """The measured joint positions [rad], shape (n,)."""
        ...

    def fsr_forces(self) -> np.ndarray:
        """The 8 force readings [N], shape (2, 4): row 0 left sole ch0-3, row 1 right."""
        ...

    def set_command(self, q_cmd: np.ndarray) -> None:
        """Take the joint command [rad] for this period (``ValueError`` if not (n,) or
        not finite)."""
        ...

    def step(self) -> None:
        """Advance one control period."""
        ...

    def check_fall(self) -> FallReport | None:
        """The first fall, or ``None`` (latched)."""
        ...

    def right_foot_view(self) -> tuple[np.ndarray, np.ndarray]:
        """The plant's whole-body CoM and left-foot origin in its right-foot frame [m],
        each (3,): what the robot does, against the controller's own estimate from
        the joint positions it was given."""
        ...


@runtime_checkable
class FootEdgeEvents(Protocol):
    """Optional: foot-edge events (a sole plate touching, a centre of pressure at a
    pad's edge), counted from the plant's contacts (:mod:`wbc.foot_events`)."""

    foot_events: Any
    """The :class:`wbc.foot_events.FootEdgeMonitor`; ``counts.as_dict()`` for a summary."""

    def update_foot_events(self) -> None:
        """Feed the monitor the state after the last :meth:`PlantProtocol.step`."""
        ...


@runtime_checkable
class MujocoState(Protocol):
    """Optional: a MuJoCo model and state, for video, the viewer and the log's 3D
    channels."""

    model: Any
    data: Any

    def frame_pose(self, body_name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation (3, 3) of a body."""
        ...
