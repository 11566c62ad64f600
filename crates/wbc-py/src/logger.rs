//! `wbc.McapLogger`: the standard wbc MCAP channels, written from a controller.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use wbc_core::log::{McapLog, TelemetryLog};

use crate::controller::{task_names, PyController};
use crate::convert::Real;
use crate::errors::log_error;

enum State {
    /// File created, channels not yet opened: they need the controller's tasks.
    Created(McapLog),
    Open(TelemetryLog),
    Closed,
}

/// An MCAP log of a controller run (Foxglove opens it), one message per channel
/// per `log` call: `/joint_state` (q, command), `/com`, `/zmp`, `/stabilizer`,
/// `/task_errors`, `/margins`. JSON messages with JSON schemas.
///
/// `close()` (or leaving a `with` block, or dropping the logger) writes the
/// summary. Data is flushed to the file in complete chunks every 100 ms of log
/// time, so an interrupted run leaves a file a streaming reader reads up to the
/// last flush.
#[pyclass(name = "McapLogger", module = "wbc", frozen)]
pub struct PyMcapLogger {
    state: Mutex<State>,
    path: PathBuf,
    joint_names: Vec<String>,
}

impl PyMcapLogger {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn do_close(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| {
            let mut state = self.lock();
            let result = match &mut *state {
                State::Created(log) => log.finish(),
                State::Open(log) => log.finish(),
                State::Closed => Ok(()),
            };
            *state = State::Closed;
            result
        })
        .map_err(log_error)
    }
}

#[pymethods]
impl PyMcapLogger {
    /// Creates (or truncates) the file at `path` for a controller of these joints
    /// (in model order). The task channel's layout is taken from the controller at
    /// the first `log` call.
    #[new]
    fn new(py: Python<'_>, path: PathBuf, joint_names: Vec<String>) -> PyResult<PyMcapLogger> {
        let mut seen = std::collections::HashSet::new();
        if let Some(d) = joint_names.iter().find(|n| !seen.insert(n.as_str())) {
            return Err(PyValueError::new_err(format!(
                "joint name {d:?} appears twice"
            )));
        }
        let log = py.detach(|| McapLog::create(&path)).map_err(log_error)?;
        Ok(PyMcapLogger {
            state: Mutex::new(State::Created(log)),
            path,
            joint_names,
        })
    }

    /// Writes the last step of `ctrl` on every channel at time `t` [s] (the step's
    /// own time when None). Raises `ValueError` before the controller's first
    /// accepted step, for a controller of other joints, after `close()`, or for a
    /// negative or non-finite time; `OSError` when the file cannot be written.
    #[pyo3(signature = (ctrl, t=None))]
    fn log(&self, py: Python<'_>, ctrl: PyRef<'_, PyController>, t: Option<Real>) -> PyResult<()> {
        let t = t.map(|t| t.0);
        let ctrl = &*ctrl;
        py.detach(|| {
            let inner = ctrl.lock();
            let c = &inner.ctrl;
            let command = c.command();
            if command.is_empty() {
                return Err(PyValueError::new_err(
                    "the controller has not run an accepted step yet",
                ));
            }
            let tel = *c.telemetry();
            let t = t.unwrap_or(tel.t);
            let mut state = self.lock();
            if matches!(&*state, State::Created(_)) {
                if let State::Created(log) = std::mem::replace(&mut *state, State::Closed) {
                    let joints: Vec<&str> = self.joint_names.iter().map(String::as_str).collect();
                    let names = task_names(c);
                    let tasks: Vec<&str> = names.iter().map(String::as_str).collect();
                    *state =
                        State::Open(TelemetryLog::open(log, &joints, &tasks).map_err(log_error)?);
                }
            }
            let log = match &mut *state {
                State::Open(log) => log,
                _ => return Err(PyValueError::new_err("the log is closed")),
            };
            let tasks = &log.names().tasks;
            let current = task_names(c);
            if *tasks != current {
                return Err(PyValueError::new_err(format!(
                    "the controller's stack {current:?} is not the one this log was opened with {tasks:?}"
                )));
            }
            log.controller_step(t, &inner.last_q, command, &tel)
                .map_err(log_error)
        })
    }

    /// Hands the data written so far to the operating system.
    fn flush(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| match &mut *self.lock() {
            State::Created(log) => log.flush(),
            State::Open(log) => log.flush(),
            State::Closed => Ok(()),
        })
        .map_err(log_error)
    }

    /// Finishes the file (summary, indexes) and syncs it to the disk. Idempotent.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        self.do_close(py)
    }

    /// Whether `close()` was called.
    #[getter]
    fn closed(&self) -> bool {
        matches!(&*self.lock(), State::Closed)
    }

    /// The file being written.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&self, py: Python<'_>, _args: &Bound<'_, PyTuple>) -> PyResult<bool> {
        self.do_close(py)?;
        Ok(false)
    }

    fn __del__(&self, py: Python<'_>) {
        // Errors cannot be reported from here; `close()` reports them.
        let _ = self.do_close(py);
    }

    fn __repr__(&self) -> String {
        format!(
            "McapLogger(path={:?}, joints={}, closed={})",
            self.path,
            self.joint_names.len(),
            self.closed()
        )
    }
}
