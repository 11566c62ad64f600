"""Tests of the MuJoCo plant (wbc.plant, wbc.scenes, wbc.fall)."""

from __future__ import annotations

import importlib
import importlib.util
import math
import os
import sys
import types
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering without a display

import mujoco
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "models" / "hoap3.urdf"

# The plant is pure Python; it does not need the compiled core. When the
# bindings are not built, load the package's simulation modules on their own,
# under a private package name (``wbc`` itself is left alone).
try:
    import wbc.plant  # noqa: F401

    _SIM = "wbc"
except ImportError:
    _SIM = "_wbc_sim_only"
    _pkg = types.ModuleType(_SIM)
    _pkg.__path__ = [str(ROOT / "python" / "wbc")]
    sys.modules[_SIM] = _pkg

_fall = importlib.import_module(f"{_SIM}.fall")
_plant = importlib.import_module(f"{_SIM}.plant")
_scenes = importlib.import_module(f"{_SIM}.scenes")
FallEvent = _fall.FallEvent
_robot = importlib.import_module(f"{_SIM}.robot")
HOAP3 = _robot.load("hoap3")
FSR_POSITIONS = HOAP3.feet.fsr
REST_POSTURE = dict(HOAP3.rest)
Hoap3Plant = _plant.Hoap3Plant
fsr_zmp = _plant.fsr_zmp
render_video = importlib.import_module(f"{_SIM}.video").render_video
PayloadScene = _scenes.PayloadScene
Scene = _scenes.Scene
SlopeScene = _scenes.SlopeScene
TiltingBoardScene = _scenes.TiltingBoardScene
add_floor = _scenes.add_floor
add_world_geom = _scenes.add_world_geom

WEIGHT = 8.8024 * 9.81


@pytest.fixture(scope="module")
def plant() -> Hoap3Plant:
    return Hoap3Plant(URDF)


def settle(plant: Hoap3Plant, seconds: float) -> FallEvent | None:
    for _ in range(round(seconds / 0.001)):
        plant.step()
        fall = plant.check_fall()
        if fall is not None:
            return fall
    return None


def test_model_matches_urdf(plant: Hoap3Plant) -> None:
    assert len(plant.joint_names) == 26
    assert set(plant.joint_names) == set(REST_POSTURE)
    assert plant.model.opt.timestep == pytest.approx(0.001)
    assert plant.total_mass() == pytest.approx(8.8024, abs=1e-9)
    # Token masses keep the whole-body CoM of the URDF (at q = 0 and elsewhere).
    plant.reset(np.zeros(26))
    np.testing.assert_allclose(plant.frame_pose("WAIST")[0], [0.0, 0.0, 0.305], atol=1e-12)
    np.testing.assert_allclose(plant.com(), [-0.0218, 0.0003, 0.305 + 0.0124], atol=1e-4)
    np.testing.assert_allclose(plant.frame_pose("R_FOOT")[0], [-0.021, -0.044, 0.0], atol=1e-12)
    plant.reset()
    np.testing.assert_allclose(plant.q(), plant.rest_posture(), atol=1e-12)
    # At the rest posture the soles tilt by about 1 degree: the lowest sphere
    # touches the ground, the sole centres are at z = 0.3011 below the waist.
    waist_z = plant.frame_pose("WAIST")[0][2]
    for foot, side in (("R_FOOT", -1.0), ("L_FOOT", 1.0)):
        p = plant.frame_pose(foot)[0]
        np.testing.assert_allclose(
            p - [0, 0, waist_z], [-0.0251, side * 0.0634, -0.3011], atol=1e-4
        )


def test_an_unknown_body_is_answered_with_the_closest_names(plant: Hoap3Plant) -> None:
    with pytest.raises(ValueError, match=r"no body named 'WAIS'; did you mean 'WAIST'"):
        plant.frame_pose("WAIS")
    with pytest.raises(ValueError, match=r"^no body named 'nothing like it'$"):
        plant.frame_pose("nothing like it")


def test_joint_order_mapping() -> None:
    names = sorted(REST_POSTURE)[::-1]
    p = Hoap3Plant(URDF, joint_names=names)
    assert p.joint_names == names
    np.testing.assert_allclose(p.q(), [REST_POSTURE[n] for n in names], atol=1e-12)
    cmd = p.command()
    knee = names.index("R_LFE_R_KN_joint")
    cmd[knee] = 0.5
    p.set_command(cmd)
    assert p.data.ctrl[p.model.actuator("R_LFE_R_KN_joint").id] == pytest.approx(0.5)
    with pytest.raises(ValueError):
        p.set_joint_order(["no_such_joint"])
    with pytest.raises(ValueError):
        p.set_command(np.zeros(3))
    # A subset: the other joints keep their command.
    p.set_joint_order(["WAIST_CHEST_joint"])
    p.set_command(np.array([0.2]))
    assert p.q().shape == (1,)
    assert p.data.ctrl[p.model.actuator("WAIST_CHEST_joint").id] == pytest.approx(0.2)
    assert p.data.ctrl[p.model.actuator("R_LFE_R_KN_joint").id] == pytest.approx(0.5)


def test_stands_open_loop_at_rest_posture(plant: Hoap3Plant) -> None:
    plant.reset()
    assert settle(plant, 2.0) is None
    forces = plant.fsr_forces()
    assert forces.shape == (2, 4)
    assert np.all(forces > 1.0), forces  # all 8 FSRs are loaded
    assert forces.sum() == pytest.approx(WEIGHT, rel=0.03)
    assert forces[0].sum() == pytest.approx(forces[1].sum(), rel=0.05)
    assert plant.waist_height() > 0.29
    assert plant.trunk_tilt() < math.radians(2.0)
    # Only the 8 sole spheres touch the floor.
    d = plant.data
    touching = set()
    for i in range(d.ncon):
        for g in d.contact.geom[i]:
            if plant.fall_detector.is_robot_geom(int(g)):
                touching.add(mujoco.mj_id2name(plant.model, mujoco.mjtObj.mjOBJ_GEOM, int(g)))
    assert touching == {f"{s}_fsr{c}" for s in "LR" for c in range(4)}


def test_fsr_channel_layout(plant: Hoap3Plant) -> None:
    # Lean forward with a steady push: the front channels (0, 1) take more load;
    # push to the left: the left foot takes more load than the right one...
    plant.reset()
    settle(plant, 0.5)
    plant.apply_external_force("WAIST", (4.0, 0.0, 0.0))
    settle(plant, 1.0)
    f = plant.fsr_forces()
    plant.clear_external_forces()
    assert np.all(f[:, :2].sum(axis=1) > f[:, 2:].sum(axis=1))
    plant.reset()
    settle(plant, 0.5)
    plant.apply_external_force("WAIST", (0.0, 4.0, 0.0))
    settle(plant, 1.0)
    f = plant.fsr_forces()
    plant.clear_external_forces()
    assert f[0].sum() > f[1].sum()
    # ... and, on the left foot, its left channels (1, 3) more than its right ones.
    assert f[0, [1, 3]].sum() > f[0, [0, 2]].sum()


@pytest.mark.parametrize("push", [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0), (-2.0, 2.0, 0.0)])
def test_fsr_zmp_matches_contact_cop(plant: Hoap3Plant, push: tuple[float, float, float]) -> None:
    plant.reset()
    plant.apply_external_force("WAIST", push)
    assert settle(plant, 1.5) is None
    forces = plant.fsr_forces()
    for row, foot in enumerate(("left", "right")):
        zmp = fsr_zmp(forces[row], FSR_POSITIONS[row])
        cop = plant.cop_from_contacts(foot)
        assert zmp is not None and cop is not None
        np.testing.assert_allclose(zmp, cop, atol=1e-3)
        np.testing.assert_allclose(plant.fsr_zmp(foot), zmp, atol=1e-12)
    plant.clear_external_forces()


def test_large_push_is_a_fall(plant: Hoap3Plant) -> None:
    plant.reset()
    assert settle(plant, 0.2) is None
    plant.apply_external_force("WAIST", (60.0, 0.0, 0.0))
    for _ in range(100):
        plant.step()
    plant.clear_external_forces()
    fall = settle(plant, 3.0)
    assert fall is not None
    assert isinstance(fall, FallEvent)
    assert 0.2 < fall.time < 3.4
    assert fall.cause
    assert plant.check_fall() == fall  # latched


def test_small_push_is_not_a_fall(plant: Hoap3Plant) -> None:
    plant.reset()
    plant.apply_external_force("WAIST", (5.0, 0.0, 0.0))
    for _ in range(100):
        plant.step()
    plant.clear_external_forces()
    assert settle(plant, 2.0) is None


@dataclass
class KneeObstacle(Scene):
    """Floor and a post that touches the right shank at the start."""

    name: str = "knee_obstacle"

    def build(self, spec: mujoco.MjSpec) -> None:
        add_floor(spec)
        add_world_geom(
            spec.worldbody,
            name="post",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=(0.01, 0.01, 0.05),
            pos=(0.0, -0.06, 0.10),
        )


def test_non_sole_contact_is_a_fall() -> None:
    p = Hoap3Plant(URDF, scene=KneeObstacle())
    fall = p.check_fall()
    assert fall is not None
    assert "post" in fall.cause
    assert fall.time == 0.0


def test_sole_plate_on_floor_is_an_event_and_sinking_to_the_knees_a_fall(plant: Hoap3Plant) -> None:
    # Sink the robot by 4 mm: the sole plates (2 mm above the spheres' lowest
    # points) now touch the floor: a foot-edge event, not a fall.
    plant.reset(np.zeros(26))
    plant.data.qpos[2] -= 0.004
    plant.forward()
    assert plant.check_fall() is None
    assert plant.foot_events.plates_touching(plant.data) == [True, True]
    # Sunk to the knees: the waist is low and the shins touch the floor.
    plant.reset(np.zeros(26))
    plant.data.qpos[2] -= 0.15
    plant.forward()
    fall = plant.check_fall()
    assert fall is not None


def test_low_waist_and_tilt_are_falls(plant: Hoap3Plant) -> None:
    plant.reset()
    plant.data.qpos[2] = 0.1
    plant.forward()
    fall = plant.check_fall()
    assert fall is not None and "waist height" in fall.cause
    plant.reset()
    a = math.radians(60.0)
    plant.data.qpos[3:7] = (math.cos(a / 2), 0.0, math.sin(a / 2), 0.0)
    plant.forward()
    fall = plant.check_fall()
    assert fall is not None and "tilt" in fall.cause
    plant.reset()
    assert plant.check_fall() is None


def test_tilting_board_reaches_ten_degrees() -> None:
    scene = TiltingBoardScene(rate_deg_s=5.0, max_deg=12.0, start_time=0.2)
    p = Hoap3Plant(URDF, scene=scene)
    start = p.frame_pose("WAIST")[0][2]
    assert start == pytest.approx(0.3011 + 0.0004 + scene.thickness, abs=5e-4)
    for _ in range(int(2.8 / 0.001)):
        p.step()
    rot = p.frame_pose("board")[1]
    # Rotation about x (a lateral slope), left side up, at least 10 degrees.
    np.testing.assert_allclose(rot[:, 0], [1.0, 0.0, 0.0], atol=1e-9)
    assert math.degrees(math.atan2(rot[2, 1], rot[1, 1])) == pytest.approx(12.0, abs=1e-6)
    assert scene.angle(0.2) == 0.0
    assert math.degrees(scene.angle(1.2)) == pytest.approx(5.0)
    # The feet ride the board: all the weight is on the FSRs.
    assert p.fsr_forces().sum() == pytest.approx(WEIGHT, rel=0.03)


def test_slope_surface() -> None:
    scene = SlopeScene(start_x=0.3, angle_deg=5.0)
    p = Hoap3Plant(URDF, scene=scene)
    geomid = np.zeros(1, dtype=np.int32)
    for x in (0.1, 0.35, 0.8, 1.2, 1.5):
        dist = mujoco.mj_ray(
            p.model,
            p.data,
            np.array([x, 0.0, 1.0]),
            np.array([0.0, 0.0, -1.0]),
            None,
            1,
            -1,
            geomid,
        )
        assert 1.0 - dist == pytest.approx(scene.surface_height(x), abs=1e-9)
    assert scene.surface_height(0.8) == pytest.approx(0.5 * math.tan(math.radians(5.0)))
    assert settle(p, 0.5) is None


def test_payload_on_right_hand() -> None:
    p = Hoap3Plant(URDF, scene=PayloadScene())
    assert p.total_mass() == pytest.approx(8.8024 + 0.5, abs=1e-9)
    payload = p.model.body("payload")
    assert p.model.body(payload.parentid[0]).name == "R_HAND"
    assert p.model.body_dofnum[payload.id] == 0
    np.testing.assert_allclose(p.frame_pose("payload")[0], p.frame_pose("R_HAND")[0], atol=1e-12)
    assert settle(p, 1.0) is None
    assert p.fsr_forces().sum() == pytest.approx(9.3024 * 9.81, rel=0.03)


def test_deterministic() -> None:
    runs = []
    for _ in range(2):
        p = Hoap3Plant(URDF)
        p.apply_external_force("WAIST", (2.0, 1.0, 0.0))
        p.step(300)
        runs.append((p.q(), p.fsr_forces()))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_right_foot_views_of_samples_are_the_views_step_by_step() -> None:
    p = Hoap3Plant(URDF)
    p.apply_external_force("WAIST", (3.0, -2.0, 0.0))
    views, samples = [], []
    for _ in range(300):
        p.step()
        views.append(p.right_foot_view())
        samples.append(p.right_foot_sample())
    com, left = Hoap3Plant.right_foot_views(np.array(samples))
    # The same numbers, bit for bit: a run's trace keeps the samples.
    np.testing.assert_array_equal(com, np.array([v[0] for v in views]))
    np.testing.assert_array_equal(left, np.array([v[1] for v in views]))


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_set_command_refuses_what_is_not_finite() -> None:
    p = Hoap3Plant(URDF)
    q = p.command()
    for bad in (math.nan, math.inf, -math.inf):
        q2 = q.copy()
        q2[3] = bad
        with pytest.raises(ValueError, match="must be finite"):
            p.set_command(q2)
    np.testing.assert_array_equal(p.command(), q)
    p.set_command(np.full_like(q, 1e300))  # finite, clamped by the servos' range
    with pytest.raises(ValueError, match="shape"):
        p.set_command(q[:-1])


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_a_state_whose_sum_is_not_finite_has_diverged() -> None:
    p = Hoap3Plant(URDF)
    d = p.data
    assert p.fall_detector.check(d) is None
    # Squares above the largest float, the sum finite: not diverged.
    d.qvel[0] = 1e200
    fall = p.fall_detector.check(d)
    assert fall is None or "diverged" not in fall.cause
    # Two finite entries whose sum overflows, or one NaN: diverged.
    d.qvel[1] = 1.7e308
    d.qvel[2] = 1.7e308
    fall = p.fall_detector.check(d)
    assert fall is not None and "diverged" in fall.cause
    d.qvel[:3] = 0.0
    d.qpos[5] = math.nan
    fall = p.fall_detector.check(d)
    assert fall is not None and "diverged" in fall.cause


def _can_render() -> bool:
    if importlib.util.find_spec("imageio") is None:
        return False
    try:
        m = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
        mujoco.Renderer(m, 16, 16).close()
    except (AttributeError, ImportError, RuntimeError, mujoco.FatalError):
        return False
    return True


@pytest.mark.skipif(not _can_render(), reason="no offscreen OpenGL (set MUJOCO_GL=egl)")
def test_recorder_writes_video(tmp_path: Path) -> None:
    import imageio.v2 as imageio

    p = Hoap3Plant(URDF)
    path, fall = render_video(p, tmp_path / "stand.mp4", 0.2, fps=20, width=64, height=48)
    assert fall is None
    # 0.2 s at 20 frames per simulated second: frames at 0 (after the first step), 0.05,
    # 0.1, 0.15 and 0.2 s.
    reader = imageio.get_reader(path, format="FFMPEG")
    assert reader.count_frames() == 5
    assert reader.get_meta_data()["size"] == (64, 48)
    reader.close()


def test_a_continuous_joint_takes_any_command(tmp_path: Path) -> None:
    """A continuous joint has no range (MuJoCo's 0..0, unlimited): its servo's command is
    not limited either, where a 0..0 control range made the model invalid."""
    text = Path(URDF).read_text()
    head = '<joint name="CHEST_H_PAN_joint" type="revolute">'
    assert text.count(head) == 1
    urdf = tmp_path / "hoap3.urdf"
    urdf.write_text(text.replace(head, head.replace("revolute", "continuous")))
    p = Hoap3Plant(urdf)
    act = p.model.actuator("CHEST_H_PAN_joint")
    assert act.ctrllimited == 0
    assert p.model.actuator("CHEST_R_SFE_joint").ctrllimited == 1
    assert settle(p, 0.2) is None
