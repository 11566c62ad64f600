//! Loading the input files that are not scenarios: the model and the
//! controller configuration. Every error names the file; each is a bad-input
//! error (exit code 3).

use std::path::Path;
use std::sync::Arc;

use wbc_core::Model;

use crate::exit::CliError;

/// Loads a URDF model, to share between the controllers and the plants.
pub fn load_model(path: &Path) -> Result<Arc<Model>, CliError> {
    Model::from_urdf_file(path)
        .map(Arc::new)
        .map_err(|e| CliError::bad_input(format!("model {}: {e}", path.display())))
}

/// 1-based line of a byte offset in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Reads the controller configuration (wbc-core's typed form); the error
/// names the file and the line or the field.
pub fn check_config(path: &Path) -> Result<wbc_core::ControllerConfig, CliError> {
    crate::control::load_config(path)
}
