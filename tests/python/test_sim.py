"""Tests of the closed-loop simulation (wbc.sim): plant and controller together.

They need the compiled controller bindings (``wbc.Controller``, ``wbc.McapLogger``):
without them the tests fail, they are not skipped.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
import wbc

ROOT = Path(__file__).resolve().parents[2]

try:
    import wbc.sim
except ImportError:
    # An installed wheel built before the sim package existed: use the sources.
    wbc.__path__.append(str(ROOT / "python" / "wbc"))

from helpers import STAND
from wbc.sim import EXPERIMENTS, StepInfo, run_experiment
from wbc.sim.cli import build_parser, main
from wbc.sim.runner import core
from wbc.sim.table import write_comparison

FLAT = STAND


def require_bindings() -> None:
    """Fail (not skip) with a clear message when the controller bindings are missing."""
    try:
        core()
    except RuntimeError as e:
        pytest.fail(f"the closed-loop tests need the compiled controller bindings: {e}")


@pytest.mark.parametrize(
    "stabilizer",
    [
        False,
        True,
    ],
    ids=["off", "on"],
)
def test_standing_five_seconds_holds(tmp_path: Path, stabilizer: bool) -> None:
    require_bindings()
    r = run_experiment(
        FLAT, stabilizer, tmp_path, duration=4.0, settle=1.0, video=False, progress=False
    )
    s = r.summary
    assert not s["fell"], s["fall_cause"]
    assert s["steps"] == 5000
    assert abs(s["duration"] - 5.0) < 1e-6
    assert s["mx_min"] is not None and s["mx_min"] > 0.0
    assert s["my_min"] is not None and s["my_min"] > 0.0


def test_push_is_detected_as_fall(tmp_path: Path) -> None:
    require_bindings()

    def push(info: StepInfo) -> None:
        if abs(info.t - 1.2) < 5e-4:
            info.plant.apply_external_force("WAIST", (60.0, 0.0, 0.0))
        elif abs(info.t - 1.5) < 5e-4:
            info.plant.clear_external_forces()

    r = run_experiment(
        FLAT, False, tmp_path, duration=3.0, settle=1.0, video=False, progress=False, hook=push
    )
    s = r.summary
    assert s["fell"]
    assert 1.2 < s["fall_time"] < 4.0
    assert s["fall_cause"]
    assert s["steps"] < 4000


def _mcap_counts(path: Path) -> dict[str, int]:
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with path.open("rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            # wbc's JSON channels, one message per step (the 3D ones: test_foxglove_log.py).
            if schema is None or not schema.name.startswith("wbc."):
                continue
            json.loads(message.data)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts


def test_short_run_writes_summary_plots_and_log(tmp_path: Path) -> None:
    require_bindings()
    r = run_experiment(
        "stability", False, tmp_path, duration=1.0, settle=1.0, video=False, progress=False
    )
    d = tmp_path / "stability-off"
    assert r.directory == d
    s = json.loads((d / "summary.json").read_text())
    for key in (
        "experiment",
        "stabilizer",
        "fell",
        "fall_time",
        "fall_cause",
        "com_amplitude_at_fall",
        "max_com_excursion",
        "mx_min",
        "my_min",
        "duration",
        "wall_time_s",
        "real_time_factor",
        "steps",
    ):
        assert key in s
    assert s["experiment"] == "stability" and s["stabilizer"] is False
    assert s["steps"] == 2000 and not s["fell"] and not s["interrupted"]
    assert s["real_time_factor"] > 0
    for name in ("footprints.png", "margins.png", "com.png"):
        data = (d / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
    counts = _mcap_counts(d / "log.mcap")
    assert len(counts) >= 3
    assert set(counts.values()) == {2000}, counts


def test_interrupted_run_leaves_readable_log(tmp_path: Path) -> None:
    require_bindings()

    def stop(info: StepInfo) -> None:
        if info.step == 700:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_experiment(
            FLAT, False, tmp_path, duration=2.0, settle=1.0, video=False, progress=False, hook=stop
        )
    d = tmp_path / "standing-off"
    s = json.loads((d / "summary.json").read_text())
    assert s["interrupted"] and not s["fell"]
    assert s["steps"] == 700
    counts = _mcap_counts(d / "log.mcap")
    assert counts and set(counts.values()) == {700}, counts


def test_comparison_table(tmp_path: Path) -> None:
    rows = [
        {
            "experiment": "stability",
            "stabilizer": True,
            "fell": True,
            "fall_time": 12.5,
            "fall_cause": "trunk tilt",
            "com_amplitude_at_fall": 0.115,
            "mx_min": -0.01,
            "my_min": 0.02,
            "real_time_factor": 3.0,
            "interrupted": False,
        },
        {
            "experiment": "stability",
            "stabilizer": False,
            "fell": False,
            "fall_time": None,
            "fall_cause": None,
            "com_amplitude_at_fall": None,
            "mx_min": 0.01,
            "my_min": 0.02,
            "real_time_factor": 3.0,
            "interrupted": False,
        },
    ]
    md, csv_path = write_comparison(rows, tmp_path)
    text = md.read_text()
    assert "| stability | on | yes | 12.5 | trunk tilt | 0.115 |" in text
    assert len(csv_path.read_text().strip().splitlines()) == 3


def test_cli_parser() -> None:
    p = build_parser()
    a = p.parse_args(["walk-slope", "--stabilizer", "off", "--no-video", "--seed", "3"])
    assert a.experiment == "walk-slope" and a.stabilizer == "off" and a.no_video and a.seed == 3
    with pytest.raises(SystemExit):
        main(["nonsense"])
    assert np.isfinite(EXPERIMENTS["slope"].duration)


def test_cli_names_a_missing_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nope.urdf"
    assert main(["stability", "--urdf", str(missing), "--no-video", "--out", str(tmp_path)]) == 3
    err = capsys.readouterr().err
    assert err == f"wbc-sim: model {missing}: no such file\n"
    assert not (tmp_path / "stability-on").exists()
