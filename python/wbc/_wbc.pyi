"""Type stubs of the compiled core ``wbc._wbc`` (re-exported by ``wbc``)."""

import os

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

__version__: str

_Configuration: TypeAlias = npt.ArrayLike
"""A joint configuration: any 1-D array-like of ``nq`` real numbers, in the order of
``Model.joint_names``. A float64 array is read as it is; lists, tuples, integer and
float32 arrays are converted to float64. Booleans, complex numbers and strings raise
``TypeError``; another shape or length, or a non-finite entry, raises ``ValueError``."""

_F64Array: TypeAlias = npt.NDArray[np.float64]

class ModelError(ValueError):
    """A robot description (URDF) that cannot become a model.

    The message names the link, joint or field at fault (unreadable file, XML error,
    missing parent or child link, cycle, several roots, unknown joint type, zero axis,
    non-finite number, negative mass, inertia not positive semi-definite, lower limit
    above upper).
    """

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

    @property
    def name(self) -> str:
        """Robot name from the URDF."""

    @property
    def nq(self) -> int:
        """Number of movable joints, the length of ``q``."""

    @property
    def joint_names(self) -> list[str]:
        """Movable joint names, in the order of ``q``."""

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

        Raises ``KeyError`` for an unknown frame name.
        """

    def frame_jacobian(
        self, q: _Configuration, frame: str, reference: str | None = None
    ) -> _F64Array:
        """Jacobian of ``frame`` relative to ``reference``, expressed in ``reference``,
        shape ``(6, nq)``: rows 0-2 the velocity of the frame origin, rows 3-5 the
        angular velocity.

        Raises ``KeyError`` for an unknown frame name.
        """

    def com(self, q: _Configuration, reference: str | None = None) -> _F64Array:
        """Whole-body centre of mass in ``reference``, shape ``(3,)`` [m]."""

    def com_jacobian(self, q: _Configuration, reference: str | None = None) -> _F64Array:
        """Jacobian of the centre of mass seen from ``reference``, expressed in it,
        shape ``(3, nq)``."""
