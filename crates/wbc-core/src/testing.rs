//! What the unit tests share: HOAP-3's model and configuration, from `models/`.

use crate::config::ControllerConfig;
use crate::model::Model;

/// HOAP-3's model and its configuration, as shipped.
pub(crate) fn hoap3() -> (Model, ControllerConfig) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let model = Model::from_urdf_file(dir.join("hoap3.urdf")).expect("model");
    let cfg = ControllerConfig::from_toml_file(dir.join("hoap3.toml")).expect("config");
    (model, cfg)
}

/// A small LCG's next value in [0, 1): the same draws on every machine,
/// so a randomised test is deterministic.
pub(crate) fn unit_draw(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// The same draw in [-1, 1).
pub(crate) fn signed_draw(seed: &mut u64) -> f64 {
    unit_draw(seed) * 2.0 - 1.0
}
