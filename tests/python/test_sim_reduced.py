"""``wbc-sim --plant reduced``: on the same scenario file it gives ``wbc run``'s
figures (the same loop order, set-up and plant, bit for bit), and it refuses what
the reduced plant cannot do.

The scenario files are the shipped experiments (the flat walk shortened to 8 s,
the tilting board, the growing sine to its fall), written beside the test with
their robot's path made absolute. ``wbc run`` is the binary ``cargo test``
builds (``target/debug/wbc``) or a release build, the newest of them.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from helpers import BIN, run

REPO = Path(__file__).resolve().parents[2]
EXPERIMENTS = REPO / "scenarios" / "experiments" / "hoap3"


def wbc_binary() -> Path:
    built = [REPO / "target" / kind / "wbc" for kind in ("debug", "release")]
    found = [p for p in built if p.is_file()]
    if not found:
        pytest.fail("no wbc binary: cargo build -p wbc-cli first (the README's test command does)")
    return max(found, key=lambda p: p.stat().st_mtime)


def scenario(tmp: Path, name: str, duration: float | None = None) -> Path:
    """The shipped experiment ``name``, its robot path absolute, optionally shortened."""
    text = (EXPERIMENTS / f"{name}.toml").read_text()
    robot = (REPO / "models" / "hoap3.robot.toml").as_posix()
    text = re.sub(r'(?m)^robot = ".*"$', f'robot = "{robot}"', text)
    if duration is not None:
        text = re.sub(r"(?m)^duration = .*$", f"duration = {duration}", text)
    path = tmp / f"{name}.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("name", "duration", "falls"),
    [("walk", 8.0, False), ("slope", None, False), ("stability", None, True)],
)
def test_wbc_sim_on_the_reduced_plant_gives_wbc_runs_figures(
    tmp_path: Path, name: str, duration: float | None, falls: bool
) -> None:
    file = scenario(tmp_path, name, duration)
    rust = run([str(wbc_binary()), "run", str(file), "-o", str(tmp_path / "rust")], tmp_path)
    assert rust.returncode == (1 if falls else 0), rust.stderr
    cmd = [str(BIN / "wbc-sim"), "--scenario", str(file), "--plant", "reduced"]
    python = run([*cmd, "--no-video", "--quiet", "--json", "--out", "py"], tmp_path)
    assert python.returncode == (1 if falls else 0), python.stderr
    r = json.loads((tmp_path / "rust" / name / "summary.json").read_text())
    (p,) = json.loads(python.stdout)["runs"]

    assert p["plant"] == "reduced" and p["settle"] == 0.0 and p["foot_edge_events"] is None
    assert p["steps"] == r["steps"]
    assert p["duration"] == pytest.approx(r["simulated_s"], abs=1e-9)
    assert p["fell"] == falls
    if falls:
        assert p["fall_time"] == r["fall"]["t"]
        assert p["fall_cause"] == r["fall"]["cause"]
    # The controller's margins, the same float.
    assert p["mx_min"] == r["controller_mx_min"]
    assert p["my_min"] == r["controller_my_min"]


def test_what_the_reduced_plant_cannot_do_is_refused(tmp_path: Path) -> None:
    sim = str(BIN / "wbc-sim")
    slope = run(
        [sim, "--scenario", str(scenario(tmp_path, "walk-slope")), "--plant", "reduced"], tmp_path
    )
    assert slope.returncode == 3, slope.stderr
    assert "field `disturbances.slope`" in slope.stderr and "flat ground" in slope.stderr
    by_name = run([sim, "walk-slope", "--plant", "reduced", "--no-video"], tmp_path)
    assert by_name.returncode == 2 and "no walk-slope experiment" in by_name.stderr
    viewer = run([sim, "walk", "--plant", "reduced", "--viewer"], tmp_path)
    assert viewer.returncode == 2 and "--viewer: the reduced plant" in viewer.stderr


def test_a_run_on_the_reduced_plant_says_what_it_lacks(tmp_path: Path) -> None:
    file = scenario(tmp_path, "stand", 0.2)
    out = run([str(BIN / "wbc-sim"), "--scenario", str(file), "--plant", "reduced"], tmp_path)
    assert out.returncode == 0, out.stderr
    assert "no video on the reduced plant" in out.stderr
    summary = json.loads((tmp_path / "wbc-sim-out" / "stand-on" / "summary.json").read_text())
    assert summary["plant"] == "reduced" and summary["steps"] == 200
    assert (tmp_path / "wbc-sim-out" / "stand-on" / "log.mcap").stat().st_size > 0


def test_the_comparison_says_when_its_runs_are_on_the_reduced_plant(tmp_path: Path) -> None:
    from wbc.sim import run_experiment, write_comparison

    runs = [
        run_experiment(
            "stand", s, tmp_path, duration=0.1, plant="reduced", progress=False, plots=False
        )
        for s in ("off", "on")
    ]
    md, _ = write_comparison([r.summary for r in runs], tmp_path)
    assert "On the reduced plant (`--plant reduced`" in md.read_text()
    with pytest.raises(ValueError, match="plant must be one of"):
        run_experiment("stand", "on", tmp_path, plant="kinematic")
    with pytest.raises(ValueError, match="plant_setup"):
        run_experiment("stand", "on", tmp_path, plant="reduced", plant_setup=print)
