"""Robot descriptions (wbc.robot): the shipped ones, bad ones, and the G1 in MuJoCo."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import pytest
import wbc
import wbc.robot as robots
from conftest import REPO

os.environ.setdefault("MUJOCO_GL", "egl")

MODELS = REPO / "models"


def test_shipped_robots() -> None:
    assert robots.names() == ["g1", "hoap3"]
    for name in robots.names():
        assert (MODELS / f"{name}.robot.toml").is_file()


def test_hoap3_postures_are_one_table() -> None:
    """Rest = the configuration's comfort posture plus the five held joints; start = rest
    with hip yaw, hip roll and ankle roll at zero."""
    hoap3 = robots.load("hoap3")
    model = wbc.Model.from_urdf(hoap3.urdf)
    assert sorted(hoap3.rest) == sorted(model.joint_names)
    config = wbc.ControllerConfig.from_toml(hoap3.config)
    assert config is not None
    assert hoap3.rest["R_LFE_R_KN_joint"] == pytest.approx(0.349066)
    assert hoap3.rest["R_EB_R_WR_joint"] == pytest.approx(-0.523599)
    changed = {k for k in hoap3.rest if hoap3.rest[k] != hoap3.start[k]}
    assert changed == {
        "WAIST_R_LR_joint",
        "R_LR_R_LAA_joint",
        "R_AFE_R_AAA_joint",
        "WAIST_L_LR_joint",
        "L_LR_L_LAA_joint",
        "L_AFE_L_AAA_joint",
    }
    assert all(hoap3.start[k] == 0.0 for k in changed)
    # Servo groups: first match wins.
    assert hoap3.servo_gains("H_PAN_H_TILT_joint").kp == 5.0
    assert hoap3.servo_gains("R_EB_R_WR_joint").kp == 1.0
    assert hoap3.servo_gains("R_SHR_R_EB_joint").kp == 40.0
    assert hoap3.servo_gains("R_LFE_R_KN_joint").kp == 500.0


def test_g1_description() -> None:
    g1 = robots.load("g1")
    assert g1.urdf.name == "g1_29dof_rev_1_0.urdf" and g1.urdf.is_file()
    assert "example-robot-data" in str(g1.urdf)
    model = g1.model()
    assert model.nq == 29
    assert sorted(g1.rest) == sorted(model.joint_names)
    for joint in model.joint_names:
        assert g1.servo_gains(joint).kp > 0.0
    assert g1.servo_gains("left_knee_joint").kp == 2000.0
    assert g1.servo_gains("left_wrist_yaw_joint").kp == 20.0
    # The soles are declared frames, the sensors a rectangle in them.
    assert g1.frames.right_foot == "right_sole"
    q = g1.posture(model.joint_names, "start")
    left = model.frame_placement(q, "left_sole", "right_sole")
    assert left[1, 3] == pytest.approx(0.17, abs=0.005)
    assert abs(left[2, 3]) < 0.002
    np.testing.assert_allclose(np.abs(g1.feet.fsr), [[[0.08, 0.028]] * 4] * 2)


def _write(tmp_path: Path, text: str, name: str = "r.robot.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda t: t.replace('urdf = "hoap3.urdf"', 'urdf = "missing.urdf"'),
            r"field `urdf`: no such file",
        ),
        (
            lambda t: t.replace(
                'urdf = "hoap3.urdf"',
                'urdf = { package = "no-such-robot-package", path = "robot.urdf" }',
            ),
            r"field `urdf`: the Python package 'no-such-robot-package' is not installed",
        ),
        (
            lambda t: t.replace(
                'urdf = "hoap3.urdf"',
                'urdf = { package = "example-robot-data", path = "robots/none.urdf" }',
            ),
            r"field `urdf`: the package 'example-robot-data' has no file 'robots/none.urdf'",
        ),
        (lambda t: t.replace("kp = 5.0", "kp = -5.0"), r"field `sim.servos\[0\].kp`: must be >= 0"),
        (
            lambda t: t.replace('root = "WAIST"', "root = 3"),
            r"field `sim.root`: must be a non-empty",
        ),
        (lambda t: t.replace("[sim.walk]", "[sim.wlak]"), r"field `sim.wlak`: unknown key"),
        (lambda t: t + "\n[postures.sit]\nx = 1.0\n", r"field `postures.sit`: unknown"),
        (
            lambda t: t.replace("H_PAN_H_TILT_joint = 0.0", 'H_PAN_H_TILT_joint = "up"'),
            r"field `postures.rest.H_PAN_H_TILT_joint`: must be a finite number",
        ),
    ],
)
def test_bad_descriptions_are_one_line_naming_the_field(
    tmp_path: Path, edit: object, message: str
) -> None:
    text = (
        (MODELS / "hoap3.robot.toml")
        .read_text()
        .replace('config = "hoap3.toml"', f'config = "{MODELS / "hoap3.toml"}"')
    )
    (tmp_path / "hoap3.urdf").symlink_to(MODELS / "hoap3.urdf")
    path = _write(tmp_path, edit(text))  # type: ignore[operator]
    with pytest.raises(robots.RobotError, match=message) as e:
        robots.load(path)
    assert "\n" not in str(e.value) and str(path) in str(e.value)


def test_unknown_robot_and_bad_file_exit_3_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from wbc.sim.cli import main

    assert main(["stand", "--robot", "nao", "--no-video", "--quiet"]) == 3
    err = capsys.readouterr().err.strip()
    assert err == "wbc-sim: unknown robot 'nao'; known: g1, hoap3"
    bad = _write(tmp_path, "name = 'x'\nconfig = 'c.toml'\n")
    assert main(["stand", "--robot", str(bad), "--no-video", "--quiet"]) == 3
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"robot {bad}: field `urdf`" in err


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('root = "WAIST"', 'root = "PELVIS"', r"field `sim.root`: the model has no link 'PELVIS'"),
        (
            'joints = ["*"]',
            'joints = ["*_KN_*"]',
            r"field `sim.servos`: no group matches joint 'WAIST_CHEST_joint'",
        ),
        (
            "WAIST_R_LR_joint = 0.0",
            "WAIST_R_LR_jiont = 0.0",
            r"field `postures.start.WAIST_R_LR_jiont`: the model has no such joint",
        ),
        (
            "R_EB_R_WR_joint = -0.523599",
            "R_EB_R_WR_joint = -30.0",
            r"field `postures.rest.R_EB_R_WR_joint`: -30 is outside the joint's limits \[-",
        ),
    ],
)
def test_names_the_model_lacks_exit_3_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], old: str, new: str, message: str
) -> None:
    from wbc.sim.cli import main

    text = (
        (MODELS / "hoap3.robot.toml")
        .read_text()
        .replace('config = "hoap3.toml"', f'config = "{MODELS / "hoap3.toml"}"')
    )
    (tmp_path / "hoap3.urdf").symlink_to(MODELS / "hoap3.urdf")
    assert old in text
    path = _write(tmp_path, text.replace(old, new))
    assert main(["stand", "--robot", str(path), "--no-video", "--quiet"]) == 3
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert re.search(message, err), err


def test_g1_stands_and_walks_in_mujoco(tmp_path: Path) -> None:
    """A few seconds of the G1 in MuJoCo: settling, the sway's start and its first step,
    stabilizer on. No fall, finite margins, a foot lifted."""
    pytest.importorskip("mujoco")
    from wbc.sim.runner import StepInfo, run_experiment

    single = [0]

    def count(info: StepInfo) -> None:
        if sum(bool(c) for c in info.telemetry["in_contact"]) == 1:
            single[0] += 1

    result = run_experiment(
        "walk",
        "on",
        tmp_path,
        robot="g1",
        duration=4.0,
        settle=0.5,
        video=False,
        progress=False,
        plots=False,
        log="never",
        hook=count,
    )
    s = result.summary
    assert not s["fell"], s["fall_cause"]
    assert s["duration"] == pytest.approx(4.5, abs=1e-9)
    for key in ("mx_min", "my_min"):
        assert s[key] is not None and math.isfinite(s[key]) and s[key] > 0.0
    assert s["params"]["step_length"] == 0.04
    # The first swing started: the controller saw one foot alone on the ground.
    assert single[0] > 100


def test_a_package_uri_without_its_folder_exits_3_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A copied URDF whose ``package://NAME/`` meshes have no folder ``NAME`` above it
    is refused with the description, not by a traceback in the run."""
    from wbc.sim.cli import main

    urdf = (
        (MODELS / "hoap3.urdf")
        .read_text()
        .replace(
            '<visual name="WAIST_geom0">',
            '<visual><geometry><mesh filename="package://nowhere/m.stl"/></geometry></visual>'
            '<visual name="WAIST_geom0">',
            1,
        )
    )
    (tmp_path / "hoap3.urdf").write_text(urdf)
    text = (
        (MODELS / "hoap3.robot.toml")
        .read_text()
        .replace('config = "hoap3.toml"', f'config = "{MODELS / "hoap3.toml"}"')
    )
    path = _write(tmp_path, text)
    assert main(["stand", "--robot", str(path), "--no-video", "--quiet"]) == 3
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert re.search(r"field `urdf`: .*no folder 'nowhere' above it", err), err


@pytest.mark.parametrize("name", ["hoap3", "g1"])
def test_the_video_camera_frames_each_robot_whole(name: str) -> None:
    """The default camera distance leaves the robot's root, its feet and its highest
    link inside the frame's height (MuJoCo's 45 degree field of view, the camera on
    the root): HOAP-3 at 1.1 m as before, the G1 further away."""
    from wbc.video import camera_distance

    robot = robots.load(name)
    model = robot.model()
    q = robot.posture(model.joint_names, "start")
    foot = robot.frames.right_foot
    heights = [model.frame_placement(q, f, foot)[2, 3] for f in model.frame_names]
    root = model.frame_placement(q, robot.sim.root, foot)[2, 3]
    distance = camera_distance(root)
    half_view = distance * math.tan(math.radians(22.5))
    assert half_view >= 1.05 * max(root, max(heights) - root), (distance, root, max(heights))
    if name == "hoap3":
        assert distance == 1.1
    else:
        assert distance == pytest.approx(3.0 * root) and distance > 1.5


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        # A key left out: the line of its table, and the near-miss named.
        (
            "min_waist_height =",
            "min_waist_heigth =",
            (
                r":30: field `sim.min_waist_height`: is required "
                r"\(the table has `min_waist_heigth`: misspelt\?\)$"
            ),
        ),
        # The walk's own bounds, from the controller, before the run.
        (
            "step_length = 0.03\n",
            "step_length = 2e6\n",
            r":105: field `sim.walk.step_length`: 2000000 is out of range: -0.2 to 0.2 m$",
        ),
        (
            "step_length = 0.03\n",
            "stepp_length = 0.03\n",
            r":105: field `sim.walk.stepp_length`: unknown key",
        ),
        # A known key of the wrong kind: the walk's table, and what is wrong.
        (
            "step_length = 0.03\n",
            "com_offset = 1.0\n",
            r":104: field `sim.walk`: com_offset must be a pair of real numbers \(x, y\)$",
        ),
        # The second [[sim.servos]] table's own kp, not the first's.
        ("kp = 1.0", "kp = -1.0", r":74: field `sim.servos\[1\].kp`: must be >= 0$"),
        # After an array written one row per line (three lines more), the key's
        # own line, not its table's.
        (
            (
                'token_masses = [["H_ROLL", "H_TILT"], ["R_EB", "R_WR"], ["L_EB", "L_WR"]]\n'
                "token_mass = 0.005"
            ),
            (
                'token_masses = [\n  ["H_ROLL", "H_TILT"],\n  ["R_EB", "R_WR"],\n  ["L_EB", "L_WR"]\n]\n'
                "token_mass = -0.005"
            ),
            r":49: field `sim.token_mass`: must be >= 0$",
        ),
    ],
)
def test_a_bad_description_names_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], old: str, new: str, message: str
) -> None:
    from wbc.sim.cli import main

    text = (MODELS / "hoap3.robot.toml").read_text()
    lines = text.splitlines()
    assert lines[29] == "[sim]" and lines[73] == "kp = 1.0", "the lines the test names moved"
    assert text.count(old) == 1
    text = text.replace(old, new).replace(
        'config = "hoap3.toml"', f'config = "{MODELS / "hoap3.toml"}"'
    )
    (tmp_path / "hoap3.urdf").symlink_to(MODELS / "hoap3.urdf")
    path = _write(tmp_path, text)
    assert main(["stand", "--robot", str(path), "--no-video", "--quiet"]) == 3
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"wbc-sim: robot {path}:"), err
    assert re.search(message, err), err


def test_a_missing_key_is_not_taken_for_its_siblings_misspelling(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`frames.left_foot` left out of the configuration: `right_foot` is its sibling,
    not a misspelling of it, and the message says only what is missing."""
    from wbc.sim.cli import main

    config = (MODELS / "hoap3.toml").read_text()
    assert config.count('left_foot = "L_FOOT"\n') == 1
    (tmp_path / "c.toml").write_text(config.replace('left_foot = "L_FOOT"\n', ""))
    text = (
        (MODELS / "hoap3.robot.toml")
        .read_text()
        .replace('config = "hoap3.toml"', 'config = "c.toml"')
    )
    (tmp_path / "hoap3.urdf").symlink_to(MODELS / "hoap3.urdf")
    path = _write(tmp_path, text)
    assert main(["stand", "--robot", str(path), "--no-video", "--quiet"]) == 3
    err = capsys.readouterr().err.strip()
    assert "field `frames.left_foot`: is required" in err, err
    assert "misspelt" not in err, err
