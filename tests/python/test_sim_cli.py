"""``wbc-sim`` from the outside: the installed console script, its exit codes and errors.

Every run here is the real command in a subprocess started from an empty temporary
folder, so that nothing of the source tree is within reach: the robot files come from
the installed package (``wbc.models``).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import wbc.models
from helpers import BIN, run

WBC_SIM = BIN / "wbc-sim"


def wbc_sim(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """The installed ``wbc-sim`` with ``args``, run in ``cwd``."""
    return run([str(WBC_SIM), *args], cwd)


def one_line(err: str) -> str:
    """The single line of ``err``; fails if there are more."""
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line, got: {err!r}"
    return lines[0]


def test_console_script_is_installed() -> None:
    assert WBC_SIM.is_file(), f"no wbc-sim next to {sys.executable}"


def test_runs_from_an_empty_folder_with_the_packaged_robot(tmp_path: Path) -> None:
    r = wbc_sim(
        tmp_path,
        *("stability", "--duration", "0.3", "--settle", "0.2", "--no-video", "--quiet"),
        *("--json", "--out", "out"),
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    (run,) = report["runs"]
    assert run["experiment"] == "stability" and run["stabilizer"] is True
    assert not run["fell"] and run["steps"] == 500
    assert abs(run["duration"] - 0.5) < 1e-9
    assert report["comparison"] == []
    directory = tmp_path / "out" / "stability-on"
    assert Path(run["directory"]) == Path("out") / "stability-on"
    for name in ("summary.json", "log.mcap", "com.png", "margins.png", "footprints.png"):
        assert (directory / name).stat().st_size > 0, name
    assert json.loads((directory / "summary.json").read_text())["steps"] == 500
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_fall_exits_1(tmp_path: Path) -> None:
    # The growing sine tips HOAP-3 over after about 3.4 s without the stabilizer.
    r = wbc_sim(
        tmp_path,
        *("stability", "--stabilizer", "off", "--settle", "0.2", "--duration", "8"),
        *("--no-video", "--quiet", "--out", "out"),
    )
    assert r.returncode == 1, r.stderr
    assert r.stdout.startswith("stability-off: FELL at "), r.stdout
    summary = json.loads((tmp_path / "out" / "stability-off" / "summary.json").read_text())
    assert summary["fell"] and 0.2 < summary["fall_time"] < 8.2
    # Counted from the simulation's start and, as the README's tables, from the
    # experiment's (after the 0.2 s stance).
    fall, start = summary["fall_time"], summary["reference_start"]
    assert start == pytest.approx(0.2, abs=1e-9)
    into = f"FELL at {fall:.3f} s, {fall - start:.3f} s into the experiment ("
    assert r.stdout.startswith(f"stability-off: {into}"), r.stdout
    assert "RTF " in r.stdout and "(without rendering)" in r.stdout.splitlines()[0]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--duration", "-1"], "argument --duration: -1 is out of range: must be finite, > 0"),
        (["--duration", "0"], "argument --duration: 0 is out of range: must be finite, > 0"),
        (["--duration", "1e300"], "1e300 is out of range: must be finite, > 0 and at most 86400"),
        (["--settle", "1e300"], "argument --settle: 1e300 is out of range: must be finite, >= 0"),
        (["--duration", "nan"], "argument --duration: nan is out of range"),
        (["--duration", "soon"], "argument --duration: 'soon' is not a number"),
        (["--settle", "-0.5"], "argument --settle: -0.5 is out of range: must be finite, >= 0"),
        (["--seed", "-3"], "argument --seed: -3 is out of range: must be in [0, 2^32)"),
        (["--seed", "1.5"], "argument --seed: '1.5' is not an integer"),
        (["--stabilizer", "maybe"], "argument --stabilizer: invalid choice: 'maybe'"),
    ],
)
def test_usage_errors_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    r = wbc_sim(tmp_path, "stability", *args)
    assert r.returncode == 2
    assert message in r.stderr.splitlines()[-1], r.stderr
    assert not (tmp_path / "wbc-sim-out").exists()


def test_help_lists_the_exit_codes(tmp_path: Path) -> None:
    r = wbc_sim(tmp_path, "--help")
    assert r.returncode == 0
    for line in ("0    every run stayed up", "1    a run fell", "2    usage", "3    bad input"):
        assert line in r.stdout, r.stdout
    # The sweep command, which parses its own arguments, is named too.
    assert "wbc-sim sweep FILE.toml" in " ".join(r.stdout.split()), r.stdout


def _config_with(tmp_path: Path, key: str, value: str) -> Path:
    lines = wbc.models.path("hoap3.toml").read_text().splitlines()
    (i,) = [i for i, line in enumerate(lines) if line.split("=")[0].strip() == key]
    lines[i] = f"{key} = {value}"
    path = tmp_path / "robot.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        ("3.0", "must be in [0, 1] (share of the error closed per period)"),
        ('"high"', 'invalid type: string "high", expected f64'),
    ],
)
def test_bad_config_value_names_file_line_and_field(
    tmp_path: Path, value: str, reason: str
) -> None:
    path = _config_with(tmp_path, "com", value)
    line = path.read_text().splitlines().index(f"com = {value}") + 1
    r = wbc_sim(tmp_path, "stability", "--config", "robot.toml", "--no-video")
    assert r.returncode == 3
    assert one_line(r.stderr) == f"wbc-sim: config robot.toml:{line}: field `gains.com`: {reason}"
    assert not (tmp_path / "wbc-sim-out").exists()


def _urdf_with(tmp_path: Path, line: int, text: str) -> None:
    """HOAP-3's URDF as ``robot.urdf`` with line ``line`` (0-based) replaced by ``text``."""
    lines = wbc.models.path("hoap3.urdf").read_text().splitlines()
    lines[line] = text
    (tmp_path / "robot.urdf").write_text("\n".join(lines) + "\n")


def _knee_joint_line() -> int:
    lines = wbc.models.path("hoap3.urdf").read_text().splitlines()
    (i,) = [i for i, line in enumerate(lines) if 'joint name="R_KN_R_AFE_joint"' in line]
    return i


def test_malformed_urdf_names_file_and_line(tmp_path: Path) -> None:
    i = _knee_joint_line()
    _urdf_with(tmp_path, i, '  <joint name="R_KN_R_AFE_joint" type="revolute" type="fixed">')
    r = wbc_sim(tmp_path, "stability", "--urdf", "robot.urdf", "--no-video")
    assert r.returncode == 3
    err = one_line(r.stderr)
    assert err.startswith(f"wbc-sim: model robot.urdf:{i + 1}: URDF XML error"), err
    assert "Duplicate attribute" in err


def test_urdf_with_a_bad_joint_names_its_line(tmp_path: Path) -> None:
    i = _knee_joint_line()
    _urdf_with(tmp_path, i + 1, '    <parent link="GHOST"/>')
    r = wbc_sim(tmp_path, "stability", "--urdf", "robot.urdf", "--no-video")
    assert r.returncode == 3
    assert one_line(r.stderr) == (
        f"wbc-sim: model robot.urdf:{i + 1}: joint 'R_KN_R_AFE_joint': "
        "parent link 'GHOST' does not exist"
    )


def test_missing_file_exits_3(tmp_path: Path) -> None:
    r = wbc_sim(tmp_path, "slope", "--config", "none.toml")
    assert r.returncode == 3
    assert one_line(r.stderr) == "wbc-sim: config none.toml: no such file"


BLOCK_MUJOCO = """
import sys

class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("mujoco", "matplotlib"):
            raise ModuleNotFoundError(f"No module named {name!r}")
        return None

sys.meta_path.insert(0, Block())
from wbc.sim.cli import main
sys.exit(main(["stability", "--out", "out"]))
"""


def test_missing_sim_dependencies_are_named_before_simulating(tmp_path: Path) -> None:
    r = subprocess.run(
        [sys.executable, "-c", BLOCK_MUJOCO],
        check=False,
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 4, r.stderr
    assert one_line(r.stderr) == (
        "wbc-sim: the simulation needs mujoco, matplotlib, which are not installed; "
        "install them with: pip install 'wbc[sim]'"
    )
    assert not (tmp_path / "out").exists()


def test_a_refused_step_is_not_reported_as_staying_up() -> None:
    # A run the controller stopped by refusing a step exits 1; its line said "stayed up".
    from wbc.sim.cli import _failed, _run_state

    summary = {
        "interrupted": False,
        "fell": False,
        "fall_time": None,
        "fall_cause": "controller refused the step: force channel 0 (left sole, channel 0)"
        " = 3.4e299 N is beyond ±1e6 N",
        "duration": 0.0,
    }
    assert _failed(summary)
    state = _run_state(summary)
    assert state.startswith("STOPPED after 0.000 s (controller refused the step: force"), state
    assert _run_state({**summary, "fall_cause": None}) == "stayed up"


def _robot_copy(tmp_path: Path, old: str, new: str, name: str = "hoap3.robot.toml") -> int:
    """HOAP-3's description, configuration and URDF copied into ``tmp_path``, with
    ``old`` replaced by ``new`` in the file ``name``; the 1-based line of the change."""
    for file in ("hoap3.robot.toml", "hoap3.toml", "hoap3.urdf"):
        (tmp_path / file).write_text(wbc.models.path(file).read_text())
    path = tmp_path / name
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))
    return text[: text.index(old)].count("\n") + 1


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            '"L_SOLE_geom"',
            '"L_SOLE_geomX"',
            (
                "field `sim.sole_plates`: the URDF hoap3.urdf has no collision geom named "
                "'L_SOLE_geomX'; did you mean 'L_SOLE_geom'?"
            ),
        ),
        (
            "token_mass = 0.005",
            "token_mass = 50.0",
            (
                "field `sim.token_mass`: 50 kg must be above 0 and below the mass of the donor "
                "'H_ROLL' (0.412 kg)"
            ),
        ),
    ],
    ids=["sole plate", "token mass"],
)
def test_a_bad_sim_table_exits_3_naming_file_line_and_field(
    tmp_path: Path, old: str, new: str, message: str
) -> None:
    line = _robot_copy(tmp_path, old, new)
    r = wbc_sim(
        tmp_path,
        *("stand", "--robot", "hoap3.robot.toml", "--no-video", "--quiet", "--duration", "0.05"),
    )
    assert r.returncode == 3, r.stderr
    assert one_line(r.stderr) == f"wbc-sim: robot hoap3.robot.toml:{line}: {message}"
    assert not (tmp_path / "wbc-sim-out").exists()


def test_a_payload_on_an_unknown_link_exits_3(tmp_path: Path) -> None:
    for file in ("hoap3.robot.toml", "hoap3.toml", "hoap3.urdf"):
        (tmp_path / file).write_text(wbc.models.path(file).read_text())
    (tmp_path / "s.toml").write_text(
        'name = "p"\nduration = 0.05\nrobot = "hoap3.robot.toml"\n\n'
        '[disturbances.payload]\nmass = 0.5\nposition = [0.0, 0.0, 0.0]\nlink = "R_HANDX"\n'
    )
    r = wbc_sim(tmp_path, "--scenario", "s.toml", "--no-video", "--quiet")
    assert r.returncode == 3, r.stderr
    assert one_line(r.stderr) == (
        "wbc-sim: scenario s.toml:8: field `disturbances.payload.link`: the model "
        "hoap3.urdf has no link 'R_HANDX'"
    )


@pytest.mark.parametrize(
    ("old", "new", "field", "reason"),
    [
        (
            'tasks = [{ kind = "relative_frame_pose", frame = "L_FOOT" }]',
            'tasks = [{ kind = "relative_frame_pose", frame = "L_FOOTX" }]',
            "stack[0].tasks[0].frame",
            "unknown frame 'L_FOOTX'; did you mean 'L_FOOT' or 'R_FOOT'?",
        ),
        (
            'tasks = [{ kind = "com" }]',
            'tasks = [{ kind = "com", gain = 3.0 }]',
            "stack[1].tasks[0].gain",
            "must be in [0, 1] (share of the error closed per period)",
        ),
        (
            'tasks = [{ kind = "com" }]',
            'tasks = [\n  { kind = "com", name = "c1" },\n  { kind = "com", gain = 3.0 },\n]',
            "stack[1].tasks[1].gain",
            "must be in [0, 1] (share of the error closed per period)",
        ),
    ],
    ids=["frame", "gain", "second task of a multi-line array"],
)
def test_an_error_in_a_stack_task_names_its_line(
    tmp_path: Path, old: str, new: str, field: str, reason: str
) -> None:
    _robot_copy(tmp_path, old, new, name="hoap3.toml")
    lines = (tmp_path / "hoap3.toml").read_text().splitlines()
    line = next(i for i, text in enumerate(lines, 1) if "3.0 }" in text or "L_FOOTX" in text)
    r = wbc_sim(tmp_path, "stand", "--config", "hoap3.toml", "--no-video", "--quiet")
    assert r.returncode == 3, r.stderr
    assert one_line(r.stderr) == f"wbc-sim: config hoap3.toml:{line}: field `{field}`: {reason}"


def test_an_error_in_an_extra_frame_names_its_line(tmp_path: Path) -> None:
    text = wbc.models.path("g1.toml").read_text()
    old = 'parent = "left_ankle_roll_link"'
    assert text.count(old) == 1
    (tmp_path / "g1.toml").write_text(text.replace(old, 'parent = "left_ankle_roll_linkX"'))
    line = text[: text.index(old)].count("\n") + 1
    r = wbc_sim(tmp_path, "stand", "--robot", "g1", "--config", "g1.toml", "--no-video", "--quiet")
    assert r.returncode == 3, r.stderr
    err = one_line(r.stderr)
    assert err.startswith(
        f"wbc-sim: config g1.toml:{line}: field `frames.extra[1].parent`: unknown frame "
        "'left_ankle_roll_linkX'"
    ), err
