//! How the core's errors become Python exceptions.
//!
//! - a robot description that cannot become a model: `wbc.ModelError`, a subclass of
//!   `ValueError` (the input is a value of the right type that is wrong), carrying the
//!   core's message, which names the link, joint or field at fault;
//! - a frame name the model does not know: `KeyError` naming it;
//! - a configuration of the wrong length or with a non-finite entry: `ValueError`.

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use wbc_core::{KinematicsError, ModelError as CoreModelError, UnknownFrame};

create_exception!(
    wbc,
    ModelError,
    PyValueError,
    "A robot description (URDF) that cannot become a model. The message names the link, \
     joint or field at fault. Subclass of ValueError."
);

pub(crate) fn model_error(e: CoreModelError) -> PyErr {
    ModelError::new_err(e.to_string())
}

pub(crate) fn unknown_frame(e: UnknownFrame) -> PyErr {
    PyKeyError::new_err(e.to_string())
}

pub(crate) fn kinematics_error(e: KinematicsError) -> PyErr {
    match e {
        KinematicsError::ConfigurationLength { .. } | KinematicsError::NonFinite { .. } => {
            PyValueError::new_err(e.to_string())
        }
        // The bindings size every output themselves: reaching this is a bug of theirs.
        KinematicsError::OutputShape { .. } => {
            PyRuntimeError::new_err(format!("internal error in wbc bindings: {e}"))
        }
    }
}

create_exception!(
    wbc,
    ConfigError,
    PyValueError,
    "A controller configuration or parameter that is refused. The message is the core's: \
     it names the file and line, or the field, at fault. Subclass of ValueError."
);

create_exception!(
    wbc,
    StepError,
    PyValueError,
    "A control step refused for its inputs (wrong length or shape, non-finite joint \
     position, force or time). The controller is unchanged; `command` is the last safe \
     command (None before any accepted step). Subclass of ValueError."
);

pub(crate) fn config_error(e: wbc_core::ConfigError) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// A `ConfigError` about one argument, in the core's wording.
pub(crate) fn invalid(field: &str, reason: impl Into<String>) -> PyErr {
    config_error(wbc_core::ConfigError::Invalid {
        field: field.to_owned(),
        reason: reason.into(),
    })
}

/// A `StepError` carrying the last safe command as its `command` attribute.
pub(crate) fn step_error(
    py: pyo3::Python<'_>,
    message: String,
    command: Option<pyo3::Bound<'_, pyo3::PyAny>>,
) -> PyErr {
    use pyo3::types::PyAnyMethods;
    let err = StepError::new_err(message);
    let value = err.value(py);
    let command = command.unwrap_or_else(|| py.None().into_bound(py));
    if let Err(e) = value.setattr("command", command) {
        return e;
    }
    err
}

pub(crate) fn log_error(e: wbc_core::log::LogError) -> PyErr {
    use wbc_core::log::LogError;
    match e {
        LogError::Io { .. } | LogError::Mcap { .. } => {
            pyo3::exceptions::PyOSError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}
