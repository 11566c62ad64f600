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
