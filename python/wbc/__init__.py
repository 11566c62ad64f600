"""wbc: hybrid kinematic/dynamic whole-body control for humanoid robots.

The controller of Galdeano, Chemori, Krut and Fraisse (IJHR 2021): a Rust core with
these Python bindings.

>>> import wbc
>>> model = wbc.Model.from_urdf("models/hoap3.urdf")
>>> model.nq
26

``import wbc`` loads only the compiled core and numpy. The simulation modules
(``wbc.plant``, ``wbc.scenes``, ``wbc.fall``, ...) need the ``sim`` extra (MuJoCo)
and are imported on first use, either explicitly (``import wbc.scenes``) or as an
attribute (``wbc.scenes``).
"""

from __future__ import annotations

import importlib
import importlib.util

from ._wbc import Model, ModelError, __version__

# Controller classes of the core are re-exported here, next to the model, as they
# are bound:
#   from ._wbc import Controller, ControllerConfig

__all__ = [
    "Model",
    "ModelError",
    "__version__",
]


def __getattr__(name: str) -> object:
    # Submodules are loaded lazily so that ``import wbc`` stays light (no MuJoCo).
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
