"""The Python API's reach: every solver option settable, unknown names answered
with the closest ones, and the stub checked against the compiled module."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import tomllib
import wbc

REPO = Path(__file__).resolve().parents[2]
HOAP3_TOML = REPO / "models" / "hoap3.toml"

SOLVER_DEFAULTS = {
    "damping": 0.01,
    "rank_tolerance": 1e-10,
    "max_joint_velocity": 3.0,
    "limit_margin": 0.005,
    "limit_time": 0.05,
    "feedforward": True,
    "active_set_refresh": 1,
}


@pytest.fixture
def config() -> wbc.ControllerConfig:
    return wbc.ControllerConfig.from_toml(HOAP3_TOML)


def test_solver_options_read_as_the_file_says(config: wbc.ControllerConfig) -> None:
    in_file = tomllib.loads(HOAP3_TOML.read_text())["solver"]
    assert config.solver == in_file
    assert set(in_file) == set(SOLVER_DEFAULTS)
    for name, value in in_file.items():
        assert getattr(config, name) == value
    without = re.sub(r"(?ms)^\[solver\]\n.*?\n\n", "", HOAP3_TOML.read_text())
    assert "[solver]" not in without
    bare = wbc.ControllerConfig.from_toml_string(without)
    assert bare.solver == SOLVER_DEFAULTS


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("damping", 0.02),
        ("rank_tolerance", 1e-8),
        ("max_joint_velocity", 1.5),
        ("limit_margin", 0.01),
        ("limit_time", 0.1),
        ("feedforward", False),
        ("active_set_refresh", 5),
    ],
)
def test_each_solver_option_is_settable_and_round_trips(
    config: wbc.ControllerConfig, name: str, value: float | bool
) -> None:
    setattr(config, name, value)
    assert getattr(config, name) == value
    assert config.solver[name] == value
    again = wbc.ControllerConfig.from_toml_string(config.to_toml())
    assert getattr(again, name) == value
    assert again == config


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("damping", -0.1),
        ("rank_tolerance", float("nan")),
        ("max_joint_velocity", 0.0),
        ("limit_margin", -1e-3),
        ("limit_time", float("inf")),
    ],
)
def test_refused_value_names_the_field_and_changes_nothing(
    config: wbc.ControllerConfig, name: str, value: float
) -> None:
    before = config.to_toml()
    with pytest.raises(wbc.ConfigError, match=rf"config field 'solver\.{name}'"):
        setattr(config, name, value)
    assert config.to_toml() == before
    with pytest.raises(wbc.ConfigError, match=rf"solver\.{name}"):
        config.solver = {"damping": 0.03, name: value}
    assert config.to_toml() == before


def test_solver_mapping_sets_several_at_once(config: wbc.ControllerConfig) -> None:
    config.solver = {"damping": 0.05, "limit_time": 0.2, "feedforward": False}
    assert (config.damping, config.limit_time, config.feedforward) == (0.05, 0.2, False)
    assert config.max_joint_velocity == SOLVER_DEFAULTS["max_joint_velocity"]


def test_solver_mapping_refuses_wrong_names_and_types(config: wbc.ControllerConfig) -> None:
    before = config.to_toml()
    with pytest.raises(wbc.ConfigError, match=r"'solver\.dampnig': unknown solver option"):
        config.solver = {"dampnig": 0.1}
    with pytest.raises(wbc.ConfigError, match=r"'solver\.feedforward': must be a bool, got int"):
        config.solver = {"feedforward": 1}
    with pytest.raises(wbc.ConfigError, match=r"'solver\.active_set_refresh': must be >= 1"):
        config.solver = {"active_set_refresh": 0}
    with pytest.raises(
        wbc.ConfigError, match=r"'solver\.active_set_refresh': must be an integer >= 1, got float"
    ):
        config.solver = {"active_set_refresh": 2.5}
    with pytest.raises(wbc.ConfigError, match=r"'solver\.damping': must be a number, got str"):
        config.solver = {"damping": "0.1"}
    with pytest.raises(wbc.ConfigError, match=r"'solver\.damping': must be a number, got bool"):
        config.solver = {"damping": True}
    with pytest.raises(TypeError, match="bool"):
        config.damping = True
    assert config.to_toml() == before


def test_solver_options_reach_the_controller(hoap3: wbc.Model, hoap3_rest: np.ndarray) -> None:
    """A tighter speed bound gives a smaller first step from the same state."""
    forces = np.full(8, 20.0)

    def first_step(max_velocity: float) -> float:
        config = wbc.ControllerConfig.from_toml(HOAP3_TOML)
        config.max_joint_velocity = max_velocity
        ctrl = wbc.Controller(hoap3, config)
        ctrl.set_reference_walk()
        q = hoap3_rest.copy()
        for k in range(400):
            q = ctrl.step(q, forces, k * config.dt)
        return ctrl.telemetry()["max_joint_step"] / config.dt

    slow = first_step(0.05)
    assert slow <= 0.05 + 1e-9
    assert first_step(3.0) > slow


# --- unknown names --------------------------------------------------------------


def test_unknown_frame_suggests_the_closest(hoap3: wbc.Model, hoap3_rest: np.ndarray) -> None:
    with pytest.raises(KeyError, match=r"unknown frame 'L_FOOOT'; did you mean 'L_FOOT'"):
        hoap3.frame_placement(hoap3_rest, "L_FOOOT")
    with pytest.raises(KeyError, match=r"unknown frame 'waist'; did you mean 'WAIST'\?"):
        hoap3.com(hoap3_rest, "waist")
    with pytest.raises(KeyError) as far:
        hoap3.frame_jacobian(hoap3_rest, "completely_elsewhere")
    assert "did you mean" not in str(far.value)


def test_joint_index(hoap3: wbc.Model) -> None:
    for i, name in enumerate(hoap3.joint_names):
        assert hoap3.joint_index(name) == i
    near = hoap3.joint_names[0][:-1] + "X"
    with pytest.raises(
        KeyError, match=rf"unknown joint '{near}'; did you mean '{hoap3.joint_names[0]}'"
    ):
        hoap3.joint_index(near)


def test_config_naming_a_missing_frame_or_joint_suggests(hoap3: wbc.Model) -> None:
    text = HOAP3_TOML.read_text()
    wrong = wbc.ControllerConfig.from_toml_string(text.replace('body = "WAIST"', 'body = "WIAST"'))
    with pytest.raises(
        wbc.ConfigError,
        match=r"'frames\.body': unknown frame 'WIAST'; did you mean 'WAIST'\?",
    ):
        wbc.Controller(hoap3, wrong)
    misspelt = text.replace("\nWAIST_CHEST_joint = 0.0", "\nWAIST_CHEST_jiont = 0.0")
    with pytest.raises(
        wbc.ConfigError,
        match=r"'joints\.comfort': unknown joint 'WAIST_CHEST_jiont'; "
        r"did you mean 'WAIST_CHEST_joint'\?",
    ):
        wbc.Controller(hoap3, wbc.ControllerConfig.from_toml_string(misspelt))


def test_frame_task_on_a_missing_frame_suggests(hoap3: wbc.Model) -> None:
    ctrl = wbc.Controller(hoap3, wbc.ControllerConfig.from_toml(HOAP3_TOML))
    with pytest.raises(wbc.ConfigError, match=r"unknown frame 'R_HAN'; did you mean 'R_HAND'"):
        ctrl.insert_frame_task(0, "hand", "R_HAN", target=np.eye(4))


# --- stub -----------------------------------------------------------------------


def test_stub_matches_the_compiled_module() -> None:
    """mypy's stubtest, with no allowlist: every name, signature and default agree."""
    pytest.importorskip("mypy")
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "wbc._wbc"],
        capture_output=True,
        text=True,
        cwd=REPO,
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Success: no issues found" in out.stdout


def test_active_set_refresh_refuses_what_is_not_a_count(config: wbc.ControllerConfig) -> None:
    before = config.to_toml()
    for bad, named in ((-3, "got -3"), (2**40, "got 1099511627776"), (True, "got bool")):
        with pytest.raises(wbc.ConfigError, match=rf"'solver\.active_set_refresh': .*{named}"):
            config.active_set_refresh = bad
        with pytest.raises(wbc.ConfigError, match=rf"'solver\.active_set_refresh': .*{named}"):
            config.solver = {"active_set_refresh": bad}
    with pytest.raises(wbc.ConfigError, match=r"'solver\.active_set_refresh': must be >= 1"):
        config.active_set_refresh = 0
    assert config.to_toml() == before
