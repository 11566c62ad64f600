//! `wbc._wbc.MujocoLoop`: the per-step work of `wbc-sim`'s loop on a MuJoCo
//! plant in two calls, `control` before `mj_step` and `after_step` after it.
//!
//! `control` reads the joints and FSRs from MuJoCo's arrays, steps the
//! controller, writes the command into `ctrl`, hands the step (and, at their
//! rate, the 3D messages) to the log and keeps the trace's row; `after_step`
//! runs the foot-edge and fall monitors' tests. Each does what the Python loop
//! does with the plant's, the log's and the trace's methods, in the same order
//! and with the same arithmetic.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

use crate::controller::{trace_values, PyController, TRACE_ROW_LEN};
use crate::frame_clock::PyFrameClock;
use crate::logger::PyMcapLogger;
use crate::monitors::{contacts, FallHit, PyFallCore, PyFootEdgeCore};

/// Entries of a plant sample: right foot position (3) and rotation (9), CoM (3), left foot (3).
const SAMPLE_LEN: usize = 18;

#[derive(Clone, Copy, PartialEq)]
enum JointState {
    Command,
    Measured,
    Feedback,
}

/// The MuJoCo closed loop's per-step work; see the module documentation.
#[pyclass(name = "MujocoLoop", module = "wbc")]
pub struct PyMujocoLoop {
    data: Py<PyAny>,
    qpos: Py<PyArray1<f64>>,
    qvel: Py<PyArray1<f64>>,
    sensordata: Py<PyArray1<f64>>,
    ctrl: Py<PyArray1<f64>>,
    xpos: Py<PyArray2<f64>>,
    xmat: Py<PyArray2<f64>>,
    subtree_com: Py<PyArray2<f64>>,
    controller: Py<PyController>,
    qadr: Vec<usize>,
    act: Vec<usize>,
    fsr_adr: Vec<usize>,
    /// Body ids: right foot, left foot, waist (the whole-body CoM's subtree).
    bodies: [usize; 3],
    mode: JointState,
    q_cmd: Vec<f64>,
    /// The period's joint readings, FSR readings and command, reused.
    measured: Vec<f64>,
    forces: Vec<f64>,
    cmd: Vec<f64>,
    foot: Py<PyFootEdgeCore>,
    fall: Py<PyFallCore>,
    fall_limits: (f64, f64, f64),
    logger: Option<Py<PyMcapLogger>>,
    /// The 3D messages' clock and the root body.
    frames: Option<(Py<PyFrameClock>, usize)>,
    trace: bool,
    rows: Vec<[f64; TRACE_ROW_LEN]>,
    samples: Vec<[f64; SAMPLE_LEN]>,
}

fn array<'py, T: numpy::ndarray::Dimension>(
    data: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, numpy::PyArray<f64, T>>> {
    data.getattr(name)?
        .cast_into::<numpy::PyArray<f64, T>>()
        .map_err(|_| crate::errors::argument_error(format!("data.{name} is not a float64 array")))
}

fn check(what: &str, ids: &[usize], len: usize) -> PyResult<()> {
    match ids.iter().find(|&&i| i >= len) {
        Some(i) => Err(PyIndexError::new_err(format!(
            "{what} index {i} out of range 0..{len}"
        ))),
        None => Ok(()),
    }
}

#[pymethods]
impl PyMujocoLoop {
    /// The loop of `controller` on MuJoCo's `data`: joints at `qadr` of qpos,
    /// actuators `act` of ctrl (the controller's joint order), the FSRs at
    /// `fsr_adr` of sensordata (left pads, then right), `bodies` the right
    /// foot, left foot and waist; `foot` and `fall` the monitors' cores with
    /// the fall test's (ground height, minimum waist height, maximum tilt);
    /// `joint_state` as in `wbc.sim.run_experiment`, `q0` the first command
    /// mode's input. `logger` and `frames` (a `FrameClock` and the root body)
    /// the log and its 3D messages; `trace` whether to keep the trace's rows.
    /// Raises `ValueError` or `IndexError` for what does not fit.
    #[new]
    #[pyo3(signature = (data, controller, qadr, act, fsr_adr, bodies, foot, fall, fall_limits, joint_state, q0, logger=None, frames=None, trace=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        data: &Bound<'_, PyAny>,
        controller: Py<PyController>,
        qadr: Vec<usize>,
        act: Vec<usize>,
        fsr_adr: Vec<usize>,
        bodies: [usize; 3],
        foot: Py<PyFootEdgeCore>,
        fall: Py<PyFallCore>,
        fall_limits: (f64, f64, f64),
        joint_state: &str,
        q0: Vec<f64>,
        logger: Option<Py<PyMcapLogger>>,
        frames: Option<(Py<PyFrameClock>, usize)>,
        trace: bool,
    ) -> PyResult<Self> {
        let py = data.py();
        let mode = match joint_state {
            "command" => JointState::Command,
            "measured" => JointState::Measured,
            "feedback" => JointState::Feedback,
            other => {
                return Err(crate::errors::argument_error(format!(
                    "joint_state must be command, measured or feedback, not {other:?}"
                )))
            }
        };
        let nq = controller.get().joint_count();
        if qadr.len() != nq || act.len() != nq || q0.len() != nq {
            return Err(crate::errors::argument_error(format!(
                "qadr, act and q0 need one entry per joint ({nq}), got {}, {} and {}",
                qadr.len(),
                act.len(),
                q0.len()
            )));
        }
        let pads = foot.borrow(py).pads_per_foot();
        if fsr_adr.len() != 2 * pads {
            return Err(crate::errors::argument_error(format!(
                "fsr_adr needs {} entries (two feet of {pads} pads), got {}",
                2 * pads,
                fsr_adr.len()
            )));
        }
        let qpos: Bound<'_, PyArray1<f64>> = array(data, "qpos")?;
        let sensordata: Bound<'_, PyArray1<f64>> = array(data, "sensordata")?;
        let ctrl: Bound<'_, PyArray1<f64>> = array(data, "ctrl")?;
        let xpos: Bound<'_, PyArray2<f64>> = array(data, "xpos")?;
        check("qpos", &qadr, PyUntypedArrayMethods::len(&qpos))?;
        check("ctrl", &act, PyUntypedArrayMethods::len(&ctrl))?;
        check(
            "sensordata",
            &fsr_adr,
            PyUntypedArrayMethods::len(&sensordata),
        )?;
        let mut bodies_used = bodies.to_vec();
        bodies_used.extend(frames.as_ref().map(|f| f.1));
        check("body", &bodies_used, xpos.shape()[0])?;
        let nbody = xpos.shape()[0];
        let xmat: Bound<'_, PyArray2<f64>> = array(data, "xmat")?;
        let subtree_com: Bound<'_, PyArray2<f64>> = array(data, "subtree_com")?;
        // The poses are read by index on every step: their shapes are checked once here.
        for (name, got, width) in [
            ("xpos", xpos.shape(), 3),
            ("xmat", xmat.shape(), 9),
            ("subtree_com", subtree_com.shape(), 3),
        ] {
            if got != [nbody, width] {
                return Err(crate::errors::argument_error(format!(
                    "data.{name} has shape {got:?}, not ({nbody}, {width})"
                )));
            }
        }
        Ok(Self {
            data: data.clone().unbind(),
            qpos: qpos.unbind(),
            qvel: array::<numpy::Ix1>(data, "qvel")?.unbind(),
            sensordata: sensordata.unbind(),
            ctrl: ctrl.unbind(),
            xpos: xpos.unbind(),
            xmat: xmat.unbind(),
            subtree_com: subtree_com.unbind(),
            controller,
            qadr,
            act,
            fsr_adr,
            bodies,
            mode,
            measured: Vec::with_capacity(nq),
            forces: Vec::with_capacity(2 * pads),
            cmd: Vec::with_capacity(nq),
            q_cmd: q0,
            foot,
            fall,
            fall_limits,
            logger,
            frames,
            trace,
            rows: Vec::new(),
            samples: Vec::new(),
        })
    }

    /// The control half of step at time `t` [s]: the controller's step on the
    /// plant's joints and FSRs, the command into `ctrl`, the log, the trace.
    /// Raises what `Controller.step` raises for a refused step (nothing else
    /// is then done), and what `McapLogger.log` raises.
    fn control(&mut self, py: Python<'_>, t: f64) -> PyResult<()> {
        {
            let qpos = self.qpos.bind(py).try_readonly()?;
            let qpos = qpos.as_slice()?;
            let sensors = self.sensordata.bind(py).try_readonly()?;
            let sensors = sensors.as_slice()?;
            self.measured.clear();
            self.measured.extend(self.qadr.iter().map(|&a| qpos[a]));
            self.forces.clear();
            self.forces.extend(self.fsr_adr.iter().map(|&a| sensors[a]));
        }
        // A ctrl that cannot take the command is refused before the controller
        // steps; the borrow is held until the command is in it.
        let ctrl = self.ctrl.bind(py).clone();
        let mut ctrl = ctrl.try_readwrite()?;
        let controller = self.controller.get();
        let (measured, q_cmd) = (&self.measured, &self.q_cmd);
        let (q_in, extra) = match self.mode {
            JointState::Command => (q_cmd, None),
            JointState::Measured => (measured, None),
            JointState::Feedback => (q_cmd, Some(measured.as_slice())),
        };
        controller.step_into(py, q_in, extra, &self.forces, t, &mut self.cmd)?;
        if !self.cmd.iter().all(|v| v.is_finite()) {
            return Err(crate::errors::argument_error("q_cmd must be finite"));
        }
        let out = ctrl.as_slice_mut()?;
        for (&a, &v) in self.act.iter().zip(&self.cmd) {
            out[a] = v;
        }
        drop(ctrl);
        std::mem::swap(&mut self.q_cmd, &mut self.cmd);
        if let Some(logger) = &self.logger {
            let logger = logger.get();
            logger.log_step(py, controller, Some(t))?;
            let due = match &self.frames {
                Some((clock, root)) => clock.try_borrow_mut(py)?.due(t).then_some(*root),
                None => None,
            };
            if let Some(root) = due {
                let (p, r) = self.pose(py, root)?;
                logger.frame(py, controller, t, self.measured.clone(), p, r)?;
            }
        }
        if self.trace {
            self.rows
                .push(trace_values(controller.lock().ctrl.telemetry()));
            let sample = self.sample(py)?;
            self.samples.push(sample);
        }
        Ok(())
    }

    /// The monitors after `mj_step`: the foot-edge accounting, then the fall
    /// test's hit as `FallCore.check` gives it, or `None`.
    fn after_step(&mut self, py: Python<'_>) -> PyResult<Option<FallHit>> {
        let data = self.data.bind(py);
        let contact = data.getattr("contact")?;
        let geom: PyReadonlyArray2<'_, i32> = contact.getattr("geom")?.extract()?;
        let dist = contact.getattr("dist")?.extract()?;
        let mut foot = self.foot.borrow_mut(py);
        let found = contacts(&geom, &dist, foot.ngeom())?;
        let sensors = self.sensordata.bind(py).try_readonly()?;
        let sensors = sensors.as_slice()?;
        let forces: Vec<f64> = self.fsr_adr.iter().map(|&a| sensors[a]).collect();
        let (left, right) = forces.split_at(forces.len() / 2);
        let plates = foot.plates(&found);
        let edges = foot.edges_of([left, right]);
        foot.account(plates, edges);
        drop(foot);
        let qpos = self.qpos.bind(py).try_readonly()?;
        let qvel = self.qvel.bind(py).try_readonly()?;
        let xpos = self.xpos.bind(py).try_readonly()?;
        let xmat = self.xmat.bind(py).try_readonly()?;
        let state = (
            qpos.as_array(),
            qvel.as_array(),
            xpos.as_array(),
            xmat.as_array(),
        );
        self.fall.get().test(state, self.fall_limits, || Ok(found))
    }

    /// The trace's rows so far, shape (n, 29), as `Controller.trace_row` writes them.
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.rows.iter().map(|r| r.to_vec()).collect();
        rows_array(py, &rows, TRACE_ROW_LEN)
    }

    /// The plant samples so far, shape (n, 18), as `Plant.right_foot_sample` gives them.
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.samples.iter().map(|r| r.to_vec()).collect();
        rows_array(py, &rows, SAMPLE_LEN)
    }
}

fn rows_array<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    width: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if rows.is_empty() {
        return Ok(PyArray2::zeros(py, [0, width], false));
    }
    PyArray2::from_vec2(py, rows).map_err(|e| crate::errors::argument_error(e.to_string()))
}

impl PyMujocoLoop {
    /// A body's world position and rotation matrix (row-major).
    fn pose(&self, py: Python<'_>, body: usize) -> PyResult<([f64; 3], [f64; 9])> {
        let xpos = self.xpos.bind(py).try_readonly()?;
        let xmat = self.xmat.bind(py).try_readonly()?;
        let (xpos, xmat) = (xpos.as_array(), xmat.as_array());
        Ok((
            std::array::from_fn(|k| xpos[[body, k]]),
            std::array::from_fn(|k| xmat[[body, k]]),
        ))
    }

    /// `Plant.right_foot_sample`: right foot position and rotation, whole-body
    /// CoM, left foot position, all in the world.
    fn sample(&self, py: Python<'_>) -> PyResult<[f64; SAMPLE_LEN]> {
        let [right, left, waist] = self.bodies;
        let (p, r) = self.pose(py, right)?;
        let (l, _) = self.pose(py, left)?;
        let com = self.subtree_com.bind(py).try_readonly()?;
        let com = com.as_array();
        let mut out = [0.0; SAMPLE_LEN];
        out[..3].copy_from_slice(&p);
        out[3..12].copy_from_slice(&r);
        for k in 0..3 {
            out[12 + k] = com[[waist, k]];
        }
        out[15..].copy_from_slice(&l);
        Ok(out)
    }
}
