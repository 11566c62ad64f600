"""Shared fixtures of the Python tests.

The tests run against the installed ``wbc`` package (``pip install .``); the header
of the run says which one was imported.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import wbc

REPO = Path(__file__).resolve().parents[2]
HOAP3_URDF = REPO / "models" / "hoap3.urdf"

# Rest ("zero") posture of figures.md section 4, by joint name [rad]; joints not
# listed are at 0.
HOAP3_REST = {
    "CHEST_R_SFE_joint": 0.872665,
    "R_SFE_R_SAA_joint": -0.523599,
    "R_SAA_R_SHR_joint": -0.523599,
    "R_SHR_R_EB_joint": -1.047198,
    "R_EB_R_WR_joint": -0.523599,
    "CHEST_L_SFE_joint": 0.872665,
    "L_SFE_L_SAA_joint": 0.523599,
    "L_SAA_L_SHR_joint": 0.523599,
    "L_SHR_L_EB_joint": -1.047198,
    "L_EB_L_WR_joint": -0.523599,
    "WAIST_R_LR_joint": -0.174533,
    "R_LR_R_LAA_joint": -0.087266,
    "R_LAA_R_LFE_joint": -0.174533,
    "R_LFE_R_KN_joint": 0.349066,
    "R_KN_R_AFE_joint": -0.174533,
    "R_AFE_R_AAA_joint": 0.104720,
    "WAIST_L_LR_joint": 0.174533,
    "L_LR_L_LAA_joint": 0.087266,
    "L_LAA_L_LFE_joint": -0.174533,
    "L_LFE_L_KN_joint": 0.349066,
    "L_KN_L_AFE_joint": -0.174533,
    "L_AFE_L_AAA_joint": -0.104720,
}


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
