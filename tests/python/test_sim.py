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
from wbc.scenes import FlatScene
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
    # Standing on both feet, the ZMP sits between them, well inside the hull
    # of the pads (a pad rectangle alone is 47 mm wide).
    assert s["support_margin_min"] is not None and 0.02 < s["support_margin_min"] < 0.2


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
    for name in ("footprints", "margins", "com", "zmp"):
        assert (d / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (d / f"{name}.pdf").read_bytes()[:5] == b"%PDF-"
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


def _summary(experiment: str, variant: str, **kw: object) -> dict[str, object]:
    base: dict[str, object] = {
        "experiment": experiment,
        "stabilizer": variant != "off",
        "stabilizer_variant": variant,
        "fell": False,
        "fall_time": None,
        "fall_cause": None,
        "reference_start": 1.0,
        "duration": 21.0,
        "com_amplitude_at_fall": None,
        "realized_com_amplitude_at_fall": None,
        "mx_min": 0.0125,
        "my_min": 0.013,
        "support_margin_min": 0.0049,
        "foot_edge_events": {"total": 3, "plate_contacts": [1, 0], "edge_rotations": [1, 1]},
        "real_time_factor": 3.0,
        "interrupted": False,
    }
    base.update(kw)
    return base


def test_comparison_table(tmp_path: Path) -> None:
    rows = [
        _summary(
            "stability",
            "on",
            fell=True,
            fall_time=13.5,
            fall_cause="trunk tilt",
            com_amplitude_at_fall=0.115,
            realized_com_amplitude_at_fall=0.04,
        ),
        _summary("stability", "off", fell=True, fall_time=11.0, com_amplitude_at_fall=0.1),
        _summary("stability", "paper", fell=True, fall_time=12.0, com_amplitude_at_fall=0.105),
        _summary("walk", "on"),
        _summary("walk", "off", mx_min=None),
    ]
    md, csv_path = write_comparison(rows, tmp_path)
    text = md.read_text()
    header = "| experiment | figure | off | paper (printed law) | project |"
    assert header in text
    assert "| stability | outcome | fell at 10.00 s | fell at 11.00 s | fell at 12.50 s |" in text
    assert "|  | commanded amplitude at fall [mm] | 100.0 | 105.0 | 115.0 |" in text
    assert "|  | realized CoM amplitude at fall [mm] | - | - | 40.0 |" in text
    assert "| walk | outcome | up (20 s) | - | up (20 s) |" in text
    assert "|  | foot-edge events (plate / edge) | 3 (1 / 2) | - | 3 (1 / 2) |" in text
    assert "|  | Mx_min [mm] | - | - | 12.5 |" in text
    assert "|  | support margin min [mm] | 4.9 | - | 4.9 |" in text
    # No amplitude rows for an experiment without one.
    walk_block = text.split("| walk |")[1]
    assert "amplitude" not in walk_block
    lines = csv_path.read_text().strip().splitlines()
    assert len(lines) == 6 and lines[0].startswith("experiment,stabilizer,fell")
    assert "mx_min_mm" in lines[0] and ",12.5," in lines[1] + lines[2] + lines[3]


def test_a_plate_on_the_ground_is_an_event_and_a_toppled_robot_a_fall() -> None:
    import mujoco
    from wbc.hoap3 import STANDING_POSTURE
    from wbc.plant import Hoap3Plant

    plant = Hoap3Plant(ROOT / "models" / "hoap3.urdf", FlatScene())
    names = plant.joint_names
    plant.reset(np.array([STANDING_POSTURE[n] for n in names]))
    m, d = plant.model, plant.data
    root = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "root")])
    # 3 mm lower: the pads sink 3 mm, the plates (2 mm above them) 1 mm.
    d.qpos[root + 2] -= 0.003
    mujoco.mj_forward(m, d)
    assert plant.fall_detector.check(d) is None
    plant.foot_events.update(d, plant.fsr_forces())
    counts = plant.foot_events.counts
    assert counts.plate_contacts == [1, 1]
    assert counts.edge_rotations == [0, 0]
    # Lying on its back: a fall, named.
    d.qpos[root + 2] = 0.08
    d.qpos[root + 3 : root + 7] = [np.cos(np.pi / 4), 0.0, -np.sin(np.pi / 4), 0.0]
    mujoco.mj_forward(m, d)
    fall = plant.fall_detector.check(d)
    assert fall is not None and ("trunk tilt" in fall.cause or "waist height" in fall.cause)


def test_a_foot_on_its_toes_is_on_its_edge() -> None:
    from wbc.plant import Hoap3Plant

    plant = Hoap3Plant(ROOT / "models" / "hoap3.urdf", FlatScene())
    toes = np.array([[20.0, 20.0, 0.0, 0.0], [10.0, 10.0, 10.0, 10.0]])
    assert plant.foot_events.on_edge(toes) == [True, False]
    # Below the 10 N load threshold a foot is not standing on anything.
    assert plant.foot_events.on_edge(toes * 0.2) == [False, False]
    # Contact chatter within 0.1 s is one event; a later return is another.
    mon = plant.foot_events
    even = np.full((2, 4), 10.0)
    for forces in [toes] * 5 + [even] * 50 + [toes] * 5 + [even] * 200 + [toes] * 5:
        mon.update(plant.data, forces)
    assert mon.counts.edge_rotations == [2, 0]


def test_the_edge_test_takes_the_centre_of_pressure_of_the_controller() -> None:
    from wbc.foot_events import EDGE_TOLERANCE, distance_to_rectangle_edge
    from wbc.plant import Hoap3Plant

    plant = Hoap3Plant(ROOT / "models" / "hoap3.urdf", FlatScene())
    mon = plant.foot_events
    pos = np.asarray(plant.robot.feet.fsr, dtype=float)
    min_load = plant.robot.feet.zmp_min_force
    rng = np.random.default_rng(7)
    specials = np.array([0.0, -1.0, np.nan, np.inf, -np.inf, 1e-300, 1e300])
    for k in range(3000):
        forces = rng.uniform(-5.0, 40.0, (2, 4))
        if k % 3 == 0:
            forces[rng.integers(2), rng.integers(4)] = rng.choice(specials)
        if k % 5 == 0:  # on an edge: two pads unloaded
            forces[k % 2, rng.choice(4, 2, replace=False)] = 0.0
        expected = [False, False]
        for row in range(2):
            if not sum(x for x in forces[row].tolist() if x > 0.0) >= min_load:
                continue
            cop = wbc.centre_of_pressure(forces[row], pos[row])
            if cop is not None:
                lo, hi = pos[row].min(axis=0), pos[row].max(axis=0)
                d = distance_to_rectangle_edge(cop.tolist(), lo.tolist(), hi.tolist())
                expected[row] = d <= EDGE_TOLERANCE
        assert mon.on_edge(forces) == expected, forces


def test_the_paper_stabilizer_is_a_variant_of_the_configuration(tmp_path: Path) -> None:
    require_bindings()
    cfg = wbc.ControllerConfig.from_toml(str(ROOT / "models" / "hoap3.toml"))
    assert cfg.stabilizer_variants == ["paper"]
    with pytest.raises(wbc.ConfigError, match="default, paper"):
        cfg.use_stabilizer_variant("nope")
    r = run_experiment(
        FLAT, "paper", tmp_path, duration=0.5, settle=0.5, video=False, progress=False
    )
    assert r.summary["stabilizer_variant"] == "paper" and r.summary["stabilizer"] is True
    assert r.directory.name == "standing-paper"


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
