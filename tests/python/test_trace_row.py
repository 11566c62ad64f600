"""The trace's fast path: ``Controller.trace_row`` and ``accepted_telemetry``, the
trace filled from rows, and the closed loop's end state without a dict a step."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import wbc
from conftest import HOAP3_REST, REPO
from wbc.sim.closed_loop import LoopParts, LoopState, StepInfo, closed_loop
from wbc.sim.trace import Trace

HOAP3_TOML = REPO / "models" / "hoap3.toml"
FORCES = np.array([15.0] * 4 + [6.6] * 4)
DT = 0.001


@pytest.fixture
def ctrl(hoap3: wbc.Model) -> wbc.Controller:
    c = wbc.Controller(hoap3, wbc.ControllerConfig.from_toml(HOAP3_TOML))
    c.set_reference_stance()
    return c


def rest(ctrl: wbc.Controller) -> np.ndarray:
    return np.array([HOAP3_REST.get(n, 0.0) for n in ctrl.joint_names])


def row_fields(row: np.ndarray) -> dict[str, np.ndarray]:
    """A row split by :attr:`Trace.ROW`."""
    out, col = {}, 0
    for name, shape in Trace.ROW:
        size = int(np.prod(shape, dtype=int))
        out[name] = row[col : col + size].reshape(shape)
        col += size
    assert col == Trace.ROW_LEN
    return out


def assert_same_telemetry(a: Any, b: Any) -> None:
    """Two telemetry dicts of equal keys and values (lists of arrays entry by entry)."""
    assert a.keys() == b.keys()
    for key, value in b.items():
        if isinstance(value, list) and value and isinstance(value[0], np.ndarray):
            assert len(a[key]) == len(value), key
            for x, y in zip(a[key], value):
                np.testing.assert_array_equal(x, y, err_msg=key)
        else:
            assert type(a[key]) is type(value), key
            np.testing.assert_array_equal(a[key], value, err_msg=key)


def test_trace_row_is_the_telemetry(ctrl: wbc.Controller) -> None:
    q = rest(ctrl)
    out = np.full((3, Trace.ROW_LEN), -1.0)
    for k in range(40):
        q = ctrl.step(q, FORCES, k * DT)
    ctrl.trace_row(out, 1)
    tel = ctrl.telemetry()
    for name, value in row_fields(out[1]).items():
        np.testing.assert_array_equal(value, np.asarray(tel[name], dtype=float), err_msg=name)
    # The other rows are left alone.
    np.testing.assert_array_equal(out[[0, 2]], -1.0)


def test_accepted_telemetry(ctrl: wbc.Controller) -> None:
    assert ctrl.accepted_telemetry() is None
    q = rest(ctrl)
    for k in range(5):
        q = ctrl.step(q, FORCES, k * DT)
    tel = ctrl.telemetry()
    assert_same_telemetry(ctrl.accepted_telemetry(), tel)
    bad = q.copy()
    bad[2] = np.nan
    with pytest.raises(wbc.StepError):
        ctrl.step(bad, FORCES, 5 * DT)
    assert_same_telemetry(ctrl.accepted_telemetry(), tel)


@pytest.mark.parametrize(
    ("out", "row", "error", "match"),
    [
        ([[0.0] * 29], 0, TypeError, "numpy.ndarray of float64, got list"),
        (np.zeros((2, 29), dtype=np.float32), 0, TypeError, "dtype float64, got float32"),
        (np.zeros((2, 29), dtype=np.int64), 0, TypeError, "dtype float64"),
        (np.zeros(29), 0, ValueError, r"shape \(n, 29\), got \(29,\)"),
        (np.zeros((2, 28)), 0, ValueError, r"shape \(n, 29\), got \(2, 28\)"),
        (np.zeros((2, 29, 1)), 0, ValueError, r"shape \(n, 29\)"),
        (np.zeros((2, 29), order="F"), 0, ValueError, "C-contiguous"),
        (np.zeros((4, 58))[:, ::2], 0, ValueError, "C-contiguous"),
        (np.zeros((2, 29)), 2, IndexError, "row 2 is out of range for out of 2 rows"),
        (np.zeros((0, 29)), 0, IndexError, "out of range"),
        (np.zeros((2, 29)), -1, OverflowError, "negative"),
    ],
)
def test_trace_row_refuses(
    ctrl: wbc.Controller, out: Any, row: int, error: type[Exception], match: str
) -> None:
    ctrl.step(rest(ctrl), FORCES, 0.0)
    with pytest.raises(error, match=match):
        ctrl.trace_row(out, row)


def test_trace_row_refuses_read_only(ctrl: wbc.Controller) -> None:
    out = np.zeros((2, Trace.ROW_LEN))
    out.flags.writeable = False
    with pytest.raises(ValueError, match="writable"):
        ctrl.trace_row(out, 0)
    with pytest.raises(TypeError):
        ctrl.trace_row(out, "0")  # type: ignore[arg-type]


class KinematicPlant:
    """A plant whose joints follow the command, on fixed forces; the forces turn
    NaN at step ``bad`` (a refused step)."""

    dt = DT

    def __init__(self, q: np.ndarray, bad: int | None = None) -> None:
        self._q = q.copy()
        self._k = 0
        self._bad = bad
        self.joint_names: list[str] = []

    @property
    def time(self) -> float:
        return self._k * DT

    def q(self) -> np.ndarray:
        return self._q.copy()

    def fsr_forces(self) -> np.ndarray:
        f = FORCES.copy()
        if self._k == self._bad:
            f[0] = np.nan
        return f

    def set_command(self, q_cmd: np.ndarray) -> None:
        self._q = np.array(q_cmd)

    def step(self) -> None:
        self._k += 1

    def check_fall(self) -> None:
        return None

    def right_foot_view(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array([self._k, 0.0, 1.0]), np.array([0.0, self._k, 2.0])


def run_loop(
    hoap3: wbc.Model, bad: int | None, hook: bool
) -> tuple[LoopState, dict[str, np.ndarray]]:
    ctrl = wbc.Controller(hoap3, wbc.ControllerConfig.from_toml(HOAP3_TOML))
    ctrl.set_reference_stance()
    plant = KinematicPlant(rest(ctrl), bad)
    trace = Trace()
    seen: list[StepInfo] = []
    parts = LoopParts(
        start=lambda c: None,
        refused=wbc.StepError,
        trace=trace,
        hook=seen.append if hook else None,
    )
    state = closed_loop(plant, ctrl, parts, 60, 10, LoopState())  # type: ignore[arg-type]
    if hook:
        assert len(seen) == state.steps
    return state, trace.arrays()


@pytest.mark.parametrize("bad", [None, 30])
def test_loop_end_state_and_trace_as_with_a_dict_a_step(hoap3: wbc.Model, bad: int | None) -> None:
    """Without a hook the loop fills the trace from rows and takes the telemetry
    once at the end; with one, a dict a step: the same trace and end state."""
    fast, fast_arrays = run_loop(hoap3, bad, hook=False)
    slow, slow_arrays = run_loop(hoap3, bad, hook=True)
    assert fast.steps == slow.steps == (60 if bad is None else bad)
    assert (fast.error is None) == (bad is None) and fast.error == slow.error
    assert fast.telemetry
    assert_same_telemetry(fast.telemetry, slow.telemetry)
    assert list(fast_arrays) == list(slow_arrays) == list(Trace.KEYS)
    for key, value in slow_arrays.items():
        assert fast_arrays[key].shape == value.shape and fast_arrays[key].dtype == value.dtype
        np.testing.assert_array_equal(fast_arrays[key], value, err_msg=key)


def test_loop_refusing_its_first_step_keeps_no_telemetry(hoap3: wbc.Model) -> None:
    state, arrays = run_loop(hoap3, 0, hook=False)
    assert state.steps == 0 and state.error is not None
    assert dict(state.telemetry) == {}
    assert all(len(v) == 0 for v in arrays.values())


def test_trace_rows_over_chunks(ctrl: wbc.Controller, monkeypatch: pytest.MonkeyPatch) -> None:
    """Rows across several chunks, against append of the dicts."""
    monkeypatch.setattr(Trace, "CHUNK", 7)
    plant = KinematicPlant(rest(ctrl))
    rows, dicts = Trace(), Trace()
    q = rest(ctrl)
    for k in range(23):
        q = ctrl.step(q, FORCES, k * DT)
        rows.append_from(ctrl, plant)  # type: ignore[arg-type]
        dicts.append(ctrl.telemetry(), plant)  # type: ignore[arg-type]
        plant.step()
        assert len(rows) == len(dicts) == k + 1
    a, b = rows.arrays(), dicts.arrays()
    for key in Trace.KEYS:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    with pytest.raises(ValueError, match="append_from"):
        rows.append(ctrl.telemetry(), plant)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="filled by append"):
        dicts.append_from(ctrl, plant)  # type: ignore[arg-type]
