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
