"""Shared fixtures of the Python tests.

The tests run against the installed ``wbc`` package (``pip install .``); the header
of the run says which one was imported.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import wbc
from wbc.hoap3 import REST_POSTURE

REPO = Path(__file__).resolve().parents[2]
HOAP3_URDF = REPO / "models" / "hoap3.urdf"

# Rest ("zero") posture of docs/design.md ("HOAP-3 data"), by joint name [rad].
HOAP3_REST = REST_POSTURE


def configuration(model: wbc.Model, values: dict[str, float]) -> np.ndarray:
    """A configuration in the model's joint order from values by joint name (0 elsewhere)."""
    names = model.joint_names
    unknown = set(values) - set(names)
    assert not unknown, f"joints not in the model: {sorted(unknown)}"
    return np.array([values.get(n, 0.0) for n in names])


@pytest.fixture(scope="session")
def hoap3() -> wbc.Model:
    return wbc.Model.from_urdf(HOAP3_URDF)


@pytest.fixture(scope="session")
def hoap3_rest(hoap3: wbc.Model) -> np.ndarray:
    return configuration(hoap3, HOAP3_REST)


class MaxErrors:
    """Largest differences seen against a reference, by quantity, for the run summary."""

    def __init__(self) -> None:
        self.values: dict[str, float] = {}

    def record(self, quantity: str, error: float) -> None:
        self.values[quantity] = max(self.values.get(quantity, 0.0), float(error))


MAX_ERRORS = MaxErrors()


@pytest.fixture(scope="session")
def max_errors() -> MaxErrors:
    return MAX_ERRORS


def pytest_report_header(config: pytest.Config) -> str:
    return f"wbc {wbc.__version__} from {Path(wbc.__file__).parent}"


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    if not MAX_ERRORS.values:
        return
    terminalreporter.section("wbc against Pinocchio: largest absolute differences")
    for quantity, error in sorted(MAX_ERRORS.values.items()):
        terminalreporter.write_line(f"{quantity:<48} {error:.3e}")
