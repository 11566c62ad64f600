"""Type stubs of the compiled core ``wbc._wbc`` (re-exported by ``wbc``)."""

import os
from collections.abc import Mapping, Sequence
from typing import Any, Literal, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, TypeAlias

__all__ = [
    "REFERENCE_BOUNDS",
    "ArgumentError",
    "ConfigError",
    "Controller",
    "ControllerConfig",
    "Error",
    "FallCore",
    "FootEdgeCore",
    "FrameClock",
    "InternalError",
    "LogFileError",
    "McapLogger",
    "Model",
    "ModelError",
    "MujocoLoop",
    "PlantFall",
    "ReducedPlant",
    "StepError",
    "TaskHandle",
    "__version__",
    "centre_of_pressure",
]

__version__: str

REFERENCE_BOUNDS: dict[str, tuple[float, float, bool, str]]
"""The bounds of a scenario file's reference parameters (``amplitude``, ``period``,
``growth`` of a sine; ``step_length``, ``step_height``, ``period``,
``double_support``, ``start_ramp``, ``com_sway``, ``com_drop`` of a walk), by name:
``(lowest, highest, highest included, the range as errors write it)``.
:meth:`Controller.set_reference_walk` refuses a walk outside them, as ``wbc run``
and :mod:`wbc.scenario` refuse such a file."""

_Configuration: TypeAlias = npt.ArrayLike
"""A joint configuration: any 1-D array-like of ``nq`` real numbers, in the order of
``Model.joint_names``. A float64 array is read as it is; lists, tuples, integer and
float32 arrays are converted to float64. Booleans, complex numbers and strings raise
``TypeError``; another shape or length, or a non-finite entry, raises ``ArgumentError``."""

_F64Array: TypeAlias = npt.NDArray[np.float64]

class Error(Exception):
    """Base of every wbc exception."""

class InternalError(Error, RuntimeError):
    """A panic of the core (a bug: no input should cause one), caught at the binding
    boundary. The controller stays usable; ``command`` is its last safe command."""

    command: _F64Array | None

class ArgumentError(Error, ValueError):
    """An argument of the right type with a value that is refused: an array of
    another shape or length, a non-finite entry (``Model.com`` at a ``q`` with a
    NaN), a value out of range, a joint layout that is not the controller's
    (:class:`McapLogger`), or a call on a closed log. The message names the
    argument. Subclass of ``wbc.Error`` and ``ValueError``."""

class LogFileError(Error, OSError):
    """A log file that cannot be created or written (:class:`McapLogger`); the
    message names the file. Subclass of ``wbc.Error`` and ``OSError``."""

class ModelError(Error, ValueError):
    """A robot description (URDF) that cannot become a model.

    The message names the link, joint or field at fault (unreadable file, XML error,
    missing parent or child link, cycle, several roots, unknown joint type, zero axis,
    non-finite or out-of-range number, negative mass, inertia not positive
    semi-definite, lower limit above upper, ``<mimic>``, nesting deeper than 64 or a
    document larger than 32 MiB).
    """

@final
class Model:
    """A robot model loaded from URDF, with its own kinematics workspace.

    Every query runs forward kinematics at ``q`` and answers from it. Frames are the
    URDF links (fixed-joint children included); ``reference=None`` means the root
    link. Queries on one model are serialised; the GIL is released while they
    compute.
    """

    @staticmethod
    def from_urdf(path: str | os.PathLike[str]) -> Model:
        """Loads a URDF file. Raises ``ModelError`` (also when the file cannot be read)."""

    @staticmethod
    def from_urdf_string(text: str) -> Model:
        """Loads a URDF document held in a string. Raises ``ModelError``."""

    def with_frames(self, config: ControllerConfig) -> Model:
        """This model with the frames ``[[frames.extra]]`` of ``config`` declares (sole,
        sensor or body frames the URDF lacks), each fixed to its parent at ``xyz``/``rpy``.
        Frames it already has, identically, are kept. Raises ``ConfigError`` naming the
        entry (unknown parent, a name taken by another frame)."""

    @property
    def name(self) -> str:
        """Robot name from the URDF."""

    @property
    def nq(self) -> int:
        """Number of movable joints, the length of ``q``."""

    @property
    def joint_names(self) -> list[str]:
        """Movable joint names, in the order of ``q``."""

    def joint_index(self, name: str) -> int:
        """Index in ``q`` of the joint ``name``. Raises ``KeyError`` naming the
        closest joint names for an unknown one."""

    @property
    def frame_names(self) -> list[str]:
        """Frame (link) names, root first."""

    @property
    def lower_limits(self) -> _F64Array:
        """Lower joint limits, shape ``(nq,)`` [rad or m]; ``-inf`` for continuous joints."""

    @property
    def upper_limits(self) -> _F64Array:
        """Upper joint limits, shape ``(nq,)`` [rad or m]; ``+inf`` for continuous joints."""

    @property
    def total_mass(self) -> float:
        """Sum of all link masses [kg], the root link's included."""

    def frame_placement(
        self, q: _Configuration, frame: str, reference: str | None = None
    ) -> _F64Array:
        """Placement of ``frame`` in ``reference``: a 4x4 homogeneous matrix.

        Raises ``KeyError`` for an unknown frame name, naming the closest ones.
        """

    def frame_jacobian(
        self, q: _Configuration, frame: str, reference: str | None = None
    ) -> _F64Array:
        """Jacobian of ``frame`` relative to ``reference``, expressed in ``reference``,
        shape ``(6, nq)``: rows 0-2 the velocity of the frame origin, rows 3-5 the
        angular velocity.

        Raises ``KeyError`` for an unknown frame name, naming the closest ones.
        """

    def com(self, q: _Configuration, reference: str | None = None) -> _F64Array:
        """Whole-body centre of mass in ``reference``, shape ``(3,)`` [m]."""

    def com_jacobian(self, q: _Configuration, reference: str | None = None) -> _F64Array:
        """Jacobian of the centre of mass seen from ``reference``, expressed in it,
        shape ``(3, nq)``."""

class ConfigError(Error, ValueError):
    """A controller configuration or parameter that is refused.

    The message is the core's: it names the file and line (TOML syntax or type
    errors), or the field at fault (``gains.com``, ``frames.body``,
    ``reference.period``, ...). Subclass of ``wbc.Error`` and ``ValueError``.
    """

class StepError(Error, ValueError):
    """A control step refused for its inputs: ``q`` or ``forces`` of the wrong
    shape, a non-finite or out-of-range joint position (beyond 1e6), force (beyond
    1e6 N) or time (beyond 1e9 s); or for a non-finite solution. Subclass of
    ``wbc.Error`` and ``ValueError``.

    The controller is left as it was. ``command`` is its last safe command (the
    one to keep sending), ``None`` before any accepted step.
    """

    command: _F64Array | None

@final
class ControllerConfig:
    """Everything the controller needs beside the model (see ``models/hoap3.toml``).

    Every change is checked at once: a refused one raises ``ConfigError`` and leaves
    the configuration as it was.
    """

    @staticmethod
    def from_toml(path: str | os.PathLike[str]) -> ControllerConfig:
        """Reads a TOML file. Raises ``ConfigError`` naming the file, line or field
        (also when the file cannot be read)."""

    @staticmethod
    def from_toml_string(text: str, origin: str = "<string>") -> ControllerConfig:
        """Parses a TOML document; ``origin`` names it in error messages."""

    def to_toml(self) -> str:
        """The TOML form; ``from_toml_string`` reads it back to an equal configuration."""

    @property
    def dt(self) -> float:
        """Control period [s]."""

    @property
    def gains(self) -> dict[str, float]:
        """The ``[gains]`` of the paper's four task kinds: ``relative_feet_pose``,
        ``com``, ``body_orientation``, ``joint_limits``, each in [0, 1] (share of
        the error closed per period): the gain of a ``[[stack]]`` task of that kind
        (``relative_frame_pose``, ``com``, ``orientation``, ``joint_limits``) that
        sets none.

        Setting takes a mapping of some or all of them; an unknown name or a value
        outside [0, 1] raises ``ConfigError``.
        """

    @gains.setter
    def gains(self, gains: Mapping[str, float]) -> None: ...
    @property
    def stack(self) -> list[dict[str, Any]]:
        """The stack, highest priority first, as ``[[stack]]`` declares it (the
        paper's four levels when the file declares none): levels
        ``{"name": str, "tasks": [{"kind": str, ...}]}``, each task with the keys
        of a ``[[stack]]`` task (``name``, ``frame``, ``gain``, ``weight``,
        ``joints``, ``target``). Setting takes the same form; frames and joints
        are checked against the model when a :class:`Controller` is built.
        """

    @stack.setter
    def stack(self, levels: Sequence[Mapping[str, Any]]) -> None: ...
    @property
    def stabilizer_enabled(self) -> bool:
        """Whether the stabilizer acts at start-up."""

    @stabilizer_enabled.setter
    def stabilizer_enabled(self, on: bool) -> None: ...
    @property
    def stabilizer_variants(self) -> list[str]:
        """Stabilizers the file defines besides ``default`` (``[stabilizer_variants.<name>]``)."""
    def use_stabilizer_variant(self, name: str) -> None:
        """Use ``[stabilizer_variants.<name>]`` (or ``default``) as the stabilizer."""
    @property
    def solver(self) -> dict[str, float | bool | int]:
        """Solver options (``[solver]``): ``damping``, ``rank_tolerance``,
        ``max_joint_velocity``, ``limit_margin``, ``limit_time`` (numbers),
        ``feedforward`` (bool) and ``active_set_refresh`` (int >= 1).

        Setting takes a mapping of some or all of them; an unknown name, a value of
        the wrong type or a refused value raises ``ConfigError`` naming the field.
        """

    @solver.setter
    def solver(self, options: Mapping[str, float | bool]) -> None: ...
    @property
    def damping(self) -> float:
        """Damping lambda of the pseudo-inverse (``solver.damping``, >= 0)."""

    @damping.setter
    def damping(self, value: float) -> None: ...
    @property
    def rank_tolerance(self) -> float:
        """Squared singular values below this leave the projectors (>= 0)."""

    @rank_tolerance.setter
    def rank_tolerance(self, value: float) -> None: ...
    @property
    def max_joint_velocity(self) -> float:
        """Bound on every joint's speed in the command [rad/s] (> 0)."""

    @max_joint_velocity.setter
    def max_joint_velocity(self, value: float) -> None: ...
    @property
    def limit_margin(self) -> float:
        """How far inside each joint's limits the command stays [rad or m] (>= 0)."""

    @limit_margin.setter
    def limit_margin(self, value: float) -> None: ...
    @property
    def limit_time(self) -> float:
        """Time constant of the approach to a joint limit [s] (> 0)."""

    @limit_time.setter
    def limit_time(self, value: float) -> None: ...
    @property
    def feedforward(self) -> bool:
        """Whether each task adds its reference's displacement over the next period."""

    @feedforward.setter
    def feedforward(self, on: bool) -> None: ...
    @property
    def active_set_refresh(self) -> int:
        """Periods between cold starts of the joint-limit active set (>= 1; 1: no warm start)."""

    @active_set_refresh.setter
    def active_set_refresh(self, periods: int) -> None: ...

@final
class Controller:
    """The whole-body controller: the stack of its configuration (by default the
    paper's four levels: relative feet pose, CoM, body orientation, joint
    limits) with the ZMP stabilizer, every target in the right-foot frame.

    The stance at the first step is captured and is the base of every reference.
    Calls on one controller are serialised; the GIL is released during ``step``.
    """

    def __new__(cls, model: Model, config: ControllerConfig) -> Self:
        """Raises ``ConfigError`` when a frame or joint named by ``config`` is not in
        ``model``, or a value is refused."""

    def step(
        self,
        q: npt.ArrayLike,
        forces: npt.ArrayLike,
        t: float,
        measured: npt.ArrayLike | None = None,
    ) -> _F64Array:
        """One control period; returns the joint command, shape ``(nq,)``, in the
        order of ``joint_names``, within the joint limits and the speed bound.

        ``q``: joint positions, shape ``(nq,)``. ``forces``: the 8 FSR normal forces
        [N], shape ``(8,)`` (left sole channels 0-3, then right 0-3) or ``(2, 4)``
        (row 0 left, row 1 right). ``t``: time [s].

        ``measured``: the plant's joint positions, shape ``(nq,)``; when given, the
        task errors come from them while the command integrates from ``q``, so the
        servos' deflection under load is corrected (``wbc-sim --joint-state
        feedback``).

        Raises ``StepError`` (carrying ``.command``) for a wrong shape or length or a
        non-finite or out-of-range entry of ``q``, ``forces``, ``t`` or
        ``measured``; ``TypeError`` naming the argument for values that are not real
        numbers (strings, booleans, complex). A measured ``q`` outside the limits is
        brought back inside (``telemetry()["q_outside_limits"]`` counts those
        joints). The GIL is released meanwhile.
        """

    @property
    def command(self) -> _F64Array | None:
        """The last safe command, ``None`` before the first accepted step."""

    def telemetry(self) -> dict[str, Any]:
        """Every value of the last step, right-foot frame, SI units.

        Keys: ``t``, ``steps``, ``com_desired``, ``com``, ``left_foot_desired``,
        ``left_foot`` (3,); ``zmp_desired``, ``zmp_measured`` (2, 2) rows [left,
        right]; ``zmp``, ``normal_force`` (2,); ``in_contact`` (list of 2 bools);
        ``stabilizer_enabled``, ``zmp_error``, ``stabilizer_u`` (2,),
        ``com_correction``, ``tilt`` (3,), ``stabilizer_fade``;
        ``foot_compliance`` (2, 2) rows [left, right] of (roll, pitch) (the foot
        damping), ``foot_height_offset`` (the left foot's height offset above the
        right one, from the force difference control);
        ``relative_feet_pose_error`` (6,), ``com_error``, ``body_orientation_error``
        (3,) (the configured stack's first task of each of those kinds); per task,
        in stack order: ``task_errors`` (list of ``stack_len`` arrays, the error
        before its gain; empty for a joint-space task), ``task_error_norms``
        (``stack_len``,), ``task_levels`` (list of ints); ``stack_len``,
        ``level_count``, ``task_names``;
        ``mx``, ``my``, ``mx_min``, ``my_min`` (the paper's margins, per foot),
        ``mx_min_robot``, ``my_min_robot`` (their run minima with a foot counted
        from ``feet.zmp_min_force``, as the robot's own ZMP measurement counts it),
        ``support_margin``, ``support_margin_min`` (the robot's ZMP inside its
        support polygon) (NaN when unknown); ``clamped``,
        ``max_joint_step``; ``q_outside_limits`` (joints measured beyond their limits).
        """

    def accepted_telemetry(self) -> dict[str, Any] | None:
        """The :meth:`telemetry` of the last accepted step, as it was right after
        that step; ``None`` before the first accepted step.

        It differs from :meth:`telemetry` only after a refused step, which leaves
        the controller's telemetry part-updated.
        """

    def trace_row(self, out: npt.NDArray[np.float64], row: int) -> None:
        """Write the plotted fields of the last step's telemetry into ``out[row]``.

        ``out``: a writable, C-contiguous float64 array of shape ``(n, 29)``; no
        dict is built. The row holds the values of :meth:`telemetry`'s entries,
        in this order: ``t``, ``com_desired`` (3), ``com`` (3), ``left_foot`` (3),
        ``left_foot_desired`` (3), ``zmp`` (2), ``zmp_measured`` (2 x 2,
        row-major), ``normal_force`` (2), ``in_contact`` (2, 1.0 or 0.0), ``mx``,
        ``my``, ``support_margin``, ``com_correction`` (3) (the layout of
        :attr:`wbc.sim.trace.Trace.ROW`).

        Raises:
            TypeError: ``out`` is not a float64 numpy array.
            ArgumentError: ``out`` has another shape, or is not writable or not
                C-contiguous.
            IndexError: ``row`` is not below ``n``.
            OverflowError: ``row`` is negative.
        """

    def levels(self) -> list[dict[str, Any]]:
        """The stack's levels, highest priority first: ``{"name", "dim", "tasks"}``
        per level (``dim`` its rows, ``nq`` for the closing joint-space level;
        ``tasks`` the names of its tasks)."""

    def tasks(self) -> list[dict[str, Any]]:
        """The stack's tasks in stack order (that of the telemetry and the logs):
        ``{"name", "level", "dim", "gain", "weight"}`` per task."""

    @property
    def model(self) -> Model:
        """The robot model, shared with the controller (its own workspace beside)."""

    @property
    def task_names(self) -> list[str]:
        """Task names of the stack, highest priority first."""

    @property
    def stabilizer_enabled(self) -> bool:
        """Whether the stabilizer acts. Switching fades its output in or out, so the
        command does not jump."""

    @stabilizer_enabled.setter
    def stabilizer_enabled(self, on: bool) -> None: ...
    @property
    def stance(self) -> dict[str, _F64Array] | None:
        """The stance captured at the first step (``None`` before): ``left_in_right``
        (4, 4), ``com`` (3,), ``body`` (3, 3), all in the right-foot frame."""

    @property
    def joint_names(self) -> list[str]:
        """Joint names, in the order of ``q`` and of the command."""

    @property
    def nq(self) -> int:
        """Number of joints."""

    @property
    def config(self) -> ControllerConfig:
        """A copy of the configuration the controller was built with."""

    def locked_joints(self) -> list[str]:
        """Joints held at a limit by the last step."""

    def set_reference_stance(self) -> None:
        """Hold the stance captured at the first step (the default)."""

    def set_reference_sine(
        self, a0: float = 0.0, growth: float = 0.002, period: float = 1.5
    ) -> None:
        """Experiment 1: the captured stance with the CoM moved along x by
        ``A(t) sin(2 pi t / period)``, ``A(t) = a0 + growth t`` [m, m/s, s].
        Raises ``ConfigError`` for a refused value, ``TypeError`` naming the argument
        for one that is not a real number."""

    def set_reference_walk(
        self,
        step_length: float = 0.03,
        step_height: float = 0.02,
        period: float = 3.0,
        double_support: float = 0.5,
        com_sway: float = 1.0,
        start_ramp: float = 2.0,
        com_drop: float = 0.01,
        step_width: float | None = None,
        com_height: float | None = None,
        com_offset: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """Cyclic walking, left foot first, after a start ramp of lateral sway.

        With ``step_width`` and ``com_height`` both ``None`` they are taken from the
        captured stance; give both to set them (one alone raises ``ConfigError``).
        ``com_height`` is the height at the start; the CoM comes down by ``com_drop``
        over the start ramp so that the knees stay bent through the sway.

        The parameters a scenario file's ``[reference]`` takes obey its bounds
        (:data:`REFERENCE_BOUNDS`): ``step_length`` -0.2 to 0.2 m, ``step_height``
        0 to 0.1 m, ``period`` 1 ms to 1e6 s, ``double_support`` 0 to below 1,
        ``start_ramp`` 0 to 1e6 s, ``com_sway`` 0 to 2, ``com_drop`` 0 to 0.2 m.
        Raises ``ConfigError`` naming the field (``reference.step_length``) for a
        value outside them or otherwise refused, ``TypeError`` naming the argument
        for one that is not a real number.
        """

    def set_reference_pose(
        self, left_in_right: npt.ArrayLike, com: npt.ArrayLike, body: npt.ArrayLike
    ) -> None:
        """A constant stance given whole, right-foot frame: ``left_in_right`` the
        left-foot placement (4, 4), ``com`` the CoM (3,), ``body`` the body
        orientation (3, 3). Raises ``ConfigError``
        for a wrong shape, a non-finite value or a position beyond 1e6 m, or a
        matrix that is not a rotation."""

    def insert_task(
        self,
        index: int,
        kind: Literal[
            "relative_frame_pose",
            "com",
            "orientation",
            "frame_pose",
            "frame_position",
            "frame_orientation",
            "posture",
            "joint_limits",
        ],
        name: str,
        frame: str | None = None,
        joints: list[str] | None = None,
        target: npt.ArrayLike | None = None,
        gain: float = 0.05,
        weight: float = 1.0,
    ) -> TaskHandle:
        """Inserts a task of ``kind`` (the ``[[stack]]`` kinds) as a new level at
        ``index`` (0 = highest priority; an int of any size, at most before the
        closing joint-space level, which a joint-space task joins instead; a
        negative one is refused) and returns its handle.
        ``frame`` and ``joints`` as in ``[[stack]]``; ``target`` as
        ``TaskHandle.target`` (required by the frame kinds and a posture);
        ``gain`` in [0, 1]; ``weight`` > 0.

        Raises ``ConfigError`` for an unknown kind, frame or joint, a name already
        in the stack, a full stack or a refused value.
        """

    def task(self, name: str) -> TaskHandle:
        """The handle of the task ``name``; ``KeyError`` when there is none."""

    def insert_frame_task(
        self,
        index: int,
        name: str,
        frame: str,
        kind: Literal["pose", "position", "orientation"] = "pose",
        target: npt.ArrayLike | None = None,
        gain: float = 0.05,
    ) -> TaskHandle:
        """``insert_task`` of kind ``frame_<kind>``: ``kind`` ``"pose"`` (6 rows),
        ``"position"`` or ``"orientation"`` (3 rows); ``target`` the (4, 4) placement
        of ``frame`` in the right-foot frame (required)."""

    def set_frame_task_target(self, name: str, target: npt.ArrayLike) -> None:
        """Changes the (4, 4) target of the frame task ``name``; ``KeyError`` when
        there is none of that name."""

    def set_task_gain(self, name: str, gain: float) -> None:
        """Changes the gain (in [0, 1]) of the task ``name``; ``KeyError`` for an
        unknown name, ``ConfigError`` for a refused gain."""

@final
class TaskHandle:
    """A task of a controller's stack (``Controller.insert_task``,
    ``Controller.task``): its gain and target, changed between steps."""

    @property
    def name(self) -> str:
        """The task's name in the stack, the telemetry and the logs."""

    @property
    def level(self) -> int:
        """Its level, 0 the highest priority."""

    @property
    def gain(self) -> float:
        """Share of its error closed per period, in [0, 1]; ``ConfigError`` outside."""

    @gain.setter
    def gain(self, gain: float) -> None: ...
    @property
    def target(self) -> _F64Array | None:
        """What the task tracks, right-foot frame: a (4, 4) placement (frame kinds,
        relative_frame_pose), a (3,) CoM, a (3, 3) rotation (orientation), one
        value per joint (posture), the comfort posture (joint_limits). ``None``
        for a reference-driven kind tracking the reference; setting ``None``
        gives it back to the reference."""

    @target.setter
    def target(self, target: npt.ArrayLike | None) -> None: ...

@final
class McapLogger:
    """An MCAP log of a controller run (Foxglove opens it): per ``log`` call, one
    JSON message on each of ``/joint_state`` (position, command), ``/com``,
    ``/zmp``, ``/stabilizer``, ``/task_errors`` and ``/margins``.

    ``close()`` (leaving a ``with`` block, or dropping the logger) writes the
    summary that ``mcap.reader.make_reader`` needs. Data reaches the file in
    complete chunks at least every 100 ms of log time, so an interrupted run leaves
    a file that ``mcap.reader.NonSeekingReader`` reads up to the last flush.
    """

    def __new__(
        cls,
        path: str | os.PathLike[str],
        joint_names: Sequence[str],
        start_time: float | None = None,
        queue: int = 1024,
    ) -> Self:
        """Creates (or truncates) ``path`` for a controller of these joints (model
        order). Log times are ``start_time`` [s since the Unix epoch; the wall clock
        now when ``None``] plus the controller time, so Foxglove shows the run at the
        date it ran. A thread of the logger's own encodes and writes the file; the
        steps :meth:`log` hands it (32 at a time) wait in a queue of about ``queue``
        steps at most, beyond which :meth:`log` waits for it. Raises
        ``LogFileError`` when the file cannot be created, ``ArgumentError`` for a negative, non-finite or too late (past 2554)
        ``start_time`` or a ``queue`` outside 1 to 2**20."""

    def log(self, ctrl: Controller, t: float | None = None) -> None:
        """Hands the last step of ``ctrl`` at time ``t`` [s] (the step's own when
        ``None``) to the writer thread and returns. The task layout is fixed at the
        first call. Raises ``ArgumentError`` before the controller's first accepted
        step, for another joint or task layout (``joint_names`` not the controller's
        ``joint_names``, in its order: the first that differs is named), after
        ``close()``, or for a negative
        or non-finite time; ``LogFileError`` naming the file when the writer thread could
        not write it (this step's data or an earlier one's)."""

    def add_3d(
        self,
        model: Model,
        joints: Sequence[tuple[str, str]],
        frames: tuple[str, str, str],
        sole: tuple[float, float],
        tf: int,
        scene: int,
        world: str = "world",
    ) -> None:
        """Sets up Foxglove's 3D messages of :meth:`log_frames`, the bytes
        :class:`wbc.sim.foxglove_log.FoxgloveLog` builds with the Foxglove SDK: ``/tf``
        on channel ``tf`` (``world`` to the root ``frames[2]``, then each ``(parent,
        child)`` of ``joints`` from ``model``'s kinematics) and ``/scene`` on channel
        ``scene`` (CoM, ZMPs, the soles of ``sole`` (length, width) and the support
        polygon in the right foot's frame ``frames[0]``; ``frames[1]`` is the left
        foot). Raises ``ArgumentError`` for a frame ``model`` lacks, a channel not
        given by :meth:`add_channel`, or a sole that is not positive and finite."""

    def log_frames(
        self,
        ctrl: Controller,
        t: float,
        q: npt.ArrayLike,
        root_position: npt.ArrayLike,
        root_rotation: npt.ArrayLike,
    ) -> None:
        """Hands ``/tf`` and ``/scene`` (see :meth:`add_3d`) at controller time ``t``
        [s] to the writer thread: the robot at joint positions ``q`` (model order)
        with its root at ``root_position`` (3,) and ``root_rotation`` (3, 3), the
        scene of the last step of ``ctrl``. Raises ``ArgumentError`` before
        :meth:`add_3d`, for a wrong shape, a non-finite entry or time, and as
        :meth:`log` does."""

    def add_channel(
        self,
        topic: str,
        schema_name: str,
        schema_encoding: str,
        schema: bytes,
        message_encoding: str,
    ) -> int:
        """Adds a channel of one's own, e.g. a Foxglove schema: ``add_channel("/tf",
        "foxglove.FrameTransforms", "protobuf", schema_bytes, "protobuf")``; returns
        its id for :meth:`write`. The same channel again gives the same id."""

    def write(self, channel: int, t: float, data: bytes) -> None:
        """Writes one encoded message on a channel of :meth:`add_channel` at
        controller time ``t`` [s]. Raises ``ArgumentError`` for an unknown channel, a
        negative or non-finite time, or after ``close()``."""

    def attach(self, name: str, media_type: str, data: bytes) -> None:
        """Attaches a file (e.g. the robot's URDF, ``application/xml``), stamped with
        :attr:`start_time`."""

    @property
    def start_time(self) -> float:
        """Log time of controller time 0 [s since the Unix epoch]."""

    @property
    def start_time_ns(self) -> int:
        """Log time of controller time 0 [ns since the Unix epoch], exact."""

    def flush(self) -> None:
        """Hands the data logged so far to the operating system, once the writer
        thread has written it; raises the writer's ``LogFileError`` if it failed."""

    def close(self) -> None:
        """Finishes the file (summary, indexes) and syncs it. Idempotent."""

    @property
    def closed(self) -> bool: ...
    @property
    def path(self) -> os.PathLike[str]:
        """The file being written."""

    def __del__(self) -> None:
        """Closes the file if ``close()`` was not called."""

    def __enter__(self) -> Self: ...
    def __exit__(self, *args: object) -> bool: ...

@final
class PlantFall:
    """A fall of a plant: the time of the period it fell in and why."""

    @property
    def time(self) -> float:
        """Time of the period the plant fell in [s]."""

    @property
    def cause(self) -> str:
        """What happened, in words."""

@final
class FootEdgeCore:
    """The per-step test and the counts of :class:`wbc.foot_events.FootEdgeMonitor`,
    on MuJoCo's arrays (the monitor builds it; the same operations in the same order
    as its Python form, in float64).

    ``robot`` tells per geom whether it is the robot's, ``plates`` the sole plate geom
    of each foot (left, right; at most two), ``pads`` per foot each pad's (x, y) in its
    sole frame or ``None`` where not finite, ``bounds`` per foot the pad rectangle's
    (lo_x, lo_y, hi_x, hi_y); ``dt`` the time per update [s], ``min_load`` the load
    below which a foot is not loaded [N], ``tolerance`` the distance to the edge that
    counts as on it [m], ``debounce`` the gap below which leaving and re-entering a
    state is one event [s]. Raises ``ArgumentError`` or ``IndexError`` for inconsistent
    arguments.

    The arrays of the methods: ``geom`` the active contacts' geom pairs (n, 2) int32
    (``data.contact.geom``), ``dist`` their distances (n,) float64
    (``data.contact.dist``), ``forces`` the FSR readings (2, pads) float64. Another
    dtype or number of dimensions raises ``TypeError``, other shapes ``ArgumentError``, a
    geom id out of range ``IndexError``.
    """

    def __new__(
        cls,
        robot: Sequence[bool],
        plates: Sequence[int],
        pads: Sequence[Sequence[tuple[float, float] | None]],
        bounds: Sequence[tuple[float, float, float, float]],
        dt: float,
        min_load: float,
        tolerance: float,
        debounce: float,
    ) -> Self: ...
    def reset(self) -> None:
        """Forget every event (a new run)."""
    def plates_touching(self, geom: npt.NDArray[np.int32], dist: _F64Array) -> list[bool]:
        """Whether each sole plate touches a world geom (a contact at distance <= 0)."""
    def on_edge(self, forces: _F64Array) -> list[bool]:
        """Whether each loaded foot has its centre of pressure within ``tolerance`` of
        the pad rectangle's edge (negative or non-finite readings count as zero)."""
    def update(self, geom: npt.NDArray[np.int32], dist: _F64Array, forces: _F64Array) -> None:
        """Account one step from the active contacts and the FSR readings."""
    def account_states(self, plates: tuple[bool, bool], edges: tuple[bool, bool]) -> None:
        """Account one step from each foot's plate and edge state."""
    def counts(
        self,
    ) -> tuple[list[int], list[int], list[float], list[float]]:
        """Plate onsets, edge onsets, plate time [s] and edge time [s], per foot."""

@final
class FallCore:
    """The per-step test of :class:`wbc.fall.FallDetector`, on MuJoCo's arrays (the
    detector builds it and words the cause).

    ``waist`` is the body whose height and tilt are checked, ``robot`` per geom whether
    it is the robot's, ``allowed`` per geom whether it may touch the world (as long as
    ``robot``, else ``ArgumentError``).
    """

    def __new__(cls, waist: int, robot: Sequence[bool], allowed: Sequence[bool]) -> Self: ...
    def check(
        self,
        qpos: _F64Array,
        qvel: _F64Array,
        xpos: _F64Array,
        xmat: _F64Array,
        geom: npt.NDArray[np.int32],
        dist: _F64Array,
        ground_height: float,
        min_waist_height: float,
        max_trunk_tilt: float,
    ) -> tuple[int, float, int, int] | None:
        """The first fall criterion that holds, or ``None``: ``(0, nan, -1, -1)`` a
        non-finite state, ``(1, height, -1, -1)`` the waist lower than
        ``min_waist_height`` above ``ground_height``, ``(2, tilt, -1, -1)`` the trunk
        tilted more than ``max_trunk_tilt`` [rad], ``(3, nan, robot geom, world geom)``
        a forbidden contact. ``xpos`` is (nbody, 3) and ``xmat`` (nbody, 9); a waist
        outside them raises ``IndexError``; the arrays' errors are
        :class:`FootEdgeCore`'s."""
    def forbidden_contact(
        self, geom: npt.NDArray[np.int32], dist: _F64Array
    ) -> tuple[int, int] | None:
        """The first active contact (robot geom, world geom) not allowed, or ``None``."""

@final
class ReducedPlant:
    """The reduced cart-table plant of ``wbc run`` (docs/plants.md).

    Ideal position servos (the command is the next period's measured ``q``),
    rigid flat feet, the cart-table ZMP of the kinematic CoM turned into the 8
    force readings; it falls when that ZMP leaves the support polygon of the
    soles on the ground. It satisfies :class:`wbc.plants.PlantProtocol`.

    The disturbances are a scenario's ``[disturbances]`` (docs/scenarios.md):
    ``com_offset`` [m] (the real CoM off the model's), a payload of
    ``payload_mass`` [kg] at ``payload_position`` [m] in ``payload_link``'s frame
    (the right-foot frame without a link), a ground seen tilted by
    ``ground_tilt_deg`` (roll, pitch) [deg] from ``tilt_start`` over
    ``tilt_ramp`` [s] (a ZMP bias ``h tan(angle)``), Gaussian noise of
    ``noise_std`` [N] on each reading from the plant's own generator seeded by
    ``noise_seed`` (clipped at 0 N).

    Raises ``ConfigError`` naming the argument (an unknown frame or
    ``payload_link``, a value not finite or out of range, an array of another
    shape), ``ArgumentError`` for a ``q0`` of another length or not finite,
    ``TypeError`` for a bool where a number is expected.
    """

    def __new__(
        cls,
        model: Model,
        config: ControllerConfig,
        q0: _Configuration,
        *,
        com_offset: npt.ArrayLike | None = None,
        payload_mass: float = 0.0,
        payload_position: npt.ArrayLike | None = None,
        payload_link: str | None = None,
        ground_tilt_deg: npt.ArrayLike | None = None,
        tilt_start: float = 0.0,
        tilt_ramp: float = 0.0,
        noise_std: float = 0.0,
        noise_seed: int = 0,
    ) -> Self:
        """The plant of ``model`` with the frames and sensors of ``config``, standing
        at ``q0`` (model order) at time 0; the right sole there is the ground frame."""

    @staticmethod
    def served(config: ControllerConfig) -> ControllerConfig:
        """``config`` as this plant serves it: the force difference control off and
        the foot damping counting a foot from the stabilizer's load (rigid soles).
        ``wbc run`` drives the controller with it."""

    @staticmethod
    def settled_posture(
        model: Model, config: ControllerConfig, q0: _Configuration, steps: int | None = None
    ) -> _F64Array:
        """``q0`` after ``steps`` periods of the stance reference on ideal servos
        (stabilizer off, the weight spread evenly): ``wbc run``'s start posture,
        with ``wbc run``'s 1000 periods when ``steps`` is ``None``.
        Raises ``ArgumentError`` for a ``q0`` of another length, ``StepError`` for one
        the controller refuses."""

    @property
    def time(self) -> float:
        """Time of the current period [s]."""

    @property
    def dt(self) -> float:
        """The control period [s] (the configuration's ``dt``)."""

    @property
    def mass(self) -> float:
        """Robot plus payload [kg]."""

    @property
    def joint_names(self) -> list[str]:
        """The joint order of :meth:`q`, :meth:`set_command`, :meth:`command`: the
        model's."""

    def q(self) -> _F64Array:
        """The joint positions the controller is given this period [rad], (nq,)."""

    def command(self) -> _F64Array:
        """The command applied this period [rad], (nq,) (at first, the start posture)."""

    def fsr_forces(self) -> _F64Array:
        """The 8 force readings of this period [N], (2, 4): row 0 the left sole's
        channels 0-3, row 1 the right sole's."""

    def set_command(self, q_cmd: _Configuration) -> None:
        """Takes the command for this period: the next period's measured ``q``.
        Raises ``ArgumentError`` for another length or a non-finite entry (the command
        is then unchanged)."""

    def step(self) -> None:
        """Ends the period, :attr:`time` one period on. A ZMP off the support polygon
        is a fall (latched at this period's time; the plant then measures no more
        and stays, a further ``step`` does nothing); otherwise the plant measures
        its command."""

    def check_fall(self) -> PlantFall | None:
        """The first fall, or ``None``."""

    def right_foot_view(self) -> tuple[_F64Array, _F64Array]:
        """The CoM and the left sole's origin in the right sole frame of this
        period [m], each (3,)."""

def centre_of_pressure(forces: npt.ArrayLike, positions: npt.ArrayLike) -> _F64Array | None:
    """Centre of pressure (2,) of normal forces (n,) [N] measured at ``positions`` (n, 2)
    [m]: their force-weighted mean in the positions' frame, ``None`` when no force acts.
    Negative or non-finite readings count as zero, as in the controller's estimate of
    each foot's ZMP. Raises ``ArgumentError`` for other shapes."""

@final
class FrameClock:
    """When a fixed-rate output (3D messages, a viewer's redraws) is due in
    simulated time: frames at k / ``rate`` from ``next``, due at the first time
    t with t + 1 ns at or past the next instant. One clock is shared by the
    Python loop and the compiled one, so both emit at the same instants.
    Raises ``ArgumentError`` unless ``rate`` is in (0, 1e9] per second and ``next``
    is finite."""

    def __new__(cls, rate: float, next: float = 0.0) -> Self: ...
    @property
    def rate(self) -> float:
        """Frames per simulated second."""
    @property
    def next(self) -> float:
        """When the next frame is due [s]."""
    def due(self, t: float) -> bool:
        """Whether a frame is due at ``t`` [s]; if so, the clock moves to the next
        instant past ``t``. Raises ``ArgumentError`` for a time that is not finite."""

@final
class MujocoLoop:
    """The per-step work of ``wbc-sim``'s loop on a MuJoCo plant, in two calls
    (:meth:`wbc.plant.Plant.compiled_loop` builds it, :mod:`wbc.sim.compiled_loop`
    runs it): :meth:`control` before ``mj_step``, :meth:`after_step` after it. They do
    what the Python loop does with the plant's, the log's and the trace's methods,
    in the same order and with the same arithmetic.

    ``data`` is the ``mujoco.MjData``; the joints are at ``qadr`` of ``qpos`` and
    actuators ``act`` of ``ctrl`` (the controller's joint order), the FSRs at
    ``fsr_adr`` of ``sensordata`` (left pads, then right); ``bodies`` are the right
    foot, left foot and waist; ``foot`` and ``fall`` the monitors' cores with the fall
    test's (ground height, minimum waist height, maximum tilt); ``joint_state`` as in
    :func:`wbc.sim.run_experiment`, ``q0`` the first input in ``"command"`` mode.
    ``logger`` and ``frames`` (a :class:`FrameClock` and the root body id) are the log
    and its 3D messages, ``trace`` whether to keep the trace's rows. Raises ``ArgumentError`` or
    ``IndexError`` for what does not fit.
    """

    def __new__(
        cls,
        data: Any,
        controller: Controller,
        qadr: Sequence[int],
        act: Sequence[int],
        fsr_adr: Sequence[int],
        bodies: tuple[int, int, int],
        foot: FootEdgeCore,
        fall: FallCore,
        fall_limits: tuple[float, float, float],
        joint_state: str,
        q0: Sequence[float],
        logger: McapLogger | None = None,
        frames: tuple[FrameClock, int] | None = None,
        trace: bool = True,
    ) -> Self: ...
    def control(self, t: float) -> None:
        """The control half of the step at time ``t`` [s]: the controller's step on
        the plant's joints and FSRs, the command into ``ctrl``, the log (and, when
        due, its 3D messages), the trace's row. Raises what :meth:`Controller.step`
        raises for a refused step (nothing else is then done) and what
        :meth:`McapLogger.log` raises."""

    def after_step(self) -> tuple[int, float, int, int] | None:
        """The monitors after ``mj_step``: the foot-edge accounting, then the fall
        test's hit as :meth:`FallCore.check` gives it, or ``None``."""

    def rows(self) -> npt.NDArray[np.float64]:
        """The trace's rows so far, shape (n, 29), as :meth:`Controller.trace_row`
        writes them."""

    def samples(self) -> npt.NDArray[np.float64]:
        """The plant samples so far, shape (n, 18), as
        :meth:`wbc.plant.Plant.right_foot_sample` gives them."""
