"""Checks of models/hoap3.urdf against the HOAP-3 data of docs/design.md (Pinocchio)."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from wbc.hoap3 import REST_POSTURE

URDF = Path(__file__).resolve().parents[2] / "models" / "hoap3.urdf"

REST = REST_POSTURE


@pytest.fixture(scope="module")
def fixed_model() -> pin.Model:
    return pin.buildModelFromUrdf(str(URDF))


@pytest.fixture(scope="module")
def floating_model() -> pin.Model:
    # With a floating base the WAIST inertia belongs to the base joint and counts.
    return pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())


def q_of(model: pin.Model, values: dict[str, float]) -> np.ndarray:
    q = pin.neutral(model)
    for name, v in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = v
    return q


def frame_pos(model: pin.Model, q: np.ndarray, name: str) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(name)].translation.copy()


def test_dimensions(fixed_model: pin.Model) -> None:
    assert fixed_model.name == "hoap3"
    assert fixed_model.nq == 26
    assert fixed_model.nv == 26
    for frame in (
        "HEAD",
        "EYE",
        "REYE",
        "LEYE",
        "R_HAND",
        "L_HAND",
        "R_FOOT",
        "L_FOOT",
        "R_SOLE_ANKLE",
        "L_SOLE_ANKLE",
        "R_GRIP",
        "L_GRIP",
        "R_HAND_TIP",
        "L_HAND_TIP",
        "IMU",
    ):
        assert fixed_model.existFrame(frame), frame


def test_limits_contain_rest(fixed_model: pin.Model) -> None:
    q = q_of(fixed_model, REST)
    assert np.all(q >= fixed_model.lowerPositionLimit)
    assert np.all(q <= fixed_model.upperPositionLimit)


def test_mass_and_com(floating_model: pin.Model) -> None:
    q = pin.neutral(floating_model)
    data = floating_model.createData()
    assert pin.computeTotalMass(floating_model) == pytest.approx(8.8024, abs=1e-9)
    com = pin.centerOfMass(floating_model, data, q)
    np.testing.assert_allclose(com, [-0.0218, 0.0003, 0.0124], atol=1e-4)
    sole_z = frame_pos(floating_model, q, "R_FOOT")[2]
    assert com[2] - sole_z == pytest.approx(0.317, abs=5e-4)


@pytest.mark.parametrize(
    ("frame", "expected"),
    [
        ("R_FOOT", [-0.021, -0.044, -0.305]),
        ("L_FOOT", [-0.021, 0.044, -0.305]),
        ("R_SOLE_ANKLE", [-0.035, -0.039, -0.305]),
        ("L_SOLE_ANKLE", [-0.035, 0.039, -0.305]),
        ("HEAD", [-0.020, 0.0, 0.603 - 0.305]),
        ("R_HAND_TIP", [0.247, -0.111, 0.125]),
        ("L_HAND", [0.1788, 0.111, 0.125]),
    ],
)
def test_frames_at_zero(fixed_model: pin.Model, frame: str, expected: list[float]) -> None:
    q = pin.neutral(fixed_model)
    np.testing.assert_allclose(frame_pos(fixed_model, q, frame), expected, atol=1e-9)


def test_rest_posture_soles(floating_model: pin.Model) -> None:
    q = q_of(floating_model, REST)
    for frame, side in (("R_FOOT", -1.0), ("L_FOOT", 1.0)):
        pos = frame_pos(floating_model, q, frame)
        np.testing.assert_allclose(pos, [-0.0251, side * 0.0634, -0.3011], atol=1e-4)
    data = floating_model.createData()
    com = pin.centerOfMass(floating_model, data, q)
    sole_z = frame_pos(floating_model, q, "R_FOOT")[2]
    assert com[2] - sole_z == pytest.approx(0.306, abs=5e-4)
