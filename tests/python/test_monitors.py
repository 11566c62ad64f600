"""The compiled monitors (wbc.FootEdgeCore, wbc.FallCore) against their Python reference.

The reference functions below are the monitors' Python form, kept here as the
specification: the same decisions and counts on synthetic inputs with NaN, inf
and negative readings, no contacts, and on the states of a simulated walk.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from wbc._wbc import FallCore, FootEdgeCore
from wbc.foot_events import DEBOUNCE, EDGE_TOLERANCE
from wbc.scenes import FlatScene

ROOT = Path(__file__).resolve().parents[2]


def ref_on_edge(
    forces: list[list[float]],
    pads: list[list[tuple[float, float] | None]],
    bounds: list[tuple[list[float], list[float]]],
    min_load: float,
) -> list[bool]:
    """The Python edge test: centre of pressure within the tolerance of the pads' edge."""
    out = [False, False]
    inf = math.inf
    for row, load in enumerate(forces):
        positive = total = mx = my = 0.0
        for f, pad in zip(load, pads[row]):
            if f > 0.0:
                positive += f
                if f != inf and pad is not None:
                    total += f
                    mx += pad[0] * f
                    my += pad[1] * f
        if not positive >= min_load or not (0.0 < total < inf):
            continue
        px, py = mx / total, my / total
        (lo_x, lo_y), (hi_x, hi_y) = bounds[row]
        edge = max(0.0, min(px - lo_x, hi_x - px, py - lo_y, hi_y - py))
        out[row] = edge <= EDGE_TOLERANCE
    return out


def ref_plates(
    contacts: list[tuple[int, int, float]], robot: list[bool], plates: list[int]
) -> list[bool]:
    """The Python plate test: a plate geom touching a world geom."""
    out = [False, False]
    for g1, g2, dist in contacts:
        if dist > 0.0:
            continue
        for row, gid in enumerate(plates):
            if (g1 == gid and not robot[g2]) or (g2 == gid and not robot[g1]):
                out[row] = True
    return out


class RefAccount:
    """The Python accounting of onsets (debounced) and durations."""

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.plate_on = [False, False]
        self.edge_on = [False, False]
        self.since = [[math.inf, math.inf], [math.inf, math.inf]]
        self.plate_contacts = [0, 0]
        self.edge_rotations = [0, 0]
        self.plate_time = [0.0, 0.0]
        self.edge_time = [0.0, 0.0]

    def account(self, plates: list[bool], edges: list[bool]) -> None:
        """One step."""
        for row in (0, 1):
            since = self.since[row]
            if plates[row]:
                self.plate_time[row] += self.dt
                if not self.plate_on[row] and since[0] >= DEBOUNCE:
                    self.plate_contacts[row] += 1
                since[0] = 0.0
            else:
                since[0] += self.dt
            if edges[row]:
                self.edge_time[row] += self.dt
                if not self.edge_on[row] and since[1] >= DEBOUNCE:
                    self.edge_rotations[row] += 1
                since[1] = 0.0
            else:
                since[1] += self.dt
        self.plate_on = list(plates)
        self.edge_on = list(edges)

    def counts(self) -> tuple[list[int], list[int], list[float], list[float]]:
        """The counts as the core gives them."""
        return self.plate_contacts, self.edge_rotations, self.plate_time, self.edge_time


def ref_fall(
    qpos: np.ndarray,
    qvel: np.ndarray,
    z: float,
    zz: float,
    contacts: list[tuple[int, int, float]],
    robot: list[bool],
    allowed: list[bool],
    ground: float,
    min_height: float,
    max_tilt: float,
) -> tuple[int, float, int, int] | None:
    """The Python fall test, with the core's result codes."""
    with np.errstate(over="ignore", invalid="ignore"):
        finite = math.isfinite(qpos.dot(qpos) + qvel.dot(qvel)) or math.isfinite(
            float(qpos.sum()) + float(qvel.sum())
        )
    if not finite:
        return (0, math.nan, -1, -1)
    height = z - ground
    if height < min_height:
        return (1, height, -1, -1)
    tilt = math.acos(min(1.0, max(-1.0, zz)))
    if tilt > max_tilt:
        return (2, tilt, -1, -1)
    for g1, g2, dist in contacts:
        if allowed[g1] or allowed[g2] or dist > 0.0:
            continue
        if robot[g1] != robot[g2]:
            return (3, math.nan, g1, g2) if robot[g1] else (3, math.nan, g2, g1)
    return None


PADS = np.array(
    [
        [[0.05, 0.03], [0.05, -0.03], [-0.04, 0.03], [-0.04, -0.03]],
        [[0.05, 0.03], [0.05, -0.03], [-0.04, 0.03], [-0.04, -0.03]],
    ]
)
SPECIALS = np.array([0.0, -0.0, -1.0, np.nan, np.inf, -np.inf, 1e-300, 1e300, 5e-324])


def make_core(
    pads: np.ndarray, robot: list[bool], plates: list[int], dt: float = 0.001
) -> tuple[FootEdgeCore, list, list]:
    """A core as the monitor builds it, with its pads and bounds in Python form."""
    bounds = list(zip(pads.min(axis=1).tolist(), pads.max(axis=1).tolist()))
    pad_list = [
        [(x, y) if math.isfinite(x) and math.isfinite(y) else None for x, y in foot]
        for foot in pads.tolist()
    ]
    core = FootEdgeCore(
        robot,
        plates,
        pad_list,
        [(*lo, *hi) for lo, hi in bounds],
        dt,
        10.0,
        EDGE_TOLERANCE,
        DEBOUNCE,
    )
    return core, pad_list, bounds


def random_contacts(rng: np.random.Generator, ngeom: int) -> tuple[np.ndarray, np.ndarray]:
    """Up to 6 contacts between random geoms, some apart, one at distance 0 sometimes."""
    n = int(rng.integers(0, 7))
    geom = rng.integers(0, ngeom, (n, 2)).astype(np.int32)
    dist = rng.choice([-0.001, 0.0, 0.002, -0.0], n).astype(float)
    return geom, dist


def test_the_edge_test_and_the_counts_are_the_python_ones() -> None:
    rng = np.random.default_rng(11)
    ngeom = 12
    robot = [g >= 4 for g in range(ngeom)]
    plates = [6, 9]
    pads = PADS.copy()
    pads[1, 2, 0] = np.nan  # a pad with no position: load only
    core, pad_list, bounds = make_core(pads, robot, plates)
    ref = RefAccount(0.001)
    for k in range(20000):
        forces = rng.uniform(-5.0, 40.0, (2, 4))
        if k % 3 == 0:
            forces[rng.integers(2), rng.integers(4)] = rng.choice(SPECIALS)
        if k % 5 == 0:
            forces[k % 2, rng.choice(4, 2, replace=False)] = 0.0
        if k % 7 == 0:  # the centre of pressure on or near the edge
            forces[k % 2, 2:] = 0.0
            forces[k % 2, :2] = [20.0, 20.0 * rng.uniform(0.9, 1.1)]
        geom, dist = random_contacts(rng, ngeom)
        contacts = [(int(a), int(b), float(d)) for (a, b), d in zip(geom, dist)]
        edges = ref_on_edge(forces.tolist(), pad_list, bounds, 10.0)
        plate = ref_plates(contacts, robot, plates)
        assert list(core.on_edge(forces)) == edges, forces
        assert list(core.plates_touching(geom, dist)) == plate, contacts
        # Long runs of each state, so that the debounce matters.
        for _ in range(int(rng.integers(1, 150)) if k % 11 == 0 else 1):
            core.update(geom, dist, forces)
            ref.account(plate, edges)
    got = core.counts()
    assert [list(x) for x in got] == [list(x) for x in ref.counts()]
    assert sum(got[0]) > 0 and sum(got[1]) > 0
    core.reset()
    assert [list(x) for x in core.counts()] == [[0, 0], [0, 0], [0.0, 0.0], [0.0, 0.0]]


def test_the_fall_test_is_the_python_one() -> None:
    rng = np.random.default_rng(5)
    ngeom, nbody = 10, 4
    robot = [g >= 3 for g in range(ngeom)]
    allowed = [g in (4, 5) for g in range(ngeom)]
    core = FallCore(2, robot, allowed)
    for k in range(5000):
        qpos, qvel = rng.normal(size=9), rng.normal(size=8)
        if k % 13 == 0:
            (qpos if k % 2 else qvel)[rng.integers(8)] = rng.choice(SPECIALS)
        if k % 17 == 0:
            qpos[0] = 1e200  # squares overflow, the sum does not
        xpos = rng.normal(0.3, 0.1, (nbody, 3))
        xmat = rng.uniform(-1.2, 1.2, (nbody, 9))
        if k % 19 == 0:
            xmat[2, 8] = rng.choice(SPECIALS)
        geom, dist = random_contacts(rng, ngeom)
        contacts = [(int(a), int(b), float(d)) for (a, b), d in zip(geom, dist)]
        args = (0.01, 0.15, 0.9)
        want = ref_fall(qpos, qvel, xpos[2, 2], xmat[2, 8], contacts, robot, allowed, *args)
        got = core.check(qpos, qvel, xpos, xmat, geom, dist, *args)
        if want is None:
            assert got is None
        else:
            assert got is not None
            assert got[0] == want[0] and got[2:] == want[2:]
            assert got[1] == want[1] or (math.isnan(got[1]) and math.isnan(want[1]))
        fc = core.forbidden_contact(geom, dist)
        full = ref_fall(np.zeros(1), np.zeros(1), 1.0, 1.0, contacts, robot, allowed, 0, 0, 1)
        assert fc == (None if full is None else full[2:])


def test_bad_arrays_raise_python_exceptions() -> None:
    robot = [False, True, True]
    core, _, _ = make_core(PADS, robot, [1, 2])
    fall = FallCore(1, robot, [False, True, False])
    geom, dist = np.zeros((0, 2), np.int32), np.zeros(0)
    good = np.full((2, 4), 10.0)
    assert list(core.plates_touching(geom, dist)) == [False, False]
    core.update(geom, dist, good)
    with pytest.raises(TypeError):
        core.update(geom.astype(np.int64), dist, good)
    with pytest.raises(TypeError):
        core.on_edge(good.astype(np.float32))
    with pytest.raises(TypeError):
        core.on_edge(good.ravel())
    with pytest.raises(ValueError, match="forces of shape"):
        core.on_edge(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="contact geom"):
        core.plates_touching(np.zeros((2, 2), np.int32), np.zeros(1))
    with pytest.raises(ValueError, match="contact geom"):
        core.plates_touching(np.zeros((1, 3), np.int32), np.zeros(1))
    with pytest.raises(IndexError, match="geom id"):
        core.plates_touching(np.array([[0, 3]], np.int32), np.zeros(1))
    with pytest.raises(IndexError, match="geom id"):
        fall.forbidden_contact(np.array([[-1, 0]], np.int32), np.zeros(1))
    q = np.zeros(3)
    with pytest.raises(IndexError, match="body 1"):
        fall.check(q, q, np.zeros((1, 3)), np.zeros((4, 9)), geom, dist, 0.0, 0.1, 1.0)
    with pytest.raises(IndexError, match="body 1"):
        fall.check(q, q, np.zeros((4, 3)), np.zeros((4, 8)), geom, dist, 0.0, 0.1, 1.0)
    with pytest.raises(TypeError):
        fall.check([0.0], q, np.zeros((4, 3)), np.zeros((4, 9)), geom, dist, 0.0, 0.1, 1.0)
    with pytest.raises(ValueError):
        FallCore(0, robot, [False])
    with pytest.raises(IndexError):
        FootEdgeCore(robot, [7], [[None] * 4] * 2, [(0.0,) * 4] * 2, 0.001, 1, 0.002, 0.1)
    with pytest.raises(ValueError):
        FootEdgeCore(robot, [0], [[None] * 4] * 3, [(0.0,) * 4] * 2, 0.001, 1, 0.002, 0.1)
    # A strided view (as MuJoCo's contact fields are) is read as it is.
    wide = np.zeros((3, 4), np.int32)
    wide[0, 0], wide[0, 2] = 1, 0
    assert list(core.plates_touching(wide[:1, ::2], np.zeros(1))) == [True, False]


def test_the_plant_monitors_match_the_reference_along_a_walk() -> None:
    from wbc.hoap3 import STANDING_POSTURE
    from wbc.plant import Hoap3Plant

    plant = Hoap3Plant(ROOT / "models" / "hoap3.urdf", FlatScene())
    names = plant.joint_names
    q0 = np.array([STANDING_POSTURE[n] for n in names])
    plant.reset(q0)
    m, d = plant.model, plant.data
    mon, det = plant.foot_events, plant.fall_detector
    robot = [det.is_robot_geom(g) for g in range(m.ngeom)]
    allowed = list(det._allowed)
    ref = RefAccount(plant.dt)
    rng = np.random.default_rng(3)
    fell = False
    for k in range(3000):
        # A swaying, then toppling, robot: plates, edges and finally a fall.
        plant.set_command(q0 + 0.25 * math.sin(k * 0.01) * rng.normal(size=q0.size) * (k > 500))
        plant.step()
        forces = plant.fsr_forces()
        contacts = [
            (int(a), int(b), float(x))
            for (a, b), x in zip(d.contact.geom.tolist(), d.contact.dist.tolist())
        ]
        edges = ref_on_edge(forces.tolist(), mon._pads, mon._bounds, mon._min_load)
        plates = ref_plates(contacts, robot, mon._plates)
        assert mon.plates_touching(d) == plates
        assert mon.on_edge(forces) == edges
        mon.update(d, forces)
        ref.account(plates, edges)
        want = ref_fall(
            d.qpos,
            d.qvel,
            float(d.xpos[det._waist, 2]),
            float(d.xmat[det._waist, 8]),
            contacts,
            robot,
            allowed,
            det.ground_height,
            det.min_waist_height,
            det.max_trunk_tilt,
        )
        event = det.check(d)
        assert (event is None) == (want is None)
        if event is not None:
            fell = True
            break
    c = mon.counts
    assert (c.plate_contacts, c.edge_rotations, c.plate_time, c.edge_time) == ref.counts()
    assert fell or sum(c.edge_rotations) > 0
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, plant.root_body) == det._waist
