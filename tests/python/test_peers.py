"""The peer benchmark's harness (benches/peers) on a few steps of each robot, so that
it cannot rot: the recorded walk, wbc replaying it, every peer installed here (mink
and pink come with the ``test`` extra) tracking it, and the report's tables and
figure."""

from __future__ import annotations

import copy
import importlib
import importlib.util
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

sys.path.insert(0, str(REPO / "benches" / "peers"))

import harness
import record
import report

STEPS = 150
# mink and pink come with the test extra, so a missing one fails the test;
# placo pins pin==3.8.0 against the tests' pin, so only benches/peers/run.sh
# runs it (in its own environment), and here only where it is installed.
PEERS = ["mink", "pink"] + (["placo"] if importlib.util.find_spec("placo") is not None else [])


@pytest.fixture(scope="module", params=harness.ROBOTS)
def refs(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> harness.References:
    recorded, info = record.record(request.param, duration=STEPS * harness.DT)
    # The synthesized FSR readings leave the stabilizer idle on the recorded walk.
    assert info["max_com_correction_mm"] < 0.5
    path = tmp_path_factory.mktemp("peers") / "references.npz"
    recorded.save(path)
    loaded = harness.References.load(path)
    assert loaded.robot == request.param
    return loaded


def com_bound_mm(refs: harness.References, steps: int) -> float:
    """The CoM error [mm] a run may end with: wbc closes its CoM gain's share of the
    error each period (plus the feedforward), so a short run ends in the start's
    transient; the peers (gain 1) are on the reference by then. The start's error so
    decayed, plus half a millimetre."""
    f = harness.frames(refs.robot)
    com = harness.model(refs.robot).com(refs.q0, reference=f.right_foot)
    gain = harness.controller_toml(refs.robot)["gains"]["com"]
    return 1e3 * float(np.linalg.norm(com - refs.com[1])) * (1 - gain) ** steps + 0.5


PEER_COM_MM = 0.05
"""The CoM error [mm] a peer (gain 1: each step aims at the whole error) may end with."""


def check(result: harness.Result, refs: harness.References) -> None:
    steps = refs.steps
    assert result.steps == steps and result.robot == refs.robot
    t = result.timing
    assert t["median_us"] is not None and 0 < t["median_us"] <= t["p99_us"]
    e = result.errors
    assert e["feet_position_mm"] < 0.1 and e["feet_orientation_deg"] < 0.05
    wbc = result.name.startswith("wbc")
    assert e["com_mm"] < (com_bound_mm(refs, steps) if wbc else PEER_COM_MM)
    assert e["waist_orientation_deg"] < 1.0
    assert e["limit_violation_rad"] < 1e-9
    assert e["max_joint_speed"] <= harness.MAX_JOINT_VELOCITY + 1e-6


def test_references(refs: harness.References) -> None:
    assert refs.steps == STEPS
    # Every controller starts on the walk's stance (the peers' feet are equalities).
    error, _ = record.stance_error(refs.robot, refs.q0)
    assert error <= 1e-9
    assert refs.joint_names == harness.model(refs.robot).joint_names
    assert set(refs.controlled) <= set(refs.joint_names)
    np.testing.assert_allclose(refs.left_in_right[:, 3], [[0, 0, 0, 1]] * (STEPS + 1))
    # The FSRs carry the robot's weight.
    assert np.allclose(refs.forces.sum(axis=1), refs.forces[0].sum())


def test_reduced_urdf_keeps_mass_and_frames(tmp_path: Path, refs: harness.References) -> None:
    import wbc

    full = harness.model(refs.robot)
    reduced = wbc.Model.from_urdf(str(harness.reduced_urdf(refs, tmp_path)))
    assert set(reduced.joint_names) == set(refs.controlled)
    assert reduced.total_mass == pytest.approx(full.total_mass, rel=1e-12)
    q = np.array([refs.q0[refs.joint_names.index(n)] for n in reduced.joint_names])
    f = harness.frames(refs.robot)
    np.testing.assert_allclose(
        reduced.com(q, reference=f.right_foot),
        full.com(refs.q0, reference=f.right_foot),
        atol=1e-12,
    )
    # The held joints are fixed where they start (G1's arms are not at 0) and the
    # configuration's extra frames (G1's soles) are links of the reduced URDF.
    for frame in (f.left_foot, f.body, f.left_sensors, f.right_sensors):
        np.testing.assert_allclose(
            reduced.frame_placement(q, frame, reference=f.right_foot),
            full.frame_placement(refs.q0, frame, reference=f.right_foot),
            atol=1e-12,
        )


def test_a_body_frame_off_the_root_is_refused(
    tmp_path: Path, refs: harness.References, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The peers' floating base is the body frame: a robot whose body is not the
    # URDF's root would put it on the wrong link.
    import dataclasses

    desc = harness.robot(refs.robot)
    frames = dataclasses.replace(desc.frames, body=desc.frames.left_foot)
    monkeypatch.setattr(harness, "robot", lambda name: dataclasses.replace(desc, frames=frames))
    with pytest.raises(ValueError, match="root link is"):
        harness.reduced_urdf(refs, tmp_path)


@pytest.mark.parametrize("stabilizer", [None, "stabilizer-off"])
def test_wbc(refs: harness.References, stabilizer: str | None) -> None:
    bench = importlib.import_module("bench_wbc")
    result = bench.run(refs, stabilizer)
    check(result, refs)


@pytest.mark.parametrize("peer", PEERS)
def test_peer(refs: harness.References, peer: str) -> None:
    bench = importlib.import_module(f"bench_{peer}")
    short = refs.truncated(50)
    result = bench.run(short, None)
    check(result, short)
    if peer != "placo":
        assert result.timing["build_us"] is not None and result.timing["solve_us"] is not None


def test_report(tmp_path: Path, refs: harness.References) -> None:
    bench = importlib.import_module("bench_wbc")
    short = refs.truncated(20)
    bench.run(short, None).write(tmp_path / "run")
    bench.run(short, "stabilizer-off").write(tmp_path / "run")
    results = report.load(tmp_path / "run")
    assert set(results) == {"wbc", "wbc (stabilizer off)"}
    assert "1.0x" in report.timing_table(results)
    assert "wbc (stabilizer off)" in report.error_table(results)
    assert "strict priority" in report.features_table()
    assert report.robot_title([results]) == report.ROBOT_TITLES[refs.robot]
    report.figure([results], tmp_path / "peers.png", ["run"])
    assert (tmp_path / "peers.png").stat().st_size > 0
    # Over runs: each figure the median with the range, ratios within each run.
    slower = copy.deepcopy(results)
    for r in slower.values():
        r["timing"]["median_us"] *= 3.0
        r["timing"]["p99_us"] *= 3.0
    table = report.combined_timing_table([results, slower, results])
    m = results["wbc"]["timing"]["median_us"]
    assert f"| wbc | {m:.1f} ({m:.1f}-{3 * m:.1f}) | 1.0x (1.0-1.0) |" in table
    off = results["wbc (stabilizer off)"]["timing"]["median_us"] / m
    assert f"| {off:.1f}x ({off:.1f}-{off:.1f}) |" in table
    assert report.spread([2.0]) == "2.0"


@pytest.mark.parametrize("roll", [0.0, 0.3])
@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-7, 0.4])
def test_a_held_joint_folds_into_its_origin_at_gimbal_lock(roll: float, pitch: float) -> None:
    # A held joint whose fixed origin comes out at pitch +-pi/2, where roll and yaw are
    # one angle: the folded origin must still be the origin turned by the joint.
    joint = ET.fromstring(
        f'<joint name="j" type="revolute"><origin xyz="0.1 0 0.2" rpy="{roll} 0.5 0.2"/>'
        '<axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
    )
    angle = pitch - 0.5
    want = harness._rotation(np.array([roll, 0.5, 0.2])) @ harness._axis_rotation(
        np.array([0.0, 1.0, 0.0]), angle
    )
    harness._freeze(joint, angle)
    origin = joint.find("origin")
    assert origin is not None and joint.get("type") == "fixed" and joint.find("axis") is None
    got = harness._rotation(np.array([float(x) for x in str(origin.get("rpy")).split()]))
    np.testing.assert_allclose(got, want, atol=1e-14)
    np.testing.assert_allclose(
        [float(x) for x in str(origin.get("xyz")).split()], [0.1, 0.0, 0.2], atol=0
    )


def test_pads_off_the_assumed_layout_are_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    # The synthesized readings split each foot's load bilinearly over pads taken as
    # front (0, 1) and back (2, 3), each pair in increasing y: another order is refused.
    import dataclasses

    desc = harness.robot("hoap3")
    swapped = np.asarray(desc.feet.left_fsr)[[2, 3, 0, 1]]
    feet = dataclasses.replace(desc.feet, left_fsr=swapped)
    monkeypatch.setattr(record, "robot", lambda name: dataclasses.replace(desc, feet=feet))
    with pytest.raises(ValueError, match="left pads are not laid out"):
        record.ForceModel("hoap3")
    monkeypatch.undo()
    assert record.ForceModel("hoap3").weight > 0


def test_the_command_lines_name_what_is_wrong(tmp_path: Path, refs: harness.References) -> None:
    import subprocess

    def run(*args: str) -> str:
        done = subprocess.run(
            [sys.executable, "bench_wbc.py", *args],
            check=False,
            cwd=REPO / "benches" / "peers",
            capture_output=True,
            text=True,
        )
        assert done.returncode != 0
        return done.stderr

    assert "no recorded walk at" in run("--refs", str(tmp_path / "none.npz"))
    old = tmp_path / "old.npz"
    np.savez(old, t=refs.t)
    assert "is not a walk recorded by record.py" in run("--refs", str(old))
    path = tmp_path / "walk.npz"
    refs.save(path)
    other = next(r for r in harness.ROBOTS if r != refs.robot)
    assert f"holds a walk of {refs.robot!r}, not of {other!r}" in run(
        "--robot", other, "--refs", str(path)
    )
    assert "must be at least 1" in run("--refs", str(path), "--steps", "0")
    with pytest.raises(ValueError, match="not 'foo'"):
        importlib.import_module("bench_wbc").run(refs, "foo")
