//! How the core's errors become Python exceptions.
//!
//! Every wbc exception derives from `wbc.Error`:
//! - a robot description that cannot become a model: `wbc.ModelError`, also a
//!   `ValueError` (the input is a value of the right type that is wrong), carrying the
//!   core's message, which names the link, joint or field at fault;
//! - a refused configuration: `wbc.ConfigError`, a refused step: `wbc.StepError`,
//!   both `ValueError`s;
//! - a panic of the core, which no input should cause: `wbc.InternalError`, also a
//!   `RuntimeError`; the controller stays usable and its last safe command held;
//! - a frame name the model does not know: `KeyError` naming it;
//! - an argument of the right type with a refused value (a configuration of the
//!   wrong length or with a non-finite entry, an array of another shape, a value
//!   out of range, a call on a closed log): `wbc.ArgumentError`, also a
//!   `ValueError`;
//! - a log file that cannot be created or written: `wbc.LogFileError`, also an
//!   `OSError`.
//!
//! The bindings raise `ArgumentError` and `LogFileError` through
//! [`argument_error`] and [`log_file_error`], which need no GIL (the error is
//! made when Python sees it), so that code running detached can raise them.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyException, PyKeyError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::type_object::PyTypeInfo;
use pyo3::types::{PyDict, PyTuple, PyType};
use wbc_core::{KinematicsError, ModelError as CoreModelError, UnknownFrame};

/// The exception classes, made once per interpreter.
pub(crate) struct Classes {
    pub(crate) error: Py<PyType>,
    pub(crate) model: Py<PyType>,
    pub(crate) config: Py<PyType>,
    pub(crate) step: Py<PyType>,
    pub(crate) internal: Py<PyType>,
    pub(crate) argument: Py<PyType>,
    pub(crate) log_file: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

/// A class `wbc.<name>` deriving from `bases`.
fn class(
    py: Python<'_>,
    name: &str,
    bases: &[&Bound<'_, PyType>],
    doc: &str,
) -> PyResult<Py<PyType>> {
    let ns = PyDict::new(py);
    ns.set_item("__module__", "wbc")?;
    ns.set_item("__doc__", doc)?;
    let bases = PyTuple::new(py, bases)?;
    let ty = py.get_type::<PyType>().call1((name, bases, ns))?;
    Ok(ty.cast_into::<PyType>()?.unbind())
}

pub(crate) fn classes(py: Python<'_>) -> PyResult<&Classes> {
    CLASSES.get_or_try_init(py, || {
        let error = class(
            py,
            "Error",
            &[&py.get_type::<PyException>()],
            "Base of every wbc exception.",
        )?;
        let e = error.bind(py);
        let value = py.get_type::<PyValueError>();
        let runtime = py.get_type::<PyRuntimeError>();
        let os = py.get_type::<PyOSError>();
        Ok(Classes {
            model: class(
                py,
                "ModelError",
                &[e, &value],
                "A robot description (URDF) that cannot become a model. The message names \
                 the link, joint or field at fault. Subclass of wbc.Error and ValueError.",
            )?,
            config: class(
                py,
                "ConfigError",
                &[e, &value],
                "A controller configuration or parameter that is refused. The message is the \
                 core's: it names the file and line, or the field, at fault. Subclass of \
                 wbc.Error and ValueError.",
            )?,
            step: class(
                py,
                "StepError",
                &[e, &value],
                "A control step refused for its inputs (wrong length or shape, a non-finite \
                 or out-of-range joint position, force or time) or for a non-finite solution. \
                 `command` is the last safe command (None before any accepted step). \
                 Subclass of wbc.Error and ValueError.",
            )?,
            internal: class(
                py,
                "InternalError",
                &[e, &runtime],
                "A panic of the core (a bug: no input should cause one), caught at the \
                 binding boundary. The controller stays usable; `command` is the last safe \
                 command. Subclass of wbc.Error and RuntimeError.",
            )?,
            argument: class(
                py,
                "ArgumentError",
                &[e, &value],
                "An argument of the right type with a value that is refused: an array of \
                 another shape or length, a non-finite entry, a value out of range, a joint \
                 layout that is not the controller's, or a call on a closed log. The message \
                 names the argument. Subclass of wbc.Error and ValueError.",
            )?,
            log_file: class(
                py,
                "LogFileError",
                &[e, &os],
                "A log file that cannot be created or written; the message names the file. \
                 Subclass of wbc.Error and OSError.",
            )?,
            error,
        })
    })
}

/// An exception of class `pick` with `message`.
fn raise(py: Python<'_>, pick: fn(&Classes) -> &Py<PyType>, message: String) -> PyErr {
    match classes(py) {
        Ok(c) => PyErr::from_type(pick(c).bind(py).clone(), message),
        Err(e) => e,
    }
}

/// The type of `wbc.ArgumentError`, made when an error of it reaches Python.
struct ArgumentErrorType;

/// The type of `wbc.LogFileError`, made when an error of it reaches Python.
struct LogFileErrorType;

/// The class `pick` of `classes`, or the standard class `fallback` when they
/// could not be made.
fn class_ptr(
    py: Python<'_>,
    pick: fn(&Classes) -> &Py<PyType>,
    fallback: *mut ffi::PyTypeObject,
) -> *mut ffi::PyTypeObject {
    match classes(py) {
        Ok(c) => pick(c).as_ptr().cast(),
        Err(_) => fallback,
    }
}

// SAFETY: the pointers are type objects kept alive by `CLASSES` (a static that is
// never cleared) or the interpreter's own exception types.
unsafe impl PyTypeInfo for ArgumentErrorType {
    fn type_object_raw(py: Python<'_>) -> *mut ffi::PyTypeObject {
        class_ptr(py, |c| &c.argument, PyValueError::type_object_raw(py))
    }
}

// SAFETY: as for `ArgumentErrorType`.
unsafe impl PyTypeInfo for LogFileErrorType {
    fn type_object_raw(py: Python<'_>) -> *mut ffi::PyTypeObject {
        class_ptr(py, |c| &c.log_file, PyOSError::type_object_raw(py))
    }
}

/// A `wbc.ArgumentError` (also a `ValueError`) with `message`; needs no GIL.
pub(crate) fn argument_error(message: impl Into<String>) -> PyErr {
    PyErr::new::<ArgumentErrorType, String>(message.into())
}

/// A `wbc.LogFileError` (also an `OSError`) with `message`; needs no GIL.
pub(crate) fn log_file_error(message: impl Into<String>) -> PyErr {
    PyErr::new::<LogFileErrorType, String>(message.into())
}

/// Runs `f`, turning a panic into the panic's message, so none crosses into Python.
pub(crate) fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_owned());
        format!("internal error in wbc (please report it): {what}")
    })
}

/// `f` with the GIL released: its error mapped by `map`, a panic raised as
/// `wbc.InternalError`, so that no panic crosses into Python.
pub(crate) fn detached<T: Send, E: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, E> + Send,
    map: impl FnOnce(E) -> PyErr,
) -> PyResult<T> {
    match py.detach(|| guarded(f)) {
        Ok(result) => result.map_err(map),
        Err(panic) => Err(internal_error(py, panic, None)),
    }
}

pub(crate) fn model_error(e: CoreModelError) -> PyErr {
    model_message(e.to_string())
}

/// A `wbc.ModelError` about a model the parser accepted (its total mass, say).
pub(crate) fn model_message(message: String) -> PyErr {
    Python::attach(|py| raise(py, |c| &c.model, message))
}

pub(crate) fn unknown_frame(e: UnknownFrame) -> PyErr {
    PyKeyError::new_err(e.to_string())
}

pub(crate) fn kinematics_error(e: KinematicsError) -> PyErr {
    match e {
        KinematicsError::ConfigurationLength { .. } | KinematicsError::NonFinite { .. } => {
            argument_error(e.to_string())
        }
        // The bindings size every output and workspace, and take every frame
        // from the model by name, themselves: reaching this is a bug of theirs.
        KinematicsError::OutputShape { .. }
        | KinematicsError::WorkspaceOfAnotherModel { .. }
        | KinematicsError::FrameOutOfRange { .. } => {
            PyRuntimeError::new_err(format!("internal error in wbc bindings: {e}"))
        }
        // A refusal the core adds later: of the caller's input, as the first two.
        _ => argument_error(e.to_string()),
    }
}

pub(crate) fn config_error(e: wbc_core::ConfigError) -> PyErr {
    config_message(e.to_string())
}

/// A `ConfigError` with a message of the bindings' own.
pub(crate) fn config_message(message: String) -> PyErr {
    Python::attach(|py| raise(py, |c| &c.config, message))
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
    py: Python<'_>,
    message: String,
    command: Option<Bound<'_, PyAny>>,
) -> PyErr {
    with_command(py, raise(py, |c| &c.step, message), command)
}

/// An `InternalError` (a caught panic) carrying the last safe command.
pub(crate) fn internal_error(
    py: Python<'_>,
    message: String,
    command: Option<Bound<'_, PyAny>>,
) -> PyErr {
    with_command(py, raise(py, |c| &c.internal, message), command)
}

fn with_command(py: Python<'_>, err: PyErr, command: Option<Bound<'_, PyAny>>) -> PyErr {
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
        LogError::Io { .. } | LogError::Mcap { .. } => log_file_error(e.to_string()),
        _ => argument_error(e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::guarded;

    #[test]
    fn a_panic_becomes_its_message() {
        assert_eq!(guarded(|| 2 + 2), Ok(4));
        let e = guarded(|| std::hint::black_box(0.5f64).clamp(1.0, std::hint::black_box(0.0)))
            .expect_err("panics");
        assert!(
            e.starts_with("internal error in wbc") && e.contains("min > max"),
            "{e}"
        );
        let owned = guarded(|| panic!("step {} of {}", 3, 4)).expect_err("panics");
        assert!(owned.ends_with("step 3 of 4"), "{owned}");
    }
}
