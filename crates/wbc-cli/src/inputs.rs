//! Loading the input files that are not scenarios: the model and the
//! controller configuration. Every error names the file; each is a bad-input
//! error (exit code 3).

use std::path::Path;

use wbc_core::Model;

use crate::exit::CliError;

/// Loads a URDF model.
pub fn load_model(path: &Path) -> Result<Model, CliError> {
    Model::from_urdf_file(path)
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

/// Checks that the controller configuration is readable TOML.
///
/// PLACEHOLDER: becomes the load of wbc-core's typed controller
/// configuration (whose errors name the field) once it is exported.
pub fn check_config(path: &Path) -> Result<(), CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::bad_input(format!("cannot read config file {}: {e}", path.display()))
    })?;
    toml::from_str::<toml::Table>(&text).map_err(|e| {
        let line = e.span().map_or(1, |s| line_of(&text, s.start));
        CliError::bad_input(format!(
            "config {}:{line}: {}",
            path.display(),
            e.message().trim()
        ))
    })?;
    Ok(())
}
