//! `wbc.McapLogger`: the standard wbc MCAP channels, written from a controller.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use wbc_core::log::{log_time, unix_now_ns, Encoding, McapLog, TelemetryLog};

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
    /// Log time of controller time 0, ns since the Unix epoch.
    time_origin_ns: u64,
}

impl PyMcapLogger {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs `f` on the underlying MCAP log, open or not yet opened.
    fn with_log<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut McapLog) -> Result<T, wbc_core::log::LogError> + Send,
    ) -> PyResult<T> {
        py.detach(|| match &mut *self.lock() {
            State::Created(log) => f(log).map_err(log_error),
            State::Open(log) => f(log.log_mut()).map_err(log_error),
            State::Closed => Err(PyValueError::new_err("the log is closed")),
        })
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
    ///
    /// Log times are `start_time` (s since the Unix epoch; the wall clock at
    /// creation when None) plus the controller time, so that Foxglove shows
    /// the run at the date it ran; messages keep the controller time in `t`.
    #[new]
    #[pyo3(signature = (path, joint_names, start_time=None))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        joint_names: Vec<String>,
        start_time: Option<f64>,
    ) -> PyResult<PyMcapLogger> {
        let time_origin_ns = match start_time {
            None => unix_now_ns(),
            Some(s) if s.is_finite() && s >= 0.0 => (s * 1e9).round() as u64,
            Some(s) => {
                return Err(PyValueError::new_err(format!(
                    "start_time {s} is negative or not finite"
                )))
            }
        };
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
            time_origin_ns,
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
                    let mut log = TelemetryLog::open(log, &joints, &tasks).map_err(log_error)?;
                    log.set_time_origin_ns(self.time_origin_ns);
                    *state = State::Open(log);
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

    /// Adds a channel of one's own, e.g. a Foxglove schema:
    /// `add_channel("/tf", "foxglove.FrameTransforms", "protobuf", schema_bytes,
    /// "protobuf")`; returns its id for `write`. The same channel again gives the
    /// same id.
    fn add_channel(
        &self,
        py: Python<'_>,
        topic: String,
        schema_name: String,
        schema_encoding: String,
        schema: Vec<u8>,
        message_encoding: String,
    ) -> PyResult<u16> {
        let encoding = Encoding {
            schema_name: &schema_name,
            schema_encoding: &schema_encoding,
            schema: &schema,
            message_encoding: &message_encoding,
        };
        let id = self.with_log(py, |log| {
            log.encoded_channel(&topic, encoding, &std::collections::BTreeMap::new())
        })?;
        Ok(id.raw())
    }

    /// Writes one message (already encoded) on a channel of `add_channel` at
    /// controller time `t` [s]. Raises `ValueError` for an unknown channel, a
    /// negative or non-finite time, or after `close()`.
    fn write(&self, py: Python<'_>, channel: u16, t: f64, data: Vec<u8>) -> PyResult<()> {
        let time = log_time("McapLogger.write", self.time_origin_ns, t).map_err(log_error)?;
        self.with_log(py, |log| {
            log.write(wbc_core::log::ChannelId::from_raw(channel), time, &data)
        })
    }

    /// Attaches a file to the log (e.g. the robot's URDF, `application/xml`),
    /// stamped with `start_time`.
    fn attach(
        &self,
        py: Python<'_>,
        name: String,
        media_type: String,
        data: Vec<u8>,
    ) -> PyResult<()> {
        let time = self.time_origin_ns;
        self.with_log(py, |log| log.attach(&name, &media_type, &data, time))
    }

    /// Log time of controller time 0, in s since the Unix epoch.
    #[getter]
    fn start_time(&self) -> f64 {
        self.time_origin_ns as f64 * 1e-9
    }

    /// Log time of controller time 0, in ns since the Unix epoch (exact).
    #[getter]
    fn start_time_ns(&self) -> u64 {
        self.time_origin_ns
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
