"""The scripts of ``examples/`` run, from an empty folder, and print what they claim."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from helpers import run

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def example(script: str, *args: str, cwd: Path) -> str:
    """The stdout of ``python examples/<script> args`` run in ``cwd``; fails on a non-zero exit."""
    r = run([sys.executable, str(EXAMPLES / script), *args], cwd)
    assert r.returncode == 0, f"{script} exited {r.returncode}: {r.stderr}"
    return r.stdout


def number(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    assert m, f"no {pattern!r} in {text!r}"
    return float(m.group(1))


def test_every_example_is_tested() -> None:
    tested = {
        "kinematics.py",
        "kinematic_plant.py",
        "mujoco_run.py",
        "read_log.py",
        "reduced_plant.py",
    }
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_kinematics(tmp_path: Path) -> None:
    out = example("kinematics.py", cwd=tmp_path)
    assert "hoap3: 26 joints, 8.8024 kg" in out
    assert "left-foot Jacobian: 6 x 26" in out
    assert number(r"first-order error of J dq: (\S+) m", out) < 1e-10


def test_kinematic_plant(tmp_path: Path) -> None:
    out = example("kinematic_plant.py", cwd=tmp_path)
    assert "3000 steps of 1 ms" in out
    # A perfect plant follows the 1 cm sway to a fraction of a millimetre.
    assert number(r"during the sway: (\S+) mm", out) < 0.5


def test_reduced_plant(tmp_path: Path) -> None:
    out = example("reduced_plant.py", cwd=tmp_path)
    assert "6000 steps, no fall" in out
    assert number(r"Mx (\S+) mm", out) > 0.0 and number(r"My (\S+) mm", out) > 0.0


def test_mujoco_run_then_read_its_log(tmp_path: Path) -> None:
    out = example("mujoco_run.py", "--duration", "0.5", "--out", "out", cwd=tmp_path)
    assert "stayed up after 1.00 s" in out, out
    assert number(r"max CoM tracking error (\S+) mm", out) < 10.0
    log = tmp_path / "out" / "stability-on" / "log.mcap"
    assert f"log: {Path('out') / 'stability-on' / 'log.mcap'}" in out

    out = example("read_log.py", str(log), cwd=tmp_path)
    counts = {topic: int(n) for n, topic in (line.split(None, 1) for line in out.splitlines()[:-1])}
    # One message per channel per step: 1 s at 1 kHz.
    assert counts["/com (wbc.Com)"] == 1000, counts
    assert counts["/joint_state (wbc.JointState)"] == 1000, counts
    assert out.splitlines()[-1].startswith("CoM x: ")
