"""The plant protocol (wbc.plants): the MuJoCo plant and the reduced plant both
satisfy it and close the loop with the controller; the reduced plant's binding
refuses bad inputs by name."""

from __future__ import annotations

import numpy as np
import pytest
import wbc
import wbc.models
from wbc.plants import FootEdgeEvents, MujocoState, PlantProtocol
from wbc.robot import load

HOAP3 = load("hoap3")


@pytest.fixture(scope="module")
def model_config() -> tuple[wbc.Model, wbc.ControllerConfig]:
    cfg = wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml"))
    return wbc.Model.from_urdf(wbc.models.path("hoap3.urdf")).with_frames(cfg), cfg


def start(model: wbc.Model) -> np.ndarray:
    return HOAP3.posture(list(model.joint_names), "start")


def reduced(model_config: tuple[wbc.Model, wbc.ControllerConfig], **kw: object) -> wbc.ReducedPlant:
    model, cfg = model_config
    return wbc.ReducedPlant(model, cfg, start(model), **kw)


def stand(plant: PlantProtocol, model: wbc.Model, cfg: wbc.ControllerConfig, steps: int) -> None:
    """``steps`` periods of the stance, the controller given the plant's measurement."""
    ctrl = wbc.Controller(model, cfg)
    for _ in range(steps):
        cmd = ctrl.step(plant.q(), plant.fsr_forces(), plant.time)
        plant.set_command(cmd)
        plant.step()
        assert plant.check_fall() is None


def test_the_mujoco_plant_satisfies_the_protocol_and_closes_the_loop(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    from wbc.plant import Plant

    model, cfg = model_config
    plant = Plant(HOAP3)
    plant.set_joint_order(list(model.joint_names))
    plant.reset(plant.start_posture())
    assert isinstance(plant, PlantProtocol)
    assert isinstance(plant, FootEdgeEvents) and isinstance(plant, MujocoState)
    assert plant.dt == 0.001 and plant.fsr_forces().shape == (2, 4)
    stand(plant, model, cfg, 300)
    assert plant.time == pytest.approx(0.3)
    com, left = plant.right_foot_view()
    assert com.shape == (3,) and 0.25 < com[2] < 0.35
    assert left[1] == pytest.approx(0.088, abs=0.01)


def test_the_reduced_plant_satisfies_the_protocol_and_closes_the_loop(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    model, cfg = model_config
    served = wbc.ReducedPlant.served(cfg)
    assert served.to_toml() != cfg.to_toml()
    plant = reduced(model_config)
    assert isinstance(plant, PlantProtocol)
    assert not isinstance(plant, FootEdgeEvents) and not isinstance(plant, MujocoState)
    assert plant.joint_names == list(model.joint_names)
    assert plant.dt == cfg.dt and plant.time == 0.0
    f = plant.fsr_forces()
    assert f.shape == (2, 4) and f.sum() == pytest.approx(plant.mass * 9.81)
    stand(plant, model, served, 300)
    assert plant.time == pytest.approx(0.3)
    # Ideal servos: the measured q is the last command.
    np.testing.assert_array_equal(plant.q(), plant.command())
    com, left = plant.right_foot_view()
    assert 0.25 < com[2] < 0.35 and left[1] == pytest.approx(0.088, abs=1e-3)


def test_the_reduced_plant_falls_with_its_zmp_off_the_support(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    plant = reduced(model_config, com_offset=[0.2, 0.0, 0.0])
    plant.set_command(plant.q())
    plant.step()
    fall = plant.check_fall()
    assert isinstance(fall, wbc.PlantFall)
    assert fall.time == 0.0 and "left the support polygon" in fall.cause
    assert plant.time == 0.001, "the period ended"
    plant.step()
    assert plant.time == 0.001, "a fallen plant stays"


def test_disturbances_reach_the_readings(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    bare = reduced(model_config)
    calm = bare.fsr_forces()
    loaded = reduced(
        model_config, payload_mass=0.5, payload_position=(0, 0, 0), payload_link="R_HAND"
    )
    assert loaded.mass == pytest.approx(bare.mass + 0.5)
    assert loaded.fsr_forces().sum() == pytest.approx(loaded.mass * 9.81)
    noisy = reduced(model_config, noise_std=0.5, noise_seed=4).fsr_forces()
    again = reduced(model_config, noise_std=0.5, noise_seed=4).fsr_forces()
    np.testing.assert_array_equal(noisy, again)
    assert not np.array_equal(noisy, calm)
    tilted = reduced(model_config, ground_tilt_deg=(0.0, 2.0)).fsr_forces()
    assert tilted[:, :2].sum() > calm[:, :2].sum(), "a pitch moves the ZMP forward"


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"payload_link": "R_HADN", "payload_mass": 1.0}, wbc.ConfigError, "payload_link.*R_HADN"),
        ({"com_offset": [0.0, 0.1]}, wbc.ConfigError, r"com_offset.*shape \(3,\)"),
        ({"payload_position": np.zeros((3, 1))}, wbc.ConfigError, "payload_position"),
        ({"ground_tilt_deg": [float("nan"), 0.0]}, wbc.ConfigError, "ground_tilt_deg.*finite"),
        ({"noise_std": float("nan")}, wbc.ConfigError, "noise_std"),
        ({"payload_mass": -1.0}, wbc.ConfigError, "payload_mass"),
        ({"tilt_ramp": float("inf")}, wbc.ConfigError, "tilt_ramp"),
        ({"ground_tilt_deg": [90.0, 0.0]}, wbc.ConfigError, "ground_tilt_deg"),
        ({"payload_mass": True}, TypeError, "bool"),
        # Finite but beyond the plant (the core's bound, named as the argument).
        ({"com_offset": [0.0, 1e300, 0.0]}, wbc.ConfigError, r"com_offset.*1e4 m"),
        (
            {"payload_mass": 1.0, "payload_position": [2e4, 0.0, 0.0]},
            wbc.ConfigError,
            "payload_position.*1e4 m",
        ),
    ],
)
def test_bad_disturbances_are_refused_by_name(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
    kwargs: dict[str, object],
    error: type[Exception],
    match: str,
) -> None:
    with pytest.raises(error, match=match):
        reduced(model_config, **kwargs)


def test_bad_joint_positions_are_refused(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    model, cfg = model_config
    q = start(model)
    with pytest.raises(ValueError, match="26 joints"):
        wbc.ReducedPlant(model, cfg, q[:5])
    with pytest.raises(ValueError, match="not finite"):
        wbc.ReducedPlant(model, cfg, np.full(26, np.nan))
    plant = wbc.ReducedPlant(model, cfg, q)
    for bad in (q[:3], np.zeros((2, 13))):
        with pytest.raises(ValueError):
            plant.set_command(bad)
    with pytest.raises(ValueError, match="not finite"):
        plant.set_command(np.where(np.arange(26) == 3, np.inf, q))
    np.testing.assert_array_equal(plant.command(), q)
    with pytest.raises(ValueError, match="26 joints"):
        wbc.ReducedPlant.settled_posture(model, cfg, q[:4])


def test_settling_a_model_too_heavy_for_the_sensors_is_a_model_error(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    _, cfg = model_config
    text = wbc.models.path("hoap3.urdf").read_text()
    heavy = text.replace('<mass value="3.26"/>', '<mass value="1e6"/>', 1)
    assert heavy != text
    model = wbc.Model.from_urdf_string(heavy).with_frames(cfg)
    with pytest.raises(wbc.ModelError, match=r"the model's mass of 1\.0.*<mass>"):
        wbc.ReducedPlant.settled_posture(model, cfg, start(model))


def test_the_settled_posture_is_the_stance_of_wbc_run(
    model_config: tuple[wbc.Model, wbc.ControllerConfig],
) -> None:
    model, cfg = model_config
    q = start(model)
    np.testing.assert_array_equal(wbc.ReducedPlant.settled_posture(model, cfg, q, 0), q)
    settled = wbc.ReducedPlant.settled_posture(model, cfg, q)
    assert np.abs(settled - q).max() > 1e-4
    np.testing.assert_array_equal(settled, wbc.ReducedPlant.settled_posture(model, cfg, q, 1000))
