"""Scenario files: the format both ``wbc run`` and ``wbc-sim`` read, the paper's
experiments written in it, and what the MuJoCo plant refuses."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import wbc.scenario as scenarios
from helpers import BIN, run
from wbc.robot import load as load_robot
from wbc.scenes import PayloadScene, SlopeScene, TiltingBoardScene

REPO = Path(__file__).resolve().parents[2]
EXPERIMENTS = REPO / "scenarios" / "experiments"
HOAP3_WALK = {
    "step_length": 0.03,
    "step_height": 0.02,
    "period": 3.0,
    "double_support": 0.5,
    "start_ramp": 2.0,
    "com_sway": 1.0,
    "com_drop": 0.01,
}
SINE = {"amplitude": 0.0, "period": 1.5, "growth": 0.01}
# name: (duration, reference kind, reference parameters, gains, solver, disturbances);
# the same values the Rust reader's test asserts (crates/wbc-cli/src/run/scenario.rs).
HOAP3 = {
    "stability": (40.0, "sine", SINE, {}, {}, scenarios.Disturbances()),
    "stability-paper": (
        40.0,
        "sine",
        SINE,
        {"com": 0.0005},
        {"feedforward": False},
        scenarios.Disturbances(),
    ),
    "slope": (
        16.0,
        "stance",
        {},
        {},
        {},
        scenarios.Disturbances(ground_tilt_deg=(12.0, 0.0), tilt_start=1.0, tilt_ramp=12.0),
    ),
    "walk-slope": (
        40.0,
        "walk",
        HOAP3_WALK,
        {},
        {},
        scenarios.Disturbances(slope=scenarios.Slope(5.0, 0.30)),
    ),
    "walk-payload": (
        20.0,
        "walk",
        HOAP3_WALK,
        {},
        {},
        scenarios.Disturbances(payload=scenarios.Payload(0.5, (0.0, 0.0, 0.0), "R_HAND")),
    ),
    "walk": (60.0, "walk", HOAP3_WALK, {}, {}, scenarios.Disturbances()),
    "stand": (10.0, "stance", {}, {}, {}, scenarios.Disturbances()),
}


@pytest.mark.parametrize("name", sorted(HOAP3))
def test_each_hoap3_experiment_file_has_its_values(name: str) -> None:
    s = scenarios.load(EXPERIMENTS / "hoap3" / f"{name}.toml")
    duration, kind, params, gains, solver, disturbances = HOAP3[name]
    assert s.name == name
    assert s.duration == duration
    assert (s.reference.kind, dict(s.reference.params)) == (kind, params)
    assert (dict(s.gains), dict(s.solver)) == (gains, solver)
    assert s.disturbances == disturbances
    assert s.stabilizer == "on"
    assert s.robot is not None and s.robot.resolve() == (REPO / "models/hoap3.robot.toml")
    assert s.model.resolve() == REPO / "models/hoap3.urdf"
    assert s.config.resolve() == REPO / "models/hoap3.toml"


def test_the_g1_files_are_the_same_experiments_with_its_walk_and_payload() -> None:
    g1 = scenarios.experiment_files("g1")
    assert sorted(g1) == sorted(HOAP3)
    walk = scenarios.load(g1["walk"]).reference.params
    assert dict(walk) == {**dict(load_robot("g1").sim.walk)}
    assert walk["com_sway"] == 0.65 and walk["period"] == 5.0
    payload = scenarios.load(g1["walk-payload"]).disturbances.payload
    assert payload == scenarios.Payload(2.0, (0.0, 0.0, 0.0), "right_wrist_yaw_link")
    for name in ("stability", "slope", "stand"):
        ours, theirs = (
            scenarios.load(g1[name]),
            scenarios.load(EXPERIMENTS / "hoap3" / f"{name}.toml"),
        )
        assert (ours.duration, ours.reference, ours.disturbances) == (
            theirs.duration,
            theirs.reference,
            theirs.disturbances,
        )


def test_the_package_ships_every_experiment_file() -> None:
    for robot in ("hoap3", "g1"):
        shipped = scenarios.experiment_files(robot)
        files = sorted(p.name for p in (EXPERIMENTS / robot).glob("*.toml"))
        assert sorted(f"{n}.toml" for n in shipped) == files
        for name, path in shipped.items():
            assert path.read_text() == (EXPERIMENTS / robot / f"{name}.toml").read_text()
            # The relative robot path holds from the package's copy too.
            assert (path.parent / "../../../models" / f"{robot}.robot.toml").is_file()


def test_the_walk_defaults_are_the_librarys() -> None:
    """Read from the bindings, so the Rust and the Python readers share them."""
    assert dict(scenarios.WALK_DEFAULTS) == {
        "step_length": 0.03,
        "step_height": 0.02,
        "period": 3.0,
        "double_support": 0.5,
        "start_ramp": 2.0,
        "com_sway": 1.0,
        "com_drop": 0.01,
    }


def test_the_experiments_are_todays() -> None:
    """EXPERIMENTS, read from the files, with the parameters the Python code wrote
    before the files existed."""
    from wbc.sim import EXPERIMENTS as exps

    assert list(exps) == [
        "stability",
        "stability-paper",
        "slope",
        "walk-slope",
        "walk-payload",
        "walk",
        "stand",
    ]
    assert dict(exps["stability"].params) == {"a0": 0.0, "growth_m_s": 0.01, "period_s": 1.5}
    assert dict(exps["stability-paper"].params) == {
        "a0": 0.0,
        "growth_m_s": 0.01,
        "period_s": 1.5,
        "com_gain": 0.0005,
        "feedforward": False,
    }
    amplitude = exps["stability"].amplitude
    assert amplitude is not None and amplitude(3.0) == pytest.approx(0.03) and amplitude(-1) == 0
    board = exps["slope"].make_scene(1.0)
    assert isinstance(board, TiltingBoardScene)
    assert (board.rate_deg_s, board.max_deg, board.start_time, board.hinge_side) == (
        1.0,
        12.0,
        2.0,
        "right",
    )
    assert exps["slope"].duration == 16.0
    slope = exps["walk-slope"].make_scene(1.0)
    assert slope == SlopeScene()
    assert dict(exps["walk-slope"].params) == {
        "slope_deg": 5.0,
        "slope_start_x_m": 0.30,
        **HOAP3_WALK,
    }
    payload = exps["walk-payload"].make_scene(1.0)
    assert payload == PayloadScene(mass=0.5, body="R_HAND")
    assert exps["walk-payload"].title == "Exp. 4: walking with 0.5 kg on the right hand"
    assert [exps[n].duration for n in ("walk-slope", "walk-payload", "walk", "stand")] == [
        40.0,
        20.0,
        60.0,
        10.0,
    ]
    assert exps["stand"].configure is None and exps["stability-paper"].configure is not None


def _scenario(tmp_path: Path, body: str, head: str | None = None) -> Path:
    head = head or (
        f'name = "s"\nduration = 1.0\nrobot = "{REPO / "models" / "hoap3.robot.toml"}"\n'
    )
    path = tmp_path / "s.toml"
    path.write_text(head + body)
    return path


@pytest.mark.parametrize(
    ("body", "field", "line", "message"),
    [
        ("durration = 3\n", "durration", 4, "unknown field"),
        (
            "[reference]\nkind = 'sine'\nstep_length = 0.1\n",
            "reference.step_length",
            6,
            "amplitude",
        ),
        (
            "[disturbances]\nslope = { deg = 50.0, start_x = 0.3 }\n",
            "disturbances.slope.deg",
            5,
            "",
        ),
        (
            "[disturbances]\nsensor_noise = { std_n = 1.0 }\n",
            "disturbances.sensor_noise.seed",
            5,
            "",
        ),
        (
            "[disturbances]\nground_tilt_deg = [1.0, 2.0, 3.0]\n",
            "disturbances.ground_tilt_deg",
            5,
            "",
        ),
        ("[solver]\ndamping = 1.0\n", "solver.damping", 5, "unknown field"),
        ("stabilizer = 'printed'\n", "stabilizer", 4, "not a stabilizer"),
        ("model = 'x.urdf'\n", "model", 4, "not both"),
        ("[gains]\ncom = 2.0\n", "gains.com", 5, "0 to 1"),
    ],
)
def test_a_bad_field_is_named_with_its_line(
    tmp_path: Path, body: str, field: str, line: int, message: str
) -> None:
    path = _scenario(tmp_path, body)
    with pytest.raises(scenarios.ScenarioError) as e:
        scenarios.load(path)
    assert (e.value.field, e.value.line) == (field, line)
    assert message in e.value.message
    assert str(e.value).startswith(f"scenario {path}:{line}: field `{field}`: ")
    assert "\n" not in str(e.value)


def test_the_old_form_and_its_missing_halves(tmp_path: Path) -> None:
    head = (
        f'name = "s"\nduration = 2\nmodel = "{REPO / "models/hoap3.urdf"}"\n'
        f'config = "{REPO / "models/hoap3.toml"}"\nstabilizer = false\n'
    )
    s = scenarios.load(_scenario(tmp_path, "[reference]\nkind = 'walk'\nperiod = 4.0\n", head))
    assert (s.stabilizer, s.robot, s.duration) == ("off", None, 2.0)
    assert dict(s.reference.params) == {**scenarios.WALK_DEFAULTS, "period": 4.0}
    with pytest.raises(scenarios.ScenarioError, match="field `config`"):
        scenarios.load(_scenario(tmp_path, "", head.replace("config", "#config")))
    for old in sorted((REPO / "scenarios").glob("*.toml")):
        assert scenarios.load(old).name == old.stem


@pytest.mark.parametrize(
    ("body", "field", "line"),
    [
        ("[disturbances]\nground_tilt_deg = [0.0, 5.0]\ntilt_ramp = 5.0\n", "ground_tilt_deg", 5),
        ("[disturbances]\ncom_offset = [0.005, 0.0, 0.0]\n", "com_offset", 5),
        # A tilt_ramp left out: its table's line.
        ("[disturbances]\nground_tilt_deg = [5.0, 0.0]\n", "tilt_ramp", 4),
        ("[disturbances]\npayload = { mass = 1.0, position = [0, 0, 0] }\n", "payload.link", 5),
        (
            (
                "[disturbances]\nground_tilt_deg = [5.0, 0.0]\ntilt_ramp = 1.0\n"
                "slope = { deg = 5.0, start_x = 0.3 }\n"
            ),
            "slope",
            7,
        ),
    ],
)
def test_the_mujoco_plant_refuses_what_it_cannot_model(
    tmp_path: Path, body: str, field: str, line: int
) -> None:
    from wbc.sim.experiments import experiment_from

    s = scenarios.load(_scenario(tmp_path, body))
    with pytest.raises(scenarios.ScenarioError) as e:
        experiment_from(s)
    assert (e.value.field, e.value.line) == (f"disturbances.{field}", line)
    assert str(e.value).startswith(f"scenario {s.file}:{line}: field `disturbances.{field}`: ")


def test_a_negative_roll_hinges_the_board_on_the_left_and_a_payload_rides_the_slope(
    tmp_path: Path,
) -> None:
    from wbc.scenes import WithPayload
    from wbc.sim.experiments import experiment_from

    s = scenarios.load(
        _scenario(
            tmp_path,
            "[disturbances]\nground_tilt_deg = [-6.0, 0.0]\ntilt_start = 2.0\ntilt_ramp = 3.0\n",
        )
    )
    board = experiment_from(s).make_scene(0.5)
    assert isinstance(board, TiltingBoardScene)
    assert (board.hinge_side, board.rate_deg_s, board.max_deg, board.start_time) == (
        "left",
        2.0,
        6.0,
        2.5,
    )
    s = scenarios.load(
        _scenario(
            tmp_path,
            "[disturbances]\nslope = { deg = 3.0, start_x = 0.5 }\n"
            "payload = { mass = 0.2, position = [0.0, 0.0, -0.03], link = 'L_HAND' }\n",
        )
    )
    scene = experiment_from(s).make_scene(1.0)
    assert isinstance(scene, WithPayload)
    assert scene.base == SlopeScene(start_x=0.5, angle_deg=3.0)
    assert dataclasses.astuple(scene.payload)[2:5] == (0.2, "L_HAND", (0.0, 0.0, -0.03))


def test_sensor_noise_is_seeded_and_clipped_at_zero() -> None:
    from wbc.sim.experiments import noise_filter

    noise = scenarios.SensorNoise(std_n=0.5, seed=7)
    forces = np.full((2, 4), 0.1)
    a, b = noise_filter(noise)(forces, 0.0), noise_filter(noise)(forces, 0.0)
    np.testing.assert_array_equal(a, b)
    expected = np.maximum(forces + np.random.default_rng(7).normal(0.0, 0.5, (2, 4)), 0.0)
    np.testing.assert_array_equal(a, expected)
    assert a.min() == 0.0 and a.max() > 0.1


def test_wbc_sim_runs_a_scenario_file_with_noise_and_a_payload(tmp_path: Path) -> None:
    pytest.importorskip("mujoco")
    path = _scenario(
        tmp_path,
        "stabilizer = 'paper'\n[reference]\nkind = 'sine'\namplitude = 0.005\n"
        "[disturbances]\nsensor_noise = { std_n = 0.2, seed = 3 }\n"
        "payload = { mass = 0.3, position = [0.0, 0.0, 0.0], link = 'R_HAND' }\n",
    )
    r = run(
        [str(BIN / "wbc-sim"), "--scenario", str(path), "--settle", "0.2", "--duration", "0.5"]
        + ["--no-video", "--quiet", "--json", "--out", "out"],
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    (summary,) = json.loads(r.stdout)["runs"]
    assert (summary["experiment"], summary["stabilizer_variant"]) == ("s", "paper")
    assert summary["params"]["fsr_noise_n"] == 0.2 and summary["params"]["payload_kg"] == 0.3
    assert summary["params"]["a0"] == 0.005 and not summary["fell"]
    assert summary["duration"] == pytest.approx(0.7)
    assert (tmp_path / "out" / "s-paper" / "summary.json").is_file()


@pytest.mark.parametrize(
    ("line", "field"),
    [
        ("payload = { mass = 1e300, position = [0, 0, 0], link = 'R_HAND' }", "payload.mass"),
        ("payload = { mass = 1.0, position = [1e300, 0, 0] }", "payload.position"),
        ("com_offset = [1e300, 0.0, 0.0]", "com_offset"),
        ("sensor_noise = { std_n = 1e300, seed = 1 }", "sensor_noise.std_n"),
        ("tilt_start = 1e300", "tilt_start"),
        ("tilt_ramp = 1e300", "tilt_ramp"),
    ],
)
def test_disturbances_beyond_the_plants_bounds_are_refused_by_the_file(
    tmp_path: Path, line: str, field: str
) -> None:
    # Each passed the file's check; `wbc-sim --plant reduced` then died in a traceback
    # (exit 1, wbc.ConfigError from the plant) instead of exit 3 and one line.
    path = _scenario(tmp_path, f"[disturbances]\n{line}\n")
    with pytest.raises(scenarios.ScenarioError) as e:
        scenarios.load(path)
    assert (e.value.field, e.value.line) == (f"disturbances.{field}", 5)


def test_disturbances_at_the_plants_bounds_are_accepted(tmp_path: Path) -> None:
    body = (
        "[disturbances]\npayload = { mass = 1e6, position = [1e4, 0, 0] }\n"
        "sensor_noise = { std_n = 1e6, seed = 1 }\ntilt_start = 1e9\ntilt_ramp = 1e9\n"
    )
    d = scenarios.load(_scenario(tmp_path, body)).disturbances
    assert d.payload is not None and d.payload.mass == 1e6
    assert d.sensor_noise is not None and d.sensor_noise.std_n == 1e6


def test_wbc_sim_refuses_a_pitch_and_a_bad_file_with_exit_3(tmp_path: Path) -> None:
    path = REPO / "scenarios" / "slope_on.toml"
    r = run([str(BIN / "wbc-sim"), "--scenario", str(path), "--no-video"], cwd=tmp_path)
    assert r.returncode == 3, r.stderr
    assert r.stderr.strip() == (
        f"wbc-sim: scenario {path}:9: field `disturbances.ground_tilt_deg`: the MuJoCo "
        "plant's tilting board turns about the x axis (a roll) and cannot pitch 8 degrees: "
        "give [roll, 0.0]"
    )
    bad = _scenario(tmp_path, "model = 'x.urdf'\n")
    r = run([str(BIN / "wbc-sim"), "--scenario", str(bad), "--no-video"], cwd=tmp_path)
    assert r.returncode == 3 and "field `model`" in r.stderr and r.stderr.count("\n") == 1
    r = run([str(BIN / "wbc-sim"), "walk", "--scenario", str(bad)], cwd=tmp_path)
    assert r.returncode == 2 and "not both" in r.stderr


def test_a_name_too_long_for_a_folder_is_refused(tmp_path: Path) -> None:
    robot = REPO / "models" / "hoap3.robot.toml"
    for n, ok in ((scenarios.MAX_NAME, True), (scenarios.MAX_NAME + 1, False)):
        head = f'name = "{"x" * n}"\nduration = 1.0\nrobot = "{robot}"\n'
        path = _scenario(tmp_path, "", head)
        if ok:
            assert len(scenarios.load(path).name) == n
            continue
        with pytest.raises(scenarios.ScenarioError, match="at most 128") as e:
            scenarios.load(path)
        assert f"{path}:1: field `name`" in str(e.value)


def test_a_walk_default_of_the_robot_out_of_range_is_refused(tmp_path: Path) -> None:
    """A [sim.walk] step length of 0.5 m in the description, none in the scenario: refused
    at the reference by the scenario's own bound, as `wbc run` refuses it."""
    import wbc.models

    models = Path(wbc.models.__file__).parent
    for name in ("hoap3.urdf", "hoap3.toml"):
        (tmp_path / name).symlink_to(models / name)
    text = (models / "hoap3.robot.toml").read_text()
    assert text.count("step_length = 0.03\n") == 1
    (tmp_path / "hoap3.robot.toml").write_text(
        text.replace("step_length = 0.03\n", "step_length = 0.5\n")
    )
    file = tmp_path / "s.toml"
    file.write_text(
        'name = "w"\nduration = 0.5\nrobot = "hoap3.robot.toml"\n[reference]\nkind = "walk"\n'
    )
    with pytest.raises(scenarios.ScenarioError) as e:
        scenarios.load(file)
    assert e.value.field == "reference.step_length"
    assert "0.5 (the robot description's [sim.walk] default) is out of range: -0.2 to 0.2 m" in str(
        e.value
    )


def test_a_payload_on_a_link_the_model_lacks_is_refused_by_load(tmp_path: Path) -> None:
    body = '[disturbances.payload]\nmass = 0.5\nposition = [0.0, 0.0, 0.0]\nlink = "R_HANDX"\n'
    path = _scenario(tmp_path, body)
    with pytest.raises(scenarios.ScenarioError) as e:
        scenarios.load(path)
    assert (e.value.field, e.value.line) == ("disturbances.payload.link", 7)
    urdf = REPO / "models" / "hoap3.urdf"
    assert str(e.value) == (
        f"scenario {path}:7: field `disturbances.payload.link`: the model {urdf} has no "
        "link 'R_HANDX'"
    )
    ok = scenarios.load(_scenario(tmp_path, body.replace("R_HANDX", "R_HAND")))
    assert ok.disturbances.payload == scenarios.Payload(0.5, (0.0, 0.0, 0.0), "R_HAND")


def test_a_walk_set_from_python_obeys_the_scenario_files_bounds(tmp_path: Path) -> None:
    """The same bounds and words as a scenario file's ``[reference]``."""
    import wbc
    import wbc.models

    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    ctrl = wbc.Controller(model, wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml")))
    cases = [
        ("step_length", 10.0, "10 is out of range: -0.2 to 0.2 m"),
        ("step_length", -0.25, "-0.25 is out of range: -0.2 to 0.2 m"),
        ("step_height", 1.0, "1 is out of range: 0 to 0.1 m"),
        ("com_sway", 2.5, "2.5 is out of range: 0 to 2"),
        ("com_drop", 0.3, "0.3 is out of range: 0 to 0.2 m"),
    ]
    for key, value, reason in cases:
        with pytest.raises(wbc.ConfigError) as e:
            ctrl.set_reference_walk(**{key: value})
        assert str(e.value) == f"config field 'reference.{key}': {reason}"
        path = _scenario(tmp_path, f"[reference]\nkind = 'walk'\n{key} = {value!r}\n")
        with pytest.raises(scenarios.ScenarioError) as f:
            scenarios.load(path)
        assert (f.value.field, f.value.message) == (f"reference.{key}", reason)
    # The bounds themselves are accepted by both.
    ctrl.set_reference_walk(step_length=0.2, step_height=0.1)
    path = _scenario(
        tmp_path, "[reference]\nkind = 'walk'\nstep_length = -0.2\nstep_height = 0.1\n"
    )
    assert scenarios.load(path).reference.params["step_length"] == -0.2
