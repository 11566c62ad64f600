"""Tests of ``wbc-sim sweep``: the smoke sweep on local processes and on a local Ray
instance, resumption after an interruption, the retry of a crashed worker's run,
and the errors of a bad sweep file.

The smoke sweep (``sweeps/smoke.toml``, 12 runs of 1.5 s) runs twice: once on two
local worker processes, interrupted after 4 runs and resumed with one worker
killed on its first attempt, once on Ray (``ray.init(num_cpus=2)``) with another
worker killed. Both tables must be identical but for the timing columns.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest
import wbc

ROOT = Path(__file__).resolve().parents[2]

try:
    import wbc.sim.sweep
except ImportError:
    # An installed wheel built before the sweep package existed: use the sources.
    wbc.__path__.append(str(ROOT / "python" / "wbc"))

from wbc.sim.cli import main
from wbc.sim.sweep import SweepFileError, parse_sweep, run_sweep
from wbc.sim.sweep.executors import Outcome
from wbc.sim.sweep.results import read_table
from wbc.sim.sweep.runs import expand
from wbc.sim.sweep.store import ResultStore
from wbc.sim.sweep.worker import TIMING_COLUMNS

SMOKE = ROOT / "sweeps" / "smoke.toml"
INTERRUPT_AFTER = 4


def comparable(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows without the columns that measure the machine."""
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


@pytest.fixture(scope="module")
def local(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The smoke sweep on 2 processes: interrupted after 4 runs, then resumed with a crash."""
    out = tmp_path_factory.mktemp("local")
    seen: list[Outcome] = []

    def interrupt(o: Outcome) -> None:
        seen.append(o)
        if len(seen) == INTERRUPT_AFTER:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(SMOKE, out, jobs=2, progress=False, plots=False, on_outcome=interrupt)
    first = ResultStore(out).done()
    runs = expand(parse_sweep(SMOKE))
    crash = next(r.key for r in runs if r.key not in first)
    report = run_sweep(SMOKE, out, jobs=2, progress=False, crash_once=[crash])
    return {"out": out, "first": first, "runs": runs, "crash": crash, "report": report}


def test_smoke_sweep_table(local: dict[str, Any]) -> None:
    rows = read_table(local["out"] / "results.parquet")
    runs = local["runs"]
    assert len(runs) == 12 and len(rows) == 12
    assert [r["key"] for r in rows] == [r.key for r in runs]
    by = {(r["push_impulse"], r["push_direction"], r["stabilizer"]): r for r in rows}
    # No push, no fall; 6 N s forward fells the robot with and without the stabilizer.
    for stab in ("off", "on"):
        for direction in (0.0, 90.0):
            assert not by[(0.0, direction, stab)]["fell"]
            assert by[(0.0, direction, stab)]["sim_time"] == pytest.approx(1.5, abs=1e-6)
        assert by[(6.0, 0.0, stab)]["fell"] and by[(6.0, 0.0, stab)]["cause"]
    for r in rows:
        assert (r["log"] is not None) == r["fell"]  # logs of the falls only
        assert r["mx_min"] is not None and r["rtf"] > 0.0
        assert r["support_margin_min"] is not None and r["support_margin_min"] < 0.2
    # The two runs of a comparison share their seed, different points do not.
    seeds = {(r["point"], r["stabilizer"]): r["seed"] for r in rows}
    assert all(seeds[(p, "off")] == seeds[(p, "on")] for p in range(6))
    assert len({seeds[(p, "on")] for p in range(6)}) == 6
    csv = (local["out"] / "results.csv").read_text().splitlines()
    assert len(csv) == 13 and csv[0].startswith("run,key,robot,experiment,stabilizer")
    for name in ("survival-push_impulse.png", "survival-map.png", "largest-push.png"):
        assert (local["out"] / name).stat().st_size > 1000


def test_interrupted_sweep_resumes_without_redoing_runs(local: dict[str, Any]) -> None:
    first, report = local["first"], local["report"]
    assert len(first) == INTERRUPT_AFTER
    executed = set(report.executed)
    assert not executed & first
    assert executed | first == {r.key for r in local["runs"]}
    assert len(report.executed) == 12 - INTERRUPT_AFTER and not report.errors


def test_crashed_worker_run_is_retried(local: dict[str, Any]) -> None:
    store = ResultStore(local["out"])
    rec = store.records[local["crash"]]
    assert rec["status"] == "ok" and rec["attempts"] == 2
    assert (local["out"] / "crash-markers" / f"crashed-{local['crash']}").exists()
    others = [r for k, r in store.records.items() if k != local["crash"]]
    assert all(r["attempts"] == 1 for r in others)


def test_ray_gives_the_same_table(local: dict[str, Any], tmp_path: Path) -> None:
    import ray

    runs = local["runs"]
    crash = runs[-1].key
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        report = run_sweep(
            SMOKE, tmp_path, executor="ray", progress=False, plots=False, crash_once=[crash]
        )
    finally:
        ray.shutdown()
    assert not report.errors and len(report.executed) == 12
    assert (tmp_path / "crash-markers" / f"crashed-{crash}").exists()  # died, then retried
    ray_rows = read_table(tmp_path / "results.parquet")
    local_rows = read_table(local["out"] / "results.parquet")
    assert comparable(ray_rows) == comparable(local_rows)


def _bad(tmp_path: Path, parameters: str, sweep: str = 'experiment = "stand"') -> Path:
    path = tmp_path / "bad.toml"
    path.write_text(f"# a sweep\n[sweep]\n{sweep}\n\n[parameters]\n{parameters}\n")
    return path


@pytest.mark.parametrize(
    ("sweep", "parameters", "line", "field", "message"),
    [
        (
            'experiment = "stand"',
            "push_impulse = [1.0, -2.0]",
            6,
            "parameters.push_impulse",
            ">= 0",
        ),
        ('experiment = "stand"', "push_force = 3.0", 6, "parameters.push_force", "unknown"),
        ('experiment = "walk"', "slope_deg = [5.0]", 6, "parameters.slope_deg", "does not apply"),
        ('experiment = "stnd"', "", 3, "sweep.experiment", "'stnd' is not one of"),
        ('experiment = "stand"', "fsr_dropout = ['L9']", 6, "parameters.fsr_dropout", "L3"),
        ('experiment = "stand"', "push_impulse = {min = 0}", 6, "parameters.push_impulse", "max"),
        ('experiment = "stand"\nmode = "random"', "", 4, "sweep.mode", "samples"),
        ('experiment = "stand"', "push_time = = 1.0", 6, "toml", "line 6"),
        ('experiment = "stand"', "push_time = [1.0,", 6, "toml", "end of document"),
    ],
)
def test_a_bad_sweep_file_names_file_line_and_field(
    tmp_path: Path, sweep: str, parameters: str, line: int, field: str, message: str
) -> None:
    path = _bad(tmp_path, parameters, sweep)
    with pytest.raises(SweepFileError) as e:
        parse_sweep(path)
    assert (e.value.line, e.value.field) == (line, field)
    assert str(e.value).startswith(f"{path}:{line}: {field}: ")
    assert message in str(e.value)


def test_cli_reports_a_bad_sweep_file_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _bad(tmp_path, "servo_stiffness = 0.0")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"wbc-sim sweep: {path}:6: parameters.servo_stiffness: must be >= 0.001, got 0.0"
    assert not (tmp_path / "out").exists()


def test_random_sweep_points_are_seeded_and_within_range() -> None:
    spec = parse_sweep(ROOT / "sweeps" / "sensors.toml")
    runs = expand(spec)
    assert len(runs) == 200 * 3 * 2 and runs == expand(
        parse_sweep(ROOT / "sweeps" / "sensors.toml")
    )
    assert len({r.key for r in runs}) == len(runs)
    for r in runs:
        p = r.param_dict
        assert 0.0 <= p["fsr_noise"] <= 3.0 and -2.0 <= p["fsr_bias"] <= 2.0
        assert isinstance(p["sensor_delay_ms"], int) and 0 <= p["sensor_delay_ms"] <= 20
    assert len({r.param_dict["fsr_dropout"] for r in runs}) == 9
    for name in ("push-stand", "push-walk", "push-stand-walk", "slope", "payload", "plant"):
        assert expand(parse_sweep(ROOT / "sweeps" / f"{name}.toml"))


def _robot_sweep(tmp_path: Path, robot: str) -> Path:
    path = tmp_path / f"{robot}.toml"
    path.write_text(
        f'[sweep]\nrobot = "{robot}"\nexperiment = "stand"\n'
        'stabilizers = ["off", "on"]\nduration = 0.3\nsettle = 0.2\n'
    )
    return path


def test_a_sweep_runs_the_robot_it_names(tmp_path: Path) -> None:
    g1, hoap3 = _robot_sweep(tmp_path, "g1"), _robot_sweep(tmp_path, "hoap3")
    spec = parse_sweep(g1)
    assert (spec.robot, spec.experiments) == ("g1", ("stand",))
    # The description is part of every run's key: the same sweep on another robot
    # shares no run with it.
    assert {r.key for r in expand(spec)}.isdisjoint(r.key for r in expand(parse_sweep(hoap3)))
    tables = {}
    for name, path in (("g1", g1), ("hoap3", hoap3)):
        report = run_sweep(path, tmp_path / name, jobs=1, progress=False, plots=False)
        assert not report.errors and len(report.executed) == 2
        tables[name] = read_table(tmp_path / name / "results.parquet")
    assert [r["robot"] for r in tables["g1"]] == ["g1", "g1"]
    assert [r["robot"] for r in tables["hoap3"]] == ["hoap3", "hoap3"]
    for rows in tables.values():
        assert not any(r["fell"] for r in rows)
    # Each stood on its own feet: the G1's soles are not HOAP-3's.
    for g, h in zip(tables["g1"], tables["hoap3"]):
        assert abs(g["mx_min"] - h["mx_min"]) > 0.005, (g["mx_min"], h["mx_min"])


def test_a_sweep_written_with_dotted_keys_names_the_key_line(tmp_path: Path) -> None:
    path = tmp_path / "dotted.toml"
    path.write_text(
        '# a sweep in dotted keys\nsweep.experiment = "stand"\n\n'
        "parameters.push_impulse = [1.0, -2.0]  # newtons\n"
    )
    with pytest.raises(SweepFileError) as e:
        parse_sweep(path)
    assert (e.value.line, e.value.field) == (4, "parameters.push_impulse")


def test_a_sweep_with_an_unknown_robot_names_the_field(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('# a sweep\n[sweep]\nrobot = "nao"\nexperiment = "stand"\n')
    with pytest.raises(SweepFileError) as e:
        parse_sweep(path)
    assert (e.value.line, e.value.field) == (3, "sweep.robot")
    assert "unknown robot 'nao'" in str(e.value) and "g1" in str(e.value)
    missing = tmp_path / "file.toml"
    missing.write_text('[sweep]\nrobot = "robots/mine.robot.toml"\nexperiment = "stand"\n')
    with pytest.raises(SweepFileError, match="no such file") as e:
        parse_sweep(missing)
    assert e.value.field == "sweep.robot"
