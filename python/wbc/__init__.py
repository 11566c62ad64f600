"""wbc: hybrid kinematic/dynamic whole-body control for humanoid robots.

The controller of Galdeano, Chemori, Krut and Fraisse (IJHR 2021): a Rust core with
these Python bindings.

>>> import wbc
>>> import wbc.models
>>> model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
>>> model.nq
26
>>> ctrl = wbc.Controller(model, wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml")))
>>> cmd = ctrl.step(q, forces, t)  # doctest: +SKIP

HOAP-3's files ship in :mod:`wbc.models`. ``import wbc`` loads only the compiled
core and numpy. The simulation modules
(``wbc.plant``, ``wbc.scenes``, ``wbc.fall``, ...) need the ``sim`` extra (MuJoCo)
and are imported on first use, either explicitly (``import wbc.scenes``) or as an
attribute (``wbc.scenes``).
"""

from __future__ import annotations

import importlib
import importlib.util

from ._wbc import (
    ArgumentError,
    ConfigError,
    Controller,
    ControllerConfig,
    Error,
    FrameClock,
    InternalError,
    LogFileError,
    McapLogger,
    Model,
    ModelError,
    PlantFall,
    ReducedPlant,
    StepError,
    TaskHandle,
    __version__,
    centre_of_pressure,
)

__all__ = [
    "ArgumentError",
    "ConfigError",
    "Controller",
    "ControllerConfig",
    "Error",
    "FrameClock",
    "InternalError",
    "LogFileError",
    "McapLogger",
    "Model",
    "ModelError",
    "PlantFall",
    "ReducedPlant",
    "StepError",
    "TaskHandle",
    "__version__",
    "centre_of_pressure",
]


def __getattr__(name: str) -> object:
    # Submodules are loaded lazily so that ``import wbc`` stays light (no MuJoCo).
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
