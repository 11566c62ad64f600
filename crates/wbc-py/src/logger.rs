//! `wbc.McapLogger`: the standard wbc MCAP channels, written from a controller.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use wbc_core::log::{log_time, unix_now_ns, ChannelId, LogError, McapLog};

use crate::controller::PyController;
use crate::convert::{fixed, Real};
use crate::errors::log_error;
use crate::frames3d::{FrameInput, FrameNames, Frames3d};
use crate::log_writer::{ChannelSpec, Failure, Job, StepRecord, Writer};
use crate::model::PyModel;

/// The logger's side of its writer thread.
struct Front {
    /// `None` once closed.
    writer: Option<Writer>,
    /// The stack the standard channels were opened with, at the first `log`.
    tasks: Option<Vec<String>>,
    /// Whether the 3D messages are set up (`add_3d`).
    frames: bool,
    /// Steps and frames not yet handed to the writer, sent `batch` at a time.
    pending: Vec<Job>,
    batch: usize,
}

impl Drop for Front {
    fn drop(&mut self) {
        // A logger dropped without close: its writer (dropped next) finishes
        // the file with every step.
        self.send_pending();
    }
}

impl Front {
    /// Hands the pending steps and frames to the writer (waiting when its queue
    /// is full; the callers run without the GIL); false when it is gone.
    fn send_pending(&mut self) -> bool {
        if self.pending.is_empty() {
            return true;
        }
        let jobs = std::mem::replace(&mut self.pending, Vec::with_capacity(self.batch));
        self.writer
            .as_ref()
            .is_some_and(|w| w.send(Job::Batch(jobs)))
    }
}

/// An MCAP log of a controller run (Foxglove opens it), one message per channel
/// per `log` call: `/joint_state` (q, command), `/com`, `/zmp`, `/stabilizer`,
/// `/task_errors`, `/margins`. JSON messages with JSON schemas.
///
/// A thread of its own encodes, compresses and writes the file: `log` copies
/// the step into a bounded queue (`queue` steps, handed over 32 at a time) and
/// returns, waiting only when the queue is full. An error of that thread is raised by the next call, naming the file.
///
/// `close()` (or leaving a `with` block, or dropping the logger) writes the
/// summary. Data is flushed to the file in complete chunks every 100 ms of log
/// time, so an interrupted run leaves a file a streaming reader reads up to the
/// last flush.
#[pyclass(name = "McapLogger", module = "wbc", frozen)]
pub struct PyMcapLogger {
    state: Mutex<Front>,
    path: PathBuf,
    joint_names: Vec<String>,
    /// Log time of controller time 0, ns since the Unix epoch.
    time_origin_ns: u64,
}

/// Steps handed to the writer thread at once.
const BATCH: usize = 32;

/// The largest queue, in steps: its slots are allocated when the logger is made.
const MAX_QUEUE: usize = 1 << 20;

fn raise(f: Failure) -> PyErr {
    if f.os {
        crate::errors::log_file_error(f.message)
    } else if f.message.starts_with("internal error") {
        PyRuntimeError::new_err(f.message)
    } else {
        crate::errors::argument_error(f.message)
    }
}

fn closed() -> PyErr {
    crate::errors::argument_error("the log is closed")
}

impl PyMcapLogger {
    fn lock(&self) -> MutexGuard<'_, Front> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs `f` on the open writer, its earlier failure raised first.
    fn with_writer<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Front) -> PyResult<T> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut front = self.lock();
            match &front.writer {
                None => return Err(closed()),
                Some(w) => {
                    if let Some(failure) = w.failure() {
                        return Err(raise(failure));
                    }
                }
            }
            f(&mut front)
        })
    }

    /// A call answered by the writer thread.
    fn call<T: Send>(
        &self,
        py: Python<'_>,
        make: impl FnOnce(crate::log_writer::Reply<T>) -> Job + Send,
    ) -> PyResult<T> {
        self.with_writer(py, |front| {
            front.send_pending();
            match &front.writer {
                Some(w) => w.call(make).map_err(raise),
                None => Err(closed()),
            }
        })
    }

    /// Queues an asynchronous job, handed over with the batch it completes.
    fn queue(front: &mut Front, job: Job) -> PyResult<()> {
        front.pending.push(job);
        if front.pending.len() < front.batch || front.send_pending() {
            return Ok(());
        }
        let failure = front.writer.as_ref().and_then(Writer::failure);
        Err(failure.map_or_else(closed, raise))
    }

    fn do_close(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| {
            let writer = {
                let mut front = self.lock();
                front.send_pending();
                front.writer.take()
            };
            match writer {
                Some(mut w) => w.finish().map_err(raise),
                None => Ok(()),
            }
        })
    }

    /// The controller's last accepted step, checked against this log and the
    /// stack it was opened with; the stack's task names when it is not open yet.
    fn step_record(
        &self,
        ctrl: &PyController,
        t: Option<f64>,
        opened: Option<&[String]>,
    ) -> PyResult<(StepRecord, Option<Vec<String>>)> {
        let inner = ctrl.lock();
        let c = &inner.ctrl;
        let command = c.command();
        if command.is_empty() {
            return Err(crate::errors::argument_error(
                "the controller has not run an accepted step yet",
            ));
        }
        let tel = *c.telemetry();
        let t = t.unwrap_or(tel.t);
        log_time("/joint_state", self.time_origin_ns, t).map_err(log_error)?;
        let n = self.joint_names.len();
        for (field, got) in [("position", inner.last_q.len()), ("command", command.len())] {
            if got != n {
                return Err(log_error(LogError::Length {
                    topic: "/joint_state",
                    field,
                    expected: n,
                    got,
                }));
            }
        }
        self.check_joints(ctrl)?;
        let current = || {
            c.stack()
                .task_names()
                .map(str::to_owned)
                .collect::<Vec<_>>()
        };
        let names = match opened {
            Some(tasks) if tasks.iter().map(String::as_str).eq(c.stack().task_names()) => None,
            Some(tasks) => {
                return Err(crate::errors::argument_error(format!(
                    "the controller's stack {:?} is not the one this log was opened with {tasks:?}",
                    current()
                )))
            }
            None => Some(current()),
        };
        let record = StepRecord {
            t,
            q: inner.last_q.clone(),
            command: command.to_vec(),
            tel,
        };
        Ok((record, names))
    }

    /// The log's joints must be the controller's, in its order: the first that is
    /// not is named (the lengths are checked before, naming the channel).
    fn check_joints(&self, ctrl: &PyController) -> PyResult<()> {
        let theirs = ctrl.joints();
        let first = self
            .joint_names
            .iter()
            .zip(theirs)
            .position(|(mine, theirs)| mine != theirs);
        match first {
            None if self.joint_names.len() == theirs.len() => Ok(()),
            None => Err(crate::errors::argument_error(format!(
                "joint_names has {} joints, the controller {}",
                self.joint_names.len(),
                theirs.len()
            ))),
            Some(i) => {
                let place = theirs.iter().position(|n| *n == self.joint_names[i]);
                let hint = match place {
                    Some(k) => format!(
                        " (it is the controller's joint {k}: the log's joints must be in \
                         the controller's order)"
                    ),
                    None => " (the controller has no joint of that name)".to_owned(),
                };
                Err(crate::errors::argument_error(format!(
                    "joint_names[{i}] is '{}', the controller's joint {i} is '{}'{hint}",
                    self.joint_names[i], theirs[i]
                )))
            }
        }
    }

    /// `log` of the controller's last step.
    pub(crate) fn log_step(
        &self,
        py: Python<'_>,
        ctrl: &PyController,
        t: Option<f64>,
    ) -> PyResult<()> {
        self.with_writer(py, |front| {
            let (record, names) = self.step_record(ctrl, t, front.tasks.as_deref())?;
            if let Some(current) = names {
                {
                    let w = front.writer.as_ref().ok_or_else(closed)?;
                    let opened = w.call(|r| {
                        Job::Open(
                            self.joint_names.clone(),
                            current.clone(),
                            self.time_origin_ns,
                            r,
                        )
                    });
                    if let Err(f) = opened {
                        if let Some(mut w) = front.writer.take() {
                            let _ = w.finish();
                        }
                        return Err(raise(f));
                    }
                    front.tasks = Some(current);
                }
            }
            Self::queue(front, Job::Step(Box::new(record)))
        })
    }

    /// `log_frames` of joint positions `q` and the root's pose (p, r).
    pub(crate) fn frame(
        &self,
        py: Python<'_>,
        ctrl: &PyController,
        t: f64,
        q: Vec<f64>,
        p: [f64; 3],
        r: [f64; 9],
    ) -> PyResult<()> {
        let time_ns = log_time("McapLogger.write", self.time_origin_ns, t).map_err(log_error)?;
        let stamp_ns = self
            .time_origin_ns
            .saturating_add((t * 1e9).round_ties_even() as u64);
        let tel = {
            let inner = ctrl.lock();
            // As `log`: a controller that never stepped has no scene to draw.
            if inner.ctrl.command().is_empty() {
                return Err(crate::errors::argument_error(
                    "the controller has not run an accepted step yet",
                ));
            }
            *inner.ctrl.telemetry()
        };
        self.check_joints(ctrl)?;
        let input = FrameInput {
            t,
            time_ns,
            stamp_ns,
            q,
            root: (p, r),
            tel,
        };
        self.with_writer(py, move |front| {
            if !front.frames {
                return Err(crate::errors::argument_error(
                    "no 3D messages set up (add_3d)",
                ));
            }
            Self::queue(front, Job::Frame(Box::new(input)))
        })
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
    /// `queue` (1 to 2**20 steps) bounds the steps waiting for the writer thread.
    #[new]
    #[pyo3(signature = (path, joint_names, start_time=None, queue=1024))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        joint_names: Vec<String>,
        start_time: Option<f64>,
        queue: i64,
    ) -> PyResult<PyMcapLogger> {
        let time_origin_ns = match start_time {
            None => unix_now_ns(),
            // Nanoseconds in a u64: up to the year 2554.
            Some(s) if s.is_finite() && s >= 0.0 && s * 1e9 < u64::MAX as f64 => {
                (s * 1e9).round() as u64
            }
            Some(s) => {
                return Err(crate::errors::argument_error(format!(
                    "start_time {s} is negative, not finite or past the year 2554"
                )))
            }
        };
        if !(1..=MAX_QUEUE as i64).contains(&queue) {
            return Err(crate::errors::argument_error(format!(
                "queue must be 1 to {MAX_QUEUE} steps, got {queue}"
            )));
        }
        let queue = queue as usize;
        let mut seen = std::collections::HashSet::new();
        if let Some(d) = joint_names.iter().find(|n| !seen.insert(n.as_str())) {
            return Err(crate::errors::argument_error(format!(
                "joint name {d:?} appears twice"
            )));
        }
        let log = py.detach(|| McapLog::create(&path)).map_err(log_error)?;
        // Steps go to the writer in batches of up to BATCH, `queue` steps in all.
        let batch = queue.min(BATCH);
        let writer = Writer::start(log, queue / batch).map_err(|e| {
            crate::errors::log_file_error(format!(
                "log file {}: writer thread: {e}",
                path.display()
            ))
        })?;
        Ok(PyMcapLogger {
            state: Mutex::new(Front {
                writer: Some(writer),
                tasks: None,
                frames: false,
                pending: Vec::with_capacity(batch),
                batch,
            }),
            path,
            joint_names,
            time_origin_ns,
        })
    }

    /// Writes the last step of `ctrl` on every channel at time `t` [s] (the step's
    /// own time when None). Raises `wbc.ArgumentError` (a `ValueError`) before the
    /// controller's first accepted step, for a controller of other joints or of
    /// these in another order (naming the first that differs), after `close()`,
    /// or for a negative or non-finite time; `wbc.LogFileError` (an `OSError`)
    /// when the file could not be written (by this step or an earlier one).
    #[pyo3(signature = (ctrl, t=None))]
    fn log(
        &self,
        py: Python<'_>,
        ctrl: PyRef<'_, PyController>,
        #[pyo3(from_py_with = crate::convert::arg::optional_t)] t: Option<Real>,
    ) -> PyResult<()> {
        self.log_step(py, &ctrl, t.map(|t| t.0))
    }

    /// Sets up Foxglove's 3D messages, written by `log_frames`: `/tf` on channel
    /// `tf` (world to `frames[2]`, the root, then every `(parent, child)` of
    /// `joints` from `model`'s kinematics) and `/scene` on channel `scene` (the
    /// CoM, ZMPs, soles of `sole` (length, width) and support polygon in
    /// `frames[0]`, the right foot; `frames[1]` is the left foot). Raises
    /// `ValueError` for a frame the model lacks, a channel not of `add_channel`
    /// or a sole that is not positive.
    #[pyo3(signature = (model, joints, frames, sole, tf, scene, world="world"))]
    #[allow(clippy::too_many_arguments)]
    fn add_3d(
        &self,
        py: Python<'_>,
        model: PyRef<'_, PyModel>,
        joints: Vec<(String, String)>,
        frames: (String, String, String),
        sole: (f64, f64),
        tf: u16,
        scene: u16,
        world: &str,
    ) -> PyResult<()> {
        if !(sole.0.is_finite() && sole.1.is_finite() && sole.0 > 0.0 && sole.1 > 0.0) {
            return Err(crate::errors::argument_error(format!(
                "sole (length, width) must be positive and finite, got {sole:?}"
            )));
        }
        let model = model.shared();
        let names = FrameNames {
            world: world.to_owned(),
            root: frames.2,
            right: frames.0,
            left: frames.1,
            joints,
        };
        let builder = Frames3d::new(
            model,
            names,
            sole,
            (ChannelId::from_raw(tf), ChannelId::from_raw(scene)),
        )
        .map_err(crate::errors::argument_error)?;
        self.call(py, move |r| Job::Frames3d(Box::new(builder), r))?;
        self.lock().frames = true;
        Ok(())
    }

    /// Writes `/tf` and `/scene` (see `add_3d`) at controller time `t` [s]: the
    /// robot at joint positions `q` (the model's order) with its root at
    /// `root_position` (3) and `root_rotation` (3 x 3), the scene from the last
    /// step of `ctrl`. Raises `ValueError` before `add_3d`, for a wrong shape or
    /// a negative or non-finite time, and as `log` does.
    fn log_frames(
        &self,
        py: Python<'_>,
        ctrl: PyRef<'_, PyController>,
        t: f64,
        q: &Bound<'_, PyAny>,
        root_position: &Bound<'_, PyAny>,
        root_rotation: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let nq = self.joint_names.len();
        let q = fixed(q, "q", &[nq])?;
        let p = fixed(root_position, "root_position", &[3])?;
        let r = match fixed(root_rotation, "root_rotation", &[3, 3]) {
            Ok(r) => r,
            Err(_) => fixed(root_rotation, "root_rotation", &[9])?,
        };
        self.frame(
            py,
            &ctrl,
            t,
            q,
            std::array::from_fn(|k| p[k]),
            std::array::from_fn(|k| r[k]),
        )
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
        let spec = ChannelSpec {
            topic,
            schema_name,
            schema_encoding,
            schema,
            message_encoding,
        };
        self.call(py, |r| Job::Channel(spec, r))
    }

    /// Writes one message (already encoded) on a channel of `add_channel` at
    /// controller time `t` [s]. Raises `ValueError` for an unknown channel, a
    /// negative or non-finite time, or after `close()`.
    fn write(&self, py: Python<'_>, channel: u16, t: f64, data: Vec<u8>) -> PyResult<()> {
        let time = log_time("McapLogger.write", self.time_origin_ns, t).map_err(log_error)?;
        self.call(py, |r| Job::Write(channel, time, data, r))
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
        self.call(py, |r| Job::Attach(name, media_type, data, time, r))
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

    /// Hands the data logged so far to the operating system, once the writer
    /// has written it. Does nothing after `close()`.
    fn flush(&self, py: Python<'_>) -> PyResult<()> {
        if self.lock().writer.is_none() {
            return Ok(());
        }
        self.call(py, Job::Flush)
    }

    /// Finishes the file (summary, indexes) and syncs it to the disk. Idempotent.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        self.do_close(py)
    }

    /// Whether `close()` was called.
    #[getter]
    fn closed(&self) -> bool {
        self.lock().writer.is_none()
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
