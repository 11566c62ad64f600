"""Hostile inputs at the Python boundary: each gives a ``wbc.Error`` naming the
problem or a finite command inside the limits; never a panic, never NaN."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import wbc
from conftest import HOAP3_URDF, REPO
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

TOML = (REPO / "models" / "hoap3.toml").read_text()
FORCES = np.full(8, 10.8)
KNEE = "R_LFE_R_KN_joint"

# Bounded and derandomised: the same cases on every run, seconds in CI.
CASES = settings(
    max_examples=200,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)


def controller(model: wbc.Model, text: str = TOML) -> wbc.Controller:
    return wbc.Controller(model, wbc.ControllerConfig.from_toml_string(text, "c.toml"))


def middle(model: wbc.Model) -> np.ndarray:
    return 0.5 * (model.lower_limits + model.upper_limits)


def assert_inside(model: wbc.Model, cmd: np.ndarray) -> None:
    assert np.all(np.isfinite(cmd))
    assert np.all(cmd >= model.lower_limits) and np.all(cmd <= model.upper_limits)


def test_every_wbc_exception_is_a_wbc_error() -> None:
    for cls in (wbc.ModelError, wbc.ConfigError, wbc.StepError, wbc.InternalError):
        assert issubclass(cls, wbc.Error) and issubclass(cls, Exception)
    assert issubclass(wbc.InternalError, RuntimeError)
    assert issubclass(wbc.StepError, ValueError)
    assert wbc.InternalError.command is None


def test_a_margin_wider_than_a_joint_is_refused(hoap3: wbc.Model) -> None:
    text = TOML.replace("limit_margin = 0.005", "limit_margin = 0.5")
    with pytest.raises(wbc.ConfigError, match=r"solver\.limit_margin.*_joint"):
        controller(hoap3, text)


def test_a_slow_damper_steps_from_zero(hoap3: wbc.Model) -> None:
    ctrl = controller(hoap3, TOML.replace("limit_time = 0.05", "limit_time = 10"))
    q = np.zeros(hoap3.nq)
    for k in range(50):
        q = ctrl.step(q, FORCES, k * 1e-3)
        assert_inside(hoap3, q)


def test_a_huge_q_is_refused_and_the_command_held(hoap3: wbc.Model) -> None:
    ctrl = controller(hoap3)
    good = ctrl.step(middle(hoap3), FORCES, 0.0)
    q = middle(hoap3)
    q[2] = 1e308
    with pytest.raises(wbc.StepError, match=r"q\[2\].*1e308") as info:
        ctrl.step(q, FORCES, 0.001)
    np.testing.assert_array_equal(info.value.command, good)
    np.testing.assert_array_equal(ctrl.command, good)


def test_a_knee_beyond_its_limit_is_brought_back(hoap3: wbc.Model) -> None:
    ctrl = controller(hoap3)
    q = middle(hoap3)
    q[hoap3.joint_names.index(KNEE)] = 100.0
    assert_inside(hoap3, ctrl.step(q, FORCES, 0.0))
    assert ctrl.telemetry()["q_outside_limits"] == 1


def test_booleans_are_not_numbers(hoap3: wbc.Model) -> None:
    ctrl = controller(hoap3)
    q = list(middle(hoap3))
    with pytest.raises(TypeError, match=r"^t must be a real number \(float or int\), got a bool"):
        ctrl.step(q, FORCES, True)
    with pytest.raises(TypeError, match="q must hold real numbers, got a bool"):
        ctrl.step([True] + q[1:], FORCES, 0.0)
    with pytest.raises(TypeError, match="forces must hold real numbers"):
        ctrl.step(q, [[10.0, np.bool_(True), 1.0, 1.0], [1.0] * 4], 0.0)
    assert ctrl.command is None
    with pytest.raises(TypeError, match=r"^a0 must be a real number \(float or int\), got a bool"):
        ctrl.set_reference_sine(a0=True)
    with pytest.raises(TypeError, match="got a bool"):
        ctrl.set_task_gain("com", np.bool_(False))
    config = wbc.ControllerConfig.from_toml_string(TOML)
    with pytest.raises(
        TypeError, match=r"^gains\.com must be a real number \(float or int\), got a bool"
    ):
        config.gains = {"com": True}


def test_deep_xml_is_refused_with_a_clear_error() -> None:
    text = HOAP3_URDF.read_text().replace(
        "</robot>", "<link name='deep'>" + "<x>" * 20000 + "</x>" * 20000 + "</link></robot>"
    )
    with pytest.raises(wbc.ModelError, match="nested deeper than 64"):
        wbc.Model.from_urdf_string(text)


def test_an_empty_texture_is_accepted_and_mimic_refused(hoap3: wbc.Model) -> None:
    text = HOAP3_URDF.read_text()
    textured = text.replace("</robot>", "<material name='m'><texture/></material></robot>")
    assert wbc.Model.from_urdf_string(textured).nq == hoap3.nq
    limit = re.search(r"<joint name=\"R_LFE_R_KN_joint\".*?(<limit[^>]*/>)", text, re.DOTALL)
    assert limit is not None
    mimic = text.replace(limit.group(1), limit.group(1) + "<mimic joint='ghost'/>", 1)
    with pytest.raises(wbc.ModelError, match=r"R_LFE_R_KN_joint.*mimic joint=\"ghost\""):
        wbc.Model.from_urdf_string(mimic)


def hostile_floats() -> st.SearchStrategy[float]:
    return st.one_of(
        st.floats(-3.0, 3.0),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0.0, -0.0, 1e308, -1e308, 1e-320, 1e6, 100.0, math.nan, math.inf]),
    )


@CASES
@seed(13)
@given(
    steps=st.lists(
        st.tuples(
            st.lists(hostile_floats(), min_size=0, max_size=40),
            st.lists(hostile_floats(), min_size=0, max_size=10),
            st.one_of(hostile_floats(), st.booleans()),
            st.booleans(),
        ),
        min_size=1,
        max_size=8,
    )
)
def test_hostile_steps(hoap3: wbc.Model, steps) -> None:
    ctrl = controller(hoap3)
    for q, f, t, sized in steps:
        if sized:
            q = (q + [0.3] * hoap3.nq)[: hoap3.nq]
            f = (f + [10.0] * 8)[:8]
        held = ctrl.command
        try:
            cmd = ctrl.step(q, f, t)
        except (wbc.StepError, TypeError) as e:
            assert str(e)
            now = ctrl.command
            assert (held is None and now is None) or np.array_equal(held, now)
        else:
            assert_inside(hoap3, cmd)
        assert ctrl.command is None or np.all(np.isfinite(ctrl.command))


SOLVER_FIELDS = ["damping", "max_joint_velocity", "limit_margin", "limit_time"]


@CASES
@seed(13)
@given(
    # Each setting hostile or left as the file has it (None), so that many get to step.
    values=st.fixed_dictionaries(
        {k: st.one_of(st.none(), hostile_floats()) for k in [*SOLVER_FIELDS, KNEE]}
    ),
)
def test_hostile_configs(hoap3: wbc.Model, values: dict[str, float | None]) -> None:
    text = TOML
    # Python's repr spells the non-finite values as TOML does (nan, inf, -inf).
    for key, v in values.items():
        if v is not None:
            text = re.sub(rf"(?m)^{key} = .*$", f"{key} = {v!r}", text)
    try:
        ctrl = controller(hoap3, text)
    except wbc.ConfigError as e:
        assert "c.toml" in str(e) or "config field" in str(e)
        return
    q = middle(hoap3)
    for k in range(3):
        q = ctrl.step(q, FORCES, k * 1e-3)
        assert_inside(hoap3, q)


HUGE = 1.7e308


@pytest.mark.parametrize(
    ("request_", "match"),
    [
        (lambda c: c.set_reference_walk(step_length=HUGE), r"reference\.step_length"),
        (lambda c: c.set_reference_walk(com_offset=(HUGE, 0.0)), r"reference\.com_offset"),
        (lambda c: c.set_reference_sine(a0=HUGE), r"reference\.a0"),
        (lambda c: c.set_reference_sine(growth=HUGE), r"reference\.growth"),
        (
            lambda c: c.set_reference_pose(np.eye(4), np.array([0.0, 0.0, HUGE]), np.eye(3)),
            r"'com'",
        ),
        (
            lambda c: c.set_reference_pose(
                np.array([[1, 0, 0, 0], [0, 1, 0, HUGE], [0, 0, 1, 0], [0, 0, 0, 1.0]]),
                np.array([0.0, 0.0, 0.2]),
                np.eye(3),
            ),
            r"'left_in_right'",
        ),
        (lambda c: setattr(c.task("com"), "target", np.array([HUGE, 0, 0])), r"'target'"),
        (
            lambda c: setattr(c.task("joint_limits"), "target", np.full(c.nq, HUGE)),
            r"'target'",
        ),
        (
            lambda c: c.insert_task(
                0,
                "frame_position",
                "hand",
                frame="R_HAND",
                target=np.array([[1, 0, 0, HUGE], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]),
            ),
            r"'target'",
        ),
    ],
)
def test_a_finite_but_huge_reference_or_target_is_refused(
    hoap3: wbc.Model, request_, match: str
) -> None:
    # Each was accepted, and every later step raised "the solution for q[0]
    # ('WAIST_CHEST_joint') is not finite": a frozen robot, the error naming a joint.
    ctrl = controller(hoap3)
    q = ctrl.step(middle(hoap3), FORCES, 0.0)
    with pytest.raises(wbc.ConfigError, match=match):
        request_(ctrl)
    for k in range(1, 200):
        q = ctrl.step(q, FORCES, k * 1e-3)
        assert_inside(hoap3, q)
    assert np.all(np.isfinite(ctrl.telemetry()["task_error_norms"]))
