"""The robot data shipped inside the package: robot descriptions and controller
configurations (HOAP-3 and the Unitree G1), and HOAP-3's URDF.

The files are the repository's ``models/`` folder, installed with the wheel, so
that every command finds them from any working directory:

>>> import wbc.models
>>> wbc.models.path("hoap3.urdf").name
'hoap3.urdf'
>>> sorted(wbc.models.names())
['g1.robot.toml', 'g1.toml', 'hoap3.robot.toml', 'hoap3.toml', 'hoap3.urdf']

The G1's URDF and meshes come from the Python package ``example-robot-data``
(see :mod:`wbc.robot`).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["HOAP3_CONFIG", "HOAP3_URDF", "names", "path"]

_SUFFIXES = (".urdf", ".toml", ".xml")


def _root() -> Path:
    # An installed wheel (or a source tree) is a folder on disk, never a zip:
    # the compiled core next to this package cannot be imported from a zip.
    return Path(str(resources.files(__name__)))


def names() -> list[str]:
    """The data files shipped in the package (URDF, TOML, MJCF), by file name."""
    return sorted(p.name for p in _root().iterdir() if p.suffix in _SUFFIXES)


def path(name: str) -> Path:
    """The absolute path of the shipped data file ``name`` (e.g. ``"hoap3.urdf"``).

    Raises:
        FileNotFoundError: no such file ships with the package; the message lists those
            that do.
    """
    p = _root() / name
    if Path(name).name != name or not p.is_file():
        raise FileNotFoundError(
            f"wbc.models has no file {name!r}; it ships {', '.join(names()) or 'nothing'}"
        )
    return p


HOAP3_URDF = path("hoap3.urdf")
"""HOAP-3's robot description."""
HOAP3_CONFIG = path("hoap3.toml")
"""HOAP-3's controller configuration."""
