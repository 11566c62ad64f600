//! Shared by the criterion benches: the HOAP-3 model, its config and a standing posture.

use std::path::PathBuf;

use wbc_core::{ControllerConfig, Model};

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

/// Knees and hips bent as in the HOAP-3 rest posture, feet parallel.
pub fn standing(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    for (name, v) in [
        ("R_LAA_R_LFE_joint", -0.174533),
        ("L_LAA_L_LFE_joint", -0.174533),
        ("R_LFE_R_KN_joint", 0.349066),
        ("L_LFE_L_KN_joint", 0.349066),
        ("R_KN_R_AFE_joint", -0.174533),
        ("L_KN_L_AFE_joint", -0.174533),
        ("CHEST_R_SFE_joint", 0.872665),
        ("CHEST_L_SFE_joint", 0.872665),
    ] {
        if let Some(j) = model.joint_index(name) {
            q[j] = v;
        }
    }
    q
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
