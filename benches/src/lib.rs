//! Shared by the criterion benches: the HOAP-3 model, its config and a standing posture.

use std::path::PathBuf;

use wbc_core::{ControllerConfig, FrameId, Model, RobotDescription};

/// `models/` of the repository.
pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

pub fn hoap3() -> Model {
    Model::from_urdf_file(models_dir().join("hoap3.urdf")).expect("models/hoap3.urdf loads")
}

pub fn hoap3_config() -> ControllerConfig {
    ControllerConfig::from_toml_file(models_dir().join("hoap3.toml"))
        .expect("models/hoap3.toml loads")
}

/// The frames of the step's tasks, named by the configuration's `[frames]`.
pub struct Frames {
    pub right_foot: FrameId,
    pub left_foot: FrameId,
    pub body: FrameId,
}

pub fn frames(model: &Model) -> Frames {
    let names = hoap3_config().frames;
    let id = |name: &str| {
        model
            .frame(name)
            .expect("the configuration's frames are the model's")
    };
    Frames {
        right_foot: id(&names.right_foot),
        left_foot: id(&names.left_foot),
        body: id(&names.body),
    }
}

/// HOAP-3's start posture (models/hoap3.robot.toml): knees and hips bent as
/// in the rest posture, feet parallel.
pub fn standing(model: &Model) -> Vec<f64> {
    let robot = RobotDescription::from_toml_file(models_dir().join("hoap3.robot.toml"))
        .expect("models/hoap3.robot.toml loads");
    let posture = robot.start(&hoap3_config());
    wbc_core::robot::configuration(model, &posture).expect("the posture's joints are HOAP-3's")
}

/// Uneven sole forces (N) that move with `k`, so the stabilizer always works.
pub fn forces(k: u64) -> [f64; 8] {
    let s = (k as f64 * 0.003).sin();
    [
        12.0 + 8.0 * s,
        10.0,
        11.0,
        9.0 - 5.0 * s,
        10.0,
        12.0 - 6.0 * s,
        9.0,
        11.0 + 4.0 * s,
    ]
}
