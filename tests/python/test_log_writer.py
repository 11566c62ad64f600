"""The log's writer thread and the compiled loop: the same files and results as the
Python loop with the Foxglove SDK's 3D messages, errors raised at the next call,
a bounded queue that loses nothing."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import wbc
import wbc.models
from helpers import STAND
from mcap.reader import make_reader
from wbc import _wbc
from wbc.plant import Hoap3Plant
from wbc.scenes import FlatScene
from wbc.sim import closed_loop as loop_module
from wbc.sim import run_experiment

REPO = Path(__file__).resolve().parents[2]
START = 1.7e9


class _SdkFramesLogger:
    """A logger without ``add_3d``: the 3D messages are built in Python with the
    Foxglove SDK, and the loop is the Python one."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    def __getattr__(self, name: str) -> Any:
        if name == "add_3d":
            raise AttributeError(name)
        return getattr(self._inner, name)


def _run(out: Path, joint_state: str, sdk: bool, monkeypatch: pytest.MonkeyPatch) -> dict:
    """One run with a fixed log start time; its summary, log bytes and whether it
    ran the compiled loop."""
    compiled: list[bool] = []
    kernel_of = loop_module.compiled_kernel

    def spy(*args: Any) -> Any:
        kernel = kernel_of(*args)
        compiled.append(kernel is not None)
        return kernel

    def logger(path: str, names: list[str]) -> Any:
        inner = _wbc.McapLogger(path, names, start_time=START)
        return _SdkFramesLogger(inner) if sdk else inner

    with monkeypatch.context() as m:
        m.setattr(wbc, "McapLogger", logger)
        m.setattr(loop_module, "compiled_kernel", spy)
        run_experiment(
            STAND, True, out, duration=1.0, settle=0.2, video=False, progress=False,
            joint_state=joint_state,
        )  # fmt: skip
    run = out / "standing-on"
    summary = json.loads((run / "summary.json").read_text())
    for key in ("wall_time_s", "real_time_factor"):
        summary.pop(key, None)
    return {"summary": summary, "log": (run / "log.mcap").read_bytes(), "compiled": compiled}


@pytest.mark.parametrize("joint_state", ["command", "measured", "feedback"])
def test_the_compiled_loop_writes_the_python_loops_file(
    tmp_path: Path, joint_state: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Byte for byte: every message (the 3D ones from the writer thread against the
    Foxglove SDK's), chunk and index; and the same summary."""
    fast = _run(tmp_path / "fast", joint_state, False, monkeypatch)
    slow = _run(tmp_path / "slow", joint_state, True, monkeypatch)
    assert fast["compiled"] == [True] and slow["compiled"] == [False]
    assert fast["summary"] == slow["summary"]
    assert fast["log"] == slow["log"]
    with (tmp_path / "fast" / "standing-on" / "log.mcap").open("rb") as f:
        topics = {ch.topic for _, ch, _ in make_reader(f).iter_messages()}
    assert {"/tf", "/scene", "/joint_state", "/margins"} <= topics


@pytest.fixture
def ctrl() -> wbc.Controller:
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    c = wbc.Controller(model, wbc.ControllerConfig.from_toml(REPO / "models" / "hoap3.toml"))
    c.set_reference_stance()
    q = np.zeros(c.nq)
    c.step(q, np.full(8, 15.0), 0.0)
    return c


def _count(path: Path) -> int:
    with path.open("rb") as f:
        return sum(1 for _ in make_reader(f).iter_messages())


def test_a_queue_of_one_job_loses_nothing(tmp_path: Path, ctrl: wbc.Controller) -> None:
    path = tmp_path / "q.mcap"
    logger = wbc.McapLogger(path, ctrl.joint_names, queue=1)
    for i in range(500):
        logger.log(ctrl, i * 1e-3)
    logger.close()
    assert _count(path) == 6 * 500
    with pytest.raises(ValueError, match="queue"):
        wbc.McapLogger(tmp_path / "z.mcap", ctrl.joint_names, queue=0)


def test_calls_refused_by_the_logger(tmp_path: Path, ctrl: wbc.Controller) -> None:
    logger = wbc.McapLogger(tmp_path / "e.mcap", ctrl.joint_names)
    logger.log(ctrl, 0.0)
    with pytest.raises(ValueError, match="add_3d"):
        logger.log_frames(ctrl, 0.0, np.zeros(ctrl.nq), np.zeros(3), np.eye(3))
    with pytest.raises(ValueError, match="negative or not finite"):
        logger.log(ctrl, float("nan"))
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    with pytest.raises(ValueError, match="NO_SUCH_FRAME"):
        logger.add_3d(model, [("WAIST", "NO_SUCH_FRAME")], ("R_FOOT", "L_FOOT", "WAIST"),
                      (0.1, 0.06), 1, 2)  # fmt: skip
    logger.flush()
    logger.close()
    logger.flush()  # nothing to do after close
    with pytest.raises(ValueError, match="closed"):
        logger.log(ctrl, 0.1)
    assert _count(tmp_path / "e.mcap") == 6


def test_a_write_error_of_the_thread_is_raised_naming_the_file(tmp_path: Path) -> None:
    """The file may not grow past 64 KiB: the writer thread's error comes out of
    a later ``log()`` or ``close()`` as a ``wbc.LogFileError`` (an ``OSError``) naming
    the file, and the process neither panics nor hangs."""
    path = tmp_path / "full.mcap"
    script = textwrap.dedent(
        f"""
        import resource, signal
        import numpy as np
        import wbc, wbc.models
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (65536, 65536))
        model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
        c = wbc.Controller(model, wbc.ControllerConfig.from_toml({str(REPO / "models" / "hoap3.toml")!r}))
        c.set_reference_stance()
        c.step(np.zeros(c.nq), np.full(8, 15.0), 0.0)
        logger = wbc.McapLogger({str(path)!r}, c.joint_names)
        where = "nowhere"
        try:
            for i in range(200000):
                logger.log(c, i * 1e-3)
            where = "close"
            logger.close()
        except OSError as e:
            print("raised", where if where == "close" else "log", e)
        else:
            print("no error")
        try:
            logger.log(c, 1e3)
        except (OSError, ValueError) as e:
            print("again", type(e).__name__)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], check=False, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    first, again = done.stdout.strip().splitlines()
    assert first.startswith("raised log") and str(path) in first, first
    assert again in ("again LogFileError", "again ArgumentError"), again
    assert "panicked" not in done.stderr


def test_mujoco_loop_refuses_what_does_not_fit(ctrl: wbc.Controller) -> None:
    plant = Hoap3Plant(REPO / "models" / "hoap3.urdf", FlatScene())
    plant.set_joint_order(ctrl.joint_names)
    with pytest.raises(ValueError, match="joint_state"):
        plant.compiled_loop(ctrl, "sideways")
    kernel = plant.compiled_loop(ctrl, "command")
    assert kernel.rows().shape == (0, 29) and kernel.samples().shape == (0, 18)
    fall = plant.fall_detector
    good: dict[str, Any] = {
        "data": plant.data,
        "controller": ctrl,
        "qadr": list(range(ctrl.nq)),
        "act": list(range(ctrl.nq)),
        "fsr_adr": list(range(8)),
        "bodies": (1, 1, 1),
        "foot": plant.foot_events.core,
        "fall": fall.core,
        "fall_limits": fall.limits,
        "joint_state": "command",
        "q0": [0.0] * ctrl.nq,
    }
    _wbc.MujocoLoop(**good)
    for key, bad, error in [
        ("qadr", [10**6] * ctrl.nq, IndexError),
        ("act", [0], ValueError),
        ("fsr_adr", [0, 1], ValueError),
        ("bodies", (0, 0, 10**6), IndexError),
    ]:
        with pytest.raises(error):
            _wbc.MujocoLoop(**{**good, key: bad})


def test_mujoco_loop_steps_as_the_plants_methods(ctrl: wbc.Controller) -> None:
    """A few periods through the compiled calls and through the plant's methods:
    the same commands, trace rows, samples and monitor counts."""
    runs = []
    for compiled in (True, False):
        c = wbc.Controller(
            ctrl.model, wbc.ControllerConfig.from_toml(REPO / "models" / "hoap3.toml")
        )
        c.set_reference_stance()
        plant = Hoap3Plant(REPO / "models" / "hoap3.urdf", FlatScene())
        plant.set_joint_order(c.joint_names)
        plant.reset(plant.start_posture())
        kernel = plant.compiled_loop(c, "measured")
        rows, samples = [], []
        for _ in range(200):
            if compiled:
                kernel.control(plant.time)
            else:
                plant.set_command(c.step(plant.q(), plant.fsr_forces(), plant.time))
                row = np.empty((1, 29))
                c.trace_row(row, 0)
                rows.append(row[0])
                samples.append(plant.right_foot_sample())
            plant.step()
            if compiled:
                assert kernel.after_step() is None
            else:
                plant.update_foot_events()
                assert plant.check_fall() is None
        if compiled:
            rows, samples = list(kernel.rows()), list(kernel.samples())
        runs.append((plant.q(), np.array(rows), np.array(samples), plant.foot_events.counts))
    (q1, r1, s1, c1), (q2, r2, s2, c2) = runs
    np.testing.assert_array_equal(q1, q2)
    np.testing.assert_array_equal(r1, r2)
    np.testing.assert_array_equal(s1, s2)
    assert c1 == c2


def test_a_queue_or_start_time_out_of_range_is_a_value_error(tmp_path: Path) -> None:
    """The queue's slots are allocated at creation: a huge one is refused rather
    than a panic of the allocator; a start time past what nanoseconds hold too."""
    names = ["a"]
    for queue in (-1, 2**20 + 1, 2**62):
        with pytest.raises(ValueError, match=f"queue must be 1 to 1048576 steps, got {queue}"):
            wbc.McapLogger(tmp_path / "q.mcap", names, queue=queue)
    wbc.McapLogger(tmp_path / "ok.mcap", names, queue=2**20).close()
    with pytest.raises(ValueError, match="past the year 2554"):
        wbc.McapLogger(tmp_path / "t.mcap", names, start_time=1e30)


def test_add_3d_refuses_unknown_channels_and_bad_soles(
    tmp_path: Path, ctrl: wbc.Controller
) -> None:
    """Refused at ``add_3d``, not at the first frame's write (which lost the frames
    and failed the log at ``close``); a good setup still writes its frames."""
    path = tmp_path / "f.mcap"
    logger = wbc.McapLogger(path, ctrl.joint_names)
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    frames = ("R_FOOT", "L_FOOT", "WAIST")
    with pytest.raises(ValueError, match="channel 7 is not one of this log's"):
        logger.add_3d(model, [], frames, (0.1, 0.06), 7, 8)
    tf = logger.add_channel("/tf", "foxglove.FrameTransforms", "protobuf", b"", "protobuf")
    scene = logger.add_channel("/scene", "foxglove.SceneUpdate", "protobuf", b"", "protobuf")
    for sole in [(float("nan"), 0.06), (0.1, -0.06), (0.0, 0.06)]:
        with pytest.raises(ValueError, match="sole"):
            logger.add_3d(model, [], frames, sole, tf, scene)
    with pytest.raises(ValueError, match="add_3d"):
        logger.log_frames(ctrl, 0.0, np.zeros(ctrl.nq), np.zeros(3), np.eye(3))
    logger.add_3d(model, [("WAIST", "R_FOOT")], frames, (0.1, 0.06), tf, scene)
    logger.log_frames(ctrl, 0.0, np.zeros(ctrl.nq), np.zeros(3), np.eye(3))
    logger.close()
    with path.open("rb") as f:
        topics = [ch.topic for _, ch, _ in make_reader(f).iter_messages()]
    assert topics == ["/tf", "/scene"]


def test_log_frames_of_a_controller_that_never_stepped_is_refused(
    tmp_path: Path, ctrl: wbc.Controller
) -> None:
    """As ``log``: no scene is drawn from a controller without an accepted step."""
    fresh = wbc.Controller(
        ctrl.model, wbc.ControllerConfig.from_toml(REPO / "models" / "hoap3.toml")
    )
    logger = wbc.McapLogger(tmp_path / "n.mcap", ctrl.joint_names)
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    tf = logger.add_channel("/tf", "foxglove.FrameTransforms", "protobuf", b"", "protobuf")
    scene = logger.add_channel("/scene", "foxglove.SceneUpdate", "protobuf", b"", "protobuf")
    logger.add_3d(model, [], ("R_FOOT", "L_FOOT", "WAIST"), (0.1, 0.06), tf, scene)
    with pytest.raises(ValueError, match="has not run an accepted step"):
        logger.log_frames(fresh, 0.0, np.zeros(ctrl.nq), np.zeros(3), np.eye(3))
    logger.close()
    assert _count(tmp_path / "n.mcap") == 0


def test_mujoco_loop_refuses_arrays_of_the_wrong_shape_and_bad_frame_clocks(
    ctrl: wbc.Controller,
) -> None:
    """The poses are indexed on every step: a data whose ``xmat`` or ``subtree_com``
    does not have one row of 9 (3) per body was a panic at ``control``; a frame rate
    of 0, negative or too fine was a clock that never advanced (a hang)."""
    plant = Hoap3Plant(REPO / "models" / "hoap3.urdf", FlatScene())
    plant.set_joint_order(ctrl.joint_names)
    plant.reset(plant.start_posture())
    d = plant.data
    right, left = plant._feet_ids()
    args = (
        ctrl, [int(a) for a in plant._qadr], [int(a) for a in plant._act],
        [int(a) for a in plant._fsr_adr.reshape(-1)], (right, left, plant._waist),
        plant.foot_events.core, plant.fall_detector.core, plant.fall_detector.limits,
        "command", plant.q(),
    )  # fmt: skip
    arrays = {
        k: getattr(d, k)
        for k in ("qpos", "qvel", "sensordata", "ctrl", "xpos", "xmat", "subtree_com")
    }
    nbody = d.xpos.shape[0]
    for key, bad in [
        ("xmat", d.xmat[:, :3].copy()),
        ("subtree_com", d.subtree_com[:1].copy()),
        ("xpos", np.zeros((nbody, 2))),
    ]:
        fake = SimpleNamespace(**{**arrays, key: bad})
        with pytest.raises(ValueError, match=f"data.{key} has shape"):
            _wbc.MujocoLoop(fake, *args)
    for rate, nxt in [
        (0.0, 0.0),
        (-10.0, 0.0),
        (float("nan"), 0.0),
        (1e12, 0.0),
        (10.0, float("inf")),
    ]:
        with pytest.raises(ValueError, match="a frame clock needs a rate"):
            wbc.FrameClock(rate, nxt)
    with pytest.raises(ValueError, match="tuple of length 2"):
        _wbc.MujocoLoop(d, *args, frames=(1e9, 0.0, 1))
    with pytest.raises(IndexError, match="body index"):
        _wbc.MujocoLoop(d, *args, frames=(wbc.FrameClock(10.0), nbody))
    _wbc.MujocoLoop(d, *args, frames=(wbc.FrameClock(1e9), 1))


def test_frame_clock_is_due_at_k_over_rate_and_always_advances() -> None:
    """Due at 0, 0.1, 0.2... for 10 per second on 1 ms steps, whatever the float
    sums; a late call or a period below the time's precision does not hang it."""
    clock = wbc.FrameClock(10.0)
    due = [k for k in range(2001) if clock.due(k * 0.001)]
    assert due == list(range(0, 2001, 100))
    assert clock.next == pytest.approx(2.1)
    late = wbc.FrameClock(30.0)
    assert late.due(1e12) and 1e12 < late.next <= 1e12 + 1.0 / 30.0 + 1e-3
    assert not late.due(1e12)
    fine = wbc.FrameClock(1e9, next=1e9)
    assert fine.due(1e9) and fine.next >= 1e9
    assert fine.due(2e9) and fine.next >= 2e9
    with pytest.raises(ValueError, match="t must be finite"):
        clock.due(float("nan"))


def test_mujoco_loop_refuses_a_read_only_ctrl_before_the_controller_steps(
    ctrl: wbc.Controller,
) -> None:
    """The command could not be written, so the step is not taken: the controller
    keeps no accepted step and runs on once ``ctrl`` is writeable again."""
    plant = Hoap3Plant(REPO / "models" / "hoap3.urdf", FlatScene())
    plant.set_joint_order(ctrl.joint_names)
    plant.reset(plant.start_posture())
    d = plant.data
    names = ("qpos", "qvel", "sensordata", "xpos", "xmat", "subtree_com", "contact")
    data = SimpleNamespace(**{k: getattr(d, k) for k in names}, ctrl=np.zeros_like(d.ctrl))
    fresh = wbc.Controller(
        ctrl.model, wbc.ControllerConfig.from_toml(REPO / "models" / "hoap3.toml")
    )
    fresh.set_reference_stance()
    right, left = plant._feet_ids()
    kernel = _wbc.MujocoLoop(
        data, fresh, [int(a) for a in plant._qadr], [int(a) for a in plant._act],
        [int(a) for a in plant._fsr_adr.reshape(-1)], (right, left, plant._waist),
        plant.foot_events.core, plant.fall_detector.core, plant.fall_detector.limits,
        "measured", plant.q(),
    )  # fmt: skip
    data.ctrl.flags.writeable = False
    with pytest.raises(TypeError, match="not writeable"):
        kernel.control(0.0)
    assert fresh.accepted_telemetry() is None
    assert kernel.rows().shape == (0, 29)
    data.ctrl.flags.writeable = True
    kernel.control(0.0)
    assert fresh.accepted_telemetry() is not None
    assert kernel.rows().shape == (1, 29)
    assert np.any(data.ctrl != 0.0)


@pytest.mark.parametrize(
    ("names", "message"),
    [
        (
            [f"bogus{i}" for i in range(26)],
            (
                "joint_names[0] is 'bogus0', the controller's joint 0 is 'WAIST_CHEST_joint' "
                "(the controller has no joint of that name)"
            ),
        ),
        (
            "reversed",
            (
                "joint_names[0] is 'L_AFE_L_AAA_joint', the controller's joint 0 is "
                "'WAIST_CHEST_joint' (it is the controller's joint 25: the log's joints must "
                "be in the controller's order)"
            ),
        ),
    ],
    ids=["unknown", "reversed"],
)
def test_a_log_of_other_joints_is_refused_naming_the_first(
    tmp_path: Path, ctrl: wbc.Controller, names: Any, message: str
) -> None:
    joints = list(reversed(ctrl.joint_names)) if names == "reversed" else names
    assert (
        ctrl.joint_names[-1] == "L_AFE_L_AAA_joint" and ctrl.joint_names[0] == "WAIST_CHEST_joint"
    )
    logger = wbc.McapLogger(tmp_path / "j.mcap", joints)
    with pytest.raises(wbc.ArgumentError) as caught:
        logger.log(ctrl, 0.0)
    assert str(caught.value) == message
    with pytest.raises(wbc.ArgumentError) as caught:
        logger.log_frames(ctrl, 0.0, np.zeros(ctrl.nq), np.zeros(3), np.eye(3))
    assert str(caught.value) == message
    logger.close()
    assert _count(tmp_path / "j.mcap") == 0
