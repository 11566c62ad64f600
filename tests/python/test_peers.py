"""The peer benchmark's harness (benches/peers) on a few steps, so that it cannot rot:
the recorded walk, wbc replaying it, every peer installed here (mink and pink come
with the ``test`` extra) tracking it, and the report's tables and figure."""

from __future__ import annotations

import importlib
import importlib.util
import sys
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


@pytest.fixture(scope="module")
def refs(tmp_path_factory: pytest.TempPathFactory) -> harness.References:
    recorded, info = record.record(duration=STEPS * harness.DT)
    # The synthesized FSR readings leave the stabilizer idle on the recorded walk.
    assert info["max_com_correction_mm"] < 0.5
    path = tmp_path_factory.mktemp("peers") / "references.npz"
    recorded.save(path)
    return harness.References.load(path)


def check(result: harness.Result, steps: int) -> None:
    assert result.steps == steps
    t = result.timing
    assert t["median_us"] is not None and 0 < t["median_us"] <= t["p99_us"]
    e = result.errors
    assert e["feet_position_mm"] < 0.1 and e["feet_orientation_deg"] < 0.05
    # wbc closes 1 % of the error per period (plus the feedforward): a short run ends
    # in the start transient, where the peers (gain 1) are already on the reference.
    assert e["com_mm"] < 2.0 and e["waist_orientation_deg"] < 1.0
    assert e["limit_violation_rad"] < 1e-9
    assert e["max_joint_speed"] <= harness.MAX_JOINT_VELOCITY + 1e-6


def test_references(refs: harness.References) -> None:
    assert refs.steps == STEPS
    assert refs.joint_names[: len(refs.joint_names)] == refs.joint_names
    assert set(refs.controlled) <= set(refs.joint_names)
    np.testing.assert_allclose(refs.left_in_right[:, 3], [[0, 0, 0, 1]] * (STEPS + 1))
    # The FSRs carry the robot's weight.
    assert np.allclose(refs.forces.sum(axis=1), refs.forces[0].sum())


def test_reduced_urdf_keeps_mass(tmp_path: Path, refs: harness.References) -> None:
    import wbc

    full = wbc.Model.from_urdf(harness.URDF)
    reduced = wbc.Model.from_urdf(harness.reduced_urdf(harness.held_joints(refs), tmp_path))
    assert reduced.joint_names == refs.controlled or set(reduced.joint_names) == set(
        refs.controlled
    )
    q = np.array([refs.q0[refs.joint_names.index(n)] for n in reduced.joint_names])
    np.testing.assert_allclose(
        reduced.com(q, reference="R_FOOT"), full.com(refs.q0, reference="R_FOOT"), atol=1e-12
    )


@pytest.mark.parametrize("stabilizer", [None, "stabilizer-off"])
def test_wbc(refs: harness.References, stabilizer: str | None) -> None:
    bench = importlib.import_module("bench_wbc")
    result = bench.run(refs, stabilizer)
    check(result, STEPS)


@pytest.mark.parametrize("peer", PEERS)
def test_peer(refs: harness.References, peer: str) -> None:
    bench = importlib.import_module(f"bench_{peer}")
    result = bench.run(refs.truncated(50), None)
    check(result, 50)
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
    report.figure([results], tmp_path / "peers.png", ["run"])
    assert (tmp_path / "peers.png").stat().st_size > 0
