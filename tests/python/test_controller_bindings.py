"""The controller bindings on HOAP-3: stepping on a kinematic plant (q = command),
input errors, stabilizer switching, walking, frame tasks, configuration and MCAP logs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import wbc
from conftest import HOAP3_REST, REPO

HOAP3_TOML = REPO / "models" / "hoap3.toml"
FORCES = np.full(8, 10.8)
DT = 0.001

TELEMETRY_KEYS = {
    "t", "steps", "com_desired", "com", "left_foot_desired", "left_foot",
    "zmp_desired", "zmp_measured", "zmp", "normal_force", "in_contact",
    "stabilizer_enabled", "zmp_error", "stabilizer_u", "com_correction", "tilt",
    "stabilizer_fade", "foot_compliance", "foot_height_offset",
    "relative_feet_pose_error", "com_error",
    "body_orientation_error", "task_errors", "task_error_norms", "task_levels",
    "stack_len", "level_count", "task_names",
    "mx", "my", "mx_min", "my_min", "mx_min_robot", "my_min_robot", "support_margin", "support_margin_min", "clamped", "max_joint_step", "q_outside_limits",
}  # fmt: skip


@pytest.fixture
def config() -> wbc.ControllerConfig:
    return wbc.ControllerConfig.from_toml(HOAP3_TOML)


@pytest.fixture
def ctrl(hoap3: wbc.Model, config: wbc.ControllerConfig) -> wbc.Controller:
    return wbc.Controller(hoap3, config)


def rest(ctrl: wbc.Controller) -> np.ndarray:
    return np.array([HOAP3_REST.get(n, 0.0) for n in ctrl.joint_names])


def limits(hoap3: wbc.Model) -> tuple[np.ndarray, np.ndarray]:
    return hoap3.lower_limits, hoap3.upper_limits


def run(ctrl: wbc.Controller, q: np.ndarray, n: int, t0: float = 0.0) -> np.ndarray:
    for k in range(n):
        q = ctrl.step(q, FORCES, t0 + k * DT)
    return q


def assert_within_limits(hoap3: wbc.Model, cmd: np.ndarray) -> None:
    lo, hi = limits(hoap3)
    assert np.all(np.isfinite(cmd))
    assert np.all(cmd >= lo - 1e-12) and np.all(cmd <= hi + 1e-12)


# --- stepping ---------------------------------------------------------------


def test_stand_from_rest(hoap3: wbc.Model, ctrl: wbc.Controller) -> None:
    assert ctrl.command is None
    assert ctrl.stance is None
    assert ctrl.nq == hoap3.nq and ctrl.joint_names == hoap3.joint_names
    q = rest(ctrl)
    com_errors = []
    for k in range(500):
        cmd = ctrl.step(q, FORCES, k * DT)
        assert cmd.shape == (ctrl.nq,) and cmd.dtype == np.float64
        assert_within_limits(hoap3, cmd)
        tel = ctrl.telemetry()
        com_errors.append(np.linalg.norm(tel["com_error"]))
        q = cmd
    tel = ctrl.telemetry()
    assert set(tel) == TELEMETRY_KEYS
    assert tel["steps"] == 500 and tel["t"] == pytest.approx(0.499)
    assert tel["stack_len"] == 4 and len(tel["task_error_norms"]) == 4
    assert tel["task_names"] == [
        "relative_feet_pose", "com", "body_orientation", "joint_limits",
    ]  # fmt: skip
    assert tel["task_names"] == [lv["name"] for lv in ctrl.levels()]
    assert tel["zmp_measured"].shape == (2, 2) and tel["com"].shape == (3,)
    assert tel["in_contact"] == [True, True]
    np.testing.assert_allclose(tel["normal_force"], [43.2, 43.2])
    assert com_errors[0] > 0
    assert com_errors[-1] < 0.1 * com_errors[0]
    assert com_errors[-1] < com_errors[100] < com_errors[10]
    np.testing.assert_array_equal(ctrl.command, q)
    stance = ctrl.stance
    assert stance is not None
    assert stance["left_in_right"].shape == (4, 4) and stance["body"].shape == (3, 3)
    assert stance["com"].shape == (3,)
    assert all(isinstance(n, str) and n in ctrl.joint_names for n in ctrl.locked_joints())


def test_an_overloaded_left_foot_is_raised(hoap3: wbc.Model, ctrl: wbc.Controller) -> None:
    """The force difference control, seen from Python: 60 of 86.4 N on the
    left foot where the stance plans about half raises it, and the feet's
    compliance stays at rest on even pads."""
    q = rest(ctrl)
    forces = np.array([15.0] * 4 + [6.6] * 4)
    for k in range(300):
        q = ctrl.step(q, forces, k * DT)
    tel = ctrl.telemetry()
    assert tel["foot_compliance"].shape == (2, 2)
    np.testing.assert_array_equal(tel["foot_compliance"], np.zeros((2, 2)))
    assert 1e-3 < tel["foot_height_offset"] <= 2e-3


def test_forces_as_two_by_four(ctrl: wbc.Controller, hoap3: wbc.Model) -> None:
    other = wbc.Controller(hoap3, ctrl.config)
    q = rest(ctrl)
    forces = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]) * 2.0
    a = ctrl.step(q, forces, 0.0)
    b = other.step(q, forces.reshape(2, 4), 0.0)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(other.telemetry()["normal_force"], [20.0, 52.0])
    # Lists and integer arrays are read too.
    c = wbc.Controller(hoap3, ctrl.config).step(list(q), [int(x) for x in forces], 0)
    np.testing.assert_array_equal(a, c)
    # A Fortran-ordered (2, 4) array is read row by row, and strided views
    # as their values: the same forces, the same command.
    fortran = np.asfortranarray(forces.reshape(2, 4))
    assert not fortran.flags.c_contiguous
    wide = np.repeat(q, 2)
    d = wbc.Controller(hoap3, ctrl.config).step(wide[::2], fortran, 0.0)
    np.testing.assert_array_equal(a, d)
    e = wbc.Controller(hoap3, ctrl.config).step(q, np.repeat(forces, 2)[::2], 0.0)
    np.testing.assert_array_equal(a, e)


# --- input errors -----------------------------------------------------------


def test_step_error_before_any_step(ctrl: wbc.Controller) -> None:
    q = rest(ctrl)
    q[3] = np.nan
    with pytest.raises(wbc.StepError, match=r"q\[3\]") as info:
        ctrl.step(q, FORCES, 0.0)
    assert info.value.command is None
    assert ctrl.command is None
    assert issubclass(wbc.StepError, ValueError)


def test_a_bad_measured_configuration_is_named_as_such(ctrl: wbc.Controller) -> None:
    q = run(ctrl, rest(ctrl), 10)
    previous = ctrl.command.copy()
    measured = q.copy()
    measured[2] = np.nan
    with pytest.raises(wbc.StepError, match=r"^measured\[2\] \('.*'\) is not finite$"):
        ctrl.step(q, FORCES, 0.011, measured=measured)
    np.testing.assert_array_equal(ctrl.command, previous)


@pytest.mark.parametrize(
    ("q_change", "forces", "t", "error", "match"),
    [
        ("nan", FORCES, 0.01, wbc.StepError, r"q\[5\] \('.*'\) is not finite"),
        (None, np.r_[FORCES[:6], np.inf, FORCES[7]], 0.01, wbc.StepError,
         r"force channel 6 \(right sole, channel 2\)"),
        (None, FORCES, float("nan"), wbc.StepError, "time t = NaN"),
        (None, FORCES, float("inf"), wbc.StepError, "not finite"),
        ("short", FORCES, 0.01, wbc.StepError, r"shape \(26,\)"),
        ("2d", FORCES, 0.01, wbc.StepError, r"shape \(26,\).*got \(2, 13\)"),
        (None, FORCES[:7], 0.01, wbc.StepError, r"\(8,\).*\(2, 4\).*got \(7,\)"),
        (None, np.ones((3, 3)), 0.01, wbc.StepError, r"\(8,\).*\(2, 4\).*got \(3, 3\)"),
        ("str", FORCES, 0.01, TypeError, "q must hold real numbers"),
        (None, ["a"] * 8, 0.01, TypeError, "forces must hold real numbers"),
        (None, "abcdefgh", 0.01, TypeError, "forces must hold real numbers"),
        (None, np.ones(8, dtype=bool), 0.01, TypeError, "booleans"),
        (None, FORCES, "0.01", TypeError, "'t'"),
    ],
)  # fmt: skip
def test_refused_steps_keep_the_command(
    ctrl: wbc.Controller,
    q_change: str | None,
    forces: object,
    t: object,
    error: type[Exception],
    match: str,
) -> None:
    q = run(ctrl, rest(ctrl), 10)
    previous = ctrl.command.copy()
    steps = ctrl.telemetry()["steps"]
    bad_q: object = q.copy()
    if q_change == "nan":
        bad_q[5] = np.nan
    elif q_change == "short":
        bad_q = q[:-1]
    elif q_change == "2d":
        bad_q = q.reshape(2, 13)
    elif q_change == "str":
        bad_q = ["x"] * ctrl.nq
    with pytest.raises(error, match=match) as info:
        ctrl.step(bad_q, forces, t)
    if error is wbc.StepError:
        assert isinstance(info.value, ValueError)
        np.testing.assert_array_equal(info.value.command, previous)
    np.testing.assert_array_equal(ctrl.command, previous)
    assert ctrl.telemetry()["steps"] == steps
    # The controller goes on as if nothing happened.
    ctrl.step(q, FORCES, 0.01)
    assert ctrl.telemetry()["steps"] == steps + 1


# --- stabilizer switching ---------------------------------------------------


def test_stabilizer_switch_is_smooth(hoap3: wbc.Model, ctrl: wbc.Controller) -> None:
    max_step = ctrl.config.max_joint_velocity * ctrl.config.dt
    # Uneven forces, so the stabilizer has something to correct.
    forces = np.array([14.0, 12.0, 8.0, 6.0, 13.0, 11.0, 9.0, 7.0])
    q = rest(ctrl)
    prev = None
    assert ctrl.stabilizer_enabled
    for k in range(1500):
        if k == 400:
            ctrl.stabilizer_enabled = False
            assert not ctrl.stabilizer_enabled
        if k == 900:
            ctrl.stabilizer_enabled = True
        cmd = ctrl.step(q, forces, k * DT)
        assert_within_limits(hoap3, cmd)
        if prev is not None:
            assert np.max(np.abs(cmd - prev)) <= max_step + 1e-12
        prev, q = cmd, cmd
        if k == 899:
            assert ctrl.telemetry()["stabilizer_fade"] == pytest.approx(0.0)
    assert ctrl.telemetry()["stabilizer_enabled"]


# --- references -------------------------------------------------------------


def test_walk_within_limits(hoap3: wbc.Model, ctrl: wbc.Controller) -> None:
    ctrl.set_reference_walk()
    q = rest(ctrl)
    left_y = []
    for k in range(3000):
        q = ctrl.step(q, FORCES, k * DT)
        assert_within_limits(hoap3, q)
        left_y.append(ctrl.telemetry()["com_desired"][1])
    # The CoM reference sways during the start ramp.
    assert np.ptp(left_y) > 0.005


def test_reference_choices(hoap3: wbc.Model, ctrl: wbc.Controller) -> None:
    q = run(ctrl, rest(ctrl), 5)
    stance = ctrl.stance
    ctrl.set_reference_sine(a0=0.0, growth=0.01, period=1.0)
    q = run(ctrl, q, 300, t0=0.005)
    dx = ctrl.telemetry()["com_desired"][0] - stance["com"][0]
    assert dx != pytest.approx(0.0, abs=1e-9)
    ctrl.set_reference_stance()
    ctrl.set_reference_walk(step_length=0.02, step_width=0.12, com_height=0.25)
    q = run(ctrl, q, 10, t0=0.5)
    com = stance["com"] + [0.0, 0.0, -0.005]
    ctrl.set_reference_pose(stance["left_in_right"], com, stance["body"])
    q = run(ctrl, q, 10, t0=0.6)
    np.testing.assert_allclose(ctrl.telemetry()["com_desired"], com)
    np.testing.assert_allclose(
        ctrl.telemetry()["left_foot_desired"], stance["left_in_right"][:3, 3]
    )


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda c: c.set_reference_sine(period=0.0), "reference.period"),
        (lambda c: c.set_reference_sine(a0=float("nan")), "reference"),
        (lambda c: c.set_reference_walk(period=-1.0), "reference.period"),
        (lambda c: c.set_reference_walk(double_support=1.0), "double_support"),
        (lambda c: c.set_reference_walk(step_width=0.1), "both"),
        (lambda c: c.set_reference_walk(step_width=-0.1, com_height=0.2), "step_width"),
        (lambda c: c.set_reference_pose(np.eye(3), np.zeros(3), np.eye(3)), r"\(4, 4\)"),
        (lambda c: c.set_reference_pose(np.eye(4), np.zeros(2), np.eye(3)), r"com.*\(3,\)"),
        (lambda c: c.set_reference_pose(np.eye(4), np.zeros(3), 2 * np.eye(3)), "rotation"),
        (lambda c: c.set_reference_pose(np.eye(4), [0, 0, np.nan], np.eye(3)), "finite"),
    ],
)
def test_bad_reference_parameters(ctrl: wbc.Controller, call, match: str) -> None:
    with pytest.raises(wbc.ConfigError, match=match):
        call(ctrl)


# --- frame tasks ------------------------------------------------------------


def test_frame_task(hoap3: wbc.Model, ctrl: wbc.Controller) -> None:
    q = run(ctrl, rest(ctrl), 5)
    frame = "R_HAND"
    hand = hoap3.frame_placement(q, frame, "R_FOOT")
    target = hand.copy()
    target[2, 3] += 0.01
    ctrl.insert_frame_task(3, "hand", frame, kind="position", target=target, gain=0.05)
    names = [lv["name"] for lv in ctrl.levels()]
    assert names == ["relative_feet_pose", "com", "body_orientation", "hand", "joint_limits"]
    assert ctrl.levels()[3]["dim"] == 3
    for k in range(800):
        q = ctrl.step(q, FORCES, (5 + k) * DT)
        assert_within_limits(hoap3, q)
    tel = ctrl.telemetry()
    assert tel["stack_len"] == 5 and tel["task_names"][3] == "hand"
    reached = hoap3.frame_placement(q, frame, "R_FOOT")
    assert abs(reached[2, 3] - target[2, 3]) < abs(hand[2, 3] - target[2, 3])
    ctrl.set_frame_task_target("hand", hand)
    ctrl.set_task_gain("hand", 0.1)
    assert ctrl.tasks()[3]["gain"] == 0.1 and ctrl.task("hand").gain == 0.1
    with pytest.raises(KeyError):
        ctrl.set_frame_task_target("com", hand)
    with pytest.raises(KeyError):
        ctrl.set_frame_task_target("nope", hand)
    with pytest.raises(wbc.ConfigError, match="already"):
        ctrl.insert_frame_task(0, "hand", frame, target=hand)
    with pytest.raises(wbc.ConfigError, match="unknown frame 'NOPE'"):
        ctrl.insert_frame_task(0, "other", "NOPE", target=hand)
    with pytest.raises(wbc.ConfigError, match="kind"):
        ctrl.insert_frame_task(0, "other", frame, kind="twist", target=hand)
    with pytest.raises(wbc.ConfigError, match="gain"):
        ctrl.insert_frame_task(0, "other", frame, target=hand, gain=2.0)
    with pytest.raises(TypeError):
        ctrl.insert_frame_task(0, "other", frame)
    # A level's place counts from the top only; the stack is left as it was.
    levels = len(ctrl.tasks())
    for call in (ctrl.insert_frame_task, ctrl.insert_task):
        args = ("other", frame) if call == ctrl.insert_frame_task else ("frame_pose", "other")
        with pytest.raises(wbc.ConfigError, match=r"'index'.*must be >= 0.*got -1"):
            call(-1, *args, target=hand)
        with pytest.raises(wbc.ConfigError, match=r"'index'.*must be >= 0.*got -(2\*\*70|\d{22})"):
            call(-(2**70), *args, target=hand)
        with pytest.raises(TypeError, match="bool"):
            call(True, *args, target=hand)
    assert len(ctrl.tasks()) == levels
    # Past the last level, of any size, is the end (before the joint-space level).
    ctrl.insert_task(2**64, "com", "com_last")
    assert [t["name"] for t in ctrl.tasks()][-2] == "com_last"


def test_tasks_of_every_kind_are_inserted_with_a_handle(
    hoap3: wbc.Model, ctrl: wbc.Controller
) -> None:
    q = run(ctrl, rest(ctrl), 5)
    hand = hoap3.frame_placement(q, "R_HAND", "R_FOOT")
    left = hoap3.frame_placement(q, "L_FOOT", "R_FOOT")
    arm = ["CHEST_R_SFE_joint", "R_SFE_R_SAA_joint"]
    handles = [
        ctrl.insert_task(0, "frame_position", "hand", frame="R_HAND", target=hand, gain=0.02),
        ctrl.insert_task(2, "relative_frame_pose", "feet2", frame="L_FOOT", target=left),
        ctrl.insert_task(4, "com", "com2", gain=0.01),
        ctrl.insert_task(5, "orientation", "head", frame="WAIST"),
        ctrl.insert_task(6, "posture", "arm", joints=arm, target=[0.9, -0.5], weight=2.0),
        ctrl.insert_task(0, "joint_limits", "limits2", gain=0.005),
    ]
    names = [t["name"] for t in ctrl.tasks()]
    assert names == [
        "hand", "relative_feet_pose", "feet2", "com", "com2", "head", "arm",
        "body_orientation", "joint_limits", "limits2",
    ]  # fmt: skip
    # A joint-space task joins the closing level.
    assert ctrl.levels()[-1]["tasks"] == ["joint_limits", "limits2"]
    assert handles[-1].level == len(ctrl.levels()) - 1
    assert ctrl.tasks()[6]["weight"] == 2.0
    for k in range(200):
        q = ctrl.step(q, FORCES, (5 + k) * DT)
        assert_within_limits(hoap3, q)
    tel = ctrl.telemetry()
    assert tel["stack_len"] == 10 and tel["task_names"] == names
    assert [len(e) for e in tel["task_errors"]] == [3, 6, 6, 3, 3, 3, 2, 3, 0, 0]
    assert tel["task_levels"][-2:] == [tel["level_count"] - 1] * 2
    # Targets: read back, changed, and given back to the reference.
    np.testing.assert_allclose(handles[0].target, hand)
    np.testing.assert_allclose(handles[4].target, [0.9, -0.5])
    assert handles[2].target is None
    handles[2].target = [0.0, 0.0, 0.2]
    np.testing.assert_allclose(handles[2].target, [0.0, 0.0, 0.2])
    handles[2].target = None
    assert handles[2].target is None
    handles[3].target = np.eye(3)
    assert handles[3].target.shape == (3, 3)
    assert handles[5].target.shape == (ctrl.nq,)
    handles[0].gain = 0.1
    assert ctrl.task("hand").gain == 0.1
    with pytest.raises(wbc.ConfigError, match="gain"):
        handles[0].gain = 1.5
    with pytest.raises(wbc.ConfigError, match="rotation"):
        handles[3].target = np.ones((3, 3))
    with pytest.raises(wbc.ConfigError, match="target"):
        handles[4].target = [1.0, 2.0, 3.0]
    with pytest.raises(wbc.ConfigError, match="unknown task kind 'twist'"):
        ctrl.insert_task(0, "twist", "x")  # type: ignore[arg-type]
    with pytest.raises(wbc.ConfigError, match="task.joints.*unknown joint"):
        ctrl.insert_task(0, "posture", "x", joints=["NOPE"], target=[0.0])
    with pytest.raises(wbc.ConfigError, match="target"):
        ctrl.insert_task(0, "frame_pose", "x", frame="R_HAND")
    assert "x" not in ctrl.task_names
    with pytest.raises(KeyError):
        ctrl.task("nope")
    # The model is the controller's, shared.
    assert ctrl.model.nq == ctrl.nq


def test_a_stack_declared_in_toml(hoap3: wbc.Model) -> None:
    text = HOAP3_TOML.read_text().replace(
        'tasks = [{ kind = "orientation", frame = "WAIST" }]',
        'tasks = [{ kind = "orientation", frame = "WAIST" }, '
        '{ kind = "frame_position", name = "hand", frame = "R_HAND", '
        "target = [0.05, -0.1, 0.25], gain = 0.01, weight = 0.5 }]",
    )
    ctrl = wbc.Controller(hoap3, wbc.ControllerConfig.from_toml_string(text))
    assert ctrl.task_names == [
        "relative_feet_pose", "com", "body_orientation", "hand", "joint_limits",
    ]  # fmt: skip
    assert ctrl.levels()[2] == {"name": "body_orientation", "dim": 6,
                                "tasks": ["body_orientation", "hand"]}  # fmt: skip
    bad = text.replace('frame = "R_HAND"', 'frame = "R_HANDD"')
    with pytest.raises(
        wbc.ConfigError, match=r"stack\[2\]\.tasks\[1\]\.frame.*did you mean 'R_HAND'"
    ):
        wbc.Controller(hoap3, wbc.ControllerConfig.from_toml_string(bad))


# --- configuration ----------------------------------------------------------


def test_config_round_trip_and_properties(hoap3: wbc.Model, config: wbc.ControllerConfig) -> None:
    again = wbc.ControllerConfig.from_toml_string(config.to_toml())
    assert again == config
    assert set(config.gains) == {"relative_feet_pose", "com", "body_orientation", "joint_limits"}
    config.gains = {"com": 0.1}
    assert config.gains["com"] == 0.1 and config.gains["relative_feet_pose"] == 0.05
    with pytest.raises(wbc.ConfigError, match="gains.com"):
        config.gains = {"com": 1.5}
    with pytest.raises(wbc.ConfigError, match="gains.speed"):
        config.gains = {"speed": 0.1}
    assert config.gains["com"] == 0.1
    assert config.stabilizer_enabled
    config.stabilizer_enabled = False
    ctrl = wbc.Controller(hoap3, config)
    assert not ctrl.stabilizer_enabled
    assert ctrl.config.gains["com"] == 0.1
    assert "enabled = false" in config.to_toml()


def test_config_errors(hoap3: wbc.Model, tmp_path: Path) -> None:
    assert issubclass(wbc.ConfigError, ValueError)
    text = HOAP3_TOML.read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(re.sub(r"(?m)^com = .*$", 'com = "fast"', text))
    with pytest.raises(wbc.ConfigError, match=r"bad\.toml, line \d+"):
        wbc.ControllerConfig.from_toml(bad)
    with pytest.raises(wbc.ConfigError, match="cannot read config file"):
        wbc.ControllerConfig.from_toml(tmp_path / "missing.toml")
    with pytest.raises(wbc.ConfigError, match="gains.com"):
        wbc.ControllerConfig.from_toml_string(re.sub(r"(?m)^com = .*$", "com = 3.0", text))
    with pytest.raises(wbc.ConfigError, match="my.toml, line"):
        wbc.ControllerConfig.from_toml_string("dt = [", "my.toml")
    wrong = wbc.ControllerConfig.from_toml_string(text.replace('body = "WAIST"', 'body = "TORSO"'))
    with pytest.raises(wbc.ConfigError, match="frames.body.*unknown frame 'TORSO'"):
        wbc.Controller(hoap3, wrong)


# --- MCAP -------------------------------------------------------------------

TOPICS = {"/joint_state", "/com", "/zmp", "/stabilizer", "/task_errors", "/margins"}


def test_mcap_logger(hoap3: wbc.Model, ctrl: wbc.Controller, tmp_path: Path) -> None:
    from mcap.reader import make_reader

    path = tmp_path / "run.mcap"
    n = 250
    q = rest(ctrl)
    with wbc.McapLogger(path, ctrl.joint_names) as log:
        with pytest.raises(ValueError, match="not run"):
            log.log(ctrl)
        for k in range(n):
            q_in = q
            q = ctrl.step(q, FORCES, k * DT)
            log.log(ctrl, k * DT)
            if k == 0:
                first = (q_in.copy(), q.copy())
    assert log.closed
    with pytest.raises(ValueError, match="closed"):
        log.log(ctrl)
    log.close()

    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic for c in summary.channels.values()}
        assert topics == TOPICS
        counts = summary.statistics.channel_message_counts
        assert {summary.channels[c].topic: v for c, v in counts.items()} == dict.fromkeys(TOPICS, n)
        seen: dict[str, list[dict]] = {t: [] for t in TOPICS}
        for _schema, channel, message in reader.iter_messages():
            seen[channel.topic].append(json.loads(message.data))
    joint = seen["/joint_state"][0]
    np.testing.assert_allclose(joint["position"], first[0])
    np.testing.assert_allclose(joint["command"], first[1])
    last = seen["/com"][-1]
    actual = [last["actual"][axis] for axis in "xyz"]
    np.testing.assert_allclose(actual, ctrl.telemetry()["com"])
    assert last["t"] == pytest.approx((n - 1) * DT)
    task = seen["/task_errors"][-1]
    assert list(task["errors"]) == ctrl.task_names
    assert len(task["errors"]["relative_feet_pose"]) == 6
    assert task["norms"]["joint_limits"] == pytest.approx(ctrl.telemetry()["task_error_norms"][3])
    stab = seen["/stabilizer"][-1]
    assert stab["enabled"] is True
    tel = ctrl.telemetry()
    assert stab["foot_height_offset"] == pytest.approx(tel["foot_height_offset"])
    for side, row in (("left", 0), ("right", 1)):
        got = [stab[f"foot_compliance_{side}"][axis] for axis in "xy"]
        np.testing.assert_allclose(got, tel["foot_compliance"][row])
    margins = seen["/margins"][-1]
    for key in ("mx_min_robot", "my_min_robot"):
        want = tel[key]
        assert margins[key] is None if np.isnan(want) else margins[key] == pytest.approx(want)


def test_mcap_logger_dropped_without_close(ctrl: wbc.Controller, tmp_path: Path) -> None:
    from mcap.reader import make_reader

    path = tmp_path / "dropped.mcap"
    log = wbc.McapLogger(path, ctrl.joint_names)
    q = rest(ctrl)
    for k in range(20):
        q = ctrl.step(q, FORCES, k * DT)
        log.log(ctrl)
    del log
    with path.open("rb") as f:
        reader = make_reader(f)
        assert sum(1 for _ in reader.iter_messages()) == 20 * len(TOPICS)


def test_mcap_logger_errors(ctrl: wbc.Controller, tmp_path: Path) -> None:
    with pytest.raises(OSError):
        wbc.McapLogger(tmp_path / "no" / "such" / "dir.mcap", ctrl.joint_names)
    with wbc.McapLogger(tmp_path / "few.mcap", ctrl.joint_names[:3]) as log:
        ctrl.step(rest(ctrl), FORCES, 0.0)
        with pytest.raises(ValueError, match="joint_state"):
            log.log(ctrl)
        with pytest.raises(ValueError, match="time"):
            log.log(ctrl, -1.0)


# --- stubs ------------------------------------------------------------------


@pytest.mark.parametrize("name", ["Controller", "ControllerConfig", "McapLogger"])
def test_stubs_describe_the_controller_classes(name: str) -> None:
    import ast

    stub = Path(wbc.__file__).with_name("_wbc.pyi")
    tree = ast.parse(stub.read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    assert {"ConfigError", "StepError", name} <= set(classes)
    stubbed = {
        n.name
        for n in classes[name].body
        if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")
    }
    public = {n for n in dir(getattr(wbc, name)) if not n.startswith("_")}
    assert stubbed == public
    assert name in wbc.__all__


# --- the stack from Python ----------------------------------------------------


def test_stack_is_read_and_declared_from_python(
    hoap3: wbc.Model, config: wbc.ControllerConfig
) -> None:
    levels = config.stack
    names = [level["name"] for level in levels]
    assert names == ["relative_feet_pose", "com", "body_orientation", "joint_limits"]
    assert levels[0]["tasks"][0]["kind"] == "relative_frame_pose"
    # A posture task of the two elbows added to the orientation level.
    joints = ["R_SHR_R_EB_joint", "L_SHR_L_EB_joint"]
    posture = {"kind": "posture", "name": "arms", "gain": 0.01, "weight": 0.5, "joints": joints}
    levels[2]["tasks"].append(posture)
    config.stack = levels
    assert config.stack[2]["tasks"][1] == posture
    ctrl = wbc.Controller(hoap3, config)
    assert ctrl.levels()[2]["tasks"] == ["body_orientation", "arms"]
    arms = next(t for t in ctrl.tasks() if t["name"] == "arms")
    assert (arms["level"], arms["dim"], arms["gain"], arms["weight"]) == (2, 2, 0.01, 0.5)
    assert_within_limits(hoap3, run(ctrl, rest(ctrl), 50))
    # The TOML form carries it.
    assert wbc.ControllerConfig.from_toml_string(config.to_toml()).stack == config.stack


@pytest.mark.parametrize(
    ("levels", "message"),
    [
        ([], "needs at least one level"),
        ([{"name": "x"}], "missing field `tasks`"),
        ([{"name": "x", "tasks": [{"kind": "com", "colour": 1}]}], "unknown field `colour`"),
        ("relative_feet_pose", 'a list of levels {"name": str, "tasks": [{"kind": str, ...}]} was'),
        ([{"name": "x", "tasks": [{"kind": "com", "gain": 2.0}]}], "stack[0].tasks[0].gain"),
        ([{"name": "x", "tasks": [{"kind": "com", "gain": float("nan")}]}], "not JSON-like"),
    ],
)
def test_a_bad_stack_is_refused_and_the_old_one_kept(
    config: wbc.ControllerConfig, levels: object, message: str
) -> None:
    before = config.stack
    with pytest.raises(wbc.ConfigError, match=re.escape(message)):
        config.stack = levels  # type: ignore[assignment]
    assert config.stack == before
